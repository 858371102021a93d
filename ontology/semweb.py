"""The semantic web view: the taxonomy plus the world's facts as one RDF graph (rdflib).

Vocabulary (prefix ``sm:`` = ``https://w3id.org/semmap/domain#``, the
taxonomy's namespace; ``w:`` = ``https://w3id.org/semmap/world/<folder>#``,
one IRI per world symbol, percent-encoded):

=============================================  =======================================
Prolog world fact                              triples
=============================================  =======================================
``instance_of(N, C)``                          ``w:N a sm:C, owl:NamedIndividual``
``area(A)`` (with no ``instance_of``)          ``w:A a sm:Place``
``label(N, 'phd room')``                       ``w:N rdfs:label "phd room"``
``object(N, pose(X, Y, T), Props)``            ``w:N sm:x X; sm:y Y; sm:theta T``
``... Props: size-size(W, D, H)``              ``w:N sm:width W; sm:depth D; sm:height H``
``... Props: K-V`` (other)                     ``w:N sm:K V`` (true/false as xsd:boolean,
                                               numbers typed, a class name as its IRI,
                                               other atoms as strings)
``in_area(N, A)``                              ``w:N sm:inArea w:A``
``located_in(N, A)`` (derived)                 ``w:N sm:locatedIn w:A``
``door_between(D, A, B)``                      ``w:D sm:connects w:A, w:B``
=============================================  =======================================

The taxonomy is there as in ``domain.owl`` (``rdfs:subClassOf``, ``rdfs:label``,
``skos:altLabel``, the class annotations), so a query can walk it with
``rdfs:subClassOf*``.  Cells and the topological graph are not exported
(derived artefacts with their own files).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any
from urllib.parse import quote

import rdflib
from rdflib import RDF, RDFS, OWL, XSD, Literal, Namespace, URIRef
from rdflib.plugins.sparql import prepareQuery
from rdflib.plugins.sparql.algebra import traverse

from kb.terms import Compound, Var, to_text
from ontology.errors import OntologyError
from ontology.taxonomy import Taxonomy, atomic_write_bytes
from ontology.vocabulary import DOMAIN_NS, SIZE_PARTS, SKOS_NS, PropertyKey, ValueKind

__all__ = [
    "SM",
    "FORMATS",
    "world_namespace",
    "taxonomy_graph",
    "world_graph",
    "run_sparql",
    "format_term",
    "export_graph",
]

SM = Namespace(DOMAIN_NS)
"""The taxonomy's namespace, also holding the world vocabulary (``sm:inArea``...)."""

FORMATS = {"ttl": "turtle", "xml": "xml", "nt": "nt"}
"""``export --format`` names and the rdflib serialisers they use."""

_WORLD_PROPS = {
    "x": OWL.DatatypeProperty,
    "y": OWL.DatatypeProperty,
    "theta": OWL.DatatypeProperty,
    "inArea": OWL.ObjectProperty,
    "locatedIn": OWL.ObjectProperty,
    "connects": OWL.ObjectProperty,
}
_BOOL_KEYS = {k.value for k in PropertyKey if k.kind is ValueKind.BOOLEAN}


def world_namespace(world_path: Path | str) -> Namespace:
    """The namespace of a world's symbols: ``https://w3id.org/semmap/world/<folder>#``."""
    name = Path(world_path).resolve().name or "world"
    return Namespace(f"https://w3id.org/semmap/world/{quote(name, safe='')}#")


def _iri(ns: Namespace, symbol: Any) -> URIRef:
    return URIRef(str(ns) + quote(str(symbol), safe=""))


def taxonomy_graph(taxonomy: Taxonomy) -> rdflib.Graph:
    """The taxonomy as an rdflib graph (the triples of its ``domain.owl``)."""
    g = rdflib.Graph()
    g.parse(data=taxonomy.to_bytes("ntriples"), format="nt")
    return g


def _literal_or_iri(taxonomy: Taxonomy, key: str, value: Any, ns: Namespace) -> Any:
    if isinstance(value, bool):
        return Literal(value)
    if key in _BOOL_KEYS and value in ("true", "false"):
        return Literal(value == "true")
    if isinstance(value, (int, float)):
        return Literal(value)
    if isinstance(value, str):
        if key == PropertyKey.TYPICAL_LOCATION.value and taxonomy.is_class(value):
            return SM[value]
        return Literal(value)
    return Literal(to_text(value))


