"""The force row's loop linearised about the held force, over one controller tick: its matrix
(``closed_loop_matrix``), its largest eigenvalue modulus over a range of contacts and delays
(``loop_radius``) and the check of given gains (``check_force_row``). Plain numpy."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from drake_contact import checks as _v
from drake_contact.law.force_filter import ForceFilter
from drake_contact.law.force_models import ArmAdmittance, PositionServo, SensorModel, as_ranges
from drake_contact.law.nominal import expm
from drake_contact.law.params import ModulationParams

# -- the loop, linearised about the held force -----------------------------------------------------


@functools.lru_cache(maxsize=4096)
def _arm_map(h: float, k: float, cd: float, arm: ArmAdmittance | None) -> np.ndarray:
    """``[z', v'] = Phi [z, v, a, dF_ff]`` over one tick: the tool's normal displacement from its
    equilibrium (out positive) under a held commanded acceleration ``a`` and a held feed-forward
    force change, against a contact of slope ``k`` and damping ``cd``."""
    M = np.zeros((5, 5))  # [z, v, r (the velocity reference), a, dF_ff]
    M[0, 1] = 1.0
    if arm is None:
        M[1, 3] = 1.0
    else:
        m, b = arm.mass, arm.damping
        M[1, :] = [-k / m, -(b + cd) / m, b / m, 1.0, -1.0 / m]
    M[2, 3] = 1.0
    T = np.zeros((5, 4))
    T[0, 0] = T[1, 1] = T[2, 1] = T[3, 2] = T[4, 3] = 1.0  # the reference starts at v
    return (expm(M * h) @ T)[:2]


@functools.lru_cache(maxsize=4096)
def _servo_map(h: float, k: float, cd: float, servo: PositionServo) -> np.ndarray:
    """``[z', v'] = Phi [z, v, z_d, v_d, dF_ff]`` over one tick: the tool's normal displacement
    from its equilibrium (out positive) pulled by the servo toward a target ``z_d`` moving at
    ``v_d`` (both held over the tick), against a contact of slope ``k`` and damping ``cd``."""
    K, B, m = servo.stiffness, servo.damping, servo.mass
    M = np.zeros((5, 5))  # [z, v, z_d, v_d, dF_ff]
    M[0, 1] = 1.0
    M[1, :] = [-(K + k) / m, -(B + cd) / m, K / m, B / m, -1.0 / m]
    return expm(M * h)[:2]


def _row_loop(p, h, k, cd, nd, plant, velocity):
    """The loop's matrix with the rows every arm shares: after the arm's ``plant`` states (the
    tool's ``z, v`` first), the sensor's ``nd`` late readings, the filter's two, the force error's
    integral (only when it acts: else a pure integrator outside the loop, an eigenvalue 1 of no
    consequence) and the washout's surface velocity, the row's damping on state ``velocity``.
    Returns ``(A, reading, f, a)``: the reading the law receives, its filtered force and the
    commanded acceleration, for the arm's own rows."""
    integrates = p.force_integral_gain > 0.0
    washes = p.force_washout_time is not None
    n = plant + nd + 2 + int(integrates) + int(washes)
    eye = np.eye(n)
    ez, ev, ew = eye[0], eye[1], eye[velocity]
    sample = -k * ez - cd * ev  # the force sampled at the tick (a deviation from F_d)
    first = plant  # the readings, then the filter's two
    reading = sample if nd == 0 else eye[first + nd - 1]
    if p.force_filter_bandwidth is None:
        f, rate = reading, (reading - eye[first + nd]) / h
        filt_rows = (reading, reading)  # the state keeps the last reading (and it again)
    else:
        flt = cached_filter(p.force_filter_bandwidth, h)
        s0, s1 = eye[first + nd], eye[first + nd + 1]
        f = flt.Phi[0, 0] * s0 + flt.Phi[0, 1] * s1 + flt.Gamma[0] * reading
        rate = flt.Phi[1, 0] * s0 + flt.Phi[1, 1] * s1 + flt.Gamma[1] * reading
        filt_rows = (f, rate)
    integral = eye[first + nd + 2] if integrates else np.zeros(n)
    surface = eye[n - 1] if washes else np.zeros(n)
    a = (
        p.force_gain * (f + p.force_rate_time * rate)
        + p.force_integral_gain * integral
        - p.force_damping * (ew - surface)
    )
    A = np.zeros((n, n))
    if nd:
        A[first] = sample
        for j in range(1, nd):
            A[first + j] = eye[first + j - 1]
    A[first + nd], A[first + nd + 1] = filt_rows
    # The row's own state moves after the tick's command, as the law's does.
    if integrates:
        A[first + nd + 2] = integral + h * f
    if washes:
        A[n - 1] = surface + (-math.expm1(-h / p.force_washout_time)) * (ew - surface)
    return A, reading, f, a


def _servo_loop_matrix(p, h, k, cd, nd, servo) -> np.ndarray:
    """``closed_loop_matrix`` on a ``PositionServo``: the state ``[z, v, z_r, v_r, readings...,
    F_f, dF_f, I, surface]``, the row's velocity feedback on the reference's ``v_r`` (what the
    controller is fed), the force read from the tool's ``z, v``."""
    A, reading, _, a = _row_loop(p, h, k, cd, nd, plant=4, velocity=3)
    ez, ev, er, ew = np.eye(len(A))[:4]
    # The reference over the tick, and the servo's target: its end, at the tick's mean velocity.
    r_end = er + h * ew + 0.5 * h * h * a
    v_mean = ew + 0.5 * h * a
    Phi = _servo_map(h, k, cd, servo)
    for row in (0, 1):
        A[row] = (
            Phi[row, 0] * ez + Phi[row, 1] * ev + Phi[row, 2] * r_end + Phi[row, 3] * v_mean
            + Phi[row, 4] * reading  # the feed-forward is the sensed force, as the DS holds it
        )  # fmt: skip
    A[2], A[3] = r_end, ew + h * a
    return A


def closed_loop_matrix(
    params: ModulationParams,
    period: float,
    stiffness: float,
    damping: float,
    delay_ticks: int,
    arm: ArmAdmittance | None = None,
) -> np.ndarray:
    """The force row's closed loop over one tick, linearised about ``F_d``: the map of
    ``[z, v, readings..., F_f, dF_f, I, surface]`` (the filter state, the last raw reading
    without a filter; I the integral of the force's error; surface the washout's velocity)
    from one tick to the next, on a contact of slope ``stiffness`` (N/m) and Hunt-Crossley
    damping ``damping`` (N s/m: ``d F_d``), the sensor ``delay_ticks`` late."""
    h, k, cd, nd = float(period), float(stiffness), float(damping), int(delay_ticks)
    if isinstance(arm, PositionServo):
        return _servo_loop_matrix(params, h, k, cd, nd, arm)
    A, _, f, a = _row_loop(params, h, k, cd, nd, plant=2, velocity=1)
    ez, ev = np.eye(len(A))[:2]
    Phi = _arm_map(h, k, cd, arm)
    A[0] = Phi[0, 0] * ez + Phi[0, 1] * ev + Phi[0, 2] * a + Phi[0, 3] * f
    A[1] = Phi[1, 0] * ez + Phi[1, 1] * ev + Phi[1, 2] * a + Phi[1, 3] * f
    return A


@functools.lru_cache(maxsize=64)
def cached_filter(bandwidth: float, period: float) -> ForceFilter:
    return ForceFilter(bandwidth, period)


def spectral_radius(A) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def _stiffness_points(k_lo: float, k_hi: float, n: int = 5) -> np.ndarray:
    return np.geomspace(k_lo, k_hi, n) if k_hi > k_lo else np.array([k_hi])


def loop_radius(
    params, period, contact, contact_force, delay_ticks, arm=None, stiffness_margin=1.0
) -> float:
    """The largest closed-loop eigenvalue modulus over every range of ``contact`` (a
    ``ContactRange`` or several): its slopes at ``contact_force`` up to ``stiffness_margin`` times
    its stiffest, the ends of its dissipation and relaxation ranges, every delay from 0 to
    ``delay_ticks`` (with and without ``arm``)."""
    worst = 0.0
    # An admittance is checked beside the acceleration source it refines; a position servo is
    # the robot itself (its controller closes on the reference, not on the tool).
    if isinstance(arm, PositionServo):
        arms = (arm,)
    else:
        arms = (None,) if arm is None else (None, arm)
    for c in as_ranges(contact):
        k_lo, k_hi = c.stiffness(contact_force)
        for k in _stiffness_points(k_lo, stiffness_margin * k_hi):
            for cd in c.dampings(contact_force, k):
                for nd in range(int(delay_ticks) + 1):
                    for a in arms:
                        A = closed_loop_matrix(params, period, k, cd, nd, a)
                        worst = max(worst, spectral_radius(A))
    return worst


@dataclass(frozen=True)
class LoopCheck:
    """``check_force_row``'s verdict: the largest closed-loop eigenvalue modulus a tick over the
    range (``spectral_radius``) and at its margins (``margin_spectral_radius``)."""

    spectral_radius: float
    margin_spectral_radius: float

    @property
    def stable(self) -> bool:
        return self.spectral_radius < 1.0

    @property
    def holds_margins(self) -> bool:
        return self.margin_spectral_radius < 1.0


def check_force_row(
    params: ModulationParams,
    period: float,
    contact,
    sensor: SensorModel,
    *,
    arm: ArmAdmittance | None = None,
    stiffness_margin: float = 2.0,
    delay_margin_ticks: int = 1,
) -> LoopCheck:
    """The loop of ``params``' force row (gains chosen by hand, or a design's) over ``contact``
    and ``sensor``: stable, and stable at the margins."""
    F_d = _v.positive("modulation.contact_force", params.contact_force)
    h = _v.positive("controller.period", period)
    nd = sensor.ticks(h)
    return LoopCheck(
        loop_radius(params, h, contact, F_d, nd, arm),
        loop_radius(params, h, contact, F_d, nd + delay_margin_ticks, arm, stiffness_margin),
    )
