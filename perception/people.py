"""Person detection in a laser scan, for the follow-me behaviour (paper 000, III-B).

scan -> points in the map frame -> drop the points the map explains (small
values of the occupancy grid's distance map) -> cluster the rest (scikit-learn
DBSCAN) -> keep person-sized clusters -> the closest one is the person to
follow, or None when nobody is there.

A person seen by a laser at knee height is two legs 10-15 cm wide, up to about
40 cm apart, or one leg when the other hides behind it.  Each cluster 3-80 cm
wide is described by shape features (:data:`FEATURES`: size, flatness, bulge
and curvature towards the sensor, what the beams just beyond its ends see,
whether the field of view cuts it) and scored by a logistic regression whose
coefficients are below (trained on generated scans, ``bench/perception.py
--train``).  Chair legs are too thin, crates too wide or too flat, and pieces of
crates cut off by the view's edge or by a nearer object are told apart by
their ends.  Like the paper's detector, it is fooled by unmapped things of a
leg's size and shape (a bin, a board on its edge).

Examples:
    >>> import numpy as np
    >>> occ = np.zeros((40, 40), bool); occ[0, :] = True   # one wall along the top
    >>> det = PersonDetector(DistanceMap.from_grid(occ, 0.1, (0.0, 0.0, 0.0)))
    >>> det.detect(LaserScan(np.full(10, np.inf), -0.1, 0.02, 0.05, 10.0), Pose2D(2, 2, 0)) is None
    True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np
import sklearn
from sklearn.cluster import DBSCAN

from perception.camera import PerceptionError, Pose2D

__all__ = ["LaserScan", "LaserMount", "DistanceMap", "PersonConfig", "Person", "PersonDetector",
           "scan_to_points", "FEATURES", "person_probability"]


@dataclass(frozen=True)
class LaserScan:
    """A planar laser scan (the fields of ROS ``sensor_msgs/LaserScan`` that matter).

    Ranges outside ``[range_min, range_max]``, NaN and infinities are "no return".
    """

    ranges: np.ndarray = field(repr=False, compare=False)
    angle_min: float
    angle_increment: float
    range_min: float = 0.05
    range_max: float = 30.0

    def __post_init__(self) -> None:
        r = np.asarray(self.ranges, dtype=np.float64)
        if r.ndim != 1 or r.size == 0:
            raise PerceptionError(f"laser ranges must be a non-empty 1-D list, got shape {r.shape}")
        if not (math.isfinite(self.angle_increment) and self.angle_increment != 0):
            raise PerceptionError(f"laser angle_increment must be a non-zero number, got {self.angle_increment}")
        if not (0 <= self.range_min < self.range_max):
            raise PerceptionError(
                f"laser range limits must satisfy 0 <= range_min < range_max, got {self.range_min}, {self.range_max}")
        object.__setattr__(self, "ranges", r)


@dataclass(frozen=True, slots=True)
class LaserMount:
    """Where the laser sits on the robot base (x forward, y left, yaw CCW)."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0


def scan_to_points(scan: LaserScan, pose: Pose2D, mount: LaserMount = LaserMount()) -> np.ndarray:
    """The valid returns of a scan as ``(N, 2)`` points in the map frame."""
    r = scan.ranges
    idx = np.nonzero(np.isfinite(r) & (r >= scan.range_min) & (r <= scan.range_max))[0]
    ang = scan.angle_min + scan.angle_increment * idx + mount.yaw
    rr = r[idx]
    xb = mount.x + rr * np.cos(ang)
    yb = mount.y + rr * np.sin(ang)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    return np.stack([pose.x + c * xb - s * yb, pose.y + s * xb + c * yb], axis=1)


