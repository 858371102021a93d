"""The simulated robot: routes never through walls, turning, the laser, following, the RGB-D dot."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mapping.build import build_world_map
from mapping.occupancy import from_image, load_map
from mapping.tags import load_tags
from perception.camera import Pose2D
from sim.robot import PDController, SimError, SimLaser, SimRobot, load_scene, ray_cast

ROOT = Path(__file__).resolve().parents[2]
OFFICE = ROOT / "examples" / "office"


@pytest.fixture(scope="module")
def office():
    return build_world_map(load_map(OFFICE / "map.yaml"), load_tags(OFFICE / "tags.yaml"))


@pytest.fixture(scope="module")
def scene():
    return load_scene(OFFICE / "scene.yaml")


def _corridor(sm):
    n = sm.topology.nodes[sm.dynamic_node("corridor")]
    return n["x"], n["y"], 0.0


def test_ray_cast_measures_the_distance_to_a_wall():
    img = np.full((40, 40), 254, np.uint8)
    img[:, 30] = 0                                  # a wall at x = 3.0 .. 3.1 (0.1 m pixels)
    m = from_image(img, resolution=0.1)
    r = ray_cast(m, 1.05, 2.0, np.array([0.0, math.pi]), 8.0)
    assert r[0] == pytest.approx(1.95, abs=0.06)
    assert math.isinf(r[1])


def test_route_never_enters_a_wall(office):
    robot = SimRobot(office, _corridor(office))
    robot.go_to("phdRoom")
    robot.go_to("meetingRoom")
    m = office.map
    assert all(m.free[m.world_to_pixel(x, y)] for x, y in robot.trail)
    steps = [math.dist(a, b) for a, b in zip(robot.trail, robot.trail[1:])]
    assert max(steps) < 0.2
    goal = office.topology.nodes[office.dynamic_node("meetingRoom")]
    assert math.hypot(robot.x - goal["x"], robot.y - goal["y"]) < 0.05


def test_a_step_into_a_wall_is_refused(office):
    robot = SimRobot(office, _corridor(office))
    with pytest.raises(SimError, match="would enter a wall"):
        robot._step_to(robot.x, 12.95)   # the outer wall along the top of the map


def test_turning_changes_only_the_heading(office):
    robot = SimRobot(office, _corridor(office))
    x, y = robot.x, robot.y
    robot.turn(math.pi / 2)
    assert robot.theta == pytest.approx(math.pi / 2)
    assert (robot.x, robot.y) == (x, y)


def test_laser_scan_shows_the_person_to_the_detector(office):
    robot = SimRobot(office, _corridor(office))
    person = robot.spawn_person(1.2)
    scan = SimLaser(office.map).scan(robot.pose, person.legs())
    found = robot.detector.detect(scan, robot.pose)
    assert found is not None and math.hypot(found.x - person.x, found.y - person.y) < 0.15


def test_laser_scan_of_an_empty_room_shows_nobody(office):
    robot = SimRobot(office, _corridor(office))
    scan = SimLaser(office.map).scan(robot.pose)
    assert robot.detector.detect(scan, robot.pose) is None


def test_pd_controller_closes_the_gap_and_stops_there():
    pd = PDController(gap=1.0)
    x = 0.0
    for _ in range(300):
        v, w = pd.step(3.0 - x, 0.0, 0.1)
        x += v * 0.1
    assert x == pytest.approx(2.0, abs=0.05)


def test_follows_the_person_through_a_door_into_the_lab(office):
    robot = SimRobot(office, _corridor(office))
    robot.face(12.5, 5.0)
    robot.spawn_person()
    robot.walk_person((13.5, 3.0))            # through door2, into the lab
    result = robot.follow()
    assert not result.lost
    assert office.area_of(robot.x, robot.y) == "laboratory"
    assert result.gap < 1.5
    m = office.map
    assert all(m.free[m.world_to_pixel(x, y)] for x, y in robot.trail)


def test_following_nobody_is_an_error(office):
    robot = SimRobot(office, _corridor(office))
    with pytest.raises(SimError, match="follow me"):
        robot.follow()


def test_dot_on_the_printer_gives_its_pose(office, scene):
    robot = SimRobot(office, (13.5, 4.3, 0.0), scene)
    obs = robot.look_at_dot("printer1")
    pose = obs.object_pose((0.5, 0.45, 0.4))
    truth = robot.scene["printer1"]
    assert math.hypot(pose.x - truth.x, pose.y - truth.y) < 0.15
    assert abs(math.remainder(pose.theta - truth.theta, 2 * math.pi)) < 0.1
    assert 1.0 < obs.distance < 3.0


def test_pointing_behind_a_wall_is_not_seen(office, scene):
    robot = SimRobot(office, (3.0, 2.5, 0.0), scene)   # in the phd room, far from the printer
    with pytest.raises(SimError, match="cannot see where you are pointing"):
        robot.look_at_dot("printer1")


def test_unknown_scene_object_names_the_known_ones(office, scene):
    robot = SimRobot(office, _corridor(office), scene)
    with pytest.raises(SimError, match="printer1"):
        robot.look_at_dot("unicorn")


def test_robot_cannot_start_in_a_wall(office):
    with pytest.raises(SimError, match="not free space"):
        SimRobot(office, (0.0, 0.0, 0.0))


def test_scene_file_holds_the_unknown_objects(scene):
    assert {o.name for o in scene} >= {"printer1", "fireExtinguisher1"}
    assert isinstance(Pose2D(0, 0, 0), Pose2D)
