"""``semmap ontology``, ``semmap sparql`` and ``semmap export``: the domain taxonomy on the command line.

Every edit (add-class, remove, move, set, unset) is checked before anything
is written; it then saves ``<world>/domain.owl`` atomically and updates the
world KB's domain facts in one transaction.  Reading commands open the world
read-only and take ``--json``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from kb.terms import to_text
from semmap.cli_common import add_world_option, open_world, print_json, world_path

if TYPE_CHECKING:
    from ontology.taxonomy import Taxonomy

# The ontology part (owlready2, rdflib) is imported by the commands that use it, not
# here: `semmap query` and `semmap --help` build this module's parsers too.

__all__ = ["register", "PROPERTY_KEYS", "EXPORT_FORMATS"]

PROPERTY_KEYS = ("canBeOpened", "isPassage", "movable", "graspable", "color", "size", "typicalLocation")
"""The values of :class:`ontology.vocabulary.PropertyKey`, for the help of ``set``."""

EXPORT_FORMATS = ("nt", "ttl", "xml")
"""The keys of :data:`ontology.semweb.FORMATS`, sorted, for ``export --format``.

Both are written out so that building the parser does not load the ontology part
(a test keeps them equal to what they mirror)."""


# ---------------------------------------------------------------- helpers

def _taxonomy(args: argparse.Namespace, *, for_edit: bool) -> Taxonomy:
    """The world's taxonomy; a read never writes the world (the packaged one stands in).

    For an edit, a world without its own ``domain.owl`` gets the packaged taxonomy
    with the world's file as its path: the copy is written only when the edit is saved.
    """
    from ontology.errors import OntologyError
    from ontology.taxonomy import load_taxonomy, load_world_taxonomy

    path = world_path(args)
    if not path.is_dir():
        raise OntologyError(f"no world at {path}: create one with `semmap init -w {path}` (or pass -w DIR)")
    if (path / "domain.owl").exists():
        return load_world_taxonomy(path)
    tax = load_taxonomy()
    if for_edit:
        tax.path = path / "domain.owl"
    return tax


def _value_text(value: Any) -> str:
    """A value as people read it: atoms bare (``Office, PrinterArea``), terms as Prolog text."""
    if isinstance(value, list):
        return ", ".join(_value_text(v) for v in value)
    if isinstance(value, str):
        return value
    return to_text(value)


def _source_text(r: Any, name: str) -> str:
    """``own`` when the value is set on ``name`` itself (the instance, or the class shown),
    else ``from C``: the same source ``--json`` gives."""
    from ontology.taxonomy import SourceKind

    if r.kind is SourceKind.INSTANCE or r.source == name:
        return "own"
    return f"from {r.source}"


def _edit(args: argparse.Namespace, apply: Any, touched: list[str], message: str) -> int:
    """Open the world, apply the edit in memory (raises before any write), save + sync."""
    from ontology.bridge import commit_edit, domain_in_sync, sync_domain

    with open_world(args) as kb:
        tax = _taxonomy(args, for_edit=True)
        in_sync = domain_in_sync(kb, tax)
        apply(tax)
        if in_sync:
            commit_edit(kb, tax, touched)
        else:
            with kb.transaction():
                sync_domain(kb, tax)
                tax.save()
    print(message)
    return 0


def _world_if_any(args: argparse.Namespace) -> Any:
    path = world_path(args)
    if (path / "world.pl").exists() or (path / "journal.pl").exists():
        return open_world(args, readonly=True)
    return None


# ---------------------------------------------------------------- reading

def cmd_classes(args: argparse.Namespace) -> int:
    from ontology.taxonomy import ROOT

    tax = _taxonomy(args, for_edit=False)
    top = [args.under] if args.under else tax.roots()
    if args.under:
        tax.parents(args.under)  # unknown class -> error
    names = top + [d for t in top for d in tax.descendants(t)] if args.under else tax.classes()
    if args.json:
        print_json([{"name": n, "label": tax.label(n), "parents": list(tax.parents(n)) or [ROOT]}
                    for n in sorted(set(names))])
        return 0
    printed: set[str] = set()

    def walk(cls: str, depth: int, via: str | None) -> None:
        first_parent = tax.parents(cls)[0] if tax.parents(cls) else None
        if cls in printed or (via is not None and first_parent != via and first_parent in names):
            print("  " * depth + f"{cls} (see under {first_parent or ROOT})")
            return
        printed.add(cls)
        print("  " * depth + cls)
        for ch in tax.children(cls):
            walk(ch, depth + 1, cls)

    for t in top:
        walk(t, 0, None)
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    from ontology.bridge import explain_all, resolution_json, resolution_value
    from ontology.taxonomy import ROOT

    tax = _taxonomy(args, for_edit=False)
    cls = args.cls
    parents = list(tax.parents(cls)) or [ROOT]
    props = explain_all(None, tax, cls)
    if args.json:
        print_json({
            "name": cls,
            "label": tax.label(cls),
            "alt_labels": list(tax.alt_labels(cls)),
            "parents": parents,
            "children": list(tax.children(cls)),
            "ancestors": tax.ancestors(cls),
            "descendants": tax.descendants(cls),
            "properties": [resolution_json(r) for r in props],
        })
        return 0
    alts = tax.alt_labels(cls)
    print(f"{cls}: {tax.label(cls)!r}" + (f" (also {', '.join(repr(a) for a in alts)})" if alts else ""))
    print(f"parents: {', '.join(parents)}")
    print(f"ancestors: {', '.join(tax.ancestors(cls)) or '-'}")
    print(f"children: {', '.join(tax.children(cls)) or '-'}")
    print(f"descendants: {len(tax.descendants(cls))}")
    print("properties:" + ("" if props else " -"))
    for r in props:
        print(f"  {r.key} = {_value_text(resolution_value(r))}  ({_source_text(r, cls)})")
    return 0


def cmd_props(args: argparse.Namespace) -> int:
    from ontology.bridge import explain_all, resolution_json, resolution_value

    tax = _taxonomy(args, for_edit=False)
    kb = _world_if_any(args)
    try:
        props = explain_all(kb, tax, args.name)
    finally:
        if kb is not None:
            kb.close()
    if args.json:
        print_json([resolution_json(r) for r in props])
    else:
        for r in props:
            print(f"{r.key} = {_value_text(resolution_value(r))}  ({_source_text(r, args.name)})")
    return 0 if props else 1


def cmd_why(args: argparse.Namespace) -> int:
    from ontology.bridge import explain, instance_classes, resolution_json, resolution_value
    from ontology.taxonomy import SourceKind
    from ontology.vocabulary import PropertyKey

    tax = _taxonomy(args, for_edit=False)
    kb = _world_if_any(args)
    try:
        r = explain(kb, tax, args.name, args.key)
        classes = instance_classes(kb, args.name) if kb is not None else []
        domain = None
        if r is not None and r.kind is SourceKind.INSTANCE and args.key in {k.value for k in PropertyKey}:
            domain = tax.resolve_for(classes, args.key)
    finally:
        if kb is not None:
            kb.close()
    if args.json:
        out = {"name": args.name, "key": args.key, "found": r is not None}
        if r is not None:
            out.update(resolution_json(r))
        if domain is not None:
            out["domain"] = resolution_json(domain)
        print_json(out)
        return 0 if r is not None else 1
    if r is None:
        start = f" (classes: {', '.join(classes)})" if classes else ""
        print(f"{args.name} has no value for {args.key}: none of its own{start} nor of the classes above")
        return 1
    value = _value_text(resolution_value(r))
    if r.kind is SourceKind.INSTANCE:
        line = f"{args.name}.{args.key} = {value}: the instance's own value (object/3)"
        if domain is not None:
            dv = _value_text(resolution_value(domain))
            same = "agrees with" if dv == value else "overrides"
            line += f"; it {same} the domain's {dv} from class {domain.source}"
        print(line)
    elif r.distance == 0 and (kb is None or not classes):
        print(f"{args.name}.{args.key} = {value}: set on class {r.source} itself")
    else:
        steps = "its own class" if r.distance == 0 else f"{r.distance} is-a step{'s' * (r.distance > 1)} up"
        print(f"{args.name}.{args.key} = {value}: inherited from class {r.source} ({steps})")
    return 0


def cmd_resolve(args: argparse.Namespace) -> int:
    tax = _taxonomy(args, for_edit=False)
    cls = tax.resolve_class(args.phrase)
    if args.json:
        print_json({"phrase": args.phrase, "class": cls})
    elif cls is None:
        print(f"no class is called {args.phrase!r}")
    else:
        print(cls)
    return 0 if cls else 1


def cmd_check(args: argparse.Namespace) -> int:
    from ontology.reasoner import check_consistency

    tax = _taxonomy(args, for_edit=False)
    result = check_consistency(tax)
    if args.json:
        print_json({"consistent": result.consistent, "unsatisfiable": list(result.unsatisfiable),
                    "seconds": round(result.seconds, 3)})
    elif not result.consistent:
        print(f"inconsistent: the taxonomy has no model (HermiT, {result.seconds:.1f} s)")
    elif result.unsatisfiable:
        print(f"unsatisfiable classes (no instance can exist): {', '.join(result.unsatisfiable)}")
    else:
        print(f"consistent: {len(tax)} classes, none unsatisfiable (HermiT, {result.seconds:.1f} s)")
    return 0 if result.ok else 1


# ---------------------------------------------------------------- editing

def cmd_add_class(args: argparse.Namespace) -> int:
    return _edit(args, lambda t: t.add_class(args.cls, args.parent, label=args.label, alt_labels=args.alt or ()),
                 [args.cls], f"added class {args.cls} under {', '.join(args.parent)}")


def cmd_remove(args: argparse.Namespace) -> int:
    def apply(t: Taxonomy) -> None:
        t.remove_class(args.cls)

    return _edit(args, apply, [args.cls], f"removed class {args.cls}")


def cmd_move(args: argparse.Namespace) -> int:
    return _edit(args, lambda t: t.move_class(args.cls, args.parent), [args.cls],
                 f"moved class {args.cls} under {', '.join(args.parent)}")


def cmd_set(args: argparse.Namespace) -> int:
    def apply(t: Taxonomy) -> None:
        t.set_property(args.cls, args.key, args.value)

    return _edit(args, apply, [args.cls], f"set {args.cls}.{args.key} = {args.value}")


def cmd_unset(args: argparse.Namespace) -> int:
    return _edit(args, lambda t: t.unset_property(args.cls, args.key), [args.cls], f"unset {args.cls}.{args.key}")


def cmd_sync(args: argparse.Namespace) -> int:
    from ontology.bridge import domain_in_sync, sync_domain
    from ontology.taxonomy import load_world_taxonomy

    with open_world(args) as kb:
        tax = load_world_taxonomy(world_path(args))
        if domain_in_sync(kb, tax):
            print(f"the KB already holds the {len(tax)} classes of {tax.path}")
            return 0
        n = sync_domain(kb, tax)
    print(f"replaced the domain facts: {n} facts from {tax.path}")
    return 0


# ---------------------------------------------------------------- semantic web

def _graph(args: argparse.Namespace) -> Any:
    from ontology.semweb import world_graph

    tax = _taxonomy(args, for_edit=False)
    kb = open_world(args, readonly=True)
    try:
        return world_graph(tax, kb)
    finally:
        kb.close()


def cmd_sparql(args: argparse.Namespace) -> int:
    from ontology.errors import OntologyError
    from ontology.semweb import format_term, run_sparql

    query = args.query
    if query.startswith("@"):
        try:
            query = Path(query[1:]).read_text(encoding="utf-8")
        except OSError as e:
            raise OntologyError(f"cannot read query file {query[1:]}: {e.strerror}") from None
        except UnicodeDecodeError as e:
            raise OntologyError(f"cannot read query file {query[1:]}: not UTF-8 text "
                                f"({e.reason} at byte {e.start})") from None
    graph = _graph(args)
    result = run_sparql(graph, query)
    if result["type"] == "ask":
        if args.json:
            print_json(result["answer"])
        else:
            print("yes" if result["answer"] else "no")
        return 0 if result["answer"] else 1
    if result["type"] == "graph":
        g = result["graph"]
        sys.stdout.write(g.serialize(format="turtle"))
        return 0 if len(g) else 1
    rows = result["rows"]
    if args.json:
        print_json([{k: format_term(graph, v) for k, v in row.items()} for row in rows])
    else:
        print("\t".join(result["vars"]))
        for row in rows:
            print("\t".join(format_term(graph, row.get(v)) for v in result["vars"]))
    return 0 if rows else 1


def cmd_export(args: argparse.Namespace) -> int:
    from ontology.errors import OntologyError
    from ontology.semweb import FORMATS, export_graph

    fmt = args.format
    if args.file == "-":  # standard output, as the usage says
        sys.stdout.buffer.write(_graph(args).serialize(format=FORMATS[fmt or "ttl"], encoding="utf-8"))
        sys.stdout.flush()
        return 0
    if fmt is None:
        fmt = Path(args.file).suffix.lstrip(".").lower()
        fmt = {"owl": "xml", "rdf": "xml", "turtle": "ttl"}.get(fmt, fmt)
        if fmt not in FORMATS:
            raise OntologyError(f"cannot tell the format of {args.file}: pass --format {'|'.join(FORMATS)}")
    out = Path(args.file).resolve()
    world = Path(args.world).resolve()
    if out.exists() and world in out.parents:
        raise OntologyError(f"{args.file} is a file of the world {args.world}: export writes over it; "
                            "give a path outside the world folder or a new file name")
    graph = _graph(args)
    n = export_graph(graph, fmt, args.file)
    print(f"wrote {args.file}: {n} triples ({fmt})")
    return 0


# ---------------------------------------------------------------- registration

def _sub_world(p: argparse.ArgumentParser) -> None:
    # -w after the sub-command too; SUPPRESS keeps the value given before it
    p.add_argument("-w", "--world", default=argparse.SUPPRESS, metavar="DIR", help="the world folder")


def register(subparsers: Any) -> None:
    """Add ``ontology``, ``sparql`` and ``export`` to the ``semmap`` command line."""
    p = subparsers.add_parser("ontology", help="the domain taxonomy: classes, inherited properties, edits, check")
    add_world_option(p)
    sub = p.add_subparsers(dest="ontology_command", metavar="ACTION", parser_class=type(p))
    sub.required = True

    def add(name: str, func: Any, help: str, json: bool = False) -> argparse.ArgumentParser:
        q = sub.add_parser(name, help=help)
        _sub_world(q)
        if json:
            q.add_argument("--json", action="store_true", help="print one JSON document")
        q.set_defaults(func=func)
        return q

    q = add("classes", cmd_classes, "list the classes as a tree", json=True)
    q.add_argument("--under", metavar="C", help="only C and the classes below it")
    q = add("show", cmd_show, "a class: labels, parents, children, properties", json=True)
    q.add_argument("cls", metavar="C")
    q = add("add-class", cmd_add_class, "add a class under one or more parents")
    q.add_argument("cls", metavar="C", help="UpperCamelCase name, e.g. EmergencyDoor")
    q.add_argument("--parent", action="append", required=True, metavar="P",
                   help="a parent class (repeat for several; Thing for a top class)")
    q.add_argument("--label", help="the label (default: the name in words)")
    q.add_argument("--alt", action="append", metavar="PHRASE", help="another phrase for the class (repeatable)")
    q = add("remove", cmd_remove, "remove a class with no subclass")
    q.add_argument("cls", metavar="C")
    q = add("move", cmd_move, "give a class new parents")
    q.add_argument("cls", metavar="C")
    q.add_argument("--parent", action="append", required=True, metavar="P", help="a new parent (repeatable)")
    q = add("set", cmd_set, "set a class property")
    q.add_argument("cls", metavar="C")
    q.add_argument("key", metavar="KEY", help=", ".join(PROPERTY_KEYS))
    q.add_argument("value", metavar="VALUE", help="true/false, a word, W,D,H metres, or Class1,Class2")
    q = add("unset", cmd_unset, "remove a class property (inheritance applies again)")
    q.add_argument("cls", metavar="C")
    q.add_argument("key", metavar="KEY")
    q = add("props", cmd_props, "every property of a class or instance, with its source", json=True)
    q.add_argument("name", metavar="NAME", help="a class (EmergencyDoor) or a world name (door1)")
    q = add("why", cmd_why, "where the value of KEY for NAME comes from", json=True)
    q.add_argument("name", metavar="NAME")
    q.add_argument("key", metavar="KEY")
    q = add("resolve", cmd_resolve, "the class a phrase names ('the emergency doors')", json=True)
    q.add_argument("phrase", metavar="PHRASE")
    add("sync", cmd_sync, "reload domain.owl (e.g. after editing it in Protege) into the KB")
    add("check", cmd_check, "consistency check with the HermiT reasoner (needs Java)", json=True)

    p = subparsers.add_parser("sparql", help="run SPARQL over the taxonomy and the world's facts")
    add_world_option(p)
    p.add_argument("query", metavar="QUERY", help="the query text, or @FILE")
    p.add_argument("--json", action="store_true", help="print the rows as one JSON list")
    p.set_defaults(func=cmd_sparql)

    p = subparsers.add_parser("export", help="write the taxonomy and the world's facts as RDF")
    add_world_option(p)
    p.add_argument("--format", choices=EXPORT_FORMATS, default=None, help="ttl, xml (RDF/XML) or nt")
    p.add_argument("file", metavar="FILE", help="the file to write ('-': standard output, Turtle unless --format)")
    p.set_defaults(func=cmd_export)
