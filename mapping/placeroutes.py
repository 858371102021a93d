"""Go-to plans on the augmented navigation graph, and localisation of a frame (paper 001,
sections 4.2 and 4.3).

:func:`route`: Dijkstra on 1/e_ij between places, then the path in the MST of the
chosen places' LSTM vertices.  :func:`localise`: the frame's SVM label, then the place
of that label whose vertices have the least summed L2 distance to the frame's histogram.
"""

from __future__ import annotations

import math
from typing import Protocol, Sequence

import networkx as nx
import numpy as np

from mapping.placetypes import Place, Route
from mapping.spanning import mst_edges, tree_path
from perception.places import PlaceError

__all__ = ["route", "localise", "PlaceGraph"]


class PlaceGraph(Protocol):
    """What a go-to and localisation read of an ANG (:class:`mapping.ang.AugmentedNavigationGraph` is one)."""

    places: tuple[Place, ...]
    histograms: np.ndarray
    nav: nx.Graph
    xy: np.ndarray

    def place(self, name: str) -> Place: ...


def route(ang: PlaceGraph, a: Place, b: Place, from_xy: Sequence[float] | None = None) -> Route:
    """Plan a go-to from place ``a`` to place ``b`` on the ANG ``ang``.

    The sequence of places is the Dijkstra path on the ANG with weights
    1/e_ij; the physical route is the path, in the minimal spanning tree of
    those places' LSTM vertices, from the start vertex (the start place's
    vertex nearest ``from_xy``, or its first vertex) to the goal place's
    first vertex.

    Raises:
        PlaceError: an unknown place, or no known connection between them.
    """
    try:
        cost, seq = nx.single_source_dijkstra(ang.nav, a.name, b.name, weight="weight")
    except nx.NetworkXNoPath:
        raise PlaceError(f"no known way from {a.name} to {b.name}: the robot has not yet seen them connected") from None
    idx = np.asarray(sorted(v for name in seq for v in ang.place(name).vertices))
    if from_xy is not None:
        own = np.asarray(a.vertices)
        src = int(own[np.argmin(np.hypot(*(ang.xy[own] - np.asarray(from_xy[:2], float)).T))])
    else:
        src = a.vertices[0]
    dst = b.vertices[0]
    local = {int(v): k for k, v in enumerate(idx)}
    ea, eb, _ = mst_edges(ang.xy[idx])
    path = [int(idx[k]) for k in tree_path(len(idx), ea, eb, local[src], local[dst])]
    poses = tuple((float(ang.xy[v, 0]), float(ang.xy[v, 1])) for v in path)
    length = float(sum(math.dist(p, q) for p, q in zip(poses, poses[1:])))
    return Route(tuple(seq), tuple(path), poses, length, float(cost))


def localise(ang: PlaceGraph, histogram: np.ndarray, margins: np.ndarray, classes: Sequence[str], aggregate: str = "sum") -> Place:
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
    cands = [p for p in ang.places if p.label == label]
    if not cands:
        raise PlaceError(f"the frame looks like a {label}, but no {label} place is on the map yet")
    h = np.asarray(histogram, float)
    scores = []
    for p in cands:
        d = np.linalg.norm(ang.histograms[list(p.vertices)] - h, axis=1)
        scores.append(d.sum() if aggregate == "sum" else d.mean())
    return cands[int(np.argmin(scores))]
