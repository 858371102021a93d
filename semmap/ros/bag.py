"""Reading robot recordings: ROS bags through rosbags, tf, the trajectory, map and image messages.

The pieces of ``semmap ingest`` (:mod:`semmap.ros.ingest`) and the live node
(:mod:`semmap.ros.node`) that know ROS messages: :func:`open_bag` opens a ROS 1 ``.bag``
or a ROS 2 bag folder (SQLite or MCAP) with rosbags; :class:`TfTree` and
:class:`Trajectory` put the robot's poses into the map frame (planar: x, y, yaw);
:func:`occupancy_map_from_grid` reads a ``nav_msgs/OccupancyGrid`` with map_server's
semantics; :func:`image_of` decodes a ``sensor_msgs/Image`` or ``CompressedImage``
(JPEG/PNG colour, image_transport's ``compressedDepth`` PNG depth).  Messages are duck-typed:
rosbags' and rospy's classes have the same fields.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from kb.errors import SemmapError

__all__ = ["IngestError", "TfTree", "Trajectory", "occupancy_map_from_grid", "map_of", "image_of", "open_bag",
           "read_bag", "check_topics", "trajectory_of", "rgbd_pairs", "reader_errors", "stamp_of", "yaw_of", "compose",
           "BagContents", "Role",
           "MAP_TYPE", "SCAN_TYPE", "ODOM_TYPE", "TF_TYPE", "TF_TYPES", "IMAGE_TYPE", "COMPRESSED_TYPE", "TF_TOPICS"]

MAP_TYPE = "nav_msgs/msg/OccupancyGrid"
SCAN_TYPE = "sensor_msgs/msg/LaserScan"
ODOM_TYPE = "nav_msgs/msg/Odometry"
TF_TYPE = "tf2_msgs/msg/TFMessage"
TF_TYPES = (TF_TYPE, "tf/msg/tfMessage")  # tf's own type: ROS 1 bags recorded before Hydro
IMAGE_TYPE = "sensor_msgs/msg/Image"
COMPRESSED_TYPE = "sensor_msgs/msg/CompressedImage"
TF_TOPICS = ("/tf", "/tf_static")

_PAIR_GAP = 0.05        # s: a depth frame further in time from the colour frame is no pair


class IngestError(SemmapError):
    """A bag, a topic or a message cannot be used; the message says which and why."""



def yaw_of(q: Any) -> float:
    """The yaw of a quaternion message (x, y, z, w)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def compose(a: tuple[float, float, float], b: tuple[float, float, float]) -> tuple[float, float, float]:
    """The 2D transform ``a`` then ``b`` (b's pose given in a's frame)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


class _Series:
    """One tf edge over time: (t, x, y, yaw) samples, looked up by interpolation."""

    def __init__(self) -> None:
        self.t: list[float] = []
        self.v: list[tuple[float, float, float]] = []
        self._arrays: tuple[np.ndarray, np.ndarray] | None = None

    def add(self, t: float, v: tuple[float, float, float]) -> None:
        self.t.append(t)
        self.v.append(v)
        self._arrays = None

    def at(self, t: float) -> tuple[float, float, float]:
        if self._arrays is None:
            order = np.argsort(self.t, kind="stable")
            v = np.asarray(self.v, float)[order]
            v[:, 2] = np.unwrap(v[:, 2])
            self._arrays = (np.asarray(self.t, float)[order], v)
        ts, v = self._arrays
        return tuple(float(np.interp(t, ts, v[:, k])) for k in range(3))  # type: ignore[return-value]


class TfTree:
    """The planar tf tree of a recording: each child's parent and the transform over time.

    Examples:
        >>> tf = TfTree()
        >>> tf.add("map", "odom", 0.0, (1.0, 0.0, 0.0))
        >>> tf.add("odom", "base_link", 0.0, (0.0, 2.0, 0.0))
        >>> tf.lookup("map", "base_link", 0.0)
        (1.0, 2.0, 0.0)
    """

    def __init__(self) -> None:
        self.parent: dict[str, str] = {}
        self.edges: dict[tuple[str, str], _Series] = {}

    def add(self, parent: str, child: str, t: float, pose: tuple[float, float, float]) -> None:
        parent, child = parent.lstrip("/"), child.lstrip("/")
        self.parent[child] = parent
        self.edges.setdefault((parent, child), _Series()).add(t, pose)

    def lookup(self, target: str, source: str, t: float) -> tuple[float, float, float] | None:
        """The pose of frame ``source`` in frame ``target`` at ``t``, or None when the
        tree does not join them (``source`` must lie below ``target``)."""
        target, source = target.lstrip("/"), source.lstrip("/")
        chain = []
        frame = source
        while frame != target:
            parent = self.parent.get(frame)
            if parent is None or len(chain) > 64:
                return None
            chain.append(self.edges[(parent, frame)].at(t))
            frame = parent
        pose = (0.0, 0.0, 0.0)
        for edge in reversed(chain):
            pose = compose(pose, edge)
        return pose

    def has(self, frame: str) -> bool:
        frame = frame.lstrip("/")
        return frame in self.parent or frame in self.parent.values()


@dataclass(frozen=True)
class Trajectory:
    """The robot's poses in the map frame over time."""

    times: np.ndarray
    poses: np.ndarray

    def __len__(self) -> int:
        return len(self.times)

    def at(self, t: float) -> tuple[float, float, float]:
        """The pose at ``t`` (interpolated; held before the first and after the last)."""
        th = np.unwrap(self.poses[:, 2])
        x, y, a = (float(np.interp(t, self.times, col)) for col in (self.poses[:, 0], self.poses[:, 1], th))
        return x, y, math.atan2(math.sin(a), math.cos(a))

    @property
    def length(self) -> float:
        return float(np.hypot(*np.diff(self.poses[:, :2], axis=0).T).sum()) if len(self) > 1 else 0.0


