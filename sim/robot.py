"""A simulated robot on a world's occupancy grid: motion, turning, following, laser and RGB-D.

The simulator stands in for the ROS robot of paper 000 so that the acquisition
loop runs end to end on a laptop:

* **motion**: a unicycle at ``speed`` m/s driven along planned routes
  (:func:`mapping.planning.plan_route`: topological route + A*); every step is
  checked against the map, so the robot never enters a wall pixel
  (:class:`SimError` if a step would);
* **turning** in place at ``turn_speed`` rad/s;
* **a laser** (:class:`SimLaser`): rays cast on the occupancy grid plus the legs
  of the simulated person, giving a :class:`perception.people.LaserScan`;
* **following** (:meth:`SimRobot.follow`): the person walks to a goal; each
  step the laser scan goes to :class:`perception.people.PersonDetector`, and the
  paper's PD controller (:class:`PDController`) on the person's relative
  position keeps the robot ``gap`` metres behind; when a corner hides the
  person, the robot heads for the person's last visible footprints;
* **an RGB-D view** (:meth:`SimRobot.look_at_dot`): the walls around and the
  pointed object of the example's ``scene.yaml`` are ray-cast by
  :func:`sim.synth.render`, the laser dot is drawn on the object, and
  the dot detector, the surface segmentation and the pose estimation of
  :mod:`perception` measure the object's pose, as on the real robot.

Everything is seeded: the same world and script give the same motion.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from kb.errors import SemmapError
from mapping.build import SemanticMap
from mapping.occupancy import OccupancyMap
from mapping.planning import NoRouteError, Route, metric_path, plan_route
from mapping.tags import ObjectTag, load_tags
from perception.camera import KINECT_V1, CameraIntrinsics, CameraMount, PerceptionError, Pose2D
from perception.people import DistanceMap, LaserScan, Person, PersonDetector

__all__ = [
    "SimError",
    "LaserConfig",
    "SimLaser",
    "PDController",
    "SimPerson",
    "FollowResult",
    "DotObservation",
    "SimRobot",
    "load_scene",
    "ray_cast",
    "COLOURS",
]


class SimError(SemmapError):
    """The simulated robot cannot do what it was asked (no way, nobody to follow, no dot)."""


COLOURS: dict[str, tuple[float, float, float]] = {
    "white": (225.0, 228.0, 230.0), "grey": (150.0, 150.0, 152.0), "gray": (150.0, 150.0, 152.0),
    "black": (40.0, 40.0, 42.0), "red": (40.0, 45.0, 190.0), "green": (60.0, 150.0, 60.0),
    "blue": (170.0, 90.0, 40.0), "brown": (45.0, 80.0, 130.0), "yellow": (40.0, 190.0, 210.0),
    "beige": (150.0, 185.0, 205.0), "stone": (120.0, 125.0, 130.0),
}
"""BGR albedo of the colour names used in scene files (others: a neutral grey-blue)."""


def load_scene(path: str | Path) -> tuple[ObjectTag, ...]:
    """The objects of a ``scene.yaml`` (same format as ``tags.yaml``); none when it is missing."""
    p = Path(path)
    if not p.is_file():
        return ()
    return load_tags(p).objects


def _one_thread():
    """Limit native thread pools (OpenMP, BLAS) to one thread, when threadpoolctl is there."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - scikit-learn depends on it
        import contextlib
        return contextlib.nullcontext()
    return threadpool_limits(1)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


# ----- laser --------------------------------------------------------------------

@dataclass(frozen=True)
class LaserConfig:
    """The simulated laser: ``beams`` rays over ``fov`` radians centred ahead."""

    beams: int = 360
    fov: float = 2 * math.pi
    max_range: float = 8.0
    noise: float = 0.01

    def __post_init__(self) -> None:
        if self.beams < 2 or not (0 < self.fov <= 2 * math.pi) or self.max_range <= 0:
            raise SimError(f"laser needs beams >= 2, 0 < fov <= 2 pi, max_range > 0; got "
                           f"{self.beams}, {self.fov}, {self.max_range}")


