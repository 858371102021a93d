"""The augmented navigation graph (ANG) of paper 001 (sections 4.1 and 4.2).

LSTM vertices are grouped by label; each group is split into places by the MST of the
vertex coordinates cut at the group's T_ed, with the further rules documented in
:meth:`AugmentedNavigationGraph.build`; edges between places are weighted by eq. (4)
from the TAM.  Go-to plans and localisation are in :mod:`mapping.placeroutes`.
"""

from __future__ import annotations

import math
from typing import Sequence

import networkx as nx
import numpy as np

from mapping import placedoors, placeroutes
from mapping.placetypes import LstmVertex, Place, PlaceGraphParams, Route, place_phrase
from mapping.spanning import components, mst_edges
from perception.places import PlaceError

__all__ = ["AugmentedNavigationGraph", "mst_partition"]


class AugmentedNavigationGraph:
    """Places (groups of LSTM vertices) and the transition probabilities between them.

    Build it with :meth:`build` (or :meth:`PlaceGraphBuilder.ang`).

    Attributes:
        places: the places, in the order they were first seen.
        transitions: (place A, place B) -> e_AB of eq. (4), only the non-zero ones.
        t_ed: label -> the MST splitting threshold T_ed used for that label group (metres).
        graph: a networkx DiGraph of the places, edge attribute ``p`` = e_AB.
        nav: the undirected graph routes are planned on (edge ``weight`` = 1/e, the larger of the two directions).
        xy: (n, 2) the LSTM vertex coordinates.
    """

    def __init__(self, vertices: Sequence[LstmVertex], histograms: np.ndarray, places: Sequence[Place], transitions: dict[tuple[str, str], float], t_ed: dict[str, float]):
        self.vertices = tuple(vertices)
        self.histograms = histograms
        self.places = tuple(places)
        self.transitions = dict(transitions)
        self.t_ed = {lab: float(v) for lab, v in t_ed.items()}
        self._by_name = {p.name: p for p in self.places}
        self._place_of = np.full(len(self.vertices), -1, np.int64)
        for i, p in enumerate(self.places):
            self._place_of[list(p.vertices)] = i
        self.graph = nx.DiGraph()
        for p in self.places:
            self.graph.add_node(p.name, label=p.label)
        for (a, b), e in self.transitions.items():
            self.graph.add_edge(a, b, p=e)
        # Doors work both ways: a transition seen only as B -> A still lets a route go A -> B.
        self.nav = nx.Graph()
        self.nav.add_nodes_from(p.name for p in self.places)
        for (a, b), e in self.transitions.items():
            w = 1.0 / max(e, self.transitions.get((b, a), 0.0))
            self.nav.add_edge(a, b, weight=w)
        self.xy = np.asarray([(v.x, v.y) for v in self.vertices], float).reshape(-1, 2)

    # ------------------------------------------------------------------ construction

    @classmethod
    def build(cls, vertices: Sequence[LstmVertex], histograms: np.ndarray, tam: np.ndarray, params: PlaceGraphParams,
              associations: Sequence[int] | None = None, odometer: Sequence[float] | None = None,
              frame_labels: Sequence[str] | None = None, frame_xy: Sequence[Sequence[float]] | None = None) -> "AugmentedNavigationGraph":
        """Group the LSTM by label, split each group into places, weigh edges by eq. (4).

        1. Each label group's Euclidean MST is cut at every edge longer than
           the group's T_ed (the outlier fence of its MST edge lengths, at
           least ``min_split``); vertices the robot went between within the
           label (:func:`_temporal_links`) stay together even when farther.
        2. Misrecognition bursts (``burst_travel``; needs ``associations``
           and ``odometer``) and patches within ``absorb_reach`` of a linked
           place join the places around them.
        3. A place whose two sides are joined only spatially, never
           temporally, with another place's vertex between them, is split
           (MST edges longer than ``interpose_min`` only).
        4. ``door_split`` with ``door_lines`` (:mod:`mapping.placedoors`): no
           temporal link between vertices the robot went between across a door
           line, no MST part, link or absorption across one (transitions that
           only ever cross a door do not link; a link whose segment crosses one
           does not join), and every place is split where its MST and links
           cross a door line (a piece made in the doorway rejoins its place);
           ``doorway_rejoin``: a whole place made in a doorway, just past the
           line, joins the same-label place the robot came from through the door
           when the room past the door has a place of its own
           (:func:`mapping.placedoors.rejoin_doorway_places`); ``door_rooms``
           (with ``frame_xy``): a room entered and left through one door that no
           place holds mostly gets its vertices back as a place
           (:func:`mapping.placedoors.keep_door_rooms`); ``door_room_vote``: the
           places wholly inside such a room are one, of their own label, or of its
           deep frames' vote when all look like the outside
           (:func:`mapping.placedoors.vote_door_rooms`).
           Eq. (4) still counts every transition: the door is an edge between
           the two places.

        Args:
            vertices, histograms, tam: the LSTM and TAM.
            params: the thresholds.
            associations: the LSTM vertex of each frame (-1: none), in time order.
            odometer: metres driven up to each frame.
            frame_labels: the voted label of each frame.
            frame_xy: where the robot was at each frame (absorption measures a
                place by where its frames were seen, not only its vertices).
        """
        n = len(vertices)
        if tam.shape != (n, n):
            raise PlaceError(f"TAM is {tam.shape}, expected ({n}, {n}) for {n} LSTM vertices")
        xy = np.asarray([(v.x, v.y) for v in vertices], float).reshape(-1, 2)
        labels = [v.label for v in vertices]
        groups: dict[str, list[int]] = {}
        for i, lab in enumerate(labels):
            groups.setdefault(lab, []).append(i)
        doors = placedoors.door_array(params.door_lines) if params.door_split else np.zeros((0, 2, 2))
        epochs, linking_tam = None, tam
        if len(doors):
            epochs, linking_tam = _door_free(tam, xy, doors, associations, frame_xy)
        links = _temporal_links(linking_tam, labels, associations, frame_labels, epochs) if params.temporal else np.zeros((n, n), bool)
        t_ed: dict[str, float] = {}
        parts: list[tuple[str, list[int]]] = []
        for lab, idx in groups.items():
            ii = np.asarray(idx)
            cut, t_ed[lab] = mst_partition(xy[ii], params.fence_k, params.min_split)
            if len(doors):
                cut = [piece for _, piece in placedoors.split_at_doors([(lab, c) for c in cut], xy[ii], doors)]
            # Same place: one part of the repeated MST cut, or the robot went from one to the other within the label.
            pa = np.concatenate([np.asarray(c[:-1], np.int64) for c in cut]) if cut else np.zeros(0, np.int64)
            pb = np.concatenate([np.asarray(c[1:], np.int64) for c in cut]) if cut else np.zeros(0, np.int64)
            ta, tb = np.nonzero(np.triu(links[np.ix_(ii, ii)], 1))
            if len(doors):  # a link whose segment crosses a door line does not join (the jambs are walls)
                free = ~placedoors.crosses(xy[ii[ta]], xy[ii[tb]], doors)
                ta, tb = ta[free], tb[free]
            for comp in components(len(ii), np.concatenate([pa, ta]), np.concatenate([pb, tb])):
                parts.append((lab, sorted(int(ii[k]) for k in comp)))
        if associations is not None and odometer is not None and params.burst_travel > 0:
            parts = _merge_bursts(parts, xy, np.asarray(associations, np.int64), np.asarray(odometer, float), params.burst_travel)
        seen_at = None
        if frame_xy is not None and associations is not None and len(frame_xy) == len(associations):
            assoc_a = np.asarray(associations, np.int64)
            fxy = np.asarray(frame_xy, float).reshape(-1, 2)
            if frame_labels is not None and len(frame_labels) == len(assoc_a):
                same = np.asarray([a >= 0 and labels[a] == fl for a, fl in zip(assoc_a.tolist(), frame_labels)], bool)
                assoc_a = np.where(same, assoc_a, -1)
            seen_at = (assoc_a, fxy)
        parts = _absorb(parts, xy, linking_tam, params.absorb_reach, seen_at, params.absorb_same_label)
        labelled = _split_interposed(parts, xy, links, params.interpose_min) if params.temporal and params.interpose else parts
        if len(doors):
            labelled = placedoors.split_at_doors(labelled, xy, doors, links | (linking_tam + linking_tam.T > 0))
            if params.doorway_rejoin:  # links across the door lines too: where the robot came from
                through = (_temporal_links(tam, labels, associations, frame_labels) if params.temporal else np.zeros((n, n), bool)) | (tam + tam.T > 0)
                labelled = placedoors.rejoin_doorway_places(labelled, xy, doors, through, linking_tam + linking_tam.T > 0)
            if (params.door_rooms or params.door_room_vote) and frame_xy is not None and associations is not None \
                    and frame_labels is not None and len(frame_xy) == len(associations) == len(frame_labels):
                rooms = placedoors.door_rooms(np.asarray(frame_xy, float), doors)
                if params.door_rooms:
                    labelled = placedoors.keep_door_rooms(labelled, xy, doors, associations, rooms, frame_labels)
                if params.door_room_vote:
                    labelled = placedoors.vote_door_rooms(labelled, doors, associations, rooms, frame_labels, frame_xy)
        labelled.sort(key=lambda lp: lp[1][0])
        count: dict[str, int] = {}
        places = []
        for lab, p in labelled:
            count[lab] = count.get(lab, 0) + 1
            places.append(Place(f"{lab}{count[lab]}", lab, tuple(p)))
        total = float(tam.sum())
        transitions: dict[tuple[str, str], float] = {}
        if total > 0:
            member = np.zeros((len(places), n))
            for i, p in enumerate(places):
                member[i, list(p.vertices)] = 1.0
            flow = member @ tam @ member.T  # eq. (4) numerators for every pair of places
            for i, pa in enumerate(places):
                for j, pb in enumerate(places):
                    if i != j and flow[i, j] > 0:
                        transitions[(pa.name, pb.name)] = float(flow[i, j] / total)
        return cls(vertices, histograms, places, transitions, t_ed)

    # ------------------------------------------------------------------ queries

    def place(self, name: str) -> Place:
        """The place called ``name``, its phrase (``'office 1'``), or its label when only one place has it.

        Raises:
            PlaceError: no such place, or a label that several places share
                (the message lists the candidates or the known places).
        """
        p = self._by_name.get(name)
        if p is not None:
            return p
        words = " ".join(name.strip().lower().split())
        for q in self.places:
            if place_phrase(q.name) == words:
                return q
        of_label = [q for q in self.places if q.label == name or place_phrase(q.label) == words]
        if len(of_label) == 1:
            return of_label[0]
        if of_label:
            raise PlaceError(f"{name!r} is ambiguous: say which of {', '.join(q.name for q in of_label)}")
        raise PlaceError(f"unknown place {name!r}; known places: {', '.join(self._by_name) or 'none'}")

    def place_of_vertex(self, vertex: int) -> Place:
        """The place that holds LSTM vertex ``vertex``."""
        return self.places[int(self._place_of[vertex])]

    def route(self, start: str, goal: str, from_xy: Sequence[float] | None = None) -> Route:
        """Plan a go-to from place ``start`` to place ``goal`` (:func:`mapping.placeroutes.route`)."""
        return placeroutes.route(self, self.place(start), self.place(goal), from_xy)

    def localise(self, histogram: np.ndarray, margins: np.ndarray, classes: Sequence[str], aggregate: str = "sum") -> Place:
        """The place a frame was taken in (:func:`mapping.placeroutes.localise`)."""
        return placeroutes.localise(self, histogram, margins, classes, aggregate)

    def nearest_place(self, x: float, y: float) -> Place:
        """The place of the LSTM vertex nearest (x, y) (where a robot with a known pose is)."""
        if not len(self.xy):
            raise PlaceError("the place graph has no vertex yet")
        return self.place_of_vertex(int(np.argmin(np.hypot(self.xy[:, 0] - x, self.xy[:, 1] - y))))


