"""Person detection in a laser scan, for the follow-me behaviour (paper 000, III-B).

scan -> points in the map frame -> drop the points the map explains (small
values of the occupancy grid's distance map) -> cluster the rest (scikit-learn
DBSCAN) -> keep person-sized clusters -> the closest one is the person to
follow, or None when nobody is there.

A person seen by a laser at knee height is two legs 10-15 cm wide, up to about
40 cm apart, or one leg when the other hides behind it; a cluster is person
sized when its width (largest distance between two of its points) lies between
``min_width`` and ``max_width`` and, taken in beam order, it breaks into one to
three segments, the widest of them leg-wide (``min_leg`` .. ``max_leg``).  Like the paper's detector, this is fooled by
unmapped things of a person's size (a plant, a bin); chair and table legs are
too thin and crates too wide.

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
           "scan_to_points"]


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
        min_width: narrowest person-sized cluster (one leg).
        max_width: widest person-sized cluster (two legs apart).
        leg_gap: a jump this long between consecutive returns starts a new segment.
        min_leg: the widest segment must be at least this wide (chair legs are thinner).
        max_leg: widest segment two legs make side by side (box sides are wider).
        max_segments: most segments of one person (two legs, one split by a dropout).
        max_grazing_cos: a segment whose chord is closer than this (cosine) to the
            beam direction is a flat surface seen edge-on, not a leg.
        min_bulge: the widest segment's largest distance from its chord, as a share
            of the chord: legs are round (about 0.3-0.5), flat box sides are not.
        bulge_points: the bulge is judged only on segments of at least this many points.
        max_distance: farthest person to follow from the robot.
    """

    explained: float = 0.15
    eps: float = 0.3
    min_samples: int = 3
    min_width: float = 0.08
    max_width: float = 0.75
    leg_gap: float = 0.08
    min_leg: float = 0.05
    max_leg: float = 0.35
    max_segments: int = 3
    max_grazing_cos: float = 0.7
    min_bulge: float = 0.14
    bulge_points: int = 7
    max_distance: float = 8.0

    def __post_init__(self) -> None:
        if not (self.explained >= 0 and self.eps > 0 and self.min_samples >= 1):
            raise PerceptionError(
                f"person detector needs explained >= 0, eps > 0, min_samples >= 1; got "
                f"{self.explained}, {self.eps}, {self.min_samples}")
        if not (0 <= self.min_width < self.max_width):
            raise PerceptionError(f"person width range is empty: {self.min_width}..{self.max_width}")


@dataclass(frozen=True, slots=True)
class Person:
    """A person-sized cluster of unexplained laser returns (map frame)."""

    x: float
    y: float
    distance: float
    width: float
    points: int


class PersonDetector:
    """Find the person to follow in laser scans against a fixed map."""

    def __init__(self, distance_map: DistanceMap, config: PersonConfig = PersonConfig(),
                 mount: LaserMount = LaserMount()):
        self.distance_map = distance_map
        self.config = config
        self.mount = mount

    def unexplained(self, scan: LaserScan, pose: Pose2D) -> np.ndarray:
        """Map-frame points of the scan that the map does not explain."""
        pts = scan_to_points(scan, pose, self.mount)
        if len(pts) == 0:
            return pts
        return pts[self.distance_map.at(pts) > self.config.explained]

    def candidates(self, scan: LaserScan, pose: Pose2D) -> list[Person]:
        """Every person-sized cluster, closest first."""
        cfg = self.config
        pts = self.unexplained(scan, pose)
        if len(pts) < cfg.min_samples:
            return []
        with sklearn.config_context(assume_finite=True, skip_parameter_validation=True):
            # kd_tree: single-threaded; the brute-force path starts OpenMP threads,
            # which stall for milliseconds on a busy CPU
            labels = DBSCAN(eps=cfg.eps, min_samples=cfg.min_samples, algorithm="kd_tree").fit_predict(pts)
        c_, s_ = math.cos(pose.theta), math.sin(pose.theta)
        sensor = np.array([pose.x + c_ * self.mount.x - s_ * self.mount.y,
                           pose.y + s_ * self.mount.x + c_ * self.mount.y])
        out: list[Person] = []
        for lab in range(labels.max() + 1):
            c = pts[labels == lab]
            if len(c) < cfg.min_samples:
                continue
            diff = c[:, None, :] - c[None, :, :]
            width = float(np.sqrt((diff * diff).sum(axis=2).max()))
            if not (cfg.min_width <= width <= cfg.max_width) or not self._legs(c, sensor):
                continue
            cx, cy = (float(v) for v in c.mean(axis=0))
            dist = math.hypot(cx - pose.x, cy - pose.y)
            if dist <= cfg.max_distance:
                out.append(Person(cx, cy, dist, width, len(c)))
        out.sort(key=lambda p: p.distance)
        return out

    def _legs(self, cluster: np.ndarray, sensor: np.ndarray) -> bool:
        """True when the cluster (in beam order) looks like one or two legs.

        It must split into at most ``max_segments`` segments, none of them a
        flat surface seen edge-on (a leg is round, so the chord of what the
        laser sees of it faces the sensor, while the side of a box seen at a
        grazing angle runs along the beams), the widest of them leg-wide and
        bulging from its chord as a round leg does.
        """
        cfg = self.config
        step = np.sqrt((np.diff(cluster, axis=0) ** 2).sum(axis=1))
        cuts = np.nonzero(step > cfg.leg_gap)[0] + 1
        segments = [s for s in np.split(cluster, cuts) if len(s) >= 2]
        if not 1 <= len(segments) <= cfg.max_segments:
            return False
        widths = []
        for seg in segments:
            chord = seg[-1] - seg[0]
            w = float(np.sqrt((chord ** 2).sum()))
            widths.append(w)
            if len(seg) >= 3 and w >= 2 * cfg.min_leg:
                ray = seg.mean(axis=0) - sensor
                cos = abs(float(chord @ ray)) / (w * float(np.sqrt((ray ** 2).sum())) + 1e-12)
                if cos > cfg.max_grazing_cos:
                    return False
        # a partly hidden leg may be a sliver, but the widest segment must be a whole,
        # round leg (or two side by side): it bulges from its chord, a flat piece does not
        k = int(np.argmax(widths))
        seg, w = segments[k], widths[k]
        if not cfg.min_leg <= w <= cfg.max_leg:
            return False
        chord = seg[-1] - seg[0]
        normal = np.array([-chord[1], chord[0]]) / w
        bulge = float(np.abs((seg - seg[0]) @ normal).max())
        # with few points, noise hides the curvature: only judge well-sampled segments
        return len(seg) < cfg.bulge_points or bulge >= cfg.min_bulge * w

    def detect(self, scan: LaserScan, pose: Pose2D) -> Person | None:
        """The closest person-sized cluster, or None when nobody is there."""
        found = self.candidates(scan, pose)
        return found[0] if found else None
