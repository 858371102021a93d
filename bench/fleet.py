"""Fleet benchmarks: worlds syncing through Oxigraph's own server on loopback.

Figures (each beside the store's bare round trip, measured in the same run):

1. a sync that pushes 1,000 changed facts, and the other robot's sync that
   pulls them (goal <= 1 s each), wall time and CPU time (robot + store: the
   wall time on a loaded machine is mostly waiting for a core); an idle sync
   (goal <= 50 ms) and the fact scan a sync makes when the world's files changed;
2. 10 robot processes each making 1,000 changes while syncing every second:
   all worlds equal at the end, 0 lost, 0 duplicated; the time to convergence;
3. a store of about 1,000,000 triples (100 robots' graphs of about 10k
   triples each, written with the sync's own push update): an incremental pull
   (goal <= 200 ms), an idle sync, and the first full pull;
4. ``position/2`` on a synced world against the same world before it synced
   (the store is not on the query path).

``--quick`` runs smaller sizes (a smoke run). Prints the figures, then one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
import uuid
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from kb.store import WorldKB  # noqa: E402
from kb.terms import Compound, Var, term, to_text  # noqa: E402
from semmap.fleet_rdf import FactChange, push_update  # noqa: E402
from semmap.fleet_store import store_from_urls  # noqa: E402
from semmap.sync import FleetSync  # noqa: E402
from tests.fleet._robot import expected  # noqa: E402
from tests.fleet.conftest import OxigraphServer  # noqa: E402

ROBOT_SCRIPT = ROOT / "tests" / "fleet" / "_robot.py"


def median_ms(samples: list[float]) -> float:
    return round(statistics.median(samples) * 1000, 2)


def round_trip(url: str, n: int = 30) -> float:
    """The store's bare round trip: ``ASK {}`` by POST, median seconds."""
    out = []
    for _ in range(n):
        req = urllib.request.Request(url + "/query", data=b"ASK {}", method="POST",
                                     headers={"Content-Type": "application/sparql-query",
                                              "Accept": "application/sparql-results+json"})
        t0 = time.perf_counter()
        urllib.request.urlopen(req, timeout=10).read()
        out.append(time.perf_counter() - t0)
    return statistics.median(out)


def obj(i: int, tag: str = "o", x: float = 0.0) -> Compound:
    return term("object", f"{tag}{i}", term("pose", round(x + i / 10, 3), 1.5, 0.0),
                [term("-", "color", "red"), term("-", "size", term("size", 0.5, 0.5, 0.8))])


def new_world(path: Path, facts: list = ()) -> Path:
    with WorldKB.open(path, create=True) as kb:
        with kb.transaction():
            for f in facts:
                kb.assert_(f)
        kb.save()
    return path


