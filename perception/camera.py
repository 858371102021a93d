"""The RGB-D camera: pinhole model, depth images and the frames it lives in.

Conventions (REP-103 / REP-105):

* camera *optical* frame: z forward, x right, y down (pixels ``u`` right, ``v`` down);
* robot *base* frame: x forward, y left, z up, origin on the floor below the robot;
* *map* frame: x, y on the floor, z up; the robot pose is ``(x, y, theta)``.

The camera is mounted on the base at ``(x, y, z)`` with a ``pitch`` (positive
tilts the camera *down*, REP-103's rotation about y) and a ``yaw``.

Depth images are either 16-bit PNGs in millimetres, where 0 means "no reading"
(the ROS ``16UC1`` convention), or float images / ``.npy`` arrays in metres, where
0, NaN and infinities mean "no reading".  In memory depth is always float32 metres
with NaN where there is no reading.

Examples:
    >>> cam = CameraIntrinsics()
    >>> cam.width, cam.height, cam.fx, cam.cx
    (640, 480, 525.0, 319.5)
    >>> [round(c, 3) for c in cam.project((0.0, 0.0, 2.0))]
    [319.5, 239.5]
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from kb.errors import SemmapError

__all__ = [
    "PerceptionError",
    "CameraIntrinsics",
    "CameraMount",
    "Pose2D",
    "KINECT_V1",
    "parse_pose",
    "load_rgb",
    "load_depth",
    "save_depth_png",
    "depth_to_points",
    "optical_to_base",
    "base_to_map",
    "optical_to_map_matrix",
    "transform_points",
]


class PerceptionError(SemmapError):
    """Perception could not use its input (a file, a frame, a scan or a setting)."""


@dataclass(frozen=True, slots=True)
class CameraIntrinsics:
    """A pinhole camera without distortion (a registered Kinect v1 by default).

    Attributes:
        width: image width in pixels.
        height: image height in pixels.
        fx: focal length along u, in pixels.
        fy: focal length along v, in pixels.
        cx: principal point u (pixel centres are integers).
        cy: principal point v.
    """

    width: int = 640
    height: int = 480
    fx: float = 525.0
    fy: float = 525.0
    cx: float = 319.5
    cy: float = 239.5

    def __post_init__(self) -> None:
        if self.width <= 0 or self.height <= 0:
            raise PerceptionError(f"camera size must be positive, got {self.width}x{self.height}")
        if not (self.fx > 0 and self.fy > 0):
            raise PerceptionError(f"focal lengths must be > 0, got fx={self.fx}, fy={self.fy}")

    def scaled(self, width: int, height: int) -> "CameraIntrinsics":
        """The same camera at another resolution (e.g. a 320x240 stream).

        Raises:
            PerceptionError: the aspect ratio differs, so the size is not a scaling.
        """
        if width * self.height != height * self.width:
            raise PerceptionError(
                f"image is {width}x{height}, not a scaling of the camera's {self.width}x{self.height}")
        s = width / self.width
        return CameraIntrinsics(width, height, self.fx * s, self.fy * s,
                                (self.cx + 0.5) * s - 0.5, (self.cy + 0.5) * s - 0.5)

    def project(self, point: tuple[float, float, float]) -> tuple[float, float]:
        """Pixel ``(u, v)`` of a point in the optical frame (z > 0)."""
        x, y, z = point
        if z <= 0:
            raise PerceptionError(f"point {point} is behind the camera (z must be > 0)")
        return (self.fx * x / z + self.cx, self.fy * y / z + self.cy)

    def ray(self, u: float, v: float) -> np.ndarray:
        """Direction (z = 1) of the ray through pixel ``(u, v)`` in the optical frame."""
        return np.array([(u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0])

    def backproject(self, u: float, v: float, z: float) -> np.ndarray:
        """The optical-frame point at depth ``z`` (metres) seen at pixel ``(u, v)``."""
        return self.ray(u, v) * z


KINECT_V1 = CameraIntrinsics()
"""Kinect v1 defaults: 640x480, fx = fy = 525, cx = 319.5, cy = 239.5."""


@dataclass(frozen=True, slots=True)
class Pose2D:
    """A pose on the floor of the map frame (metres, radians, CCW from x)."""

    x: float
    y: float
    theta: float

    def __post_init__(self) -> None:
        for name in ("x", "y", "theta"):
            if not math.isfinite(getattr(self, name)):
                raise PerceptionError(f"pose {name} must be a finite number, got {getattr(self, name)}")

    def matrix(self) -> np.ndarray:
        """The 4x4 homogeneous transform base -> map."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        m = np.eye(4)
        m[:2, :2] = [[c, -s], [s, c]]
        m[0, 3], m[1, 3] = self.x, self.y
        return m


