"""The web view's HTTP server under hostile and slow clients (no browser).

Every answer is JSON with a 4xx/5xx status on bad input, on the same kept-alive
connection; slow and stalled clients are cut off and do not hold up the others;
the Host check holds on every address; background tasks live as long as serving.
The fuzz cases that once broke the stdlib server are kept here, as hypothesis tests.
"""

from __future__ import annotations

import http.client
import json
import socket
import threading

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from semmap import web
from semmap.cli import main
from semmap.web import allowed_hosts, make_server

from tests.web._http import post_json, request, world_bytes
from tests.web.conftest import LiveServer

ROUTES = {"/api/goto": "target", "/api/command": "text", "/api/walk": "target",
          "/api/point": "target", "/api/query": "goal"}


@pytest.fixture(scope="module")
def shared(office_template, tmp_path_factory):
    """One server with the Prolog box on, for the many requests of the fuzz tests."""
    import shutil

    world = tmp_path_factory.mktemp("fuzz") / "world"
    shutil.copytree(office_template, world)
    server = LiveServer(world, allow_prolog=True)
    yield server
    server.stop()


def _connect(live) -> http.client.HTTPConnection:
    host, port = live.server.server_address
    return http.client.HTTPConnection(host, port, timeout=30)


def _post(conn, live, path: str, body: bytes | str) -> tuple[int, dict]:
    conn.request("POST", path, body=body, headers={"Content-Type": "application/json",
                                                   "X-CSRF-Token": live.token})
    r = conn.getresponse()
    return r.status, json.loads(r.read())


def _raw(live, data: bytes) -> socket.socket:
    sock = socket.create_connection(live.server.server_address, timeout=30)
    sock.sendall(data)
    return sock


def _head(live, method: str, path: str, extra: str = "") -> bytes:
    host, port = live.server.server_address
    return (f"{method} {path} HTTP/1.1\r\nHost: {host}:{port}\r\nContent-Type: application/json\r\n"
            f"X-CSRF-Token: {live.token}\r\n{extra}").encode()


def _answer(sock: socket.socket) -> tuple[int, dict]:
    r = http.client.HTTPResponse(sock)
    r.begin()
    return r.status, json.loads(r.read())


def _closed_by_server(sock: socket.socket) -> bool:
    try:
        return sock.recv(1) == b""
    except ConnectionResetError:
        return True


# ----- hostile JSON: a JSON 400, the connection kept --------------------------------

DEEP = "[" * 4000 + "]" * 4000
HOSTILE = [
    ("/api/walk", '{"target": [1e308, 1e308]}'),
    ("/api/walk", '{"target": [-1e308, 5]}'),
    ("/api/walk", '{"target": [%s, 1]}' % ("9" * 400)),
    ("/api/goto", '{"target": %s}' % ("9" * 400)),
    ("/api/walk", '{"target": %s}' % ("9" * 5000)),
    ("/api/walk", '{"target": ' + DEEP + "}"),
    ("/api/command", DEEP),
    ("/api/walk", '{"target": [NaN, 1]}'),
    ("/api/walk", '{"target": [Infinity, -Infinity]}'),
    ("/api/walk", '{"target": [1, 2, 3]}'),
    ("/api/walk", '{"target": [true, false]}'),
    ("/api/point", '{"target": {"a": [1, {"b": null}]}}'),
]


@pytest.mark.parametrize("path,body", HOSTILE, ids=[f"{p}-{b[:24]}" for p, b in HOSTILE])
def test_hostile_json_gets_a_json_400_on_the_same_connection(shared, path, body):
    before = world_bytes(shared.world)
    conn = _connect(shared)
    try:
        status, doc = _post(conn, shared, path, body)
        assert status == 400 and doc["status"] == 400 and doc["error"]
        assert "Traceback" not in doc["error"]
        conn.request("GET", "/api/version")  # the connection was not dropped
        assert conn.getresponse().status == 200
    finally:
        conn.close()
    assert world_bytes(shared.world) == before


json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=30),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=3),
    max_leaves=12)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(path=st.sampled_from(sorted(ROUTES)), value=json_values, wrapped=st.booleans())
def test_any_json_body_gets_a_json_answer_never_a_500(shared, path, value, wrapped):
    payload = {ROUTES[path]: value} if wrapped else value
    conn = _connect(shared)
    try:
        status, doc = _post(conn, shared, path, json.dumps(payload))
        assert status in (200, 400, 403, 404, 409), doc
        if status != 200:
            assert doc["status"] == status and doc["error"]
    finally:
        conn.close()


@settings(max_examples=80, deadline=None)
@given(body=st.binary(max_size=200), path=st.sampled_from(sorted(ROUTES)))
def test_any_bytes_body_gets_a_json_answer_never_a_500(shared, body, path):
    conn = _connect(shared)
    try:
        status, doc = _post(conn, shared, path, body)
        assert status in (200, 400, 403, 404, 409), doc
        assert doc.get("status", 200) == status
    finally:
        conn.close()


@settings(max_examples=60, deadline=None)
@given(host=st.text(st.characters(min_codepoint=33, max_codepoint=126), min_size=1, max_size=40))
def test_any_foreign_host_header_gets_a_json_421(shared, host):
    port = shared.server.server_address[1]
    if host.lower() in allowed_hosts("127.0.0.1", port):
        return
    status, _, body = request(shared.url, path="/api/world", headers={"Host": host})
    assert status == 421 and json.loads(body)["status"] == 421


# ----- every error is JSON ------------------------------------------------------------