def server_cpu(pid: int) -> float:
    """CPU seconds the store's process has used (user + system)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def timed_sync(syncer: FleetSync, pid: int | None = None) -> tuple[float, object, float]:
    """Wall seconds of one sync, its report, and the CPU seconds it took (this process + the store's)."""
    c0, s0 = time.process_time(), server_cpu(pid) if pid else 0.0
    t0 = time.perf_counter()
    report = syncer.sync()
    wall = time.perf_counter() - t0
    return wall, report, time.process_time() - c0 + (server_cpu(pid) - s0 if pid else 0.0)


# ------------------------------------------------------------------ 1. one sync
def bench_sync(url: str, pid: int, tmp: Path, n: int, repeat: int) -> dict:
    store = store_from_urls(url)
    a, b = new_world(tmp / "a", [obj(i, "base") for i in range(n)]), new_world(tmp / "b")
    push, pull, idle, scan, push_cpu, pull_cpu = [], [], [], [], [], []
    with WorldKB.open(a) as ka, WorldKB.open(b) as kb_b, \
            FleetSync(ka, store, "bench-a") as sa, FleetSync(kb_b, store, "bench-b") as sb:
        sa.sync()
        sb.sync()
        for r in range(repeat):
            with ka.transaction():
                for i in range(n):
                    ka.assert_(obj(i, f"r{r}_"))
            t, rep, cpu = timed_sync(sa, pid)
            assert rep.pushed == n, rep.lines()
            push.append(t)
            push_cpu.append(cpu)
            t, rep, cpu = timed_sync(sb, pid)
            assert rep.pulled_applied == n, rep.lines()
            pull.append(t)
            pull_cpu.append(cpu)
        for _ in range(20):
            idle.append(timed_sync(sb)[0])
            t0 = time.perf_counter()
            sb.local_facts()  # what a sync does first when the world's files changed
            scan.append(time.perf_counter() - t0)
        facts = len(kb_b.facts("world"))
    return {"facts_changed": n, "world_facts": facts, "push_ms": median_ms(push), "pull_ms": median_ms(pull),
            "push_cpu_ms": median_ms(push_cpu), "pull_cpu_ms": median_ms(pull_cpu),
            "idle_ms": median_ms(idle), "scan_ms": median_ms(scan)}


# ------------------------------------------------------------------ 2. ten robot processes
def bench_processes(url: str, tmp: Path, robots: int, changes: int, period: float) -> dict:
    names = [f"bot{i}" for i in range(robots)]
    worlds = {r: new_world(tmp / r) for r in names}
    t0 = time.monotonic()
    procs = {r: subprocess.Popen([sys.executable, str(ROBOT_SCRIPT), str(worlds[r]), url, r, "work",
                                  str(changes), str(period)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True) for r in names}
    runs = {}
    for r, p in procs.items():
        out, err = p.communicate(timeout=3600)
        if p.returncode != 0:
            raise SystemExit(f"robot {r} failed: {err.strip().splitlines()[-1:]}")
        runs[r] = json.loads(out.strip().splitlines()[-1])
    t_done = time.monotonic()
    store = store_from_urls(url)
    rounds = 0
    while True:  # sync each world until all hold the same facts
        rounds += 1
        states = []
        for r in names:
            with WorldKB.open(worlds[r]) as kb, FleetSync(kb, store, r) as s:
                s.sync()
                states.append(sorted(to_text(f) for f in kb.facts("world")))
        if all(s == states[0] for s in states) or rounds >= 3:
            break
    t_converged = time.monotonic()
    want = set().union(*(expected(r, changes) for r in names))
    got = [f for f in states[0] if f.startswith("label(bot")]  # the store also holds the other benches' worlds
    lost = len(want - set(got))
    duplicated = len(got) - len(set(got))
    return {"robots": robots, "changes_each": changes, "sync_period_s": period,
            "all_equal": all(s == states[0] for s in states), "lost": lost, "duplicated": duplicated,
            "extra": len(set(got) - want), "work_s": round(t_done - t0, 1),
            "convergence_s": round(t_converged - t_done, 2), "convergence_rounds": rounds,
            "syncs_per_robot": round(statistics.mean(v["syncs"] for v in runs.values()), 1)}


# ------------------------------------------------------------------ 3. a big store
def load_big_store(url: str, graphs: int, facts_each: int) -> int:
    """Write ``graphs`` robots' graphs with the sync's own push update; the store's triple count."""
    store = store_from_urls(url, timeout=600)
    rng = random.Random(7)
    for g in range(graphs):
        changes = []
        for i in range(facts_each):
            f = obj(i, f"g{g}_", x=rng.random() * 50)
            changes.append(FactChange(to_text(f), f, True))
        store.update(push_update(f"big{g}", 0, "", uuid.uuid4().hex, 1_700_000_000_000_000 + g, "2026-01-01T00:00:00Z",
                                 uuid.uuid4().hex, changes))
    rows = store.select("SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } }")
    return int(rows[0]["n"]["value"])


def bench_big_store(url: str, tmp: Path, graphs: int, facts_each: int, changed: int) -> dict:
    t0 = time.perf_counter()
    triples = load_big_store(url, graphs, facts_each)
    load_s = time.perf_counter() - t0
    store = store_from_urls(url, timeout=600)
    me, other = new_world(tmp / "big-me"), new_world(tmp / "big-other")
    with WorldKB.open(me) as kb, FleetSync(kb, store, "big-me") as s, \
            WorldKB.open(other) as ko, FleetSync(ko, store, "big-other") as so:
        first_s, rep, _cpu = timed_sync(s)
        local = len(kb.facts("world"))
        so.sync()
        incremental, idle = [], []
        for r in range(5):
            with ko.transaction():
                for i in range(changed):
                    ko.assert_(obj(i, f"new{r}_"))
            so.sync()
            t, rep, _cpu = timed_sync(s)
            assert rep.pulled_applied == changed, rep.lines()
            incremental.append(t)
            idle.append(timed_sync(s)[0])
    return {"graphs": graphs, "triples": triples, "load_s": round(load_s, 1), "first_pull_s": round(first_s, 1),
            "local_facts": local, "changed": changed, "incremental_pull_ms": median_ms(incremental),
            "idle_ms": median_ms(idle)}


# ------------------------------------------------------------------ 4. queries stay local
def bench_query(url: str, tmp: Path, n: int) -> dict:
    w = new_world(tmp / "q", [obj(i, "q") for i in range(n)])

    def latency() -> float:
        with WorldKB.open(w) as kb:
            goal = Compound("position", (f"q{n // 2}", Var("P")))
            for _ in range(200):
                kb.query(goal)
            medians = []
            for _round in range(5):  # the least of 5 medians: the machine is shared
                out = []
                for _ in range(2000):
                    t0 = time.perf_counter_ns()
                    kb.query(goal)
                    out.append(time.perf_counter_ns() - t0)
                medians.append(statistics.median(out))
        return min(medians) / 1000

    before = latency()
    with WorldKB.open(w) as kb, FleetSync(kb, store_from_urls(url), "query-bench") as s:
        s.sync()
    after = latency()
    return {"world_facts": n, "before_us": round(before, 2), "after_us": round(after, 2),
            "ratio": round(after / before, 2)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes: a smoke run")
    ap.add_argument("--only", default="sync,query,processes,big",
                    help="comma-separated sections to run (default: all of sync,query,processes,big)")
    args = ap.parse_args()
    only = set(args.only.split(","))
    q = args.quick
    results: dict = {}
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        server = OxigraphServer(tmp / "store")
        server.start()
        try:
            results["round_trip_ms"] = round(round_trip(server.url) * 1000, 2)
            print(f"store round trip (ASK {{}} by POST): {results['round_trip_ms']} ms")
            if "sync" in only:
                r = results["sync"] = bench_sync(server.url, server.proc.pid, tmp, 100 if q else 1000,
                                                 2 if q else 5)
                print(f"sync pushing {r['facts_changed']} changed facts: {r['push_ms']} ms (goal <= 1000; CPU "
                      f"{r['push_cpu_ms']} ms, robot + store); the other robot pulling them: {r['pull_ms']} ms "
                      f"(CPU {r['pull_cpu_ms']} ms)")
                print(f"idle sync: {r['idle_ms']} ms (goal <= 50; "
                      f"{r['idle_ms'] / results['round_trip_ms']:.1f}x the round trip); the fact scan a sync "
                      f"makes when the world's files changed ({r['world_facts']} facts): {r['scan_ms']} ms")
            if "query" in only:
                r = results["query"] = bench_query(server.url, tmp, 2000 if q else 10000)
                print(f"position/2 on a {r['world_facts']}-fact world: {r['before_us']} us before syncing, "
                      f"{r['after_us']} us after ({r['ratio']}x)")
            if "processes" in only:
                r = results["processes"] = bench_processes(server.url, tmp, 3 if q else 10, 100 if q else 1000,
                                                           1.0)
                print(f"{r['robots']} robot processes x {r['changes_each']} changes, syncing every "
                      f"{r['sync_period_s']} s: all equal {r['all_equal']}, lost {r['lost']}, duplicated "
                      f"{r['duplicated']}, extra {r['extra']}; work {r['work_s']} s, converged "
                      f"{r['convergence_s']} s after the last robot stopped ({r['convergence_rounds']} round(s))")
            if "big" in only:
                server.kill()
                server = OxigraphServer(tmp / "big-store")
                server.start()
                r = results["big_store"] = bench_big_store(server.url, tmp, 10 if q else 100,
                                                           125 if q else 1250, 10)
                print(f"store of {r['triples']} triples ({r['graphs']} robots' graphs; loaded in {r['load_s']} s): "
                      f"incremental pull of {r['changed']} facts {r['incremental_pull_ms']} ms (goal <= 200), "
                      f"idle sync {r['idle_ms']} ms, first full pull {r['first_pull_s']} s "
                      f"({r['local_facts']} facts)")
        finally:
            server.kill()
    print("figures are noisy: a 2-core machine shared with other jobs")
    print(json.dumps({"bench": "fleet", **results}))


if __name__ == "__main__":
    main()
