"""Benchmark of the robot part: the tour, the incremental map update, following, the dot.

Figures, each against a baseline measured in the same run:

* tour: the office tour on the simulated robot vs the same script through the
  language part's reporting executor (no motion, no perception, no KB writes);
* update: adding one tagged object incrementally (``mapping.build.add_object``)
  vs rebuilding the whole semantic map with it (``build_world_map``);
* follow: simulated seconds per wall-clock second while following a person
  through a door (the real-time factor);
* pose: error of the tagged object's position measured from the dot (segmentation
  + surface normal + the class's depth) vs taking the dot's own point as the
  object's position, over the office scene's objects seen from several places.

Ends with one JSON line of all figures.
"""

from __future__ import annotations

import io
import json
import math
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from kb.store import WorldKB  # noqa: E402
from mapping.build import add_object, build_world_map  # noqa: E402
from semmap.cli_mapping import init_example, load_world_map  # noqa: E402
from semmap.cli_robot import run_script, script_lines  # noqa: E402
from semmap.dialogue import Dialogue  # noqa: E402
from semmap.robot import RobotSession  # noqa: E402
from sim.robot import SimError, SimRobot, load_scene  # noqa: E402


def _tour(tmp: Path) -> dict:
    world = tmp / "tour"
    init_example(world, "office")
    lines = list(script_lines(ROOT / "examples" / "office" / "tour.txt"))
    base = tmp / "base"
    shutil.copytree(world, base)
    t = time.perf_counter()
    with WorldKB.open(base, readonly=True) as kb:
        d = Dialogue(kb)
        for line in lines:
            if not line.startswith(("[", "?-")):
                d.handle(line)
    t_base = time.perf_counter() - t
    t = time.perf_counter()
    with WorldKB.open(world) as kb:
        s = RobotSession(kb)
        run_script(s, lines, out=io.StringIO())
        metres = s.sim.odometer
        sim_seconds = s.sim.clock
    t_robot = time.perf_counter() - t
    return {"tour_lines": len(lines), "tour_robot_s": round(t_robot, 3), "tour_reporting_s": round(t_base, 3),
            "tour_ratio": round(t_robot / t_base, 1), "tour_metres": round(metres, 1),
            "tour_sim_s": round(sim_seconds, 1)}


def _update(tmp: Path) -> dict:
    world = tmp / "tour"
    sm = load_world_map(world)
    scene = {o.name: o for o in load_scene(ROOT / "examples" / "office" / "scene.yaml")}
    tag = scene["printer1"]
    n = 5
    t = time.perf_counter()
    for _ in range(n):
        add_object(sm, tag)
    t_inc = (time.perf_counter() - t) / n
    t = time.perf_counter()
    for _ in range(n):
        build_world_map(sm.map, sm.tags.with_object(tag), robot_radius=sm.robot_radius)
    t_full = (time.perf_counter() - t) / n
    return {"update_incremental_ms": round(1000 * t_inc, 1), "update_rebuild_ms": round(1000 * t_full, 1),
            "update_speedup": round(t_full / t_inc, 1)}


def _follow(tmp: Path) -> dict:
    sm = load_world_map(tmp / "tour")
    n = sm.topology.nodes[sm.dynamic_node("corridor")]
    robot = SimRobot(sm, (n["x"], n["y"], math.pi))
    robot.spawn_person()
    robot.walk_person((13.5, 3.0))
    t = time.perf_counter()
    r = robot.follow()
    wall = time.perf_counter() - t
    return {"follow_sim_s": r.seconds, "follow_wall_s": round(wall, 3), "follow_realtime_factor": round(r.seconds / wall, 1),
            "follow_metres": r.distance, "follow_detection_rate": round(r.detections / max(r.steps, 1), 3),
            "follow_lost": r.lost}


def _pose(tmp: Path) -> dict:
    sm = load_world_map(tmp / "tour")
    scene = load_scene(ROOT / "examples" / "office" / "scene.yaml")
    sizes = {"Printer": (0.5, 0.45, 0.4), "FireExtinguisher": (0.2, 0.2, 0.6), "TrashBin": (0.3, 0.3, 0.45),
             "EmergencyDoor": (1.2, 0.08, 2.1)}
    errs, naive, theta_errs, fails = [], [], [], 0
    for obj in scene:
        for k, d in enumerate((1.4, 1.8, 2.2)):
            for da in (-0.35, 0.0, 0.35):
                vp = (obj.x + math.cos(obj.theta + da) * (d + obj.size[1] / 2),
                      obj.y + math.sin(obj.theta + da) * (d + obj.size[1] / 2))
                if not sm.navigable[sm.map.world_to_pixel(*vp)]:
                    continue
                robot = SimRobot(sm, (vp[0], vp[1], obj.theta + math.pi), [obj], seed=k)
                try:
                    obs = robot.look_at_dot(obj.name)
                    p = obs.object_pose(sizes.get(obj.type))
                except SimError:
                    fails += 1
                    continue
                errs.append(math.hypot(p.x - obj.x, p.y - obj.y))
                naive.append(math.hypot(obs.dot[0] - obj.x, obs.dot[1] - obj.y))
                theta_errs.append(abs(math.remainder(p.theta - obj.theta, 2 * math.pi)))
    mean = lambda v: sum(v) / len(v) if v else float("nan")  # noqa: E731
    return {"pose_views": len(errs), "pose_failures": fails, "pose_error_m": round(mean(errs), 3),
            "pose_dot_point_error_m": round(mean(naive), 3),
            "pose_error_ratio": round(mean(errs) / mean(naive), 3) if naive else None,
            "pose_theta_error_deg": round(math.degrees(mean(theta_errs)), 2)}


def main() -> None:
    tmp = Path(tempfile.mkdtemp(prefix="bench-robot-"))
    try:
        figures = {}
        figures.update(_tour(tmp))
        print(f"tour: {figures['tour_lines']} lines in {figures['tour_robot_s']} s on the robot "
              f"({figures['tour_metres']} m, {figures['tour_sim_s']} simulated s) vs "
              f"{figures['tour_reporting_s']} s reporting only: x{figures['tour_ratio']}")
        figures.update(_update(tmp))
        print(f"update: one object incrementally {figures['update_incremental_ms']} ms vs full rebuild "
              f"{figures['update_rebuild_ms']} ms: {figures['update_speedup']}x faster")
        figures.update(_follow(tmp))
        print(f"follow: {figures['follow_sim_s']} simulated s in {figures['follow_wall_s']} s "
              f"({figures['follow_realtime_factor']}x real time), detection rate {figures['follow_detection_rate']}")
        figures.update(_pose(tmp))
        print(f"pose: {figures['pose_views']} views ({figures['pose_failures']} failed): position error "
              f"{figures['pose_error_m']} m vs {figures['pose_dot_point_error_m']} m for the dot's own point "
              f"(ratio {figures['pose_error_ratio']}); theta error {figures['pose_theta_error_deg']} deg")
        print(json.dumps(figures))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
