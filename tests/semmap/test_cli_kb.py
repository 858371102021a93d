"""The KB sub-commands of the CLI: init, query, assert, retract, save, repl."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path

import pytest

from semmap.cli import main
from semmap.repl import Repl

ROOT = Path(__file__).resolve().parents[2]


def run(*argv: str) -> int:
    return main(list(argv))


@pytest.fixture
def w(tmp_path):
    path = tmp_path / "w"
    assert run("init", "-w", str(path)) == 0
    assert run("assert", "-w", str(path), "area(phdRoom)") == 0
    assert run("assert", "-w", str(path), "area_tag(phdRoom, pose(1.0, 2.0, 0.0))") == 0
    return str(path)


def test_query_prints_like_the_toplevel(w, capsys):
    capsys.readouterr()
    assert run("query", "-w", w, "position(phdRoom, P)") == 0
    assert capsys.readouterr().out == "P = pose(1.0, 2.0, 0.0).\n"


def test_query_json_and_limit(w, capsys):
    run("assert", "-w", w, "area(lab)")
    capsys.readouterr()
    assert run("query", "-w", w, "area(A)", "--json", "--limit", "1") == 0
    assert json.loads(capsys.readouterr().out) == [{"A": "phdRoom"}]
    assert run("query", "-w", w, "area_tag(A, P)", "--json") == 0
    assert json.loads(capsys.readouterr().out) == [{"A": "phdRoom", "P": {"pose": [1.0, 2.0, 0.0]}}]


def test_query_with_no_answer_exits_1(w, capsys):
    assert run("query", "-w", w, "area(kitchen)") == 1
    assert capsys.readouterr().out.strip() == "false."


def test_bad_goal_is_one_line_exit_2(w, capsys):
    assert run("query", "-w", w, "area(X") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Syntax error" in err


def test_missing_world_is_one_line_exit_2(tmp_path, capsys):
    assert run("query", "-w", str(tmp_path / "none"), "area(X)") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "semmap init" in err


def test_damaged_world_is_one_line_exit_2(w, capsys):
    run("save", "-w", w)
    Path(w, "world.pl").write_text("area(lab).\narea(kitchen\n")
    assert run("query", "-w", w, "area(X)") == 2
    assert "damaged" in capsys.readouterr().err


def test_hostile_fact_is_stored_as_data(w, tmp_path, capsys):
    marker = tmp_path / "pwned"
    fact = f"label(door1, 'x), shell(\\'touch {marker}\\'), (true')"
    assert run("assert", "-w", w, fact) == 0
    capsys.readouterr()
    assert run("query", "-w", w, "label(door1, L)", "--json") == 0
    assert json.loads(capsys.readouterr().out) == [{"L": f"x), shell('touch {marker}'), (true"}]
    assert not marker.exists()


def test_assert_of_a_rule_or_derived_predicate_is_refused(w, capsys):
    assert run("assert", "-w", w, "position(a, b)") == 2
    assert "derived" in capsys.readouterr().err
    assert run("assert", "-w", w, "area(X)") == 2


def test_retract_and_retract_all(w, capsys):
    run("assert", "-w", w, "area(lab)")
    assert run("retract", "-w", w, "area(lab)") == 0
    assert run("retract", "-w", w, "area(lab)") == 1
    assert run("retract", "-w", w, "--all", "area(_)") == 0
    assert run("query", "-w", w, "area(_)") == 1


def test_init_refuses_a_non_empty_folder(w, capsys):
    assert run("init", "-w", w) == 2
    assert "--force" in capsys.readouterr().err


def test_repl_answers_one_at_a_time_and_plain_language_goes_to_handler(w):
    from kb.store import WorldKB

    out = io.StringIO()
    replies = iter([";", ""])
    with WorldKB.open(w) as kb:
        repl = Repl(kb, out=out, ask_more=lambda: next(replies), plain=lambda line: f"heard: {line}")
        repl.feed("?- member(X, [1, 2, 3]).")
        repl.feed("go to the lab")
        repl.feed("?- area(")
        repl.feed("A).")
        assert repl.feed("halt.") is False
    text = out.getvalue()
    assert "X = 1 " in text and "X = 2 " in text and "X = 3" not in text
    assert "heard: go to the lab" in text
    assert "A = phdRoom." in text


def test_repl_completes_predicates_and_atoms(w):
    from kb.store import WorldKB

    with WorldKB.open(w) as kb:
        assert "phdRoom" in kb.completions("phd")
        assert "position" in kb.completions("posi")


def test_repl_runs_from_a_pipe(w):
    script = "?- area(A).\nhalt.\n"
    out = subprocess.run([sys.executable, "-m", "semmap.cli", "repl", "-w", w], input=script,
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "A = phdRoom." in out.stdout
