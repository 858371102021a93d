"""Grid Extractor (paper 000, IV): the adaptive grid of the cell map, from the map's walls.

The paper: "applying the Canny Edge Detector and using the Hough Transform with a
multi-resolution approach to find the lines corresponding to the edges of the map [...]
the smallest distances between each pair of horizontal and vertical lines (respectively
y_min and x_min) are computed: the cells produced have therefore a size between
y_min * x_min and 2 y_min * 2 x_min."

Here:

1. Canny edges of the free space (the faces of walls and obstacles).
2. Probabilistic Hough lines at several resolutions (the edge image at full, half and
   quarter size; coarse levels find long, broken SLAM walls, fine levels place them
   exactly), keeping axis-aligned lines (within ``angle_tol`` of horizontal or vertical).
3. Line positions closer than ``merge_tol`` (the two faces of one wall) become one line.
4. ``x_min`` / ``y_min`` = the smallest gap between neighbouring vertical / horizontal
   lines, floored at ``min_cell`` (so a cell is never smaller than a robot needs) and
   capped at ``max_cell`` (a map with few straight walls still gets cells of a useful
   size; the paper's maps always have many lines).
5. The grid lines are the detected lines (structure first), thinned so no gap is below
   the minimum, and every gap of 2 minima or more split evenly: each column is then
   between ``x_min`` and ``2 x_min`` wide and each row between ``y_min`` and ``2 y_min``
   high, so each cell's area is between ``x_min * y_min`` and ``2x_min * 2y_min``.

The grid spans the known part of the map (pixels not unknown).

**The floor is a deliberate choice, and it often decides.** Measured (Hough lines as in
step 2, gaps after merging; ``extract_grid(m)`` against ``extract_grid(m, min_cell=res,
max_cell=inf)``, i.e. the paper's rule with no clamp):

==========================  ================  ===================  ===================
map                         smallest gap x/y  x_min/y_min (cells)  unclamped (cells)
==========================  ================  ===================  ===================
office example              0.60 / 0.33 m     0.65 / 0.50 (693)    0.65 / 0.35 (1023)
home example                0.63 / 0.38 m     0.65 / 0.50 (210)    0.65 / 0.40 (285)
shared nav2_depot           1.03 / 0.47 m     1.05 / 0.50 (725)    1.05 / 0.50 (725)
shared willow-2010-02-18    0.34 / 0.30 m     0.50 / 0.50 (10976)  0.40 / 0.30 (25344)
==========================  ================  ===================  ===================

So x_min comes from the lines on three of the four maps and y_min from the floor on all
four: the smallest gaps under 0.5 m are a wall's two faces farther apart than
``merge_tol``, a door frame beside its wall, or a shelf edge: no room is that narrow.
Without the floor the cell map has 1.4 to 2.3 times the cells (the cell facts and the
room map builder's work grow with them) and cells narrower than the robot; with it, the
cells between ``x_min * y_min`` and ``2x_min * 2y_min`` still hold, with the floor as the
minimum where the map's lines are closer than a robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from mapping.occupancy import MapError, OccupancyMap

__all__ = ["Grid", "extract_grid", "detect_lines", "grid_bounds"]


@dataclass(frozen=True)
class Grid:
    """The cell map's grid, in pixel boundaries of the map image.

    Attributes:
        row_bounds: increasing row indices; row band i is ``[row_bounds[i], row_bounds[i+1])``
            (band 0 at the top of the image).
        col_bounds: increasing column indices, likewise (column band 0 at the left).
        x_min: the smallest column width used, metres.
        y_min: the smallest row height used, metres.
        vertical_lines: x (metres) of the vertical lines found by Hough.
        horizontal_lines: y (metres) of the horizontal lines found by Hough.
    """

    row_bounds: tuple[int, ...]
    col_bounds: tuple[int, ...]
    x_min: float
    y_min: float
    vertical_lines: tuple[float, ...] = ()
    horizontal_lines: tuple[float, ...] = ()

    @property
    def shape(self) -> tuple[int, int]:
        """(number of row bands, number of column bands)."""
        return len(self.row_bounds) - 1, len(self.col_bounds) - 1

    def cell_id(self, i: int, j: int) -> str:
        """The symbol of the cell in row band i (from the top), column band j: ``c3_7``."""
        return f"c{i}_{j}"

    def cell_of_pixel(self, row: int, col: int) -> tuple[int, int] | None:
        """(i, j) of the cell holding pixel (row, col), or None outside the grid."""
        rb, cb = self.row_bounds, self.col_bounds
        if not (rb[0] <= row < rb[-1] and cb[0] <= col < cb[-1]):
            return None
        i = int(np.searchsorted(rb, row, side="right")) - 1
        j = int(np.searchsorted(cb, col, side="right")) - 1
        return i, j

    def band_index(self, rows: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised :meth:`cell_of_pixel`: band indices, -1 outside the grid."""
        rb = np.asarray(self.row_bounds)
        cb = np.asarray(self.col_bounds)
        i = np.searchsorted(rb, rows, side="right") - 1
        j = np.searchsorted(cb, cols, side="right") - 1
        i[(rows < rb[0]) | (rows >= rb[-1])] = -1
        j[(cols < cb[0]) | (cols >= cb[-1])] = -1
        return i, j

    def box(self, m: OccupancyMap, i: int, j: int) -> tuple[float, float, float, float]:
        """(x0, y0, x1, y1) in metres of cell (i, j) on map ``m``."""
        ox, oy, _ = m.origin
        res = m.resolution
        x0 = ox + self.col_bounds[j] * res
        x1 = ox + self.col_bounds[j + 1] * res
        y0 = oy + (m.height - self.row_bounds[i + 1]) * res
        y1 = oy + (m.height - self.row_bounds[i]) * res
        return (round(x0, 6), round(y0, 6), round(x1, 6), round(y1, 6))