def ray_cast(m: OccupancyMap, x: float, y: float, angles: np.ndarray, max_range: float,
             step: float | None = None) -> np.ndarray:
    """Distance along each ray from (x, y) to the first occupied pixel (inf: none within range)."""
    st = step or m.resolution / 2
    t = np.arange(st, max_range + st, st)
    px = x + np.cos(angles)[:, None] * t[None, :]
    py = y + np.sin(angles)[:, None] * t[None, :]
    ox, oy, _ = m.origin
    col = np.floor((px - ox) / m.resolution).astype(np.int64)
    row = m.height - 1 - np.floor((py - oy) / m.resolution).astype(np.int64)
    inside = (col >= 0) & (col < m.width) & (row >= 0) & (row < m.height)
    occ = np.zeros(px.shape, dtype=bool)
    occ[inside] = m.occupied[row[inside], col[inside]]
    hit = occ.any(axis=1)
    first = occ.argmax(axis=1)
    out = np.full(len(angles), np.inf)
    out[hit] = t[first[hit]]
    return out


def _ray_circles(x: float, y: float, angles: np.ndarray, circles: Sequence[tuple[float, float, float]]) -> np.ndarray:
    out = np.full(len(angles), np.inf)
    dx, dy = np.cos(angles), np.sin(angles)
    for cx, cy, r in circles:
        ox, oy = x - cx, y - cy
        b = ox * dx + oy * dy
        c = ox * ox + oy * oy - r * r
        disc = b * b - c
        ok = disc >= 0
        tt = np.where(ok, -b - np.sqrt(np.where(ok, disc, 0.0)), np.inf)
        tt = np.where(tt > 0, tt, np.inf)
        out = np.minimum(out, tt)
    return out


class SimLaser:
    """Ray-cast laser scans of the map and of people's legs."""

    def __init__(self, m: OccupancyMap, config: LaserConfig = LaserConfig(), seed: int = 0):
        self.map = m
        self.config = config
        self.rng = np.random.default_rng(seed)
        inc = config.fov / config.beams
        self.angle_min = -config.fov / 2 if config.fov < 2 * math.pi else -math.pi
        self.angle_increment = inc
        self._rel = self.angle_min + inc * np.arange(config.beams)

    def scan(self, pose: Pose2D, legs: Iterable[tuple[float, float, float]] = ()) -> LaserScan:
        """One scan from ``pose``; ``legs`` are (x, y, radius) circles the map does not hold."""
        ang = self._rel + pose.theta
        r = ray_cast(self.map, pose.x, pose.y, ang, self.config.max_range)
        legs = list(legs)
        if legs:
            r = np.minimum(r, _ray_circles(pose.x, pose.y, ang, legs))
        r = r + self.rng.normal(0.0, self.config.noise, r.shape)
        r[r > self.config.max_range] = np.inf
        return LaserScan(r, self.angle_min, self.angle_increment, 0.05, self.config.max_range)


# ----- the follower ---------------------------------------------------------------

@dataclass
class PDController:
    """The paper's person follower: a PD law on the person's position relative to the robot.

    ``v = kp_d * e_d + kd_d * de_d/dt`` (``e_d`` = distance - ``gap``), scaled down
    when the person is not ahead; ``w = kp_a * e_a + kd_a * de_a/dt`` (``e_a`` = bearing).

    Examples:
        >>> pd = PDController()
        >>> v, w = pd.step(2.0, 0.0, 0.1)
        >>> v > 0 and w == 0.0
        True
    """

    gap: float = 1.0
    kp_d: float = 0.9
    kd_d: float = 0.15
    kp_a: float = 2.0
    kd_a: float = 0.2
    v_max: float = 0.7
    w_max: float = 1.5
    _prev: tuple[float, float] | None = field(default=None, repr=False)

    def reset(self) -> None:
        self._prev = None

    def step(self, rel_x: float, rel_y: float, dt: float, gap: float | None = None) -> tuple[float, float]:
        """(linear, angular) speed for a target at (rel_x, rel_y) in the robot's frame."""
        g = self.gap if gap is None else gap
        dist = math.hypot(rel_x, rel_y)
        e_d, e_a = dist - g, math.atan2(rel_y, rel_x) if dist > 1e-9 else 0.0
        if self._prev is None:
            de_d = de_a = 0.0
        else:
            de_d = (e_d - self._prev[0]) / dt
            de_a = _wrap(e_a - self._prev[1]) / dt
        self._prev = (e_d, e_a)
        v = self.kp_d * e_d + self.kd_d * de_d
        v = min(max(v, 0.0), self.v_max) * max(0.0, math.cos(e_a))
        w = min(max(self.kp_a * e_a + self.kd_a * de_a, -self.w_max), self.w_max)
        return v, w


