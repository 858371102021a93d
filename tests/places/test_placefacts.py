"""Places into the world KB: place/2, place_vertex/3, place_transition/3, label/2, position/2."""

from __future__ import annotations

import numpy as np

from kb.terms import Var, term
from mapping.placefacts import place_facts, store_places
from mapping.placegraph import AugmentedNavigationGraph, LstmVertex, PlaceGraphParams


def _ang():
    verts = [LstmVertex(0, 0.0, 0.0, "corridor", 0), LstmVertex(1, 8.0, 0.0, "office", 5), LstmVertex(2, 1.0, 0.0, "corridor", 9), LstmVertex(3, -8.0, 0.0, "office", 12)]
    tam = np.array([[5, 1, 1, 1], [1, 5, 0, 0], [1, 0, 5, 0], [1, 0, 0, 5]], float)
    return AugmentedNavigationGraph.build(verts, np.eye(4), tam, PlaceGraphParams())


def test_facts_name_each_place_with_its_label_and_words():
    facts = place_facts(_ang())
    assert term("place", "office2", "office") in facts
    assert term("label", "office2", "office 2") in facts
    assert term("place_vertex", "office2", 3, term("pose", -8.0, 0.0, 0.0)) in facts


def test_store_places_lets_position_answer_with_the_first_vertex(world):
    store_places(world, _ang())
    ans = world.query_one(term("position", "corridor1", Var("P")))
    assert ans["P"] == term("pose", 0.0, 0.0, 0.0)
    assert world.query_one(term("place_transition", "corridor1", "office1", Var("E")))["E"] > 0


def test_storing_again_replaces_the_old_places_and_their_labels(world):
    store_places(world, _ang())
    world.assert_(term("label", "desk7", "desk"))
    verts = [LstmVertex(0, 0.0, 0.0, "kitchen", 0)]
    store_places(world, AugmentedNavigationGraph.build(verts, np.eye(1), np.zeros((1, 1)), PlaceGraphParams()))
    assert [a["P"] for a in world.query(term("place", Var("P"), Var("L")))] == ["kitchen1"]
    assert not world.ask(term("label", "office1", Var("W")))
    assert world.ask(term("label", "desk7", "desk"))


def test_a_category_the_world_already_names_is_not_given_to_the_place(world):
    world.assert_(term("area", "office"))
    store_places(world, _ang())
    assert world.ask(term("label", "corridor1", "corridor"))
    assert not world.ask(term("label", "office1", "office"))
    assert world.ask(term("label", "office1", "office 1"))


def test_places_are_put_in_the_area_of_the_cells_holding_their_vertices(world):
    world.assert_(term("cell", "c1", term("box", 6.0, -1.0, 10.0, 1.0), "phdRoom", [], term("doors", "false", "false", "false", "false")))
    store_places(world, _ang())
    assert world.query_one(term("in_area", "office1", Var("A")))["A"] == "phdRoom"
    assert not world.ask(term("in_area", "office2", Var("_")))
