"""Proposition 4 on the iiwa: a surface anywhere within eta_bar of the believed one, above or below
it, is touched once at a normal speed within delta, slid on and left at x^l (its projection)."""

import dataclasses

import numpy as np
import pytest

from drake_contact.law import ModulationParams, entry_omega, ideal_touch, touch_time_bound
from drake_contact.run import RunScenario
from drake_contact.scenario import load_setup

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def near_eta_bar():
    return RunScenario(load_setup("uncertain", overrides=["surface_offset=0.14", "duration=6"]))


def test_the_entry_takes_eq16s_omega_and_reaches_delta_at_eta_bar(near_eta_bar):
    m = near_eta_bar.metrics
    p = near_eta_bar.scenario.modulation
    xn0, vn0 = m.entry_state
    # Eq 16 of the entry state (v = -delta). The tick measured the state one plant step after the
    # one its logged row holds (run.logs), which moves Eq 16's omega slightly: the tolerance.
    assert m.entry_omega == pytest.approx((p.delta - vn0) / (xn0 - p.eta_bar), rel=3e-3)
    assert m.entry_omegas == [m.entry_omega]
    # Eq 29: Eq 22 with that omega brings vn to delta exactly at eta_bar, so Eq 26's margin above
    # the true surface is eta_bar - eta.
    assert m.objective1_margin == pytest.approx(p.eta_bar - 0.14, abs=3e-4)
    assert m.objective1_condition and m.beyond_eta_bar is False
    # The ticks record the omega in force: the default before the entry, Eq 16's from it on.
    omega = near_eta_bar.logs.omega
    k = int(np.argmax(near_eta_bar.logs.gamma <= p.rho))
    assert np.all(omega[k:] == m.entry_omega) and omega[0] == p.omega


def test_surface_near_eta_bar_is_touched_once_within_delta(near_eta_bar):
    eta, result = 0.14, near_eta_bar
    m = result.metrics
    assert m.impacts == 1 and m.stable
    # The band keeps vn in [delta, 0] below eta_bar; 1 mm/s of servo lag allowed, as for `leave`.
    assert -0.011 <= m.pre_contact_velocity <= 0.0
    # It touched the true surface, eta above the believed one (compliant tip: < 1 mm into it).
    touch = np.argmax(result.logs.f_normal > 1e-4)
    assert result.logs.xn[touch] == pytest.approx(eta, abs=1e-3)
    # It left the true surface at x^l's projection on it (it touched it early, before x^c:
    # Table II's contact error grows with eta).
    assert m.liftoff_error_true < 10e-3
    # The law anchored its task on the table it found: after the lift-off the nominal DS's target
    # is above that table, so nothing presses the tool back on within the run.
    f, tp = result.logs.f_normal_plant, result.logs.t_plant
    lift = np.flatnonzero(f > 1e-12)[-1]
    assert lift < len(tp) - 1 and result.logs.xn_plant[-1] > 0.0


def test_force_latch_enters_contact_at_the_touch_of_the_true_surface(near_eta_bar):
    """uncertain's contact_detection = force: CONTACT latches when the sensed normal force reaches
    0.1 N, eta above the believed plane; the position latch (the paper's) never does there: the law
    never sees xn <= 0, so the tool presses where it touched and does not slide on to x^l (as in 28
    of the paper's 30 trials)."""
    logs = near_eta_bar.logs
    t, phase = logs.t, logs.phase.ravel()
    touch = logs.t_plant[np.argmax(logs.f_normal_plant > 0.0)]
    latched = t[np.argmax(phase >= 2)]
    assert {2, 3} <= set(phase.tolist())
    # The latch follows the touch by the time the tip needs to carry 0.1 N near |delta| plus a
    # 5 ms tick: a regression guard (a limit a little above today's lag).
    assert 0.0 <= latched - touch <= 0.05
    assert logs.xn[np.argmax(phase >= 2)] == pytest.approx(0.14, abs=1e-3)
    position = RunScenario(
        load_setup(
            "uncertain",
            overrides=[
                "surface_offset=0.14",
                "duration=4",
                "modulation.contact_detection=position",
            ],
        )
    )
    assert position.metrics.impacts == 1 and position.metrics.leave_point is None
    assert position.logs.phase.max() < 2


def test_a_table_below_the_believed_one_is_found_by_descending_within_delta():
    # Started just above the believed plane, inside the transition region: the band carries the
    # tool below that plane at about delta until it touches the true table 30 mm lower.
    eta = -0.03
    result = RunScenario(
        load_setup(
            "uncertain",
            overrides=[
                f"surface_offset={eta}",
                "surface_offset_range=null",
                "initial_position=[0.45,0.0,0.305]",
                "duration=6",
            ],
        )
    )
    m = result.metrics
    assert m.impacts == 1 and m.stable
    assert -0.011 <= m.pre_contact_velocity <= 0.0
    # It went down to the true table and no further before it touched.
    assert m.lowest_height == pytest.approx(eta, abs=1e-3)
    # 35 mm at no more than |delta| takes at least 3.5 s; the band's speed near the floor it
    # descends to makes it slower, within 1.2 times that bound (the floor is 20 mm below -eta_bar).
    t_touch = result.logs.t_plant[np.argmax(result.logs.f_normal_plant > 0.0)]
    bound = (0.005 - eta) / 0.01
    assert bound <= t_touch <= 1.2 * bound


def test_a_surface_beyond_eta_bar_is_flagged():
    result = RunScenario(load_setup("uncertain", overrides=["surface_offset=0.16", "duration=2"]))
    m = result.metrics
    assert m.beyond_eta_bar is True
    # Eq 16 reaches delta at eta_bar, below this surface: Objective 1's condition does not hold.
    assert m.objective1_condition is False and m.objective1_margin < 0.0


@pytest.mark.parametrize("eta", [-0.15, -0.1, 0.0, 0.1, 0.15])
def test_the_ideal_approach_touches_within_delta_near_the_least_time(eta):
    """The law alone (tracked ideally) from uncertain's entry: for every surface within eta_bar it
    touches at |vn| <= |delta|, no sooner than ``touch_time_bound`` (Eq 25 to delta at eta_bar,
    then at most |delta| per second) and within 1.2 times it."""
    s = load_setup("uncertain").scenario.modulation
    params = ModulationParams(
        rho=s.rho, omega=s.omega, v=s.v, delta=s.delta, eta_bar=s.eta_bar,
        approach_depth=s.approach_depth,
    )  # fmt: skip
    xn0, vn0 = s.rho, -0.16
    omega = entry_omega(xn0, vn0, params)
    # Heights above the true surface, xn - eta: the band's floor is approach_depth + eta below it.
    seen = dataclasses.replace(params, eta_bar=None, approach_depth=s.approach_depth + eta)
    t, vt = ideal_touch(xn0 - eta, vn0, seen, omega=omega)
    bound = touch_time_bound(xn0, vn0, eta, params)
    # At eta = eta_bar the touch is at delta itself (Eq 29): the integration's last step within 1e-4.
    assert abs(s.delta) * (1 + 1e-4) >= abs(vt) > 0.0
    assert bound <= t <= 1.2 * bound
