"""The fleet's model on a SPARQL store: one named graph per robot's world.

Prefixes: ``smf:`` = ``https://w3id.org/semmap/fleet#`` (the sync's own
vocabulary), ``sm:`` = the taxonomy's namespace (as ``semmap export``), and
``w:`` = ``https://w3id.org/semmap/world/fleet#``, the one namespace of world
symbols the whole fleet shares (``semmap export`` names it after the world
folder; in a fleet, ``door1`` must be one IRI for every robot).

Robot ``r1``'s graph ``<https://w3id.org/semmap/fleet/robot/r1>`` holds:

* ``<G#world> a smf:World; smf:robot "r1"; smf:counter 7; smf:epoch "..."``:
  the change counter (one up per push) and an epoch, new when the graph had to
  be rebuilt (a store restored from an older backup), so a reader starts over;
* ``<G#batch-7> a smf:Batch; smf:seq 7; smf:stamp 1766..(µs); smf:time
  "...Z"^^xsd:dateTime; smf:nonce "..."``: one push, and when it was made;
* ``<G#fact-HASH> a smf:Fact; smf:prolog "object(door1,pose(...),[...])";
  smf:state smf:present|smf:retracted; smf:changedIn <G#batch-7>`` (and
  ``smf:mint true`` when the push gave a new name its first ``object/3``):
  every world fact the robot stated or retracted, in canonical Prolog text,
  with the batch that last changed it.  A retracted fact stays as a tombstone,
  so a robot that was away learns of the retraction;
* the export's triples of every present fact (``w:door1 a sm:Door``,
  ``sm:x``, ``rdfs:label``, ``sm:inArea``, ``sm:connects``, ...), so SPARQL
  over the union of graphs reads as ``semmap sparql`` on one world.

A push is ONE ``DELETE/INSERT ... WHERE`` operation whose WHERE matches only
when the counter is still the one the robot read: it is atomic on any store and
a compare-and-swap, so two processes claiming one robot name cannot interleave.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import dataclass
from typing import Any, Iterable
from urllib.parse import quote

from kb.terms import Compound, String, to_text
from ontology.vocabulary import DOMAIN_NS, SIZE_PARTS, PropertyKey, ValueKind

__all__ = [
    "SMF",
    "WORLD_NS",
    "GRAPH_PREFIX",
    "graph_iri",
    "robot_of_graph",
    "fact_iri",
    "fact_triples",
    "FactChange",
    "push_update",
    "counters_query",
    "changes_query",
    "own_graph_query",
]

SMF = "https://w3id.org/semmap/fleet#"
WORLD_NS = "https://w3id.org/semmap/world/fleet#"
GRAPH_PREFIX = "https://w3id.org/semmap/fleet/robot/"
_XSD = "http://www.w3.org/2001/XMLSchema#"
_PREFIXES = (f"PREFIX smf: <{SMF}>\nPREFIX xsd: <{_XSD}>\nPREFIX sm: <{DOMAIN_NS}>\nPREFIX w: <{WORLD_NS}>\n"
             "PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#>\n")
_BOOL_KEYS = {k.value for k in PropertyKey if k.kind is ValueKind.BOOLEAN}


def graph_iri(robot: str) -> str:
    """The named graph of one robot's world."""
    return GRAPH_PREFIX + quote(robot, safe="")


def robot_of_graph(iri: str) -> str | None:
    """The robot a graph IRI belongs to, or None for a graph that is not the fleet's."""
    if not iri.startswith(GRAPH_PREFIX):
        return None
    from urllib.parse import unquote
    return unquote(iri[len(GRAPH_PREFIX):]) or None


def fact_iri(graph: str, text: str) -> str:
    """The node of one fact in one graph (a hash of its canonical text)."""
    digest = hashlib.sha1(text.encode("utf-8", "surrogatepass")).hexdigest()[:24]
    return f"{graph}#fact-{digest}"


def _batch_iri(graph: str, seq: int) -> str:
    return f"{graph}#batch-{seq}"


def _world_iri(graph: str) -> str:
    return f"{graph}#world"


def _u(iri: str) -> str:
    return "<" + iri + ">"


_SIMPLE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _sym(symbol: Any) -> str:
    text = str(symbol)
    return "w:" + text if _SIMPLE.fullmatch(text) else _u(WORLD_NS + quote(text, safe=""))


