"""Shared scenes for the perception tests: generated, deterministic, small."""

from __future__ import annotations

import math

import numpy as np

from perception.camera import CameraMount, KINECT_V1, Pose2D, optical_to_map_matrix
from sim.synth import Box, DotTruth, Scene

DOOR = Box("EmergencyDoor", 0.3, 2.44, -math.pi / 2, (1.2, 0.08, 2.1), (50.0, 50.0, 160.0))
WALL_COLOUR = (190.0, 195.0, 200.0)


def office_corner() -> Scene:
    """A wall 2.5 m ahead with an emergency door, a sunlit window, a lamp, an exit
    sign, a pale green monitor and a green plant: every distractor of the issue."""
    boxes = (
        Box("Window", -1.6, 2.5, -math.pi / 2, (1.0, 0.14, 1.2), (245.0, 255.0, 240.0), z=0.9,
            emissive=True, has_depth=False),
        Box("Wall", 0.0, 2.5, -math.pi / 2, (8.0, 0.1, 2.7), WALL_COLOUR),
        Box("Wall", -3.0, 1.0, 0.0, (4.0, 0.1, 2.7), WALL_COLOUR),
        Box("Wall", 3.0, 1.0, math.pi, (4.0, 0.1, 2.7), WALL_COLOUR),
        DOOR,
        Box("Lamp", 0.0, 1.5, 0.0, (0.6, 0.6, 0.04), (250.0, 255.0, 255.0), z=2.65, emissive=True),
        Box("ExitSign", 0.3, 2.43, -math.pi / 2, (0.35, 0.04, 0.15), (175.0, 255.0, 185.0), z=2.15,
            emissive=True),
        Box("Monitor", 1.4, 1.8, -math.pi / 2, (0.5, 0.05, 0.32), (195.0, 248.0, 200.0), z=0.9, emissive=True),
        Box("GreenThing", -0.9, 1.6, 0.3, (0.3, 0.3, 0.8), (40.0, 180.0, 50.0), glossy=True),
        Box("Cabinet", 1.5, 2.2, -math.pi / 2, (0.8, 0.45, 1.0), (175.0, 175.0, 175.0), glossy=True),
    )
    return Scene(boxes=boxes, ceiling=2.7, light=(0.0, 1.0, 2.6), texture_seed=7)


ROBOT = Pose2D(0.0, 0.0, math.pi / 2)
MOUNT = CameraMount(x=0.1, z=1.0, pitch=0.1)


def dot_at(r, point_map: tuple[float, float, float]) -> DotTruth:
    """The dot the generator draws where the laser hits ``point_map`` (must be visible)."""
    m = optical_to_map_matrix(r.mount, r.pose)
    inv = np.linalg.inv(m)
    p = inv[:3, :3] @ np.asarray(point_map) + inv[:3, 3]
    u, v = KINECT_V1.project(tuple(p))
    hit = int(r.hit[int(round(v)), int(round(u))])
    return DotTruth(u=u, v=v, point_map=tuple(point_map),
                    normal_map=tuple(float(c) for c in r.normal[int(round(v)), int(round(u))]),
                    box=hit, cls=r.scene.boxes[hit].cls if hit >= 0 else "")


