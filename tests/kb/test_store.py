"""WorldKB: snapshot + journal, transactions, crashes, threads, errors."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

from kb.errors import KBError
from kb.store import JOURNAL, SNAPSHOT, WorldKB
from kb.terms import Var, term

ROOT = Path(__file__).resolve().parents[2]


def areas(kb):
    return sorted(a["A"] for a in kb.query(term("area", Var("A"))))


def test_acknowledged_facts_survive_reopening_without_save(tmp_path):
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        kb.assert_(term("area", "kitchen"))
        kb.assert_(term("area", "lab"))
        kb.retract(term("area", "kitchen"))
    with WorldKB.open(tmp_path / "w") as kb:
        assert areas(kb) == ["lab"]


def test_save_writes_snapshot_and_empties_journal(tmp_path):
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        kb.assert_(term("area", "lab"))
        kb.save()
        assert (tmp_path / "w" / JOURNAL).stat().st_size == 0
        assert "area(lab)." in (tmp_path / "w" / SNAPSHOT).read_text()
        kb.assert_(term("area", "kitchen"))
    with WorldKB.open(tmp_path / "w") as kb:
        assert areas(kb) == ["kitchen", "lab"]


def test_transaction_is_one_journal_record(tmp_path):
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        with kb.transaction():
            for i in range(50):
                kb.assert_(term("area", f"a{i}"))
    lines = (tmp_path / "w" / JOURNAL).read_text().splitlines()
    assert len(lines) == 1


def test_failed_transaction_changes_nothing_in_memory_or_on_disk(tmp_path):
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        kb.assert_(term("area", "lab"))
        before = (tmp_path / "w" / JOURNAL).read_bytes()
        with pytest.raises(KBError):
            with kb.transaction():
                kb.assert_(term("area", "kitchen"))
                kb.retract(term("area", "lab"))
                kb.assert_(term("position", "a", "b"))  # refused: a derived predicate
        assert areas(kb) == ["lab"]
        assert (tmp_path / "w" / JOURNAL).read_bytes() == before


def test_exception_in_transaction_body_rolls_back(world):
    world.assert_(term("area", "lab"))
    with pytest.raises(RuntimeError):
        with world.transaction():
            world.retract_all(term("area", Var("_")))
            world.assert_(term("area", "kitchen"))
            raise RuntimeError("boom")
    assert areas(world) == ["lab"]


def test_truncated_last_record_is_reported_and_skipped(tmp_path):
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        kb.assert_(term("area", "lab"))
        kb.assert_(term("area", "kitchen"))
    journal = tmp_path / "w" / JOURNAL
    data = journal.read_bytes()
    journal.write_bytes(data[:-7])  # a crash in mid-write of the last record
    with WorldKB.open(tmp_path / "w") as kb:
        assert areas(kb) == ["lab"]
        assert kb.journal_report.truncated_at_line == 2
        assert "cut short" in kb.journal_report.warning
        kb.assert_(term("area", "bathroom"))
    with WorldKB.open(tmp_path / "w") as kb:
        assert areas(kb) == ["bathroom", "lab"]
        assert kb.journal_report.truncated_at_line is None


def test_damaged_record_in_the_middle_refuses_to_open(tmp_path):
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        for name in ("a", "b", "c"):
            kb.assert_(term("area", name))
    journal = tmp_path / "w" / JOURNAL
    lines = journal.read_text().splitlines(keepends=True)
    lines[1] = lines[1].replace("area(b)", "area(x)")
    journal.write_text("".join(lines))
    with pytest.raises(KBError, match="line 2 is damaged"):
        WorldKB.open(tmp_path / "w")


def test_hostile_names_are_stored_as_data_and_never_run(tmp_path):
    marker = tmp_path / "pwned"
    hostile = ["x), halt, (true", f"'; shell('touch {marker}'), '", f"a'), shell('touch {marker}'), ('",
               "it's", "back\\slash\nnewline"]
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        for name in hostile:
            kb.assert_(term("area", name))
            kb.assert_(term("label", name, name))
        kb.save()
    with WorldKB.open(tmp_path / "w") as kb:
        assert areas(kb) == sorted(hostile)
        for name in hostile:
            assert kb.query(term("label", name, Var("L"))) == [{"L": name}]
    assert not marker.exists()


def test_errors_are_kberror_with_goal_and_prolog_message(world):
    with pytest.raises(KBError) as e:
        world.query(term("no_such_predicate", 1))
    assert "no_such_predicate" in e.value.goal
    assert "Unknown procedure" in e.value.prolog_message
    with pytest.raises(KBError, match="Syntax error"):
        world.query_text("area(X")
    with pytest.raises(KBError, match="not sufficiently instantiated"):
        world.query_text("X is Y + 1")
    with pytest.raises(KBError, match="ground"):
        world.assert_(term("area", Var("X")))


def test_several_worlds_in_one_process_are_separate(tmp_path):
    with WorldKB.open(tmp_path / "a", create=True) as a, WorldKB.open(tmp_path / "b", create=True) as b:
        a.assert_(term("area", "kitchen"))
        b.assert_(term("area", "lab"))
        assert areas(a) == ["kitchen"]
        assert areas(b) == ["lab"]


def test_second_writer_is_refused_but_reader_allowed(tmp_path):
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        kb.assert_(term("area", "lab"))
        script = textwrap.dedent(f"""
            import sys
            from kb.store import WorldKB
            from kb.errors import KBError
            from kb.terms import term, Var
            r = WorldKB.open({str(tmp_path / 'w')!r}, readonly=True)
            print(len(r.query(term('area', Var('A')))))
            try:
                WorldKB.open({str(tmp_path / 'w')!r})
            except KBError as e:
                print('refused', e)
        """)
        out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, timeout=60)
        assert out.stdout.splitlines()[0] == "1"
        assert "refused" in out.stdout and "another process" in out.stdout


def test_four_threads_share_one_world_without_error_or_loss(world):
    errors: list[BaseException] = []
    per_thread = 2500
    world.assert_(term("seen", -1, -1))  # so that seen/2 exists before the first query

    def work(tid: int) -> None:
        rng = random.Random(tid)
        try:
            for i in range(per_thread):
                if rng.random() < 0.3:
                    world.assert_(term("seen", tid, i))
                else:
                    world.query(term("seen", tid, Var("I")), limit=3)
                    world.query(term("position", "nowhere", Var("P")))
        except BaseException as e:  # noqa: BLE001 - recorded for the assertion
            errors.append(e)

    threads = [threading.Thread(target=work, args=(t,)) for t in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    expected = 0
    for tid in range(4):
        rng = random.Random(tid)
        expected += sum(1 for _ in range(per_thread) if rng.random() < 0.3)
    assert len(world.query(term("seen", Var("T"), Var("I")))) == expected + 1


WRITER = """
import sys
from kb.store import WorldKB
from kb.terms import term
kb = WorldKB.open(sys.argv[1], create=True)
i = int(sys.argv[2])
while True:
    if i % 7 == 0:
        with kb.transaction():
            kb.assert_(term("fact", i))
            kb.assert_(term("fact_pair", i, "x), halt, (true"))
    else:
        kb.assert_(term("fact", i))
    print(i, flush=True)
    i += 1
