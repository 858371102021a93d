"""``semmap sync`` and ``semmap sparql --store``: a world in a fleet that shares one map.

``semmap sync -w W --store URL [--robot NAME] [--watch [N]]`` pushes this
world's changes to a SPARQL 1.1 store and pulls the other robots' (see
:mod:`semmap.sync`); ``semmap sparql --store URL QUERY`` runs a query over the
union of every robot's world on the store.  Exit status: 0 done, 1 the store
could not be reached or refused (nothing unacknowledged is marked as synced),
2 bad input (one line on stderr; the world is left as it was).
"""

from __future__ import annotations

import argparse
import re
import shutil
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Any, Callable

from semmap.cli_common import add_world_option, number_in, open_world, print_json, world_path

# semmap.sync (rdflib, the KB) is imported when a command runs, not here.

__all__ = ["register", "cmd_sync", "cmd_sparql_store", "add_store_options", "start_background_sync",
           "FleetSyncTask", "session_sync_tasks", "repl_sync"]

_PREFIXES = {
    "sm": "https://w3id.org/semmap/domain#",
    "w": "https://w3id.org/semmap/world/fleet#",
    "smf": "https://w3id.org/semmap/fleet#",
    "rdf": "http://www.w3.org/1999/02/22-rdf-syntax-ns#",
    "rdfs": "http://www.w3.org/2000/01/rdf-schema#",
    "owl": "http://www.w3.org/2002/07/owl#",
    "xsd": "http://www.w3.org/2001/XMLSchema#",
    "skos": "http://www.w3.org/2004/02/skos/core#",
}


_period = number_in(float, 0.05, 86400, "a period is a number of seconds,")


def add_store_options(p: argparse.ArgumentParser, *, session: bool = False) -> None:
    """``--store URL``, ``--query-url``, ``--update-url``, ``--robot``, ``--store-timeout``
    (and, for a session such as ``serve`` or ``repl``, ``--sync-every N``)."""
    p.add_argument("--store", metavar="URL",
                   help="the SPARQL 1.1 store's base URL (Oxigraph: BASE/query and BASE/update)"
                   + ("; the world syncs with it while this runs" if session else ""))
    if session:
        p.add_argument("--sync-every", type=_period, default=5.0, metavar="N",
                       help="with --store: seconds between syncs (default 5)")
    p.add_argument("--query-url", metavar="URL", help="the store's query endpoint, when not BASE/query")
    p.add_argument("--update-url", metavar="URL", help="the store's update endpoint, when not BASE/update")
    p.add_argument("--robot", metavar="NAME", help="this world's robot name in the fleet "
                   "(default: the name it synced as before, else HOST-FOLDER)")
    p.add_argument("--store-timeout", type=float, default=10.0, metavar="S",
                   help="seconds to wait for the store to answer (default 10)")


def _store(args: argparse.Namespace) -> Any:
    from semmap.fleet_store import store_from_urls
    return store_from_urls(args.store, args.query_url, args.update_url, timeout=args.store_timeout)


def _sync_once(args: argparse.Namespace, store: Any) -> Any:
    """One sync of the world named by ``args``; the report."""
    from semmap.sync import FleetSync

    folder = world_path(args) / "sync"
    fresh = not folder.exists()
    with open_world(args) as kb:
        syncer = None
        try:
            syncer = FleetSync(kb, store, args.robot, exclusive=True)
            return syncer.sync()
        except BaseException:
            if fresh and syncer is not None and _nothing_recorded(syncer):
                syncer.close()
                syncer = None
                shutil.rmtree(folder, ignore_errors=True)  # a first sync that failed leaves no trace
            elif fresh and syncer is None:
                shutil.rmtree(folder, ignore_errors=True)
            raise
        finally:
            if syncer is not None:
                syncer.close()


def _nothing_recorded(syncer: Any) -> bool:
    state = syncer.state
    return state.get_int("own_counter") == 0 and not state.seen() and state.pending() is None