# ----- the map message ------------------------------------------------------------------

def occupancy_map_from_grid(width: int, height: int, resolution: float, origin: tuple[float, float, float],
                            data: Any, where: str = "map message"):
    """A ``nav_msgs/OccupancyGrid``'s fields as an :class:`mapping.occupancy.OccupancyMap`.

    Cell (0, 0) of the grid is the lower-left one (``origin``), rows run upwards; the
    image's row 0 is the top, so the rows are flipped.  Each cell becomes the grey value
    map_saver writes for it (occupied 0, free 254, unknown 205), so that the map reads
    back, through map_server's thresholds, as the grid means it.

    Raises:
        IngestError: the size does not match the data, or a value is outside -1..100.
    """
    from mapping.occupancy import MapError, OccupancyMap

    cells = np.asarray(data, dtype=np.int16).reshape(-1)
    if width <= 0 or height <= 0:
        raise IngestError(f"{where}: the map is {width} x {height} cells: width and height must be > 0")
    if cells.size != width * height:
        raise IngestError(f"{where}: info.width x info.height = {width} x {height} = {width * height} cells, "
                          f"but data has {cells.size}")
    bad = (cells < -1) | (cells > 100)
    if bad.any():
        raise IngestError(f"{where}: occupancy must be -1 (unknown) or 0..100, got {int(cells[bad][0])}")
    grid = np.flipud(cells.reshape(height, width))
    p = grid / 100.0
    image = np.full(grid.shape, 205, np.uint8)
    known = grid >= 0
    image[known & (p > 0.65)] = 0
    image[known & (p < 0.196)] = 254
    try:
        return OccupancyMap(image=image, resolution=float(resolution),
                            origin=tuple(float(v) for v in origin))  # type: ignore[arg-type]
    except MapError as exc:
        raise IngestError(f"{where}: {exc}") from None


def map_of(msg: Any, where: str):
    info = msg.info
    o = info.origin
    return occupancy_map_from_grid(int(info.width), int(info.height), float(info.resolution),
                                   (float(o.position.x), float(o.position.y), yaw_of(o.orientation)),
                                   msg.data, where)


# ----- reading the bag -------------------------------------------------------------------

