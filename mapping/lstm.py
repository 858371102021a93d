"""The topological map (TM), the labeled sparse topological map (LSTM) and the temporal
adjacency matrix (TAM) of paper 001 (sections 3.2 to 4.1), built frame by frame.

See :mod:`mapping.placegraph` for the whole pipeline; :meth:`PlaceGraphBuilder.ang`
recalls the augmented navigation graph (:mod:`mapping.ang`).
"""

from __future__ import annotations

import math
from collections import deque
from pathlib import Path
from typing import Sequence

import numpy as np

from mapping import placedoors
from mapping.ang import AugmentedNavigationGraph
from mapping.placetypes import LstmVertex, PlaceGraphParams
from perception.places import PlaceError

__all__ = ["TopologicalMap", "PlaceGraphBuilder"]

_STATE_FORMAT = "semmap-placegraph-1"


class TopologicalMap:
    """A vertex whenever the robot is farther than ``t_delta`` from all vertices.

    Each vertex keeps its pose and label; an edge joins it to the vertex
    created before it.  A grid of ``t_delta`` cells finds the near vertices,
    so adding a pose costs the same however large the map grows.
    """

    def __init__(self, t_delta: float = 1.0):
        self.t_delta = float(t_delta)
        self.poses: list[tuple[float, float]] = []
        self.labels: list[str] = []
        self.edges: list[tuple[int, int]] = []
        self._grid: dict[tuple[int, int], list[int]] = {}

    def __len__(self) -> int:
        return len(self.poses)

    def update(self, x: float, y: float, label: str) -> int | None:
        """Add a vertex at (x, y) if every vertex is farther than ``t_delta``; its index, or None."""
        cx, cy = int(math.floor(x / self.t_delta)), int(math.floor(y / self.t_delta))
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for i in self._grid.get((cx + dx, cy + dy), ()):
                    px, py = self.poses[i]
                    if (px - x) ** 2 + (py - y) ** 2 <= self.t_delta**2:
                        return None
        i = len(self.poses)
        self.poses.append((float(x), float(y)))
        self.labels.append(label)
        if i:
            self.edges.append((i - 1, i))
        self._grid.setdefault((cx, cy), []).append(i)
        return i


