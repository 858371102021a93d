"""Generate the bundled RGB-D frames of the office example: the laser dot on the emergency door.

The office's ``scene.yaml`` has ``emergencyDoor1`` (EmergencyDoor, green, 1.2 x 0.15 x
2.1 m) on the east wall of the hall at (24.5, 10.5), facing west, not yet in the map.
This script ray-casts that corner of the hall with :mod:`sim.synth` from the robot at
(22.0, 10.5, 0.0) (facing east, 2.4 m from the door; Kinect at 1.0 m, level) and writes,
at 320 x 240 (the Kinect's field of view, half its resolution, to keep them small):

- ``office/frames/dot.png`` + ``office/frames/dot_depth.png``: the colour frame with the green laser
  dot on the door, and its registered depth (16-bit PNG, millimetres, 0 = none);
- ``office/frames/bg1.png`` .. ``bg3.png``: the same view before the dot appeared.

Seeded: the same files every run.  Run once, from the checkout::

    .venv/bin/python examples/make_frames.py [--out DIR]

and tag the door with (``semmap init -w world --example office`` copies the frames into
``world/examples/frames``)::

    semmap tag -w world --rgb world/examples/frames/dot.png --depth world/examples/frames/dot_depth.png \
        --pose 22.0,10.5,0.0 --background world/examples/frames/bg1.png ... --yes "this is the emergency door"
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from perception.camera import KINECT_V1, CameraMount, Pose2D, optical_to_map_matrix, save_depth_png  # noqa: E402
from sim.synth import Box, DotTruth, Render, Scene, make_frame, render  # noqa: E402

ROBOT = Pose2D(22.0, 10.5, 0.0)
"""Where the robot stands when the user points (the pose ``semmap tag --pose`` is given)."""
DOT_POINT = (24.39, 10.62, 1.15)
"""Where the laser hits the door's face (map frame, metres)."""
WALL = (190.0, 195.0, 200.0)
SIZE = (320, 240)
NOISE = 1.0
"""Colour sensor noise (grey levels; the generator's default is 2.5): lower keeps the PNGs small."""


def hall_corner() -> Scene:
    """The east wall of the office's hall with emergencyDoor1, an exit sign and a lamp."""
    west = math.pi  # the way the east wall and the door face
    boxes = (
        Box("Wall", 24.5, 10.5, west, (12.0, 0.15, 2.7), WALL),
        Box("Wall", 19.5, 12.5, -math.pi / 2, (10.0, 0.15, 2.7), WALL),
        Box("EmergencyDoor", 24.4, 10.5, west, (1.2, 0.06, 2.1), (70.0, 140.0, 55.0)),
        Box("ExitSign", 24.36, 10.5, west, (0.35, 0.04, 0.15), (175.0, 255.0, 185.0), z=2.2, emissive=True),
        Box("Lamp", 23.5, 10.5, 0.0, (0.6, 0.6, 0.04), (250.0, 255.0, 255.0), z=2.65, emissive=True),
    )
    return Scene(boxes=boxes, ceiling=2.7, light=(23.5, 10.5, 2.6), texture_seed=3)


def dot_at(r: Render, point_map: tuple[float, float, float]) -> DotTruth:
    """The dot where the laser hits ``point_map`` (a visible point of the view)."""
    inv = np.linalg.inv(optical_to_map_matrix(r.mount, r.pose))
    u, v = r.camera.project(tuple(inv[:3, :3] @ np.asarray(point_map) + inv[:3, 3]))
    row, col = int(round(v)), int(round(u))
    hit = int(r.hit[row, col])
    return DotTruth(u=u, v=v, point_map=point_map, normal_map=tuple(float(c) for c in r.normal[row, col]),
                    box=hit, cls=r.scene.boxes[hit].cls if hit >= 0 else "")


def write_frames(out: Path, seed: int = 19) -> list[Path]:
    """Write the dot frame, its depth and three background frames into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    view = render(hall_corner(), ROBOT, CameraMount(), KINECT_V1.scaled(*SIZE))
    rng = np.random.default_rng(seed)
    written = []
    for i in range(1, 4):
        path = out / f"bg{i}.png"
        cv2.imwrite(str(path), make_frame(view, rng, noise=NOISE).bgr, [cv2.IMWRITE_PNG_COMPRESSION, 9])
        written.append(path)
    frame = make_frame(view, rng, dot_at(view, DOT_POINT), noise=NOISE)
    cv2.imwrite(str(out / "dot.png"), frame.bgr, [cv2.IMWRITE_PNG_COMPRESSION, 9])
    save_depth_png(out / "dot_depth.png", frame.depth)
    return written + [out / "dot.png", out / "dot_depth.png"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "office" / "frames",
                    help="folder for the frames (default: the package's examples/office/frames)")
    for path in write_frames(ap.parse_args().out):
        print(f"{path}  {path.stat().st_size // 1024} KB")


if __name__ == "__main__":
    main()
