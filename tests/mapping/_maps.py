"""Small synthetic maps and the example worlds, shared by the pipeline's tests."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from mapping.build import build_world_map
from mapping.occupancy import from_image, load_map
from mapping.tags import load_tags, parse_tags

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "data"


def two_rooms(door_open: bool = True):
    """A 10 m x 5 m map at 0.05 m/px: rooms west (x < 5) and east, a wall at x = 5 with a
    0.9 m doorway at y = 2.5 (closed when ``door_open`` is False)."""
    img = np.full((100, 200), 254, np.uint8)
    img[:3, :] = img[-3:, :] = 0
    img[:, :3] = img[:, -3:] = 0
    img[:, 98:102] = 0
    if door_open:
        img[41:59, 98:102] = 254          # rows 41..58 -> y 2.05 .. 2.95
    return from_image(img, resolution=0.05)


TWO_ROOM_TAGS = {
    "areas": [{"name": "west", "x": 2.0, "y": 2.5}, {"name": "east", "x": 8.0, "y": 2.5, "label": "east room"}],
    "objects": [
        {"name": "door1", "type": "Door", "x": 5.0, "y": 2.5, "theta": 0.0, "size": [0.9, 0.2, 2.0]},
        {"name": "desk1", "type": "Desk", "x": 2.0, "y": 4.0, "theta": -1.5708, "size": [1.2, 0.6, 0.75],
         "properties": {"color": "brown"}},
    ],
}


def two_rooms_map(doc=None, door_open: bool = True):
    return build_world_map(two_rooms(door_open), parse_tags(doc or TWO_ROOM_TAGS))


@lru_cache(maxsize=None)
def example(name: str):
    """(map, tags, semantic map) of a bundled example (built once per test session)."""
    m = load_map(EXAMPLES / name / "map.yaml")
    t = load_tags(EXAMPLES / name / "tags.yaml")
    return m, t, build_world_map(m, t)
