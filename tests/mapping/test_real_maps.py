"""Every real robot map of ../shared/data/maps, tagged as a person would tag it.

Tags stand where a person naming the place might stand: off-centre, near walls (0.1 m
from one), in corridors and narrow passages, several in one open hall, no door tags. On
each map: every area holds its own tag; no area is below 5 m² unless the region it stands
in is too small for it (less than 5 m² per tag standing in that region); every route
between two areas is at most 1.2x the shortest free way (geodesic) between them.
"""

import itertools
import math

import networkx as nx
import pytest

from mapping.build import build_world_map
from mapping.occupancy import load_map
from mapping.planning import metric_path, plan_route
from mapping.render import render
from mapping.tags import parse_tags


def _areas(*items):
    return [{"name": n, "x": x, "y": y} for n, x, y in items]


CASES = {
    "willow-2010-02-18-0.10": {
        "areas": _areas(("westCorridor", 9.5, 35.0),     # 0.1 m from the corridor's wall
                        ("northCorridor", 35.0, 52.0), ("lab", 17.0, 38.0),
                        ("eastLab", 40.0, 38.0), ("southHall", 30.0, 12.0),
                        ("printerCorner", 37.0, 21.0),   # against a wall
                        ("midCorridor", 32.5, 30.0),     # a narrow corridor
                        ("kitchen", 20.0, 18.0)),
        "objects": [{"name": "printer1", "type": "Printer", "x": 24.25, "y": 19.85,
                     "theta": 0.0, "size": [0.6, 0.5, 0.5]}],
    },
    "turtlebot3_world": {          # one open arena of 20 m² with pillars, three tags
        "areas": _areas(("west", -2.0, 0.1), ("northEast", 1.1, 2.2), ("south", -0.3, -2.3)),
        "objects": [],
    },
    "nav2_depot": {                # an open hall: two tags in each half
        "areas": _areas(("office", 3.0, 12.0), ("loadingDock", 27.0, 1.2),
                        ("openFloor", 10.0, 6.0), ("entrance", 29.5, 12.5),
                        ("shelfRow", 22.0, 12.0)),
        "objects": [],
    },
    "nav2_warehouse": {            # aisles between racks, a walled office corner
        "areas": _areas(("office", -13.0, 7.5), ("northAisle", 0.0, 14.0),
                        ("crossAisle", 0.0, 3.0), ("westAisle", -5.5, -12.0),
                        ("eastAisle", 2.0, -12.0), ("eastBay", 11.0, -10.0),
                        ("southDock", 0.0, -23.5), ("rackEnd", 12.6, 9.5)),
        "objects": [],
    },
}

_BUILT: dict = {}


def _built(name, shared_data):
    if name not in _BUILT:
        m = load_map(shared_data / "maps" / f"{name}.yaml")
        _BUILT[name] = build_world_map(m, parse_tags(CASES[name]))
    return _BUILT[name]


def _length(path):
    return sum(math.dist(p, q) for p, q in zip(path[:-1], path[1:]))


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_area_holds_its_own_tag(name, shared_data):
    sm = _built(name, shared_data)
    for tag in sm.tags.areas:
        assert sm.area_of(tag.x, tag.y) == tag.name


@pytest.mark.parametrize("name", sorted(CASES))
def test_no_area_is_tiny_where_its_region_is_larger(name, shared_data):
    sm = _built(name, shared_data)
    report = sm.report
    sharing = {a.name: 1 for a in report.areas}
    for w in report.warnings:
        if w.kind == "shared":
            for n in w.names:
                sharing[n] = len(w.names)
    for a in report.areas:
        if a.region_m2 >= 5.0 * sharing[a.name]:
            assert a.m2 >= 5.0, (a, sharing[a.name])
    assert report.non_empty == len(sm.tags.areas)


@pytest.mark.parametrize("name", sorted(CASES))
def test_routes_between_all_areas_are_within_1_2x_the_geodesic(name, shared_data):
    sm = _built(name, shared_data)
    assert nx.is_connected(sm.topology)
    names = [a.name for a in sm.tags.areas]
    for a, b in itertools.combinations(names, 2):
        route = plan_route(sm, a, b)
        pa, pb = (sm.topology.nodes[sm.dynamic_node(n)] for n in (a, b))
        geodesic = _length(metric_path(sm.map, sm.navigable, (pa["x"], pa["y"]), (pb["x"], pb["y"])))
        assert route.length <= 1.2 * geodesic + 1e-6, (a, b, route.length, geodesic)
        assert all(sm.navigable[sm.map.world_to_pixel(x, y)] for x, y in route.path)


def test_tags_near_walls_and_shared_regions_are_warned_about(shared_data):
    report = _built("willow-2010-02-18-0.10", shared_data).report
    walls = {w.names[0] for w in report.warnings if w.kind == "wall"}
    assert {"westCorridor", "printerCorner"} <= walls
    depot = _built("nav2_depot", shared_data).report
    shared = [set(w.names) for w in depot.warnings if w.kind == "shared"]
    assert {"office", "openFloor"} in shared


def test_a_real_map_renders_with_a_route(tmp_path, shared_data):
    sm = _built("willow-2010-02-18-0.10", shared_data)
    route = plan_route(sm, "westCorridor", "printer1")
    written = render(sm, tmp_path, route)
    assert {p.name for p in written} >= {"areas.png", "cells.png", "topology.png", "route.png"}
