"""Fleet sync: one world <-> a SPARQL 1.1 store shared by several robots.

A sync pushes every change acknowledged in the world since the last sync to
this robot's named graph, then pulls every other robot's changes since the
counters it has seen, and applies them in one KB transaction (the model on
the store: :mod:`semmap.fleet_rdf`; the merge rules: :mod:`semmap.fleet_merge`;
the local state: :mod:`semmap.sync_state`).  It needs no journal hook: the
world's facts are compared with the facts as last agreed with the store,
kept in ``WORLD/sync/`` and updated only after the store acknowledged.

Crash safety, step by step:

* a push is one compare-and-swap UPDATE; its batch carries a nonce that the
  sync reads back before recording it as acknowledged.  A push that landed
  but whose acknowledgement was lost (the robot or the server killed in
  between) is found by the next sync (the counter on the store is ahead) and
  adopted from the store, not pushed again;
* a pull is recorded as *pending* before the KB transaction and cleared
  after; a crash in between re-applies it (idempotently) before anything
  else, so pulled facts are never mistaken for local changes;
* the store losing this robot's graph (restored from an old backup, wiped)
  is noticed (counter behind, or no graph) and the graph is rebuilt under a
  new epoch, so every other robot pulls it again from the start.

Examples:
    >>> from semmap.fleet_store import store_from_urls
    >>> store_from_urls("http://127.0.0.1:7878").update_url
    'http://127.0.0.1:7878/update'
"""

from __future__ import annotations

import datetime
import json
import os
import re
import socket
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from kb.errors import KBError
from kb.store import JOURNAL, SNAPSHOT
from kb.terms import Compound, Var, is_ground, to_text
from semmap.fleet_domain import domain_classes, update_domain_owl
from semmap.fleet_merge import Decision, Pulled, decide, fact_key
from semmap.fleet_rdf import (FactChange, changes_query, counters_query, fact_triples, graph_iri,
                              own_graph_query, push_update, robot_of_graph, SMF)
from semmap.fleet_store import SparqlStore, StoreUnavailable, SyncError, binding_value
from semmap.sync_report import SyncReport
from semmap.sync_state import Register, SyncState

__all__ = ["FleetSync", "SyncReport", "LOCAL_ONLY", "check_robot_name"]

LOCAL_ONLY = {("robot_pose", 1)}
"""Facts that stay in their world: each robot has its own pose."""

_ROBOT_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")
_PARSE_CHUNK = 2000
_PULL_GRAPHS = 25  # graphs per pull query
_SCAN_ABOVE = 200  # a pull of more facts checks them against one scan of the world
_PUSH_CHUNK = 2000  # facts per push (one batch each): a big first push is several bounded requests


def check_robot_name(name: str) -> str:
    """A robot name: letters, digits, ``_ . -``, at most 64 characters."""
    if not _ROBOT_RE.fullmatch(name or ""):
        raise SyncError(f"bad robot name {name!r}: use letters, digits, '_', '.' or '-' "
                        "(at most 64, starting with a letter or digit)")
    return name


def _default_robot(world: Path) -> str:
    raw = f"{socket.gethostname()}-{world.resolve().name}"
    return re.sub(r"[^A-Za-z0-9_.-]", "-", raw).strip("-._")[:64] or "robot"


def _fingerprint(world: Path) -> str:
    parts = []
    for name in (SNAPSHOT, JOURNAL):
        try:
            st = os.stat(world / name)
            parts.append(f"{st.st_ino}:{st.st_size}:{st.st_mtime_ns}")
        except FileNotFoundError:
            parts.append("-")
    return "|".join(parts)


@dataclass(frozen=True)
class _Graph:
    iri: str
    robot: str
    counter: int
    epoch: str
    nonce: str | None


