"""Regions of free space as a person sees rooms, and their assignment to area tags.

The Room Map Builder (:mod:`mapping.rooms`) splits the free space in two steps; this
module holds both.

1. **Basins, independent of the tags** (:func:`basins`). The clearance of each free
   pixel (its distance to the nearest wall or unknown pixel, after removing obstacle
   speckle of at most :data:`SPECK_M2`) has a local maximum in every open part of a room;
   a watershed of the negated clearance from those maxima splits the free space into
   basins that meet along ridges of *low* clearance: doorways, narrow passages, the necks
   between furniture. The region adjacency graph joins two basins by their **saddle**:
   the largest clearance along their shared boundary (the widest way from one to the
   other). This is the distance-transform segmentation of ipa_room_segmentation, with
   the threshold replaced by the dynamics of the clearance.
2. **Regions and areas, given the tags** (:func:`assign`). Basins whose saddle is not a
   real neck (it keeps at least :data:`NECK_RATIO` of the smaller side's peak clearance,
   or is less than :data:`NECK_DEPTH_M` below it) are one **region**, a room as the map
   shows it (a union-find over the edges). Each tag's **run** is the basins of its
   region it reaches step by step through alike basins (where the wider of two keeps
   :data:`NECK_RATIO` of its peak clearance at their saddle): its room's floor, its
   corridor's plateaus up to where it opens onto a wider space. A region holding one
   tag is that tag's, wherever in it the tag stands: near a wall, in a corner, in the
   doorway (a watershed seeded at the tag's pixel gives such a tag only what its
   neighbours' floods leave over: the 0 m² areas of earlier builds), as far as the
   region's basins are of the tag's kind (open floor for a tag on open floor, passages
   and nooks for a tag in a passage: a corridor's tag does not take the hall it opens
   onto) and are in its run or at least as wide as where it stands (a room's tag does
   not take a narrower corridor leaving it at full width). A region holding several
   tags is split between them by a flood of the clearance from their runs: at the
   narrowest passage between them; where that starves a tag, coarsened so that they
   meet half-way where the clearance is even; two tags in one basin first split it
   half-way (a flat flood). Last, everything no tag claimed (untagged regions, the
   basins of another kind): a basin the areas reach by steps where the wider basin
   keeps more than half its clearance joins, whole, the area it is likest (a stretch of
   corridor past a jamb joins the corridor, not the room opening onto it); the rest
   goes to the area it reaches by the widest way: a watershed of the clearance from
   the areas so far, as the earlier method flooded from the tags' pixels.

Untagged free space that no tag reaches (another piece between walls and door lines)
belongs to no area.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["SPECK_M2", "NECK_RATIO", "NECK_DEPTH_M", "Basins", "Assignment", "basins",
           "assign", "despeckle", "flood"]

SPECK_M2 = 0.25
"""Obstacle blobs up to this size (m², 8-connected, inside free space) are SLAM speckle:
they are ignored for the clearance, so a stray laser return does not make a room."""

NECK_RATIO = 0.85
"""A saddle keeping this share of the smaller basin's peak clearance is no neck."""

NECK_DEPTH_M = 0.1
"""A saddle less than this (metres) below the smaller basin's peak is no neck."""

_SPLIT_LEVELS = 16
"""Altitude levels (of 0.0125 m of clearance each, on maps up to 3.2 m of clearance)
taken as one when a region is split between its tags: differences of clearance below
0.2 m are no passage, so such parts meet half-way."""

_FAIR_SHARE = 0.4
"""A split of a region that leaves a tag less than this share of an even split (and
less than :data:`_ROOM_M2`) starves it (see ``_split_region``)."""

_ROOM_M2 = 5.0
"""A part of at least this size (m²) is a room of its own even when it is less than a
fair share (see ``_split_region``)."""

_OPEN_SHARE = 0.5
"""A basin whose peak clearance is below this share of its region's peak is a passage
or a nook of the region (thin), not its open floor (see ``_claims``)."""

_LIKE = float(-np.log(NECK_RATIO))
"""Two adjacent basins are **alike** (one room's floor, one passage's run) when the
wider keeps :data:`NECK_RATIO` of its peak clearance where they meet (a saddle that is
no neck for either side; see ``_step_costs``)."""

