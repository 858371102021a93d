"""Deterministic synthetic RGB-D frames and laser scans from a scene description.

This is test and benchmark data, not part of the robot's pipeline: it lets the
dot detector, the segmentation and the person detector be measured against
exact ground truth.

A :class:`Scene` is a room of oriented boxes (walls, furniture of a known class
and size, windows, lamps, exit signs, monitors) under one point light.
:func:`render` ray-casts it once for a camera pose; :func:`make_frame` then
produces any number of frames of that view: the same image with sensor noise,
a small exposure change, bloom, missing depth (glass, out of range, grazing
angles, the projector's shadow at depth edges, random holes) and, when asked,
a green laser dot (a white-ish saturated core with a green halo from blur and
bloom).  Distractors come from the scene: a sunlit window, a white ceiling
lamp, a bright green exit sign, a pale-green monitor, specular glare on glossy
surfaces, saturated green objects.

:func:`random_scene` and :func:`random_scan_scene` draw whole scenes from a seed;
the same seed always gives the same data.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from perception.camera import (CameraIntrinsics, CameraMount, KINECT_V1, PerceptionError, Pose2D,
                               optical_to_map_matrix)
from perception.people import LaserScan

__all__ = [
    "Box",
    "Scene",
    "Render",
    "DotTruth",
    "Frame",
    "ScanScene",
    "ScanTruth",
    "render",
    "choose_dot_target",
    "make_frame",
    "random_scene",
    "random_scan_scene",
    "simulate_scan",
    "OBJECT_CLASSES",
]

# Classes the generator places, with the sizes (width, depth, height) a KB would give.
OBJECT_CLASSES: dict[str, tuple[float, float, float]] = {
    "Cabinet": (0.80, 0.45, 1.20),
    "Door": (0.90, 0.06, 2.00),
    "EmergencyDoor": (1.00, 0.06, 2.05),
    "Printer": (0.50, 0.45, 0.40),
    "Table": (1.20, 0.70, 0.74),
    "Bin": (0.32, 0.32, 0.45),
    "Whiteboard": (1.50, 0.04, 1.00),
    "Shelf": (0.90, 0.35, 1.80),
}


@dataclass(frozen=True, slots=True)
class Box:
    """An oriented box standing in the map frame.

    Attributes:
        cls: class name (``Wall``, ``Cabinet``, ``Window``, ...).
        x, y: centre of the footprint (m).
        yaw: direction of the box's front face (its local +x), radians.
        size: (width along local y, depth along local x, height) in metres.
        color: BGR albedo (0-255) or, when ``emissive``, the emitted colour.
        z: height of the bottom (m).
        glossy: shows a specular highlight of the light (glare).
        emissive: a light source (window, lamp, sign, screen): not shaded.
        has_depth: False for glass: the depth camera sees nothing there.
    """

    cls: str
    x: float
    y: float
    yaw: float
    size: tuple[float, float, float]
    color: tuple[float, float, float]
    z: float = 0.0
    glossy: bool = False
    emissive: bool = False
    has_depth: bool = True


@dataclass(frozen=True, slots=True)
class Scene:
    """A room: boxes, a floor, a ceiling and a point light."""

    boxes: tuple[Box, ...]
    ceiling: float = 2.7
    floor_color: tuple[float, float, float] = (90.0, 105.0, 120.0)
    ceiling_color: tuple[float, float, float] = (210.0, 210.0, 210.0)
    light: tuple[float, float, float] = (0.0, 0.0, 2.6)
    texture_seed: int = 0


@dataclass(frozen=True, slots=True)
class DotTruth:
    """Where the generator put the laser dot."""

    u: float
    v: float
    point_map: tuple[float, float, float]
    normal_map: tuple[float, float, float]
    box: int
    cls: str


@dataclass(frozen=True)
class Render:
    """One ray-cast view of a scene (noise free)."""

    scene: Scene
    pose: Pose2D
    mount: CameraMount
    camera: CameraIntrinsics
    color: np.ndarray = field(repr=False)     # HxWx3 float32 BGR, may exceed 255 (lights)
    depth: np.ndarray = field(repr=False)     # HxW float32 optical z, inf where nothing
    normal: np.ndarray = field(repr=False)    # HxWx3 float32 map frame
    hit: np.ndarray = field(repr=False)       # HxW int: box index, -1 floor, -2 ceiling, -3 none
    no_depth: np.ndarray = field(repr=False)  # HxW bool: glass, lights
    point: np.ndarray = field(repr=False)     # HxWx3 float32 map frame
    # what make_frame and choose_dot_target derive from the view alone, kept for the
    # next frame of the same view (the values are the same; only the work is saved)
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)


@dataclass(frozen=True)
class Frame:
    """A generated RGB-D frame and its ground truth."""

    bgr: np.ndarray = field(repr=False)
    depth: np.ndarray = field(repr=False)   # float32 metres, NaN = no reading
    dot: DotTruth | None = None


def _box_frame(b: Box) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    c, s = math.cos(b.yaw), math.sin(b.yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])  # local -> map
    half = np.array([b.size[1] / 2, b.size[0] / 2, b.size[2] / 2])
    centre = np.array([b.x, b.y, b.z + b.size[2] / 2])
    return rot, half, centre


def _cast(scene: Scene, origin: np.ndarray, dirs: np.ndarray, subsets=None):
    """Nearest hit along rays ``origin + t * dirs`` (dirs ``(N, 3)``): t, hit id, normal.

    ``subsets[i]``, when given, holds the indices of the only rays that can
    reach box ``i`` (its screen-space bounding rectangle), or None for all.
    """
    n = dirs.shape[0]
    t_best = np.full(n, np.inf, dtype=np.float64)
    hit = np.full(n, -3, dtype=np.int32)
    normal = np.zeros((n, 3), dtype=np.float64)
    dz = dirs[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        for level, ident, nz in ((0.0, -1, 1.0), (scene.ceiling, -2, -1.0)):
            t = (level - origin[2]) / dz
            ok = (t > 1e-6) & (t < t_best)
            t_best[ok], hit[ok] = t[ok], ident
            normal[ok] = (0.0, 0.0, nz)
        for i, b in enumerate(scene.boxes):
            sub = None if subsets is None else subsets[i]
            if sub is not None and len(sub) == 0:
                continue
            rot, half, centre = _box_frame(b)
            o = rot.T @ (origin - centre)
            dsub = dirs if sub is None else dirs[sub]
            d = dsub @ rot  # rows: rot.T @ dir
            t_in = np.full(len(d), -np.inf)
            t_out = np.full(len(d), np.inf)
            axis = np.zeros(len(d), dtype=np.int64)
            for a in range(3):
                t1 = (-half[a] - o[a]) / d[:, a]
                t2 = (half[a] - o[a]) / d[:, a]
                lo = np.fmin(t1, t2)
                hi = np.fmax(t1, t2)
                # a ray parallel to a slab: inside it for all t, or never
                par = d[:, a] == 0
                if par.any():
                    inside = abs(o[a]) <= half[a]
                    lo[par] = -np.inf if inside else np.inf
                    hi[par] = np.inf if inside else -np.inf
                better = lo > t_in
                axis[better] = a
                t_in = np.maximum(t_in, lo)
                t_out = np.minimum(t_out, hi)
            idx = np.arange(len(d)) if sub is None else sub
            ok = (t_in <= t_out) & (t_in > 1e-6) & (t_in < t_best[idx])
            if not ok.any():
                continue
            sel = idx[ok]
            t_best[sel], hit[sel] = t_in[ok], i
            ax = axis[ok]
            nl = np.zeros((len(sel), 3))
            nl[np.arange(len(sel)), ax] = -np.sign(d[ok, ax])
            normal[sel] = nl @ rot.T
    return t_best, hit, normal


def _screen_subsets(scene: Scene, m: np.ndarray, camera: CameraIntrinsics) -> list:
    """Per box, the pixel indices inside its projected bounding rectangle (None: all)."""
    inv = np.linalg.inv(m)
    out = []
    for b in scene.boxes:
        rot, half, centre = _box_frame(b)
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        corners = centre + (signs * half) @ rot.T
        opt = corners @ inv[:3, :3].T + inv[:3, 3]
        near = 0.05
        front = opt[opt[:, 2] >= near]
        if len(front) < 8:
            # clip the box's edges at the near plane: the part in front is what shows
            cut = []
            for i in range(8):
                for j in range(i + 1, 8):
                    if (signs[i] != signs[j]).sum() != 1:
                        continue
                    zi, zj = opt[i, 2], opt[j, 2]
                    if (zi - near) * (zj - near) < 0:
                        f = (near - zi) / (zj - zi)
                        cut.append(opt[i] + f * (opt[j] - opt[i]))
            if cut:
                front = np.vstack([front] + cut) if len(front) else np.array(cut)
            if len(front) == 0:
                out.append(np.zeros(0, dtype=np.int64))
                continue
        opt = front
        u = camera.fx * opt[:, 0] / opt[:, 2] + camera.cx
        v = camera.fy * opt[:, 1] / opt[:, 2] + camera.cy
        u0, u1 = max(0, int(math.floor(u.min())) - 1), min(camera.width - 1, int(math.ceil(u.max())) + 1)
        v0, v1 = max(0, int(math.floor(v.min())) - 1), min(camera.height - 1, int(math.ceil(v.max())) + 1)
        if u0 > u1 or v0 > v1:
            out.append(np.zeros(0, dtype=np.int64))
            continue
        vv, uu = np.mgrid[v0:v1 + 1, u0:u1 + 1]
        out.append((vv * camera.width + uu).reshape(-1))
    return out


def render(scene: Scene, pose: Pose2D, mount: CameraMount = CameraMount(),
           camera: CameraIntrinsics = KINECT_V1) -> Render:
    """Ray-cast the scene from a camera on a robot at ``pose`` (one ray per pixel centre)."""
    m = optical_to_map_matrix(mount, pose)
    rot, origin = m[:3, :3], m[:3, 3]
    u = (np.arange(camera.width) - camera.cx) / camera.fx
    v = (np.arange(camera.height) - camera.cy) / camera.fy
    d_opt = np.stack(np.broadcast_arrays(u[None, :], v[:, None], np.ones((1, 1))), axis=-1)
    d_opt = d_opt.reshape(-1, 3)
    dirs = d_opt @ rot.T
    t, hit, normal = _cast(scene, origin, dirs, _screen_subsets(scene, m, camera))
    pts = origin + dirs * t[:, None]
    # shading: ambient + Lambert from the point light, albedo with a static texture
    n_px = len(t)
    albedo = np.empty((n_px, 3))
    emissive = np.zeros(n_px, dtype=bool)
    glossy = np.zeros(n_px, dtype=bool)
    no_depth = np.zeros(n_px, dtype=bool)
    albedo[hit == -1] = scene.floor_color
    albedo[hit == -2] = scene.ceiling_color
    albedo[hit == -3] = 0.0
    for i, b in enumerate(scene.boxes):
        sel = hit == i
        albedo[sel] = b.color
        emissive[sel] = b.emissive
        glossy[sel] = b.glossy
        no_depth[sel] = not b.has_depth
    light = np.asarray(scene.light)
    to_light = light - pts
    dist_l = np.linalg.norm(to_light, axis=1) + 1e-9
    to_light /= dist_l[:, None]
    lambert = np.clip(np.einsum("ij,ij->i", normal, to_light), 0.0, 1.0)
    shade = 0.45 + 0.6 * lambert
    rng = np.random.default_rng(scene.texture_seed)
    tex = cv2.GaussianBlur(rng.normal(0.0, 1.0, (camera.height, camera.width)).astype(np.float32),
                           (0, 0), 2.0).reshape(-1) * 0.12
    color = albedo * (shade * (1.0 + tex))[:, None]
    # specular glare (Phong) on glossy surfaces
    view = origin - pts
    view /= np.linalg.norm(view, axis=1)[:, None] + 1e-9
    refl = 2.0 * np.einsum("ij,ij->i", normal, to_light)[:, None] * normal - to_light
    spec = np.clip(np.einsum("ij,ij->i", refl, view), 0.0, 1.0) ** 60
    color += np.where(glossy, spec * 420.0, 0.0)[:, None] * np.array([0.95, 1.0, 1.0])
    color[emissive] = albedo[emissive] * (1.0 + 0.03 * tex[emissive, None])
    color = color.reshape(camera.height, camera.width, 3).astype(np.float32)
    # bloom: light spills around anything much brighter than the sensor's range
    bright = np.clip(color - 225.0, 0.0, None)
    if bright.any():
        color += cv2.GaussianBlur(bright, (0, 0), 5.0) * 0.9
    shape = (camera.height, camera.width)
    return Render(scene=scene, pose=pose, mount=mount, camera=camera, color=color,
                  depth=t.reshape(shape).astype(np.float32),
                  normal=normal.reshape(shape + (3,)).astype(np.float32),
                  hit=hit.reshape(shape), no_depth=no_depth.reshape(shape),
                  point=pts.reshape(shape + (3,)).astype(np.float32))


def _dot_colour_ok(color: np.ndarray) -> np.ndarray:
    """Pixels whose noise-free colour already passes the dot's HSV test (bright pale green)."""
    c = np.clip(color, 0, 255).astype(np.uint8)
    hsv = cv2.cvtColor(c, cv2.COLOR_BGR2HSV)
    return cv2.inRange(hsv, (38, 0, 220), (72, 130, 255)) > 0


