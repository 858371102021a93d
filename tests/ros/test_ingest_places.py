"""``semmap ingest --places``: the colour frames of a bag through the places pipeline."""

from __future__ import annotations

import shutil

import cv2
import pytest

from kb.store import WorldKB
from kb.terms import Var, term
from perception.trajectory import read_trajectory
from semmap.cli import main
from sim.bags import BagWriter
from tests.ros._bags import bag_path, office_map
from tests.ros.conftest import snapshot


@pytest.fixture(scope="module")
def trained(built, tmp_path_factory):
    """The office world with a place model, and a generated tour (frames + poses)."""
    root = tmp_path_factory.mktemp("places")
    world = root / "world"
    shutil.copytree(built, world)
    assert main(["places", "-w", str(world), "build", str(root / "tour"), "--generate", "--size", "160x120",
                 "--step", "0.5", "--words", "30", "--method", "kmeans", "--keep-frames"]) == 0
    return world, root / "tour"


def _places(world):
    """(the places and their labels, the transitions between them with their weights)."""
    with WorldKB.open(world, readonly=True) as kb:
        places = sorted((a["P"], a["L"]) for a in kb.query(term("place", Var("P"), Var("L"))))
        edges = {(a["A"], a["B"]): float(a["E"])
                 for a in kb.query(term("place_transition", Var("A"), Var("B"), Var("E")))}
    return places, edges


def test_places_from_the_bag_are_those_of_places_build_on_the_same_frames(trained, tmp_path, capsys):
    world, tour = trained
    traj = read_trajectory(tour)
    bag = bag_path(tmp_path, "db3")
    with BagWriter(bag, "db3") as w:
        w.occupancy_grid("/map", 0.0, office_map())
        for t, pose, image in zip(traj.times, traj.poses, traj.images):
            w.odometry("/odom", float(t), tuple(float(v) for v in pose))
            w.image("/camera/rgb/image_raw", float(t), cv2.imread(str(image)))
    a, b = tmp_path / "a", tmp_path / "b"
    shutil.copytree(world, a)
    shutil.copytree(world, b)
    assert main(["places", "-w", str(b), "build", str(tour)]) == 0
    capsys.readouterr()
    assert main(["ingest", "-w", str(a), str(bag), "--rgb-topic", "/camera/rgb/image_raw", "--places"]) == 0
    out = capsys.readouterr().out
    assert f"places from {len(traj)} frames" in out
    (places, edges), (places_b, edges_b) = _places(a), _places(b)
    assert places == places_b and len(places) >= 4
    # the poses come through the bag's quaternions (float rounding): the weights agree closely
    assert edges.keys() == edges_b.keys()
    assert all(edges[k] == pytest.approx(edges_b[k], rel=0.05) for k in edges)


def test_places_without_a_model_is_refused_before_anything_is_written(office, tmp_path, capsys):
    bag = bag_path(tmp_path, "ros1")
    with BagWriter(bag, "ros1") as w:
        w.occupancy_grid("/map", 0.0, office_map())
        w.image("/camera/rgb/image_raw", 0.1, cv2.cvtColor(office_map().image, cv2.COLOR_GRAY2BGR))
    before = snapshot(office)
    assert main(["ingest", "-w", str(office), str(bag), "--rgb-topic", "/camera/rgb/image_raw", "--places"]) == 2
    assert "no place model" in capsys.readouterr().err
    assert snapshot(office) == before
