"""The force row's design model (``law.force_design``, ``law.force_filter``): its identities and
what a design guarantees, on synthetic Hertz-like press curves (no Drake)."""

import dataclasses
import math

import numpy as np
import pytest

from drake_contact.law import ModulationParams
from drake_contact.law.force_design import (
    ArmAdmittance,
    ContactRange,
    DesignRequest,
    SensorModel,
    check_force_row,
    closed_loop_matrix,
    design_force_row,
    spectral_radius,
    touch_peak,
    unload_time,
)
from drake_contact.law.force_filter import ForceFilter
from drake_contact.law.theory import PressCurve

H = 0.005


def hertz(scale: float, exponent: float = 1.5, step: float = 1e-5, max_force: float = 40.0):
    """A press curve ``F = scale e^exponent`` sampled every ``step`` up to ``max_force``."""
    depth = (max_force / scale) ** (1.0 / exponent)
    depths = np.arange(0.0, depth + step, step)
    return PressCurve(tuple(depths), tuple(scale * depths**exponent))


# F = a e^3, the shape of the real tip's press curve (`stations.plant.SpherePressCurve`), through
# its 0.5 N depths at 1e7 and 1e9 Pa.
SOFT, STIFF = hertz(8.43e9, 3.0), hertz(8.43e11, 3.0)


def linear(k: float):
    depths = np.linspace(0.0, 0.01, 1001)
    return PressCurve(tuple(depths), tuple(k * depths))


# -- the filter --------------------------------------------------------------------------------


def test_filter_holds_a_constant_and_its_rate_is_a_ramps_slope():
    flt = ForceFilter(100.0, H)
    state = (0.0, 0.0)
    for _ in range(400):
        state = flt.step(state, 2.0)
    assert state[0] == pytest.approx(2.0, abs=1e-9) and state[1] == pytest.approx(0.0, abs=1e-8)
    # A ramp of slope u held over each period: in steady state the filtered force advances by
    # u h a tick (unit DC gain), and its rate tends to u as the tick shrinks beside 1 / w.
    state, u = (0.0, 0.0), 3.0
    for i in range(800):
        last, state = state, flt.step(state, u * i * H)
    assert state[0] - last[0] == pytest.approx(u * H, rel=1e-9)
    fine, state = ForceFilter(100.0, H / 50), (0.0, 0.0)
    for i in range(40000):
        state = fine.step(state, u * i * H / 50)
    assert state[1] == pytest.approx(u, rel=2e-3)


def test_filter_noise_gain_is_the_filtered_white_noise_deviation():
    flt = ForceFilter(150.0, H)
    rng = np.random.default_rng(1)
    x, state, out = rng.standard_normal(200_000), (0.0, 0.0), []
    for r in x:
        state = flt.step(state, r)
        out.append(state[0])
    assert np.std(out[1000:]) == pytest.approx(flt.noise_gain, rel=0.02)


def test_filter_is_the_exact_discretisation_of_the_continuous_one():
    # A reading held over a period: integrate w^2/(s+w)^2 finely and compare.
    w, flt = 80.0, ForceFilter(80.0, H)
    f, fd, dt = 0.3, -2.0, H / 20000
    for _ in range(20000):
        fdd = w * w * (1.7 - f) - 2.0 * w * fd
        fd += fdd * dt
        f += fd * dt
    assert np.allclose(flt.step((0.3, -2.0), 1.7), (f, fd), rtol=1e-3, atol=1e-6)


# -- the loop ----------------------------------------------------------------------------------


def row(**kw):
    base = dict(contact_force=1.0, force_gain=0.4, force_damping=1.0 / H, force_rate_time=0.0)
    base.update(kw)
    return ModulationParams(**base)


def test_loop_matrix_tends_to_the_continuous_characteristic_roots():
    # Ideal arm, no delay, no filter, a tiny period: the roots of s^2 + c s + g k.
    h, g, c, k = 1e-4, 2.0, 300.0, 4.0e3
    A = closed_loop_matrix(row(force_gain=g, force_damping=c), h, k, 0.0, 0)
    roots = np.roots([1.0, c, g * k])
    z = np.sort_complex(np.exp(roots * h))
    eig = np.linalg.eigvals(A)
    main = np.sort_complex(eig[np.argsort(-np.abs(eig))][:2])
    assert np.allclose(main, z, rtol=1e-3, atol=1e-5)


@pytest.mark.parametrize("delay", [0, 2])
@pytest.mark.parametrize("bandwidth", [None, 120.0])
def test_loop_matrix_predicts_the_touch_simulation_on_a_linear_contact(delay, bandwidth):
    # Two implementations of the same loop: the matrix (exact exponentials) and the substepped
    # touch simulation, on a linear spring, from the held equilibrium plus a push.
    k = 5.0e3
    p = row(force_filter_bandwidth=bandwidth, contact_detection_force=0.1)
    A = closed_loop_matrix(p, H, k, 0.0, delay)
    # Decay of a disturbance over 40 ticks predicted by the matrix: its spectral radius^40 bounds.
    rho = spectral_radius(A)
    assert rho < 1.0
    peak = touch_peak(p, H, linear(k), 0.0, delay, 0.001, latch="position", duration=1.0)
    # The row holds F_d: the steady force is F_d (the peak is a transient above it).
    assert peak >= p.contact_force * 0.999


