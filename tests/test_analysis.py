"""Impact metrics on synthetic logs whose answers are known (controller tick 5 ms, plant step 1 ms).

Every gap in the force between the first touch and the lift-off is a hop, however short or low:
no rise or duration threshold decides a result.
"""

import dataclasses

import numpy as np
import pytest

from drake_contact.law import Phase
from drake_contact.metrics.analysis import ImpactSpec, contact_intervals, impact_metrics
from drake_contact.metrics.signals import RunLogs

H = 0.005  # s, one controller tick
DT = 0.001  # s, one plant step
F = 5.0  # N, the synthetic slide force
SPEC = ImpactSpec(
    rho=0.1,
    contact_point=np.array([-0.3, 0.0]),
    leave_point=np.array([0.0, 0.0]),
)


def synthetic(touch_at=1.0, v_touch=-0.01, depart_at=2.0, t_end=3.0, edit=None):
    """A tool falling at constant speed onto y = 0 at x = -0.3, sliding along +x to x^l = 0 at
    ``depart_at`` (where the controller switches to DEPARTED and the tool lifts away), sampled at
    the plant's step and at the controller's tick.

    ``edit(t, x, y, f)`` changes the plant-rate position and force in place (gaps, hops).
    """
    tp = np.round(np.arange(0.0, t_end, DT), 9)
    y = np.where(tp < touch_at, -v_touch * (touch_at - tp), 0.0)
    y = np.where(tp > depart_at, 0.01 * (tp - depart_at), y)
    x = np.where(tp < touch_at, -0.3, -0.3 + 0.3 * (tp - touch_at) / (depart_at - touch_at))
    x = np.minimum(x, 0.0)
    f = np.where((tp >= touch_at) & (tp <= depart_at), F, 0.0)
    if edit is not None:
        edit(tp, x, y, f)
    vy = np.gradient(y, DT)
    vy[tp < touch_at] = v_touch
    p = np.stack([x, y], axis=1)
    ticks = np.arange(0, len(tp), round(H / DT))
    t = tp[ticks]
    gamma = y[ticks]
    phase = np.where(
        t >= depart_at, Phase.DEPARTED, np.where(t >= touch_at, Phase.CONTACT, Phase.TRANSITION)
    )
    phase = np.where(gamma > SPEC.rho, Phase.FREE, phase)
    return RunLogs(
        t=t,
        p_WT=p[ticks],
        xn=y[ticks],
        vn=vy[ticks],
        f_normal=f[ticks],
        gamma=gamma,
        phase=phase.astype(float),
        t_plant=tp,
        f_normal_plant=f,
        xn_plant=y,
        vn_plant=vy,
        p_task_plant=p,
    )


def gap(t0, t1, rise=0.0):
    """An edit: no force for ``t0 <= t < t1``, the tool ``rise`` above the plane mid-gap."""

    def edit(t, x, y, f):
        off = (t >= t0 - 1e-9) & (t < t1 - 1e-9)
        f[off] = 0.0
        y[off] = rise * np.sin(np.pi * (t[off] - t0 + DT) / (t1 - t0 + DT))

    return edit


def test_clean_touch():
    m = impact_metrics(synthetic(), SPEC)
    assert m.impacts == 1 and m.stable and m.hops == 0
    assert m.hop_max_rise is None
    assert m.pre_contact_velocity == pytest.approx(-0.01)
    assert m.pre_transition_velocity == pytest.approx(-0.01)
    # Gamma = y <= rho = 0.1 from 10 s before the touch at 0.01 m/s: the run starts inside.
    assert m.time_to_contact == pytest.approx(1.0)
    assert m.contact_error == pytest.approx(0.0, abs=1e-12)
    assert m.peak_normal_force == pytest.approx(F)
    assert m.slide_contact_fraction == 1.0
    assert m.slide_force_mean == m.slide_force_min == m.slide_force_max == F
    # Force up to t = 2.000 s, the first step without it at 2.001 s, at x^l = 0.
    assert m.liftoff_point == pytest.approx([0.0, 0.01 * DT])
    assert m.liftoff_error == pytest.approx(0.01 * DT)
    assert m.leave_error == m.liftoff_error
    assert m.departure_switch_point[0] == pytest.approx(0.0)


