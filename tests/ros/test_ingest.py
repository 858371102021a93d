"""``semmap ingest``: bags of each format against the same data given directly."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from kb.store import WorldKB
from kb.terms import Var, term
from mapping.occupancy import load_map, save_map
from perception.people import DistanceMap, LaserMount, PersonDetector
from perception.trajectory import read_poses
from semmap.cli import main
from semmap.ros.ingest import track_people
from sim.bags import FORMATS, BagWriter
from sim.synth import random_scan_scene, simulate_scan
from tests.ros._bags import MAP_ODOM, bag_path, in_map, odom_poses, office_map, scene_map, write_office_bag
from tests.ros.conftest import snapshot


def _facts(world):
    """The world's facts, robot_pose/1 and home_pose/1 aside (the trajectory sets them)."""
    text = (world / "world.pl").read_text()
    return sorted(line for line in text.splitlines()
                  if line and not line.startswith(("robot_pose(", "home_pose(", "%", ":-")))


@pytest.mark.parametrize("fmt", FORMATS)
def test_office_bag_builds_the_world_that_semmap_build_builds_from_the_map_files(fmt, office, tmp_path, capsys):
    bag = bag_path(tmp_path, fmt)
    write_office_bag(bag, fmt)
    direct = tmp_path / "direct"
    assert main(["init", "-w", str(direct)]) == 0
    src = office.parent / "src"
    src.mkdir()
    (src / "tags.yaml").write_bytes((office / "tags.yaml").read_bytes())
    save_map(office_map(), src / "map.yaml")
    assert main(["build", "-w", str(direct), str(src / "map.yaml"), str(src / "tags.yaml")]) == 0
    capsys.readouterr()
    assert main(["ingest", "-w", str(office), str(bag)]) == 0
    out = capsys.readouterr().out
    assert "/map  nav_msgs/msg/OccupancyGrid  1" in out and "15 poses" in out
    assert np.array_equal(load_map(office / "map.yaml").occupancy, office_map().occupancy)
    assert (office / "map.pgm").read_bytes() == (direct / "map.pgm").read_bytes()
    assert _facts(office) == _facts(direct)


@pytest.mark.parametrize("fmt", FORMATS)
def test_trajectory_is_the_odometry_put_into_the_map_frame_by_tf(fmt, office, tmp_path):
    bag = bag_path(tmp_path, fmt)
    write_office_bag(bag, fmt)
    if fmt != "ros1":  # a ROS 2 bag may be named by its storage file too
        bag = next(bag.glob(f"*.{fmt}"))
    assert main(["ingest", "-w", str(office), str(bag)]) == 0
    times, poses = read_poses(office / "trajectory.csv")
    want = np.array([in_map(p) for _, p in odom_poses()])
    assert np.allclose(times, [t for t, _ in odom_poses()], atol=1e-3)
    assert np.allclose(poses, want, atol=1e-3)
    with WorldKB.open(office, readonly=True) as kb:
        p = kb.query_one(term("robot_pose", Var("P")))["P"]
    assert np.allclose([float(v) for v in p.args], want[-1], atol=1e-3)


def test_map_rows_are_read_bottom_row_first(tmp_path):
    from semmap.ros.bag import occupancy_map_from_grid
    # a 2 x 3 grid: the first row of data is y = origin (the bottom), occupied at x = 0
    m = occupancy_map_from_grid(2, 3, 0.5, (1.0, 2.0, 0.0), [100, 0, -1, 0, 0, 0])
    assert m.occupancy.tolist() == [[0, 0], [-1, 0], [100, 0]]
    assert m.occupied[m.world_to_pixel(1.25, 2.25)]


def _scan_bag(path, fmt, scene, pose, scans):
    with BagWriter(path, fmt) as bag:
        bag.occupancy_grid("/map", 0.0, scene_map(scene))
        for k in range(6):
            bag.odometry("/odom", 0.2 * k, (pose.x, pose.y, pose.theta))
        for t, scan in scans:
            bag.laser_scan("/scan", t, scan, frame="base_link")


