"""Recorded robot runs as ROS bags, written with rosbags' own writers.

Tests and benchmarks of ``semmap ingest`` need bags that a robot would record: a map
(``nav_msgs/OccupancyGrid``), laser scans (``sensor_msgs/LaserScan``), odometry
(``nav_msgs/Odometry``), ``/tf`` (``tf2_msgs/TFMessage``) and RGB-D frames
(``sensor_msgs/Image``).  :class:`BagWriter` writes them in each format rosbags has a
writer for: a ROS 1 ``.bag``, a ROS 2 bag folder with SQLite (``.db3``) or MCAP storage.
The messages are built from plain numpy data (an :class:`mapping.occupancy.OccupancyMap`,
a :class:`perception.people.LaserScan`, poses), the way a robot's drivers fill them.

Examples:
    >>> import tempfile, numpy as np
    >>> from pathlib import Path
    >>> path = Path(tempfile.mkdtemp()) / "run.bag"
    >>> with BagWriter(path, "ros1") as bag:
    ...     bag.odometry("/odom", 0.5, (1.0, 2.0, 0.0))
    >>> path.is_file()
    True
"""

from __future__ import annotations

import math
import struct
from pathlib import Path
from typing import Literal

import cv2
import numpy as np
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from mapping.occupancy import OccupancyMap
from perception.people import LaserScan

__all__ = ["BagWriter", "FORMATS", "grid_data"]

FORMATS = ("ros1", "db3", "mcap")
"""The bag formats: a ROS 1 ``.bag`` file, a ROS 2 folder with SQLite or MCAP storage."""

_TF_MSG = "geometry_msgs/TransformStamped[] transforms\n"


def grid_data(m: OccupancyMap) -> np.ndarray:
    """The ``data`` of the OccupancyGrid that map_server publishes for ``m``: its
    occupancy (-1, 0..100), bottom row first."""
    return np.ascontiguousarray(np.flipud(m.occupancy)).reshape(-1).astype(np.int8)


def _quaternion(yaw: float):
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


