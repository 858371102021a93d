"""mapping/rooms.py: door lines, the seeded watershed, and adding one area tag."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from mapping.occupancy import MapError, from_image, load_map
from mapping.rooms import DOOR_MARGIN, DoorLine, RoomMap, add_seed, build_room_map, door_line

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
ROOMS = DATA / "rooms"
THRESH = 5.5 / 255.0  # the floor plans: >= 250 free, < 250 occupied


def _two_rooms(door_gap: bool = True) -> np.ndarray:
    """A 40 x 101 px plan: a left room (cols 1..59) and a right room (61..99), wall at col 60
    with a 6 px doorway at rows 17..22; outer walls all round."""
    img = np.full((40, 101), 255, np.uint8)
    img[0, :] = img[-1, :] = 0
    img[:, 0] = img[:, -1] = 0
    img[:, 60] = 0
    if door_gap:
        img[17:23, 60] = 255
    return img


def _plan(name: str):
    return from_image(ROOMS / f"{name}.png", resolution=0.05, occupied_thresh=THRESH,
                      free_thresh=THRESH)


def _gt(name: str) -> np.ndarray:
    gt = cv2.imread(str(ROOMS / f"{name}_gt_segmentation.png"), cv2.IMREAD_GRAYSCALE)
    n, comp, stats, _ = cv2.connectedComponentsWithStats((gt > 250).astype(np.uint8), connectivity=8)
    keep = np.zeros(n, np.int32)
    keep[1:][stats[1:, cv2.CC_STAT_AREA] > 100] = np.arange(1, 1 + (stats[1:, 4] > 100).sum())
    return keep[comp]


def _seeds(m, rooms: np.ndarray):
    out = []
    for k in range(1, int(rooms.max()) + 1):
        inside = ((rooms == k) & m.free).astype(np.uint8)
        dist = cv2.distanceTransform(np.pad(inside, 1), cv2.DIST_L2, 5)[1:-1, 1:-1]
        r, c = np.unravel_index(int(np.argmax(dist)), dist.shape)
        out.append((f"room{k}", *m.pixel_to_world(r, c)))
    return out


def _doorway_pixels(name: str, m) -> np.ndarray:
    gt = cv2.imread(str(ROOMS / f"{name}_gt_segmentation.png"), cv2.IMREAD_GRAYSCALE)
    return m.free & (gt <= 250)


def _recall_precision(pred: np.ndarray, rooms: np.ndarray) -> tuple[float, float]:
    n_gt, n_pred = int(rooms.max()), int(pred.max())
    table = np.bincount((rooms.astype(np.int64) * (n_pred + 1) + pred).ravel(),
                        minlength=(n_gt + 1) * (n_pred + 1)).reshape(n_gt + 1, n_pred + 1)
    recall = table[1:, 1:].max(axis=1) / table[1:, :].sum(axis=1)
    size = table[:, 1:].sum(axis=0)
    precision = table[1:, 1:].max(axis=0)[size > 0] / size[size > 0]
    return float(recall.mean()), float(precision.mean())


# ---------------------------------------------------------------------- door lines
def test_door_line_runs_perpendicular_to_the_direction_the_door_faces():
    (x0, y0), (x1, y1) = door_line(2.0, 3.0, math.pi / 2, 0.9)  # faces +y: line along x
    assert y0 == pytest.approx(3.0) and y1 == pytest.approx(3.0)
    assert abs(x1 - x0) == pytest.approx(0.9 + 2 * DOOR_MARGIN)
    assert (x0 + x1) / 2 == pytest.approx(2.0)


def test_door_line_rejects_a_width_that_is_not_positive():
    with pytest.raises(MapError, match="width"):
        door_line(0.0, 0.0, 0.0, 0.0)


def test_door_line_closes_the_doorway_it_is_drawn_across():
    m = from_image(_two_rooms(), resolution=0.1)
    # The doorway: col 60 (x = 6.05), rows 17..22 (y = 1.75 .. 2.25); the door faces +x.
    door = DoorLine.from_pose("door1", 6.05, 2.0, 0.0, 0.6)
    rm = build_room_map(m, [("left", 2.0, 2.0)], [door])
    assert rm.area_at(20, 30) == "left"
    assert rm.area_at(20, 80) is None  # behind the closed door: no tag reaches it


# ------------------------------------------------------------------- the watershed
def test_without_a_door_line_the_boundary_falls_at_the_doorway():
    m = from_image(_two_rooms(), resolution=0.1)
    # The right tag is much nearer the doorway than the left one: a plain flood would
    # push the right room's boundary deep into the left room.
    rm = build_room_map(m, [("left", 0.5, 2.0), ("right", 6.5, 2.0)])
    left, right = rm.mask("left"), rm.mask("right")
    assert left[1:-1, 1:60].all()
    assert right[1:-1, 61:-1].all()


def test_free_space_no_tag_reaches_belongs_to_no_area():
    m = from_image(_two_rooms(door_gap=False), resolution=0.1)
    rm = build_room_map(m, [("left", 2.0, 2.0)])
    assert (rm.labels[:, 61:] == 0).all()
    assert rm.mask("left").sum() == int(m.free[:, :60].sum())


def test_walls_belong_to_no_area():
    m = from_image(_two_rooms(), resolution=0.1)
    rm = build_room_map(m, [("left", 2.0, 2.0), ("right", 8.0, 2.0)])
    assert (rm.labels[~m.free] == 0).all()
    assert rm.area_at(20, 60) in ("left", "right")  # the open doorway is free space


def test_labels_follow_the_order_of_the_tags():
    m = from_image(_two_rooms(), resolution=0.1)
    rm = build_room_map(m, [("right", 8.0, 2.0), ("left", 2.0, 2.0)])
    assert rm.names == ["right", "left"]
    assert rm.labels[20, 80] == 1 and rm.labels[20, 30] == 2
    assert rm.labels.dtype == np.int32 and rm.labels.shape == m.image.shape


def test_area_at_is_none_off_the_map():
    m = from_image(_two_rooms(), resolution=0.1)
    rm = build_room_map(m, [("left", 2.0, 2.0)])
    assert rm.area_at(-1, 5) is None and rm.area_at(5, 101) is None


def test_progress_is_reported_up_to_done():
    m = from_image(_two_rooms(), resolution=0.1)
    seen = []
    build_room_map(m, [("left", 2.0, 2.0), ("right", 8.0, 2.0)],
                   progress=lambda stage, frac: seen.append((stage, frac)))
    fracs = [f for _, f in seen]
    assert fracs == sorted(fracs) and seen[-1] == ("done", 1.0)


# ------------------------------------------------------------------------ bad tags
def test_a_tag_inside_a_wall_raises_map_error_naming_it():
    m = from_image(_two_rooms(), resolution=0.1)
    with pytest.raises(MapError, match="'kitchen'.*wall"):
        build_room_map(m, [("kitchen", 6.05, 0.5)])


def test_a_tag_off_the_map_raises_map_error_naming_it():
    m = from_image(_two_rooms(), resolution=0.1)
    with pytest.raises(MapError, match="'kitchen'.*off the map"):
        build_room_map(m, [("kitchen", 50.0, 2.0)])


def test_two_tags_with_one_name_raise_map_error():
    m = from_image(_two_rooms(), resolution=0.1)
    with pytest.raises(MapError, match="one name"):
        build_room_map(m, [("a", 2.0, 2.0), ("a", 8.0, 2.0)])


def test_a_tag_on_a_door_line_raises_map_error():
    m = from_image(_two_rooms(), resolution=0.1)
    door = DoorLine.from_pose("door1", 6.05, 2.0, 0.0, 0.6)
    with pytest.raises(MapError, match="door line"):
        build_room_map(m, [("a", 6.05, 2.0)], [door])


# ---------------------------------------------------------------- real floor plans
def test_office_a_with_its_doorways_reaches_95_percent_recall_and_precision():
    m = _plan("office_a")
    rooms = _gt("office_a")
    rm = build_room_map(m, _seeds(m, rooms), door_mask=_doorway_pixels("office_a", m))
    recall, precision = _recall_precision(rm.labels, rooms)
    assert recall >= 0.95 and precision >= 0.95


def test_lab_ipa_without_doors_keeps_rooms_apart_at_their_doorways():
    m = _plan("lab_ipa")
    rooms = _gt("lab_ipa")
    rm = build_room_map(m, _seeds(m, rooms))
    recall, precision = _recall_precision(rm.labels, rooms)
    assert recall >= 0.9 and precision >= 0.9


def test_every_free_pixel_a_tag_reaches_gets_an_area():
    m = _plan("lab_a_scan")
    rooms = _gt("lab_a_scan")
    seeds = _seeds(m, rooms)
    rm = build_room_map(m, seeds)
    _, pieces = cv2.connectedComponents(m.free.astype(np.uint8), connectivity=4)
    tagged = np.unique([pieces[r, c] for r, c in rm.seeds])
    reachable = np.isin(pieces, tagged) & m.free
    assert ((rm.labels > 0) == reachable).all()
    assert rm.labels.max() <= len(seeds) and rm.labels.min() == 0


def _hall_wing_corridor() -> np.ndarray:
    """0.1 m/px: a 10 x 10 m hall; a 8 x 8 m wing east of it through a 5 m opening; a
    1.2 m wide corridor, 6 m long, leaving the wing's east wall as wide as its mouth."""
    img = np.zeros((104, 250), np.uint8)
    img[2:102, 2:102] = 255                     # hall
    img[27:77, 102] = 255                       # the 5 m opening
    img[12:92, 103:183] = 255                   # wing
    img[46:58, 183:243] = 255                   # corridor
    return img


