"""The bridge: domain facts in the world KB, and property/3 + isa/2 answering with inheritance."""

import pytest

from kb.terms import Compound, Var, pair
from ontology.bridge import (
    class_facts, commit_edit, domain_facts, domain_in_sync, ensure_domain, explain, sync_classes, sync_domain,
)
from ontology.errors import OntologyError
from ontology.taxonomy import SourceKind
from ontology.vocabulary import PropertyKey


def C(f, *a):
    return Compound(f, a)


def kb_property(kb, name, key):
    answers = kb.query(C("property_source", name, key, Var("V"), Var("S")))
    return [a["V"] for a in answers], (answers[0]["S"] if answers else None)


def add_instance(kb, name, cls, props=()):
    kb.assert_(C("object", name, C("pose", 1.0, 2.0, 0.0), list(props)))
    kb.assert_(C("instance_of", name, cls))


def test_class_facts_use_class_atoms_and_own_values_only(world):
    _kb, tax = world
    facts = class_facts(tax, "EmergencyDoor")
    assert C("subclass_of", "EmergencyDoor", "Door") in facts
    assert C("class_property", "EmergencyDoor", "size", C("size", 1.2, 0.08, 2.1)) in facts
    assert C("class_property", "EmergencyDoor", "typicalLocation", "Corridor") in facts
    assert not any(f.args[1] == "canBeOpened" for f in facts)  # inherited, not copied


def test_subclass_facts_of_a_class_come_in_parent_name_order(world):
    _kb, tax = world
    sub = [f.args[1] for f in class_facts(tax, "Mug") if f.functor == "subclass_of"]
    assert sub == sorted(sub) == ["Container", "Tableware"]


def test_kb_property_agrees_with_the_taxonomy_for_every_class_and_key(world):
    kb, tax = world
    for cls in tax.classes():
        for key in PropertyKey:
            values, source = kb_property(kb, cls, key.value)
            r = tax.resolve(cls, key)
            if r is None:
                assert values == [], (cls, key)
                continue
            want = [r.value] if key.kind.value != "classes" else list(r.value)
            if key is PropertyKey.SIZE:
                want = [C("size", *r.value)]
            elif key.kind.value == "boolean":
                want = ["true" if r.value else "false"]
            assert (values, source) == (want, C("class", r.source)), (cls, key)


def test_instance_inherits_through_the_kb(world):
    kb, _tax = world
    add_instance(kb, "emergencyDoor1", "EmergencyDoor")
    assert kb_property(kb, "emergencyDoor1", "canBeOpened") == (["true"], C("class", "Opening"))
    assert kb.ask(C("isa", "emergencyDoor1", "Door"))


def test_instance_own_value_wins_and_nothing_complains(world):
    kb, tax = world
    add_instance(kb, "door9", "Door", [pair("color", "green")])
    add_instance(kb, "printer1", "Printer")
    kb.assert_(C("in_area", "printer1", "restRoom"))
    assert kb_property(kb, "door9", "color") == (["green"], "own")
    r = explain(kb, tax, "door9", "color")
    assert (r.value, r.kind) == ("green", SourceKind.INSTANCE)
    assert kb.ask(C("in_area", "printer1", "restRoom"))


def test_edit_is_reflected_in_property_and_isa_at_once(world):
    kb, tax = world
    add_instance(kb, "door1", "EmergencyDoor")
    tax.set_property("Door", "canBeOpened", False)
    commit_edit(kb, tax, ["Door"])
    assert kb_property(kb, "door1", "canBeOpened") == (["false"], C("class", "Door"))
    tax.add_class("FireDoor", ["EmergencyDoor"], label="fire door proper")
    commit_edit(kb, tax, ["FireDoor"])
    kb.assert_(C("instance_of", "fd1", "FireDoor"))
    assert kb.ask(C("isa", "fd1", "Opening"))
    tax.move_class("FireDoor", ["Window"])
    commit_edit(kb, tax, ["FireDoor"])
    assert not kb.ask(C("isa", "fd1", "Door"))
    assert domain_in_sync(kb, tax)


def test_unset_in_the_kb_falls_back_to_the_ancestor(world):
    kb, tax = world
    add_instance(kb, "ed1", "EmergencyDoor")
    tax.unset_property("EmergencyDoor", "color")
    commit_edit(kb, tax, ["EmergencyDoor"])
    assert kb_property(kb, "ed1", "color") == (["brown"], C("class", "Door"))


def test_removed_class_loses_its_facts(world):
    kb, tax = world
    tax.remove_class("SlidingDoor")
    sync_classes(kb, tax, ["SlidingDoor"])
    assert not kb.ask(C("subclass_of", "SlidingDoor", Var("_")))
    assert domain_in_sync(kb, tax)


def test_domain_never_adds_world_facts(world):
    kb, tax = world
    before = kb.facts("world")
    sync_domain(kb, tax)
    assert kb.facts("world") == before == []
    assert not kb.ask(C("property", "printer", "typicalLocation", Var("_")))


def test_sync_domain_replaces_stale_facts(world):
    kb, tax = world
    kb.assert_(C("class_property", "Door", "color", "pink"))
    kb.assert_(C("subclass_of", "Ghost", "Door"))
    assert not domain_in_sync(kb, tax)
    assert ensure_domain(kb, tax) is True
    assert not kb.ask(C("subclass_of", "Ghost", Var("_")))
    assert len(kb.facts("domain")) == len(domain_facts(tax))
    assert ensure_domain(kb, tax) is False


def test_failed_save_undoes_the_kb_change(world, tmp_path):
    kb, tax = world
    from ontology.taxonomy import load_taxonomy
    on_disk = tax.path
    tax.set_property("Mug", "color", "black")
    tax.path = tmp_path / "no" / "such" / "domain.owl"
    with pytest.raises(OntologyError, match="cannot write"):
        commit_edit(kb, tax, ["Mug"])
    want = sorted(map(str, domain_facts(load_taxonomy(on_disk))))
    assert sorted(map(str, kb.facts("domain"))) == want


def test_domain_facts_survive_reopening_the_world(world):
    kb, tax = world
    from kb.store import WorldKB
    tax.set_property("Mug", "color", "red")
    commit_edit(kb, tax, ["Mug"])
    path = kb.path
    kb.close()
    again = WorldKB.open(path)
    try:
        assert again.query_one(C("property", "Mug", "color", Var("V"))) == {"V": "red"}
    finally:
        again.close()


def test_explain_unknown_name_is_an_error_with_the_class_hint(world):
    kb, tax = world
    with pytest.raises(OntologyError, match="unknown name 'emergency door'.*EmergencyDoor"):
        explain(kb, tax, "emergency door", "color")
