"""Go-to over places: the robot drives paper 001's route when the world has a place graph.

When ``semmap places build`` has written ``places_graph.npz`` into the world, a go-to
whose target is a place (``office1``; "go to the kitchen" grounds to one through its
``label/2``), or a world area that holds places (``in_area/2``), is planned on the
augmented navigation graph (:func:`mapping.placeroutes.route`): Dijkstra on 1/e_ij gives
the sequence of places, and the path through the minimal spanning tree of those places'
LSTM vertices the physical route.  The robot starts at the place of the LSTM vertex
nearest its pose (the simulated robot knows its pose; paper 001 finds it by the SVM
label, the summed L2 distance and ICP) and drives from vertex to vertex, each leg by A*
on the occupancy map (paper 001's local navigation uses occupancy grids recalled from
the topological map's point clouds).  A place's goal is its first vertex (paper 001: "the
first node of the group"); an area's goal is its own pose, one last leg after the place
route.  Targets without places (objects, areas no place lies in, home) keep paper 000's
topological graph (:func:`mapping.planning.plan_route`).

:func:`drive_over_places` is called from :meth:`semmap.robot.RobotSession._drive`; the
place route of the last go-to is kept on the session as ``place_route`` (a dict, also
in ``semmap run --json`` as ``place_route`` and in the web view's route as ``places``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from kb.terms import Var, term
from mapping.planning import NoRouteError, Route, metric_path
from semmap.dialogue import Turn
from sim.robot import SimError

__all__ = ["GRAPH_FILE", "PlaceTurn", "load_ang", "goal_place", "place_route_json", "drive_over_places", "with_place_route"]

GRAPH_FILE = "places_graph.npz"
"""The place graph ``semmap places build`` writes (:data:`semmap.cli_places.GRAPH_FILE`)."""

_cache: dict[Path, tuple[int, Any]] = {}


@dataclass(frozen=True)
class PlaceTurn(Turn):
    """A turn whose go-to drove a place route: its JSON adds ``place_route``."""

    place_route: dict | None = None

    def to_json(self) -> dict[str, Any]:
        out = super().to_json()
        out["place_route"] = self.place_route
        return out


def load_ang(world: Path):
    """The world's augmented navigation graph, or None when it has no place graph (read once per file version)."""
    from mapping.placegraph import PlaceGraphBuilder

    path = Path(world) / GRAPH_FILE
    try:
        stamp = path.stat().st_mtime_ns
    except OSError:
        return None
    hit = _cache.get(path)
    if hit is None or hit[0] != stamp:
        hit = (stamp, PlaceGraphBuilder.load(path).ang())
        _cache[path] = hit
    return hit[1]


def goal_place(kb: Any, ang: Any, symbol: str | None) -> str | None:
    """The ANG place a go-to to ``symbol`` ends in: the place itself, or the largest place in that area."""
    if not symbol:
        return None
    names = {p.name: p for p in ang.places}
    if symbol in names:
        return symbol
    inside = [a["P"] for a in kb.query(term("in_area", Var("P"), symbol)) if a["P"] in names]
    if not inside:
        return None
    return max(sorted(inside), key=lambda n: len(names[n].vertices))


def place_route_json(ang: Any, route: Any) -> dict[str, Any]:
    """A place route as JSON: the places, the LSTM vertices and their poses, length, cost."""
    return {"places": list(route.places), "vertices": [int(v) for v in route.vertices],
            "poses": [[round(x, 3), round(y, 3)] for x, y in route.poses],
            "length": round(route.length, 3), "cost": round(route.cost, 3)}


def drive_over_places(session: Any, pose: Any, target: str, symbol: str | None) -> tuple[bool, str] | None:
    """Drive ``session``'s robot to ``symbol`` over the ANG; None when the target has no place.

    Returns (ok, what the robot says).  A place route the robot cannot drive (a leg
    blocked) is reported, not silently replaced by a floor route.
    """
    from perception.places import PlaceError

    session.place_route = None
    try:
        ang = load_ang(session.world)
    except PlaceError:
        return None
    if ang is None or not ang.places:
        return None
    goal = goal_place(session.kb, ang, symbol)
    if goal is None:
        return None
    sim = session.sim
    start = ang.nearest_place(sim.x, sim.y)
    try:
        plan = ang.route(start.name, goal, from_xy=(sim.x, sim.y))
    except PlaceError as exc:
        return False, f"I cannot get to {target} over the places I know: {exc}."
    stops = [(sim.x, sim.y)] + list(plan.poses)
    if symbol != goal and pose is not None and getattr(pose, "arity", 0) >= 2:
        stops.append(tuple(float(v) for v in pose.args[:2]))  # an area: its own pose after the place route
    path: list[tuple[float, float]] = [stops[0]]
    try:
        for a, b in zip(stops, stops[1:]):
            if math.dist(a, b) > 1e-6:
                path.extend(metric_path(sim.map, sim.sm.navigable, path[-1], b)[1:])
        length = sum(math.dist(p, q) for p, q in zip(path, path[1:]))
        sim.drive(Route((), tuple(path), length))
    except (NoRouteError, SimError) as exc:
        return False, f"I cannot drive the place route to {target}: {exc}."
    session.place_route = place_route_json(ang, plan)
    if sim.halted:  # the user spoke while the robot drove (semmap/pnpexec.py)
        from semmap.pnpexec import preempted
        return preempted(session, target, lambda: drive_over_places(session, pose, target, symbol) or (False, ""))
    hook = getattr(session, "on_goal", None)
    if hook is not None:  # a real robot's navigation takes the goal (semmap ros)
        hook((sim.x, sim.y, sim.theta))
    through = " > ".join(plan.places)
    return True, f"I am in {target} ({length:.1f} m over the places {through})."


def with_place_route(session: Any, turn: Turn) -> Turn:
    """``turn`` with the place route of its go-to (if it drove one), for the JSON."""
    route = getattr(session, "place_route", None)
    if route is None or isinstance(turn, PlaceTurn):
        return turn
    return PlaceTurn(**{f: getattr(turn, f) for f in turn.__dataclass_fields__}, place_route=route)