def test_a_corridors_tag_leaves_the_untagged_hall_it_opens_onto_to_the_wider_way():
    m = from_image(_hall_wing_corridor(), resolution=0.1)
    top = m.height * 0.1
    rm = build_room_map(m, [("hall", 2.0, top - 8.0), ("corridor", 21.0, top - 5.2)])
    # The untagged wing is leftover free space: it goes, whole, to the area it reaches
    # by the widest way (the hall, 5 m), not to the corridor whose mouth opens on it.
    assert (rm.labels[12:92, 103:183] == rm.label_of("hall")).all()
    assert (rm.labels[46:58, 190:243] == rm.label_of("corridor")).all()
    assert ((rm.labels > 0) == m.free).all()    # every free pixel has an area


def _room_and_passage() -> np.ndarray:
    """0.1 m/px: an 8 x 8 m room; a passage 1.6 m wide and 2.5 m long leaving it through
    an opening as wide as itself, ending at a 0.8 m door into a 3 x 3 m room."""
    img = np.zeros((90, 150), np.uint8)
    img[2:82, 2:82] = 255                       # room
    img[34:50, 82:107] = 255                    # passage
    img[38:46, 107] = 255                       # door
    img[27:57, 108:138] = 255                   # small room
    return img


def test_a_tag_in_a_short_passage_does_not_cut_the_open_room_beside_it():
    m = from_image(_room_and_passage(), resolution=0.1)
    top = m.height * 0.1
    rm = build_room_map(m, [("room", 1.0, top - 1.0), ("passage", 9.5, top - 4.2),
                            ("small", 12.3, top - 4.2)])
    # The passage's tag gets less than a fair share of the region it shares with the
    # room, yet the room stays whole: the passage is no open floor to split half-way.
    assert (rm.labels[2:82, 2:82] == rm.label_of("room")).all()
    assert (rm.labels[34:50, 84:107] == rm.label_of("passage")).all()