class BagWriter:
    """A bag being written: one method per message kind; stamps are seconds.

    Args:
        path: the ``.bag`` file (``ros1``) or the bag folder (``db3``, ``mcap``); must
            not exist.
        fmt: one of :data:`FORMATS`.
        t0: the stamp of time 0 (seconds since the epoch).
    """

    def __init__(self, path: str | Path, fmt: Literal["ros1", "db3", "mcap"] = "ros1", t0: float = 1.7e9):
        if fmt not in FORMATS:
            raise ValueError(f"bag format must be one of {FORMATS}, got {fmt!r}")
        self.fmt, self.t0 = fmt, t0
        if fmt == "ros1":
            self.ts = get_typestore(Stores.ROS1_NOETIC)
            self.ts.register(get_types_from_msg(_TF_MSG, "tf2_msgs/msg/TFMessage"))
            self.ts.register(get_types_from_msg(_TF_MSG, "tf/msg/tfMessage"))  # bags before ROS Hydro
            self.writer = Writer1(Path(path))
        else:
            self.ts = get_typestore(Stores.ROS2_HUMBLE)
            plugin = StoragePlugin.MCAP if fmt == "mcap" else StoragePlugin.SQLITE3
            self.writer = Writer2(Path(path), version=9, storage_plugin=plugin)
        self.connections: dict[str, object] = {}
        self.types = self.ts.types

    def __enter__(self) -> "BagWriter":
        self.writer.open()
        return self

    def __exit__(self, *exc) -> None:
        self.writer.close()

    # -- plumbing
    def _stamp(self, t: float):
        ns = int(round((self.t0 + t) * 1e9))
        return ns, self.types["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)

    def _header(self, t: float, frame: str):
        _, stamp = self._stamp(t)
        H = self.types["std_msgs/msg/Header"]
        return H(seq=0, stamp=stamp, frame_id=frame) if self.fmt == "ros1" else H(stamp=stamp, frame_id=frame)

    def write(self, topic: str, msgtype: str, t: float, msg) -> None:
        """Write one message (any type of the typestore) on ``topic`` at time ``t``."""
        conn = self.connections.get(topic)
        if conn is None:
            conn = self.connections[topic] = self.writer.add_connection(topic, msgtype, typestore=self.ts)
        data = self.ts.serialize_ros1(msg, msgtype) if self.fmt == "ros1" else self.ts.serialize_cdr(msg, msgtype)
        self.writer.write(conn, self._stamp(t)[0], data)

    def _pose(self, x: float, y: float, yaw: float):
        T = self.types
        qx, qy, qz, qw = _quaternion(yaw)
        return T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
                                           orientation=T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw))

    # -- the messages
    def occupancy_grid(self, topic: str, t: float, m: OccupancyMap, *, frame: str = "map",
                       data: np.ndarray | None = None, width: int | None = None, height: int | None = None) -> None:
        """``m`` as map_server publishes it (``data``/``width``/``height`` override, to
        write a broken one)."""
        T = self.types
        _, stamp = self._stamp(t)
        info = T["nav_msgs/msg/MapMetaData"](
            map_load_time=stamp, resolution=float(m.resolution), width=width if width is not None else m.width,
            height=height if height is not None else m.height, origin=self._pose(*m.origin))
        msg = T["nav_msgs/msg/OccupancyGrid"](header=self._header(t, frame), info=info,
                                              data=grid_data(m) if data is None else data)
        self.write(topic, "nav_msgs/msg/OccupancyGrid", t, msg)

    def laser_scan(self, topic: str, t: float, scan: LaserScan, *, frame: str = "base_laser") -> None:
        """A scan; ``angle_max`` follows from the beam count."""
        n = len(scan.ranges)
        msg = self.types["sensor_msgs/msg/LaserScan"](
            header=self._header(t, frame), angle_min=float(scan.angle_min),
            angle_max=float(scan.angle_min + scan.angle_increment * (n - 1)),
            angle_increment=float(scan.angle_increment), time_increment=0.0, scan_time=0.1,
            range_min=float(scan.range_min), range_max=float(scan.range_max),
            ranges=np.asarray(scan.ranges, np.float32), intensities=np.zeros(0, np.float32))
        self.write(topic, "sensor_msgs/msg/LaserScan", t, msg)

    def odometry(self, topic: str, t: float, pose: tuple[float, float, float], *, frame: str = "odom",
                 child: str = "base_link") -> None:
        """The base's pose in the odometry frame."""
        T = self.types
        cov = np.zeros(36, np.float64)
        msg = T["nav_msgs/msg/Odometry"](
            header=self._header(t, frame), child_frame_id=child,
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=self._pose(*pose), covariance=cov),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](
                twist=T["geometry_msgs/msg/Twist"](linear=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
                                                   angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)),
                covariance=cov))
        self.write(topic, "nav_msgs/msg/Odometry", t, msg)

    def transforms(self, topic: str, t: float, edges: list[tuple[str, str, tuple[float, float, float]]], *,
                   msgtype: str = "tf2_msgs/msg/TFMessage") -> None:
        """A ``tf2_msgs/TFMessage`` (or, in a ROS 1 bag, the older ``tf/tfMessage``): each
        edge (parent, child, (x, y, yaw))."""
        T = self.types
        out = []
        for parent, child, (x, y, yaw) in edges:
            qx, qy, qz, qw = _quaternion(yaw)
            out.append(T["geometry_msgs/msg/TransformStamped"](
                header=self._header(t, parent), child_frame_id=child,
                transform=T["geometry_msgs/msg/Transform"](
                    translation=T["geometry_msgs/msg/Vector3"](x=x, y=y, z=0.0),
                    rotation=T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw))))
        self.write(topic, msgtype, t, T[msgtype](transforms=out))

    def image(self, topic: str, t: float, img: np.ndarray, *, frame: str = "camera_rgb_optical_frame") -> None:
        """A ``sensor_msgs/Image``: uint8 BGR (``bgr8``), uint16 millimetres (``16UC1``)
        or float32 metres (``32FC1``)."""
        img = np.ascontiguousarray(img)
        if img.dtype == np.uint8 and img.ndim == 3:
            enc = "bgr8"
        elif img.dtype == np.uint16:
            enc = "16UC1"
        elif img.dtype == np.float32:
            enc = "32FC1"
        else:
            raise ValueError(f"no image encoding for {img.dtype} {img.shape}")
        h, w = img.shape[:2]
        msg = self.types["sensor_msgs/msg/Image"](
            header=self._header(t, frame), height=h, width=w, encoding=enc, is_bigendian=0,
            step=img.strides[0], data=img.reshape(-1).view(np.uint8))
        self.write(topic, "sensor_msgs/msg/Image", t, msg)

    def compressed_image(self, topic: str, t: float, img: np.ndarray, *,
                         frame: str = "camera_rgb_optical_frame") -> None:
        """A ``sensor_msgs/CompressedImage`` as image_transport writes it: uint8 BGR as
        JPEG (``rgb8; jpeg compressed bgr8``), uint16 millimetres as compressed_depth_image_transport's
        ``16UC1; compressedDepth png`` (a 12-byte header, then the PNG)."""
        if img.dtype == np.uint8 and img.ndim == 3:
            fmt, ok, data = "rgb8; jpeg compressed bgr8", *cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, 95])
            payload = data.reshape(-1)
        elif img.dtype == np.uint16 and img.ndim == 2:
            fmt, ok, data = "16UC1; compressedDepth png", *cv2.imencode(".png", img)
            header = np.frombuffer(struct.pack("<iff", 0, 0.0, 0.0), np.uint8)
            payload = np.concatenate([header, data.reshape(-1)])
        else:
            raise ValueError(f"no compressed format for {img.dtype} {img.shape}")
        if not ok:
            raise ValueError("the image could not be encoded")
        msg = self.types["sensor_msgs/msg/CompressedImage"](header=self._header(t, frame), format=fmt,
                                                            data=payload.astype(np.uint8))
        self.write(topic, "sensor_msgs/msg/CompressedImage", t, msg)
