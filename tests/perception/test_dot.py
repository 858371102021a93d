import numpy as np
import pytest

from perception.camera import CameraMount, PerceptionError, optical_to_map_matrix, transform_points
from perception.dot import BackgroundModel, DotConfig, DotDetector, DotReason
from sim.synth import _add_dot, DotTruth, make_frame

from tests.perception._scenes import MOUNT, dot_at


def _detector(r, seed=1, background=True):
    rng = np.random.default_rng(seed)
    bg = BackgroundModel.build([make_frame(r, rng).bgr for _ in range(3)]) if background else None
    return DotDetector(mount=r.mount, background=bg), rng


def test_dot_on_the_door_is_found_within_two_centimetres(corner_render):
    det, rng = _detector(corner_render)
    truth = dot_at(corner_render, (0.5, 2.40, 1.1))
    frame = make_frame(corner_render, rng, truth)
    res = det.detect(frame.bgr, frame.depth)
    assert res.reason is DotReason.FOUND
    p = transform_points(optical_to_map_matrix(MOUNT, corner_render.pose), np.array(res.dot.point_optical))
    assert np.linalg.norm(p - np.array(truth.point_map)) < 0.02


def test_frames_without_the_dot_give_no_dot_despite_window_lamp_sign_and_glare(corner_render):
    det, rng = _detector(corner_render)
    for _ in range(5):
        frame = make_frame(corner_render, rng)
        assert det.detect(frame.bgr, frame.depth).dot is None


def test_background_model_removes_what_the_colour_test_alone_takes_for_the_dot(corner_render):
    det, rng = _detector(corner_render, background=False)
    frame = make_frame(corner_render, rng)
    # the pale green monitor, 1.8 m away at desk height, passes colour, height and range
    assert det.detect(frame.bgr, frame.depth).found
    det_bg, _ = _detector(corner_render)
    assert det_bg.detect(frame.bgr, frame.depth).reason is DotReason.BACKGROUND


def _flat_frame(depth_m, value=110):
    bgr = np.full((480, 640, 3), float(value), np.float32)
    truth = DotTruth(u=320.3, v=240.6, point_map=(0, 0, 0), normal_map=(0, 0, 1), box=0, cls="Wall")
    _add_dot(bgr, truth, np.random.default_rng(3))
    return np.clip(bgr, 0, 255).astype(np.uint8), np.full((480, 640), depth_m, np.float32)


def test_dot_seen_above_two_metres_is_rejected_as_too_high():
    bgr, depth = _flat_frame(2.0)
    res = DotDetector(mount=CameraMount(z=2.4)).detect(bgr, depth)
    assert res.dot is None and res.reason is DotReason.TOO_HIGH


def test_dot_farther_than_three_metres_is_rejected_as_too_far():
    bgr, depth = _flat_frame(3.4)
    res = DotDetector().detect(bgr, depth)
    assert res.dot is None and res.reason is DotReason.TOO_FAR


def test_dot_without_depth_around_it_reports_no_depth():
    bgr, depth = _flat_frame(np.nan)
    res = DotDetector().detect(bgr, depth)
    assert res.reason is DotReason.NO_DEPTH and "no depth" in res.message()


def test_plain_dot_is_found_at_its_sub_pixel_position():
    bgr, depth = _flat_frame(2.0)
    res = DotDetector().detect(bgr, depth)
    assert res.found and abs(res.dot.u - 320.3) < 0.5 and abs(res.dot.v - 240.6) < 0.5


def test_thresholds_are_configurable_and_checked():
    bgr, depth = _flat_frame(2.0)
    strict = DotDetector(config=DotConfig(v_min=254, s_max=5))
    assert not strict.detect(bgr, depth).found
    with pytest.raises(PerceptionError, match="h_min"):
        DotConfig(h_min=80, h_max=70)


def test_frame_of_the_wrong_size_is_an_error_naming_both_sizes():
    with pytest.raises(PerceptionError, match="320x240"):
        DotDetector().detect(np.zeros((240, 320, 3), np.uint8), np.zeros((240, 320), np.float32))
