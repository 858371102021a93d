"""Grow the tagged object's surface in the point cloud from the laser dot.

The paper (000, III-B) segments the tagged object "by using the laser dot as
the seed point of the expansion and the size information contained in the
knowledge base, which provides a stopping criteria".  Here:

1. a plane is fitted (PCA) to the points within ``seed_radius`` of the dot;
2. a pixel joins when its point lies on that plane (depth continuity, within
   ``max(plane_tol, 3 sigma)`` of the Kinect's depth noise at that range), its
   local normal agrees with the plane's (normal continuity, ``max_angle``), and
   it stays inside the object's size around the dot (the stopping criterion:
   at most the class's larger horizontal side sideways, its height up and down);
3. the region is the connected component of those pixels that holds the dot;
4. the plane is refitted to the whole region (PCA/SVD) and step 2-3 repeated once.

Only a window around the dot, as large as the object can appear, is looked at.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from perception.camera import CameraIntrinsics, KINECT_V1, PerceptionError

__all__ = ["SegmentConfig", "Segment", "segment_surface", "fit_plane", "DEFAULT_SIZE"]

DEFAULT_SIZE = (1.0, 1.0, 2.0)
"""Bound used when the KB gives no size for the class (width, depth, height, m)."""


@dataclass(frozen=True, slots=True)
class SegmentConfig:
    """Settings of the region growing.

    Attributes:
        seed_radius: radius (m) of the patch around the dot the first plane is fitted to.
        plane_tol: least distance (m) from the plane a point may have and still join.
        noise_k: points within this many depth-noise sigmas of the plane join too.
        max_angle: largest angle (degrees) between a local normal and the plane's.
        normal_step: pixel step of the finite differences giving local normals.
        max_window: largest half size (px) of the window looked at.
        stride: look at every ``stride``-th pixel of the window in each direction
            (the plane needs thousands of points, not all of them).
    """

    seed_radius: float = 0.05
    plane_tol: float = 0.012
    noise_k: float = 3.0
    max_angle: float = 35.0
    normal_step: int = 2
    max_window: int = 240
    stride: int = 2

    def __post_init__(self) -> None:
        if not (self.seed_radius > 0 and self.plane_tol > 0 and 0 < self.max_angle < 90):
            raise PerceptionError(
                f"segmentation needs seed_radius > 0, plane_tol > 0, 0 < max_angle < 90; got "
                f"{self.seed_radius}, {self.plane_tol}, {self.max_angle}")


@dataclass(frozen=True)
class Segment:
    """The grown surface, in the camera optical frame.

    Attributes:
        points: ``(N, 3)`` points of the region.
        normal: unit plane normal, pointing towards the camera.
        centroid: mean of the points.
        seed: the dot's 3D point.
        extent: (along the surface horizontally, vertically) size of the region (m).
        rms: RMS distance of the points from the plane (m), a flatness measure.
        mask: bool image of the region (camera size; every ``stride``-th pixel).
    """

    points: np.ndarray = field(repr=False, compare=False)
    normal: tuple[float, float, float]
    centroid: tuple[float, float, float]
    seed: tuple[float, float, float]
    extent: tuple[float, float]
    rms: float
    mask: np.ndarray = field(repr=False, compare=False)


def fit_plane(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Least-squares plane of ``(N, 3)`` points by PCA: (unit normal, centroid, RMS residual)."""
    pts = np.asarray(points, dtype=np.float64)
    if pts.shape[0] < 3:
        raise PerceptionError(f"a plane needs at least 3 points, got {pts.shape[0]}")
    c = pts.mean(axis=0)
    cov = np.cov((pts - c).T)
    w, v = np.linalg.eigh(cov)
    return v[:, 0], c, float(math.sqrt(max(w[0], 0.0)))


