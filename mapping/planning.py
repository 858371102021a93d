"""Routes between grounded targets: a path along the floor, and the paper's behaviours.

A target is an area (its dynamic node), an object (its approach pose) or a pose
``(x, y)`` / ``(x, y, theta)``.  The route follows the floor: the shortest free way on
the occupancy grid shrunk by the robot's radius (8-connected A*, unknown space counts as
obstacle) decides which doors it crosses; its waypoints are the static nodes in front of
those doors, each step carrying the paper's behaviour (``navigate``, ``cross_door(D)``),
and the metric path runs A* from waypoint to waypoint.  It no longer passes through the
centre node of every room on the way (what the shortest path in the topological graph
did, up to 4.8x the walkable distance), and it is never longer than the shortest free way
by more than the detours to the doors' static nodes.  ``plan_route(..., metric=False)``
still gives the topological plan alone (the graph's shortest path).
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

    The driven path follows the floor: the shortest free way for the robot (A* on the
    free space shrunk by its radius) decides which doors the route crosses; the route's
    waypoints are the static nodes in front of each of those doors (``navigate`` to the
    near one, ``cross_door(D)`` to the far one), the dynamic node of each area entered
    through an untagged opening (at the point where the way enters it), and the target;
    the metric path is A* from waypoint to waypoint through the doors' static nodes
    only, never by way of a room's centre node it does not need.

    Args:
        metric: when False, only the topological plan (shortest path in the graph, as
            the paper's node/behaviour list), without a metric path.

    Raises:
        NoRouteError: a target that is not known, or not joined to the other.
    """
    sname, spose, snode = _target(sm, source)
    tname, tpose, tnode = _target(sm, target)
    if not metric:
        return Route(tuple(_graph_waypoints(sm, source, target, sname, spose, snode,
                                            tname, tpose, tnode)))
    direct = metric_path(sm.map, sm.navigable, spose[:2], tpose[:2])
    last = tnode if (tnode is not None and _node_pose(sm, tnode) == tpose) else tname
    wps = [Waypoint(sname, spose, "start")] + _along(sm, direct, snode, tnode)
    if wps[-1].pose != tpose or len(wps) == 1:
        wps.append(Waypoint(last, tpose, "navigate"))
    anchors = [w.pose[:2] for w in wps if w.name in sm.topology and
               sm.topology.nodes[w.name].get("kind") == "static"]
    stops = [spose[:2]] + anchors + [tpose[:2]]
    path: list[tuple[float, float]] = []
    for a, b in zip(stops[:-1], stops[1:]):
        seg = metric_path(sm.map, sm.navigable, a, b)
        path.extend(seg[1:] if path else seg)
    length = sum(math.dist(p, q) for p, q in zip(path[:-1], path[1:]))
    return Route(tuple(wps), tuple(path), round(length, 3))


def _node_pose(sm: "SemanticMap", node: str) -> tuple[float, float, float]:
    a = sm.topology.nodes[node]
    return (a["x"], a["y"], a["theta"])


def _crossing(p: tuple[float, float], q: tuple[float, float], a: tuple[float, float],
              b: tuple[float, float]) -> bool:
    """Whether segment p-q crosses segment a-b (touching counts)."""
    def side(u, v, w) -> float:
        return (v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0])
    d1, d2 = side(a, b, p), side(a, b, q)
    d3, d4 = side(p, q, a), side(p, q, b)
    return d1 * d2 <= 0 and d3 * d4 <= 0 and not (d1 == d2 == 0)


def _static_on_side(sm: "SemanticMap", door: str, point: tuple[float, float]) -> str | None:
    """The static node of ``door`` on the side of ``point`` (None when there is none)."""
    obj = sm.tags.object(door)
    if obj is None:
        return None
    nx_, ny_ = math.cos(obj.theta), math.sin(obj.theta)
    want = (point[0] - obj.x) * nx_ + (point[1] - obj.y) * ny_
    for nid, a in sm.topology.nodes(data=True):
        if a.get("kind") == "static" and a.get("door") == door:
            if ((a["x"] - obj.x) * nx_ + (a["y"] - obj.y) * ny_) * want > 0:
                return nid
    return None


def _along(sm: "SemanticMap", path: list[tuple[float, float]], snode: str | None,
           tnode: str | None) -> list[Waypoint]:
    """The waypoints met along ``path``: the static nodes of each door it crosses, and
    each area it enters through an untagged opening (at the point of entry)."""
    out: list[Waypoint] = []
    lines = sm.door_lines
    area_of = sm.area_of
    current = area_of(*path[0]) if path else None
    for p, q in zip(path[:-1], path[1:]):
        door = next((d for d in lines if _crossing(p, q, d.p0, d.p1)), None)
        if door is not None:
            near, far = _static_on_side(sm, door.name, p), _static_on_side(sm, door.name, q)
            if near is not None and far is not None:
                out.append(Waypoint(near, _node_pose(sm, near), "navigate"))
                out.append(Waypoint(far, _node_pose(sm, far), f"cross_door({door.name})"))
                current = sm.topology.nodes[far].get("area") or current
                continue
        a = area_of(*q)
        if a is not None and a != current:
            current = a
            crossed_door = out and out[-1].behaviour.startswith("cross_door") and \
                sm.topology.nodes[out[-1].name].get("area") == a
            dyn = sm.dynamic_node(a)
            if dyn is not None and not crossed_door and dyn != tnode:
                out.append(Waypoint(dyn, (q[0], q[1], math.atan2(q[1] - p[1], q[0] - p[0])),
                                    "navigate"))
    return out


def _graph_waypoints(sm, source, target, sname, spose, snode, tname, tpose, tnode) -> list[Waypoint]:
    """The topological plan alone: the shortest path in the graph (Euclidean weights)."""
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
    return wps
