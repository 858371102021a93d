"""Real-speech phenomena the grammars read: names, lead-ins, coordination, look-ahead choices."""

from __future__ import annotations

import pytest
from lark.exceptions import UnexpectedInput

from grammars.frames import Frame, FrameName, ParseError, head_word
from grammars.parser import Context, default_parser, parse


def frames_of(text: str, context: str | None = None) -> list[tuple[str, dict]]:
    return [(f.name.value, dict(f.elements)) for f in parse(text, context)]


def one(text: str, context: str | None = None) -> Frame:
    frames = parse(text, context)
    assert len(frames) == 1, frames
    return frames[0]


def test_a_name_said_first_is_the_addressee_not_part_of_the_command():
    assert frames_of("michael, go to the kitchen") == [("MOTION", {"GOAL": "to the kitchen"})]


def test_a_function_word_is_never_taken_for_a_name():
    with pytest.raises(UnexpectedInput):
        default_parser().parse_in("to go to the kitchen", Context.MOTION)


@pytest.mark.parametrize("text, frame", [
    ("i 'm tired, switch off the light", "CHANGE_OPERATIONAL_STATE"),
    ("i need my glasses find them please", "LOCATING"),
    ("we are hungry can you bring us some bread", "BRINGING"),
    ("robot, i need you in the office go there", "MOTION"),
])
def test_a_lead_in_clause_before_the_command_is_skipped(text, frame):
    assert [f.name.value for f in parse(text)] == [frame]


def test_a_lead_in_keeps_the_whole_utterance_as_the_frame_text():
    f = one("i 'm cold close the window")
    assert f.name is FrameName.CLOSURE and f.text == "i 'm cold close the window"


def test_a_verb_inside_the_lead_in_infinitive_is_not_a_command():
    assert [f.name.value for f in parse("i want to go to bed turn off the lamp")] == ["CHANGE_OPERATIONAL_STATE"]


def test_a_negated_command_is_never_read_out_of_its_negation():
    with pytest.raises(ParseError):
        parse("i said do n't go to the kitchen")


def test_no_lead_in_reading_without_a_subject_first():
    with pytest.raises(ParseError):
        parse("blah blah blah go to the kitchen (now)")


def test_two_noun_phrases_joined_by_and_are_one_element():
    assert frames_of("bring me the cereals and the milk") == [
        ("BRINGING", {"BENEFICIARY": "me", "THEME": "the cereals and the milk"})]


def test_and_before_a_verb_still_starts_a_new_command():
    assert [f.name.value for f in parse("go to the kitchen and take the glass")] == ["MOTION", "TAKING"]


def test_and_before_a_new_statement_still_starts_it():
    assert frames_of("the cup is in the kitchen and the book is on the table", "categorization") == [
        ("BEING_LOCATED", {"THEME": "the cup", "LOCATION": "in the kitchen"}),
        ("BEING_LOCATED", {"THEME": "the book", "LOCATION": "on the table"})]


def test_with_a_thing_modifies_the_noun_with_a_person_does_not():
    assert one("follow the man with the blue jacket").get("COTHEME") == "the man with the blue jacket"
    assert frames_of("come to the lab with me") == [("MOTION", {"GOAL": "to the lab"})]


def test_side_word_before_a_noun_is_an_adjective():
    assert one("go near the left lamp").get("GOAL") == "near the left lamp"
    assert one("put it on the left").get("GOAL") == "on the left"


@pytest.mark.parametrize("text, elements", [
    ("search the keys", {"SOUGHT_ENTITY": "the keys"}),
    ("search the office for the keys", {"GROUND": "the office", "SOUGHT_ENTITY": "for the keys"}),
    ("search in the office for the keys", {"GROUND": "in the office", "SOUGHT_ENTITY": "for the keys"}),
])
def test_search_object_is_sought_unless_a_for_phrase_follows(text, elements):
    f = one(text)
    assert f.name is FrameName.LOCATING and dict(f.elements) == elements


def test_put_a_device_on_is_a_change_of_operational_state():
    assert frames_of("put the radio on") == [
        ("CHANGE_OPERATIONAL_STATE", {"DEVICE": "the radio", "OPERATIONAL_STATE": "on"})]


def test_put_a_thing_on_a_place_is_still_placing():
    assert one("put the radio on the shelf").name is FrameName.PLACING


def test_closure_role_follows_the_head_noun_not_the_last_word():
    assert one("close the window on the left").element_names == ("CONTAINER_PORTAL",)
    assert one("open the box near the window").element_names == ("CONTAINING_OBJECT",)


def test_bringing_to_a_person_names_the_beneficiary():
    f = one("deliver the letter to the woman in the hall")
    assert f.get("BENEFICIARY") == "to the woman in the hall" and f.get("GOAL") is None
    assert one("deliver the letter to the hall").get("GOAL") == "to the hall"


def test_a_motion_verb_with_a_thing_to_move_is_bringing():
    assert frames_of("move the chair from the office to the lab") == [
        ("BRINGING", {"THEME": "the chair", "SOURCE": "from the office", "GOAL": "to the lab"})]


def test_a_goal_said_in_two_phrases_is_one_goal():
    assert frames_of("go to the office to the desk") == [("MOTION", {"GOAL": "to the office to the desk"})]


def test_lets_makes_the_speaker_the_theme_of_motion():
    assert one("let 's go to the lab").elements == (("THEME", "'s"), ("GOAL", "to the lab"))


def test_go_around_with_no_place_is_the_area():
    assert one("go around").elements == (("AREA", "around"),)


def test_around_a_place_is_the_path_of_following():
    assert frames_of("follow him around the lab") == [("COTHEME", {"COTHEME": "him", "PATH": "around the lab"})]


