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


def _two_rooms(wall_row: int, gap_px: int = 0, door_px: int = 20, width_px: int = 84):
    """Two rooms 3 m deep one above the other at 0.05 m a pixel, split by a wall one pixel thick at
    ``wall_row`` with a doorway of ``door_px`` 0.5 m from the right and a gap of ``gap_px`` 1.5 m
    from the left, below where the tour's first waypoint in each room lies."""
    from sim.placesynth import FloorPlan

    free = np.zeros((124, width_px), bool)
    free[2:122, 2:width_px - 2] = True
    free[wall_row, :] = False
    free[wall_row, width_px - 10 - door_px:width_px - 10] = True
    if gap_px:
        free[wall_row, 30:30 + gap_px] = True
    rooms = np.zeros(free.shape, np.int32)
    rooms[2:wall_row, 2:width_px - 2] = 1
    rooms[wall_row + 1:122, 2:width_px - 2] = 2
    rooms[~free] = 0
    rooms[wall_row, :] = 0
    return FloorPlan(free, rooms, 0.05, (0.0, 0.0), {1: "office", 2: "kitchen"})


def _crossings(plan, tour):
    """Where the tour goes from one room to the other: the x (metres) of each crossing."""
    rooms, xs = tour.rooms, tour.poses[:, 0]
    inside = np.flatnonzero(rooms > 0)
    return [float(xs[b]) for a, b in zip(inside[:-1], inside[1:]) if rooms[a] != rooms[b]]


@pytest.mark.parametrize("wall_row", [61, 62])
def test_tour_goes_through_the_doorway_not_a_thin_wall(wall_row):
    # A wall one pixel thick on either parity of row: planning on 0.1 m cells used to take every
    # second pixel, and the robot drove straight through a wall on an odd row.
    plan = _two_rooms(wall_row)
    tour = plan_tour(plan, step=0.1, seed=0, wander=3)
    cross = _crossings(plan, tour)
    assert set(tour.rooms.tolist()) - {0} == {1, 2} and cross
    assert all(2.6 <= x <= 3.8 for x in cross)  # the doorway spans x 2.7 .. 3.7 m


def test_tour_does_not_squeeze_through_a_gap_narrower_than_the_robot():
    # Rooms 12 m wide, the doorway at x 10.7 .. 11.7 m, a 0.2 m gap (as a scan leaves them) at 1.5 m.
    plan = _two_rooms(62, gap_px=4, width_px=244)
    for seed in range(4):
        cross = _crossings(plan, plan_tour(plan, step=0.1, seed=seed, wander=3))
        assert cross and all(x > 10.5 for x in cross)


def test_an_unreachable_waypoint_is_skipped_without_a_jump():
    plan = _two_rooms(61, door_px=0)  # no doorway at all: room 2 cannot be reached from room 1
    tour = plan_tour(plan, step=0.1, seed=0, wander=2, start_room=1)
    steps = np.hypot(*np.diff(tour.poses[:, :2], axis=0).T)
    assert set(tour.rooms.tolist()) - {0} == {1} and steps.max() <= 0.1 + 1e-6
