"""A picture like paper 001's Fig. 7: the ANG beside the LSTM over the metric map.

Left: the metric map (free space white), the LSTM vertices coloured by place,
each place's minimal spanning tree, the current place ringed and, when a
route is given, the route drawn thick and every place off it faded.  Right:
the ANG, one node per place (the current one filled), its edges labelled
with the transition probabilities e_ij, the route's places and edges in red.
A line at the top names the current place (and the goal).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import cv2
import numpy as np

from mapping.drawing import draw_axes, draw_scale_bar
from mapping.placegraph import AugmentedNavigationGraph, Route
from mapping.spanning import mst_edges
from perception.places import PlaceError

__all__ = ["render_places", "save_places_picture"]

_RED = (40, 40, 220)


def _colour(i: int) -> tuple[int, int, int]:
    hue = int((i * 0.618033988749895 % 1.0) * 179)
    bgr = cv2.cvtColor(np.uint8([[[hue, 200, 210]]]), cv2.COLOR_HSV2BGR)[0, 0]
    return int(bgr[0]), int(bgr[1]), int(bgr[2])


def render_places(
    ang: AugmentedNavigationGraph,
    free: np.ndarray,
    resolution: float,
    origin: Sequence[float] = (0.0, 0.0),
    current: str | None = None,
    route: Route | None = None,
    height: int = 600,
) -> np.ndarray:
    """The picture (BGR uint8) of ``ang`` over the map ``free`` (bool, row 0 = top).

    Args:
        ang: the augmented navigation graph.
        free: the metric map's free space.
        resolution: metres per map pixel.
        origin: world (x, y) of the map's lower-left corner.
        current: the robot's current place (ringed), if known.
        route: a go-to plan to draw.
        height: picture height in pixels.

    Raises:
        PlaceError: ``free`` is not a 2-D array, or ``current`` is not a place.
    """
    free = np.asarray(free)
    if free.ndim != 2 or free.size == 0:
        raise PlaceError(f"map must be a 2-D array, got shape {free.shape}")
    if current is not None:
        current = ang.place(current).name
    free, origin = _crop_to_known(free, resolution, origin, ang)
    h, w = free.shape
    scale = height / h
    mw = max(1, int(round(w * scale)))
    base = np.where(free, 255, 150).astype(np.uint8)
    left = cv2.cvtColor(cv2.resize(base, (mw, height), interpolation=cv2.INTER_NEAREST), cv2.COLOR_GRAY2BGR)

    def px(x: float, y: float) -> tuple[int, int]:
        col = (x - origin[0]) / resolution
        row = h - (y - origin[1]) / resolution
        return int(round(col * scale)), int(round(row * scale))

    on_route = set(route.places) if route else set()
    for i, p in enumerate(ang.places):
        col = _colour(i)
        faded = bool(route) and p.name not in on_route
        if faded:
            col = tuple(int(0.35 * c + 0.65 * 235) for c in col)
        xy = np.asarray([(ang.vertices[v].x, ang.vertices[v].y) for v in p.vertices])
        a, b, _ = mst_edges(xy)
        for i0, i1 in zip(a, b):
            cv2.line(left, px(*xy[i0]), px(*xy[i1]), col, 1, cv2.LINE_AA)
        for x, y in xy:
            cv2.circle(left, px(x, y), 4, col, -1, cv2.LINE_AA)
        if p.name == current:
            for x, y in xy:
                cv2.circle(left, px(x, y), 8, (0, 0, 0), 1, cv2.LINE_AA)
        cx, cy = xy.mean(axis=0)
        if not faded:
            _text(left, p.name, px(cx, cy), 0.45)
    if route and len(route.poses) > 1:
        pts = np.asarray([px(x, y) for x, y in route.poses], np.int32)
        cv2.polylines(left, [pts], False, _RED, 3, cv2.LINE_AA)
        cv2.circle(left, tuple(int(v) for v in pts[-1]), 9, _RED, 2, cv2.LINE_AA)

    right = _draw_ang(ang, height, current, route)
    canvas = np.hstack([left, np.full((height, 6, 3), 90, np.uint8), right])
    title = f"current place: {current}" if current else "current place: unknown"
    if route:
        title += f"   go to {route.places[-1]}: " + " > ".join(route.places)
    bar = np.full((30, canvas.shape[1], 3), 245, np.uint8)
    _text(bar, title, (8, 20), 0.55, centre=False)
    foot = np.full((34, canvas.shape[1], 3), 255, np.uint8)
    draw_scale_bar(foot, (8, 24), resolution / scale, max(40, mw // 3))
    draw_axes(foot, (mw - 48, 26), length=20)
    return np.vstack([bar, canvas, foot])


def _crop_to_known(free: np.ndarray, resolution: float, origin: Sequence[float],
                   ang: AugmentedNavigationGraph, margin: float = 1.0) -> tuple[np.ndarray, tuple[float, float]]:
    """``free`` cut to its free space and the LSTM's vertices plus ``margin`` metres, and the
    world (x, y) of the cut's lower-left corner (a SLAM map is mostly unknown canvas)."""
    h, w = free.shape
    rows, cols = np.nonzero(free)
    for v in ang.vertices:
        rows = np.append(rows, int(h - (v.y - origin[1]) / resolution))
        cols = np.append(cols, int((v.x - origin[0]) / resolution))
    if not len(rows):
        return free, (float(origin[0]), float(origin[1]))
    m = int(math.ceil(margin / resolution))
    r0, r1 = max(0, int(rows.min()) - m), min(h, int(rows.max()) + 1 + m)
    c0, c1 = max(0, int(cols.min()) - m), min(w, int(cols.max()) + 1 + m)
    if r0 >= r1 or c0 >= c1:
        return free, (float(origin[0]), float(origin[1]))
    return free[r0:r1, c0:c1], (float(origin[0]) + c0 * resolution, float(origin[1]) + (h - r1) * resolution)