def _dot_targets(r: Render, min_range: float, max_range: float, max_height: float,
                 objects_only: bool) -> np.ndarray:
    """The mask of pixels :func:`choose_dot_target` may pick (depends on the view only)."""
    valid = (r.hit >= 0) & ~r.no_depth & np.isfinite(r.depth)
    emis = np.array([b.emissive for b in r.scene.boxes] + [False, False, False])
    valid &= ~emis[r.hit]  # hit -1..-3 index the trailing Falses
    rng_m = np.linalg.norm(r.point - np.asarray(optical_to_map_matrix(r.mount, r.pose)[:3, 3]), axis=2)
    valid &= (rng_m > min_range) & (rng_m < max_range) & (r.point[..., 2] < max_height)
    valid &= np.abs(r.normal[..., 2]) < 0.3  # vertical faces: theta is defined
    if objects_only:
        valid &= np.array([b.cls != "Wall" for b in r.scene.boxes] + [False] * 3)[r.hit]
    # keep away from edges of the visible surface and from look-alike pixels
    same = np.zeros_like(valid)
    h = r.hit
    same[1:-1, 1:-1] = ((h[1:-1, 1:-1] == h[:-2, 1:-1]) & (h[1:-1, 1:-1] == h[2:, 1:-1])
                        & (h[1:-1, 1:-1] == h[1:-1, :-2]) & (h[1:-1, 1:-1] == h[1:-1, 2:]))
    nrm = r.normal
    n_same = np.zeros_like(valid)
    n_same[1:-1, 1:-1] = ((np.abs(nrm[1:-1, 1:-1] - nrm[:-2, 1:-1]).sum(axis=2) < 1e-3)
                          & (np.abs(nrm[1:-1, 1:-1] - nrm[2:, 1:-1]).sum(axis=2) < 1e-3)
                          & (np.abs(nrm[1:-1, 1:-1] - nrm[1:-1, :-2]).sum(axis=2) < 1e-3)
                          & (np.abs(nrm[1:-1, 1:-1] - nrm[1:-1, 2:]).sum(axis=2) < 1e-3))
    same &= n_same
    same = cv2.erode(same.astype(np.uint8), np.ones((13, 13), np.uint8)) > 0
    look = cv2.dilate(_dot_colour_ok(r.color).astype(np.uint8), np.ones((15, 15), np.uint8)) > 0
    valid &= same & ~look
    valid[:8, :] = valid[-8:, :] = False
    valid[:, :8] = valid[:, -8:] = False
    return valid