def _bag_kind(path: Path) -> tuple[Path, str]:
    """The path rosbags opens, and what kind of bag it is."""
    if path.is_file() and path.suffix == ".bag":
        return path, "ROS 1 bag"
    folder = path if path.is_dir() else path.parent
    meta = folder / "metadata.yaml"
    if meta.is_file() and (path.is_dir() or path.suffix in (".db3", ".mcap")):
        text = meta.read_text(encoding="utf-8", errors="replace")
        return folder, "ROS 2 bag, " + ("MCAP" if "mcap" in text else "SQLite")
    if not path.exists():
        raise IngestError(f"{path}: no such bag")
    raise IngestError(f"{path}: not a bag (give a ROS 1 .bag file, or a ROS 2 bag folder with its "
                      "metadata.yaml and .db3 or .mcap file)")


def reader_errors() -> tuple[type[BaseException], ...]:
    from rosbags.highlevel import AnyReaderError
    from rosbags.rosbag1 import ReaderError as Reader1Error
    from rosbags.rosbag2 import ReaderError as Reader2Error
    from rosbags.serde import SerdeError
    return (AnyReaderError, Reader1Error, Reader2Error, SerdeError)


def open_bag(path: str | Path):
    """An open :class:`rosbags.highlevel.AnyReader` and the bag's kind.

    Raises:
        IngestError: not a bag, or one rosbags cannot read.
    """
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    path = Path(path)
    target, kind = _bag_kind(path)
    store = get_typestore(Stores.ROS1_NOETIC if kind.startswith("ROS 1") else Stores.ROS2_HUMBLE)
    try:
        reader = AnyReader([target], default_typestore=store)
        reader.open()
    except reader_errors() + (OSError, ValueError, KeyError) as exc:
        raise IngestError(f"{path}: not a readable bag ({_short(exc)})") from None
    return reader, kind


def _short(exc: BaseException) -> str:
    return " ".join(str(exc).split())[:200] or exc.__class__.__name__


def stamp_of(msg: Any, bag_ns: int) -> float:
    """The header stamp in seconds, or the bag's receive time when the stamp is zero."""
    st = getattr(getattr(msg, "header", None), "stamp", None)
    if st is not None and (st.sec or st.nanosec):
        return st.sec + st.nanosec * 1e-9
    return bag_ns * 1e-9


@dataclass
class BagContents:
    """What :func:`read_bag` keeps: everything but the camera frames."""

    map: Any = None
    map_time: float = 0.0
    map_frame: str = "map"
    tf: TfTree = field(default_factory=TfTree)
    odom: list[tuple[float, str, str, tuple[float, float, float]]] = field(default_factory=list)
    scans: list[tuple[float, str, Any]] = field(default_factory=list)


@dataclass(frozen=True)
class Role:
    """A topic the reader wants: what it is for, its name, the types it may have, whether
    it must be there, and whether the user named it (a topic left at its default that is
    not in the bag is looked for by type)."""

    name: str
    topic: str
    msgtype: str | tuple[str, ...]
    required: bool = False
    named: bool = True

    @property
    def types(self) -> tuple[str, ...]:
        return (self.msgtype,) if isinstance(self.msgtype, str) else tuple(self.msgtype)


def _short_type(msgtype: str) -> str:
    """``sensor_msgs/msg/LaserScan`` -> ``LaserScan``."""
    return msgtype.rsplit("/", 1)[-1]


