"""Shared pieces of the map pictures: crop to the known map, labels kept inside and off
each other, a scale bar and the map frame's axes.

Every picture of a map (``mapping/render.py``, ``mapping/placerender.py``) is drawn on a
canvas of the whole map, then :func:`finish` crops it to :func:`known_box` (the known
part of the map plus a margin) and adds a strip below with the title, the legend of any
abbreviated label, a scale bar and the axes of the map frame (x right, y up: REP-103's
x forward and y left seen from above).  Labels go through a :class:`LabelPlacer`, which
moves each one to the first nearby spot inside the crop that overlaps no label or marker
placed before it, and abbreviates (with a legend line) a label too long for the picture.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import cv2
import numpy as np

__all__ = ["FONT", "draw_text", "text_size", "known_box", "LabelPlacer", "abbreviation", "nice_length",
           "draw_scale_bar", "draw_axes", "finish"]

FONT = cv2.FONT_HERSHEY_SIMPLEX
Box = tuple[int, int, int, int]
"""A rectangle in canvas pixels: (x0, y0, x1, y1), x1 and y1 excluded."""


def text_size(text: str, size: float) -> tuple[int, int]:
    """Width and height (with descenders) of ``text`` in pixels at font scale ``size``."""
    (w, h), base = cv2.getTextSize(text, FONT, size, 1)
    return w + 2, h + base + 2


def draw_text(img: np.ndarray, text: str, centre: tuple[int, int], colour=(0, 0, 0), size: float = 0.5) -> None:
    """``text`` centred on ``centre``, dark on a white halo so it reads over any colour."""
    (w, h), _ = cv2.getTextSize(text, FONT, size, 1)
    org = (int(centre[0] - w // 2), int(centre[1] + h // 2))
    for dx, dy in ((-1, -1), (-1, 1), (1, -1), (1, 1), (0, 1), (1, 0), (0, -1), (-1, 0)):
        cv2.putText(img, text, (org[0] + dx, org[1] + dy), FONT, size, (255, 255, 255), 1, cv2.LINE_AA)
    cv2.putText(img, text, org, FONT, size, colour, 1, cv2.LINE_AA)


def known_box(known: np.ndarray, scale: int, margin: int) -> Box:
    """The canvas rectangle around the known cells of a map image, plus ``margin`` pixels.

    Args:
        known: boolean image of the map (True = known: free or occupied), one pixel a cell.
        scale: canvas pixels per map cell.
        margin: canvas pixels kept around the known part.
    """
    h, w = known.shape
    rows, cols = np.nonzero(np.asarray(known, bool))
    if not len(rows):
        return 0, 0, w * scale, h * scale
    x0, x1 = cols.min() * scale - margin, (cols.max() + 1) * scale + margin
    y0, y1 = rows.min() * scale - margin, (rows.max() + 1) * scale + margin
    return max(0, x0), max(0, y0), min(w * scale, x1), min(h * scale, y1)


def abbreviation(name: str) -> str:
    """A short form of a name for a label that does not fit: its first letter, the capitals
    of its camelCase words and its number (``coffeeMachine1`` -> ``cM1``)."""
    digits = re.search(r"\d+$", name)
    stem = name[:digits.start()] if digits else name
    caps = "".join(ch for ch in stem[1:] if ch.isupper())
    return (stem[:1] + caps or name[:3]) + (digits.group(0) if digits else "")


def _overlap(a: Box, b: Box) -> int:
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return w * h if w > 0 and h > 0 else 0


@dataclass
class _Placed:
    text: str
    centre: tuple[int, int]
    colour: tuple[int, int, int]
    size: float


@dataclass
class LabelPlacer:
    """Places labels inside ``frame``, off each other and off the markers it is told about.

    Attributes:
        frame: the part of the canvas the picture will show (see :func:`known_box`).
        legend: ``(short, full)`` for each label that had to be abbreviated.
    """

    frame: Box
    taken: list[Box] = field(default_factory=list)
    placed: list[_Placed] = field(default_factory=list)
    legend: list[tuple[str, str]] = field(default_factory=list)

    def avoid(self, centre: tuple[int, int], radius: int) -> None:
        """Keep labels off a marker (a node, a route step) of ``radius`` pixels at ``centre``."""
        x, y = centre
        self.taken.append((x - radius, y - radius, x + radius + 1, y + radius + 1))

    def place(self, text: str, anchor: tuple[int, int], colour=(0, 0, 0), size: float = 0.5,
              gap: int = 4) -> Box:
        """Put ``text`` at ``anchor`` or the first spot around it (below, above, right, left,
        then further out) that is inside the frame and overlaps nothing placed; the spot
        with the least overlap when none is free.  Returns the box the text takes."""
        text = self._fitting(text, size)
        w, h = text_size(text, size)
        best, best_cost = None, None
        for dx, dy in self._offsets(w, h, gap):
            box = self._inside(anchor[0] + dx - w // 2, anchor[1] + dy - h // 2, w, h)
            cost = sum(_overlap(box, t) for t in self.taken)
            if best_cost is None or cost < best_cost:
                best, best_cost = box, cost
            if cost == 0:
                break
        self.taken.append(best)
        self.placed.append(_Placed(text, ((best[0] + best[2]) // 2, (best[1] + best[3]) // 2), colour, size))
        return best

    def draw(self, img: np.ndarray) -> None:
        """Draw every placed label onto ``img`` (the whole canvas, before :func:`finish`)."""
        for p in self.placed:
            draw_text(img, p.text, p.centre, p.colour, p.size)

    def _fitting(self, text: str, size: float) -> str:
        if text_size(text, size)[0] <= self.frame[2] - self.frame[0] - 4:
            return text
        short = abbreviation(text)
        if (short, text) not in self.legend:
            self.legend.append((short, text))
        return short

    @staticmethod
    def _offsets(w: int, h: int, gap: int) -> list[tuple[int, int]]:
        out = [(0, 0)]
        for k in (1, 2, 3):
            dy, dx = k * (h + gap), k * (w // 2 + gap) + gap
            out += [(0, dy), (0, -dy), (dx, 0), (-dx, 0), (dx, dy), (-dx, dy), (dx, -dy), (-dx, -dy)]
        return out

    def _inside(self, x: int, y: int, w: int, h: int) -> Box:
        fx0, fy0, fx1, fy1 = self.frame
        x = min(max(x, fx0 + 1), max(fx0 + 1, fx1 - w - 1))
        y = min(max(y, fy0 + 1), max(fy0 + 1, fy1 - h - 1))
        return x, y, x + w, y + h


def nice_length(metres_per_px: float, max_px: int) -> float:
    """The longest of 1, 2, 5 x 10^k metres that is at most ``max_px`` pixels long."""
    best = 0.01
    for k in range(-2, 5):
        for m in (1.0, 2.0, 5.0):
            length = m * 10.0 ** k
            if length / metres_per_px <= max_px:
                best = length
    return best


def draw_scale_bar(img: np.ndarray, origin: tuple[int, int], metres_per_px: float, max_px: int,
                   size: float = 0.45) -> int:
    """A scale bar starting at ``origin`` (its left end, on the baseline); returns its right end."""
    length = nice_length(metres_per_px, max_px)
    n = int(round(length / metres_per_px))
    x, y = origin
    half = n // 2
    cv2.rectangle(img, (x, y - 5), (x + half, y), (0, 0, 0), -1)
    cv2.rectangle(img, (x + half, y - 5), (x + n, y), (255, 255, 255), -1)
    cv2.rectangle(img, (x, y - 5), (x + n, y), (0, 0, 0), 1)
    label = f"{length:g} m"
    w, h = text_size(label, size)
    cv2.putText(img, label, (x + n + 6, y), FONT, size, (0, 0, 0), 1, cv2.LINE_AA)
    return x + n + 6 + w


def draw_axes(img: np.ndarray, origin: tuple[int, int], length: int = 28, size: float = 0.45) -> None:
    """The map frame's axes at ``origin``: x to the right, y up (the picture's north)."""
    x, y = origin
    cv2.arrowedLine(img, (x, y), (x + length, y), (0, 0, 200), 2, cv2.LINE_AA, tipLength=0.3)
    cv2.arrowedLine(img, (x, y), (x, y - length), (0, 150, 0), 2, cv2.LINE_AA, tipLength=0.3)
    cv2.putText(img, "x", (x + length + 3, y + 4), FONT, size, (0, 0, 200), 1, cv2.LINE_AA)
    cv2.putText(img, "y", (x - 4, y - length - 5), FONT, size, (0, 150, 0), 1, cv2.LINE_AA)


def finish(canvas: np.ndarray, frame: Box, metres_per_px: float, title: str = "",
           legend: list[tuple[str, str]] | None = None, size: float = 0.45) -> np.ndarray:
    """Crop ``canvas`` to ``frame`` and add the strip below: title, legend, scale bar, axes.

    Args:
        canvas: the picture of the whole map (BGR).
        frame: the part to keep (:func:`known_box`).
        metres_per_px: metres a canvas pixel spans (map resolution / scale).
        title: one line saying what the picture shows.
        legend: ``(short, full)`` of abbreviated labels, one ``short = full`` entry each.
        size: font scale of the strip's text.
    """
    x0, y0, x1, y1 = frame
    img = canvas[y0:y1, x0:x1]
    width = max(img.shape[1], 260)
    line_h = text_size("Ag", size)[1] + 4
    lines = _wrap([title] if title else [], width - 12, size)
    lines += _wrap(["; ".join(f"{s} = {f}" for s, f in legend or [])], width - 12, size) if legend else []
    strip_h = 48 + line_h * len(lines)
    out = np.full((img.shape[0] + strip_h, width, 3), 255, np.uint8)
    out[:img.shape[0], :img.shape[1]] = img
    cv2.line(out, (0, img.shape[0]), (width, img.shape[0]), (120, 120, 120), 1)
    top = img.shape[0]
    for k, text in enumerate(lines):
        cv2.putText(out, text, (6, top + (k + 1) * line_h), FONT, size, (40, 40, 40), 1, cv2.LINE_AA)
    base = top + strip_h - 12
    draw_scale_bar(out, (8, base), metres_per_px, max(40, width // 4), size)
    axis = 24
    draw_axes(out, (width - axis - text_size("x", size)[0] - 12, base), length=axis, size=size)
    return out


def _wrap(texts: list[str], width: int, size: float) -> list[str]:
    """Lines of at most ``width`` pixels, broken at spaces."""
    lines = []
    for text in texts:
        line = ""
        for word in text.split(" "):
            trial = f"{line} {word}".strip()
            if line and text_size(trial, size)[0] > width:
                lines.append(line)
                line = word
            else:
                line = trial
        if line:
            lines.append(line)
    return lines
