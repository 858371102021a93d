"""Pictures of a semantic map, the first thing a person looks at.

:func:`render` writes, into a folder:

* ``areas.png``: each area in its own colour, named at its dynamic node; walls black,
  unknown space grey, free space in no area white;
* ``cells.png``: the cell grid over the areas, the objects' footprints (doors as thick
  red lines across the doorway) with their names, and in magenta the cell edges a door
  leads through (the cells' door booleans);
* ``topology.png``: the areas with the topological graph on top (dynamic nodes blue,
  static nodes orange, ``navigate`` edges grey, ``cross_door`` edges red);
* ``overview.png``: all of the above in one picture;
* ``route.png`` (when a route is given): the overview with the route's metric path in
  green and its waypoints numbered.

Small maps are scaled up (nearest neighbour) so that text stays readable.  Every picture
is cropped to the known part of the map plus a margin and has, in a strip below it, what
it shows, a scale bar and the map frame's axes (:mod:`mapping.drawing`); every label is
inside the picture, moved off the labels and markers drawn before it (route step
numbers go where no label is), and abbreviated with a legend line when too long.
"""

from __future__ import annotations

import colorsys
import math
from pathlib import Path
from typing import TYPE_CHECKING

import cv2
import numpy as np

from mapping.drawing import LabelPlacer, finish, known_box
from mapping.occupancy import MapError

if TYPE_CHECKING:  # pragma: no cover
    from mapping.build import SemanticMap
    from mapping.planning import Route

__all__ = ["render", "render_tour", "overview", "area_colours", "draw_areas"]

def area_colours(n: int) -> np.ndarray:
    """``n`` distinct light BGR colours (golden-ratio hues), row i for label i + 1."""
    out = np.zeros((max(n, 1), 3), np.uint8)
    for i in range(n):
        h = (i * 0.618033988749895) % 1.0
        r, g, b = colorsys.hsv_to_rgb(h, 0.45, 0.95)
        out[i] = (int(b * 255), int(g * 255), int(r * 255))
    return out[:n]


MARGIN_M = 0.5
"""Metres of the map kept around its known part when a picture is cropped (at most 5 % of
the known part's longer side, at least 12 pixels)."""


def _scale_for(sm: "SemanticMap") -> int:
    x0, y0, x1, y1 = known_box(sm.map.occupancy != -1, 1, 0)
    longest = max(x1 - x0, y1 - y0, 1)
    return max(1, min(6, int(math.ceil(1400 / longest))))