def _sm(name: str) -> str:
    return "sm:" + name if _SIMPLE.fullmatch(name) else _u(DOMAIN_NS + quote(name, safe=""))


def _lit(value: Any) -> str:
    """A SPARQL literal: a JSON string is a valid SPARQL string (its escapes are SPARQL's too)."""
    if isinstance(value, String):
        value = value.value
    if isinstance(value, (Compound, list)):
        value = to_text(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return '"%s"^^xsd:double' % ("NaN" if math.isnan(value) else "INF" if value > 0 else "-INF")
        text = repr(value)
        return text if "e" in text else text + "e0"
    return json.dumps(str(value), ensure_ascii=False)


def _prop_value(key: str, value: Any) -> str:
    if key in _BOOL_KEYS and value in ("true", "false"):
        return value
    return _lit(value)


def fact_triples(fact: Any) -> list[tuple[str, str, str]]:
    """The export vocabulary's triples of one world fact (N-Triples terms); [] for other facts.

    Examples:
        >>> fact_triples(Compound("in_area", ("desk1", "office1")))
        [('w:desk1', 'sm:inArea', 'w:office1')]
    """
    if not isinstance(fact, Compound):
        return []
    f, args = fact.functor, fact.args
    if f == "instance_of" and len(args) == 2:
        return [(_sym(args[0]), "a", _sm(str(args[1])))]
    if f == "area" and len(args) == 1:
        return [(_sym(args[0]), "a", _sm("Place"))]
    if f == "label" and len(args) == 2:
        return [(_sym(args[0]), "rdfs:label", _lit(args[1]))]
    if f == "in_area" and len(args) == 2:
        return [(_sym(args[0]), _sm("inArea"), _sym(args[1]))]
    if f == "door_between" and len(args) == 3:
        return [(_sym(args[0]), _sm("connects"), _sym(a)) for a in args[1:]]
    if f == "object" and len(args) == 3:
        return _object_triples(*args)
    return []


def _object_triples(name: Any, pose: Any, props: Any) -> list[tuple[str, str, str]]:
    s = _sym(name)
    out = []
    if isinstance(pose, Compound) and pose.functor == "pose" and len(pose.args) == 3:
        out += [(s, _sm(part), _lit(float(v))) for part, v in zip(("x", "y", "theta"), pose.args)
                if isinstance(v, (int, float))]
    for item in props if isinstance(props, list) else []:
        if not (isinstance(item, Compound) and item.functor == "-" and len(item.args) == 2):
            continue
        key, value = str(item.args[0]), item.args[1]
        if key == "size" and isinstance(value, Compound) and len(value.args) == 3:
            out += [(s, _sm(part), _lit(v)) for part, v in zip(SIZE_PARTS, value.args)]
            continue
        out += [(s, _sm(key), _prop_value(key, v)) for v in (value if isinstance(value, list) else [value])]
    return out


@dataclass(frozen=True)
class FactChange:
    """One fact's new state in this robot's graph, with what the graph held before."""

    text: str
    fact: Any
    present: bool
    old_seq: int | None = None       # the batch that last changed it in this graph (None: never)
    old_present: bool | None = None
    mint: bool = False
    keep_triples: frozenset = frozenset()  # export triples other present facts still state


def _triples_text(triples: Iterable[tuple[str, str, str]]) -> str:
    return "".join(f"{s} {p} {o} .\n" for s, p, o in triples)


def push_update(robot: str, counter: int, epoch: str, new_epoch: str | None, stamp: int, time_iso: str,
                nonce: str, changes: list[FactChange]) -> str:
    """The one SPARQL UPDATE of a push: the changes, the batch and the counter bump, if the counter is ``counter``.

    ``counter`` 0 means the graph must not exist yet (its first push, or a rebuild
    with ``new_epoch`` after the store lost it).
    """
    g = graph_iri(robot)
    b = f"g:batch-{counter + 1}"
    deletes: list[tuple[str, str, str]] = []
    inserts: list[tuple[str, str, str]] = [
        ("g:world", "a", "smf:World"), ("g:world", "smf:robot", _lit(robot)),
        ("g:world", "smf:counter", str(counter + 1)), ("g:world", "smf:epoch", _lit(new_epoch or epoch)),
        (b, "a", "smf:Batch"), (b, "smf:seq", str(counter + 1)), (b, "smf:stamp", str(stamp)),
        (b, "smf:time", f'"{time_iso}"^^xsd:dateTime'), (b, "smf:nonce", _lit(nonce)),
    ]
    if counter:
        deletes.append(("g:world", "smf:counter", str(counter)))
    if new_epoch and epoch:
        deletes.append(("g:world", "smf:epoch", _lit(epoch)))
    for c in changes:
        f = "g:" + fact_iri(g, c.text).rpartition("#")[2]
        if c.old_seq is not None:
            deletes.append((f, "smf:changedIn", f"g:batch-{c.old_seq}"))
        if c.old_present is not None:
            deletes.append((f, "smf:state", "smf:present" if c.old_present else "smf:retracted"))
            deletes.append((f, "smf:mint", "true"))
        inserts += [(f, "smf:prolog", _lit(c.text)), (f, "smf:state", "smf:present" if c.present else "smf:retracted"),
                    (f, "smf:changedIn", b)]
        if c.mint:
            inserts.append((f, "smf:mint", "true"))
        triples = fact_triples(c.fact)
        if c.present:
            inserts += triples
        else:
            deletes += [t for t in triples if t not in c.keep_triples]
    if counter:
        where = f"GRAPH {_u(g)} {{ g:world smf:counter {counter} }}"
    else:
        where = f"FILTER NOT EXISTS {{ GRAPH {_u(g)} {{ g:world smf:counter ?any }} }}"
    return (_PREFIXES + f"PREFIX g: <{g}#>\n"
            f"DELETE {{ GRAPH {_u(g)} {{\n{_triples_text(deletes)}}} }}\n"
            f"INSERT {{ GRAPH {_u(g)} {{\n{_triples_text(inserts)}}} }}\nWHERE {{ {where} }}")


def counters_query() -> str:
    """Every fleet graph's robot, counter and epoch (and the nonce of its last batch)."""
    return _PREFIXES + (
        "SELECT ?g ?robot ?counter ?epoch ?nonce WHERE { GRAPH ?g { ?w a smf:World ; smf:robot ?robot ; "
        "smf:counter ?counter ; smf:epoch ?epoch . "
        "OPTIONAL { ?b smf:seq ?counter ; smf:nonce ?nonce } } "
        f'FILTER(STRSTARTS(STR(?g), "{GRAPH_PREFIX}")) }}')


_BATCHES_BY_NAME = 64  # up to this many new batches a graph: name them (index lookups, no scan)


def changes_query(ranges: list[tuple[str, int, int]]) -> str:
    """The facts of each graph changed in its batches ``lo < seq <= hi``: text, state, seq, stamp, mint.

    Each graph is named in its own block, with its new batches named too when
    they are few (the store then looks each up in its index, whatever the size
    of the store); a graph far behind (a robot back after a long time) filters
    its batches by number.  A variable graph joined with VALUES would let a
    store match every graph's facts first.
    """
    parts = []
    for g, lo, hi in ranges:
        if hi - lo <= _BATCHES_BY_NAME:
            batches = " ".join(_u(_batch_iri(g, seq)) for seq in range(lo + 1, hi + 1))
            head = f"VALUES ?b {{ {batches} }} ?b smf:seq ?seq . "
        else:
            head = f"?b smf:seq ?seq . FILTER(?seq > {lo} && ?seq <= {hi}) "
        parts.append(f"{{ GRAPH {_u(g)} {{ {head}?b smf:stamp ?stamp . ?f smf:changedIn ?b ; "
                     "smf:prolog ?text ; smf:state ?state . OPTIONAL { ?f smf:mint ?mint } } "
                     f"BIND({_u(g)} AS ?g) }}")
    return _PREFIXES + "SELECT ?g ?text ?state ?seq ?stamp ?mint WHERE { " + " UNION ".join(parts) + " }"


def own_graph_query(robot: str) -> str:
    """Every fact node of one robot's graph, with its state and batch (to rebuild after a lost ack)."""
    return _PREFIXES + (
        "SELECT ?text ?state ?seq ?stamp ?mint WHERE { "
        f"GRAPH {_u(graph_iri(robot))} {{ ?f smf:prolog ?text ; smf:state ?state ; smf:changedIn ?b . "
        "?b smf:seq ?seq ; smf:stamp ?stamp . OPTIONAL { ?f smf:mint ?mint } } }")
