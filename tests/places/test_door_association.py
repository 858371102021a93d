"""The ``door_association`` rule: a vertex the robot left behind a door line is not where it is."""

from __future__ import annotations

import dataclasses

import numpy as np

from mapping.placedoors import door_array, door_parity
from mapping.placegraph import PlaceGraphBuilder, PlaceGraphParams
from mapping.placetypes import EXTRA_RULES

CLASSES = ["corridor", "office", "laboratory"]
# An office and a laboratory side by side (x 0-2 and 2-4, y 1-3, a wall at x = 2), each with a
# door at y = 1 onto a corridor below (y < 1).
DOOR_A = ((0.5, 1.0), (1.5, 1.0))
DOOR_B = ((2.5, 1.0), (3.5, 1.0))
OFFICE_LOOK = np.eye(8)[0]
CORRIDOR_LOOK = np.eye(8)[1]
TOUR = ([((1.0, y), "office") for y in (2.5, 2.0, 1.5)]
        + [((x, 0.5), "corridor") for x in (1.0, 1.5, 2.0, 2.5, 3.0)]
        + [((3.0, y), "laboratory") for y in (1.5, 2.0, 2.5)])


def feed(b: PlaceGraphBuilder, steps) -> PlaceGraphBuilder:
    """The laboratory's frames look like the office's (the histogram), the SVMs are sure of both."""
    for (x, y), lab in steps:
        own = CLASSES.index(lab)
        b.add((x, y, 0.0), CORRIDOR_LOOK if lab == "corridor" else OFFICE_LOOK, np.where(np.arange(3) == own, 1.0, -1.0))
    b.flush()
    return b


def rooms_of(b: PlaceGraphBuilder) -> list[tuple[str, list[str]]]:
    """(label, the office each vertex lies in: 'A', 'B' or corridor '-') of every place."""
    side = lambda v: "-" if b.vertices[v].y < 1.0 else ("A" if b.vertices[v].x < 2.0 else "B")  # noqa: E731
    return [(p.label, [side(v) for v in p.vertices]) for p in b.ang().places]


def test_a_room_that_looks_like_the_one_behind_the_wall_gets_a_place_of_its_own():
    with_doors = PlaceGraphParams(window=1, door_lines=(DOOR_A, DOOR_B))
    b = feed(PlaceGraphBuilder(CLASSES, with_doors), TOUR)
    assert sorted(rooms_of(b)) == [("corridor", ["-"]), ("laboratory", ["B"]), ("office", ["A"])]
    # Without the rule the laboratory's frames are "known" from the office's vertex 2 m away
    # through the wall: the laboratory gets no vertex and so no place.
    off = dataclasses.replace(with_doors, **EXTRA_RULES["door_association"])
    assert "door_association" not in off.extras_on and "door_association" in with_doors.extras_on
    assert sorted(rooms_of(feed(PlaceGraphBuilder(CLASSES, off), TOUR))) == [("corridor", ["-"]), ("office", ["A"])]


def test_without_door_lines_or_paper_only_the_rule_does_nothing():
    for params in (PlaceGraphParams(window=1), PlaceGraphParams(window=1, door_lines=(DOOR_A, DOOR_B), paper_only=True)):
        assert "laboratory" not in [lab for lab, _ in rooms_of(feed(PlaceGraphBuilder(CLASSES, params), TOUR))]
    assert PlaceGraphParams(paper_only=True).door_association is False


def test_coming_back_through_the_same_door_finds_the_vertices_again():
    back = TOUR[:5] + TOUR[:3][::-1]  # office A, out into the corridor, back into office A
    b = feed(PlaceGraphBuilder(CLASSES, PlaceGraphParams(window=1, door_lines=(DOOR_A, DOOR_B))), back)
    assert sorted(rooms_of(b)) == [("corridor", ["-"]), ("office", ["A"])]


def test_door_parity_marks_the_lines_crossed_an_odd_number_of_times():
    d = door_array([DOOR_A, DOOR_B])
    out_a, in_b = door_parity((1.0, 1.5), (1.0, 0.5), d), door_parity((3.0, 0.5), (3.0, 1.5), d)
    assert (out_a, in_b) == (0b01, 0b10)
    assert out_a ^ door_parity((1.0, 0.5), (1.0, 1.5), d) == 0  # out and back in: the same side
    assert door_parity((1.0, 0.5), (3.0, 0.5), d) == 0  # along the corridor, past both doors


def test_a_reloaded_graph_goes_on_as_if_never_saved(tmp_path):
    params = PlaceGraphParams(window=1, door_lines=(DOOR_A, DOOR_B))
    whole = feed(PlaceGraphBuilder(CLASSES, params), TOUR)
    half = feed(PlaceGraphBuilder(CLASSES, params), TOUR[:8])
    again = PlaceGraphBuilder.load(half.save(tmp_path / "g.npz"))
    assert again.params.door_association
    feed(again, TOUR[8:])
    assert [p.vertices for p in again.ang().places] == [p.vertices for p in whole.ang().places]
