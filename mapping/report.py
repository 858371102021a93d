"""What a build is unsure of: each area's size and the warnings a user should read.

:func:`build_report` looks at a built :class:`mapping.build.SemanticMap` and says, in
words a user can act on, where the tags and the map disagree with what the Room Map
Builder needs. The world is still built; ``semmap build`` prints the warnings on stderr
and, with ``--json``, the whole report on stdout. Warnings:

* ``tiny``: an area of less than :data:`TINY_M2` m² beside a neighbour at least
  :data:`TINY_RATIO` times larger (or an area with no pixel at all);
* ``shared``: two or more area tags stand in one region of the map (one room as its walls
  show it); the region is split between them (at the narrowest passage between them, or
  half-way), which may not be where the user sees the border;
* ``passage`` / ``wall``: a tag standing in a passage less than
  2 x :data:`PASSAGE_M` m wide, or less than :data:`WALL_M` m from a wall or unknown space;
* ``door``: a door tag whose line closes nothing (both its ends in free space), naming
  the likely cause when its facing runs along its wall;
* ``isolated``: an area no free way joins to any other area;
* ``no_free_space``: a map without a free pixel;
* ``map``: what loading the map ignored (an unknown yaml field).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mapping.rooms import DOOR_MARGIN

# ``sm`` below is a mapping.build.SemanticMap; build imports this module (its
# ``report`` property), so this one does not import build, not even for type checking.
SemanticMap = Any

__all__ = ["TINY_M2", "TINY_RATIO", "PASSAGE_M", "WALL_M", "AreaReport", "BuildWarning",
           "BuildReport", "build_report"]

TINY_M2 = 5.0
"""An area smaller than this (m²) beside a much larger neighbour is reported."""
TINY_RATIO = 5.0
"""How many times larger the neighbour must be."""
PASSAGE_M = 0.6
"""A tag whose surroundings (1 m around) keep no more clearance than this stands in a
passage (narrower than 1.2 m)."""
WALL_M = 0.3
"""A tag nearer than this to a wall or unknown space is reported."""


@dataclass(frozen=True)
class AreaReport:
    """One area of a build.

    Attributes:
        name: the area's symbol.
        m2: its size, square metres of free space.
        region_m2: the size of the region (room as the map shows it) its tag stands in.
        clearance_m: the distance from its tag to the nearest wall or unknown space.
    """

    name: str
    m2: float
    region_m2: float
    clearance_m: float


@dataclass(frozen=True)
class BuildWarning:
    """One warning: a kind (``tiny``, ``shared``, ...), the names it is about, the text."""

    kind: str
    names: tuple[str, ...]
    message: str


@dataclass(frozen=True)
class BuildReport:
    """The report of one build: its areas and warnings."""

    areas: tuple[AreaReport, ...] = ()
    warnings: tuple[BuildWarning, ...] = ()
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def non_empty(self) -> int:
        """How many areas hold at least one pixel."""
        return sum(1 for a in self.areas if a.m2 > 0)

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict: ``areas`` (name, m2, region_m2, clearance_m) and
        ``warnings`` (kind, names, message)."""
        return {"areas": [{"name": a.name, "m2": a.m2, "region_m2": a.region_m2,
                           "clearance_m": a.clearance_m} for a in self.areas],
                "warnings": [{"kind": w.kind, "names": list(w.names), "message": w.message}
                             for w in self.warnings]}


