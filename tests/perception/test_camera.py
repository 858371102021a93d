import math

import numpy as np
import pytest

from perception.camera import (CameraMount, KINECT_V1, PerceptionError, Pose2D,
                               base_to_map, depth_to_points, load_depth, load_rgb, optical_to_base,
                               parse_pose, save_depth_png)


def test_kinect_defaults_are_the_issue_values():
    assert (KINECT_V1.width, KINECT_V1.height, KINECT_V1.fx, KINECT_V1.fy, KINECT_V1.cx, KINECT_V1.cy) == \
        (640, 480, 525.0, 525.0, 319.5, 239.5)


def test_backprojected_pixel_projects_back_to_itself():
    p = KINECT_V1.backproject(100.25, 400.5, 2.5)
    u, v = KINECT_V1.project(tuple(p))
    assert (u, v) == pytest.approx((100.25, 400.5))


def test_depth_png_is_millimetres_and_zero_is_no_reading(tmp_path):
    d = np.full((480, 640), 1.234, np.float32)
    d[10, 20] = np.nan
    save_depth_png(tmp_path / "d.png", d)
    back = load_depth(tmp_path / "d.png")
    assert back[0, 0] == pytest.approx(1.234, abs=1e-6)
    assert np.isnan(back[10, 20])


def test_float_depth_is_metres_with_zero_as_no_reading(tmp_path):
    d = np.full((4, 5), 2.5, np.float32)
    d[1, 1] = 0.0
    np.save(tmp_path / "d.npy", d)
    back = load_depth(tmp_path / "d.npy")
    assert back[0, 0] == 2.5 and np.isnan(back[1, 1])


def test_colour_image_as_depth_is_an_error_naming_the_file(tmp_path):
    import cv2
    cv2.imwrite(str(tmp_path / "rgb.png"), np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(PerceptionError, match="rgb.png"):
        load_depth(tmp_path / "rgb.png")


def test_missing_rgb_file_is_an_error_naming_it(tmp_path):
    with pytest.raises(PerceptionError, match="nope.png"):
        load_rgb(tmp_path / "nope.png")


def test_optical_axis_is_robot_forward_at_mount_height():
    mount = CameraMount(x=0.1, z=1.2)
    p = optical_to_base(np.array([0.0, 0.0, 2.0]), mount)
    assert p == pytest.approx([2.1, 0.0, 1.2])


def test_image_right_is_robot_right_and_image_down_is_down():
    p = optical_to_base(np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]), CameraMount(z=0.0))
    assert p[0] == pytest.approx([0.0, -1.0, 0.0])
    assert p[1] == pytest.approx([0.0, 0.0, -1.0])


def test_positive_tilt_looks_down():
    p = optical_to_base(np.array([0.0, 0.0, 1.0]), CameraMount(z=1.0, pitch=math.radians(30)))
    assert p[2] < 1.0 and p[0] == pytest.approx(math.cos(math.radians(30)))


def test_base_to_map_turns_by_the_robot_heading():
    p = base_to_map(np.array([1.0, 0.0, 0.5]), Pose2D(2.0, 3.0, math.pi / 2))
    assert p == pytest.approx([2.0, 4.0, 0.5])


def test_depth_to_points_puts_principal_point_on_axis():
    pts = depth_to_points(np.full((480, 640), 2.0, np.float32))
    assert pts[240, 320] == pytest.approx([0.5 / 525 * 2, 0.5 / 525 * 2, 2.0])


def test_pose_needs_three_numbers():
    with pytest.raises(PerceptionError, match="X,Y,THETA"):
        parse_pose("1,2")


def test_scaled_camera_keeps_the_field_of_view():
    half = KINECT_V1.scaled(320, 240)
    assert half.fx == 262.5 and half.cx == pytest.approx(159.5)
    with pytest.raises(PerceptionError, match="320x200"):
        KINECT_V1.scaled(320, 200)
