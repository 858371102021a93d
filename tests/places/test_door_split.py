"""The ``door_split`` rule: a place never spans a door line the world knows."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mapping.placedoors import crosses, door_array, split_at_doors
from mapping.placegraph import PlaceGraphBuilder, PlaceGraphParams
from mapping.placetypes import EXTRA_RULES
from perception.places import PlaceError

CLASSES = ["corridor", "kitchen"]
DOOR = ((3.0, -1.0), (3.0, 1.0))  # across the path at x = 3 m


def kitchen_tour(params: PlaceGraphParams) -> PlaceGraphBuilder:
    """A 6 m walk along y = 0, every frame a kitchen, its look changing every 0.5 m (a vertex each)."""
    b = PlaceGraphBuilder(CLASSES, params)
    for i in range(25):
        h = np.zeros(20)
        h[i // 2] = 1.0
        b.add((0.25 * i, 0.0, 0.0), h, np.array([-1.0, 1.0]))
    b.flush()
    return b


def test_a_tour_across_a_door_line_between_two_kitchens_gives_two_places():
    one = kitchen_tour(PlaceGraphParams(window=1)).ang()
    assert [p.label for p in one.places] == ["kitchen"]  # walked across: one kitchen
    b = kitchen_tour(PlaceGraphParams(window=1, door_lines=(DOOR,)))
    two = b.ang()
    assert [p.name for p in two.places] == ["kitchen1", "kitchen2"]
    for p, side in zip(two.places, (lambda x: x < 3.0, lambda x: x >= 3.0)):  # a vertex on the line: one side
        assert all(side(b.vertices[v].x) for v in p.vertices)
    # The door between them is an edge of the ANG (eq. 4 still counts the transition).
    assert two.transitions.get(("kitchen1", "kitchen2"), 0.0) > 0


def test_door_split_off_or_paper_only_ignores_the_door_lines():
    off = dataclasses.replace(PlaceGraphParams(window=1, door_lines=(DOOR,)), **EXTRA_RULES["door_split"])
    assert "door_split" not in off.extras_on
    assert len(kitchen_tour(off).ang().places) == 1
    paper = PlaceGraphParams(window=1, door_lines=(DOOR,), paper_only=True)
    assert paper.door_split is False and "door_split" in PlaceGraphParams().extras_on


def test_a_saved_graph_keeps_its_door_lines(tmp_path):
    b = kitchen_tour(PlaceGraphParams(window=1, door_lines=(DOOR,)))
    again = PlaceGraphBuilder.load(b.save(tmp_path / "g.npz"))
    assert again.params.door_lines == (DOOR,) and again.params.door_split
    assert [p.vertices for p in again.ang().places] == [p.vertices for p in b.ang().places]


@pytest.mark.parametrize("bad", [((0.0, 0.0),), (((0.0, 0.0), (1.0, float("nan"))),), ("door",)])
def test_a_malformed_door_line_is_a_place_error_naming_it(bad):
    with pytest.raises(PlaceError, match="door line 0"):
        PlaceGraphParams(door_lines=bad)


def test_crossing_counts_a_step_onto_the_line_and_off_it_once():
    d = door_array([DOOR])
    p = np.array([[2.0, 0.0], [3.0, 0.0], [2.0, 2.0]])
    q = np.array([[3.0, 0.0], [4.0, 0.0], [4.0, 2.0]])
    assert crosses(p, q, d).tolist() == [True, False, False]  # onto the line (its right side); off it; past its end


def test_split_at_doors_keeps_sides_joined_by_a_door_free_transition():
    xy = np.array([[2.5, 0.0], [3.5, 0.0]])
    d = door_array([DOOR])
    assert split_at_doors([("kitchen", [0, 1])], xy, d) == [("kitchen", [0]), ("kitchen", [1])]
    joined = np.array([[False, True], [True, False]])
    # A transition that crossed no door joins two vertices unless the segment between them crosses one.
    assert split_at_doors([("kitchen", [0, 1])], xy, d, joined) == [("kitchen", [0]), ("kitchen", [1])]
    beside = np.array([[2.5, 0.0], [2.5, 3.0], [3.5, 3.0]])
    assert split_at_doors([("kitchen", [0, 1, 2])], beside, d) == [("kitchen", [0, 1, 2])]  # the MST passes beside the door
