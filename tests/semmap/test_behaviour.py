"""The Petri Net Plan: reading PNML, refusing bad plans, the token game, the grammar per state."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from grammars.parser import Context
from semmap.behaviour import (DEFAULT_PLAN, Action, BehaviourError, Condition, PlanRun, State,
                              default_plan, load_plan, parse_pnml)


def _net(places: str, transitions: str, arcs: str, *, ns: bool = True) -> str:
    xmlns = ' xmlns="http://www.pnml.org/version-2009/grammar/pnml"' if ns else ""
    return (f'<?xml version="1.0"?><pnml{xmlns}><net id="n" type="ptnet"><page id="g">'
            f"{places}{transitions}{arcs}</page></net></pnml>")


def _place(pid: str, name: str, tokens: int = 0) -> str:
    mark = f"<initialMarking><text>{tokens}</text></initialMarking>" if tokens else ""
    return f'<place id="{pid}"><name><text>{name}</text></name>{mark}</place>'


def _tr(tid: str, name: str) -> str:
    return f'<transition id="{tid}"><name><text>{name}</text></name></transition>'


def _arc(aid: str, s: str, t: str) -> str:
    return f'<arc id="{aid}" source="{s}" target="{t}"/>'


SMALL = _net(_place("p0", "Wait", 1) + _place("p1", "FollowPerson"),
             _tr("t0", "FollowMe") + _tr("t1", "Stop"),
             _arc("a0", "p0", "t0") + _arc("a1", "t0", "p1") + _arc("a2", "p1", "t1") + _arc("a3", "t1", "p0"))


def test_bundled_plan_names_the_papers_actions_and_conditions():
    net = default_plan()
    actions = {p.action for p in net.places.values() if p.action}
    conditions = {t.condition for t in net.transitions}
    assert {Action.GO_HOME, Action.FOLLOW_PERSON, Action.TURN_LEFT, Action.TURN_RIGHT, Action.TURN_180,
            Action.GO_TO_PLACE, Action.SAY} <= actions
    assert {Condition.FOLLOW_ME, Condition.LOOK_LEFT, Condition.LOOK_RIGHT, Condition.OBJECT_TAGGED,
            Condition.GO_TO_PLACE, Condition.HOME, Condition.STOP, Condition.RESUME} <= conditions
    assert {p.state for p in net.places.values() if p.state} >= {State.WELCOME, State.TAGGING, State.CONFIRM}


def test_plan_starts_greeting_then_waits():
    run = PlanRun(default_plan())
    assert [p.name for p in run.marked()] == ["CWelcome"]
    run.fire(Condition.DONE)
    assert [p.name for p in run.marked()] == ["Wait"]


def test_turn_left_while_following_returns_to_following():
    run = PlanRun(default_plan())
    for c in (Condition.DONE, Condition.FOLLOW_ME, Condition.LOOK_LEFT):
        assert run.fire(c) is not None
    assert run.is_marked("Turn_Left")
    run.fire(Condition.DONE)
    assert [p.name for p in run.marked()] == ["FollowPerson"]


def test_grammar_set_follows_the_state():
    run = PlanRun(default_plan())
    run.fire(Condition.DONE)
    assert run.context() is Context.MOTION
    run.fire(Condition.DOT_SEEN)
    assert run.context() is Context.CATEGORIZATION
    run.fire(Condition.OBJECT_TAGGED)
    assert run.context() is Context.CONFIRMATION


def test_a_condition_not_enabled_fires_nothing_and_keeps_the_marking():
    run = PlanRun(default_plan())
    run.fire(Condition.DONE)
    before = dict(run.marking)
    assert run.fire(Condition.RESUME) is None
    assert dict(run.marking) == before


def test_tokens_fork_and_join():
    text = _net(_place("a", "Wait", 1) + _place("b", "FollowPerson") + _place("c", "CStopped")
                + _place("d", "GoHome"),
                _tr("fork", "FollowMe") + _tr("join", "Home") + _tr("end", "Done"),
                _arc("1", "a", "fork") + _arc("2", "fork", "b") + _arc("3", "fork", "c")
                + _arc("4", "b", "join") + _arc("5", "c", "join") + _arc("6", "join", "d")
                + _arc("7", "d", "end") + _arc("8", "end", "a"))
    run = PlanRun(parse_pnml(text))
    run.fire(Condition.FOLLOW_ME)
    assert sorted(p.name for p in run.marked()) == ["CStopped", "FollowPerson"]
    run.fire(Condition.HOME)
    assert [p.name for p in run.marked()] == ["GoHome"]


def test_arc_weights_need_enough_tokens():
    text = _net(_place("a", "Wait", 1) + _place("b", "FollowPerson"), _tr("t", "FollowMe"),
                '<arc id="1" source="a" target="t"><inscription><text>2</text></inscription></arc>'
                + _arc("2", "t", "b"))
    run = PlanRun(parse_pnml(text))
    assert run.fire(Condition.FOLLOW_ME) is None


def test_jarp_style_values_brackets_and_no_namespace_are_read():
    text = _net('<place id="p0"><name><value>Wait</value></name><initialMarking><value>1</value>'
                '</initialMarking></place>' + _place("p1", "FollowPerson"),
                _tr("t0", "[FollowMe]"), _arc("a0", "p0", "t0") + _arc("a1", "t0", "p1"), ns=False)
    run = PlanRun(parse_pnml(text))
    assert run.fire(Condition.FOLLOW_ME) is not None


def test_places_of_one_action_are_told_apart_by_a_dot_tag():
    net = parse_pnml(_net(_place("p0", "Turn_Left.wait", 1) + _place("p1", "Wait"), _tr("t", "Done"),
                          _arc("a", "p0", "t") + _arc("b", "t", "p1")))
    assert net.places["p0"].action is Action.TURN_LEFT


@pytest.mark.parametrize("text, needle", [
    ("this is not xml <", "not well-formed"),
    ('<?xml version="1.0"?><!DOCTYPE pnml [<!ENTITY x "y">]><pnml/>', "DOCTYPE"),
    ("<pnml><foo/></pnml>", "no <net>"),
    (SMALL.replace(">FollowMe<", ">Dance<"), "unknown condition 'Dance'"),
    (SMALL.replace(">FollowPerson<", ">Juggle<"), "unknown action or state 'Juggle'"),
    (SMALL.replace('target="p1"', 'target="p9"'), "'p9', which is no place or transition"),
    (SMALL.replace("<initialMarking><text>1</text></initialMarking>", ""), "no initial marking"),
    (SMALL.replace('source="t0" target="p1"', 'source="p0" target="p1"'), "joins two places"),
    (SMALL.replace('id="p1"', 'id="p0"'), "used twice"),
    (SMALL.replace(">FollowPerson<", ">GoHome<"), "no Done transition leaves it"),
    (SMALL.replace("<text>1</text>", "<text>lots</text>"), "whole number"),
])
def test_invalid_plan_is_one_line_naming_the_problem(text, needle):
    with pytest.raises(BehaviourError) as e:
        parse_pnml(text, "bad.pnml")
    assert needle in str(e.value)
    assert "\n" not in str(e.value) and str(e.value).startswith("bad.pnml")


def test_missing_plan_file_names_it(tmp_path):
    with pytest.raises(BehaviourError, match="cannot read plan .*nope.pnml"):
        load_plan(tmp_path / "nope.pnml")


def test_bundled_plan_file_is_the_default():
    assert load_plan(DEFAULT_PLAN).name == default_plan().name == "acquisition"


@settings(max_examples=60, deadline=None)
@given(st.text(max_size=200))
def test_any_text_is_a_plan_or_a_behaviour_error(text):
    try:
        parse_pnml(text)
    except BehaviourError:
        pass
