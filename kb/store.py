"""WorldKB: one world folder's knowledge, in Prolog, kept safe on disk.

A world folder holds a snapshot ``world.pl`` (every fact, loadable in plain
swipl beside kb/world.pl) and an append-only ``journal.pl`` of the changes
since.  Opening a world loads the snapshot and replays the journal; every
acknowledged change is flushed and fsync'd to the journal before the call
returns; :meth:`WorldKB.save` writes a new snapshot atomically (temporary
file, fsync, rename) and then empties the journal.  A crash at any instant
loses nothing that was acknowledged.

Each open world lives in its own Prolog module, so several worlds can be open
in one process.  All calls go through the process's one engine
(:mod:`kb.engine`), serialised by its lock, so threads may share a WorldKB.

Examples:
    >>> import tempfile
    >>> from kb.terms import Var, term
    >>> kb = WorldKB.open(tempfile.mkdtemp(), create=True)
    >>> kb.assert_(term("area", "phdRoom"))
    >>> kb.assert_(term("area_tag", "phdRoom", term("pose", 3.2, 4.1, 0.0)))
    >>> kb.query(term("position", "phdRoom", Var("P")))
    [{'P': Compound(functor='pose', args=(3.2, 4.1, 0.0))}]
    >>> kb.close()
"""

from __future__ import annotations

import contextlib
import fcntl
import itertools
import os
import re
import shutil
import signal
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

from kb.engine import ENGINE, PrologException, get_engine
from kb.errors import AnswerTooLarge, GoalTimeout, KBError, SandboxError
from kb.sandbox import GoalGuard
from kb.snapshot import Record, format_record, parse_record, read_trailer, trailer
from kb.terms import Compound, String, Var, is_ground, quote_atom, to_text

__all__ = ["WorldKB", "JournalReport", "SNAPSHOT", "JOURNAL"]

SNAPSHOT = "world.pl"
JOURNAL = "journal.pl"
_LOCK = ".lock"
_SAVE_LOCK = ".save-lock"
_STAGING_NAME = re.compile(r"\.(?:build|update)-[A-Za-z0-9_]+")
_CRASH_AT = os.environ.get("SEMMAP_CRASH_AT") or None
_CRASH_COUNTS: dict[str, int] = {}
_module_ids = itertools.count(1)
# functor/arity -> "" when facts of it may be asserted, else the reason why not
_ASSERTABLE: dict[tuple[str, int], str] = {}


