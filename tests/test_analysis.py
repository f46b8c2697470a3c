"""Impact metrics on synthetic logs whose answers are known."""

import numpy as np
import pytest

from drake_contact.analysis import ImpactSpec, contact_intervals, impact_metrics
from drake_contact.modulation import Phase

H = 0.005  # s, one controller tick
SPEC = ImpactSpec(
    rho=0.1,
    contact_point=np.array([-0.3, 0.0]),
    leave_point=np.array([0.0, 0.0]),
)


def synthetic(touch_at=1.0, v_touch=-0.01, bounce=None, chatter=None, depart_at=2.0, t_end=3.0):
    """A tool falling at constant speed onto y = 0 at x = -0.3, sliding along +x after the touch.

    ``bounce = (t0, t1)`` lifts it off for that span; ``chatter`` adds sub-threshold force noise.
    """
    t = np.arange(0.0, t_end, H)
    y = np.where(t < touch_at, -v_touch * (touch_at - t), 0.0)
    vy = np.where(t < touch_at, v_touch, 0.0)
    x = np.where(t < touch_at, -0.3, -0.3 + 0.3 * (t - touch_at) / (depart_at - touch_at))
    f = np.where(t >= touch_at, 5.0, 0.0)
    if bounce is not None:
        up = (t >= bounce[0]) & (t < bounce[1])
        y = np.where(up, 0.004 * np.sin(np.pi * (t - bounce[0]) / (bounce[1] - bounce[0])), y)
        f = np.where(up, 0.0, f)
    if chatter is not None:
        f = f + np.where(t < touch_at, chatter * np.abs(np.sin(40 * t)), 0.0)
    gamma = y
    phase = np.where(
        t >= depart_at, Phase.DEPARTED, np.where(t >= touch_at, Phase.CONTACT, Phase.TRANSITION)
    )
    phase = np.where(gamma > 0.1, Phase.FREE, phase)
    return {
        "t": t,
        "p_WT": np.stack([x, y], axis=1),
        "v_WT": np.stack([np.zeros_like(t), vy], axis=1),
        "xn": y,
        "vn": vy,
        "f_normal": f,
        "gamma": gamma,
        "phase": phase.astype(float),
    }


def test_clean_touch():
    m = impact_metrics(synthetic(), SPEC)
    assert m["impacts"] == 1 and m["stable"]
    assert m["pre_contact_velocity"] == pytest.approx(-0.01)
    assert m["pre_transition_velocity"] == pytest.approx(-0.01)
    assert m["contact_error"] == pytest.approx(0.0, abs=1e-12)
    assert m["peak_normal_force"] == pytest.approx(5.0)
    # Departure at t = 2.0: x has just reached x^l = 0.
    assert m["leave_error"] == pytest.approx(0.0, abs=1e-9)


def test_bounce_is_a_second_impact():
    m = impact_metrics(synthetic(bounce=(1.2, 1.3)), SPEC)
    assert m["impacts"] == 2 and not m["stable"]


def test_short_force_flicker_without_lift_is_not_a_bounce():
    logs = synthetic()
    # Force drops to zero for 50 ms while the tool stays on the plane (no lift).
    logs["f_normal"][(logs["t"] > 1.5) & (logs["t"] < 1.55)] = 0.0
    m = impact_metrics(logs, SPEC)
    assert m["impacts"] == 1 and m["stable"]


def test_chatter_below_threshold_is_no_contact():
    logs = synthetic(chatter=0.5 * SPEC.force_threshold)
    m = impact_metrics(logs, SPEC)
    assert m["impacts"] == 1
    assert m["pre_contact_velocity"] == pytest.approx(-0.01)


def test_no_contact_at_all():
    logs = synthetic(touch_at=10.0)
    m = impact_metrics(logs, SPEC)
    assert m["impacts"] == 0 and not m["stable"]
    assert m["contact_point"] is None and m["pre_contact_velocity"] is None
    assert m["contact_error"] is None and m["leave_error"] is None


def test_intervals_merge_only_short_or_grounded_gaps():
    t = np.arange(0, 1, H)
    f = np.zeros_like(t)
    f[10:20] = 1.0
    f[21:30] = 1.0  # one tick without force: 10 ms from tick 19 to tick 21
    f[60:70] = 1.0  # 150 ms gap
    assert contact_intervals(t, f, 1e-4, 0.02) == [(10, 29), (60, 69)]
    assert contact_intervals(t, f, 1e-4, 0.01) == [(10, 19), (21, 29), (60, 69)]
    # The same long gap with the tool staying on the plane is one contact.
    assert contact_intervals(t, f, 1e-4, 0.02, np.zeros_like(t), 5e-4) == [(10, 69)]
    lift = np.zeros_like(t)
    lift[40] = 1e-3  # it rose 1 mm in the long gap: a bounce
    assert contact_intervals(t, f, 1e-4, 0.02, lift, 5e-4) == [(10, 29), (60, 69)]