def _neighbours(labels: np.ndarray, n: int) -> list[set[int]]:
    """For each label 1..n, the labels 4-adjacent to it (index 0 unused)."""
    out: list[set[int]] = [set() for _ in range(n + 1)]
    for a, b in ((labels[:, :-1], labels[:, 1:]), (labels[:-1, :], labels[1:, :])):
        mask = (a != b) & (a > 0) & (b > 0)
        if not mask.any():
            continue
        codes = np.unique(a[mask].astype(np.int64) * (n + 1) + b[mask])
        for code in codes:
            x, y = int(code // (n + 1)), int(code % (n + 1))
            out[x].add(y)
            out[y].add(x)
    return out


def _door_warnings(sm: SemanticMap) -> list[BuildWarning]:
    m = sm.map
    out = []

    def free(p) -> bool:
        if not m.contains(*p):
            return False
        return bool(m.free[m.world_to_pixel(*p)])

    for line in sm.door_lines:
        if not (free(line.p0) and free(line.p1)):
            continue
        obj = sm.tags.object(line.name)
        # As far along the facing as the line's ends are across it: in the jambs when
        # the facing runs along the wall (the line then lies in the doorway's depth).
        reach = math.dist(line.p0, line.p1) / 2.0
        sides = [(obj.x + s * reach * math.cos(obj.theta), obj.y + s * reach * math.sin(obj.theta))
                 for s in (1.0, -1.0)] if obj is not None else []
        along = bool(sides) and not any(free(p) for p in sides)
        why = (f"its facing (theta {obj.theta:.2f}) runs along its wall: turn it by 90 degrees "
               f"(theta {math.remainder(obj.theta + math.pi / 2, 2 * math.pi):.2f})"
               if along else "both ends of its line are in free space: put it in a doorway "
                             "or give it the doorway's width")
        width = math.dist(line.p0, line.p1) - 2 * DOOR_MARGIN
        out.append(BuildWarning("door", (line.name,),
                            f"door {line.name!r} closes nothing ({width:.2f} m wide): {why}"))
    return out


def build_report(sm: SemanticMap) -> BuildReport:
    """The areas and warnings of a built semantic map (see the module doc)."""
    rooms, m = sm.rooms, sm.map
    res2 = m.resolution * m.resolution
    n = len(rooms.names)
    sizes = np.bincount(rooms.labels.ravel(), minlength=n + 1)[1:n + 1] * res2
    a = rooms.assignment
    areas = []
    for i, name in enumerate(rooms.names):
        region = float(a.region_m2[i]) if a is not None else float(sizes[i])
        clear = float(a.clearance_m[i]) if a is not None else float("nan")
        areas.append(AreaReport(name, round(float(sizes[i]), 2), round(region, 2), round(clear, 2)))
    warnings = [BuildWarning("map", (), note) for note in getattr(m, "notes", ())]
    if not m.free.any():
        warnings.append(BuildWarning("no_free_space", (), f"{_where(m)}: the map has no free pixel, "
                                 "so no area holds any space"))
    nbrs = _neighbours(rooms.labels, n)
    for i, ar in enumerate(areas):
        big = max(((areas[j - 1].m2, areas[j - 1].name) for j in nbrs[i + 1]), default=None)
        if ar.m2 <= 0:
            warnings.append(BuildWarning("tiny", (ar.name,), f"area {ar.name!r} holds no free space"))
        elif ar.m2 < TINY_M2 and big is not None and big[0] >= TINY_RATIO * ar.m2:
            warnings.append(BuildWarning("tiny", (ar.name, big[1]),
                                     f"area {ar.name!r} holds only {ar.m2:.1f} m² beside "
                                     f"{big[1]!r} ({big[0]:.1f} m²): move its tag into the "
                                     f"room, or tag a door between them"))
    if a is not None:
        for group in a.shared:
            names = tuple(rooms.names[i] for i in group)
            listed = ", ".join(repr(x) for x in names)
            warnings.append(BuildWarning("shared", names,
                                     f"areas {listed} stand in one region "
                                     f"({a.region_m2[group[0]]:.1f} m²): it is split between "
                                     f"them at the narrowest passage or half-way; tag a door "
                                     f"to put the border where it belongs"))
        for i, name in enumerate(rooms.names):
            if a.clearance_m[i] < WALL_M:
                warnings.append(BuildWarning("wall", (name,),
                                         f"area tag {name!r} is {a.clearance_m[i]:.2f} m from a "
                                         f"wall or unknown space"))
            elif a.passage_m[i] <= PASSAGE_M:
                warnings.append(BuildWarning("passage", (name,),
                                         f"area tag {name!r} stands in a narrow passage (about "
                                         f"{2 * a.passage_m[i]:.1f} m wide): the passage may "
                                         f"be all its area holds"))
    warnings.extend(_door_warnings(sm))
    if n > 1:
        for i, name in enumerate(rooms.names):
            if areas[i].m2 > 0 and not nbrs[i + 1] and not _joined_by_door(sm, name):
                warnings.append(BuildWarning("isolated", (name,),
                                         f"area {name!r} is cut off from every other area (no "
                                         f"free way leads from it to another)"))
    return BuildReport(tuple(areas), tuple(warnings))


def _joined_by_door(sm: SemanticMap, area: str) -> bool:
    return any(area in (ds.front[0], ds.back[0]) and ds.areas is not None
               for ds in sm.door_sides.values())


def _where(m) -> str:
    return str(m.image_path) if m.image_path else "map"
