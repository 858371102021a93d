"""The web view's latency: what the page waits for, over HTTP on the loopback.

Builds the office example in a temporary folder, serves it on a free port and
times, each over N requests (default 20):

* ``world``: ``GET /api/world`` (everything drawn: ~700 cells, 20 objects, the
  graph, the scene, the conversation; answered from the server's cache while the
  world stands still), against the baseline ``WorldView.world()`` called directly
  in the same process (what the cache saves);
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

Then the load test (``--load-seconds``, default 60; 0 skips it): the server runs
in a process of its own (``semmap serve``'s code), 50 keep-alive clients (one
asyncio thread here) ask ``GET /api/world`` back to back for 60 s, first alone
(``clean``), then while 1,000 stalled connections stay open (``stalled``, from a
third process: half sent nothing, half stopped in the middle of their headers;
each one the server closes is opened again, as an attacker would).  Goal: p99 <= 300 ms, 0 errors, 0
resets, and the stalled phase no slower.  The baseline, in the same run
(``--baseline-seconds``, default 20, per phase): the standard library's
``ThreadingHTTPServer`` as the web view used it before (a thread per connection,
listen backlog 5, no timeouts, the world computed on one worker thread for every
request), serving the same world.

Prints median and p90 milliseconds, the ratios, the load figures, and ends with
one JSON line.  Usage: ``python bench/web.py [-n N] [--load-seconds S]``.
"""

from __future__ import annotations

import argparse
import asyncio
import concurrent.futures
import http.client
import http.server
import json
import os
import resource
import statistics
import subprocess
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


# ----- the load test ------------------------------------------------------------------

CLIENTS = 50
STALLED = 1000


