"""The TM, LSTM, TAM and ANG of paper 001, on synthetic observations of a small plan."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mapping.placegraph import AugmentedNavigationGraph, LstmVertex, PlaceGraphBuilder, PlaceGraphParams, TopologicalMap, place_phrase
from perception.places import PlaceError
from perception.placesynth import room_adjacency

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
    assert 1.0 <= ang.t_ed < 9.0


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
    b.add((5, 0, 0), np.array([0.9, 0.1]), np.array([1.0, -1.0]))
    b.add((9, 0, 0), np.array([0.0, 1.0]), np.array([1.0, -1.0]))
    assert [v.frame for v in b.vertices] == [0, 2]


def test_tam_counts_one_transition_per_frame_pair(built):
    b, _, H, _ = built
    assert b.tam.shape == (len(b.vertices),) * 2
    assert b.tam.sum() == len(H) - 1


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