def choose_dot_target(r: Render, rng: np.random.Generator, *, max_range: float = 2.9,
                      min_range: float = 0.9, max_height: float = 1.9,
                      objects_only: bool = False) -> DotTruth | None:
    """A pixel a user could point at: a lit, non-emissive surface 1-3 m away, below 2 m.

    The dot is kept 6 px away from depth edges and the image border, and off
    surfaces that already look like the dot (those hide it for any detector).
    """
    cam = r.camera
    key = ("dot_targets", min_range, max_range, max_height, objects_only)
    if key not in r._cache:
        r._cache[key] = np.nonzero(_dot_targets(r, min_range, max_range, max_height, objects_only))
    vs, us = r._cache[key]
    if len(us) == 0:
        return None
    k = int(rng.integers(len(us)))
    u = float(us[k] + rng.uniform(-0.5, 0.5))
    v = float(vs[k] + rng.uniform(-0.5, 0.5))
    m = optical_to_map_matrix(r.mount, r.pose)
    d = m[:3, :3] @ cam.ray(u, v)
    t, hit, normal = _cast(r.scene, m[:3, 3], d[None, :])
    if hit[0] < 0 or not math.isfinite(t[0]):
        return None
    p = m[:3, 3] + d * t[0]
    return DotTruth(u=u, v=v, point_map=tuple(float(a) for a in p),
                    normal_map=tuple(float(a) for a in normal[0]), box=int(hit[0]),
                    cls=r.scene.boxes[int(hit[0])].cls)


