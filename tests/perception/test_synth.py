import numpy as np

from sim.synth import make_frame, random_scene


def test_same_seed_gives_the_same_frame(corner_render):
    a = make_frame(corner_render, np.random.default_rng(5))
    b = make_frame(corner_render, np.random.default_rng(5))
    assert np.array_equal(a.bgr, b.bgr) and np.array_equal(a.depth, b.depth, equal_nan=True)


def test_frames_have_noise_and_missing_depth(corner_render):
    a = make_frame(corner_render, np.random.default_rng(5))
    b = make_frame(corner_render, np.random.default_rng(6))
    assert not np.array_equal(a.bgr, b.bgr)
    assert 0 < np.isnan(a.depth).mean() < 0.5


def test_random_scenes_differ_by_seed():
    s1, p1, _ = random_scene(1)
    s2, p2, _ = random_scene(2)
    assert s1 != s2 and p1 != p2