@pytest.mark.parametrize("method,path,status", [("GET", "/nothing", 404), ("GET", "/api/nothing", 404),
                                                ("GET", "/api/goto", 405), ("DELETE", "/api/world", 405),
                                                ("POST", "/api/world", 405)])
def test_routing_errors_are_json(live, method, path, status):
    got, headers, body = request(live.url, method, path, body=b"{}" if method == "POST" else None)
    assert got == status and headers["Content-Type"].startswith("application/json")
    assert json.loads(body)["status"] == status


@pytest.mark.parametrize("data", [b"GARBAGE\r\n\r\n", b"GET / HTTP/1.1\r\nX: a\x01b\r\n\r\n",
                                  b"GET / HTTP/1.1\r\nBad Header\r\n\r\n", b"\x00\xff\r\n\r\n"])
def test_a_request_that_is_not_http_gets_a_json_400(live, data):
    sock = _raw(live, data)
    try:
        status, doc = _answer(sock)
        assert status == 400 and "not an HTTP/1.1 request" in doc["error"]
    finally:
        sock.close()
    assert request(live.url, path="/api/version")[0] == 200


def test_post_without_content_length_gets_411(live):
    sock = _raw(live, _head(live, "POST", "/api/goto", "Transfer-Encoding: chunked\r\n\r\n") + b"0\r\n\r\n")
    try:
        status, doc = _answer(sock)
        assert status == 411 and "Content-Length" in doc["error"]
    finally:
        sock.close()


# ----- slow and stalled clients -----------------------------------------------------

def test_a_body_shorter_than_its_content_length_gets_408_and_holds_no_one_up(live, monkeypatch):
    monkeypatch.setattr(web, "BODY_SECONDS", 1.0)
    before = world_bytes(live.world)
    sock = _raw(live, _head(live, "POST", "/api/goto", "Content-Length: 100\r\n\r\n") + b'{"target": "lab')
    try:
        assert request(live.url, path="/api/version")[0] == 200  # served meanwhile
        assert post_json(live, "/api/command", {"text": "what is this"})[0] == 200  # the world worker too
        status, doc = _answer(sock)
        assert status == 408 and "Content-Length says 100 bytes" in doc["error"]
        assert _closed_by_server(sock)
    finally:
        sock.close()
    assert world_bytes(live.world) == before


def test_stalled_connections_are_closed_and_do_not_stop_others(live, monkeypatch):
    monkeypatch.setattr(web, "HEADER_SECONDS", 1.0)
    stalled = [_raw(live, b"" if i % 2 else _head(live, "GET", "/api/world")) for i in range(200)]
    try:
        status, _, body = request(live.url, path="/api/world")
        assert status == 200 and json.loads(body)["areas"]
        assert all(_closed_by_server(s) for s in stalled)
    finally:
        for s in stalled:
            s.close()


@pytest.mark.parametrize("goal", ["between(1, inf, X), X < 0", "length(L, 5000000), msort(L, S)"])
def test_a_slow_prolog_goal_does_not_hold_up_the_page(live_prolog, goal):
    assert request(live_prolog.url, path="/api/world")[0] == 200
    answers: list = []
    slow = threading.Thread(target=lambda: answers.append(post_json(live_prolog, "/api/query", {"goal": goal})))
    slow.start()
    try:
        while not live_prolog.server._waiting and slow.is_alive():
            threading.Event().wait(0.01)  # until the goal is on the world's worker
        for path in ("/api/world", "/api/version"):
            assert request(live_prolog.url, path=path)[0] == 200
        assert not answers  # both answered while the goal still ran
    finally:
        slow.join(timeout=60)
    status, doc = answers[0]
    assert status == 400 and "stopped the goal" in doc["error"]


# ----- hosts -------------------------------------------------------------------------

def test_every_address_still_checks_the_host_against_allow_host(office):
    server = make_server(office, host="0.0.0.0", port=0, allow_hosts=["Robot.Local", "10.0.0.7"])
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        port = server.server_address[1]
        url = f"http://127.0.0.1:{port}/"
        for host in (f"robot.local:{port}", f"10.0.0.7:{port}", f"localhost:{port}", f"127.0.0.1:{port}"):
            assert request(url, path="/api/version", headers={"Host": host})[0] == 200, host
        for host in (f"attacker.example:{port}", "robot.local:80", f"0.0.0.0:{port}", ""):
            status, _, body = request(url, path="/api/version", headers={"Host": host})
            assert status == 421 and "Host" in json.loads(body)["error"], host
    finally:
        server.shutdown()
        thread.join(timeout=10)
        server.close()


@pytest.mark.parametrize("name", ["http://robot.local", "robot.local:8000", "*.local", "", "a b"])
def test_bad_allow_host_exits_2_naming_it(office, capsys, name):
    assert main(["serve", "-w", str(office), "--port", "0", "--allow-host", name]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--allow-host" in err


# ----- background tasks ----------------------------------------------------------------

def test_background_tasks_start_and_stop_with_serving(office):
    events: list = []

    class Task:
        def __init__(self, name):
            self.name = name

        def start(self, server):
            events.append(("start", self.name, server.call(lambda: server.view.version)))

        def stop(self):
            events.append(("stop", self.name))

    server = make_server(office, port=0, background=[Task("a"), Task("b")])
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        assert request(server.url, path="/api/version")[0] == 200
        assert events == [("start", "a", 1), ("start", "b", 1)]
    finally:
        server.shutdown()
        thread.join(timeout=10)
        server.close()
    assert events[2:] == [("stop", "b"), ("stop", "a")]
