"""The on-disk form of a world: the snapshot's trailer and the journal's records.

``world.pl`` (format 2) starts with a header comment naming its format and ends
with a trailer comment, both invisible to plain swipl::

    %  semmap world snapshot, format 2 ...
    ...facts...
    % semmap-end facts=870 seq=12 crc32=1a2b3c4d

``facts`` is how many facts the snapshot holds, ``seq`` the sequence number of
the last journal record whose changes it holds (replaying the journal skips
every record up to it, so a crash between writing a snapshot and emptying the
journal never applies a record twice), ``crc32`` the checksum of every byte
before the trailer.  A format-2 snapshot without its trailer was cut short; one
with another checksum or fact count was changed: both are refused.  A snapshot
without the header was written before format 2: it opens (with a note) and the
next save writes format 2.

A journal line is one record, ``tx(Seq,Ops). % CRC`` or, for a change that
publishes staged files with it, ``txf(Seq,'.build-ID',Ops). % CRC``.

Examples:
    >>> body = b":- encoding(utf8).\\n%  semmap world snapshot, format 2\\narea(lab).\\n"
    >>> data = body + trailer(body, facts=1, seq=7)
    >>> read_trailer(data, "world.pl")
    Trailer(facts=1, seq=7, format=2)
    >>> parse_record(format_record(3, "[a(area(x))]", None))
    Record(seq=3, ops='[a(area(x))]', publish=None)
"""

from __future__ import annotations

import re
import zlib
from dataclasses import dataclass

from kb.errors import KBError

__all__ = ["HEADER", "Trailer", "Record", "trailer", "read_trailer", "format_record", "parse_record",
           "crc"]

HEADER = "%  semmap world snapshot, format 2 (ends with a semmap-end line: do not cut it)"
"""The comment line that marks a format-2 snapshot (written by kb/kbapi.pl)."""

_MARK = b"%  semmap world snapshot, format 2"
_TRAILER = re.compile(rb"% semmap-end facts=(\d+) seq=(\d+) crc32=([0-9a-f]{8})\n\Z")
_STAGING = re.compile(r"\.(?:build|update)-[A-Za-z0-9_]+")


@dataclass(frozen=True)
class Trailer:
    """What a snapshot's trailer says (format 1: no trailer, nothing known)."""

    facts: int | None
    seq: int
    format: int


@dataclass(frozen=True)
class Record:
    """One journal record: its sequence number, its operations (Prolog text) and the
    staging folder whose files it publishes, if any."""

    seq: int
    ops: str
    publish: str | None


def crc(data: bytes) -> str:
    return f"{zlib.crc32(data):08x}"


def trailer(body: bytes, *, facts: int, seq: int) -> bytes:
    """The trailer line for a snapshot whose bytes before it are ``body``."""
    return f"% semmap-end facts={facts} seq={seq} crc32={crc(body)}\n".encode()


def read_trailer(data: bytes, name: str) -> Trailer:
    """Check a snapshot's bytes against its trailer.

    Raises:
        KBError: the snapshot is empty, cut short, or changed since it was written.
    """
    if not data.strip():
        raise KBError(f"{name} is empty: a saved world never is (it was emptied or cut at the start); "
                      "restore it from a backup")
    head = data[:400]
    if _MARK not in head:
        return Trailer(None, 0, 1)
    start = data.rfind(b"\n% semmap-end ", 0, len(data) - 1) + 1
    m = _TRAILER.match(data, start) if start > 0 else None
    if m is None:
        raise KBError(f"{name} does not end with its semmap-end line: it was cut short, or changed "
                      "after it was saved; restore it from a backup")
    if crc(data[:start]) != m.group(3).decode():
        raise KBError(f"{name} is damaged: its checksum does not match (a byte changed since it was "
                      "saved); restore it from a backup")
    return Trailer(int(m.group(1)), int(m.group(2)), 2)


def format_record(seq: int, ops: str, publish: str | None) -> str:
    """The journal line (with its checksum and newline) of one record."""
    body = f"txf({seq},'{publish}',{ops})." if publish else f"tx({seq},{ops})."
    return f"{body} % {crc(body.encode('utf-8', 'surrogatepass'))}\n"


def parse_record(line: str) -> Record | None:
    """The record of one journal line (without its newline); None when it is damaged."""
    body, sep, check = line.strip().rpartition(" % ")
    if not sep or crc(body.encode("utf-8", "surrogatepass")) != check.strip():
        return None
    publish = None
    if body.startswith("tx(") and body.endswith(")."):
        inner = body[3:-2]
    elif body.startswith("txf(") and body.endswith(")."):
        inner = body[4:-2]
        seq_text, comma, rest = inner.partition(",")
        folder, comma2, ops = rest.partition(",")
        if not (comma and comma2 and folder.startswith("'") and folder.endswith("'")
                and _STAGING.fullmatch(folder[1:-1])):
            return None
        publish = folder[1:-1]
        inner = seq_text + "," + ops
    else:
        return None
    seq_text, comma, ops = inner.partition(",")
    if not comma or not seq_text.isdigit():
        return None
    return Record(int(seq_text), ops, publish)
