"""A newcomer's first hour (issue 19): the version, the bundled example's inputs in the
world, the plain-Prolog command, build on a missing world, Prolog's own wording, the
source of an inherited value."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
from importlib.metadata import version
from pathlib import Path

import pytest

from kb.store import WorldKB
from kb.terms import Var, term
from semmap.cli import main


@pytest.fixture(scope="module")
def office(tmp_path_factory):
    world = tmp_path_factory.mktemp("newcomer") / "world"
    assert main(["init", "-w", str(world), "--example", "office"]) == 0
    return world


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_version_is_the_installed_distributions(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"semmap {version('semmap')}"


def test_init_from_an_example_copies_its_inputs_into_the_world(office, capsys):
    ex = office / "examples"
    for name in ("tour.txt", "scene.yaml", "map.yaml", "map.pgm", "tags.yaml", "frames/dot.png",
                 "frames/dot_depth.png", "frames/bg1.png", "frames/bg2.png", "frames/bg3.png"):
        assert (ex / name).is_file(), name
    assert not list(ex.glob("*.py"))


def test_the_shipped_frames_tag_the_emergency_door_of_the_scene(tmp_path, office, capsys):
    world = tmp_path / "world"
    shutil.copytree(office, world)
    frames = world / "examples" / "frames"
    argv = ["tag", "-w", str(world), "--rgb", str(frames / "dot.png"), "--depth", str(frames / "dot_depth.png"),
            "--pose", "22.0,10.5,0.0", "--yes", "this is the emergency door"]
    for k in (1, 2, 3):
        argv[-2:-2] = ["--background", str(frames / f"bg{k}.png")]
    assert main(argv) == 0
    with WorldKB.open(world, readonly=True) as kb:
        got = kb.query_one(term("object", "emergencyDoor1", term("pose", Var("X"), Var("Y"), Var("T")), Var("_")))
    assert got is not None
    # scene.yaml puts emergencyDoor1 on the hall's east wall at (24.5, 10.5), facing west
    assert math.hypot(got["X"] - 24.45, got["Y"] - 10.5) < 0.15
    assert abs(abs(got["T"]) - math.pi) < math.radians(5)


def test_prolog_prints_the_swipl_command_that_answers_as_semmap_does(office, capsys):
    assert main(["prolog", "-w", str(office)]) == 0
    command = capsys.readouterr().out.strip().split()
    assert command[0] == "swipl" and all(Path(p).is_absolute() and Path(p).is_file() for p in command[1:])
    assert Path(command[1]).parent.name == "kb" and Path(command[1]).name == "world.pl"
    run = subprocess.run([command[0], "-g", "position(phdRoom, P), print(P), nl", "-t", "halt", *command[1:]],
                         capture_output=True, text=True, timeout=60, cwd="/")
    assert run.returncode == 0 and run.stdout.strip() == "pose(3.825,3.375,0.0)"


def test_prolog_says_when_the_snapshot_lacks_changes(tmp_path, capsys):
    world = tmp_path / "w"
    assert main(["init", "-w", str(world)]) == 0
    assert main(["assert", "-w", str(world), "area(kitchen)"]) == 0
    capsys.readouterr()
    assert main(["prolog", "-w", str(world)]) == 0
    assert f"run `semmap save -w {world}` first" in capsys.readouterr().err
    assert main(["save", "-w", str(world)]) == 0
    assert "plain Prolog: swipl " in capsys.readouterr().out
    assert main(["prolog", "-w", str(world)]) == 0
    assert capsys.readouterr().err == ""


def test_build_on_a_missing_world_creates_it_and_says_so(tmp_path, office, capsys):
    world = tmp_path / "other"
    ex = office / "examples"
    assert main(["build", "-w", str(world), str(ex / "map.yaml"), str(ex / "tags.yaml")]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"created world {world}") and "built" in out
    assert (world / "domain.owl").is_file()
    assert main(["query", "-w", str(world), "isa(door1, 'Door')"]) == 0


def test_a_failed_build_on_a_missing_world_leaves_no_folder(tmp_path, office, capsys):
    world = tmp_path / "other"
    bad = tmp_path / "tags.yaml"
    bad.write_text("areas: [{name: a, x: 1000, y: 1000}]\nobjects: []\n")
    assert main(["build", "-w", str(world), str(office / "examples" / "map.yaml"), str(bad)]) == 2
    assert not world.exists()


def test_prolog_errors_are_worded_as_swipl_words_them(office, capsys):
    before = _files(office)
    assert main(["query", "-w", str(office), "nosuch(X)"]) == 2
    err = capsys.readouterr().err
    assert "Unknown procedure: nosuch/1" in err  # the words around it are the KB's
    assert "kbapi" not in err and "world_" not in err
    assert _files(office) == before


def test_props_says_own_only_for_the_instances_own_values_as_json_does(office, capsys):
    assert main(["ontology", "-w", str(office), "props", "door1", "--json"]) == 0
    sources = {r["key"]: r["source"] for r in json.loads(capsys.readouterr().out)}
    assert main(["ontology", "-w", str(office), "props", "door1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == len(sources)
    for line in lines:
        key, label = line.split(" = ")[0], line.rsplit("(", 1)[1].rstrip(")")
        assert label == ("own" if sources[key] == "door1" else f"from {sources[key]}"), line
    assert "isPassage = true  (from Door)" in lines