def _local_normals(pts: np.ndarray, step: int) -> np.ndarray:
    """Normals from central differences of a smoothed point image (NaN where unknown)."""
    n = np.full(pts.shape, np.nan, dtype=np.float32)
    s = step
    du = pts[s:-s, 2 * s:] - pts[s:-s, :-2 * s]
    dv = pts[2 * s:, s:-s] - pts[:-2 * s, s:-s]
    c = np.cross(du, dv)
    norm = np.linalg.norm(c, axis=2, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        n[s:-s, s:-s] = c / norm
    return n


def segment_surface(depth: np.ndarray, dot_uv: tuple[float, float],
                    camera: CameraIntrinsics = KINECT_V1,
                    size: tuple[float, float, float] | None = None,
                    up: tuple[float, float, float] = (0.0, -1.0, 0.0),
                    config: SegmentConfig = SegmentConfig()) -> Segment:
    """Grow the surface under the dot at ``dot_uv``, bounded by the object's ``size``.

    Args:
        depth: HxW float32 metres, NaN = no reading.
        dot_uv: the dot's pixel (sub-pixel).
        camera: intrinsics.
        size: (width, depth, height) of the object's class in metres, or None
            for :data:`DEFAULT_SIZE`.
        up: the world's up direction in the optical frame (``CameraMount.up_in_optical()``).
        config: thresholds.

    Raises:
        PerceptionError: no depth around the dot, or the dot is outside the image.
    """
    h_img, w_img = depth.shape
    if depth.shape != (camera.height, camera.width):
        raise PerceptionError(f"depth is {w_img}x{h_img}, camera is {camera.width}x{camera.height}")
    u, v = dot_uv
    if not (0 <= u < w_img and 0 <= v < h_img):
        raise PerceptionError(f"dot pixel ({u:.1f}, {v:.1f}) is outside the {w_img}x{h_img} image")
    w, d, h = size if size is not None else DEFAULT_SIZE
    if not all(x > 0 for x in (w, d, h)):
        raise PerceptionError(f"object size must be positive, got {size}")
    ui, vi = int(round(u)), int(round(v))
    # depth at the dot: median of a small patch (the dot's own pixel may be a hole)
    z0 = _median_depth(depth, ui, vi, 6)
    if z0 is None:
        raise PerceptionError(f"no depth reading around the dot at pixel ({u:.0f}, {v:.0f})")
    side = max(w, d)
    half_u = min(config.max_window, int(math.ceil(camera.fx * side / z0)) + 8)
    half_v = min(config.max_window, int(math.ceil(camera.fy * h / z0)) + 8)
    st = max(1, int(config.stride))
    # the window starts on the dot's own row and column modulo the stride
    x0 = ui - st * min(half_u // st, ui // st)
    y0 = vi - st * min(half_v // st, vi // st)
    x1, y1 = min(w_img, ui + half_u + 1), min(h_img, vi + half_v + 1)
    win = depth[y0:y1:st, x0:x1:st]
    uu = ((np.arange(x0, x1, st, dtype=np.float32) - camera.cx) / camera.fx)[None, :]
    vv = ((np.arange(y0, y1, st, dtype=np.float32) - camera.cy) / camera.fy)[:, None]
    pts = np.stack(np.broadcast_arrays(uu * win, vv * win, win), axis=-1)
    valid = np.isfinite(win)
    # smoothed points for local normals (holes filled by normalised box filtering)
    k = 2 * config.normal_step + 1
    zf = np.where(valid, win, 0).astype(np.float32)
    wsum = cv2.boxFilter(valid.astype(np.float32), -1, (k, k), normalize=False)
    zs = cv2.boxFilter(zf, -1, (k, k), normalize=False) / np.maximum(wsum, 1e-6)
    zs[wsum < k] = np.nan
    spts = np.stack(np.broadcast_arrays(uu * zs, vv * zs, zs), axis=-1)
    normals = _local_normals(spts, config.normal_step)
    seed = camera.backproject(u, v, z0)
    up_v = np.asarray(up, dtype=np.float64)
    up_v /= np.linalg.norm(up_v)
    # 1. the plane of the patch around the dot
    r_px = max(2, int(math.ceil(camera.fx * config.seed_radius / z0 / st)))
    sr, sc = (vi - y0) // st, (ui - x0) // st
    hh, ww = win.shape
    sy0, sy1 = max(0, sr - r_px), min(hh, sr + r_px + 1)
    sx0, sx1 = max(0, sc - r_px), min(ww, sc + r_px + 1)
    patch = pts[sy0:sy1, sx0:sx1][valid[sy0:sy1, sx0:sx1]]
    if len(patch) < 6:
        raise PerceptionError(f"too little depth around the dot at pixel ({u:.0f}, {v:.0f}) to find its surface")
    # the patch may overlap an edge of the surface: keep what is near the dot's depth,
    # then trim the points far from the fitted plane twice
    patch = patch[np.abs(patch[:, 2] - z0) < 0.06 + 2.0 * config.seed_radius]
    tol0 = max(config.plane_tol, config.noise_k * 1.5e-3 * z0 * z0)
    for _ in range(3):
        if len(patch) < 6:
            raise PerceptionError(f"too little depth around the dot at pixel ({u:.0f}, {v:.0f}) to find its surface")
        normal, centre, _ = fit_plane(patch)
        patch = patch[np.abs((patch - centre) @ normal) < tol0]
    seed_rc = (min(sr, hh - 1), min(sc, ww - 1))
    cos_max = math.cos(math.radians(config.max_angle))
    region = None
    for _ in range(2):
        if normal @ seed > 0:
            normal = -normal
        # in-plane axes: horizontal along the surface, and vertical
        t_axis = np.cross(up_v, normal)
        if np.linalg.norm(t_axis) < 1e-3:        # a horizontal surface: any axis
            t_axis = np.cross(normal, (1.0, 0.0, 0.0))
        t_axis /= np.linalg.norm(t_axis)
        b_axis = np.cross(normal, t_axis)
        rel = pts - centre
        dist = np.abs(rel @ normal)
        z = np.where(valid, win, z0)
        tol = np.maximum(config.plane_tol, config.noise_k * 1.5e-3 * z * z)
        rel_seed = pts - seed
        ok = valid & (dist < tol)
        ok &= np.abs(rel_seed @ t_axis) <= side
        ok &= np.abs(rel_seed @ b_axis) <= h
        with np.errstate(invalid="ignore"):
            ok &= np.abs(normals @ normal) >= cos_max
        n_lab, labels = cv2.connectedComponents(ok.astype(np.uint8), connectivity=4)
        lab = labels[seed_rc]
        if lab == 0:
            # the dot's own pixel failed (a hole): take the commonest label near it
            near = labels[sy0:sy1, sx0:sx1]
            near = near[near > 0]
            if near.size == 0:
                break
            lab = int(np.bincount(near).argmax())
        region = labels == lab
        rpts = pts[region]
        if len(rpts) < 6:
            region = None
            break
        normal, centre, rms = fit_plane(rpts)
    if region is None:
        raise PerceptionError(f"could not grow a surface from the dot at pixel ({u:.0f}, {v:.0f})")
    if normal @ seed > 0:
        normal = -normal
    rpts = pts[region].astype(np.float64)
    t_axis = np.cross(up_v, normal)
    if np.linalg.norm(t_axis) < 1e-3:
        t_axis = np.cross(normal, (1.0, 0.0, 0.0))
    t_axis /= np.linalg.norm(t_axis)
    b_axis = np.cross(normal, t_axis)
    along, vert = rpts @ t_axis, rpts @ b_axis
    full = np.zeros(depth.shape, dtype=bool)
    full[y0:y1:st, x0:x1:st] = region
    return Segment(points=rpts, normal=tuple(float(c) for c in normal),
                   centroid=tuple(float(c) for c in rpts.mean(axis=0)),
                   seed=tuple(float(c) for c in seed),
                   extent=(float(np.ptp(along)), float(np.ptp(vert))), rms=rms, mask=full)


def _median_depth(depth: np.ndarray, u: int, v: int, r: int) -> float | None:
    patch = depth[max(0, v - r):v + r + 1, max(0, u - r):u + r + 1]
    vals = patch[np.isfinite(patch)]
    return float(np.median(vals)) if vals.size >= 3 else None
