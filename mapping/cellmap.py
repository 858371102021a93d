"""The Cell Map (paper 000, III-A and IV): the map cut into the Grid Extractor's cells.

Each cell holds (paper 000, IV):

1. the tag of its area, ``""`` when no area covers it (an empty cell);
2. the tags of the objects in it (those whose footprint covers one of its pixels);
3. a boolean per neighbour (north, east, south, west) for a door between them: true when
   stepping through a tagged door leads from this cell into that neighbour;
4. each of its objects' properties.

A cell's area is the area holding most of its pixels.  Cells with no free pixel and no
object (solid wall, unknown space) are left out: nothing can be there.  Saved as
``cellmap.json``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from typing import Any, Sequence

import numpy as np

from mapping.grid import Grid
from mapping.objects import footprint, footprint_pixels, front_point
from mapping.occupancy import OccupancyMap
from mapping.rooms import RoomMap
from mapping.tags import ObjectTag

__all__ = ["Cell", "CellMap", "Direction", "build_cell_map", "door_crossings",
           "cells_of_object", "with_object", "sorted_cells", "cell_map_json", "DOOR_PROBE"]

DOOR_PROBE = 0.35
"""Metres beyond each face of a door at which the walk through it starts and ends."""


class Direction:
    """The four neighbours of a cell, in the order of ``Cell.doors``: N, E, S, W."""

    NAMES = ("N", "E", "S", "W")
    # (d_row_band, d_col_band) for each: north is up the image (towards +y)
    STEPS = ((-1, 0), (0, 1), (1, 0), (0, -1))


@dataclass(frozen=True)
class Cell:
    """One cell of the cell map.

    Attributes:
        id: its symbol, ``c<i>_<j>`` (row band i from the top, column band j from the left).
        i: row band.
        j: column band.
        box: (x0, y0, x1, y1) metres, map frame.
        area: the area tag, ``""`` for an empty cell.
        objects: names of the objects in it, in tag order.
        doors: (north, east, south, west): a door leads into that neighbour.
        properties: ((object name, ((key, value), ...)), ...) for its objects; ``size`` is
            (w, d, h).
    """

    id: str
    i: int
    j: int
    box: tuple[float, float, float, float]
    area: str = ""
    objects: tuple[str, ...] = ()
    doors: tuple[bool, bool, bool, bool] = (False, False, False, False)
    properties: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...] = ()

    def to_json(self) -> dict:
        """The JSON form written to ``cellmap.json``."""
        return {
            "id": self.id, "i": self.i, "j": self.j, "box": list(self.box), "area": self.area,
            "objects": list(self.objects),
            "doors": dict(zip(Direction.NAMES, self.doors)),
            "properties": {name: {k: (list(v) if isinstance(v, tuple) else v) for k, v in props}
                           for name, props in self.properties},
        }


@dataclass(frozen=True, eq=False)
class CellMap:
    """All cells, by id, plus what an incremental update reuses.

    Attributes:
        grid: the grid the cells come from.
        cells: id -> :class:`Cell` (a full build inserts them row-major; an incremental
            update appends new ones: use :func:`sorted_cells` for a stable order).
        object_cells: object name -> ids of the cells it occupies.
        area_of_band: int32 (rows, cols) of the grid: the 1-based area label of each grid
            cell, 0 = none (the majority of its labelled pixels).
        has_free: bool (rows, cols): grid cells with at least one free pixel.
    """

    grid: Grid
    cells: dict[str, Cell]
    object_cells: dict[str, tuple[str, ...]] = field(default_factory=dict)
    area_of_band: np.ndarray | None = field(default=None, repr=False)
    has_free: np.ndarray | None = field(default=None, repr=False)

    def cell_at(self, m: OccupancyMap, x: float, y: float) -> Cell | None:
        """The cell holding world point (x, y), or None."""
        if not m.contains(x, y):
            return None
        ij = self.grid.cell_of_pixel(*m.world_to_pixel(x, y))
        return self.cells.get(self.grid.cell_id(*ij)) if ij else None


def _band_stats(m: OccupancyMap, grid: Grid, rooms: RoomMap) -> tuple[np.ndarray, np.ndarray]:
    """(area label per grid cell by majority, has-free-pixel per grid cell).

    One row band of cells at a time, so the work arrays stay the size of a band (a map
    of 10^8 px would otherwise need several int64 images of its size).
    """
    ni, nj = grid.shape
    rb, cb = grid.row_bounds, grid.col_bounds
    ci = np.repeat(np.arange(nj, dtype=np.int64), np.diff(cb))
    nlab = len(rooms.names) + 1
    has_free = np.zeros((ni, nj), bool)
    best = np.zeros((ni, nj), np.int32)
    for i in range(ni):
        sub_l = rooms.labels[rb[i]:rb[i + 1], cb[0]:cb[-1]]
        sub_f = m.free[rb[i]:rb[i + 1], cb[0]:cb[-1]]
        cols = np.broadcast_to(ci, sub_l.shape)
        has_free[i] = np.bincount(cols[sub_f], minlength=nj) > 0
        lab_mask = sub_l > 0
        if not lab_mask.any():
            continue
        counts = np.bincount(cols[lab_mask] * nlab + sub_l[lab_mask], minlength=nj * nlab)
        counts = counts.reshape(nj, nlab)
        row = counts.argmax(axis=1).astype(np.int32)   # ties: the lower label
        row[counts.max(axis=1) == 0] = 0
        best[i] = row
    return best, has_free


def cells_of_object(obj: ObjectTag, m: OccupancyMap, grid: Grid) -> tuple[tuple[int, int], ...]:
    """The grid cells (i, j) an object's footprint covers, row-major."""
    rr, cc = footprint_pixels(footprint(obj), m)
    if rr.size == 0:
        return ()
    i, j = grid.band_index(rr, cc)
    ok = (i >= 0) & (j >= 0)
    pairs = sorted(set(zip(i[ok].tolist(), j[ok].tolist())))
    return tuple(pairs)