class _Canvas:
    def __init__(self, sm: "SemanticMap", scale: int):
        self.sm, self.s = sm, scale
        self.font = max(0.35, 0.3 * scale) if scale > 1 else 0.4
        self.thick = max(1, scale // 2)
        known = sm.map.occupancy != -1
        x0, y0, x1, y1 = known_box(known, scale, 0)
        margin = min(MARGIN_M / sm.map.resolution * scale, 0.05 * max(x1 - x0, y1 - y0))
        self.frame = known_box(known, scale, max(12, int(round(margin))))

    def placer(self) -> LabelPlacer:
        """A fresh label placer for one picture, inside the crop."""
        return LabelPlacer(self.frame)

    def finish(self, img, title: str, labels: LabelPlacer) -> np.ndarray:
        """Draw the labels, crop, add the strip (title, legend, scale bar, axes)."""
        labels.draw(img)
        return finish(img, self.frame, self.sm.map.resolution / self.s, title, labels.legend,
                      size=min(0.8, max(0.45, (self.frame[2] - self.frame[0]) / 1600)))

    def px(self, x: float, y: float) -> tuple[int, int]:
        m = self.sm.map
        ox, oy, _ = m.origin
        col = (x - ox) / m.resolution * self.s
        row = (m.height - (y - oy) / m.resolution) * self.s
        return int(round(col)), int(round(row))



def draw_areas(sm: "SemanticMap", scale: int = 1) -> np.ndarray:
    """BGR image of the map with each area coloured (see the module doc)."""
    m = sm.map
    img = np.full((m.height, m.width, 3), 255, np.uint8)
    img[m.occupancy == -1] = (190, 190, 190)
    labels = sm.rooms.labels
    cols = area_colours(len(sm.rooms.names))
    if len(sm.rooms.names):
        lut = np.vstack([np.array([[255, 255, 255]], np.uint8), cols])
        coloured = lut[labels]
        mask = labels > 0
        img[mask] = coloured[mask]
    img[m.occupied] = (0, 0, 0)
    if scale > 1:
        img = cv2.resize(img, (m.width * scale, m.height * scale), interpolation=cv2.INTER_NEAREST)
    return img


def _area_names(c: _Canvas, labels: LabelPlacer) -> None:
    sm = c.sm
    for a in sm.tags.areas:
        nid = sm.dynamic_node(a.name)
        if nid is None:
            continue
        n = sm.topology.nodes[nid]
        labels.place(a.name, c.px(n["x"], n["y"] + 0.6), (60, 0, 60), c.font * 1.3)


def _cells(c: _Canvas, img) -> None:
    sm, s = c.sm, c.s
    g = sm.grid
    colour = (150, 150, 150)
    r0, r1 = g.row_bounds[0] * s, g.row_bounds[-1] * s
    c0, c1 = g.col_bounds[0] * s, g.col_bounds[-1] * s
    for cb in g.col_bounds:
        cv2.line(img, (cb * s, r0), (cb * s, r1), colour, 1)
    for rb in g.row_bounds:
        cv2.line(img, (c0, rb * s), (c1, rb * s), colour, 1)


def _door_edges(c: _Canvas, img) -> None:
    """The cell edges a door leads through, in magenta."""
    for cell in c.sm.cells.cells.values():
        x0, y0, x1, y1 = cell.box
        n, e, so, w = cell.doors
        for flag, (xa, ya, xb, yb) in ((n, (x0, y1, x1, y1)), (e, (x1, y0, x1, y1)),
                                       (so, (x0, y0, x1, y0)), (w, (x0, y0, x0, y1))):
            if flag:
                cv2.line(img, c.px(xa, ya), c.px(xb, yb), (200, 0, 200), c.thick + 1)


def _objects(c: _Canvas, img, labels: LabelPlacer | None = None) -> None:
    """The objects' footprints and facing ticks; their names when given a placer."""
    sm = c.sm
    for o in sm.tags.objects:
        fp = sm.footprints[o.name]
        pts = np.array([c.px(x, y) for x, y in fp.vertices], np.int32)
        if o.is_door:
            line = next((d for d in sm.door_lines if d.name == o.name), None)
            if line is not None:
                cv2.line(img, c.px(*line.p0), c.px(*line.p1), (0, 0, 200), c.thick + 2)
        else:
            cv2.polylines(img, [pts], True, (140, 60, 0), c.thick)
        # a tick showing which way it faces
        fx, fy = o.x + math.cos(o.theta) * (o.size[1] / 2 + 0.2), o.y + math.sin(o.theta) * (o.size[1] / 2 + 0.2)
        cv2.line(img, c.px(o.x, o.y), c.px(fx, fy), (140, 60, 0), 1)
        if labels is not None:
            labels.place(o.name, c.px(o.x, o.y - o.size[1] / 2 - 0.25), (120, 40, 0), c.font * 0.8)


def _topology(c: _Canvas, img, labels: LabelPlacer | None = None) -> None:
    """The graph: edges, then nodes (labels placed later keep off the nodes)."""
    g = c.sm.topology
    for u, v, a in g.edges(data=True):
        pu, pv = g.nodes[u], g.nodes[v]
        red = a["behaviour"].startswith("cross_door")
        cv2.line(img, c.px(pu["x"], pu["y"]), c.px(pv["x"], pv["y"]),
                 (0, 0, 230) if red else (90, 90, 90), c.thick + (1 if red else 0), cv2.LINE_AA)
    rad = max(3, 2 * c.s + 1)
    for nid, a in g.nodes(data=True):
        p = c.px(a["x"], a["y"])
        if a["kind"] == "dynamic":
            cv2.circle(img, p, rad + 2, (200, 60, 0), -1, cv2.LINE_AA)
        else:
            cv2.circle(img, p, rad, (0, 140, 255), -1, cv2.LINE_AA)
        cv2.circle(img, p, rad + (2 if a["kind"] == "dynamic" else 0), (0, 0, 0), 1, cv2.LINE_AA)
        if labels is not None:
            labels.avoid(p, rad + 2)


def overview(c: _Canvas, base: np.ndarray) -> tuple[np.ndarray, LabelPlacer]:
    """The overview on the whole canvas, its labels placed but not drawn yet."""
    over, labels = base.copy(), c.placer()
    _cells(c, over)
    _door_edges(c, over)
    _topology(c, over, labels)
    _area_names(c, labels)
    _objects(c, over, labels)
    return over, labels


def render_tour(sm: "SemanticMap", trail, out, scale: int | None = None) -> Path:
    """The overview with a robot's path (green, ``trail``: (x, y) in metres) and where it
    ended (red), cropped, with the scale bar and axes, written to ``out``.

    Raises:
        MapError: the file cannot be written.
    """
    c = _Canvas(sm, scale or _scale_for(sm))
    img, labels = overview(c, draw_areas(sm, c.s))
    pts = np.array([c.px(x, y) for x, y in trail], np.int32)
    if len(pts) > 1:
        cv2.polylines(img, [pts.reshape(-1, 1, 2)], False, (40, 170, 40), c.thick + 1, cv2.LINE_AA)
    if len(pts):
        cv2.circle(img, tuple(int(v) for v in pts[-1]), 3 * c.s + 2, (30, 30, 220), -1, cv2.LINE_AA)
    length = float(np.hypot(*np.diff(np.asarray(trail, float), axis=0).T).sum()) if len(pts) > 1 else 0.0
    out = Path(out)
    if not cv2.imwrite(str(out), c.finish(img, f"the robot's path: {length:.1f} m (green), "
                                              "where it ended (red)", labels)):
        raise MapError(f"render: cannot write {out}")
    return out


def _route(c: _Canvas, img, route: "Route", labels: LabelPlacer) -> str:
    """The route's path (whatever the planner returns) and its numbered waypoints; the
    numbers are placed after every other label, off them.  Returns the picture's title."""
    pts = np.array([c.px(x, y) for x, y in route.path], np.int32)
    if len(pts) > 1:
        cv2.polylines(img, [pts], False, (0, 170, 0), c.thick + 2, cv2.LINE_AA)
    rad = max(4, 2 * c.s + 2)
    marks = [c.px(w.pose[0], w.pose[1]) for w in route.waypoints]
    for p in marks:
        cv2.circle(img, p, rad, (0, 120, 0), -1, cv2.LINE_AA)
        labels.avoid(p, rad)
    for k, p in enumerate(marks):
        labels.place(str(k), p, (0, 100, 0), c.font)  # beside its marker, off the labels
    if not route.waypoints:
        return "route: no waypoints"
    a, b = route.waypoints[0].name, route.waypoints[-1].name
    return f"route {a} -> {b}: {route.length:.1f} m, waypoints numbered from 0"


def render(sm: "SemanticMap", out_dir, route: "Route | None" = None, *, scale: int | None = None) -> list[Path]:
    """Write the PNGs of the module doc into ``out_dir`` (created if missing).

    Returns:
        The paths written.

    Raises:
        MapError: the folder cannot be written.
    """
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise MapError(f"render: cannot create {out} ({exc.strerror})") from None
    s = scale or _scale_for(sm)
    c = _Canvas(sm, s)
    base = draw_areas(sm, s)
    g = sm.grid
    res = sm.map.resolution
    written: list[Path] = []

    def save(name: str, img) -> None:
        p = out / name
        if not cv2.imwrite(str(p), img):
            raise MapError(f"render: cannot write {p}")
        written.append(p)

    areas, labels = base.copy(), c.placer()
    _area_names(c, labels)
    save("areas.png", c.finish(areas, f"{len(sm.tags.areas)} areas; {sm.map.width}x{sm.map.height} px "
                                      f"at {res} m/px", labels))

    cells, labels = base.copy(), c.placer()
    _cells(c, cells)
    _objects(c, cells, labels)
    _door_edges(c, cells)
    save("cells.png", c.finish(cells, f"{len(sm.cells.cells)} cells, x_min {g.x_min:.2f} m, y_min {g.y_min:.2f} m; "
                                      f"{len(sm.tags.objects)} objects", labels))

    topo, labels = base.copy(), c.placer()
    _objects(c, topo)
    _topology(c, topo, labels)
    _area_names(c, labels)
    save("topology.png", c.finish(topo, f"{sm.topology.number_of_nodes()} nodes, "
                                        f"{sm.topology.number_of_edges()} edges", labels))

    over, labels = overview(c, base)
    save("overview.png", c.finish(over.copy(), "the semantic map: areas, cells, objects, topology", labels))

    if route is not None:
        title = _route(c, over, route, labels)
        save("route.png", c.finish(over, title, labels))
    return written
