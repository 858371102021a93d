"""What a world last agreed with the fleet's store: ``WORLD/sync/state.sqlite``.

SQLite (the standard library's) keeps it, so every update is one atomic,
durable transaction (``synchronous=FULL``, a rollback journal beside it): a
crash at any instant leaves the state of before or of after a sync step,
never a mix.  Tables:

``meta``     robot name, store URL, this graph's counter and epoch as last
             acknowledged, the largest stamp seen (the hybrid clock), the
             world files' fingerprint at the last scan;
``agreed``   per fact text: its state as this world last agreed it (present
             or not), the stamp and robot of the statement that decided it,
             the batch it came in, whether it minted a name, its key
             (``object/3`` by name);
``own``      per fact text: what THIS robot's graph on the store holds (state,
             batch), to build the next push's DELETE part;
``seen``     per other graph: the epoch and counter already pulled;
``pending``  a pull decided but maybe not yet applied to the KB (written
             before the KB transaction, removed after), so a crash in between
             re-applies it instead of pushing it back as local changes.
"""

from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

from semmap.fleet_store import SyncError

__all__ = ["SyncState", "Register", "STATE_DIR"]

STATE_DIR = "sync"
_FILE = "state.sqlite"
_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS agreed (text TEXT PRIMARY KEY, present INTEGER NOT NULL, stamp INTEGER NOT NULL,
    origin TEXT NOT NULL, seq INTEGER NOT NULL, mint INTEGER NOT NULL, key TEXT);
CREATE INDEX IF NOT EXISTS agreed_key ON agreed (key) WHERE key IS NOT NULL;
CREATE TABLE IF NOT EXISTS own (text TEXT PRIMARY KEY, present INTEGER NOT NULL, seq INTEGER NOT NULL,
    subject TEXT);
