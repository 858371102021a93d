"""The ``door_rooms`` rule: a room the robot entered through a door and left through it keeps a place."""

from __future__ import annotations

import dataclasses

import numpy as np

from mapping.placedoors import door_array, door_rooms, keep_door_rooms
from mapping.placegraph import PlaceGraphBuilder
from mapping.placetypes import EXTRA_RULES, PlaceGraphParams

DOOR_A = ((0.5, 1.0), (1.5, 1.0))  # a room above y = 1, door at x 0.5-1.5
DOOR_B = ((3.5, 1.0), (4.5, 1.0))  # its second door at x 3.5-4.5
DOORS = door_array([DOOR_A, DOOR_B])


def test_a_round_trip_through_one_door_is_a_room_and_through_two_doors_is_not():
    in_out = np.array([[1.0, 0.5], [1.0, 1.5], [1.0, 2.0], [1.0, 1.5], [1.0, 0.5], [2.0, 0.5]])
    rooms, keys = door_rooms(in_out, DOORS)
    assert rooms.tolist() == [-1, 0, 0, 0, -1, -1] and keys == [(0, bool(keys[0][1]))]
    # In by door A, out by door B: the robot is back in the corridor, but the parity of the
    # lines crossed says otherwise; no frame is put in a room.
    through = np.array([[1.0, 0.5], [1.0, 1.5], [2.5, 1.5], [4.0, 1.5], [4.0, 0.5], [2.5, 0.5]])
    assert door_rooms(through, DOORS)[0].tolist() == [-1] * 6
    # Two visits through door A into the same side are one room (and the corridor between
    # them, left and entered again through door A, is the room behind that door seen from the room).
    twice = np.vstack([in_out, in_out[::-1]])
    rooms = door_rooms(twice, DOORS)[0]
    assert set(rooms[twice[:, 1] > 1.0].tolist()) == {0} and 0 not in rooms[twice[:, 1] < 1.0]
    assert door_rooms(in_out, door_array([]))[0].tolist() == [-1] * 6


def test_a_room_whose_vertices_were_merged_into_the_corridor_place_gets_them_back():
    # Vertices 0-3 corridor, 4-5 in the room (recognised once as corridor, once as office);
    # an earlier rule merged the room's vertices into the corridor place.
    frames_xy = np.array([[0.0, 0.5], [1.0, 0.5], [1.0, 1.5], [1.0, 2.0], [1.0, 2.2], [1.0, 1.5], [1.0, 0.5], [2.0, 0.5]])
    assoc = [0, 1, 4, 4, 5, 5, 2, 3]
    labels = ["corridor", "corridor", "corridor", "office", "office", "office", "corridor", "corridor"]
    xy = np.array([[0.0, 0.5], [1.0, 0.5], [1.5, 0.5], [2.0, 0.5], [1.0, 1.7], [1.0, 2.2], [3.0, 0.5]])
    parts = [("corridor", [0, 1, 2, 3, 4, 5])]
    rooms = door_rooms(frames_xy, DOORS)
    out = keep_door_rooms(parts + [("kitchen", [6])], xy, DOORS, assoc, rooms, labels)
    assert out == [("corridor", [0, 1, 2, 3]), ("kitchen", [6]), ("office", [4, 5])]
    # A room that has a place mostly in it already is left alone.
    kept = [("corridor", [0, 1, 2, 3]), ("office", [4, 5])]
    assert keep_door_rooms(kept, xy, DOORS, assoc, rooms, labels) == kept
    # One vertex is too little to be a room (a step through the doorway).
    assert keep_door_rooms(parts, xy, DOORS, [0, 1, 4, 4, 4, 1, 2, 3], rooms, labels) == parts
    # The room was also entered another way: its place has more vertices on the room's own
    # side of the door line (made on that other visit) and is the room's place; left alone.
    inside = np.array([[1.0, 1.7], [1.0, 2.2], [2.0, 2.0], [2.5, 2.0], [3.0, 2.0], [3.5, 2.0], [3.0, 0.5]])
    room_place = [("office", [0, 1, 2, 3, 4, 5])]
    assert keep_door_rooms(room_place, inside, DOORS, [4, 4, 0, 0, 1, 1, 6, 6], rooms, labels) == room_place


def test_a_room_joined_to_the_corridor_through_the_wall_beside_its_door_gets_its_place_back():
    # Along a corridor (y = 0.5), into a room through door A, 2 m along the room beside the
    # corridor (y = 1.6, past the door line's end), back out through door A, on along the
    # corridor.  Every frame looks like a corridor: the MST joins the room's vertices to the
    # corridor's through the wall at x = 2-3 m, which no door line covers.
    path = ([(x, 0.5) for x in np.arange(-3.0, 1.01, 0.5)] + [(1.0, 1.6), (2.0, 1.6), (3.0, 1.6), (3.0, 1.6), (2.0, 1.6), (1.0, 1.6)]
            + [(x, 0.5) for x in np.arange(1.0, 5.01, 0.5)])

    def places(params):
        b = PlaceGraphBuilder(["corridor", "office"], params)
        for x, y in path:
            h = np.zeros(6)
            h[0], h[1 + (int(round(x)) + 3) % 5] = 1.0, 0.6  # the look changes along the way
            b.add((x, y, 0.0), h / np.linalg.norm(h), np.array([1.0, -1.0]))
        b.flush()
        return sorted(sorted({"room" if b.vertices[v].y > 1.0 else "corridor" for v in p.vertices}) for p in b.ang().places)

    on = PlaceGraphParams(window=1, door_lines=(DOOR_A,))
    assert "door_rooms" in on.extras_on
    assert places(on) == [["corridor"], ["room"]]
    off = dataclasses.replace(on, **EXTRA_RULES["door_rooms"])
    assert "door_rooms" not in off.extras_on and PlaceGraphParams(paper_only=True).door_rooms is False
    assert places(off) == [["corridor", "room"]]


def test_a_saved_graph_keeps_the_rule_off(tmp_path):
    params = dataclasses.replace(PlaceGraphParams(window=1, door_lines=(DOOR_A,)), door_rooms=False)
    b = PlaceGraphBuilder(["corridor", "office"], params)
    b.add((0.0, 0.0, 0.0), np.array([1.0, 0.0]), np.array([1.0, -1.0]))
    again = PlaceGraphBuilder.load(b.save(tmp_path / "g.npz"))
    assert again.params.door_rooms is False and again.params.doorway_rejoin
