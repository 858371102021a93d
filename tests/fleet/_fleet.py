"""Helpers of the fleet tests: worlds, syncs in this process, the facts a world shares."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from kb.store import WorldKB
from kb.terms import Compound, to_text

ROOT = Path(__file__).resolve().parents[2]


def new_world(path: Path, facts: list[str] = ()) -> Path:
    """An empty world (no taxonomy: quick), with ``facts`` asserted in one transaction."""
    with WorldKB.open(path, create=True) as kb:
        with kb.transaction():
            for f in facts:
                kb.assert_(kb.parse_term(f))
        kb.save()
    return path


def sync(path: Path, url: str, robot: str | None = None):
    """One sync in this process; the report."""
    from semmap.fleet_store import store_from_urls
    from semmap.sync import FleetSync

    with WorldKB.open(path) as kb, FleetSync(kb, store_from_urls(url, timeout=20), robot) as s:
        return s.sync()


def change(path: Path, add: list[str] = (), remove: list[str] = ()) -> None:
    """Acknowledged local changes (as `semmap assert` / `semmap retract` make them)."""
    with WorldKB.open(path) as kb:
        for f in remove:
            assert kb.retract(kb.parse_term(f)), f"{f} was not in {path}"
        for f in add:
            kb.assert_(kb.parse_term(f))


def shared(path: Path) -> list[str]:
    """The world's shared facts as sorted canonical texts, duplicates kept (robot_pose/1 left out)."""
    with WorldKB.open(path, readonly=True) as kb:
        facts = kb.facts("world") + kb.facts("domain")
    return sorted(to_text(f) for f in facts
                  if not (isinstance(f, Compound) and f.functor == "robot_pose"))


def semmap(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """The CLI in a process of its own."""
    return subprocess.run([sys.executable, "-m", "semmap.cli", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


def tree_bytes(path: Path) -> dict[str, bytes]:
    """Every file of a folder and its bytes (the lock file aside)."""
    return {str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*"))
            if p.is_file() and p.name != ".lock"}
