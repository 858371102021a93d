"""`semmap ontology`, `semmap sparql`, `semmap export` end to end (in-process, on worlds in tmp_path)."""

import json
from pathlib import Path

import owlready2
import pytest

from semmap.cli import main


@pytest.fixture
def wpath(tmp_path, capsys):
    path = tmp_path / "w"
    assert main(["init", "-w", str(path)]) == 0
    capsys.readouterr()
    return path


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def snapshot(path: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(path.iterdir())}


def add_door(capsys, wpath, name="door1", props="[color-green]"):
    assert run(capsys, "assert", "-w", str(wpath), f"object({name}, pose(1.0,2.0,0.0), {props})")[0] == 0
    assert run(capsys, "assert", "-w", str(wpath), f"instance_of({name}, 'EmergencyDoor')")[0] == 0


def test_init_gives_the_world_its_domain_owl_and_facts(capsys, wpath):
    assert (wpath / "domain.owl").exists()
    code, out, _ = run(capsys, "query", "-w", str(wpath), "property('EmergencyDoor', canBeOpened, V)")
    assert code == 0 and "V = true" in out


def test_why_names_the_class_a_value_comes_from(capsys, wpath):
    add_door(capsys, wpath)
    code, out, _ = run(capsys, "ontology", "-w", str(wpath), "why", "door1", "canBeOpened")
    assert code == 0
    assert out.strip() == "door1.canBeOpened = true: inherited from class Opening (2 is-a steps up)"


def test_why_says_the_instance_value_overrides_the_domain(capsys, wpath):
    add_door(capsys, wpath)
    code, out, _ = run(capsys, "ontology", "-w", str(wpath), "why", "door1", "color", "--json")
    doc = json.loads(out)
    assert code == 0
    assert (doc["value"], doc["kind"], doc["source"]) == ("green", "instance", "door1")
    assert (doc["domain"]["value"], doc["domain"]["source"]) == ("red", "EmergencyDoor")


def test_why_without_a_value_exits_1(capsys, wpath):
    add_door(capsys, wpath)
    code, out, _ = run(capsys, "ontology", "-w", str(wpath), "why", "door1", "weight")
    assert code == 1 and "no value for weight" in out


def test_set_is_saved_and_seen_by_the_kb_at_once(capsys, wpath):
    add_door(capsys, wpath)
    assert run(capsys, "ontology", "-w", str(wpath), "set", "Door", "canBeOpened", "false")[0] == 0
    code, out, _ = run(capsys, "query", "-w", str(wpath), "property(door1, canBeOpened, V)")
    assert "V = false" in out
    world = owlready2.World()
    onto = world.get_ontology((wpath / "domain.owl").as_uri()).load()
    assert onto.canBeOpened[onto.Door] == [False]


def test_edits_by_cli_keep_the_kb_in_step(capsys, wpath):
    w = str(wpath)
    assert run(capsys, "ontology", "-w", w, "add-class", "SecurityDoor", "--parent", "EmergencyDoor", "--alt", "armoured door")[0] == 0
    assert run(capsys, "ontology", "-w", w, "move", "SecurityDoor", "--parent", "Door")[0] == 0
    assert run(capsys, "ontology", "-w", w, "set", "SecurityDoor", "size", "1.0x0.1x2.2")[0] == 0
    code, out, _ = run(capsys, "query", "-w", w, "property('SecurityDoor', size, S)", "--json")
    assert json.loads(out) == [{"S": {"size": [1.0, 0.1, 2.2]}}]
    assert run(capsys, "ontology", "-w", w, "unset", "SecurityDoor", "size")[0] == 0
    assert run(capsys, "ontology", "-w", w, "remove", "SecurityDoor")[0] == 0
    code, out, _ = run(capsys, "query", "-w", w, "subclass_of('SecurityDoor', X)")
    assert code == 1


@pytest.mark.parametrize("argv,message", [
    (["add-class", "Door", "--parent", "Thing"], "already exists"),
    (["add-class", "Kiosk", "--parent", "Shop"], "unknown class 'Shop'"),
    (["remove", "Door"], "has subclasses"),
    (["move", "Opening", "--parent", "EmergencyDoor"], "cycle"),
    (["set", "Door", "size", "big"], "size"),
    (["set", "Door", "canBeOpened", "maybe"], "true or false"),
    (["set", "Door", "typicalLocation", "Attic"], "unknown class 'Attic'"),
    (["set", "Door", "weight", "3"], "unknown property key"),
    (["unset", "Door", "typicalLocation"], "no own value"),
])
def test_bad_edit_exits_2_with_one_line_and_leaves_the_world_as_it_was(capsys, wpath, argv, message):
    before = snapshot(wpath)
    code, out, err = run(capsys, "ontology", "-w", str(wpath), *argv)
    assert code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert snapshot(wpath) == before


