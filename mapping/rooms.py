"""The Room Map Builder (paper 000, sec. III-A): areas of the metric map from area tags.

A wall line is drawn across each tagged door; then the free space is split into areas,
one per area tag, by :mod:`mapping.regions`: basins of clearance merged into regions
where no neck divides them; each tag takes the region it stands in, wherever in it it
stands (near a wall, in a corner, in a doorway), as far as its basins are of the tag's
kind (open floor, or passage); a region holding several tags is split between them at
the narrowest passage or half-way; the leftover free space (untagged regions) goes,
pixel by pixel, to the area it reaches by the widest way. Free space that no tag can reach (another piece between walls
and door lines) belongs to no area (label 0). ``method="watershed"`` keeps the earlier
method (a watershed of the negated clearance seeded at the tags' pixels) as the
benchmark's baseline.

Door convention (shared with the object handler): a door's pose ``(x, y, theta)`` has
``theta`` the direction the door FACES (the normal of its leaf, the way one walks through
it); the wall line runs perpendicular to ``theta`` through ``(x, y)``, of length the
door's width plus :data:`DOOR_MARGIN` at each end, so that it reaches the jambs.

Incremental update: :func:`add_seed` adds one area tag to a built :class:`RoomMap`,
reusing its basins (they do not depend on the tags); only their assignment runs again.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np

from mapping.occupancy import MapError, OccupancyMap
from mapping.regions import Assignment, Basins, assign, basins, flood

__all__ = [
    "DOOR_MARGIN",
    "DoorLine",
    "door_line",
    "RoomMap",
    "build_room_map",
    "add_seed",
]

DOOR_MARGIN = 0.10
"""Metres added at each end of a door's wall line so that it reaches the door jambs."""

_ALT_SCALE_M = 0.0125
"""Metres of clearance per altitude step (255 steps cover ~3.2 m of clearance)."""

Point = tuple[float, float]
Progress = Callable[[str, float], None]


@dataclass(frozen=True)
class DoorLine:
    """A wall line closing a doorway, in metres (map frame).

    Attributes:
        name: the door's name (``door1``).
        p0: one end (x, y).
        p1: the other end (x, y).
    """

    name: str
    p0: Point
    p1: Point

    @classmethod
    def from_pose(cls, name: str, x: float, y: float, theta: float, width: float) -> "DoorLine":
        """The wall line of door ``name`` at pose (x, y, theta) of width ``width``."""
        p0, p1 = door_line(x, y, theta, width)
        return cls(name, p0, p1)


def door_line(x: float, y: float, theta: float, width: float) -> tuple[Point, Point]:
    """The wall line across a door: perpendicular to ``theta``, centred on (x, y).

    Args:
        x, y: the door's position (metres).
        theta: the direction the door faces (radians, counter-clockwise from x).
        width: the door's width (metres, > 0).

    Returns:
        The two ends of the line, ``width / 2 + DOOR_MARGIN`` from (x, y) each.

    Raises:
        MapError: a width that is not a positive number, or a non-finite pose.

    Examples:
        >>> door_line(1.0, 2.0, 0.0, 0.8)     # facing +x: the line runs along y
        ((1.0, 1.5), (1.0, 2.5))
    """
    for key, v in (("x", x), ("y", y), ("theta", theta), ("width", width)):
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            raise MapError(f"door: {key} must be a finite number, got {v!r}")
    if width <= 0:
        raise MapError(f"door: width must be > 0, got {width!r}")
    half = width / 2.0 + DOOR_MARGIN
    dx, dy = -math.sin(theta) * half, math.cos(theta) * half
    r = lambda v: round(v, 12) + 0.0  # noqa: E731 - tidy -0.0 and 1e-17 noise
    return (r(x - dx), r(y - dy)), (r(x + dx), r(y + dy))


