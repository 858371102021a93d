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

Every rule above that paper 001 does not have is named in
:data:`mapping.placetypes.EXTRA_RULES`; ``PlaceGraphParams(paper_only=True)`` turns them
all off (the paper's T_ed: the outlier fence alone, the cut repeated on each part).
"""

from mapping.ang import AugmentedNavigationGraph
from mapping.lstm import PlaceGraphBuilder, TopologicalMap
from mapping.placetypes import EXTRA_RULES, LstmVertex, Place, PlaceGraphParams, Route, place_phrase

__all__ = [
    "PlaceGraphParams",
    "EXTRA_RULES",
    "TopologicalMap",
    "LstmVertex",
    "Place",
    "Route",
    "PlaceGraphBuilder",
    "AugmentedNavigationGraph",
    "place_phrase",
]
