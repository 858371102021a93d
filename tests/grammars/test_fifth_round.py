"""The fifth round of the language part: MOTION's THEME, "take X on Y on Z", "check if there
is ...", where a follower goes, the lexical unit of "go and check", and the HuRIC split
(bench/huric.py) whose held-out eighth is never printed."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

from grammars.parser import parse

ROOT = Path(__file__).resolve().parents[2]


def _frames(text: str) -> list[tuple[str, dict]]:
    return [(f.name.value, dict(f.elements)) for f in parse(text)]


@pytest.mark.parametrize("text, theme", [
    ("can you go to the kitchen", "you"),
    ("i want you to move forward", "you"),
    ("you should walk to the door", "you"),
    ("you go to the kitchen", "you"),
    ("shall we go to the canteen", "we"),
    ("let 's go to the lab", "'s"),
])
def test_motion_names_who_moves_as_its_theme(text, theme):
    # FrameNet's Motion: the Theme is what changes place; in a command, the one addressed
    [(name, elements)] = _frames(text)
    assert name == "MOTION" and elements["THEME"] == theme


def test_motion_without_a_said_mover_has_no_theme():
    assert _frames("go to the kitchen") == [("MOTION", {"GOAL": "to the kitchen"})]


def test_only_the_motion_right_after_the_modal_gets_the_theme():
    assert _frames("could you go to the kitchen and take the plate") == [
        ("MOTION", {"THEME": "you", "GOAL": "to the kitchen"}), ("TAKING", {"THEME": "the plate"})]


@pytest.mark.parametrize("text, verb", [
    ("move the chair to the kitchen", "move"), ("take the box to the lab", "take"),
    ("carry the lamp into the office", "carry"),
])
def test_a_thing_moved_somewhere_is_bringing_with_its_theme(text, verb):
    # HuRIC has no Cause_motion: "move the chair to the kitchen" is Bringing, Theme the chair
    [f] = parse(text)
    assert f.name.value == "BRINGING" and f.lexical_unit == verb
    assert f.get("THEME") in ("the chair", "the box", "the lamp") and f.get("GOAL", "").startswith(("to", "into"))


def test_a_second_place_after_an_on_phrase_is_where_a_taken_thing_goes():
    assert _frames("take the cushion on the armchair on the bed") == [
        ("BRINGING", {"THEME": "the cushion on the armchair", "GOAL": "on the bed"})]
    assert _frames("take the laptop that is on the desk near the printer") == [
        ("BRINGING", {"THEME": "the laptop", "GOAL": "near the printer"}),
        ("BEING_LOCATED", {"THEME": "that", "LOCATION": "on the desk"})]


@pytest.mark.parametrize("text", ["take the mug on the table in the living room", "take the book near the glass on the table",
                                  "take the cup on the shelf"])
def test_a_place_inside_a_place_keeps_taking(text):
    [(name, elements)] = _frames(text)
    assert name == "TAKING" and elements["THEME"] == text[len("take "):]


def test_checking_whether_there_is_something_grounds_the_whole_clause():
    assert _frames("check whether there are towels in the bathroom") == [
        ("INSPECTING", {"GROUND": "there are towels in the bathroom"}),
        ("BEING_LOCATED", {"THEME": "towels", "LOCATION": "in the bathroom"})]


@pytest.mark.parametrize("text, area", [("follow me wherever i go", "wherever i go"),
                                        ("follow the nurse everywhere she goes", "everywhere she goes"),
                                        ("follow me everywhere", "everywhere")])
def test_where_the_following_goes_is_its_area(text, area):
    [(name, elements)] = _frames(text)
    assert name == "COTHEME" and elements["AREA"] == area and "everywhere" not in elements["COTHEME"]


@pytest.mark.parametrize("text, unit", [("go and check the window", "check"), ("go find the keys", "find"),
                                        ("come follow me", "follow"), ("go home", "go")])
def test_the_lexical_unit_is_the_frame_s_own_verb(text, unit):
    assert parse(text)[0].lexical_unit == unit


def test_a_reread_keyword_does_not_leak_words_into_another_reading():
    # "keep" is read again as an open word; the failed reading's words stay out of the frames
    frames = parse("follow john and keep the same pace as he has")
    assert frames.unknown == ("keep the same pace as he has",)


def test_by_is_a_place_only_before_a_noun_phrase():
    assert _frames("walk to the table by the window") == [("MOTION", {"GOAL": "to the table by the window"})]
    assert _frames("go to the kitchen by crossing the hall") == [
        ("MOTION", {"GOAL": "to the kitchen", "PATH": "by crossing the hall"})]
    assert _frames("turn by ninety degrees") == [("CHANGE_DIRECTION", {"ANGLE": "by ninety degrees"})]


def test_giving_to_someone_names_the_recipient():
    assert _frames("give the keys to my sister") == [("GIVING", {"THEME": "the keys", "RECIPIENT": "my sister"})]


# ----- the HuRIC split ------------------------------------------------------------------

def _bench():
    spec = importlib.util.spec_from_file_location("bench_huric", ROOT / "bench" / "huric.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_huric_parts_are_the_line_numbers_of_the_split():
    bench = _bench()
    rows = [{"n": i} for i in range(1, 41)]
    parts = {k: [r["n"] for r in v] for k, v in bench.split(rows).items()}
    assert parts["dev-3"] == [3, 11, 19, 27, 35] and parts["held-out"] == [7, 15, 23, 31, 39]
    assert sorted(parts["dev-3"] + parts["held-out"]) == parts["quarter"]
    assert sorted(parts["dev"] + parts["dev-2"] + parts["quarter"]) == list(range(1, 41))
    assert "held-out" not in bench.LOOKED_AT and "quarter" not in bench.LOOKED_AT


def test_the_huric_bench_refuses_to_print_the_held_out_failures():
    out = subprocess.run([sys.executable, str(ROOT / "bench" / "huric.py"), "--errors", "5", "--errors-from",
                          "held-out"], capture_output=True, text=True)
    assert out.returncode == 2 and "invalid choice" in out.stderr


def test_the_fallback_reads_move_with_a_thing_as_bringing():
    # no grammar takes "move the chair" without a goal; the proposal moves the thing, it goes nowhere
    [f] = parse("move the chair", fallback=True)
    assert f.proposed and f.name.value == "BRINGING" and dict(f.elements) == {"THEME": "the chair"}
    [g] = parse("move over there", fallback=True)
    assert g.name.value == "MOTION" and g.get("GOAL") == "over there"
