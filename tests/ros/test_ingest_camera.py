"""``semmap ingest`` with RGB-D topics: the laser-dot tagger, as ``semmap tag`` does it."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from kb.store import WorldKB
from kb.terms import Var, term
from mapping.occupancy import from_image, save_map
from perception.camera import save_depth_png
from semmap.cli import main
from sim.bags import BagWriter
from sim.synth import make_frame, render
from tests.perception._scenes import DOOR, MOUNT, ROBOT, dot_at, office_corner
from tests.ros._bags import bag_path
from tests.ros.conftest import snapshot

CAMERA = ["--camera-height", "1.0", "--camera-tilt", "0.1", "--camera-x", "0.1"]


@pytest.fixture(scope="module")
def corner(tmp_path_factory):
    """The office corner's map (free in front of the wall at y = 2.5), three frames
    without the dot and two with it on the emergency door, as PNG files."""
    d = tmp_path_factory.mktemp("corner")
    img = np.full((90, 180), 254, np.uint8)    # x -4.5..4.5, y -1.5..3.0
    img[:, :2] = img[:, -2:] = img[-2:, :] = 0
    img[: int((3.0 - 2.5) / 0.05), :] = 0      # the wall the door is in
    save_map(from_image(img, 0.05, (-4.5, -1.5, 0.0)), d / "map.yaml")
    (d / "tags.yaml").write_text("areas: []\nobjects: []\n")
    r = render(office_corner(), ROBOT, MOUNT)
    rng = np.random.default_rng(11)
    frames = [make_frame(r, rng) for _ in range(3)]
    frames += [make_frame(r, rng, dot_at(r, (0.4, 2.40, 1.0))) for _ in range(2)]
    for i, f in enumerate(frames):
        cv2.imwrite(str(d / f"rgb{i}.png"), f.bgr)
        save_depth_png(d / f"depth{i}.png", f.depth)
    return d


def _bag(path, fmt, d, compressed=False):
    from perception.camera import load_depth
    from mapping.occupancy import load_map
    with BagWriter(path, fmt) as bag:
        write = bag.compressed_image if compressed else bag.image
        bag.occupancy_grid("/map", 0.0, load_map(d / "map.yaml"))
        for k in range(11):
            bag.odometry("/odom", 0.2 * k, (ROBOT.x, ROBOT.y, ROBOT.theta))
        for i in range(5):
            t = 0.5 + 0.1 * i
            write("/camera/rgb/image_raw", t, cv2.imread(str(d / f"rgb{i}.png")))
            depth = load_depth(d / f"depth{i}.png")
            mm = np.where(np.isfinite(depth), np.round(depth * 1000.0), 0).astype(np.uint16)
            write("/camera/depth_registered/image_raw", t, mm)


def _object(world, name):
    with WorldKB.open(world, readonly=True) as kb:
        a = kb.query_one(term("object", name, Var("P"), Var("Q")))
        c = kb.query_one(term("instance_of", name, Var("C")))
    return a, c


@pytest.mark.parametrize("fmt", ["ros1", "mcap"])
def test_pointed_object_is_tagged_as_semmap_tag_tags_it(fmt, corner, tmp_path, capsys):
    direct = tmp_path / "direct"
    assert main(["init", "-w", str(direct)]) == 0
    assert main(["build", "-w", str(direct), str(corner / "map.yaml"), str(corner / "tags.yaml")]) == 0
    argv = ["tag", "-w", str(direct), "--rgb", str(corner / "rgb3.png"), "--depth", str(corner / "depth3.png"),
            "--pose", f"{ROBOT.x},{ROBOT.y},{ROBOT.theta}", "--yes", *CAMERA]
    for i in range(3):
        argv += ["--background", str(corner / f"rgb{i}.png")]
    assert main(argv + ["this is the emergency door"]) == 0

    world = tmp_path / "w"
    assert main(["init", "-w", str(world)]) == 0
    bag = bag_path(tmp_path, fmt)
    _bag(bag, fmt, corner)
    answers = tmp_path / "answers.txt"
    answers.write_text("# what the user said, a line each time the dot was seen\nthis is the emergency door\n")
    capsys.readouterr()
    assert main(["ingest", "-w", str(world), str(bag), "--rgb-topic", "/camera/rgb/image_raw",
                 "--depth-topic", "/camera/depth_registered/image_raw", "--answers", str(answers), *CAMERA]) == 0
    out = capsys.readouterr().out
    assert "object emergencyDoor1 (EmergencyDoor" in out
    got, want = _object(world, "emergencyDoor1"), _object(direct, "emergencyDoor1")
    assert got[1] == want[1] == {"C": "EmergencyDoor"} and got[0]["Q"] == want[0]["Q"]
    pose, pose_direct = ([float(v) for v in o[0]["P"].args] for o in (got, want))
    assert np.allclose(pose, pose_direct, atol=1e-9)  # the pose through the bag's quaternions: rounding only
    x, y, _ = pose
    assert math.hypot(x - DOOR.x, y - DOOR.y) < 0.1
    assert _object(world, "emergencyDoor2") == (None, None)  # two frames of one pointing: one object


@pytest.mark.parametrize("fmt", ["ros1", "db3"])
def test_compressed_frames_as_image_transport_records_them_tag_the_same_object(fmt, corner, tmp_path, capsys):
    """JPEG colour and compressedDepth PNG depth (what most real robots record) point
    out the same door as the raw frames, within the JPEG's loss."""
    worlds = {}
    for compressed in (False, True):
        world = worlds[compressed] = tmp_path / f"w{int(compressed)}"
        assert main(["init", "-w", str(world)]) == 0
        bag = bag_path(tmp_path, fmt, f"run{int(compressed)}")
        _bag(bag, fmt, corner, compressed=compressed)
        answers = tmp_path / "answers.txt"
        answers.write_text("this is the emergency door\n")
        assert main(["ingest", "-w", str(world), str(bag), "--rgb-topic", "/camera/rgb/image_raw",
                     "--depth-topic", "/camera/depth_registered/image_raw", "--answers", str(answers), *CAMERA]) == 0
    out = capsys.readouterr().out
    assert out.count("object emergencyDoor1 (EmergencyDoor") == 2
    raw, comp = (_object(worlds[c], "emergencyDoor1") for c in (False, True))
    assert comp[1] == {"C": "EmergencyDoor"}
    a, b = ([float(v) for v in o[0]["P"].args] for o in (raw, comp))
    assert math.hypot(a[0] - b[0], a[1] - b[1]) < 0.05


