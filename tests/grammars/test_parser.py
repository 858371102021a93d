"""The grammar sets: every frame and element of DESIGN.md's tables, errors, fuzzing."""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from grammars.frames import Frame, FrameName, ParseError
from grammars.parser import Context, parse


def one(text: str, context: str | None = None) -> Frame:
    frames = parse(text, context)
    assert len(frames) == 1, frames
    return frames[0]


@pytest.mark.parametrize("text, frame, elements", [
    ("go to the phd room", "MOTION", {"GOAL": "to the phd room"}),
    ("go to the kitchen through the main door", "MOTION", {"GOAL": "to the kitchen", "PATH": "through the main door"}),
    ("move away from the oven", "MOTION", {"SOURCE": "away from the oven"}),
    ("go forward", "MOTION", {"DIRECTION": "forward"}),
    ("follow me", "COTHEME", {"COTHEME": "me"}),
    ("follow me slowly", "COTHEME", {"COTHEME": "me", "MANNER": "slowly"}),
    ("turn left", "CHANGE_DIRECTION", {"DIRECTION": "left"}),
    ("turn around", "CHANGE_DIRECTION", {"DIRECTION": "around"}),
    ("check whether the window in the corridor is open", "INSPECTING",
     {"GROUND": "the window in the corridor", "DESIRED_STATE": "is open"}),
    ("find the printer", "LOCATING", {"SOUGHT_ENTITY": "the printer"}),
    ("find the printer in the lab", "LOCATING", {"SOUGHT_ENTITY": "the printer", "GROUND": "in the lab"}),
    ("reach the kitchen", "ARRIVING", {"GOAL": "the kitchen"}),
    ("go home", "HOME", {}),
    ("stop", "STOP", {}),
    ("go on", "RESUME", {}),
])
def test_motion_set_frames_and_elements(text, frame, elements):
    f = one(text, "motion")
    assert f.name.value == frame
    assert dict(f.elements) == elements


@pytest.mark.parametrize("text, frame, elements", [
    ("this is the emergency door", "CATEGORIZATION", {"ITEM": "this", "CATEGORY": "the emergency door"}),
    ("the printer is in the lab", "BEING_LOCATED", {"THEME": "the printer", "LOCATION": "in the lab"}),
    ("there is a radio next to the bed", "BEING_LOCATED", {"THEME": "a radio", "LOCATION": "next to the bed"}),
])
def test_categorization_set_frames_and_elements(text, frame, elements):
    f = one(text, "categorization")
    assert f.name.value == frame
    assert dict(f.elements) == elements


@pytest.mark.parametrize("text, elements", [
    ("yes", {"ANSWER": "yes"}),
    ("yeah", {"ANSWER": "yes"}),
    ("no", {"ANSWER": "no"}),
    ("no, it is in the lab", {"ANSWER": "no", "LOCATION": "in the lab"}),
    ("the one in the kitchen", {"LOCATION": "in the kitchen"}),
])
def test_confirmation_set_answers(text, elements):
    f = one(text, "confirmation")
    assert f.name is FrameName.CONFIRMATION
    assert dict(f.elements) == elements


@pytest.mark.parametrize("text, frame", [
    ("bring me the book", "BRINGING"), ("take the glass", "TAKING"),
    ("put the mug on the table", "PLACING"), ("open the cabinet", "CLOSURE"),
    ("turn on the tv", "CHANGE_OPERATIONAL_STATE"), ("give me the towel", "GIVING"),
    ("drop the vase", "RELEASING"),
])
def test_manipulation_frames_are_recognised(text, frame):
    assert one(text).name.value == frame


def test_politeness_and_fillers_are_skipped():
    f = one("robot, could you please go to the kitchen")
    assert f.name is FrameName.MOTION and f.get("GOAL") == "to the kitchen"


@pytest.mark.parametrize("prep", ["to", "into", "towards", "near", "next to", "in front of", "behind",
                                  "to the left of"])
def test_spatial_prepositions_stay_in_the_goal_span(prep):
    assert one(f"go {prep} the sofa").get("GOAL") == f"{prep} the sofa"


def test_relative_phrase_stays_in_the_element():
    assert one("go to the window in the corridor").get("GOAL") == "to the window in the corridor"


def test_sequence_gives_one_frame_per_command_in_order():
    frames = parse("go to the kitchen and then follow me")
    assert [f.name for f in frames] == [FrameName.MOTION, FrameName.COTHEME]


def test_span_keeps_the_users_casing():
    assert one("Go to the PhD Room").get("GOAL") == "to the PhD Room"


def test_unknown_word_as_a_name_needs_no_lexicon():
    assert one("go to the zorblax chamber").get("GOAL") == "to the zorblax chamber"


def test_command_said_in_the_wrong_context_is_still_understood():
    assert one("go to the kitchen", "confirmation").name is FrameName.MOTION


def test_context_picks_the_grammar_set_first():
    assert one("yes", "confirmation").name is FrameName.CONFIRMATION


def test_unparsable_text_raises_parse_error_with_caret():
    with pytest.raises(ParseError) as err:
        parse("go to the x), halt, (true")
    assert "^" in str(err.value) and err.value.position == 11


def test_empty_text_is_a_parse_error():
    with pytest.raises(ParseError):
        parse("   ")


def test_unknown_context_names_the_choices():
    with pytest.raises(ParseError, match="motion"):
        parse("go", "dancing")


def test_frame_json_form():
    assert one("go to the phd room").to_json() == {
        "frame": "MOTION", "lexical_unit": "go", "elements": {"GOAL": "to the phd room"}}


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=60))
def test_arbitrary_text_raises_nothing_but_parse_error(text):
    try:
        frames = parse(text)
    except ParseError:
        return
    assert all(isinstance(f, Frame) for f in frames)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.sampled_from("go to the kitchen and then follow me turn left find printer in is this "
                                "yes no , please robot of near".split()), max_size=10))
def test_word_salad_raises_nothing_but_parse_error(words):
    try:
        parse(" ".join(words), Context.MOTION)
    except ParseError:
        pass


@pytest.mark.parametrize("text, lu", [("guide me to the lab", "guide"), ("lead us to the meeting room", "lead"),
                                      ("show me to the exit", "show"), ("escort me to the lab", "escort")])
def test_leading_verbs_are_cotheme_with_the_person_and_the_goal(text, lu):
    (f,) = parse(text)
    assert (f.name.value, f.lexical_unit, f.get("COTHEME"), f.get("GOAL") is not None) == ("COTHEME", lu, text.split()[1], True)