def _add_dot(color: np.ndarray, dot: DotTruth, rng: np.random.Generator) -> None:
    """Add a green laser dot: saturated core, green halo (blur + bloom), in place."""
    h, w = color.shape[:2]
    r = 14
    u0, v0 = int(round(dot.u)), int(round(dot.v))
    x0, x1 = max(0, u0 - r), min(w, u0 + r + 1)
    y0, y1 = max(0, v0 - r), min(h, v0 + r + 1)
    yy, xx = np.mgrid[y0:y1, x0:x1].astype(np.float32)
    d2 = (xx - dot.u) ** 2 + (yy - dot.v) ** 2
    s_core = rng.uniform(0.9, 1.6)
    s_halo = rng.uniform(2.2, 4.0)
    a_core = rng.uniform(320.0, 520.0)
    a_halo = rng.uniform(90.0, 180.0)
    tint = rng.uniform(0.68, 0.8)
    core = a_core * np.exp(-d2 / (2 * s_core ** 2))
    halo = a_halo * np.exp(-d2 / (2 * s_halo ** 2))
    patch = color[y0:y1, x0:x1]
    # a 532 nm laser lands mostly on the green pixels; the blue and red ones see
    # the same small crosstalk, so a clipped core turns white with a green rim
    patch[..., 0] += core * tint + halo * 0.25
    patch[..., 1] += core + halo
    patch[..., 2] += core * tint + halo * 0.25


def _static_missing(r: Render) -> np.ndarray:
    """Depth the Kinect never gives in this view: glass, lights, out of range, grazing
    angles and the projector's shadow at depth discontinuities."""
    z = r.depth.astype(np.float64)
    missing = r.no_depth | ~np.isfinite(z) | (z > 4.5) | (z < 0.45)
    # grazing angles and the projector's shadow at depth discontinuities
    m = optical_to_map_matrix(r.mount, r.pose)
    view = r.point - m[:3, 3]
    view /= np.linalg.norm(view, axis=2, keepdims=True) + 1e-9
    missing |= np.abs(np.einsum("ijk,ijk->ij", view, r.normal)) < 0.12
    zf = np.where(np.isfinite(z), z, 10.0)
    jump = np.zeros_like(missing)
    jump[:, 1:] = (zf[:, 1:] - zf[:, :-1]) > 0.08  # background to the right of a near edge
    missing |= cv2.dilate(jump.astype(np.uint8), np.ones((1, 5), np.uint8), anchor=(0, 0)) > 0
    return missing


