"""The ``door_split`` rule of the place graph: a place never spans a door the world knows.

Paper 000's semantic map knows the doors (each door tag becomes a wall line across the
doorway, :class:`mapping.rooms.DoorLine`); paper 001's frames do not tell two rooms of one
label with a door between them from one room walked across.  Given the door lines as
((x0, y0), (x1, y1)) segments (``PlaceGraphParams.door_lines``), :mod:`mapping.ang` uses
these helpers so that

* two vertices the robot went between across a door line get no temporal link
  (:func:`door_epochs`, :func:`transitions_across`),
* no absorption joins two places whose only transitions cross a door line (the TAM it
  looks at has those transitions removed), and
* every place is split where its MST crosses a door line (:func:`split_at_doors`);
* a place made in a doorway joins its own (:func:`rejoin_doorway_places`), and a room
  entered and left through one door keeps a place and is one place (:func:`door_rooms`,
  :func:`keep_door_rooms`, :func:`vote_door_rooms`).
"""

from __future__ import annotations

from collections import Counter
from typing import Sequence

import numpy as np

from mapping.spanning import components, mst_edges

__all__ = ["JAMB", "door_array", "crosses", "crossings", "door_parity", "door_epochs", "transitions_across", "split_at_doors",
           "rejoin_doorway_places", "door_rooms", "keep_door_rooms", "vote_door_rooms"]


JAMB = 0.5
"""Metres each door line is extended by at both ends: a door line spans the opening only, but
the wall it sits in goes on, and two vertices joined by a segment passing just beyond its end
(through the jamb) are still on two sides of the door."""


def door_array(lines: Sequence, jamb: float = JAMB) -> np.ndarray:
    """The door lines as an (m, 2, 2) float array, each ``jamb`` metres longer at both ends: line k runs from [k, 0] to [k, 1]."""
    d = np.asarray(lines, float).reshape(-1, 2, 2).copy()
    if len(d) and jamb > 0:
        u = d[:, 1] - d[:, 0]
        norm = np.hypot(u[:, 0], u[:, 1])[:, None]
        u = np.divide(u, norm, out=np.zeros_like(u), where=norm > 0)
        d[:, 0] -= jamb * u
        d[:, 1] += jamb * u
    return d


def _side(pts: np.ndarray, doors: np.ndarray) -> np.ndarray:
    """(k, m) bool: point k lies strictly left of door line m (a point on the line counts as right)."""
    c, d = doors[None, :, 0, :], doors[None, :, 1, :]
    p = pts[:, None, :]
    return ((d[..., 0] - c[..., 0]) * (p[..., 1] - c[..., 1]) - (d[..., 1] - c[..., 1]) * (p[..., 0] - c[..., 0])) > 0


def crosses(p: np.ndarray, q: np.ndarray, doors: np.ndarray) -> np.ndarray:
    """(k,) bool: whether the segment from p[k] to q[k] crosses some door line (:func:`crossings`)."""
    return crossings(p, q, doors).any(axis=1)


def crossings(p: np.ndarray, q: np.ndarray, doors: np.ndarray) -> np.ndarray:
    """(k, m) bool: whether the segment from p[k] to q[k] crosses door line m.

    It crosses line m when p and q lie on two sides of it (a point on the line
    counts as its right side, so a step onto the line and one off it count once)
    and the line's ends do not both lie strictly on one side of the segment.
    """
    p, q = np.asarray(p, float).reshape(-1, 2), np.asarray(q, float).reshape(-1, 2)
    if not len(doors) or not len(p):
        return np.zeros((len(p), len(doors)), bool)
    apart = _side(p, doors) != _side(q, doors)
    c, d = doors[:, 0, :], doors[:, 1, :]
    u = (q - p)[:, None, :]

    def orient(e):
        return u[..., 0] * (e[None, :, 1] - p[:, None, 1]) - u[..., 1] * (e[None, :, 0] - p[:, None, 0])

    oc, od = orient(c), orient(d)
    return apart & (oc * od <= 0)


def door_parity(p, q, doors: np.ndarray) -> int:
    """The door lines a step from p to q crosses, as a bit mask (bit m: line m).

    XOR-ed up along a trajectory it gives the lines crossed an odd number of times:
    two poses with equal masks lie on the same side of every door line crossed in
    between (the robot came back through each door it went out by).
    """
    hit = np.flatnonzero(crossings(p, q, doors)[0]) if len(doors) else ()
    mask = 0
    for m in hit:
        mask |= 1 << int(m)
    return mask


def door_epochs(frame_xy: np.ndarray, doors: np.ndarray) -> np.ndarray:
    """(frames,) int: how many door lines the robot had crossed by each frame (0 at the first)."""
    fxy = np.asarray(frame_xy, float).reshape(-1, 2)
    steps = crosses(fxy[:-1], fxy[1:], doors).astype(np.int64)
    return np.concatenate([[0], np.cumsum(steps)]) if len(fxy) else np.zeros(0, np.int64)