@dataclass(frozen=True)
class DistanceMap:
    """Distance (m) from each cell of an occupancy grid to the nearest occupied cell.

    Attributes:
        distance: float32 HxW, row 0 = the top of the map (largest y).
        resolution: metres per cell.
        origin: (x, y, yaw) of the lower-left cell's corner, ROS map_server style.
    """

    distance: np.ndarray = field(repr=False, compare=False)
    resolution: float
    origin: tuple[float, float, float]

    @classmethod
    def from_grid(cls, occupied: np.ndarray, resolution: float,
                  origin: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> "DistanceMap":
        """Build it from a bool occupancy grid (True = occupied, row 0 = top)."""
        occ = np.asarray(occupied)
        if occ.ndim != 2 or occ.size == 0:
            raise PerceptionError(f"occupancy grid must be a non-empty 2-D array, got shape {occ.shape}")
        if not (resolution > 0):
            raise PerceptionError(f"map resolution must be > 0, got {resolution}")
        if len(origin) != 3:
            raise PerceptionError(f"map origin must be (x, y, yaw), got {origin!r}")
        free = np.where(occ.astype(bool), 0, 255).astype(np.uint8)
        if occ.any():
            dist = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE) * resolution
        else:
            dist = np.full(occ.shape, np.inf, dtype=np.float32)
        return cls(dist.astype(np.float32), float(resolution), tuple(float(o) for o in origin))

    def at(self, points: np.ndarray) -> np.ndarray:
        """Distance at map-frame points ``(N, 2)``; inf outside the grid (nothing mapped there)."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        ox, oy, oyaw = self.origin
        dx, dy = pts[:, 0] - ox, pts[:, 1] - oy
        if oyaw:
            c, s = math.cos(oyaw), math.sin(oyaw)
            dx, dy = c * dx + s * dy, -s * dx + c * dy
        h, w = self.distance.shape
        col = np.floor(dx / self.resolution).astype(np.int64)
        row = h - 1 - np.floor(dy / self.resolution).astype(np.int64)
        inside = (col >= 0) & (col < w) & (row >= 0) & (row < h)
        out = np.full(len(pts), np.inf, dtype=np.float64)
        out[inside] = self.distance[row[inside], col[inside]]
        return out


@dataclass(frozen=True, slots=True)
class PersonConfig:
    """Settings of the person detector (metres).

    Attributes:
        explained: a point this close to an occupied map cell is the map's.
        eps: DBSCAN neighbourhood radius (joins the two legs of one person).
        min_samples: DBSCAN core-point count; also the fewest points of a person.
        min_width: narrowest cluster worth scoring (a sliver of one leg).
        max_width: widest cluster worth scoring (two legs apart).
        leg_gap: a jump this long between consecutive returns starts a new segment.
        min_score: the leg classifier's probability a cluster needs to be a person.
        leg_depth: the laser sees the front of the legs; the person stands this much
            further along the beam than the mean of the returns (about a leg's radius).
        max_distance: farthest person to follow from the robot.
    """

    explained: float = 0.15
    eps: float = 0.3
    min_samples: int = 3
    min_width: float = 0.03
    max_width: float = 0.8
    leg_gap: float = 0.08
    min_score: float = 0.6
    leg_depth: float = 0.05
    max_distance: float = 8.0

    def __post_init__(self) -> None:
        if not (self.explained >= 0 and self.eps > 0 and self.min_samples >= 1):
            raise PerceptionError(
                f"person detector needs explained >= 0, eps > 0, min_samples >= 1; got "
                f"{self.explained}, {self.eps}, {self.min_samples}")
        if not (0 <= self.min_width < self.max_width):
            raise PerceptionError(f"person width range is empty: {self.min_width}..{self.max_width}")
        if not (0.0 <= self.min_score < 1.0 and self.leg_gap > 0):
            raise PerceptionError(
                f"person detector needs 0 <= min_score < 1 and leg_gap > 0; got {self.min_score}, {self.leg_gap}")


@dataclass(frozen=True, slots=True)
class Person:
    """A person-sized cluster of unexplained laser returns (map frame).

    ``score`` is the leg classifier's probability that the cluster is a person.
    """

    x: float
    y: float
    distance: float
    width: float
    points: int
    score: float = 1.0


#: The shape features of a cluster, in the order of :meth:`PersonDetector.features`.
FEATURES = (
    "log_points",      # log of the number of returns
    "width",           # largest distance between two returns (m)
    "range",           # distance of the centre from the sensor (m)
    "segments",        # pieces of >= 2 returns, in beam order, split at jumps > leg_gap
    "leg_width",       # chord of the widest piece (m)
    "line_rms",        # spread of all returns about their best line (m): 0 for a flat piece
    "leg_line_rms",    # the same for the widest piece
    "bulge",           # widest piece: largest offset from its chord towards the sensor / chord
    "mean_bulge",      # widest piece: mean offset towards the sensor / chord (round legs > 0)
    "circle_radius",   # widest piece: fitted circle radius, < 0 when its centre is in front
    "circle_rms",      # widest piece: residual of that fit (m)
    "fill",            # returns / beams its width spans at its range (low: sparse or gappy)
    "grazing",         # largest |cos| between a piece's chord and the beam (1: seen edge-on)
    "end_step_min",    # range of the beam just outside an end minus the end's range (m),
    "end_step_max",    #   < 0 where something in front hides it, 0 at the end of the view
    "end_gap_min",     # distance from an end to the return just outside it (0: it goes on)
    "at_border",       # 1 when it touches the edge of the field of view (truncated)
    "in_segments",     # share of its returns in pieces of >= 2 returns
    "span",            # beams from its first to its last return / returns (> 1: interleaved)
    "curvature",       # widest piece: curvature (1/m) of a parabola fitted to its profile,
                       #   > 0 when it bulges towards the sensor (a leg: about 1/radius)
    "curvature_z",     # that curvature over its standard error for 1 cm range noise
)

# The leg classifier: logistic regression on _design(features), trained by
# ``bench/perception.py --train`` on 8000 generated cluttered scans (scene seeds
# 200000-207999, never those of the benchmark or the tests); standardisation folded in.
_WEIGHTS = np.array([-3.06195, -1.54606, -3.19588, -0.0142636, 2.62379, 3.61078, -10.3655, -2.12959, 2.01834,
                     2.87421, -0.00245959, -9.09761, 12.7147, -0.228739, -0.699226, -4.3258, -2.70589, 0.682594,
                     0.294264, -0.906651, -4.43033, 5.69299, -0.365418, 0.198773, 0.218011])
_BIAS = -14.5258


def _design(f: np.ndarray) -> np.ndarray:
    """The classifier's inputs from rows of features (N, len(FEATURES))."""
    f = np.atleast_2d(f)
    g = {k: f[:, i] for i, k in enumerate(FEATURES)}
    lw = np.log(g["width"])
    ll = np.log(g["line_rms"] + 0.003)
    lg = np.log(g["leg_width"] + 0.01)
    return np.stack([lw, lw ** 2, ll, ll ** 2, np.log(g["leg_line_rms"] + 0.003), ll - lw, lg, lg ** 2,
                     g["log_points"], np.log(g["range"]), g["segments"], g["bulge"], g["mean_bulge"],
                     g["circle_radius"], np.log(g["circle_rms"] + 0.002), g["fill"], g["grazing"],
                     g["end_step_min"], g["end_step_max"], np.log(g["end_gap_min"] + 0.01),
                     g["at_border"], g["in_segments"], np.log(g["span"]), g["curvature"] / 10.0,
                     g["curvature_z"]], axis=1)


def person_probability(features: np.ndarray) -> np.ndarray:
    """The leg classifier's probability that each row of features is a person."""
    z = _design(features) @ _WEIGHTS + _BIAS
    return 1.0 / (1.0 + np.exp(-np.clip(z, -50.0, 50.0)))


def _line_rms(q: np.ndarray) -> float:
    """Root-mean-square distance of points from their best-fitting line."""
    if len(q) < 3:
        return 0.0
    d = q - q.mean(axis=0)
    return float(math.sqrt(max(np.linalg.eigvalsh(d.T @ d / len(q))[0], 0.0)))


def _curvature(seg: np.ndarray, sensor: np.ndarray) -> tuple[float, float]:
    """(curvature towards the sensor, its z-score) of a least-squares parabola through
    the piece's profile; every point counts, so noise at the ends does not decide it."""
    if len(seg) < 4:
        return 0.0, 0.0
    mid = seg.mean(axis=0)
    d = seg - mid
    ev, vec = np.linalg.eigh(d.T @ d)
    along, across = vec[:, 1], vec[:, 0]
    if across @ (sensor - mid) < 0:
        across = -across
    s, o = d @ along, d @ across
    a = np.stack([np.ones_like(s), s, s * s], axis=1)
    ata = a.T @ a
    try:
        inv = np.linalg.inv(ata)
    except np.linalg.LinAlgError:
        return 0.0, 0.0
    c = float((inv @ (a.T @ o))[2])
    se = 0.01 * math.sqrt(max(float(inv[2, 2]), 1e-18))
    return max(-40.0, min(40.0, -2.0 * c)), max(-10.0, min(10.0, -c / se))


def _circle(seg: np.ndarray, sensor: np.ndarray) -> tuple[float, float]:
    """(signed radius, rms residual) of an algebraic circle fit; radius < 0 when the
    centre is on the sensor's side (a hollow), +/-1 caps straight pieces."""
    if len(seg) < 3:
        return 1.0, 0.0
    a = np.c_[2 * seg, np.ones(len(seg))]
    sol = np.linalg.lstsq(a, (seg ** 2).sum(axis=1), rcond=None)[0]
    r2 = sol[2] + sol[0] ** 2 + sol[1] ** 2
    if not r2 > 0:
        return 1.0, 0.0
    rad = math.sqrt(r2)
    rms = float(np.sqrt(((np.hypot(seg[:, 0] - sol[0], seg[:, 1] - sol[1]) - rad) ** 2).mean()))
    if math.hypot(*(sol[:2] - sensor)) < math.hypot(*(seg.mean(axis=0) - sensor)):
        rad = -rad
    return max(-1.0, min(1.0, rad)), rms


class PersonDetector:
    """Find the person to follow in laser scans against a fixed map."""

    def __init__(self, distance_map: DistanceMap, config: PersonConfig = PersonConfig(),
                 mount: LaserMount = LaserMount()):
        self.distance_map = distance_map
        self.config = config
        self.mount = mount

    def unexplained(self, scan: LaserScan, pose: Pose2D) -> np.ndarray:
        """Map-frame points of the scan that the map does not explain."""
        return self._unexplained(scan, pose)[0]

    def _unexplained(self, scan: LaserScan, pose: Pose2D) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(unexplained points, their beam indices, every beam's point, NaN where no return)."""
        r = scan.ranges
        idx = np.nonzero(np.isfinite(r) & (r >= scan.range_min) & (r <= scan.range_max))[0]
        pts = scan_to_points(scan, pose, self.mount)
        every = np.full((len(r), 2), np.nan)
        every[idx] = pts
        if len(pts) == 0:
            return pts, idx, every
        keep = self.distance_map.at(pts) > self.config.explained
        return pts[keep], idx[keep], every

    def _sensor(self, pose: Pose2D) -> np.ndarray:
        c, s = math.cos(pose.theta), math.sin(pose.theta)
        return np.array([pose.x + c * self.mount.x - s * self.mount.y,
                         pose.y + s * self.mount.x + c * self.mount.y])

    def _clusters(self, pts: np.ndarray, idx: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        cfg = self.config
        if len(pts) < cfg.min_samples:
            return []
        with sklearn.config_context(assume_finite=True, skip_parameter_validation=True):
            # kd_tree: single-threaded; the brute-force path starts OpenMP threads,
            # which stall for milliseconds on a busy CPU
            labels = DBSCAN(eps=cfg.eps, min_samples=cfg.min_samples, algorithm="kd_tree").fit_predict(pts)
        out = []
        for lab in range(labels.max() + 1):
            m = labels == lab
            if m.sum() >= cfg.min_samples:
                out.append((pts[m], idx[m]))
        return out

    def features(self, scan: LaserScan, pose: Pose2D) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Every cluster of unexplained returns as (points, beam indices, features).

        The features are those of :data:`FEATURES`; clusters outside the width
        range get no features (``None``).  Used by the detector and to train it.
        """
        cfg = self.config
        pts, idx, every = self._unexplained(scan, pose)
        sensor = self._sensor(pose)
        out = []
        for c, ci in self._clusters(pts, idx):
            diff = c[:, None, :] - c[None, :, :]
            width = float(np.sqrt((diff * diff).sum(axis=2).max()))
            f = self._shape(c, ci, width, every, sensor, abs(scan.angle_increment)) \
                if cfg.min_width <= width <= cfg.max_width else None
            out.append((c, ci, f))
        return out

    def _shape(self, c: np.ndarray, ci: np.ndarray, width: float, every: np.ndarray,
               sensor: np.ndarray, inc: float) -> np.ndarray:
        """The :data:`FEATURES` of one cluster ``c`` (beam order) with beam indices ``ci``."""
        n = len(c)
        rng = math.hypot(*(c.mean(axis=0) - sensor))
        step = np.sqrt((np.diff(c, axis=0) ** 2).sum(axis=1))
        segs = [s for s in np.split(c, np.nonzero(step > self.config.leg_gap)[0] + 1) if len(s) >= 2]
        widths = [math.hypot(*(s[-1] - s[0])) for s in segs]
        k = int(np.argmax(widths)) if segs else -1
        seg, ws = (segs[k], widths[k]) if segs else (c, 0.0)
        bulge = mean_bulge = 0.0
        if ws > 1e-6:
            chord = seg[-1] - seg[0]
            normal = np.array([-chord[1], chord[0]]) / ws
            if normal @ (sensor - seg.mean(axis=0)) < 0:
                normal = -normal
            off = (seg - seg[0]) @ normal
            bulge, mean_bulge = float(off.max()) / ws, float(off.mean()) / ws
        rad, crms = _circle(seg, sensor)
        grazing = 0.0
        for s, w in zip(segs, widths):
            if len(s) >= 3 and w > 1e-6:
                ray = s.mean(axis=0) - sensor
                grazing = max(grazing, abs(float((s[-1] - s[0]) @ ray)) / (w * math.hypot(*ray) + 1e-12))
        # what the beams just outside the cluster see (skipping up to 3 dropouts)
        nb = len(every)
        wrap = nb * inc >= 2 * math.pi - 0.5 * inc
        dist = np.hypot(every[:, 0] - sensor[0], every[:, 1] - sensor[1])
        steps, gaps, border = [], [], 0.0
        for end, way in ((int(ci.min()), -1), (int(ci.max()), 1)):
            j = end + way
            for _ in range(3):
                if (wrap or 0 <= j < nb) and not np.isfinite(dist[j % nb]):
                    j += way
            if wrap:
                j %= nb
            if 0 <= j < nb and np.isfinite(dist[j]):
                steps.append(min(2.0, max(-2.0, float(dist[j] - dist[end]))))
                gaps.append(min(2.0, math.hypot(*(every[j] - every[end]))))
            else:                       # the field of view ends: what lies beyond is unknown
                steps.append(0.0)
                gaps.append(0.0)
                border = 1.0
        return np.array([math.log(n), width, rng, len(segs), ws, _line_rms(c), _line_rms(seg),
                         bulge, mean_bulge, rad, crms, n / (width / max(rng * inc, 1e-6) + 1.0), grazing,
                         min(steps), max(steps), min(gaps), border,
                         sum(len(s) for s in segs) / n, (int(ci.max()) - int(ci.min()) + 1) / n,
                         *_curvature(seg, sensor)])

    def candidates(self, scan: LaserScan, pose: Pose2D) -> list[Person]:
        """Every cluster the leg classifier takes for a person, closest first."""
        cfg = self.config
        found = [(c, f) for c, _, f in self.features(scan, pose) if f is not None]
        if not found:
            return []
        score = person_probability(np.array([f for _, f in found]))
        sensor = self._sensor(pose)
        out: list[Person] = []
        for (c, f), p in zip(found, score):
            if p < cfg.min_score:
                continue
            centre = c.mean(axis=0)
            ray = centre - sensor
            centre = centre + cfg.leg_depth * ray / max(float(np.hypot(*ray)), 1e-9)
            cx, cy = float(centre[0]), float(centre[1])
            dist = math.hypot(cx - pose.x, cy - pose.y)
            if dist <= cfg.max_distance:
                out.append(Person(cx, cy, dist, float(f[1]), len(c), float(p)))
        out.sort(key=lambda q: q.distance)
        return out

    def detect(self, scan: LaserScan, pose: Pose2D) -> Person | None:
        """The closest cluster the leg classifier takes for a person, or None."""
        found = self.candidates(scan, pose)
        return found[0] if found else None