def make_frame(r: Render, rng: np.random.Generator, dot: DotTruth | None = None, *,
               noise: float = 2.5, exposure: float = 0.03, hole_rate: float = 6.0) -> Frame:
    """One noisy frame of a rendered view, with the laser dot at ``dot`` if given.

    Args:
        r: the view (from :func:`render`).
        rng: the random source (seed it for repeatable frames).
        dot: where the dot is, or None for a frame without it.
        noise: colour sensor noise, standard deviation in grey levels.
        exposure: auto-exposure change, the largest relative gain change.
        hole_rate: mean number of random missing-depth blobs.
    """
    color = r.color * np.float32(1.0 + rng.uniform(-exposure, exposure))
    if dot is not None:
        color = color.copy()
        _add_dot(color, dot, rng)
    color = color + rng.standard_normal(color.shape, dtype=np.float32) * np.float32(noise)
    bgr = np.clip(color, 0, 255).astype(np.uint8)
    z = r.depth.astype(np.float64)
    depth = z + rng.standard_normal(z.shape, dtype=np.float32) * (1.5e-3 * z * z)
    depth = np.round(depth * 1000.0) / 1000.0
    if "missing" not in r._cache:
        r._cache["missing"] = _static_missing(r)
    missing = r._cache["missing"].copy()
    for _ in range(int(rng.poisson(hole_rate))):
        cu, cv_ = int(rng.integers(r.camera.width)), int(rng.integers(r.camera.height))
        rad = int(rng.integers(2, 7))
        cv2.circle(missing.view(np.uint8), (cu, cv_), rad, 1, -1)
    depth = np.where(missing, np.nan, depth).astype(np.float32)
    return Frame(bgr=bgr, depth=depth, dot=dot)


# BGR albedos of office materials: light and dark greys, beige, wood, blue-grey
# steel, black plastic, off-white laminate, a red fire door
_MATERIALS = ((175, 175, 175), (95, 95, 98), (150, 185, 205), (60, 100, 150), (140, 120, 100),
              (45, 45, 48), (205, 212, 215), (50, 50, 160), (120, 150, 120))


def _material(rng: np.random.Generator) -> tuple[float, float, float]:
    base = np.asarray(_MATERIALS[int(rng.integers(len(_MATERIALS)))], dtype=np.float64)
    return tuple(float(c) for c in np.clip(base * rng.uniform(0.85, 1.12) + rng.normal(0, 8, 3), 15, 235))


def _wall(x0: float, y0: float, x1: float, y1: float, color, height: float) -> Box:
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    length = math.hypot(x1 - x0, y1 - y0)
    yaw = math.atan2(y1 - y0, x1 - x0) - math.pi / 2
    return Box("Wall", cx, cy, yaw, (length + 0.1, 0.1, height), color)


