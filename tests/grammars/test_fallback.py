"""The fallback: proposed frames for phrasings beyond the grammar, and typed clitics."""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from grammars.fallback import describe
from grammars.frames import Frame, FrameName, ParseError
from grammars.parser import default_parser, parse, propose, split_clitics

BEYOND = "could you possibly wander over into the kitchen"


def test_a_phrasing_beyond_the_grammar_raises_without_the_fallback():
    with pytest.raises(ParseError):
        parse(BEYOND)


def test_with_the_fallback_it_gets_a_frame_marked_proposed():
    [f] = parse(BEYOND, fallback=True)
    assert f.proposed and f.name is FrameName.MOTION and f.get("GOAL") == "over into the kitchen"


def test_a_command_the_grammar_accepts_is_never_a_proposal():
    [f] = parse("go to the kitchen", fallback=True)
    assert not f.proposed and "proposed" not in f.to_json()


def test_old_code_building_frames_gets_no_proposal():
    f = Frame(FrameName.MOTION, (("GOAL", "to the lab"),), "go", "go to the lab")
    assert f.proposed is False and f.to_json() == {"frame": "MOTION", "lexical_unit": "go",
                                                   "elements": {"GOAL": "to the lab"}}


def test_a_proposal_is_json_marked():
    assert propose(BEYOND)[0].to_json()["proposed"] is True


@pytest.mark.parametrize("text, frame, elements", [
    ("swing by the office", "MOTION", {"GOAL": "by the office"}),
    ("hunt for my glasses in the bedroom", "LOCATING", {"SOUGHT_ENTITY": "for my glasses", "GROUND": "in the bedroom"}),
    ("turn yourself to the left", "CHANGE_DIRECTION", {"DIRECTION": "to the left"}),
    ("could you maybe check if the stove is still on", "INSPECTING",
     {"GROUND": "the stove", "DESIRED_STATE": "is still on"}),
])
def test_the_heuristic_names_the_frame_and_cuts_spans_at_prepositions(text, frame, elements):
    frames = propose(text)
    assert [f.name.value for f in frames][:1] == [frame]
    for name, span in elements.items():
        assert frames[0].get(name) == span


def test_each_clause_the_grammar_reads_keeps_the_grammars_reading():
    frames = propose("go to the kitchen and, like, possibly grab the cup")
    assert [(f.name.value, dict(f.elements)) for f in frames] == [
        ("MOTION", {"GOAL": "to the kitchen"}), ("TAKING", {"THEME": "the cup"})]


@pytest.mark.parametrize("text", [
    "go to the x), halt, (true",    # code, not words
    "blah blah blah",               # no verb
    "please do not ever go to the kitchen",  # negated
    "i want to go to bed",          # the speaker's plan, not a command
    "the hands of my old clock",    # a noun that is also a verb form
])
def test_no_proposal_without_a_good_guess(text):
    assert propose(text) == []


def test_proposed_spans_are_the_users_own_text():
    [f] = propose("Could You Possibly Wander Over Into The Kitchen")
    assert f.get("GOAL") == "Over Into The Kitchen" and f.text == "Could You Possibly Wander Over Into The Kitchen"


def test_describe_says_the_frame_back_from_the_robots_side():
    f = Frame(FrameName.LOCATING, (("SOUGHT_ENTITY", "my keys"), ("GROUND", "in my room")), "hunt")
    assert describe(f) == "hunt your keys in your room"


@settings(max_examples=60, deadline=None)
@given(st.text(max_size=60))
def test_arbitrary_text_gives_proposals_or_nothing_never_an_error(text):
    for f in propose(text):
        assert f.proposed and isinstance(f.name, FrameName)


# ----- clitics typed against their word ------------------------------------------

def test_typed_clitics_parse_as_spaced_ones():
    assert [(f.name.value, dict(f.elements)) for f in parse("let's go to the garden")] == \
        [("MOTION", {"THEME": "'s", "GOAL": "to the garden"})]


def test_clitic_split_maps_back_to_the_typed_text():
    split, offsets = split_clitics("where's mary's bag")
    assert split == "where 's mary 's bag" and offsets is not None
    assert [f.get("SOUGHT_ENTITY") for f in parse("where's mary's bag")] == ["mary's bag"]


def test_a_failure_position_is_in_the_typed_text():
    with pytest.raises(ParseError) as exc:
        default_parser().parse("don't ) go")
    assert exc.value.position == "don't ) go".index(")")


def test_curly_apostrophes_are_apostrophes():
    [f] = parse("let\u2019s go to the garden")
    assert f.name is FrameName.MOTION and f.get("GOAL") == "to the garden"