def test_world_option_may_follow_the_action(capsys, wpath):
    code, out, err = run(capsys, "ontology", "show", "PhdRoom", "-w", str(wpath), "--json")
    assert err == ""
    assert code == 0 and json.loads(out)["ancestors"] == ["Office", "Room", "Place"]


def test_classes_json_lists_every_class(capsys, wpath):
    code, out, _ = run(capsys, "ontology", "-w", str(wpath), "classes", "--json")
    doc = json.loads(out)
    assert code == 0 and len(doc) >= 80
    assert {"name": "EmergencyDoor", "label": "emergency door", "parents": ["Door"]} in doc


def test_classes_tree_under_a_class(capsys, wpath):
    code, out, _ = run(capsys, "ontology", "-w", str(wpath), "classes", "--under", "Door")
    assert out.splitlines() == ["Door", "  EmergencyDoor", "  SlidingDoor"]


def test_props_of_an_instance_lists_own_then_inherited(capsys, wpath):
    add_door(capsys, wpath)
    code, out, _ = run(capsys, "ontology", "-w", str(wpath), "props", "door1")
    lines = out.splitlines()
    assert lines[0] == "color = green  (own)"
    assert "isPassage = true  (from Door)" in lines


def test_resolve_turns_a_phrase_into_a_class(capsys, wpath):
    assert run(capsys, "ontology", "-w", str(wpath), "resolve", "the emergency doors")[1].strip() == "EmergencyDoor"


def test_sparql_select_prints_a_table_and_exit_1_on_no_rows(capsys, wpath):
    add_door(capsys, wpath)
    code, out, _ = run(capsys, "sparql", "-w", str(wpath), "SELECT ?d WHERE { ?d a/rdfs:subClassOf* sm:Door }")
    assert code == 0 and out.splitlines() == ["d", "w:door1"]
    code, out, _ = run(capsys, "sparql", "-w", str(wpath), "SELECT ?d WHERE { ?d a sm:Fridge }", "--json")
    assert code == 1 and json.loads(out) == []


def test_bad_sparql_exits_2(capsys, wpath):
    code, _, err = run(capsys, "sparql", "-w", str(wpath), "SELECT WHERE")
    assert code == 2 and err.startswith("semmap: error: bad SPARQL query")


def test_export_guesses_the_format_from_the_suffix(capsys, wpath, tmp_path):
    add_door(capsys, wpath)
    out_file = tmp_path / "map.ttl"
    code, out, _ = run(capsys, "export", "-w", str(wpath), str(out_file))
    assert code == 0 and out_file.read_text().count("EmergencyDoor") >= 2


def test_check_without_java_exits_2_saying_so(capsys, wpath, monkeypatch):
    monkeypatch.setattr(owlready2, "JAVA_EXE", "/nonexistent/java")
    code, _, err = run(capsys, "ontology", "-w", str(wpath), "check")
    assert code == 2 and "needs Java" in err and "Traceback" not in err


def test_sync_loads_a_domain_owl_edited_outside_semmap(capsys, wpath):
    from ontology.taxonomy import load_taxonomy
    tax = load_taxonomy(wpath / "domain.owl")
    tax.set_property("Mug", "color", "orange")
    tax.save()  # as Protege would: the file changes, the KB does not know
    code, out, _ = run(capsys, "ontology", "-w", str(wpath), "sync")
    assert code == 0 and out.startswith("replaced the domain facts")
    code, out, _ = run(capsys, "query", "-w", str(wpath), "property('Mug', color, C)")
    assert "C = orange" in out


def test_sparql_over_the_built_office_example_returns_its_areas_and_objects(capsys, tmp_path):
    import yaml
    from tests.ontology.conftest import EXAMPLES
    w = tmp_path / "office"
    assert main(["init", "-w", str(w), "--example", "office"]) == 0
    capsys.readouterr()
    tags = yaml.safe_load((EXAMPLES / "office" / "tags.yaml").read_text())
    code, out, _ = run(capsys, "sparql", "-w", str(w), "SELECT ?a WHERE { ?a a/rdfs:subClassOf* sm:Place }", "--json")
    assert code == 0 and sorted(r["a"] for r in json.loads(out)) == sorted(f"w:{a['name']}" for a in tags["areas"])
    code, out, _ = run(capsys, "sparql", "-w", str(w), "SELECT ?o WHERE { ?o sm:x ?x }", "--json")
    assert sorted(r["o"] for r in json.loads(out)) == sorted(f"w:{o['name']}" for o in tags["objects"])


def test_missing_world_is_a_one_line_error(capsys, tmp_path):
    code, _, err = run(capsys, "ontology", "-w", str(tmp_path / "nowhere"), "classes")
    assert code == 2 and "no world at" in err