# ---------------------------------------------------------------------- partitioning rules


def mst_partition(xy: np.ndarray, k: float, floor: float = 0.0) -> tuple[list[list[int]], float]:
    """Paper 001's split of one label group: cut the MST at T_ed, repeated on each part.

    Each part's MST edges longer than its own T_ed (:func:`_outlier_fence`) are cut;
    the parts this leaves are examined the same way, until no part has an edge longer
    than its T_ed (a part of fewer than five vertices has no distribution of its own and
    stays whole).  Returns the parts (lists of indices into ``xy``, ascending) and the
    T_ed of the whole group.
    """
    n = len(xy)
    _, _, w0 = mst_edges(xy)
    top = _outlier_fence(w0, k, floor)
    todo, done = [list(range(n))], []
    while todo:
        part = todo.pop()
        a, b, w = mst_edges(xy[part])
        # A part the cut made, with too few edges to have outliers, is not cut again.
        fence = top if len(part) == n else (_outlier_fence(w, k, floor) if len(w) >= 4 else math.inf)
        keep = w <= fence
        if keep.all():
            done.append(part)
            continue
        for comp in components(len(part), a[keep], b[keep]):
            todo.append([part[c] for c in comp])
    return sorted(sorted(p) for p in done), top


def _outlier_fence(lengths: np.ndarray, k: float, floor: float) -> float:
    """T_ed: the upper outlier fence Q3 + k IQR of the MST edge lengths, at least ``floor``.

    Fewer than four lengths make no distribution to find outliers in: then ``floor``,
    or no cut (infinity) when there is no floor (the paper).
    """
    if len(lengths) < 4:
        return float(floor) if floor > 0 else math.inf
    q1, q3 = np.percentile(lengths, [25, 75])
    return float(max(q3 + k * (q3 - q1), floor))


