"""The dialogue: pending questions, answers, reports, and an unchanged KB."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from kb.store import WorldKB
from kb.terms import Var, term
from semmap.dialogue import Dialogue

ROOT = Path(__file__).resolve().parents[2]


def _fill(kb):
    for f in [("area", "phdRoom"), ("label", "phdRoom", "phd room"),
              ("topo_node", "n1", "dynamic", term("pose", 3.2, 4.1, 0.0), "phdRoom"),
              ("area", "lab"), ("label", "lab", "lab"),
              ("topo_node", "n2", "dynamic", term("pose", 8.0, 1.0, 0.0), "lab"),
              ("area", "office"), ("label", "office", "office"),
              ("topo_node", "n3", "dynamic", term("pose", 1.0, 1.0, 0.0), "office"),
              ("object", "printer1", term("pose", 8.5, 1.5, 0.0), []), ("instance_of", "printer1", "Printer"),
              ("in_area", "printer1", "lab"),
              ("object", "printer2", term("pose", 1.5, 1.5, 0.0), []), ("instance_of", "printer2", "Printer"),
              ("in_area", "printer2", "office"), ("subclass_of", "Printer", "Object")]:
        kb.assert_(term(*f))


@pytest.fixture
def kb(tmp_path):
    kb = WorldKB.open(tmp_path / "w", create=True)
    _fill(kb)
    yield kb
    kb.close()


def snapshot(kb):
    return sorted(str(a) for a in kb.query(term("label", Var("S"), Var("P"))))


def test_motion_reports_target_and_pose(kb):
    turn = Dialogue(kb).handle("go to the phd room")
    assert turn.reply == "Going to the phd room at (3.20, 4.10)." and turn.action == "GO_TO"


def test_yes_accepts_the_offered_label(kb):
    d = Dialogue(kb)
    assert d.handle("go to the phb room").reply == "Do you mean the phd room?"
    assert d.handle("yes").reply.startswith("Going to the phd room")


def test_no_drops_the_command(kb):
    d = Dialogue(kb)
    d.handle("go to the phb room")
    assert d.handle("no").action == "CANCEL" and d.pending is None


def test_ambiguous_answer_by_area_picks_the_candidate(kb):
    d = Dialogue(kb)
    assert "lab" in d.handle("go to the printer").reply
    assert "(8.50, 1.50)" in d.handle("the one in the lab").reply


def test_ambiguous_answer_no_it_is_in_the_office(kb):
    d = Dialogue(kb)
    d.handle("go to the printer")
    assert "(1.50, 1.50)" in d.handle("no, it is in the office").reply


def test_manipulation_is_refused_with_a_reason(kb):
    assert "cannot bring" in Dialogue(kb).handle("bring me the book").reply


def test_hostile_line_gets_a_reply_and_changes_nothing(kb):
    before = snapshot(kb)
    turn = Dialogue(kb).handle("go to the x), halt, (true")
    assert turn.action == "NOT_UNDERSTOOD" and snapshot(kb) == before


def test_turn_json_has_the_documented_keys(kb):
    data = Dialogue(kb).handle("go to the lab").to_json()
    assert set(data) == {"utterance", "frames", "grounding", "action", "reply"}
    assert data["grounding"][0]["goal"] == "position(lab,Pose)"


def test_run_script_prints_transcript_and_leaves_world_unchanged(tmp_path):
    world = tmp_path / "w"
    kb = WorldKB.open(world, create=True)
    _fill(kb)
    kb.save()
    kb.close()
    before = {p.name: p.read_bytes() for p in world.iterdir() if p.is_file()}
    script = tmp_path / "s.txt"
    script.write_text("# comment\ngo to the printer\nthe one in the lab\n?- position(lab, P)\n", encoding="utf-8")
    out = subprocess.run([sys.executable, "-m", "semmap.cli", "run", "-w", str(world), str(script), "--json"],
                         cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    turns = [json.loads(line) for line in out.stdout.splitlines()]
    assert [t["utterance"] for t in turns] == ["go to the printer", "the one in the lab", "?- position(lab, P)"]
    assert turns[1]["reply"].startswith("Going to the printer") and "8.50" in turns[1]["reply"]
    after = {p.name: p.read_bytes() for p in world.iterdir() if p.is_file()}
    assert after == before


# ----- the fallback's proposals: asked first, acted on only after "yes" ------------------

BEYOND_LAB = "could you possibly wander over into the lab"


def test_a_proposal_is_asked_before_acting(kb):
    d = Dialogue(kb)
    turn = d.handle(BEYOND_LAB)
    assert turn.action == "PROPOSE" and turn.question
    assert turn.reply.endswith("Do you want me to wander over into the lab?")
    assert turn.frames[0].proposed and d.proposal is not None


def test_yes_carries_out_the_proposal(kb):
    d = Dialogue(kb)
    d.handle(BEYOND_LAB)
    turn = d.handle("yes")
    assert turn.action == "GO_TO" and turn.reply == "Going to the lab at (8.00, 1.00)."
    assert d.proposal is None and not turn.frames[0].proposed


def test_no_drops_the_proposal_and_does_nothing(kb):
    d = Dialogue(kb)
    d.handle(BEYOND_LAB)
    turn = d.handle("no")
    assert turn.action == "CANCEL" and d.proposal is None


def test_a_new_command_instead_of_an_answer_drops_the_proposal(kb):
    d = Dialogue(kb)
    d.handle(BEYOND_LAB)
    turn = d.handle("go to the office")
    assert turn.action == "GO_TO" and "(1.00, 1.00)" in turn.reply and d.proposal is None


def test_a_proposal_the_robot_cannot_do_anyway_is_refused_without_asking(kb):
    turn = Dialogue(kb).handle("could you possibly fetch the newspaper")
    assert turn.action == "UNSUPPORTED" and "cannot bring" in turn.reply


def test_a_proposal_changes_nothing_in_the_kb(kb):
    before = snapshot(kb)
    d = Dialogue(kb)
    d.handle(BEYOND_LAB)
    d.handle("yes")
    assert snapshot(kb) == before


def test_the_robot_moves_only_after_the_user_confirms_a_proposal(tmp_path):
    from semmap.cli_mapping import init_example
    from semmap.robot import RobotSession
    world = tmp_path / "world"
    init_example(world, "office")
    kb = WorldKB.open(world)
    try:
        s = RobotSession(kb)
        s.start()
        start = (s.sim.x, s.sim.y)
        asked = s.handle(BEYOND_LAB)
        assert asked.action == "PROPOSE" and (s.sim.x, s.sim.y) == start
        done = s.handle("yes")
        assert done.reply.startswith("I am in the lab") and s.sm.area_of(s.sim.x, s.sim.y) == "laboratory"
    finally:
        kb.close()


def test_parse_cli_marks_a_proposal(tmp_path):
    out = subprocess.run([sys.executable, "-m", "semmap.cli", "parse", BEYOND_LAB, "--json"],
                         cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["frames"][0]["proposed"] is True
    strict = subprocess.run([sys.executable, "-m", "semmap.cli", "parse", BEYOND_LAB, "--strict"],
                            cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert strict.returncode == 2 and "cannot understand" in strict.stderr


def test_a_later_command_with_a_verb_no_frame_has_is_said_not_done(kb):
    before = snapshot(kb)
    turn = Dialogue(kb).handle("go to the phd room and clean the mirror")
    assert turn.action == "GO_TO" and [f.name.value for f in turn.frames] == ["MOTION"]
    assert turn.reply == "Going to the phd room at (3.20, 4.10). I don't know how to clean the mirror."
    assert snapshot(kb) == before


def test_parse_cli_lists_the_commands_no_frame_has(tmp_path):
    out = subprocess.run([sys.executable, "-m", "semmap.cli", "parse", "go to the hall and water the plant", "--json"],
                         cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout) == {"frames": [{"frame": "MOTION", "lexical_unit": "go",
                                                  "elements": {"GOAL": "to the hall"}}],
                                      "unknown": ["water the plant"]}


def test_bringing_the_speaker_is_going_there_and_bringing_a_thing_is_refused(kb):
    d = Dialogue(kb)
    assert d.handle("take me to the phd room").reply == "Come with me. Going to the phd room at (3.20, 4.10)."
    assert d.handle("lead us to the lab").action == "GO_TO"
    assert d.handle("take the printer to the lab").reply.startswith("I cannot bring things")


def test_go_to_with_nothing_after_it_asks_where(kb):
    d = Dialogue(kb)
    assert d.handle("go to the").reply == "Where should I go? Tell me the place's name."
    assert d.handle("the phd room").reply.startswith("Going to the phd room")


@pytest.mark.parametrize("text, start", [("hello robot", "Hello!"), ("Thanks!", "You're welcome."),
                                         ("what can you do?", "I can go to a place"), ("help", "I can go to a place"),
                                         ("bye", "Goodbye!")])
def test_greetings_thanks_and_help_get_a_reply_not_i_did_not_understand(kb, text, start):
    turn = Dialogue(kb).handle(text)
    assert turn.reply.startswith(start) and turn.action == "NONE"


def test_a_greeting_before_a_command_does_not_hide_the_command(kb):
    assert Dialogue(kb).handle("hello, go to the phd room").action == "GO_TO"


def test_the_nearest_thing_is_the_one_nearest_the_robot_or_the_place_said(kb):
    kb.assert_(term("robot_pose", term("pose", 1.0, 1.0, 0.0)))
    d = Dialogue(kb)
    assert d.handle("where is the nearest printer?").reply.startswith("The printer2 in the office is in the office")
    assert d.handle("which is the closest printer to the lab?").reply.startswith(
        "The closest printer to the lab is the printer1")
    assert d.handle("go to the closest printer").reply.endswith("at (1.50, 1.50).")  # printer2's pose


def test_a_where_question_no_rule_takes_is_never_a_statement_about_where(kb):
    from grammars.parser import parse
    (f,) = parse("where is the nearest printer to the lab")
    assert f.question and f.name.value == "LOCATING"
    (f,) = parse("what is the distance from the lab to the office")
    assert (f.name.value, f.get("SOURCE"), f.get("GOAL")) == ("DISTANCE", "from the lab", "to the office")


def test_where_a_thing_was_before_is_read_from_its_history(kb):
    d = Dialogue(kb)
    assert d.handle("has printer1 moved?").reply.startswith("No: as far as I know, the printer")
    kb.assert_(term("object_history", "printer1", term("pose", 1.0, 1.2, 0.0), 1797552203.0))
    reply = d.handle("where was printer1 before?").reply
    assert reply.startswith("The printer") and "was at (1.0, 1.2), until it was moved at " in reply  # no cells: no room
    assert "it is now in the lab at (8.5, 1.5)" in reply
    assert d.handle("has printer1 moved?").reply.startswith("Yes: the printer")
