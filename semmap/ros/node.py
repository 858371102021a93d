"""``semmap ros``: the live ROS 1 node between a robot and its world.

Topics (all in the ``map`` frame):

=========================  =================================  ====================================
topic                      type                               what
=========================  =================================  ====================================
``/map`` (in)              nav_msgs/OccupancyGrid             a new map: the world is rebuilt with
                                                              its tags when the map changed
``/semmap/command`` (in)   std_msgs/String                    plain language, carried out by the
                                                              session of ``semmap run``
``/semmap/reply`` (out)    std_msgs/String                    the robot's answer to each command
``/move_base_simple/goal``  geometry_msgs/PoseStamped         the pose a go-to (or following) heads
(out)                                                         for, for move_base
``/semmap/markers`` (out,  visualization_msgs/MarkerArray     the semantic map for RViz
latched)                                                      (:mod:`semmap.ros.markers`)
``/scan`` (in)             sensor_msgs/LaserScan              person following, while asked to follow
``/amcl_pose`` (in)        geometry_msgs/PoseWithCovariance-  the robot's pose (else the session's)
                           Stamped
=========================  =================================  ====================================

rospy calls back on its own threads; the world (pyswip) is used from one thread only,
so each callback puts its message on a queue that the main thread works through.  Of
the scans and poses only the newest counts.
"""

from __future__ import annotations

import math
import queue
import sys
import time
from pathlib import Path
from typing import Any, TextIO

from kb.errors import SemmapError
from semmap.ros.rospath import RosError, import_rospy

__all__ = ["SemmapNode", "run_node", "check_master"]

_FOLLOW_DISTANCE = 0.8   # m: where a following goal stops short of the person
_FOLLOW_PERIOD = 0.5     # s between following goals


def check_master(ros: Any) -> None:
    """Raises RosError when no ROS master answers at ``ROS_MASTER_URI``."""
    uri = ros.rosgraph.get_master_uri()
    if not ros.rosgraph.is_master_online():
        raise RosError(f"no ROS master at {uri}: start one with `roscore` (or set ROS_MASTER_URI)")


