"""The whole mapping pipeline: metric map + tags -> semantic map, and incremental updates.

occupancy grid -> Grid Extractor (:mod:`mapping.grid`) -> Room Map Builder
(:mod:`mapping.rooms`, door lines + watershed from the area tags) -> Object Handler
(:mod:`mapping.objects`) -> Cell Map (:mod:`mapping.cellmap`) -> topological graph
(:mod:`mapping.topology`); :mod:`mapping.facts` turns the result into world facts.

Incremental updates (the calls on-line acquisition uses) return the new map and the
facts to retract and assert, touching only what changed:

* :func:`add_object` for an object that is not a door touches only the cells its
  footprint leaves or enters, plus its own facts (object/3, instance_of/2, label/2,
  in_area/2, approach/2); the grid, rooms and topology stay.  A door changes the rooms
  (its line splits the free space), so adding one rebuilds and returns the difference.
* :func:`add_area` re-floods only the connected piece of free space the new tag is in
  (:func:`mapping.rooms.add_seed`) and returns the difference of the facts.

Either way the result equals a full :func:`build_world_map` of the extended tags.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import TYPE_CHECKING, Callable, TextIO

import networkx as nx
import numpy as np

from mapping import cellmap as cm_mod
from mapping.cellmap import CellMap, build_cell_map
from mapping.grid import Grid, extract_grid
from mapping.objects import Footprint, approach_pose, footprint, front_point
from mapping.occupancy import OccupancyMap
from mapping.freespace import DEFAULT_ROBOT_RADIUS, navigable
from mapping.rooms import DoorLine, RoomMap, add_seed, build_room_map
from mapping.tags import AreaTag, ObjectTag, Tags, check_tags_on_map
from mapping.topology import DoorSides, _area_near, build_topology, dynamic_node_id

if TYPE_CHECKING:  # pragma: no cover
    from mapping.report import BuildReport

__all__ = ["SemanticMap", "Update", "build_world_map", "door_lines_of", "add_object", "add_area",
           "terminal_progress", "Progress"]

Progress = Callable[[str, float], None]


@dataclass(frozen=True, eq=False)
class SemanticMap:
    """Everything the pipeline derives from one map and its tags.

    Attributes:
        map: the occupancy map.
        tags: the area and object tags.
        grid: the Grid Extractor's grid.
        rooms: the room map (areas per pixel).
        door_lines: the wall lines drawn across the doors.
        footprints: object name -> its footprint.
        cells: the cell map.
        topology: the topological graph.
        door_sides: door name -> the areas and static poses on its two sides.
        object_areas: object name -> its area (or None).
        approaches: object name -> the pose in front of it (or None when none is free).
        navigable: bool (H, W): where the robot's centre fits.
        robot_radius: metres.
        timings: stage -> seconds of the build that made this map.
    """

    map: OccupancyMap
    tags: Tags
    grid: Grid
    rooms: RoomMap
    door_lines: tuple[DoorLine, ...]
    footprints: dict[str, Footprint]
    cells: CellMap
    topology: nx.Graph
    door_sides: dict[str, DoorSides]
    object_areas: dict[str, str | None]
    approaches: dict[str, tuple[float, float, float] | None]
    navigable: np.ndarray
    robot_radius: float = DEFAULT_ROBOT_RADIUS
    timings: dict[str, float] = field(default_factory=dict)

    @cached_property
    def report(self) -> "BuildReport":
        """What the build is unsure of: each area's size and the warnings
        (:func:`mapping.report.build_report`)."""
        from mapping.report import build_report
        return build_report(self)

    def dynamic_node(self, area: str | None) -> str | None:
        """The id of ``area``'s dynamic node, or None."""
        if area is None:
            return None
        nid = dynamic_node_id(area)
        return nid if nid in self.topology else None

    def area_of(self, x: float, y: float) -> str | None:
        """The area at world point (x, y), or None."""
        if not self.map.contains(x, y):
            return None
        return self.rooms.area_at(*self.map.world_to_pixel(x, y))


@dataclass(frozen=True, eq=False)
class Update:
    """The result of an incremental update.

    Attributes:
        map: the new semantic map.
        changed_cells: ids of the cells whose content changed (added, removed or edited).
        retract: world facts to retract (kb.terms Compounds, ground).
        assert_: world facts to assert.
    """

    map: SemanticMap
    changed_cells: tuple[str, ...]
    retract: tuple
    assert_: tuple


