"""Reliability: kill -9 at random instants of assert, transaction, save and build.

A writer process changes a world and prints each change once it is acknowledged (the
call returned); this script kills it with SIGKILL after a random delay, reopens the
world and counts:

- lost: an acknowledged change that is not in the world;
- doubled: a fact that is there twice (a journal record applied over a snapshot that
  already held it);
- mixed: a transaction half there, or a build whose facts and files are of different
  builds (or of none), or staging left after the world was reopened.

Kinds: ``assert`` (one fact a record), ``tx`` (four facts a record), ``save`` (asserts,
retracts and a save every third change, on a world of 3,000 facts so that kills land
inside saves), ``build`` (``semmap build`` alternating two tag files of the office
example).  Each kind starts from a fresh world with a fixed seed, so the figures repeat
(the instants of the kills depend on the machine's load; the counts of problems should
not).  Usage::

    python bench/reliability.py [--kills N] [--seed S]    # N kills in all (default 520)

Prints a line per kind and one JSON line; the goal is 0 lost, 0 doubled, 0 mixed.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

EXAMPLE = ROOT / "semmap" / "examples" / "office"
KINDS = ("assert", "tx", "save", "build")
SHARE = {"assert": 0.3, "tx": 0.3, "save": 0.3, "build": 0.1}  # builds take seconds each

WRITER = r'''
import sys
from pathlib import Path
from kb.store import WorldKB
from kb.terms import term, Var
kind, world, start = sys.argv[1], sys.argv[2], int(sys.argv[3])
if kind == "build":
    from semmap.cli import main
    i = start
    while True:
        variant = "ab"[i % 2]
        print("start", variant, flush=True)
        main(["build", "-w", world, sys.argv[4], sys.argv[5 if variant == "a" else 6]])
        print("done", variant, flush=True)
        i += 1
kb = WorldKB.open(world, create=True)
i = start
while True:
    if kind == "tx":
        with kb.transaction():
            for k in range(4):
                kb.assert_(term("fact_pair", i, k))
            kb.assert_(term("fact", i))
    else:
        kb.assert_(term("fact", i))
    print("a", i, flush=True)
    if kind == "save":
        if i % 5 == 4:
            print("retracting", i - 1, flush=True)  # from here on it may be gone
            if kb.retract(term("fact", i - 1)):
                print("r", i - 1, flush=True)
        if i % 3 == 0:
            kb.save()
    i += 1
'''


@dataclass
class Tally:
    """The outcome of the kills of one kind."""

    kind: str
    kills: int = 0
    lost: int = 0
    doubled: int = 0
    mixed: int = 0
    stale: int = 0
    problems: list[str] = field(default_factory=list)


def _writer(kind: str, world: Path, start: int, env: dict | None = None) -> subprocess.Popen:
    extra = [str(EXAMPLE / "map.yaml"), str(world.parent / "tags_a.yaml"), str(world.parent / "tags_b.yaml")]
    return subprocess.Popen([sys.executable, "-c", WRITER, kind, str(world), str(start), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, cwd=ROOT,
                            env={**os.environ, "OMP_NUM_THREADS": "1", **(env or {})})


def build_variants(folder: Path) -> dict[str, dict]:
    """Two tag files of the office example (an area labelled differently) and the world
    each builds to (the files a build writes, and the label), for telling them apart."""
    import yaml

    from semmap.cli import main

    text = (EXAMPLE / "tags.yaml").read_text(encoding="utf-8")
    doc = yaml.safe_load(text)
    out = {}
    for variant in "ab":
        d = json.loads(json.dumps(doc))
        d["areas"][0]["label"] = f"variant {variant} room"
        tags = folder / f"tags_{variant}.yaml"
        tags.write_text(yaml.safe_dump(d, sort_keys=False), encoding="utf-8")
        ref = folder / f"ref_{variant}"
        with _quiet():
            main(["init", "-w", str(ref)])
            main(["build", "-w", str(ref), str(EXAMPLE / "map.yaml"), str(tags)])
        out[variant] = {"area": d["areas"][0]["name"], "label": f"variant {variant} room",
                        "files": {n: (ref / n).read_bytes() for n in ("tags.yaml", "rooms.json", "cellmap.json")}}
    return out


class _quiet:
    def __enter__(self):
        self._out, sys.stdout = sys.stdout, open(os.devnull, "w")
        self._err, sys.stderr = sys.stderr, open(os.devnull, "w")

    def __exit__(self, *exc):
        sys.stdout.close()
        sys.stderr.close()
        sys.stdout, sys.stderr = self._out, self._err


def check_facts(kind: str, world: Path, acked: set[int], retracted: set[int], tally: Tally) -> int:
    """Reopen the world and count what went wrong; the next free number."""
    from kb.store import WorldKB
    from kb.terms import Var, term

    with WorldKB.open(world) as kb:
        facts = [a["I"] for a in kb.query(term("fact", Var("I")))]
        pairs: dict[int, int] = {}
        if kind == "tx":
            for a in kb.query(term("fact_pair", Var("I"), Var("_K"))):
                pairs[a["I"]] = pairs.get(a["I"], 0) + 1
        if kind != "save":
            kb.save()  # so that the journal, replayed at every check, stays short
    have = set(facts)
    lost = sorted((acked - retracted) - have)
    back = sorted(retracted & have)  # a retraction that was acknowledged, undone
    doubled = len(facts) - len(have)
    tally.lost += len(lost) + len(back)
    tally.doubled += doubled
    if kind == "tx":
        half = [i for i in have if pairs.get(i, 0) != 4] + [i for i in pairs if i not in have]
        tally.mixed += len(half)
        if half:
            tally.problems.append(f"tx half there: {half[:5]}")
    if lost or back or doubled:
        tally.problems.append(f"lost {lost[:5]} retracted-but-there {back[:5]} doubled {doubled}")
    return max(have | acked | {0}) + 1


def check_build(world: Path, done: str | None, started: set[str], variants: dict, tally: Tally) -> None:
    """The world's facts and files are of one build: the last one done, or the one started after it."""
    from kb.store import WorldKB
    from kb.terms import Var, term

    with WorldKB.open(world) as kb:  # a writer's open finishes or drops a staged build
        area = variants["a"]["area"]
        labels = {a["L"] for a in kb.query(term("label", area, Var("L")))}
    stale = [p.name for p in world.iterdir() if p.name.startswith((".build-", ".update-"))]
    if stale:
        tally.stale += 1
        tally.problems.append(f"staging left: {stale}")
    fact_variant = next((v for v, d in variants.items() if d["label"] in labels), None)
    file_variants = {v for v, d in variants.items()
                     if all((world / n).is_file() and (world / n).read_bytes() == b for n, b in d["files"].items())}
    allowed = started | ({done} if done else set())
    if done is None and fact_variant is None and not file_variants:
        return  # killed inside the first build: nothing was built, nothing is there
    if fact_variant is None or fact_variant not in file_variants:
        tally.mixed += 1
        tally.problems.append(f"mixed: facts of {fact_variant}, files of {sorted(file_variants) or 'none'}")
    elif fact_variant not in allowed:
        tally.lost += 1
        tally.problems.append(f"lost: build {done} was done, the world is {fact_variant}")