@dataclass
class SimPerson:
    """The user walking in front of the robot: two legs 0.2 m apart at knee height."""

    x: float
    y: float
    heading: float = 0.0
    speed: float = 0.6
    leg_radius: float = 0.06
    path: list[tuple[float, float]] = field(default_factory=list)

    def legs(self) -> list[tuple[float, float, float]]:
        c, s = math.cos(self.heading + math.pi / 2), math.sin(self.heading + math.pi / 2)
        return [(self.x + 0.1 * c, self.y + 0.1 * s, self.leg_radius),
                (self.x - 0.1 * c, self.y - 0.1 * s, self.leg_radius)]

    def walk(self, dt: float) -> None:
        """Walk ``speed * dt`` metres along the path."""
        left = self.speed * dt
        while self.path and left > 0:
            tx, ty = self.path[0]
            d = math.hypot(tx - self.x, ty - self.y)
            if d <= left:
                self.x, self.y = tx, ty
                self.path.pop(0)
                left -= d
            else:
                self.heading = math.atan2(ty - self.y, tx - self.x)
                self.x += (tx - self.x) * left / d
                self.y += (ty - self.y) * left / d
                left = 0

    @property
    def arrived(self) -> bool:
        return not self.path


@dataclass(frozen=True)
class FollowResult:
    """How a follow went: simulated seconds, metres driven, detections, the final gap."""

    seconds: float
    distance: float
    detections: int
    steps: int
    gap: float
    lost: bool = False


@dataclass(frozen=True)
class DotObservation:
    """What the robot saw when the user pointed at something: the dot and the depth frame.

    The object's pose is measured from it with :meth:`object_pose` once its class,
    and so its size, is known (the paper's segmentation is bounded by the size the
    knowledge base gives for the class).

    Attributes:
        u, v: the dot's pixel.
        dot: the dot's 3D point in the map frame.
        distance: metres from the camera to the dot.
        robot: the robot pose when the frame was taken.
        truth: the scene object pointed at (the simulator's ground truth, for checks only).
        depth: the depth frame (metres, NaN = no reading).
        camera, mount: the camera that took it.
    """

    u: float
    v: float
    dot: tuple[float, float, float]
    distance: float
    robot: Pose2D
    truth: str
    depth: np.ndarray = field(repr=False, compare=False)
    camera: CameraIntrinsics = KINECT_V1
    mount: CameraMount = CameraMount()

    def object_pose(self, size: tuple[float, float, float] | None = None):
        """The object's :class:`perception.pose.ObjectPose`, the surface grown from the dot
        and bounded by ``size`` (None: :data:`perception.segment.DEFAULT_SIZE`, and the
        surface's centre is the object's).

        Raises:
            SimError: no surface could be grown from the dot.
        """
        from perception.pose import estimate_pose
        from perception.segment import segment_surface
        try:
            seg = segment_surface(self.depth, (self.u, self.v), self.camera, size,
                                  up=tuple(self.mount.up_in_optical()))
            return estimate_pose(seg, self.mount, self.robot, size)
        except PerceptionError as exc:
            raise SimError(f"I see the dot but not the surface under it ({exc})") from None


# ----- the robot -------------------------------------------------------------------