def _absorb(parts: list[tuple[str, list[int]]], xy: np.ndarray, tam: np.ndarray, reach: float, seen_at=None, same_label: bool = False) -> list[tuple[str, list[int]]]:
    """Merge each place that lies within ``reach`` of a TAM-linked place into it.

    A place P is absorbed by a place Q of another label (of any label with
    ``same_label``) it has a transition with (either way) when every vertex
    of P, and every pose at which a frame voted with P's label was
    associated with one of them (``seen_at`` = (association, frame xy) per
    frame, when known), is within ``reach`` of some vertex of Q: where the
    robot saw P, not only where P's vertices happen to be made (a small room
    whose frames resemble each other gets vertices only at its door).  Two
    same-label places side by side may be two rooms with a door between, so
    only ``same_label`` lets one absorb the other.  Smallest places are examined first, one merge at a time, until none is left; P
    joins the Q it lies closest to, and the merged place has Q's label.
    Parts are (label, vertices); vertices stay ascending.
    """
    if reach <= 0 or len(parts) < 2:
        return parts
    labels = [lab for lab, _ in parts]
    parts = [list(p) for _, p in parts]
    while True:
        n = len(parts)
        member = np.zeros((n, tam.shape[0]))
        for i, p in enumerate(parts):
            member[i, p] = 1.0
        flow = member @ tam @ member.T
        linked = (flow + flow.T) > 0
        merged = False
        for i in sorted(range(n), key=lambda k: (len(parts[k]), parts[k][0])):
            best, far = -1, reach
            pts = xy[parts[i]]
            if seen_at is not None:
                pts = np.vstack([pts, seen_at[1][np.isin(seen_at[0], parts[i])]])
            for j in np.flatnonzero(linked[i]).tolist():
                if j == i or (not same_label and labels[j] == labels[i]):
                    continue
                q = xy[parts[j]]
                d = float(np.sqrt(((pts[:, None, :] - q[None, :, :]) ** 2).sum(-1)).min(1).max())
                if d <= far:
                    best, far = j, d
            if best >= 0:
                parts[best] = sorted(parts[best] + parts[i])
                del parts[i], labels[i]
                merged = True
                break
        if not merged:
            return list(zip(labels, parts))