def kill_loop(kind: str, kills: int, folder: Path, rng: random.Random, variants: dict | None = None) -> Tally:
    """``kills`` random SIGKILLs of a writer of ``kind``, each followed by a check."""
    from kb.store import WorldKB
    from kb.terms import term

    tally = Tally(kind)
    world = folder / f"w_{kind}"
    if kind == "build":
        with _quiet():
            from semmap.cli import main
            main(["init", "-w", str(world)])
    elif kind == "save":
        with WorldKB.open(world, create=True) as kb:
            with kb.transaction():
                for i in range(3000):
                    kb.assert_(term("filler", i, "some text to make the snapshot a size"))
            kb.save()
    acked: set[int] = set()
    retracted: set[int] = set()
    retracting: set[int] = set()  # a retraction begun: the fact may be gone (not acknowledged yet)
    start = 0
    done: str | None = None
    started: set[str] = set()  # builds begun since the last one done (any may have committed)
    for _ in range(kills):
        proc = _writer(kind, world, start)
        delay = rng.uniform(0.0, 3.0) if kind == "build" else rng.uniform(0.0, 0.4)
        lines = kill_after_start(proc, delay)
        tally.kills += 1
        for line in lines:
            if not line.endswith("\n"):
                continue  # cut by the kill in mid-print: the call had returned, the print had not
            parts = line.split()
            if parts[:1] == ["a"]:
                acked.add(int(parts[1]))
            elif parts[:1] == ["r"]:
                retracted.add(int(parts[1]))
            elif parts[:1] == ["retracting"]:
                retracting.add(int(parts[1]))
            elif parts[:1] == ["start"]:
                started.add(parts[1])
            elif parts[:1] == ["done"]:
                done, started = parts[1], set()
        if kind == "build":
            check_build(world, done, started, variants, tally)
            start += 1
        else:
            start = check_facts(kind, world, acked - (retracting - retracted), retracted, tally)
        if tally.kills % 25 == 0:
            print(f"  {kind}: {tally.kills} kills, {tally.lost + tally.doubled + tally.mixed + tally.stale} problems",
                  file=sys.stderr, flush=True)
    return tally


def kill_after_start(proc: subprocess.Popen, delay: float) -> list[str]:
    """SIGKILL ``proc`` ``delay`` seconds after its first line; every line it printed."""
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(iter(proc.stdout.readline, "")), daemon=True)
    reader.start()
    deadline = time.monotonic() + 60
    while not lines and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    time.sleep(delay)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    reader.join(timeout=10)
    return lines


def run(kills: int, seed: int, folder: Path) -> list[Tally]:
    rng = random.Random(seed)
    variants = build_variants(folder)
    counts = {k: max(1, round(kills * SHARE[k])) for k in KINDS}
    return [kill_loop(k, counts[k], folder, rng, variants) for k in KINDS]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kills", type=int, default=520, help="kills in all (default 520)")
    ap.add_argument("--seed", type=int, default=13)
    args = ap.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="semmap-reliability-"))
    t0 = time.monotonic()
    try:
        tallies = run(args.kills, args.seed, folder)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    total = Tally("all")
    for t in tallies:
        print(f"{t.kind:7s} kills {t.kills:4d}  lost {t.lost}  doubled {t.doubled}  mixed {t.mixed}  "
              f"stale staging {t.stale}" + (f"  e.g. {t.problems[0]}" if t.problems else ""))
        for name in ("kills", "lost", "doubled", "mixed", "stale"):
            setattr(total, name, getattr(total, name) + getattr(t, name))
    print(f"all     kills {total.kills:4d}  lost {total.lost}  doubled {total.doubled}  mixed {total.mixed}  "
          f"stale staging {total.stale}  ({time.monotonic() - t0:.0f} s; seed {args.seed})")
    print(json.dumps({"bench": "reliability", "seed": args.seed,
                      "kinds": {t.kind: {k: v for k, v in asdict(t).items() if k not in ("kind", "problems")}
                                for t in tallies},
                      "total": {k: v for k, v in asdict(total).items() if k not in ("kind", "problems")}}))
    return 0 if total.lost == total.doubled == total.mixed == total.stale == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