def _topic_of(r: Role, have: dict[str, set[str]], listed: str, path: Path, notes: list[str]) -> str | None:
    """The topic that plays role ``r``: its own, else (a default the bag lacks) the bag's
    only topic of its type, with a note; None when the role is skipped.

    Raises:
        IngestError: a required topic is missing (or ambiguous), or has another type.
    """
    if r.topic in have:
        if not have[r.topic] & set(r.types):
            raise IngestError(f"{path}: topic {r.topic} is {'/'.join(sorted(have[r.topic]))}, "
                              f"not {' or '.join(r.types)}: name the {r.name} topic with --{r.name}-topic")
        return r.topic
    kinds = " or ".join(_short_type(t) for t in r.types)
    found = sorted(t for t, types in have.items() if types & set(r.types)) if not r.named else []
    if len(found) == 1:
        notes.append(f"no {r.topic} in the bag: {r.name} read from {found[0]}, its only {kinds} topic")
        return found[0]
    if len(found) > 1:
        several = f"no {r.topic} in the bag and {len(found)} {kinds} topics ({', '.join(found)})"
        if r.required:
            raise IngestError(f"{path}: {several}: name the {r.name} topic with --{r.name}-topic")
        notes.append(f"{several}: {r.name} skipped; name one with --{r.name}-topic")
        return None
    if r.required:
        raise IngestError(f"{path}: no topic {r.topic} in the bag (its topics: {listed}); "
                          f"name the {r.name} topic with --{r.name}-topic")
    notes.append(f"no {r.topic} in the bag: {r.name} skipped")
    return None


def check_topics(reader: Any, roles: list[Role], path: Path) -> tuple[dict[str, list], list[str], dict[str, tuple[str, int]]]:
    """The connections of each role, the notes on roles skipped or found by type, and the
    topics read (name -> (type, messages)), ``/tf`` and ``/tf_static`` included.

    Raises:
        IngestError: a required topic is missing, or a topic has another type.
    """
    have: dict[str, set[str]] = {}
    for c in reader.connections:
        have.setdefault(c.topic, set()).add(c.msgtype)
    listed = ", ".join(f"{t} ({'/'.join(sorted(v))})" for t, v in sorted(have.items())) or "none"
    use: dict[str, list] = {}
    notes: list[str] = []
    for r in roles:
        topic = _topic_of(r, have, listed, path, notes)
        if topic is not None:
            use[r.name] = [c for c in reader.connections if c.topic == topic and c.msgtype in r.types]
    use["tf"] = [c for c in reader.connections if c.topic in TF_TOPICS and c.msgtype in TF_TYPES]
    topics: dict[str, tuple[str, int]] = {}
    for c in (c for conns in use.values() for c in conns):
        typ, n = topics.get(c.topic, (c.msgtype, 0))
        topics[c.topic] = (typ, n + c.msgcount)
    return use, notes, topics


def read_bag(reader: Any, use: dict[str, list], path: Path,
             progress: Callable[[str, float], None] = lambda s, f: None) -> BagContents:
    """Read the map (the last message), tf, odometry and scans of the roles in ``use``.

    Raises:
        IngestError: the map message is inconsistent.
    """
    out = BagContents()
    roles = ("map", "tf", "odom", "scan")
    conns = [c for role in roles for c in use.get(role, ())]
    total = max(1, sum(c.msgcount for c in conns))
    kinds = {id(c): role for role in roles for c in use.get(role, ())}
    last_map = None
    for i, (conn, ns, raw) in enumerate(reader.messages(connections=conns)):
        if i % 500 == 0:
            progress("reading the bag", 0.4 * i / total)
        role = kinds[id(conn)]
        if role == "map":  # deserialized at the end: only the last one counts
            last_map = (conn, ns, raw)
            continue
        msg = reader.deserialize(raw, conn.msgtype)
        if role == "tf":
            for tr in msg.transforms:
                q, v = tr.transform.rotation, tr.transform.translation
                out.tf.add(tr.header.frame_id, tr.child_frame_id, stamp_of(tr, ns),
                           (float(v.x), float(v.y), yaw_of(q)))
        elif role == "odom":
            p = msg.pose.pose
            out.odom.append((stamp_of(msg, ns), msg.header.frame_id.lstrip("/"), msg.child_frame_id.lstrip("/"),
                             (float(p.position.x), float(p.position.y), yaw_of(p.orientation))))
        else:
            out.scans.append((stamp_of(msg, ns), msg.header.frame_id.lstrip("/"), msg))
    if last_map is not None:
        conn, ns, raw = last_map
        msg = reader.deserialize(raw, conn.msgtype)
        out.map_time = stamp_of(msg, ns)
        out.map_frame = msg.header.frame_id.lstrip("/") or "map"
        out.map = map_of(msg, f"{path}: {conn.topic} at {out.map_time:.3f} s")
    return out


