"""Issue 12 items 2-4: the arm's limits reported, Objective 1's entry condition, the paper's DS."""

import dataclasses
import math

import numpy as np
import pytest

from drake_contact.law import (
    ModulationParams,
    eq26_height,
    ideal_touch,
    nominal,
    normal_gain_region1,
    objective1_condition,
)
from drake_contact.law.integration import rk4_step
from drake_contact.metrics.analysis import arm_metrics, objective1_metrics
from drake_contact.metrics.assessment import summarize
from drake_contact.metrics.records import TrialRecord
from drake_contact.metrics.signals import RunLogs
from drake_contact.outputs.tables import table_markdown

#: leave's law with its approach depth (rho 0.2, omega 1.4, v = -delta = 0.01).
LEAVE = ModulationParams(rho=0.2, sigma=0.01, omega=1.4, v=0.01, delta=-0.01, approach_depth=0.02)


def test_eq26_is_the_height_where_eq22_reaches_delta():
    # Closed form against an RK4 integration of Eq 22 alone (it does not depend on xn).
    for xn0, vn0, omega, v, delta in [(0.2, -0.26, 1.4, 0.01, -0.01), (0.2, -0.4, 7.8, 0.01, -0.01),
                                      (0.1, -0.05, 3.0, 0.005, -0.02)]:  # fmt: skip
        x, vn, dt = xn0, vn0, 1e-4

        def acc(x, vn, omega=omega, v=v, delta=delta):
            return normal_gain_region1(x, vn, omega, v, delta)

        while vn < delta:  # RK4 of (x, vn)' = (vn, Eq 22)
            x_next, vn_next = rk4_step(acc, x, vn, dt)
            if vn_next >= delta:  # the crossing, interpolated within the step
                x += (x_next - x) * (delta - vn) / (vn_next - vn)
                break
            x, vn = x_next, vn_next
        assert eq26_height(xn0, vn0, omega, v, delta) == pytest.approx(x, abs=1e-6)


@pytest.mark.parametrize("depth", [0.0, 0.02])
@pytest.mark.parametrize("eta", [0.0, 0.01, -0.01])
def test_objective1_condition_predicts_the_ideal_touch(depth, eta):
    # The law tracked ideally from each entry touches the true surface (eta above the believed
    # plane) at delta <= vn <= 0 exactly when objective1_condition says so.
    params = dataclasses.replace(LEAVE, approach_depth=depth)
    if depth + eta < 0.0:
        pytest.skip("a surface at or below -approach_depth is never touched")
    shifted = dataclasses.replace(params, approach_depth=depth + eta)
    checked = {True: 0, False: 0}
    for vn0 in np.linspace(-0.36, -0.2, 17):
        check = objective1_condition(0.2, vn0, params, eta)
        t, vn_touch = ideal_touch(0.2 - eta, vn0, shifted, dt=2e-4)
        assert math.isfinite(t)
        assert check.region == 1
        assert check.holds == (vn_touch >= params.delta - 1e-6), (vn0, check, vn_touch)
        checked[check.holds] += 1
    assert checked[True] and checked[False]


def test_objective1_condition_of_the_measured_entries():
    # Two entries (height, vn) that runs produced: leave's (run leave) keeps Objective 1; the
    # faster one of a run pushed with 42 N does not, Eq 26 putting vn = delta below the table
    # (docs/theory/inelastic.md, Eq 26). The margins are Eq 26's for these inputs.
    held = objective1_condition(0.1998, -0.2626, LEAVE)
    assert held.holds and held.margin == pytest.approx(0.0194, abs=2e-4)
    pushed = objective1_condition(0.2002, -0.3173, LEAVE)
    assert not pushed.holds and pushed.margin == pytest.approx(-0.0193, abs=2e-4)
    assert ideal_touch(0.2002, -0.3173, LEAVE)[1] < LEAVE.delta
    # Entries at or above delta need nothing (the band is invariant above -approach_depth).
    assert objective1_condition(0.2, -0.005, LEAVE) == (True, None, 2)
    assert objective1_condition(0.2, 0.05, LEAVE) == (True, None, 3)
    # Eq 15 is only sufficient (ERRATA item 9): the leave entry keeps Objective 1 although
    # v = 0.01 < (delta - vn0) / (e - 1) = 0.147.
    assert LEAVE.v < (LEAVE.delta + 0.2626) / (math.e - 1)


