"""The bridge from the taxonomy to the world KB: domain facts, and where a value comes from.

The taxonomy becomes two kinds of Prolog facts in the world KB:

* ``subclass_of(Class, Super)``: one per direct parent, asserted class by
  class in name order and, for one class, its parents in name order (the
  order ``isa/2`` and ``property/3`` walk them breadth-first);
* ``class_property(Class, Key, Value)``: the class's **own** values only
  (``class_property('Door', canBeOpened, true)``, ``class_property('Door',
  size, size(0.9, 0.05, 2.1))``; a multi-valued key gives one fact per value,
  in name order).  Inheritance is left to ``property/3``, so one edit changes
  only the facts of the edited class.

Class names are atoms in UpperCamelCase (``'EmergencyDoor'``); keys are
lowerCamelCase atoms.  The bridge writes domain facts only: it never invents
a world fact, and world facts that contradict the domain (a red door) are
left alone; ``property/3`` answers the instance's own value first.
"""

from __future__ import annotations

from typing import Any, Iterable

from kb.terms import Compound, Var, pairs_to_dict, to_json, to_text
from ontology.errors import OntologyError
from ontology.taxonomy import Resolution, SourceKind, Taxonomy
from ontology.vocabulary import PropertyKey, value_to_prolog

__all__ = [
    "domain_facts",
    "class_facts",
    "sync_domain",
    "sync_classes",
    "domain_in_sync",
    "ensure_domain",
    "commit_edit",
    "instance_classes",
    "explain",
    "explain_all",
    "resolution_value",
    "resolution_json",
]


def _subclass(c: str, p: Any) -> Compound:
    return Compound("subclass_of", (c, p))


def _cprop(c: Any, k: Any, v: Any) -> Compound:
    return Compound("class_property", (c, k, v))


def class_facts(taxonomy: Taxonomy, cls: str) -> list[Compound]:
    """The domain facts about one class (its parents and own values); [] if it is not a class."""
    if not taxonomy.is_class(cls):
        return []
    facts = [_subclass(cls, p) for p in taxonomy.parents(cls)]
    own = taxonomy.own_properties(cls)
    for key in PropertyKey:
        if key.value in own:
            facts.extend(_cprop(cls, key.value, v) for v in value_to_prolog(key, own[key.value]))
    return facts


def domain_facts(taxonomy: Taxonomy) -> list[Compound]:
    """Every domain fact of the taxonomy, ``subclass_of/2`` first, classes in name order.

    Examples:
        >>> from ontology.taxonomy import load_taxonomy
        >>> facts = domain_facts(load_taxonomy())
        >>> Compound("subclass_of", ("EmergencyDoor", "Door")) in facts
        True
    """
    sub: list[Compound] = []
    props: list[Compound] = []
    for c in taxonomy.classes():
        for f in class_facts(taxonomy, c):
            (sub if f.functor == "subclass_of" else props).append(f)
    return sub + props


def sync_domain(kb: Any, taxonomy: Taxonomy) -> int:
    """Replace every domain fact of ``kb`` with the taxonomy's, in one transaction.

    Returns:
        How many facts were asserted.
    """
    facts = domain_facts(taxonomy)
    with kb.transaction():
        kb.retract_all(_subclass(Var("_C"), Var("_S")))
        kb.retract_all(_cprop(Var("_C"), Var("_K"), Var("_V")))
        for f in facts:
            kb.assert_(f)
    return len(facts)


def sync_classes(kb: Any, taxonomy: Taxonomy, classes: Iterable[str]) -> int:
    """Replace the domain facts about ``classes`` only (the incremental update after an edit).

    A class that is no longer in the taxonomy loses its facts.

    Returns:
        How many facts were asserted.
    """
    n = 0
    with kb.transaction():
        for cls in classes:
            kb.retract_all(_subclass(cls, Var("_S")))
            kb.retract_all(_cprop(cls, Var("_K"), Var("_V")))
            for f in class_facts(taxonomy, cls):
                kb.assert_(f)
                n += 1
    return n


def _kb_domain_facts(kb: Any) -> list[Any]:
    sub = [_subclass(a["C"], a["S"]) for a in kb.query(_subclass(Var("C"), Var("S")))]
    props = [_cprop(a["C"], a["K"], a["V"]) for a in kb.query(_cprop(Var("C"), Var("K"), Var("V")))]
    return sub + props


def domain_in_sync(kb: Any, taxonomy: Taxonomy) -> bool:
    """True when the KB holds exactly the taxonomy's domain facts, in the same order per class."""
    want = domain_facts(taxonomy)
    have = _kb_domain_facts(kb)
    if len(want) != len(have):
        return False

    def by_class(facts: list[Any]) -> dict[Any, list[str]]:
        out: dict[Any, list[str]] = {}
        for f in facts:
            out.setdefault(f.args[0], []).append(to_text(f))
        return out

    return by_class(want) == by_class(have)