def world_graph(taxonomy: Taxonomy, kb: Any) -> rdflib.Graph:
    """The taxonomy plus the world's instances and facts (see the module table)."""
    g = taxonomy_graph(taxonomy)
    w = world_namespace(kb.path)
    g.bind("sm", SM)
    g.bind("w", w)
    g.bind("skos", Namespace(SKOS_NS))
    for name, kind in _WORLD_PROPS.items():
        g.add((SM[name], RDF.type, kind))
    q = kb.query
    typed = set()
    for a in q(Compound("instance_of", (Var("N"), Var("C")))):
        s = _iri(w, a["N"])
        g.add((s, RDF.type, OWL.NamedIndividual))
        g.add((s, RDF.type, SM[quote(str(a["C"]), safe="")]))
        typed.add(a["N"])
    for a in q(Compound("area", (Var("A"),))):
        if a["A"] not in typed:
            g.add((_iri(w, a["A"]), RDF.type, OWL.NamedIndividual))
            g.add((_iri(w, a["A"]), RDF.type, SM.Place))
    for a in q(Compound("label", (Var("N"), Var("L")))):
        text = a["L"].value if hasattr(a["L"], "value") else str(a["L"])
        g.add((_iri(w, a["N"]), RDFS.label, Literal(text)))
    for a in q(Compound("object", (Var("N"), Var("P"), Var("Props")))):
        s = _iri(w, a["N"])
        pose = a["P"]
        if isinstance(pose, Compound) and pose.functor == "pose" and pose.arity == 3:
            for part, v in zip(("x", "y", "theta"), pose.args):
                if isinstance(v, (int, float)):
                    g.add((s, SM[part], Literal(float(v), datatype=XSD.double)))
        props = a["Props"] if isinstance(a["Props"], list) else []
        for item in props:
            if not (isinstance(item, Compound) and item.functor == "-" and item.arity == 2):
                continue
            key, value = item.args
            key = str(key)
            if key == "size" and isinstance(value, Compound) and value.arity == 3:
                for part, v in zip(SIZE_PARTS, value.args):
                    g.add((s, SM[part], _literal_or_iri(taxonomy, part, v, w)))
                continue
            values = value if isinstance(value, list) else [value]
            for v in values:
                g.add((s, SM[quote(key, safe="")], _literal_or_iri(taxonomy, key, v, w)))
    for a in q(Compound("in_area", (Var("N"), Var("A")))):
        g.add((_iri(w, a["N"]), SM.inArea, _iri(w, a["A"])))
    for a in q(Compound("located_in", (Var("N"), Var("A")))):
        g.add((_iri(w, a["N"]), SM.locatedIn, _iri(w, a["A"])))
    for a in q(Compound("door_between", (Var("D"), Var("A"), Var("B")))):
        d = _iri(w, a["D"])
        g.add((d, SM.connects, _iri(w, a["A"])))
        g.add((d, SM.connects, _iri(w, a["B"])))
    return g


def run_sparql(graph: rdflib.Graph, query: str) -> dict:
    """Run a SPARQL query (SELECT, ASK, CONSTRUCT or DESCRIBE); updates are refused.

    The prefixes ``sm:``, ``w:``, ``rdf:``, ``rdfs:``, ``owl:``, ``xsd:`` and
    ``skos:`` are predefined.

    Returns:
        ``{"type": "select", "vars": [...], "rows": [{var: term}]}``, or
        ``{"type": "ask", "answer": bool}``, or ``{"type": "graph", "graph": Graph}``.

    Raises:
        OntologyError: a query that does not parse, naming where, or one with a
            SERVICE block (rdflib would fetch its URL).
    """
    ns = {prefix: URIRef(str(uri)) for prefix, uri in graph.namespaces()}
    ns.update({"sm": URIRef(DOMAIN_NS), "skos": URIRef(SKOS_NS), "rdf": URIRef(str(RDF)),
               "rdfs": URIRef(str(RDFS)), "owl": URIRef(str(OWL)), "xsd": URIRef(str(XSD))})
    try:
        prepared = prepareQuery(query, initNs=ns)
    except Exception as e:  # pyparsing / rdflib raise several kinds
        first = " ".join(str(e).split())[:300] or type(e).__name__
        raise OntologyError(f"bad SPARQL query: {first}") from None
    if _uses_service(prepared):
        raise OntologyError("SPARQL SERVICE is not supported: a query reads this world's taxonomy and "
                            "facts only; remove the SERVICE block")
    try:
        return _collect(graph, graph.query(prepared))
    except Exception as e:  # rdflib's evaluation raises what its parts raise (re.error, TypeError, ...)
        first = " ".join(str(e).split())[:300] or type(e).__name__
        raise OntologyError(f"the SPARQL query failed while running: {first}") from None


def _collect(graph: rdflib.Graph, result: Any) -> dict:
    """The answers of an evaluated query (evaluation is lazy: this runs it)."""
    if result.type == "ASK":
        return {"type": "ask", "answer": bool(result.askAnswer)}
    if result.type in ("CONSTRUCT", "DESCRIBE"):
        out = rdflib.Graph()
        for prefix, uri in graph.namespaces():
            out.bind(prefix, uri)
        for t in result:
            out.add(t)
        return {"type": "graph", "graph": out}
    names = [str(v) for v in result.vars]
    rows = []
    for row in result:
        rows.append({n: row[i] for i, n in enumerate(names) if row[i] is not None})
    return {"type": "select", "vars": names, "rows": rows}


def _uses_service(query: Any) -> bool:
    """True when the query has a SERVICE block, which rdflib would run by fetching a URL."""
    found = False

    def visit(node: Any) -> None:
        nonlocal found
        found = found or getattr(node, "name", None) == "ServiceGraphPattern"

    traverse(query.algebra, visitPre=visit)
    return found


def format_term(graph: rdflib.Graph, node: Any) -> str:
    """A node as text: an IRI in prefixed form (``w:phdRoom``, ``sm:Office``), a literal's value."""
    if node is None:
        return ""
    if isinstance(node, URIRef):
        try:
            prefix, _ns, local = graph.namespace_manager.compute_qname(node, generate=False)
            return f"{prefix}:{local}" if prefix else str(local)
        except (ValueError, KeyError, Exception):
            return f"<{node}>"
    if isinstance(node, Literal):
        return str(node)
    return str(node)


def export_graph(graph: rdflib.Graph, fmt: str, path: Path | str) -> int:
    """Write ``graph`` to ``path`` as ``ttl``, ``xml`` or ``nt`` (atomically); returns the triple count.

    Raises:
        OntologyError: an unknown format, or the file cannot be written.
    """
    if fmt not in FORMATS:
        raise OntologyError(f"unknown export format {fmt!r}; use one of {', '.join(FORMATS)}")
    data = graph.serialize(format=FORMATS[fmt], encoding="utf-8")
    target = Path(path)
    if not target.parent.is_dir():
        raise OntologyError(f"cannot write {target}: folder {target.parent} does not exist")
    atomic_write_bytes(target, data)
    return len(graph)
