import io
import math

import cv2
import numpy as np
import pytest

from kb.store import WorldKB
from kb.terms import Var, term
from perception.camera import save_depth_png
from sim.synth import make_frame
from semmap.cli import main

from tests.perception._scenes import DOOR, dot_at


@pytest.fixture(scope="module")
def frames(corner_render, tmp_path_factory):
    """Background frames, a frame with the dot on the emergency door, one without."""
    d = tmp_path_factory.mktemp("frames")
    rng = np.random.default_rng(11)
    bgs = []
    for i in range(3):
        f = make_frame(corner_render, rng)
        cv2.imwrite(str(d / f"bg{i}.png"), f.bgr)
        bgs.append(str(d / f"bg{i}.png"))
    dot = make_frame(corner_render, rng, dot_at(corner_render, (0.4, 2.40, 1.0)))
    cv2.imwrite(str(d / "dot.png"), dot.bgr)
    save_depth_png(d / "dot_depth.png", dot.depth)
    none = make_frame(corner_render, rng)
    cv2.imwrite(str(d / "none.png"), none.bgr)
    save_depth_png(d / "none_depth.png", none.depth)
    return d, bgs


def _world(tmp_path):
    w = tmp_path / "world"
    assert main(["init", "-w", str(w)]) == 0
    return w


def _tag(w, frames, text="this is the emergency door", rgb="dot", extra=("--yes",)):
    d, bgs = frames
    argv = ["tag", "-w", str(w), "--rgb", str(d / f"{rgb}.png"), "--depth", str(d / f"{rgb}_depth.png"),
            "--pose", f"0,0,{math.pi / 2}", "--camera-height", "1.0", "--camera-tilt", "0.1",
            "--camera-x", "0.1"]
    for b in bgs:
        argv += ["--background", b]
    return main(argv + list(extra) + [text])


def _snapshot(w):
    return {p.name: p.read_bytes() for p in sorted(w.iterdir()) if p.is_file()}


def test_tag_adds_the_emergency_door_at_its_pose(tmp_path, frames, capsys):
    w = _world(tmp_path)
    assert _tag(w, frames) == 0
    assert "emergencyDoor1" in capsys.readouterr().out
    with WorldKB.open(w, readonly=True) as kb:
        ans = kb.query_one(term("object", "emergencyDoor1", term("pose", Var("X"), Var("Y"), Var("T")), Var("P")))
        assert ans is not None
        assert math.hypot(ans["X"] - DOOR.x, ans["Y"] - DOOR.y) < 0.1
        assert abs(ans["T"] + math.pi / 2) < math.radians(3)
        assert kb.ask(term("instance_of", "emergencyDoor1", "EmergencyDoor"))


def test_second_tag_of_the_class_gets_the_next_number(tmp_path, frames):
    w = _world(tmp_path)
    assert _tag(w, frames) == 0 and _tag(w, frames) == 0
    with WorldKB.open(w, readonly=True) as kb:
        assert kb.ask(term("instance_of", "emergencyDoor2", "EmergencyDoor"))


def test_no_dot_exits_2_and_leaves_the_world_as_it_was(tmp_path, frames, capsys):
    w = _world(tmp_path)
    before = _snapshot(w)
    assert _tag(w, frames, rgb="none") == 2
    assert "no laser dot" in capsys.readouterr().err
    assert _snapshot(w) == before


def test_a_sentence_that_is_not_a_categorization_exits_2(tmp_path, frames, capsys):
    w = _world(tmp_path)
    before = _snapshot(w)
    assert _tag(w, frames, text="go to the kitchen") == 2
    assert "not a categorization" in capsys.readouterr().err
    assert _snapshot(w) == before


def test_a_class_the_taxonomy_lacks_exits_2(tmp_path, frames, capsys):
    w = _world(tmp_path)
    assert _tag(w, frames, text="this is the flux capacitor") == 2
    assert "flux capacitor" in capsys.readouterr().err


def test_declining_the_confirmation_adds_nothing(tmp_path, frames, monkeypatch):
    w = _world(tmp_path)
    before = _snapshot(w)
    monkeypatch.setattr("sys.stdin", io.StringIO("n\n"))
    assert _tag(w, frames, extra=()) == 0
    assert _snapshot(w) == before
