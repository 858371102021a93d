"""The shared pieces of the map pictures (mapping/drawing.py) and the renders that use them."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from mapping.build import build_world_map
from mapping.drawing import LabelPlacer, abbreviation, finish, known_box, nice_length
from mapping.occupancy import load_map
from mapping.planning import plan_route
from mapping.render import _Canvas, _route, _scale_for, overview, render
from mapping.tags import parse_tags

from ._maps import example


def _inside(box, frame):
    return frame[0] <= box[0] and frame[1] <= box[1] and box[2] <= frame[2] and box[3] <= frame[3]


def test_known_box_is_the_known_cells_plus_the_margin_clipped_to_the_image():
    known = np.zeros((100, 200), bool)
    known[20:40, 50:80] = True
    assert known_box(known, 2, 10) == (90, 30, 170, 90)
    assert known_box(known, 1, 1000) == (0, 0, 200, 100)
    assert known_box(np.zeros((5, 5), bool), 3, 4) == (0, 0, 15, 15)


def test_a_label_at_the_edge_is_moved_inside_and_off_the_labels_before_it():
    placer = LabelPlacer((0, 0, 300, 200))
    first = placer.place("whiteboard1", (299, 100))
    second = placer.place("coffeeMachine1", (299, 100))
    assert _inside(first, placer.frame) and _inside(second, placer.frame)
    w = min(first[2], second[2]) - max(first[0], second[0])
    h = min(first[3], second[3]) - max(first[1], second[1])
    assert w <= 0 or h <= 0  # no overlap


def test_a_label_wider_than_the_picture_is_abbreviated_with_a_legend():
    placer = LabelPlacer((0, 0, 60, 40))
    box = placer.place("coffeeMachine1", (30, 20), size=0.5)
    assert placer.legend == [("cM1", "coffeeMachine1")] and _inside(box, placer.frame)
    assert abbreviation("door") == "d" and abbreviation("phdRoom") == "pR" and abbreviation("x12") == "x12"


def test_labels_keep_off_markers():
    placer = LabelPlacer((0, 0, 400, 400))
    placer.avoid((200, 200), 10)
    box = placer.place("3", (200, 200))
    assert not (box[0] < 211 and 190 < box[2] and box[1] < 211 and 190 < box[3])


def test_scale_bar_length_is_a_round_number_that_fits():
    assert nice_length(0.05, 100) == 5.0
    assert nice_length(0.05 / 6, 250) == 2.0
    assert nice_length(1.0, 40) == 20.0


def test_finish_crops_and_adds_a_strip_with_text():
    canvas = np.full((300, 400, 3), 128, np.uint8)
    out = finish(canvas, (50, 20, 350, 220), 0.01, "a title", [("cM1", "coffeeMachine1")])
    assert out.shape[1] == 300 and out.shape[0] > 200
    strip = out[200:]
    assert (strip == 0).any() and (strip == 255).any()  # the bar and the text on white
    assert (out[:200] == 128).all()


@pytest.fixture(scope="module")
def turtlebot3(shared_data_dir):
    m = load_map(shared_data_dir / "maps" / "turtlebot3_world.yaml")
    tags = parse_tags({"areas": [{"name": "west", "x": -1.97, "y": 0.08}, {"name": "east", "x": 1.83, "y": 0.53}],
                       "objects": [{"name": "pillar1", "type": "Plant", "x": -1.1, "y": -1.1, "theta": 0.0,
                                    "size": [0.3, 0.3, 0.5]}]})
    return build_world_map(m, tags)


@pytest.fixture(scope="module")
def shared_data_dir():
    from tests.conftest import SHARED_DATA
    if not SHARED_DATA.is_dir():
        pytest.fail(f"the shared real data is missing: expected {SHARED_DATA}")
    return SHARED_DATA


def test_the_turtlebot3_render_is_cropped_to_the_known_map(turtlebot3, tmp_path):
    sm = turtlebot3
    route = plan_route(sm, "west", "east")
    written = {p.name: p for p in render(sm, tmp_path, route)}
    s = _scale_for(sm)
    img = cv2.imread(str(written["route.png"]))
    full_w = sm.map.width * s
    assert img.shape[1] < 0.5 * full_w  # the map is mostly unknown canvas
    body = img[: img.shape[0] - 40]
    unknown = np.all(body == (190, 190, 190), axis=2).mean()
    assert unknown < 0.45


def test_every_label_of_the_office_overview_is_inside_the_crop_and_none_overlap():
    _, _, sm = example("office")
    c = _Canvas(sm, _scale_for(sm))
    _, labels = overview(c, np.zeros((sm.map.height * c.s, sm.map.width * c.s, 3), np.uint8))
    placed = labels.taken[-len(labels.placed):]  # the label boxes come after the nodes'
    assert len(placed) == len(sm.tags.objects) + len(sm.tags.areas)
    assert all(_inside(b, c.frame) for b in placed)
    for i, a in enumerate(placed):
        for b in placed[i + 1:]:
            assert min(a[2], b[2]) <= max(a[0], b[0]) or min(a[3], b[3]) <= max(a[1], b[1]), (a, b)
    assert labels.legend == []  # the office's names all fit


def _overlaps(a, b) -> bool:
    return min(a[2], b[2]) > max(a[0], b[0]) and min(a[3], b[3]) > max(a[1], b[1])


def test_route_step_numbers_are_placed_off_the_labels_and_inside():
    _, _, sm = example("office")
    c = _Canvas(sm, _scale_for(sm))
    over, labels = overview(c, np.zeros((sm.map.height * c.s, sm.map.width * c.s, 3), np.uint8))
    names = list(labels.taken[-len(labels.placed):])
    route = plan_route(sm, "phdRoom", "coffeeMachine1")
    title = _route(c, over, route, labels)
    numbers = labels.taken[-len(route.waypoints):]
    assert [p.text for p in labels.placed[-len(route.waypoints):]] == [str(k) for k in range(len(route.waypoints))]
    assert not any(_overlaps(n, b) for n in numbers for b in names)
    assert all(_inside(n, c.frame) for n in numbers)
    assert title.startswith("route phdRoom -> coffeeMachine1: ")