@dataclass(frozen=True, eq=False)
class RoomMap:
    """The areas of a map: one label per pixel.

    Attributes:
        labels: int32 (H, W), same size and row order as the map image; 0 = no area,
            i = the area of the i-th seed (1-based).
        names: ``names[i - 1]`` is the area of label i.
        seeds: the (row, col) pixel of each seed, in label order.

    The remaining fields are the work :func:`add_seed` reuses (the free space with the
    door lines drawn in, its basins of clearance) and what the build reports (the
    regions the tags stand in); use :attr:`assignment` for the latter.
    """

    labels: np.ndarray
    names: list[str]
    seeds: list[tuple[int, int]] = field(default_factory=list)
    _free: np.ndarray | None = field(default=None, repr=False)
    _basins: Basins | None = field(default=None, repr=False)
    _assignment: Assignment | None = field(default=None, repr=False)

    @property
    def assignment(self) -> Assignment | None:
        """The regions each tag stands in, their sizes and clearances (None for a room
        map made by the earlier watershed method)."""
        return self._assignment

    @property
    def basins(self) -> Basins | None:
        """The tag-independent basins of clearance (None for the watershed method)."""
        return self._basins

    def area_at(self, row: int, col: int) -> str | None:
        """The area of pixel (row, col), or None (no area, or off the map)."""
        h, w = self.labels.shape
        if not (0 <= row < h and 0 <= col < w):
            return None
        lab = int(self.labels[row, col])
        return self.names[lab - 1] if lab > 0 else None

    def label_of(self, name: str) -> int:
        """The 1-based label of area ``name``.

        Raises:
            MapError: no area of that name.
        """
        try:
            return self.names.index(name) + 1
        except ValueError:
            raise MapError(f"room map: no area named {name!r}") from None

    def mask(self, name: str) -> np.ndarray:
        """bool (H, W): the pixels of area ``name``."""
        return self.labels == self.label_of(name)


# --------------------------------------------------------------------------- building
def _seed_pixels(m: OccupancyMap, seeds: Sequence[tuple[str, float, float]],
                 free: np.ndarray) -> tuple[list[str], list[tuple[int, int]]]:
    names: list[str] = []
    pixels: list[tuple[int, int]] = []
    for i, seed in enumerate(seeds):
        try:
            name, x, y = seed
        except (TypeError, ValueError):
            raise MapError(f"area tag {i + 1}: must be (name, x, y), got {seed!r}") from None
        if not isinstance(name, str) or not name:
            raise MapError(f"area tag {i + 1}: name must be a non-empty string, got {name!r}")
        if name in names:
            raise MapError(f"area tag {name!r}: two area tags with one name")
        for key, v in (("x", x), ("y", y)):
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                raise MapError(f"area tag {name!r}: {key} must be a finite number, got {v!r}")
        if not m.contains(x, y):
            raise MapError(f"area tag {name!r}: ({x}, {y}) is off the map "
                           f"({m.width} x {m.height} px at {m.resolution} m/px, origin "
                           f"{m.origin[0]}, {m.origin[1]})")
        r, c = m.world_to_pixel(x, y)
        if not m.free[r, c]:
            raise MapError(f"area tag {name!r}: ({x}, {y}) is inside a wall or unknown space")
        if not free[r, c]:
            raise MapError(f"area tag {name!r}: ({x}, {y}) lies on a door line")
        if (r, c) in pixels:
            other = names[pixels.index((r, c))]
            raise MapError(f"area tag {name!r}: on the same pixel as area tag {other!r}")
        names.append(name)
        pixels.append((r, c))
    return names, pixels


def _draw_doors(m: OccupancyMap, free: np.ndarray, doors: Iterable[DoorLine]) -> None:
    """Draw each door's line as wall (in place) on the uint8 free mask."""
    for d in doors:
        if not isinstance(d, DoorLine):
            raise MapError(f"door: expected a DoorLine, got {d!r}")
        ends = []
        for p in (d.p0, d.p1):
            x, y = p
            if not (math.isfinite(x) and math.isfinite(y)):
                raise MapError(f"door {d.name!r}: end {p} is not finite")
            # Continuous pixel coordinates, clipped far outside so cv2's int conversion is safe.
            col = (x - m.origin[0]) / m.resolution - 0.5
            row = m.height - 1 - ((y - m.origin[1]) / m.resolution - 0.5)
            lim = 4 * max(m.width, m.height)
            ends.append((int(round(min(max(col, -lim), lim) * 16)),
                         int(round(min(max(row, -lim), lim) * 16))))
        # 8-connected line: no 4-connected path (the flood's connectivity) crosses it.
        cv2.line(free, ends[0], ends[1], 0, thickness=1, lineType=cv2.LINE_8, shift=4)


