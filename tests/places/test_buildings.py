"""sim/buildings.py: seeded procedural floor plans for developing the place-graph rules."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from perception.places import PlaceError
from sim.buildings import DOOR_WIDTH, RESOLUTION, generate_building
from sim.placesynth import plan_tour, room_adjacency

SEEDS = (100, 101, 102, 103, 104, 105)


def test_the_same_seed_gives_the_same_building_and_another_seed_another():
    a, b, c = generate_building(100), generate_building(100), generate_building(101)
    assert np.array_equal(a.plan.free, b.plan.free) and np.array_equal(a.plan.rooms, b.plan.rooms)
    assert a.doors == b.doors and dict(a.plan.categories) == dict(b.plan.categories)
    assert a.plan.free.shape != c.plan.free.shape or not np.array_equal(a.plan.rooms, c.plan.rooms)


@pytest.mark.parametrize("seed", SEEDS)
def test_every_room_is_reachable_from_the_corridor_through_its_doors(seed):
    plan = generate_building(seed).plan
    n, comp = cv2.connectedComponents(plan.free.astype(np.uint8), connectivity=4)
    assert n == 2  # one free region: every room is reachable from every other
    assert plan.resolution == RESOLUTION == 0.05
    corridors = [r for r in plan.room_ids if plan.categories[r] == "corridor"]
    assert corridors and len(plan.room_ids) >= 5
    # The doorway graph (ground truth of the ANG checks) joins every room to a corridor.
    adjacency = room_adjacency(plan)
    seen, todo = set(corridors[:1]), list(corridors[:1])
    while todo:
        r = todo.pop()
        for pair in adjacency:
            if r in pair:
                for q in pair - {r}:
                    if q not in seen:
                        seen.add(q)
                        todo.append(q)
    assert seen == set(plan.room_ids)


@pytest.mark.parametrize("seed", SEEDS)
def test_each_door_segment_lies_in_a_doorway_between_the_two_rooms_it_joins(seed):
    b = generate_building(seed)
    plan = b.plan
    assert len(b.doors) == len(b.door_rooms) >= len(plan.room_ids) - 1
    adjacency = room_adjacency(plan)
    for ((x0, y0), (x1, y1)), (ra, rb) in zip(b.doors, b.door_rooms):
        assert DOOR_WIDTH[0] - 1e-6 <= np.hypot(x1 - x0, y1 - y0) <= DOOR_WIDTH[1] + 1e-6
        assert frozenset((ra, rb)) in adjacency
        mx, my = (x0 + x1) / 2, (y0 + y1) / 2
        row, col = plan.world_to_pixel(mx, my)
        assert plan.free[row, col] and plan.rooms[row, col] == 0  # open, and outside every room
        # A step across the door's middle goes from one of its rooms to the other.
        nx, ny = (y1 - y0), -(x1 - x0)
        nx, ny = 0.3 * nx / np.hypot(nx, ny), 0.3 * ny / np.hypot(nx, ny)
        assert {plan.room_at(mx + nx, my + ny), plan.room_at(mx - nx, my - ny)} == {ra, rb}


def test_the_buildings_have_what_the_rules_must_handle():
    """Over a few seeds: two wings (a corridor door), rooms opening onto each other, small rooms
    beside a room of their own category, open-plan areas; and a tour visits rooms through the doors."""
    buildings = [generate_building(s) for s in SEEDS]
    assert any(sum(c == "corridor" for c in b.plan.categories.values()) == 2 for b in buildings)
    assert any(all(b.plan.categories[r] != "corridor" for r in pair) for b in buildings for pair in b.door_rooms)
    areas = [(b, r, int((b.plan.rooms == r).sum()) * RESOLUTION**2) for b in buildings for r in b.plan.room_ids]
    assert any(a < 6.0 for _, _, a in areas) and any(a > 30.0 and b.plan.categories[r] != "corridor" for b, r, a in areas)
    small_beside_own = 0
    for b in buildings:
        for r in b.plan.room_ids:
            mask = (b.plan.rooms == r).astype(np.uint8)
            if mask.sum() * RESOLUTION**2 < 6.0:  # a small room: its neighbours across the 0.2 m wall
                around = cv2.dilate(mask, np.ones((11, 11), np.uint8)) > 0
                beside = set(np.unique(b.plan.rooms[around]).tolist()) - {0, r}
                small_beside_own += any(b.plan.categories[q] == b.plan.categories[r] for q in beside)
    assert small_beside_own >= 3
    tour = plan_tour(buildings[0].plan, step=0.2, seed=0, max_rooms=8)
    assert len(set(tour.rooms.tolist())) >= 4


def test_a_negative_seed_is_refused():
    with pytest.raises(PlaceError, match="seed"):
        generate_building(-1)