def transitions_across(n: int, associations: Sequence[int], epochs: np.ndarray) -> np.ndarray:
    """(n, n) symmetric bool: vertex pairs the robot went between only ever across a door line.

    Each frame associated with a vertex makes a transition from the vertex of the
    last frame that had one (as the TAM counts them); it crosses a door when a
    door line was crossed between those two frames.  A pair is returned when it
    has transitions and every one of them crossed a door.
    """
    seen = np.zeros((n, n), bool)
    clean = np.zeros((n, n), bool)
    last, last_k = -1, -1
    for k, v in enumerate(associations):
        if v < 0:
            continue
        if last >= 0 and last != v:
            seen[last, v] = True
            if epochs[k] == epochs[last_k]:
                clean[last, v] = True
        last, last_k = v, k
    seen, clean = seen | seen.T, clean | clean.T
    return seen & ~clean


DOORWAY = 0.5
"""Metres: a piece of a split place all of whose vertices lie this near a door line was made
in the doorway itself (a vertex falls on either side of the line by chance): it goes back to
the largest other piece of its place rather than make a place of its own."""


def _door_distances(pts: np.ndarray, doors: np.ndarray) -> np.ndarray:
    """(k, m) metres from point k to door line m (the lines as given)."""
    c, d = doors[None, :, 0, :], doors[None, :, 1, :]
    u = d - c
    t = np.clip(((pts[:, None, :] - c) * u).sum(-1) / np.maximum((u * u).sum(-1), 1e-12), 0.0, 1.0)
    gap = pts[:, None, :] - (c + t[..., None] * u)
    return np.hypot(gap[..., 0], gap[..., 1])


def _near_door(pts: np.ndarray, doors: np.ndarray, reach: float) -> np.ndarray:
    """(k,) bool: point k lies within ``reach`` of some door line (the lines as given)."""
    return (_door_distances(pts, doors) <= reach).any(axis=1)


def split_at_doors(parts: list[tuple[str, list[int]]], xy: np.ndarray, doors: np.ndarray,
                   joined: np.ndarray | None = None, doorway: float = DOORWAY) -> list[tuple[str, list[int]]]:
    """Split every place where its MST crosses a door line.

    A place's vertices stay together along the edges of its MST that cross no
    door line, and along ``joined`` pairs ((n, n) bool: vertices the robot went
    between without crossing one) whose segment crosses none either; the
    components of those edges are the places, except that a piece lying
    wholly within ``doorway`` metres of a door line (a vertex made in the
    doorway) rejoins the largest piece of its place that is not one.
    Parts are (label, vertices ascending); the order is kept, each split place's
    pieces in order of their first vertex.
    """
    out: list[tuple[str, list[int]]] = []
    for lab, p in parts:
        ii = np.asarray(p, np.int64)
        if len(ii) < 2:
            out.append((lab, list(p)))
            continue
        a, b, _ = mst_edges(xy[ii])
        keep = ~crosses(xy[ii[a]], xy[ii[b]], doors)
        ea, eb = a[keep], b[keep]
        if joined is not None:
            ja, jb = np.nonzero(np.triu(joined[np.ix_(ii, ii)], 1))
            free = ~crosses(xy[ii[ja]], xy[ii[jb]], doors)
            ja, jb = ja[free], jb[free]
            ea, eb = np.concatenate([ea, ja]), np.concatenate([eb, jb])
        pieces = sorted(sorted(int(ii[c]) for c in comp) for comp in components(len(ii), ea, eb))
        if len(pieces) > 1 and doorway > 0:
            in_door = [bool(_near_door(xy[piece], doors, doorway).all()) for piece in pieces]
            rooms = [k for k, d in enumerate(in_door) if not d]
            if rooms:
                host = max(rooms, key=lambda k: len(pieces[k]))
                for k in (k for k, d in enumerate(in_door) if d):
                    pieces[host] += pieces[k]
                pieces = sorted(sorted(pieces[k]) for k in rooms)
        out.extend((lab, piece) for piece in pieces)
    return out