@pytest.mark.parametrize("fmt", FORMATS)
def test_person_tracks_from_the_scans_match_the_detector_run_directly(fmt, tmp_path, capsys):
    scene, pose = random_scan_scene(6, max_people=1, clutter=False)  # one person, in sight
    rng = np.random.default_rng(0)
    scans = [(0.1 * k, simulate_scan(scene, pose, rng)[0]) for k in range(10)]
    bag = bag_path(tmp_path, fmt)
    _scan_bag(bag, fmt, scene, pose, scans)
    world = tmp_path / "w"
    assert main(["init", "-w", str(world)]) == 0
    capsys.readouterr()
    assert main(["ingest", "-w", str(world), str(bag), "--json"]) == 0
    import json
    report = json.loads(capsys.readouterr().out)
    det = PersonDetector(DistanceMap.from_grid(scene.occupied, scene.resolution, scene.origin), mount=LaserMount())
    direct = track_people([(t, det.candidates(s, pose)) for t, s in scans])
    assert len(report["tracks"]) == len(direct) == 1
    assert np.allclose(report["tracks"][0]["points"], direct[0].points, atol=1e-4)
    px, py = scene.people[0]
    assert math.dist(report["tracks"][0]["points"][-1], (px, py)) < 0.3
    assert report["topics"]["/scan"] == {"type": "sensor_msgs/msg/LaserScan", "messages": 10}


