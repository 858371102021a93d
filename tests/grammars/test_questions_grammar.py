"""The question set, stated facts, and the frames written from FrameNet (not the corpus)."""

from __future__ import annotations

import pytest

from grammars.frames import FrameName
from grammars.parser import Context, parse


def one(text: str, context: str | None = None):
    frames = parse(text, context)
    assert len(frames) == 1, frames
    return frames[0]


@pytest.mark.parametrize("text, frame, elements", [
    ("where is the printer?", "LOCATING", {"SOUGHT_ENTITY": "the printer"}),
    ("where can i find the coffee machine", "LOCATING", {"SOUGHT_ENTITY": "the coffee machine"}),
    ("do you know where the toilet is?", "LOCATING", {"SOUGHT_ENTITY": "the toilet"}),
    ("which room is the sink in?", "LOCATING", {"SOUGHT_ENTITY": "the sink"}),
    ("in which room is the painting", "LOCATING", {"SOUGHT_ENTITY": "the painting"}),
    ("where are you right now", "LOCATING", {"SOUGHT_ENTITY": "you"}),
    ("what is in the kitchen?", "BEING_LOCATED", {"THEME": "what", "LOCATION": "in the kitchen"}),
    ("what's next to the fridge", "BEING_LOCATED", {"THEME": "what", "LOCATION": "next to the fridge"}),
    ("is there a printer in the lab?", "EXISTENCE", {"ENTITY": "a printer", "PLACE": "in the lab"}),
    ("which rooms are there", "EXISTENCE", {"ENTITY": "which rooms"}),
    ("which objects do you know?", "EXISTENCE", {"ENTITY": "which objects"}),
    ("how many pieces of furniture are there in the kitchen", "QUANTITY",
     {"INDIVIDUALS": "pieces of furniture", "LOCATION": "in the kitchen"}),
    ("how many doors does the building have", "QUANTITY", {"INDIVIDUALS": "doors", "LOCATION": "the building"}),
    ("is the window in the corridor open?", "STATE_OF_ENTITY",
     {"ENTITY": "the window in the corridor", "STATE": "open"}),
    ("is the tv switched on", "STATE_OF_ENTITY", {"ENTITY": "the tv", "STATE": "on"}),
    ("is the sofa red?", "COLOR", {"ENTITY": "the sofa", "COLOR": "red"}),
    ("what colour are the armchairs", "COLOR", {"COLOR": "what colour", "ENTITY": "the armchairs"}),
    ("what is the colour of the sofa", "COLOR", {"COLOR": "the colour", "ENTITY": "the sofa"}),
    ("what is the cabinet made of?", "SUBSTANCE", {"SUBSTANCE": "what", "ENTITY": "the cabinet"}),
    ("how tall is the fridge", "DIMENSION", {"DIMENSION": "how tall", "OBJECT": "the fridge"}),
    ("what size is the whiteboard", "DIMENSION", {"DIMENSION": "what size", "OBJECT": "the whiteboard"}),
    ("what kind of thing is the whiteboard?", "TYPE", {"CATEGORY": "what kind of thing", "ITEM": "the whiteboard"}),
    ("is a desk a kind of furniture?", "CATEGORIZATION", {"ITEM": "a desk", "CATEGORY": "a kind of furniture"}),
    ("how far is the lab from here", "DISTANCE", {"GOAL": "the lab", "SOURCE": "from here"}),
    ("which rooms are connected to the corridor?", "ADJACENCY", {"FIGURE": "which rooms", "GROUND": "the corridor"}),
    ("how do i get to the bathroom", "MOTION", {"GOAL": "to the bathroom"}),
])
def test_a_question_is_a_frame_marked_question(text, frame, elements):
    f = one(text)
    assert (f.name.value, dict(f.elements)) == (frame, elements)
    assert f.question and f.to_json()["question"] is True


@pytest.mark.parametrize("text, frame, elements", [
    ("the heater is on", "STATE_OF_ENTITY", {"ENTITY": "the heater", "STATE": "on"}),
    ("the door of the lab is closed now", "STATE_OF_ENTITY", {"ENTITY": "the door of the lab", "STATE": "closed"}),
    ("the chair is green", "COLOR", {"ENTITY": "the chair", "COLOR": "green"}),
    ("the cabinet is made of wood", "SUBSTANCE", {"ENTITY": "the cabinet", "SUBSTANCE": "wood"}),
    ("this is kitchen", "CATEGORIZATION", {"ITEM": "this", "CATEGORY": "kitchen"}),
])
def test_a_stated_fact_is_a_frame_and_no_question(text, frame, elements):
    f = one(text)
    assert (f.name.value, dict(f.elements)) == (frame, elements)
    assert not f.question


def test_a_command_is_no_question():
    assert not one("go to the kitchen").question
    assert not one("can you find the printer?").question


def test_the_question_context_is_a_grammar_set():
    assert one("how many desks are there", Context.QUESTION).name is FrameName.QUANTITY


@pytest.mark.parametrize("text, frame, elements", [
    ("squeeze the ball gently", "MANIPULATION", {"ENTITY": "the ball", "MANNER": "gently"}),
    ("push the chair towards the table", "MANIPULATION", {"ENTITY": "the chair", "LOCUS": "towards the table"}),
    ("let the dog go", "RELEASING", {"THEME": "the dog"}),
    ("set the bird free", "RELEASING", {"THEME": "the bird"}),
    ("plug the lamp into the socket", "ATTACHING", {"ITEM": "the lamp", "GOAL": "into the socket"}),
    ("connect to the pc", "ATTACHING", {"GOAL": "to the pc"}),
    ("observe the door carefully", "PERCEPTION_ACTIVE", {"PHENOMENON": "the door", "MANNER": "carefully"}),
    ("listen to the radio", "PERCEPTION_ACTIVE", {"PHENOMENON": "the radio"}),
    ("enter the hall through the side door", "ARRIVING", {"GOAL": "the hall", "PATH": "through the side door"}),
    ("do it slowly", "MOTION", {"MANNER": "slowly"}),
])
def test_framenet_frames_and_path_and_manner(text, frame, elements):
    f = one(text)
    assert (f.name.value, dict(f.elements)) == (frame, elements)


def test_a_noun_that_is_a_framenet_verb_stays_a_noun():
    frames = parse("i need my watch find it please")
    assert [f.name.value for f in frames] == ["LOCATING"]


def test_remind_me_asks_as_tell_me_does():
    from grammars.parser import parse as _parse
    (f,) = _parse("remind me where the kettle is")
    assert (f.name.value, f.get("SOUGHT_ENTITY"), f.question) == ("LOCATING", "the kettle", True)