def random_scene(seed: int, *, distractors: bool = True) -> tuple[Scene, Pose2D, CameraMount]:
    """A random office corner with objects of :data:`OBJECT_CLASSES` and distractors.

    The robot stands near the south wall looking north into the room; the
    objects stand 1-3 m in front of it.  Returns the scene, the robot pose and
    the camera mount.
    """
    _check_seed(seed)
    rng = np.random.default_rng(seed)
    width, depth_room, ceil = rng.uniform(5.0, 7.0), rng.uniform(3.4, 4.2), rng.uniform(2.55, 2.9)
    wall_col = tuple(float(c) for c in rng.uniform(150, 215) * rng.uniform(0.92, 1.05, 3))
    hw = width / 2
    boxes: list[Box] = [
        _wall(-hw, depth_room, hw, depth_room, wall_col, ceil),   # north (faces the robot)
        _wall(-hw, -0.6, -hw, depth_room, wall_col, ceil),        # west
        _wall(hw, -0.6, hw, depth_room, wall_col, ceil),          # east
        _wall(-hw, -0.6, hw, -0.6, wall_col, ceil),               # south (behind the robot)
    ]
    north_face = depth_room - 0.05
    # objects: some against the north wall (doors, whiteboards, shelves), some free standing
    n_obj = int(rng.integers(3, 6))
    used: list[tuple[float, float]] = []
    for _ in range(n_obj):
        cls = str(rng.choice(list(OBJECT_CLASSES)))
        w, d, h = OBJECT_CLASSES[cls]
        for _try in range(10):
            if cls in ("Door", "EmergencyDoor", "Whiteboard", "Shelf") or rng.random() < 0.3:
                x = rng.uniform(-hw + 0.8, hw - 0.8)
                y = north_face - d / 2 + 0.005
                yaw = -math.pi / 2
                if cls in ("Door", "EmergencyDoor"):
                    y = north_face - d / 2 + 0.03   # a door sticks 3 cm out of the wall
            else:
                x = rng.uniform(-1.6, 1.6)
                y = rng.uniform(1.2, min(2.7, north_face - 0.6))
                yaw = -math.pi / 2 + rng.uniform(-0.7, 0.7)
            if all(abs(x - ux) > (w / 2 + uw / 2 + 0.1) for ux, uw in used):
                break
        else:
            continue
        used.append((x, w))
        z = 0.9 if cls == "Whiteboard" else 0.0
        col = _material(rng)
        glossy = bool(rng.random() < 0.35)
        boxes.append(Box(cls, float(x), float(y), float(yaw), (w, d, h), col, z=z, glossy=glossy))
        if cls == "Table" and rng.random() < 0.6:
            pw, pd, ph = OBJECT_CLASSES["Printer"]
            boxes.append(Box("Printer", float(x + rng.uniform(-0.3, 0.3)), float(y), float(yaw),
                             (pw, pd, ph), _material(rng),
                             z=h, glossy=bool(rng.random() < 0.5)))
    light = (float(rng.uniform(-1.0, 1.0)), float(rng.uniform(0.5, 2.0)), ceil - 0.1)
    if distractors:
        # a sunlit window in the north or a side wall (glass: no depth), saturated
        wx = float(rng.uniform(-hw + 1.0, hw - 1.0))
        sun = (float(rng.uniform(235, 255)), float(rng.uniform(245, 262)), float(rng.uniform(230, 255)))
        if rng.random() < 0.5:
            boxes.insert(0, Box("Window", wx, depth_room, -math.pi / 2, (1.2, 0.14, 1.3), sun,
                                z=0.9, emissive=True, has_depth=False))
        else:
            side = -hw if rng.random() < 0.5 else hw
            boxes.insert(0, Box("Window", side, float(rng.uniform(0.8, 2.5)), 0.0 if side < 0 else math.pi,
                                (1.0, 0.14, 1.3), sun, z=0.9, emissive=True, has_depth=False))
        # white ceiling lamps (above 2 m)
        for _ in range(int(rng.integers(1, 3))):
            boxes.append(Box("Lamp", float(rng.uniform(-1.5, 1.5)), float(rng.uniform(1.0, 3.0)), 0.0,
                             (0.6, 0.6, 0.04), (250.0, 255.0, 255.0), z=ceil - 0.05, emissive=True))
        # a green exit sign above a door (above 2 m) and a pale green monitor (below 2 m)
        boxes.append(Box("ExitSign", float(rng.uniform(-hw + 0.6, hw - 0.6)), north_face - 0.03,
                         -math.pi / 2, (0.35, 0.04, 0.15), (175.0, 255.0, 185.0), z=2.1, emissive=True))
        if rng.random() < 0.7:
            mx = float(rng.uniform(-1.8, 1.8))
            boxes.append(Box("Monitor", mx, float(rng.uniform(1.4, 2.6)), -math.pi / 2 + rng.uniform(-0.4, 0.4),
                             (0.5, 0.05, 0.32), (195.0, 248.0, 200.0), z=float(rng.uniform(0.8, 1.1)),
                             emissive=True))
        # saturated green things (a plant, folders) and a glossy pale one
        for _ in range(int(rng.integers(1, 3))):
            g = (float(rng.uniform(20, 90)), float(rng.uniform(140, 230)), float(rng.uniform(20, 90)))
            boxes.append(Box("GreenThing", float(rng.uniform(-2.0, 2.0)), float(rng.uniform(1.0, 3.0)),
                             float(rng.uniform(-math.pi, math.pi)), (0.3, 0.3, float(rng.uniform(0.3, 1.2))),
                             g, glossy=bool(rng.random() < 0.5)))
    scene = Scene(boxes=tuple(boxes), ceiling=float(ceil), light=light, texture_seed=seed,
                  floor_color=tuple(float(c) for c in rng.uniform(60, 140, 3)))
    pose = Pose2D(float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-0.2, 0.2)),
                  math.pi / 2 + float(rng.uniform(-0.35, 0.35)))
    mount = CameraMount(x=0.1, z=float(rng.uniform(0.9, 1.2)), pitch=float(rng.uniform(0.0, 0.25)))
    return scene, pose, mount


# --------------------------------------------------------------------------- laser scans


@dataclass(frozen=True)
class ScanScene:
    """A 2D world for the laser: the mapped walls and furniture, and what the map lacks."""

    walls: np.ndarray = field(repr=False)       # (N, 4) segments x0 y0 x1 y1 that are in the map
    extra: np.ndarray = field(repr=False)       # (M, 4) segments not in the map (new boxes)
    circles: np.ndarray = field(repr=False)     # (K, 3) x y r not in the map (legs, chair legs)
    people: tuple[tuple[float, float], ...]     # person centres
    person_legs: tuple[tuple[int, int], ...]    # indices into circles of each person's legs
    occupied: np.ndarray = field(repr=False)    # bool HxW occupancy grid of the walls (row 0 top)
    resolution: float = 0.05
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class ScanTruth:
    """The person the detector should follow: the closest one the laser sees, or None."""

    person: tuple[float, float] | None
    visible: tuple[tuple[float, float], ...]
    # per beam: the index into ``scene.people`` of the person whose leg it hit, else -1
    beam_person: np.ndarray | None = field(default=None, repr=False, compare=False)


