"""`semmap sync` and `semmap sparql --store` on the command line; bad input leaves the world as it was."""

from __future__ import annotations

import http.server
import json
import threading

import pytest

from tests.fleet._fleet import new_world, semmap, shared, sync, tree_bytes
from tests.fleet.conftest import free_port


def test_sync_prints_what_it_pushed_and_pulled_and_exits_0(tmp_path, oxigraph):
    a = new_world(tmp_path / "a", ["area(kitchen)", "label(kitchen,kitchen)"])
    b = new_world(tmp_path / "b")
    done = semmap("sync", "-w", str(a), "--store", oxigraph.url, "--robot", "ra")
    assert done.returncode == 0, done.stderr
    assert "pushed 2 changes as robot ra (batch 1): 2 added, 0 retracted" in done.stdout
    done = semmap("sync", "-w", str(b), "--store", oxigraph.url, "--robot", "rb")
    assert done.returncode == 0, done.stderr
    assert "pulled 2 changes from 1 robot (ra): 2 applied" in done.stdout
    again = semmap("sync", "-w", str(b), "--store", oxigraph.url)  # the name is remembered
    assert again.returncode == 0 and "as robot rb" in again.stdout and "pulled nothing" in again.stdout
    assert shared(b) == ["area(kitchen)", "label(kitchen,kitchen)"]


def test_query_and_update_urls_name_the_endpoints(tmp_path, oxigraph):
    a = new_world(tmp_path / "a", ["area(kitchen)"])
    done = semmap("sync", "-w", str(a), "--query-url", oxigraph.url + "/query",
                  "--update-url", oxigraph.url + "/update", "--robot", "ra")
    assert done.returncode == 0, done.stderr
    assert "pushed 1 change " in done.stdout


def test_sparql_store_runs_over_the_union_of_the_fleets_worlds(tmp_path, oxigraph):
    a = new_world(tmp_path / "a", ["instance_of(door1,'Door')", "object(door1,pose(1.0,2.0,0.0),[])"])
    b = new_world(tmp_path / "b", ["instance_of(door2,'Door')", "label(door2,'back door')"])
    sync(a, oxigraph.url, "ra")
    sync(b, oxigraph.url, "rb")
    done = semmap("sparql", "--store", oxigraph.url, "--json",
                  "SELECT ?d ?x WHERE { ?d a sm:Door . OPTIONAL { ?d sm:x ?x } } ORDER BY ?d")
    assert done.returncode == 0, done.stderr
    rows = json.loads(done.stdout)
    assert [r["d"] for r in rows] == ["w:door1", "w:door2"]
    assert float(rows[0]["x"]) == 1.0 and "x" not in rows[1]  # the store writes doubles its own way
    ask = semmap("sparql", "--store", oxigraph.url, 'ASK { ?d rdfs:label "back door" }')
    assert (ask.returncode, ask.stdout.strip()) == (0, "yes")


def _assert_unchanged_and_one_line(done, before, world, status, words):
    assert done.returncode == status, (done.stdout, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    for w in words:
        assert w in lines[0], lines[0]
    assert tree_bytes(world) == before


def test_an_unreachable_store_is_exit_1_and_leaves_the_world_as_it_was(tmp_path):
    a = new_world(tmp_path / "a", ["area(kitchen)"])
    before = tree_bytes(a)
    done = semmap("sync", "-w", str(a), "--store", f"http://127.0.0.1:{free_port()}", "--robot", "ra")
    _assert_unchanged_and_one_line(done, before, a, 1, ["cannot reach store"])
    assert not (a / "sync").exists()


class _Answer(http.server.BaseHTTPRequestHandler):
    status = 500
    body = b"internal error"

    def do_POST(self):  # noqa: N802 (http.server's name)
        self.rfile.read(int(self.headers.get("Content-Length", 0)))
        self.send_response(self.status)
        self.send_header("Content-Type", "application/sparql-results+json")
        self.end_headers()
        self.wfile.write(self.body)

    def log_message(self, *args):
        pass


@pytest.fixture
def bad_server():
    servers = []

    def start(status: int, body: bytes) -> str:
        handler = type("H", (_Answer,), {"status": status, "body": body})
        server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
        threading.Thread(target=server.serve_forever, daemon=True).start()
        servers.append(server)
        return f"http://127.0.0.1:{server.server_address[1]}"

    yield start
    for s in servers:
        s.shutdown()


@pytest.mark.parametrize("status, body, words", [
    (500, b"internal error", ["HTTP 500", "internal error"]),
    (200, b"<html>not results</html>", ["not SPARQL JSON results"]),
    (200, b'{"head": {}, "results": {"bindings": 7}}', ["not SPARQL SELECT results"]),
])
def test_a_store_that_answers_errors_or_garbage_is_exit_1_and_changes_nothing(tmp_path, bad_server, status,
                                                                               body, words):
    a = new_world(tmp_path / "a", ["area(kitchen)"])
    before = tree_bytes(a)
    done = semmap("sync", "-w", str(a), "--store", bad_server(status, body), "--robot", "ra")
    _assert_unchanged_and_one_line(done, before, a, 1, words)


@pytest.mark.parametrize("triples, words", [
    ('<G#fact-x> smf:prolog "halt" ; smf:state smf:present ; smf:changedIn <G#batch-1> .', ["halt"]),
    ('<G#fact-x> smf:prolog "area(x)" ; smf:state smf:gone ; smf:changedIn <G#batch-1> .', ["state"]),
    ('<G#fact-x> smf:prolog "area(X)" ; smf:state smf:present ; smf:changedIn <G#batch-1> .', ["area(X)"]),
])
def test_a_fleet_graph_holding_triples_semmap_did_not_write_is_exit_2_and_changes_nothing(
        tmp_path, oxigraph, triples, words):
    a = new_world(tmp_path / "a", ["area(kitchen)"])
    sync(a, oxigraph.url, "ra")
    g = "https://w3id.org/semmap/fleet/robot/intruder"
    body = ('<G#world> a smf:World ; smf:robot "intruder" ; smf:counter 1 ; smf:epoch "e" . '
            '<G#batch-1> smf:seq 1 ; smf:stamp 5 . ' + triples).replace("G#", g + "#")
    oxigraph.update("PREFIX smf: <https://w3id.org/semmap/fleet#> INSERT DATA { GRAPH <" + g + "> { "
                    + body + " } }")
    before = tree_bytes(a)
    done = semmap("sync", "-w", str(a), "--store", oxigraph.url)
    _assert_unchanged_and_one_line(done, before, a, 2, ["semmap did not write", *words])


@pytest.mark.parametrize("args, words", [
    (["--store", "ftp://127.0.0.1/x"], ["not an http(s) URL"]),
    (["--store", "http://127.0.0.1:1", "--robot", "bad name!"], ["bad robot name"]),
    ([], ["needs a store"]),
])
def test_bad_arguments_are_exit_2_with_one_line(tmp_path, args, words):
    a = new_world(tmp_path / "a", ["area(kitchen)"])
    before = tree_bytes(a)
    done = semmap("sync", "-w", str(a), *args)
    _assert_unchanged_and_one_line(done, before, a, 2, words)


def test_sparql_store_with_a_bad_query_is_exit_2_and_with_no_store_exit_1(tmp_path, oxigraph):
    bad = semmap("sparql", "--store", oxigraph.url, "SELECT ?x WHERE { ?x")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1, bad.stderr
    assert "refused the query" in bad.stderr
    gone = semmap("sparql", "--store", f"http://127.0.0.1:{free_port()}", "ASK {}")
    assert gone.returncode == 1 and "cannot reach store" in gone.stderr
