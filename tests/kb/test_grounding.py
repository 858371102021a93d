"""Grounding frames in a real world KB: exact, normalised, relative, ambiguous, unknown, learnt."""

from __future__ import annotations

import pytest

from grammars.frames import Frame, FrameName
from grammars.parser import parse
from kb.grounding import Action, ground, normalise_phrase
from kb.store import WorldKB
from kb.terms import Compound, Var, term


@pytest.fixture
def kb(tmp_path):
    kb = WorldKB.open(tmp_path / "w", create=True)
    facts = [
        ("area", "phdRoom"), ("label", "phdRoom", "phd room"),
        ("topo_node", "n1", "dynamic", term("pose", 3.2, 4.1, 0.0), "phdRoom"),
        ("area", "corridor"), ("label", "corridor", "corridor"),
        ("topo_node", "n2", "dynamic", term("pose", 5.0, 5.0, 0.0), "corridor"),
        ("area", "office"), ("label", "office", "office"),
        ("topo_node", "n3", "dynamic", term("pose", 1.0, 1.0, 0.0), "office"),
        ("object", "window1", term("pose", 5.5, 5.5, 0.0), []), ("instance_of", "window1", "Window"),
        ("in_area", "window1", "corridor"),
        ("object", "window2", term("pose", 1.5, 1.5, 0.0), []), ("instance_of", "window2", "Window"),
        ("in_area", "window2", "office"),
        ("subclass_of", "Window", "Object"), ("subclass_of", "Printer", "Object"),
        ("subclass_of", "EmergencyDoor", "Door"),
        ("class_property", "Printer", "typicalLocation", "Office"),
    ]
    for f in facts:
        kb.assert_(term(*f))
    yield kb
    kb.close()


def g(kb, text):
    return ground(kb, parse(text)[0])


def facts(kb):
    return sorted(str(a) for a in kb.query(term("label", Var("S"), Var("P"))))


def test_exact_label_grounds_to_position_goal(kb):
    r = g(kb, "go to the phd room")
    assert r.action is Action.GO_TO and r.grounded
    assert r.goal == Compound("position", ("phdRoom", Var("Pose")))
    assert r.referents[0].pose == Compound("pose", (3.2, 4.1, 0.0))


@pytest.mark.parametrize("text", ["go to the PhD room", "go to the phd rooms", "go to phdRoom"])
def test_normalised_spellings_ground(kb, text):
    assert g(kb, text).referents[0].symbol == "phdRoom"


@pytest.mark.parametrize("text, want", [("go to the corridor window", "window1"), ("go to the office window", "window2")])
def test_an_area_name_before_a_thing_names_the_one_in_that_area(kb, text, want):
    """"the corridor window" is no label: the window located_in the corridor."""
    r = g(kb, text)
    assert r.grounded and r.referents[0].symbol == want


def test_an_area_name_before_a_thing_it_does_not_hold_asks_back(kb):
    r = g(kb, "go to the phd room window")
    assert not r.grounded and r.question


def test_a_label_of_the_world_wins_over_an_everyday_synonym(kb):
    """"loo" is a synonym of "toilet", but a world that calls its office "the loo" means the office."""
    kb.assert_(term("object", "toilet1", term("pose", 1.2, 1.2, 0.0), []))
    kb.assert_(term("instance_of", "toilet1", "Toilet"))
    kb.assert_(term("label", "toilet1", "toilet"))
    assert g(kb, "go to the loo").referents[0].symbol == "toilet1"
    kb.assert_(term("label", "office", "the loo"))
    assert g(kb, "go to the loo").referents[0].symbol == "office"


def test_relative_phrase_resolves_with_located_in(kb):
    r = g(kb, "check whether the window in the corridor is open")
    assert r.action is Action.INSPECT and r.referents[0].symbol == "window1"


def test_two_candidates_ask_naming_their_areas(kb):
    r = g(kb, "go to the window")
    assert not r.grounded and set(r.candidates) == {"window1", "window2"}
    assert "corridor" in r.question and "office" in r.question


def test_misspelt_name_offers_nearest_label(kb):
    r = g(kb, "go to the phb room")
    assert r.question == "Do you mean the phd room?" and r.candidates == ("phdRoom",)


def test_unknown_referent_asks_with_domain_hint_and_no_guess(kb):
    r = g(kb, "go to the printer")
    assert not r.grounded and r.candidates == ()
    assert "printers are usually in an office" in r.question


def test_unknown_referent_without_hint_asks_where(kb):
    r = g(kb, "go to the zorblax")
    assert not r.grounded and "where" in r.question.lower()


def test_label_learnt_on_line_grounds_at_once(kb):
    assert not g(kb, "go to the robotics lab").grounded
    kb.assert_(term("area", "roboticsLab"))
    kb.assert_(term("label", "roboticsLab", "robotics lab"))
    kb.assert_(term("topo_node", "n9", "dynamic", term("pose", 9.0, 9.0, 0.0), "roboticsLab"))
    assert g(kb, "go to the robotics lab").referents[0].symbol == "roboticsLab"


def test_category_grounds_to_a_class(kb):
    r = g(kb, "this is the emergency door")
    assert r.action is Action.CATEGORIZE and r.referents[0].cls == "EmergencyDoor"
    assert r.referents[0].symbol is None


def test_manipulation_frame_is_unsupported(kb):
    assert g(kb, "bring me the book").action is Action.UNSUPPORTED


def test_grounding_changes_nothing(kb):
    before = facts(kb)
    for text in ["go to the printer", "go to the window", "go to the phb room", "this is the emergency door"]:
        g(kb, text)
    assert facts(kb) == before


def test_hostile_name_is_just_an_unknown_name(kb):
    frame = Frame(FrameName.MOTION, (("GOAL", "to the x), halt, (true"),), "go", "go to the x), halt, (true")
    r = ground(kb, frame)
    assert not r.grounded and kb.ask(term("area", "phdRoom"))


def test_normalise_phrase_drops_preposition_and_determiner():
    assert normalise_phrase("to the PhD  Room") == "phd room"