def save_places_picture(path: str | Path, picture: np.ndarray) -> Path:
    """Write ``picture`` as PNG (beside, then renamed, so no half-written file)."""
    path = Path(path)
    ok, data = cv2.imencode(".png", picture)
    if not ok:
        raise PlaceError(f"{path}: could not encode the picture")
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data.tobytes())
    tmp.replace(path)
    return path


def _draw_ang(ang: AugmentedNavigationGraph, height: int, current: str | None, route: Route | None) -> np.ndarray:
    size = height
    img = np.full((size, size, 3), 255, np.uint8)
    n = len(ang.places)
    if n == 0:
        _text(img, "no place yet", (size // 2, size // 2), 0.6)
        return img
    r = size * 0.36
    pos = {p.name: (int(size / 2 + r * math.cos(2 * math.pi * i / n - math.pi / 2)), int(size / 2 + r * math.sin(2 * math.pi * i / n - math.pi / 2))) for i, p in enumerate(ang.places)}
    route_edges = set(zip(route.places, route.places[1:])) if route else set()
    done: set[frozenset] = set()
    for (a, b), e in ang.transitions.items():
        key = frozenset((a, b))
        if key in done:
            continue
        done.add(key)
        e2 = e + ang.transitions.get((b, a), 0.0)
        hot = (a, b) in route_edges or (b, a) in route_edges
        col = _RED if hot else (120, 120, 120)
        cv2.line(img, pos[a], pos[b], col, 3 if hot else 1, cv2.LINE_AA)
        mid = ((pos[a][0] + pos[b][0]) // 2, (pos[a][1] + pos[b][1]) // 2)
        _text(img, f"{e2:.3f}", mid, 0.38, colour=col)
    for i, p in enumerate(ang.places):
        c = pos[p.name]
        hot = route is not None and p.name in route.places
        cv2.circle(img, c, 16, _colour(i), -1 if p.name == current else 2, cv2.LINE_AA)
        cv2.circle(img, c, 17, _RED if hot else (60, 60, 60), 2 if hot else 1, cv2.LINE_AA)
        _text(img, p.name, (c[0], c[1] + 30), 0.45)
    return img


def _text(img: np.ndarray, text: str, at: tuple[int, int], scale: float, colour=(20, 20, 20), centre: bool = True) -> None:
    (tw, th), _ = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)
    x, y = (at[0] - tw // 2, at[1] + th // 2) if centre else at
    cv2.putText(img, text, (x, y), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 3, cv2.LINE_AA)
    cv2.putText(img, text, (x, y), cv2.FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv2.LINE_AA)