def test_time_to_contact_counts_from_entering_the_region():
    logs = synthetic()
    logs = dataclasses.replace(logs, gamma=np.where(logs.t < 0.4, 1.0, logs.gamma))
    assert impact_metrics(logs, SPEC).time_to_contact == pytest.approx(0.6)


def test_one_millisecond_gap_is_a_hop():
    m = impact_metrics(synthetic(edit=gap(1.5, 1.5 + DT)), SPEC)
    assert m.impacts == 2 and m.hops == 1 and not m.stable
    assert m.slide_contact_fraction == pytest.approx(1 - 1 / 1001)
    assert m.slide_force_min == 0.0  # the gap is in the settled window
    assert m.liftoff_error == pytest.approx(0.01 * DT)  # it still left at x^l


def test_five_millisecond_gap_with_a_twentieth_of_a_millimetre_rise_is_a_hop():
    m = impact_metrics(synthetic(edit=gap(1.5, 1.505, rise=5e-5)), SPEC)
    assert m.hops == 1 and not m.stable
    assert m.hop_max_rise == pytest.approx(5e-5, rel=1e-6)


def test_chatter_counts_every_contact():
    def chatter(t, x, y, f):
        # Ten 1 ms touches, each followed by 1 ms without force, just after the first touch.
        burst = (t >= 1.0 - 1e-9) & (t < 1.02 - 1e-9)
        f[burst] = np.where(np.round((t[burst] - 1.0) / DT) % 2 == 0, F, 0.0)

    m = impact_metrics(synthetic(edit=chatter), SPEC)
    assert m.impacts == 11 and m.hops == 10 and not m.stable


def test_bounce_is_a_second_impact():
    m = impact_metrics(synthetic(edit=gap(1.2, 1.3, rise=4e-3)), SPEC)
    assert m.impacts == 2 and not m.stable
    assert m.hop_max_rise == pytest.approx(4e-3, rel=1e-3)


def test_unloaded_slide_is_an_early_liftoff():
    """The issue's case: force over the first 0.02 s of a 1 s slide, then none, the tool on the
    plane. It lifted off at x = -0.294, 0.294 m short of x^l, and the slide is not stable."""
    m = impact_metrics(synthetic(edit=gap(1.02, 2.0 + DT)), SPEC)
    assert m.impacts == 1 and m.hops == 0 and not m.stable
    assert m.liftoff_point[0] == pytest.approx(-0.3 + 0.3 * 0.02)
    assert m.liftoff_error == pytest.approx(0.294)
    assert m.slide_force_mean is None  # the slide ended before its 0.2 s settling time


def test_contact_after_the_departure_switch_is_not_an_impact():
    def again(t, x, y, f):
        f[(t > 2.5) & (t < 2.6)] = F

    m = impact_metrics(synthetic(edit=again), SPEC)
    assert m.impacts == 1 and m.stable
    assert m.peak_normal_force == pytest.approx(F)


def test_no_contact_at_all():
    m = impact_metrics(synthetic(touch_at=10.0, t_end=3.0), SPEC)
    assert m.impacts == 0 and m.hops == 0 and not m.stable
    assert m.contact_point is None and m.pre_contact_velocity is None
    assert m.contact_error is None and m.leave_error is None
    assert m.time_to_contact is None and m.slide_contact_fraction is None


def test_contact_to_the_end_of_a_run_without_departure_has_no_liftoff():
    m = impact_metrics(synthetic(depart_at=5.0, t_end=3.0), SPEC)
    assert m.impacts == 1 and m.stable
    assert m.liftoff_point is None and m.departure_switch_point is None