def _altitude(free: np.ndarray, resolution: float) -> np.ndarray:
    """uint8 flooding altitude: 254 at walls, falling with clearance; 255 on walls."""
    dist = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_5)
    steps = dist * (resolution / _ALT_SCALE_M)
    np.minimum(steps, 254.0, out=steps)
    alt = (254.0 - steps).astype(np.uint8)
    alt[free == 0] = 255
    return alt


def _flood_pieces(alt: np.ndarray, pieces: np.ndarray, chosen: Sequence[int],
                  box: tuple[int, int, int, int], seeds: Sequence[tuple[int, int]],
                  seed_labels: Sequence[int], labels: np.ndarray) -> None:
    """Flood the pieces ``chosen`` (inside ``box`` = x, y, w, h) from their seed pixels,
    writing the result into ``labels`` on the pixels of those pieces only."""
    x0, y0, bw, bh = box
    r0, c0, r1, c1 = y0, x0, y0 + bh, x0 + bw
    inside = np.isin(pieces[r0:r1, c0:c1], np.asarray(chosen, np.int32))
    markers = np.zeros(inside.shape, np.int32)
    for (r, c), lab in zip(seeds, seed_labels):
        markers[r - r0, c - c0] = lab
    part = flood(alt[r0:r1, c0:c1], inside, markers)
    labels[r0:r1, c0:c1][inside] = part[inside]


def _union_box(stats: np.ndarray, chosen: Iterable[int]) -> tuple[int, int, int, int]:
    boxes = np.asarray([stats[p, :4] for p in chosen], np.int64)
    x0, y0 = int(boxes[:, 0].min()), int(boxes[:, 1].min())
    x1 = int((boxes[:, 0] + boxes[:, 2]).max())
    y1 = int((boxes[:, 1] + boxes[:, 3]).max())
    return x0, y0, x1 - x0, y1 - y0


def build_room_map(
    m: OccupancyMap,
    seeds: Sequence[tuple[str, float, float]],
    doors: Iterable[DoorLine] = (),
    *,
    door_mask: np.ndarray | None = None,
    progress: Progress | None = None,
    method: str = "regions",
) -> RoomMap:
    """Split the free space of ``m`` into areas, one per area tag.

    Args:
        m: the occupancy map (only its free pixels can belong to an area).
        seeds: area tags ``(name, x, y)`` in metres, map frame; label i is ``seeds[i-1]``.
        doors: door lines drawn in as walls before the watershed.
        door_mask: optional bool (H, W) of extra pixels to treat as wall (doorways known
            as pixels rather than lines).
        progress: called as ``progress(stage, fraction_done)`` between stages.
        method: ``"regions"`` (default, see the module doc) or ``"watershed"`` (the
            earlier method, kept as a baseline).

    Returns:
        The :class:`RoomMap`; every free pixel a tag can reach (without crossing a wall
        or a door line) carries the label of one tag; the rest is 0. Door-line pixels
        are 0.

    Raises:
        MapError: a tag off the map, inside a wall or on a door line, two tags with one
            name, or a malformed door.

    Examples:
        >>> import numpy as np
        >>> from mapping.occupancy import from_image
        >>> img = np.full((5, 9), 255, np.uint8); img[:, 4] = 0; img[2, 4] = 255
        >>> rm = build_room_map(from_image(img, resolution=1.0), [("a", 1.5, 2.5), ("b", 7.5, 2.5)])
        >>> rm.area_at(0, 0), rm.area_at(0, 8)
        ('a', 'b')
    """
    report = progress or (lambda stage, frac: None)
    free = m.free.astype(np.uint8)
    _draw_doors(m, free, doors)
    if door_mask is not None:
        dm = np.asarray(door_mask)
        if dm.shape != free.shape:
            raise MapError(f"door_mask: shape {dm.shape} differs from the map's {free.shape}")
        free[dm.astype(bool)] = 0
    names, pixels = _seed_pixels(m, seeds, free)
    report("doors drawn", 0.1)
    if method == "watershed":
        return _build_watershed(m, free, names, pixels, report)
    if method != "regions":
        raise MapError(f"room map: method must be 'regions' or 'watershed', got {method!r}")
    b = basins(free, m.resolution, m.free & (free == 0))
    report("basins of clearance", 0.7)
    return _from_basins(b, free, names, pixels, report)


