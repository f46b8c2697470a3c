"""The paper's parameter helpers and conditions: Propositions 1 and 4, Theorem 1's condition,
Eq 26 and Objective 1's condition of an entry state, and the ideal touch of the approach."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from drake_contact import checks as _v
from drake_contact.law.equations import normal_gain_one
from drake_contact.law.integration import rk4_step
from drake_contact.law.params import ModulationParams


def proposition1(vn_max: float, an_max: float) -> tuple[float, float]:
    """``(rho, omega)`` from the normal velocity and acceleration limits (ERRATA item 1).

    ``rho = 3 vn_max^2 / |an_max|`` (m) and ``omega = |an_max| / (3 |vn_max|)`` (1/s).
    """
    vmax = abs(_v.finite_scalar("vn_max", vn_max))
    amax = abs(_v.finite_scalar("an_max", an_max))
    if vmax == 0.0:
        _v.fail("vn_max", vn_max, "a non-zero velocity bound (m/s)")
    if amax == 0.0:
        _v.fail("an_max", an_max, "a non-zero acceleration bound (m/s^2)")
    return 3.0 * vmax * vmax / amax, amax / (3.0 * vmax)


def proposition4(xn0: float, vn0: float, delta: float, eta_bar: float) -> tuple[float, float]:
    """``(v, omega)`` of Eq 16, so vn reaches delta by ``xn = eta_bar`` (ERRATA items 2 and 3).

    Requires ``vn0 < delta < 0`` (entering fast, region 1) and ``0 <= eta_bar < xn0``.
    """
    delta = _v.nonpositive("delta", delta)
    if not delta < 0.0:
        _v.fail("delta", delta, "< 0 for Proposition 4")
    vn0 = _v.finite_scalar("vn0", vn0)
    if not vn0 < delta:
        _v.fail("vn0", vn0, f"< delta = {delta} (region 1 of Theorem 2)")
    eta_bar = _v.nonnegative("eta_bar", eta_bar)
    xn0 = _v.finite_scalar("xn0", xn0)
    if not xn0 > eta_bar:
        _v.fail("xn0", xn0, f"> eta_bar = {eta_bar}")
    return -delta, (delta - vn0) / (xn0 - eta_bar)


def entry_omega(xn0: float, vn0: float, params: ModulationParams) -> float:
    """The approach's omega for an entry at ``(xn0, vn0)`` (heights above the believed surface).

    With ``eta_bar`` set and an entry faster than delta above ``eta_bar``: Proposition 4's Eq 16,
    ``(delta - vn0) / (xn0 - eta_bar)`` (v = -delta), so Eq 22 brings vn to delta at
    ``xn = eta_bar`` whatever the entry speed; capped by ``entry_acceleration_limit``, the arm's
    normal acceleration: the deceleration Eq 22 asks at the entry is ``omega |vn0 - (delta + v)|``.
    Otherwise ``params.omega`` (an entry already slower than delta needs no Eq 22).
    """
    p = params
    if p.eta_bar is None or not vn0 < p.delta or not xn0 > p.eta_bar:
        return p.omega
    omega = (p.delta - vn0) / (xn0 - p.eta_bar)
    if p.entry_acceleration_limit is not None:
        omega = min(omega, p.entry_acceleration_limit / abs(vn0 - (p.delta + p.v)))
    return omega


def time_to_delta(xn0: float, vn0: float, omega: float, v: float, delta: float) -> float:
    """``t*`` of Eq 25b: how long Eq 22 takes from ``vn0 < delta`` to ``vn = delta`` (s)."""
    return math.log((v + delta - vn0) / v) / omega


def touch_time_bound(
    xn0: float, vn0: float, eta: float, params: ModulationParams, omega: float | None = None
) -> float:
    """The least time (s) from an entry at ``(xn0, vn0)`` to the touch of a surface at ``eta``.

    Eq 22 takes ``t*`` (Eq 25b) to bring vn to delta at Eq 26's height; below it Objective 1
    allows no normal speed beyond ``|delta|``, so the rest, down to ``eta``, takes at least
    ``(height - eta) / |delta|``: ``t* + (height - eta) / |delta|`` (a surface above that height is
    met during Eq 22, no sooner than its own ``t``: the bound is then the time Eq 25 takes to
    reach it). ``omega`` defaults to ``entry_omega`` of the entry.
    """
    p = params
    w = entry_omega(xn0, vn0, p) if omega is None else omega
    if not vn0 < p.delta:
        return max(0.0, xn0 - eta) / abs(p.delta)
    height = eq26_height(xn0, vn0, w, p.v, p.delta)
    t_star = time_to_delta(xn0, vn0, w, p.v, p.delta)
    if eta <= height:
        return t_star + (height - eta) / abs(p.delta)
    # Eq 25: xn(t) = xn0 + (delta + v) t + (vn0 - delta - v) (1 - e^-wt) / w; solve xn(t) = eta.
    lo, hi = 0.0, t_star
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        xn = xn0 + (p.delta + p.v) * mid + (vn0 - p.delta - p.v) * (1 - math.exp(-w * mid)) / w
        lo, hi = (mid, hi) if xn > eta else (lo, mid)
    return hi


@dataclass(frozen=True)
class PressCurve:
    """A tool's normal contact force against its penetration into a rigid plane, sampled:
    ``depths`` (m, increasing from 0) and ``forces`` (N, non-decreasing), piecewise linear
    between the samples (``stations.plant.ToolPressCurve`` measures one)."""

    depths: tuple
    forces: tuple

    def force(self, depth: float) -> float:
        """The contact force (N) at a penetration ``depth`` (m)."""
        return float(np.interp(depth, self.depths, self.forces, left=0.0))

    def depth(self, force: float) -> float:
        """The penetration (m) that carries ``force`` (N), within the sampled range."""
        F = _v.positive("force", force)
        if F > self.forces[-1]:
            _v.fail(
                "modulation.contact_force", F, f"<= {self.forces[-1]:.4g} N (the press curve's)"
            )
        return float(np.interp(F, self.forces, self.depths))

    def stiffness(self, force: float) -> float:
        """``dF/dd`` (N/m) at the penetration that carries ``force``: the slope of the segment
        there (central over its neighbours)."""
        d = self.depth(force)
        i = int(np.clip(np.searchsorted(self.depths, d), 1, len(self.depths) - 1))
        lo, hi = max(i - 1, 0), min(i + 1, len(self.depths) - 1)
        return float((self.forces[hi] - self.forces[lo]) / (self.depths[hi] - self.depths[lo]))


def theorem1_omega_ok(xn0: float, vn0: float, omega: float) -> bool:
    """Condition (5): ``|vn0| / xn0 <= omega`` (no overshoot of the critically damped approach)."""
    return abs(vn0) / xn0 <= omega


def eq26_height(xn0: float, vn0: float, omega: float, v: float, delta: float) -> float:
    """Eq 26 (its first line, ERRATA item 9): the height at which Eq 22 brings vn up to delta.

    From ``(xn0, vn0)`` with ``vn0 < delta < 0``, Eq 22 gives (Eq 25b)
    ``vn(t) = (vn0 - v - delta) e^(-omega t) + delta + v``, which reaches delta at
    ``t* = ln((v + delta - vn0) / v) / omega``, and there
    ``xn(t*) = xn0 + (delta + v) t* + (vn0 - delta) / omega``. Eq 22 does not depend on xn, so
    ``approach_depth`` leaves this height unchanged.
    """
    vn0 = _v.finite_scalar("vn0", vn0)
    if not vn0 < delta < 0.0:
        _v.fail("vn0", vn0, f"< delta = {delta} < 0 (region 1 of Theorem 2, Eq 22)")
    t_star = math.log((v + delta - vn0) / v) / omega
    return float(xn0 + (delta + v) * t_star + (vn0 - delta) / omega)


def ideal_touch(
    xn0: float,
    vn0: float,
    params: ModulationParams,
    dt: float = 1e-3,
    t_max: float = 60.0,
    omega: float | None = None,
) -> tuple[float, float]:
    """``(t_touch, vn_touch)``: when and how fast the ideal pre-contact normal dynamics touch.

    RK4 of ``xn'' = h(xn + approach_depth, vn)`` (the law fully active, Gamma <= rho, on a plane
    and tracked exactly, with ``omega``, default the one this entry latches: ``entry_omega``) from
    ``(xn0, vn0)`` until ``xn = 0``, interpolated within the step.
    Returns ``(inf, nan)`` when it does not touch within ``t_max`` s (e.g. ``v / |delta| >= 2`` at
    ``approach_depth = 0``, ERRATA item 11). For choosing ``approach_depth`` over a spread of entries.
    """
    xn = _v.positive("xn0", xn0)
    vn = _v.finite_scalar("vn0", vn0)
    dt = _v.positive("dt", dt)
    t_max = _v.positive("t_max", t_max)
    shift = params.approach_depth
    if omega is None:
        omega = entry_omega(xn, vn, params)

    def acc(x, v):
        return normal_gain_one(x + shift, v, params, omega)

    t = 0.0
    while t < t_max:
        xn1, vn1 = rk4_step(acc, xn, vn, dt)
        if xn1 <= 0.0:
            frac = xn / (xn - xn1)
            return t + frac * dt, vn + frac * (vn1 - vn)
        xn, vn, t = xn1, vn1, t + dt
    return math.inf, math.nan


class Objective1Check(NamedTuple):
    """``objective1_condition`` of an entry state: whether it keeps Objective 1 and by how much."""

    holds: bool
    #: m: Eq 26's height minus the true surface's (``eta``) for an entry in region 1; None for an
    #: entry already at or above delta, which needs no condition.
    margin: float | None
    #: 1: vn0 < delta (Eq 22 first); 2: delta <= vn0 <= 0 (the band); 3: vn0 > 0 (Eq 24 first).
    region: int


def objective1_condition(
    xn0: float, vn0: float, params: ModulationParams, eta: float = 0.0, omega: float | None = None
) -> Objective1Check:
    """Does the entry state ``(xn0, vn0)`` (at Gamma = rho, heights above the believed plane) keep
    Objective 1, ``delta <= vn <= 0`` at the touch of the true surface ``xn = eta``?

    Exact for the inelastic law tracked ideally (Appendix D with the actual entry instead of the
    sufficient Eq 15): an entry in region 1 keeps it iff Eq 26's height is above the surface
    (``eq26_height > eta``, Eq 29 with the true eta); in the band (region 2) vn stays in
    ``[delta, 0]`` above the plane ``approach_depth`` below the believed one (docs/theory),
    which holds all the way to the touch of any surface above that plane; an entry moving away
    (region 3) turns at vn = 0 into the band above the surface (Eq 24 is continuous with Eq 23
    there), so it too needs nothing. A surface at or below ``-approach_depth`` is never touched
    (vn* -> 0 at that plane): Objective 1 holds vacuously, ``holds`` is True. The elastic law
    (Eq 4) needs condition (5), ``|vn0| / xn0 <= omega`` (Theorem 1, a known surface: eta is not
    used), reported with a None margin. ``omega`` is the one in force after the entry (default
    ``entry_omega`` of it: Proposition 4's with ``eta_bar``, else ``params.omega``).
    """
    xn0 = _v.finite_scalar("xn0", xn0)
    vn0 = _v.finite_scalar("vn0", vn0)
    eta = _v.finite_scalar("eta", eta)
    p = params
    if p.elastic:
        region = 1 if vn0 < p.delta else (2 if vn0 <= 0.0 else 3)
        return Objective1Check(theorem1_omega_ok(xn0, vn0, p.omega), None, region)
    if vn0 > 0.0:
        return Objective1Check(True, None, 3)
    if vn0 >= p.delta:
        return Objective1Check(True, None, 2)
    w = entry_omega(xn0, vn0, p) if omega is None else omega
    margin = eq26_height(xn0, vn0, w, p.v, p.delta) - eta
    return Objective1Check(bool(margin > 0.0), margin, 1)
