"""One robot process of the fleet tests and benchmark (run as a script).

    python tests/fleet/_robot.py WORLD URL ROBOT work N PERIOD [TAG]   N changes, a sync every PERIOD s, a last sync
    python tests/fleet/_robot.py WORLD URL ROBOT die-after-push   dies (exit 9) the instant the store took its push
    python tests/fleet/_robot.py WORLD URL ROBOT die-after-apply  dies (exit 9) once a pull is in the KB, unrecorded

The changes of ``work`` are robot-unique facts: ``label(ROBOTTAG_oI, 'ROBOT I')``
for I in 0..N-1, every 5th retracted again two changes later (so the expected
end state is known: ``expected(robot, n)``).  Prints ``ready`` once the world
is open, then one JSON line: changes made, syncs, failed syncs, seconds.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from kb.store import WorldKB  # noqa: E402
from kb.terms import Compound  # noqa: E402
from semmap.fleet_store import StoreUnavailable, store_from_urls  # noqa: E402
from semmap.sync import FleetSync  # noqa: E402


def label(robot: str, i: int, tag: str = "") -> Compound:
    return Compound("label", (f"{robot}{tag}_o{i}", f"{robot} {i}"))


def expected(robot: str, n: int, tag: str = "") -> set[str]:
    """The texts a ``work`` run of ``n`` changes leaves."""
    from kb.terms import to_text
    return {to_text(label(robot, i, tag)) for i in range(n) if i % 5 != 0 or i + 2 >= n}


def work(world: str, url: str, robot: str, n: int, period: float, tag: str = "") -> None:
    started = time.monotonic()
    syncs = failed = 0
    with WorldKB.open(world) as kb, FleetSync(kb, store_from_urls(url, timeout=30), robot) as syncer:
        print("ready", flush=True)  # the tests that kill a robot time it from here
        last = time.monotonic()
        for i in range(n):
            kb.assert_(label(robot, i, tag))
            if i >= 2 and (i - 2) % 5 == 0:
                kb.retract(label(robot, i - 2, tag))
            if time.monotonic() - last >= period:
                try:
                    syncer.sync()
                    syncs += 1
                except StoreUnavailable:
                    failed += 1
                last = time.monotonic()
            time.sleep(period / 100)
        while True:  # a last sync, retried while the store is away
            try:
                syncer.sync()
                syncs += 1
                break
            except StoreUnavailable:
                failed += 1
                time.sleep(0.2)
    print(json.dumps({"robot": robot, "changes": n, "syncs": syncs, "failed": failed,
                      "seconds": round(time.monotonic() - started, 3)}), flush=True)


def die_after_push(world: str, url: str, robot: str) -> None:
    from semmap.fleet_store import SparqlStore
    real = SparqlStore.update

    def update_then_die(self, text):
        real(self, text)
        os._exit(9)

    SparqlStore.update = update_then_die
    with WorldKB.open(world) as kb, FleetSync(kb, store_from_urls(url), robot) as syncer:
        syncer.sync()


def die_after_apply(world: str, url: str, robot: str) -> None:
    import contextlib
    real = WorldKB.transaction

    @contextlib.contextmanager
    def transaction_then_die(self):
        with real(self):
            yield self
        os._exit(9)

    WorldKB.transaction = transaction_then_die
    with WorldKB.open(world) as kb, FleetSync(kb, store_from_urls(url), robot) as syncer:
        syncer.sync()


if __name__ == "__main__":
    world_, url_, robot_, mode = sys.argv[1:5]
    if mode == "work":
        work(world_, url_, robot_, int(sys.argv[5]), float(sys.argv[6]), *sys.argv[7:8])
    elif mode == "die-after-push":
        die_after_push(world_, url_, robot_)
    elif mode == "die-after-apply":
        die_after_apply(world_, url_, robot_)
    else:
        sys.exit(f"unknown mode {mode}")
