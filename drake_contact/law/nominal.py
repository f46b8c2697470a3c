"""Nominal dynamical systems f(x, xdot): plain numpy callables the modulation reshapes."""

from collections.abc import Callable

import numpy as np

from drake_contact import checks as _v
from drake_contact.law.integration import rk4_step

#: A nominal DS: (x, xdot) -> f, arrays of shape (d,) (m, m/s -> m/s^2).
NominalDS = Callable[[np.ndarray, np.ndarray], np.ndarray]


class LinearSecondOrderDS:
    """``f(x, xdot) = -c D xdot - c^2 K (x - x_target)`` with full (possibly coupled) D and K.

    ``c = time_scale`` runs the same paths ``c`` times faster (x(t) -> x(c t)): every speed,
    the entry speed into the transition region among them, scales by ``c``.
    """

    def __init__(self, D, K, target, time_scale: float = 1.0):
        self.target = _v.vector("nominal.target", target)
        d = self.target.shape[0]
        c = _v.positive("nominal.time_scale", time_scale)
        self.D = c * _matrix("nominal.D", D, d)
        self.K = c * c * _matrix("nominal.K", K, d)

    def __call__(self, x, xdot):
        """``f`` at one state ``(d,)``, or at N states ``(N, d)`` at once (finite, of the DS's
        dimension: a ValueError naming ``x`` or ``xdot`` otherwise)."""
        try:
            if np.ndim(xdot) == 2:
                f = -xdot @ self.D.T - (x - self.target) @ self.K.T
            else:
                f = -self.D @ xdot - self.K @ (np.asarray(x) - self.target)
            if np.shape(f) == np.shape(xdot) == np.shape(x) and np.isfinite(f).all():
                return f
        except (TypeError, ValueError):
            pass
        self._refuse(x, xdot)

    def _refuse(self, x, xdot):
        _v.states(self.target.shape[0], x=x, xdot=xdot)
        # Valid arguments whose f is not finite floats (an overflow, an object array).
        _v.fail("x/xdot", [x, xdot], "a state at which f(x, xdot) is finite")

    def free_path(self, x, xdot, *, step: float, horizon: float, shift=None) -> np.ndarray:
        """Positions ``(N + 1, d)`` of ``xddot = f(x - shift, xdot)`` from ``(x, xdot)`` at
        ``t = 0, step, ..., N step >= horizon``: the exact solution (the transition matrix
        ``expm(A step)`` of the linear system, powered), the path a tool follows where nothing
        but this DS acts on it. ``shift``: the target moved by it (``x^t + shift``)."""
        d = self.target.shape[0]
        target = self.target if shift is None else self.target + np.asarray(shift, float)
        powers = self._transition_powers(float(step), int(np.ceil(horizon / step)))
        z0 = np.concatenate([np.asarray(x, float) - target, np.asarray(xdot, float)])
        return target + (powers @ z0)[:, :d]

    def slowest_rate(self) -> float:
        """1/s: the smallest decay rate of the DS's poles (``-max Re(lambda)``): its error shrinks
        at least as ``exp(-rate t)``."""
        return float(-np.linalg.eigvals(self._system_matrix()).real.max())

    def _system_matrix(self) -> np.ndarray:
        d = self.target.shape[0]
        return np.block([[np.zeros((d, d)), np.eye(d)], [-self.K, -self.D]])

    def _transition_powers(self, step: float, n: int) -> np.ndarray:
        """``[Phi^0, ..., Phi^n]`` with ``Phi = expm(A step)``, cached per ``(step, n)``."""
        cache = self.__dict__.setdefault("_powers", {})
        if (step, n) not in cache:
            phi = expm(self._system_matrix() * step)
            powers = np.empty((n + 1, *phi.shape))
            powers[0] = np.eye(len(phi))
            for k in range(n):
                powers[k + 1] = phi @ powers[k]
            cache[(step, n)] = powers
        return cache[(step, n)]


def expm(A) -> np.ndarray:
    """The matrix exponential of a small matrix: scaling and squaring of its Taylor series (to
    double precision once ``|A| / 2^s <= 1/2``; numpy has none and SciPy is not a dependency)."""
    A = np.asarray(A, float)
    norm = np.abs(A).sum(axis=0).max()
    s = max(0, int(np.ceil(np.log2(norm / 0.5)))) if norm > 0.5 else 0
    B = A / 2.0**s
    term, out = np.eye(len(A)), np.eye(len(A))
    for k in range(1, 20):
        term = term @ B / k
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


