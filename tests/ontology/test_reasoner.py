"""The HermiT consistency check (needs Java; skipped with that reason where there is none)."""

import owlready2
import pytest

from ontology.errors import OntologyError
from ontology.reasoner import check_consistency, java_executable
from ontology.taxonomy import load_taxonomy

needs_java = pytest.mark.skipif(java_executable() is None, reason="HermiT needs Java, and no java is on PATH")


@needs_java
def test_packaged_taxonomy_is_consistent_with_no_unsatisfiable_class():
    result = check_consistency(load_taxonomy())
    assert result.ok, result


@needs_java
def test_class_under_two_disjoint_top_classes_is_reported_unsatisfiable():
    tax = load_taxonomy()
    tax.add_class("Kiosk", ["Room", "Furniture"])
    before = tax.to_bytes("ntriples")
    result = check_consistency(tax)
    assert result.consistent and result.unsatisfiable == ("Kiosk",)
    assert tax.to_bytes("ntriples") == before  # the reasoner ran on a copy


def test_missing_java_is_a_one_line_error_saying_so(monkeypatch):
    monkeypatch.setattr(owlready2, "JAVA_EXE", "/nonexistent/java")
    with pytest.raises(OntologyError, match="needs Java"):
        check_consistency(load_taxonomy())
