"""The laser-dot detector of paper 000 (section III-B).

A user tags an object by pointing a green laser at it.  In the RGB frame the
dot's core saturates the sensor: it is very bright and only slightly green,
inside a saturated green halo.  The detector keeps the pixels where

1. the colour is the dot's: ``h_min < H < h_max``, ``S < s_max``, ``V > v_min``
   on OpenCV's HSV scale (defaults 40 < H < 70, S < 120, V > 230);
2. the frame differs from the background model, built from frames taken
   before the dot appeared (a sunlit window, a lamp, an exit sign, a glare
   spot or a pale green screen are there in those frames too);
3. the depth is plausible: the 3D point is at most ``max_height`` (2.00 m) above
   the floor and at most ``max_range`` (3.00 m) from the camera;

groups them into connected components, and returns the best one (or none,
with the reason).

**A deliberate departure from the paper's thresholds.** With a background model, step 1
uses a wider band (``laser_hue`` 0-95, ``S < laser_s_max`` = 175, ``V > v_min``) and keeps a
pixel outside the paper's band only when it gained green light over the background
(:meth:`BackgroundModel.gained_green`): a dot's clipped white core has H = 0, and a
surface's colour shifts the dot's hue and saturation. Without a background model the
paper's band alone is used. Measured by ``bench/perception.py`` (16 scenes, 512 frames,
300 with the dot; the same frames both ways): precision 1.0000 and recall 0.9967 as
implemented, against precision 1.0000 and recall 0.8200 with the band shrunk to the
paper's thresholds (``DotConfig(laser_hue=(41, 69), laser_s_max=120)``, the benchmark's
baseline): the wider band finds 53 more dots of 300 and adds no false positive, because
the background and green-gain tests reject what the band lets in.  Only the pixels that pass the colour test are looked at
after the first step, so a frame costs about one ``cvtColor`` + ``inRange``.

Examples:
    >>> import numpy as np
    >>> frame = np.full((480, 640, 3), 90, np.uint8)
    >>> depth = np.full((480, 640), 2.0, np.float32)
    >>> DotDetector().detect(frame, depth).reason is DotReason.NO_COLOUR
    True
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Iterable

import cv2
import numpy as np

from perception.camera import CameraIntrinsics, CameraMount, KINECT_V1, PerceptionError

__all__ = ["DotConfig", "DotReason", "Dot", "DotResult", "BackgroundModel", "DotDetector"]


@dataclass(frozen=True, slots=True)
class DotConfig:
    """Thresholds of the dot detector.

    Attributes:
        h_min, h_max: hue bounds, exclusive, OpenCV scale 0-180.
        s_max: saturation upper bound, exclusive (0-255).
        v_min: value lower bound, exclusive (0-255).
        max_height: drop points higher than this above the floor (m).
        max_range: drop points farther than this from the camera (m).
        min_area, max_area: accepted component sizes in pixels.
        background_diff: a pixel is foreground when one of its channels differs
            from the background mean by more than this (grey levels) ...
        background_sigmas: ... and by more than this many of its standard deviations.
        background_margin: pixels this close (px) to one that looked like the dot
            in a background frame are background (glare moves with noise).
        depth_window: half size (px) of the window whose median depth is the dot's.
        laser_hue, laser_s_max: with a background model, a bright pixel (V > v_min)
            in this wider hue band (from 0: a clipped white core has H = 0) and
            below this saturation is also the dot's when the light it gained
            over the background is green ...
        laser_gain: ... by at least this much in the green channel, and no less
            than in blue or red: the laser adds green light whatever the surface's
            colour, while the surface's colour shifts the plain HSV test.
    """

    h_min: int = 40
    h_max: int = 70
    s_max: int = 120
    v_min: int = 230
    max_height: float = 2.0
    max_range: float = 3.0
    min_area: int = 2
    max_area: int = 600
    background_diff: float = 25.0
    background_sigmas: float = 4.0
    background_margin: int = 3
    depth_window: int = 4
    laser_hue: tuple[int, int] = (0, 95)
    laser_s_max: int = 175
    laser_gain: float = 40.0

    def __post_init__(self) -> None:
        if not (0 <= self.h_min < self.h_max <= 180):
            raise PerceptionError(f"dot hue bounds must satisfy 0 <= h_min < h_max <= 180, got {self.h_min}, {self.h_max}")
        if not (0 < self.s_max <= 256 and -1 <= self.v_min < 255):
            raise PerceptionError(f"dot S/V bounds out of 0-255: s_max={self.s_max}, v_min={self.v_min}")
        if not (self.max_height > 0 and self.max_range > 0):
            raise PerceptionError(f"dot depth limits must be > 0, got height {self.max_height}, range {self.max_range}")
        if not (1 <= self.min_area <= self.max_area):
            raise PerceptionError(f"dot area bounds must satisfy 1 <= min_area <= max_area, got {self.min_area}, {self.max_area}")

    def hsv_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Inclusive ``inRange`` bounds equal to the exclusive thresholds."""
        lo = np.array([self.h_min + 1, 0, self.v_min + 1], dtype=np.uint8)
        hi = np.array([self.h_max - 1, self.s_max - 1, 255], dtype=np.uint8)
        return lo, hi

    def wide_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Inclusive ``inRange`` bounds of the wider band used with a background model."""
        lo = np.array([min(self.h_min + 1, self.laser_hue[0]), 0, self.v_min + 1], dtype=np.uint8)
        hi = np.array([max(self.h_max - 1, self.laser_hue[1]), max(self.s_max - 1, self.laser_s_max), 255],
                      dtype=np.uint8)
        return lo, hi


class DotReason(enum.Enum):
    """Why the detector returned what it did."""

    FOUND = "found"
    """A dot was found."""
    NO_COLOUR = "no pixel has the dot's colour"
    """No pixel passes the HSV thresholds."""
    BACKGROUND = "every dot-coloured pixel is part of the background (window, lamp, glare)"
    """All candidates are explained by the background model."""
    SIZE = "no dot-coloured spot has the size of a dot"
    """All remaining components are too small or too large."""
    NO_DEPTH = "no depth reading at the dot"
    """The depth image has no reading around any remaining component."""
    TOO_HIGH = "the only dot-coloured spots are higher than the height limit"
    """The remaining components are above ``max_height``."""
    TOO_FAR = "the only dot-coloured spots are farther than the range limit"
    """The remaining components are beyond ``max_range``."""


@dataclass(frozen=True, slots=True)
class Dot:
    """A detected laser dot.

    Attributes:
        u, v: sub-pixel image position (centroid of the component).
        area: component size in pixels.
        depth: optical z of the dot (m).
        point_optical: (x, y, z) in the camera optical frame (m).
        point_base: (x, y, z) in the robot base frame (m).
    """

    u: float
    v: float
    area: int
    depth: float
    point_optical: tuple[float, float, float]
    point_base: tuple[float, float, float]

    @property
    def range(self) -> float:
        """Distance from the camera (m)."""
        return math.sqrt(sum(c * c for c in self.point_optical))


@dataclass(frozen=True, slots=True)
class DotResult:
    """The outcome of one detection: the dot, or None and the reason."""

    dot: Dot | None
    reason: DotReason
    candidates: int = 0

    @property
    def found(self) -> bool:
        return self.dot is not None

    def message(self) -> str:
        """One line for a user."""
        if self.dot is not None:
            d = self.dot
            return f"dot at pixel ({d.u:.1f}, {d.v:.1f}), {d.range:.2f} m away"
        return f"no laser dot: {self.reason.value}"


@dataclass(frozen=True)
class BackgroundModel:
    """What the scene looks like without the dot, from frames taken before it.

    Attributes:
        mean: per-pixel mean colour (HxWx3 float32, BGR).
        spread: per-pixel standard deviation, largest over the channels (HxW float32).
        lookalike: pixels that looked like the dot in some frame, dilated (HxW bool).
        frames: how many frames built it.
    """

    mean: np.ndarray = field(repr=False, compare=False)
    spread: np.ndarray = field(repr=False, compare=False)
    lookalike: np.ndarray = field(repr=False, compare=False)
    frames: int = 0

    @classmethod
    def build(cls, frames: Iterable[np.ndarray], config: DotConfig = DotConfig()) -> "BackgroundModel":
        """Build the model from BGR frames of the same view without the dot.

        Raises:
            PerceptionError: no frames, or frames of different sizes.
        """
        frames = [np.asarray(f) for f in frames]
        if not frames:
            raise PerceptionError("the background model needs at least one frame without the dot")
        shape = frames[0].shape
        for i, f in enumerate(frames):
            if f.shape != shape or f.ndim != 3 or f.shape[2] != 3:
                raise PerceptionError(
                    f"background frame {i + 1} is {f.shape}, expected colour frames of {shape}")
        stack = np.stack(frames).astype(np.float32)
        mean = stack.mean(axis=0)
        spread = stack.std(axis=0).max(axis=2) if len(frames) > 1 else np.zeros(shape[:2], np.float32)
        lo, hi = config.wide_bounds()
        look = np.zeros(shape[:2], np.uint8)
        for f in frames:
            look |= cv2.inRange(cv2.cvtColor(f, cv2.COLOR_BGR2HSV), lo, hi)
        k = 2 * config.background_margin + 1
        look = cv2.dilate(look, np.ones((k, k), np.uint8)) > 0
        return cls(mean=mean, spread=spread.astype(np.float32), lookalike=look, frames=len(frames))

    def foreground(self, bgr: np.ndarray, rows: np.ndarray, cols: np.ndarray,
                   config: DotConfig = DotConfig()) -> np.ndarray:
        """Which of the pixels ``(rows, cols)`` of ``bgr`` differ from the background.

        (Pixels in :attr:`lookalike` are background too; the detector drops them first.)
        """
        diff = np.abs(bgr[rows, cols].astype(np.float32) - self.mean[rows, cols]).max(axis=1)
        thr = np.maximum(config.background_diff, config.background_sigmas * self.spread[rows, cols])
        return diff > thr

    def gained_green(self, bgr: np.ndarray, rows: np.ndarray, cols: np.ndarray,
                     config: DotConfig = DotConfig()) -> np.ndarray:
        """Which of the pixels gained green light over the background (laser light)."""
        add = bgr[rows, cols].astype(np.float32) - self.mean[rows, cols]
        g = add[:, 1]
        return (g >= config.laser_gain) & (g >= add[:, 0]) & (g >= add[:, 2])


class DotDetector:
    """Find the laser dot in RGB-D frames.

    Args:
        camera: intrinsics of the (registered) RGB-D camera.
        mount: where the camera sits on the robot (for the height test).
        config: thresholds.
        background: the scene without the dot; without it, windows and lamps
            that look like the dot are only rejected by the depth test.
    """

    def __init__(self, camera: CameraIntrinsics = KINECT_V1, mount: CameraMount = CameraMount(),
                 config: DotConfig = DotConfig(), background: BackgroundModel | None = None):
        self.camera = camera
        self.mount = mount
        self.config = config
        self.background = background
        self._lo, self._hi = config.hsv_bounds()
        self._wlo, self._whi = config.wide_bounds()
        self._rot = mount.rotation()
        self._t = np.array([mount.x, mount.y, mount.z])

    def candidates_mask(self, bgr: np.ndarray) -> np.ndarray:
        """The paper's colour test alone (uint8 mask, 255 = dot-coloured)."""
        return cv2.inRange(cv2.cvtColor(bgr, cv2.COLOR_BGR2HSV), self._lo, self._hi)

    def detect(self, bgr: np.ndarray, depth: np.ndarray) -> DotResult:
        """The best dot in one frame, or none with the reason.

        Args:
            bgr: HxWx3 uint8 colour frame (OpenCV's BGR order).
            depth: HxW float32 depth in metres registered to it, NaN = no reading.
        """
        cam, cfg = self.camera, self.config
        if bgr.shape[:2] != (cam.height, cam.width) or depth.shape != (cam.height, cam.width):
            raise PerceptionError(
                f"frame is {bgr.shape[1]}x{bgr.shape[0]} (depth {depth.shape[1]}x{depth.shape[0]}), "
                f"camera is {cam.width}x{cam.height}")
        hsv = cv2.cvtColor(bgr, cv2.COLOR_BGR2HSV)
        bg = self.background
        mask = cv2.inRange(hsv, self._lo, self._hi) if bg is None else cv2.inRange(hsv, self._wlo, self._whi)
        pts = cv2.findNonZero(mask)
        if pts is None:
            return DotResult(None, DotReason.NO_COLOUR)
        pts = pts.reshape(-1, 2)
        cols, rows = pts[:, 0], pts[:, 1]
        if bg is not None:
            # most dot-coloured pixels are lights and windows that were there before
            # the dot: drop them first, so the finer tests see only a few pixels
            fresh = ~bg.lookalike[rows, cols]
            if not fresh.any():
                return DotResult(None, DotReason.BACKGROUND, 0)
            rows, cols = rows[fresh], cols[fresh]
            px = hsv[rows, cols]
            paper = ((px[:, 0] > cfg.h_min) & (px[:, 0] < cfg.h_max) & (px[:, 1] < cfg.s_max))
            colour = paper | bg.gained_green(bgr, rows, cols, cfg)
            if not colour.any():
                return DotResult(None, DotReason.NO_COLOUR)
            rows, cols = rows[colour], cols[colour]
            keep = bg.foreground(bgr, rows, cols, cfg)
            if not keep.any():
                return DotResult(None, DotReason.BACKGROUND, 0)
            rows, cols = rows[keep], cols[keep]
        # components among the remaining pixels, in their bounding box only
        r0, c0 = int(rows.min()), int(cols.min())
        sub = np.zeros((int(rows.max()) - r0 + 1, int(cols.max()) - c0 + 1), np.uint8)
        sub[rows - r0, cols - c0] = 1
        n, labels, stats, cent = cv2.connectedComponentsWithStats(sub, connectivity=8)
        reason = DotReason.SIZE
        best: tuple[float, Dot] | None = None
        rank = {DotReason.SIZE: 0, DotReason.NO_DEPTH: 1, DotReason.TOO_FAR: 2, DotReason.TOO_HIGH: 3}
        for k in range(1, n):
            area = int(stats[k, cv2.CC_STAT_AREA])
            if not cfg.min_area <= area <= cfg.max_area:
                continue
            u, v = float(cent[k, 0]) + c0, float(cent[k, 1]) + r0
            z = self._depth_at(depth, u, v, stats[k], r0, c0)
            if z is None:
                reason = max(reason, DotReason.NO_DEPTH, key=rank.get)
                continue
            p_opt = cam.backproject(u, v, z)
            rng_m = float(np.linalg.norm(p_opt))
            if rng_m > cfg.max_range:
                reason = max(reason, DotReason.TOO_FAR, key=rank.get)
                continue
            p_base = self._rot @ p_opt + self._t
            if p_base[2] > cfg.max_height:
                reason = max(reason, DotReason.TOO_HIGH, key=rank.get)
                continue
            score = self._score(bgr, stats[k], r0, c0, area)
            if best is None or score > best[0]:
                best = (score, Dot(u=u, v=v, area=area, depth=z,
                                   point_optical=tuple(float(c) for c in p_opt),
                                   point_base=tuple(float(c) for c in p_base)))
        if best is None:
            return DotResult(None, reason, n - 1)
        return DotResult(best[1], DotReason.FOUND, n - 1)

    def _depth_at(self, depth: np.ndarray, u: float, v: float, stat: np.ndarray,
                  r0: int, c0: int) -> float | None:
        """Median depth in a window around the component (the dot itself may lack depth)."""
        w = self.config.depth_window
        x0 = max(0, int(stat[cv2.CC_STAT_LEFT]) + c0 - w)
        y0 = max(0, int(stat[cv2.CC_STAT_TOP]) + r0 - w)
        x1 = min(depth.shape[1], int(stat[cv2.CC_STAT_LEFT] + stat[cv2.CC_STAT_WIDTH]) + c0 + w)
        y1 = min(depth.shape[0], int(stat[cv2.CC_STAT_TOP] + stat[cv2.CC_STAT_HEIGHT]) + r0 + w)
        patch = depth[y0:y1, x0:x1]
        vals = patch[np.isfinite(patch) & (patch > 0)]
        if vals.size < 3:
            return None
        return float(np.median(vals))

    def _score(self, bgr: np.ndarray, stat: np.ndarray, r0: int, c0: int, area: int) -> float:
        """Prefer spots with a green halo (a laser) over white ones (a light)."""
        x = int(stat[cv2.CC_STAT_LEFT]) + c0
        y = int(stat[cv2.CC_STAT_TOP]) + r0
        w, h = int(stat[cv2.CC_STAT_WIDTH]), int(stat[cv2.CC_STAT_HEIGHT])
        m = 3
        ring = bgr[max(0, y - m):y + h + m, max(0, x - m):x + w + m].astype(np.int16)
        green = ring[..., 1] - np.maximum(ring[..., 0], ring[..., 2])
        return float((green > 40).mean()) + 0.01 * min(area, 50)
