import json
import shutil

import cv2
import numpy as np
import yaml

from kb.store import WorldKB
from kb.terms import Var, term
from mapping.occupancy import load_map
from semmap.cli import main
from semmap.cli_mapping import init_example

from ._maps import EXAMPLES


def _new_world(tmp_path):
    w = tmp_path / "world"
    WorldKB.open(w, create=True).close()
    return w


def _snapshot(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file() and p.name != ".lock"}


def test_build_writes_the_artefacts_and_the_facts(tmp_path, capsys):
    w = _new_world(tmp_path)
    ex = EXAMPLES / "office"
    assert main(["build", "-w", str(w), str(ex / "map.yaml"), str(ex / "tags.yaml")]) == 0
    for name in ("map.yaml", "map.pgm", "tags.yaml", "cellmap.json", "topology.graphml",
                 "rooms.png", "rooms.json"):
        assert (w / name).is_file(), name
    assert "6 areas, 20 objects" in capsys.readouterr().out
    with WorldKB.open(w, readonly=True) as kb:
        assert kb.query_text("position(phdRoom, P)")
        assert len(kb.query(term("area", Var("A")))) == 6


def test_rooms_png_is_16_bit_with_the_map_size_and_area_indices(tmp_path):
    w = _new_world(tmp_path)
    ex = EXAMPLES / "office"
    main(["build", "-w", str(w), str(ex / "map.yaml"), str(ex / "tags.yaml")])
    img = cv2.imread(str(w / "rooms.png"), cv2.IMREAD_UNCHANGED)
    m = load_map(w / "map.yaml")
    assert img.dtype == np.uint16 and img.shape == (m.height, m.width)
    names = json.loads((w / "rooms.json").read_text())
    r, c = m.world_to_pixel(3.0, 2.5)          # the phd room's tag, row 0 = top as in the map
    assert names[str(int(img[r, c]))] == "phdRoom"
    assert int(img[m.world_to_pixel(0.1, 0.1)]) == 0


def test_bad_tags_exit_2_and_leave_the_world_as_it_was(tmp_path, capsys):
    w = _new_world(tmp_path)
    ex = EXAMPLES / "office"
    main(["build", "-w", str(w), str(ex / "map.yaml"), str(ex / "tags.yaml")])
    before = _snapshot(w)
    doc = yaml.safe_load((ex / "tags.yaml").read_text())
    doc["areas"][0]["x"] = 0.5                  # in the outer wall
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(doc))
    capsys.readouterr()
    assert main(["build", "-w", str(w), str(ex / "map.yaml"), str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert "areas[0] (phdRoom)" in err and "wall" in err and "\n" not in err
    assert _snapshot(w) == before


def test_rebuilding_gives_the_same_world(tmp_path):
    w = _new_world(tmp_path)
    ex = EXAMPLES / "home"
    args = ["build", "-w", str(w), str(ex / "map.yaml"), str(ex / "tags.yaml")]
    main(args)
    facts = lambda: (w / "world.pl").read_text().rsplit("% semmap-end", 1)[0]  # noqa: E731 (the trailer's journal number moves on)
    first = facts()
    main(args)
    assert facts() == first


def test_render_writes_readable_pngs_and_a_route(tmp_path, capsys):
    w = tmp_path / "world"
    init_example(w, "office")
    out = tmp_path / "pics"
    assert main(["render", "-w", str(w), "--out", str(out), "--route", "phdRoom", "coffeeMachine1"]) == 0
    text = capsys.readouterr().out
    assert "cross_door(door1)" in text
    for name in ("areas.png", "cells.png", "topology.png", "overview.png", "route.png"):
        img = cv2.imread(str(out / name))
        assert img is not None and img.shape[0] > 500, name


def test_render_of_an_unbuilt_world_says_to_build(tmp_path, capsys):
    w = _new_world(tmp_path)
    assert main(["render", "-w", str(w)]) == 2
    assert "semmap build" in capsys.readouterr().err


def test_init_example_gives_a_built_world_with_its_scene(tmp_path):
    w = tmp_path / "home"
    init_example(w, "home")
    assert (w / "scene.yaml").is_file()
    with WorldKB.open(w, readonly=True) as kb:
        assert kb.query_one(term("in_area", "sofa1", Var("A")))["A"] == "livingRoom"
        assert len(kb.query(term("object", Var("O"), Var("P"), Var("Q")))) == 40
        assert not kb.ask(term("object", "fireplace1", Var("P"), Var("Q")))  # the tour tags it


def test_build_json_reports_areas_and_warnings_and_stderr_names_them(tmp_path, capsys):
    from mapping.occupancy import save_map
    from ._maps import two_rooms
    w = _new_world(tmp_path)
    save_map(two_rooms(), tmp_path / "m.yaml")
    doc = {"areas": [{"name": "a", "x": 1.0, "y": 1.0}, {"name": "b", "x": 4.0, "y": 4.0},
                     {"name": "east", "x": 8.0, "y": 2.5}],
           "objects": [{"name": "door1", "type": "Door", "x": 5.0, "y": 2.5, "theta": 1.5708,
                        "size": [0.9, 0.2, 2.0]}]}
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(doc))
    assert main(["build", "-w", str(w), str(tmp_path / "m.yaml"), str(tmp_path / "t.yaml"), "--json"]) == 0
    out, err = capsys.readouterr()
    report = json.loads(out)
    assert [a["name"] for a in report["areas"]] == ["a", "b", "east"]
    assert all(a["m2"] > 5.0 for a in report["areas"])
    kinds = {w["kind"]: w["names"] for w in report["warnings"]}
    assert kinds["shared"] == ["a", "b"] and kinds["door"] == ["door1"]
    assert "warning: areas 'a', 'b' stand in one region" in err
    assert "warning: door 'door1' closes nothing" in err
    # the summary line (without --json) counts areas that hold space, and the warnings
    assert main(["build", "-w", str(w), str(tmp_path / "m.yaml"), str(tmp_path / "t.yaml")]) == 0
    assert "3 areas, 1 objects" in capsys.readouterr().out


def test_build_warns_of_an_unknown_map_field_and_builds(tmp_path, capsys):
    w = _new_world(tmp_path)
    ex = EXAMPLES / "office"
    for name in ("map.pgm", "tags.yaml"):
        shutil.copyfile(ex / name, tmp_path / name)
    doc = yaml.safe_load((ex / "map.yaml").read_text())
    doc["map_frame"] = "map"
    (tmp_path / "map.yaml").write_text(yaml.safe_dump(doc))
    assert main(["build", "-w", str(w), str(tmp_path / "map.yaml"), str(tmp_path / "tags.yaml")]) == 0
    assert "unknown field 'map_frame' ignored" in capsys.readouterr().err