def test_check_for_something_names_the_unwanted_entity():
    assert frames_of("check the mailbox for any letters") == [
        ("INSPECTING", {"GROUND": "the mailbox", "UNWANTED_ENTITY": "for any letters"})]


def test_giving_keeps_its_reason():
    assert frames_of("pass me the charger for the phone") == [
        ("GIVING", {"RECIPIENT": "me", "THEME": "the charger", "REASON": "for the phone"})]


def test_adjectives_joined_by_and_stay_in_the_category():
    assert frames_of("this is a small and quiet office") == [
        ("CATEGORIZATION", {"ITEM": "this", "CATEGORY": "a small and quiet office"})]


def test_a_where_clause_of_a_category_is_also_being_located():
    assert frames_of("this is an office where the printer is near the door") == [
        ("CATEGORIZATION", {"ITEM": "this", "CATEGORY": "an office"}),
        ("BEING_LOCATED", {"THEME": "the printer", "LOCATION": "near the door"})]


def test_where_we_can_find_is_being_located_at_where():
    frames = parse("this is a kitchen where you can find a fridge")
    assert frames[1].name is FrameName.BEING_LOCATED and frames[1].lexical_unit == "can find"
    assert dict(frames[1].elements) == {"LOCATION": "where", "THEME": "a fridge"}


def test_head_word_stops_at_the_first_modifier():
    assert head_word("the red door of the kitchen") == "door"


# ----- keywords that are nouns: the reparse that reads a keyword as a word --------------

@pytest.mark.parametrize("text, expected", [
    # "control" could start an INSPECTING, "can" the modal of "can you"
    ("search the living room for the remote control",
     [("LOCATING", {"GROUND": "the living room", "SOUGHT_ENTITY": "for the remote control"})]),
    ("take the corn can on the kitchen table", [("TAKING", {"THEME": "the corn can on the kitchen table"})]),
    ("take the remote control and turn on the tv",
     [("TAKING", {"THEME": "the remote control"}),
      ("CHANGE_OPERATIONAL_STATE", {"OPERATIONAL_STATE": "on", "DEVICE": "the tv"})]),
])
def test_a_keyword_the_grammar_can_also_take_as_a_noun_is_reread_as_one(text, expected):
    assert frames_of(text) == expected


def test_a_keyword_that_is_a_verb_where_it_stands_stays_a_verb():
    # the ordinary parse succeeds: no reread changes it
    assert frames_of("take the remote and control the door") == [
        ("TAKING", {"THEME": "the remote"}), ("INSPECTING", {"GROUND": "the door"})]


def test_and_or_the_are_never_nouns():
    frames = parse("find the bottle of water and water the plant")
    assert frames == [Frame(FrameName.LOCATING, (("SOUGHT_ENTITY", "the bottle of water"),), "find",
                            "find the bottle of water and water the plant")]
    assert frames.unknown == ("water the plant",)
    assert frames_of("find the cup and the plate") == [("LOCATING", {"SOUGHT_ENTITY": "the cup and the plate"})]


def test_the_reparse_gives_up_on_text_no_reading_accepts():
    with pytest.raises(ParseError):
        parse("control control control can can can the the")


# ----- more phrasings ---------------------------------------------------------------------

@pytest.mark.parametrize("text, expected", [
    ("bring me my aspirin it is in one of the drawers",
     [("BRINGING", {"BENEFICIARY": "me", "THEME": "my aspirin"}),
      ("BEING_LOCATED", {"THEME": "it", "LOCATION": "in one of the drawers"})]),
    ("find the black pen it should be on the nightstand",
     [("LOCATING", {"SOUGHT_ENTITY": "the black pen"}),
      ("BEING_LOCATED", {"THEME": "it", "LOCATION": "on the nightstand"})]),
    ("check for any messages", [("INSPECTING", {"UNWANTED_ENTITY": "for any messages"})]),
    ("take out the garbage", [("BRINGING", {"GOAL": "out", "THEME": "the garbage"})]),
    ("bring over the gray folder", [("BRINGING", {"AREA": "over", "THEME": "the gray folder"})]),
    ("take the screwdriver to daniele", [("BRINGING", {"THEME": "the screwdriver", "BENEFICIARY": "to daniele"})]),
    ("take the mug to kitchen", [("BRINGING", {"THEME": "the mug", "GOAL": "to kitchen"})]),
    ("fully lower the window blinds", [("CLOSURE", {"CONTAINER_PORTAL": "the window blinds"})]),
    ("get into the lab", [("MOTION", {"GOAL": "into the lab"})]),
    ("look around the room", [("LOCATING", {"GROUND": "around the room"})]),
])
def test_more_real_phrasings(text, expected):
    assert frames_of(text) == expected


# ----- a later command whose verb no frame has -------------------------------------------

def test_a_later_command_with_an_unknown_verb_gives_no_frame_but_is_kept():
    frames = parse("go to the bathroom take the rag go to the hall and clean the mirror that is in the hall")
    assert [f.name.value for f in frames] == ["MOTION", "TAKING", "MOTION"]
    assert frames.unknown == ("clean the mirror that is in the hall",)
    assert parse("go to the kitchen").unknown == ()


def test_an_unknown_verb_said_first_is_still_refused():
    with pytest.raises(ParseError):
        parse("clean the mirror")


def test_an_unknown_verb_with_nothing_after_it_is_refused_where_the_text_ends():
    with pytest.raises(ParseError) as err:
        parse("go to the kitchen and blah")
    assert "ends too early" in str(err.value) and err.value.position == len("go to the kitchen and blah")
