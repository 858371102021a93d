"""The TM, LSTM, TAM and ANG of paper 001, on synthetic observations of a small plan."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mapping.placegraph import AugmentedNavigationGraph, LstmVertex, PlaceGraphBuilder, PlaceGraphParams, TopologicalMap, place_phrase
from perception.places import PlaceError
from sim.placesynth import room_adjacency

from .conftest import synthetic_observations

CLASSES = ["corridor", "kitchen", "laboratory", "office"]
PARAMS = PlaceGraphParams(t_lstm=0.03)


@pytest.fixture(scope="module")
def built(plan, tour):
    H, M = synthetic_observations(plan, tour, CLASSES, flip=0.05)
    b = PlaceGraphBuilder(CLASSES, PARAMS)
    b.add_many(tour.poses, H, M)
    b.flush()
    return b, b.ang(), H, M


def _rooms_of(plan, b, place):
    return {plan.room_at(b.vertices[v].x, b.vertices[v].y) for v in place.vertices}


def test_topological_map_vertices_are_more_than_t_delta_apart_and_cover_the_path(tour):
    tm = TopologicalMap(1.0)
    for x, y, _ in tour.poses:
        tm.update(x, y, "corridor")
    xy = np.asarray(tm.poses)
    d = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1]) + np.eye(len(xy)) * 9
    assert d.min() > 1.0
    cover = np.hypot(tour.poses[:, None, 0] - xy[None, :, 0], tour.poses[:, None, 1] - xy[None, :, 1]).min(axis=1)
    assert cover.max() <= 1.0 + 1e-9
    assert tm.edges == [(i - 1, i) for i in range(1, len(xy))]


def test_each_true_room_becomes_exactly_one_place(plan, built):
    b, ang, _, _ = built
    owners = [_rooms_of(plan, b, p) for p in ang.places]
    assert all(len(o) == 1 for o in owners)
    assert sorted(next(iter(o)) for o in owners) == plan.room_ids


def test_two_offices_are_split_into_office1_and_office2(plan, built):
    b, ang, _, _ = built
    offices = [p for p in ang.places if p.label == "office"]
    assert [p.name for p in offices] == ["office1", "office2"]
    assert _rooms_of(plan, b, offices[0]) != _rooms_of(plan, b, offices[1])


def test_ang_has_no_edge_between_places_not_physically_adjacent(plan, built):
    b, ang, _, _ = built
    adjacent = room_adjacency(plan)
    room = {p.name: next(iter(_rooms_of(plan, b, p))) for p in ang.places}
    for a, c in ang.transitions:
        assert frozenset((room[a], room[c])) in adjacent, (a, c)
    assert len({frozenset(k) for k in ang.transitions}) == len(adjacent)


def test_edge_weights_follow_eq4():
    verts = [LstmVertex(0, 0, 0, "corridor", 0), LstmVertex(1, 1, 0, "corridor", 1), LstmVertex(2, 5, 0, "office", 2)]
    tam = np.array([[4.0, 1.0, 2.0], [1.0, 3.0, 0.0], [1.0, 0.0, 8.0]])
    ang = AugmentedNavigationGraph.build(verts, np.eye(3), tam, PlaceGraphParams())
    assert ang.transitions == {("corridor1", "office1"): pytest.approx(2 / 20), ("office1", "corridor1"): pytest.approx(1 / 20)}


def test_zero_weight_edges_are_dropped():
    verts = [LstmVertex(0, 0, 0, "corridor", 0), LstmVertex(1, 9, 0, "office", 1), LstmVertex(2, 20, 0, "kitchen", 2)]
    tam = np.array([[5.0, 1.0, 0.0], [1.0, 5.0, 1.0], [0.0, 1.0, 5.0]])
    ang = AugmentedNavigationGraph.build(verts, np.eye(3), tam, PlaceGraphParams())
    assert ("corridor1", "kitchen1") not in ang.transitions and ("kitchen1", "corridor1") not in ang.transitions
    assert not ang.graph.has_edge("corridor1", "kitchen1")


def test_mst_split_cuts_only_edges_above_the_adaptive_threshold():
    xs = [0.0, 1.0, 2.0, 3.0, 12.0, 13.0, 14.0]
    verts = [LstmVertex(i, x, 0.0, "office", i) for i, x in enumerate(xs)]
    ang = AugmentedNavigationGraph.build(verts, np.eye(7), np.zeros((7, 7)), PlaceGraphParams(min_split=0.5))
    assert [p.vertices for p in ang.places] == [(0, 1, 2, 3), (4, 5, 6)]
    assert 1.0 <= ang.t_ed["office"] < 9.0


def test_window_vote_keeps_a_single_mislabelled_frame_out_of_the_lstm():
    b = PlaceGraphBuilder(["corridor", "office"], PlaceGraphParams(window=5, t_lstm=0.1))
    for t in range(11):
        h = np.zeros(4)
        h[0 if t != 5 else 3] = 1.0
        m = np.array([1.0, -1.0]) if t != 5 else np.array([-1.0, 1.0])
        b.add((0.1 * t, 0.0, 0.0), h, m)
    b.flush()
    assert [v.label for v in b.vertices] == ["corridor"]


def test_frame_close_to_a_stored_histogram_adds_no_vertex():
    b = PlaceGraphBuilder(["corridor", "office"], PlaceGraphParams(window=1, t_lstm=0.5))
    b.add((0, 0, 0), np.array([1.0, 0.0]), np.array([1.0, -1.0]))
    b.add((1.5, 0, 0), np.array([0.9, 0.1]), np.array([1.0, -1.0]))
    b.add((2, 0, 0), np.array([0.0, 1.0]), np.array([1.0, -1.0]))
    assert [v.frame for v in b.vertices] == [0, 2]


def test_a_look_alike_vertex_beyond_novelty_reach_does_not_stop_a_new_vertex():
    # A kitchen frame that looks like an office vertex 20 m away is still new where the robot is:
    # the far vertex does not describe this area (office_a: the kitchen got no vertex of its own).
    b = PlaceGraphBuilder(["kitchen", "office"], PlaceGraphParams(window=1, t_lstm=0.5))
    b.add((0, 0, 0), np.array([1.0, 0.0]), np.array([-1.0, 1.0]))
    b.add((20, 0, 0), np.array([0.9, 0.1]), np.array([1.0, -1.0]))
    assert [(v.frame, v.label) for v in b.vertices] == [(0, "office"), (1, "kitchen")]
    paper = PlaceGraphBuilder(["kitchen", "office"], PlaceGraphParams(window=1, t_lstm=0.5, novelty_reach=math.inf))
    paper.add((0, 0, 0), np.array([1.0, 0.0]), np.array([-1.0, 1.0]))
    paper.add((20, 0, 0), np.array([0.9, 0.1]), np.array([1.0, -1.0]))
    assert [v.frame for v in paper.vertices] == [0]


def test_a_frame_no_svm_claims_makes_no_vertex():
    # Every one-vs-all margin negative: the largest picks a label, but no SVM accepts the frame.
    b = PlaceGraphBuilder(["kitchen", "office"], PlaceGraphParams(window=1, t_lstm=0.5))
    b.add((0, 0, 0), np.array([1.0, 0.0]), np.array([-1.0, 1.0]))
    b.add((0.5, 0, 0), np.array([0.0, 1.0]), np.array([-0.2, -0.6]))
    assert [v.label for v in b.vertices] == ["office"]
    loose = PlaceGraphBuilder(["kitchen", "office"], PlaceGraphParams(window=1, t_lstm=0.5, claim_margin=None))
    loose.add((0, 0, 0), np.array([1.0, 0.0]), np.array([-1.0, 1.0]))
    loose.add((0.5, 0, 0), np.array([0.0, 1.0]), np.array([-0.2, -0.6]))
    assert [v.label for v in loose.vertices] == ["office", "kitchen"]


def test_tam_counts_one_transition_per_associated_frame_after_a_short_drive(built):
    b, _, H, _ = built
    assert b.tam.shape == (len(b.vertices),) * 2
    a = np.asarray(b.associations)
    assert len(a) == len(H) == len(b.odometer)
    at = np.flatnonzero(a >= 0)
    driven = np.diff(np.asarray(b.odometer)[at])
    assert b.tam.sum() == np.sum(driven <= PARAMS.assoc_radius + PARAMS.t_delta)


def _feed(b, frames):
    for pose, hist, label in frames:
        h = np.zeros(4)
        h[hist] = 1.0
        m = -np.ones(len(b.classes))
        m[b.classes.index(label)] = 1.0
        b.add(pose, h, m)
    b.flush()


def test_a_misrecognised_frame_does_not_jump_to_a_vertex_behind_a_wall():
    # A kitchen vertex 2 m away (behind a wall); then corridor frames that look like the kitchen
    # but vote office, a label with no vertex near: they stay with the corridor vertex.
    b = PlaceGraphBuilder(["corridor", "kitchen", "office"], PlaceGraphParams(window=1, t_lstm=0.5))
    _feed(b, [((0.0, 2.0, 0.0), 1, "kitchen"), ((0.0, 0.0, 0.0), 0, "corridor"), ((0.1, 0.0, 0.0), 1, "office"), ((0.2, 0.0, 0.0), 1, "office")])
    assert [v.label for v in b.vertices] == ["kitchen", "corridor"]
    assert b.associations[2:] == [1, 1]
    assert b.tam[1, 0] == 0


def test_a_frame_of_a_label_with_no_vertex_near_stays_at_the_last_vertex():
    # Frames 1-2 vote office but look like the corridor vertex (not new): the robot is still there.
    b = PlaceGraphBuilder(["corridor", "office"], PlaceGraphParams(window=1, t_lstm=0.5))
    _feed(b, [((0.0, 0.0, 0.0), 0, "corridor"), ((0.5, 0.0, 0.0), 0, "office"), ((1.0, 0.0, 0.0), 0, "office"), ((1.5, 0.0, 0.0), 2, "office")])
    assert b.associations == [0, 0, 0, 1]
    assert b.tam[0, 0] == 2 and b.tam[0, 1] == 1


def test_no_transition_across_a_gap_in_the_trajectory():
    b = PlaceGraphBuilder(["corridor", "office"], PlaceGraphParams(window=1, t_lstm=0.5))
    _feed(b, [((0.0, 0.0, 0.0), 0, "corridor"), ((20.0, 0.0, 0.0), 1, "office")])
    assert b.tam.sum() == 0


def test_a_patch_of_misrecognised_frames_inside_a_place_is_absorbed_by_it():
    verts = [LstmVertex(0, 0.0, 0.0, "laboratory", 0), LstmVertex(1, 1.0, 0.0, "laboratory", 1), LstmVertex(2, 1.5, 0.4, "corridor", 2),
             LstmVertex(3, 2.0, 0.0, "laboratory", 3), LstmVertex(4, 3.0, 0.0, "laboratory", 4)]
    tam = np.zeros((5, 5))
    for a, c in [(0, 1), (1, 2), (2, 3), (3, 4)]:
        tam[a, c] = 1.0
    ang = AugmentedNavigationGraph.build(verts, np.eye(5), tam, PlaceGraphParams())
    assert [(p.name, p.vertices) for p in ang.places] == [("laboratory1", (0, 1, 2, 3, 4))]
    kept = AugmentedNavigationGraph.build(verts, np.eye(5), tam, PlaceGraphParams(absorb_reach=0))
    assert "corridor1" in [p.name for p in kept.places]


def test_a_small_room_beyond_the_reach_of_its_neighbour_stays_a_place():
    verts = [LstmVertex(0, 0.0, 0.0, "corridor", 0), LstmVertex(1, 1.0, 0.0, "corridor", 1), LstmVertex(2, 1.0, 2.0, "kitchen", 2)]
    tam = np.array([[1.0, 1.0, 0.0], [0.0, 1.0, 1.0], [0.0, 1.0, 3.0]])
    ang = AugmentedNavigationGraph.build(verts, np.eye(3), tam, PlaceGraphParams())
    assert [p.name for p in ang.places] == ["corridor1", "kitchen1"]


def test_route_accepts_a_label_that_only_one_place_has(built):
    _, ang, _, _ = built
    assert ang.route("office1", "kitchen").places[-1] == "kitchen1"


def test_route_to_a_label_several_places_share_asks_which(built):
    _, ang, _, _ = built
    with pytest.raises(PlaceError, match="'office' is ambiguous: say which of office1, office2"):
        ang.route("kitchen1", "office")


def test_ang_can_be_recalled_midway(plan, tour):
    H, M = synthetic_observations(plan, tour, CLASSES, flip=0.05)
    b = PlaceGraphBuilder(CLASSES, PARAMS)
    half = len(H) // 3
    b.add_many(tour.poses[:half], H[:half], M[:half])
    early = b.ang()
    b.add_many(tour.poses[half:], H[half:], M[half:])
    b.flush()
    seen = [v for p in early.places for v in p.vertices]
    assert seen and all(b.vertices[v].frame < half for v in seen)
    assert len(seen) < sum(len(p.vertices) for p in b.ang().places)


def test_route_passes_through_the_corridor(built):
    _, ang, _, _ = built
    r = ang.route("office1", "office2")
    assert r.places == ("office1", "corridor1", "office2")
    assert r.vertices[0] in ang.place("office1").vertices
    assert r.vertices[-1] == ang.place("office2").vertices[0]
    assert r.length == pytest.approx(sum(math.dist(p, q) for p, q in zip(r.poses, r.poses[1:])))


def test_route_to_unknown_place_names_the_known_ones(built):
    _, ang, _, _ = built
    with pytest.raises(PlaceError, match="unknown place 'attic1'.*office1"):
        ang.route("office1", "attic1")


def test_route_accepts_place_words(built):
    _, ang, _, _ = built
    assert ang.route("office 1", "kitchen 1").places[-1] == "kitchen1"


def test_localise_picks_the_right_office(plan, built):
    b, ang, H, M = built
    for p in (ang.place("office1"), ang.place("office2")):
        frame = b.vertices[p.vertices[len(p.vertices) // 2]].frame
        assert ang.localise(H[frame], M[frame], CLASSES).name == p.name


def test_saved_graph_loads_to_the_same_ang(built, tmp_path):
    b, ang, _, _ = built
    again = PlaceGraphBuilder.load(b.save(tmp_path / "g.npz")).ang()
    assert [p.vertices for p in again.places] == [p.vertices for p in ang.places]
    assert again.transitions == pytest.approx(ang.transitions)


def test_wrong_number_of_margins_is_refused():
    b = PlaceGraphBuilder(["corridor", "office"])
    with pytest.raises(PlaceError, match="3 margins for 2 classes"):
        b.add((0, 0, 0), np.ones(4), np.ones(3))


def test_even_window_is_refused():
    with pytest.raises(PlaceError, match="odd"):
        PlaceGraphParams(window=4)


def test_place_phrase_splits_camel_case_and_number():
    assert place_phrase("meetingRoom12") == "meeting room 12"


# ---------------------------------------------------------------------- spatial and temporal coherence


def _chain_tam(n, chain):
    tam = np.zeros((n, n))
    for a, c in zip(chain, chain[1:]):
        tam[a, c] += 1.0
    return tam


def _across_a_corridor():
    """Office A below a corridor, office B above it; A's and B's nearest vertices 2.2 m apart."""
    verts = [LstmVertex(0, 4.0, 2.0, "office", 0), LstmVertex(1, 4.7, 4.8, "office", 1), LstmVertex(2, 3.0, 3.5, "office", 2),
             LstmVertex(3, 5.0, 6.0, "corridor", 3), LstmVertex(4, 7.0, 6.0, "corridor", 4), LstmVertex(5, 3.0, 6.0, "corridor", 5),
             LstmVertex(6, 5.5, 7.0, "office", 6), LstmVertex(7, 5.0, 9.0, "office", 7), LstmVertex(8, 6.5, 9.5, "office", 8)]
    tam = _chain_tam(9, [0, 2, 1, 3, 4, 5, 3, 6, 7, 8, 6, 3])  # A -> corridor -> B -> corridor
    return verts, tam


def test_same_label_rooms_the_robot_only_went_between_through_a_corridor_are_two_places():
    verts, tam = _across_a_corridor()
    ang = AugmentedNavigationGraph.build(verts, np.eye(9), tam, PlaceGraphParams())
    assert [(p.name, p.vertices) for p in ang.places if p.label == "office"] == [("office1", (0, 1, 2)), ("office2", (6, 7, 8))]


def test_the_mst_cut_alone_merges_same_label_rooms_closer_than_min_split():
    verts, tam = _across_a_corridor()
    ang = AugmentedNavigationGraph.build(verts, np.eye(9), tam, PlaceGraphParams(temporal=False))
    assert [p.vertices for p in ang.places if p.label == "office"] == [(0, 1, 2, 6, 7, 8)]


def test_a_room_revisited_from_another_door_stays_one_place():
    # Two visits to one printer area, each through a different neighbour, never linked in time;
    # nothing lies between the two visits' vertices.
    verts = [LstmVertex(0, 0.0, 0.0, "corridor", 0), LstmVertex(1, 0.0, 1.5, "printerArea", 1), LstmVertex(2, 1.0, 2.0, "printerArea", 2),
             LstmVertex(3, 3.0, 2.0, "laboratory", 3), LstmVertex(4, 2.0, 2.2, "printerArea", 4), LstmVertex(5, 1.5, 3.0, "printerArea", 5)]
    tam = _chain_tam(6, [0, 1, 2, 1, 0, 3, 4, 5, 4, 3])
    ang = AugmentedNavigationGraph.build(verts, np.eye(6), tam, PlaceGraphParams())
    assert [p.vertices for p in ang.places if p.label == "printerArea"] == [(1, 2, 4, 5)]


def test_vertices_of_one_run_of_frames_of_their_label_stay_one_place_beyond_t_ed():
    # A long office: the robot walks 5 m between its two vertices, every frame voted office,
    # the middle ones at no vertex.
    verts = [LstmVertex(0, 0.0, -1.5, "corridor", 0), LstmVertex(1, 0.0, 1.0, "office", 1), LstmVertex(2, 0.0, 6.0, "office", 10)]
    assoc = [0, 1, 1, -1, -1, -1, -1, -1, -1, 2, 2]
    frame_labels = ["corridor"] + ["office"] * 10
    tam = _chain_tam(3, [0, 1])
    # (A group of two vertices has no distribution of its own: the 2.5 m floor of ted_floor cuts it.)
    apart = AugmentedNavigationGraph.build(verts, np.eye(3), tam, PlaceGraphParams(min_split=2.5))
    assert [p.name for p in apart.places] == ["corridor1", "office1", "office2"]
    ang = AugmentedNavigationGraph.build(verts, np.eye(3), tam, PlaceGraphParams(min_split=2.5), assoc, list(range(11)), frame_labels)
    assert [(p.name, p.vertices) for p in ang.places] == [("corridor1", (0,)), ("office1", (1, 2))]


def _passing(burst_metres):
    """Laboratory, then a corridor-looking stretch of ``burst_metres``, then a meeting room."""
    verts = [LstmVertex(0, 0.0, 0.0, "laboratory", 0), LstmVertex(1, 1.0, 0.0, "laboratory", 1),
             LstmVertex(2, 1.8, 0.0, "corridor", 2), LstmVertex(3, 2.6, 0.0, "corridor", 3),
             LstmVertex(4, 3.6, 0.0, "meetingRoom", 4), LstmVertex(5, 4.6, 0.0, "meetingRoom", 5)]
    assoc = [0, 0, 1, 1, 2, 3, 4, 4, 5, 5]
    odo = [0.0, 0.5, 1.0, 1.5, 2.0, 2.0 + burst_metres, 3.0 + burst_metres, 3.5 + burst_metres, 4.0 + burst_metres, 4.5 + burst_metres]
    labels = [verts[v].label for v in assoc]
    tam = _chain_tam(6, assoc)
    return verts, tam, assoc, odo, labels


def test_a_burst_crossed_in_passing_joins_the_places_before_and_after_it():
    verts, tam, assoc, odo, labels = _passing(0.8)
    ang = AugmentedNavigationGraph.build(verts, np.eye(6), tam, PlaceGraphParams(burst_travel=3.0), assoc, odo, labels)
    assert [(p.name, p.vertices) for p in ang.places] == [("laboratory1", (0, 1, 2)), ("meetingRoom1", (3, 4, 5))]
    assert ang.transitions.keys() == {("laboratory1", "meetingRoom1")}
    # burst_merging is off by default (issue 16): the burst stays a place of its own.
    kept = AugmentedNavigationGraph.build(verts, np.eye(6), tam, PlaceGraphParams(), assoc, odo, labels)
    assert [p.name for p in kept.places] == ["laboratory1", "corridor1", "meetingRoom1"]


def test_a_place_crossed_over_burst_travel_stays_a_place():
    verts, tam, assoc, odo, labels = _passing(3.5)
    ang = AugmentedNavigationGraph.build(verts, np.eye(6), tam, PlaceGraphParams(burst_travel=3.0), assoc, odo, labels)
    assert [p.name for p in ang.places] == ["laboratory1", "corridor1", "meetingRoom1"]


def test_a_short_dead_end_room_entered_and_left_through_one_place_stays_a_place():
    verts = [LstmVertex(0, 0.0, 0.0, "corridor", 0), LstmVertex(1, 0.0, 2.0, "office", 1), LstmVertex(2, 3.0, 0.0, "corridor", 2)]
    assoc = [0, 0, 1, 1, 1, 0, 2]
    odo = [0.0, 0.5, 1.0, 1.3, 1.6, 2.5, 5.0]
    ang = AugmentedNavigationGraph.build(verts, np.eye(3), _chain_tam(3, assoc), PlaceGraphParams(burst_travel=3.0), assoc, odo, [verts[v].label for v in assoc])
    assert [p.name for p in ang.places] == ["corridor1", "office1"]


def test_a_label_with_only_a_plurality_of_the_window_makes_no_vertex():
    # Window of 9 around each office frame: 4 office, 3 corridor, 2 kitchen: the most, not a majority.
    b = PlaceGraphBuilder(["corridor", "kitchen", "office"], PlaceGraphParams(window=9, t_lstm=0.1))
    seq = ["corridor"] * 6 + ["kitchen", "office", "office", "office", "office", "kitchen"] + ["corridor"] * 6
    for t, lab in enumerate(seq):
        h = np.zeros(3)
        h[["corridor", "kitchen", "office"].index(lab)] = 1.0
        m = -np.ones(3)
        m[["corridor", "kitchen", "office"].index(lab)] = 1.0
        b.add((0.1 * t, 0.0, 0.0), h, m)
    b.flush()
    assert "office" not in [v.label for v in b.vertices]


def test_a_frame_entering_a_room_does_not_jump_to_a_same_label_vertex_across_the_corridor():
    # An office vertex at y = 0; the corridor at y = 1.2; then frames at y = 2.3 (the other office's
    # door, 2.3 m from the first office's vertex) that vote office and look like the first office.
    b = PlaceGraphBuilder(["corridor", "office"], PlaceGraphParams(window=1, t_lstm=0.5))
    _feed(b, [((0.0, 0.0, 0.0), 1, "office"), ((0.0, 1.2, 0.0), 0, "corridor"), ((0.0, 2.3, 0.0), 1, "office"), ((0.0, 2.4, 0.0), 1, "office")])
    assert [v.label for v in b.vertices] == ["office", "corridor"]
    assert b.associations == [0, 1, 1, 1]
    assert b.tam[1, 0] == 0


def test_a_transition_is_counted_across_frames_at_no_vertex_after_a_short_drive():
    # A corridor vertex, 2.6 m of frames that vote office with no office vertex near, then an office vertex.
    # (novelty_reach = inf: the office-voted frame 2.6 m on looks like the corridor vertex and is no vertex.)
    b = PlaceGraphBuilder(["corridor", "office"], PlaceGraphParams(window=1, t_lstm=0.5, novelty_reach=math.inf))
    _feed(b, [((0.0, 0.0, 0.0), 0, "corridor"), ((2.6, 0.0, 0.0), 0, "office"), ((3.0, 0.0, 0.0), 2, "office")])
    assert b.associations == [0, -1, 1]
    assert b.tam[0, 1] == 1


def test_a_dead_end_room_is_not_absorbed_by_misrecognised_vertices_at_its_door():
    # office_a seed 2: kitchen vertices, then office vertices deep in a small office, then
    # kitchen-voted frames leaving it (facing the door) that make kitchen vertices inside the office,
    # within T_delta of the office's vertices.  The robot drove 1.5 m with office-voted frames beyond
    # them: the office is a room, not a patch.
    verts = [LstmVertex(0, 0.0, 0.0, "kitchen", 0), LstmVertex(1, 2.0, 0.0, "office", 3), LstmVertex(2, 2.3, 0.5, "office", 5),
             LstmVertex(3, 1.5, 0.3, "kitchen", 9)]
    assoc = [0, 0, 0, 1, 1, 2, 2, 2, 2, 3, 3, 0]
    frame_xy = [(0.0, 0.0), (0.5, 0.0), (1.0, 0.0), (2.0, 0.0), (2.6, 0.0), (3.0, 0.5), (3.2, 0.8), (2.6, 0.6), (2.1, 0.5), (1.5, 0.3), (1.0, 0.2), (0.3, 0.0)]
    labels = [verts[v].label for v in assoc]
    odo = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(np.asarray(frame_xy), axis=0).T))])
    tam = _chain_tam(4, assoc)
    ang = AugmentedNavigationGraph.build(verts, np.eye(4), tam, PlaceGraphParams(), assoc, odo, labels, frame_xy)
    assert [(p.name, p.vertices) for p in ang.places] == [("kitchen1", (0, 3)), ("office1", (1, 2))]
    # Without the frames' poses only the vertices count, and the office lies within T_delta of vertex 3.
    merged = AugmentedNavigationGraph.build(verts, np.eye(4), tam, PlaceGraphParams(), assoc, odo, labels)
    assert [p.name for p in merged.places] == ["kitchen1"]


def test_no_interposition_split_below_the_topological_map_resolution():
    # Two bathroom vertices 0.2 m apart at a door, visited at different times, with a corridor
    # vertex between them: nothing can lie between two points closer than T_delta.
    verts = [LstmVertex(0, 0.0, 0.0, "bathroom", 0), LstmVertex(1, -1.0, 0.5, "bathroom", 1), LstmVertex(2, 0.1, -0.1, "corridor", 2),
             LstmVertex(3, 0.2, 0.0, "bathroom", 3)]
    tam = np.zeros((4, 4))
    tam[0, 1] = tam[1, 2] = tam[2, 3] = 1.0
    ang = AugmentedNavigationGraph.build(verts, np.eye(4), tam, PlaceGraphParams(absorb_reach=0))
    assert [(p.name, p.vertices) for p in ang.places] == [("bathroom1", (0, 1, 3)), ("corridor1", (2,))]
    split = AugmentedNavigationGraph.build(verts, np.eye(4), tam, PlaceGraphParams(absorb_reach=0, interpose_min=0))
    assert len([p for p in split.places if p.label == "bathroom"]) == 2


def test_absorption_never_merges_two_places_of_one_label():
    # Two laboratory parts 0.8 m apart (the MST cut splits the gap) with a transition between them:
    # side by side they may be two rooms with a door between, so absorption leaves them to the MST cut.
    xs = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 1.3]
    verts = [LstmVertex(i, x, 0.0, "laboratory", i) for i, x in enumerate(xs)]
    tam = _chain_tam(7, list(range(7)))
    params = PlaceGraphParams(temporal=False)
    kept = AugmentedNavigationGraph.build(verts, np.eye(7), tam, params)
    assert [p.vertices for p in kept.places] == [(0, 1, 2, 3, 4, 5), (6,)]
    merged = AugmentedNavigationGraph.build(verts, np.eye(7), tam, PlaceGraphParams(temporal=False, absorb_same_label=True))
    assert [p.vertices for p in merged.places] == [tuple(range(7))]


def test_own_margin_applies_only_where_the_lstm_already_has_a_vertex_near():
    # A frame every SVM doubts (all margins negative), endorsed by the window, 5 m from any vertex: the
    # LSTM has nothing there, so it makes a vertex; 0.5 m from that vertex the same kind of frame does not.
    def build(**kw):
        b = PlaceGraphBuilder(["corridor", "office"], PlaceGraphParams(window=1, t_lstm=0.5, **kw))
        b.add((0.0, 0.0, 0.0), np.array([1.0, 0.0]), np.array([1.0, -1.0]))
        b.add((5.0, 0.0, 0.0), np.array([0.0, 1.0]), np.array([-0.2, -0.5]))
        b.add((5.5, 0.0, 0.0), np.array([0.5, 0.5]), np.array([-0.3, -0.6]))
        b.flush()
        return [(v.x, v.label) for v in b.vertices]

    assert build() == [(0.0, "corridor"), (5.0, "corridor")]
    assert build(claim_where_covered=False) == [(0.0, "corridor")]
    assert build(claim_margin=None) == [(0.0, "corridor"), (5.0, "corridor"), (5.5, "corridor")]