_JOIN = float(np.log(2.0))
"""A basin no tag claimed joins, whole, the area it reaches by steps where the wider
basin keeps more than half its peak clearance (see ``_step_costs``)."""

_SENTINEL = np.int32(2**31 - 1)
"""Watershed marker of the walls away from free space (never a label)."""


@dataclass(frozen=True, eq=False)
class Basins:
    """The tag-independent over-segmentation of a map's free space.

    Attributes:
        labels: int32 (H, W): basin id (1..n) of each free pixel, 0 elsewhere.
        clearance: float32 (H, W): distance to the nearest non-free pixel, metres.
        peak: float64 (n + 1,): the largest clearance of each basin (index 0 unused).
        size: int64 (n + 1,): pixels of each basin.
        edges: int64 (k, 2) pairs of adjacent basins (a < b), and ``saddle`` their saddles.
        resolution: metres per pixel.
    """

    labels: np.ndarray
    clearance: np.ndarray
    peak: np.ndarray
    size: np.ndarray
    edges: np.ndarray
    saddle: np.ndarray
    resolution: float
    altitude: np.ndarray = field(repr=False, default=None)

    @property
    def count(self) -> int:
        """Number of basins."""
        return int(self.peak.size - 1)


@dataclass(frozen=True, eq=False)
class Assignment:
    """Areas of the tags on a :class:`Basins`.

    Attributes:
        labels: int32 (H, W): 1-based tag index of each pixel's area, 0 for none.
        region_of: (n_tags,) the id of the region (a room as the map shows it, merged
            without regard to the tags) each tag stands in.
        region_m2: (n_tags,) that region's size, m².
        shared: groups of tag indices that stand in one region (each group >= 2).
        clearance_m: (n_tags,) clearance at each tag, metres.
        passage_m: (n_tags,) the largest clearance within 1 m of each tag, metres.
    """

    labels: np.ndarray
    region_of: np.ndarray
    region_m2: np.ndarray
    shared: list[list[int]]
    clearance_m: np.ndarray
    passage_m: np.ndarray


# ----------------------------------------------------------------- basins
def despeckle(free: np.ndarray, resolution: float, keep: np.ndarray | None = None) -> np.ndarray:
    """uint8 free mask with obstacle blobs of at most :data:`SPECK_M2` (8-connected,
    not touching the image border) turned free; pixels of ``keep`` (door lines) are
    neither speckle nor turned free."""
    obst = (free == 0).astype(np.uint8)
    if keep is not None:
        obst[keep] = 0
    n, comp, stats, _ = cv2.connectedComponentsWithStats(obst, connectivity=8, ltype=cv2.CV_32S)
    limit = max(int(SPECK_M2 / (resolution * resolution)), 1)
    h, w = free.shape
    x, y, bw, bh, area = (stats[:, i] for i in range(5))
    small = (area <= limit) & (x > 0) & (y > 0) & (x + bw < w) & (y + bh < h)
    small[0] = False
    out = free.astype(np.uint8, copy=True)
    if small.any():
        out[small[comp]] = 1
    if keep is not None:
        out[keep] = 0
    return out


def _checker(h: int, w: int) -> np.ndarray:
    return ((np.arange(h, dtype=np.uint8)[:, None] + np.arange(w, dtype=np.uint8)[None, :]) & 1).astype(bool)


