"""The topological graph (paper 000, IV), in networkx.

Nodes:

* a **dynamic** node per area, at a free interior point: the pixel of the area farthest
  from its border (the maximum of the distance transform inside the area);
* a **static** node in front of each side of each door (an object whose name contains
  "door"), :data:`STATIC_OFFSET` m from the door's face (moved out along the normal, up to
  1.2 m, until the robot fits), facing the door.

Edges (undirected, ``weight`` = Euclidean length, ``behaviour`` the navigation behaviour):

* static -- dynamic of the area the static node is in: ``navigate``;
* static -- static across a door: ``cross_door(Door)``;
* dynamic -- dynamic of two areas whose pixels touch with no tagged door between them (an
  opening nobody tagged): ``navigate``, so such areas stay joined.

Node ids: the dynamic node of area ``a`` is ``a_node``; the static node of door ``d`` on the
side of area ``a`` is ``d_a`` (``d_front`` / ``d_back`` when both sides are one area).
Saved as ``topology.graphml``.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Sequence

import cv2
import networkx as nx
import numpy as np
from scipy import ndimage

from mapping.objects import front_point
from mapping.occupancy import OccupancyMap
from mapping.rooms import RoomMap
from mapping.tags import ObjectTag

__all__ = ["NodeKind", "DoorSides", "STATIC_OFFSET", "build_topology", "dynamic_poses",
           "door_sides", "dynamic_node_id", "write_graphml"]

STATIC_OFFSET = 0.5
"""Metres from a door's face to the static node in front of it."""


class NodeKind(enum.Enum):
    """The two kinds of topological node (paper 000, III-A)."""

    STATIC = "static"
    """A fixed location where a specific behaviour is needed: in front of a door."""
    DYNAMIC = "dynamic"
    """A variable location inside an area: where the robot goes to reach the area."""


@dataclass(frozen=True)
class DoorSides:
    """Where a door leads.

    Attributes:
        door: the door's name.
        front: (area or None, static pose or None) on the side the door faces.
        back: likewise on its back side.
    """

    door: str
    front: tuple[str | None, tuple[float, float, float] | None]
    back: tuple[str | None, tuple[float, float, float] | None]

    @property
    def areas(self) -> tuple[str, str] | None:
        """(front area, back area) when both sides are in (different) areas."""
        a, b = self.front[0], self.back[0]
        return (a, b) if a and b and a != b else None


def dynamic_node_id(area: str) -> str:
    """The id of an area's dynamic node: ``phdRoom`` -> ``phdRoom_node``."""
    return f"{area}_node"