def trajectory_of(c: BagContents, base_frame: str, notes: list[str]) -> Trajectory | None:
    """The robot's path in the map frame: each odometry pose through ``map -> odom`` of
    the tf tree (the odometry frame taken as the map frame, with a note, when the tree
    does not join them); without odometry, the tree's ``map -> base_frame`` at each
    stamp of the base's edge.  None when neither is there."""
    times, poses = [], []
    if c.odom:
        odom_frame = c.odom[0][1] or "odom"
        joined = odom_frame == c.map_frame or c.tf.lookup(c.map_frame, odom_frame, c.odom[0][0]) is not None
        if not joined:
            notes.append(f"no {c.map_frame} -> {odom_frame} transform in /tf: odometry taken as the map frame")
        for t, frame, _, pose in c.odom:
            fix = c.tf.lookup(c.map_frame, frame or odom_frame, t) if joined else None
            times.append(t)
            poses.append(compose(fix or (0.0, 0.0, 0.0), pose))
    else:
        edge = next((s for (_, child), s in c.tf.edges.items() if child == base_frame), None)
        if edge is None or c.tf.lookup(c.map_frame, base_frame, edge.t[0]) is None:
            return None
        for t in sorted(set(edge.t)):
            times.append(t)
            poses.append(c.tf.lookup(c.map_frame, base_frame, t))
    arr = np.asarray(poses, float)
    arr[:, 2] = np.arctan2(np.sin(arr[:, 2]), np.cos(arr[:, 2]))
    return Trajectory(np.asarray(times, float), arr)


# ----- images ------------------------------------------------------------------------------

def image_of(msg: Any, where: str) -> np.ndarray:
    """A ``sensor_msgs/Image`` or ``CompressedImage`` as BGR uint8 or depth float32
    metres (NaN = none)."""
    if hasattr(msg, "format") and not hasattr(msg, "encoding"):
        return _compressed(msg, where)
    enc = msg.encoding.lower()
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    data = np.asarray(msg.data, np.uint8)
    layouts = {"bgr8": (np.uint8, 3), "rgb8": (np.uint8, 3), "mono8": (np.uint8, 1), "bgra8": (np.uint8, 4),
               "rgba8": (np.uint8, 4), "16uc1": (np.uint16, 1), "mono16": (np.uint16, 1), "32fc1": (np.float32, 1)}
    if enc not in layouts:
        raise IngestError(f"{where}: image encoding {msg.encoding!r} is not one of {', '.join(layouts)}")
    dtype, ch = layouts[enc]
    row = w * ch * np.dtype(dtype).itemsize
    if h <= 0 or w <= 0 or step < row or data.size < step * h:
        raise IngestError(f"{where}: a {w} x {h} {msg.encoding} image needs {row * h} bytes, got {data.size}")
    rows = data[: step * h].reshape(h, step)[:, :row]
    px = np.ascontiguousarray(rows).view(np.dtype(dtype).newbyteorder(">") if msg.is_bigendian else dtype)
    px = px.astype(dtype).reshape(h, w, ch) if ch > 1 else px.astype(dtype).reshape(h, w)
    if enc == "rgb8":
        return px[:, :, ::-1].copy()
    if enc in ("bgra8", "rgba8"):
        return px[:, :, [2, 1, 0] if enc == "rgba8" else [0, 1, 2]].copy()
    if enc == "mono8":
        return np.repeat(px[:, :, None], 3, axis=2)
    return _depth_metres(px)


def _depth_metres(px: np.ndarray) -> np.ndarray:
    """uint16 millimetres (0 = none) or float metres as float32 metres, NaN where none."""
    if px.dtype == np.uint16:
        depth = px.astype(np.float32) / 1000.0
        depth[px == 0] = np.nan
        return depth
    depth = px.astype(np.float32)
    depth[~np.isfinite(depth) | (depth <= 0)] = np.nan
    return depth