def _door_free(tam: np.ndarray, xy: np.ndarray, doors: np.ndarray, associations, frame_xy) -> tuple[np.ndarray | None, np.ndarray]:
    """(door epoch of each frame or None, the TAM less the transitions that only ever cross a door line).

    With the frames' poses, a transition crosses a door when the robot crossed a
    door line between its two frames; without them (a graph saved before frame
    poses were kept), when the segment between the two vertices crosses one.
    """
    n = tam.shape[0]
    if associations is not None and frame_xy is not None and len(frame_xy) == len(associations) and len(associations):
        epochs = placedoors.door_epochs(np.asarray(frame_xy, float), doors)
        across = placedoors.transitions_across(n, associations, epochs)
    else:
        epochs = None
        across = np.zeros((n, n), bool)
        a, b = np.nonzero(tam + tam.T > 0)
        across[a, b] = placedoors.crosses(xy[a], xy[b], doors)
    return epochs, np.where(across, 0.0, tam)


def _temporal_links(tam: np.ndarray, labels: Sequence[str], associations: Sequence[int] | None, frame_labels: Sequence[str] | None,
                    epochs: np.ndarray | None = None) -> np.ndarray:
    """Which LSTM vertices of one label the robot went between without passing another label.

    Two vertices are linked when the TAM has a transition between them (either
    way) or when frames of one unbroken run of frames voted with their label
    were associated with both (frames associated with no vertex, or with a
    vertex of another label, do not break the run: the vote says where the
    robot is).  With ``epochs`` (door lines crossed by each frame,
    :func:`mapping.placedoors.door_epochs`) a door crossed ends the run.
    Returns a symmetric boolean |V| x |V| matrix; only links between vertices
    of the same label are used.
    """
    linked = (tam + tam.T) > 0
    if associations is None or frame_labels is None:
        return linked
    last, run_label, run_epoch = -1, None, None
    for k, (v, lab) in enumerate(zip(associations, frame_labels)):
        epoch = None if epochs is None else int(epochs[k])
        if lab != run_label or epoch != run_epoch:
            last, run_label, run_epoch = -1, lab, epoch
        if v >= 0 and labels[v] == lab:
            if last >= 0 and last != v:
                linked[last, v] = linked[v, last] = True
            last = v
    return linked


