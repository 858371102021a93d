"""Free space for a robot of some radius, and metric paths through it on the grid.

The piece below both the map builder (which keeps the navigable space of a built map)
and the route planner (which draws paths through it): :func:`navigable` shrinks the
free space by the robot's radius (unknown space counts as obstacle), :func:`astar` is
an 8-connected A* on a boolean grid, :func:`metric_path` a path between world points.
"""

from __future__ import annotations

import heapq
import math

import cv2
import numpy as np

from mapping.occupancy import MapError, OccupancyMap

__all__ = ["NoRouteError", "navigable", "astar", "metric_path", "DEFAULT_ROBOT_RADIUS"]

DEFAULT_ROBOT_RADIUS = 0.2
"""Metres: the robot's radius the free space is shrunk by."""


class NoRouteError(MapError):
    """No route joins the two targets (unknown target, or no free way between them)."""


def navigable(m: OccupancyMap, robot_radius: float = DEFAULT_ROBOT_RADIUS) -> np.ndarray:
    """bool (H, W): pixels where the robot's centre may be: free, and farther than
    ``robot_radius`` from any pixel that is not free (walls and unknown space)."""
    if not (math.isfinite(robot_radius) and robot_radius >= 0):
        raise MapError(f"robot radius must be a finite number >= 0 m, got {robot_radius}")
    free = m.free.astype(np.uint8)
    padded = cv2.copyMakeBorder(free, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
    dist = cv2.distanceTransform(padded, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]
    out = dist * m.resolution > robot_radius
    out.setflags(write=False)
    return out


def _snap(nav: np.ndarray, r: int, c: int, radius_px: int) -> tuple[int, int] | None:
    h, w = nav.shape
    if 0 <= r < h and 0 <= c < w and nav[r, c]:
        return r, c
    r0, r1 = max(r - radius_px, 0), min(r + radius_px + 1, h)
    c0, c1 = max(c - radius_px, 0), min(c + radius_px + 1, w)
    if r0 >= r1 or c0 >= c1:
        return None
    rr, cc = np.nonzero(nav[r0:r1, c0:c1])
    if rr.size == 0:
        return None
    d2 = (rr + r0 - r) ** 2 + (cc + c0 - c) ** 2
    k = int(np.argmin(d2))
    if d2[k] > radius_px * radius_px:
        return None
    return int(rr[k] + r0), int(cc[k] + c0)


def astar(nav: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> list[tuple[int, int]] | None:
    """8-connected A* over the True pixels of ``nav`` (octile heuristic).

    Diagonal steps may not cut a corner (both side pixels must be True too).

    Returns:
        The (row, col) pixels from ``start`` to ``goal``, or None when they are not joined.
    """
    h, w = nav.shape
    if not (nav[start] and nav[goal]):
        return None
    flat = nav.ravel()
    s = start[0] * w + start[1]
    g = goal[0] * w + goal[1]
    gr, gc = goal
    sq2 = math.sqrt(2.0)
    best = {s: 0.0}
    parent = {s: -1}
    heap = [(0.0, 0.0, s)]
    steps = ((-1, 0, 1.0), (1, 0, 1.0), (0, -1, 1.0), (0, 1, 1.0),
             (-1, -1, sq2), (-1, 1, sq2), (1, -1, sq2), (1, 1, sq2))
    closed = set()
    while heap:
        _, cost, u = heapq.heappop(heap)
        if u in closed:
            continue
        if u == g:
            break
        closed.add(u)
        ur, uc = divmod(u, w)
        for dr, dc, sc in steps:
            vr, vc = ur + dr, uc + dc
            if vr < 0 or vr >= h or vc < 0 or vc >= w:
                continue
            v = vr * w + vc
            if not flat[v] or v in closed:
                continue
            if dr and dc and not (flat[ur * w + vc] and flat[vr * w + uc]):
                continue
            nc = cost + sc
            if nc < best.get(v, math.inf):
                best[v] = nc
                parent[v] = u
                ddr, ddc = abs(vr - gr), abs(vc - gc)
                hval = (ddr + ddc) + (sq2 - 2.0) * min(ddr, ddc)
                heapq.heappush(heap, (nc + hval, nc, v))
    if g not in parent:
        return None
    out = []
    u = g
    while u != -1:
        out.append(divmod(u, w))
        u = parent[u]
    out.reverse()
    return [(int(r), int(c)) for r, c in out]


def metric_path(m: OccupancyMap, nav: np.ndarray, a: tuple[float, float], b: tuple[float, float],
                *, step: float = 0.1, snap: float = 0.5) -> list[tuple[float, float]]:
    """The metric path from world point ``a`` to ``b`` through navigable space.

    Planning runs on a grid of about ``step`` metres (a coarse pixel is navigable only if
    every map pixel in it is), so it stays fast on large maps and never cuts a wall.
    End points off the navigable space are moved to the nearest navigable point within
    ``snap`` metres.

    Raises:
        NoRouteError: an end point with no navigable point near it, or no way between.
    """
    k = max(int(round(step / m.resolution)), 1)
    if k > 1:
        h2, w2 = nav.shape[0] // k, nav.shape[1] // k
        coarse = nav[: h2 * k, : w2 * k].reshape(h2, k, w2, k).all(axis=(1, 3))
    else:
        coarse = nav
    snap_px = max(int(math.ceil(snap / (m.resolution * k))), 1)

    def cell(p: tuple[float, float], what: str) -> tuple[int, int]:
        r, c = m.world_to_pixel(p[0], p[1])
        q = _snap(coarse, r // k, c // k, snap_px)
        if q is None:
            raise NoRouteError(f"route: the {what} ({p[0]:.2f}, {p[1]:.2f}) is not within "
                               f"{snap} m of space the robot can reach")
        return q

    s, g = cell(a, "start"), cell(b, "goal")
    cells = astar(coarse, s, g)
    if cells is None:
        raise NoRouteError(f"route: no free way from ({a[0]:.2f}, {a[1]:.2f}) to "
                           f"({b[0]:.2f}, {b[1]:.2f}) for a robot of this radius")
    pts = [m.pixel_to_world(r * k + (k - 1) / 2.0, c * k + (k - 1) / 2.0) for r, c in cells]
    return [(round(x, 4), round(y, 4)) for x, y in pts]