def cmd_sync(args: argparse.Namespace) -> int:
    """``semmap sync``: once, or every N seconds with ``--watch``."""
    from semmap.fleet_store import StoreUnavailable

    store = _store(args)
    if args.watch is None:
        try:
            report = _sync_once(args, store)
        except StoreUnavailable as e:
            print(f"semmap: sync failed: {_one_line(str(e))}", file=sys.stderr)
            return 1
        print("\n".join(report.lines()))
        return 0
    return _watch(args, store)


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def _watch(args: argparse.Namespace, store: Any) -> int:
    from kb.errors import KBError
    from semmap.fleet_store import StoreUnavailable

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _interrupt)  # `kill PID` stops it as Ctrl-C does
    print(f"syncing world {world_path(args)} with {store.update_url} every {args.watch:g} s (Ctrl-C stops)",
          flush=True)
    try:
        while True:
            started = time.monotonic()
            try:
                report = _sync_once(args, store)
                if report.pushed or report.robots_pulled or report.notes:
                    print("\n".join(report.lines()), flush=True)
            except StoreUnavailable as e:
                print(f"semmap: sync failed, retrying in {args.watch:g} s: {_one_line(str(e))}",
                      file=sys.stderr, flush=True)
            except KBError as e:
                if "open for writing in another process" not in str(e):
                    raise
                print("semmap: the world is busy in another process; retrying", file=sys.stderr, flush=True)
            time.sleep(max(0.0, args.watch - (time.monotonic() - started)))
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
    return 0


class FleetSyncTask:
    """A sync every N seconds beside ``semmap serve`` (a :class:`semmap.web.BackgroundTask`).

    The web view holds its world read-only, so each round opens the world for
    writing, syncs and closes it; a round finding the world busy (a robot session
    drives it) waits for the next one.  The view reloads what the sync changed.
    """

    def __init__(self, args: argparse.Namespace, log: Callable[[str], None]):
        self.args, self.log = args, log
        self.store = _store(args)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def start(self, server: Any = None) -> None:
        self._thread = threading.Thread(target=self._run, name="semmap-fleet-sync", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        from kb.errors import SemmapError
        while True:
            try:
                report = _sync_once(self.args, self.store)
                if report.pushed or report.robots_pulled or report.notes:
                    self.log("sync: " + "; ".join(report.lines()))
            except SemmapError as e:
                if "open for writing in another process" not in str(e):
                    self.log(f"sync failed: {_one_line(str(e))}")
            if self._stop.wait(self.args.sync_every):
                return

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=30)


def session_sync_tasks(args: argparse.Namespace) -> list:
    """``[FleetSyncTask]`` when ``--store`` was given to ``serve``, else ``[]``."""
    if not (getattr(args, "store", None) or getattr(args, "query_url", None)):
        return []
    return [FleetSyncTask(args, lambda line: print(f"semmap: {line}", file=sys.stderr, flush=True))]


def start_background_sync(kb: Any, store: Any, robot: str | None, period: float,
                          log: Callable[[str], None]) -> Callable[[], None]:
    """Sync ``kb`` with ``store`` every ``period`` seconds in a thread while a session runs.

    For ``semmap serve`` and ``semmap repl``: the KB is shared with the session
    (its calls are serialised), failures are logged and retried.  Returns a
    function that stops the thread.
    """
    from semmap.fleet_store import SyncError
    from semmap.sync import FleetSync

    stop = threading.Event()

    def run() -> None:
        syncer = None
        try:
            syncer = FleetSync(kb, store, robot, exclusive=False)
            while True:
                try:
                    report = syncer.sync()
                    if report.pushed or report.robots_pulled or report.notes:
                        log("; ".join(report.lines()))
                except SyncError as e:
                    log(f"sync failed: {_one_line(str(e))}")
                if stop.wait(period):
                    break
        except Exception as e:  # a bad robot name, a sync state that cannot be opened
            log(f"sync stopped: {_one_line(str(e))}")
        finally:
            if syncer is not None:
                syncer.close()

    thread = threading.Thread(target=run, name="semmap-fleet-sync", daemon=True)
    thread.start()

    def stopper() -> None:
        stop.set()
        thread.join(timeout=30)

    return stopper


def repl_sync(args: argparse.Namespace, kb: Any) -> Callable[[], None]:
    """For ``semmap repl --store URL``: sync the REPL's open world in a thread; returns the stopper."""
    if not (getattr(args, "store", None) or getattr(args, "query_url", None)):
        return lambda: None
    return start_background_sync(kb, _store(args), args.robot, args.sync_every,
                                 lambda line: print(f"\nsemmap: {line}", file=sys.stderr, flush=True))


# ---------------------------------------------------------------- sparql --store

