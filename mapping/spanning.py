"""Minimal spanning trees of vertex coordinates, and paths and components in them.

The place graph (paper 001) splits a label's LSTM vertices into places by cutting the
Euclidean MST of their coordinates (:mod:`mapping.ang`), drives the MST between the
vertices of the places on a route (:mod:`mapping.placeroutes`) and draws it
(:mod:`mapping.placerender`).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, minimum_spanning_tree
from scipy.spatial import Delaunay, QhullError

__all__ = ["prim", "mst_edges", "tree_path", "components"]


def prim(xy: np.ndarray, root: int = 0) -> tuple[np.ndarray, np.ndarray]:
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


def mst_edges(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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
    parent, length = prim(xy)
    child = np.flatnonzero(parent >= 0)
    return parent[child], child.astype(np.int64), length[child]


def tree_path(n: int, a: np.ndarray, b: np.ndarray, src: int, dst: int) -> list[int]:
    """The path from ``src`` to ``dst`` in the tree with edges (a, b) over ``n`` nodes."""
    order, pred = breadth_first_order(coo_matrix((np.ones(len(a)), (a, b)), shape=(n, n)).tocsr(), src, directed=False, return_predecessors=True)
    chain = [dst]
    while chain[-1] != src:
        chain.append(int(pred[chain[-1]]))
    return chain[::-1]


def components(n: int, a: np.ndarray, b: np.ndarray) -> list[list[int]]:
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
