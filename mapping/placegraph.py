"""The place graph of paper 001 (sections 3.2 to 4.3): TM, LSTM, TAM, ANG, go-to.

Frames arrive in order, each with the robot pose, its appearance histogram and
the SVM margins (see :mod:`perception.places`).  :class:`PlaceGraphBuilder`
keeps, as the robot moves:

* the **topological map** (TM): a vertex whenever the robot is farther than
  ``T_delta`` = 1 m from every vertex, linked to the last one, labelled with
  the place label of that frame;
* the **labeled sparse topological map** (LSTM): a frame becomes a vertex only
  if both criteria hold: (1) its histogram is farther than ``T_LSTM`` (L2)
  from the histogram of every vertex, and (2) a majority (more than half) of
  the SVM labels over the ``w`` frames around it (t - w/2 .. t + w/2)
  endorses the frame's own label, and the frame's own SVM accepts it
  (margin > ``claim_margin``).  Criterion (1) looks at the vertices within
  ``novelty_reach`` of the robot, the ones that describe where it is.
  Frames are processed w/2 frames late so the window is whole;
* the **temporal adjacency matrix** (TAM): each frame is associated with an
  LSTM vertex: the new one, or the one of least histogram distance among the
  vertices of the frame's voted label near the robot (within
  ``assoc_radius`` while the robot is still that near its previous vertex,
  of the same label; else within ``t_delta``: a frame entering a place, or
  far from its last vertex, never jumps to a vertex metres away, behind a
  wall or across a corridor); when there is none, the robot is still at the
  vertex of the previous frame if that is within ``assoc_radius``, else at
  no vertex.  ``T[a, b]`` counts the transition (first-order Markov model)
  from the vertex ``a`` the robot was last at to the vertex ``b`` it is at
  now, when it drove at most ``assoc_radius + t_delta`` in between; the
  matrix grows by a row and a column with each vertex.

:meth:`PlaceGraphBuilder.ang` recalls the **augmented navigation graph** at
any moment (:meth:`AugmentedNavigationGraph.build`): LSTM vertices are
grouped by label; each group is split into places by the minimal spanning
tree of the vertex coordinates, cutting every edge longer than the group's
adaptive threshold ``T_ed`` (the upper outlier fence, Q3 + k IQR, of its MST
edge lengths, never below ``min_split``), while vertices the robot went
between within the label (a TAM transition, or one run of frames voted with
that label) stay together; a misrecognition burst (a place crossed once, in
passing, in under ``burst_travel`` metres) joins the places before and after
it; a place lying entirely within ``absorb_reach`` (T_delta) of a place it
has transitions with is absorbed by it; a place whose parts the robot only
ever went between through another place, which lies between them, is split
(the phd room and the professor's office across a corridor).  Places are
named ``label1``, ``label2``, ... in the order they were first seen; the
edge weight between places i and j is eq. (4),
``e_ij = sum_{a in i, b in j} T(a, b) / sum T``, and zero-weight edges are
dropped.  :meth:`AugmentedNavigationGraph.route` plans a go-to (Dijkstra on
1/e_ij, then the path through the MST of the chosen places' LSTM vertices);
:meth:`AugmentedNavigationGraph.localise` finds the place of a frame (its SVM
label, then the same-label place of least summed L2 distance).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import networkx as nx
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, minimum_spanning_tree
from scipy.spatial import Delaunay, QhullError

from perception.places import PlaceError

__all__ = [
    "PlaceGraphParams",
    "TopologicalMap",
    "LstmVertex",
    "Place",
    "Route",
    "PlaceGraphBuilder",
    "AugmentedNavigationGraph",
    "place_phrase",
]

_STATE_FORMAT = "semmap-placegraph-1"


@dataclass(frozen=True)
class PlaceGraphParams:
    """The thresholds of paper 001.

    Attributes:
        t_delta: metres between topological-map vertices (paper: 1 m).
        t_lstm: L2 histogram distance above which a frame is new to the LSTM.
        window: w, the frames in the label majority vote (odd; the frame itself
            and w/2 either side).
        assoc_radius: metres around the robot within which a frame looks for
            the LSTM vertex of its voted label it belongs to, while the robot
            is still that near the vertex of the previous frame, of the same
            label; otherwise (entering another label, or having left that
            vertex behind) only within ``t_delta``.
        fence_k: k in the outlier fence Q3 + k IQR that sets T_ed (per label group).
        min_split: T_ed is never below this (metres): vertices of one label
            closer than it are in one place unless another place lies between
            them and the robot never went from one to the other within the label.
        absorb_reach: a place all of whose vertices lie within this distance
            (metres) of a place it is linked with in the TAM is absorbed by
            that place (0: never).  Default T_delta: the topological map does
            not resolve places closer than its vertex spacing, so such a
            place is a patch of misrecognised frames inside its neighbour.
        burst_travel: a place the robot was in once, drove less than this
            many metres in, coming from one place and going on to another, is
            a misrecognition burst crossed in passing: its vertices join those
            two places (0: never).  Default 3 m: three topological-map steps.
        temporal: use the temporal links (TAM transitions and runs of frames
            voted with one label) to keep same-label vertices together and to
            split places joined only spatially; False is the MST cut alone.
        novelty_reach: criterion (1) compares a frame's histogram with the
            vertices within this many metres of the robot (default
            ``assoc_radius``): the vertices that describe the area it is in.
            ``math.inf`` compares with every vertex (the paper's wording),
            which lets a look-alike vertex in another room, tens of metres
            away, keep a room from getting any vertex of its own.
        claim_margin: criterion (2) also needs the frame's own one-vs-all SVM
            to accept it, margin g^j above this (default 0, the SVM's decision
            boundary): a frame every SVM rejects, labelled only because its
            margin is the least negative, makes no vertex (None: no such test).
        interpose_min: the interposition split cuts only MST edges longer than
            this (default ``t_delta``): the topological map does not resolve
            anything lying between two vertices closer than its spacing.
    """

    t_delta: float = 1.0
    t_lstm: float = 0.15
    window: int = 9
    assoc_radius: float = 2.5
    fence_k: float = 1.5
    min_split: float = 2.5
    absorb_reach: float | None = None
    burst_travel: float = 3.0
    temporal: bool = True
    novelty_reach: float | None = None
    claim_margin: float | None = 0.0
    interpose_min: float | None = None

    def __post_init__(self) -> None:
        for name in ("t_delta", "t_lstm", "assoc_radius", "min_split"):
            if not getattr(self, name) > 0:
                raise PlaceError(f"place graph: {name} must be > 0, got {getattr(self, name)}")
        if self.window < 1 or self.window % 2 == 0:
            raise PlaceError(f"place graph: the vote window w must be an odd number >= 1, got {self.window}")
        if self.fence_k < 0:
            raise PlaceError(f"place graph: fence_k must be >= 0, got {self.fence_k}")
        if not self.burst_travel >= 0:
            raise PlaceError(f"place graph: burst_travel must be >= 0, got {self.burst_travel}")
        if self.absorb_reach is None:
            object.__setattr__(self, "absorb_reach", float(self.t_delta))
        elif self.absorb_reach < 0:
            raise PlaceError(f"place graph: absorb_reach must be >= 0, got {self.absorb_reach}")
        if self.novelty_reach is None:
            object.__setattr__(self, "novelty_reach", float(self.assoc_radius))
        elif not self.novelty_reach > 0:
            raise PlaceError(f"place graph: novelty_reach must be > 0 (math.inf: every vertex), got {self.novelty_reach}")
        if self.interpose_min is None:
            object.__setattr__(self, "interpose_min", float(self.t_delta))
        elif self.interpose_min < 0:
            raise PlaceError(f"place graph: interpose_min must be >= 0, got {self.interpose_min}")
        if self.claim_margin is not None and math.isnan(self.claim_margin):
            object.__setattr__(self, "claim_margin", None)


@dataclass(frozen=True)
class LstmVertex:
    """A vertex of the labeled sparse topological map.

    Attributes:
        index: position in the LSTM (0, 1, ...), also the TAM row.
        x, y: where the robot was (metres, map frame).
        label: the place label the window vote endorsed.
        frame: the index of the frame that created it.
    """

    index: int
    x: float
    y: float
    label: str
    frame: int


@dataclass(frozen=True)
class Place:
    """A vertex of the ANG: LSTM vertices of one label that belong together.

    Attributes:
        name: ``label`` + a number, in the order places of that label were first seen (``office1``).
        label: the place category.
        vertices: the LSTM vertex indices, ascending (the first is where the place was first seen).
    """

    name: str
    label: str
    vertices: tuple[int, ...]


@dataclass(frozen=True)
class Route:
    """A go-to plan.

    Attributes:
        places: the ANG places to pass through, from the start to the goal.
        vertices: the LSTM vertices of the physical route, in driving order.
        poses: (x, y) of those vertices.
        length: metres along the route.
        cost: the Dijkstra cost, sum of 1/e_ij over the places' edges.
    """

    places: tuple[str, ...]
    vertices: tuple[int, ...]
    poses: tuple[tuple[float, float], ...]
    length: float
    cost: float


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

        self.topological_map.update(x, y, label)

        n = self._n_vertices
        d2 = None
        if n:
            diff = self._hist[:n] - h
            d2 = np.einsum("ij,ij->i", diff, diff)
        # Criterion (2): a majority (more than half of the window) endorses the frame's own label.
        endorsed = own == voted and 2 * votes[voted] > len(window)
        if p.claim_margin is not None and not m[own] > p.claim_margin:
            endorsed = False
        # Criterion (1): the frame is new when no vertex that describes where the robot is (within
        # novelty_reach) has a histogram within T_LSTM of it.  A look-alike vertex tens of metres away
        # (another room, maybe of another label) does not describe this area.
        known = False
        if n:
            r2 = np.einsum("ij,ij->i", self._xy[:n] - (x, y), self._xy[:n] - (x, y))
            here = r2 <= p.novelty_reach**2
            known = bool(here.any()) and float(d2[here].min()) <= p.t_lstm**2
        new_vertex = not known and endorsed
        if new_vertex:
            v = self._append_vertex(x, y, h, label, t)
        elif n:
            v = self._associate(x, y, d2, label)
        else:
            v = -1
        if v < 0 and self._previous is not None and self._previous >= 0:
            # No vertex of the voted label near: the robot is still where it last was, if that
            # vertex is still near; otherwise it has left every vertex behind and the chain breaks.
            px, py = self._xy[self._previous]
            if (px - x) ** 2 + (py - y) ** 2 <= p.assoc_radius**2:
                v = self._previous
        odo = 0.0 if self._last_xy is None else self.odometer[-1] + math.hypot(x - self._last_xy[0], y - self._last_xy[1])
        last = self._last_vertex  # the vertex of the last frame that had one (across frames with none)
        if last is not None and v >= 0 and odo - self._last_vertex_odo <= p.assoc_radius + p.t_delta:
            # A transition joins the vertex the robot was last at and the one it is at now, when it
            # drove little in between: a jump in the trajectory (or a long stretch at no vertex)
            # starts the chain again.
            self._tam[last, v] += 1.0
        self._previous = v
        if v >= 0:
            self._last_vertex, self._last_vertex_odo = v, odo
        self.associations.append(v)
        self.frame_labels.append(label)
        self.odometer.append(odo)
        self.frame_xy.append((x, y))
        self._last_xy = (x, y)
        self._frames_done += 1
        while self._buffer and self._buffer[0][0] < self._frames_done - half:
            self._buffer.popleft()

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
        near = np.flatnonzero(r2 <= radius**2)
        same = [i for i in near.tolist() if self.vertices[i].label == label]
        if not same:
            return -1
        pool = np.asarray(same)
        return int(pool[np.argmin(d2[pool])])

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
                               self.params.novelty_reach, math.nan if self.params.claim_margin is None else self.params.claim_margin, self.params.interpose_min]),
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
                b = cls(classes, PlaceGraphParams(t_delta, t_lstm, int(window), radius, k, split, reach, burst, temporal, novelty, claim, interpose))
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
        except (OSError, ValueError, KeyError, IndexError) as exc:
            raise PlaceError(f"{path}: unreadable place graph ({exc})") from None
        return b


class AugmentedNavigationGraph:
    """Places (groups of LSTM vertices) and the transition probabilities between them.

    Build it with :meth:`build` (or :meth:`PlaceGraphBuilder.ang`).

    Attributes:
        places: the places, in the order they were first seen.
        transitions: (place A, place B) -> e_AB of eq. (4), only the non-zero ones.
        t_ed: label -> the MST splitting threshold T_ed used for that label group (metres).
        graph: a networkx DiGraph of the places, edge attribute ``p`` = e_AB.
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
        self._nav = nx.Graph()
        self._nav.add_nodes_from(p.name for p in self.places)
        for (a, b), e in self.transitions.items():
            w = 1.0 / max(e, self.transitions.get((b, a), 0.0))
            self._nav.add_edge(a, b, weight=w)
        self._xy = np.asarray([(v.x, v.y) for v in self.vertices], float).reshape(-1, 2)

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
        links = _temporal_links(tam, labels, associations, frame_labels) if params.temporal else np.zeros((n, n), bool)
        t_ed: dict[str, float] = {}
        parts: list[tuple[str, list[int]]] = []
        for lab, idx in groups.items():
            ii = np.asarray(idx)
            a, b, w = _mst_edges(xy[ii])
            t_ed[lab] = _outlier_fence(w, params.fence_k, params.min_split)
            keep = w <= t_ed[lab]
            # Same place: close in the group's MST, or the robot went from one to the other within the label.
            ta, tb = np.nonzero(np.triu(links[np.ix_(ii, ii)], 1))
            for comp in _components(len(ii), np.concatenate([a[keep], ta]), np.concatenate([b[keep], tb])):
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
        parts = _absorb(parts, xy, tam, params.absorb_reach, seen_at)
        labelled = _split_interposed(parts, xy, links, params.interpose_min) if params.temporal else parts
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
        """Plan a go-to from place ``start`` to place ``goal``.

        The sequence of places is the Dijkstra path on the ANG with weights
        1/e_ij; the physical route is the path, in the minimal spanning tree of
        those places' LSTM vertices, from the start vertex (the start place's
        vertex nearest ``from_xy``, or its first vertex) to the goal place's
        first vertex.

        Raises:
            PlaceError: an unknown place, or no known connection between them.
        """
        a, b = self.place(start), self.place(goal)
        try:
            seq = nx.dijkstra_path(self._nav, a.name, b.name, weight="weight")
            cost = nx.dijkstra_path_length(self._nav, a.name, b.name, weight="weight")
        except nx.NetworkXNoPath:
            raise PlaceError(f"no known way from {a.name} to {b.name}: the robot has not yet seen them connected") from None
        idx = np.asarray(sorted(v for name in seq for v in self._by_name[name].vertices))
        if from_xy is not None:
            own = np.asarray(a.vertices)
            src = int(own[np.argmin(np.hypot(*(self._xy[own] - np.asarray(from_xy[:2], float)).T))])
        else:
            src = a.vertices[0]
        dst = b.vertices[0]
        local = {int(v): k for k, v in enumerate(idx)}
        ea, eb, _ = _mst_edges(self._xy[idx])
        path = [int(idx[k]) for k in _tree_path(len(idx), ea, eb, local[src], local[dst])]
        poses = tuple((float(self._xy[v, 0]), float(self._xy[v, 1])) for v in path)
        length = float(sum(math.dist(p, q) for p, q in zip(poses, poses[1:])))
        return Route(tuple(seq), tuple(path), poses, length, float(cost))

    def localise(self, histogram: np.ndarray, margins: np.ndarray, classes: Sequence[str], aggregate: str = "sum") -> Place:
        """The place a frame was taken in (paper 001, section 4.3).

        The frame's label is its SVM's largest margin; among the places of that
        label, the one whose LSTM vertices have the least aggregated L2
        distance to the frame's histogram (``aggregate``: ``"sum"`` as in the
        paper, or ``"mean"``).

        Raises:
            PlaceError: no place has the frame's label yet, or a bad ``aggregate``.
        """
        if aggregate not in ("sum", "mean"):
            raise PlaceError(f"aggregate must be 'sum' or 'mean', got {aggregate!r}")
        label = classes[int(np.argmax(margins))]
        cands = [p for p in self.places if p.label == label]
        if not cands:
            raise PlaceError(f"the frame looks like a {label}, but no {label} place is on the map yet")
        h = np.asarray(histogram, float)
        scores = []
        for p in cands:
            d = np.linalg.norm(self.histograms[list(p.vertices)] - h, axis=1)
            scores.append(d.sum() if aggregate == "sum" else d.mean())
        return cands[int(np.argmin(scores))]

    def nearest_place(self, x: float, y: float) -> Place:
        """The place of the LSTM vertex nearest (x, y) (where a robot with a known pose is)."""
        if not len(self._xy):
            raise PlaceError("the place graph has no vertex yet")
        return self.place_of_vertex(int(np.argmin(np.hypot(self._xy[:, 0] - x, self._xy[:, 1] - y))))


def place_phrase(name: str) -> str:
    """The words of a place or category name: ``meetingRoom2`` -> ``'meeting room 2'``.

    Examples:
        >>> place_phrase("meetingRoom2")
        'meeting room 2'
    """
    out: list[str] = []
    for ch in name:
        if ch.isupper() or (ch.isdigit() and out and not out[-1][-1:].isdigit()):
            out.append(ch.lower())
        elif out and (ch.isdigit() == out[-1][-1:].isdigit()):
            out[-1] += ch
        else:
            out.append(ch.lower())
    return " ".join(out)


# ---------------------------------------------------------------------- helpers


def _prim(xy: np.ndarray, root: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Prim's algorithm on the complete Euclidean graph of ``xy``: (parent, edge length) per point.

    ``parent[root]`` is -1.  O(n^2) time and O(n) memory, no n^2 sort.
    """
    n = len(xy)
    parent = np.full(n, -1, np.int64)
    length = np.zeros(n)
    if n == 0:
        return parent, length
    best = np.full(n, np.inf)
    link = np.full(n, -1, np.int64)
    done = np.zeros(n, bool)
    cur = root
    for _ in range(n - 1):
        done[cur] = True
        d = np.hypot(xy[:, 0] - xy[cur, 0], xy[:, 1] - xy[cur, 1])
        better = (d < best) & ~done
        best[better] = d[better]
        link[better] = cur
        cand = np.where(done, np.inf, best)
        nxt = int(np.argmin(cand))
        parent[nxt], length[nxt] = link[nxt], best[nxt]
        cur = nxt
    return parent, length


def _mst_edges(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Edges (a, b, length) of the Euclidean minimal spanning tree of points ``xy``.

    The Euclidean MST lies within the Delaunay triangulation, so only its
    edges are considered (O(n log n)); degenerate point sets (fewer than four
    points, all on a line, repeated points) use :func:`_prim`.
    """
    xy = np.asarray(xy, float)
    n = len(xy)
    if n < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    if n >= 4:
        try:
            tri = Delaunay(xy)
        except QhullError:
            tri = None
        if tri is not None and not len(tri.coplanar):
            s = tri.simplices
            a = np.concatenate([s[:, 0], s[:, 1], s[:, 2]])
            b = np.concatenate([s[:, 1], s[:, 2], s[:, 0]])
            w = np.hypot(*(xy[a] - xy[b]).T)
            w = np.maximum(w, 1e-12)  # a zero weight would read as "no edge"
            mst = minimum_spanning_tree(coo_matrix((w, (a, b)), shape=(n, n)).tocsr()).tocoo()
            if mst.nnz == n - 1:
                return mst.row.astype(np.int64), mst.col.astype(np.int64), np.hypot(*(xy[mst.row] - xy[mst.col]).T)
    parent, length = _prim(xy)
    child = np.flatnonzero(parent >= 0)
    return parent[child], child.astype(np.int64), length[child]


def _tree_path(n: int, a: np.ndarray, b: np.ndarray, src: int, dst: int) -> list[int]:
    """The path from ``src`` to ``dst`` in the tree with edges (a, b) over ``n`` nodes."""
    order, pred = breadth_first_order(coo_matrix((np.ones(len(a)), (a, b)), shape=(n, n)).tocsr(), src, directed=False, return_predecessors=True)
    chain = [dst]
    while chain[-1] != src:
        chain.append(int(pred[chain[-1]]))
    return chain[::-1]


def _outlier_fence(lengths: np.ndarray, k: float, floor: float) -> float:
    """T_ed: the upper outlier fence Q3 + k IQR of the MST edge lengths, at least ``floor``.

    Fewer than four lengths make no distribution to find outliers in: then ``floor``.
    """
    if len(lengths) < 4:
        return float(floor)
    q1, q3 = np.percentile(lengths, [25, 75])
    return float(max(q3 + k * (q3 - q1), floor))


def _absorb(parts: list[tuple[str, list[int]]], xy: np.ndarray, tam: np.ndarray, reach: float, seen_at=None) -> list[tuple[str, list[int]]]:
    """Merge each place that lies within ``reach`` of a TAM-linked place into it.

    A place P is absorbed by a place Q it has a transition with (either way)
    when every vertex of P, and every pose at which a frame voted with P's
    label was associated with one of them (``seen_at`` = (association,
    frame xy) per frame, when known), is within ``reach`` of some vertex of
    Q: where the robot saw P, not only where P's vertices happen to be
    made (a small room whose frames resemble each other gets vertices only at
    its door).  Smallest
    places are examined first, one merge at a time, until none is left; P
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
                if j == i:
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


def _temporal_links(tam: np.ndarray, labels: Sequence[str], associations: Sequence[int] | None, frame_labels: Sequence[str] | None) -> np.ndarray:
    """Which LSTM vertices of one label the robot went between without passing another label.

    Two vertices are linked when the TAM has a transition between them (either
    way) or when frames of one unbroken run of frames voted with their label
    were associated with both (frames associated with no vertex, or with a
    vertex of another label, do not break the run: the vote says where the
    robot is).  Returns a symmetric boolean |V| x |V| matrix; only links
    between vertices of the same label are used.
    """
    linked = (tam + tam.T) > 0
    if associations is None or frame_labels is None:
        return linked
    last, run_label = -1, None
    for v, lab in zip(associations, frame_labels):
        if lab != run_label:
            last, run_label = -1, lab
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
        tc = _components(len(ii), ta, tb)
        if len(tc) < 2:
            out.append((lab, p))
            continue
        tid = np.empty(len(ii), np.int64)
        for c, comp in enumerate(tc):
            tid[comp] = c
        a, b, w = _mst_edges(xy[ii])
        keep = np.ones(len(a), bool)
        other = np.flatnonzero(owner != k)
        if len(other):
            for e in np.flatnonzero((tid[a] != tid[b]) & (w > shortest)).tolist():
                da = np.hypot(*(xy[other] - xy[ii[a[e]]]).T)
                db = np.hypot(*(xy[other] - xy[ii[b[e]]]).T)
                keep[e] = not bool(np.any(np.maximum(da, db) < w[e]))
        for comp in _components(len(ii), a[keep], b[keep]):
            out.append((lab, sorted(int(ii[c]) for c in comp)))
    return out


def _components(n: int, a: np.ndarray, b: np.ndarray) -> list[list[int]]:
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in zip(a.tolist(), b.tolist()):
        ri, rj = find(i), find(j)
        if ri != rj:
            parent[ri] = rj
    comps: dict[int, list[int]] = {}
    for i in range(n):
        comps.setdefault(find(i), []).append(i)
    return list(comps.values())