def terminal_progress(stream: TextIO | None = None, label: str = "build") -> Progress | None:
    """A progress callback that redraws one status line on a terminal; None when
    ``stream`` (default stderr) is not a terminal, so pipes and logs stay quiet."""
    out = stream if stream is not None else sys.stderr
    if not (hasattr(out, "isatty") and out.isatty()):
        return None
    start = time.perf_counter()

    def report(stage: str, fraction: float) -> None:
        bar = int(round(20 * min(max(fraction, 0.0), 1.0)))
        out.write(f"\r{label} [{'#' * bar}{'.' * (20 - bar)}] {100 * fraction:5.1f}% "
                  f"{time.perf_counter() - start:6.2f}s {stage[:40]:<40}")
        if fraction >= 1.0:
            out.write("\n")
        out.flush()

    return report


def _object_area(obj: ObjectTag, m: OccupancyMap, rooms: RoomMap) -> str | None:
    """The area an object is in: a door's is the area it faces; another object's is the
    area at its centre, else the first area met walking out of its front (a window in a
    wall, a television on its stand), else the commonest area within 0.3 m of it."""
    if not obj.is_door and m.contains(obj.x, obj.y):
        a = rooms.area_at(*m.world_to_pixel(obj.x, obj.y))
        if a is not None:
            return a
    d = 0.0
    while d <= 1.0 + 1e-9:
        fx, fy = front_point(obj, d)
        if m.contains(fx, fy):
            a = rooms.area_at(*m.world_to_pixel(fx, fy))
            if a is not None:
                return a
        d += m.resolution
    return _area_near(m, rooms, obj.x, obj.y, radius=0.3)


def _approach(obj: ObjectTag, m: OccupancyMap, rooms: RoomMap, nav: np.ndarray,
              radius: float, area: str | None):
    """The approach pose, kept inside the object's own area when it has one."""
    accept = None
    if area is not None:
        k = rooms.label_of(area)
        labels = rooms.labels
        accept = lambda r, c: labels[r, c] == k  # noqa: E731
    return _round_pose(approach_pose(obj, m, nav, radius, accept))


def door_lines_of(tags: Tags) -> tuple[DoorLine, ...]:
    """The wall line across each door tag (what closes a room off at its door)."""
    return tuple(DoorLine.from_pose(o.name, o.x, o.y, o.theta, o.size[0]) for o in tags.objects if o.is_door)


def build_world_map(m: OccupancyMap, tags: Tags, *, robot_radius: float = DEFAULT_ROBOT_RADIUS,
                    progress: Progress | None = None, grid: Grid | None = None,
                    min_cell: float = 0.5) -> SemanticMap:
    """Run the whole pipeline on a map and its tags.

    Args:
        m: the occupancy map.
        tags: validated tags (see :func:`mapping.tags.load_tags`); checked against ``m``.
        robot_radius: metres, for the free space the robot fits in.
        progress: ``progress(stage, fraction)`` between stages (see :func:`terminal_progress`).
        grid: a grid to reuse (the grid depends on the map only).
        min_cell: the Grid Extractor's floor for the cell size, metres.

    Raises:
        MapError: a tag off the map or in a wall, or a map with no known pixel.
    """
    report = progress or (lambda stage, frac: None)
    timings: dict[str, float] = {}
    t = time.perf_counter()

    def lap(stage: str, frac: float) -> None:
        nonlocal t
        now = time.perf_counter()
        timings[stage] = now - t
        t = now
        report(stage, frac)

    check_tags_on_map(tags, m)
    report("checking tags", 0.0)
    nav = navigable(m, robot_radius)
    lap("navigable", 0.1)
    if grid is None:
        grid = extract_grid(m, min_cell=min_cell)
    lap("grid", 0.3)
    doors = [o for o in tags.objects if o.is_door]
    lines = door_lines_of(tags)
    rooms = build_room_map(m, [(a.name, a.x, a.y) for a in tags.areas], lines,
                           progress=lambda s, f: report(f"rooms: {s}", 0.3 + 0.3 * f))
    lap("rooms", 0.6)
    fps = {o.name: footprint(o) for o in tags.objects}
    areas = {o.name: _object_area(o, m, rooms) for o in tags.objects}
    appr = {o.name: _approach(o, m, rooms, nav, robot_radius, areas[o.name]) for o in tags.objects}
    lap("objects", 0.7)
    cells = build_cell_map(m, grid, rooms, tags.objects)
    lap("cells", 0.85)
    topo, sides = build_topology(m, rooms, doors, nav)
    lap("topology", 1.0)
    return SemanticMap(map=m, tags=tags, grid=grid, rooms=rooms, door_lines=lines, footprints=fps,
                       cells=cells, topology=topo, door_sides=sides, object_areas=areas,
                       approaches=appr, navigable=nav, robot_radius=robot_radius, timings=timings)