def _rect_segments(x: float, y: float, w: float, d: float, yaw: float) -> list[tuple[float, float, float, float]]:
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [(x + c * a - s * b, y + s * a + c * b)
               for a, b in ((d / 2, w / 2), (-d / 2, w / 2), (-d / 2, -w / 2), (d / 2, -w / 2))]
    return [(*corners[i], *corners[(i + 1) % 4]) for i in range(4)]


def random_scan_scene(seed: int, *, max_people: int = 2, clutter: bool = True,
                      small_boxes: bool = False) -> tuple[ScanScene, Pose2D]:
    """A random room with mapped walls and furniture, people, chairs and new boxes.

    ``small_boxes`` adds up to three unmapped small things (bins, boxes, boards
    10-45 cm a side, some of them a leg's width): harder clutter, used to train the
    leg classifier.  The rest of the scene is the same with or without them.

    Returns the scene and the true robot pose.
    """
    _check_seed(seed)
    rng = np.random.default_rng(seed)
    w, h = rng.uniform(6.0, 10.0), rng.uniform(5.0, 8.0)
    walls = [(0, 0, w, 0), (w, 0, w, h), (w, h, 0, h), (0, h, 0, 0)]
    # an inner wall with a doorway
    xi = rng.uniform(w * 0.4, w * 0.6)
    gap = rng.uniform(1.0, h - 2.0)
    walls += [(xi, 0, xi, gap), (xi, gap + 0.9, xi, h)]
    # mapped furniture against the walls
    for _ in range(int(rng.integers(2, 5))):
        fw, fd = rng.uniform(0.5, 1.5), rng.uniform(0.4, 0.7)
        fx = rng.uniform(0.5, w - 0.5)
        walls += _rect_segments(fx, fd / 2 + 0.02, fw, fd, math.pi / 2)
    walls_a = np.array(walls, dtype=np.float64)
    # the robot somewhere free
    pose = Pose2D(float(rng.uniform(0.8, xi - 0.6)), float(rng.uniform(1.2, h - 0.8)),
                  float(rng.uniform(-math.pi, math.pi)))
    circles: list[tuple[float, float, float]] = []
    extra: list[tuple[float, float, float, float]] = []
    people: list[tuple[float, float]] = []
    legs: list[tuple[int, int]] = []

    def free(x: float, y: float, r: float) -> bool:
        if not (r + 0.1 < x < w - r - 0.1 and r + 0.9 < y < h - r - 0.1) or abs(x - xi) < r + 0.15:
            return False
        if math.hypot(x - pose.x, y - pose.y) < r + 0.6:
            return False
        return all(math.hypot(x - cx, y - cy) > r + cr + 0.1 for cx, cy, cr in circles)

    for _ in range(int(rng.integers(0, max_people + 1))):
        for _try in range(20):
            px, py = rng.uniform(0.5, w - 0.5), rng.uniform(1.0, h - 0.5)
            if free(px, py, 0.4):
                break
        else:
            continue
        face = rng.uniform(-math.pi, math.pi)
        sep = rng.uniform(0.12, 0.38) / 2
        rl = rng.uniform(0.05, 0.075)
        i0 = len(circles)
        for sgn in (-1, 1):
            ox, oy = -math.sin(face) * sep * sgn, math.cos(face) * sep * sgn
            jx, jy = rng.normal(0, 0.04, 2) if rng.random() < 0.5 else (0.0, 0.0)  # mid-stride
            circles.append((px + ox + jx, py + oy + jy, rl))
        people.append((float(px), float(py)))
        legs.append((i0, i0 + 1))
    if clutter:
        for _ in range(int(rng.integers(1, 4))):      # chairs: four thin legs
            for _try in range(20):
                cx, cy = rng.uniform(0.5, w - 0.5), rng.uniform(1.0, h - 0.5)
                if free(cx, cy, 0.35):
                    break
            else:
                continue
            yaw, half, lr = rng.uniform(0, math.pi), rng.uniform(0.19, 0.24), rng.uniform(0.012, 0.02)
            for a in range(4):
                ang = yaw + math.pi / 4 + a * math.pi / 2
                circles.append((cx + half * math.sqrt(2) * math.cos(ang), cy + half * math.sqrt(2) * math.sin(ang), lr))
        for _ in range(int(rng.integers(0, 3))):      # a new wide box (a crate, a trolley)
            for _try in range(20):
                bx, by = rng.uniform(0.5, w - 0.5), rng.uniform(1.0, h - 0.5)
                if free(bx, by, 0.7):
                    break
            else:
                continue
            extra += _rect_segments(bx, by, rng.uniform(0.95, 1.4), rng.uniform(0.5, 0.9), rng.uniform(0, math.pi))
            circles.append((bx, by, 0.0))            # reserves the space; radius 0 is never hit
    if clutter and small_boxes:
        for _ in range(int(rng.integers(1, 4))):      # a bin, a box, a board on its edge
            for _try in range(20):
                bx, by = rng.uniform(0.5, w - 0.5), rng.uniform(1.0, h - 0.5)
                if free(bx, by, 0.3):
                    break
            else:
                continue
            sw = rng.uniform(0.1, 0.45)
            sd = rng.uniform(0.02, 0.06) if rng.random() < 0.4 else rng.uniform(0.1, 0.45)
            extra += _rect_segments(bx, by, sw, sd, rng.uniform(0, math.pi))
            circles.append((bx, by, 0.0))
    res = 0.05
    origin = (-1.0, -1.0, 0.0)
    gw, gh = int(math.ceil((w + 2.0) / res)), int(math.ceil((h + 2.0) / res))
    img = np.zeros((gh, gw), np.uint8)
    for x0, y0, x1, y1 in walls_a:
        p0 = (int((x0 - origin[0]) / res), gh - 1 - int((y0 - origin[1]) / res))
        p1 = (int((x1 - origin[0]) / res), gh - 1 - int((y1 - origin[1]) / res))
        cv2.line(img, p0, p1, 1, 2)
    scene = ScanScene(walls=walls_a, extra=np.array(extra, dtype=np.float64).reshape(-1, 4),
                      circles=np.array(circles, dtype=np.float64).reshape(-1, 3),
                      people=tuple(people), person_legs=tuple(legs), occupied=img > 0,
                      resolution=res, origin=origin)
    return scene, pose


