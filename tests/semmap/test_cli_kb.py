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


@pytest.mark.parametrize("goal, shown", [
    ("findall(A, area(A), L)", "L = [phdRoom]."),        # a variable left free is not shown
    ("X = Y", "X = Y."),                                 # two names of one variable
    ("length(L, 2)", "L = [_, _]."),                     # free variables of no name
    ("X = f(_, _Q, _Q)", "X = f(_, _Q, _Q)."),           # a hidden name still names its variable
    ("X = f(A, B, A), B = c", "X = f(A, c, A),\nB = c."),
])
def test_free_variables_show_as_swipl_shows_them(w, capsys, goal, shown):
    capsys.readouterr()
    assert run("query", "-w", w, goal) == 0
    assert capsys.readouterr().out == shown + "\n"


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


# ---------------------------------------------------------------- the sandbox, limits (issue 13)

HOSTILE = ["shell('touch {m}')", "exclude(shell, ['touch {m}'], _)", "G = shell('touch {m}'), call(G)",
           "process_create(path(touch), ['{m}'], [])", "open('{m}', write, S), close(S)", "consult('{m}')",
           "halt", "system:halt", "not(halt)", "findall(x, (X = halt, X), _)", "G = halt, call(G)",
           "exclude(retract, [area(phdRoom)], _)", "assertz(area(q))", "system:assertz(area(q))"]


def _hostile(marker: Path) -> list[str]:
    return [g.replace("{m}", str(marker)) for g in HOSTILE]


def _files(w: str) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(Path(w).iterdir()) if p.is_file()}


def test_query_refuses_every_injection_and_runs_none(w, tmp_path, capsys):
    marker = tmp_path / "pwned"
    before = _files(w)
    for goal in _hostile(marker):
        assert run("query", "-w", w, goal) == 2, goal
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "refused" in err, (goal, err)
    assert not marker.exists() and _files(w) == before


def test_the_repl_refuses_injections_and_journals_its_own_changes(w, tmp_path):
    marker = tmp_path / "pwned"
    out = io.StringIO()
    repl = Repl(_open(w), out=out, plain=lambda line: "")
    # `?- halt.` is how one leaves; changes are journaled in a REPL that holds the world
    goals = [g for g in _hostile(marker) if g != "halt" and "assert" not in g and "retract" not in g]
    for goal in goals:
        assert repl.feed(f"?- {goal}.")
    assert not marker.exists()
    assert out.getvalue().count("error: refused") == len(goals)
    repl.feed("?- assertz(area(kitchen)).")  # journaled, like `semmap assert`
    repl.feed("?- exclude(retract, [area(phdRoom)], _).")
    repl.feed("?- system:assertz(area(q)).")
    repl.kb.close()
    journal = (Path(w) / "journal.pl").read_text()
    assert "a(area(kitchen))" in journal and "r(area(phdRoom))" in journal and "area(q)" not in journal


def _open(w):
    from kb.store import WorldKB
    return WorldKB.open(w)


def test_a_script_query_is_sandboxed_and_time_limited(w, tmp_path, capsys):
    marker = tmp_path / "pwned"
    script = tmp_path / "s.txt"
    script.write_text("".join(f"?- {g}.\n" for g in _hostile(marker)) + "?- repeat, fail.\n?- area(X).\n")
    capsys.readouterr()
    assert run("run", "-w", w, str(script), "--timeout", "0.5") == 0
    replies = [line for line in capsys.readouterr().out.splitlines() if line.startswith("robot:")]
    assert all("error: refused" in r for r in replies[:len(HOSTILE)]), replies
    assert "time limit of 0.5 s" in replies[-2] and replies[-1] == 'robot: [{"X": "phdRoom"}]'
    assert not marker.exists()


def test_unsafe_runs_the_full_toplevel_and_help_says_so(w, capsys):
    assert run("query", "-w", w, "atom_length(abc, N), format(atom(A), '~w', [N])", "--unsafe") == 0
    assert run("query", "-w", w, "tab(1)") == 2 and "refused" in capsys.readouterr().err
    assert run("query", "-w", w, "tab(1)", "--unsafe") == 0
    with pytest.raises(SystemExit):
        run("query", "--help")
    assert "--unsafe" in capsys.readouterr().out


