"""`semmap demo`, `semmap run` on the robot, and a crash in mid-tour."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path


from kb.store import WorldKB
from kb.terms import Var, term
from semmap.cli import main

ROOT = Path(__file__).resolve().parents[2]


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


def test_demo_runs_the_office_tour_and_writes_pictures_and_the_world(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    for said in ("robot: I don't know where the printer is. Can you show me?", "robot: Is this the printer?",
                 "robot: Thank you: I added the printer (printer1)", "The window is closed.",
                 "robot: I am home."):
        assert said in printed
    for png in ("before/overview.png", "before/cells.png", "after/overview.png", "after/cells.png", "tour.png"):
        assert (out / png).stat().st_size > 1000
    assert (out / "transcript.txt").read_text() in printed
    with WorldKB.open(out / "world", readonly=True) as kb:
        assert kb.ask(term("instance_of", "printer1", "Printer"))
        assert kb.ask(term("instance_of", "fireExtinguisher1", "FireExtinguisher"))
        assert len(kb.query(term("object_history", "printer1", Var("P"), Var("T")))) == 2
        assert kb.query_one(term("robot_pose", Var("P"))) is not None
    assert (out / "world" / "journal.pl").read_text() == ""   # saved: all in the snapshot


def test_home_tour_tags_the_fireplace_and_goes_to_it(tmp_path, capsys):
    from semmap.cli_mapping import init_example
    world = tmp_path / "home"
    init_example(world, "home")
    assert main(["run", "-w", str(world), str(ROOT / "examples" / "home" / "tour.txt")]) == 0
    printed = capsys.readouterr().out
    assert "robot: Is this the fireplace?" in printed
    assert "robot: I am at the fireplace" in printed


def test_run_json_prints_one_object_a_turn(office, tmp_path, capsys):
    script = tmp_path / "s.txt"
    script.write_text("# a comment\ngo to the lab\n?- robot_pose(P)\n")
    assert main(["run", "-w", str(office), "--json", str(script)]) == 0
    turns = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [t["action"] for t in turns] == ["WELCOME", "GO_TO", "QUERY"]
    assert turns[1]["reply"].startswith("I am in the lab")


def test_run_with_a_missing_script_leaves_the_world_as_it_was(office, tmp_path, capsys):
    before = _snapshot(office)
    assert main(["run", "-w", str(office), str(tmp_path / "nope.txt")]) == 2
    assert "cannot read script" in capsys.readouterr().err
    assert _snapshot(office) == before


def test_run_with_an_invalid_plan_is_one_line_and_leaves_the_world(office, tmp_path, capsys):
    plan = tmp_path / "bad.pnml"
    plan.write_text("<pnml><net id='n'><place id='p'><name><text>Dance</text></name></place></net></pnml>")
    script = tmp_path / "s.txt"
    script.write_text("go to the lab\n")
    before = _snapshot(office)
    assert main(["run", "-w", str(office), "--plan", str(plan), str(script)]) == 2
    err = capsys.readouterr().err.strip()
    assert "unknown action or state 'Dance'" in err and len(err.splitlines()) == 1
    assert _snapshot(office) == before


def test_crash_in_mid_tour_loses_no_confirmed_knowledge(office):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "semmap.cli", "run", "-w", str(office), "-"],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, cwd=str(ROOT), env=env)
    try:
        for line in ["go to the printer", "yes", "[walks to printer1]", "[points at printer1]",
                     "this is the printer", "yes"]:
            proc.stdin.write(line + "\n")
        proc.stdin.flush()
        seen = []
        for out in proc.stdout:
            seen.append(out)
            if out.startswith("robot: Thank you: I added the printer"):
                break
        assert seen and seen[-1].startswith("robot: Thank you: I added the printer"), "".join(seen)
        os.kill(proc.pid, signal.SIGKILL)    # mid-tour: the robot waits for the next line
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    with WorldKB.open(office) as kb:
        assert kb.ask(term("instance_of", "printer1", "Printer"))
        cells = kb.query(term("cell", Var("I"), Var("B"), Var("A"), Var("O"), Var("D")))
        assert any("printer1" in c["O"] for c in cells)
        pose = kb.query_one(term("robot_pose", Var("P")))["P"]
        assert pose.args[0] > 12.0              # it stands in the lab, by the printer
        from semmap.robot import RobotSession
        s = RobotSession(kb)
        assert s.handle("go to the printer").reply.startswith("I am at the printer")


def test_run_in_a_world_without_a_map_only_reports(tmp_path, capsys):
    world = tmp_path / "empty"
    assert main(["init", "-w", str(world)]) == 0
    script = tmp_path / "s.txt"
    script.write_text("follow me\n")
    assert main(["run", "-w", str(world), str(script)]) == 0
    assert "robot: Following you." in capsys.readouterr().out
