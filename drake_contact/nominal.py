"""Nominal dynamical systems f(x, xdot): plain numpy callables the modulation reshapes."""

from collections.abc import Callable

import numpy as np

from drake_contact import validation as _v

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
        return -self.D @ xdot - self.K @ (np.asarray(x) - self.target)


def _matrix(name, value, d):
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        _v.fail(name, value, f"a {d}x{d} matrix of finite numbers")
    if array.ndim == 0:
        array = array * np.eye(d)  # a scalar gain means a multiple of the identity
    if array.shape != (d, d) or not np.all(np.isfinite(array)):
        _v.fail(name, value, f"a {d}x{d} matrix of finite numbers (or a scalar)")
    return array