def rejoin_doorway_places(parts: list[tuple[str, list[int]]], xy: np.ndarray, doors: np.ndarray, joined: np.ndarray,
                          inside: np.ndarray, doorway: float = DOORWAY) -> list[tuple[str, list[int]]]:
    """The ``doorway_rejoin`` rule: a place made in a doorway joins the same-label place it came from.

    A place all of whose vertices lie within ``doorway`` metres of the door lines (a vertex
    or two the robot made as it stepped through a door, falling just past the line) is
    joined to the largest place of its label that ``joined`` ((n, n) bool: the robot went
    between the two vertices within the label, *across the door or not*) links it to and
    that is not itself such a place, provided the room past the door has a place of its own:
    ``inside`` ((n, n) bool: transitions that cross no door line) joins the doorway place to a
    place of another label (a small room whose only place is the doorway place keeps it).
    :func:`split_at_doors` does the same for the pieces
    of one place; this does it for a doorway place that the door lines had already kept
    apart from its own place (its links across the line dropped), which otherwise stays a
    place of its own in the room past the door, with the wrong label.  Places with no
    such partner are left as they are.  Parts are (label, vertices ascending).
    """
    if len(parts) < 2 or not len(doors):
        return parts
    labels = [lab for lab, _ in parts]
    parts = [list(p) for _, p in parts]
    in_door = [bool(_near_door(xy[p], doors, doorway).all()) for p in parts]
    for k in sorted(range(len(parts)), key=lambda i: len(parts[i])):
        if not in_door[k] or not parts[k]:
            continue
        partners = [j for j in range(len(parts)) if j != k and parts[j] and not in_door[j] and labels[j] == labels[k]
                    and joined[np.ix_(parts[k], parts[j])].any()]
        room_has_own = any(parts[j] and labels[j] != labels[k] and inside[np.ix_(parts[k], parts[j])].any() for j in range(len(parts)))
        if partners and room_has_own:
            host = max(partners, key=lambda j: len(parts[j]))
            parts[host] = sorted(parts[host] + parts[k])
            parts[k] = []
    return [(lab, p) for lab, p in zip(labels, parts) if p]


def door_rooms(frame_xy: np.ndarray, doors: np.ndarray) -> tuple[np.ndarray, list[tuple[int, bool]]]:
    """((frames,) int: the room behind a door each frame was in, numbered from 0, or -1; each room's (line, side)).

    A room behind a door is where the robot went when it crossed a door line and the next
    door line it crossed was the same one, back (in through a door and out through it): the
    frames after the first crossing up to the second are in the room on the far side of
    that line.  Visits through one line into one side are one room.  Frames on no such
    round trip (the corridor between two rooms, a room left by another door) are -1.
    A room's side is True when it lies left of its line (:func:`_side`).
    """
    fxy = np.asarray(frame_xy, float).reshape(-1, 2)
    out = np.full(len(fxy), -1, np.int64)
    if len(fxy) < 2 or not len(doors):
        return out, []
    hits = crossings(fxy[:-1], fxy[1:], doors)
    steps = np.flatnonzero(hits.any(axis=1))
    rooms: dict[tuple[int, bool], int] = {}
    for a, b in zip(steps[:-1], steps[1:]):
        la, lb = np.flatnonzero(hits[a]), np.flatnonzero(hits[b])
        if len(la) != 1 or len(lb) != 1 or la[0] != lb[0]:
            continue
        line = int(la[0])
        side = bool(_side(fxy[a + 1:a + 2], doors[line:line + 1])[0, 0])
        out[a + 1:b + 1] = rooms.setdefault((line, side), len(rooms))
    return out, list(rooms)


def _vertex_rooms(n: int, assoc: np.ndarray, regions: np.ndarray) -> np.ndarray:
    """(n,) int: the room behind a door (:func:`door_rooms`) most of each vertex's frames were in, -1 for none."""
    seen = assoc >= 0
    votes = np.zeros((n, int(regions.max(initial=-1)) + 2), np.int64)  # column 0: on no round trip
    np.add.at(votes, (assoc[seen], regions[seen] + 1), 1)
    return np.where(votes.sum(1) > 0, votes.argmax(1) - 1, -1)