def _corridor_with_rooms() -> np.ndarray:
    """0.1 m/px: a corridor 1.2 m wide and 24 m long (rows 50..61); above it five 4 x 4 m
    rooms side by side (cols 4 + 48k .. 43 + 48k), each opening onto it through a 2 m
    gap in its 0.2 m wall, no doors."""
    img = np.zeros((64, 244), np.uint8)
    img[50:62, 2:242] = 255
    for k in range(5):
        c0 = 4 + k * 48
        img[8:48, c0:c0 + 40] = 255
        img[48:50, c0 + 10:c0 + 30] = 255
    return img


def _holds(rm: RoomMap, m, rows: slice, cols: slice, name: str) -> bool:
    """Every free pixel of the box (rows, cols) is in the area ``name``."""
    return bool((rm.labels[rows, cols][m.free[rows, cols]] == rm.label_of(name)).all())


def test_a_corridors_tag_keeps_its_corridor_along_the_rooms_opening_onto_it():
    m = from_image(_corridor_with_rooms(), resolution=0.1)
    top = m.height * 0.1
    rooms = [(f"room{k}", (12 + k * 48) * 0.1, top - 1.2) for k in range(5)]
    rm = build_room_map(m, rooms + [("corridor", 4.75, top - 5.6)])
    # The corridor's plateaus are alike, step by step, so they are the corridor tag's
    # run: the rooms opening on its side as wide as it is do not take it piece by piece.
    assert _holds(rm, m, slice(50, 62), slice(52, 242), "corridor")
    for k in range(5):
        assert _holds(rm, m, slice(8, 48), slice(4 + k * 48, 44 + k * 48), f"room{k}")


def _narrowed_corridor() -> np.ndarray:
    """0.1 m/px: a corridor 1.4 m wide and 30 m long (rows 40..53), narrowed to 1.0 m by
    jambs every 6 m; below it a 5 x 5 m room (rows 56..105, cols 150..199) opening onto
    it through a 2 m gap."""
    img = np.zeros((110, 304), np.uint8)
    img[40:54, 2:302] = 255
    for c in range(62, 300, 60):
        img[40:42, c:c + 3] = 0
        img[52:54, c:c + 3] = 0
    img[56:106, 150:200] = 255
    img[54:56, 165:185] = 255
    return img


