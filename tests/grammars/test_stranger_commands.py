"""Commands by other speakers (tests/grammars/stranger_commands.jsonl): 100 commands written in
HuRIC's conventions before the grammar files were read.  Only the dev part (even lines, counted
from 1) is tested here; the odd lines are held out (bench/huric.py prints their totals only)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from grammars.parser import parse

ROWS = [json.loads(line) for line in
        (Path(__file__).resolve().parent / "stranger_commands.jsonl").read_text(encoding="utf-8").splitlines()
        if line.strip()]
DEV = [row for i, row in enumerate(ROWS, 1) if i % 2 == 0]

#: HuRIC's frame names that differ from ours
_NAME = {"Being_in_category": "CATEGORIZATION"}
#: elements that only name the addressee, which HuRIC annotates and the scorer skips
_ADDRESSEE_ROLES = {"THEME", "INSPECTOR", "PERCEIVER", "COGNIZER", "DONOR"}


def _norm(span: str) -> str:
    return re.sub(r"\s+", " ", span.strip().lower())


def _gold(row: dict) -> list[tuple[str, dict[str, str]]]:
    """The row's frames as ours are named, with the elements bench/huric.py scores."""
    out = []
    for f in row["frames"]:
        elements = {n.upper(): _norm(s) for n, s in f["elements"].items()
                    if n.upper() != "AGENT" and not (n.upper() in _ADDRESSEE_ROLES and _norm(s) in {"you", "robot"})}
        out.append((_NAME.get(f["frame"], f["frame"].upper()), elements))
    return out


def test_the_set_holds_a_hundred_commands_in_two_halves_of_fifty():
    assert len(ROWS) == 100 and len(DEV) == 50
    assert len({r["text"] for r in ROWS}) == 100


@pytest.mark.parametrize("row", DEV, ids=[r["text"] for r in DEV])
def test_a_strangers_command_gives_its_gold_frames_and_elements(row):
    frames = parse(row["text"])
    gold = _gold(row)
    assert [f.name.value for f in frames] == [name for name, _ in gold]
    for frame, (_, elements) in zip(frames, gold):
        ours = {n: _norm(s) for n, s in frame.elements}
        assert {n: ours.get(n) for n in elements} == elements


def frames_of(text: str) -> list[tuple[str, dict]]:
    return [(f.name.value, dict(f.elements)) for f in parse(text)]


def test_a_statement_said_before_a_command_is_a_being_located_frame_of_its_own():
    assert frames_of("the remote is on the sofa can you turn on the tv") == [
        ("BEING_LOCATED", {"THEME": "the remote", "LOCATION": "on the sofa"}),
        ("CHANGE_OPERATIONAL_STATE", {"OPERATIONAL_STATE": "on", "DEVICE": "the tv"})]


@pytest.mark.parametrize("text", ["this is a walk in closet", "the printer is in the lab near the door"])
def test_a_statement_is_not_cut_where_it_is_not_whole(text):
    assert len(parse(text)) == 1


@pytest.mark.parametrize("text, role", [
    ("can you put the milk in the fridge and close it", "CONTAINING_OBJECT"),
    ("take the box and open it", "CONTAINING_OBJECT"),
    ("go in front of the main door and open it", "CONTAINER_PORTAL"),
    ("open it", "CONTAINER_PORTAL"),
])
def test_a_pronoun_closed_or_opened_takes_the_role_of_what_it_stands_for(text, role):
    assert role in parse(text)[-1].element_names


@pytest.mark.parametrize("text, goal", [
    ("put the milk back in the fridge", "back in the fridge"),
    ("take the book back to the shelf", "back to the shelf"),
    ("bring my laptop down here", "down here"),
    ("come down here", "down here"),
    ("go in there", "in there"),
])
def test_back_down_and_up_belong_to_the_goal(text, goal):
    assert parse(text)[-1].get("GOAL") == goal


@pytest.mark.parametrize("text, frames", [
    ("go to the kitchen um and then bring me some water",
     [("MOTION", {"GOAL": "to the kitchen"}), ("BRINGING", {"BENEFICIARY": "me", "THEME": "some water"})]),
    ("bring me uh the keys", [("BRINGING", {"BENEFICIARY": "me", "THEME": "the keys"})]),
    ("go to the erm bathroom", [("MOTION", {"GOAL": "to the bathroom"})]),
])
def test_a_hesitation_anywhere_is_no_word_of_the_command(text, frames):
    assert frames_of(text) == frames


@pytest.mark.parametrize("text, frames", [
    ("go to the the kitchen", [("MOTION", {"GOAL": "to the kitchen"})]),
    ("could you could you open the door", [("CLOSURE", {"CONTAINER_PORTAL": "the door"})]),
])
def test_words_said_twice_are_read_once_and_the_frame_keeps_what_was_said(text, frames):
    assert frames_of(text) == frames and parse(text)[0].text == text


@pytest.mark.parametrize("text, frames", [
    ("could you go and grab me a soda from the fridge",
     [("BRINGING", {"BENEFICIARY": "me", "THEME": "a soda", "SOURCE": "from the fridge"})]),
    ("look in the fridge for the milk", [("LOCATING", {"GROUND": "in the fridge", "SOUGHT_ENTITY": "for the milk"})]),
    ("look around the kitchen for my keys",
     [("LOCATING", {"GROUND": "around the kitchen", "SOUGHT_ENTITY": "for my keys"})]),
    ("check on the baby", [("INSPECTING", {"GROUND": "the baby"})]),
    ("switch the light on in the bathroom",
     [("CHANGE_OPERATIONAL_STATE", {"DEVICE": "the light", "OPERATIONAL_STATE": "on", "PLACE": "in the bathroom"})]),
    ("put it down on the table", [("PLACING", {"THEME": "it", "GOAL": "on the table"})]),
    ("move the chair closer to the table", [("BRINGING", {"THEME": "the chair", "GOAL": "closer to the table"})]),
    ("would you be so kind as to close the window", [("CLOSURE", {"CONTAINER_PORTAL": "the window"})]),
    ("make your way to the front door", [("MOTION", {"GOAL": "to the front door"})]),
])
def test_phrasings_other_speakers_use(text, frames):
    assert frames_of(text) == frames
