"""Benchmark of semmap on a robot: ``semmap ingest`` and the live ``semmap ros`` node.

Figures, each against a baseline measured in the same run:

* ingest: a 60 s ROS 1 bag (10 Hz scans of 720 beams with a person in sight, 5 Hz
  odometry, 5 Hz /tf, one map) through ``semmap ingest`` (the command, progress on)
  vs the same work given directly (the detector on the same scans and poses, and
  ``build_world_map`` on the same map) -- the cost of reading the bag. Goal: <= 5 s.
* command: ``/semmap/command`` -> ``/semmap/reply`` round trips through a real roscore
  and the node process vs ``RobotSession.handle`` of the same commands in this
  process (a copy of the world) -- the node's overhead. Goal: <= 100 ms beyond.
* markers: the office example's MarkerArray built and published after a rebuild
  (in this process, on the same roscore), and end to end: a changed ``/map`` to the
  new markers received, minus this process's own rebuild of that map. Goal: <= 200 ms.

Timings are wall-clock medians on a shared machine: noisy under load.  Ends with one
JSON line of all figures.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from mapping.build import build_world_map  # noqa: E402
from mapping.tags import Tags  # noqa: E402
from perception.camera import Pose2D  # noqa: E402
from perception.people import DistanceMap, PersonDetector  # noqa: E402
from semmap.cli_mapping import init_example  # noqa: E402
from sim.bags import BagWriter, grid_data  # noqa: E402
from sim.synth import random_scan_scene, simulate_scan  # noqa: E402
from tests.ros._bags import office_map, scene_map  # noqa: E402
from tests.ros._master import Inbox, grid_message, publisher, roscore  # noqa: E402

SEMMAP = str(Path(sys.executable).with_name("semmap"))
COMMANDS = ["go to the phd room", "go to the lab", "go to the corridor", "go home", "go to the kitchen",
            "turn left", "go to the printer", "go to the phd room"]


def _ingest(tmp: Path) -> dict:
    scene, pose = random_scan_scene(6, max_people=1, clutter=True)
    rng = np.random.default_rng(0)
    bag = tmp / "run.bag"
    scans = []
    with BagWriter(bag, "ros1") as w:
        w.occupancy_grid("/map", 0.0, scene_map(scene))
        for k in range(300):
            t = 0.2 * k
            w.odometry("/odom", t, (pose.x, pose.y, pose.theta))
            w.transforms("/tf", t, [("map", "odom", (0.0, 0.0, 0.0))])
        for k in range(600):
            scan = simulate_scan(scene, pose, rng)[0]
            scans.append(scan)
            w.laser_scan("/scan", 0.1 * k, scan, frame="base_link")
    world = tmp / "ingest"
    subprocess.run([SEMMAP, "init", "-w", str(world)], check=True, capture_output=True)
    t = time.perf_counter()
    r = subprocess.run([SEMMAP, "ingest", "-w", str(world), str(bag), "--json"], capture_output=True, text=True)
    wall = time.perf_counter() - t
    if r.returncode:
        raise SystemExit(f"ingest failed: {r.stderr}")
    report = json.loads(r.stdout)
    progress_lines = len(r.stderr.splitlines())
    t = time.perf_counter()
    m = scene_map(scene)
    det = PersonDetector(DistanceMap.from_grid(m.occupied, m.resolution, m.origin))
    for s in scans:
        det.candidates(s, Pose2D(pose.x, pose.y, pose.theta))
    build_world_map(m, Tags((), (), "tags"))
    direct = time.perf_counter() - t
    t = time.perf_counter()
    subprocess.run([SEMMAP, "query", "-w", str(world), "true"], check=True, capture_output=True)
    startup = time.perf_counter() - t
    return {"ingest_bag_s": round(report["duration"], 1), "ingest_messages": report["messages"],
            "ingest_wall_s": round(wall, 2), "ingest_cli_startup_s": round(startup, 2),
            "ingest_direct_s": round(direct, 2), "ingest_ratio": round(wall / direct, 2),
            "ingest_tracks": len(report["tracks"]), "ingest_progress_lines": progress_lines,
            "ingest_goal_met": wall <= 5.0}


def _session_times(world: Path) -> list[float]:
    from kb.store import WorldKB
    from semmap.robot import RobotSession
    out = []
    with WorldKB.open(world) as kb:
        session = RobotSession(kb)
        session.start()
        for text in COMMANDS:
            t = time.perf_counter()
            session.handle(text)
            out.append(time.perf_counter() - t)
    return out


def _node(tmp: Path) -> dict:
    from semmap.ros.markers import semantic_markers, to_marker_array
    from semmap.cli_mapping import load_world_map

    base = tmp / "office"
    init_example(base, "office")
    session_world = tmp / "session"
    shutil.copytree(base, session_world)
    session = _session_times(session_world)
    node_world = tmp / "node"
    shutil.copytree(base, node_world)
    with roscore(tmp / "ros_home", "semmap_bench") as (env, ros):
        markers = Inbox(ros, "/semmap/markers", ros.MarkerArray)
        replies = Inbox(ros, "/semmap/reply", ros.String)
        t = time.perf_counter()
        log = open(tmp / "node.log", "w")
        proc = subprocess.Popen([SEMMAP, "ros", "-w", str(node_world)], env=env, stdout=log, stderr=subprocess.STDOUT)
        try:
            markers.wait(timeout=180)
            startup = markers.times[0] - t
            cmd = publisher(ros, "/semmap/command", ros.String)
            trips = []
            for k, text in enumerate(COMMANDS, start=1):
                t = time.perf_counter()
                cmd.publish(ros.String(data=text))
                replies.wait(k, timeout=60)
                trips.append(replies.times[k - 1] - t)
            # markers: in this process, after a rebuild of the office map
            sm = load_world_map(base)
            own = ros.rospy.Publisher("/semmap/bench_markers", ros.MarkerArray, queue_size=1, latch=True)
            pub_times = []
            for _ in range(5):
                t = time.perf_counter()
                own.publish(to_marker_array(semantic_markers(sm), ros, ros.rospy.Time.now()))
                pub_times.append(time.perf_counter() - t)
            # end to end: a changed /map to the node's new markers, minus our own rebuild of it
            m = office_map()
            data = grid_data(m).reshape(m.height, m.width).copy()
            data[60:64, 100:104] = 100
            grid = grid_message(ros, m, data)
            mp = publisher(ros, "/map", ros.OccupancyGrid, latch=True)
            t = time.perf_counter()
            mp.publish(grid)
            markers.wait(2, timeout=180)
            end_to_end = markers.times[1] - t
        finally:
            proc.terminate()
            proc.wait(timeout=30)
            log.close()
    said = re.search(r"markers published (\d+) ms after", (tmp / "node.log").read_text())
    rebuild = _rebuild_time(tmp, data, m)
    overhead = statistics.median(trips) - statistics.median(session)
    return {"node_startup_s": round(startup, 2), "command_roundtrip_ms": round(1000 * statistics.median(trips), 1),
            "command_session_ms": round(1000 * statistics.median(session), 1),
            "command_overhead_ms": round(1000 * overhead, 1), "command_goal_met": overhead <= 0.1,
            "markers": len(to_marker_array(semantic_markers(sm), ros, ros.rospy.Time(0)).markers),
            "markers_publish_ms": round(1000 * statistics.median(pub_times), 1),
            "map_to_markers_s": round(end_to_end, 2), "rebuild_direct_s": round(rebuild, 2),
            "markers_after_rebuild_ms": round(1000 * max(0.0, end_to_end - rebuild), 1),
            "node_markers_after_rebuild_ms": int(said.group(1)) if said else None,
            "markers_goal_met": bool(said) and int(said.group(1)) <= 200}


def _rebuild_time(tmp: Path, data: np.ndarray, m) -> float:
    """This process's own rebuild of the changed map into a world (what the node does first)."""
    from kb.store import WorldKB
    from mapping.tags import load_tags
    from semmap.cli_mapping import write_world_map
    from semmap.ros.bag import occupancy_map_from_grid

    world = tmp / "rebuild"
    init_example(world, "office")
    t = time.perf_counter()
    new = occupancy_map_from_grid(m.width, m.height, m.resolution, m.origin, data.reshape(-1))
    with WorldKB.open(world) as kb:
        write_world_map(kb, build_world_map(new, load_tags(world / "tags.yaml")))
    return time.perf_counter() - t