def test_objective1_metrics_read_the_first_tick_inside():
    logs = RunLogs(gamma=np.array([0.3, 0.21, 0.199, 0.15]), xn=np.array([0.3, 0.21, 0.199, 0.15]),
                   vn=np.array([-0.3, -0.31, -0.3173, -0.2]))  # fmt: skip
    out = objective1_metrics(logs, LEAVE)
    assert out.entry_state == [0.199, -0.3173]
    assert out.objective1_condition is False and out.objective1_margin < 0.0


def _arm_logs(n=200, h=0.005, dt=0.001, offset=0.0):
    """A tool moving at 0.1 m/s along x, the commands landing exactly (plus ``offset``)."""
    t = np.arange(n) * h
    tp = np.arange(int(n * h / dt) + 1) * dt
    p_plant = np.column_stack([0.1 * tp, 0 * tp, 0 * tp])
    # The command of tick k lands one period and one plant step later.
    land = 0.1 * (t + h + dt)
    x_cmd = np.column_stack([land + offset, 0 * t, 0 * t, 0.1 + 0 * t, 0 * t, 0 * t])
    state = np.zeros((n, 4))
    return RunLogs(t=t, t_plant=tp, p_WT_plant=p_plant, x_cmd=x_cmd, state=state)


def test_arm_metrics_tracking_error_and_bound():
    exact = arm_metrics(_arm_logs(), delta=-0.01)
    assert exact.max_tracking_error == pytest.approx(0.0, abs=1e-12)
    assert exact.tracking_error_bound == pytest.approx(0.01 * 0.005 / 2)
    assert exact.arm_followed is True and exact.ik_limited_fraction is None
    off = arm_metrics(_arm_logs(offset=4e-5), delta=-0.01)
    assert off.max_tracking_error == pytest.approx(4e-5, rel=1e-9)
    assert off.arm_followed is False


def test_arm_metrics_count_ticks_at_a_joint_limit():
    logs = _arm_logs(n=100)
    state = np.zeros((100, 4))  # two joints [q1, q2, v1, v2]
    state[10:30, 2] = 1.0  # joint 1 at its 1 rad/s limit for 20 ticks
    state[50:55, 1] = 2.0 - 1e-6  # joint 2 at its upper position limit for 5 ticks
    state[60:70, 3] = 0.98  # 98 % of the limit: not at it
    logs = dataclasses.replace(logs, state=state)
    out = arm_metrics(logs, -0.01, q_lower=[-2, -2], q_upper=[2, 2], v_limit=[1.0, 1.0])
    assert out.ik_limited_fraction == pytest.approx(25 / 100)


def test_assessment_flags_a_stable_trial_whose_arm_did_not_follow():
    base = {"case": "modulated", "status": "ok", "impacts": 1, "objective1_margin": 0.02}
    records = [
        dict(base, trial=0, stable=True, arm_followed=True, ik_limited_fraction=0.0,
             max_tracking_error=1e-5, objective1_condition=True),
        dict(base, trial=1, stable=True, arm_followed=False, ik_limited_fraction=0.1,
             max_tracking_error=3e-5, objective1_condition=False),
    ]  # fmt: skip
    summary = summarize([TrialRecord.from_json(r) for r in records])
    assert summary["modulated"].stable_arm_not_followed == 1
    assert summary["modulated"].objective1_violations == 1
    from drake_contact.scenario import load_setup

    table = table_markdown(load_setup("leave").scenario, summary)
    assert "2/2 (1 with the arm not following)" in table
    assert "| Entries violating Objective 1's condition (Eq 26) | 1/2 |" in table


def test_paper_frame_and_gains():
    n, start, target = [0.0, 0.0, 1.0], [0.45, -0.35, 0.6], [0.45, 0.0, 0.4]
    R = nominal.paper_frame(n, start, target)
    assert np.allclose(R.T @ R, np.eye(3)) and np.linalg.det(R) == pytest.approx(1.0)
    D, K = nominal.paper_gains(n, start, target)
    # The same eigenstructure as the paper's: K's eigenvalues all 400, D = 40 I.
    assert np.allclose(np.linalg.eigvals(K), 400.0) and np.allclose(D, 40 * np.eye(3))
    # At the start (at rest) the coupling pulls the tool toward the surface, as for the paper's.
    f0 = -K @ (np.array(start) - target)
    assert f0 @ np.array(n) == pytest.approx(-(4000 * 0.35 + 400 * 0.2))


