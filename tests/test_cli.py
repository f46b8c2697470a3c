"""The drake-contact command: exit codes, files written, bad input rejected in one line."""

import base64
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from drake_contact.cli import main
from drake_contact.metrics.analysis import METRIC_KEYS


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
        (["run", "planar", "--scenario-file", "broken.yaml"], "--scenario-file = 'broken.yaml'"),
        (["run", "planar", "--set", "contact_point=[-0.3,0.2]"], "contact_point"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, named, tmp_path):
    """End to end, in a process of its own: what a user sees (``BAD_INPUTS`` runs in-process)."""
    (tmp_path / "broken.yaml").write_text("modulation: {rho: [0.1,\n")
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


@pytest.mark.slow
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


def _file(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


#: (arguments, text the one line must name). Files are written in tmp_path first (``{tmp}``).
BAD_INPUTS = [
    (["run", "nosuch"], "scenario = 'nosuch'"),
    (["run", "planar", "--set", "modulation.rho=-1"], "modulation.rho = -1"),
    (["run", "leave", "--set", "modulation.normal_limits=[0.2,0]"], "modulation.normal_limits"),
    (["run", "leave", "--set", "modulation.normal_limits=[0.2]"], "modulation.normal_limits"),
    (["assess", "leave", "--set", "initial_position_draw=grid"], "initial_position_draw"),
    (["run", "planar", "--set", "modulation.bogus=1"], "key = 'modulation.bogus'"),
    (["run", "planar", "--set", "modulation.omega=fast"], "--set modulation.omega"),
    (["run", "planar", "--set", "duration"], "--set 'duration'"),
    (["run", "planar", "--set", "initial_position=[0.1, -0.5]"], "initial_position"),
    (["run", "planar", "--set", "controller.period=0.0035"], "controller.period"),
    (["run", "planar", "--scenario-file", "missing.yaml"], "--scenario-file"),
    (["run", "planar", "--no-modulation", "--compare"], "--compare"),
    (["run"], "scenario"),
    (["run", "planar", "--scenario-file", "{tmp}/broken.yaml"], "--scenario-file"),
    (["run", "planar", "--scenario-file", "{tmp}/list.yaml"], "--scenario-file"),
    (["run", "planar", "--scenario-file", "{tmp}/unknown.yaml"], "bogus"),
    (["run", "planar", "--set", "contact_point=[-0.3,0.2]"], "contact_point = [-0.3, 0.2]"),
    (["run", "planar", "--set", "leave_point=[0.0,0.05]"], "leave_point"),
    (
        ["run", "planar", "--set", "leave_point=null", "--set", "stop_point=[0.0,-0.01]"],
        "stop_point",
    ),
    (["run", "leave", "--set", "contact_point=[0.45,0.0,0.31]"], "contact_point"),
    (
        ["run", "planar", "--no-modulation", "--set", "contact.hunt_crossley_dissipation=50"],
        "contact.hunt_crossley_dissipation = 50",
    ),
    (["run", "planar", "--set", "contact.preset=soft"], "contact.preset = 'soft'"),
    (["run", "planar", "--set", "plant.time_step=0"], "plant.time_step"),
    (
        ["run", "planar", "--set", "plant.discrete_contact_approximation=tamsi"],
        "plant.discrete_contact_approximation",
    ),
    (["run", "planar", "--set", "duration=-1"], "duration = -1"),
    (["run", "planar", "--set", "modulation.tangential=sideways"], "modulation.tangential"),
    (["run", "planar", "--set", "surface.normal=[0,0]"], "surface.normal"),
    (["run", "planar", "--set", "surface.shape=torus"], "surface.shape"),
    (["run", "planar", "--set", "nominal.target=[0.1]"], "nominal.target"),
    (["run", "planar", "--set", "sensing.delay=-0.1"], "sensing.delay"),
    (["run", "planar", "--set", "initial_position_range=[-1,0]"], "initial_position_range"),
    (["run", "planar", "--set", "surface_offset_range=[0.1,0.0]"], "surface_offset_range"),
    (["run", "planar", "--baseline", "bogus"], "--baseline"),
    (["assess", "planar", "--trials", "0"], "trials = 0"),
    (["assess", "planar", "--trials", "many"], "--trials"),
    (["assess", "planar", "--workers", "0"], "workers = 0"),
    (["assess", "planar", "--seed", "-1"], "seed = -1"),
    (["assess", "planar", "--dask", "tcp://127.0.0.1:1"], "dask_address = 'tcp://127.0.0.1:1'"),
    (["map", "planar", "--delta=abc"], "--delta"),
    (["map", "planar", "--trials-per-cell", "0"], "--trials-per-cell = 0"),
    (["restitution", "--preset", "soft"], "--preset = 'soft'"),
    (["restitution", "--time-step", "0"], "--time-step = 0.0"),
]


@pytest.mark.parametrize("args, named", BAD_INPUTS)
def test_bad_input_table_is_one_line_exit_2_named_and_before_any_run(args, named, tmp_path, capfd):
    _file(tmp_path, "broken.yaml", "modulation: {rho: [0.1,\n")
    _file(tmp_path, "list.yaml", "- 1\n- 2\n")
    _file(tmp_path, "unknown.yaml", "bogus: 1\n")
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    if args[0] in ("run", "assess", "map") and len(args) > 1:
        args += ["--output-dir", str(tmp_path / "out")]
    try:
        code = main(args)
    except SystemExit as done:  # argparse's own errors
        code = done.code
    err = capfd.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and named in lines[0], err
    assert "Traceback" not in err
    assert not (tmp_path / "out").exists()  # rejected before any simulation


def test_the_table_holds_at_least_30_bad_inputs():
    assert len(BAD_INPUTS) >= 30


def test_an_unreachable_dask_scheduler_is_refused_within_its_timeout(tmp_path, capfd):
    import time

    from drake_contact.studies.dask_runs import DASK_CONNECT_TIMEOUT

    start = time.monotonic()
    code = main(["assess", "planar", "--dask", "tcp://127.0.0.1:1", "--output-dir", str(tmp_path)])
    assert code == 2
    # The timeout is the connection's; what runs before it is the scenario's load.
    assert time.monotonic() - start < DASK_CONNECT_TIMEOUT + 10.0
    assert "within 5 s" in capfd.readouterr().err


def test_a_preset_named_by_set_writes_its_values_into_the_scenario():
    from drake_contact.scenario import CONTACT_PRESETS, load_setup

    # Before: the dumped scenario held the elastic defaults while the damped values ran.
    contact = load_setup("planar", overrides=["contact.preset=damped"]).scenario.contact
    for key, value in CONTACT_PRESETS["damped"].items():
        assert getattr(contact, key) == value


def test_a_layer_naming_a_preset_resets_its_fields(tmp_path):
    from drake_contact.scenario import apply_overrides, load_setup

    file = tmp_path / "damped.yaml"
    file.write_text("contact: {preset: damped}\n")
    damped = load_setup("planar", scenario_file=file).scenario
    contact = damped.contact
    assert (contact.hunt_crossley_dissipation, contact.relaxation_time) == (50.0, 0.1)
    # A resolved scenario holds every field; naming another preset replaces them, nothing else.
    back = apply_overrides(damped, ["contact.preset=elastic"])
    assert back.contact == load_setup("planar").scenario.contact


@pytest.mark.slow
def test_an_explicit_dissipation_is_simulated_and_the_dumped_scenario_reruns_the_same(tmp_path):
    """``preset: custom`` with d = 50 s/m: the unmodulated touch differs from the elastic default's,
    and running the dumped scenario.yaml gives the same metrics (what is dumped is what ran)."""
    common = ["--no-modulation", "--set", "duration=1.2"]
    custom = ["--set", "contact.preset=custom",
              "--set", "contact.hunt_crossley_dissipation=50"]  # fmt: skip
    assert main(["run", "planar", *common, "--output-dir", str(tmp_path / "e")]) == 0
    assert main(["run", "planar", *common, *custom, "--output-dir", str(tmp_path / "d")]) == 0
    dumped = str(tmp_path / "d" / "scenario.yaml")
    assert (
        main(["run", "planar", "--scenario-file", dumped, "--output-dir", str(tmp_path / "r")]) == 0
    )

    def metrics(name):
        m = json.loads((tmp_path / name / "metrics.json").read_text())
        return {k: v for k, v in m.items() if k not in ("wall_time", "realtime_factor")}

    assert metrics("r") == metrics("d")
    assert metrics("d")["impacts"] >= 1  # the span holds the unmodulated touch
    assert metrics("d")["peak_normal_force"] != metrics("e")["peak_normal_force"]


@pytest.mark.slow
def test_compare_writes_the_baseline_into_a_folder_named_after_it(tmp_path):
    out = tmp_path / "cmp"
    args = ["run", "planar", "--compare", "--baseline", "slowdown", "--set", "duration=0.3"]
    assert main([*args, "--output-dir", str(out)]) == 0
    assert (out / "slowdown" / "metrics.json").exists() and not (out / "identity").exists()
    assert json.loads((out / "slowdown" / "metrics.json").read_text())["law"] == "slowdown"