def _from_basins(b: Basins, free: np.ndarray, names: list[str], pixels: list[tuple[int, int]],
                 report: Progress) -> RoomMap:
    a = assign(b, pixels)
    labels = a.labels
    labels[free == 0] = 0
    report("done", 1.0)
    return RoomMap(labels=labels, names=names, seeds=pixels, _free=free, _basins=b,
                   _assignment=a)


def _build_watershed(m: OccupancyMap, free: np.ndarray, names: list[str],
                     pixels: list[tuple[int, int]], report: Progress) -> RoomMap:
    """The earlier method (kept as the benchmark's baseline): a watershed of the negated
    clearance seeded by the tags' pixels."""
    n, pieces, stats, _ = cv2.connectedComponentsWithStats(free, connectivity=4,
                                                           ltype=cv2.CV_32S)
    report("free space split into pieces", 0.25)
    alt = _altitude(free, m.resolution)
    report("distance transform", 0.4)

    by_piece: dict[int, list[int]] = {}
    for i, (r, c) in enumerate(pixels):
        by_piece.setdefault(int(pieces[r, c]), []).append(i)
    multi = [p for p, idx in by_piece.items() if len(idx) > 1]
    # Pieces with one tag: a lookup table fills them all in one pass.
    lut = np.zeros(n, np.int32)
    for p, idx in by_piece.items():
        if len(idx) == 1:
            lut[p] = idx[0] + 1
    labels = lut[pieces]
    report("single-tag pieces filled", 0.5)
    if multi:
        big = sum(int(stats[p, cv2.CC_STAT_AREA]) for p in multi)
        if big > 0.3 * free.size:
            groups = [multi]
        else:
            groups = [[p] for p in multi]
        for k, group in enumerate(groups):
            idx = [i for p in group for i in by_piece[p]]
            _flood_pieces(alt, pieces, group, _union_box(stats, group),
                          [pixels[i] for i in idx], [i + 1 for i in idx], labels)
            report("watershed", 0.5 + 0.5 * (k + 1) / len(groups))
    labels[free == 0] = 0
    report("done", 1.0)
    return RoomMap(labels=labels, names=names, seeds=pixels, _free=free)


def add_seed(rm: RoomMap, m: OccupancyMap, name: str, x: float, y: float, *,
             copy: bool = True) -> RoomMap:
    """``rm`` with one more area tag, reusing the basins of clearance of the build.

    The basins do not depend on the tags, so only their assignment to the tags (a
    union-find over the basins' adjacency, plus a flat flood of a basin that now holds
    two tags) runs again. The result equals :func:`build_room_map` with the tag appended
    to the seeds.

    Args:
        rm: a room map made by :func:`build_room_map` or :func:`add_seed` on ``m``.
        m: the occupancy map ``rm`` was built from.
        name, x, y: the new area tag (metres, map frame).
        copy: kept for callers of the earlier API; the labels are always new.

    Raises:
        MapError: as :func:`build_room_map` for the new tag; a room map without its
            reusable work (not made by :func:`build_room_map`).
    """
    if rm._free is None or rm._basins is None:
        raise MapError("room map: cannot add a tag to a room map not made by build_room_map")
    if rm.labels.shape != (m.height, m.width):
        raise MapError(f"room map: shape {rm.labels.shape} differs from the map's "
                       f"{(m.height, m.width)}")
    if name in rm.names:
        raise MapError(f"area tag {name!r}: two area tags with one name")
    (new_name,), ((r, c),) = _seed_pixels(m, [(name, x, y)], rm._free)
    if (r, c) in rm.seeds:
        other = rm.names[rm.seeds.index((r, c))]
        raise MapError(f"area tag {name!r}: on the same pixel as area tag {other!r}")
    return _from_basins(rm._basins, rm._free, rm.names + [new_name], rm.seeds + [(r, c)],
                        lambda stage, frac: None)
