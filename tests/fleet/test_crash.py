"""Crash and partition safety with the real server and several robot processes (docs/fleet.md)."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from tests.fleet._fleet import change, new_world, semmap, shared, sync
from tests.fleet._robot import expected

ROBOT = str(Path(__file__).with_name("_robot.py"))


def robot(world: Path, url: str, name: str, *args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, ROBOT, str(world), url, name, *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def labels(facts: list[str]) -> list[str]:
    return [f for f in facts if f.startswith("label(")]


def test_a_robot_killed_once_the_store_took_its_push_neither_loses_nor_repeats_it(tmp_path, oxigraph):
    a = new_world(tmp_path / "a", ["area(kitchen)", "area(lab)"])
    dead = robot(a, oxigraph.url, "ra", "die-after-push")
    assert dead.wait(120) == 9, dead.stderr.read()
    change(a, add=["area(hall)"])
    report = sync(a, oxigraph.url, "ra")
    assert any("adopted from the store" in n for n in report.notes)
    assert (report.pushed, report.batch) == (1, 2)  # only the new fact; batch 1 is not pushed again
    b = new_world(tmp_path / "b")
    sync(b, oxigraph.url, "rb")
    assert shared(b) == shared(a) == ["area(hall)", "area(kitchen)", "area(lab)"]


def test_a_robot_killed_after_applying_a_pull_does_not_push_it_back_as_its_own(tmp_path, oxigraph):
    a = new_world(tmp_path / "a", ["area(kitchen)", "area(lab)"])
    b = new_world(tmp_path / "b")
    sync(a, oxigraph.url, "ra")
    dead = robot(b, oxigraph.url, "rb", "die-after-apply")
    assert dead.wait(120) == 9, dead.stderr.read()
    assert shared(b) == ["area(kitchen)", "area(lab)"]  # in the KB, not yet recorded as agreed
    change(a, remove=["area(kitchen)"])                # meanwhile a retracts one
    sync(a, oxigraph.url, "ra")
    report = sync(b, oxigraph.url, "rb")
    assert any("applied again" in n for n in report.notes)
    assert report.pushed == 0                           # the pulled facts are not b's changes
    sync(a, oxigraph.url, "ra")
    assert shared(a) == shared(b) == ["area(lab)"]


def test_the_server_killed_mid_sync_and_restarted_loses_nothing_acknowledged(tmp_path, oxigraph):
    a = new_world(tmp_path / "a")
    b = new_world(tmp_path / "b")
    total = 0
    for delay in (0.2, 0.6, 1.2):  # the sync process starts in about 1 s: from mid-start to mid-push
        change(a, add=[f"label(o{total + i},'thing {total + i}')" for i in range(1000)])
        total += 1000
        proc = subprocess.Popen([sys.executable, "-m", "semmap.cli", "sync", "-w", str(a), "--store",
                                 oxigraph.url, "--robot", "ra"], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, cwd=Path(__file__).resolve().parents[2])
        time.sleep(delay)
        oxigraph.kill()
        out, err = proc.communicate(timeout=120)
        assert proc.returncode in (0, 1), err
        if proc.returncode == 1:
            assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
        oxigraph.start()
    for w, r in ((a, "ra"), (b, "rb"), (a, "ra")):
        assert semmap("sync", "-w", str(w), "--store", oxigraph.url, "--robot", r).returncode == 0
    facts = shared(b)
    assert facts == shared(a)
    assert len(labels(facts)) == len(set(labels(facts))) == total


def test_a_robot_offline_for_many_changes_catches_up_and_everyone_agrees(tmp_path, oxigraph):
    worlds = {r: new_world(tmp_path / r) for r in ("ra", "rb", "rc")}
    for r, w in worlds.items():
        sync(w, oxigraph.url, r)
    for round_ in range(5):  # rc is offline: it changes its world many times, never syncing
        for r in ("ra", "rb"):
            change(worlds[r], add=[f"label({r}_x{round_}_{i},'{r} {i}')" for i in range(20)])
            sync(worlds[r], oxigraph.url, r)
        change(worlds["rc"], add=[f"label(rc_y{round_}_{i},'rc {i}')" for i in range(60)],
               remove=[f"label(rc_y{round_ - 1}_{i},'rc {i}')" for i in range(10)] if round_ else [])
    for r in ("rc", "ra", "rb", "rc"):
        sync(worlds[r], oxigraph.url, r)
    facts = shared(worlds["ra"])
    assert facts == shared(worlds["rb"]) == shared(worlds["rc"])
    assert len(labels(facts)) == len(set(facts)) == 5 * 40 + 5 * 60 - 4 * 10


def test_robot_processes_changing_and_syncing_at_once_all_agree_with_nothing_lost_or_doubled(tmp_path,
                                                                                              oxigraph):
    names = ("ra", "rb", "rc")
    worlds = {r: new_world(tmp_path / r) for r in names}
    procs = [robot(worlds[r], oxigraph.url, r, "work", "150", "0.3") for r in names]
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
        assert out.startswith("ready")
    for r in names:  # each has its own last changes; one more round spreads them
        sync(worlds[r], oxigraph.url, r)
    want = set().union(*(expected(r, 150) for r in names))
    for r in names:
        facts = labels(shared(worlds[r]))
        assert len(facts) == len(set(facts)), f"{r} holds a fact twice"
        assert set(facts) == want, f"{r}: lost {sorted(want - set(facts))[:3]}, extra {sorted(set(facts) - want)[:3]}"


def test_robots_killed_at_any_moment_of_a_sync_converge_once_they_sync_again(tmp_path, oxigraph):
    names = ("ra", "rb")
    worlds = {r: new_world(tmp_path / r) for r in names}
    for round_, (n, delay) in enumerate(((400, 0.4), (800, 0.9), (1200, 1.6))):
        procs = [robot(worlds[r], oxigraph.url, r, "work", str(n), "0.05", f"k{round_}") for r in names]
        for p in procs:
            assert p.stdout.readline().strip() == "ready", p.stderr.read()
        time.sleep(delay)
        for p in procs:
            p.kill()  # SIGKILL, wherever it is: mid-change, mid-push, mid-pull
            p.wait()
    for r in names + names:
        sync(worlds[r], oxigraph.url, r)
    a, b = shared(worlds["ra"]), shared(worlds["rb"])
    assert a == b
    assert len(a) == len(set(a))


def test_a_store_that_lost_everything_is_rebuilt_by_the_robots_next_syncs(tmp_path, oxigraph):
    import shutil
    a = new_world(tmp_path / "a", ["area(kitchen)", "area(lab)"])
    b = new_world(tmp_path / "b", ["area(hall)"])
    for w, r in ((a, "ra"), (b, "rb"), (a, "ra")):
        sync(w, oxigraph.url, r)
    change(b, remove=["area(kitchen)"])
    sync(b, oxigraph.url, "rb")
    oxigraph.kill()
    shutil.rmtree(oxigraph.folder)  # the store's disk is gone (or restored from before the fleet)
    oxigraph.start()
    report = sync(a, oxigraph.url, "ra")
    assert any("lost robot ra's graph" in n for n in report.notes)
    assert report.pushed == 2  # what ra said (it had not pulled rb's retraction of the kitchen yet) ...
    sync(b, oxigraph.url, "rb")        # ... and rb states its later retraction again: it still wins
    c = new_world(tmp_path / "c")  # a newcomer sees the whole map again
    sync(c, oxigraph.url, "rc")
    sync(a, oxigraph.url, "ra")
    assert shared(a) == shared(b) == shared(c) == ["area(hall)", "area(lab)"]


def test_a_store_restored_from_an_older_backup_is_brought_up_to_date(tmp_path, oxigraph):
    import shutil
    a = new_world(tmp_path / "a", ["area(kitchen)"])
    b = new_world(tmp_path / "b")
    sync(a, oxigraph.url, "ra")
    oxigraph.kill()
    shutil.copytree(oxigraph.folder, tmp_path / "backup")  # the backup: batch 1 only
    oxigraph.start()
    change(a, add=["area(lab)"], remove=["area(kitchen)"])
    sync(a, oxigraph.url, "ra")
    sync(b, oxigraph.url, "rb")  # b saw batch 2 ...
    oxigraph.kill()
    shutil.rmtree(oxigraph.folder)
    shutil.copytree(tmp_path / "backup", oxigraph.folder)  # ... which the restored store lost
    oxigraph.start()
    report = sync(a, oxigraph.url, "ra")
    assert any("behind" in n and "new epoch" in n for n in report.notes), report.notes
    change(a, add=["area(hall)"])
    sync(a, oxigraph.url, "ra")
    sync(b, oxigraph.url, "rb")  # the new epoch makes b read ra's graph from the start
    assert shared(a) == shared(b) == ["area(hall)", "area(lab)"]
