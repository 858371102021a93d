"""Routes between grounded targets: topological nodes and behaviours, plus a metric path.

A target is an area (its dynamic node), an object (its approach pose, reached from the
dynamic node of its area) or a pose ``(x, y)`` / ``(x, y, theta)`` (reached from the
dynamic node of the area it lies in).  The topological route is the shortest path in the
topological graph (edge weight = Euclidean length); each step carries the behaviour of
the edge it takes (``navigate`` or ``cross_door(Door)``).  Between consecutive waypoints
the metric path is an 8-connected A* on the occupancy grid shrunk by the robot's radius
(unknown space counts as obstacle), so no path passes a wall or a closed door line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import networkx as nx

from mapping.freespace import DEFAULT_ROBOT_RADIUS, NoRouteError, astar, metric_path, navigable

if TYPE_CHECKING:  # pragma: no cover
    from mapping.build import SemanticMap

__all__ = ["NoRouteError", "Waypoint", "Route", "navigable", "astar", "metric_path",
           "plan_route", "DEFAULT_ROBOT_RADIUS"]


@dataclass(frozen=True)
class Waypoint:
    """One step of a route.

    Attributes:
        name: a topological node id, or the target's name for the first/last pose.
        pose: (x, y, theta), metres and radians, map frame.
        behaviour: how the robot gets here from the previous waypoint (``navigate``,
            ``cross_door(door1)``); ``start`` for the first.
    """

    name: str
    pose: tuple[float, float, float]
    behaviour: str


@dataclass(frozen=True)
class Route:
    """A route: the topological waypoints and the metric path through them.

    Attributes:
        waypoints: from the source to the target.
        path: (x, y) points of the metric path, metres; empty when not asked for.
        length: metres along ``path`` (0 when not asked for).
    """

    waypoints: tuple[Waypoint, ...]
    path: tuple[tuple[float, float], ...] = ()
    length: float = 0.0

    @property
    def behaviours(self) -> list[str]:
        """The behaviour of each step after the start."""
        return [w.behaviour for w in self.waypoints[1:]]


def _target(sm: "SemanticMap", target) -> tuple[str, tuple[float, float, float], str | None]:
    """(name, pose, topological node to join the graph at) of a target."""
    if isinstance(target, str):
        if target in sm.topology and sm.topology.nodes[target].get("kind") == "dynamic":
            n = sm.topology.nodes[target]
            return target, (n["x"], n["y"], n["theta"]), target
        dyn = sm.dynamic_node(target)
        if dyn is not None:
            n = sm.topology.nodes[dyn]
            return target, (n["x"], n["y"], n["theta"]), dyn
        if target in sm.topology:
            n = sm.topology.nodes[target]
            return target, (n["x"], n["y"], n["theta"]), target
        if sm.tags.object(target) is not None:
            pose = sm.approaches.get(target)
            if pose is None:
                raise NoRouteError(f"route: object {target!r} has no free pose in front of it")
            area = sm.object_areas.get(target)
            return target, pose, sm.dynamic_node(area) if area else None
        raise NoRouteError(f"route: unknown target {target!r} (not an area, object or node)")
    try:
        x, y = float(target[0]), float(target[1])
        th = float(target[2]) if len(target) > 2 else 0.0
    except (TypeError, ValueError, IndexError):
        raise NoRouteError(f"route: a target is a name or (x, y[, theta]), got {target!r}") from None
    if not sm.map.contains(x, y):
        raise NoRouteError(f"route: ({x}, {y}) is off the map")
    area = sm.rooms.area_at(*sm.map.world_to_pixel(x, y))
    return f"({x:.2f}, {y:.2f})", (x, y, th), sm.dynamic_node(area) if area else None


def plan_route(sm: "SemanticMap", source, target, *, metric: bool = True) -> Route:
    """The route from ``source`` to ``target`` (names of areas, objects or nodes, or poses).

    Raises:
        NoRouteError: a target that is not known, or not joined to the other.
    """
    sname, spose, snode = _target(sm, source)
    tname, tpose, tnode = _target(sm, target)
    wps = [Waypoint(sname, spose, "start")]
    if snode is not None and tnode is not None and snode != tnode:
        try:
            nodes = nx.shortest_path(sm.topology, snode, tnode, weight="weight")
        except nx.NetworkXNoPath:
            raise NoRouteError(f"route: no topological path from {source!r} to {target!r}") from None
    elif snode is not None and snode == tnode:
        nodes = [snode]
    elif snode is None and tnode is None:
        nodes = []
    else:
        raise NoRouteError(f"route: {source if snode is None else target!r} is in no area, "
                           f"so the topological graph cannot reach it")
    prev = None
    for n in nodes:
        a = sm.topology.nodes[n]
        beh = sm.topology.edges[prev, n]["behaviour"] if prev is not None else "navigate"
        pose = (a["x"], a["y"], a["theta"])
        if prev is None and (n == sname or pose == spose):
            prev = n             # the source is this node itself
            continue
        wps.append(Waypoint(n, pose, beh))
        prev = n
    if len(wps) == 1 or wps[-1].pose != tpose:
        wps.append(Waypoint(tname, tpose, "navigate"))
    if not metric:
        return Route(tuple(wps))
    path: list[tuple[float, float]] = []
    for a, b in zip(wps[:-1], wps[1:]):
        seg = metric_path(sm.map, sm.navigable, a.pose[:2], b.pose[:2])
        path.extend(seg[1:] if path else seg)
    length = sum(math.dist(p, q) for p, q in zip(path[:-1], path[1:]))
    return Route(tuple(wps), tuple(path), round(length, 3))