def _old_server(world: Path) -> http.server.ThreadingHTTPServer:
    """The baseline: ``GET /api/world`` as the stdlib server served it before uvicorn.

    ThreadingHTTPServer with its defaults (a thread per connection, a listen backlog
    of 5, no socket timeout), HTTP/1.1 keep-alive, the view refreshed and drawn on
    one worker thread for every request, the JSON written on the request's thread.
    """
    from semmap.worldview import WorldView

    view = WorldView(world)
    worker = concurrent.futures.ThreadPoolExecutor(max_workers=1)

    class Handler(http.server.BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"
        disable_nagle_algorithm = True

        def log_message(self, format, *args):  # noqa: A002 - http.server's name
            pass

        def do_GET(self):  # noqa: N802 - http.server's name
            doc = worker.submit(lambda: (view.refresh(), view.world())[1]).result()
            body = json.dumps(doc, ensure_ascii=False, allow_nan=False).encode("utf-8")
            self.send_response(200)
            self.send_header("Content-Type", "application/json; charset=utf-8")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    server.daemon_threads = True
    return server


def _serve(kind: str, world: str) -> int:
    """The server process of the load test: print its address, serve until killed."""
    if kind == "old":
        server = _old_server(Path(world))
        print(f"{server.server_address[0]} {server.server_address[1]}", flush=True)
        server.serve_forever()
        return 0
    server = make_server(world, port=0)
    print(f"{server.server_address[0]} {server.server_address[1]}", flush=True)
    try:
        server.serve_forever()
    finally:
        server.close()
    return 0


class _Tally:
    def __init__(self):
        self.ms: list[float] = []
        self.errors = 0
        self.resets = 0


async def _http_get(reader, writer, request: bytes) -> int:
    writer.write(request)
    head = await reader.readuntil(b"\r\n\r\n")
    length = 0
    for line in head.split(b"\r\n"):
        if line.lower().startswith(b"content-length:"):
            length = int(line.split(b":", 1)[1])
    await reader.readexactly(length)
    return int(head.split(b" ", 2)[1])


async def _client(address, until: float, tally: _Tally) -> None:
    """One keep-alive client asking for /api/world back to back until ``until``."""
    request = f"GET /api/world HTTP/1.1\r\nHost: {address[0]}:{address[1]}\r\n\r\n".encode()
    conn = None
    while time.monotonic() < until:
        t = time.perf_counter()
        try:
            if conn is None:
                conn = await asyncio.open_connection(*address)
            status = await _http_get(*conn, request)
        except (OSError, asyncio.IncompleteReadError, asyncio.LimitOverrunError):
            tally.resets += 1
            if conn is not None:
                conn[1].close()
            conn = None
            continue
        tally.ms.append((time.perf_counter() - t) * 1000.0)
        tally.errors += status != 200
    if conn is not None:
        conn[1].close()


async def _stall(address, stop: asyncio.Event, counts: dict, send: bool) -> None:
    """Keep one stalled connection open (reopen it when the server closes it).

    ``send``: it sends the start of a request's headers (else nothing at all)."""
    partial = f"GET /api/world HTTP/1.1\r\nHost: {address[0]}:{address[1]}\r\n".encode()
    while not stop.is_set():
        try:
            reader, writer = await asyncio.open_connection(*address)
        except OSError:
            counts["refused"] += 1
            await asyncio.sleep(0.5)
            continue
        counts["opened"] += 1
        counts["open"] += 1
        if send:
            writer.write(partial)
        closing = asyncio.ensure_future(reader.read(1))
        await asyncio.wait([closing, asyncio.ensure_future(stop.wait())], return_when=asyncio.FIRST_COMPLETED)
        counts["open"] -= 1
        if closing.done():
            counts["closed_by_server"] += 1
        else:
            closing.cancel()
        writer.close()


async def _stalled(address, n: int) -> None:
    """The stalled connections' process: ``n`` kept open until stdin closes.

    Prints one JSON line when they are open (``{"open": k}``), another at the end
    (still open, closed by the server meanwhile, refused)."""
    stop = asyncio.Event()
    counts = {"opened": 0, "open": 0, "closed_by_server": 0, "refused": 0}
    stallers = [asyncio.ensure_future(_stall(address, stop, counts, i % 2 == 0)) for i in range(n)]
    deadline = time.monotonic() + 30
    while counts["open"] < n and time.monotonic() < deadline:
        await asyncio.sleep(0.1)
    print(json.dumps({"open": counts["open"]}), flush=True)
    await asyncio.get_running_loop().run_in_executor(None, sys.stdin.read)
    at_end = counts["open"]
    stop.set()
    await asyncio.gather(*stallers, return_exceptions=True)
    print(json.dumps({"open": at_end, "closed_by_server": counts["closed_by_server"],
                      "refused": counts["refused"]}), flush=True)


async def _load(address, seconds: float) -> dict:
    """``CLIENTS`` clients asking for /api/world back to back for ``seconds``."""
    tally = _Tally()
    until = time.monotonic() + seconds
    await asyncio.gather(*(_client(address, until, tally) for _ in range(CLIENTS)))
    ms = sorted(tally.ms) or [float("nan")]
    return {"requests": len(tally.ms), "per_s": round(len(tally.ms) / seconds, 1),
            "median_ms": round(statistics.median(ms), 1), "p99_ms": round(ms[int(0.99 * (len(ms) - 1))], 1),
            "max_ms": round(ms[-1], 1), "errors": tally.errors, "resets": tally.resets}


def _phase(address, seconds: float, stalled: int) -> dict:
    """One phase; the stalled connections (if any) come from a process of their own, so
    that keeping them does not slow the measuring clients."""
    if not stalled:
        return asyncio.run(_load(address, seconds))
    proc = subprocess.Popen([sys.executable, __file__, "--stall", address[0], str(address[1]), str(stalled)],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        at_start = json.loads(proc.stdout.readline())["open"]
        out = asyncio.run(_load(address, seconds))
        proc.stdin.close()
        end = json.loads(proc.stdout.readline())
    finally:
        proc.kill()
        proc.wait(timeout=30)
    out.update(stalled_open_at_start=at_start, stalled_open_at_end=end["open"],
               stalled_closed_by_server=end["closed_by_server"])
    return out


def _load_test(world: Path, kind: str, seconds: float) -> dict:
    """Both phases against a server process of ``kind`` (new or old) on ``world``."""
    proc = subprocess.Popen([sys.executable, __file__, "--serve", kind, str(world)], stdout=subprocess.PIPE,
                            text=True, env={**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"})
    try:
        host, port = proc.stdout.readline().split()
        address = (host, int(port))
        conn = http.client.HTTPConnection(host, int(port), timeout=60)
        conn.request("GET", "/api/world")  # warm: the map and the first world JSON
        conn.getresponse().read()
        conn.close()
        out = {}
        for phase, stalled in (("clean", 0), ("stalled", STALLED)):
            out[phase] = _phase(address, seconds, stalled)
            f = out[phase]
            extra = (f"  stalled open {f['stalled_open_at_start']}/{f['stalled_open_at_end']} (start/end), "
                     f"{f['stalled_closed_by_server']} closed by the server") if stalled else ""
            print(f"load {kind:3s} {phase:7s} {CLIENTS} clients {seconds:g} s: {f['requests']:6d} requests "
                  f"({f['per_s']:7.1f}/s)  median {f['median_ms']:7.1f} ms  p99 {f['p99_ms']:7.1f} ms  "
                  f"max {f['max_ms']:7.1f} ms  errors {f['errors']}  resets {f['resets']}{extra}", flush=True)
        return out
    finally:
        proc.kill()
        proc.wait(timeout=30)


def _more_open_files() -> None:
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    want = 4 * STALLED if hard == resource.RLIM_INFINITY else min(4 * STALLED, hard)
    if soft < want:
        resource.setrlimit(resource.RLIMIT_NOFILE, (want, hard))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=20, help="requests per figure (default 20)")
    ap.add_argument("--load-seconds", type=float, default=60.0,
                    help="seconds of each phase of the load test (default 60; 0 skips it)")
    ap.add_argument("--baseline-seconds", type=float, default=20.0,
                    help="seconds of each phase against the old stdlib server (default 20; 0 skips it)")
    ap.add_argument("--serve", nargs=2, metavar=("KIND", "WORLD"), help=argparse.SUPPRESS)
    ap.add_argument("--stall", nargs=3, metavar=("HOST", "PORT", "N"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.serve:
        return _serve(*args.serve)
    if args.stall:
        _more_open_files()
        asyncio.run(_stalled((args.stall[0], int(args.stall[1])), int(args.stall[2])))
        return 0
    _more_open_files()
    n = max(3, args.n)
    with tempfile.TemporaryDirectory() as tmp:
        world = Path(tmp) / "office"
        init_example(world, "office")
        server = make_server(world, port=0)
        thread = threading.Thread(target=server.serve_forever, daemon=True)
        thread.start()
        host, port = server.server_address[:2]
        conn = http.client.HTTPConnection(host, port, timeout=60)  # keep-alive, as the browser

        def send(method, path, body=None, headers=None):
            for attempt in (1, 2):  # as a browser: an idle connection the server closed is opened again
                try:
                    conn.request(method, path, body=body, headers=headers or {})
                    r = conn.getresponse()
                    break
                except (http.client.RemoteDisconnected, ConnectionResetError, BrokenPipeError):
                    conn.close()
                    if attempt == 2:
                        raise
            body = r.read()
            assert r.status == 200, (path, r.status, body[:200])
            return body

        def get(path):
            return send("GET", path)

        def post(path, payload):
            return json.loads(send("POST", path, json.dumps(payload),
                                   {"Content-Type": "application/json", "X-CSRF-Token": server.token}))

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
        if args.load_seconds > 0:
            loaded = Path(tmp) / "loaded"
            init_example(loaded, "office")
            (loaded / ".lock").unlink(missing_ok=True)
            figures["load"] = {"clients": CLIENTS, "stalled": STALLED, "seconds": args.load_seconds,
                               "new": _load_test(loaded, "new", args.load_seconds)}
            if args.baseline_seconds > 0:
                figures["load"]["old_seconds"] = args.baseline_seconds
                figures["load"]["old"] = _load_test(loaded, "old", args.baseline_seconds)
    print(json.dumps({"bench": "web", **figures}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
