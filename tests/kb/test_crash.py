"""Crashes at every instant of interest (injected), damage on disk, readers during saves.

The long random kill -9 loops live in bench/reliability.py (several hundred kills);
this file runs a short share of them.
"""

from __future__ import annotations

import importlib.util
import os
import random
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

from kb.errors import KBError
from kb.snapshot import trailer
from kb.store import JOURNAL, SNAPSHOT, WorldKB
from kb.terms import Var, term

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "semmap" / "examples" / "office"


def _bench():
    """bench/reliability.py, whose kill loops and checks this file shares."""
    if "semmap_bench_reliability" not in sys.modules:
        spec = importlib.util.spec_from_file_location("semmap_bench_reliability", ROOT / "bench" / "reliability.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module  # dataclasses look their module up
        spec.loader.exec_module(module)
    return sys.modules["semmap_bench_reliability"]


def run_until_crash(point: str, script: str, *args: str) -> subprocess.CompletedProcess:
    """Run ``script`` with the store told to SIGKILL itself at ``point``."""
    env = {**os.environ, "SEMMAP_CRASH_AT": point, "OMP_NUM_THREADS": "1"}
    done = subprocess.run([sys.executable, "-c", textwrap.dedent(script), *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == -9, (point, done.stdout, done.stderr)  # it did crash there
    return done


def facts(kb):
    return sorted(a["I"] for a in kb.query(term("fact", Var("I"))))


SAVER = """
    import sys
    from kb.store import WorldKB
    from kb.terms import term
    kb = WorldKB.open(sys.argv[1], create=True)
    for i in range(10):
        kb.assert_(term("fact", i))
    kb.save()
"""


@pytest.mark.parametrize("point", ["save:before-rename", "save:after-rename", "journal:after-fsync"])
def test_a_crash_inside_save_loses_nothing_and_doubles_nothing(tmp_path, point):
    w = tmp_path / "w"
    WorldKB.open(w, create=True).close()
    run_until_crash(point if point != "journal:after-fsync" else "journal:after-fsync:5", SAVER, str(w))
    with WorldKB.open(w) as kb:
        have = facts(kb)
        assert have == sorted(set(have))  # never twice
        if point.startswith("save"):
            assert have == list(range(10))
            assert kb.journal_report.skipped == (10 if point == "save:after-rename" else 0)
        # a retract is real: the fact is gone once, and after reopening
        assert kb.retract(term("fact", 3))
        assert 3 not in facts(kb)
    with WorldKB.open(w) as kb:
        assert 3 not in facts(kb) and facts(kb) == sorted(set(facts(kb)))


BUILDER = """
    import sys
    from semmap.cli import main
    sys.exit(main(["build", "-w", sys.argv[1], sys.argv[2], sys.argv[3]]))
"""


@pytest.fixture(scope="module")
def variants(tmp_path_factory):
    folder = tmp_path_factory.mktemp("variants")
    return folder, _bench().build_variants(folder)


def _built(tmp_path, variants, variant="a"):
    from semmap.cli import main
    folder, _ = variants
    w = tmp_path / "w"
    assert main(["init", "-w", str(w)]) == 0
    assert main(["build", "-w", str(w), str(EXAMPLE / "map.yaml"), str(folder / f"tags_{variant}.yaml")]) == 0
    return w


@pytest.mark.parametrize("point,after", [
    ("publish:file:1", "b"), ("publish:file:4", "b"), ("commit:before-publish", "b"),
    ("commit:before-record", "a"), ("journal:after-fsync:1", "b"), ("save:after-rename", "b"),
])
def test_a_crash_inside_build_leaves_one_build_never_a_mix(tmp_path, variants, point, after):
    folder, refs = variants
    w = _built(tmp_path, variants, "a")
    run_until_crash(point, BUILDER, str(w), str(EXAMPLE / "map.yaml"), str(folder / "tags_b.yaml"))
    tally = _bench().Tally("build")
    _bench().check_build(w, "a", {"b"}, refs, tally)
    assert (tally.mixed, tally.lost, tally.stale) == (0, 0, 0), tally.problems
    with WorldKB.open(w, readonly=True) as kb:
        labels = {a["L"] for a in kb.query(term("label", refs["a"]["area"], Var("L")))}
    assert refs[after]["label"] in labels  # the commit record decides: before it a, after it b


def test_stale_staging_of_a_build_that_never_committed_is_removed(tmp_path, variants):
    w = _built(tmp_path, variants)
    stale = w / ".build-0123abcd"
    stale.mkdir()
    (stale / "tags.yaml").write_text("junk")
    before = (w / "tags.yaml").read_bytes()
    WorldKB.open(w).close()
    assert not stale.exists() and (w / "tags.yaml").read_bytes() == before


def test_a_short_random_kill_loop_finds_nothing_lost_doubled_or_mixed(tmp_path, variants):
    bench = _bench()
    rng = random.Random(7)
    for kind in ("assert", "tx", "save"):
        t = bench.kill_loop(kind, 4, tmp_path, rng)
        assert (t.kills, t.lost, t.doubled, t.mixed) == (4, 0, 0, 0), t.problems


# ---------------------------------------------------------------- damage on disk

def _saved(tmp_path, n=20):
    w = tmp_path / "w"
    with WorldKB.open(w, create=True) as kb:
        for i in range(n):
            kb.assert_(term("fact", i))
        kb.save()
        for i in range(n, n + 3):
            kb.assert_(term("fact", i))
    return w


@pytest.mark.parametrize("damage,message", [
    (lambda w: (w / SNAPSHOT).write_bytes((w / SNAPSHOT).read_bytes().split(b"fact(10)")[0]), "cut short"),
    (lambda w: (w / SNAPSHOT).write_bytes(b""), "is empty"),
    (lambda w: (w / SNAPSHOT).write_bytes((w / SNAPSHOT).read_bytes().replace(b"fact(7)", b"fact(8)")),
     "checksum does not match"),
    (lambda w: (w / SNAPSHOT).unlink(), "world.pl is missing"),
    (lambda w: (w / JOURNAL).write_bytes((w / JOURNAL).read_bytes()[:-12] + b"X" + (w / JOURNAL).read_bytes()[-11:]),
     "line 3 is damaged"),
])
def test_damage_is_noticed_with_one_line(tmp_path, damage, message):
    w = _saved(tmp_path)
    damage(w)
    before = {p.name: p.read_bytes() for p in w.iterdir() if p.is_file()}
    with pytest.raises(KBError, match=message) as e:
        WorldKB.open(w)
    assert "\n" not in str(e.value)
    assert {p.name: p.read_bytes() for p in w.iterdir() if p.is_file()} == before  # left as it was


def _append_record(w: Path, ops: str) -> None:
    from kb.snapshot import format_record
    seq = 100  # after every record there
    with open(w / JOURNAL, "a") as f:
        f.write(format_record(seq, ops, None))


@pytest.mark.parametrize("ops", ["[a(position(a,b))]", "[a((:- shell(true)))]", "[a(halt)]",
                                 "[a((area(q):-shell(true)))]", "[r(position(_,_))]", "[shell(true)]"])
def test_a_journal_record_is_checked_like_an_assert(tmp_path, ops):
    w = _saved(tmp_path)
    _append_record(w, ops)
    with pytest.raises(KBError, match="cannot be applied"):
        WorldKB.open(w)


def test_a_snapshot_is_checked_like_an_assert_even_with_a_good_trailer(tmp_path):
    w = _saved(tmp_path)
    body = (w / SNAPSHOT).read_bytes().rsplit(b"% semmap-end", 1)[0] + b":- initialization(shell(true)).\n"
    (w / SNAPSHOT).write_bytes(body + trailer(body, facts=20, seq=0))
    with pytest.raises(KBError, match="directive"):
        WorldKB.open(w)


def test_an_old_snapshot_without_trailer_opens_with_a_note_and_save_migrates_it(tmp_path):
    w = tmp_path / "w"
    w.mkdir()
    (w / SNAPSHOT).write_text(":- encoding(utf8).\n:- dynamic area/1.\n\narea(lab).\n")
    with WorldKB.open(w) as kb:
        assert "before snapshots carried a checksum" in kb.journal_report.warning
        kb.save()
    assert "% semmap-end facts=1 seq=0" in (w / SNAPSHOT).read_text()
    with WorldKB.open(w) as kb:
        assert kb.journal_report.warning is None and kb.query_text("area(X)") == [{"X": "lab"}]


def test_a_torn_last_record_is_cut_short_but_a_changed_one_is_damaged(tmp_path):
    w = _saved(tmp_path)
    data = (w / JOURNAL).read_bytes()
    (w / JOURNAL).write_bytes(data[:-9])  # no newline at the end: the write was cut
    with WorldKB.open(w) as kb:
        assert "cut short" in kb.journal_report.warning and facts(kb) == list(range(22))
        kb.assert_(term("fact", 99))
    with WorldKB.open(w) as kb:
        assert facts(kb) == list(range(22)) + [99]


# ---------------------------------------------------------------- readers during saves

READER_WRITER = """
    import sys
    from kb.store import WorldKB
    from kb.terms import term
    kb = WorldKB.open(sys.argv[1], create=True)
    with kb.transaction():
        for i in range(2000):
            kb.assert_(term("filler", i))
    i = 0
    while True:
        kb.assert_(term("fact", i))
        print(i, flush=True)
        if i % 2 == 0:
            kb.save()
        i += 1
"""


def test_a_reader_during_saves_sees_every_acknowledged_fact_once(tmp_path):
    w = tmp_path / "w"
    proc = subprocess.Popen([sys.executable, "-c", textwrap.dedent(READER_WRITER), str(w)], cwd=ROOT,
                            stdout=subprocess.PIPE, text=True)
    acked: list[int] = []
    reader = threading.Thread(target=lambda: acked.extend(int(x) for x in iter(proc.stdout.readline, "")),
                              daemon=True)
    reader.start()
    problems = []
    try:
        deadline = time.monotonic() + 60
        while not acked and time.monotonic() < deadline:
            time.sleep(0.01)
        opens = 0
        end = time.monotonic() + 6
        while time.monotonic() < end:
            before = set(acked)
            with WorldKB.open(w, readonly=True) as kb:
                seen = facts(kb)
            opens += 1
            if len(seen) != len(set(seen)) or not before <= set(seen):
                problems.append((sorted(before - set(seen))[:5], len(seen) - len(set(seen))))
    finally:
        proc.kill()
        proc.wait()
    assert opens > 5 and problems == []