CREATE INDEX IF NOT EXISTS own_subject ON own (subject);
CREATE TABLE IF NOT EXISTS seen (graph TEXT PRIMARY KEY, epoch TEXT NOT NULL, counter INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS pending (id INTEGER PRIMARY KEY, payload TEXT NOT NULL);
"""


@dataclass(frozen=True)
class Register:
    """One fact's agreed state: the last-writer-wins register of the fleet."""

    text: str
    present: bool
    stamp: int
    origin: str
    seq: int = 0
    mint: bool = False
    key: str | None = None

    @property
    def order(self) -> tuple[int, str]:
        """What decides between two statements: the later stamp, then the robot name."""
        return (self.stamp, self.origin)


class SyncState:
    """The sync state of one world folder (open it with :meth:`open`, close with :meth:`close`)."""

    def __init__(self, db: sqlite3.Connection, path: Path):
        self.db = db
        self.path = path

    @classmethod
    def open(cls, world: Path) -> "SyncState":
        folder = Path(world) / STATE_DIR
        try:
            folder.mkdir(exist_ok=True)
            db = sqlite3.connect(folder / _FILE, isolation_level=None, timeout=30)
            db.execute("PRAGMA synchronous=FULL")
            db.executescript(_SCHEMA)
        except (OSError, sqlite3.Error) as e:
            raise SyncError(f"cannot open the sync state {folder / _FILE}: {e}; "
                            "it is rebuilt from the store if you remove the folder") from None
        return cls(db, folder / _FILE)

    def close(self) -> None:
        self.db.close()

    # -- meta ----------------------------------------------------------------
    def get(self, key: str, default: str | None = None) -> str | None:
        row = self.db.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return row[0] if row else default

    def get_int(self, key: str) -> int:
        return int(self.get(key, "0") or 0)

    def put(self, key: str, value: Any) -> None:
        self.db.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, str(value)))

    def transaction(self) -> "_Tx":
        """``with state.transaction():`` one atomic, durable change of the state."""
        return _Tx(self.db)

    # -- agreed ----------------------------------------------------------------
    def register(self, text: str) -> Register | None:
        row = self.db.execute("SELECT * FROM agreed WHERE text = ?", (text,)).fetchone()
        return _register(row) if row else None

    def registers(self, texts: Iterable[str]) -> dict[str, Register]:
        out: dict[str, Register] = {}
        texts = list(texts)
        for i in range(0, len(texts), 500):
            chunk = texts[i:i + 500]
            marks = ",".join("?" * len(chunk))
            for row in self.db.execute(f"SELECT * FROM agreed WHERE text IN ({marks})", chunk):
                out[row[0]] = _register(row)
        return out

    def present_with_key(self, key: str) -> list[Register]:
        rows = self.db.execute("SELECT * FROM agreed WHERE key = ? AND present = 1", (key,))
        return [_register(r) for r in rows]

    def present_with_keys(self, keys: Iterable[str]) -> dict[str, list[Register]]:
        """:meth:`present_with_key` for many keys at once."""
        out: dict[str, list[Register]] = {}
        keys = list(keys)
        for i in range(0, len(keys), 500):
            chunk = keys[i:i + 500]
            marks = ",".join("?" * len(chunk))
            for row in self.db.execute(f"SELECT * FROM agreed WHERE present = 1 AND key IN ({marks})", chunk):
                out.setdefault(row[6], []).append(_register(row))
        return out

    def agreed_present(self) -> set[str]:
        return {r[0] for r in self.db.execute("SELECT text FROM agreed WHERE present = 1")}

    def said_by(self, robot: str) -> list[Register]:
        return [_register(r) for r in self.db.execute("SELECT * FROM agreed WHERE origin = ?", (robot,))]

    def set_registers(self, regs: Iterable[Register]) -> None:
        self.db.executemany("INSERT OR REPLACE INTO agreed VALUES (?, ?, ?, ?, ?, ?, ?)",
                            [(r.text, int(r.present), r.stamp, r.origin, r.seq, int(r.mint), r.key)
                             for r in regs])

    # -- own graph -------------------------------------------------------------
    def own(self, texts: Iterable[str]) -> dict[str, tuple[bool, int]]:
        out: dict[str, tuple[bool, int]] = {}
        texts = list(texts)
        for i in range(0, len(texts), 500):
            chunk = texts[i:i + 500]
            marks = ",".join("?" * len(chunk))
            for text, present, seq in self.db.execute(
                    f"SELECT text, present, seq FROM own WHERE text IN ({marks})", chunk):
                out[text] = (bool(present), seq)
        return out

    def own_present_about(self, subject: str) -> list[str]:
        return [r[0] for r in self.db.execute("SELECT text FROM own WHERE subject = ? AND present = 1",
                                              (subject,))]

    def set_own(self, rows: Iterable[tuple[str, bool, int, str | None]]) -> None:
        self.db.executemany("INSERT OR REPLACE INTO own VALUES (?, ?, ?, ?)",
                            [(t, int(p), s, subj) for t, p, s, subj in rows])

    def clear_own(self) -> None:
        self.db.execute("DELETE FROM own")

    # -- seen ------------------------------------------------------------------
    def seen(self) -> dict[str, tuple[str, int]]:
        return {g: (e, c) for g, e, c in self.db.execute("SELECT graph, epoch, counter FROM seen")}

    def set_seen(self, graph: str, epoch: str, counter: int) -> None:
        self.db.execute("INSERT OR REPLACE INTO seen VALUES (?, ?, ?)", (graph, epoch, counter))

    # -- pending pull ------------------------------------------------------------
    def pending(self) -> dict | None:
        row = self.db.execute("SELECT payload FROM pending ORDER BY id LIMIT 1").fetchone()
        return json.loads(row[0]) if row else None

    def set_pending(self, payload: dict | None) -> None:
        self.db.execute("DELETE FROM pending")
        if payload is not None:
            self.db.execute("INSERT INTO pending (payload) VALUES (?)", (json.dumps(payload),))


class _Tx:
    def __init__(self, db: sqlite3.Connection):
        self.db = db

    def __enter__(self) -> None:
        self.db.execute("BEGIN IMMEDIATE")

    def __exit__(self, kind: Any, *rest: Any) -> None:
        self.db.execute("COMMIT" if kind is None else "ROLLBACK")


def _register(row: tuple) -> Register:
    text, present, stamp, origin, seq, mint, key = row
    return Register(text, bool(present), stamp, origin, seq, bool(mint), key)