def test_time_scaling_scales_the_peaks_by_c_and_c_squared():
    n, start, target = [0.0, 0.0, 1.0], [0.45, -0.35, 0.6], [0.45, 0.0, 0.4]
    D, K = nominal.paper_gains(n, start, target)
    speed, accel = nominal.path_peaks(D, K, start, target)
    c = 0.05
    s_c, a_c = nominal.path_peaks(c * D, c * c * K, start, target)
    assert s_c == pytest.approx(c * speed, rel=1e-4) and a_c == pytest.approx(
        c * c * accel, rel=1e-4
    )
    c_fit = nominal.fitted_time_scale(D, K, start, target, 0.25, 2.5)
    s_fit, a_fit = nominal.path_peaks(c_fit * D, c_fit**2 * K, start, target)
    assert max(s_fit / 0.25, a_fit / 2.5) == pytest.approx(1.0, rel=1e-3)


def test_leave_paper_scenario_derives_and_records_its_gains():
    from drake_contact.scenario import apply_overrides, load_setup

    s = load_setup("leave_paper").scenario
    D, K = np.array(s.nominal.D), np.array(s.nominal.K)
    c = D[0, 0] / 40.0
    assert np.allclose(D, 40 * c * np.eye(3)) and np.allclose(np.diag(K), 400 * c * c)
    assert K[2, 1] == pytest.approx(-4000 * c * c)  # pulls down while y < y^t
    # Re-deriving (an override round trip) gives the same gains: what is recorded is simulated.
    again = apply_overrides(s, ["duration=1.0"])
    assert np.allclose(again.nominal.K, K)
    with pytest.raises(ValueError, match="nominal.form"):
        apply_overrides(s, ["nominal.form=coupled"])
    with pytest.raises(ValueError, match="nominal.peak_speed"):
        apply_overrides(s, ["nominal.peak_speed=-1"])


@pytest.mark.slow
@pytest.mark.parametrize("push", [None, [0.0, 30.0, -30.0]])
def test_run_records_arm_and_objective1_metrics(push):
    # Short spans that still hold the entry, on leave and under a push. A 42 N push enters faster
    # than Proposition 1's vn_max, which a fixed omega could not bring to delta above the table;
    # Eq 16 at the entry (eta_bar) still does, eta_bar above it, within the arm's an_max.
    from drake_contact.run import RunScenario
    from drake_contact.scenario import load_setup, resolve

    s = load_setup("push" if push else "leave").scenario
    changes = {"duration": 1.8}
    if push:
        changes["push"] = dataclasses.replace(s.push, force=push)
    m = RunScenario(resolve(dataclasses.replace(s, **changes))).metrics
    p = s.modulation
    assert m.entry_state[0] == pytest.approx(p.rho, abs=0.002)  # within one tick of the approach
    if push:
        assert m.entry_state[1] < -p.normal_limits[0]
    # Eq 29: vn reaches delta eta_bar above the table (the logged row is one plant step off the
    # state the tick measured, hence the tolerance).
    assert m.objective1_condition is True
    assert m.objective1_margin == pytest.approx(p.eta_bar, abs=3e-4)
    assert m.entry_omega * abs(m.entry_state[1]) <= p.entry_acceleration_limit
    assert m.ik_limited_fraction is not None and m.max_tracking_error is not None
    if not push:
        # A regression guard (what the code gives today): no tick at a joint limit and a tracking
        # error below |delta| h / 2.
        assert m.ik_limited_fraction == 0.0 and m.arm_followed is True


def test_tracking_error_ignores_periods_in_contact():
    # A command the surface blocks (the tool held 4e-5 m short of it while touching) is not the
    # arm failing to follow: only periods spent out of contact count.
    logs = _arm_logs(n=100)
    blocked = slice(40, 60)
    logs.x_cmd[blocked, 0] += 4e-5
    f = np.zeros(len(logs.t_plant))
    f[40 * 5 : 62 * 5] = 1.0  # in contact from tick 40 to past the last blocked command's landing
    logs = dataclasses.replace(logs, f_normal_plant=f)
    assert arm_metrics(logs, -0.01).max_tracking_error == pytest.approx(0.0, abs=1e-12)
    f[55 * 5 :] = 0.0  # the last five blocked commands land out of contact: counted
    assert arm_metrics(logs, -0.01).max_tracking_error == pytest.approx(4e-5, rel=1e-9)
