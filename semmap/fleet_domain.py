"""Ontology edits from the fleet: pulled domain facts written back into the world's ``domain.owl``.

An edit on one robot (``semmap ontology add-class / move / set / unset /
remove``) changes its ``domain.owl`` and the KB's ``subclass_of/2`` and
``class_property/3`` facts; the facts travel like any other.  On the robots
that pull them, this module brings ``domain.owl`` in step with the KB, class
by class, through the taxonomy's own editing API (so its checks apply), and
saves it atomically.  An edit the taxonomy refuses here (a cycle with a local
edit, a class still in use) is reported, and the KB keeps the fleet's facts.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable

from kb.terms import Compound, Var
from ontology.errors import OntologyError
from ontology.vocabulary import PropertyKey, ValueKind

__all__ = ["domain_classes", "update_domain_owl"]


def domain_classes(facts: Iterable[Any]) -> set[str]:
    """The classes that domain facts among ``facts`` are about."""
    return {str(f.args[0]) for f in facts
            if isinstance(f, Compound) and f.functor in ("subclass_of", "class_property") and f.args}


def _wanted(kb: Any, cls: str) -> tuple[list[str], dict[str, Any]]:
    parents = [a["S"] for a in kb.query(Compound("subclass_of", (cls, Var("S"))))]
    values: dict[str, list] = {}
    for a in kb.query(Compound("class_property", (cls, Var("K"), Var("V")))):
        values.setdefault(str(a["K"]), []).append(a["V"])
    props: dict[str, Any] = {}
    for key in PropertyKey:
        got = values.get(key.value)
        if got:
            props[key.value] = _python_value(key, got)
    return parents, props


def _python_value(key: PropertyKey, values: list) -> Any:
    if key.kind is ValueKind.BOOLEAN:
        return values[0] == "true"
    if key.kind is ValueKind.SIZE:
        v = values[0]
        return tuple(float(x) for x in v.args) if isinstance(v, Compound) else v
    if key.kind is ValueKind.CLASSES:
        return tuple(sorted(str(v) for v in values))
    return str(values[0])


def update_domain_owl(world: Path, kb: Any, classes: Iterable[str]) -> list[str]:
    """Make ``world/domain.owl`` say what the KB's domain facts say about ``classes``; problems as lines."""
    if not (Path(world) / "domain.owl").exists():
        return []
    from ontology.taxonomy import load_world_taxonomy

    tax = load_world_taxonomy(world)
    problems: list[str] = []
    todo = sorted(classes)
    for _round in range(len(todo) + 1):  # a new class may need a new parent first
        left = [c for c in todo if not _update_class(tax, kb, c, problems, last=False)]
        if len(left) == len(todo):
            break
        todo = left
    for cls in todo:
        _update_class(tax, kb, cls, problems, last=True)
    tax.save()
    return problems


def _update_class(tax: Any, kb: Any, cls: str, problems: list[str], last: bool) -> bool:
    """One class's parents and own values; False when it must wait for another class."""
    parents, props = _wanted(kb, cls)
    try:
        if not parents:
            if tax.is_class(cls) and tax.parents(cls) and not props:
                tax.remove_class(cls)
            return True
        if not tax.is_class(cls):
            if not all(tax.is_class(p) for p in parents) and not last:
                return False
            tax.add_class(cls, parents)
        elif tuple(tax.parents(cls)) != tuple(parents):
            tax.move_class(cls, parents)
        own = tax.own_properties(cls)
        for key in PropertyKey:
            want, have = props.get(key.value), own.get(key.value)
            if want is None and have is not None:
                tax.unset_property(cls, key)
            elif want is not None and want != have:
                tax.set_property(cls, key, want)
    except OntologyError as e:
        problems.append(f"domain.owl keeps its own {cls}: {e}")
    return True
