"""The Petri Net Plan: reading PNML, refusing bad plans, the token game, the grammar per state."""

from __future__ import annotations

import contextlib
import math
import re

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
    assert [p.name for p in run.marked()] == ["FollowPerson.exec"]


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


# ----- PNP: sensing actions, start/exec/end, interrupts (paper 000), read from the PNML ----------

SENSING = _net(_place("w", "Wait", 1) + _place("f", "FollowPerson.exec") + _place("l", "LookForPerson") + _place("s", "Say.lost"),
               _tr("t0", "FollowMe") + _tr("t1", "PersonLost") + _tr("t2", "[PersonSeen]") + _tr("t3", "[!PersonSeen]")
               + _tr("t4", "Say.end"),
               _arc("a0", "w", "t0") + _arc("a1", "t0", "f") + _arc("a2", "f", "t1") + _arc("a3", "t1", "l")
               + _arc("a4", "l", "t2") + _arc("a5", "t2", "f") + _arc("a6", "l", "t3") + _arc("a7", "t3", "s")
               + _arc("a8", "s", "t4") + _arc("a9", "t4", "w"))


@pytest.mark.parametrize("found, after", [(True, ["FollowPerson.exec"]), (False, ["Say.lost"])])
def test_a_sensing_actions_outcome_picks_the_branch(found, after):
    run = PlanRun(parse_pnml(SENSING))
    run.fire(Condition.FOLLOW_ME)
    assert run.interrupt(Condition.PERSON_LOST).name == "PersonLost"
    look = run.marked()[0]
    assert look.action is Action.LOOK_FOR_PERSON
    assert run.finish(look, found).outcome is found
    assert [p.name for p in run.marked()] == after


def test_an_interrupt_fires_only_out_of_the_action_it_preempts():
    run = PlanRun(parse_pnml(SENSING))
    assert run.interrupt(Condition.PERSON_LOST) is None  # waiting, not following
    assert [p.name for p in run.marked()] == ["Wait"]


def test_start_and_end_transitions_of_an_action():
    text = _net(_place("w", "Wait", 1) + _place("g", "GoHome.exec"),
                _tr("s", "GoHome.start") + _tr("e", "GoHome.end"),
                _arc("a", "w", "s") + _arc("b", "s", "g") + _arc("c", "g", "e") + _arc("d", "e", "w"))
    run = PlanRun(parse_pnml(text))
    assert [t.name for t in run.starts()] == ["GoHome.start"]  # the executor starts it by itself
    assert run.finish(run.marked()[0], True).name == "GoHome.end"
    assert [p.name for p in run.marked()] == ["Wait"]


@pytest.mark.parametrize("change, needle", [
    (("<text>[!PersonSeen]</text>", "<text>Done</text>"), "needs both outcomes"),
    (("<text>Say.end</text>", "<text>GoHome.end</text>"), "may only leave places of GoHome"),
    (("<text>PersonLost</text>", "<text>[!FollowMe]</text>"), "only a sensed condition"),
])
def test_bad_pnp_structure_is_refused(change, needle):
    with pytest.raises(BehaviourError, match=re.escape(needle)):
        parse_pnml(SENSING.replace(*change), "bad.pnml")


def test_a_utf16_plan_with_an_internal_entity_is_refused_not_expanded():
    text = ('<?xml version="1.0" encoding="UTF-16"?><!DOCTYPE pnml [<!ENTITY w "Wait">]>'
            + SMALL.split("?>", 1)[1].replace(">Wait<", ">&w;<"))
    raw = text.encode("utf-16")
    assert b"<!ENTITY" not in raw and b"<!DOCTYPE" not in raw.upper()  # a byte search cannot see it
    with pytest.raises(BehaviourError, match="DOCTYPE and entity declarations are not allowed"):
        parse_pnml(raw, "evil.pnml")
    plain = SMALL.replace('<?xml version="1.0"?>', '<?xml version="1.0" encoding="UTF-16"?>').encode("utf-16")
    assert parse_pnml(plain).name == "n"  # UTF-16 itself is fine


def test_the_bundled_plan_has_the_papers_interrupts_and_a_sensing_recovery():
    net = default_plan()
    follow = net.place_named("FollowPerson.exec")
    go = net.place_named("GoToPlace.exec")
    outs = {p.name: {t.condition for t in net.transitions if any(i.id == p.id for i, _ in net.inputs(t))} for p in (follow, go)}
    assert Condition.PERSON_LOST in outs["FollowPerson.exec"] and Condition.NEW_COMMAND in outs["GoToPlace.exec"]
    assert net.place_named("LookForPerson").action.senses is Condition.PERSON_SEEN


@contextlib.contextmanager
def _robot(world, plan_text=None):
    """A started robot session on ``world`` (with an edited plan), closed afterwards."""
    from kb.store import WorldKB
    from semmap.robot import RobotSession

    kb = WorldKB.open(world)
    try:
        s = RobotSession(kb, plan=parse_pnml(plan_text, "edited.pnml") if plan_text else None)
        s.start()
        yield s
    finally:
        kb.close()


def _lose_the_person(s):
    """Follow, then the person vanishes far away (behind walls) and walks on there."""
    assert s.handle("follow me").reply == "I am following you."
    far = s.sm.tags.area("laboratory")
    s.sim.person.x, s.sim.person.y, s.sim.person.path = far.x, far.y, []
    return s.handle("[walks to laboratory]").reply


def test_the_person_lost_while_following_interrupts_and_the_recovery_looks_then_waits(office):
    with _robot(office) as s:
        reply = _lose_the_person(s)
        assert reply.startswith("I lost you after") and "Come back in front of me" in reply
        assert [p.name for p in s.run.marked()] == ["Wait"] and not s.following
        assert any(t.name == "[!PersonSeen]" for t in s.run.fired)  # the sensing action looked, in vain


def test_editing_the_pnml_changes_the_recovery_from_a_lost_person(office):
    # The - branch of LookForPerson now leads to GoHome instead of Say.lost.
    text = DEFAULT_PLAN.read_text().replace('<arc id="a103" source="t51" target="p19"/>', '<arc id="a103" source="t51" target="p3"/>')
    with _robot(office, text) as s:
        reply = _lose_the_person(s)
        assert "I am home." in reply and math.dist((s.sim.x, s.sim.y), s.home[:2]) < 0.3


def test_a_new_command_while_driving_preempts_the_go_to(office):
    with _robot(office) as s:
        assert s.handle('[says "go home" after 2 m]').reply.startswith("(you will say")
        start = s.sim.odometer
        reply = s.handle("go to the lab").reply
        assert "while I was driving" in reply and "I am home." in reply and "I am in the lab" not in reply
        assert math.dist((s.sim.x, s.sim.y), s.home[:2]) < 0.3 and s.sim.odometer - start < 4.5


def test_without_the_interrupt_in_the_pnml_the_go_to_drives_on_then_takes_the_command(office):
    text = DEFAULT_PLAN.read_text().replace('<transition id="t53"><name><text>NewCommand</text>', '<transition id="t53"><name><text>Stop</text>')
    with _robot(office, text) as s:
        s.handle('[says "go home" after 2 m]')
        reply = s.handle("go to the lab").reply
        assert reply.index("I am in the lab") < reply.index("(Now: \"go home\".)") < reply.index("I am home.")
