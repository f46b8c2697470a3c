"""The drake-contact command: exit codes, files written, bad input rejected in one line."""

import base64
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from drake_contact.analysis import METRIC_KEYS
from drake_contact.cli import main


def cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "drake_contact.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )


def test_version():
    done = cli("--version")
    assert done.returncode == 0 and done.stdout.startswith("drake-contact ")


@pytest.mark.parametrize(
    "args, named",
    [
        (["run", "nosuch"], "scenario = 'nosuch'"),
        (["run", "planar", "--set", "modulation.rho=-1"], "modulation.rho = -1"),
        (["run", "planar", "--set", "modulation.bogus=1"], "key = 'modulation.bogus'"),
        (["run", "planar", "--set", "modulation.omega=fast"], "--set modulation.omega"),
        (["run", "planar", "--set", "duration"], "--set 'duration'"),
        (["run", "planar", "--set", "initial_position=[0.1, -0.5]"], "initial_position"),
        (["run", "planar", "--set", "controller.period=0.0035"], "controller.period"),
        (["run", "planar", "--scenario-file", "missing.yaml"], "--scenario-file"),
        (["run", "planar", "--no-modulation", "--compare"], "--compare"),
        (["run"], "scenario"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, named, tmp_path):
    done = cli(*args, "--output-dir", str(tmp_path / "out"), cwd=tmp_path)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and named in lines[0], done.stderr
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()  # rejected before any simulation


def test_run_writes_metrics_logs_scenario_and_plots(tmp_path):
    out = tmp_path / "run"
    code = main(["run", "planar", "--set", "duration=1.5", "--output-dir", str(out)])
    assert code == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert list(metrics) == list(METRIC_KEYS)
    assert metrics["scenario"] == "planar" and metrics["modulated"] is True
    assert metrics["sim_time"] == 1.5
    logs = np.load(out / "logs.npz")
    for key in ("t", "p_WT", "v_WT", "a_cmd", "phase", "gamma", "f_normal"):
        assert key in logs
    # One row per 5 ms controller tick over 1.5 s.
    assert logs["t"].shape[0] == pytest.approx(1.5 / 0.005 + 1, abs=1)
    assert "duration: 1.5" in (out / "scenario.yaml").read_text()
    assert (out / "trajectory.png").stat().st_size > 0 and (out / "normal.png").exists()


def test_scenario_file_and_set_override_in_order(tmp_path):
    file = tmp_path / "mine.yaml"
    file.write_text("duration: 0.2\nmodulation:\n  omega: 7.0\n")
    out = tmp_path / "o"
    code = main(
        ["run", "planar", "--scenario-file", str(file), "--set", "modulation.omega=8",
         "--output-dir", str(out)]
    )  # fmt: skip
    assert code == 0
    text = (out / "scenario.yaml").read_text()
    assert "omega: 8.0" in text and "duration: 0.2" in text and "rho: 0.1" in text


def test_compare_writes_both_cases(tmp_path):
    out = tmp_path / "cmp"
    assert (
        main(["run", "planar", "--compare", "--set", "duration=0.5", "--output-dir", str(out)]) == 0
    )
    both = json.loads((out / "comparison.json").read_text())
    assert both["modulated"]["modulated"] is True and both["identity"]["modulated"] is False
    assert (out / "modulated" / "metrics.json").exists()
    assert (out / "identity" / "logs.npz").exists()
    assert (out / "compare_trajectory.png").exists() and (out / "compare_normal.png").exists()


def test_html_replay_is_a_standalone_recording(tmp_path):
    out = tmp_path / "html"
    code = main(["run", "leave", "--html", "--set", "duration=0.3", "--output-dir", str(out)])
    assert code == 0
    html = (out / "replay.html").read_text()
    assert html.lstrip().startswith("<!DOCTYPE html>")
    # A static Meshcat page embeds its scene commands as base64 msgpack: the arm's geometry and
    # one animation (the recording), so it plays in a browser without a server.
    blobs = [
        base64.b64decode(b)
        for b in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    ]
    assert sum(b"set_animation" in b for b in blobs) == 1
    assert any(b"iiwa_link_7" in b for b in blobs)