@dataclass(frozen=True)
class JournalReport:
    """What opening a world found in its journal (and snapshot)."""

    records: int
    operations: int
    truncated_at_line: int | None = None  # a record cut short by a crash, skipped
    skipped: int = 0  # records the snapshot already held (a crash inside save)
    note: str | None = None  # e.g. a snapshot of the format before 2

    @property
    def warning(self) -> str | None:
        if self.truncated_at_line is None:
            return self.note
        return (f"journal.pl: the last record (line {self.truncated_at_line}) was cut short, "
                "probably by a crash while it was written; it was never acknowledged and is skipped")


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class WorldKB:
    """The world knowledge of one world folder.

    Use :meth:`open`; close with :meth:`close` (or as a context manager).
    """

    def __init__(self, path: Path, module: str, readonly: bool):
        self.path = path
        self.module = module
        self.readonly = readonly
        self.journal_report = JournalReport(0, 0)
        self._journal: Any = None
        self._lockfile: Any = None
        self._seq = 0
        self._tx: list[str] | None = None
        self._pending: list[str] = []
        self._tx_owner: int | None = None
        self._published: set[str] = set()  # staging folders whose commit the journal holds
        self._tx_folder: Path | None = None  # the staging folder the open transaction publishes
        self._closed = False
        self._engine = get_engine()

    # -- opening -----------------------------------------------------------
    @classmethod
    def open(cls, path: str | os.PathLike, *, create: bool = False, readonly: bool = False) -> "WorldKB":
        """Open the world folder ``path``.

        Args:
            path: the world folder.
            create: make the folder (and an empty world) when it does not exist.
            readonly: no lock, no journal: for looking only (another process
                may hold the world open for writing).

        Raises:
            KBError: the folder is missing (and ``create`` is false), is held by
                another process, or its snapshot or journal is damaged.
        """
        p = Path(path)
        if not p.exists():
            if not create:
                raise KBError(f"no world at {p}: create one with `semmap init -w {p}`")
            p.mkdir(parents=True)
        elif not p.is_dir():
            raise KBError(f"{p} is not a folder: a world is a folder (see `semmap init`)")
        kb = cls(p, f"world_{next(_module_ids)}", readonly)
        try:
            if not readonly:
                kb._lock()
            with ENGINE.lock:
                ENGINE.run("kb_new_world", kb.module, module="kbapi")
                kb._load()
            if not readonly:
                kb._journal = open(p / JOURNAL, "a", encoding="utf-8", newline="\n")
                ENGINE.run("kb_set_writable", kb.module, "true", module="kbapi")
                kb._recover_staging()
                if not (p / SNAPSHOT).exists() and not (p / JOURNAL).stat().st_size:
                    kb.save()  # a new world: its empty snapshot, so that one never goes missing
        except BaseException:
            with contextlib.suppress(Exception):
                ENGINE.run("kb_new_world", kb.module, module="kbapi")
            kb._release()
            raise
        return kb

    def _lock(self) -> None:
        self._lockfile = open(self.path / _LOCK, "a+")
        try:
            fcntl.flock(self._lockfile, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._lockfile.close()
            self._lockfile = None
            raise KBError(f"world {self.path} is open for writing in another process; "
                          "close it there, or open it read-only") from None

    def _load(self) -> None:
        """Load the snapshot and replay the journal, both read under one shared lock
        that :meth:`save` takes exclusively: a reader never sees a half-saved world."""
        snapshot, journal = self.path / SNAPSHOT, self.path / JOURNAL
        with self._save_lock(fcntl.LOCK_SH):
            data = snapshot.read_bytes() if snapshot.exists() else None
            records = journal.read_bytes() if journal.exists() else b""
        note = None
        seq = 0
        if data is not None:
            _check_utf8(data, snapshot)
            found = read_trailer(data, str(snapshot))
            seq = found.seq
            try:
                count = ENGINE.run("kb_load_snapshot_text", self.module, String(data.decode("utf-8")),
                                   Var("N"), module="kbapi")["N"]
            except PrologException as e:
                raise KBError(f"{snapshot} is damaged: {e.message}; restore it from a backup "
                              "or fix the line named") from None
            if found.facts is not None and count != found.facts:
                raise KBError(f"{snapshot} is damaged: it holds {count} facts, its trailer says "
                              f"{found.facts}; restore it from a backup")
            if found.format == 1:
                note = (f"{snapshot} was saved before snapshots carried a checksum; "
                        "`semmap save` writes it in the new format")
        elif records.strip():
            first = next((ln for ln in records.split(b"\n") if ln.strip()), b"")
            record = _parse_line(first)
            if record is None or record.seq != 1:
                raise KBError(f"{snapshot} is missing but {journal} is not (its records start after a "
                              "save): restore world.pl from a backup")
        self._seq = seq
        self.journal_report = self._replay(journal, records, seq, note)

    def _replay(self, journal: Path, data: bytes, saved: int, note: str | None) -> JournalReport:
        """Apply the journal's records after the snapshot's (sequence number > ``saved``)."""
        lines = data.split(b"\n")
        complete, tail = lines[:-1], lines[-1]
        records = operations = skipped = 0
        good_end = 0
        for number, raw in enumerate(complete, start=1):
            if not raw.strip():  # a blank line (an editor's, a copy's): no record
                good_end += len(raw) + 1
                continue
            record = _parse_line(raw)
            if record is None:
                raise KBError(f"{journal}: record at line {number} is damaged (checksum or syntax); "
                              "the journal cannot be replayed past it: restore the world from a backup")
            if record.seq <= saved:
                skipped += 1  # the snapshot holds it already (a crash inside save)
            elif record.seq <= self._seq:  # out of order: not a journal semmap wrote
                raise KBError(f"{journal}: record at line {number} repeats sequence number "
                              f"{record.seq}: restore the world from a backup")
            else:
                try:
                    applied = ENGINE.run("kb_replay", self.module, String(record.ops), Var("A"), Var("N"),
                                         module="kbapi")
                except PrologException as e:
                    raise KBError(f"{journal}: record at line {number} cannot be applied: {e.message}; "
                                  "restore the world from a backup") from None
                records += 1
                operations += applied["N"]
            self._seq = max(self._seq, record.seq)
            if record.publish:
                self._published.add(record.publish)
            good_end += len(raw) + 1
        truncated = None
        if tail.strip(b" \t\r\x00"):
            truncated = len(complete) + 1  # a record whose write a crash cut short
        if (truncated is not None or tail) and not self.readonly:
            # Cut the torn record off so later appends start on a clean line.
            with open(journal, "r+b") as f:
                f.truncate(good_end)
                f.flush()
                os.fsync(f.fileno())
        if truncated is not None and self.readonly and self._writer_active():
            truncated = None  # the writer is appending it right now
        return JournalReport(records, operations, truncated, skipped, note)

    def _writer_active(self) -> bool:
        try:
            with open(self.path / _LOCK, "a+") as f:
                fcntl.flock(f, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError:
            return True
        return False

    @contextlib.contextmanager
    def _save_lock(self, kind: int) -> Iterator[None]:
        """The lock between :meth:`save` (exclusive) and readers opening (shared)."""
        try:
            f = open(self.path / _SAVE_LOCK, "a+")
        except OSError:  # a folder we may not write: nobody saves there either
            yield
            return
        try:
            fcntl.flock(f, kind)
            yield
        finally:
            f.close()

    def _recover_staging(self) -> None:
        """Finish publishing the files of a committed build, drop those of one that never
        committed (a crash left its ``.build-*`` folder), before anything else."""
        for folder in sorted(self.path.glob(".build-*")) + sorted(self.path.glob(".update-*")):
            if not folder.is_dir():
                continue
            if folder.name in self._published:
                _publish_files(folder, self.path)
            shutil.rmtree(folder, ignore_errors=True)

    # -- changing ----------------------------------------------------------
    def assert_(self, fact: Any) -> None:
        """Add a ground fact; acknowledged (on disk) when the call returns.

        Inside :meth:`transaction` the fact is acknowledged with the whole
        transaction, and is visible to queries at once.

        Raises:
            KBError: the fact is not ground, is a rule, or names a derived
                predicate (position/2, property/3, ...) or a built-in.
        """
        if type(fact) is not Compound and not isinstance(fact, (Compound, str)):
            raise KBError(f"a fact must be an atom or a compound term, got {fact!r}")
        if not is_ground(fact):
            raise KBError("a fact must be ground (no variables)", goal=to_text(fact))
        self._check_assertable(fact)
        op = "a(" + to_text(fact) + ")"
        if self._tx is not None and self._tx_owner == threading.get_ident():
            self._pending.append(op)  # applied in bulk before the next query or at commit
            return
        self._change(op, fact)

    def retract(self, pattern: Any) -> bool:
        """Remove the first clause matching ``pattern``; True if one was removed."""
        return self._change("r(" + to_text(pattern) + ")", pattern) > 0

    def retract_all(self, pattern: Any) -> int:
        """Remove every clause matching ``pattern``; how many were removed."""
        return self._change("ra(" + to_text(pattern) + ")", pattern)

    def _check_assertable(self, fact: Any) -> None:
        key = (fact.functor, len(fact.args)) if isinstance(fact, Compound) else (fact, 0)
        verdict = _ASSERTABLE.get(key)
        if verdict is None:
            probe = Compound(key[0], tuple(Var("_") for _ in range(key[1]))) if key[1] else key[0]
            answer = self._engine.first("kbapi", "kb_assertable", probe, Var("Why"))
            verdict = "" if answer is None else answer["Why"]
            _ASSERTABLE[key] = verdict
        if verdict:
            raise KBError(f"cannot assert {key[0]}/{key[1]}: {verdict}", goal=to_text(fact))

    def _change(self, op: str, subject: Any) -> int:
        if self.readonly:
            raise KBError(f"world {self.path} is open read-only", goal=to_text(subject))
        self._check_open()
        with ENGINE.lock:
            in_tx = self._tx is not None and self._tx_owner == threading.get_ident()
            ops = (self._pending + [op]) if in_tx else [op]
            if in_tx:
                self._pending = []
            applied, count = self._apply(ops, subject)
            if in_tx:
                if applied != "[]":
                    self._tx.append(applied[1:-1])
                return count - (len(ops) - 1)  # pending asserts each did one change
            if count:
                try:
                    self._write_record(applied)
                except BaseException:
                    self._engine.run("kb_undo", self.module, String(applied), module="kbapi")
                    raise
            return count

    def _apply(self, ops: list[str], subject: Any) -> tuple[str, int]:
        try:
            result = self._engine.run("kb_apply", self.module, String("[" + ",".join(ops) + "]"),
                                      Var("A"), Var("N"), module="kbapi")
        except PrologException as e:
            raise KBError("the change was refused", goal=to_text(subject) if subject is not None else None,
                          prolog_message=e.message) from None
        return result["A"].value, result["N"]

    def _flush(self) -> None:
        """Apply the transaction's pending asserts (before a query sees the world)."""
        if self._pending and self._tx_owner == threading.get_ident():
            ops, self._pending = self._pending, []
            applied, _ = self._apply(ops, None)
            if applied != "[]":
                self._tx.append(applied[1:-1])

    def _write_record(self, applied: str, publish: str | None = None) -> None:
        self._seq += 1
        line = format_record(self._seq, applied, publish)
        try:
            self._journal.write(line)
            self._journal.flush()
            os.fsync(self._journal.fileno())
            _crash_point("journal:after-fsync")
        except OSError as e:
            self._seq -= 1
            with contextlib.suppress(OSError):
                self._journal.truncate(self._journal.tell() - len(line.encode()))
            raise KBError(f"cannot write {self.path / JOURNAL}: {e.strerror}; the change was not made") from None

    @contextlib.contextmanager
    def transaction(self, *, publish: str | os.PathLike | None = None) -> Iterator["WorldKB"]:
        """Group changes into one journal record: all of them, or none.

        Changes are visible to queries inside the block; an exception inside
        it undoes them all and nothing reaches the journal.  A nested block
        joins the outer one.  Other threads wait until the block ends.

        Args:
            publish: a staging folder inside the world (``.build-*`` or
                ``.update-*``) whose files move into the world folder with the
                changes, as one step: the journal record names the folder, so
                a crash after it was written is finished when the world next
                opens, and a crash before leaves the world as it was (the
                folder is removed then, as it is when the block fails).  A
                nested block's folder is published with the outer block.

        Examples:
            >>> import tempfile
            >>> kb = WorldKB.open(tempfile.mkdtemp(), create=True)
            >>> with kb.transaction():
            ...     kb.assert_(Compound("area", ("kitchen",)))
            ...     kb.assert_(Compound("area", ("lab",)))
            >>> len(kb.query(Compound("area", (Var("A"),))))
            2
        """
        self._check_open()
        if self.readonly:
            raise KBError(f"world {self.path} is open read-only")
        folder = self._staging(publish) if publish is not None else None
        with ENGINE.lock:
            if self._tx is not None and self._tx_owner == threading.get_ident():
                if folder is not None:  # published with the outer transaction
                    if self._tx_folder is not None and self._tx_folder != folder:
                        raise KBError("one transaction publishes one staging folder: "
                                      f"{self._tx_folder.name} already, not also {folder.name}")
                    self._tx_folder = folder
                yield self
                return
            self._tx, self._tx_owner, self._pending, self._tx_folder = [], threading.get_ident(), [], folder
            try:
                yield self
                self._flush()
            except BaseException:
                done, self._tx, self._tx_owner, self._pending = self._tx, None, None, []
                folder, self._tx_folder = self._tx_folder, None
                self._undo(done)
                if folder is not None:  # its files never go in
                    shutil.rmtree(folder, ignore_errors=True)
                raise
            done, self._tx, self._tx_owner = self._tx, None, None
            folder, self._tx_folder = self._tx_folder, None
            if done or folder is not None:
                applied = "[" + ",".join(done) + "]"
                _crash_point("commit:before-record")
                try:
                    self._write_record(applied, folder.name if folder is not None else None)
                except BaseException:
                    self._undo(done)
                    if folder is not None:
                        shutil.rmtree(folder, ignore_errors=True)
                    raise
            if folder is not None:  # committed: the files follow
                _crash_point("commit:before-publish")
                self._published.add(folder.name)
                _publish_files(folder, self.path)
                shutil.rmtree(folder, ignore_errors=True)

    def _staging(self, publish: str | os.PathLike) -> Path:
        folder = Path(publish)
        if folder.parent.resolve() != self.path.resolve() or not _STAGING_NAME.fullmatch(folder.name) \
                or not folder.is_dir():
            raise KBError(f"{folder} is not a staging folder of {self.path} (.build-* or .update-*)")
        return folder

    def staging_folder(self, kind: str = "build") -> Path:
        """A new, empty staging folder inside the world for :meth:`transaction`'s
        ``publish`` (``kind`` is ``build`` or ``update``); one a crash leaves behind is
        removed when the world next opens for writing."""
        if kind not in ("build", "update"):
            raise KBError(f"a staging folder is for a build or an update, not {kind!r}")
        folder = self.path / f".{kind}-{os.urandom(6).hex()}"
        folder.mkdir()
        return folder

    def _undo(self, done: list[str]) -> None:
        if done:
            ENGINE.run("kb_undo", self.module, String("[" + ",".join(done) + "]"), module="kbapi")

    # -- asking ------------------------------------------------------------
    def query(self, goal: Any, limit: int | None = None) -> list[dict]:
        """Every answer of ``goal`` (a term with :class:`~kb.terms.Var`), as dicts.

        Raises:
            KBError: Prolog raised an error (unknown predicate, type error...).
        """
        if self._closed:
            raise KBError(f"world {self.path} is closed")
        if self._pending:
            self._flush()
        try:
            return self._engine.solutions(self.module, goal, limit)
        except PrologException as e:
            raise KBError("the query raised an error", goal=to_text(goal), prolog_message=e.message) from None

    def query_one(self, goal: Any) -> dict | None:
        """The first answer of ``goal``, or None."""
        answers = self.query(goal, limit=1)
        return answers[0] if answers else None

    def ask(self, goal: Any) -> bool:
        """True when ``goal`` has an answer."""
        return bool(self.query(goal, limit=1))

    def query_text(self, text: str, limit: int | None = None, **limits: Any) -> list[dict]:
        """Run a goal typed by a user (Prolog syntax; a final ``.`` is optional).

        Returns answers as dicts of the goal's named variables (``_``-prefixed
        ones left out), values as Python terms; :meth:`solve_text` also gives
        the toplevel's rendering and takes the same keywords (``safe``,
        ``timeout``, ``max_answer_chars``).
        """
        return [values for values, _ in self.solve_text(text, limit, **limits)]

    def solve_text(self, text: str, limit: int | None = None, *, safe: bool = False,
                   timeout: float | None = None,
                   max_answer_chars: int | None = None) -> list[tuple[dict, dict]]:
        """As :meth:`query_text`, with each answer's values also as toplevel text.

        Args:
            text: the goal, as typed.
            limit: at most this many answers.
            safe: check the goal with SWI-Prolog's library(sandbox) first
                (:mod:`kb.sandbox`): a goal that could reach the shell, files,
                ``halt`` or another module is refused before it runs.
            timeout: seconds the goal may run, building its answers included.
            max_answer_chars: at most this many characters of answer text in all.

        Raises:
            SandboxError: ``safe`` and the goal is not (one line naming the
                predicate refused), or it changes a world open read-only.
            GoalTimeout: the goal ran past ``timeout``.
            AnswerTooLarge: the answers would be longer than ``max_answer_chars``.
            KBError: Prolog raised an error.
        """
        return list(self.iter_text(text, limit, safe=safe, timeout=timeout,
                                   max_answer_chars=max_answer_chars))

    def iter_text(self, text: str, limit: int | None = None, *, safe: bool = False,
                  timeout: float | None = None,
                  max_answer_chars: int | None = None) -> Iterator[tuple[dict, dict]]:
        """As :meth:`solve_text`, one answer at a time (for the REPL's ``;``), in
        bounded memory however many answers there are.

        The time limit counts the time spent running the goal and reading its
        answers, not the time the caller holds an answer.  A change of the
        world the goal makes (``assertz/1``, ``retract/1``, ...) is checked as
        :meth:`assert_` checks a fact and journaled before its answer is
        yielded.  The engine stays locked until the generator is exhausted or
        closed.
        """
        self._check_open()
        self._flush()
        goal_text = _strip_query(text)
        _check_goal_limits(limit, timeout, max_answer_chars)
        guard = GoalGuard(timeout)
        options = [Compound("safe", ("true" if safe else "false",)), Compound("token", (guard.token,))]
        if max_answer_chars is not None:
            options.append(Compound("max_chars", (max_answer_chars,)))
        goal = Compound("kb_solve", (self.module, String(goal_text), options, Var("B"), Var("T"), Var("C")))
        left = max_answer_chars
        count = 0
        with ENGINE.lock:
            gen = ENGINE.iterate("kbapi", goal, reader=_read_bindings, guard=guard)
            try:
                for values, shown, changes in gen:
                    self._journal_typed(changes, goal_text)
                    if guard.expired:
                        raise GoalTimeout(f"the goal ran longer than its time limit of {timeout:g} s",
                                          goal=goal_text)
                    if left is not None:
                        left -= sum(len(k) + len(v) for k, v in shown.items())
                        if left < 0:
                            raise AnswerTooLarge(f"the answers are longer than the {max_answer_chars} "
                                                 "characters allowed: ask for fewer (--limit) or a part",
                                                 goal=goal_text)
                    yield values, shown
                    count += 1
                    if limit is not None and count >= limit:
                        break
            except PrologException as e:
                raise _typed_goal_error(e, goal_text) from None
            finally:
                gen.close()
                # changes made before the goal failed or raised were made all the same
                self._journal_typed(self._engine.run("kb_take_changes", self.module, Var("C"),
                                                     module="kbapi")["C"], goal_text)

    def _journal_typed(self, changes: Any, goal_text: str) -> None:
        """Journal the changes a typed goal made (kbapi's kb_world_change/2)."""
        applied = changes.value if isinstance(changes, String) else str(changes)
        if applied == "[]":
            return
        if self._tx is not None and self._tx_owner == threading.get_ident():
            self._tx.append(applied[1:-1])
            return
        try:
            self._write_record(applied)
        except BaseException:
            self._engine.run("kb_undo", self.module, String(applied), module="kbapi")
            raise

    def parse_term(self, text: str) -> Any:
        """Parse user-typed Prolog text into a term (variables as :class:`Var`)."""
        self._check_open()
        body = text.strip().removesuffix(".")
        if not body.strip():
            raise KBError("nothing to read: type a term such as area(kitchen)")
        try:
            answer = ENGINE.run("kb_read_term", String(body), Var("T"), module="kbapi")
        except PrologException as e:
            raise KBError(f"not a Prolog term: {text!r}", prolog_message=e.message) from None
        return _named_vars(answer["T"])

    def completions(self, prefix: str) -> list[str]:
        """Predicate names and atoms of this world starting with ``prefix``."""
        self._check_open()
        words = ENGINE.run("kb_completions", self.module, prefix, Var("W"), module="kbapi")["W"]
        # As the user must type them: an atom that needs quotes is offered quoted,
        # and only when it still continues what was typed.
        return [q for q in (quote_atom(w) for w in words) if q.startswith(prefix)]

    def facts(self, kind: str = "world") -> list[Any]:
        """Every world (or domain) fact, as terms."""
        name = {"world": "world_fact", "domain": "domain_fact"}[kind]
        return [a["F"] for a in self.query(Compound(name, (Var("F"),)))]

    # -- saving ------------------------------------------------------------
    def save(self) -> None:
        """Write the snapshot atomically, then empty the journal.

        The snapshot's trailer records the last journal record it holds, so a
        crash between the rename and the emptying replays nothing twice; the
        two happen under the lock readers open with.
        """
        self._check_open()
        if self.readonly:
            raise KBError(f"world {self.path} is open read-only")
        with ENGINE.lock:
            if self._tx is not None:
                raise KBError("cannot save inside a transaction")
            final = self.path / SNAPSHOT
            tmp = self.path / (SNAPSHOT + ".tmp")
            try:
                count = ENGINE.run("kb_write_snapshot", self.module, String(str(tmp)), Var("N"),
                                   module="kbapi")["N"]
                with open(tmp, "rb+") as f:
                    body = f.read()
                    f.write(trailer(body, facts=count, seq=self._seq))
                    f.flush()
                    os.fsync(f.fileno())
                _crash_point("save:before-rename")
                with self._save_lock(fcntl.LOCK_EX):
                    os.replace(tmp, final)
                    _fsync_dir(self.path)
                    _crash_point("save:after-rename")
                    # The snapshot now holds everything: the journal may go.
                    self._journal.truncate(0)
                    self._journal.seek(0)
                    self._journal.flush()
                    os.fsync(self._journal.fileno())
            except PrologException as e:
                tmp.unlink(missing_ok=True)
                raise KBError(f"cannot write {final}: {e.message}") from None
            except OSError as e:
                tmp.unlink(missing_ok=True)
                raise KBError(f"cannot write {final}: {e.strerror}") from None
            self.journal_report = JournalReport(0, 0)

    # -- closing -----------------------------------------------------------
    def _check_open(self) -> None:
        if self._closed:
            raise KBError(f"world {self.path} is closed")

    def close(self) -> None:
        """Close the journal and release the world (its facts leave memory)."""
        if self._closed:
            return
        self._closed = True
        with ENGINE.lock:
            with contextlib.suppress(Exception):
                ENGINE.run("kb_new_world", self.module, module="kbapi")
        self._release()

    def _release(self) -> None:
        if self._journal is not None:
            with contextlib.suppress(OSError):
                self._journal.close()
            self._journal = None
        if self._lockfile is not None:
            with contextlib.suppress(OSError):
                fcntl.flock(self._lockfile, fcntl.LOCK_UN)
                self._lockfile.close()
            self._lockfile = None

    def __enter__(self) -> "WorldKB":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"WorldKB({str(self.path)!r}{', readonly' if self.readonly else ''})"


def _check_utf8(data: bytes, path: Path) -> None:
    """Refuse a file that is not UTF-8 before Prolog reads it (its reader warns on
    several lines, then fails somewhere later)."""
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise KBError(f"{path} is damaged: not UTF-8 text (line {line}); restore it from a backup "
                      "or fix the line named") from None


def _parse_line(raw: bytes) -> Record | None:
    try:
        return parse_record(raw.decode("utf-8", "surrogatepass"))  # an editor's indent or \r\n
    except UnicodeDecodeError:
        return None


def _publish_files(staging: Path, world: Path) -> None:
    """Move every file of ``staging`` into ``world`` (each rename atomic; one already
    moved by an earlier, interrupted publish is not there any more)."""
    for src in sorted(staging.iterdir()):
        if src.is_file():
            with open(src, "rb") as fh:
                os.fsync(fh.fileno())
            _crash_point("publish:file")
            os.replace(src, world / src.name)
    _fsync_dir(world)


def _crash_point(name: str) -> None:
    """Tests kill the process here (``SEMMAP_CRASH_AT=name[:N]``: at its N-th passing)."""
    wanted = _CRASH_AT
    if wanted is None or not wanted.startswith(name):
        return
    _CRASH_COUNTS[name] = _CRASH_COUNTS.get(name, 0) + 1
    at = wanted[len(name) + 1:] if len(wanted) > len(name) else "1"
    if wanted[len(name):len(name) + 1] in ("", ":") and str(_CRASH_COUNTS[name]) == at:
        os.kill(os.getpid(), signal.SIGKILL)


def _strip_query(text: str) -> str:
    goal = text.strip()
    if goal.startswith("?-"):
        goal = goal[2:].strip()
    if goal.endswith(".") and not goal.endswith(".."):
        goal = goal[:-1].rstrip()
    if not goal:
        raise KBError("empty query: type a goal such as position(phdRoom, P)")
    return goal


def _read_bindings(variables: dict[str, int]) -> tuple[dict, dict, Any]:
    engine = get_engine()
    values = {b.args[0]: b.args[1] for b in engine.get(variables["B"])}
    shown = {t.args[0]: t.args[1].value for t in engine.get(variables["T"])}
    return values, shown, engine.get(variables["C"])


def _check_goal_limits(limit: Any, timeout: Any, max_answer_chars: Any) -> None:
    if limit is not None and (not isinstance(limit, int) or limit < 1):
        raise KBError(f"limit must be a whole number >= 1, got {limit!r}")
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, (int, float))
                                or not timeout > 0 or timeout == float("inf")):
        raise KBError(f"timeout must be a number of seconds > 0, got {timeout!r}")
    if max_answer_chars is not None and (isinstance(max_answer_chars, bool)
                                         or not isinstance(max_answer_chars, int) or max_answer_chars < 1):
        raise KBError(f"max_answer_chars must be a whole number >= 1, got {max_answer_chars!r}")


def _typed_goal_error(e: PrologException, goal_text: str) -> KBError:
    """The KBError for a Prolog exception of a typed goal (kbapi's own terms first)."""
    term_text = e.term_text
    if term_text.startswith("kb_refused("):
        return SandboxError(f"refused: {e.message}", goal=goal_text)
    if term_text.startswith("kb_time_limit("):
        return GoalTimeout(e.message, goal=goal_text)
    if term_text.startswith("kb_answer_too_large("):
        return AnswerTooLarge(e.message, goal=goal_text)
    if term_text == "kb_interrupted":
        raise KeyboardInterrupt
    return KBError("the query raised an error", goal=goal_text, prolog_message=e.message)


def _named_vars(value: Any) -> Any:
    if isinstance(value, Compound):
        if value.functor == "$VAR" and len(value.args) == 1 and isinstance(value.args[0], str):
            return Var(value.args[0])
        return Compound(value.functor, tuple(_named_vars(a) for a in value.args))
    if isinstance(value, list):
        return [_named_vars(v) for v in value]
    return value