def _matrix(name, value, d):
    if isinstance(value, str | bytes | dict):  # numpy reads "0" as a number
        _v.fail(name, value, f"a {d}x{d} matrix of finite numbers (or a scalar)")
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        _v.fail(name, value, f"a {d}x{d} matrix of finite numbers")
    if array.ndim == 0:
        array = array * np.eye(d)  # a scalar gain means a multiple of the identity
    if array.shape != (d, d) or not np.all(np.isfinite(array)):
        _v.fail(name, value, f"a {d}x{d} matrix of finite numbers (or a scalar)")
    return array


#: Section IV's nominal DS on the KUKA iiwa: ``f = -40 xdot - K (x - x^t)`` with K's last row
#: ``[4000, 4000, 400]`` (the normal row driven by both tangential errors), in the frame
#: ``[t1, t2, n]`` of ``paper_frame``: critically damped at 20 1/s on every axis (s^2 + 40 s + 400).
PAPER_D = 40.0 * np.eye(3)
PAPER_K = np.array([[400.0, 0.0, 0.0], [0.0, 400.0, 0.0], [4000.0, 4000.0, 400.0]])


def paper_frame(normal, start, target) -> np.ndarray:
    """``R = [t1, t2, n]`` (columns, world): the frame in which Section IV's K is written here.

    ``n`` is the surface's unit normal; ``t2`` the unit tangential part of ``start - target`` and
    ``t1 = t2 x n``, so that the start's tangential error is ``+|e_t|`` along t2. The paper's
    values "were chosen such that the robot enters the transition region": its coupling
    ``-4000 (e_t1 + e_t2)`` pulls the tool toward the surface for a positive tangential error, so
    orienting t2 this way keeps that property on any layout (with the paper's literal world axes,
    our start at y < y^t would be pushed away from the table). A start with no tangential error
    takes the tangents of ``law.orthonormal_basis``.
    """
    from drake_contact.law import orthonormal_basis

    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    e = np.asarray(start, float) - np.asarray(target, float)
    e_t = e - (e @ n) * n
    if np.linalg.norm(e_t) < 1e-9:
        Q = orthonormal_basis(n)
        t2 = Q[:, 2]
    else:
        t2 = e_t / np.linalg.norm(e_t)
    t1 = np.cross(t2, n)
    return np.column_stack([t1, t2, n])


def paper_gains(normal, start, target) -> tuple[np.ndarray, np.ndarray]:
    """``(D, K)`` of Section IV's nominal DS in the world frame (``R PAPER_* R^T``, R of
    ``paper_frame``), at the paper's own time scale."""
    R = paper_frame(normal, start, target)
    return R @ PAPER_D @ R.T, R @ PAPER_K @ R.T


def path_peaks(D, K, start, target, above=None, t_max=None, dt=None) -> tuple[float, float]:
    """``(peak |xdot|, peak |f|)`` of ``xddot = -D xdot - K (x - target)`` from ``start`` at rest
    (RK4), over the path while ``above(x)`` holds (all of it when None): e.g. above the transition
    region, where the modulation has not taken over. The step and span follow the slowest pole."""
    D, K = np.asarray(D, float), np.asarray(K, float)
    x = np.asarray(start, float).copy()
    target = np.asarray(target, float)
    v = np.zeros_like(x)
    poles = np.linalg.eigvals(np.block([[np.zeros_like(K), np.eye(len(x))], [-K, -D]]))
    slowest, fastest = np.abs(poles.real).min(), np.abs(poles).max()
    dt = dt or 0.02 / fastest
    t_max = t_max or 20.0 / slowest

    def acc(x, v):
        return -D @ v - K @ (x - target)

    speed, accel = 0.0, float(np.linalg.norm(acc(x, v)))
    for _ in range(int(t_max / dt)):
        if above is not None and not above(x):
            break
        x, v = rk4_step(acc, x, v, dt)
        speed = max(speed, float(np.linalg.norm(v)))
        accel = max(accel, float(np.linalg.norm(acc(x, v))))
    return speed, accel


def fitted_time_scale(
    D, K, start, target, peak_speed: float, peak_acceleration: float, above=None
) -> float:
    """The time scale c that makes ``-c D xdot - c^2 K (x - target)`` fit the arm: its peak tool
    speed <= ``peak_speed`` and its peak acceleration <= ``peak_acceleration`` along the path from
    ``start`` (``path_peaks``). Time scaling keeps the path (x(t) -> x(c t)), so speeds scale by c
    and accelerations by c^2: ``c = min(peak_speed / S, sqrt(peak_acceleration / A))``."""
    vmax = _v.positive("nominal.peak_speed", peak_speed)
    amax = _v.positive("nominal.peak_acceleration", peak_acceleration)
    speed, accel = path_peaks(D, K, start, target, above)
    return float(min(vmax / speed if speed > 0 else np.inf, np.sqrt(amax / accel)))
