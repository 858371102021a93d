"""The project's own command set (tests/grammars/commands.jsonl): everyday phrasings, written
for this project (not taken from HuRIC), with the frames and elements each must give."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from grammars.fallback import propose
from grammars.parser import parse

COMMANDS = [json.loads(line) for line in
            (Path(__file__).resolve().parent / "commands.jsonl").read_text(encoding="utf-8").splitlines()
            if line.strip()]


def _gold(row: dict) -> list[tuple[str, dict]]:
    return [(f["frame"], f["elements"]) for f in row["frames"]]


@pytest.mark.parametrize("row", COMMANDS, ids=[r["text"] for r in COMMANDS])
def test_everyday_command_gives_its_frames_and_elements(row):
    assert [(f.name.value, dict(f.elements)) for f in parse(row["text"])] == _gold(row)


def test_the_command_set_covers_every_phenomenon_with_many_sentences():
    phenomena = {r["phenomenon"] for r in COMMANDS}
    assert len(COMMANDS) >= 150 and len(phenomena) >= 15


def test_the_fallback_alone_is_rarely_wrong_on_the_command_set():
    # the heuristic without any grammar: a proposal is confirmed by the user, so it must be right
    # when it is made (precision), and it should be made for most commands (recall)
    made = right = 0
    for row in COMMANDS:
        frames = propose(row["text"], clauses_by_grammar=False)
        made += bool(frames)
        right += bool(frames) and [f.name.value for f in frames] == [f["frame"] for f in row["frames"]]
    assert right / made >= 0.95 and right / len(COMMANDS) >= 0.8