def test_not_a_bag_is_one_line_exit_2_and_the_world_unchanged(office, tmp_path, capsys):
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"#ROSBAG V2.0\nthis is not a bag at all" * 10)
    before = snapshot(office)
    for bad in (junk, tmp_path / "notes.txt", tmp_path / "missing.bag"):
        if bad.suffix == ".txt":
            bad.write_text("hello")
        assert main(["ingest", "-w", str(office), str(bad)]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and str(bad) in err
    assert snapshot(office) == before


@pytest.mark.parametrize("fmt", ["ros1", "mcap"])
def test_missing_or_mistyped_topic_is_named_and_the_world_unchanged(fmt, office, tmp_path, capsys):
    bag = bag_path(tmp_path, fmt)
    write_office_bag(bag, fmt)
    before = snapshot(office)
    cases = [(["--map-topic", "/grid"], "no topic /grid"), (["--scan-topic", "/base_scan"], "no topic /base_scan"),
             (["--map-topic", "/odom"], "topic /odom is nav_msgs/msg/Odometry, not nav_msgs/msg/OccupancyGrid")]
    for extra, said in cases:
        assert main(["ingest", "-w", str(office), str(bag)] + extra) == 2
        err = capsys.readouterr().err
        assert said in err and len(err.strip().splitlines()) == 1
    assert snapshot(office) == before


def test_topics_left_at_their_defaults_are_found_by_type_and_said(office, tmp_path, capsys):
    """A robot that records /base_scan, /odometry/filtered and /grid (not /scan, /odom,
    /map): each is the bag's only topic of its type, so it is read, with a note; a topic
    the user named is never replaced."""
    scene, pose = random_scan_scene(6, max_people=1, clutter=False)
    rng = np.random.default_rng(0)
    bag = bag_path(tmp_path, "ros1")
    with BagWriter(bag, "ros1") as w:
        for t, p in odom_poses():
            w.odometry("/odometry/filtered", t, p)
            w.transforms("/tf", t, [("map", "odom", MAP_ODOM)])
            w.laser_scan("/base_scan", t, simulate_scan(scene, pose, rng)[0])
        w.occupancy_grid("/grid", 0.1, office_map())
    capsys.readouterr()
    assert main(["ingest", "-w", str(office), str(bag), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    notes = " | ".join(report["notes"])
    assert "no /map in the bag: map read from /grid, its only OccupancyGrid topic" in notes
    assert "odom read from /odometry/filtered" in notes and "scan read from /base_scan" in notes
    assert report["topics"]["/odometry/filtered"]["messages"] == len(odom_poses())
    before = snapshot(office)
    assert main(["ingest", "-w", str(office), str(bag), "--odom-topic", "/odom"]) == 2
    assert "no topic /odom" in capsys.readouterr().err
    assert snapshot(office) == before


def test_a_bag_recorded_before_hydro_with_tf_tfmessage_gives_the_same_trajectory(office, tmp_path, capsys):
    """Old ROS 1 bags carry /tf as ``tf/tfMessage`` (same fields as tf2's) and frame names
    with a leading slash; the trajectory goes through the map -> odom correction all the same."""
    bag = bag_path(tmp_path, "ros1")
    with BagWriter(bag, "ros1") as w:
        for t, pose in odom_poses():
            w.odometry("/odom", t, pose, frame="/odom", child="/base_link")
            w.transforms("/tf", t, [("/map", "/odom", MAP_ODOM)], msgtype="tf/msg/tfMessage")
        w.occupancy_grid("/map", 0.1, office_map(), frame="/map")
    assert main(["ingest", "-w", str(office), str(bag)]) == 0
    assert "odometry taken as the map frame" not in capsys.readouterr().out
    times, poses = read_poses(office / "trajectory.csv")
    want = np.array([in_map(p) for _, p in odom_poses()])
    assert np.allclose(poses, want, atol=1e-3)


def test_a_bag_without_a_map_takes_the_map_file_given_with_map(office, tmp_path, capsys):
    """A recording started after map_server (no /map in it) plus the map_saver files:
    the world is that of the bag with the map, and the summary says where the map came from."""
    from semmap.cli_mapping import EXAMPLES_DIR
    bag = bag_path(tmp_path, "mcap")
    with BagWriter(bag, "mcap") as w:
        for t, pose in odom_poses():
            w.odometry("/odom", t, pose)
            w.transforms("/tf", t, [("map", "odom", MAP_ODOM)])
    before = snapshot(office)
    assert main(["ingest", "-w", str(office), str(bag)]) == 2
    assert "no topic /map" in capsys.readouterr().err
    assert snapshot(office) == before
    yaml = EXAMPLES_DIR / "office" / "map.yaml"
    assert main(["ingest", "-w", str(office), str(bag), "--map", str(yaml), "--map-topic", "/map"]) == 2
    assert "--map and --map-topic" in capsys.readouterr().err
    assert main(["ingest", "-w", str(office), str(bag), "--map", str(tmp_path / "none.yaml")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert snapshot(office) == before
    assert main(["ingest", "-w", str(office), str(bag), "--map", str(yaml)]) == 0
    out = capsys.readouterr().out
    assert f"({yaml}):" in out and "--map" in out
    assert (office / "map.pgm").read_bytes() == (EXAMPLES_DIR / "office" / "map.pgm").read_bytes()
    times, poses = read_poses(office / "trajectory.csv")
    assert np.allclose(poses, [in_map(p) for _, p in odom_poses()], atol=1e-3)


def test_two_maps_and_no_default_is_refused_naming_both(office, tmp_path, capsys):
    bag = bag_path(tmp_path, "mcap")
    with BagWriter(bag, "mcap") as w:
        w.occupancy_grid("/global_costmap/costmap", 0.1, office_map())
        w.occupancy_grid("/slam/map", 0.1, office_map())
    before = snapshot(office)
    assert main(["ingest", "-w", str(office), str(bag)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "2 OccupancyGrid topics (/global_costmap/costmap, /slam/map)" in err and "--map-topic" in err
    assert snapshot(office) == before


def test_map_message_of_inconsistent_size_is_refused(office, tmp_path, capsys):
    bag = bag_path(tmp_path, "ros1")
    m = office_map()
    with BagWriter(bag, "ros1") as w:
        w.occupancy_grid("/map", 0.0, m, width=m.width + 1)
    before = snapshot(office)
    assert main(["ingest", "-w", str(office), str(bag)]) == 2
    err = capsys.readouterr().err
    assert "501 x 260 = 130260 cells, but data has 130000" in err
    assert snapshot(office) == before


def test_tags_that_the_new_map_puts_off_the_map_leave_the_world_unchanged(office, tmp_path, capsys):
    scene, _ = random_scan_scene(3, max_people=0, clutter=False)
    bag = bag_path(tmp_path, "db3")
    with BagWriter(bag, "db3") as w:
        w.occupancy_grid("/map", 0.0, scene_map(scene))
    before = snapshot(office)
    assert main(["ingest", "-w", str(office), str(bag)]) == 2
    assert "off the map" in capsys.readouterr().err
    assert snapshot(office) == before


def test_progress_is_a_line_a_stage_when_not_on_a_terminal(office, tmp_path, capsys):
    bag = bag_path(tmp_path, "ros1")
    write_office_bag(bag, "ros1")
    assert main(["ingest", "-w", str(office), str(bag)]) == 0
    err = capsys.readouterr().err.splitlines()
    stages = [line.split(":")[1].split("(")[0].strip() for line in err]
    assert stages == ["reading the bag", "building the map", "writing the world"]