def parse_pose(text: str) -> Pose2D:
    """``"X,Y,THETA"`` (metres, metres, radians) as a :class:`Pose2D`.

    Examples:
        >>> parse_pose("1.5,-2,0.25")
        Pose2D(x=1.5, y=-2.0, theta=0.25)
    """
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != 3:
        raise PerceptionError(f"pose must be X,Y,THETA (three numbers), got {text!r}")
    try:
        x, y, t = (float(p) for p in parts)
    except ValueError:
        raise PerceptionError(f"pose must be X,Y,THETA (three numbers), got {text!r}") from None
    return Pose2D(x, y, t)


# optical (z fwd, x right, y down) -> camera body (x fwd, y left, z up)
_OPTICAL_TO_BODY = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True, slots=True)
class CameraMount:
    """Where the camera sits on the robot base.

    Attributes:
        x: forward offset from the base origin (m).
        y: left offset (m).
        z: height of the optical centre above the floor (m).
        pitch: tilt, radians; positive looks down (REP-103 rotation about y).
        yaw: pan, radians; positive looks left.
    """

    x: float = 0.0
    y: float = 0.0
    z: float = 1.0
    pitch: float = 0.0
    yaw: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x", "y", "z", "pitch", "yaw"):
            if not math.isfinite(getattr(self, name)):
                raise PerceptionError(f"camera mount {name} must be finite, got {getattr(self, name)}")
        if abs(self.pitch) >= math.pi / 2:
            raise PerceptionError(f"camera tilt must be within +-90 degrees, got {self.pitch} rad")

    def rotation(self) -> np.ndarray:
        """3x3 rotation optical -> base."""
        cp, sp = math.cos(self.pitch), math.sin(self.pitch)
        cy, sy = math.cos(self.yaw), math.sin(self.yaw)
        r_pitch = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
        r_yaw = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
        return r_yaw @ r_pitch @ _OPTICAL_TO_BODY

    def matrix(self) -> np.ndarray:
        """The 4x4 homogeneous transform optical -> base."""
        m = np.eye(4)
        m[:3, :3] = self.rotation()
        m[:3, 3] = (self.x, self.y, self.z)
        return m

    def up_in_optical(self) -> np.ndarray:
        """The base's up axis (gravity reversed) expressed in the optical frame."""
        return self.rotation().T @ np.array([0.0, 0.0, 1.0])


def optical_to_map_matrix(mount: CameraMount, pose: Pose2D) -> np.ndarray:
    """The 4x4 transform optical -> map for a camera on a robot at ``pose``."""
    return pose.matrix() @ mount.matrix()