class SemmapNode:
    """The node over one open, writable world (see the module docstring).

    Args:
        kb: the open world.
        ros: :func:`semmap.ros.rospath.import_rospy`'s namespace (rospy initialised).
        log: where one-line notes go.
    """

    def __init__(self, kb: Any, ros: Any, log: TextIO = sys.stderr):
        self.kb, self.ros, self.log = kb, ros, log
        self.world = Path(kb.path)
        self.inbox: queue.Queue = queue.Queue()
        self.session = None
        self.sm = None
        self._latest: dict[str, Any] = {}
        self._detector = None
        self._last_follow = 0.0
        rp = ros.rospy
        self.markers_pub = rp.Publisher("/semmap/markers", ros.MarkerArray, queue_size=1, latch=True)
        self.reply_pub = rp.Publisher("/semmap/reply", ros.String, queue_size=20)
        self.goal_pub = rp.Publisher("/move_base_simple/goal", ros.PoseStamped, queue_size=5)
        rp.Subscriber("/map", ros.OccupancyGrid, lambda m: self.inbox.put(("map", m)), queue_size=2)
        rp.Subscriber("/semmap/command", ros.String, lambda m: self.inbox.put(("command", m.data)), queue_size=20)
        rp.Subscriber("/scan", ros.LaserScan, lambda m: self._newest("scan", m), queue_size=1)
        rp.Subscriber("/amcl_pose", ros.PoseWithCovarianceStamped, lambda m: self._newest("pose", m), queue_size=1)

    def _newest(self, kind: str, msg: Any) -> None:
        if kind not in self._latest:
            self.inbox.put((kind, None))
        self._latest[kind] = msg

    def say(self, text: str) -> None:
        print(f"semmap ros: {text}", file=self.log, flush=True)

    # -- the world
    def start(self) -> None:
        """Take the world as it is: a session when it is built, its markers published."""
        if (self.world / "map.yaml").is_file() and (self.world / "tags.yaml").is_file():
            self._start_session()
            if self.sm is None:  # no session (a map without areas): the markers still
                from semmap.cli_mapping import load_world_map
                self.sm = load_world_map(self.world)
            self.publish_markers()
        else:
            self.say(f"{self.world} has no map yet: waiting for one on /map")

    def _start_session(self) -> None:
        from semmap.robot import RobotSession
        try:
            if self.session is None:
                self.session = RobotSession(self.kb)
                self.session.on_goal = self.publish_goal
                self.say(self.session.start())
            else:
                self.session.attach(self.kb, changed=True)
            self.sm = self.session.sm
        except SemmapError as exc:  # a map without areas: markers, but no commands
            self.say(f"no robot session: {_line(exc)}")

    def on_map(self, msg: Any) -> None:
        """Rebuild the world when the map differs from the one it has."""
        import numpy as np
        from mapping.build import build_world_map
        from semmap.cli_mapping import write_world_map
        from semmap.ros.bag import occupancy_map_from_grid, yaw_of
        from semmap.ros.ingest import world_tags

        info, o = msg.info, msg.info.origin
        m = occupancy_map_from_grid(int(info.width), int(info.height), float(info.resolution),
                                    (o.position.x, o.position.y, yaw_of(o.orientation)), msg.data, "/map")
        old = self.sm.map if self.sm is not None else None
        if old is not None and old.occupancy.shape == m.occupancy.shape and old.origin == m.origin \
                and old.resolution == m.resolution and np.array_equal(old.occupancy, m.occupancy):
            return
        t0 = time.perf_counter()
        tags = self.sm.tags if self.sm is not None else world_tags(self.world)[0]
        sm = build_world_map(m, tags)
        write_world_map(self.kb, sm)
        built = time.perf_counter()
        self.sm = sm
        self.publish_markers()  # before the session takes the new map: RViz first
        published = time.perf_counter()
        self._detector = None
        self._start_session()
        self.say(f"map {m.width} x {m.height} at {m.resolution:.3f} m: rebuilt in {built - t0:.2f} s, "
                 f"markers published {1000 * (published - built):.0f} ms after")

    def publish_markers(self) -> None:
        from semmap.ros.markers import semantic_markers, to_marker_array
        if self.sm is not None:
            self.markers_pub.publish(to_marker_array(semantic_markers(self.sm), self.ros, self.ros.rospy.Time.now()))

    # -- commands, goals, following
    def on_command(self, text: str) -> None:
        """Carry the command out and publish the reply (and the markers, if it changed the map)."""
        if self.session is None:
            reply = "I have no map yet: publish one on /map." if self.sm is None else \
                "This map has no areas: I cannot take commands on it."
        else:
            before = self.session.sm
            try:
                reply = self.session.handle(text).reply
            except SemmapError as exc:
                reply = _line(exc)
            if self.session.sm is not before:
                self.sm = self.session.sm
                self.publish_markers()
        self.reply_pub.publish(self.ros.String(data=reply))

    def publish_goal(self, pose: tuple[float, ...]) -> None:
        """A goal for move_base, in the map frame."""
        msg = self.ros.PoseStamped()
        msg.header.frame_id = "map"
        msg.header.stamp = self.ros.rospy.Time.now()
        msg.pose.position.x, msg.pose.position.y = float(pose[0]), float(pose[1])
        yaw = float(pose[2]) if len(pose) > 2 else 0.0
        msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2.0), math.cos(yaw / 2.0)
        self.goal_pub.publish(msg)

    def robot_pose(self) -> tuple[float, float, float]:
        """The localiser's pose when one came, else where the session has the robot."""
        from semmap.ros.bag import yaw_of
        msg = self._latest.get("pose")
        if msg is not None:
            p = msg.pose.pose
            return (p.position.x, p.position.y, yaw_of(p.orientation))
        sim = self.session.sim
        return (sim.x, sim.y, sim.theta)

    def on_scan(self, msg: Any) -> None:
        """While following: a goal short of the person the scan shows."""
        from perception.camera import Pose2D
        from perception.people import DistanceMap, LaserScan, PersonDetector

        if self.session is None or not self.session.following:
            return
        now = time.monotonic()
        if now - self._last_follow < _FOLLOW_PERIOD:
            return
        if self._detector is None:
            m = self.session.sm.map
            self._detector = PersonDetector(DistanceMap.from_grid(m.occupied, m.resolution, m.origin))
        try:
            scan = LaserScan(list(msg.ranges), msg.angle_min, msg.angle_increment, msg.range_min, msg.range_max)
        except SemmapError as exc:
            self.say(f"/scan: {_line(exc)}")
            return
        x, y, th = self.robot_pose()
        person = self._detector.detect(scan, Pose2D(x, y, th))
        if person is None:
            return
        heading = math.atan2(person.y - y, person.x - x)
        keep = max(0.0, person.distance - _FOLLOW_DISTANCE)
        self._last_follow = now
        self.publish_goal((x + keep * math.cos(heading), y + keep * math.sin(heading), heading))

    # -- the loop
    def handle(self, kind: str, payload: Any) -> None:
        """One message of the inbox; bad input is said on one line and dropped."""
        try:
            if kind == "map":
                self.on_map(payload)
            elif kind == "command":
                self.on_command(payload)
            elif kind == "scan":
                self.on_scan(self._latest.pop("scan"))
            elif kind == "pose":
                pass  # kept in _latest for robot_pose()
        except SemmapError as exc:
            self.say(f"{kind}: {_line(exc)}")

    def spin(self) -> None:
        """Work through the inbox until ROS shuts down."""
        rp = self.ros.rospy
        while not rp.is_shutdown():
            try:
                kind, payload = self.inbox.get(timeout=0.1)
            except queue.Empty:
                continue
            self.handle(kind, payload)


def _line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


def run_node(world: Path, *, name: str = "semmap", log: TextIO = sys.stderr) -> int:
    """``semmap ros``: check ROS and the master, open the world, run the node.

    Raises:
        RosError: rospy missing or no master; KBError: no world at ``world``.
    """
    import argparse

    from semmap.cli_common import open_world

    ros = import_rospy()
    check_master(ros)
    with open_world(argparse.Namespace(world=str(world))) as kb:
        ros.rospy.init_node(name, anonymous=False, disable_rosout=False)
        node = SemmapNode(kb, ros, log)
        node.start()
        node.say(f"node {ros.rospy.get_name()} on {ros.rosgraph.get_master_uri()}, world {world}: ready")
        node.spin()
    return 0
