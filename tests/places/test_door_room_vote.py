"""The ``door_room_vote`` rule: a room entered and left through one door is one place, of its places' own label, or of the label its frames away from the door vote when every place in it looks like the outside."""

from __future__ import annotations

import dataclasses

import numpy as np

from mapping.placedoors import door_array, door_rooms, vote_door_rooms
from mapping.placegraph import PlaceGraphBuilder
from mapping.placetypes import EXTRA_RULES, PlaceGraphParams

DOOR_A = ((0.5, 1.0), (1.5, 1.0))  # a small room above y = 1, its door at x 0.5-1.5
CLASSES = ["corridor", "office"]
# Nine frames along the corridor, into the room (frames 2 to 6) and back out, and the vertex each was associated with.
TRIP_XY = np.array([[0.0, 0.5], [1.0, 0.5], [1.0, 1.3], [1.0, 2.2], [1.0, 2.8], [1.0, 2.2], [1.0, 1.3], [1.0, 0.5], [2.0, 0.5]])
TRIP_VERTICES = [0, 1, 2, 3, 4, 3, 2, 1, 5]


def _tour(into):
    """Along the corridor (y = 0.5), into the room and back out the same way, on along the corridor."""
    return ([(x, 0.5, "corridor") for x in np.arange(-3.0, 1.01, 0.5)] + into + into[::-1]
            + [(x, 0.5, "corridor") for x in np.arange(1.0, 5.01, 0.5)])


def places(params, tour):
    b = PlaceGraphBuilder(CLASSES, params)
    for x, y, lab in tour:
        h = np.zeros(8)
        h[CLASSES.index(lab)], h[2 + int(round(2 * (x + y))) % 6] = 1.0, 0.6  # the look changes along the way
        b.add((x, y, 0.0), h / np.linalg.norm(h), np.where(np.arange(2) == CLASSES.index(lab), 1.0, -1.0))
    b.flush()
    return sorted((p.label, sorted({"room" if b.vertices[v].y > 1.0 else "corridor" for v in p.vertices})) for p in b.ang().places)


def test_a_small_room_whose_entrance_looks_like_the_corridor_is_one_place_of_its_own_label():
    # The first 1.1 m into the room still look like the corridor (the camera sees it through
    # the door, coming in and turning to leave); deeper in, the room looks like an office.
    into = [(1.0, 1.3, "corridor"), (1.0, 1.7, "corridor"), (1.0, 2.1, "corridor"), (1.0, 2.6, "office"), (1.0, 3.1, "office")]
    on = PlaceGraphParams(window=1, door_lines=(DOOR_A,))
    assert "door_room_vote" in on.extras_on
    assert places(on, _tour(into)) == [("corridor", ["corridor"]), ("office", ["room"])]
    # Without the rule absorption takes the office's two vertices into the entrance's three:
    # the room is one place, of the corridor's label.
    off = dataclasses.replace(on, **EXTRA_RULES["door_room_vote"])
    assert "door_room_vote" not in off.extras_on and PlaceGraphParams(paper_only=True).door_room_vote is False
    assert places(off, _tour(into)) == [("corridor", ["corridor"]), ("corridor", ["room"])]


def test_the_places_of_a_room_behind_one_door_join_and_places_reaching_outside_it_stay():
    doors, fxy = door_array([DOOR_A]), TRIP_XY
    labels = ["corridor", "corridor", "corridor", "office", "office", "office", "corridor", "corridor", "corridor"]
    assoc = TRIP_VERTICES
    rooms = door_rooms(fxy, doors)
    parts = [("corridor", [0, 1, 5]), ("corridor", [2]), ("office", [3, 4])]
    assert vote_door_rooms(parts, doors, assoc, rooms, labels, fxy) == [("corridor", [0, 1, 5]), ("office", [2, 3, 4])]
    # A place with a vertex outside the room is not the room's: it stays as it was.
    across = [("corridor", [0, 1, 2, 5]), ("office", [3, 4])]
    assert vote_door_rooms(across, doors, assoc, rooms, labels, fxy) == across
    # The room's one place of the label its deep frames vote is left alone; of another label it is relabelled.
    assert vote_door_rooms([("corridor", [0, 1, 5]), ("office", [2, 3, 4])], doors, assoc, rooms, labels, fxy)[1] == ("office", [2, 3, 4])
    assert vote_door_rooms([("corridor", [0, 1, 5]), ("corridor", [2, 3, 4])], doors, assoc, rooms, labels, fxy)[1] == ("office", [2, 3, 4])
    # No door lines, no rooms: nothing changes.
    none = door_array([])
    assert vote_door_rooms(parts, none, assoc, door_rooms(fxy, none), labels, fxy) == parts


def test_a_saved_graph_keeps_the_rule_off(tmp_path):
    params = dataclasses.replace(PlaceGraphParams(window=1, door_lines=(DOOR_A,)), door_room_vote=False)
    b = PlaceGraphBuilder(CLASSES, params)
    b.add((0.0, 0.0, 0.0), np.array([1.0, 0.0]), np.array([1.0, -1.0]))
    again = PlaceGraphBuilder.load(b.save(tmp_path / "g.npz"))
    assert again.params.door_room_vote is False and again.params.door_rooms


def test_the_room_keeps_its_places_own_label_and_the_deep_vote_names_it_only_when_every_place_looks_like_outside():
    doors, fxy = door_array([DOOR_A]), TRIP_XY
    # The frames deep in the room (frames 3 to 5, over 1 m from the door) were mostly taken for a kitchen's.
    labels = ["corridor", "corridor", "office", "kitchen", "kitchen", "office", "corridor", "corridor", "corridor"]
    assoc = TRIP_VERTICES
    rooms = door_rooms(fxy, doors)
    corridor = ("corridor", [0, 1, 5])
    # The place graph made an office place there: it stays an office, the deep frames' vote does not rename it.
    assert vote_door_rooms([corridor, ("office", [2, 3, 4])], doors, assoc, rooms, labels, fxy) == [corridor, ("office", [2, 3, 4])]
    # An entrance place labelled like the corridor outside joins the room's own place, of the room's label.
    assert vote_door_rooms([corridor, ("corridor", [2]), ("office", [3, 4])], doors, assoc, rooms, labels, fxy) == [corridor, ("office", [2, 3, 4])]
    # Two labels of its own: the one of more vertices.
    assert vote_door_rooms([corridor, ("office", [2]), ("laboratory", [3, 4])], doors, assoc, rooms, labels, fxy) == [corridor, ("laboratory", [2, 3, 4])]
    # Every place in the room labelled like the outside: the deep frames' vote names it.
    assert vote_door_rooms([corridor, ("corridor", [2, 3, 4])], doors, assoc, rooms, labels, fxy) == [corridor, ("kitchen", [2, 3, 4])]
