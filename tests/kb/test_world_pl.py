"""The plunit tests of kb/world.pl, run from pytest so CI sees them."""

import shutil
import subprocess
from pathlib import Path

KB = Path(__file__).resolve().parents[2] / "kb"


def test_world_plunit_suite_passes():
    swipl = shutil.which("swipl")
    assert swipl, "swipl is not on PATH: run `make install`"
    run = subprocess.run(
        [swipl, "-g", "load_test_files([]), run_tests", "-t", "halt", str(KB / "world.pl")],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert "All" in run.stderr + run.stdout and "passed" in run.stderr + run.stdout
