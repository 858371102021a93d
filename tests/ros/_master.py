"""A real roscore on loopback for the ROS tests and bench/ros.py, and a topic inbox."""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import threading
import time
from pathlib import Path
from typing import Iterator

ROS_VARS = ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME", "ROS_LOG_DIR")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def roscore(home: Path, node_name: str = "semmap_test") -> Iterator[tuple[dict, object]]:
    """Start ``roscore`` on a free 127.0.0.1 port, set ROS_MASTER_URI (and ROS_HOME) in
    this process while it runs, init a rospy node here; yields (the environment for child
    processes, :func:`semmap.ros.rospath.import_rospy`'s namespace).  Stops it after."""
    from semmap.ros.rospath import import_rospy

    port = free_port()
    env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1",
           "ROS_HOME": str(home), "ROS_LOG_DIR": str(home / "log")}
    core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    saved = {k: os.environ.get(k) for k in ROS_VARS}
    os.environ.update({k: env[k] for k in ROS_VARS})
    try:
        ros = import_rospy()
        deadline = time.monotonic() + 30
        while not ros.rosgraph.is_master_online():
            if core.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError("roscore did not start")
            time.sleep(0.2)
        ros.rospy.init_node(node_name, anonymous=True, disable_signals=True)
        yield env, ros
    finally:
        os.killpg(core.pid, 15)
        core.wait(timeout=20)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class Inbox:
    """The messages a topic brings, gathered by a rospy subscriber, with arrival times."""

    def __init__(self, ros, topic, typ):
        self.items, self.times, self.cond = [], [], threading.Condition()
        self.sub = ros.rospy.Subscriber(topic, typ, self._add)

    def _add(self, msg):
        with self.cond:
            self.items.append(msg)
            self.times.append(time.perf_counter())
            self.cond.notify_all()

    def wait(self, n=1, timeout=60.0):
        """The n-th message (1-based), waiting up to ``timeout`` seconds for it."""
        with self.cond:
            if not self.cond.wait_for(lambda: len(self.items) >= n, timeout):
                raise AssertionError(f"no message {n} on {self.sub.name} in {timeout} s")
            return self.items[n - 1]


def publisher(ros, topic, typ, latch=False, timeout=20.0):
    """A publisher, once some subscriber is connected to it (or after ``timeout``)."""
    pub = ros.rospy.Publisher(topic, typ, queue_size=5, latch=latch)
    deadline = time.monotonic() + timeout
    while pub.get_num_connections() == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    return pub


def grid_message(ros, m, data=None):
    """A rospy ``nav_msgs/OccupancyGrid`` of map ``m`` (``data``: other cells, bottom row first)."""
    from sim.bags import grid_data
    grid = ros.OccupancyGrid()
    grid.header.frame_id = "map"
    grid.info.width, grid.info.height, grid.info.resolution = m.width, m.height, m.resolution
    grid.info.origin.position.x, grid.info.origin.position.y = m.origin[:2]
    grid.info.origin.orientation.w = 1.0
    grid.data = (grid_data(m) if data is None else data).reshape(-1).tolist()
    return grid