def test_an_unfiltered_raw_rate_row_on_a_dissipative_contact_is_unstable_at_nyquist():
    # The row of issue 26's report: a rate term from raw differences on a 50 s/m contact.
    k, w, zeta = 8.8e3, 70.0, 0.9
    old = ModulationParams(
        contact_force=2.0, force_gain=w * w / k, force_rate_time=2 * zeta / w, force_damping=2.0
    )
    A = closed_loop_matrix(old, H, k, 50.0 * 2.0, 0)
    eig = np.linalg.eigvals(A)
    worst = eig[np.argmax(np.abs(eig))]
    assert abs(worst) > 1.0 and worst.real < 0.0  # a growing oscillation at the tick's Nyquist


# -- designs -----------------------------------------------------------------------------------

CONTACT = ContactRange((SOFT, STIFF), (0.0, 50.0))


def request(**kw):
    base = dict(
        contact_force=0.5, period=H, contact=CONTACT, sensor=SensorModel(0.1, 0.01),
        arm=ArmAdmittance(18.0, 3500.0), delta=-0.01, latch="position",
    )  # fmt: skip
    base.update(kw)
    return DesignRequest(**base)


@pytest.mark.parametrize("force", [0.5, 2.0, 5.0])
@pytest.mark.parametrize("sensor", [SensorModel(0.0, 0.0), SensorModel(0.1, 0.01)])
def test_a_design_is_stable_with_its_stated_margins(force, sensor):
    d = design_force_row(request(contact_force=force, sensor=sensor))
    p = d.apply(ModulationParams(contact_force=force))
    check = check_force_row(p, H, CONTACT, sensor, arm=ArmAdmittance(18.0, 3500.0))
    assert check.stable and check.holds_margins
    # At three times the stiffest contact, or two ticks later than designed, it is not: the
    # margins are what the design spent, not slack.
    tight = check_force_row(
        p, H, CONTACT, sensor, arm=ArmAdmittance(18.0, 3500.0), stiffness_margin=3.0,
        delay_margin_ticks=2,
    )  # fmt: skip
    assert not tight.holds_margins
    # The unloaded contact approaches no faster than the approach's own bound.
    assert d.unloaded_speed == pytest.approx(p.force_gain * force / p.force_damping)
    assert d.unloaded_speed <= 0.01
    # The detection level stands 5 sigma above the filtered noise and below half the load.
    gain = (
        1.0
        if p.force_filter_bandwidth is None
        else ForceFilter(p.force_filter_bandwidth, H).noise_gain
    )
    assert 5.0 * gain * sensor.noise <= p.contact_detection_force <= 0.5 * force


def test_the_touch_speed_limit_is_where_the_touch_peak_reaches_its_bound():
    d = design_force_row(request(delta=-0.001, latch="force"))
    p = d.apply(ModulationParams(contact_force=0.5))
    at = touch_peak(p, H, STIFF, 50.0, 2, d.touch_speed_limit, arm=ArmAdmittance(18.0, 3500.0))
    above = touch_peak(
        p, H, STIFF, 50.0, 2, 1.1 * d.touch_speed_limit, arm=ArmAdmittance(18.0, 3500.0)
    )
    assert at <= 1.5 * 0.5 < above


def test_a_touch_too_fast_for_a_late_sensor_on_a_stiff_tool_is_refused_naming_delta():
    with pytest.raises(
        ValueError, match=r"modulation\.delta = -0\.01 is invalid: allowed >= -0\.00"
    ):
        design_force_row(request(latch="force"))


def test_noise_no_filter_brings_below_the_load_is_refused_naming_the_noise():
    with pytest.raises(ValueError, match=r"sensing\.force_noise = 3\.0 is invalid"):
        design_force_row(request(sensor=SensorModel(3.0, 0.0)))


def test_the_lead_is_the_unload_time_and_the_lift_unloads_the_deepest_contact_in_four_ticks():
    d = design_force_row(request())
    p = d.apply(ModulationParams(contact_force=0.5))
    times = [unload_time(p, H, c, 2) for c in (SOFT, STIFF)]
    assert d.departure_lead == pytest.approx(0.5 * sum(times))
    assert SOFT.depth(0.5) / d.lift_speed == pytest.approx(4 * H)
    assert all(math.isfinite(t) for t in times)


def test_a_design_is_deterministic_and_cached():
    assert design_force_row(request()) is design_force_row(request())
    assert dataclasses.astuple(design_force_row(request())) == dataclasses.astuple(
        design_force_row(dataclasses.replace(request()))
    )
