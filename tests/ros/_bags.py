"""Small recordings for the ROS tests, written with rosbags' writers (sim.bags)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from mapping.occupancy import OccupancyMap, from_image, load_map
from semmap.cli_mapping import EXAMPLES_DIR
from sim.bags import BagWriter

MAP_ODOM = (0.4, -0.2, 0.05)   # the localiser's correction: map -> odom


def bag_path(folder: Path, fmt: str, name: str = "run") -> Path:
    """Where a bag of ``fmt`` goes: a .bag file for ROS 1, a folder for ROS 2."""
    return folder / (f"{name}.bag" if fmt == "ros1" else name)


def office_map() -> OccupancyMap:
    return load_map(EXAMPLES_DIR / "office" / "map.yaml")


def odom_poses(n: int = 15) -> list[tuple[float, tuple[float, float, float]]]:
    """(t, pose in the odom frame) at 5 Hz: along the office corridor, turning a little."""
    return [(0.2 * k, (2.0 + 0.25 * k, 1.2, 0.02 * k)) for k in range(n)]


def in_map(pose: tuple[float, float, float]) -> tuple[float, float, float]:
    """An odometry pose in the map frame, through MAP_ODOM."""
    ox, oy, oth = MAP_ODOM
    c, s = math.cos(oth), math.sin(oth)
    x, y, th = pose
    return (ox + c * x - s * y, oy + s * x + c * y, oth + th)


def write_office_bag(path: Path, fmt: str) -> None:
    """The office map, /tf (map -> odom, and the laser's static mount), 5 Hz odometry."""
    with BagWriter(path, fmt) as bag:
        bag.transforms("/tf_static", 0.0, [("base_link", "base_laser", (0.1, 0.0, 0.0))])
        for t, pose in odom_poses():
            bag.odometry("/odom", t, pose)
            bag.transforms("/tf", t, [("map", "odom", MAP_ODOM)])
        bag.occupancy_grid("/map", 0.1, office_map())


def scene_map(scene) -> OccupancyMap:
    """The scan scene's mapped walls as a map_server map (free elsewhere)."""
    img = np.where(scene.occupied, 0, 254).astype(np.uint8)
    return from_image(img, resolution=scene.resolution, origin=scene.origin)
