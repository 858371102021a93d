"""KB benchmarks: ground-query latency against bare pyswip and the engine's
floor, assert throughput, and the memory of a 100k-object world.

Prints the figures, then one JSON line of all of them.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from kb.engine import get_engine  # noqa: E402
from kb.store import WorldKB  # noqa: E402
from kb.terms import Var, term  # noqa: E402

SIZES = (1_000, 10_000, 100_000)
REPEAT = 5_000


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def populate(kb: WorldKB, n: int) -> None:
    for start in range(0, n, 1000):
        with kb.transaction():
            for i in range(start, min(n, start + 1000)):
                name = f"obj{i}"
                kb.assert_(term("object", name, term("pose", i / 100, 1.0, 0.0),
                                [term("-", "size", term("size", 0.5, 0.5, 0.8)), term("-", "color", "red")]))
                kb.assert_(term("instance_of", name, "Chair"))
                kb.assert_(term("approach", name, term("pose", i / 100, 0.4, 1.57)))


def timed(fn, repeat: int) -> list[float]:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter_ns()
        fn()
        out.append((time.perf_counter_ns() - t0) / 1000)
    return out


def summary(samples: list[float]) -> dict:
    samples = sorted(samples)
    return {"median_us": round(statistics.median(samples), 2),
            "p99_us": round(samples[int(len(samples) * 0.99) - 1], 2)}


def engine_floor(snapshot: Path, name: str, repeat: int = 200_000) -> float:
    """Microseconds per call of position/2 inside plain swipl on the saved world."""
    root = Path(__file__).resolve().parents[1]
    goal = (f"N = {repeat}, statistics(cputime, T0), "
            f"forall(between(1, N, _), position({name}, _)), statistics(cputime, T1), "
            f"U is (T1 - T0) / N * 1.0e6, format('~6f~n', [U])")
    out = subprocess.run(["swipl", "-g", goal, "-t", "halt", str(root / "kb" / "world.pl"), str(snapshot)],
                         capture_output=True, text=True, timeout=600)
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    from pyswip import Prolog

    figures: dict = {"query": {}}
    tmp = Path(tempfile.mkdtemp(prefix="semmap-bench-kb-"))
    goal = term("position", "obj777", Var("P"))
    for n in SIZES:
        kb = WorldKB.open(tmp / f"w{n}", create=True)
        populate(kb, n)
        assert kb.query(goal)[0]["P"] == term("pose", 7.77, 0.4, 1.57)
        for _ in range(500):
            kb.query(goal)
        ours = summary(timed(lambda: kb.query(goal), REPEAT))
        engine = get_engine()
        fast, engine._fast = engine._fast, None  # the pure-ctypes path, for comparison
        try:
            ctypes_path = summary(timed(lambda: kb.query(goal), REPEAT // 5))
        finally:
            engine._fast = fast
        text = f"{kb.module}:position(obj777, P)"
        bare = summary(timed(lambda: list(Prolog.query(text)), REPEAT // 5))
        entry = {"semmap": ours, "semmap_ctypes_path": ctypes_path, "pyswip_string_query": bare,
                 "accelerated": fast is not None,
                 "speedup_vs_string": round(bare["median_us"] / ours["median_us"], 1)}
        if n == SIZES[-1]:
            kb.save()
            floor = engine_floor(kb.path / "world.pl", "obj777")
            entry["swipl_inside_engine_us"] = round(floor, 3)
            entry["bridge_overhead_ratio"] = round(ours["median_us"] / floor, 1)
            figures["rss_mb_100k_objects"] = round(rss_mb(), 1)
        figures["query"][str(n)] = entry
        print(f"position/2 at {n:>7} objects: semmap median {ours['median_us']:6.2f} us "
              f"p99 {ours['p99_us']:6.2f} us (ctypes path {ctypes_path['median_us']:.2f} us) | "
              f"pyswip string query median {bare['median_us']:7.2f} us "
              f"({entry['speedup_vs_string']}x slower)"
              + (f" | inside swipl {entry['swipl_inside_engine_us']:.3f} us "
                 f"(bridge {entry['bridge_overhead_ratio']}x)" if "swipl_inside_engine_us" in entry else ""))
        kb.close()
    growth = figures["query"][str(SIZES[-1])]["semmap"]["median_us"] / figures["query"][str(SIZES[0])]["semmap"]["median_us"]
    figures["growth_1k_to_100k"] = round(growth, 2)
    print(f"growth 1k -> 100k objects: {growth:.2f}x (goal <= 1.5x)")
    print(f"resident memory holding 100k objects: {figures['rss_mb_100k_objects']} MB (goal <= 300 MB)")

    kb = WorldKB.open(tmp / "asserts", create=True)
    n_single = 300
    t0 = time.perf_counter()
    for i in range(n_single):
        kb.assert_(term("fact", i))
    single = n_single / (time.perf_counter() - t0)
    n_batch = 50_000
    t0 = time.perf_counter()
    for start in range(0, n_batch, 1000):
        with kb.transaction():
            for i in range(start, start + 1000):
                kb.assert_(term("object", f"o{i}", term("pose", 1.0, 2.0, 0.0), [term("-", "color", "red")]))
    batched = n_batch / (time.perf_counter() - t0)
    kb.close()
    figures["acknowledged_single_asserts_per_s"] = round(single)
    figures["batched_facts_per_s"] = round(batched)
    print(f"acknowledged single asserts (each fsync'd): {single:,.0f}/s")
    print(f"facts in transactions of 1,000: {batched:,.0f}/s (goal >= 50,000/s; "
          f"{batched / single:.0f}x the single-assert rate)")
    print(json.dumps({"bench": "kb", **figures}))


if __name__ == "__main__":
    main()