def test_query_timeout_stops_a_goal_with_exit_2(w, capsys):
    assert run("query", "-w", w, "repeat, fail", "--timeout", "0.3") == 2
    assert "time limit of 0.3 s" in capsys.readouterr().err


def test_query_json_never_prints_infinity_or_nan(w, capsys):
    capsys.readouterr()
    assert run("query", "-w", w, "member(X, [inf, nan, 1.5]), Y is -X", "--json") == 0
    text = capsys.readouterr().out
    assert "Infinity" not in text and "NaN" not in text.replace("1.5NaN", "")
    assert [a["Y"] for a in json.loads(text)] == ["-1.0Inf", "1.5NaN", -1.5]


def test_invalid_utf8_arguments_are_one_line_exit_2(w, capsys):
    bad = b"area(\xff)".decode("utf-8", "surrogateescape")
    for argv in (["query", "-w", w, bad], ["assert", "-w", w, bad], ["query", "-w", bad, "true"]):
        assert run(*argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "not valid UTF-8" in err


# ---------------------------------------------------------------- init (issue 13)

def test_init_refuses_while_another_process_holds_the_world(w, capsys):
    holder = subprocess.Popen([sys.executable, "-c", "import sys, time\nfrom kb.store import WorldKB\n"
                               f"kb = WorldKB.open({w!r})\nprint('held', flush=True)\ntime.sleep(60)"],
                              cwd=ROOT, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        before = _files(w)
        assert run("init", "-w", w, "--force") == 2
        assert "another process" in capsys.readouterr().err
        assert _files(w) == before
    finally:
        holder.kill()
        holder.wait()


def test_init_force_replaces_only_a_semmap_world(tmp_path, w, capsys):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work")
    (mine / "world.pl").write_text("my own prolog\n")
    assert run("init", "-w", str(mine), "--force") == 2
    assert "not a semmap world" in capsys.readouterr().err
    assert (mine / "thesis.tex").read_text() == "years of work"
    assert run("init", "-w", w, "--force") == 0  # a world: replaced by an empty one
    assert run("query", "-w", w, "area(X)") == 1


def test_init_in_the_current_folder(tmp_path, monkeypatch, capsys):
    here = tmp_path / "here"
    here.mkdir()
    monkeypatch.chdir(here)
    assert run("init", "-w", ".") == 0
    assert run("assert", "-w", ".", "area(lab)") == 0
    assert run("init", "-w", ".", "--force") == 0
    assert run("query", "-w", ".", "area(X)") == 1 and Path.cwd() == here


def test_export_dash_writes_to_standard_output(w, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    capsys.readouterr()
    assert run("export", "-w", w, "-", "--format", "nt") == 0
    assert "phdRoom" in capsys.readouterr().out and not (tmp_path / "-").exists()


def test_semicolons_after_a_piped_goal_are_not_plain_language(w):
    # From a pipe every answer is printed at once; a script typing ';' for the next answers,
    # as at swipl's toplevel, got "I did not understand" for each of them.
    script = "?- member(X, [1, 2]).\n;\n;\n?- area(A).\n;\nhello there\n;\nhalt.\n"
    out = subprocess.run([sys.executable, "-m", "semmap.cli", "repl", "-w", w], input=script,
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "X = 1 ;" in out.stdout and "X = 2." in out.stdout and "A = phdRoom." in out.stdout
    # The greeting is answered; only the ';' after it, where no goal came before, is not understood.
    assert "Hello!" in out.stdout and out.stdout.count("I did not understand") == 1, out.stdout


def test_a_semicolon_at_an_interactive_prompt_is_still_read_as_a_line(w):
    from kb.store import WorldKB

    out = io.StringIO()
    with WorldKB.open(w) as kb:
        repl = Repl(kb, out=out, ask_more=lambda: "", plain=lambda line: f"heard: {line}")
        repl.feed("?- area(A).")
        repl.feed(";")
    assert "heard: ;" in out.getvalue()
