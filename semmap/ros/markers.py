"""The semantic map as RViz markers (``visualization_msgs/MarkerArray``), without ROS.

:func:`semantic_markers` turns a :class:`mapping.build.SemanticMap` into plain
:class:`MarkerSpec` values, one namespace each:

* ``areas``: each area's cells as one TRIANGLE_LIST in the area's colour (flat, 1 cm up);
* ``area_names``: TEXT_VIEW_FACING with the area's phrase, at its dynamic node;
* ``objects`` / ``doors``: a CUBE per object at its pose, scaled to its size
  (x = depth along the way it faces, y = width, z = height), resting on the floor;
* ``object_names``: the object's name above it;
* ``topology_nodes``: a SPHERE_LIST of the nodes (dynamic blue, static orange);
* ``topology_edges``: a LINE_LIST of the edges (navigate grey, cross_door red).

:func:`to_marker_array` fills rospy's message classes from them (the first marker
deletes every earlier one, so a rebuilt map leaves nothing stale in RViz).
"""

from __future__ import annotations

import colorsys
import math
from dataclasses import dataclass, field
from typing import Any

__all__ = ["MarkerSpec", "semantic_markers", "to_marker_array", "TRIANGLE_LIST", "TEXT", "CUBE", "SPHERE_LIST",
           "LINE_LIST"]

# visualization_msgs/Marker type and action constants
CUBE, SPHERE_LIST, LINE_LIST, TRIANGLE_LIST, TEXT = 1, 7, 5, 11, 9
DELETEALL = 3

_DOOR = (0.55, 0.35, 0.15, 0.9)
_OBJECT = (0.2, 0.6, 0.3, 0.8)
_TEXT = (1.0, 1.0, 1.0, 1.0)
_DYNAMIC = (0.1, 0.3, 0.9, 1.0)
_STATIC = (1.0, 0.55, 0.0, 1.0)
_NAVIGATE = (0.5, 0.5, 0.5, 1.0)
_CROSS = (0.9, 0.1, 0.1, 1.0)


@dataclass(frozen=True)
class MarkerSpec:
    """One marker: the fields of ``visualization_msgs/Marker`` that semmap sets (frame map)."""

    ns: str
    id: int
    type: int
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw: float = 0.0
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    color: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    points: tuple[tuple[float, float, float], ...] = field(default=(), repr=False)
    colors: tuple[tuple[float, float, float, float], ...] = field(default=(), repr=False)
    text: str = ""


def area_colour(k: int) -> tuple[float, float, float, float]:
    """A distinct pastel colour for the k-th area (golden-ratio hues)."""
    r, g, b = colorsys.hsv_to_rgb((0.13 + 0.618034 * k) % 1.0, 0.45, 0.95)
    return (r, g, b, 0.5)


def _rect(box: tuple[float, float, float, float], z: float) -> list[tuple[float, float, float]]:
    x0, y0, x1, y1 = box
    a, b, c, d = (x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)
    return [a, b, c, a, c, d]


def semantic_markers(sm: Any) -> list[MarkerSpec]:
    """The markers of a semantic map (see the module docstring)."""
    out: list[MarkerSpec] = []
    cells_of: dict[str, list] = {}
    for cell in sm.cells.cells.values():
        if cell.area:
            cells_of.setdefault(cell.area, []).append(cell.box)
    for k, area in enumerate(sm.tags.areas):
        pts = tuple(p for box in cells_of.get(area.name, ()) for p in _rect(box, 0.01))
        if pts:
            out.append(MarkerSpec("areas", k, TRIANGLE_LIST, color=area_colour(k), points=pts, text=area.name))
        node = sm.dynamic_node(area.name)
        x, y = (sm.topology.nodes[node]["x"], sm.topology.nodes[node]["y"]) if node else (area.x, area.y)
        out.append(MarkerSpec("area_names", k, TEXT, (float(x), float(y), 0.5), scale=(0.0, 0.0, 0.4),
                              color=_TEXT, text=area.phrase))
    for k, obj in enumerate(sm.tags.objects):
        w, d, h = obj.size
        ns = "doors" if obj.is_door else "objects"
        out.append(MarkerSpec(ns, k, CUBE, (obj.x, obj.y, h / 2.0), obj.theta, (d, w, h),
                              _DOOR if obj.is_door else _OBJECT, text=obj.name))
        out.append(MarkerSpec("object_names", k, TEXT, (obj.x, obj.y, h + 0.2), scale=(0.0, 0.0, 0.25),
                              color=_TEXT, text=obj.name))
    g = sm.topology
    ids = list(g.nodes)
    out.append(MarkerSpec("topology_nodes", 0, SPHERE_LIST, scale=(0.25, 0.25, 0.25),
                          points=tuple((float(g.nodes[n]["x"]), float(g.nodes[n]["y"]), 0.1) for n in ids),
                          colors=tuple(_DYNAMIC if g.nodes[n]["kind"] == "dynamic" else _STATIC for n in ids),
                          text=" ".join(ids)))
    pts, cols = [], []
    for a, b, data in g.edges(data=True):
        colour = _CROSS if str(data.get("behaviour", "")).startswith("cross_door") else _NAVIGATE
        for n in (a, b):
            pts.append((float(g.nodes[n]["x"]), float(g.nodes[n]["y"]), 0.1))
            cols.append(colour)
    out.append(MarkerSpec("topology_edges", 0, LINE_LIST, scale=(0.05, 0.0, 0.0), points=tuple(pts),
                          colors=tuple(cols)))
    return out


def to_marker_array(specs: list[MarkerSpec], msgs: Any, stamp: Any, frame: str = "map") -> Any:
    """A ``visualization_msgs/MarkerArray`` of ``specs``; ``msgs`` holds rospy's message
    classes (``Marker``, ``MarkerArray``, ``Point``, ``ColorRGBA``)."""
    array = msgs.MarkerArray()
    clear = msgs.Marker()
    clear.action = DELETEALL
    clear.header.frame_id = frame
    array.markers.append(clear)
    for s in specs:
        m = msgs.Marker()
        m.header.frame_id = frame
        m.header.stamp = stamp
        m.ns, m.id, m.type, m.action = s.ns, s.id, s.type, 0
        m.pose.position.x, m.pose.position.y, m.pose.position.z = s.position
        m.pose.orientation.z, m.pose.orientation.w = math.sin(s.yaw / 2.0), math.cos(s.yaw / 2.0)
        m.scale.x, m.scale.y, m.scale.z = s.scale
        m.color.r, m.color.g, m.color.b, m.color.a = s.color
        m.points = [msgs.Point(*p) for p in s.points]
        m.colors = [msgs.ColorRGBA(*c) for c in s.colors]
        m.text = s.text
        m.frame_locked = True
        array.markers.append(m)
    return array
