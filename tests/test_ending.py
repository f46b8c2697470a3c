"""A run ends when its task has ended (``run.ending``), never before its metrics are final.

Each case runs twice: stopping at the task's end, and simulating on to ``duration``. Every metric
must be identical (the simulated and wall-clock times aside), and in the longer run nothing the
end claimed may be broken afterwards: no contact begins or ends, no phase changes, a tool at rest
stays at rest and a departed one stays off the true surface.
"""

import dataclasses

import numpy as np
import pytest

from drake_contact.law.integration import rk4_step
from drake_contact.law.nominal import LinearSecondOrderDS, expm
from drake_contact.metrics.analysis import contact_intervals
from drake_contact.run.ending import EndReason
from drake_contact.run.simulate import RunScenario, without_modulation
from drake_contact.scenario import load_setup

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow

#: Metrics that tell how long the run simulated or took, not what happened in its task.
RUN_LENGTH = {"sim_time", "wall_time", "realtime_factor"}

CASES = [
    # Its duration ends soon after its departure: a second more, to see nothing happen after.
    ("leave", False, ("duration=9.5",)),
    ("leave", True, ("duration=9.5",)),
    ("stop", False, ()),
    ("stop", True, ()),
    ("table1_leave", False, ()),
    ("table1_leave", True, ()),
    # The believed table 0.1 m above the true one: the descent below it, the touch, the slide.
    ("uncertain", False, ("surface_offset=-0.1", "duration=25")),
    ("uncertain", True, ("surface_offset=-0.1", "duration=25")),
    # Its slow touch (delta) and wipe end at about 23 s: a second more.
    ("fender", False, ("duration=25.5",)),
    ("fender", True, ("duration=25.5",)),
]


def _runs(name, baseline, overrides):
    out = []
    for enabled in ("true", "false"):
        setup = load_setup(name, overrides=[*overrides, f"ending.enabled={enabled}"])
        out.append(RunScenario(without_modulation(setup) if baseline else setup))
    return out


@pytest.mark.parametrize(
    "name, baseline, overrides",
    CASES,
    ids=[f"{n}-{'identity' if b else 'law'}" for n, b, _ in CASES],
)
def test_ending_early_changes_no_metric_and_nothing_happens_after(name, baseline, overrides):
    early, full = _runs(name, baseline, overrides)
    a, b = dataclasses.asdict(early.metrics), dataclasses.asdict(full.metrics)
    changed = {k: (a[k], b[k]) for k in a if k not in RUN_LENGTH and a[k] != b[k]}
    assert changed == {}
    end = early.metrics.task_end_time
    assert early.metrics.sim_time == pytest.approx(end)
    assert full.metrics.sim_time == pytest.approx(full.scenario.duration)
    reason = EndReason(early.metrics.end_reason)
    logs = full.logs
    tp, f = logs.t_plant, logs.f_normal_plant
    after = tp > end + 1e-9
    if reason is EndReason.DURATION:
        assert end == pytest.approx(full.scenario.duration)
        return
    assert after.sum() > 1000  # the longer run went on for more than a second of plant steps
    # No contact begins or ends after the end.
    touching = f > 1e-12
    assert touching[after].min() == touching[after].max() == touching[~after][-1]
    # No phase changes after the end.
    t, phase = logs.t, logs.phase
    assert np.unique(phase[t >= end - 1e-9]).size == 1
    clearance = full.scenario.ending.clearance
    if reason is EndReason.DEPARTED_CLEAR:
        assert not touching[after].any()
        # The predicted path kept its clearance; the arm's tracking may take some of it.
        assert logs.xn_plant[after].min() > 0.5 * clearance
    else:
        speed = np.linalg.norm(logs.v_WT_plant[after], axis=1)
        assert speed.max() < full.scenario.ending.rest_speed


def test_a_run_that_bounces_is_not_ended_in_its_rebound():
    """M = I on ``leave`` with its target 10 mm above the table rebounds off it and lands again:
    the end comes after that landing (the free path from the rebound reaches the table), and the
    hop is counted."""
    setup = without_modulation(load_setup("leave", overrides=["nominal.target=[0.45,0.0,0.31]"]))
    result = RunScenario(setup)
    intervals = contact_intervals(result.logs.f_normal_plant, 1e-12)
    assert len(intervals) >= 2 and result.metrics.hops >= 1
    assert result.metrics.task_end_time > result.logs.t_plant[intervals[1][0]]


def test_the_free_path_is_the_linear_ds_solution():
    """``LinearSecondOrderDS.free_path`` against a fine RK4 integration of the same DS, with a
    shifted target (the anchor's)."""
    ds = LinearSecondOrderDS(
        [[3.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 0.76]],
        [[2.25, 0.0, 0.0], [0.0, 2.25, 0.0], [0.0, -0.3, 0.9025]],
        [0.45, 0.0, 0.33],
    )
    x0, v0, shift = np.array([0.45, 0.25, 0.3]), np.array([0.0, 0.1, -0.02]), [0.0, 0.0, 0.002]
    path = ds.free_path(x0, v0, step=0.01, horizon=2.0, shift=shift)
    assert path.shape == (201, 3)
    shifted = LinearSecondOrderDS(ds.D, ds.K, ds.target + shift)
    x, v, h = x0.copy(), v0.copy(), 1e-4
    for _ in range(20000):
        x, v = rk4_step(shifted, x, v, h)
    assert np.abs(path[-1] - x).max() < 1e-12
    assert path[0] == pytest.approx(x0, abs=1e-15)


def test_expm_of_a_rotation_generator_and_a_nilpotent_matrix():
    theta = 2.5
    R = expm(np.array([[0.0, -theta], [theta, 0.0]]))
    assert R == pytest.approx(
        np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]]), abs=1e-14
    )
    N = np.array([[0.0, 7.0], [0.0, 0.0]])
    assert expm(N) == pytest.approx(np.eye(2) + N, abs=1e-14)


@pytest.mark.parametrize(
    "override, name",
    [
        ("ending.check_ticks=0", "ending.check_ticks"),
        ("ending.clearance=-0.001", "ending.clearance"),
        ("ending.rest_speed=0", "ending.rest_speed"),
        ("ending.rest_time=-1", "ending.rest_time"),
    ],
)
def test_a_bad_ending_is_refused_naming_it(override, name):
    with pytest.raises(ValueError, match=name.replace(".", r"\.")):
        load_setup("leave", overrides=[override])
