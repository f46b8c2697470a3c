"""The force row's transients on a press curve, simulated tick by tick with the late, filtered
reading: the touch's force peak (``touch_peak``, ``worst_touch``) and the unload at the departure
(``unload_time``). Plain numpy."""

from __future__ import annotations

import bisect
import functools
import math

from drake_contact import checks as _v
from drake_contact.law.force_filter import INTEGRAL_BAND
from drake_contact.law.force_loop import cached_filter
from drake_contact.law.force_models import ArmAdmittance, PositionServo, as_ranges
from drake_contact.law.params import ModulationParams
from drake_contact.law.theory import PressCurve

#: Substeps of a tick in the touch and unload simulations.
SUBSTEPS = 20


def worst_touch(params, period, contact, delay_ticks, speed, *, latch, arm=None) -> float:
    """``touch_peak``'s largest over the ranges of ``contact``: each one's stiffest and softest
    press curves (the stiffest overshoots at the touch, the softest loads slowest) at the top of
    its dissipation and relaxation ranges."""
    F = params.contact_force
    return max(
        touch_peak(
            params,
            period,
            curve,
            c.dissipation[1],
            delay_ticks,
            speed,
            relaxation=c.relaxation[1],
            latch=latch,
            arm=arm,
        )  # fmt: skip
        for c in as_ranges(contact)
        for curve in (c.stiffest(F), c.softest(F))
    )


# -- the touch and the departure, with the press curve -------------------------------------------


@functools.lru_cache(maxsize=64)
def _force_of_depth(press: PressCurve):
    """``press.force`` as a plain-float function (``np.interp`` costs microseconds a call)."""
    depths, forces = list(map(float, press.depths)), list(map(float, press.forces))
    last = len(depths) - 1

    def force(e: float) -> float:
        if e <= 0.0:
            return 0.0
        i = bisect.bisect_right(depths, e)
        if i > last:
            return forces[last]
        d0, d1 = depths[i - 1], depths[i]
        return forces[i - 1] + (forces[i] - forces[i - 1]) * (e - d0) / (d1 - d0)

    return force


@functools.lru_cache(maxsize=64)
def _slope_of_depth(press: PressCurve):
    """The press curve's slope dF/de (N/m) at a depth, segment by segment, as a plain function."""
    depths, forces = list(map(float, press.depths)), list(map(float, press.forces))
    last = len(depths) - 1

    def slope(e: float) -> float:
        i = min(max(bisect.bisect_right(depths, e), 1), last)
        return (forces[i] - forces[i - 1]) / (depths[i] - depths[i - 1])

    return slope


