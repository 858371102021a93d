"""SPARQL and RDF export over the taxonomy plus a world's facts."""

import pytest
import rdflib
import yaml

from kb.terms import Compound, pair
from ontology.errors import OntologyError
from ontology.semweb import SM, export_graph, format_term, run_sparql, world_graph
from tests.ontology.conftest import EXAMPLES


def C(f, *a):
    return Compound(f, a)


def load_example(kb, tax, name):
    """Assert an example's area and object tags as world facts (what `semmap build` also does)."""
    tags = yaml.safe_load((EXAMPLES / name / "tags.yaml").read_text())
    with kb.transaction():
        for a in tags["areas"]:
            kb.assert_(C("area", a["name"]))
            label = a.get("label", a["name"])
            kb.assert_(C("label", a["name"], label))
            cls = tax.resolve_class(label)
            if cls:
                kb.assert_(C("instance_of", a["name"], cls))
        for o in tags["objects"]:
            props = [pair("size", C("size", *map(float, o["size"])))] if "size" in o else []
            props += [pair(k, v) for k, v in (o.get("properties") or {}).items()]
            kb.assert_(C("object", o["name"], C("pose", float(o["x"]), float(o["y"]), float(o.get("theta", 0.0))), props))
            kb.assert_(C("instance_of", o["name"], o["type"]))
    return tags


@pytest.fixture
def office(world):
    kb, tax = world
    tags = load_example(kb, tax, "office")
    return kb, tax, tags


def names(result, var):
    return sorted(str(row[var]).rsplit("#", 1)[1] for row in result["rows"])


def test_sparql_over_the_office_world_returns_its_rooms(office):
    kb, tax, tags = office
    g = world_graph(tax, kb)
    res = run_sparql(g, "SELECT ?r WHERE { ?r a/rdfs:subClassOf* sm:Room }")
    rooms = [a["name"] for a in tags["areas"] if tax.is_subclass(tax.resolve_class(a.get("label", a["name"])), "Room")]
    assert names(res, "r") == sorted(rooms)
    assert "phdRoom" in rooms and "corridor" not in rooms


def test_sparql_over_the_office_world_returns_its_objects_with_poses(office):
    kb, tax, tags = office
    g = world_graph(tax, kb)
    res = run_sparql(g, "SELECT ?o ?x WHERE { ?o sm:x ?x }")
    assert names(res, "o") == sorted(o["name"] for o in tags["objects"])
    desks = run_sparql(g, "SELECT ?o WHERE { ?o a sm:Desk ; sm:color 'white' }")
    assert names(desks, "o") == sorted(o["name"] for o in tags["objects"]
                                      if o["type"] == "Desk" and (o.get("properties") or {}).get("color") == "white")


def test_sparql_sees_the_taxonomy_values(office):
    kb, tax, _ = office
    g = world_graph(tax, kb)
    res = run_sparql(g, "SELECT ?loc WHERE { sm:Printer sm:typicalLocation ?loc }")
    assert names(res, "loc") == ["Office", "PrinterArea"]


def test_ask_query_answers_a_boolean(office):
    kb, tax, _ = office
    g = world_graph(tax, kb)
    assert run_sparql(g, "ASK { ?d a sm:Door }") == {"type": "ask", "answer": True}


def test_bad_sparql_is_one_error_naming_the_query(office):
    kb, tax, _ = office
    with pytest.raises(OntologyError, match="bad SPARQL query"):
        run_sparql(world_graph(tax, kb), "SELEC ?x WHERE {")


def test_sparql_update_is_refused(office):
    kb, tax, _ = office
    g = world_graph(tax, kb)
    n = len(g)
    with pytest.raises(OntologyError):
        run_sparql(g, "INSERT DATA { sm:a sm:b sm:c }")
    assert len(g) == n


def test_names_that_are_not_iri_safe_are_encoded(world):
    kb, tax = world
    kb.assert_(C("object", "x), halt, (true", C("pose", 0.0, 0.0, 0.0), []))
    kb.assert_(C("instance_of", "x), halt, (true", "Mug"))
    g = world_graph(tax, kb)
    res = run_sparql(g, "SELECT ?o WHERE { ?o a sm:Mug }")
    assert [str(r["o"]).endswith("x%29%2C%20halt%2C%20%28true") for r in res["rows"]] == [True]


@pytest.mark.parametrize("fmt,parser", [("ttl", "turtle"), ("xml", "xml"), ("nt", "nt")])
def test_export_writes_a_file_standard_tools_read_back(office, tmp_path, fmt, parser):
    kb, tax, _ = office
    g = world_graph(tax, kb)
    out = tmp_path / f"map.{fmt}"
    n = export_graph(g, fmt, out)
    back = rdflib.Graph().parse(out, format=parser)
    assert len(back) == n == len(g)
    assert (None, rdflib.RDF.type, SM.PhdRoom) in back


def test_export_unknown_format_is_an_error(office, tmp_path):
    kb, tax, _ = office
    with pytest.raises(OntologyError, match="unknown export format 'json'"):
        export_graph(world_graph(tax, kb), "json", tmp_path / "x.json")


def test_format_term_uses_prefixes(office):
    kb, tax, _ = office
    g = world_graph(tax, kb)
    assert format_term(g, SM.Office) == "sm:Office"
