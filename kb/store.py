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
import threading
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

from kb.engine import ENGINE, PrologException, get_engine
from kb.errors import KBError
from kb.terms import Compound, String, Var, is_ground, quote_atom, to_text

__all__ = ["WorldKB", "JournalReport", "SNAPSHOT", "JOURNAL"]

SNAPSHOT = "world.pl"
JOURNAL = "journal.pl"
_LOCK = ".lock"
_module_ids = itertools.count(1)
# functor/arity -> "" when facts of it may be asserted, else the reason why not
_ASSERTABLE: dict[tuple[str, int], str] = {}


@dataclass(frozen=True)
class JournalReport:
    """What opening a world found in its journal."""

    records: int
    operations: int
    truncated_at_line: int | None = None  # a damaged last record, skipped

    @property
    def warning(self) -> str | None:
        if self.truncated_at_line is None:
            return None
        return (f"journal.pl: the last record (line {self.truncated_at_line}) was cut short, "
                "probably by a crash while it was written; it was never acknowledged and is skipped")


def _crc(text: str) -> str:
    return f"{zlib.crc32(text.encode('utf-8', 'surrogatepass')):08x}"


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
        except BaseException:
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
        snapshot = self.path / SNAPSHOT
        if snapshot.exists():
            _check_utf8(snapshot)
            try:
                ENGINE.run("kb_load_snapshot", self.module, String(str(snapshot)), module="kbapi")
            except PrologException as e:
                raise KBError(f"{snapshot} is damaged: {e.message}; restore it from a backup "
                              "or fix the line named") from None
        journal = self.path / JOURNAL
        if journal.exists():
            self.journal_report = self._replay(journal)

    def _replay(self, journal: Path) -> JournalReport:
        data = journal.read_bytes()
        lines = data.split(b"\n")
        complete, tail = lines[:-1], lines[-1]
        records = operations = 0
        truncated = None
        good_end = 0
        for number, raw in enumerate(complete, start=1):
            if not raw.strip():  # a blank line (an editor's, a copy's): no record
                good_end += len(raw) + 1
                continue
            record = self._parse_record(raw)
            if record is None:
                if number == len(complete) and not tail:
                    truncated = number  # a torn last line that happens to end in \n
                    break
                raise KBError(f"{journal}: record at line {number} is damaged (checksum or syntax); "
                              "the journal cannot be replayed past it: restore the world from a backup")
            seq, ops = record
            try:
                applied = ENGINE.run("kb_apply", self.module, String(ops), Var("A"), Var("N"), module="kbapi")
            except PrologException as e:
                raise KBError(f"{journal}: record at line {number} cannot be applied: {e.message}") from None
            self._seq = max(self._seq, seq)
            records += 1
            operations += applied["N"]
            good_end += len(raw) + 1
        if tail.strip() and truncated is None:
            truncated = len(complete) + 1
        # a torn record, or blanks after the last line, is cut off (blanks silently)
        if (truncated is not None or tail) and not self.readonly:
            # Cut the torn record off so later appends start on a clean line.
            with open(journal, "r+b") as f:
                f.truncate(good_end)
                f.flush()
                os.fsync(f.fileno())
        return JournalReport(records, operations, truncated)

    @staticmethod
    def _parse_record(raw: bytes) -> tuple[int, str] | None:
        try:
            line = raw.decode("utf-8", "surrogatepass").strip()  # an editor's indent or \r\n
        except UnicodeDecodeError:
            return None
        body, sep, crc = line.rpartition(" % ")
        if not sep or _crc(body) != crc.strip():
            return None
        if not (body.startswith("tx(") and body.endswith(").")):
            return None
        seq_text, comma, ops = body[3:-2].partition(",")
        if not comma or not seq_text.isdigit():
            return None
        return int(seq_text), ops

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

    def _write_record(self, applied: str) -> None:
        self._seq += 1
        body = f"tx({self._seq},{applied})."
        line = f"{body} % {_crc(body)}\n"
        try:
            self._journal.write(line)
            self._journal.flush()
            os.fsync(self._journal.fileno())
        except OSError as e:
            self._seq -= 1
            with contextlib.suppress(OSError):
                self._journal.truncate(self._journal.tell() - len(line.encode()))
            raise KBError(f"cannot write {self.path / JOURNAL}: {e.strerror}; the change was not made") from None

    @contextlib.contextmanager
    def transaction(self) -> Iterator["WorldKB"]:
        """Group changes into one journal record: all of them, or none.

        Changes are visible to queries inside the block; an exception inside
        it undoes them all and nothing reaches the journal.  A nested block
        joins the outer one.  Other threads wait until the block ends.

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
        with ENGINE.lock:
            if self._tx is not None and self._tx_owner == threading.get_ident():
                yield self
                return
            self._tx, self._tx_owner, self._pending = [], threading.get_ident(), []
            try:
                yield self
                self._flush()
            except BaseException:
                done, self._tx, self._tx_owner, self._pending = self._tx, None, None, []
                self._undo(done)
                raise
            done, self._tx, self._tx_owner = self._tx, None, None
            if done:
                applied = "[" + ",".join(done) + "]"
                try:
                    self._write_record(applied)
                except BaseException:
                    self._undo(done)
                    raise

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

    def query_text(self, text: str, limit: int | None = None) -> list[dict]:
        """Run a goal typed by a user (Prolog syntax; a final ``.`` is optional).

        Returns answers as dicts of the goal's named variables (``_``-prefixed
        ones left out).  Each answer dict has its values as Python terms;
        :meth:`answer_texts` gives the toplevel's rendering.
        """
        return [values for values, _ in self.solve_text(text, limit)]

    def solve_text(self, text: str, limit: int | None = None) -> list[tuple[dict, dict]]:
        """As :meth:`query_text`, with each answer's values also as toplevel text."""
        self._check_open()
        self._flush()
        goal_text = _strip_query(text)
        goal = Compound("kb_solve", (self.module, String(goal_text), Var("B"), Var("T")))
        try:
            return ENGINE.solutions("kbapi", goal, limit, reader=_read_bindings)
        except PrologException as e:
            raise KBError("the query raised an error", goal=goal_text, prolog_message=e.message) from None

    def iter_text(self, text: str) -> Iterator[tuple[dict, dict]]:
        """As :meth:`solve_text`, one answer at a time (for the REPL's ``;``).

        The engine stays locked until the generator is exhausted or closed.
        """
        self._check_open()
        self._flush()
        goal_text = _strip_query(text)
        goal = Compound("kb_solve", (self.module, String(goal_text), Var("B"), Var("T")))
        gen = ENGINE.iterate("kbapi", goal, reader=_read_bindings)
        try:
            yield from gen
        except PrologException as e:
            raise KBError("the query raised an error", goal=goal_text, prolog_message=e.message) from None
        finally:
            gen.close()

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
        """Write the snapshot atomically, then empty the journal."""
        self._check_open()
        if self.readonly:
            raise KBError(f"world {self.path} is open read-only")
        with ENGINE.lock:
            if self._tx is not None:
                raise KBError("cannot save inside a transaction")
            final = self.path / SNAPSHOT
            tmp = self.path / (SNAPSHOT + ".tmp")
            try:
                ENGINE.run("kb_write_snapshot", self.module, String(str(tmp)), module="kbapi")
                with open(tmp, "rb+") as f:
                    os.fsync(f.fileno())
                os.replace(tmp, final)
                _fsync_dir(self.path)
            except PrologException as e:
                tmp.unlink(missing_ok=True)
                raise KBError(f"cannot write {final}: {e.message}") from None
            except OSError as e:
                tmp.unlink(missing_ok=True)
                raise KBError(f"cannot write {final}: {e.strerror}") from None
            # The snapshot now holds everything: the journal may go.
            self._journal.truncate(0)
            self._journal.seek(0)
            self._journal.flush()
            os.fsync(self._journal.fileno())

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


