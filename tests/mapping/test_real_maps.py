"""The two real robot maps of ../shared/data/maps, built with a few tags and rendered."""

import networkx as nx
import pytest

from mapping.build import build_world_map
from mapping.occupancy import load_map
from mapping.planning import plan_route
from mapping.render import render
from mapping.tags import parse_tags

from ._maps import SHARED

CASES = {
    "turtlebot3_world": {
        "areas": [{"name": "west", "x": -1.97, "y": 0.08}, {"name": "east", "x": 1.83, "y": 0.53}],
        "objects": [{"name": "pillar1", "type": "Plant", "x": -1.1, "y": -1.1, "theta": 0.0,
                     "size": [0.3, 0.3, 0.5]}],
    },
    "willow-2010-02-18-0.10": {
        "areas": [{"name": "hall", "x": 20.25, "y": 38.45}, {"name": "lab", "x": 17.45, "y": 16.35},
                  {"name": "kitchen", "x": 41.85, "y": 39.85}, {"name": "office", "x": 30.15, "y": 8.75}],
        "objects": [{"name": "printer1", "type": "Printer", "x": 24.25, "y": 19.85, "theta": 0.0,
                     "size": [0.6, 0.5, 0.5]}],
    },
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_real_map_builds_routes_and_renders(name, tmp_path, shared_data):
    m = load_map(shared_data / "maps" / f"{name}.yaml")
    tags = parse_tags(CASES[name])
    sm = build_world_map(m, tags)
    assert sorted(sm.rooms.names) == sorted(a.name for a in tags.areas)
    assert nx.is_connected(sm.topology)
    first, last = tags.areas[0].name, tags.areas[-1].name
    route = plan_route(sm, first, last)
    assert all(sm.navigable[m.world_to_pixel(x, y)] for x, y in route.path)
    written = render(sm, tmp_path, route)
    assert {p.name for p in written} >= {"areas.png", "cells.png", "topology.png", "route.png"}
