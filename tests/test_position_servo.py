"""The force row on a position-servoed robot closed on its reference (``law.PositionServo``, and
``stations.servo``: Drake's ``IiwaDriver`` seen at the tool): its identities, its limits, and the
design it makes (no Drake but for the servo at the iiwa's tool)."""

import numpy as np
import pytest

from drake_contact.law import (
    ContactRange,
    DesignRequest,
    ModulationParams,
    PositionServo,
    SensorModel,
    design_force_row,
)
from drake_contact.law.force_loop import _servo_map, closed_loop_matrix, spectral_radius
from drake_contact.law.force_transients import touch_peak, unload_time
from drake_contact.law.theory import PressCurve

H = 0.005


def linear(k: float):
    depths = np.linspace(0.0, 0.01, 1001)
    return PressCurve(tuple(depths), tuple(k * depths))


def row(**kw):
    base = dict(contact_force=0.5, force_gain=1.0, force_damping=200.0, force_rate_time=0.0)
    return ModulationParams(**{**base, **kw})


def servo(omega: float, mass: float = 18.0) -> PositionServo:
    """A critically damped servo of bandwidth ``omega`` (rad/s) on ``mass`` (kg)."""
    return PositionServo(stiffness=mass * omega**2, damping=2.0 * mass * omega, mass=mass)


def test_the_servo_map_is_the_exact_flow_of_the_tools_equation():
    # m z'' = K (z_d - z) + B (v_d - v) - k z - cd v - dF: the map against a fine Euler flow.
    s, k, cd = servo(40.0), 5.0e3, 30.0
    Phi = _servo_map(H, k, cd, s)
    x0 = np.array([1e-4, -2e-3, 3e-4, 1e-3, 0.2])  # z, v, z_d, v_d, dF
    z, v = x0[0], x0[1]
    n = 200_000
    dt = H / n
    for _ in range(n):
        acc = s.stiffness * (x0[2] - z) + s.damping * (x0[3] - v) - k * z - cd * v - x0[4]
        v += acc / s.mass * dt
        z += v * dt
    np.testing.assert_allclose(Phi @ x0, [z, v], rtol=2e-4, atol=1e-10)


def test_a_servo_far_faster_than_the_tick_is_the_acceleration_source():
    # The tool then is where the reference ends each tick: the loop's slowest roots are the
    # acceleration source's (the servo's own roots are fast and vanish within a tick).
    p = row(force_gain=2.0, force_integral_gain=20.0, force_washout_time=0.5)
    for k in (2e3, 2e4):
        ideal = closed_loop_matrix(p, H, k, 0.0, 1)
        stiff = closed_loop_matrix(p, H, k, 0.0, 1, servo(5e4))
        slow_ideal = np.sort(np.abs(np.linalg.eigvals(ideal)))[-3:]
        slow_stiff = np.sort(np.abs(np.linalg.eigvals(stiff)))[-3:]
        np.testing.assert_allclose(slow_stiff, slow_ideal, rtol=2e-3)


def test_a_row_stable_on_the_servo_settles_the_touch_at_the_preload():
    # The matrix says the loop is stable on the servo; the substepped touch simulation of the same
    # loop then ends at F_d (the servo's feed-forward and the integral leave no steady error).
    s, k = servo(40.0), 5.0e3
    p = row(force_gain=1.0)
    A = closed_loop_matrix(p, H, k, 0.0, 0, s)
    assert spectral_radius(A) < 1.0
    # The loop holds F_d on the servo: the touch's force ends at F_d, whatever its transient.
    peak = touch_peak(p, H, linear(k), 0.0, 0, 0.002, latch="position", arm=s, duration=3.0)
    settled = touch_peak(
        p, H, linear(k), 0.0, 0, 0.002, latch="position", arm=s, duration=3.0, settled_after=2.5
    )
    assert peak >= 0.5 and settled < 1e-3 * 0.5