def transform_points(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a 4x4 transform to points of shape ``(..., 3)``."""
    pts = np.asarray(points, dtype=np.float64)
    return pts @ matrix[:3, :3].T + matrix[:3, 3]


def optical_to_base(points: np.ndarray, mount: CameraMount) -> np.ndarray:
    """Points ``(..., 3)`` from the optical frame to the robot base frame."""
    return transform_points(mount.matrix(), points)


def base_to_map(points: np.ndarray, pose: Pose2D) -> np.ndarray:
    """Points ``(..., 3)`` from the robot base frame to the map frame."""
    return transform_points(pose.matrix(), points)


def depth_to_points(depth: np.ndarray, camera: CameraIntrinsics = KINECT_V1) -> np.ndarray:
    """Back-project a depth image (metres, NaN = none) to an ``(H, W, 3)`` optical point image."""
    depth = np.asarray(depth, dtype=np.float32)
    if depth.shape != (camera.height, camera.width):
        raise PerceptionError(
            f"depth image is {depth.shape[1]}x{depth.shape[0]}, camera is {camera.width}x{camera.height}")
    u = (np.arange(camera.width, dtype=np.float32) - camera.cx) / camera.fx
    v = (np.arange(camera.height, dtype=np.float32) - camera.cy) / camera.fy
    pts = np.empty(depth.shape + (3,), dtype=np.float32)
    pts[..., 0] = u[None, :] * depth
    pts[..., 1] = v[:, None] * depth
    pts[..., 2] = depth
    return pts


def load_rgb(path: str | Path) -> np.ndarray:
    """Read a colour image as BGR uint8 (OpenCV's order).

    Raises:
        PerceptionError: the file is missing or not a colour image.
    """
    p = Path(path)
    if not p.is_file():
        raise PerceptionError(f"{p}: no such image file")
    img = cv2.imread(str(p), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise PerceptionError(f"{p}: not an image OpenCV can read")
    if img.ndim == 2:
        raise PerceptionError(f"{p}: a grey image, expected colour (RGB)")
    if img.dtype != np.uint8:
        raise PerceptionError(f"{p}: expected 8-bit colour, got {img.dtype}")
    if img.shape[2] == 4:
        img = cv2.cvtColor(img, cv2.COLOR_BGRA2BGR)
    return img


def load_depth(path: str | Path) -> np.ndarray:
    """Read a depth image as float32 metres with NaN where there is no reading.

    16-bit integer images (PNG) are millimetres with 0 = no reading; float
    images (TIFF, EXR, ``.npy``) are metres with 0, NaN or inf = no reading.

    Raises:
        PerceptionError: missing file, or not a one-channel depth image.
    """
    p = Path(path)
    if not p.is_file():
        raise PerceptionError(f"{p}: no such depth file")
    if p.suffix.lower() == ".npy":
        try:
            raw = np.load(p, allow_pickle=False)
        except (ValueError, OSError) as exc:
            raise PerceptionError(f"{p}: not a numpy array file ({exc})") from None
    else:
        raw = cv2.imread(str(p), cv2.IMREAD_UNCHANGED)
        if raw is None:
            raise PerceptionError(f"{p}: not an image OpenCV can read")
    if raw.ndim != 2:
        raise PerceptionError(f"{p}: depth must have one channel, got shape {raw.shape}")
    if raw.dtype == np.uint16 or (p.suffix.lower() == ".npy" and np.issubdtype(raw.dtype, np.integer)):
        depth = raw.astype(np.float32) / 1000.0
        depth[raw == 0] = np.nan
    elif np.issubdtype(raw.dtype, np.floating):
        depth = raw.astype(np.float32)
        depth[~np.isfinite(depth) | (depth <= 0)] = np.nan
    else:
        raise PerceptionError(
            f"{p}: depth must be 16-bit millimetres or float metres, got {raw.dtype}")
    return depth


def save_depth_png(path: str | Path, depth: np.ndarray) -> None:
    """Write float metres (NaN = none) as a 16-bit PNG in millimetres (0 = none)."""
    d = np.asarray(depth, dtype=np.float64)
    mm = np.where(np.isfinite(d) & (d > 0), np.round(d * 1000.0), 0.0)
    mm = np.clip(mm, 0, 65535).astype(np.uint16)
    if not cv2.imwrite(str(path), mm):
        raise PerceptionError(f"{path}: could not write the depth image")
