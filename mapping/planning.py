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

import heapq
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import cv2
import networkx as nx
import numpy as np

from mapping.occupancy import MapError, OccupancyMap

if TYPE_CHECKING:  # pragma: no cover
    from mapping.build import SemanticMap

__all__ = ["NoRouteError", "Waypoint", "Route", "navigable", "astar", "metric_path",
           "plan_route", "DEFAULT_ROBOT_RADIUS"]

DEFAULT_ROBOT_RADIUS = 0.2
"""Metres: the robot's radius the free space is shrunk by."""


class NoRouteError(MapError):
    """No route joins the two targets (unknown target, or no free way between them)."""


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


def navigable(m: OccupancyMap, robot_radius: float = DEFAULT_ROBOT_RADIUS) -> np.ndarray:
    """bool (H, W): pixels where the robot's centre may be: free, and farther than
    ``robot_radius`` from any pixel that is not free (walls and unknown space)."""
    if not (math.isfinite(robot_radius) and robot_radius >= 0):
        raise MapError(f"robot radius must be a finite number >= 0 m, got {robot_radius}")
    free = m.free.astype(np.uint8)
    padded = cv2.copyMakeBorder(free, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
    dist = cv2.distanceTransform(padded, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]
    out = dist * m.resolution > robot_radius
    out.setflags(write=False)
    return out


def _snap(nav: np.ndarray, r: int, c: int, radius_px: int) -> tuple[int, int] | None:
    h, w = nav.shape
    if 0 <= r < h and 0 <= c < w and nav[r, c]:
        return r, c
    r0, r1 = max(r - radius_px, 0), min(r + radius_px + 1, h)
    c0, c1 = max(c - radius_px, 0), min(c + radius_px + 1, w)
    if r0 >= r1 or c0 >= c1:
        return None
    rr, cc = np.nonzero(nav[r0:r1, c0:c1])
    if rr.size == 0:
        return None
    d2 = (rr + r0 - r) ** 2 + (cc + c0 - c) ** 2
    k = int(np.argmin(d2))
    if d2[k] > radius_px * radius_px:
        return None
    return int(rr[k] + r0), int(cc[k] + c0)


def astar(nav: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> list[tuple[int, int]] | None:
    """8-connected A* over the True pixels of ``nav`` (octile heuristic).

    Diagonal steps may not cut a corner (both side pixels must be True too).

    Returns:
        The (row, col) pixels from ``start`` to ``goal``, or None when they are not joined.
    """
    h, w = nav.shape
    if not (nav[start] and nav[goal]):
        return None
    flat = nav.ravel()
    s = start[0] * w + start[1]
    g = goal[0] * w + goal[1]
    gr, gc = goal
    sq2 = math.sqrt(2.0)
    best = {s: 0.0}
    parent = {s: -1}
    heap = [(0.0, 0.0, s)]
    steps = ((-1, 0, 1.0), (1, 0, 1.0), (0, -1, 1.0), (0, 1, 1.0),
             (-1, -1, sq2), (-1, 1, sq2), (1, -1, sq2), (1, 1, sq2))
    closed = set()
    while heap:
        _, cost, u = heapq.heappop(heap)
        if u in closed:
            continue
        if u == g:
            break
        closed.add(u)
        ur, uc = divmod(u, w)
        for dr, dc, sc in steps:
            vr, vc = ur + dr, uc + dc
            if vr < 0 or vr >= h or vc < 0 or vc >= w:
                continue
            v = vr * w + vc
            if not flat[v] or v in closed:
                continue
            if dr and dc and not (flat[ur * w + vc] and flat[vr * w + uc]):
                continue
            nc = cost + sc
            if nc < best.get(v, math.inf):
                best[v] = nc
                parent[v] = u
                ddr, ddc = abs(vr - gr), abs(vc - gc)
                hval = (ddr + ddc) + (sq2 - 2.0) * min(ddr, ddc)
                heapq.heappush(heap, (nc + hval, nc, v))
    if g not in parent:
        return None
    out = []
    u = g
    while u != -1:
        out.append(divmod(u, w))
        u = parent[u]
    out.reverse()
    return [(int(r), int(c)) for r, c in out]


def metric_path(m: OccupancyMap, nav: np.ndarray, a: tuple[float, float], b: tuple[float, float],
                *, step: float = 0.1, snap: float = 0.5) -> list[tuple[float, float]]:
    """The metric path from world point ``a`` to ``b`` through navigable space.

    Planning runs on a grid of about ``step`` metres (a coarse pixel is navigable only if
    every map pixel in it is), so it stays fast on large maps and never cuts a wall.
    End points off the navigable space are moved to the nearest navigable point within
    ``snap`` metres.

    Raises:
        NoRouteError: an end point with no navigable point near it, or no way between.
    """
    k = max(int(round(step / m.resolution)), 1)
    if k > 1:
        h2, w2 = nav.shape[0] // k, nav.shape[1] // k
        coarse = nav[: h2 * k, : w2 * k].reshape(h2, k, w2, k).all(axis=(1, 3))
    else:
        coarse = nav
    snap_px = max(int(math.ceil(snap / (m.resolution * k))), 1)

    def cell(p: tuple[float, float], what: str) -> tuple[int, int]:
        r, c = m.world_to_pixel(p[0], p[1])
        q = _snap(coarse, r // k, c // k, snap_px)
        if q is None:
            raise NoRouteError(f"route: the {what} ({p[0]:.2f}, {p[1]:.2f}) is not within "
                               f"{snap} m of space the robot can reach")
        return q

    s, g = cell(a, "start"), cell(b, "goal")
    cells = astar(coarse, s, g)
    if cells is None:
        raise NoRouteError(f"route: no free way from ({a[0]:.2f}, {a[1]:.2f}) to "
                           f"({b[0]:.2f}, {b[1]:.2f}) for a robot of this radius")
    pts = [m.pixel_to_world(r * k + (k - 1) / 2.0, c * k + (k - 1) / 2.0) for r, c in cells]
    return [(round(x, 4), round(y, 4)) for x, y in pts]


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
