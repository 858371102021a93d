""""it", "that", "there" in a question: the last thing talked about in the session
(semmap/mentions.py), through the robot session and the REPL."""

from __future__ import annotations

import io

import pytest

from kb.store import WorldKB


@pytest.fixture
def session(office):
    from semmap.robot import RobotSession
    with WorldKB.open(office) as kb:
        s = RobotSession(kb)
        s.start()
        yield s


def test_it_in_a_question_is_the_thing_asked_about_before(session):
    assert "meeting room" in session.handle("where is the whiteboard?").reply
    reply = session.handle("what colour is it?").reply
    assert reply.startswith("The whiteboard is white")
    reply = session.handle("how far is it?").reply
    assert reply.startswith("The whiteboard is") and "along the route" in reply
    turn = session.handle("which room is that in?")
    assert turn.reply == "The whiteboard is in the meeting room."
    assert turn.grounding[0].referents[0].symbol == "whiteboard1"


def test_there_is_the_place_of_the_last_thing(session):
    session.handle("where is the whiteboard?")
    reply = session.handle("what is in there?").reply
    assert reply.startswith("In the meeting room there are") and "whiteboard" in reply
    # the room is now what was last talked about: "it" is the room
    assert "meeting room" in session.handle("how far is it?").reply


def test_the_way_there_is_the_route_to_the_last_thing(session):
    session.handle("where is the sofa?")
    reply = session.handle("how do i get there?").reply
    assert "did not understand" not in reply and "what do you mean" not in reply.lower()
    assert "sofa" in reply


def test_a_new_mention_replaces_the_old_one(session):
    session.handle("where is the whiteboard?")
    session.handle("where is the sofa?")
    assert "sofa" in session.handle("how big is that?").reply


def test_it_with_nothing_mentioned_is_asked_about(session):
    reply = session.handle("where is it?").reply
    assert reply == "What do you mean by 'it'? Tell me its name."


def test_a_question_about_it_changes_nothing(session, office):
    session.handle("where is the sofa?")
    before = _files(office)
    assert "what the sofa is made of" in session.handle("what is it made of?").reply
    assert _files(office) == before


def _files(path):
    return {p.name: p.read_bytes() for p in sorted(path.iterdir()) if p.is_file() and p.name != ".lock"}


def test_the_repl_resolves_it_too(office):
    from semmap.repl import Repl
    out = io.StringIO()
    with WorldKB.open(office) as kb:
        repl = Repl(kb, out=out)
        repl.feed("where is the whiteboard?")
        repl.feed("what colour is it?")
    lines = out.getvalue().splitlines()
    assert any(line.startswith("The whiteboard is white") for line in lines), lines


def test_a_dialogue_without_the_robot_resolves_it_too(office):
    """``semmap run --no-robot`` and the REPL on a world without a map talk through
    :class:`semmap.dialogue.Dialogue` alone: "it" is the last thing asked about there too."""
    from semmap.dialogue import Dialogue
    with WorldKB.open(office, readonly=True) as kb:
        d = Dialogue(kb)
        assert "meeting room" in d.handle("where is the whiteboard?").reply
        assert d.handle("what colour is it?").reply.startswith("The whiteboard is white")
        assert d.handle("what is in there?").reply.startswith("In the meeting room there")