def detect_lines(m: OccupancyMap, *, levels: int = 3, min_length: float = 1.0,
                 angle_tol_deg: float = 5.0) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """Axis-aligned wall lines of the map by Canny + multi-resolution Hough.

    Args:
        m: the map.
        levels: number of resolutions (full, 1/2, 1/4, ...).
        min_length: shortest line kept, metres.
        angle_tol_deg: how far from horizontal / vertical a line may lean.

    Returns:
        (vertical, horizontal): lists of (position in pixels, length in pixels); a
        vertical line's position is its column, a horizontal one's its row.
    """
    # The edges of the free space: wall faces whether a SLAM map marks walls occupied
    # or leaves them grey (unknown), as many real maps do.
    free = np.where(m.free, 255, 0).astype(np.uint8)
    edges = cv2.Canny(free, 50, 150)
    tol = math.radians(angle_tol_deg)
    vertical: list[tuple[float, float]] = []
    horizontal: list[tuple[float, float]] = []
    level_img = edges
    for level in range(levels):
        scale = 2 ** level
        if level:
            # max-pool so thin edges survive the downsampling
            h, w = level_img.shape
            h2, w2 = h // 2, w // 2
            if h2 < 8 or w2 < 8:
                break
            level_img = level_img[: h2 * 2, : w2 * 2].reshape(h2, 2, w2, 2).max(axis=(1, 3))
        min_px = max(int(round(min_length / (m.resolution * scale))), 4)
        segs = cv2.HoughLinesP(level_img, 1, np.pi / 180, threshold=max(min_px // 2, 4),
                               minLineLength=min_px, maxLineGap=max(min_px // 4, 1))
        if segs is None:
            continue
        s = segs.reshape(-1, 4).astype(np.float64) * scale + (scale - 1) / 2.0
        dx = s[:, 2] - s[:, 0]
        dy = s[:, 3] - s[:, 1]
        ang = np.arctan2(np.abs(dy), np.abs(dx))
        length = np.hypot(dx, dy)
        for k in np.nonzero(ang < tol)[0]:
            horizontal.append(((s[k, 1] + s[k, 3]) / 2.0, float(length[k])))
        for k in np.nonzero(ang > math.pi / 2 - tol)[0]:
            vertical.append(((s[k, 0] + s[k, 2]) / 2.0, float(length[k])))
    return vertical, horizontal


def _merge(lines: list[tuple[float, float]], tol_px: float) -> list[float]:
    """Line positions within ``tol_px`` of each other become one (length-weighted mean)."""
    if not lines:
        return []
    lines = sorted(lines)
    out: list[float] = []
    group = [lines[0]]
    for pos, ln in lines[1:]:
        if pos - group[-1][0] <= tol_px:
            group.append((pos, ln))
        else:
            out.append(sum(p * l for p, l in group) / sum(l for _, l in group))
            group = [(pos, ln)]
    out.append(sum(p * l for p, l in group) / sum(l for _, l in group))
    return out


def grid_bounds(lo: int, hi: int, lines: list[float], min_gap: int) -> tuple[int, ...]:
    """Band boundaries from ``lo`` to ``hi`` through the given lines, every band in
    ``[min_gap, 2 * min_gap)`` (unless the whole span is shorter than ``min_gap``).

    Examples:
        >>> grid_bounds(0, 100, [30.0, 35.0, 90.0], 10)
        (0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100)
    """
    if hi - lo <= min_gap:
        return (lo, hi)
    picked = [lo]
    for p in sorted(int(round(v)) for v in lines):
        if p - picked[-1] >= min_gap and hi - p >= min_gap:
            picked.append(p)
    picked.append(hi)
    out = [lo]
    for a, b in zip(picked[:-1], picked[1:]):
        n = max((b - a) // min_gap, 1)
        for k in range(1, n):
            out.append(a + (b - a) * k // n)
        out.append(b)
    return tuple(out)


def extract_grid(m: OccupancyMap, *, min_cell: float = 0.5, max_cell: float = 2.0,
                 merge_tol: float = 0.3, levels: int = 3, min_line_length: float = 1.0) -> Grid:
    """The adaptive grid of ``m`` (see the module doc).

    Args:
        m: the map.
        min_cell: the floor for x_min and y_min, metres (a cell at least this wide).
        max_cell: the cap for x_min and y_min, metres.
        merge_tol: line positions closer than this (metres) are one wall.
        levels: Hough resolutions.
        min_line_length: shortest wall line, metres.

    Raises:
        MapError: the map has no known pixel, or a parameter is out of range.
    """
    if min_cell <= 0 or max_cell < min_cell:
        raise MapError(f"grid: need 0 < min_cell <= max_cell, got min_cell={min_cell}, "
                       f"max_cell={max_cell}")
    known = m.occupancy != -1
    rows = np.nonzero(known.any(axis=1))[0]
    cols = np.nonzero(known.any(axis=0))[0]
    if rows.size == 0:
        raise MapError(f"{m.image_path or 'map'}: the map has no known pixel, nothing to grid")
    r_lo, r_hi = int(rows[0]), int(rows[-1]) + 1
    c_lo, c_hi = int(cols[0]), int(cols[-1]) + 1
    vertical, horizontal = detect_lines(m, levels=levels, min_length=min_line_length)
    tol = merge_tol / m.resolution
    xs = _merge(vertical, tol)
    ys = _merge(horizontal, tol)
    floor_px = max(int(math.ceil(min_cell / m.resolution - 1e-9)), 1)
    cap_px = max(int(math.floor(max_cell / m.resolution + 1e-9)), floor_px)

    def smallest_gap(pos: list[float]) -> int:
        gaps = np.diff(pos) if len(pos) > 1 else np.array([])
        gaps = gaps[gaps > 0]
        g = int(math.ceil(float(gaps.min()) - 1e-9)) if gaps.size else floor_px
        return min(max(g, floor_px), cap_px)

    xg = smallest_gap(xs)
    yg = smallest_gap(ys)
    col_b = grid_bounds(c_lo, c_hi, [x for x in xs if c_lo < x < c_hi], xg)
    row_b = grid_bounds(r_lo, r_hi, [y for y in ys if r_lo < y < r_hi], yg)
    ox, oy, _ = m.origin
    return Grid(
        row_bounds=row_b, col_bounds=col_b,
        x_min=xg * m.resolution, y_min=yg * m.resolution,
        vertical_lines=tuple(round(ox + x * m.resolution, 4) for x in xs),
        horizontal_lines=tuple(round(oy + (m.height - y) * m.resolution, 4) for y in ys),
    )
