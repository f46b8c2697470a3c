"""The scalar pieces of the law, each an equation of the paper (floats, arrays or symbols)."""

from __future__ import annotations

import numpy as np

from drake_contact.law.params import ModulationParams, Task
from drake_contact.law.surfaces import PlaneSurface


def normal_gain_critically_damped(xn, vn, omega):
    """Eq 17 / Eq 24: ``-2 omega vn - omega^2 xn``. Works on floats, arrays and symbolic scalars."""
    return -2.0 * omega * vn - omega * omega * xn


def normal_gain_region1(xn, vn, omega, v, delta):
    """Eq 22 (``vn < delta``): ``-omega (vn - (delta + v))``, a first-order pull toward delta + v."""
    return -omega * (vn - (delta + v))


def normal_gain_band(xn, vn, omega, v, delta):
    """Eq 23 (``delta <= vn <= 0``, ``delta < 0``): ``(omega^2 xn + v omega) vn / delta - omega^2 xn``."""
    return (omega * omega * xn + v * omega) * (vn / delta) - omega * omega * xn


def normal_gain(xn, vn, params: ModulationParams, omega=None) -> np.ndarray:
    """``h(xn, vn) = q1^T xddot`` of the fully active law: Eq 17 (elastic) or Eqs 22-24 (inelastic).

    For arrays; ``normal_gain_one`` is the same choice of equation for one state in plain floats.
    ``omega`` (a scalar or one per state) replaces ``params.omega`` (Proposition 4's at an entry).
    """
    xn = np.asarray(xn, dtype=float)
    vn = np.asarray(vn, dtype=float)
    w = params.omega if omega is None else np.asarray(omega, dtype=float)
    v, delta = params.v, params.delta
    critically_damped = normal_gain_critically_damped(xn, vn, w)
    if params.elastic:
        return critically_damped
    below = normal_gain_region1(xn, vn, w, v, delta)
    if delta < 0.0:
        band = normal_gain_band(xn, vn, w, v, delta)
    else:  # the band collapses to vn == 0 (docs/theory/silent.md)
        band = -w * w * xn
    return np.where(vn < delta, below, np.where(vn <= 0.0, band, critically_damped))


def normal_gain_one(xn: float, vn: float, params: ModulationParams, omega=None) -> float:
    """``normal_gain`` at one state (floats): the same equations, chosen by ``if``."""
    w, delta = (params.omega if omega is None else omega), params.delta
    if params.elastic or vn > 0.0:
        return normal_gain_critically_damped(xn, vn, w)
    if vn < delta:
        return normal_gain_region1(xn, vn, w, params.v, delta)
    if delta < 0.0:
        return normal_gain_band(xn, vn, w, params.v, delta)
    return -w * w * xn


def normal_gain_force(vn, f_measured, params: ModulationParams, f_rate=0.0, target=None, bias=0.0):
    """The force row (beyond the paper): ``g ((F_m - F_ref) + tau dF_m/dt) + b - c vn``.

    Floats or arrays. ``F_m`` is the measured normal contact force (N, positive pushing the tool
    out), ``f_rate`` its rate (N/s), ``F_ref = target`` (default ``contact_force``; a departing
    tool unloads toward ``-contact_force``), ``g, c, tau = force_gain, force_damping,
    force_rate_time``; ``b = bias`` the row's terms of its own state (m/s^2,
    ``law.force_filter.ForceReading.bias``: ``g_I I + c u``, the force error's integral and the
    surface's estimated normal velocity u); docs/theory/force-row.md derives its stability.
    """
    ref = params.contact_force if target is None else target
    p = params
    proportional = p.force_gain * (f_measured - ref + p.force_rate_time * f_rate)
    return proportional + bias - p.force_damping * vn


def lift_gain(vn, params: ModulationParams):
    """The departure's lift (beyond the paper): ``c (lift_speed - vn)``, the normal velocity
    ``lift_speed`` reached at the force row's rate ``c = force_damping``. Floats or arrays."""
    return params.force_damping * (params.lift_speed - vn)


def slide_attractor(x, xdot, x_star, q1, omega, slide_speed, x_from=None):
    """Eq 6's ``w = -2 omega xdot - omega^2 (x - x*)``, its tangential pull capped at a speed.

    Written ``w = -2 omega (xdot - u)`` with ``u = -(omega / 2) (x - x*)``, the velocity it relaxes
    to; with ``slide_speed`` (m/s) the part of ``u`` across the normal ``q1`` is scaled down to at
    most that speed (so far from x* the tool slides at ``slide_speed``, near it Eq 6 is unchanged).
    With ``x_from`` (the slide's start, x^c) only the part along the path ``x_from -> x*`` is
    capped: a tool pushed off that path (friction, an arm's lag) is brought back to it at Eq 6's
    own rate, not at what the cap leaves of it. Arrays of N states ((N, d) each, ``q1`` (N, d));
    ``slide_speed`` None is Eq 6.
    """
    x, xdot, x_star, q1 = (np.asarray(a, dtype=float) for a in (x, xdot, x_star, q1))
    u = -0.5 * omega * (x - x_star)
    if slide_speed is not None:
        un = np.einsum("ni,ni->n", u, q1)
        ut = u - un[:, None] * q1
        across = np.zeros_like(ut)
        if x_from is not None:
            path = np.broadcast_to(x_star - np.asarray(x_from, dtype=float), ut.shape)
            path = path - np.einsum("ni,ni->n", path, q1)[:, None] * q1
            length = np.linalg.norm(path, axis=-1, keepdims=True)
            on = length > 0.0  # a path of no length (x* = x_from) has no across: all is capped
            t_hat = np.where(on, path / np.where(on, length, 1.0), 0.0)
            along = np.einsum("ni,ni->n", ut, t_hat)[:, None] * t_hat
            across = np.where(on, ut - along, 0.0)
            ut = ut - across
        speed = np.linalg.norm(ut, axis=-1)
        scale = np.where(speed > slide_speed, slide_speed / np.where(speed > 0, speed, 1.0), 1.0)
        u = un[:, None] * q1 + scale[:, None] * ut + across
    return -2.0 * omega * (xdot - u)


def fade_factor(gamma, params: ModulationParams) -> np.ndarray:
    """``s`` of Eq 3: 1 for ``Gamma <= rho``, ``exp((rho - Gamma) / sigma)`` beyond."""
    gamma = np.asarray(gamma, dtype=float)
    return np.exp(np.minimum(0.0, (params.rho - gamma) / params.sigma))


def leave_bump(x, surface: PlaneSurface, task: Task, params: ModulationParams) -> np.ndarray:
    """The term Eq 10 adds to ``q1^T x``.

    ``(rho - (x^l - x^c)^T (x^l - x)) exp(-(x^l - x)^T Sigma^-1 (x^l - x))``, with all points relative
    to an origin on the surface, as in the paper.
    """
    x = np.asarray(x, dtype=float)
    xl, xc = task.leave_point, task.contact_point
    Sigma = np.eye(surface.dim) if params.Sigma is None else params.Sigma
    r = xl - x
    quad = np.einsum("...i,ij,...j->...", r, np.linalg.inv(Sigma), r)
    return (params.rho - r @ (xl - xc)) * np.exp(-quad)