def _with_prefixes(query: str) -> str:
    declared = {m.group(1) for m in re.finditer(r"(?i)\bPREFIX\s+([A-Za-z][\w.-]*)?:", query)}
    head = "".join(f"PREFIX {p}: <{iri}>\n" for p, iri in _PREFIXES.items() if p not in declared)
    return head + query


def _short(cell: dict) -> str:
    value = cell.get("value", "")
    if cell.get("type") == "uri":
        for prefix, iri in _PREFIXES.items():
            if value.startswith(iri) and re.fullmatch(r"[\w%.-]*", value[len(iri):]):
                return f"{prefix}:{value[len(iri):]}"
        return f"<{value}>"
    return value


def cmd_sparql_store(args: argparse.Namespace) -> int:
    """``semmap sparql --store URL QUERY``: the query over the union of the fleet's worlds."""
    import json
    import urllib.parse

    from semmap.fleet_rdf import counters_query
    from semmap.fleet_store import SparqlStore, StoreUnavailable, SyncError, binding_value

    from semmap.fleet_store import store_from_urls

    store = store_from_urls(args.store, args.query_url, args.update_url or args.query_url,
                            timeout=args.store_timeout)
    query = _read_query(args.query)
    try:
        graphs = sorted({binding_value(r, "g") for r in store.select(counters_query())})
        params = urllib.parse.urlencode([("default-graph-uri", g) for g in graphs])
        union = SparqlStore(store.query_url + ("&" if "?" in store.query_url else "?") + params
                            if graphs else store.query_url, store.update_url, store.timeout)
        kind, data = union.query_raw(_with_prefixes(query), "application/sparql-results+json, text/turtle;q=0.9")
    except StoreUnavailable as e:
        if " HTTP 400 " in str(e):
            raise SyncError(f"the store refused the query: {_one_line(str(e))}") from None
        print(f"semmap: sparql failed: {_one_line(str(e))}", file=sys.stderr)
        return 1
    if "json" not in kind:
        sys.stdout.write(data.decode("utf-8", "replace"))
        return 0 if data.strip() else 1
    try:
        doc = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError):
        print(f"semmap: sparql failed: the store answered {kind} that is not JSON", file=sys.stderr)
        return 1
    if "boolean" in doc:
        print_json(doc["boolean"]) if args.json else print("yes" if doc["boolean"] else "no")
        return 0 if doc["boolean"] else 1
    names = doc.get("head", {}).get("vars", [])
    rows = doc.get("results", {}).get("bindings", [])
    if args.json:
        print_json([{k: _short(v) for k, v in row.items()} for row in rows])
    else:
        print("\t".join(names))
        for row in rows:
            print("\t".join(_short(row[n]) if n in row else "" for n in names))
    return 0 if rows else 1


def _read_query(text: str) -> str:
    from semmap.fleet_store import SyncError

    if not text.startswith("@"):
        return text
    try:
        return Path(text[1:]).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise SyncError(f"cannot read query file {text[1:]}: {getattr(e, 'strerror', None) or e}") from None


def _one_line(text: str) -> str:
    return " ".join(text.split())


# ---------------------------------------------------------------- registration

def register(subparsers: Any) -> None:
    """Add ``sync`` to the command line, and ``--store`` to ``sparql`` (when that command exists)."""
    p = subparsers.add_parser("sync", help="push this world's changes to a SPARQL store, pull the fleet's")
    add_world_option(p)
    add_store_options(p)
    p.add_argument("--watch", nargs="?", type=_period, const=5.0, default=None, metavar="N",
                   help="keep syncing every N seconds (default 5) until Ctrl-C")
    p.set_defaults(func=_require_store(cmd_sync))

    sparql = subparsers.choices.get("sparql")
    if sparql is not None:
        sparql.add_argument("--store", metavar="URL",
                            help="run the query on this SPARQL store, over the union of the fleet's worlds")
        sparql.add_argument("--query-url", metavar="URL", help="the store's query endpoint, when not BASE/query")
        sparql.set_defaults(update_url=None, robot=None, store_timeout=10.0)
        local = sparql.get_default("func")
        sparql.set_defaults(func=lambda a: cmd_sparql_store(a) if (a.store or a.query_url) else local(a))


def _require_store(func: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    def run(args: argparse.Namespace) -> int:
        from semmap.fleet_store import SyncError
        if not args.store and not (args.query_url and args.update_url):
            raise SyncError("semmap sync needs a store: pass --store URL (e.g. http://127.0.0.1:7878)")
        return func(args)
    return run