_DEPTH_HEADER = 12  # image_transport's compressedDepth: int32 format, float32 depthParam[2], then the PNG


def _compressed(msg: Any, where: str) -> np.ndarray:
    """A ``sensor_msgs/CompressedImage``: JPEG or PNG colour (``jpeg``, ``png``,
    ``rgb8; jpeg compressed bgr8``), or compressed_depth_image_transport's
    ``16UC1; compressedDepth png`` (millimetres) / ``32FC1; compressedDepth png``
    (inverse depth quantised with the header's two parameters)."""
    import cv2

    fmt = " ".join(str(msg.format).lower().split())
    data = np.asarray(msg.data, np.uint8)
    depth = "compresseddepth" in fmt
    if depth:
        if "png" not in fmt or data.size <= _DEPTH_HEADER:
            raise IngestError(f"{where}: compressed depth format {msg.format!r} is not "
                              "'16UC1; compressedDepth png' or '32FC1; compressedDepth png'")
        params = np.frombuffer(data[4:_DEPTH_HEADER].tobytes(), "<f4")
        data = data[_DEPTH_HEADER:]
    elif not any(k in fmt for k in ("jpeg", "jpg", "png")):
        raise IngestError(f"{where}: compressed image format {msg.format!r} is neither JPEG nor PNG")
    img = cv2.imdecode(data, cv2.IMREAD_UNCHANGED) if data.size else None
    if img is None:
        raise IngestError(f"{where}: the {msg.format!r} image data cannot be decoded")
    if not depth:
        if img.dtype != np.uint8:
            img = (img >> 8).astype(np.uint8)
        if img.ndim == 2:
            return cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
        return img[:, :, :3].copy()
    if img.ndim != 2 or img.dtype != np.uint16:
        raise IngestError(f"{where}: compressed depth must be a one-channel 16-bit PNG, got {img.dtype} x "
                          f"{1 if img.ndim == 2 else img.shape[2]}")
    if fmt.startswith("32fc1"):
        a, b = float(params[0]), float(params[1])
        q = img.astype(np.float32)
        with np.errstate(divide="ignore", invalid="ignore"):
            metres = np.where(img > 0, a / (q - b), np.nan).astype(np.float32)
        return _depth_metres(metres)
    return _depth_metres(img)


def rgbd_pairs(reader: Any, rgb: list, depth: list, t0: float = 0.0) -> Iterator[tuple[float, np.ndarray, np.ndarray | None]]:
    """(time, BGR colour frame, the depth frame nearest in time (within 50 ms) or None)
    for each message of the ``rgb`` connections, in time order (a frame that cannot be
    decoded is named by its time from ``t0``, the bag's start)."""
    conns = rgb + [c for c in depth if c not in rgb]
    rgb_ids = {id(c) for c in rgb}
    depth_ids = {id(c) for c in depth}
    depths: deque[tuple[float, Any, str]] = deque(maxlen=8)
    waiting: deque[tuple[float, Any, str]] = deque()

    def pair(item: tuple[float, Any, str]) -> tuple[float, np.ndarray, np.ndarray | None]:
        t, msg, topic = item
        best = min(depths, key=lambda d: abs(d[0] - t), default=None)
        far = best is None or abs(best[0] - t) > _PAIR_GAP
        d = None if far else image_of(best[1], f"{best[2]} at {best[0] - t0:.3f} s")
        return t, image_of(msg, f"{topic} at {t - t0:.3f} s"), d

    for conn, ns, raw in reader.messages(connections=conns):
        msg = reader.deserialize(raw, conn.msgtype)
        t = stamp_of(msg, ns)
        if id(conn) in depth_ids:
            depths.append((t, msg, conn.topic))
        if id(conn) in rgb_ids:
            waiting.append((t, msg, conn.topic))
        # a colour frame is paired once a depth frame at least _PAIR_GAP after it is in
        while waiting and (not depth or (depths and depths[-1][0] >= waiting[0][0] + _PAIR_GAP)):
            yield pair(waiting.popleft())
    while waiting:
        yield pair(waiting.popleft())