def _check_utf8(path: Path) -> None:
    """Refuse a file that is not UTF-8 before Prolog reads it (its reader warns on
    several lines, then fails somewhere later)."""
    data = path.read_bytes()
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise KBError(f"{path} is damaged: not UTF-8 text (line {line}); restore it from a backup "
                      "or fix the line named") from None


def _strip_query(text: str) -> str:
    goal = text.strip()
    if goal.startswith("?-"):
        goal = goal[2:].strip()
    if goal.endswith(".") and not goal.endswith(".."):
        goal = goal[:-1].rstrip()
    if not goal:
        raise KBError("empty query: type a goal such as position(phdRoom, P)")
    return goal


def _read_bindings(variables: dict[str, int]) -> tuple[dict, dict]:
    bindings = ENGINE.get(variables["B"])
    texts = ENGINE.get(variables["T"])
    values = {b.args[0]: b.args[1] for b in bindings if not b.args[0].startswith("_")}
    shown = {t.args[0]: t.args[1].value for t in texts if not t.args[0].startswith("_")}
    return values, shown


def _named_vars(value: Any) -> Any:
    if isinstance(value, Compound):
        if value.functor == "$VAR" and len(value.args) == 1 and isinstance(value.args[0], str):
            return Var(value.args[0])
        return Compound(value.functor, tuple(_named_vars(a) for a in value.args))
    if isinstance(value, list):
        return [_named_vars(v) for v in value]
    return value
