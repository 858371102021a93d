"""Object Handler (paper 000, IV): the vertices of each tagged object on the map, and the
pose from which the robot approaches it.

Conventions: an object's ``theta`` is the direction its front faces; its width ``w`` runs
across ``theta`` and its depth ``d`` along it.  Its footprint is the ``w x d`` rectangle
centred on (x, y).  Its approach pose is in front of it (along ``theta``), far enough for
the robot's radius to clear the object, facing back at it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import cv2
import numpy as np

from mapping.occupancy import OccupancyMap
from mapping.tags import ObjectTag

__all__ = ["Footprint", "footprint", "footprint_pixels", "approach_pose", "front_point"]


@dataclass(frozen=True)
class Footprint:
    """The four corners of an object on the map, counter-clockwise, metres.

    Attributes:
        name: the object's symbol.
        vertices: ((x, y), ...) front-right, front-left, back-left, back-right.
    """

    name: str
    vertices: tuple[tuple[float, float], ...]

    def bounds(self) -> tuple[float, float, float, float]:
        """(x0, y0, x1, y1) of the footprint."""
        xs = [v[0] for v in self.vertices]
        ys = [v[1] for v in self.vertices]
        return min(xs), min(ys), max(xs), max(ys)


def footprint(obj: ObjectTag) -> Footprint:
    """The object's rectangle from its pose and size.

    Examples:
        >>> from mapping.tags import ObjectTag
        >>> f = footprint(ObjectTag("desk1", "Desk", 1.0, 1.0, 0.0, (2.0, 1.0, 0.7)))
        >>> [tuple(round(c, 3) for c in v) for v in f.vertices]
        [(1.5, 0.0), (1.5, 2.0), (0.5, 2.0), (0.5, 0.0)]
    """
    w, d, _ = obj.size
    fx, fy = math.cos(obj.theta), math.sin(obj.theta)      # front direction (depth axis)
    lx, ly = -fy, fx                                         # left of the front (width axis)
    hw, hd = w / 2.0, d / 2.0
    corners = []
    for sd, sw in ((1, -1), (1, 1), (-1, 1), (-1, -1)):
        corners.append((obj.x + sd * hd * fx + sw * hw * lx, obj.y + sd * hd * fy + sw * hw * ly))
    return Footprint(obj.name, tuple(corners))


def footprint_pixels(fp: Footprint, m: OccupancyMap) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) of the map pixels the footprint covers (at least its centre's pixel).

    Only a window around the footprint is rasterised, so this costs what the object
    covers, not what the map holds.  Pixels off the map are dropped.
    """
    res = m.resolution
    ox, oy, _ = m.origin
    pts = np.array([[(x - ox) / res, m.height - (y - oy) / res] for x, y in fp.vertices])
    c0 = int(math.floor(pts[:, 0].min())) - 1
    r0 = int(math.floor(pts[:, 1].min())) - 1
    c1 = int(math.ceil(pts[:, 0].max())) + 1
    r1 = int(math.ceil(pts[:, 1].max())) + 1
    patch = np.zeros((r1 - r0 + 1, c1 - c0 + 1), np.uint8)
    shift = 4
    poly = np.rint((pts - [c0, r0]) * (1 << shift) - (1 << (shift - 1))).astype(np.int32)
    cv2.fillPoly(patch, [poly], 1, lineType=cv2.LINE_8, shift=shift)
    cx = float(np.mean([v[0] for v in fp.vertices]))
    cy = float(np.mean([v[1] for v in fp.vertices]))
    crow, ccol = m.world_to_pixel(cx, cy)
    if 0 <= crow - r0 < patch.shape[0] and 0 <= ccol - c0 < patch.shape[1]:
        patch[crow - r0, ccol - c0] = 1
    rr, cc = np.nonzero(patch)
    rr = rr + r0
    cc = cc + c0
    keep = (rr >= 0) & (rr < m.height) & (cc >= 0) & (cc < m.width)
    return rr[keep], cc[keep]


def front_point(obj: ObjectTag, distance: float, side: float = 1.0) -> tuple[float, float]:
    """The point ``distance`` metres beyond the object's front face (``side=-1``: its back)."""
    off = obj.size[1] / 2.0 + distance
    return (obj.x + side * off * math.cos(obj.theta), obj.y + side * off * math.sin(obj.theta))


def approach_pose(obj: ObjectTag, m: OccupancyMap, navigable: np.ndarray,
                  robot_radius: float = 0.2,
                  accept: Callable[[int, int], bool] | None = None) -> tuple[float, float, float] | None:
    """The free pose in front of ``obj``, facing it, where the robot (its radius clear) fits.

    Tries the front first, at increasing distances (robot radius + 0.1 m up to 1.5 m
    beyond the face, stopping at the first occupied pixel: never behind an obstacle),
    then the back, then the two flanks; failing those, the navigable pixel nearest the
    object within 3 m.

    Args:
        obj: the object.
        m: the map.
        navigable: bool (H, W), pixels where the robot's centre may be (the free space
            shrunk by the robot's radius, see :func:`mapping.freespace.navigable`).
        robot_radius: metres.
        accept: an extra test of a candidate pixel (row, col), e.g. "in the object's
            area", so the pose is never on the far side of a wall.

    Returns:
        (x, y, theta) with theta pointing at the object, or None when no navigable pixel
        lies within 3 m.
    """
    def ok(x: float, y: float) -> bool:
        if not m.contains(x, y):
            return False
        r, c = m.world_to_pixel(x, y)
        return bool(navigable[r, c]) and (accept is None or accept(r, c))

    step = max(m.resolution, 0.05)
    start = robot_radius + 0.1
    dists = np.arange(start, start + 1.5 + 1e-9, step)
    w, d, _ = obj.size
    for angle, half in ((0.0, d / 2), (math.pi, d / 2), (math.pi / 2, w / 2), (-math.pi / 2, w / 2)):
        a = obj.theta + angle
        ca, sa = math.cos(a), math.sin(a)
        for dist in dists:
            x, y = obj.x + (half + dist) * ca, obj.y + (half + dist) * sa
            if ok(x, y):
                return (x, y, _wrap(a + math.pi))
            if m.contains(x, y) and m.occupied[m.world_to_pixel(x, y)]:
                break           # something is in the way: this side is blocked
    # nearest navigable pixel within 3 m
    row, col = m.world_to_pixel(obj.x, obj.y)
    rad = int(math.ceil(3.0 / m.resolution))
    r0, r1 = max(row - rad, 0), min(row + rad + 1, m.height)
    c0, c1 = max(col - rad, 0), min(col + rad + 1, m.width)
    if r0 >= r1 or c0 >= c1:
        return None
    rr, cc = np.nonzero(navigable[r0:r1, c0:c1])
    if rr.size == 0:
        return None
    d2 = (rr + r0 - row) ** 2 + (cc + c0 - col) ** 2
    order = np.argsort(d2, kind="stable")
    k = next((int(k) for k in order[:4096]
              if d2[k] <= rad * rad and (accept is None or accept(int(rr[k] + r0), int(cc[k] + c0)))),
             None)
    if k is None:
        return None
    x, y = m.pixel_to_world(int(rr[k] + r0), int(cc[k] + c0))
    return (x, y, _wrap(math.atan2(obj.y - y, obj.x - x)))


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))
