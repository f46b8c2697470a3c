"""The sensed normal force, filtered: a second-order critically damped low-pass whose state gives
the force and its rate (the force row reads both; docs/theory/force-row.md)."""

from __future__ import annotations

import math

import numpy as np

from drake_contact import checks as _v
from drake_contact.law.nominal import expm


class ForceFilter:
    """``F_f = w^2 / (s + w)^2 F_m``, sampled every ``period``: ``step(state, reading)`` is the
    state ``[F_f, dF_f/dt]`` after a reading held over the period that ends now (the exact
    discretisation of the continuous filter, so its DC gain is 1 and its rate has no raw
    difference in it: at high frequency it falls off as ``w^2 / s``)."""

    def __init__(self, bandwidth: float, period: float):
        w = _v.positive("modulation.force_filter_bandwidth", bandwidth)
        h = _v.positive("period", period)
        A = np.array([[0.0, 1.0], [-w * w, -2.0 * w]])
        M = np.zeros((3, 3))
        M[:2, :2] = A
        M[1, 2] = w * w
        P = expm(M * h)
        self.bandwidth = w
        self.period = h
        self.Phi = P[:2, :2]
        self.Gamma = P[:2, 2]
        self._rows = self.Phi.tolist(), self.Gamma.tolist()
        # The state's steady covariance under unit white readings, P = Phi P Phi^T + G G^T
        # (a discrete Lyapunov equation, solved as (I - Phi (x) Phi) vec P = vec G G^T).
        G = np.outer(self.Gamma, self.Gamma).ravel()
        P = np.linalg.solve(np.eye(4) - np.kron(self.Phi, self.Phi), G).reshape(2, 2)
        #: The filtered force's standard deviation per unit of the readings' (white noise).
        self.noise_gain = float(np.sqrt(P[0, 0]))

    def step(self, state, reading: float) -> tuple[float, float]:
        """``(F_f, dF_f/dt)`` after ``reading`` (N), from ``state`` (the last ``(F_f, dF_f/dt)``)."""
        (a, b), (c, d) = self._rows[0]
        g0, g1 = self._rows[1]
        f, fd = state
        return a * f + b * fd + g0 * reading, c * f + d * fd + g1 * reading


#: The row's own state (the force error's integral, the surface's velocity estimate) starts to
#: move once the filtered force has first come within this fraction of contact_force of it: a
#: held contact's errors, not the loading ramp of a touch, which would wind it up into an
#: overshoot.
INTEGRAL_BAND = 0.2


class ForceReading:
    """What the law reads of the force sensor a tick, and the force row's own state, as numbers.

    The state is ``(F_f, dF_f, I, u, held)``: the filtered normal force and its rate
    (``ForceFilter`` when ``params`` has a ``force_filter_bandwidth``; the reading itself, and its
    rate by differences, without), the integral of the force's error over the contact (N s), the
    surface's estimated normal velocity u (m/s: the tool's own normal velocity, low-passed with
    ``force_washout_time``), the velocity the row's damping lets it follow, and whether the
    contact has been held (1: the force has come within ``INTEGRAL_BAND`` of contact_force).

    ``step(state, reading)`` gives ``(F_f, dF_f)`` of the new normal reading (N) for this tick's
    law; ``bias(state, F_f)`` the row's own terms, ``g_I I + c u`` (0 while unloaded);
    ``pressed(state)`` whether the contact has been held, so the slide may start (the law holds
    the tool at x^c until then: wiping with an unloaded tool is not wiping); ``advance(state, phase, vn)`` the
    integral, the estimate and the flag after the tick, in the phase the law chose: in CONTACT and
    STOPPED, once held, I gains ``h (F_f - contact_force)`` and u moves toward vn, while loaded
    (unloaded, in a hop, both hold); before (the approach, the loading ramp of the touch) the
    row's proportional part acts alone and nothing winds up; outside contact all are 0."""

    def __init__(self, params, period: float):
        self._params = params
        self._h = float(period)
        w = params.force_filter_bandwidth
        self._filter = None if w is None else ForceFilter(w, period)
        tau = params.force_washout_time
        self._alpha = 0.0 if tau is None else -math.expm1(-self._h / tau)

    def step(self, state, reading: float) -> tuple[float, float]:
        if self._filter is None:
            return reading, (reading - state[0]) / self._h
        return self._filter.step(state[:2], reading)

    def bias(self, state, f: float) -> float:
        """The row's own terms for a tick whose filtered force is ``f``: none while unloaded
        (below ``contact_detection_force``: the row then approaches at its own speed, whatever
        the integral holds)."""
        p = self._params
        if f < p.contact_detection_force:
            return 0.0
        return p.force_integral_gain * state[2] + p.force_damping * state[3]

    def pressed(self, state) -> bool:
        """Whether the contact has been held (the flag), so the slide may start: always without
        a force row (the paper's law slides at the touch)."""
        return self._params.contact_force <= 0.0 or bool(state[4])

    def advance(self, state, phase: int, vn: float) -> tuple[float, float, float]:
        from drake_contact.law.params import Phase

        if phase != Phase.CONTACT and phase != Phase.STOPPED:
            return 0.0, 0.0, 0.0
        p = self._params
        f, integral, u, held = state[0], state[2], state[3], state[4]
        if not held and abs(f - p.contact_force) <= INTEGRAL_BAND * p.contact_force:
            held = 1.0
        if not held or f < p.contact_detection_force:
            return integral, u, held
        return integral + self._h * (f - p.contact_force), u + self._alpha * (vn - u), held
