"""`semmap places build` and `semmap places route` on a small generated world."""

from __future__ import annotations

import json
import math

import pytest

from kb.terms import Var, term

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


def test_go_to_the_corridor_grounds_through_the_place_facts(built_world):
    from grammars.parser import parse
    from kb.grounding import ground
    from kb.store import WorldKB

    kb = WorldKB.open(built_world)
    try:
        g = ground(kb, parse("go to the corridor")[0])
        assert g.grounded and g.referents[0].symbol == "corridor1"
        first = kb.query(term("place_vertex", "corridor1", Var("_I"), Var("P")))[0]["P"]
        assert g.referents[0].pose == first
    finally:
        kb.close()


@pytest.fixture(scope="module")
def office_world(tmp_path_factory):
    root = tmp_path_factory.mktemp("office")
    world = root / "w"
    assert main(["init", "-w", str(world), "--example", "office"]) == 0
    rc = main(["places", "-w", str(world), "build", str(root / "traj"), "--generate",
               "--size", "160x120", "--step", "0.3", "--words", "60", "--method", "kmeans", "--window", "5"])
    assert rc == 0
    return world


def test_generate_on_the_office_example_names_places_by_their_areas_classes(office_world, capsys):
    assert main(["query", "-w", str(office_world), "place(P, L)", "--json"]) == 0
    labels = {a["L"] for a in json.loads(capsys.readouterr().out)}
    # phdRoom and professorOffice are Offices in the ontology: their places are offices.
    assert {"corridor", "office", "laboratory"} <= labels and "phdRoom" not in labels


def test_route_from_office1_to_the_laboratory_goes_through_the_corridor(office_world, capsys):
    assert main(["places", "-w", str(office_world), "route", "office1", "laboratory", "--json"]) == 0
    route = json.loads(capsys.readouterr().out)
    assert route["places"][0] == "office1" and route["places"][-1].startswith("laboratory")
    assert route["places"][1].startswith("corridor")


def test_office_places_lie_in_the_world_areas(office_world, capsys):
    assert main(["query", "-w", str(office_world), "place(P, laboratory), in_area(P, A)", "--json"]) == 0
    assert {a["A"] for a in json.loads(capsys.readouterr().out)} == {"laboratory"}


def test_go_to_the_office_grounds_to_an_office_place_in_the_office_world(office_world):
    from grammars.parser import parse
    from kb.grounding import ground
    from kb.store import WorldKB

    kb = WorldKB.open(office_world)
    try:
        g = ground(kb, parse("go to the office 1")[0])
        assert g.grounded and g.referents[0].symbol == "office1"
        assert g.goal == term("position", "office1", Var("Pose"))
        # "the laboratory" is the world's own area: world names win over place categories.
        assert ground(kb, parse("go to the laboratory")[0]).referents[0].symbol == "laboratory"
    finally:
        kb.close()


def test_negative_burst_travel_exits_2_naming_it(built_world, tmp_path, capsys):
    before = {p.name: p.stat().st_mtime_ns for p in built_world.iterdir()}
    assert main(["places", "-w", str(built_world), "build", str(tmp_path / "t"), "--burst-travel", "-1"]) == 2
    assert "burst_travel must be >= 0, got -1" in capsys.readouterr().err
    assert {p.name: p.stat().st_mtime_ns for p in built_world.iterdir()} == before


def test_generate_keeps_no_frames_unless_asked_and_says_each_stage(plan_files, tmp_path, capsys):
    world = tmp_path / "w"
    assert main(["init", "-w", str(world)]) == 0
    png, gt = plan_files
    common = ["--generate", "--map", str(png), "--rooms", str(gt), "--categories", "corridor,office,kitchen",
              "--size", "96x72", "--step", "0.4", "--words", "20", "--method", "kmeans"]
    capsys.readouterr()
    assert main(["places", "-w", str(world), "build", str(tmp_path / "t1"), *common]) == 0
    err = capsys.readouterr().err.splitlines()
    assert not (tmp_path / "t1").exists()
    # One line a stage, on stderr even when it is not a terminal (pytest captures it).
    assert [line.split(" ")[1] for line in err] == ["generated", "training", "recognising", "recalling"]
    assert main(["places", "-w", str(world), "build", str(tmp_path / "t2"), *common, "--keep-frames", "--paper-only"]) == 0
    assert len(list((tmp_path / "t2" / "frames").glob("*.png"))) > 10
    assert (tmp_path / "t2" / "train" / "trajectory.csv").is_file()
    assert "(paper-only rules)" in capsys.readouterr().err
    from mapping.placegraph import PlaceGraphBuilder
    assert PlaceGraphBuilder.load(world / "places_graph.npz").params.paper_only


def test_the_robot_drives_to_a_place_over_the_ang_and_says_so(office_world, tmp_path):
    import shutil

    from kb.store import WorldKB
    from semmap.robot import RobotSession

    world = tmp_path / "w"
    shutil.copytree(office_world, world)
    kb = WorldKB.open(world)
    try:
        s = RobotSession(kb, seed=0)
        turn = s.handle("go to the office 1")
        route = turn.to_json()["place_route"]
        assert "over the places" in turn.reply and route["places"][-1] == "office1"
        first = kb.query(term("place_vertex", "office1", Var("_I"), Var("P")))[0]["P"]
        assert math.dist((s.sim.x, s.sim.y), first.args[:2]) < 0.3  # the goal is the place's first vertex
        # An area with places in it goes over the ANG too, and ends at the area's own pose.
        turn = s.handle("go to the laboratory")
        assert turn.to_json()["place_route"]["places"][-1].startswith("laboratory")
        assert s.sm.area_of(s.sim.x, s.sim.y) == "laboratory"
        # Home is no place: paper 000's graph, no place route.
        turn = s.handle("go home")
        assert turn.reply == "I am home." and turn.to_json().get("place_route") is None
    finally:
        kb.close()


def test_build_gives_the_world_door_lines_to_door_split(office_world):
    import dataclasses

    import numpy as np

    from kb.store import WorldKB
    from mapping.placegraph import PlaceGraphBuilder
    from semmap.cli_mapping import load_world_map

    doors = [(d.p0, d.p1) for d in load_world_map(office_world).door_lines]
    b = PlaceGraphBuilder.load(office_world / "places_graph.npz")
    assert len(doors) == 5 and b.params.door_split
    assert np.allclose(np.asarray(b.params.door_lines), np.asarray(doors))
    # The places written into the world are the ones the graph makes with those lines.
    kb = WorldKB.open(office_world)
    try:
        written: dict[str, set[int]] = {}
        for a in kb.query(term("place_vertex", Var("N"), Var("I"), Var("_P"))):
            written.setdefault(str(a["N"]), set()).add(int(a["I"]))
    finally:
        kb.close()
    assert written == {p.name: set(p.vertices) for p in b.ang().places}
    # And the rule sees them: a door line across a place splits it.
    big = max(b.ang().places, key=lambda p: len(p.vertices))
    xs = sorted(b.vertices[v].x for v in big.vertices)
    ys = [b.vertices[v].y for v in big.vertices]
    mid = xs[len(xs) // 2]
    b.params = dataclasses.replace(b.params, door_lines=tuple(b.params.door_lines) + (((mid, min(ys) - 1.0), (mid, max(ys) + 1.0)),))
    assert set(big.vertices) not in [set(p.vertices) for p in b.ang().places]