def _watershed(alt: np.ndarray, free: np.ndarray, markers: np.ndarray) -> None:
    """Flood ``alt`` (uint8) from ``markers`` (int32, in place) inside ``free``.

    OpenCV floods by the largest channel difference between 4-neighbours, so an image
    whose first channel holds the altitude on the black squares of a checkerboard and
    the second on the white squares weighs each edge ``max(alt(p), alt(q))``: flooding
    those weights is flooding the altitude. Walls not touching free space get a sentinel
    marker; the one-pixel ring of wall around free space floods last (altitude 255).
    """
    h, w = alt.shape
    wall = free == 0
    ring = cv2.dilate(free.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    ring &= wall
    markers[wall & ~ring] = _SENTINEL
    del ring, wall
    img = np.zeros((h, w, 3), np.uint8)
    black = _checker(h, w)
    np.copyto(img[:, :, 0], alt, where=black)
    np.copyto(img[:, :, 1], alt, where=~black)
    del black
    cv2.watershed(img, markers)


def _fill_boundaries(labels: np.ndarray, inside: np.ndarray) -> None:
    """Give each watershed boundary pixel (-1) inside ``inside`` a neighbour's label."""
    rows, cols = np.nonzero((labels < 0) & inside)
    if rows.size == 0:
        return
    h, w = labels.shape
    best = np.zeros(rows.size, np.int32)
    # 4-neighbours only: a diagonal step may cross a door line (an 8-connected wall).
    for dr, dc in ((0, -1), (0, 1), (-1, 0), (1, 0)):
        rr = np.clip(rows + dr, 0, h - 1)
        cc = np.clip(cols + dc, 0, w - 1)
        nb = labels[rr, cc]
        ok = (nb > 0) & (nb != _SENTINEL) & inside[rr, cc] & (best == 0)
        best[ok] = nb[ok]
    labels[rows, cols] = best


def flood(alt: np.ndarray, inside: np.ndarray, markers: np.ndarray, *,
          every_piece_marked: bool = False) -> np.ndarray:
    """Watershed of ``alt`` from ``markers`` over the True pixels of ``inside``.

    Args:
        alt: uint8 altitude (lower floods first).
        inside: bool mask of the pixels to label.
        markers: int32 seeds (> 0), same shape.
        every_piece_marked: the caller knows each 4-connected piece of ``inside`` holds a
            marker (skips finding the pieces).

    Returns:
        int32 labels: every pixel of ``inside`` that a marker reaches 4-connectedly
        carries one marker's label; everything else 0.
    """
    return _flood_padded(alt, inside, _pad(markers.astype(np.int32, copy=False), 0),
                         every_piece_marked=every_piece_marked)


def _pad(img: np.ndarray, value: int) -> np.ndarray:
    """``img`` with a one-pixel frame of ``value`` (cv2.watershed makes the image's outer
    frame a boundary, so the flood runs on a padded copy)."""
    return cv2.copyMakeBorder(img, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=value)


def _flood_padded(alt: np.ndarray, inside: np.ndarray, mk: np.ndarray, *,
                  every_piece_marked: bool = False) -> np.ndarray:
    """:func:`flood` with the markers already padded (``mk``, consumed)."""
    inside_p = _pad(inside.view(np.uint8), 0).view(bool)
    alt_p = _pad(alt, 255)
    alt_p[~inside_p] = 255
    mk[~inside_p] = 0
    if not every_piece_marked:
        # Only the 4-connected pieces holding a marker are flooded: the ring of wall the
        # flood passes last would otherwise carry a label into a piece none reaches.
        n, comp = cv2.connectedComponents(inside_p.view(np.uint8), connectivity=4,
                                          ltype=cv2.CV_32S)
        reached = np.zeros(n, bool)
        reached[comp[mk > 0]] = True
        reached[0] = False
        if not reached[1:].all():
            inside_p &= reached[comp]
            alt_p[~inside_p] = 255
        del comp
    free_p = inside_p.view(np.uint8)
    _watershed(alt_p, free_p, mk)
    _fill_boundaries(mk, inside_p)
    # A boundary pixel does not pass the flood on: free space behind a one-pixel
    # passage whose pixel became a boundary is reached only by the wall sentinel.
    cross = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
    for _ in range(8):
        stray = inside_p & ((mk <= 0) | (mk == _SENTINEL))
        done = (inside_p & ~stray).view(np.uint8)
        if not (stray & cv2.dilate(done, cross).astype(bool)).any():
            break               # nothing left, or nothing a label can reach
        mk[stray] = 0
        mk[~inside_p] = 0
        _watershed(alt_p, free_p, mk)
        _fill_boundaries(mk, inside_p)
    mk[~inside_p | (mk == _SENTINEL)] = 0
    del inside_p, alt_p, free_p
    out = mk[1:-1, 1:-1]
    np.maximum(out, 0, out=out)
    out = np.ascontiguousarray(out)
    del mk
    return out


def _altitude(clear_px: np.ndarray, free: np.ndarray, resolution: float) -> np.ndarray:
    """uint8 flooding altitude: 254 at the walls, falling with clearance, 255 off free."""
    top = float(clear_px.max()) if clear_px.size else 0.0
    step_px = max(0.0125 / resolution, top / 254.0, 1e-6)
    _, capped = cv2.threshold(clear_px, 254.0 * step_px, 0, cv2.THRESH_TRUNC)
    alt = cv2.convertScaleAbs(capped, alpha=-1.0 / step_px, beta=254.0)
    alt[free == 0] = 255
    return alt


def _adjacency(labels: np.ndarray, clear: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(pairs (k, 2) a < b, saddle (k,)): 4-adjacent basins and their widest contact."""
    codes, vals = [], []
    for a, b, ca, cb in ((labels[:, :-1], labels[:, 1:], clear[:, :-1], clear[:, 1:]),
                         (labels[:-1, :], labels[1:, :], clear[:-1, :], clear[1:, :])):
        mask = (a != b) & (a > 0) & (b > 0)
        if not mask.any():
            continue
        la, lb = a[mask].astype(np.int64), b[mask].astype(np.int64)
        codes.append(np.minimum(la, lb) * (n + 1) + np.maximum(la, lb))
        vals.append(np.minimum(ca[mask], cb[mask]))
    if not codes:
        return np.zeros((0, 2), np.int64), np.zeros(0, np.float64)
    code = np.concatenate(codes)
    val = np.concatenate(vals).astype(np.float64)
    order = np.lexsort((val, code))
    code, val = code[order], val[order]
    last = np.r_[code[1:] != code[:-1], True]
    code, val = code[last], val[last]
    return np.stack([code // (n + 1), code % (n + 1)], axis=1), val


def basins(free: np.ndarray, resolution: float, walls: np.ndarray | None = None) -> Basins:
    """Split free space into basins of clearance (see the module doc).

    Args:
        free: uint8/bool (H, W) mask of the free pixels (door lines already drawn in).
        resolution: metres per pixel.
        walls: bool (H, W) pixels drawn in as wall (door lines): never speckle.
    """
    free8 = free.astype(np.uint8, copy=False)
    clean = despeckle(free8, resolution, walls)
    padded = cv2.copyMakeBorder(clean, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
    clear = cv2.distanceTransform(padded, cv2.DIST_L2, cv2.DIST_MASK_5)[1:-1, 1:-1]
    del padded
    clear = np.ascontiguousarray(clear)
    inside = free8 > 0
    clear[~inside] = 0
    # Local maxima (plateaus) of the clearance are the basins' markers.
    peaks = (clear >= cv2.dilate(clear, np.ones((3, 3), np.uint8))) & inside
    n, markers = cv2.connectedComponents(peaks.view(np.uint8), connectivity=4, ltype=cv2.CV_32S)
    pr, pc = np.nonzero(peaks)
    del peaks
    # Each basin floods from its maximum, so its peak is its marker's clearance.
    peak = np.zeros(n, np.float64)
    peak[markers[pr, pc]] = clear[pr, pc]
    peak[0] = 0.0
    del pr, pc
    alt = _altitude(clear, clean, resolution)
    del clean
    mk = _pad(markers, 0)
    del markers                         # 4 bytes a pixel fewer while the flood runs
    # A tiny piece diagonal to a higher pixel may hold no maximum: the flood checks.
    labels = _flood_padded(alt, inside, mk)
    del mk, inside
    size = np.bincount(labels.ravel(), minlength=n).astype(np.int64)
    edges, saddle = _adjacency(labels, clear, n - 1)
    res = float(resolution)
    clear *= np.float32(res)            # in place: a map of 10^8 px holds 400 MB of it
    return Basins(labels=labels, clearance=clear, peak=peak * res, size=size,
                  edges=edges, saddle=saddle * res, resolution=res, altitude=alt)


# ----------------------------------------------------------------- assignment
class _UnionFind:
    """Union-find over basins 0..n-1 (path compression)."""

    def __init__(self, n: int) -> None:
        self.parent = np.arange(n)

    def find(self, a: int) -> int:
        p = self.parent
        root = a
        while p[root] != root:
            root = p[root]
        while p[a] != root:
            p[a], a = root, p[a]
        return int(root)


def _keys(peak: np.ndarray, edges: np.ndarray, saddle: np.ndarray) -> np.ndarray:
    """The order of the merges: an edge's saddle, or the smaller basin's peak when the
    saddle is no neck for that basin (a corner nook, a ridge broken into plateaus), so a
    basin joins what it opens onto before any neck is considered."""
    low = np.minimum(peak[edges[:, 0]], peak[edges[:, 1]]) if edges.size else saddle
    no_neck = (saddle >= NECK_RATIO * low) | (low - saddle < NECK_DEPTH_M)
    return np.where(no_neck, low, saddle)


def _regions(peak: np.ndarray, edges: np.ndarray, saddle: np.ndarray) -> np.ndarray:
    """The region (root basin) of each basin: basins joined across every edge that is no
    neck for the component the merges have grown so far (Kruskal, largest key first; of
    equal keys, the edge whose larger peak is smaller first)."""
    uf = _UnionFind(peak.size)
    top = peak.astype(np.float64).copy()       # the peak of each component, at its root
    keys = _keys(peak, edges, saddle)
    # Equal keys: the edge to the neighbour of nearer peak first, so the plateaus of a
    # corridor broken into basins join each other before a wider space they open onto.
    high = np.maximum(peak[edges[:, 0]], peak[edges[:, 1]]) if edges.size else saddle
    for k in np.lexsort((high, -keys)):
        ra, rb = uf.find(int(edges[k, 0])), uf.find(int(edges[k, 1]))
        if ra == rb:
            continue
        low = min(top[ra], top[rb])
        s = saddle[k]
        if s < NECK_RATIO * low and low - s >= NECK_DEPTH_M:
            continue
        uf.parent[rb] = ra
        top[ra] = max(top[ra], top[rb])
    return np.asarray([uf.find(i) for i in range(peak.size)])


def _split_shared_basins(b: Basins, seeds: list[tuple[int, int]], basin_of: np.ndarray):
    """Basins holding two or more tags, each split half-way between its tags.

    Returns:
        (labels, peak, size, edges, saddle, basin_of) with the split parts as new basins
        (the inputs themselves when no basin holds two tags).
    """
    counts = np.bincount(basin_of, minlength=b.count + 1)
    shared = np.nonzero(counts > 1)[0]
    shared = shared[shared > 0]
    if shared.size == 0:
        return b.labels, b.peak, b.size, b.edges, b.saddle, basin_of
    labels = b.labels.copy()
    peak, size = list(b.peak), list(b.size)
    basin_of = basin_of.copy()
    next_id = b.count + 1
    for bid in shared:
        rows, cols = np.nonzero(labels == bid)
        r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
        inside = labels[r0:r1, c0:c1] == bid
        markers = np.zeros(inside.shape, np.int32)
        idx = [i for i in range(len(seeds)) if basin_of[i] == bid]
        new_ids = [int(bid)] + list(range(next_id, next_id + len(idx) - 1))
        next_id += len(idx) - 1
        for i, nid in zip(idx, new_ids):
            markers[seeds[i][0] - r0, seeds[i][1] - c0] = nid
            basin_of[i] = nid
        flat = np.zeros(inside.shape, np.uint8)
        part = flood(flat, inside, markers)
        sub = labels[r0:r1, c0:c1]
        sub[inside] = part[inside]
        clear = b.clearance[r0:r1, c0:c1]
        for nid in new_ids:
            sel = part == nid
            if nid == bid:
                peak[nid] = float(clear[sel].max()) if sel.any() else 0.0
                size[nid] = int(sel.sum())
            else:
                peak.append(float(clear[sel].max()) if sel.any() else 0.0)
                size.append(int(sel.sum()))
    n = next_id
    edges, saddle = _adjacency(labels, b.clearance, n - 1)
    return labels, np.asarray(peak), np.asarray(size, np.int64), edges, saddle, basin_of


def _split_region(region_img: np.ndarray, box: tuple[slice, slice], region: int,
                  labels: np.ndarray, b: Basins, core: np.ndarray,
                  tag_pixels: dict[int, tuple[int, int]], markers: np.ndarray) -> None:
    """Write into ``markers`` the pixels of ``region`` (inside ``box``) split between the
    tag basins ``core`` (basin -> 1-based tag).

    The split floods the altitude from the tags' basins, so the parts meet at the
    narrowest passage between them (the earlier watershed, from each tag's basin rather
    than its pixel). When that leaves a tag less than a fair share (:data:`_FAIR_SHARE`
    of an even split, and less than :data:`_ROOM_M2`), the altitude is coarsened to
    :data:`_SPLIT_LEVELS`: differences of clearance below 0.2 m are no passage, so such
    parts meet half-way. When a tag is still starved and its part is open floor (its
    peak at least :data:`_OPEN_SHARE` of the region's: an arena of pillars, no passage
    divides it), the tags split the region half-way between their pixels (a flat flood).
    A starved tag in a passage or nook keeps its part: the open room beside it is not
    its.
    """
    inside = region_img[box] == region
    seeds = np.where(inside, core[labels[box]], 0).astype(np.int32)
    tags = sorted(tag_pixels)
    res = b.resolution
    small = min(_FAIR_SHARE * inside.sum() / len(tags), _ROOM_M2 / (res * res))
    for levels in (1, _SPLIT_LEVELS):
        part = flood(b.altitude[box] // np.uint8(levels), inside, seeds)
        share = np.bincount(part[inside], minlength=max(tags) + 1)[tags]
        if share.min() >= small:
            break
    else:
        clear = b.clearance[box][inside]
        starved = part[inside] == tags[int(np.argmin(share))]
        if starved.any() and clear[starved].max() >= _OPEN_SHARE * clear.max():
            seeds = np.zeros(inside.shape, np.int32)
            r0, c0 = box[0].start, box[1].start
            for t, (r, c) in tag_pixels.items():
                seeds[r - r0, c - c0] = t
            part = flood(np.zeros(inside.shape, np.uint8), inside, seeds)
    markers[box][inside] = part[inside]


def _claims(peak: np.ndarray, roots: np.ndarray, basin_of: np.ndarray,
            lut: np.ndarray) -> np.ndarray:
    """bool per basin: the basins a region's only tag claims outright (``lut`` > 0).

    A tag claims the basins of its region that are of its kind: when it stands on the
    region's open floor (its basin's peak at least :data:`_OPEN_SHARE` of the region's
    peak), the open basins; when it stands in a passage that opens onto a wider space
    (a corridor into a hall), the thin ones (passages, nooks). The rest of the region is
    left to the watershed of :func:`assign`, so a hall reached by a wide opening from a
    tagged hall is not taken by a corridor's tag, nor a doorway's basin by the room
    beside it.
    """
    top = np.zeros(peak.size)
    np.maximum.at(top, roots, peak)
    thin = peak < _OPEN_SHARE * top[roots]
    tagged = basin_of[basin_of > 0]
    in_passage = np.zeros(peak.size, bool)
    in_passage[roots[tagged[thin[tagged]]]] = True
    mine = np.where(in_passage[roots], thin, ~thin)
    mine[tagged] = True
    return mine & (lut > 0)


def _step_costs(peak: np.ndarray, edges: np.ndarray, saddle: np.ndarray) -> np.ndarray:
    """How unlike each pair of adjacent basins is: ``ln(wider peak / saddle)``, how far
    the wider of the two narrows to meet the other (a room beside the passage it opens
    onto, a passage beside the hall, a neck between them). 0 for two plateaus of one
    corridor that meet at its full width."""
    if edges.size == 0:
        return np.zeros(0)
    wider = np.maximum(peak[edges[:, 0]], peak[edges[:, 1]])
    return np.log(np.maximum(wider, 1e-6) / np.maximum(saddle, 1e-6))


def _grow_alike(owner: np.ndarray, edges: np.ndarray, cost: np.ndarray,
                limit: float) -> np.ndarray:
    """``owner`` (area per basin, 0 none) grown over the steps cheaper than ``limit``,
    cheapest first, never joining two areas: each basin takes the area it reaches by the
    path whose dearest step is cheapest (a minimum spanning forest rooted at the owned
    basins)."""
    owner = owner.copy()
    sel = np.nonzero(cost < limit)[0]
    if sel.size == 0:
        return owner
    uf = _UnionFind(owner.size)
    for k in sel[np.argsort(cost[sel], kind="stable")]:
        ra, rb = uf.find(int(edges[k, 0])), uf.find(int(edges[k, 1]))
        if ra == rb or (owner[ra] and owner[rb]):
            continue
        uf.parent[rb] = ra
        owner[ra] = owner[ra] or owner[rb]
    comp = np.asarray([uf.find(i) for i in range(owner.size)])
    return np.where(owner > 0, owner, owner[comp])


def _owners_in(labels: np.ndarray, markers: np.ndarray, out: np.ndarray) -> None:
    """Set ``out[basin]`` to the area holding most of each basin's pixels, for the
    basins of ``labels`` (one box) that ``markers`` (the same box) labels."""
    sel = markers > 0
    if not sel.any():
        return
    base = np.int64(markers.max()) + 1
    codes, counts = np.unique(labels[sel].astype(np.int64) * base + markers[sel],
                              return_counts=True)
    basin, area = np.divmod(codes, base)
    order = np.lexsort((-counts, basin))          # per basin, its largest area first
    first = order[np.r_[True, basin[order][1:] != basin[order][:-1]]]
    out[basin[first]] = area[first]


def _flood_rest(alt: np.ndarray, labels: np.ndarray, markers: np.ndarray,
                edges: np.ndarray, assigned: np.ndarray, given: np.ndarray) -> np.ndarray:
    """``markers`` (consumed) with each basin ``given`` an area (> 0) filled with it, and
    every other basin not ``assigned`` flooded from them: a watershed of ``alt``, so
    each such pixel takes the area it reaches by the widest way.

    The basins are flooded one group of adjacent ones at a time, inside the group's
    bounding box: a label reaches a group only through the group itself, so this is one
    flood of the whole map at the cost of the groups' boxes. A group touching no
    assigned basin (free space no tag reaches) stays 0.
    """
    n = assigned.size
    rest = ~(assigned | (given > 0))
    rest[0] = False
    if not rest.any() and not given.any():
        return markers
    both = rest[edges[:, 0]] & rest[edges[:, 1]]
    graph = coo_matrix((np.ones(int(both.sum())), (edges[both, 0], edges[both, 1])),
                       shape=(n, n))
    _, group = connected_components(graph, directed=False)
    reached = np.zeros(n, bool)             # groups next to an area
    touch = rest[edges[:, 0]] != rest[edges[:, 1]]
    ends = edges[touch]
    reached[group[np.where(rest[ends[:, 0]], ends[:, 0], ends[:, 1])]] = True
    group = np.where(rest & reached[group], group + 1, 0)
    boxes: dict[int, list[int]] = {}
    h, w = labels.shape
    for bid, box in enumerate(ndimage.find_objects(labels), start=1):
        if box is not None and bid < n and given[bid] > 0:
            markers[box][labels[box] == bid] = given[bid]
        g = int(group[bid]) if bid < n else 0
        if box is None or g == 0:
            continue
        r0, r1, c0, c1 = box[0].start, box[0].stop, box[1].start, box[1].stop
        if g in boxes:
            b = boxes[g]
            b[0], b[1], b[2], b[3] = min(b[0], r0), max(b[1], r1), min(b[2], c0), max(b[3], c1)
        else:
            boxes[g] = [r0, r1, c0, c1]
    for g, (r0, r1, c0, c1) in boxes.items():
        r0, r1, c0, c1 = max(r0 - 1, 0), min(r1 + 1, h), max(c0 - 1, 0), min(c1 + 1, w)
        sub = group[labels[r0:r1, c0:c1]] == g
        mk = markers[r0:r1, c0:c1]
        part = flood(alt[r0:r1, c0:c1], sub | (mk > 0), np.where(sub, 0, mk).astype(np.int32))
        mk[sub] = part[sub]
    return markers


def assign(b: Basins, seeds: list[tuple[int, int]]) -> Assignment:
    """The area of each tag (pixel ``seeds[i]``, label i + 1) on the basins ``b``."""
    basin_of = np.asarray([int(b.labels[r, c]) for r, c in seeds], np.int64)
    labels, peak, size, edges, saddle, basin_of = _split_shared_basins(b, seeds, basin_of)
    n = peak.size
    # Regions as the map shows them, without regard to the tags.
    roots = _regions(peak, edges, saddle)
    region_size = np.bincount(roots, weights=size, minlength=n)
    region_of = roots[basin_of]
    res2 = b.resolution * b.resolution
    region_m2 = region_size[region_of] * res2
    groups: dict[int, list[int]] = {}
    for i, r in enumerate(region_of):
        if basin_of[i] > 0:       # a tag on a speck of free space no basin holds: no area
            groups.setdefault(int(r), []).append(i)
    shared = [g for g in groups.values() if len(g) > 1]
    # Each tag's run: the basins of its region alike its own, step by step (its room's
    # floor, its corridor up to where it opens onto a wider space); where two tags'
    # runs meet, each basin goes to the one it is likest.
    cost = _step_costs(peak, edges, saddle)
    tag_basin = np.zeros(n, np.int32)
    tag_basin[basin_of[basin_of > 0]] = np.nonzero(basin_of > 0)[0] + 1
    inside = roots[edges[:, 0]] == roots[edges[:, 1]] if edges.size else np.zeros(0, bool)
    run = _grow_alike(tag_basin, edges[inside], cost[inside], _LIKE)
    # Markers: a region holding one tag is that tag's (the basins of its kind, see
    # _claims, that are in its run or at least as wide as where it stands: the floor
    # it opens onto, not a narrower passage unlike its own); a region holding several
    # is split between their runs (_split_region).
    lut = np.zeros(n, np.int32)
    stand = np.zeros(n)                 # the widest basin a tag of the region stands in
    np.maximum.at(stand, roots[basin_of[basin_of > 0]], peak[basin_of[basin_of > 0]])
    for g in groups.values():
        if len(g) == 1:
            lut[roots == roots[basin_of[g[0]]]] = g[0] + 1
    lut[~_claims(peak, roots, basin_of, lut) | ((run == 0) & (peak < stand[roots]))] = 0
    markers = lut[labels]
    owner = lut.copy()
    if shared:
        region_img = roots.astype(np.int32)[labels]
        region_img[labels == 0] = 0
        boxes = ndimage.find_objects(region_img)
        for g in shared:
            reg = int(region_of[g[0]])
            core = np.where(roots == reg, run, 0).astype(np.int32)
            box = boxes[reg - 1]
            _split_region(region_img, box, reg, labels, b, core,
                          {i + 1: seeds[i] for i in g}, markers)
            _owners_in(labels[box], np.where(region_img[box] == reg, markers[box], 0), owner)
        del region_img
    # The rest (untagged regions, basins no tag claimed): a basin the areas reach by
    # steps each less than twice as unlike (a passage piece continuing a tag's passage,
    # a hall opening wide onto a tagged hall) joins that area whole; what is left goes
    # to the area it reaches by the widest way: a watershed of the clearance from the
    # areas so far.
    assigned = lut > 0
    for g in shared:
        assigned[roots == region_of[g[0]]] = True
    owner[~assigned] = 0
    given = _grow_alike(owner, edges, cost, _JOIN)
    given[assigned] = 0
    out = _flood_rest(b.altitude, labels, markers, edges, assigned, given)
    clear_at = np.asarray([float(b.clearance[r, c]) for r, c in seeds])
    k = max(int(round(1.0 / b.resolution)), 1)
    h, w = labels.shape
    passage = np.asarray([float(b.clearance[max(r - k, 0):min(r + k + 1, h),
                                            max(c - k, 0):min(c + k + 1, w)].max())
                          for r, c in seeds])
    return Assignment(labels=out, region_of=region_of, region_m2=region_m2, shared=shared,
                      clearance_m=clear_at, passage_m=passage)