def ensure_domain(kb: Any, taxonomy: Taxonomy) -> bool:
    """Sync the KB's domain facts when they differ from the taxonomy; True if it had to."""
    if domain_in_sync(kb, taxonomy):
        return False
    sync_domain(kb, taxonomy)
    return True


def commit_edit(kb: Any, taxonomy: Taxonomy, classes: Iterable[str]) -> None:
    """Save the taxonomy and update the KB's facts about ``classes``, together.

    The KB change and the save happen inside one KB transaction: when the save
    fails, the KB change is undone (and ``domain.owl`` keeps its old bytes).
    """
    classes = list(classes)
    with kb.transaction():
        sync_classes(kb, taxonomy, classes)
        taxonomy.save()


def instance_classes(kb: Any, name: str) -> list[str]:
    """The classes of an instance, in the order of its ``instance_of/2`` facts."""
    return [a["C"] for a in kb.query(Compound("instance_of", (name, Var("C"))))]


def _own_values(kb: Any, name: str) -> dict[str, Any] | None:
    answer = kb.query_one(Compound("object", (name, Var("_P"), Var("Props"))))
    if answer is None:
        return None
    props = answer["Props"]
    try:
        return pairs_to_dict(props) if isinstance(props, list) else {}
    except Exception:
        return {}


def _is_instance(kb: Any, name: str) -> bool:
    return (
        kb.ask(Compound("instance_of", (name, Var("_C"))))
        or kb.ask(Compound("object", (name, Var("_P"), Var("_L"))))
        or kb.ask(Compound("area", (name,)))
    )


def _check_name(kb: Any | None, taxonomy: Taxonomy, name: str) -> bool:
    """True for an instance, False for a class; error for neither."""
    if kb is not None and _is_instance(kb, name):
        return True
    if taxonomy.is_class(name):
        return False
    hint = taxonomy.resolve_class(name)
    extra = f" (the class is {hint})" if hint else ""
    where = f" nor a name in world {kb.path}" if kb is not None else ""
    raise OntologyError(f"unknown name {name!r}: not a class of the taxonomy{where}{extra}")


def explain(kb: Any | None, taxonomy: Taxonomy, name: str, key: str) -> Resolution | None:
    """The value of ``key`` for ``name`` (an instance of the world, or a class) and its source.

    For an instance: its own value in ``object/3`` first, else the class
    found by the inheritance rule (:mod:`ontology.taxonomy`) from its
    ``instance_of/2`` classes.  None when nothing gives a value.

    Raises:
        OntologyError: ``name`` is neither a class nor a name in the world; an unknown key
            (for a class; an instance may hold keys outside the vocabulary).
    """
    if _check_name(kb, taxonomy, name):
        own = _own_values(kb, name) or {}
        if key in own:
            return Resolution(key, own[key], name, SourceKind.INSTANCE, 0)
        if key not in {k.value for k in PropertyKey}:
            return None
        return taxonomy.resolve_for(instance_classes(kb, name), key)
    return taxonomy.resolve(name, key)


def explain_all(kb: Any | None, taxonomy: Taxonomy, name: str) -> list[Resolution]:
    """Every key of ``name`` with its value and source: own keys first, then the vocabulary's."""
    if _check_name(kb, taxonomy, name):
        own = _own_values(kb, name) or {}
        classes = instance_classes(kb, name)
        out = [Resolution(str(k), v, name, SourceKind.INSTANCE, 0) for k, v in own.items()]
        for key in PropertyKey:
            if key.value not in own:
                r = taxonomy.resolve_for(classes, key)
                if r is not None:
                    out.append(r)
        return out
    return [r for key in PropertyKey if (r := taxonomy.resolve(name, key)) is not None]


def resolution_value(r: Resolution) -> Any:
    """The value as Prolog would show it: a term, or a list of class atoms for ``typicalLocation``."""
    if r.kind is SourceKind.INSTANCE:
        return r.value
    key = PropertyKey(r.key)
    values = value_to_prolog(key, r.value)
    return values if key is PropertyKey.TYPICAL_LOCATION else values[0]


def resolution_json(r: Resolution) -> dict:
    """A resolution as JSON: key, value (DESIGN.md's term form), source, kind, distance."""
    return {
        "key": r.key,
        "value": to_json(resolution_value(r)),
        "source": r.source,
        "kind": r.kind.value,
        "distance": r.distance,
    }
