"""`semmap places build` and `semmap places route` on a small generated world."""

from __future__ import annotations

import json

import pytest

from semmap.cli import main


@pytest.fixture(scope="module")
def built_world(tmp_path_factory, plan_files):
    root = tmp_path_factory.mktemp("cli")
    world = root / "w"
    assert main(["init", "-w", str(world)]) == 0
    png, gt = plan_files
    rc = main(["places", "-w", str(world), "build", str(root / "traj"), "--generate", "--map", str(png), "--rooms", str(gt),
               "--categories", "corridor,office,kitchen", "--size", "160x120", "--step", "0.25", "--words", "30", "--method", "kmeans", "--t-lstm", "0.2"])
    assert rc == 0
    return world


def test_build_writes_model_graph_picture_and_facts(built_world, capsys):
    for name in ("places_model.npz", "places_graph.npz", "places.png"):
        assert (built_world / name).is_file()
    assert main(["query", "-w", str(built_world), "place(P, corridor)", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)[0]["P"].startswith("corridor")


def test_route_prints_the_places_through_the_corridor(built_world, capsys):
    main(["query", "-w", str(built_world), "place(P, L)", "--json"])
    places = [a["P"] for a in json.loads(capsys.readouterr().out)]
    others = [p for p in places if not p.startswith("corridor")]
    assert main(["places", "-w", str(built_world), "route", others[0], others[-1], "--json"]) == 0
    route = json.loads(capsys.readouterr().out)
    assert route["places"][0] == others[0] and route["places"][-1] == others[-1]
    assert any(p.startswith("corridor") for p in route["places"][1:-1])


def test_route_to_an_unknown_place_exits_2(built_world, capsys):
    assert main(["places", "-w", str(built_world), "route", "corridor1", "attic9"]) == 2
    assert "unknown place 'attic9'" in capsys.readouterr().err


def test_build_of_a_missing_trajectory_exits_2_and_leaves_the_world(built_world, tmp_path, capsys):
    before = {p.name: p.stat().st_mtime_ns for p in built_world.iterdir()}
    assert main(["places", "-w", str(built_world), "build", str(tmp_path / "none")]) == 2
    assert "no such trajectory file" in capsys.readouterr().err
    assert {p.name: p.stat().st_mtime_ns for p in built_world.iterdir()} == before
