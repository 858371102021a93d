"""The vocabulary of paper 001's place graph: its thresholds and the values it is made of.

:class:`PlaceGraphParams` (T_delta, T_LSTM, w, T_ed's fence, ...), :class:`LstmVertex`
(a vertex of the LSTM), :class:`Place` (a vertex of the ANG), :class:`Route` (a go-to
plan), and :func:`place_phrase`.  The rest of the place graph is in
:mod:`mapping.lstm` (TM, LSTM, TAM), :mod:`mapping.ang` (ANG) and
:mod:`mapping.placeroutes` (go-to and localisation); :mod:`mapping.placegraph` gathers them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from perception.places import PlaceError

__all__ = ["PlaceGraphParams", "EXTRA_RULES", "DEFAULT_OFF", "LstmVertex", "Place", "Route", "place_phrase"]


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
        fence_k: k in the outlier fence Q3 + k IQR that sets T_ed (Tukey's outliers of
            the MST edge lengths, per label group; paper 001: "the outliers determine the
            value of the threshold").  The cut repeats on each part, with that part's
            own T_ed, until no edge is longer (the paper's "repeats until no in-between
            edge is greater than the threshold"); fewer than four edges make no
            distribution and are not cut.
        min_split: T_ed is never below this (metres; default 0: no floor, the paper;
            the ``ted_floor`` rule, off by default, sets 2.5): vertices of one label
            closer than it are in one place unless another place lies between
            them and the robot never went from one to the other within the label.
        absorb_reach: a place all of whose vertices lie within this distance
            (metres) of a place it is linked with in the TAM is absorbed by
            that place (0: never).  Default T_delta: the topological map does
            not resolve places closer than its vertex spacing, so such a
            place is a patch of misrecognised frames inside its neighbour.
            Only a place of *another* label absorbs it (``absorb_same_label``).
        burst_travel: a place the robot was in once, drove less than this
            many metres in, coming from one place and going on to another, is
            a misrecognition burst crossed in passing: its vertices join those
            two places (default 0: never; the ``burst_merging`` rule, off by
            default, sets 3 m: three topological-map steps).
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
        claim_where_covered: the own-margin test applies only where the LSTM
            already has a vertex within ``t_delta`` of the robot (default True);
            where it has none, the window majority alone decides, as in the
            paper, so that a room whose frames every SVM doubts still gets a
            vertex.  False: the test applies everywhere.
        interpose_min: the interposition split cuts only MST edges longer than
            this (default ``t_delta``): the topological map does not resolve
            anything lying between two vertices closer than its spacing.
        assoc_gate: gate the association of a frame with an LSTM vertex by
            distance and label (``assoc_radius``/``t_delta``, the voted label),
            fall back on the previous vertex, and count a TAM transition only
            when the robot drove at most ``assoc_radius + t_delta`` since its
            last vertex.  False is the paper's: every frame is associated with
            the vertex of least histogram distance, and each pair of
            successive frames counts one transition.
        interpose: the interposition split (needs ``temporal``): a place whose
            two sides the robot only ever went between through another place,
            which lies between them, is split.
        absorb_same_label: absorption may also merge a place into a place of
            its own label (default False: only into a place of another label,
            so that two same-label rooms side by side are never merged by it;
            the MST cut alone decides between places of one label).
        door_lines: the doors the world knows (paper 000's semantic map: each
            door tag's wall line), as ((x0, y0), (x1, y1)) segments in metres,
            map frame; default none (then ``door_split`` does nothing).
        door_split: the ``door_split`` rule (:mod:`mapping.placedoors`): two
            vertices the robot went between across a door line get no temporal
            link, no absorption joins two places whose only transitions cross
            a door line, and a place is split at every door line its MST
            crosses -- a place never spans a tagged door.
        door_association: the ``door_association`` rule (with ``door_lines``): an LSTM
            vertex the robot has left behind a door line (crossed an odd number of
            times since its last frame at that vertex: it is in another room now)
            does not describe where the robot is: it neither makes a frame known
            (criterion 1), nor takes its association, nor counts as the vertex
            within ``t_delta`` that the own-margin test needs.  Without it a frame
            in a small room is associated with a look-alike vertex of its label
            in the room next door, 2 m away through the wall, and the temporal
            links make the two rooms one place.
        doorway_rejoin: the ``doorway_rejoin`` rule (with ``door_split`` and
            ``door_lines``): a place all of whose vertices lie within
            ``placedoors.DOORWAY`` of a door line (made as the robot stepped through
            the door, just past the line) joins the largest place of its label the
            robot went to or came from, across the door or not
            (:func:`mapping.placedoors.rejoin_doorway_places`); without it such a
            place stays on its own in the room past the door, with the wrong label.
        door_rooms: the ``door_rooms`` rule (with ``door_split`` and ``door_lines``):
            a room the robot entered through a door and left through the same door
            (:func:`mapping.placedoors.door_rooms`) whose vertices no place holds
            mostly (an MST edge through the wall beside the door, or absorption,
            put them into the place of the room next door) gets them back as a
            place of its own, labelled by its frames' most frequent vote
            (:func:`mapping.placedoors.keep_door_rooms`).
        door_room_vote: the ``door_room_vote`` rule (same conditions): the places
            lying wholly in such a room are joined into one (the entrance's frames see
            the corridor through the door; a small room's entrance otherwise becomes a
            corridor place, or takes the room's place), labelled by its places' own
            label of most vertices, leaving out places labelled like the outside (the
            frames just before going in and after coming out); when every place in it
            is labelled like the outside, by the most frequent vote of the room's frames
            more than 1 m from its door line (:func:`mapping.placedoors.vote_door_rooms`).
        paper_only: run exactly paper 001's rules: every extra rule off
            (:data:`EXTRA_RULES`), T_ed the outlier fence of the MST edge
            lengths with no floor, the cut repeated on each part until no edge
            is longer than its part's T_ed.  The fields given are overridden.
    """

    t_delta: float = 1.0
    t_lstm: float = 0.15
    window: int = 9
    assoc_radius: float = 2.5
    fence_k: float = 1.5
    min_split: float = 0.0
    absorb_reach: float | None = None
    burst_travel: float = 0.0
    temporal: bool = True
    novelty_reach: float | None = None
    claim_margin: float | None = 0.0
    interpose_min: float | None = None
    assoc_gate: bool = True
    interpose: bool = True
    claim_where_covered: bool = True
    absorb_same_label: bool = False
    door_lines: tuple = ()
    door_split: bool = True
    door_association: bool = True
    doorway_rejoin: bool = True
    door_rooms: bool = True
    door_room_vote: bool = True
    paper_only: bool = False

    def __post_init__(self) -> None:
        if self.paper_only:
            for values in EXTRA_RULES.values():
                for name, off in values.items():
                    object.__setattr__(self, name, off)
        for name in ("t_delta", "t_lstm", "assoc_radius"):
            if not getattr(self, name) > 0:
                raise PlaceError(f"place graph: {name} must be > 0, got {getattr(self, name)}")
        if not self.min_split >= 0:
            raise PlaceError(f"place graph: min_split must be >= 0 (0: no floor on T_ed), got {self.min_split}")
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
        object.__setattr__(self, "door_lines", _door_segments(self.door_lines))


    @property
    def extras_on(self) -> tuple[str, ...]:
        """The names of the :data:`EXTRA_RULES` this setting keeps on (none when ``paper_only``)."""
        return tuple(rule for rule, values in EXTRA_RULES.items() if any(getattr(self, k) != v for k, v in values.items()))


