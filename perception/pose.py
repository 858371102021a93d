"""The tagged object's pose (x, y, theta) in the map frame, from its segmented surface.

theta is the direction the tagged surface faces: the horizontal part of its
outward normal (towards the camera), turned into the map frame by the camera
mount and the robot pose.  (x, y) is the centre of the object's footprint: the
centre of the segmented surface, moved back along the normal by half the
object's depth (the size the KB gives for its class).  A horizontal surface
(a table top) has no facing direction of its own; it is given the direction
towards the robot.

Examples:
    >>> round(math.degrees(normal_to_theta((0.0, -1.0, 0.0))))
    -90
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from perception.camera import CameraMount, Pose2D, optical_to_map_matrix
from perception.segment import Segment

__all__ = ["ObjectPose", "estimate_pose", "normal_to_theta", "angle_difference"]

_HORIZONTAL = 0.3  # a normal whose floor-plane part is shorter than this is "up"


@dataclass(frozen=True, slots=True)
class ObjectPose:
    """Where a tagged object is, in the map frame.

    Attributes:
        x, y: centre of the object's footprint (m).
        theta: direction its tagged surface faces (rad, CCW from the map's x).
        dot: the laser dot's 3D point (m).
        normal: the surface's outward unit normal.
        facing_known: False for a horizontal surface (theta then faces the robot).
    """

    x: float
    y: float
    theta: float
    dot: tuple[float, float, float]
    normal: tuple[float, float, float]
    facing_known: bool = True


def normal_to_theta(normal: tuple[float, float, float]) -> float:
    """The heading of a map-frame normal's horizontal part (radians, -pi..pi]."""
    return math.atan2(normal[1], normal[0])


def angle_difference(a: float, b: float) -> float:
    """``a - b`` wrapped to [-pi, pi)."""
    return (a - b + math.pi) % (2 * math.pi) - math.pi


def estimate_pose(segment: Segment, mount: CameraMount, robot: Pose2D,
                  size: tuple[float, float, float] | None = None) -> ObjectPose:
    """The object's map-frame pose from its surface seen by a camera on a robot at ``robot``.

    Args:
        segment: the grown surface (optical frame).
        mount: the camera's place on the robot.
        robot: the robot's pose when the frame was taken.
        size: (width, depth, height) of the object's class; its depth moves the
            centre behind the surface.  None: the surface's centre is the object's.
    """
    m = optical_to_map_matrix(mount, robot)
    rot, t = m[:3, :3], m[:3, 3]
    n = rot @ np.asarray(segment.normal)
    centre = rot @ np.asarray(segment.centroid) + t
    dot = rot @ np.asarray(segment.seed) + t
    horiz = math.hypot(n[0], n[1])
    if horiz >= _HORIZONTAL:
        theta = normal_to_theta(n)
        facing = True
        half_depth = (size[1] / 2) if size else 0.0
        x = centre[0] - math.cos(theta) * half_depth
        y = centre[1] - math.sin(theta) * half_depth
    else:
        theta = math.atan2(robot.y - centre[1], robot.x - centre[0])
        facing = False
        x, y = centre[0], centre[1]
    return ObjectPose(x=float(x), y=float(y), theta=float(theta),
                      dot=tuple(float(c) for c in dot), normal=tuple(float(c) for c in n),
                      facing_known=facing)
