import math

import numpy as np
import pytest

from perception.camera import PerceptionError
from perception.dot import BackgroundModel, DotDetector
from perception.pose import angle_difference, estimate_pose
from perception.segment import segment_surface
from sim.synth import make_frame

from tests.perception._scenes import DOOR, MOUNT, ROBOT, dot_at


def _tag(r, point, size, seed=2):
    rng = np.random.default_rng(seed)
    frame = make_frame(r, rng, dot_at(r, point))
    bg = BackgroundModel.build([make_frame(r, rng).bgr for _ in range(3)])
    res = DotDetector(mount=MOUNT, background=bg).detect(frame.bgr, frame.depth)
    assert res.found
    seg = segment_surface(frame.depth, (res.dot.u, res.dot.v), size=size, up=tuple(MOUNT.up_in_optical()))
    return seg, estimate_pose(seg, MOUNT, ROBOT, size)


def test_door_pose_faces_the_robot_within_three_degrees(corner_render):
    _, pose = _tag(corner_render, (0.5, 2.40, 1.1), DOOR.size)
    assert abs(math.degrees(angle_difference(pose.theta, -math.pi / 2))) < 3.0


def test_door_position_is_its_centre_within_ten_centimetres(corner_render):
    _, pose = _tag(corner_render, (0.3, 2.40, 1.0), DOOR.size)
    assert math.hypot(pose.x - DOOR.x, pose.y - DOOR.y) < 0.10


def test_region_growth_on_a_wall_is_stopped_by_the_class_size(corner_render):
    size = (0.4, 0.05, 0.3)
    seg, _ = _tag(corner_render, (-0.8, 2.45, 1.2), size)   # plain wall: nothing else stops it
    along, up = seg.extent
    assert along <= 2 * size[0] + 0.02 and up <= 2 * size[2] + 0.02
    assert along > size[0]


def test_surface_normal_points_towards_the_camera(corner_render):
    seg, _ = _tag(corner_render, (0.5, 2.40, 1.1), DOOR.size)
    assert np.dot(seg.normal, seg.seed) < 0


def test_no_depth_around_the_dot_is_an_error_naming_the_pixel():
    with pytest.raises(PerceptionError, match="320, 240"):
        segment_surface(np.full((480, 640), np.nan, np.float32), (320.0, 240.0))