def _door_segments(lines) -> tuple[tuple[tuple[float, float], tuple[float, float]], ...]:
    """``lines`` as a tuple of ((x0, y0), (x1, y1)) float pairs; PlaceError on anything else."""
    out = []
    for k, line in enumerate(lines or ()):
        try:
            (x0, y0), (x1, y1) = line
            seg = ((float(x0), float(y0)), (float(x1), float(y1)))
        except (TypeError, ValueError):
            raise PlaceError(f"place graph: door line {k} must be ((x0, y0), (x1, y1)) in metres, got {line!r}") from None
        if not all(math.isfinite(v) for pt in seg for v in pt):
            raise PlaceError(f"place graph: door line {k} has a coordinate that is not a finite number: {seg}")
        out.append(seg)
    return tuple(out)


DEFAULT_OFF: dict[str, dict[str, object]] = {
    "burst_merging": {"burst_travel": 3.0},
    "ted_floor": {"min_split": 2.5},
}
"""The extra rules the default leaves off since issue 16 (on the development plans of
``bench/places.py`` each cost checks, and made places span two rooms), each by name -> the
field values that turn it on (the default's values before)."""


EXTRA_RULES: dict[str, dict[str, object]] = {
    "temporal_links": {"temporal": False},
    "burst_merging": {"burst_travel": 0.0},
    "absorption": {"absorb_reach": 0.0},
    "interposition_split": {"interpose": False},
    "ted_floor": {"min_split": 0.0},
    "local_novelty": {"novelty_reach": math.inf},
    "gated_association": {"assoc_gate": False},
    "own_margin": {"claim_margin": None},
    "door_split": {"door_split": False},
    "door_association": {"door_association": False},
    "doorway_rejoin": {"doorway_rejoin": False},
    "door_rooms": {"door_rooms": False},
    "door_room_vote": {"door_room_vote": False},
}
"""The rules semmap adds to paper 001's, each by name -> the field values that turn it off.

``temporal_links``: same-label vertices the robot went between within the label stay one
place however far apart (also needed by ``interposition_split``); ``burst_merging``: a
place crossed once in passing in under ``burst_travel`` metres joins its neighbours;
``absorption``: a place within ``absorb_reach`` of a linked place joins it;
``interposition_split``: a place whose parts are joined only through another place is
split; ``ted_floor``: T_ed never below ``min_split``; ``local_novelty``: criterion (1)
looks only at vertices within ``novelty_reach``; ``gated_association``: see
``assoc_gate``; ``own_margin``: criterion (2) also needs the frame's own margin above
``claim_margin``; ``door_split``: no temporal link, absorption or place across a door line
of ``door_lines`` (nothing without door lines); ``door_association``: a vertex left behind a door
line is not where the robot is (novelty, association, own-margin cover; nothing without door
lines); ``doorway_rejoin``: a place made in a doorway, just past the door line, joins the
same-label place the robot came from (with ``door_split`` and door lines only); ``door_rooms``:
a room entered and left through one door keeps a place of its own (same conditions);
``door_room_vote``: that room's places are one, of their own label unless all look like the outside, then of its deep frames' vote (same conditions).  ``PlaceGraphParams(paper_only=True)`` turns them all off;
``dataclasses.replace(params, **EXTRA_RULES[name])`` turns one off, and
``dataclasses.replace(params, **DEFAULT_OFF[name])`` turns on one the default leaves off
(the benchmark's ablation).  The default keeps ``temporal_links``, ``interposition_split``,
``absorption`` (into a place of another label only), ``local_novelty``, ``gated_association``,
``own_margin`` (only where the LSTM has a vertex within T_delta), ``door_split``,
``door_association``, ``doorway_rejoin``, ``door_rooms`` and ``door_room_vote`` on; :data:`DEFAULT_OFF`
lists the two it leaves off."""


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