def test_a_compressed_frame_that_cannot_be_decoded_is_one_line_and_the_world_unchanged(corner, tmp_path, capsys):
    from mapping.occupancy import load_map
    world = tmp_path / "w"
    assert main(["init", "-w", str(world)]) == 0
    bag = bag_path(tmp_path, "ros1")
    with BagWriter(bag, "ros1") as w:
        w.occupancy_grid("/map", 0.0, load_map(corner / "map.yaml"))
        msg = w.types["sensor_msgs/msg/CompressedImage"](header=w._header(0.5, "camera"), format="jpeg",
                                                         data=np.frombuffer(b"not a jpeg at all", np.uint8))
        w.write("/camera/rgb/image_raw/compressed", "sensor_msgs/msg/CompressedImage", 0.5, msg)
    before = snapshot(world)
    capsys.readouterr()
    assert main(["ingest", "-w", str(world), str(bag), "--rgb-topic", "/camera/rgb/image_raw/compressed"]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if not line.startswith("ingest: ")]
    assert len(err) == 1 and "/camera/rgb/image_raw/compressed at 0.500 s: the 'jpeg' image data cannot be decoded" in err[0]
    assert snapshot(world) == before


def test_a_bad_answer_is_one_line_and_the_world_unchanged(corner, tmp_path, capsys):
    world = tmp_path / "w"
    assert main(["init", "-w", str(world)]) == 0
    bag = bag_path(tmp_path, "ros1")
    _bag(bag, "ros1", corner)
    answers = tmp_path / "answers.txt"
    answers.write_text("go to the kitchen\n")
    before = snapshot(world)
    assert main(["ingest", "-w", str(world), str(bag), "--rgb-topic", "/camera/rgb/image_raw",
                 "--depth-topic", "/camera/depth_registered/image_raw", "--answers", str(answers), *CAMERA]) == 2
    err = capsys.readouterr().err
    assert "answer 1 ('go to the kitchen')" in err and "not a categorization" in err
    assert len(err.strip().splitlines()) == 1
    assert snapshot(world) == before
