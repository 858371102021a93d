"""Seeded procedural buildings: floor plans for developing the place-graph rules on new data.

The shared ``rooms/`` plans are few, and issue 16 used them up (development split and
held-out split both looked at).  :func:`generate_building` draws a new building from a
seed, of the same kind as those plans, at 0.05 m a pixel:

* one or two **corridors** (wings) in a row, 1.6 to 2.4 m wide, the second behind a
  corridor door (two same-label rooms with a door between them);
* **rooms** on both sides of each corridor, 3 to 6 m deep, of random widths: ordinary
  rooms (3 to 5 m), **open-plan** areas (7 to 10 m, two doors onto the corridor) and
  **small rooms** (about 2 x 2 m), a small room often of the category of the room beside
  it (a small office next to an office);
* **doorways** 0.8 to 1.2 m wide through 0.2 m walls: most rooms open onto their
  corridor, some only onto the room beside them, some onto both (rooms opening onto each
  other).

The result is a :class:`Building`: the :class:`~sim.placesynth.FloorPlan` (free mask,
room image with the doorways outside every room, as the shared plans' ``_gt_segmentation``
images have them, categories) and the **door segments** (the centre line of each doorway,
jamb to jamb, in metres: what ``PlaceGraphParams.door_lines`` takes).  The same seed gives
the same building.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.places import PlaceError
from sim.placesynth import FloorPlan

__all__ = ["Building", "generate_building", "ROOM_CATEGORIES"]

RESOLUTION = 0.05  # metres a pixel, as the shared plans
WALL = 0.2  # metres
DOOR_WIDTH = (0.8, 1.2)  # metres
#: the categories of the rooms off a corridor, with how often each is drawn
ROOM_CATEGORIES: dict[str, float] = {"office": 4, "laboratory": 3, "kitchen": 1, "bathroom": 1.5, "meetingRoom": 1.5, "printerArea": 1}


@dataclass(frozen=True)
class Building:
    """A generated building.

    Attributes:
        plan: the floor plan (rooms, free space, categories).
        doors: the door segments ((x0, y0), (x1, y1)) in metres, one per doorway.
        door_rooms: the two room ids each door joins, in the order of ``doors``.
        seed: the seed it was drawn from.
    """

    plan: FloorPlan
    doors: tuple[tuple[tuple[float, float], tuple[float, float]], ...]
    door_rooms: tuple[tuple[int, int], ...]
    seed: int


class _Canvas:
    """Pixel arrays being drawn (row 0 at the top) and the doors cut so far."""

    def __init__(self, width_m: float, height_m: float):
        self.h, self.w = _px(height_m) + 2, _px(width_m) + 2
        self.rooms = np.zeros((self.h, self.w), np.int32)
        self.free = np.zeros((self.h, self.w), bool)
        self.categories: dict[int, str] = {}
        self.doors: list[tuple[tuple[float, float], tuple[float, float]]] = []
        self.door_rooms: list[tuple[int, int]] = []

    def room(self, x0: float, y0: float, x1: float, y1: float, category: str) -> int:
        """A room over the rectangle [x0, x1] x [y0, y1] (metres, y down from the top); its id."""
        rid = len(self.categories) + 1
        r0, r1, c0, c1 = _px(y0), _px(y1), _px(x0), _px(x1)
        self.rooms[r0:r1, c0:c1] = rid
        self.free[r0:r1, c0:c1] = True
        self.categories[rid] = category
        return rid

    def door(self, a: int, b: int, horizontal_wall: bool, at: float, lo: float, width: float) -> None:
        """Cut a doorway of ``width`` from ``lo`` (metres along the wall) between rooms a and b through
        the wall whose near edge is at ``at`` (metres); its pixels stay outside every room."""
        t0, t1 = _px(at), _px(at + WALL)
        s0 = _px(lo)
        s1 = s0 + _px(width)
        if horizontal_wall:  # the wall runs along x: the door spans columns s0..s1, rows t0..t1
            self.free[t0:t1, s0:s1] = True
            mid = self._y((t0 + t1) / 2)
            self.doors.append(((self._x(s0), mid), (self._x(s1), mid)))
        else:
            self.free[s0:s1, t0:t1] = True
            mid = self._x((t0 + t1) / 2)
            self.doors.append(((mid, self._y(s0)), (mid, self._y(s1))))
        self.door_rooms.append((a, b))

    def _x(self, col: float) -> float:
        return round(col * RESOLUTION, 4)

    def _y(self, row: float) -> float:
        return round((self.h - row) * RESOLUTION, 4)


def _px(metres: float) -> int:
    return int(round(metres / RESOLUTION))


def _slots(rng: np.random.Generator, length: float) -> list[tuple[float, float, str]]:
    """Rooms along one side of a corridor: (start, width, kind) with kind small, room or open, walls between."""
    out, x = [], 0.0
    while length - x >= 2.0:
        kind = rng.choice(["small", "room", "open"], p=[0.25, 0.6, 0.15])
        width = {"small": rng.uniform(2.0, 2.4), "room": rng.uniform(3.0, 5.0), "open": rng.uniform(7.0, 10.0)}[str(kind)]
        width = min(width, length - x)
        if length - x - width < 2.0 + WALL:  # what would be left is too small for a room: take it
            width = length - x
        out.append((x, float(width), str(kind) if width < 7.0 or kind == "open" else "open"))
        x += width + WALL
    return out


def _category(rng: np.random.Generator, kind: str, previous: str | None) -> str:
    if kind == "small" and previous is not None and rng.random() < 0.6:
        return previous  # a small room beside a room of its own category
    names = list(ROOM_CATEGORIES)
    p = np.asarray([ROOM_CATEGORIES[n] for n in names], float)
    return str(rng.choice(names, p=p / p.sum()))


def _door_at(rng: np.random.Generator, start: float, width: float) -> tuple[float, float]:
    """(where the doorway starts, its width) along a wall stretch [start, start + width]."""
    dw = float(min(rng.uniform(*DOOR_WIDTH), width - 0.4))
    return start + 0.2 + float(rng.uniform(0.0, width - 0.4 - dw)), dw


def generate_building(seed: int) -> Building:
    """The building of ``seed`` (see the module docstring); the same seed, the same building.

    Raises:
        PlaceError: ``seed`` is negative.
    """
    if seed < 0:
        raise PlaceError(f"building seed must be >= 0, got {seed}")
    rng = np.random.default_rng(seed)
    wings = [float(rng.uniform(12.0, 22.0)) for _ in range(int(rng.integers(1, 3)))]
    cw = float(rng.uniform(1.6, 2.4))
    top, bottom = float(rng.uniform(3.0, 6.0)), float(rng.uniform(3.0, 6.0))
    width = sum(wings) + WALL * (len(wings) + 1)
    canvas = _Canvas(width + 2 * WALL, top + cw + bottom + 4 * WALL)
    y_top, y_cor = WALL, WALL + top + WALL  # rows (metres from the top) where the bands start
    y_bot = y_cor + cw + WALL
    x = WALL
    corridors: list[int] = []
    for k, length in enumerate(wings):
        cor = canvas.room(x, y_cor, x + length, y_cor + cw, "corridor")
        if corridors:  # the corridor door between two wings
            lo, dw = _door_at(rng, y_cor, cw)
            canvas.door(corridors[-1], cor, False, x - WALL, lo, dw)
        corridors.append(cor)
        for side_y, depth, wall_y in ((y_top, top, y_top + top), (y_bot, bottom, y_bot - WALL)):
            _side(rng, canvas, cor, x, length, side_y, depth, wall_y)
        x += length + WALL
    plan = FloorPlan(free=canvas.free, rooms=canvas.rooms, resolution=RESOLUTION, origin=(0.0, 0.0), categories=dict(canvas.categories))
    return Building(plan=plan, doors=tuple(canvas.doors), door_rooms=tuple(canvas.door_rooms), seed=int(seed))


def _side(rng: np.random.Generator, canvas: _Canvas, corridor: int, x0: float, length: float, y0: float, depth: float, wall_y: float) -> None:
    """The rooms along one side of a corridor, their doors onto it and onto each other."""
    previous: tuple[int, str, float, float, float] | None = None  # (id, category, x, width, depth) of the room before
    near_corridor = wall_y > y0  # the top side: the corridor wall is below the rooms
    for start, w, kind in _slots(rng, length):
        d = float(min(depth, rng.uniform(2.0, 2.4))) if kind == "small" else depth
        ry0 = y0 + depth - d if near_corridor else y0  # a small room keeps to the corridor wall
        cat = _category(rng, kind, previous[1] if previous else None)
        rid = canvas.room(x0 + start, ry0, x0 + start + w, ry0 + d, cat)
        to_corridor = previous is None or rng.random() < 0.8
        if to_corridor:
            for k in range(2 if kind == "open" else 1):  # an open-plan area has a door at each end
                half = w / (2 if kind == "open" else 1)
                lo, dw = _door_at(rng, x0 + start + k * half, half)
                canvas.door(rid, corridor, True, wall_y, lo, dw)
        if previous is not None and (not to_corridor or rng.random() < 0.3):
            # A door in the wall between this room and the one before (rooms opening onto each other),
            # within the depth both share (next to the corridor).
            shared = min(d, previous[4])
            sy0 = y0 + depth - shared if near_corridor else y0
            lo, dw = _door_at(rng, sy0, shared)
            canvas.door(previous[0], rid, False, x0 + start - WALL, lo, dw)
        previous = (rid, cat, x0 + start, w, d)
