"""Paper 001's rules alone (``PlaceGraphParams(paper_only=True)``) and each extra rule by name."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mapping.ang import mst_partition
from mapping.placegraph import AugmentedNavigationGraph, LstmVertex, PlaceGraphBuilder, PlaceGraphParams
from mapping.placetypes import DEFAULT_OFF, EXTRA_RULES

from .conftest import synthetic_observations

CLASSES = ["corridor", "kitchen", "laboratory", "office"]


def test_paper_only_turns_every_extra_rule_off_whatever_the_fields_say():
    p = PlaceGraphParams(paper_only=True, burst_travel=5.0, min_split=9.0, claim_margin=0.5)
    assert p.extras_on == ()
    assert (p.temporal, p.burst_travel, p.absorb_reach, p.interpose, p.min_split, p.novelty_reach, p.assoc_gate, p.claim_margin) == \
        (False, 0.0, 0.0, False, 0.0, math.inf, False, None)
    assert PlaceGraphParams().extras_on == tuple(r for r in EXTRA_RULES if r not in DEFAULT_OFF)


@pytest.mark.parametrize("rule", [r for r in EXTRA_RULES if r not in DEFAULT_OFF])
def test_each_extra_rule_of_the_default_turns_off_alone(rule):
    p = dataclasses.replace(PlaceGraphParams(), **EXTRA_RULES[rule])
    assert rule not in p.extras_on and len(p.extras_on) == len(EXTRA_RULES) - len(DEFAULT_OFF) - 1


@pytest.mark.parametrize("rule", list(DEFAULT_OFF))
def test_each_rule_the_default_leaves_off_turns_on_alone(rule):
    p = dataclasses.replace(PlaceGraphParams(), **DEFAULT_OFF[rule])
    assert rule in p.extras_on and len(p.extras_on) == len(EXTRA_RULES) - len(DEFAULT_OFF) + 1


def test_t_ed_cut_repeats_on_each_part_with_its_own_fence():
    # Three clusters, the last two closer together: one pass at the whole group's fence
    # cuts only the widest gap; the repeated cut (the paper's) then splits the rest.
    xs = [0, 1, 2, 3, 4, 5, 30, 31, 32, 33, 34, 41, 42, 43, 44, 45]
    parts, top = mst_partition(np.c_[np.asarray(xs, float), np.zeros(len(xs))], 1.5)
    assert top == 1.0
    assert parts == [list(range(0, 6)), list(range(6, 11)), list(range(11, 16))]


def test_paper_t_ed_has_no_floor():
    verts = [LstmVertex(i, x, 0.0, "office", i) for i, x in enumerate([0.0, 0.5, 1.0, 1.5, 3.5, 4.0, 4.5])]
    floor = dataclasses.replace(PlaceGraphParams(), **DEFAULT_OFF["ted_floor"])
    kept = AugmentedNavigationGraph.build(verts, np.eye(7), np.zeros((7, 7)), floor)
    cut = AugmentedNavigationGraph.build(verts, np.eye(7), np.zeros((7, 7)), PlaceGraphParams(paper_only=True))
    default = AugmentedNavigationGraph.build(verts, np.eye(7), np.zeros((7, 7)), PlaceGraphParams())
    assert len(kept.places) == 1  # the 2 m gap is under the 2.5 m floor
    assert [p.vertices for p in cut.places] == [(0, 1, 2, 3), (4, 5, 6)]
    assert [p.vertices for p in default.places] == [(0, 1, 2, 3), (4, 5, 6)]  # the default has no floor either


def test_paper_association_takes_the_nearest_histogram_and_counts_every_step():
    # Two vertices; the third frame looks like the first vertex although the robot is
    # 40 m away: the paper's association takes it (no distance gate) and counts the
    # transition (no drive gate).
    b = PlaceGraphBuilder(["corridor", "office"], PlaceGraphParams(window=1, t_lstm=0.5, paper_only=True))
    b.add((0.0, 0.0, 0.0), np.array([1.0, 0.0]), np.array([1.0, -1.0]))
    b.add((3.0, 0.0, 0.0), np.array([0.0, 1.0]), np.array([-1.0, 1.0]))
    b.add((43.0, 0.0, 0.0), np.array([0.9, 0.1]), np.array([-1.0, 1.0]))
    b.flush()
    assert b.associations == [0, 1, 0]
    assert b.tam[0, 1] == 1.0 and b.tam[1, 0] == 1.0 and b.tam.sum() == 2.0


def test_paper_only_and_default_both_build_on_the_small_plan(plan, tour):
    H, M = synthetic_observations(plan, tour, CLASSES, flip=0.05)
    names = {}
    for label, params in (("default", PlaceGraphParams(t_lstm=0.03)), ("paper", PlaceGraphParams(t_lstm=0.03, paper_only=True))):
        b = PlaceGraphBuilder(CLASSES, params)
        b.add_many(tour.poses, H, M)
        b.flush()
        names[label] = [p.name for p in b.ang().places]
    assert {"office1", "office2", "corridor1", "kitchen1", "laboratory1"} <= set(names["default"])
    assert names["paper"] and all(n.rstrip("0123456789") in CLASSES for n in names["paper"])


def test_saved_paper_only_graph_loads_paper_only(tmp_path):
    b = PlaceGraphBuilder(["corridor", "office"], PlaceGraphParams(window=1, paper_only=True))
    b.add((0.0, 0.0, 0.0), np.array([1.0, 0.0]), np.array([1.0, -1.0]))
    b.flush()
    again = PlaceGraphBuilder.load(b.save(tmp_path / "g.npz"))
    assert again.params.extras_on == () and again.params.paper_only