def keep_door_rooms(parts: list[tuple[str, list[int]]], xy: np.ndarray, doors: np.ndarray, associations: Sequence[int],
                    rooms: tuple[np.ndarray, list[tuple[int, bool]]], frame_labels: Sequence[str],
                    min_vertices: int = 2) -> list[tuple[str, list[int]]]:
    """The ``door_rooms`` rule: every room the robot entered through a door keeps a place of its own.

    A vertex belongs to the room behind a door (:func:`door_rooms`) most of its frames
    were in, if any.  A room with at least ``min_vertices`` vertices none of whose places
    lies mostly in it gets back, as one place labelled by the most frequent voted label of
    their frames, the vertices held by places whose other vertices lie mostly on the far
    side of its door line (places of the room next door: an MST edge through the wall
    beside the door, or a patch absorbed across it, put them there), when those are most
    of its vertices.  (A room also entered another way has vertices of its own on its side
    of the line, in the place that holds its vertices: left alone.)
    ``rooms``: :func:`door_rooms` of the frames; ``xy``: the vertices.  Parts are
    (label, vertices ascending); new places come last.
    """
    regions, keys = rooms
    assoc = np.asarray(associations, np.int64)
    seen = assoc >= 0
    if not seen.any() or regions.max(initial=-1) < 0:
        return parts
    region_of = _vertex_rooms(len(xy), assoc, regions)
    out = [(lab, list(p)) for lab, p in parts]
    for r in range(len(keys)):
        mine = set(np.flatnonzero(region_of == r).tolist())
        if len(mine) < min_vertices:
            continue
        if any(2 * sum(v in mine for v in p) > len(p) for _, p in out if p):
            continue
        line, side = keys[r]
        taken: set[int] = set()
        for _, p in out:
            held = mine.intersection(p)
            others = [v for v in p if v not in mine]
            # A place whose other vertices lie mostly past the door line is the room next door's.
            if held and 2 * int((_side(xy[others], doors[line:line + 1])[:, 0] != side).sum()) > len(others):
                taken |= held
        if len(taken) < min_vertices or 2 * len(taken) <= len(mine):
            continue
        frames = np.flatnonzero(seen & (regions == r) & np.isin(assoc, list(taken)))
        names, counts = np.unique([frame_labels[k] for k in frames], return_counts=True)
        out = [(lab, [v for v in p if v not in taken]) for lab, p in out]
        out.append((str(names[np.argmax(counts)]), sorted(taken)))
    return [(lab, p) for lab, p in out if p]


def vote_door_rooms(parts: list[tuple[str, list[int]]], doors: np.ndarray, associations: Sequence[int],
                    rooms: tuple[np.ndarray, list[tuple[int, bool]]], frame_labels: Sequence[str], frame_xy: np.ndarray,
                    depth: float = 1.0) -> list[tuple[str, list[int]]]:
    """The ``door_room_vote`` rule: the places wholly inside a room entered and left through one door are one place,
    of the room's own label.

    As the robot steps into a room, and as it turns to leave, its camera still sees the
    place behind the door: the frames within ``depth`` metres of the door line vote for
    the corridor, and a small room's entrance becomes a place of the corridor's label
    beside the room's own.  A room behind a door (:func:`door_rooms`: in through a door
    line and out through it, no other line crossed) has no other door line inside, so
    its places (those all of whose vertices belong to it, as in :func:`keep_door_rooms`)
    are joined.  The joined place keeps the label of most vertices among the room's places
    that are not labelled like the place outside (the labels of the frames just before the
    robot went in and just after it came out; ties go to the label more of the deep frames
    voted); when every place in it is labelled like the outside, it takes the vote of the
    room's frames farther than ``depth`` from the door line (all its frames when none is).
    Parts are (label, vertices ascending); a joined place takes the position of its first part.
    """
    regions, keys = rooms
    assoc = np.asarray(associations, np.int64)
    seen = assoc >= 0
    if not seen.any() or regions.max(initial=-1) < 0:
        return parts
    region_of = _vertex_rooms(1 + max(int(assoc.max()), max((max(p) for _, p in parts if p), default=-1)), assoc, regions)
    fxy = np.asarray(frame_xy, float).reshape(-1, 2)
    out = [(lab, list(p)) for lab, p in parts]
    for r, (line, _) in enumerate(keys):
        inside = [k for k, (_, p) in enumerate(out) if p and all(region_of[v] == r for v in p)]
        if not inside:
            continue
        here = regions == r
        frames = np.flatnonzero(here)
        deep = frames[_door_distances(fxy[frames], doors[line:line + 1])[:, 0] > depth]
        votes = Counter(str(frame_labels[k]) for k in (deep if len(deep) else frames))
        # The labels of the frames just before each way in and just after each way out: the place
        # the robot came from and went to, whose look the entrance's frames share.
        ins = np.flatnonzero(here & ~np.r_[False, here[:-1]])
        outs = np.flatnonzero(here & ~np.r_[here[1:], False])
        outside = {str(frame_labels[k - 1]) for k in ins if k > 0} | {str(frame_labels[k + 1]) for k in outs if k + 1 < len(here)}
        own: Counter[str] = Counter()
        for k in inside:
            if out[k][0] not in outside:
                own[out[k][0]] += len(out[k][1])
        if own:  # the place graph's own label for the room stands: the one of most vertices, ties by the vote
            label = max(sorted(own), key=lambda lab: (own[lab], votes[lab]))
        else:  # every place in it looks like the place outside: the deep frames' vote names the room
            label = max(sorted(votes), key=votes.__getitem__)
        if len(inside) == 1 and out[inside[0]][0] == label:
            continue
        joined = sorted(v for k in inside for v in out[k][1])
        out[inside[0]] = (label, joined)
        for k in inside[1:]:
            out[k] = (out[k][0], [])
    return [(lab, p) for lab, p in out if p]
