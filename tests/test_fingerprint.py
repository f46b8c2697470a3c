"""``tests/fingerprint.py``, the check that a change kept every number of every shipped scenario
(run before and after it): a run's fingerprint written by one process is found again by another,
and a change of the physics is found and named. On short runs of one scenario."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parent / "fingerprint.py"


def fingerprint(*args) -> subprocess.CompletedProcess:
    env = {**os.environ, "DRAKE_ALLOW_NETWORK": "meshcat"}
    return subprocess.run(
        [sys.executable, str(SCRIPT), *args], capture_output=True, text=True, env=env
    )


@pytest.mark.slow
def test_a_fingerprint_is_found_again_and_a_change_of_the_physics_is_named(tmp_path):
    file = str(tmp_path / "planar.json")
    short = ["--only", "planar", "--baseline", "--set", "duration=0.6"]
    assert fingerprint("write", file, *short).returncode == 0
    again = fingerprint("compare", file, *short)
    assert again.returncode == 0 and again.stdout.strip().endswith("identical"), again.stdout
    # The transition region's fade, a number of the law alone: M = I's run does not move.
    changed = fingerprint("compare", file, *short, "--set", "modulation.sigma=0.02")
    assert changed.returncode == 1
    assert "planar law logs.a_cmd" in changed.stdout
    assert "planar identity" not in changed.stdout
