"""`semmap repl --store` and `semmap serve --store`: the world syncs while the session runs."""

from __future__ import annotations

import subprocess
import sys
import time

from tests.fleet._fleet import ROOT, change, new_world, semmap, shared, sync


def _wait_for(predicate, seconds: float = 60) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.3)
    return False


def test_the_repl_with_a_store_pulls_and_pushes_while_it_runs(tmp_path, oxigraph):
    a = new_world(tmp_path / "a")
    b = new_world(tmp_path / "b", ["area(kitchen)"])
    sync(b, oxigraph.url, "rb")
    repl = subprocess.Popen([sys.executable, "-m", "semmap.cli", "repl", "-w", str(a), "--store", oxigraph.url,
                             "--robot", "ra", "--sync-every", "0.3"], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        first = repl.stderr.readline() or "(no output)"  # the background sync says what it pulled
        while not first.strip():
            first = repl.stderr.readline() or "(no output)"
        assert "pulled 1 change from 1 robot (rb)" in first, first
        repl.stdin.write("?- area(A).\n")
        repl.stdin.write("?- assertz(label(kitchen, 'the kitchen')).\n")
        repl.stdin.flush()
        time.sleep(3)
        assert _wait_for(lambda: "label(kitchen,'the kitchen')" in shared_after_sync(b, oxigraph.url))
        repl.stdin.write("halt.\n")
        repl.stdin.flush()
        out, err = repl.communicate(timeout=60)
    finally:
        repl.kill()
    assert "A = kitchen" in out, (out, err)


def shared_after_sync(world, url):
    sync(world, url, "rb")
    return shared(world)


def test_serve_with_a_store_keeps_the_served_world_in_step_with_the_fleet(tmp_path, oxigraph):
    a = tmp_path / "a"
    assert semmap("init", "-w", str(a), "--example", "office").returncode == 0
    b = new_world(tmp_path / "b")
    sync(b, oxigraph.url, "rb")
    serve = subprocess.Popen([sys.executable, "-m", "semmap.cli", "serve", "-w", str(a), "--port", "0",
                              "--store", oxigraph.url, "--robot", "ra", "--sync-every", "0.3"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        assert _wait_for(lambda: "label(phdRoom,'phd room')" in shared_after_sync(b, oxigraph.url), 120)
        change(b, add=["label(phdRoom,'the big room')"])
        sync(b, oxigraph.url, "rb")
        served = lambda: semmap("query", "-w", str(a), "label(phdRoom, 'the big room')").returncode == 0  # noqa: E731
        assert _wait_for(served, 60)
    finally:
        serve.terminate()
        serve.communicate(timeout=60)