def touch_peak(
    params: ModulationParams,
    period: float,
    press: PressCurve,
    dissipation: float,
    delay_ticks: int,
    approach_speed: float,
    *,
    relaxation: float = 0.0,
    latch: str = "force",
    arm: ArmAdmittance | PositionServo | None = None,
    duration: float = 0.8,
    settled_after: float | None = None,
) -> float:
    """The largest contact force (N) when the tool reaches the surface at ``approach_speed``
    (m/s) and the row takes over at the latch: ``"force"`` (the filtered reading reaches
    ``contact_detection_force``) or ``"position"`` (the first tick at or below the surface).

    The tool follows the commanded acceleration (or ``arm``'s admittance to the force not fed
    forward, or a ``PositionServo`` its reference, on whose velocity the row then closes), the force is ``press.force(e) (1 + d de/dt) + tau k(e) de/dt`` (Hunt-Crossley's
    ``dissipation`` d, SAP's ``relaxation`` tau on the slope k), sampled at the ticks, read
    ``delay_ticks`` late and filtered as the law does. With ``settled_after`` (s) it returns
    instead the largest ``|F - contact_force|`` from the later of that long after the first touch
    and the force's first reaching ``contact_force`` on: how far the held force strays from its
    target once the touch has loaded and settled."""
    p = params
    h = float(period)
    flt = None if p.force_filter_bandwidth is None else cached_filter(p.force_filter_bandwidth, h)
    press_force, press_slope = _force_of_depth(press), _slope_of_depth(press)
    dt = h / SUBSTEPS
    z, v = approach_speed * h * 1.5, -float(approach_speed)  # above the surface, approaching
    servo = arm if isinstance(arm, PositionServo) else None
    # A servo's reference (what the row closes on): at its steady lag, a tick behind the tool.
    zr, vr = (z - v * h, v) if servo else (z, v)
    state, buffer, F, peak = (0.0, 0.0), [0.0] * (delay_ticks + 1), 0.0, 0.0
    latched, last, integral, surface, held = False, 0.0, 0.0, 0.0, False
    t, touched, loaded, error = 0.0, None, False, 0.0
    washout = 0.0 if p.force_washout_time is None else -math.expm1(-h / p.force_washout_time)
    for _ in range(int(round(duration / h))):
        buffer = [F, *buffer[:-1]]
        reading = buffer[delay_ticks]
        if flt is None:
            f, rate, last = reading, (reading - last) / h, reading
        else:
            state = flt.step(state, reading)
            f, rate = state
        if not latched:
            latched = f >= p.contact_detection_force if latch == "force" else z <= 0.0
        vl = vr if servo else v  # the velocity the row is fed
        if latched:
            loaded = f >= p.contact_detection_force
            bias = p.force_integral_gain * integral + p.force_damping * surface if loaded else 0.0
            a = (
                p.force_gain * (f - p.contact_force + p.force_rate_time * rate)
                + bias
                - p.force_damping * vl
            )
            F_ff = reading if servo else f
            held = held or abs(f - p.contact_force) <= INTEGRAL_BAND * p.contact_force
            if held and f >= p.contact_detection_force:
                integral += h * (f - p.contact_force)
                surface += washout * (vl - surface)
        else:
            a, F_ff = (-approach_speed - vl) / h, 0.0
        r = v
        if servo:  # the target: the reference's end of tick, at its mean velocity
            z_d, v_d = zr + h * vr + 0.5 * h * h * a, vr + 0.5 * h * a
            zr, vr = z_d, vr + h * a
        for _ in range(SUBSTEPS):
            e = -z
            if e > 0.0:
                damping = press_force(e) * dissipation + relaxation * press_slope(e)
                F = max(0.0, press_force(e) - damping * v)
            else:
                F = 0.0
            if servo:
                dv = (servo.stiffness * (z_d - z) + servo.damping * (v_d - v) + F - F_ff) / (
                    servo.mass
                )
            elif arm is None:
                dv = a
            else:
                dv = a + (arm.damping * (r - v) + F - F_ff) / arm.mass
            v += dv * dt
            z += v * dt
            r += a * dt
            t += dt
            peak = max(peak, F)
            if touched is None and F > 0.0:
                touched = t
            loaded = loaded or F >= p.contact_force
            if settled_after is not None and loaded and t - touched >= settled_after:
                error = max(error, abs(F - p.contact_force))
    return peak if settled_after is None else error


def unload_time(
    params: ModulationParams,
    period: float,
    press: PressCurve,
    delay_ticks: int,
    duration: float = 1.0,
    arm: ArmAdmittance | PositionServo | None = None,
) -> float:
    """How long (s) after the switch to DEPARTED a tool held at ``contact_force`` on ``press``
    lifts off: the departure lifts it at ``lift_speed`` while its (late, filtered) reading says it
    is loaded. The ``departure_lead`` that makes it lift off physically at x^l."""
    p = params
    h = float(period)
    lift = _v.positive("modulation.lift_speed", p.lift_speed)
    dt = h / SUBSTEPS
    z, v = -press.depth(p.contact_force), 0.0
    if isinstance(arm, PositionServo):
        return _servo_unload_time(p, h, press, delay_ticks, duration, arm, lift, z)
    for i in range(int(round(duration / h))):
        a = p.force_damping * (lift - v)
        for j in range(SUBSTEPS):
            v += a * dt
            z += v * dt
            if z >= 0.0:
                return (i * SUBSTEPS + j + 1) * dt
    return math.inf


def _servo_unload_time(p, h, press, delay_ticks, duration, servo, lift, z) -> float:
    """``unload_time`` on a ``PositionServo``: the reference lifts at ``lift_speed``, the tool
    follows it, held down meanwhile by the feed-forward of the (late) reading it still has."""
    dt = h / SUBSTEPS
    press_force = _force_of_depth(press)
    F = p.contact_force
    zr, vr, v, buffer = z, 0.0, 0.0, [F] * (delay_ticks + 1)
    K, B, m = servo.stiffness, servo.damping, servo.mass
    for i in range(int(round(duration / h))):
        buffer = [F, *buffer[:-1]]
        F_ff = buffer[delay_ticks]
        a = p.force_damping * (lift - vr)
        z_d, v_d = zr + h * vr + 0.5 * h * h * a, vr + 0.5 * h * a
        zr, vr = z_d, vr + h * a
        for j in range(SUBSTEPS):
            F = press_force(-z)
            v += (K * (z_d - z) + B * (v_d - v) + F - F_ff) / m * dt
            z += v * dt
            if z >= 0.0:
                return (i * SUBSTEPS + j + 1) * dt
    return math.inf
