"""The synthetic trajectories and frames, and the trajectory file format."""

from __future__ import annotations

import numpy as np
import pytest

from perception.places import PlaceError
from sim.placesynth import SceneRenderer, floor_plan_from_images, plan_tour, read_trajectory, room_adjacency, write_trajectory

from .conftest import SHARED_ROOMS


def test_shared_plan_yields_the_ground_truth_rooms():
    plan = floor_plan_from_images(SHARED_ROOMS / "Freiburg52_scan.png", SHARED_ROOMS / "Freiburg52_scan_gt_segmentation.png")
    assert len(plan.room_ids) == 10
    assert list(plan.categories.values()).count("corridor") == 1


def test_the_hub_room_is_the_corridor(plan):
    hub = next(r for r, c in plan.categories.items() if c == "corridor")
    assert all(hub in pair for pair in room_adjacency(plan))


def test_doorways_make_rooms_adjacent_walls_do_not(plan):
    adj = room_adjacency(plan)
    offices = [r for r, c in plan.categories.items() if c == "office"]
    assert len(adj) == 4 and frozenset(offices) not in adj


def test_tour_visits_every_room_on_free_ground(plan, tour):
    assert set(tour.rooms.tolist()) == set(plan.room_ids)
    rows_cols = [plan.world_to_pixel(x, y) for x, y, _ in tour.poses]
    assert all(plan.free[r, c] for r, c in rows_cols)
    steps = np.hypot(*np.diff(tour.poses[:, :2], axis=0).T)
    assert steps.max() <= 0.1 + 1e-6 and np.median(steps) == pytest.approx(0.1, abs=0.01)


def test_rendering_is_deterministic_and_lighting_varies(plan, tour):
    r = SceneRenderer(plan, (160, 120), seed=1)
    a = r.render(tour.poses[5], tour.rooms[5], frame_index=5)
    assert np.array_equal(a, SceneRenderer(plan, (160, 120), seed=1).render(tour.poses[5], tour.rooms[5], frame_index=5))
    assert not np.array_equal(a, r.render(tour.poses[5], tour.rooms[5], frame_index=6))
    assert a.shape == (120, 160) and a.dtype == np.uint8


def test_rooms_of_one_category_look_alike_but_not_the_same(plan):
    r = SceneRenderer(plan, (160, 120))
    o1, o2 = [r.panorama(room) for room, c in sorted(plan.categories.items()) if c == "office"]
    assert not np.array_equal(o1, o2)


def test_trajectory_round_trips_through_its_folder(plan, tmp_path):
    tour = plan_tour(plan, step=2.0, seed=0)
    write_trajectory(tmp_path / "t", tour, SceneRenderer(plan, (64, 48)))
    back = read_trajectory(tmp_path / "t")
    assert len(back) == len(tour)
    assert np.allclose(back.poses, tour.poses, atol=1e-3)
    assert back.labels == tuple(plan.categories[int(r)] for r in tour.rooms)
    assert back.image(0).shape == (48, 64)


def test_trajectory_without_pose_columns_names_them(tmp_path):
    (tmp_path / "trajectory.csv").write_text("t,x,image\n0,1,a.png\n")
    with pytest.raises(PlaceError, match=r"missing column\(s\) \['theta', 'y'\]"):
        read_trajectory(tmp_path)


def test_missing_trajectory_is_a_one_line_error(tmp_path):
    with pytest.raises(PlaceError, match="no such trajectory file"):
        read_trajectory(tmp_path / "nowhere")
