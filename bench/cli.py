"""CLI start-up: wall time of ``semmap --help``, ``semmap query`` and ``semmap parse``.

Each figure is the median of 5 runs of a fresh process (runs interleaved, after one
untimed warm-up each).  Baselines, measured in the same run: the interpreter's floor
(``python -c pass``) and the old start-up, i.e. importing the part modules the command
modules used to load at their top (mapping, perception, ontology, grammars, the web
view) and building the parser.  The query runs on a world made with ``semmap init
--example office``; grammar sets are cached in a folder of this run (warmed up first).
Ends with one JSON line of all figures.
"""

from __future__ import annotations

import ast
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RUNS = 5

OLD_IMPORTS = ("grammars.parser", "mapping.build", "mapping.cellmap", "mapping.facts", "mapping.occupancy",
               "mapping.planning", "mapping.render", "mapping.tags", "mapping.topology", "mapping.placefacts",
               "mapping.placegraph", "mapping.placerender", "perception.camera", "perception.dot",
               "perception.pose", "perception.segment", "perception.signature", "perception.places",
               "sim.placesynth", "ontology.bridge", "ontology.reasoner", "ontology.semweb",
               "ontology.taxonomy", "semmap.web")
"""What ``build_parser()`` imported before the command modules imported their parts lazily."""

HEAVY = ("cv2", "scipy", "sklearn", "owlready2", "rdflib", "networkx", "mapping", "perception")


def semmap_command() -> list[str]:
    """The console script beside this interpreter, else ``python -m semmap.cli``."""
    script = Path(sys.executable).parent / "semmap"
    return [str(script)] if script.is_file() else [sys.executable, "-m", "semmap.cli"]


def wall_ms(argv: list[str], env: dict[str, str]) -> float:
    t0 = time.perf_counter()
    out = subprocess.run(argv, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         timeout=600)
    elapsed = (time.perf_counter() - t0) * 1000.0
    if out.returncode != 0:
        raise SystemExit(f"bench/cli: {' '.join(argv)} failed ({out.returncode}): {out.stderr.strip()}")
    return elapsed


def heavy_after_build_parser(env: dict[str, str]) -> list[str]:
    code = "import sys; from semmap.cli import build_parser; build_parser(); print(sorted(m for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=600, check=True)
    loaded = {m.split(".")[0] for m in ast.literal_eval(out.stdout.strip().splitlines()[-1])}
    return sorted(loaded & set(HEAVY))


def main() -> None:
    tmp = Path(tempfile.mkdtemp(prefix="semmap-bench-cli-"))
    env = {**os.environ, "SEMMAP_CACHE_DIR": str(tmp / "cache")}
    semmap = semmap_command()
    try:
        world = tmp / "world"
        subprocess.run(semmap + ["init", "-w", str(world), "--example", "office"], cwd=ROOT, env=env,
                       check=True, stdout=subprocess.DEVNULL, timeout=600)
        old = "from semmap.cli import build_parser\n" + "".join(f"import {m}\n" for m in OLD_IMPORTS) + "build_parser()"
        cases = {
            "python_floor": [sys.executable, "-c", "pass"],
            "old_startup": [sys.executable, "-c", old],
            "help": semmap + ["--help"],
            "query": semmap + ["query", "-w", str(world), "position(phdRoom, P)"],
            "parse": semmap + ["parse", "go to the kitchen"],
        }
        samples: dict[str, list[float]] = {name: [] for name in cases}
        for argv in cases.values():  # warm-up: disk cache, grammar cache
            wall_ms(argv, env)
        for _ in range(RUNS):
            for name, argv in cases.items():
                samples[name].append(wall_ms(argv, env))
        heavy = heavy_after_build_parser(env)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    ms = {name: round(statistics.median(xs), 1) for name, xs in samples.items()}
    floor, old_startup = ms["python_floor"], ms["old_startup"]
    labels = {"python_floor": "python -c pass (the interpreter's floor)",
              "old_startup": "old start-up: the parts' imports + build_parser()",
              "help": "semmap --help",
              "query": "semmap query -w W 'position(phdRoom, P)'",
              "parse": 'semmap parse "go to the kitchen"'}
    print(f"median of {RUNS} runs, wall time of a fresh process:")
    for name, label in labels.items():
        extra = f"  (floor + {ms[name] - floor:.0f} ms)" if name != "python_floor" else ""
        print(f"  {label:<50s} {ms[name]:7.1f} ms{extra}")
    print(f"--help is {old_startup / ms['help']:.1f}x faster than the old start-up alone "
          f"({old_startup - ms['help']:.0f} ms saved on every command that does not need the parts)")
    print(f"heavy libraries loaded by build_parser(): {', '.join(heavy) or 'none'}")
    figures = {f"{name}_ms": value for name, value in ms.items()}
    figures.update({"runs": RUNS, "help_speedup_vs_old_startup": round(old_startup / ms["help"], 1),
                    "heavy_after_build_parser": heavy})
    print(json.dumps({"bench": "cli", **figures}, sort_keys=True))


if __name__ == "__main__":
    main()
