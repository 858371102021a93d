"""Synthetic robot trajectories and camera frames for place recognition.

Paper 001 trains and tests on real camera sequences (COLD).  None ships with
semmap, so this module makes a stand-in that exercises the same pipeline:

* a **floor plan** (:class:`FloorPlan`): a free-space mask, a room-label
  image and a place category per room, from any map (the shared
  ``rooms/NAME.png`` + ``NAME_gt_segmentation.png`` pairs, or a world's
  occupancy map with its rooms);
* a **tour** (:func:`plan_tour`): the robot visits every room (depth first
  over the rooms' doorways), wandering inside each, along shortest paths
  that keep clear of walls; a pose every ``step`` metres, with the true room
  of each;
* **frames** (:class:`SceneRenderer`): each room gets its own 360-degree
  panorama drawn from its category's style (corridors: long horizontal lines
  and door frames; offices: desks, shelves and text; ...).  Categories share
  element kinds in different proportions, so they are distinct enough to
  learn and close enough to confuse.  A frame is the part of the panorama the
  robot faces, zoomed by its distance to the room centre, under a random
  lighting change (gain, gamma, a brightness gradient), blur and noise.

Everything is seeded: the same arguments give the same frames.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import cv2
import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from perception.places import PlaceError
from perception.trajectory import TrajectoryFile, read_trajectory, write_frames

__all__ = [
    "DEFAULT_CATEGORIES",
    "FloorPlan",
    "Tour",
    "SceneRenderer",
    "floor_plan_from_images",
    "floor_plan_from_rooms",
    "assign_categories",
    "room_adjacency",
    "plan_tour",
    "write_trajectory",
    "read_trajectory",
    "TrajectoryFile",
]

#: The place categories of paper 001's experiments (COLD and its own data).
DEFAULT_CATEGORIES: tuple[str, ...] = (
    "corridor",
    "office",
    "laboratory",
    "kitchen",
    "bathroom",
    "meetingRoom",
    "printerArea",
)


@dataclass(frozen=True)
class FloorPlan:
    """A map split into rooms, each with a place category.

    Attributes:
        free: bool array (H, W), True where the robot may drive; row 0 is the top.
        rooms: int32 array (H, W), the room id of each pixel, 0 outside rooms
            (walls, and door lines between rooms).
        resolution: metres per pixel.
        origin: world (x, y) of the lower-left corner of the lower-left pixel.
        categories: room id -> category name (a Prolog-friendly atom).
    """

    free: np.ndarray
    rooms: np.ndarray
    resolution: float
    origin: tuple[float, float]
    categories: Mapping[int, str]

    def __post_init__(self) -> None:
        if self.free.shape != self.rooms.shape:
            raise PlaceError(f"floor plan: free mask {self.free.shape} and room image {self.rooms.shape} differ in size")
        if not self.resolution > 0:
            raise PlaceError(f"floor plan: resolution must be > 0, got {self.resolution}")
        missing = sorted(set(np.unique(self.rooms).tolist()) - {0} - set(self.categories))
        if missing:
            raise PlaceError(f"floor plan: rooms {missing} have no category")

    @property
    def room_ids(self) -> list[int]:
        """The room ids present, ascending."""
        return sorted(int(r) for r in np.unique(self.rooms) if r != 0)

    def pixel_to_world(self, row: float, col: float) -> tuple[float, float]:
        """World (x, y) of the centre of pixel (row, col) (row 0 is the top)."""
        h = self.free.shape[0]
        return (self.origin[0] + (col + 0.5) * self.resolution, self.origin[1] + (h - 1 - row + 0.5) * self.resolution)

    def world_to_pixel(self, x: float, y: float) -> tuple[int, int]:
        """The (row, col) of the pixel holding world point (x, y)."""
        h = self.free.shape[0]
        col = int(math.floor((x - self.origin[0]) / self.resolution))
        row = h - 1 - int(math.floor((y - self.origin[1]) / self.resolution))
        return row, col

    def room_at(self, x: float, y: float) -> int:
        """The room id at (x, y), or of the nearest room when (x, y) is on a door line or wall."""
        row, col = self.world_to_pixel(x, y)
        h, w = self.rooms.shape
        row, col = min(max(row, 0), h - 1), min(max(col, 0), w - 1)
        return int(self._nearest_room[row, col])

    @property
    def _nearest_room(self) -> np.ndarray:
        cached = self.__dict__.get("_nearest_cache")
        if cached is None:
            idx = ndimage.distance_transform_edt(self.rooms == 0, return_distances=False, return_indices=True)
            cached = self.rooms[idx[0], idx[1]]
            object.__setattr__(self, "_nearest_cache", cached)
        return cached


def floor_plan_from_images(
    map_png: str | Path,
    rooms_png: str | Path,
    resolution: float = 0.05,
    categories: Mapping[int, str] | Sequence[str] | None = None,
    seed: int = 0,
    min_room_pixels: int = 100,
) -> FloorPlan:
    """A floor plan from a plain map image and its room segmentation image.

    The images follow the shared ``rooms/`` benchmark: in the map, pixels
    > 250 are free; in the segmentation image, door lines are drawn black and
    rooms are the 8-connected components of pixels > 250 larger than
    ``min_room_pixels``.

    Args:
        map_png: the map (8-bit grey).
        rooms_png: the same map with every doorway closed by a black line.
        resolution: metres per pixel.
        categories: a mapping room id -> category, or a list of category names
            to draw from (see :func:`assign_categories`); default
            :data:`DEFAULT_CATEGORIES`.
        seed: seeds the category draw.
        min_room_pixels: smaller components are not rooms.

    Raises:
        PlaceError: an image is missing or unreadable, or the two differ in size.
    """
    grey = _read_grey(map_png)
    seg = _read_grey(rooms_png)
    if grey.shape != seg.shape:
        raise PlaceError(f"{rooms_png}: size {seg.shape[::-1]} differs from the map {map_png} {grey.shape[::-1]}")
    n, lab, stats, _ = cv2.connectedComponentsWithStats((seg > 250).astype(np.uint8), connectivity=8)
    rooms = np.zeros(lab.shape, np.int32)
    next_id = 1
    for comp in range(1, n):
        if stats[comp, cv2.CC_STAT_AREA] > min_room_pixels:
            rooms[lab == comp] = next_id
            next_id += 1
    if next_id == 1:
        raise PlaceError(f"{rooms_png}: no room found (rooms are white regions > {min_room_pixels} pixels)")
    free = (grey > 250) & ((rooms > 0) | (seg <= 250))
    # Free pixels outside any room that are not door lines (specks) stay free only if they touch a room.
    if isinstance(categories, Mapping):
        cats = dict(categories)
    else:
        # The room with the most doorways is the hub: it gets the first name (a corridor).
        bare = FloorPlan(free=free, rooms=rooms, resolution=float(resolution), origin=(0.0, 0.0), categories={r: "" for r in range(1, next_id)})
        degree = {r: 0 for r in range(1, next_id)}
        for pair in room_adjacency(bare):
            for r in pair:
                degree[r] += 1
        hub = max(degree, key=lambda r: (degree[r], int((rooms == r).sum())))
        cats = assign_categories(rooms, list(categories) if categories else list(DEFAULT_CATEGORIES), seed=seed, first=hub)
    return FloorPlan(free=free, rooms=rooms, resolution=float(resolution), origin=(0.0, 0.0), categories=cats)


def floor_plan_from_rooms(
    free: np.ndarray,
    labels: np.ndarray,
    names: Sequence[str],
    resolution: float,
    origin: Sequence[float] = (0.0, 0.0),
    categories: Mapping[str, str] | None = None,
) -> FloorPlan:
    """A floor plan from a room map (label i = ``names[i-1]``), e.g. a world's areas.

    A room's category is ``categories[name]`` when given, else its name
    without trailing digits (``office2`` -> ``office``).
    """
    cats = {}
    for i, name in enumerate(names, start=1):
        given = (categories or {}).get(name)
        cats[i] = given if given else (name.rstrip("0123456789") or name)
    rooms = np.where(np.isin(labels, list(cats)), labels, 0).astype(np.int32)
    return FloorPlan(free=np.asarray(free, bool), rooms=rooms, resolution=float(resolution), origin=(float(origin[0]), float(origin[1])), categories=cats)


def assign_categories(rooms: np.ndarray, names: Sequence[str], seed: int = 0, first: int | None = None) -> dict[int, str]:
    """Give each room a category: room ``first`` (default the largest) gets the first name.

    The others draw from the remaining names so that each name is used about
    equally (at least one name is repeated whenever there are more rooms than
    names, which the MST splitting of paper 001 must then tell apart).

    Args:
        rooms: the room-label image (0 = no room).
        names: category names; the first goes to the largest room.
        seed: seeds the draw.
        first: the room that gets ``names[0]`` (default: the largest).

    Raises:
        PlaceError: ``names`` is empty.
    """
    if not names:
        raise PlaceError("no place category names given")
    ids, counts = np.unique(rooms[rooms > 0], return_counts=True)
    order = [int(i) for i in ids[np.argsort(-counts, kind="stable")]]
    if first is not None and first in order:
        order.remove(first)
        order.insert(0, first)
    rng = np.random.default_rng(seed)
    rest = list(names[1:]) or [names[0]]
    pool: list[str] = []
    out = {order[0]: names[0]} if order else {}
    for room in order[1:]:
        if not pool:
            pool = list(rng.permutation(rest))
        out[room] = str(pool.pop())
    return out


def room_adjacency(plan: FloorPlan, door_gap_m: float = 0.3) -> set[frozenset[int]]:
    """Pairs of rooms that share a doorway (the ground truth for ANG edges).

    Two rooms are adjacent when a free stretch outside every room (a door
    line) touches both, or when they touch each other directly.

    Args:
        plan: the floor plan.
        door_gap_m: how far (metres) a door line may be from a room it serves.
    """
    doors = plan.free & (plan.rooms == 0)
    n, lab = cv2.connectedComponents(doors.astype(np.uint8), connectivity=8)
    radius = max(1, int(round(door_gap_m / plan.resolution)))
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    pairs: set[frozenset[int]] = set()
    for comp in range(1, n):
        ys, xs = np.nonzero(lab == comp)
        y0, y1 = max(ys.min() - radius, 0), ys.max() + radius + 1
        x0, x1 = max(xs.min() - radius, 0), xs.max() + radius + 1
        patch = cv2.dilate((lab[y0:y1, x0:x1] == comp).astype(np.uint8), kernel) > 0
        touched = sorted(set(np.unique(plan.rooms[y0:y1, x0:x1][patch]).tolist()) - {0})
        for i, a in enumerate(touched):
            for b in touched[i + 1 :]:
                pairs.add(frozenset((a, b)))
    return pairs


@dataclass(frozen=True)
class Tour:
    """A robot trajectory: poses and the true room of each.

    Attributes:
        poses: float array (N, 3) of x, y, theta (metres, radians, map frame).
        rooms: int array (N,) true room id of each pose.
        step: metres between successive poses.
    """

    poses: np.ndarray
    rooms: np.ndarray
    step: float

    def __len__(self) -> int:
        return int(self.poses.shape[0])


def plan_tour(
    plan: FloorPlan,
    step: float = 0.1,
    seed: int = 0,
    wander: int = 2,
    clearance_m: float = 0.35,
    max_rooms: int | None = None,
    start_room: int | None = None,
    sway: float = 0.7,
    radius_m: float = 0.15,
) -> Tour:
    """A tour that visits every reachable room of ``plan``.

    Rooms are visited depth first over the doorway graph from ``start_room``
    (default: the largest); in each room the robot drives to its most open
    point and to ``wander`` random open points.  Legs between waypoints are
    shortest paths on the free mask, penalised near walls.  The heading is the
    direction of travel plus a slow sway of up to ``sway`` radians, so the
    camera sees the room's walls from several sides.

    The robot is a disc of ``radius_m``: it keeps that far from every wall,
    so it does not slip through a gap in a scanned wall narrower than itself,
    and it plans on cells of about 0.1 m that are free only when every pixel
    in them is (a wall one pixel thick still stops it), without cutting a
    corner between two wall cells.  A waypoint it cannot reach is skipped and
    the tour goes on from where it stands.

    Raises:
        PlaceError: ``step`` is not positive, or no room can be reached.
    """
    if not step > 0:
        raise PlaceError(f"tour step must be > 0 m, got {step}")
    rng = np.random.default_rng(seed)
    res = plan.resolution
    stride = max(1, int(round(0.1 / res)))  # plan on ~0.1 m cells: fast and smooth enough
    free_small = _free_cells(plan.free, stride)
    rooms_small = plan.rooms[::stride, ::stride]
    clearance = ndimage.distance_transform_edt(free_small) * res * stride
    graph = _grid_graph(free_small & (clearance >= radius_m), clearance, clearance_m)
    adjacency = room_adjacency(plan)
    sizes = {r: int((rooms_small == r).sum()) for r in plan.room_ids}
    reachable = [r for r in plan.room_ids if sizes[r] > 0]
    if not reachable:
        raise PlaceError("floor plan: no room is large enough to drive in")
    start = start_room if start_room is not None else max(reachable, key=lambda r: sizes[r])
    order = _dfs_rooms(start, adjacency, reachable)
    if max_rooms is not None:
        order = order[:max_rooms]
    waypoints: list[tuple[int, int, int]] = []  # (row, col, room) on the small grid
    for room in order:
        mask = (rooms_small == room) & free_small
        if not mask.any():
            continue
        inner = np.where(mask, clearance, 0.0)
        r, c = np.unravel_index(int(np.argmax(inner)), inner.shape)
        pts = [(int(r), int(c))]
        open_pts = np.argwhere(inner >= min(clearance_m * 1.5, inner.max() * 0.6))
        for _ in range(wander):
            if len(open_pts):
                rr, cc = open_pts[rng.integers(len(open_pts))]
                pts.append((int(rr), int(cc)))
        pts.append((int(r), int(c)))
        waypoints.extend((rr, cc, room) for rr, cc in pts)
    shape = free_small.shape
    cells: list[int] = []
    a = None  # where the robot stands
    for r1, c1, _ in waypoints:
        b = r1 * shape[1] + c1
        if a is None:
            a = b
            continue
        if a == b:
            continue
        _, pred = dijkstra(graph, directed=False, indices=a, return_predecessors=True, limit=np.inf)
        if pred[b] < 0:
            continue  # unreachable waypoint (a closed-off room, or one the robot does not fit into): skip it
        leg = [b]
        while leg[-1] != a:
            leg.append(int(pred[leg[-1]]))
        leg.reverse()
        cells.extend(leg if not cells else leg[1:])
        a = b
    if len(cells) < 2:
        raise PlaceError("floor plan: the tour found no path between rooms (are the doorways open in the map?)")
    rows, cols = np.divmod(np.asarray(cells), shape[1])
    xy = np.array([plan.pixel_to_world(r * stride + (stride - 1) / 2, c * stride + (stride - 1) / 2) for r, c in zip(rows, cols)])
    xy = _smooth(xy, 5)
    samples = _resample(xy, step)
    d = np.gradient(samples, axis=0)
    heading = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    heading = _smooth(heading[:, None], 15)[:, 0]
    phase = rng.uniform(0, 2 * np.pi)
    s = np.arange(len(samples)) * step
    theta = heading + sway * np.sin(2 * np.pi * s / 6.0 + phase)
    theta = (theta + np.pi) % (2 * np.pi) - np.pi
    rooms = np.array([plan.room_at(x, y) for x, y in samples], dtype=np.int32)
    return Tour(poses=np.column_stack([samples, theta]), rooms=rooms, step=step)


# ----------------------------------------------------------------------------- frames

# Element kinds and, per category, how often each is drawn (relative weights),
# the wall brightness and the element size range (fraction of frame height).
_ELEMENTS = ("hline", "door", "desk", "shelf", "text", "circle", "tiles", "grid", "poster", "dots", "diagonal", "box")

_STYLES: dict[str, dict] = {
    "corridor": dict(w=dict(hline=6, door=5, poster=1, box=1, diagonal=1), wall=185, size=(0.3, 0.9)),
    "office": dict(w=dict(desk=4, shelf=3, text=4, poster=2, door=1, box=1), wall=160, size=(0.15, 0.5)),
    "laboratory": dict(w=dict(circle=4, grid=3, box=3, desk=2, diagonal=2, text=1), wall=140, size=(0.1, 0.45)),
    "kitchen": dict(w=dict(tiles=4, box=3, circle=2, shelf=2, hline=1), wall=200, size=(0.15, 0.5)),
    "bathroom": dict(w=dict(tiles=6, circle=2, box=1, door=1), wall=220, size=(0.15, 0.6)),
    "meetingRoom": dict(w=dict(desk=2, poster=4, circle=2, dots=3, hline=1), wall=170, size=(0.2, 0.7)),
    "printerArea": dict(w=dict(box=6, text=2, shelf=2, dots=1, door=1), wall=150, size=(0.2, 0.6)),
}


def _style(category: str) -> dict:
    if category in _STYLES:
        return _STYLES[category]
    # An unknown category gets a stable style of its own, drawn from its name.
    rng = np.random.default_rng(abs(hash_name(category)))
    kinds = rng.choice(len(_ELEMENTS), size=4, replace=False)
    return dict(w={_ELEMENTS[k]: int(rng.integers(1, 6)) for k in kinds}, wall=int(rng.integers(130, 220)), size=(0.15, 0.6))


def hash_name(name: str) -> int:
    """A stable (process-independent) hash of a name, for seeding."""
    h = 1469598103934665603
    for ch in name.encode():
        h = ((h ^ ch) * 1099511628211) % (1 << 61)
    return h


class SceneRenderer:
    """Renders the frame a robot's camera sees at a pose.

    Args:
        plan: the floor plan (rooms and their categories).
        size: frame (width, height) in pixels.
        seed: seeds the per-frame lighting, blur and noise.
        world_seed: seeds the room panoramas: the same world_seed gives the
            same rooms (a robot revisiting a building); another one, a
            different building with rooms of the same categories.
        lighting: amplitude of the lighting change in [0, 1].
        noise: standard deviation of the pixel noise (grey levels).
    """

    def __init__(self, plan: FloorPlan, size: tuple[int, int] = (640, 480), seed: int = 0, world_seed: int = 0, lighting: float = 0.35, noise: float = 6.0):
        w, h = size
        if w < 32 or h < 32:
            raise PlaceError(f"frame size must be at least 32x32, got {w}x{h}")
        self.plan = plan
        self.size = (int(w), int(h))
        self.seed = int(seed)
        self.world_seed = int(world_seed)
        self.lighting = float(lighting)
        self.noise = float(noise)
        self._panoramas: dict[int, np.ndarray] = {}
        self._centres: dict[int, tuple[float, float, float]] = {}

    def panorama(self, room: int) -> np.ndarray:
        """The room's 360-degree panorama (height x 4*width, grey), drawn once."""
        pano = self._panoramas.get(room)
        if pano is None:
            pano = _draw_panorama(self.plan.categories[room], self.size, self.world_seed * 1_000_003 + room)
            self._panoramas[room] = pano
        return pano

    def render(self, pose: Sequence[float], room: int | None = None, frame_index: int = 0) -> np.ndarray:
        """The grey frame (height x width, uint8) seen from ``pose`` = (x, y, theta).

        Args:
            pose: robot pose in the map frame.
            room: the room the robot is in (default: looked up from the pose).
            frame_index: varies the lighting and noise between frames.
        """
        x, y, theta = float(pose[0]), float(pose[1]), float(pose[2])
        room = self.plan.room_at(x, y) if room is None else int(room)
        pano = self.panorama(room)
        w, h = self.size
        cx, cy, radius = self._centre(room)
        dist = math.hypot(x - cx, y - cy) / max(radius, 1e-6)
        zoom = 1.0 + 0.6 * min(dist, 1.0)
        pw = pano.shape[1]
        centre_col = ((theta % (2 * math.pi)) / (2 * math.pi)) * pw
        # Affine map from the frame to the (wrapped) panorama: zoom about the centre, small vertical shift.
        rng = np.random.default_rng((self.seed * 7_919 + frame_index * 104_729 + room) & 0xFFFFFFFF)
        shift = rng.uniform(-0.05, 0.05) * h
        # Frame pixel (u, v) shows panorama column centre + (u - w/2)/zoom; the panorama is wrapped
        # by w columns on each side so that the view never leaves it.
        m = np.array([[1 / zoom, 0, centre_col - w / (2 * zoom) + w], [0, 1 / zoom, h / 2 - h / (2 * zoom) + shift]], np.float32)
        wrapped = np.hstack([pano[:, -w:], pano, pano[:, :w]])
        frame = cv2.warpAffine(wrapped, m, (w, h), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_REFLECT)
        return self._light(frame, rng)

    def _centre(self, room: int) -> tuple[float, float, float]:
        c = self._centres.get(room)
        if c is None:
            rows, cols = np.nonzero(self.plan.rooms == room)
            cx, cy = self.plan.pixel_to_world(rows.mean(), cols.mean())
            radius = math.sqrt(len(rows) / math.pi) * self.plan.resolution
            c = (cx, cy, radius)
            self._centres[room] = c
        return c

    def _light(self, frame: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        h, w = frame.shape
        a = self.lighting
        img = frame.astype(np.float32) / 255.0
        gamma = math.exp(rng.uniform(-a, a))
        img = img**gamma
        gain = 1.0 + rng.uniform(-a, a)
        gx, gy = rng.uniform(-a, a, size=2)
        ramp = 1.0 + gx * (np.linspace(-0.5, 0.5, w)[None, :]) + gy * (np.linspace(-0.5, 0.5, h)[:, None])
        img = img * gain * ramp * 255.0
        if rng.random() < 0.5:
            img = cv2.GaussianBlur(img, (0, 0), rng.uniform(0.5, 1.5))
        img = img + rng.normal(0.0, self.noise, size=img.shape).astype(np.float32)
        return np.clip(img, 0, 255).astype(np.uint8)


def _draw_panorama(category: str, size: tuple[int, int], seed: int) -> np.ndarray:
    w, h = size
    pw = 4 * w
    rng = np.random.default_rng(seed & 0xFFFFFFFF)
    style = _style(category)
    pano = np.full((h, pw), style["wall"], np.uint8)
    # A floor band and a soft vertical shading: every room has them, so they carry no label.
    floor_y = int(h * rng.uniform(0.72, 0.8))
    pano[floor_y:, :] = int(style["wall"] * 0.55)
    kinds = list(style["w"])
    weights = np.array([style["w"][k] for k in kinds], float)
    weights /= weights.sum()
    lo, hi = style["size"]
    n = int(rng.integers(28, 40))
    for _ in range(n):
        kind = kinds[int(rng.choice(len(kinds), p=weights))]
        s = rng.uniform(lo, hi) * h
        x = rng.uniform(0, pw)
        y = rng.uniform(0.15 * h, floor_y)
        tone = int(rng.integers(20, 236))
        _draw_element(pano, kind, x, y, s, tone, rng, floor_y)
    return cv2.GaussianBlur(pano, (0, 0), 0.8)


def _draw_element(img: np.ndarray, kind: str, x: float, y: float, s: float, tone: float, rng: np.random.Generator, floor_y: int) -> None:
    h, pw = img.shape
    xi, yi, si = int(x), int(y), max(int(s), 4)
    t = max(1, int(rng.integers(1, 4)))
    if kind == "hline":
        length = int(s * rng.uniform(2, 6))
        for k in range(int(rng.integers(1, 4))):
            yy = yi + k * int(rng.integers(4, 12))
            cv2.line(img, (xi, yy), (xi + length, yy), tone, t)
    elif kind == "door":
        dw, dh = int(si * 0.45), int(min(floor_y - 5, si * 1.4))
        top = max(floor_y - dh, 0)
        cv2.rectangle(img, (xi, top), (xi + dw, floor_y), tone, -1)
        cv2.rectangle(img, (xi - 3, top - 3), (xi + dw + 3, floor_y), 255 - tone, 3)
        cv2.circle(img, (xi + dw - 6, (top + floor_y) // 2), 3, 255 - tone, -1)
    elif kind == "desk":
        top = min(floor_y - si // 3, h - 1)
        cv2.rectangle(img, (xi, top), (xi + int(si * 1.5), top + max(si // 10, 3)), tone, -1)
        for lx in (xi + 3, xi + int(si * 1.5) - 6):
            cv2.line(img, (lx, top), (lx, floor_y), tone, 3)
        cv2.rectangle(img, (xi + si // 3, top - si // 2), (xi + si // 3 + si // 2, top - 4), 255 - tone, 2)
    elif kind == "shelf":
        sw, sh = int(si * 0.8), int(si * 1.3)
        cv2.rectangle(img, (xi, yi - sh // 2), (xi + sw, yi + sh // 2), tone, 2)
        for k in range(1, 4):
            yy = yi - sh // 2 + k * sh // 4
            cv2.line(img, (xi, yy), (xi + sw, yy), tone, 2)
            bx = xi + 3
            while bx < xi + sw - 4:
                bw = int(rng.integers(3, 8))
                cv2.rectangle(img, (bx, yy - int(rng.integers(6, max(sh // 4 - 2, 8)))), (bx + bw, yy - 1), int(rng.integers(0, 256)), -1)
                bx += bw + 1
    elif kind == "text":
        for k in range(int(rng.integers(2, 6))):
            word = "".join(chr(int(c)) for c in rng.integers(65, 91, size=int(rng.integers(3, 9))))
            cv2.putText(img, word, (xi, yi + k * int(s * 0.25 + 8)), cv2.FONT_HERSHEY_SIMPLEX, max(s / 120, 0.3), tone, 1, cv2.LINE_AA)
    elif kind == "circle":
        cv2.circle(img, (xi, yi), si // 2, tone, t + 1)
        if rng.random() < 0.5:
            cv2.circle(img, (xi, yi), si // 4, 255 - tone, -1)
    elif kind == "tiles":
        step = max(int(rng.integers(8, 18)), 4)
        x1, y1 = xi + int(s * 2), min(yi + si, h - 1)
        for xx in range(xi, x1, step):
            cv2.line(img, (xx, yi), (xx, y1), tone, 1)
        for yy in range(yi, y1, step):
            cv2.line(img, (xi, yy), (x1, yy), tone, 1)
    elif kind == "grid":
        cv2.rectangle(img, (xi, yi), (xi + si, yi + si), tone, 2)
        n = int(rng.integers(3, 6))
        for k in range(1, n):
            cv2.line(img, (xi + k * si // n, yi), (xi + k * si // n, yi + si), tone, 1)
            cv2.line(img, (xi, yi + k * si // n), (xi + si, yi + k * si // n), tone, 1)
    elif kind == "poster":
        pw_, ph = int(si * 0.8), si
        cv2.rectangle(img, (xi, yi - ph // 2), (xi + pw_, yi + ph // 2), tone, -1)
        pts = rng.integers(0, max(pw_, 2), size=(4, 2)) + [xi, yi - ph // 2]
        cv2.fillConvexPoly(img, pts.astype(np.int32), 255 - tone)
    elif kind == "dots":
        for _ in range(int(rng.integers(6, 16))):
            cv2.circle(img, (xi + int(rng.integers(0, si * 2)), yi + int(rng.integers(-si // 2, si // 2 + 1))), int(rng.integers(2, 5)), tone, -1)
    elif kind == "diagonal":
        for k in range(int(rng.integers(2, 6))):
            cv2.line(img, (xi + k * 10, yi), (xi + k * 10 + si, yi + si), tone, t)
    elif kind == "box":
        bw, bh = int(si * rng.uniform(0.6, 1.4)), int(si * rng.uniform(0.5, 1.0))
        top = max(floor_y - bh, 0) if rng.random() < 0.7 else yi
        cv2.rectangle(img, (xi, top), (xi + bw, top + bh), tone, -1)
        cv2.rectangle(img, (xi + bw // 5, top + bh // 5), (xi + bw // 2, top + bh // 3), 255 - tone, -1)


# ----------------------------------------------------------------------------- trajectory files


def write_trajectory(folder: str | Path, tour: Tour, renderer: SceneRenderer, speed: float = 0.5) -> Path:
    """Write ``tour`` with its frames as a trajectory folder (format:
    :func:`perception.trajectory.write_frames`, with the true room and category of each
    frame), timed as driven at ``speed`` m/s.

    Returns:
        the path of ``trajectory.csv``.
    """
    times = [i * tour.step / speed for i in range(len(tour.poses))]
    frames = (renderer.render(pose, int(room), frame_index=i) for i, (pose, room) in enumerate(zip(tour.poses, tour.rooms)))
    return write_frames(folder, times, tour.poses, frames, [int(r) for r in tour.rooms],
                        [renderer.plan.categories[int(r)] for r in tour.rooms])


# ----------------------------------------------------------------------------- helpers


def _read_grey(path: str | Path) -> np.ndarray:
    if not Path(path).is_file():  # OpenCV would log a warning of its own
        raise PlaceError(f"{path}: no such image file")
    img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if img is None:
        raise PlaceError(f"{path}: not a readable image")
    return img


def _free_cells(free: np.ndarray, stride: int) -> np.ndarray:
    """The free mask on cells of ``stride`` x ``stride`` pixels: a cell is free only when all its pixels are.

    (Taking every ``stride``-th pixel instead drops every wall thinner than a cell that falls
    between two samples: the robot would drive through it.)  Cells cut by the edge of the map are
    padded as walls, and the result has the shape of ``free[::stride, ::stride]``.
    """
    if stride == 1:
        return free.astype(bool)
    h, w = free.shape
    hs, ws = -(-h // stride), -(-w // stride)
    pad = np.zeros((hs * stride, ws * stride), bool)
    pad[:h, :w] = free
    return pad.reshape(hs, stride, ws, stride).all(axis=(1, 3))


def _grid_graph(free: np.ndarray, clearance: np.ndarray, clearance_m: float):
    """8-connected graph over free cells; stepping near walls costs more; a diagonal step needs
    both cells beside it free (no corner cut between two wall cells)."""
    h, w = free.shape
    idx = np.arange(h * w).reshape(h, w)
    penalty = 1.0 + 4.0 * np.clip(clearance_m / np.maximum(clearance, 1e-3) - 1.0, 0.0, 10.0)
    rows, cols, data = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        ra, rb = slice(0, h - dr), slice(dr, h)
        ca, cb = (slice(0, w - dc), slice(dc, w)) if dc >= 0 else (slice(-dc, w), slice(0, w + dc))
        ok = free[ra, ca] & free[rb, cb]
        if dr and dc:
            ok &= free[rb, ca] & free[ra, cb]
        rows.append(idx[ra, ca][ok])
        cols.append(idx[rb, cb][ok])
        data.append(math.hypot(dr, dc) * 0.5 * (penalty[ra, ca][ok] + penalty[rb, cb][ok]))
    r, c, d = np.concatenate(rows), np.concatenate(cols), np.concatenate(data)
    return coo_matrix((d, (r, c)), shape=(h * w, h * w)).tocsr()


def _dfs_rooms(start: int, adjacency: set[frozenset[int]], rooms: Iterable[int]) -> list[int]:
    rooms = set(rooms)
    nbrs: dict[int, list[int]] = {r: [] for r in rooms}
    for pair in adjacency:
        a, b = tuple(pair)
        if a in rooms and b in rooms:
            nbrs[a].append(b)
            nbrs[b].append(a)
    order: list[int] = []
    seen: set[int] = set()

    def visit(r: int) -> None:
        seen.add(r)
        order.append(r)
        for n in sorted(nbrs[r]):
            if n not in seen:
                visit(n)
                order.append(r)  # come back through the parent, as a robot would

    visit(start)
    for r in sorted(rooms - seen):  # rooms without a known doorway: try them anyway
        order.append(r)
    # Consecutive duplicates collapse (a leaf's parent re-entered twice in a row).
    return [r for i, r in enumerate(order) if i == 0 or order[i - 1] != r]


def _smooth(a: np.ndarray, k: int) -> np.ndarray:
    if len(a) < 3 or k < 2:
        return a
    k = min(k, len(a))
    kernel = np.ones(k) / k
    pad = k // 2
    padded = np.pad(a, ((pad, k - 1 - pad), (0, 0)), mode="edge")
    return np.column_stack([np.convolve(padded[:, j], kernel, mode="valid") for j in range(a.shape[1])])


def _resample(xy: np.ndarray, step: float) -> np.ndarray:
    seg = np.hypot(*np.diff(xy, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return xy[:1]
    at = np.arange(0.0, s[-1], step)
    return np.column_stack([np.interp(at, s, xy[:, 0]), np.interp(at, s, xy[:, 1])])
