"""The web view's latency: what the page waits for, over HTTP on the loopback.

Builds the office example in a temporary folder, serves it on a free port and
times, each over N requests (default 20):

* ``world``: ``GET /api/world`` (everything drawn: ~700 cells, 20 objects, the
  graph, the scene, the conversation), against the baseline ``WorldView.world()``
  called directly in the same process (the ratio is what HTTP + JSON add);
* ``version``: ``GET /api/version`` (the 1 s poll of live updates), against the
  baseline ``GET /static/style.css`` (a static file, the server's floor);
* ``goto``: ``POST /api/goto`` alternating two rooms (open the world for writing,
  the robot session plans, drives the simulated robot step by step, journals the
  pose; the KB is reloaded), against the baseline ``mapping.planning.plan_route``
  alone;
* ``command``: ``POST /api/command`` "go to the lab" / "go to the phd room" on the
  robot, against the baseline ``Dialogue.handle`` with the reporting executor
  (moves nothing);
* ``follow``: ``POST /api/walk`` between two rooms while the robot follows (laser
  scans, person detector, PD controller), against the baseline: the same stage
  direction on a :class:`semmap.robot.RobotSession` held open in-process (what
  HTTP, opening the world per request and reloading add to a long behaviour);
* ``lock``: opening and closing the world for writing (what the server pays per
  request for not holding the lock), against the baseline of one ``robot_pose/1``
  query on an open KB.

Prints median and p90 milliseconds, the ratios, and ends with one JSON line.
Usage: ``python bench/web.py [-n N]``.
"""

from __future__ import annotations

import argparse
import http.client
import json
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from semmap.cli_mapping import init_example  # noqa: E402
from semmap.web import make_server  # noqa: E402


def _times(fn, n: int) -> list[float]:
    out = []
    for i in range(n):
        t = time.perf_counter()
        fn(i)
        out.append((time.perf_counter() - t) * 1000.0)
    return out


def _summary(ms: list[float]) -> dict[str, float]:
    s = sorted(ms)
    return {"median_ms": round(statistics.median(s), 2), "p90_ms": round(s[int(0.9 * (len(s) - 1))], 2)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=20, help="requests per figure (default 20)")
    n = max(3, ap.parse_args().n)
    with tempfile.TemporaryDirectory() as tmp:
        world = Path(tmp) / "office"
        init_example(world, "office")
        server = make_server(world, port=0)
        thread = threading.Thread(target=server.serve_forever, daemon=True)
        thread.start()
        host, port = server.server_address[:2]
        conn = http.client.HTTPConnection(host, port, timeout=60)  # keep-alive, as the browser

        def get(path):
            conn.request("GET", path)
            r = conn.getresponse()
            body = r.read()
            assert r.status == 200, (path, r.status, body[:200])
            return body

        def post(path, payload):
            conn.request("POST", path, body=json.dumps(payload),
                         headers={"Content-Type": "application/json", "X-CSRF-Token": server.token})
            r = conn.getresponse()
            body = r.read()
            assert r.status == 200, (path, r.status, body[:200])
            return json.loads(body)

        view = server.view
        rooms = ["meetingRoom", "phdRoom"]
        get("/api/world")
        post("/api/goto", {"target": "laboratory"})  # builds the semantic map once
        post("/api/command", {"text": "go to the lab"})  # builds the parser once
        figures = {}
        pairs = [
            ("world", lambda i: get("/api/world"), lambda i: server.call(view.world)),
            ("version", lambda i: get("/api/version"), lambda i: get("/static/style.css")),
            ("goto", lambda i: post("/api/goto", {"target": rooms[i % 2]}),
             lambda i: server.call(lambda: __import__("mapping.planning", fromlist=["plan_route"]).plan_route(
                 view.semantic_map(), rooms[(i + 1) % 2], rooms[i % 2]))),
            ("command", lambda i: post("/api/command", {"text": ["go to the lab", "go to the phd room"][i % 2]}),
             None),
        ]
        from kb.store import WorldKB
        from kb.terms import Var, term
        from semmap.dialogue import Dialogue
        from semmap.robot import RobotSession
        reporting = Dialogue(view.kb)
        # following: a second world, its session held open in-process, for the baseline
        other = Path(tmp) / "office2"
        init_example(other, "office")
        held = server.call(lambda: WorldKB.open(other))
        session = server.call(lambda: RobotSession(held, record_start=False))
        walks = ["[walks to laboratory]", "[walks to corridor]"]
        server.call(session.start)
        server.call(lambda: session.handle("follow me"))

        def lock(i):
            server.call(lambda: WorldKB.open(world).close())

        pairs += [
            ("follow", lambda i: post("/api/walk", {"target": ["laboratory", "corridor"][i % 2]}),
             lambda i: server.call(lambda: session.handle(walks[i % 2]))),
            ("lock", lock, lambda i: server.call(lambda: held.query_one(term("robot_pose", Var("P"))))),
        ]
        for name, measured, baseline in pairs:
            if name == "follow":  # start as the baseline's robot does: home, in the corridor, following
                post("/api/goto", {"target": "corridor"})
                assert post("/api/command", {"text": "follow me"})["robot"]["following"]
            if baseline is None:
                texts = ["go to the lab", "go to the phd room"]
                baseline = lambda i, d=reporting: server.call(lambda: d.handle(texts[i % 2]))  # noqa: E731
            m = _summary(_times(measured, n))
            b = _summary(_times(baseline, n))
            ratio = round(m["median_ms"] / b["median_ms"], 2) if b["median_ms"] else None
            figures[name] = {**m, "baseline_median_ms": b["median_ms"], "baseline_p90_ms": b["p90_ms"],
                             "ratio": ratio}
            print(f"{name:8s} median {m['median_ms']:8.2f} ms  p90 {m['p90_ms']:8.2f} ms   "
                  f"baseline median {b['median_ms']:8.2f} ms  ratio {ratio}")
        server.call(held.close)
        world_bytes = len(get("/api/world"))
        print(f"/api/world is {world_bytes / 1024:.1f} KiB")
        figures["world_json_bytes"] = world_bytes
        figures["requests_each"] = n
        conn.close()
        server.shutdown()
        thread.join(timeout=10)
        server.close()
    print(json.dumps({"bench": "web", **figures}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