def test_a_slower_servo_lags_more_and_the_touch_peaks_higher():
    # The tool overshoots the reference's stop by about v / (e omega) (a critically damped lag):
    # a slower servo presses a stiff contact harder at the same touch speed.
    p = row(force_gain=0.5)
    stiff = linear(2e4)
    peaks = [
        touch_peak(p, H, stiff, 0.0, 1, 0.01, latch="position", arm=servo(w)) for w in (80, 40, 20)
    ]
    assert peaks[0] < peaks[1] < peaks[2]
    # and a lag the acceleration source does not have
    assert touch_peak(p, H, stiff, 0.0, 1, 0.01, latch="position") < peaks[0]


def test_the_unload_on_a_servo_is_later_than_on_an_acceleration_source():
    p = row(force_gain=0.5, lift_speed=0.02)
    press = linear(5e3)
    t_ideal = unload_time(p, H, press, 1)
    t_servo = unload_time(p, H, press, 1, arm=servo(40.0))
    assert t_ideal < t_servo < np.inf


def _request(curves, delta=-0.01, arm=None):
    return DesignRequest(
        contact_force=0.5, period=H, contact=ContactRange(tuple(curves)),
        sensor=SensorModel(0.0, H), arm=arm, delta=delta, latch="position",
    )  # fmt: skip


def test_a_design_on_a_servo_keeps_its_margins_on_that_servo():
    s = servo(38.7)
    d = design_force_row(_request([linear(4e3)], arm=s))
    p = row(
        force_gain=d.force_gain, force_damping=d.force_damping,
        force_integral_gain=d.force_integral_gain, force_washout_time=d.force_washout_time,
        force_filter_bandwidth=d.force_filter_bandwidth,
    )  # fmt: skip
    for nd in (1, 2):  # the sensor's tick and the design's margin
        assert spectral_radius(closed_loop_matrix(p, H, 8e3, 0.0, nd, s)) < 1.0


def test_a_touch_too_fast_for_the_servo_on_a_stiff_tool_is_refused_naming_delta():
    # A stiff tool (2e4 N/m at 0.5 N) on a 38.7 rad/s servo: the tool's lag at 10 mm/s presses it
    # past 1.5 F_d whatever the row; the refusal names delta and the touch speed that holds.
    import re

    with pytest.raises(ValueError, match=r"^modulation\.delta = -0\.01 is invalid") as refused:
        design_force_row(_request([linear(2e4)], arm=servo(38.7)))
    bound = float(re.search(r"allowed >= (-[0-9.e-]+) m/s", str(refused.value)).group(1))
    # The lag is about v / (e omega): the peak k v / (e omega) reaches 1.5 F_d near 3.5 mm/s.
    assert -1.5 * 0.5 * np.e * 38.7 / 2e4 < bound < 0.0
    slower = design_force_row(_request([linear(2e4)], delta=bound, arm=servo(38.7)))
    assert slower.touch_peak_ratio <= 1.5


def test_the_servo_at_the_iiwas_tool_is_its_gains_times_the_tools_mass():
    # Uniform joint gains kp = w^2, kd = 2 w: the servo along any normal is m w^2 and 2 m w, m the
    # tool's mass along it (1 / n^T J M^-1 J^T n): a closed form of stations.servo.
    from drake_contact.stations.arm import TIP_FRAME, TOOL, SolveToolNormalIK
    from drake_contact.stations.iiwa import IIWA, MakeIiwaControlPlant
    from drake_contact.stations.servo import servo_at_tool

    plant = MakeIiwaControlPlant()
    tip = plant.GetFrameByName(TIP_FRAME, plant.GetModelInstanceByName(TOOL))
    n = np.array([0.0, 0.0, 1.0])
    q = SolveToolNormalIK(plant, IIWA, np.array([0.45, 0.0, 0.3]), n)
    w = 30.0
    s = servo_at_tool(plant, tip, q, n, np.full(7, w * w), np.full(7, 2 * w))
    assert s.stiffness == pytest.approx(s.mass * w * w, rel=1e-9)
    assert s.damping == pytest.approx(2 * s.mass * w, rel=1e-9)
    # Drake's default gains: between the wrist's and the shoulder's
    from drake_contact.stations.servo import IIWA_DRIVER_KP

    kp = np.array(IIWA_DRIVER_KP)
    d = servo_at_tool(plant, tip, q, n, kp, 2 * np.sqrt(kp))
    assert kp.min() * d.mass <= d.stiffness <= kp.max() * d.mass
