"""Start-up of the CLI: building the parser, and the KB commands, load no heavy library.

`semmap query` runs in researchers' shell loops: what it does not need (OpenCV, SciPy,
scikit-learn, owlready2, rdflib, networkx, the mapping and perception parts) must not
be imported.  The parts' command modules therefore write out the few enum values
their options show; the tests at the end keep those equal to the real ones.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from kb.store import WorldKB
from kb.terms import term

ROOT = Path(__file__).resolve().parents[2]

HEAVY = ("cv2", "scipy", "sklearn", "owlready2", "rdflib", "networkx", "mapping", "perception")
"""Top-level packages the parser and the KB commands must not load."""

LANGUAGE = ("lark", "grammars")
"""Loaded by plain-language lines only, never by a Prolog goal."""


def loaded_after(code: str) -> set[str]:
    """The top-level packages in ``sys.modules`` after running ``code`` in a fresh Python."""
    script = code + "\nimport sys\nprint(sorted(m for m in sys.modules))\n"
    out = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return {name.split(".")[0] for name in ast.literal_eval(out.stdout.strip().splitlines()[-1])}


def run_cli(*argv: str, stdin: str = "") -> str:
    """Code that runs ``semmap ARGV`` (with ``stdin`` as its input) and checks it succeeded."""
    return (f"import io, sys\nfrom semmap.cli import main\nsys.stdin = io.StringIO({stdin!r})\n"
            f"assert main({list(argv)!r}) == 0")


def test_building_the_parser_loads_no_heavy_library():
    loaded = loaded_after("from semmap.cli import build_parser\nbuild_parser()")
    assert loaded.isdisjoint(HEAVY + LANGUAGE), sorted(loaded & set(HEAVY + LANGUAGE))


@pytest.mark.parametrize("argv", [
    ("query", "position(phdRoom, P)"),
    ("query", "--json", "property(door1, color, V)"),
    ("assert", "area(kitchen)"),
    ("retract", "--all", "label(phdRoom, _)"),
    ("save",),
])
def test_kb_commands_load_no_heavy_library(office, argv):
    command, *rest = argv
    loaded = loaded_after(run_cli(command, "-w", str(office), *rest))
    assert loaded.isdisjoint(HEAVY + LANGUAGE), sorted(loaded & set(HEAVY + LANGUAGE))


def test_repl_goals_load_neither_the_map_nor_the_grammars(office):
    with WorldKB.open(office) as kb:  # a world a robot session has run in
        kb.assert_(term("home_pose", term("pose", 1.0, 2.0, 0.0)))
        kb.assert_(term("robot_pose", term("pose", 1.0, 2.0, 0.0)))
    loaded = loaded_after(run_cli("repl", "-w", str(office), stdin="?- position(phdRoom, P).\n"))
    assert loaded.isdisjoint(HEAVY + LANGUAGE), sorted(loaded & set(HEAVY + LANGUAGE))


def test_repl_in_a_world_no_robot_has_run_in_records_its_poses_at_once(office):
    out = subprocess.run([sys.executable, "-m", "semmap.cli", "repl", "-w", str(office)], input="?- home_pose(P).\n",
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("P = pose("), out.stdout


def test_the_empty_init_loads_no_map_library(tmp_path):
    # it needs the ontology (the world's copy of the taxonomy), not the map
    loaded = loaded_after(run_cli("init", "-w", str(tmp_path / "w")))
    assert loaded.isdisjoint({"cv2", "scipy", "sklearn", "networkx", "mapping", "perception"} | set(LANGUAGE))


# -- the values written out in the command modules, against what they mirror

def test_parse_context_choices_are_the_grammar_contexts():
    from grammars.parser import Context
    from semmap.cli_language import CONTEXTS

    assert CONTEXTS == tuple(c.value for c in Context)


def test_ontology_set_keys_are_the_property_keys():
    from ontology.vocabulary import PropertyKey
    from semmap.cli_ontology import PROPERTY_KEYS

    assert PROPERTY_KEYS == tuple(k.value for k in PropertyKey)


def test_export_format_choices_are_the_rdf_formats():
    from ontology.semweb import FORMATS
    from semmap.cli_ontology import EXPORT_FORMATS

    assert EXPORT_FORMATS == tuple(sorted(FORMATS))


def test_places_method_choices_are_the_vocabulary_methods_neural_gas_first():
    from perception.places import VocabularyMethod
    from semmap.cli_places import METHODS

    assert METHODS == tuple(m.value for m in VocabularyMethod)
    assert METHODS[0] == VocabularyMethod.NEURAL_GAS.value


def test_places_build_defaults_are_the_place_graph_defaults():
    import dataclasses

    from mapping.placegraph import PlaceGraphParams
    from semmap.cli_places import GRAPH_DEFAULTS

    fields = {f.name: f.default for f in dataclasses.fields(PlaceGraphParams)}
    assert GRAPH_DEFAULTS == {name: fields[name] for name in GRAPH_DEFAULTS}


def test_tag_camera_height_default_is_the_camera_mount_height():
    from perception.camera import CameraMount
    from semmap.cli_tag import CAMERA_HEIGHT

    assert CAMERA_HEIGHT == CameraMount().z