def main() -> None:
    tmp = Path(tempfile.mkdtemp(prefix="bench-ros-"))
    try:
        f = _ingest(tmp)
        print(f"ingest: a {f['ingest_bag_s']} s bag ({f['ingest_messages']} messages) in {f['ingest_wall_s']} s "
              f"(command start-up {f['ingest_cli_startup_s']} s, {f['ingest_progress_lines']} progress lines) vs "
              f"{f['ingest_direct_s']} s for the same work given directly: x{f['ingest_ratio']}; "
              f"{f['ingest_tracks']} person tracks; goal <= 5 s {'met' if f['ingest_goal_met'] else 'MISSED'}")
        f.update(_node(tmp))
        print(f"node: start-up {f['node_startup_s']} s; a command to its reply {f['command_roundtrip_ms']} ms vs "
              f"{f['command_session_ms']} ms in the session itself: {f['command_overhead_ms']} ms beyond "
              f"(goal <= 100 ms {'met' if f['command_goal_met'] else 'MISSED'})")
        print(f"markers: {f['markers']} markers of the office built and published in {f['markers_publish_ms']} ms "
              f"here; the node published them {f['node_markers_after_rebuild_ms']} ms after its rebuild "
              f"(goal <= 200 ms {'met' if f['markers_goal_met'] else 'MISSED'}); a changed /map to new markers "
              f"{f['map_to_markers_s']} s end to end, {f['rebuild_direct_s']} s of it the rebuild "
              f"(done here: {f['markers_after_rebuild_ms']} ms left)")
        print(json.dumps(f))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
