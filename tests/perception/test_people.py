import math

import numpy as np
import pytest

from perception.camera import PerceptionError, Pose2D
from perception.people import FEATURES, DistanceMap, LaserScan, PersonConfig, PersonDetector
from sim.synth import random_scan_scene, simulate_scan

RES = 0.05


def _room():
    """A 6 x 4 m room, walls one cell thick, origin at (0, 0)."""
    occ = np.zeros((80, 120), bool)
    occ[0, :] = occ[-1, :] = True
    occ[:, 0] = occ[:, -1] = True
    return occ


def _scan(pose, circles, segments=(), beams=720, noise=0.0, seed=0):
    """Ray-cast a scan against the room walls, circles (x, y, r) and segments (x0, y0, x1, y1)."""
    ang = pose.theta - 3 * math.pi / 4 + (1.5 * math.pi / beams) * np.arange(beams)
    d = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    o = np.array([pose.x, pose.y])
    # walls of the room at x = 0.025, x = 5.975, y = 0.025, y = 3.975 (cell centres)
    with np.errstate(divide="ignore", invalid="ignore"):
        ts = np.stack([(0.025 - o[0]) / d[:, 0], (5.975 - o[0]) / d[:, 0],
                       (0.025 - o[1]) / d[:, 1], (3.975 - o[1]) / d[:, 1]], axis=1)
    r = np.where(ts > 0, ts, np.inf).min(axis=1)
    for cx, cy, cr in circles:
        c = np.array([cx, cy]) - o
        b = d @ c
        disc = b * b - c @ c + cr * cr
        t = np.where(disc > 0, b - np.sqrt(np.maximum(disc, 0)), np.inf)
        r = np.minimum(r, np.where(t > 0, t, np.inf))
    for x0, y0, x1, y1 in segments:
        e = np.array([x1 - x0, y1 - y0])
        ao = np.array([x0, y0]) - o
        den = d[:, 0] * e[1] - d[:, 1] * e[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (ao[0] * e[1] - ao[1] * e[0]) / den
            u = (ao[0] * d[:, 1] - ao[1] * d[:, 0]) / den
        r = np.minimum(r, np.where((t > 0) & (u >= 0) & (u <= 1), t, np.inf))
    r = r + np.random.default_rng(seed).normal(0, noise, beams)
    return LaserScan(r.astype(np.float32), -3 * math.pi / 4, 1.5 * math.pi / beams, 0.05, 10.0)


def _legs(x, y):
    return [(x - 0.12, y, 0.06), (x + 0.12, y, 0.06)]


def _detector():
    return PersonDetector(DistanceMap.from_grid(_room(), RES, (0.0, 0.0, 0.0)))


POSE = Pose2D(1.0, 2.0, 0.0)


def test_person_in_front_of_the_robot_is_found():
    p = _detector().detect(_scan(POSE, _legs(3.0, 2.2)), POSE)
    assert p is not None and math.hypot(p.x - 3.0, p.y - 2.2) < 0.15


def test_empty_room_has_nobody_to_follow():
    assert _detector().detect(_scan(POSE, []), POSE) is None


def test_walls_are_explained_by_the_map():
    assert len(_detector().unexplained(_scan(POSE, []), POSE)) == 0


def test_the_closest_of_two_people_is_followed():
    p = _detector().detect(_scan(POSE, _legs(4.5, 1.5) + _legs(2.5, 2.6)), POSE)
    assert p is not None and math.hypot(p.x - 2.5, p.y - 2.6) < 0.15


def test_chair_legs_are_not_a_person():
    chair = [(3.0 + dx, 2.0 + dy, 0.015) for dx in (-0.2, 0.2) for dy in (-0.2, 0.2)]
    assert _detector().detect(_scan(POSE, chair), POSE) is None


def test_a_wide_crate_is_not_a_person():
    crate = [(3.0, 1.5 + 0.05 * i, 0.05) for i in range(20)]   # a 1 m wall of posts
    assert _detector().detect(_scan(POSE, crate), POSE) is None


def test_distance_map_row_zero_is_the_top_of_the_map():
    occ = np.zeros((10, 10), bool)
    occ[0, 5] = True                      # top row: world y in [0.45, 0.5)
    dm = DistanceMap.from_grid(occ, RES, (0.0, 0.0, 0.0))
    assert dm.at(np.array([[0.275, 0.475]]))[0] == 0.0
    assert dm.at(np.array([[0.275, 0.025]]))[0] > 0.4


def test_points_outside_the_map_are_unexplained():
    dm = DistanceMap.from_grid(_room(), RES, (0.0, 0.0, 0.0))
    assert dm.at(np.array([[-5.0, -5.0]]))[0] == math.inf


def test_bad_scan_is_an_error_naming_the_field():
    with pytest.raises(PerceptionError, match="angle_increment"):
        LaserScan(np.ones(3), 0.0, 0.0)
    with pytest.raises(PerceptionError, match="range_min"):
        LaserScan(np.ones(3), 0.0, 0.01, range_min=5.0, range_max=1.0)


def test_generated_cluttered_rooms_give_high_precision_and_recall():
    tp = fp = fn = 0
    for seed in range(40):
        scene, pose = random_scan_scene(seed)
        scan, truth = simulate_scan(scene, pose, np.random.default_rng(seed))
        p = PersonDetector(DistanceMap.from_grid(scene.occupied, scene.resolution, scene.origin)).detect(scan, pose)
        hit = p is not None and truth.person is not None and math.hypot(p.x - truth.person[0], p.y - truth.person[1]) < 0.35
        tp += hit
        fp += p is not None and not hit
        fn += truth.person is not None and not hit
    assert tp / max(1, tp + fp) >= 0.9 and tp / max(1, tp + fn) >= 0.9


def test_a_person_with_one_leg_behind_the_other_is_found():
    legs = [(3.0, 2.0, 0.06), (3.25, 2.0, 0.06)]          # in line with the beam
    p = _detector().detect(_scan(POSE, legs, noise=0.01), POSE)
    assert p is not None and math.hypot(p.x - 3.1, p.y - 2.0) < 0.2


def _legs_across(x, y):
    """Two legs side by side as seen from a robot looking along +x."""
    return [(x, y - 0.12, 0.06), (x, y + 0.12, 0.06)]


def test_a_person_five_metres_away_is_found():
    pose = Pose2D(0.6, 1.6, 0.0)
    p = _detector().detect(_scan(pose, _legs_across(5.6, 1.6), noise=0.01), pose)
    assert p is not None and math.hypot(p.x - 5.6, p.y - 1.6) < 0.15


def test_the_position_is_the_centre_of_the_legs_not_their_front():
    p = _detector().detect(_scan(POSE, _legs_across(3.0, 2.0)), POSE)
    assert p is not None and math.hypot(p.x - 3.0, p.y - 2.0) < 0.04


def test_the_corner_of_a_crate_is_not_a_person():
    # a 1 x 0.6 m crate turned 45 degrees shows the robot a corner; nothing is leg-like
    c, s = math.cos(math.pi / 4), math.sin(math.pi / 4)
    corners = [(3.5 + c * a - s * b, 2.0 + s * a + c * b) for a, b in ((0.3, 0.5), (-0.3, 0.5), (-0.3, -0.5), (0.3, -0.5))]
    crate = [(*corners[i], *corners[(i + 1) % 4]) for i in range(4)]
    assert _detector().detect(_scan(POSE, [], crate, noise=0.01), POSE) is None


def test_a_crate_cut_by_the_edge_of_the_view_is_not_a_person():
    # the laser sees 270 degrees; only the last 10 cm of a crate's face lie inside it
    pose = Pose2D(3.0, 2.0, 0.0)
    edge = -3 * math.pi / 4                                # first beam, pointing back-right
    x = 3.0 + 1.2 * math.cos(edge)
    y = 2.0 + 1.2 * math.sin(edge)
    crate = [(x - 0.05, y - 0.6, x - 0.05, y + 0.06)]
    det = _detector()
    scan = _scan(pose, [], crate, noise=0.01)
    assert len(det.unexplained(scan, pose)) >= 3 and det.detect(scan, pose) is None


def test_features_tell_round_legs_from_flat_pieces():
    det = _detector()
    leg = det.features(_scan(POSE, [(3.0, 2.0, 0.07)]), POSE)
    flat = det.features(_scan(POSE, [], [(3.0, 1.93, 3.0, 2.07)]), POSE)
    i = FEATURES.index("mean_bulge")
    assert leg[0][2][i] > 0.1 and abs(flat[0][2][i]) < 0.02


def test_a_found_person_carries_the_classifier_probability():
    p = _detector().detect(_scan(POSE, _legs(3.0, 2.2)), POSE)
    assert p is not None and PersonConfig().min_score <= p.score <= 1.0


def test_bad_classifier_threshold_is_an_error_naming_it():
    with pytest.raises(PerceptionError, match="min_score"):
        PersonConfig(min_score=1.5)


@pytest.mark.parametrize("seed", [95, 211])
def test_leg_sized_pieces_of_unmapped_crates_are_not_people(seed):
    # generated rooms where a 10-15 cm piece of a crate passed the earlier width/bulge rules
    scene, pose = random_scan_scene(5000 + seed)
    scan, truth = simulate_scan(scene, pose, np.random.default_rng(seed))
    det = PersonDetector(DistanceMap.from_grid(scene.occupied, scene.resolution, scene.origin))
    assert truth.person is None and len(det.unexplained(scan, pose)) > 0 and det.detect(scan, pose) is None