class SimRobot:
    """A differential-drive robot on a semantic map's occupancy grid.

    Args:
        sm: the semantic map (its occupancy grid and navigable space).
        pose: the start pose (x, y, theta).
        scene: objects present in the building (for pointing), e.g. :func:`load_scene`.
        seed: seeds the sensors' noise.
        dt: the simulation step (s).
        speed: the driving speed on routes (m/s).
        turn_speed: the turning speed (rad/s).
    """

    #: where the RGB-D camera sits (x forward, height, tilted down a little)
    MOUNT = CameraMount(x=0.1, z=1.05, pitch=0.2)

    def __init__(self, sm: SemanticMap, pose: tuple[float, float, float], scene: Iterable[ObjectTag] = (), *,
                 seed: int = 0, dt: float = 0.1, speed: float = 0.5, turn_speed: float = 1.0,
                 camera: CameraIntrinsics = KINECT_V1):
        self.sm = sm
        self.map = sm.map
        x, y, th = (float(v) for v in pose)
        self.x, self.y, self.theta = x, y, _wrap(th)
        self.scene: dict[str, ObjectTag] = {o.name: o for o in scene}
        self.dt, self.speed, self.turn_speed = dt, speed, turn_speed
        self.seed = seed
        self.camera = camera
        self.laser = SimLaser(self.map, seed=seed)
        self.detector = PersonDetector(DistanceMap.from_grid(self.map.occupied, self.map.resolution,
                                                             self.map.origin))
        self.controller = PDController()
        self.person: SimPerson | None = None
        # where the follower may drive: free and 0.12 m from anything not free (the
        # planner's margin is the robot's radius, DEFAULT_ROBOT_RADIUS)
        import cv2
        free = self.map.free.astype(np.uint8)
        dist = cv2.distanceTransform(cv2.copyMakeBorder(free, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0),
                                     cv2.DIST_L2, cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]
        self.clear = dist * self.map.resolution > 0.12
        self.trail: list[tuple[float, float]] = [(self.x, self.y)]
        #: the last routes driven, newest last (a viewer draws their topological waypoints)
        self.routes: deque[Route] = deque(maxlen=16)
        #: metres after which the next drive stops (an interrupt), and whether the last one did
        self.halt_after: float | None = None
        self.halted = False
        self.odometer = 0.0
        self.clock = 0.0
        self._looks = 0
        if not self.free(self.x, self.y):
            raise SimError(f"the robot cannot stand at ({x:.2f}, {y:.2f}): that is not free space on the map")

    # -- state
    @property
    def pose(self) -> Pose2D:
        return Pose2D(self.x, self.y, self.theta)

    def set_map(self, sm: SemanticMap) -> None:
        """Use an updated semantic map (same occupancy grid, new objects)."""
        self.sm = sm

    def free(self, x: float, y: float) -> bool:
        """Whether (x, y) is on a free pixel of the map."""
        if not self.map.contains(x, y):
            return False
        return bool(self.map.free[self.map.world_to_pixel(x, y)])

    def navigable(self, x: float, y: float) -> bool:
        """Whether the robot's centre fits at (x, y) (free, and its radius away from walls)."""
        if not self.map.contains(x, y):
            return False
        return bool(self.sm.navigable[self.map.world_to_pixel(x, y)])

    def _clear(self, x: float, y: float) -> bool:
        if not self.map.contains(x, y):
            return False
        return bool(self.clear[self.map.world_to_pixel(x, y)])

    def line_free(self, a: tuple[float, float], b: tuple[float, float], *, navigable: bool = False) -> bool:
        """Whether the straight segment from a to b stays in free (or navigable) space."""
        m = self.map
        n = max(2, int(math.dist(a, b) / (m.resolution / 2)) + 1)
        k = np.linspace(0.0, 1.0, n)
        xs, ys = a[0] + (b[0] - a[0]) * k, a[1] + (b[1] - a[1]) * k
        ox, oy, _ = m.origin
        col = np.floor((xs - ox) / m.resolution).astype(np.int64)
        row = m.height - 1 - np.floor((ys - oy) / m.resolution).astype(np.int64)
        if (col < 0).any() or (col >= m.width).any() or (row < 0).any() or (row >= m.height).any():
            return False
        mask = self.sm.navigable if navigable else m.free
        return bool(mask[row, col].all())

    def _step_to(self, x: float, y: float) -> None:
        if not self.free(x, y):
            raise SimError(f"the robot would enter a wall at ({x:.2f}, {y:.2f})")
        self.odometer += math.hypot(x - self.x, y - self.y)
        self.x, self.y = x, y
        if math.dist(self.trail[-1], (x, y)) >= 0.05:
            self.trail.append((x, y))

    # -- motion
    def turn(self, angle: float) -> None:
        """Turn in place by ``angle`` radians (positive: left)."""
        steps = max(1, int(math.ceil(abs(angle) / (self.turn_speed * self.dt))))
        self.clock += steps * self.dt
        self.theta = _wrap(self.theta + angle)

    def face(self, x: float, y: float) -> None:
        """Turn in place to look at (x, y)."""
        self.turn(_wrap(math.atan2(y - self.y, x - self.x) - self.theta))

    def plan(self, target) -> Route:
        """The route from here to ``target`` (an area or object name, or (x, y[, theta]))."""
        return plan_route(self.sm, (self.x, self.y, self.theta), target)

    def go_to(self, target) -> Route:
        """Plan to ``target`` and drive there.

        Raises:
            NoRouteError: no route joins the robot to the target.
        """
        route = self.plan(target)
        self.drive(route)
        return route

    def drive(self, route: Route) -> None:
        """Drive the route's metric path, then turn to its last waypoint's heading.

        With ``halt_after`` set (metres), the robot stops once it has driven that far on
        this route, sets ``halted`` and clears ``halt_after`` (an interrupt: a new command
        arrived while it was driving)."""
        self.routes.append(route)
        step = self.speed * self.dt
        limit, self.halt_after, self.halted = self.halt_after, None, False
        start = self.odometer
        for px, py in route.path:
            d = math.hypot(px - self.x, py - self.y)
            if d < 1e-9:
                continue
            heading = math.atan2(py - self.y, px - self.x)
            if abs(_wrap(heading - self.theta)) > 1e-3:
                self.turn(_wrap(heading - self.theta))
            n = max(1, int(math.ceil(d / step)))
            sx, sy = self.x, self.y
            for k in range(1, n + 1):
                self._step_to(sx + (px - sx) * k / n, sy + (py - sy) * k / n)
                if limit is not None and self.odometer - start >= limit:
                    self.clock += k * self.dt
                    self.halted = True
                    return
            self.clock += n * self.dt
        if route.waypoints:
            gx, gy, gth = route.waypoints[-1].pose
            if math.hypot(gx - self.x, gy - self.y) > 1e-6 and self.line_free((self.x, self.y), (gx, gy)):
                self._step_to(gx, gy)
            self.turn(_wrap(gth - self.theta))

    # -- the person
    def look_for_person(self, steps: int = 8) -> bool:
        """Turn around in ``steps`` equal turns, looking for the person in the laser scan
        (a sensing action: True when found, the robot then facing them)."""
        for _ in range(steps):
            found = self._detect_person()
            if found is not None:
                self.face(found.x, found.y)
                return True
            self.turn(2 * math.pi / steps)
        return False

    def spawn_person(self, distance: float = 1.0) -> SimPerson:
        """Put the user ``distance`` metres in front of the robot (or the nearest free spot)."""
        for d in (distance, 0.8, 1.2, 0.6, 1.5):
            for da in (0.0, 0.4, -0.4, 0.8, -0.8, 1.6, -1.6, math.pi):
                a = self.theta + da
                px, py = self.x + d * math.cos(a), self.y + d * math.sin(a)
                if self.navigable(px, py) and self.line_free((self.x, self.y), (px, py)):
                    self.person = SimPerson(px, py, heading=a)
                    return self.person
        raise SimError("there is no room for a person next to the robot")

    def walk_person(self, goal: tuple[float, float]) -> None:
        """Give the person a path to ``goal`` through navigable space."""
        if self.person is None:
            raise SimError("nobody is with the robot: say 'follow me' first")
        p = self.person
        path = metric_path(self.map, self.sm.navigable, (p.x, p.y), goal)[1:]
        if self.navigable(*goal):
            path.append((float(goal[0]), float(goal[1])))
        p.path = path

    def follow(self, max_seconds: float = 300.0) -> FollowResult:
        """Follow the person until they have arrived and the robot stands ``gap`` behind them.

        The person waits while the robot is more than 2.5 m behind (a guide waits);
        each step the person is found in the laser scan and the PD controller moves
        the robot; when the person is hidden (a door frame), the robot heads for the
        last place it saw them.

        Raises:
            SimError: nobody to follow.
        """
        if self.person is None:
            raise SimError("nobody is with the robot: say 'follow me' first")
        # DBSCAN on a dozen points: OpenMP threads only add overhead (50 ms a scan on
        # a busy 2-core machine against 2.5 ms on one thread)
        with _one_thread():
            return self._follow(max_seconds)

    def _follow(self, max_seconds: float) -> FollowResult:
        p, pd, dt = self.person, self.controller, self.dt
        pd.reset()
        detour: list[tuple[float, float]] | None = None
        start_odo, t, seen, steps, missed = self.odometer, 0.0, 0, 0, 0
        last = (p.x, p.y)
        settled = 0
        while t < max_seconds:
            if math.hypot(p.x - self.x, p.y - self.y) < 2.5 and self.line_free((self.x, self.y), (p.x, p.y)):
                p.walk(dt)   # a guide walks on while the robot is close behind
            found = self._detect_person()
            if found is not None:
                seen += 1
                missed = 0
                last = (found.x, found.y)
            else:
                missed += 1
                if missed > 60:
                    return FollowResult(t, self.odometer - start_odo, seen, steps, math.dist(last, (self.x, self.y)), True)
            # the target: the person, when the way to them is clear; else a point on a
            # path planned to where the person was last seen (around a door frame)
            target, gap = last, pd.gap
            d_last = math.dist(last, (self.x, self.y))
            short = last
            if d_last > pd.gap:
                f = (d_last - pd.gap) / d_last
                short = (self.x + (last[0] - self.x) * f, self.y + (last[1] - self.y) * f)
            if missed > 2 or not self.line_free((self.x, self.y), short, navigable=True):
                gap = 0.0   # out of sight: go to where they were last seen
                if detour is None or math.dist(detour[-1], last) > 0.5:
                    try:
                        detour = metric_path(self.map, self.sm.navigable, (self.x, self.y), last)
                    except NoRouteError:
                        detour = [last]
                while len(detour) > 1 and math.dist(detour[0], (self.x, self.y)) < 0.25:
                    detour.pop(0)
                target = detour[0]
                for q in detour[1:12]:
                    if not self.line_free((self.x, self.y), q, navigable=True):
                        break
                    target = q
            else:
                detour = None
            rx, ry = target[0] - self.x, target[1] - self.y
            c, s = math.cos(self.theta), math.sin(self.theta)
            v, w = pd.step(c * rx + s * ry, -s * rx + c * ry, dt, gap)
            self.theta = _wrap(self.theta + w * dt)
            nx_, ny_ = self.x + v * dt * math.cos(self.theta), self.y + v * dt * math.sin(self.theta)
            if v > 0 and self._clear(nx_, ny_):
                self._step_to(nx_, ny_)
            t += dt
            steps += 1
            gap_now = math.hypot(p.x - self.x, p.y - self.y)
            if p.arrived and gap_now < pd.gap + 0.35 and v < 0.05:
                settled += 1
                if settled >= 5:
                    break
            else:
                settled = 0
        self.clock += t
        return FollowResult(round(t, 2), round(self.odometer - start_odo, 3), seen, steps,
                            round(math.hypot(p.x - self.x, p.y - self.y), 3), False)

    def _detect_person(self) -> Person | None:
        if self.person is None:
            return None
        scan = self.laser.scan(self.pose, self.person.legs())
        try:
            return self.detector.detect(scan, self.pose)
        except PerceptionError:
            return None

    # -- the RGB-D camera and the laser dot
    def scene_object(self, name: str) -> ObjectTag:
        """The scene object called ``name`` (or a known object of the map).

        Raises:
            SimError: no such object.
        """
        o = self.scene.get(name) or self.sm.tags.object(name)
        if o is None:
            known = ", ".join(sorted(self.scene)) or "none"
            raise SimError(f"there is no object {name!r} in the scene (scene objects: {known})")
        return o

    def move_scene_object(self, name: str, x: float, y: float, theta: float | None = None) -> ObjectTag:
        """Carry a scene object somewhere else (the world changes; the robot is not told)."""
        o = self.scene_object(name)
        if not self.free(x, y):
            raise SimError(f"cannot put {name} at ({x:.2f}, {y:.2f}): that is not free floor")
        moved = replace(o, x=float(x), y=float(y), theta=float(o.theta if theta is None else theta))
        self.scene[name] = moved
        return moved

    def viewpoint(self, obj: ObjectTag, distances: Sequence[float] = (1.7, 1.5, 2.0, 1.3, 2.3)) -> tuple[float, float, float] | None:
        """A navigable pose facing the object's front from 1.3-2.3 m, with a clear view."""
        fx = obj.x + math.cos(obj.theta) * obj.size[1] / 2
        fy = obj.y + math.sin(obj.theta) * obj.size[1] / 2
        for d in distances:
            for da in (0.0, 0.25, -0.25, 0.5, -0.5, 0.8, -0.8):
                a = obj.theta + da
                x, y = fx + d * math.cos(a), fy + d * math.sin(a)
                near = (fx + 0.1 * math.cos(a), fy + 0.1 * math.sin(a))
                if self.navigable(x, y) and self.line_free((x, y), near):
                    return x, y, _wrap(a + math.pi)
        return None

    def sees(self, obj: ObjectTag, max_range: float = 4.5) -> bool:
        """Whether the object's front is within ``max_range`` and in view: nothing on the
        map in between, or in the same room (the camera sees over low furniture that the
        laser's map holds, not through walls)."""
        fx = obj.x + math.cos(obj.theta) * (obj.size[1] / 2 + 0.05)
        fy = obj.y + math.sin(obj.theta) * (obj.size[1] / 2 + 0.05)
        if math.hypot(fx - self.x, fy - self.y) > max_range:
            return False
        if self.line_free((self.x, self.y), (fx, fy)):
            return True
        here = self.sm.area_of(self.x, self.y)
        there = self.sm.area_of(fx + 0.35 * math.cos(obj.theta), fy + 0.35 * math.sin(obj.theta))
        return here is not None and here == there

    def _view_boxes(self, target: ObjectTag, radius: float = 4.5) -> list:
        from sim.synth import Box
        m = self.map
        res = m.resolution
        k = max(1, int(round(0.15 / res)))
        r0, c0 = m.world_to_pixel(self.x - radius, self.y + radius)
        r1, c1 = m.world_to_pixel(self.x + radius, self.y - radius)
        r0, c0 = max(r0, 0), max(c0, 0)
        r1, c1 = min(r1 + 1, m.height), min(c1 + 1, m.width)
        occ = m.occupied[r0:r1, c0:c1]
        hb, wb = occ.shape[0] // k, occ.shape[1] // k
        blocks = occ[: hb * k, : wb * k].reshape(hb, k, wb, k).any(axis=(1, 3))
        # keep the pointed object's own footprint clear of "wall" blocks
        ww, dd = target.size[0] / 2 + 0.1, target.size[1] / 2 + 0.1
        for i in range(hb):
            for j in range(wb):
                if not blocks[i, j]:
                    continue
                x, y = m.pixel_to_world(r0 + i * k + (k - 1) / 2, c0 + j * k + (k - 1) / 2)
                lx = (x - target.x) * math.cos(target.theta) + (y - target.y) * math.sin(target.theta)
                ly = -(x - target.x) * math.sin(target.theta) + (y - target.y) * math.cos(target.theta)
                if abs(lx) <= dd and abs(ly) <= ww:
                    blocks[i, j] = False
        ox, oy, _ = m.origin
        wall = (170.0, 172.0, 168.0)

        def rect(i0: int, i1: int, j0: int, j1: int) -> "Box":
            # blocks i0..i1 (rows) x j0..j1 (cols) -> a wall box (yaw 0: depth along x)
            x0, x1 = ox + (c0 + j0 * k) * res, ox + (c0 + (j1 + 1) * k) * res
            ytop, ybot = oy + (m.height - (r0 + i0 * k)) * res, oy + (m.height - (r0 + (i1 + 1) * k)) * res
            return Box("Wall", (x0 + x1) / 2, (ytop + ybot) / 2, 0.0, (ytop - ybot, x1 - x0, 2.5), wall)

        boxes = []
        used = np.zeros_like(blocks)
        for i in range(hb):          # horizontal runs first, then what is left, vertically
            j = 0
            while j < wb:
                j1 = j
                if blocks[i, j]:
                    while j1 + 1 < wb and blocks[i, j1 + 1]:
                        j1 += 1
                    if j1 > j:
                        used[i, j:j1 + 1] = True
                        boxes.append(rect(i, i, j, j1))
                j = j1 + 1
        for j in range(wb):
            i = 0
            while i < hb:
                i1 = i
                if blocks[i, j] and not used[i, j]:
                    while i1 + 1 < hb and blocks[i1 + 1, j] and not used[i1 + 1, j]:
                        i1 += 1
                    used[i:i1 + 1, j] = True
                    boxes.append(rect(i, i1, j, j))
                i = i1 + 1
        colour = COLOURS.get(str(target.props.get("color", target.props.get("material", ""))), (165.0, 160.0, 150.0))
        boxes.append(Box(target.type, target.x, target.y, target.theta, tuple(target.size), colour))
        return boxes

    def look_at_dot(self, name: str) -> DotObservation:
        """The user points the laser at scene object ``name``: see the dot, measure the object.

        The robot turns to the object (moving first to a viewpoint in front of it when
        it is not 1.2-2.5 m away), takes RGB-D frames without and with the dot, and runs
        the dot detector (with a background model of the dot-less frames); a surface must
        grow from the dot (see :meth:`DotObservation.object_pose`).

        Raises:
            SimError: the object is not in view (too far, behind a wall), or the dot or
                its surface could not be found (the reason is in the message).
        """
        from perception.camera import optical_to_map_matrix
        from perception.dot import BackgroundModel, DotDetector
        from sim.synth import DotTruth, Scene, make_frame, render

        obj = self.scene_object(name)
        if not self.sees(obj):
            raise SimError("I cannot see where you are pointing: it is too far or behind a wall. "
                           "Lead me there: say 'follow me'")
        fx = obj.x + math.cos(obj.theta) * obj.size[1] / 2
        fy = obj.y + math.sin(obj.theta) * obj.size[1] / 2
        dist = math.hypot(fx - self.x, fy - self.y)
        facing = math.cos(math.atan2(self.y - fy, self.x - fx) - obj.theta)
        if not (1.2 <= dist <= 2.5) or facing < 0.5:
            vp = self.viewpoint(obj)
            if vp is None:
                raise SimError(f"I cannot find a place to look at {name} from")
            try:
                self.go_to(vp)
            except NoRouteError:
                raise SimError(f"I cannot get in front of {name} to see the dot") from None
        h = obj.size[2]
        dz = min(0.6 * h, 1.0)
        self._looks += 1
        rng = np.random.default_rng([self.seed, self._looks])
        lateral = float(rng.uniform(-0.15, 0.15)) * obj.size[0]
        dot_pt = (fx + 0.002 * math.cos(obj.theta) - lateral * math.sin(obj.theta),
                  fy + 0.002 * math.sin(obj.theta) + lateral * math.cos(obj.theta), dz)
        self.face(dot_pt[0], dot_pt[1])
        pose = self.pose
        scene = Scene(boxes=tuple(self._view_boxes(obj)), light=(self.x, self.y, 2.6), texture_seed=self.seed)
        view = render(scene, pose, self.MOUNT, self.camera)
        m = optical_to_map_matrix(self.MOUNT, pose)
        opt = np.linalg.inv(m) @ np.array([*dot_pt, 1.0])
        if opt[2] <= 0.1:
            raise SimError(f"{name} is behind the camera")
        u, v = self.camera.project(tuple(opt[:3]))
        if not (8 <= u < self.camera.width - 8 and 8 <= v < self.camera.height - 8):
            raise SimError(f"the dot on {name} is outside the camera's view")
        truth = DotTruth(u=float(u), v=float(v), point_map=dot_pt,
                         normal_map=(math.cos(obj.theta), math.sin(obj.theta), 0.0), box=len(scene.boxes) - 1,
                         cls=obj.type)
        background = BackgroundModel.build([make_frame(view, rng).bgr for _ in range(3)])
        frame = make_frame(view, rng, truth)
        det = DotDetector(self.camera, self.MOUNT, background=background).detect(frame.bgr, frame.depth)
        if det.dot is None:
            raise SimError(f"I cannot see the laser dot ({det.reason.value})")
        obs = DotObservation(float(det.dot.u), float(det.dot.v), (0.0, 0.0, 0.0), round(det.dot.range, 3), pose,
                             obj.name, frame.depth, self.camera, self.MOUNT)
        op = obs.object_pose(None)
        return replace(obs, dot=tuple(round(c, 3) for c in op.dot))