def _merge_bursts(parts: list[tuple[str, list[int]]], xy: np.ndarray, assoc: np.ndarray, odo: np.ndarray, travel: float) -> list[tuple[str, list[int]]]:
    """Give the vertices of every misrecognition burst to the places around it.

    A place is a burst when the robot was in it once (its frames form one
    stretch of the trajectory that no other place interrupts), drove less than
    ``travel`` metres during that stretch, and came from one place and went on
    to another, different one: it was crossed in passing.  (A room entered and
    left through the same place, however briefly, stays: that is a dead-end
    room.)  The shortest burst goes first: each of its vertices joins
    whichever of its two neighbours holds the vertex nearest to it; then the
    bursts are found again, until none is left.
    """
    parts = [(lab, list(p)) for lab, p in parts]
    seen = np.flatnonzero(assoc >= 0)
    while len(parts) >= 3 and len(seen):
        place_of = np.full(len(xy), -1, np.int64)
        for k, (_, p) in enumerate(parts):
            place_of[p] = k
        seq = place_of[assoc[seen]]  # the place of each frame that has one, in time order
        best, hosts, shortest = -1, (0, 0), travel
        for k in range(len(parts)):
            at = np.flatnonzero(seq == k)
            if not len(at) or at[-1] - at[0] + 1 != len(at):  # never seen, or seen in several visits
                continue
            if at[0] == 0 or at[-1] == len(seq) - 1:  # the trajectory starts or ends in it
                continue
            before, after = int(seq[at[0] - 1]), int(seq[at[-1] + 1])
            if before == after:
                continue
            driven = float(odo[seen[at[-1]]] - odo[seen[at[0]]])
            if driven < shortest:
                best, hosts, shortest = k, (before, after), driven
        if best < 0:
            break
        own = [xy[parts[h][1]] for h in hosts]
        for v in parts[best][1]:
            d = [float(np.hypot(*(q - xy[v]).T).min()) for q in own]
            parts[hosts[int(np.argmin(d))]][1].append(v)
        del parts[best]
        for _, p in parts:
            p.sort()
    return parts


def _split_interposed(parts: list[tuple[str, list[int]]], xy: np.ndarray, linked: np.ndarray, shortest: float = 0.0) -> list[tuple[str, list[int]]]:
    """Split a place where the robot only ever went from one side to the other through another place.

    Within a place, vertices are temporally connected when a chain of
    transitions inside the place joins them.  An edge of the place's MST
    whose two ends are not temporally connected is cut when a vertex of
    another place lies in its lune (closer to both ends than they are to
    each other): that place is between them.  Only edges longer than
    ``shortest`` (T_delta) are cut: nothing the topological map resolves
    lies between two vertices closer than its spacing.
    """
    out: list[tuple[str, list[int]]] = []
    owner = np.full(len(xy), -1, np.int64)
    for k, (_, p) in enumerate(parts):
        owner[p] = k
    for k, (lab, p) in enumerate(parts):
        ii = np.asarray(p)
        ta, tb = np.nonzero(np.triu(linked[np.ix_(ii, ii)], 1))
        tc = components(len(ii), ta, tb)
        if len(tc) < 2:
            out.append((lab, p))
            continue
        tid = np.empty(len(ii), np.int64)
        for c, comp in enumerate(tc):
            tid[comp] = c
        a, b, w = mst_edges(xy[ii])
        keep = np.ones(len(a), bool)
        other = np.flatnonzero(owner != k)
        if len(other):
            for e in np.flatnonzero((tid[a] != tid[b]) & (w > shortest)).tolist():
                da = np.hypot(*(xy[other] - xy[ii[a[e]]]).T)
                db = np.hypot(*(xy[other] - xy[ii[b[e]]]).T)
                keep[e] = not bool(np.any(np.maximum(da, db) < w[e]))
        for comp in components(len(ii), a[keep], b[keep]):
            out.append((lab, sorted(int(ii[c]) for c in comp)))
    return out