class PlaceGraphBuilder:
    """Builds the TM, LSTM and TAM frame by frame; recalls the ANG at any moment.

    Args:
        classes: the place categories, in the order of the margins given to :meth:`add`.
        params: the thresholds.

    Examples:
        >>> import numpy as np
        >>> b = PlaceGraphBuilder(["corridor", "office"], PlaceGraphParams(window=1))
        >>> b.add((0.0, 0.0, 0.0), np.array([1.0, 0.0]), np.array([1.0, -1.0]))
        >>> b.add((3.0, 0.0, 0.0), np.array([0.0, 1.0]), np.array([-1.0, 1.0]))
        >>> [p.name for p in b.ang().places]
        ['corridor1', 'office1']
    """

    def __init__(self, classes: Sequence[str], params: PlaceGraphParams | None = None):
        if len(classes) < 1 or len(set(classes)) != len(classes):
            raise PlaceError(f"place graph: classes must be distinct names, got {list(classes)}")
        self.classes = tuple(classes)
        self.params = params or PlaceGraphParams()
        self.topological_map = TopologicalMap(self.params.t_delta)
        self.vertices: list[LstmVertex] = []
        self._hist = np.zeros((0, 0))
        self._xy = np.zeros((0, 2))
        self._tam = np.zeros((0, 0))
        self._n_vertices = 0
        self._buffer: deque = deque()  # (frame, pose, hist, margins, own label index)
        self._frames_in = 0
        self._frames_done = 0
        self._previous: int | None = None
        self._last_xy: tuple[float, float] | None = None
        self._last_vertex: int | None = None  # the vertex of the last frame that had one
        self._last_vertex_odo = 0.0  # the odometer at that frame
        self.associations: list[int] = []  # LSTM vertex of each processed frame (-1: none yet)
        self.frame_labels: list[str] = []  # voted label of each processed frame
        self.odometer: list[float] = []  # metres driven up to each processed frame
        self.frame_xy: list[tuple[float, float]] = []  # where the robot was at each processed frame
        # door_association: the door lines crossed an odd number of times so far (bit mask), and
        # that mask at each vertex's last frame; a vertex whose mask differs is behind a door.
        use_doors = self.params.door_association and self.params.door_lines
        self._doors = placedoors.door_array(self.params.door_lines) if use_doors else np.zeros((0, 2, 2))
        self._parity = 0
        self._vertex_parity: list[int] = []

    # ------------------------------------------------------------------ input

    def add(self, pose: Sequence[float], histogram: np.ndarray, margins: np.ndarray) -> None:
        """Feed the next frame: robot pose (x, y, theta), its histogram and SVM margins.

        Raises:
            PlaceError: the margins do not have one value per class, or the
                histogram's size changed.
        """
        h = np.asarray(histogram, np.float64).ravel()
        m = np.asarray(margins, np.float64).ravel()
        if m.shape[0] != len(self.classes):
            raise PlaceError(f"frame {self._frames_in}: {m.shape[0]} margins for {len(self.classes)} classes")
        if self._hist.shape[1] and h.shape[0] != self._hist.shape[1]:
            raise PlaceError(f"frame {self._frames_in}: histogram has {h.shape[0]} bins, earlier frames {self._hist.shape[1]}")
        if self._hist.shape[1] == 0:
            self._hist = np.zeros((16, h.shape[0]))
        self._buffer.append((self._frames_in, (float(pose[0]), float(pose[1])), h, m, int(np.argmax(m))))
        self._frames_in += 1
        half = self.params.window // 2
        # Frame t is processed once frames up to t + w/2 have arrived.
        while len(self._buffer) > half and self._frames_done + half < self._frames_in:
            self._process(self._frames_done)

    def add_many(self, poses: np.ndarray, histograms: np.ndarray, margins: np.ndarray) -> None:
        """Feed many frames at once (same as calling :meth:`add` for each)."""
        if not len(poses) == len(histograms) == len(margins):
            raise PlaceError(f"{len(poses)} poses, {len(histograms)} histograms and {len(margins)} margin rows: they must match")
        for p, h, m in zip(poses, histograms, margins):
            self.add(p, h, m)

    def flush(self) -> None:
        """Process the frames still waiting for their window (at the end of a trajectory)."""
        while self._frames_done < self._frames_in:
            self._process(self._frames_done)

    @property
    def frames_processed(self) -> int:
        """How many frames are in the maps so far."""
        return self._frames_done

    @property
    def tam(self) -> np.ndarray:
        """The temporal adjacency matrix T (|V_LSTM| x |V_LSTM|) of transition counts."""
        n = self._n_vertices
        return self._tam[:n, :n].copy()

    @property
    def histograms(self) -> np.ndarray:
        """The LSTM vertices' histograms (|V_LSTM|, N_Q)."""
        return self._hist[: self._n_vertices].copy()

    # ------------------------------------------------------------------ processing

    def _process(self, t: int) -> None:
        p = self.params
        half = p.window // 2
        # Frames of the window still held: the buffer holds frames >= t - half.
        window = [item for item in self._buffer if t - half <= item[0] <= t + half]
        item = next(it for it in window if it[0] == t)
        _, (x, y), h, m, own = item
        votes = np.zeros(len(self.classes))
        strength = np.zeros(len(self.classes))
        for _, _, _, mm, lab in window:
            votes[lab] += 1
            strength[lab] += mm[lab]
        best = votes.max()
        tied = np.flatnonzero(votes == best)
        voted = int(tied[np.argmax(strength[tied])])
        label = self.classes[voted]
        if len(self._doors) and self._last_xy is not None:
            self._parity ^= placedoors.door_parity(self._last_xy, (x, y), self._doors)

        self.topological_map.update(x, y, label)

        n = self._n_vertices
        d2 = None
        if n:
            diff = self._hist[:n] - h
            d2 = np.einsum("ij,ij->i", diff, diff)
        # Criterion (2): a majority (more than half of the window) endorses the frame's own label.
        endorsed = own == voted and 2 * votes[voted] > len(window)
        if p.claim_margin is not None and not m[own] > p.claim_margin and self._covered(x, y, p.claim_where_covered):
            endorsed = False
        # Criterion (1): the frame is new when no vertex that describes where the robot is (within
        # novelty_reach) has a histogram within T_LSTM of it.  A look-alike vertex tens of metres away
        # (another room, maybe of another label) does not describe this area.
        known = False
        if n:
            r2 = np.einsum("ij,ij->i", self._xy[:n] - (x, y), self._xy[:n] - (x, y))
            here = self._here(r2 <= p.novelty_reach**2)
            known = bool(here.any()) and float(d2[here].min()) <= p.t_lstm**2
        new_vertex = not known and endorsed
        if new_vertex:
            v = self._append_vertex(x, y, h, label, t)
        elif n and not p.assoc_gate:
            v = int(np.argmin(d2))  # the paper: the vertex of least histogram distance
        elif n:
            v = self._associate(x, y, d2, label)
        else:
            v = -1
        if v < 0 and p.assoc_gate and self._previous is not None and self._previous >= 0:
            # No vertex of the voted label near: the robot is still where it last was, if that
            # vertex is still near; otherwise it has left every vertex behind and the chain breaks.
            px, py = self._xy[self._previous]
            if (px - x) ** 2 + (py - y) ** 2 <= p.assoc_radius**2:
                v = self._previous
        odo = 0.0 if self._last_xy is None else self.odometer[-1] + math.hypot(x - self._last_xy[0], y - self._last_xy[1])
        last = self._last_vertex  # the vertex of the last frame that had one (across frames with none)
        if last is not None and v >= 0 and (not p.assoc_gate or odo - self._last_vertex_odo <= p.assoc_radius + p.t_delta):
            # A transition joins the vertex the robot was last at and the one it is at now, when it
            # drove little in between: a jump in the trajectory (or a long stretch at no vertex)
            # starts the chain again.
            self._tam[last, v] += 1.0
        self._previous = v
        if v >= 0:
            self._last_vertex, self._last_vertex_odo = v, odo
            self._vertex_parity[v] = self._parity
        self.associations.append(v)
        self.frame_labels.append(label)
        self.odometer.append(odo)
        self.frame_xy.append((x, y))
        self._last_xy = (x, y)
        self._frames_done += 1
        while self._buffer and self._buffer[0][0] < self._frames_done - half:
            self._buffer.popleft()

    def _covered(self, x: float, y: float, only_where_covered: bool) -> bool:
        """Whether the own-margin test applies at (x, y): always, or (``claim_where_covered``)
        only where the LSTM already has a vertex within T_delta."""
        n = self._n_vertices
        if not only_where_covered:
            return True
        if not n:
            return False
        r2 = np.einsum("ij,ij->i", self._xy[:n] - (x, y), self._xy[:n] - (x, y))
        return bool(self._here(r2 <= self.params.t_delta**2).any())

    def _here(self, near: np.ndarray) -> np.ndarray:
        """``near`` (bool per vertex) less the vertices left behind a door line (``door_association``)."""
        if not len(self._doors):
            return near
        out = near.copy()
        for i in np.flatnonzero(near).tolist():
            out[i] = self._vertex_parity[i] == self._parity
        return out

    def _append_vertex(self, x: float, y: float, h: np.ndarray, label: str, frame: int) -> int:
        n = self._n_vertices
        if self._hist.shape[1] == 0:
            self._hist = np.zeros((16, len(h)))
        if n == self._hist.shape[0]:
            self._hist = np.vstack([self._hist, np.zeros_like(self._hist)])
        if n >= self._xy.shape[0]:
            self._xy = np.vstack([self._xy, np.zeros((max(16, n), 2))])
        if n >= self._tam.shape[0]:
            size = max(16, 2 * n)
            grown = np.zeros((size, size))
            grown[:n, :n] = self._tam[:n, :n]
            self._tam = grown
        self._hist[n] = h
        self._xy[n] = (x, y)
        self.vertices.append(LstmVertex(n, float(x), float(y), label, frame))
        self._vertex_parity.append(self._parity)
        self._n_vertices = n + 1
        return n

    def _associate(self, x: float, y: float, d2: np.ndarray, label: str) -> int:
        n = self._n_vertices
        r2 = np.einsum("ij,ij->i", self._xy[:n] - (x, y), self._xy[:n] - (x, y))
        prev = self._previous
        # While the robot is still near its previous vertex, of the same label, it may move on to
        # any vertex of that label within assoc_radius.  Otherwise (it enters a place of another
        # label, has left its vertex behind, or has none) it must be at a vertex, within T_delta:
        # a jump to a vertex metres away, across a corridor, would make a transition (the evidence
        # ANG edges and places are made of) between rooms that are not adjacent.
        around = prev is not None and prev >= 0 and self.vertices[prev].label == label and r2[prev] <= self.params.assoc_radius**2
        radius = self.params.assoc_radius if around else self.params.t_delta
        near = np.flatnonzero(self._here(r2 <= radius**2))
        same = [i for i in near.tolist() if self.vertices[i].label == label]
        if not same:
            return -1
        pool = np.asarray(same)
        return int(pool[np.argmin(d2[pool])])

    def _replay_parity(self) -> None:
        """Recompute the door masks (``door_association``) from the frames' poses, after :meth:`load`."""
        self._parity = 0
        self._vertex_parity = [0] * self._n_vertices
        if not len(self._doors) or len(self.frame_xy) != len(self.associations):
            return
        for k, v in enumerate(self.associations):
            if k:
                self._parity ^= placedoors.door_parity(self.frame_xy[k - 1], self.frame_xy[k], self._doors)
            if v >= 0:
                self._vertex_parity[v] = self._parity

    # ------------------------------------------------------------------ output

    def ang(self) -> "AugmentedNavigationGraph":
        """The augmented navigation graph of the trajectory so far (frames still in the window wait)."""
        return AugmentedNavigationGraph.build(self.vertices, self.histograms, self.tam, self.params, self.associations, self.odometer, self.frame_labels, self.frame_xy)

    # ------------------------------------------------------------------ persistence

    def save(self, path: str | Path) -> Path:
        """Write the TM, LSTM and TAM as one ``.npz`` of arrays (call :meth:`flush` first to include every frame)."""
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp.npz")
        n = self._n_vertices
        tm = self.topological_map
        np.savez_compressed(
            tmp,
            format=np.asarray(_STATE_FORMAT),
            classes=np.asarray(self.classes, dtype=str),
            params=np.asarray([self.params.t_delta, self.params.t_lstm, self.params.window, self.params.assoc_radius, self.params.fence_k, self.params.min_split, self.params.absorb_reach, self.params.burst_travel, float(self.params.temporal),
                               self.params.novelty_reach, math.nan if self.params.claim_margin is None else self.params.claim_margin, self.params.interpose_min,
                               float(self.params.assoc_gate), float(self.params.interpose), float(self.params.paper_only),
                               float(self.params.claim_where_covered), float(self.params.absorb_same_label), float(self.params.door_split),
                               float(self.params.door_association), float(self.params.doorway_rejoin), float(self.params.door_rooms),
                               float(self.params.door_room_vote)]),
            door_lines=np.asarray(self.params.door_lines, float).reshape(-1, 4),
            lstm_xy=self._xy[:n],
            lstm_label=np.asarray([self.classes.index(v.label) for v in self.vertices], np.int64),
            lstm_frame=np.asarray([v.frame for v in self.vertices], np.int64),
            lstm_hist=self._hist[:n],
            tam=self._tam[:n, :n],
            tm_xy=np.asarray(tm.poses, float).reshape(-1, 2),
            tm_label=np.asarray([self.classes.index(lab) for lab in tm.labels], np.int64),
            associations=np.asarray(self.associations, np.int64),
            frame_labels=np.asarray([self.classes.index(lab) for lab in self.frame_labels], np.int64),
            odometer=np.asarray(self.odometer, float),
            frame_xy=np.asarray(self.frame_xy, float).reshape(-1, 2),
            last_xy=np.asarray(self._last_xy if self._last_xy is not None else (np.nan, np.nan), float),
        )
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> "PlaceGraphBuilder":
        """Read a state written by :meth:`save` (further frames may be added).

        Raises:
            PlaceError: the file is missing or not a semmap place graph.
        """
        path = Path(path)
        if not path.is_file():
            raise PlaceError(f"{path}: no such place graph (run `semmap places build` first)")
        try:
            with np.load(path, allow_pickle=False) as z:
                if "format" not in z or str(z["format"]) != _STATE_FORMAT:
                    raise PlaceError(f"{path}: not a semmap place graph (format {_STATE_FORMAT!r} expected)")
                classes = [str(c) for c in z["classes"]]
                values = [float(v) for v in z["params"]]
                t_delta, t_lstm, window, radius, k, split = values[:6]
                reach = values[6] if len(values) > 6 else None  # files written before absorb_reach
                burst = values[7] if len(values) > 7 else PlaceGraphParams.burst_travel
                temporal = bool(values[8]) if len(values) > 8 else PlaceGraphParams.temporal
                # Files written before these three get their defaults.
                novelty = values[9] if len(values) > 9 else None
                claim = values[10] if len(values) > 10 else PlaceGraphParams.claim_margin
                interpose = values[11] if len(values) > 11 else None
                gate, interposition, paper = (bool(v) for v in values[12:15]) if len(values) > 14 else (True, True, False)
                # Files written before issue 16's safe rules: the margin test everywhere, absorption of any label.
                covered, same_label = (bool(v) for v in values[15:17]) if len(values) > 16 else (False, True)
                door_split = bool(values[17]) if len(values) > 17 else PlaceGraphParams.door_split
                door_association = bool(values[18]) if len(values) > 18 else PlaceGraphParams.door_association
                doorway_rejoin = bool(values[19]) if len(values) > 19 else PlaceGraphParams.doorway_rejoin
                door_rooms = bool(values[20]) if len(values) > 20 else PlaceGraphParams.door_rooms
                door_room_vote = bool(values[21]) if len(values) > 21 else PlaceGraphParams.door_room_vote
                doors = tuple(((a, b), (c, d)) for a, b, c, d in z["door_lines"].tolist()) if "door_lines" in z else ()
                b = cls(classes, PlaceGraphParams(t_delta=t_delta, t_lstm=t_lstm, window=int(window), assoc_radius=radius, fence_k=k, min_split=split,
                                                  absorb_reach=reach, burst_travel=burst, temporal=temporal, novelty_reach=novelty, claim_margin=claim,
                                                  interpose_min=interpose, assoc_gate=gate, interpose=interposition, claim_where_covered=covered,
                                                  absorb_same_label=same_label, door_lines=doors, door_split=door_split,
                                                  door_association=door_association, doorway_rejoin=doorway_rejoin, door_rooms=door_rooms, door_room_vote=door_room_vote,
                                                  paper_only=paper))
                xy, labels, frames, hist, tam = z["lstm_xy"], z["lstm_label"], z["lstm_frame"], z["lstm_hist"], z["tam"]
                for (x, y), lab, fr, h in zip(xy, labels, frames, hist):
                    b._append_vertex(float(x), float(y), np.asarray(h, float), classes[int(lab)], int(fr))
                n = len(xy)
                b._tam[:n, :n] = tam
                for (x, y), lab in zip(z["tm_xy"], z["tm_label"]):
                    tm = b.topological_map
                    i = len(tm.poses)
                    tm.poses.append((float(x), float(y)))
                    tm.labels.append(classes[int(lab)])
                    if i:
                        tm.edges.append((i - 1, i))
                    tm._grid.setdefault((int(math.floor(x / t_delta)), int(math.floor(y / t_delta))), []).append(i)
                b.associations = [int(a) for a in z["associations"]]
                b.frame_labels = [classes[int(a)] for a in z["frame_labels"]]
                b._frames_in = b._frames_done = len(b.associations)
                b._previous = b.associations[-1] if b.associations else None
                done = np.flatnonzero(np.asarray(b.associations) >= 0)
                b._last_vertex = b.associations[done[-1]] if len(done) else None
                if "odometer" in z and len(z["odometer"]) == len(b.associations):
                    b.odometer = [float(d) for d in z["odometer"]]
                    last = z["last_xy"]
                    b._last_xy = None if np.isnan(last).any() else (float(last[0]), float(last[1]))
                else:  # written before the odometer: no frame is a burst
                    b.odometer = [0.0] * len(b.associations)
                    b._last_xy = (float(xy[-1, 0]), float(xy[-1, 1])) if len(xy) else None
                b._last_vertex_odo = b.odometer[done[-1]] if len(done) else 0.0
                if "frame_xy" in z and len(z["frame_xy"]) == len(b.associations):
                    b.frame_xy = [(float(x), float(y)) for x, y in z["frame_xy"]]
                else:  # written before the frame poses: absorption by vertices alone
                    b.frame_xy = []
                b._replay_parity()
        except (OSError, ValueError, KeyError, IndexError) as exc:
            raise PlaceError(f"{path}: unreadable place graph ({exc})") from None
        return b