def _round_pose(p):
    if p is None:
        return None
    return (round(p[0], 3), round(p[1], 3), round(p[2], 4))


def _diff(old: SemanticMap, new: SemanticMap) -> Update:
    from mapping.facts import world_facts
    before = world_facts(old)
    after = world_facts(new)
    bset, aset = set(map(_key, before)), set(map(_key, after))
    retract = tuple(f for f in before if _key(f) not in aset)
    assert_ = tuple(f for f in after if _key(f) not in bset)
    changed = sorted({cid for cid in set(old.cells.cells) | set(new.cells.cells)
                      if old.cells.cells.get(cid) != new.cells.cells.get(cid)})
    return Update(new, tuple(changed), retract, assert_)


def _key(fact):
    from kb.terms import to_text
    return to_text(fact)


def add_object(sm: SemanticMap, obj: ObjectTag) -> Update:
    """Add (or move, when the name is known) one object tag.

    A non-door object touches only the cells its footprint leaves or enters; a door
    changes the rooms, so the map is rebuilt and the difference returned.

    Raises:
        MapError: the object is off the map, or its name is an area's.
    """
    from mapping import facts
    tags = sm.tags.with_object(obj)
    check_tags_on_map(Tags((), (obj,), sm.tags.source), sm.map)
    old = sm.tags.object(obj.name)
    if obj.is_door or (old is not None and old.is_door):
        return _diff(sm, build_world_map(sm.map, tags, robot_radius=sm.robot_radius, grid=sm.grid))
    m = sm.map
    order = [o.name for o in tags.objects]
    cells, changed = cm_mod.with_object(sm.cells, m, obj, order, sm.rooms.names)
    area = _object_area(obj, m, sm.rooms)
    pose = _approach(obj, m, sm.rooms, sm.navigable, sm.robot_radius, area)
    new = replace(sm, tags=tags, cells=cells,
                  footprints={**sm.footprints, obj.name: footprint(obj)},
                  object_areas={**sm.object_areas, obj.name: area},
                  approaches={**sm.approaches, obj.name: pose}, timings={})
    retract = []
    if old is not None:
        retract.extend(facts.object_facts(sm, old.name))
    retract.extend(facts.cell_fact(sm.cells.cells[c]) for c in changed if c in sm.cells.cells)
    assert_ = list(facts.object_facts(new, obj.name))
    assert_.extend(facts.cell_fact(cells.cells[c]) for c in changed if c in cells.cells)
    return Update(new, tuple(changed), tuple(retract), tuple(assert_))


def add_area(sm: SemanticMap, area: AreaTag) -> Update:
    """Add one area tag: the piece of free space it is in is re-flooded, and the cells,
    object areas and topology follow.

    Raises:
        MapError: the tag is off the map, in a wall, or its name is taken.
    """
    tags = sm.tags.with_area(area)
    check_tags_on_map(Tags((area,), (), sm.tags.source), sm.map)
    m = sm.map
    rooms = add_seed(sm.rooms, m, area.name, area.x, area.y)
    doors = [o for o in tags.objects if o.is_door]
    cells = build_cell_map(m, sm.grid, rooms, tags.objects)
    topo, sides = build_topology(m, rooms, doors, sm.navigable)
    new = replace(sm, tags=tags, rooms=rooms, cells=cells, topology=topo, door_sides=sides,
                  object_areas={o.name: _object_area(o, m, rooms) for o in tags.objects},
                  timings={})
    return _diff(sm, new)
