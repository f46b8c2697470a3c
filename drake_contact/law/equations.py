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


def normal_gain(xn, vn, params: ModulationParams) -> np.ndarray:
    """``h(xn, vn) = q1^T xddot`` of the fully active law: Eq 17 (elastic) or Eqs 22-24 (inelastic).

    For arrays; ``normal_gain_one`` is the same choice of equation for one state in plain floats.
    """
    xn = np.asarray(xn, dtype=float)
    vn = np.asarray(vn, dtype=float)
    w, v, delta = params.omega, params.v, params.delta
    critically_damped = normal_gain_critically_damped(xn, vn, w)
    if params.elastic:
        return critically_damped
    below = normal_gain_region1(xn, vn, w, v, delta)
    if delta < 0.0:
        band = normal_gain_band(xn, vn, w, v, delta)
    else:  # the band collapses to vn == 0 (see ``drake_contact.law``'s docstring)
        band = -w * w * xn
    return np.where(vn < delta, below, np.where(vn <= 0.0, band, critically_damped))


def normal_gain_one(xn: float, vn: float, params: ModulationParams) -> float:
    """``normal_gain`` at one state (floats): the same equations, chosen by ``if``."""
    w, delta = params.omega, params.delta
    if params.elastic or vn > 0.0:
        return normal_gain_critically_damped(xn, vn, w)
    if vn < delta:
        return normal_gain_region1(xn, vn, w, params.v, delta)
    if delta < 0.0:
        return normal_gain_band(xn, vn, w, params.v, delta)
    return -w * w * xn


def normal_gain_force(vn, f_measured, params: ModulationParams):
    """The force row (beyond the paper): ``force_gain (F_m - F_d) - force_damping vn``.

    Floats or arrays. ``F_m`` is the measured normal contact force (N, positive pushing the tool
    out) and ``F_d = contact_force``; see ``drake_contact.law``'s docstring for its steady state and stability.
    """
    return params.force_gain * (f_measured - params.contact_force) - params.force_damping * vn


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
