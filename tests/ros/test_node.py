"""``semmap ros``: a real roscore on loopback, the node as a process, a rospy test node."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from kb.store import WorldKB
from kb.terms import Var, term
from sim.bags import grid_data
from tests.ros._bags import office_map
from tests.ros._master import Inbox, free_port, grid_message, publisher, roscore

SEMMAP = str(Path(sys.executable).with_name("semmap"))


@pytest.fixture(scope="module")
def ros_env(tmp_path_factory):
    """A roscore on a free loopback port; ROS_MASTER_URI set for these tests only."""
    with roscore(tmp_path_factory.mktemp("ros_home")) as env_ros:
        yield env_ros


@pytest.fixture
def node(ros_env, office, tmp_path):
    env, ros = ros_env
    log = open(tmp_path / "node.log", "w")  # what the node says, for a failing test's reader
    proc = subprocess.Popen([SEMMAP, "ros", "-w", str(office)], env=env, stdout=log, stderr=subprocess.STDOUT)
    markers = Inbox(ros, "/semmap/markers", ros.MarkerArray)
    try:
        markers.wait(timeout=120)
        yield office, ros, proc, markers
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        log.close()
        markers.sub.unregister()


def test_markers_show_areas_named_objects_with_their_size_doors_and_the_graph(node):
    office, ros, _, markers = node
    array = markers.items[0]
    by_ns = {}
    for m in array.markers[1:]:
        by_ns.setdefault(m.ns, []).append(m)
    assert array.markers[0].action == 3  # DELETEALL first
    names = {m.text for m in by_ns["area_names"]}
    assert "phd room" in names and len(by_ns["areas"]) == 6
    with WorldKB.open(office, readonly=True) as kb:
        doors = {a["D"] for a in kb.query(term("door_between", Var("D"), Var("A"), Var("B")))}
        nodes = kb.query(term("topo_node", Var("I"), Var("K"), Var("P"), Var("A")))
    assert doors <= {m.text for m in by_ns["doors"]}
    door = next(m for m in by_ns["doors"] if m.text == "door1")
    assert door.type == 1 and door.scale.z > 1.5  # a box, as tall as a door
    assert len(by_ns["topology_nodes"][0].points) == len(nodes)
    assert all(m.header.frame_id == "map" for m in array.markers)


@pytest.fixture
def talk(node):
    """(the replies, the goals, a publisher of commands) of the running node."""
    _, ros, _, _ = node
    replies = Inbox(ros, "/semmap/reply", ros.String)
    goals = Inbox(ros, "/move_base_simple/goal", ros.PoseStamped)
    yield replies, goals, publisher(ros, "/semmap/command", ros.String)
    replies.sub.unregister()
    goals.sub.unregister()


def test_go_to_command_is_answered_and_the_goal_pose_published(node, talk):
    office, ros, _, _ = node
    replies, goals, pub = talk
    pub.publish(ros.String(data="go to the phd room"))
    reply = replies.wait().data
    assert reply.startswith("I am in the phd room")
    goal = goals.wait()
    with WorldKB.open(office, readonly=True) as kb:
        x, y, th = (float(v) for v in kb.query_one(term("position", "phdRoom", Var("P")))["P"].args)
    assert goal.header.frame_id == "map"
    assert math.isclose(goal.pose.position.x, x, abs_tol=1e-6) and math.isclose(goal.pose.position.y, y, abs_tol=1e-6)
    pub.publish(ros.String(data="go to the printer"))
    assert "don't know where the printer is" in replies.wait(2).data
    pub.publish(ros.String(data="xyzzy plugh"))
    assert replies.wait(3).data  # a command no grammar takes still gets a reply


def _free_spot(m, world):
    """An image (row, col) with free space 0.5 m around it, 1.5 m from every tag."""
    from mapping.tags import load_tags
    tags = load_tags(world / "tags.yaml")
    free = np.asarray(m.free)
    for r in range(10, m.height - 10, 5):
        for c in range(10, m.width - 10, 5):
            x, y = m.pixel_to_world(r, c)
            if free[r - 10:r + 11, c - 10:c + 11].all() and all(
                    math.dist((x, y), (t.x, t.y)) > 1.5 for t in tags.areas + tags.objects):
                return r, c
    pytest.fail("no free spot in the office map")


def test_a_changed_map_rebuilds_the_world_and_republishes_the_markers(node):
    office, ros, proc, markers = node
    m = office_map()
    r, c = _free_spot(m, office)
    data = grid_data(m).reshape(m.height, m.width).copy()
    data[m.height - 1 - r - 3:m.height - 1 - r + 4, c - 3:c + 4] = 100  # a new box (grid rows run upwards)
    grid = grid_message(ros, m, data)
    pub = publisher(ros, "/map", ros.OccupancyGrid, latch=True)
    pub.publish(grid)
    markers.wait(2, timeout=120)
    from mapping.occupancy import load_map
    world_map = load_map(office / "map.yaml")
    assert world_map.occupied[r, c] and not m.occupied[r, c]
    pub.unregister()


def test_follow_me_turns_scans_with_a_person_into_goals_towards_them(node, talk):
    office, ros, _, _ = node
    replies, goals, cmd = talk
    cmd.publish(ros.String(data="follow me"))
    assert "following you" in replies.wait().data
    with WorldKB.open(office, readonly=True) as kb:
        rx, ry, rth = (float(v) for v in kb.query_one(term("robot_pose", Var("P")))["P"].args)
    # two legs 2 m ahead of the robot, in the sim scan generator, on an otherwise empty scan
    from perception.camera import Pose2D
    from sim.synth import ScanScene, simulate_scan
    px, py = rx + 2.0 * math.cos(rth), ry + 2.0 * math.sin(rth)
    nx, ny = -math.sin(rth) * 0.12, math.cos(rth) * 0.12
    scene = ScanScene(walls=np.zeros((0, 4)), extra=np.zeros((0, 4)),
                      circles=np.array([[px + nx, py + ny, 0.06], [px - nx, py - ny, 0.06]]),
                      people=((px, py),), person_legs=((0, 1),), occupied=np.zeros((1, 1), bool))
    scan, truth = simulate_scan(scene, Pose2D(rx, ry, rth), np.random.default_rng(1), pose_error=(0.0, 0.0))
    assert truth.person is not None
    msg = ros.LaserScan()
    msg.header.frame_id = "base_laser"
    msg.angle_min, msg.angle_increment = scan.angle_min, scan.angle_increment
    msg.angle_max = scan.angle_min + scan.angle_increment * (len(scan.ranges) - 1)
    msg.range_min, msg.range_max = scan.range_min, scan.range_max
    msg.ranges = [float(r) for r in scan.ranges]
    pub = publisher(ros, "/scan", ros.LaserScan)
    deadline = time.monotonic() + 60
    while not goals.items and time.monotonic() < deadline:
        pub.publish(msg)
        time.sleep(0.3)
    goal = goals.wait()
    gx, gy = goal.pose.position.x, goal.pose.position.y
    assert math.dist((gx, gy), (px, py)) == pytest.approx(0.8, abs=0.15)  # stops short of the person
    assert math.dist((gx, gy), (rx, ry)) < 2.0


def test_no_ros_master_is_one_line_exit_2_and_the_world_unchanged(office, tmp_path):
    from tests.ros.conftest import snapshot
    env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{free_port()}", "ROS_HOME": str(tmp_path)}
    before = snapshot(office)
    r = subprocess.run([SEMMAP, "ros", "-w", str(office)], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "no ROS master at http://127.0.0.1:" in r.stderr
    assert snapshot(office) == before