def dynamic_poses(m: OccupancyMap, rooms: RoomMap) -> dict[str, tuple[float, float, float]]:
    """Each area's most interior free pixel as a pose (theta 0); areas with no pixel are left out."""
    out: dict[str, tuple[float, float, float]] = {}
    labels = rooms.labels
    slices = ndimage.find_objects(labels)
    for k, sl in enumerate(slices, start=1):
        if sl is None or k > len(rooms.names):
            continue
        r0, c0 = sl[0].start, sl[1].start
        mask = (labels[sl] == k).astype(np.uint8)
        mask = cv2.copyMakeBorder(mask, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
        dist = cv2.distanceTransform(mask, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        r, c = np.unravel_index(int(np.argmax(dist)), dist.shape)
        x, y = m.pixel_to_world(int(r) - 1 + r0, int(c) - 1 + c0)
        out[rooms.names[k - 1]] = (round(x, 3), round(y, 3), 0.0)
    return out


def _area_near(m: OccupancyMap, rooms: RoomMap, x: float, y: float, radius: float = 0.3) -> str | None:
    if not m.contains(x, y):
        return None
    r, c = m.world_to_pixel(x, y)
    a = rooms.area_at(r, c)
    if a is not None:
        return a
    k = max(int(round(radius / m.resolution)), 1)
    win = rooms.labels[max(r - k, 0):r + k + 1, max(c - k, 0):c + k + 1]
    vals = win[win > 0]
    if vals.size == 0:
        return None
    return rooms.names[int(np.bincount(vals).argmax()) - 1]


def door_sides(door: ObjectTag, m: OccupancyMap, rooms: RoomMap, nav: np.ndarray) -> DoorSides:
    """The area and static-node pose on each side of ``door``.

    A side's area is the area at :data:`STATIC_OFFSET` m beyond that face (or the most
    common one within 0.3 m of it); its pose is the first navigable point on the normal
    from there out to 1.2 m, facing the door.  A side in no area, or where the robot
    cannot stand, has None in its place.
    """
    sides = []
    for sgn in (1.0, -1.0):
        px, py = front_point(door, STATIC_OFFSET, sgn)
        area = _area_near(m, rooms, px, py)
        pose = None
        heading = math.atan2(door.y - py, door.x - px)
        d = STATIC_OFFSET
        while area is not None and d <= 1.2 + 1e-9:
            x, y = front_point(door, d, sgn)
            if m.contains(x, y):
                r, c = m.world_to_pixel(x, y)
                if nav[r, c] and rooms.area_at(r, c) == area:
                    pose = (round(x, 3), round(y, 3), round(heading, 4))
                    break
            d += m.resolution
        sides.append((area, pose))
    return DoorSides(door.name, sides[0], sides[1])


def _touching_areas(rooms: RoomMap) -> set[tuple[int, int]]:
    """Pairs of labels (a < b) with 4-adjacent pixels."""
    lab = rooms.labels
    pairs: set[tuple[int, int]] = set()
    n = len(rooms.names) + 1
    for a, b in ((lab[:, :-1], lab[:, 1:]), (lab[:-1, :], lab[1:, :])):
        mask = (a > 0) & (b > 0) & (a != b)
        if mask.any():
            lo = np.minimum(a[mask], b[mask]).astype(np.int64)
            hi = np.maximum(a[mask], b[mask]).astype(np.int64)
            for code in np.unique(lo * n + hi):
                pairs.add((int(code // n), int(code % n)))
    return pairs


def build_topology(m: OccupancyMap, rooms: RoomMap, doors: Sequence[ObjectTag],
                   nav: np.ndarray) -> tuple[nx.Graph, dict[str, DoorSides]]:
    """The topological graph of the areas of ``rooms`` and the tagged ``doors``.

    Returns:
        (graph, door name -> :class:`DoorSides`).  Node attributes: ``kind`` (static |
        dynamic), ``x``, ``y``, ``theta``, ``area``, and ``door`` for static nodes; edge
        attributes ``behaviour`` and ``weight``.
    """
    g = nx.Graph()
    for area, (x, y, th) in dynamic_poses(m, rooms).items():
        g.add_node(dynamic_node_id(area), kind=NodeKind.DYNAMIC.value, x=x, y=y, theta=th,
                   area=area, door="")
    sides: dict[str, DoorSides] = {}
    linked: set[frozenset] = set()
    for door in doors:
        ds = door_sides(door, m, rooms, nav)
        sides[door.name] = ds
        ids = []
        same = ds.front[0] is not None and ds.front[0] == ds.back[0]
        for tag, (area, pose) in (("front", ds.front), ("back", ds.back)):
            if area is None or pose is None or dynamic_node_id(area) not in g:
                ids.append(None)
                continue
            nid = f"{door.name}_{tag}" if same else f"{door.name}_{area}"
            g.add_node(nid, kind=NodeKind.STATIC.value, x=pose[0], y=pose[1], theta=pose[2],
                       area=area, door=door.name)
            dyn = dynamic_node_id(area)
            dn = g.nodes[dyn]
            g.add_edge(nid, dyn, behaviour="navigate",
                       weight=round(math.hypot(pose[0] - dn["x"], pose[1] - dn["y"]), 3))
            ids.append(nid)
        if ids[0] and ids[1]:
            a, b = g.nodes[ids[0]], g.nodes[ids[1]]
            g.add_edge(ids[0], ids[1], behaviour=f"cross_door({door.name})",
                       weight=round(math.hypot(a["x"] - b["x"], a["y"] - b["y"]), 3))
            if not same:
                linked.add(frozenset((ds.front[0], ds.back[0])))
    for la, lb in sorted(_touching_areas(rooms)):
        a, b = rooms.names[la - 1], rooms.names[lb - 1]
        na, nb = dynamic_node_id(a), dynamic_node_id(b)
        if frozenset((a, b)) in linked or na not in g or nb not in g:
            continue
        pa, pb = g.nodes[na], g.nodes[nb]
        g.add_edge(na, nb, behaviour="navigate",
                   weight=round(math.hypot(pa["x"] - pb["x"], pa["y"] - pb["y"]), 3))
    return g, sides


def write_graphml(g: nx.Graph, path) -> None:
    """Write the graph as GraphML (node and edge attributes kept)."""
    nx.write_graphml(g, str(path))