def door_crossings(door: ObjectTag, m: OccupancyMap, grid: Grid) -> list[tuple[tuple[int, int], int]]:
    """The (cell, direction index) pairs of the step through ``door``, both ways.

    A walk runs along the door's normal from ``DOOR_PROBE`` m behind its back face to as
    far beyond its front face; its change of cell nearest the door's plane is the step
    through the door (a diagonal step counts as the step across the wall: a row
    change for a door in a horizontal wall, a column change for a vertical one).  No
    step (the door inside one cell) gives nothing.
    """
    a = front_point(door, DOOR_PROBE, -1.0)
    b = front_point(door, DOOR_PROBE, 1.0)
    n = max(int(math.ceil(math.dist(a, b) / (m.resolution / 2))), 2)
    seq: list[tuple[float, tuple[int, int]]] = []
    for k in range(n + 1):
        t = k / n
        x, y = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
        if not m.contains(x, y):
            continue
        ij = grid.cell_of_pixel(*m.world_to_pixel(x, y))
        if ij is not None and (not seq or seq[-1][1] != ij):
            seq.append((t, ij))
    if len(seq) < 2:
        return []
    # the change of cell nearest the door's plane (t = 0.5) is the step through the door
    k = min(range(1, len(seq)), key=lambda i: abs(seq[i][0] - 0.5))
    before, after = seq[k - 1][1], seq[k][1]
    p, q = before, after
    di, dj = q[0] - p[0], q[1] - p[1]
    if abs(di) + abs(dj) == 2 and abs(di) == 1:
        horizontal_wall = abs(math.sin(door.theta)) >= abs(math.cos(door.theta))
        q = (q[0], p[1]) if horizontal_wall else (p[0], q[1])
        di, dj = q[0] - p[0], q[1] - p[1]
    if (di, dj) not in Direction.STEPS:
        return []
    k = Direction.STEPS.index((di, dj))
    return [(p, k), (q, (k + 2) % 4)]


def _props(obj: ObjectTag) -> tuple[tuple[str, Any], ...]:
    return (("size", tuple(obj.size)),) + tuple(obj.properties)