class FleetSync:
    """Syncs one open, writable world with one store.

    Args:
        kb: the world (a writable :class:`~kb.store.WorldKB`).
        store: the store's endpoints.
        robot: this world's robot name (default: the one it synced as before,
            else ``HOST-FOLDER``).
        exclusive: no other thread changes the world while a sync runs (the
            CLI); lets a sync skip the fact scan when the world files did not change.
        clock: seconds since the epoch (tests pass a fake one).
    """

    def __init__(self, kb: Any, store: SparqlStore, robot: str | None = None, *, exclusive: bool = True,
                 clock: Callable[[], float] = time.time):
        self.kb = kb
        self.store = store
        self.exclusive = exclusive
        self.clock = clock
        self.state = SyncState.open(kb.path)
        try:
            self.robot = self._identity(robot)
        except BaseException:
            self.state.close()
            raise
        self.graph = graph_iri(self.robot)
        self._schema: set[tuple[str, int]] | None = None

    def close(self) -> None:
        self.state.close()

    def __enter__(self) -> "FleetSync":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def _identity(self, robot: str | None) -> str:
        known = self.state.get("robot")
        if robot is not None:
            check_robot_name(robot)
            if known and known != robot:
                raise SyncError(f"world {self.kb.path} syncs as robot {known!r}, not {robot!r}: drop --robot, "
                                f"or remove {self.kb.path / 'sync'} to start over under a new name")
        name = robot or known or _default_robot(Path(self.kb.path))
        url = self.state.get("store")
        if url and url != self.store.update_url:
            raise SyncError(f"world {self.kb.path} syncs with the store {url}, not {self.store.update_url}: "
                            f"remove {self.kb.path / 'sync'} to sync it with another store")
        if not known or not url:
            with self.state.transaction():
                self.state.put("robot", name)
                self.state.put("store", self.store.update_url)
        return name

    # -- one sync ------------------------------------------------------------
    def sync(self) -> SyncReport:
        """Push this world's changes, pull the others'; see the module's text for what is safe when.

        Raises:
            StoreUnavailable: the store could not be reached or refused; nothing
                unacknowledged is recorded (exit status 1).
            SyncError: the store holds fleet graphs semmap did not write (exit status 2).
        """
        report = SyncReport(self.robot)
        self._resume_pending(report)
        graphs = self._read_graphs()
        rebuild = self._reconcile_own(graphs.get(self.graph), report)
        mine = self._push(graphs.get(self.graph), rebuild, report)
        if mine is not None:
            graphs[self.graph] = mine
        self._pull(graphs, report)
        return report

    # -- reading the store -----------------------------------------------------
    def _read_graphs(self) -> dict[str, _Graph]:
        graphs: dict[str, _Graph] = {}
        for row in self.store.select(counters_query()):
            iri = binding_value(row, "g")
            robot = binding_value(row, "robot")
            try:
                counter = int(binding_value(row, "counter"))
            except (TypeError, ValueError):
                raise SyncError(f"the store's graph <{iri}> has a counter that is not a number: "
                                "it holds triples semmap did not write; remove them or the graph") from None
            if robot_of_graph(iri or "") != robot:
                raise SyncError(f"the store's graph <{iri}> names robot {robot!r}, not its own: "
                                "it holds triples semmap did not write; remove them or the graph")
            if iri in graphs and graphs[iri].counter != counter:
                raise SyncError(f"the store's graph <{iri}> has two counters: it holds triples semmap did "
                                "not write; remove them or the graph")
            graphs[iri] = _Graph(iri, robot, counter, binding_value(row, "epoch") or "",
                                 binding_value(row, "nonce"))
        return graphs

    def _reconcile_own(self, mine: _Graph | None, report: SyncReport) -> bool:
        """Make the local record of this robot's graph match the store; True when it must be rebuilt."""
        counter, epoch = self.state.get_int("own_counter"), self.state.get("own_epoch", "")
        if mine is None:
            if counter == 0:
                return False
            report.notes.append(f"the store has lost robot {self.robot}'s graph (it had {counter} batches): "
                                "rebuilding it under a new epoch")
            with self.state.transaction():
                self.state.clear_own()
                self.state.put("own_counter", 0)
            return True
        if (mine.epoch, mine.counter) == (epoch, counter):
            return False
        if mine.epoch != epoch and mine.epoch == self.state.get("pending_epoch"):
            report.notes.append(f"batch {mine.counter} reached the store but its acknowledgement did not "
                                "reach this world: adopted from the store")
            self._adopt(mine, registers_after=0)
            return False
        if counter == 0 and not epoch:
            report.notes.append(f"robot {self.robot}'s graph is already on the store (batch {mine.counter}): "
                                "this world continues it")
            self._adopt(mine, registers_after=None)
            return False
        if mine.epoch == epoch and mine.counter > counter:
            report.notes.append(f"batches {counter + 1}..{mine.counter} reached the store but their "
                                "acknowledgement did not reach this world: adopted from the store")
            self._adopt(mine, registers_after=counter)
            return False
        if mine.epoch == epoch:
            report.notes.append(f"the store holds robot {self.robot}'s graph at batch {mine.counter}, behind "
                                f"this world's {counter} (restored from a backup?): rebuilding it under a new epoch")
            self._adopt(mine, registers_after=None)
            return True
        raise SyncError(f"robot {self.robot}'s graph on the store was rebuilt by another process "
                        f"(epoch {mine.epoch}, not {epoch}): is another world syncing as {self.robot}? "
                        "give each world its own --robot name")

    def _adopt(self, mine: _Graph, registers_after: int | None) -> None:
        """Take this robot's graph as the store holds it; with ``registers_after``, also the agreed
        state of the facts its lost batches changed."""
        rows = [self._row(r, mine.iri) for r in self.store.select(own_graph_query(self.robot))]
        regs = []
        if registers_after is not None:
            newer = [r for r in rows if r[2] > registers_after]
            known = self.state.registers(t for t, *_ in newer)
            terms = self._parse([t for t, *_ in newer], mine.iri) if newer else []
            for (text, present, seq, stamp, mint), fact in zip(newer, terms):
                old = known.get(text)
                if old is None or old.order < (stamp, self.robot):
                    regs.append(Register(text, present, stamp, self.robot, seq, mint, fact_key(fact)))
        with self.state.transaction():
            self.state.clear_own()
            self.state.set_own((t, p, s, _subject(t)) for t, p, s, _st, _m in rows)
            self.state.set_registers(regs)
            self.state.put("own_counter", mine.counter)
            self.state.put("own_epoch", mine.epoch)
            if regs:
                self.state.put("max_stamp", max(self.state.get_int("max_stamp"), *(r.stamp for r in regs)))

    def _row(self, row: dict, graph: str) -> tuple[str, bool, int, int, bool]:
        text, state = binding_value(row, "text"), binding_value(row, "state")
        try:
            seq, stamp = int(binding_value(row, "seq")), int(binding_value(row, "stamp"))
        except (TypeError, ValueError):
            raise SyncError(f"the store's graph <{graph}> has a batch whose seq or stamp is not a number: "
                            "it holds triples semmap did not write") from None
        if state not in (SMF + "present", SMF + "retracted") or not isinstance(text, str):
            raise SyncError(f"the store's graph <{graph}> has a fact with state {state!r}: "
                            "it holds triples semmap did not write")
        return text, state == SMF + "present", seq, stamp, binding_value(row, "mint") in ("true", "1")

    # -- the world's facts -----------------------------------------------------
    def _schema_predicates(self) -> set[tuple[str, int]]:
        if self._schema is None:
            answers = self.kb.query(Compound("schema_predicate", (Var("N"), Var("A"), Var("_K"))))
            self._schema = {(a["N"], a["A"]) for a in answers} - LOCAL_ONLY
        return self._schema

    def local_facts(self) -> dict[str, Any]:
        """This world's shared facts (world and domain, not ``robot_pose/1``) by canonical text."""
        out = {}
        for f in self.kb.facts("world") + self.kb.facts("domain"):
            if isinstance(f, Compound) and (f.functor, len(f.args)) in LOCAL_ONLY:
                continue
            out[to_text(f)] = f
        return out

    def _parse(self, texts: list[str], graph: str = "") -> list[Any]:
        """Terms of canonical fact texts, each checked: it must print back as itself and be a schema fact."""
        schema = self._schema_predicates()
        out: list[Any] = []
        for i in range(0, len(texts), _PARSE_CHUNK):
            chunk = texts[i:i + _PARSE_CHUNK]
            try:
                terms = self.kb.parse_term("[" + ",".join(chunk) + "]")
            except KBError:
                terms = None
            if not isinstance(terms, list) or len(terms) != len(chunk):
                terms = [self._parse_one(t, graph) for t in chunk]
            for text, t in zip(chunk, terms):
                if (to_text(t) != text or not isinstance(t, Compound) or not is_ground(t)
                        or (t.functor, len(t.args)) not in schema):
                    raise SyncError(f"the store's graph <{graph}> holds {text[:80]!r}, which is not a world "
                                    "fact as semmap writes it: it holds triples semmap did not write")
            out += terms
        return out

    def _parse_one(self, text: str, graph: str) -> Any:
        try:
            return self.kb.parse_term(text)
        except KBError:
            raise SyncError(f"the store's graph <{graph}> holds {text[:80]!r}, which is not a Prolog fact: "
                            "it holds triples semmap did not write") from None

    # -- push ------------------------------------------------------------------
    def _push(self, mine: _Graph | None, rebuild: bool, report: SyncReport) -> _Graph | None:
        fingerprint = _fingerprint(Path(self.kb.path))
        # No file changed since a scan that found the world as agreed: nothing to push.  (The
        # fingerprint is taken before the scan, so a change made during it shows next time.)
        if not rebuild and fingerprint == self.state.get("fingerprint"):
            return None
        current = self.local_facts()
        agreed = self.state.agreed_present()
        changed = {t: True for t in current.keys() - agreed}
        changed.update({t: False for t in agreed - current.keys()})
        restated = self._restated(changed) if rebuild else {}
        if not changed and not restated:
            with self.state.transaction():
                self.state.put("fingerprint", fingerprint)
            return None
        facts = self._facts_of({**changed, **{t: r.present for t, r in restated.items()}}, current)
        mints = {t: self._is_mint(facts[t]) for t, present in changed.items() if present}
        mints.update({t: r.mint for t, r in restated.items()})
        removed = {t for t, present in changed.items() if not present}
        removed |= {t for t, r in restated.items() if not r.present}
        # A rebuilt graph states again what this robot said, each with its first stamp (one batch
        # a stamp), so it does not win over what others said since; then the new changes.
        groups: list[tuple[int | None, list[str]]] = []
        by_stamp: dict[int, list[str]] = {}
        for t, r in restated.items():
            by_stamp.setdefault(r.stamp, []).append(t)
        groups += sorted(by_stamp.items())
        groups.append((None, list(changed)))
        targets = {**{t: r.present for t, r in restated.items()}, **changed}
        sends = [(stamp, texts[i:i + _PUSH_CHUNK]) for stamp, texts in groups
                 for i in range(0, len(texts), _PUSH_CHUNK)]
        sends = [(stamp, texts) for stamp, texts in sends if texts]
        for n, (stamp, texts) in enumerate(sends):  # one batch each: bounded requests
            mine = self._send(mine, rebuild and n == 0, {t: targets[t] for t in texts}, facts, mints, removed,
                              fingerprint if n == len(sends) - 1 else None, report, stamp)
        return mine

    def _restated(self, changed: dict[str, bool]) -> dict[str, Register]:
        """What this robot said that its (rebuilt) graph does not hold as said."""
        said = self.state.said_by(self.robot)
        own = self.state.own([r.text for r in said])
        return {r.text: r for r in said if r.text not in changed and own.get(r.text, (None,))[0] != r.present}

    def _is_mint(self, fact: Any) -> bool:
        """A mint: the name had no object/3 here before this push (a move retracts one)."""
        key = fact_key(fact)
        return bool(key and key.startswith("object/3:") and not self.state.present_with_key(key))

    def _facts_of(self, changed: dict[str, bool], current: dict[str, Any]) -> dict[str, Any]:
        missing = [t for t in changed if t not in current]
        parsed = dict(zip(missing, self._parse(missing, self.graph))) if missing else {}
        return {t: current.get(t, parsed.get(t)) for t in changed}

    def _send(self, mine: _Graph | None, rebuild: bool, changed: dict[str, bool], facts: dict[str, Any],
              mints: dict[str, bool], removed: set[str], fingerprint: str | None,
              report: SyncReport, stamp: int | None = None) -> _Graph:
        counter = mine.counter if mine else 0
        epoch = mine.epoch if mine else ""
        new_epoch = uuid.uuid4().hex if (rebuild or not mine) else None
        if stamp is None:
            stamp = max(int(self.clock() * 1e6), self.state.get_int("max_stamp") + 1)
        own = self.state.own(changed)
        changes = []
        for text, present in changed.items():
            fact = facts[text]
            mint = mints.get(text, False) if present else False
            old_present, old_seq = own.get(text, (None, None))
            keep = frozenset() if present else self._kept_triples(text, fact, removed)
            changes.append(FactChange(text, fact, present, old_seq, old_present, mint, keep))
        nonce = uuid.uuid4().hex
        if new_epoch:  # so a lost acknowledgement of this push is known as ours by the next sync
            with self.state.transaction():
                self.state.put("pending_epoch", new_epoch)
        when = datetime.datetime.fromtimestamp(stamp / 1e6, datetime.timezone.utc).isoformat()
        self.store.update(push_update(self.robot, counter, epoch, new_epoch, stamp, when.replace("+00:00", "Z"),
                                      nonce, changes))
        landed = self._read_graphs().get(self.graph)
        if landed is None or landed.counter != counter + 1 or landed.nonce != nonce:
            raise StoreUnavailable(f"the store did not take the push of robot {self.robot} (its graph is at "
                                   f"batch {landed.counter if landed else 0}, not {counter + 1}): is another "
                                   f"process syncing as {self.robot}? nothing was marked as synced")
        seq = counter + 1
        with self.state.transaction():
            self.state.set_registers(Register(c.text, c.present, stamp, self.robot, seq, c.mint,
                                              fact_key(c.fact)) for c in changes)
            self.state.set_own((c.text, c.present, seq, _subject(c.text)) for c in changes)
            self.state.put("own_counter", seq)
            self.state.put("own_epoch", landed.epoch)
            self.state.put("max_stamp", max(stamp, self.state.get_int("max_stamp")))
            if fingerprint is not None:
                self.state.put("fingerprint", fingerprint)
        report.batch = seq
        added = sum(1 for c in changes if c.present)
        report.pushed_added += added
        report.pushed_retracted += len(changes) - added
        return landed

    def _kept_triples(self, text: str, fact: Any, removed: set[str]) -> frozenset:
        """Export triples of ``fact`` that another fact this graph still states also gives."""
        mine = set(fact_triples(fact))
        if not mine:
            return frozenset()
        others = [t for t in self.state.own_present_about(_subject(text)) if t != text and t not in removed]
        kept: set = set()
        for other in self._parse(others, self.graph) if others else []:
            kept |= mine & set(fact_triples(other))
        return frozenset(kept)

    # -- pull ------------------------------------------------------------------
    def _pull(self, graphs: dict[str, _Graph], report: SyncReport) -> None:
        seen = self.state.seen()
        ranges = []
        for iri, g in graphs.items():
            if iri == self.graph:
                continue
            epoch, counter = seen.get(iri, ("", 0))
            lo = counter if epoch == g.epoch else 0
            if g.counter > lo or epoch != g.epoch:
                ranges.append((iri, lo, g.counter))
        if not ranges:
            return
        pulled: list[Pulled] = []
        for i in range(0, len(ranges), _PULL_GRAPHS):
            rows = self.store.select(changes_query(ranges[i:i + _PULL_GRAPHS]))
            pulled += self._pulled(rows, graphs)
        decision = decide(self.state, self.robot, pulled, lambda t: self._parse([t], self.graph)[0])
        counters = {iri: (graphs[iri].epoch, hi) for iri, _lo, hi in ranges}
        report.notes += self._apply(decision, counters)
        report.robots_pulled = sorted({graphs[iri].robot for iri, lo, hi in ranges if hi > lo})
        report.pulled_applied += decision.applied
        report.pulled_superseded += decision.superseded
        report.moves += decision.moves
        report.clashes += decision.clashes

    def _pulled(self, rows: list[dict], graphs: dict[str, _Graph]) -> list[Pulled]:
        by_graph: dict[str, list[tuple]] = {}
        for row in rows:
            iri = binding_value(row, "g")
            if iri not in graphs:
                raise StoreUnavailable(f"the store answered facts of a graph it did not list: <{iri}>")
            by_graph.setdefault(iri, []).append(self._row(row, iri))
        out = []
        for iri, items in by_graph.items():
            robot = graphs[iri].robot
            terms = self._parse([it[0] for it in items], iri)
            out += [Pulled(robot, text, fact, present, seq, stamp, mint)
                    for (text, present, seq, stamp, mint), fact in zip(items, terms)]
        return out

    def _apply(self, decision: Decision, counters: dict[str, tuple[str, int]]) -> list[str]:
        """Record the pull as pending, apply it to the KB in one transaction, then record it as done."""
        payload = {"ops": [[t, p] for t, (_f, p) in decision.ops.items()],
                   "registers": [[r.text, r.present, r.stamp, r.origin, r.seq, r.mint, r.key]
                                 for r in decision.registers.values()],
                   "seen": [[g, e, c] for g, (e, c) in counters.items()]}
        with self.state.transaction():
            self.state.set_pending(payload)
        facts = {t: f for t, (f, _p) in decision.ops.items()}
        return self._finish(payload, facts, refresh=True)

    def _resume_pending(self, report: SyncReport) -> None:
        payload = self.state.pending()
        if payload is None:
            report.notes += self._update_domain()
            return
        report.notes.append("a pull interrupted by a crash was applied again before this sync")
        texts = [t for t, _p in payload["ops"]]
        report.notes += self._finish(payload, dict(zip(texts, self._parse(texts, self.graph))))

    def _finish(self, payload: dict, facts: dict[str, Any], refresh: bool = False) -> list[str]:
        """Apply a pull to the KB (idempotently: what is there already stays) and record it as done.

        With ``refresh`` (a pull right after a push, in an exclusive sync) the world's
        fingerprint is renewed, so the next idle sync need not scan the facts; not when
        the pull left local changes to push (a rename of this robot's own mint).
        """
        ops = [(facts[t] if facts.get(t) is not None else self._parse([t], self.graph)[0], bool(p))
               for t, p in payload["ops"]]
        with self.kb.transaction():
            # what is there already: one scan for a big pull, a query a fact for a small one
            there = set(self.local_facts()) if len(ops) > _SCAN_ABOVE else None
            for (fact, present), (text, _p) in zip(ops, payload["ops"]):
                held = (text in there) if there is not None else self.kb.ask(fact)
                if present and not held:
                    self.kb.assert_(fact)
                elif not present and held:
                    self.kb.retract_all(fact)
        regs = [Register(t, bool(p), s, o, q, bool(m), k) for t, p, s, o, q, m, k in payload["registers"]]
        registered = {r.text for r in regs}
        refresh = refresh and self.exclusive and all(t in registered for t, _p in payload["ops"])
        with self.state.transaction():
            self.state.set_registers(regs)
            for g, e, c in payload["seen"]:
                self.state.set_seen(g, e, c)
            if regs:
                self.state.put("max_stamp", max(self.state.get_int("max_stamp"), *(r.stamp for r in regs)))
            if refresh:
                self.state.put("fingerprint", _fingerprint(Path(self.kb.path)))
            classes = domain_classes(f for f, _p in ops)
            if classes:  # domain.owl follows; remembered until it is written (a crash in between)
                dirty = set(json.loads(self.state.get("domain_dirty", "[]")))
                self.state.put("domain_dirty", json.dumps(sorted(dirty | classes)))
            self.state.set_pending(None)
        return self._update_domain()

    def _update_domain(self) -> list[str]:
        """Write pulled ontology edits into domain.owl; its problems, as report lines."""
        classes = json.loads(self.state.get("domain_dirty", "[]"))
        if not classes:
            return []
        problems = update_domain_owl(Path(self.kb.path), self.kb, classes)
        with self.state.transaction():
            self.state.put("domain_dirty", "[]")
        return problems


def _subject(text: str) -> str | None:
    """The first argument of a fact's canonical text (what its export triples are about)."""
    open_at = text.find("(")
    if open_at < 0:
        return None
    depth, quote, i = 0, None, open_at + 1
    while i < len(text):
        ch = text[i]
        if quote:
            if ch == "\\":
                i += 1
            elif ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch in "([":
            depth += 1
        elif ch in ")]" and depth:
            depth -= 1
        elif ch in ",)" and depth == 0:
            break
        i += 1
    return text[open_at + 1:i]