def test_a_contact_held_past_the_switch_is_stable_and_has_no_liftoff():
    # The controller switched to DEPARTED at 2 s but the tool stays pressed (a nominal DS whose
    # target lies below the true surface): the contact was held (stable), the departure failed,
    # which the missing lift-off says.
    def pressed(t, x, y, f):
        f[t >= 1.0] = F
        y[t >= 1.0] = 0.0

    m = impact_metrics(synthetic(edit=pressed), SPEC)
    assert m.impacts == 1 and m.stable
    assert m.liftoff_point is None and m.liftoff_error is None
    assert m.departure_switch_point is not None


def test_a_rebound_that_does_not_land_again_is_not_stable():
    # M = I, say: one touch at 1 s, the tool bounces off at 1.1 s and is still in the air at the
    # end of the run (no departure switch): one impact, but the contact was lost.
    def rebound(t, x, y, f):
        f[t >= 1.1] = 0.0
        y[t >= 1.1] = 0.03 * np.sin(np.pi * np.minimum(t[t >= 1.1] - 1.1, 1.0))

    logs = synthetic(edit=rebound)
    logs.phase[:] = Phase.TRANSITION  # a baseline never switches
    m = impact_metrics(logs, SPEC)
    assert m.impacts == 1 and m.hops == 0 and not m.stable
    assert m.liftoff_point is not None and m.departure_switch_point is None


def test_intervals_are_maximal_runs_with_force():
    f = np.zeros(100)
    f[10:20] = 1.0
    f[21:30] = 1.0  # one step without force
    f[60:70] = 1.0
    assert contact_intervals(f) == [(10, 19), (21, 29), (60, 69)]
    # Round-off of a zero force at a separation is not contact.
    f[40] = 1e-20
    assert contact_intervals(f, ImpactSpec(rho=0.1).force_floor) == [(10, 19), (21, 29), (60, 69)]
    assert contact_intervals(np.zeros(5)) == []


def test_held_force_runs_from_the_settling_time_to_the_switch():
    from drake_contact.metrics.analysis import held_force

    tp = np.arange(0.0, 2.0, 0.001)
    f = np.where(tp >= 0.5, 1.0 + 0.1 * np.sin(40 * tp), 0.0)
    f[tp >= 1.5] = 0.05  # the unloading after the switch at 1.5 s is not held
    t = np.arange(0.0, 2.0, 0.005)
    phase = np.where(t >= 1.5, 3, 2)
    logs = RunLogs(t_plant=tp, f_normal_plant=f, t=t, phase=phase)
    held = held_force(logs, settling=0.2)
    window = f[(tp >= 0.5 + 0.2) & (tp < 1.5)]
    assert (held.mean, held.min, held.max) == (window.mean(), window.min(), window.max())
    assert held.min > 0.85  # the unloading is outside
    assert held_force(dataclasses.replace(logs, f_normal_plant=np.zeros_like(tp))) is None


def test_a_preloaded_contact_is_held_from_the_step_it_is_loaded():
    """With a preload the held force starts where the contact first comes within 10 % of it
    (a slow loading is the load time's, not the held force's), never before the settling time."""
    from drake_contact.metrics.analysis import held_force, load_time

    tp = np.arange(0.0, 2.0, 0.001)
    # Touch at 0.5 s, a ramp to 1 N over 0.5 s, held to the switch at 1.5 s.
    f = np.clip((tp - 0.5) / 0.5, 0.0, 1.0)
    f[tp < 0.5] = 0.0
    t = np.arange(0.0, 2.0, 0.005)
    logs = RunLogs(t_plant=tp, f_normal_plant=f, t=t, phase=np.where(t >= 1.5, 3, 2))
    loaded = load_time(logs, 1.0)
    assert loaded == pytest.approx(0.45, abs=5e-3)  # 0.9 N 0.45 s into the ramp
    held = held_force(logs, settling=0.2, contact_force=1.0)
    assert held.min == pytest.approx(0.9, abs=3e-3) and held.max == 1.0
    # Without the preload the window starts at the settling time: the ramp's 0.4 N is in it.
    assert held_force(logs, settling=0.2).min == pytest.approx(0.4, abs=5e-3)
    assert load_time(logs, 0.0) is None