def build_cell_map(m: OccupancyMap, grid: Grid, rooms: RoomMap,
                   objects: Sequence[ObjectTag]) -> CellMap:
    """The cell map of ``m`` on ``grid`` with the areas of ``rooms`` and the objects.

    Doors are the objects whose name contains "door" (:attr:`ObjectTag.is_door`).
    """
    area_of_band, has_free = _band_stats(m, grid, rooms)
    names = rooms.names
    ni, nj = grid.shape
    obj_cells: dict[str, tuple[tuple[int, int], ...]] = {o.name: cells_of_object(o, m, grid)
                                                         for o in objects}
    by_cell: dict[tuple[int, int], list[ObjectTag]] = {}
    for o in objects:
        for ij in obj_cells[o.name]:
            by_cell.setdefault(ij, []).append(o)
    doors: dict[tuple[int, int], list[bool]] = {}
    for o in objects:
        if o.is_door:
            for ij, k in door_crossings(o, m, grid):
                doors.setdefault(ij, [False] * 4)[k] = True
    keep = has_free.copy()
    for ij in list(by_cell) + list(doors):
        keep[ij] = True
    cells: dict[str, Cell] = {}
    for i, j in zip(*np.nonzero(keep)):
        i, j = int(i), int(j)
        lab = int(area_of_band[i, j])
        objs = by_cell.get((i, j), [])
        cid = grid.cell_id(i, j)
        cells[cid] = Cell(
            id=cid, i=i, j=j, box=grid.box(m, i, j), area=names[lab - 1] if lab else "",
            objects=tuple(o.name for o in objs),
            doors=tuple(doors.get((i, j), [False] * 4)),
            properties=tuple((o.name, _props(o)) for o in objs),
        )
    return CellMap(grid=grid, cells=cells,
                   object_cells={n: tuple(grid.cell_id(*ij) for ij in v) for n, v in obj_cells.items()},
                   area_of_band=area_of_band, has_free=has_free)


def with_object(cm: CellMap, m: OccupancyMap, obj: ObjectTag, order: Sequence[str],
                names: Sequence[str]) -> tuple[CellMap, list[str]]:
    """``cm`` with non-door object ``obj`` added (or moved, when its name is known).

    Only the cells the object leaves or enters change.

    Args:
        cm: the cell map.
        m: its map.
        obj: the object.
        order: every object name in tag order (so each cell lists its objects in that order).
        names: the area names (label i is ``names[i - 1]``).

    Returns:
        (the new cell map, ids of the cells that changed).
    """
    grid = cm.grid
    rank = {n: k for k, n in enumerate(order)}
    old_ids = set(cm.object_cells.get(obj.name, ()))
    new_ij = cells_of_object(obj, m, grid)
    new_ids = {grid.cell_id(*ij) for ij in new_ij}
    cells = dict(cm.cells)
    changed = sorted(old_ids | new_ids)
    for cid in old_ids - new_ids:
        c = cells[cid]
        keep = [(n, p) for n, p in c.properties if n != obj.name]
        cells[cid] = replace(c, objects=tuple(n for n, _ in keep), properties=tuple(keep))
        if not keep and not any(c.doors) and not cm.has_free[c.i, c.j]:
            del cells[cid]
    for i, j in new_ij:
        cid = grid.cell_id(i, j)
        c = cells.get(cid)
        if c is None:
            lab = int(cm.area_of_band[i, j])
            c = Cell(id=cid, i=i, j=j, box=grid.box(m, i, j), area=names[lab - 1] if lab else "")
        entries = [(n, p) for n, p in c.properties if n != obj.name] + [(obj.name, _props(obj))]
        entries.sort(key=lambda e: rank.get(e[0], len(rank)))
        cells[cid] = replace(c, objects=tuple(n for n, _ in entries), properties=tuple(entries))
    object_cells = dict(cm.object_cells)
    object_cells[obj.name] = tuple(grid.cell_id(*ij) for ij in new_ij)
    return (CellMap(grid=grid, cells=cells, object_cells=object_cells,
                    area_of_band=cm.area_of_band, has_free=cm.has_free), changed)


def sorted_cells(cm: CellMap) -> list[Cell]:
    """The cells in row-major order."""
    return sorted(cm.cells.values(), key=lambda c: (c.i, c.j))


def cell_map_json(cm: CellMap, m: OccupancyMap) -> str:
    """The cell map as the text of ``cellmap.json``."""
    g = cm.grid
    doc = {
        "format": "semmap-cellmap/1",
        "resolution": m.resolution,
        "origin": list(m.origin),
        "grid": {"row_bounds": list(g.row_bounds), "col_bounds": list(g.col_bounds),
                 "x_min": g.x_min, "y_min": g.y_min,
                 "vertical_lines": list(g.vertical_lines),
                 "horizontal_lines": list(g.horizontal_lines)},
        "cells": [c.to_json() for c in sorted_cells(cm)],
    }
    return json.dumps(doc, indent=1)