def test_an_untagged_stretch_of_corridor_joins_the_corridor_not_the_room_beside_it():
    m = from_image(_narrowed_corridor(), resolution=0.1)
    top = m.height * 0.1
    rm = build_room_map(m, [("corridor", 2.0, top - 4.7), ("room", 17.5, top - 10.0)])
    # Past each jamb the corridor is a region of its own, with no tag; each goes whole
    # to the area it continues (the corridor, as wide as itself), not to the room whose
    # opening is as wide as the corridor.
    assert _holds(rm, m, slice(40, 54), slice(2, 302), "corridor")
    assert _holds(rm, m, slice(56, 106), slice(150, 200), "room")


def test_a_rooms_tag_leaves_a_narrower_corridor_leaving_it_at_full_width():
    # 0.1 m/px: a 3 x 6 m room; from its side a corridor 2 m wide and 15 m long, which
    # the room's region holds up to jambs narrowing it to 1.4 m, 5.8 m from the room.
    img = np.zeros((64, 184), np.uint8)
    img[2:62, 2:32] = 255
    img[22:42, 32:182] = 255
    img[22:25, 90:93] = img[39:42, 90:93] = 0
    m = from_image(img, resolution=0.1)
    top = m.height * 0.1
    rm = build_room_map(m, [("room", 1.0, top - 1.0), ("corridor", 16.0, top - 3.2)])
    # The corridor is no floor alike the room's where its tag stands (it keeps 2/3 of
    # the room's clearance), nor as wide: the room's tag leaves it to the corridor's.
    assert _holds(rm, m, slice(22, 42), slice(40, 182), "corridor")
    assert _holds(rm, m, slice(2, 62), slice(2, 32), "room")


# ----------------------------------------------------------------- adding one tag
def test_adding_a_tag_equals_a_full_rebuild_without_doors():
    m = _plan("lab_ipa")
    seeds = _seeds(m, _gt("lab_ipa"))
    rm = add_seed(build_room_map(m, seeds[:-1]), m, *seeds[-1])
    full = build_room_map(m, seeds)
    assert rm.names == full.names
    assert np.array_equal(rm.labels, full.labels)


def test_adding_a_tag_equals_a_full_rebuild_with_doors():
    m = _plan("office_d")
    seeds = _seeds(m, _gt("office_d"))
    doors = _doorway_pixels("office_d", m)
    rm = add_seed(build_room_map(m, seeds[:-1], door_mask=doors), m, *seeds[-1])
    full = build_room_map(m, seeds, door_mask=doors)
    assert np.array_equal(rm.labels, full.labels)


def test_adding_a_tag_in_an_untagged_room_fills_only_that_room():
    m = from_image(_two_rooms(door_gap=False), resolution=0.1)
    rm = build_room_map(m, [("left", 2.0, 2.0)])
    rm2 = add_seed(rm, m, "right", 8.0, 2.0)
    assert rm2.mask("right").sum() == int(m.free[:, 61:].sum())
    assert np.array_equal(rm2.mask("left"), rm.mask("left"))
    assert rm.names == ["left"]  # the old map is unchanged


def test_adding_a_tag_with_a_taken_name_raises_map_error():
    m = from_image(_two_rooms(), resolution=0.1)
    rm = build_room_map(m, [("left", 2.0, 2.0)])
    with pytest.raises(MapError, match="one name"):
        add_seed(rm, m, "left", 8.0, 2.0)


def test_adding_a_tag_to_a_hand_made_room_map_raises_map_error():
    m = from_image(_two_rooms(), resolution=0.1)
    rm = RoomMap(labels=np.zeros((40, 101), np.int32), names=[])
    with pytest.raises(MapError, match="not made by build_room_map"):
        add_seed(rm, m, "left", 2.0, 2.0)


# ---------------------------------------------------------------- real robot maps
@pytest.mark.parametrize("name", ["turtlebot3_world", "willow-2010-02-18-0.10"])
def test_a_real_robot_map_splits_into_the_areas_of_a_few_tags(name):
    m = load_map(DATA / "maps" / f"{name}.yaml")
    # Three tags at well-separated interior points of the largest free piece.
    free = m.free.astype(np.uint8)
    _, pieces, stats, _ = cv2.connectedComponentsWithStats(free, connectivity=4)
    big = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    dist = cv2.distanceTransform((pieces == big).astype(np.uint8), cv2.DIST_L2, 5)
    seeds = []
    for k in range(3):
        r, c = np.unravel_index(int(np.argmax(dist)), dist.shape)
        seeds.append((f"area{k}", *m.pixel_to_world(r, c)))
        cv2.circle(dist, (int(c), int(r)), max(m.height, m.width) // 6, 0, -1)
    rm = build_room_map(m, seeds)
    sizes = [int(rm.mask(f"area{k}").sum()) for k in range(3)]
    assert all(s > 0 for s in sizes)
    assert sum(sizes) == int((pieces == big).sum())
    for k, (nm, x, y) in enumerate(seeds):
        assert rm.area_at(*m.world_to_pixel(x, y)) == nm
