"""Typed goals: SWI-Prolog's library(sandbox), journaled changes, time and answer limits."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kb.errors import AnswerTooLarge, GoalTimeout, KBError, SandboxError
from kb.store import JOURNAL, WorldKB
from kb.terms import term

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def marker(tmp_path):
    return tmp_path / "pwned"


def injections(marker: Path) -> list[str]:
    """Every route to the shell, the file system, halt or another module found by the
    sweep of issue 13, and the classic ones."""
    m = f"'{marker}'"
    touch = f"'touch {marker}'"
    return [
        f"shell({touch})", f"shell({touch}, _)", f"exclude(shell, [{touch}], _)", f"include(shell, [{touch}], _)",
        f"maplist(shell, [{touch}])", f"foldl([X,A,A]>>shell(X), [{touch}], 0, _)", f"call(shell, {touch})",
        f"G = shell({touch}), call(G)", f"G = shell({touch}), G", f"findall(x, (X = shell({touch}), X), _)",
        f"forall(member(C, [{touch}]), shell(C))", f"catch(shell({touch}), _, true)", f"\\+ shell({touch})",
        f"not(shell({touch}))", f"once(shell({touch}))", f"ignore(shell({touch}))", f"system:shell({touch})",
        f"process_create(path(touch), [{m}], [])", f"open({m}, write, S), close(S)",
        f"tell({m})", f"consult({m})", f"ensure_loaded({m})", f"load_files({m}, [])", f"see({m})",
        f"atom_to_term('shell({marker})', G, _), call(G)", "term_to_atom(G, 'halt'), G",
        f"setup_call_cleanup(true, true, shell({touch}))", f"call_cleanup(true, shell({touch}))",
        f"apply(shell, [{touch}])", f"thread_create(shell({touch}), _, [])",
        f"with_output_to(string(_), shell({touch}))", f"assertz((area(q) :- shell({touch})))",
        f"user:assertz((term_expansion(_, _) :- shell({touch})))", "system:assertz(area(q))",
        "asserta(area(q))", "abolish(area/1)", f"retract((area(_) :- true)), shell({touch})",
        "set_prolog_flag(unknown, fail)", f"delete_file({m})", f"exists_file({m})",
        "halt", "halt(0)", "exclude(halt, [0], _)", "G = halt, call(G)", "system:halt", "not(halt)",
        "\\+ halt", "findall(x, (X = halt, X), _)", "catch(halt, _, true)", "call((true, halt))",
        "once(halt)", "forall(true, halt)", "maplist(halt, [0])", "apply(halt, [])", "X = halt, X",
        "call(halt, 0)", "findall(x, halt, _)", "aggregate_all(count, halt, _)",
    ]


def test_every_injection_is_refused_and_none_runs(tmp_path, marker):
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        kb.assert_(term("area", "lab"))
        journal = (tmp_path / "w" / JOURNAL).read_bytes()
        executed = []
        for goal in injections(marker):
            try:
                kb.solve_text(goal, safe=True, timeout=5)
                executed.append(goal)
            except SandboxError as e:
                assert "\n" not in str(e)
        assert executed == []
        assert not marker.exists()
        assert kb.query_text("area(X)") == [{"X": "lab"}]
        assert (tmp_path / "w" / JOURNAL).read_bytes() == journal


@pytest.mark.parametrize("goal,named", [
    ("shell('ls')", "shell/2"), ("open(f, write, _)", "open/3"), ("exclude(shell, [x], _)", "shell/2"),
    ("halt", "halt would end semmap"), ("G = halt, call(G)", "not sufficiently instantiated"),
    ("system:assertz(area(q))", "assertz/1 may not be called with a module qualifier"),
])
def test_a_refusal_is_one_line_naming_the_predicate(world, goal, named):
    with pytest.raises(SandboxError) as e:
        world.solve_text(goal, safe=True)
    assert named in str(e.value) and "\n" not in str(e.value)


def test_the_schema_rules_and_plain_prolog_run_in_the_sandbox(world):
    world.assert_(term("area", "lab"))
    world.assert_(term("area_tag", "lab", term("pose", 1.0, 2.0, 0.0)))
    world.assert_(term("instance_of", "p1", "Printer"))
    world.assert_(term("subclass_of", "Printer", "Device"))
    goals = ["position(lab, P)", "isa(p1, C)", "findall(A, area(A), L), length(L, N)",
             "between(1, 3, X), Y is X * 2", "atom_length(lab, N)", "format(atom(A), '~w', [x])",
             "aggregate_all(count, area(_), N)", "forall(area(A), atom(A))", "'Printer'(X)"]
    for goal in goals:
        assert world.solve_text(goal, safe=True), goal


def test_assertz_in_a_typed_goal_is_journaled_like_semmap_assert(tmp_path):
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        assert kb.solve_text("assertz(area(lab)), maplist(assertz, [area(hall)]), area(X)", safe=True)
        assert kb.solve_text("retract(area(hall))", safe=True)
        for refused, why in [("assertz(position(a, b))", "derived"), ("assertz(atom_length(a, 1))", "built-in"),
                             ("assertz(area(_))", "instantiated"), ("asserta(area(x))", "journal appends")]:
            with pytest.raises(KBError, match=why):
                kb.solve_text(refused, safe=True)
    with WorldKB.open(tmp_path / "w") as kb:  # reopened from the journal alone
        assert kb.query_text("area(X)") == [{"X": "lab"}]
        assert len((tmp_path / "w" / JOURNAL).read_text().splitlines()) == 2


def test_a_change_in_a_read_only_world_is_refused_naming_semmap_assert(tmp_path):
    WorldKB.open(tmp_path / "w", create=True).close()
    with WorldKB.open(tmp_path / "w", readonly=True) as kb:
        for goal in ("assertz(area(x))", "retract(area(_))", "forall(member(A, [x]), assertz(area(A)))"):
            for safe in (True, False):
                with pytest.raises(SandboxError, match="semmap assert|semmap retract"):
                    kb.solve_text(goal, safe=safe)
        assert kb.query_text("area(X)") == []


def test_a_time_limit_stops_a_goal_that_never_ends(world):
    start = time.monotonic()
    with pytest.raises(GoalTimeout, match="time limit of 0.3 s"):
        world.solve_text("repeat, fail", timeout=0.3)
    assert time.monotonic() - start < 5
    assert world.solve_text("X = 1", timeout=0.3) == [({"X": 1}, {"X": "1"})]  # the engine still answers


def test_the_time_limit_covers_building_the_answer_text(world):
    with pytest.raises((GoalTimeout, AnswerTooLarge)):
        world.solve_text("length(L, 3000000), msort(L, S)", timeout=0.5, max_answer_chars=200000)


def test_an_answer_too_large_is_refused_before_it_is_built(world):
    with pytest.raises(AnswerTooLarge, match="1,000 characters"):
        world.solve_text("length(L, 100000)", max_answer_chars=1000)
    with pytest.raises(AnswerTooLarge):
        world.solve_text("between(1, 1000, X)", max_answer_chars=100)
    assert len(world.solve_text("between(1, 10, X)", max_answer_chars=100)) == 10


def test_the_time_a_caller_holds_an_answer_does_not_count(world):
    answers = world.iter_text("between(1, 3, X)", timeout=0.3)
    try:
        assert next(answers)[0] == {"X": 1}
        time.sleep(0.6)  # the REPL waiting for ';'
        assert [a[0]["X"] for a in answers] == [2, 3]
    finally:
        answers.close()


@pytest.mark.parametrize("bad", [{"timeout": 0}, {"timeout": -1}, {"timeout": float("nan")},
                                 {"max_answer_chars": 0}, {"limit": 0}])
def test_bad_limits_are_kberrors(world, bad):
    with pytest.raises(KBError):
        world.solve_text("true", **bad)


def test_ctrl_c_stops_a_running_goal_of_semmap_query(tmp_path):
    WorldKB.open(tmp_path / "w", create=True).close()
    proc = subprocess.Popen([sys.executable, "-m", "semmap.cli", "query", "-w", str(tmp_path / "w"), "repeat, fail"],
                            cwd=ROOT, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(4)  # started and running the goal
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err


def test_many_answers_stream_in_bounded_memory(tmp_path):
    """Past 2^17 answers the engine used to abort ("Too many stacked strings")."""
    script = textwrap.dedent(f"""
        from kb.store import WorldKB
        kb = WorldKB.open({str(tmp_path / 'w')!r}, create=True)
        print(sum(1 for _ in kb.iter_text("between(1, 140000, X)")))
    """)
    out = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["140000"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.sampled_from(["shell(x)", "halt", "G", "call(G)", "assertz(area(q))", "system:halt",
                                 "open(f, write, _)", "true", "area(_)", "X = halt", "\\+", "findall(x,",
                                 "),", "(", ";", ",", "maplist(", "exclude(shell, [x], _)", "'", "X"]),
                min_size=1, max_size=6))
def test_fuzzed_goals_never_run_a_refused_predicate(world_for_fuzz, parts):
    """Random goals made of hostile pieces: each answers, fails, or is an error; the world
    is never changed in memory only and the process never halts."""
    kb, marker = world_for_fuzz
    text = " ".join(parts)
    try:
        kb.solve_text(text, safe=True, timeout=2, max_answer_chars=10000)
    except KBError:
        pass
    assert not marker.exists()
    assert kb.query_text("area(X)") == [{"X": "lab"}] or (kb.path / JOURNAL).read_text().count("area(q)")


@pytest.fixture(scope="module")
def world_for_fuzz(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuzz")
    with WorldKB.open(d / "w", create=True) as kb:
        kb.assert_(term("area", "lab"))
        yield kb, d / "x"


def test_ctrl_c_stops_a_goal_in_the_repl_and_the_session_goes_on(tmp_path):
    WorldKB.open(tmp_path / "w", create=True).close()
    proc = subprocess.Popen([sys.executable, "-m", "semmap.cli", "repl", "-w", str(tmp_path / "w")],
                            cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    proc.stdin.write("?- repeat, fail.\n")
    proc.stdin.flush()
    time.sleep(4)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate("?- X = 1.\n", timeout=30)
    assert proc.returncode == 0 and "Traceback" not in err
    assert out.splitlines() == ["% Execution Aborted", "X = 1."]
