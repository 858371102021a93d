"""Fixtures of the perception tests (scenes live in _scenes.py)."""

import pytest

from sim.synth import render
from tests.perception._scenes import MOUNT, ROBOT, office_corner


@pytest.fixture(scope="session")
def corner_render():
    """The office corner seen by the robot (rendered once: about a second)."""
    return render(office_corner(), ROBOT, MOUNT)
