"""The ``doorway_rejoin`` rule: a place made in a doorway, just past the door line, joins its own place."""

from __future__ import annotations

import dataclasses

import numpy as np

from mapping.placedoors import door_array, rejoin_doorway_places
from mapping.placegraph import PlaceGraphBuilder
from mapping.placetypes import EXTRA_RULES, PlaceGraphParams

DOORS = door_array([((3.0, -0.5), (3.0, 0.5))])  # across the way at x = 3 m
# Vertices 0-3: the corridor (x < 3); 4: a corridor vertex made 0.2 m past the door line; 5-7: the kitchen beyond.
XY = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.7, 0.0], [3.2, 0.0], [4.2, 0.0], [5.0, 0.0], [5.8, 0.0]])
PARTS = [("corridor", [0, 1, 2, 3]), ("corridor", [4]), ("kitchen", [5, 6, 7])]


def _pairs(n: int, pairs) -> np.ndarray:
    m = np.zeros((n, n), bool)
    for a, b in pairs:
        m[a, b] = m[b, a] = True
    return m


def test_a_doorway_place_joins_the_same_label_place_it_came_from_when_the_room_past_the_door_has_its_own():
    joined = _pairs(8, [(0, 1), (1, 2), (2, 3), (3, 4), (5, 6), (6, 7)])  # 3 -> 4 across the door
    inside = _pairs(8, [(0, 1), (1, 2), (2, 3), (4, 5), (5, 6), (6, 7)])  # 4 -> 5 crosses no door line
    out = rejoin_doorway_places(PARTS, XY, DOORS, joined, inside)
    assert out == [("corridor", [0, 1, 2, 3, 4]), ("kitchen", [5, 6, 7])]


def test_a_small_room_whose_only_place_is_made_in_its_doorway_keeps_it():
    joined = _pairs(8, [(0, 1), (1, 2), (2, 3), (3, 4)])
    inside = _pairs(8, [(0, 1), (1, 2), (2, 3)])  # nothing past the door but the doorway place
    parts = PARTS[:2]
    assert rejoin_doorway_places(parts, XY, DOORS, joined, inside) == parts


def test_a_place_reaching_beyond_the_doorway_or_never_linked_to_its_label_stays():
    inside = _pairs(8, [(4, 5), (5, 6), (6, 7)])
    far = [("corridor", [0, 1, 2, 3]), ("corridor", [4, 5]), ("kitchen", [6, 7])]  # vertex 5 is 1.2 m past the line
    assert rejoin_doorway_places(far, XY, DOORS, _pairs(8, [(3, 4), (4, 5)]), inside) == far
    assert rejoin_doorway_places(PARTS, XY, DOORS, _pairs(8, [(5, 6)]), inside) == PARTS  # no link to corridor1


def test_doorway_rejoin_is_a_named_extra_rule_that_paper_only_turns_off():
    assert EXTRA_RULES["doorway_rejoin"] == {"doorway_rejoin": False}
    assert "doorway_rejoin" in PlaceGraphParams().extras_on
    assert PlaceGraphParams(paper_only=True).doorway_rejoin is False
    off = dataclasses.replace(PlaceGraphParams(), **EXTRA_RULES["doorway_rejoin"])
    assert "doorway_rejoin" not in off.extras_on


def test_a_saved_graph_keeps_the_rule_off(tmp_path):
    params = dataclasses.replace(PlaceGraphParams(window=1, door_lines=(((3.0, -0.5), (3.0, 0.5)),)), doorway_rejoin=False)
    b = PlaceGraphBuilder(["corridor", "kitchen"], params)
    b.add((0.0, 0.0, 0.0), np.array([1.0, 0.0]), np.array([1.0, -1.0]))
    again = PlaceGraphBuilder.load(b.save(tmp_path / "g.npz"))
    assert again.params.doorway_rejoin is False and again.params.door_split
