import math

from mapping.objects import approach_pose, footprint, footprint_pixels
from mapping.planning import navigable
from mapping.tags import ObjectTag

from ._maps import two_rooms


def test_footprint_vertices_follow_pose_and_size():
    o = ObjectTag("desk1", "Desk", 2.0, 1.0, math.pi / 2, (2.0, 1.0, 0.7))
    xs = sorted(round(v[0], 6) for v in footprint(o).vertices)
    ys = sorted(round(v[1], 6) for v in footprint(o).vertices)
    assert xs == [1.0, 1.0, 3.0, 3.0]          # width 2 m across the facing direction
    assert ys == [0.5, 0.5, 1.5, 1.5]          # depth 1 m along it


def test_footprint_pixels_cover_its_area():
    m = two_rooms()
    o = ObjectTag("rug1", "Rug", 2.0, 2.0, 0.3, (1.0, 0.5, 0.01))
    rr, cc = footprint_pixels(footprint(o), m)
    assert abs(rr.size * 0.05 ** 2 - 0.5) < 0.08


def test_approach_is_free_in_front_and_faces_the_object():
    m = two_rooms()
    nav = navigable(m, 0.2)
    o = ObjectTag("cabinet1", "Cabinet", 2.0, 4.5, -math.pi / 2, (1.0, 0.5, 1.8))   # against the north wall
    x, y, th = approach_pose(o, m, nav, 0.2)
    assert nav[m.world_to_pixel(x, y)]
    assert y < 4.5 - 0.25 - 0.2 and abs(x - 2.0) < 1e-6
    assert abs(math.atan2(math.sin(th - math.pi / 2), math.cos(th - math.pi / 2))) < 1e-6


def test_approach_never_lands_behind_a_wall():
    m = two_rooms(door_open=False)
    nav = navigable(m, 0.2)
    # a picture on the west face of the middle wall, facing west (pi): front is the west room
    o = ObjectTag("painting1", "Painting", 4.85, 4.0, math.pi, (0.8, 0.05, 0.6))
    x, _, _ = approach_pose(o, m, nav, 0.2)
    assert x < 4.85