def _ray_segments(o: np.ndarray, d: np.ndarray, segs: np.ndarray) -> np.ndarray:
    if len(segs) == 0:
        return np.full(len(d), np.inf)
    a, b = segs[:, :2], segs[:, 2:]
    e = b - a                                           # (S, 2)
    denom = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]
    ao = a[None, :, :] - o
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (ao[..., 0] * e[None, :, 1] - ao[..., 1] * e[None, :, 0]) / denom
        s = (ao[..., 0] * d[:, None, 1] - ao[..., 1] * d[:, None, 0]) / denom
    ok = (t > 1e-6) & (s >= 0) & (s <= 1) & np.isfinite(t)
    return np.where(ok, t, np.inf).min(axis=1)


def _ray_circles(o: np.ndarray, d: np.ndarray, circles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if len(circles) == 0:
        return np.full(len(d), np.inf), np.full(len(d), -1)
    c = circles[:, :2] - o                               # (K, 2)
    r = circles[:, 2]
    b = d @ c.T                                          # (N, K)
    disc = b * b - (c * c).sum(axis=1)[None, :] + r[None, :] ** 2
    with np.errstate(invalid="ignore"):
        t = b - np.sqrt(disc)
    ok = (disc > 0) & (t > 1e-6) & (r[None, :] > 0)
    t = np.where(ok, t, np.inf)
    k = t.argmin(axis=1)
    tm = t[np.arange(len(d)), k]
    return tm, np.where(np.isfinite(tm), k, -1)


def simulate_scan(scene: ScanScene, pose: Pose2D, rng: np.random.Generator, *, beams: int = 720,
                  fov: float = 1.5 * math.pi, range_min: float = 0.05, range_max: float = 10.0,
                  noise: float = 0.01, dropout: float = 0.01,
                  pose_error: tuple[float, float] = (0.02, 0.01)) -> tuple[LaserScan, ScanTruth]:
    """A laser scan from ``pose`` (the laser at the base origin) and who it sees.

    ``pose_error`` (m, rad) is the localisation error: the scan is taken from a
    pose slightly off the one the robot believes, as on a real robot.
    """
    inc = fov / beams
    a_min = -fov / 2
    true = np.array([pose.x + rng.normal(0, pose_error[0]), pose.y + rng.normal(0, pose_error[0])])
    th = pose.theta + rng.normal(0, pose_error[1])
    ang = th + a_min + inc * np.arange(beams)
    d = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    t_w = np.minimum(_ray_segments(true, d, scene.walls), _ray_segments(true, d, scene.extra))
    t_c, k = _ray_circles(true, d, scene.circles)
    ranges = np.minimum(t_w, t_c)
    hit_circle = np.where(t_c < t_w, k, -1)
    ranges = ranges + rng.normal(0, noise, beams)
    ranges[ranges > range_max] = np.inf
    ranges[rng.random(beams) < dropout] = np.nan
    visible = []
    beam_person = np.full(beams, -1, dtype=np.int64)
    for j, ((px, py), (l0, l1)) in enumerate(zip(scene.people, scene.person_legs)):
        on = np.isin(hit_circle, (l0, l1))
        beam_person[on] = j
        hits = int(on.sum())
        if hits >= 3 and math.hypot(px - pose.x, py - pose.y) < 8.0:
            visible.append((px, py))
    visible.sort(key=lambda p: math.hypot(p[0] - pose.x, p[1] - pose.y))
    scan = LaserScan(ranges=ranges.astype(np.float32), angle_min=a_min, angle_increment=inc,
                     range_min=range_min, range_max=range_max)
    beam_person[~np.isfinite(ranges)] = -1
    return scan, ScanTruth(person=visible[0] if visible else None, visible=tuple(visible),
                           beam_person=beam_person)


def _check_seed(seed: int) -> None:
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise PerceptionError(f"seed must be a non-negative integer, got {seed!r}")