"""


def test_sigkill_at_random_moments_loses_no_acknowledged_fact(tmp_path):
    world = tmp_path / "w"
    rng = random.Random(42)
    start = 0
    acknowledged: list[int] = []
    for run in range(5):
        proc = subprocess.Popen([sys.executable, "-c", WRITER, str(world), str(start)],
                                stdout=subprocess.PIPE, text=True, cwd=ROOT)
        deadline = time.time() + 30
        wanted = rng.randint(20, 200)
        got = 0
        while got < wanted and time.time() < deadline:
            line = proc.stdout.readline()
            if not line:
                break
            acknowledged.append(int(line))
            got += 1
        time.sleep(rng.random() * 0.02)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        # anything printed before the kill was acknowledged too
        acknowledged.extend(int(x) for x in proc.stdout.read().split())
        assert got > 0, "the writer did not start"
        with WorldKB.open(world) as kb:
            have = {a["I"] for a in kb.query(term("fact", Var("I")))}
            pairs = {a["I"] for a in kb.query(term("fact_pair", Var("I"), Var("_")))}
            if run == 2:
                kb.save()
        missing = [i for i in acknowledged if i not in have]
        assert missing == []
        assert {i for i in have if i % 7 == 0} == pairs  # transactions: all or nothing
        start = max(have) + 1


def test_snapshot_loads_in_plain_swipl_and_answers_the_same(tmp_path):
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        kb.assert_(term("area", "phdRoom"))
        kb.assert_(term("label", "phdRoom", "phd room"))
        kb.assert_(term("topo_node", "n1", "dynamic", term("pose", 3.2, 4.1, 0.0), "phdRoom"))
        kb.assert_(term("object", "p'1", term("pose", 1.0, 2.0, 0.5), {"color": "red"}))
        kb.assert_(term("instance_of", "p'1", "Printer"))
        kb.assert_(term("subclass_of", "Printer", "Device"))
        kb.assert_(term("class_property", "Device", "movable", "false"))
        kb.save()
        through_semmap = [kb.solve_text(g)[0][1] for g in
                          ("position(phdRoom, P)", "property('p\\'1', movable, V)", "isa('p\\'1', C)")]
    goal = ("position(phdRoom, P), print(P), nl, property('p\\'1', movable, V), print(V), nl, "
            "isa('p\\'1', C), print(C), nl")
    out = subprocess.run(["swipl", "-g", goal, "-t", "halt", str(ROOT / "kb" / "world.pl"),
                          str(tmp_path / "w" / SNAPSHOT)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["pose(3.2,4.1,0.0)", "false", "'Printer'"]
    assert through_semmap == [{"P": "pose(3.2, 4.1, 0.0)"}, {"V": "false"}, {"C": "'Printer'"}]


def test_missing_world_is_a_kberror(tmp_path):
    with pytest.raises(KBError, match="semmap init"):
        WorldKB.open(tmp_path / "nowhere")


def test_damaged_snapshot_is_a_kberror(tmp_path):
    (tmp_path / "w").mkdir()
    (tmp_path / "w" / SNAPSHOT).write_text("area(lab).\narea(kitchen\n")
    with pytest.raises(KBError, match="damaged"):
        WorldKB.open(tmp_path / "w")


def test_instance_of_also_holds_the_papers_unary_class_fact(tmp_path):
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        kb.assert_(term("instance_of", "door1", "Door"))
        kb.assert_(term("instance_of", "door2", "Door"))
        assert kb.query_text("'Door'(X)") == [{"X": "door1"}, {"X": "door2"}]
        kb.retract(term("instance_of", "door1", "Door"))
        with pytest.raises(RuntimeError):
            with kb.transaction():
                kb.retract_all(term("instance_of", Var("_"), Var("_")))
                raise RuntimeError("rolled back")
        assert kb.query_text("'Door'(X)") == [{"X": "door2"}]
        kb.save()
    out = subprocess.run(["swipl", "-g", "forall('Door'(X), (print(X), nl))", "-t", "halt",
                          str(ROOT / "kb" / "world.pl"), str(tmp_path / "w" / SNAPSHOT)],
                         capture_output=True, text=True, timeout=60)
    assert out.stdout.split() == ["door2"]
    with WorldKB.open(tmp_path / "w") as kb:
        kb.retract_all(term("instance_of", Var("_"), Var("_")))
    with WorldKB.open(tmp_path / "w") as kb:
        assert kb.query_text("'Door'(X)") == []


@pytest.mark.parametrize("blanks", [b"\n", b"\n\n", b"\n  \n\r\n", b"  "])
def test_blank_lines_in_the_journal_are_no_damage(tmp_path, blanks):
    with WorldKB.open(tmp_path / "w", create=True) as kb:
        kb.assert_(term("area", "lab"))
    journal = tmp_path / "w" / JOURNAL
    journal.write_bytes(blanks + journal.read_bytes() + blanks)
    with WorldKB.open(tmp_path / "w") as kb:
        assert areas(kb) == ["lab"] and kb.journal_report.truncated_at_line is None
        kb.assert_(term("area", "kitchen"))
    with WorldKB.open(tmp_path / "w") as kb:
        assert areas(kb) == ["kitchen", "lab"]
