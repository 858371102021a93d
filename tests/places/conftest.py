"""Fixtures for the place pipeline: a small floor plan drawn here, and synthetic frames."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from sim.placesynth import FloorPlan, floor_plan_from_images, plan_tour

SHARED_ROOMS = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "rooms"

# A 16 m x 10 m plan at 0.05 m/pixel: a corridor along the middle, two offices
# above it (apart, with a lab between them), a kitchen below.  Walls 0.2 m.
W, H, RES = 320, 200, 0.05


def draw_plan(folder: Path) -> tuple[Path, Path]:
    """Write plan.png and plan_gt.png (doorways closed) into ``folder``."""
    img = np.zeros((H, W), np.uint8)
    rooms = {
        "office_a": (4, 4, 96, 76),
        "lab": (104, 4, 216, 76),
        "office_b": (224, 4, 316, 76),
        "corridor": (4, 84, 316, 116),
        "kitchen": (4, 124, 316, 196),
    }
    for x0, y0, x1, y1 in rooms.values():
        img[y0:y1, x0:x1] = 255
    gt = img.copy()
    doors = [(40, 76, 60, 84), (150, 76, 170, 84), (260, 76, 280, 84), (150, 116, 170, 124)]
    for x0, y0, x1, y1 in doors:
        img[y0:y1, x0:x1] = 255
        gt[y0:y1, x0:x1] = 0
    folder.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(folder / "plan.png"), img)
    cv2.imwrite(str(folder / "plan_gt.png"), gt)
    return folder / "plan.png", folder / "plan_gt.png"


CATEGORIES = {"office_a": "office", "lab": "laboratory", "office_b": "office", "corridor": "corridor", "kitchen": "kitchen"}


def small_plan(folder: Path) -> FloorPlan:
    png, gt = draw_plan(folder)
    plan = floor_plan_from_images(png, gt, RES)
    # Name the rooms by where they are, so tests can speak of them.
    cats = {}
    for r in plan.room_ids:
        rows, cols = np.nonzero(plan.rooms == r)
        cy, cx = rows.mean(), cols.mean()
        if cy < 80:
            cats[r] = "office" if (cx < 100 or cx > 220) else "laboratory"
        elif cy < 120:
            cats[r] = "corridor"
        else:
            cats[r] = "kitchen"
    return FloorPlan(plan.free, plan.rooms, plan.resolution, plan.origin, cats)


@pytest.fixture(scope="session")
def plan(tmp_path_factory) -> FloorPlan:
    return small_plan(tmp_path_factory.mktemp("plan"))


@pytest.fixture(scope="session")
def plan_files(tmp_path_factory) -> tuple[Path, Path]:
    return draw_plan(tmp_path_factory.mktemp("planfiles"))


@pytest.fixture(scope="session")
def tour(plan):
    return plan_tour(plan, step=0.1, seed=0)


def synthetic_observations(plan: FloorPlan, tour, classes, n_bins: int = 40, noise: float = 0.02, seed: int = 0, flip: float = 0.0):
    """Histograms and SVM margins for a tour without rendering: a prototype per room plus noise.

    Rooms of the same category share half of their prototype; ``flip`` is the
    share of frames whose margins favour a wrong class.
    """
    rng = np.random.default_rng(seed)
    cat_proto = {c: rng.random(n_bins) for c in classes}
    room_proto = {r: 0.5 * cat_proto[plan.categories[r]] + 0.5 * rng.random(n_bins) for r in plan.room_ids}
    H, M = [], []
    for (x, y, th), r in zip(tour.poses, tour.rooms):
        h = room_proto[int(r)] + 0.15 * np.sin(th + np.arange(n_bins)) + rng.normal(0, noise, n_bins)
        h = np.clip(h, 0, None)
        H.append(h / h.sum())
        m = -np.ones(len(classes))
        j = classes.index(plan.categories[int(r)])
        if rng.random() < flip:
            j = (j + 1) % len(classes)
        m[j] = 1.0
        M.append(m + rng.normal(0, 0.05, len(classes)))
    return np.asarray(H), np.asarray(M)
