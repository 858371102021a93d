"""The packaged domain.owl: size, coverage of both papers' environments and of HuRIC, freshness."""

import json

import pytest
import rdflib

from ontology.domain_source import build_domain
from ontology.taxonomy import DEFAULT_DOMAIN, load_taxonomy
from tests.ontology.conftest import DATA

PAPER_CLASSES = ["Room", "Office", "PhdRoom", "Laboratory", "MeetingRoom", "Corridor", "PrinterArea", "ElevatorArea",
                 "Kitchen", "Bathroom", "Bedroom", "LivingRoom", "DiningRoom", "Door", "EmergencyDoor", "Window",
                 "Printer", "Fridge", "Mug", "Book", "Bottle", "RemoteControl"]


def test_packaged_taxonomy_has_at_least_80_classes_and_the_papers_ones():
    tax = load_taxonomy()
    assert len(tax) >= 80
    assert [c for c in PAPER_CLASSES if not tax.is_class(c)] == []


def test_packaged_file_parses_with_rdflib_as_rdf_xml():
    g = rdflib.Graph().parse(DEFAULT_DOMAIN, format="xml")
    classes = set(g.subjects(rdflib.RDF.type, rdflib.OWL.Class))
    assert len(classes) >= 80


def test_packaged_file_is_what_domain_source_builds():
    built = rdflib.Graph().parse(data=build_domain().to_bytes("ntriples"), format="nt")
    packaged = rdflib.Graph().parse(DEFAULT_DOMAIN, format="xml")
    from rdflib.compare import isomorphic
    assert isomorphic(built, packaged), "regenerate with: python -m ontology.domain_source"


@pytest.mark.parametrize("cls,key,value", [
    ("Printer", "typicalLocation", ("Office", "PrinterArea")),
    ("Fridge", "typicalLocation", ("Kitchen",)),
    ("EmergencyDoor", "canBeOpened", True),
    ("EmergencyDoor", "isPassage", True),
    ("Window", "isPassage", False),
    ("Mug", "graspable", True),
    ("Sofa", "movable", False),
])
def test_typical_values_of_the_papers_examples(cls, key, value):
    assert load_taxonomy().property(cls, key) == value


def test_every_object_class_has_a_size_for_segmentation():
    tax = load_taxonomy()
    leaves = [c for c in tax.descendants("PhysicalObject") if not tax.children(c)]
    no_size = [c for c in leaves if tax.class_size(c) is None]
    assert len(no_size) <= len(leaves) // 5, no_size


def test_typical_locations_are_places():
    tax = load_taxonomy()
    for c in tax.classes():
        for loc in tax.own_properties(c).get("typicalLocation", ()):
            assert tax.is_subclass(loc, "Place"), (c, loc)


_NOT_NOUNS = {"you", "me", "it", "them", "this", "that", "here", "there", "one", "some", "us", "he", "they",
              "which", "right", "left", "out", "down", "over", "around", "'s", "is", "a", "to", "the", "on", "off",
              "forward", "back", "backward", "slowly", "quickly", "carefully", "closely", "fully", "fast", "hot",
              "ready", "empty", "bit", "daniele", "john", "60", "90", "180", "status", "messages", "message"}


def test_most_object_and_place_heads_of_huric_resolve_to_a_class():
    path = DATA / "huric" / "huric_en.jsonl"
    if not path.exists():
        pytest.skip(f"HuRIC data not found at {path}")
    roles = {"Theme", "Goal", "Location", "Ground", "Sought_entity", "Containing_object", "Source", "Item",
             "Category", "Device", "Area"}
    tax = load_taxonomy()
    heads = []
    for line in path.read_text(encoding="utf-8").splitlines():
        for frame in json.loads(line)["frames"]:
            for role, head in frame.get("heads", {}).items():
                if role in roles and head and head.lower() not in _NOT_NOUNS:
                    heads.append(head.lower())
    found = sum(1 for h in heads if tax.resolve_class(h))
    assert len(heads) > 500
    assert found / len(heads) >= 0.9, sorted({h for h in heads if not tax.resolve_class(h)})
