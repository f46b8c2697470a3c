"""The surfaces the law acts on: a plane and a curved surface (sphere, cylinder), each with its
local frame ``(xn, Q)`` at any point (plain numpy)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from operator import mul, sub

import numpy as np

from drake_contact import checks as _v


def orthonormal_basis(normal) -> np.ndarray:
    """``Q = [q1 ... qd]`` with ``q1 = normal / |normal|`` (a Householder reflection of ``e1``).

    Deterministic and smooth in ``normal`` except where ``q1`` passes through ``e1``.
    """
    n = _v.vector("surface.normal", normal)
    norm = np.linalg.norm(n)
    if not norm > 0.0:
        _v.fail("surface.normal", normal, "a non-zero vector")
    q1 = n / norm
    d = q1.shape[0]
    w = -q1.copy()
    w[0] += 1.0
    ww = w @ w
    if ww < 1e-24:
        return np.eye(d)
    return np.eye(d) - 2.0 * np.outer(w, w) / ww


@dataclass(frozen=True)
class PlaneSurface:
    """The plane through ``point`` with outward ``normal`` (any dimension d >= 2)."""

    normal: np.ndarray
    point: np.ndarray
    Q: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        Q = orthonormal_basis(self.normal)
        point = _v.vector("surface.point", self.point, Q.shape[0])
        object.__setattr__(self, "Q", Q)
        object.__setattr__(self, "normal", Q[:, 0].copy())
        object.__setattr__(self, "point", point)
        object.__setattr__(self, "_q1_floats", tuple(Q[:, 0].tolist()))
        object.__setattr__(self, "_p_floats", tuple(point.tolist()))

    @property
    def dim(self) -> int:
        return self.Q.shape[0]

    @property
    def q1(self) -> np.ndarray:
        return self.Q[:, 0]

    def distance(self, x) -> np.ndarray:
        """Signed distance ``q1^T (x - p)`` of one point (d,) or of N points (N, d)."""
        return (np.asarray(x, dtype=float) - self.point) @ self.q1

    def project(self, x) -> np.ndarray:
        """The foot of the normal through ``x`` on the plane."""
        x = np.asarray(x, dtype=float)
        return x - np.multiply.outer(self.distance(x), self.q1)

    def moved(self, R, t) -> PlaneSurface:
        """This plane moved rigidly by ``x -> R x + t``."""
        return PlaneSurface(np.asarray(R) @ self.normal, np.asarray(R) @ self.point + t)

    def local_frame(self, X) -> tuple[np.ndarray, np.ndarray]:
        """``(xn, Q)`` at N points (N, d): distances (N,) and the basis, (N, d, d) (a view)."""
        X = np.asarray(X, dtype=float)
        return self.distance(X), np.broadcast_to(self.Q, (X.shape[0], *self.Q.shape))

    def normal_rate(self, X, V) -> np.ndarray:
        """``xdot^T (d q1 / dx) xdot``: zero, the normal of a plane does not turn."""
        return np.zeros(np.asarray(X).shape[0])

    def frame_one(self, x, xdot) -> tuple[float, tuple, float, float]:
        """``(xn, q1, vn, normal_rate)`` at one state, in plain floats (x, xdot: d floats each)."""
        q = self._q1_floats
        xn = sum(map(mul, map(sub, x, self._p_floats), q))
        return xn, q, sum(map(mul, xdot, q)), 0.0


def orthonormal_bases(normals) -> np.ndarray:
    """``orthonormal_basis`` of N unit normals at once: (N, d) -> (N, d, d)."""
    q1 = np.asarray(normals, dtype=float)
    n, d = q1.shape
    w = -q1.copy()
    w[:, 0] += 1.0
    ww = np.einsum("ni,ni->n", w, w)
    flat = ww < 1e-24
    Q = np.eye(d) - 2.0 * np.einsum("ni,nj->nij", w, w) / np.where(flat, 1.0, ww)[:, None, None]
    Q[flat] = np.eye(d)
    return Q


@dataclass(frozen=True)
class CurvedSurface:
    """A sphere (``axis=None``) or a cylinder (``axis`` its direction) of ``radius`` about ``point``.

    ``Gamma``'s distance is the signed distance to the surface (positive outside, where the tool
    is), ``q1`` its gradient, the outward normal at the nearest point; the basis is rebuilt at every
    state, so the normal-velocity law acts along the local normal. In 2-D both are a circle.
    """

    point: np.ndarray
    radius: float
    axis: np.ndarray | None = None

    def __post_init__(self):
        point = _v.vector("surface.point", self.point)
        object.__setattr__(self, "point", point)
        object.__setattr__(self, "radius", _v.positive("surface.radius", self.radius))
        if self.axis is not None:
            axis = _v.vector("surface.axis", self.axis, point.shape[0])
            norm = np.linalg.norm(axis)
            if not norm > 0.0:
                _v.fail("surface.axis", self.axis, "a non-zero vector")
            object.__setattr__(self, "axis", axis / norm)
        object.__setattr__(self, "_p_floats", tuple(self.point.tolist()))
        axis = None if self.axis is None else tuple(self.axis.tolist())
        object.__setattr__(self, "_axis_floats", axis)

    @property
    def dim(self) -> int:
        return self.point.shape[0]

    def frame_one(self, x, xdot) -> tuple[float, list, float, float]:
        """``(xn, q1, vn, normal_rate)`` at one state, in plain floats (as ``local_frame`` and
        ``normal_rate`` do for N states)."""
        r = list(map(sub, x, self._p_floats))
        v = xdot
        axis = self._axis_floats
        if axis is not None:
            ra = sum(map(mul, r, axis))
            r = [ri - ra * ai for ri, ai in zip(r, axis, strict=True)]
            va = sum(map(mul, v, axis))
            v = [vi - va * ai for vi, ai in zip(v, axis, strict=True)]
        dist = math.sqrt(sum(map(mul, r, r)))
        if dist == 0.0:
            _v.fail(
                "x", list(x), "a point off the surface's centre (axis), where the normal is defined"
            )
        q = [ri / dist for ri in r]
        vn = sum(map(mul, xdot, q))
        v_across = sum(map(mul, v, q))
        rate = (sum(map(mul, v, v)) - v_across * v_across) / dist
        return dist - self.radius, q, vn, rate

    def _radial(self, X) -> np.ndarray:
        r = np.asarray(X, dtype=float) - self.point
        if self.axis is not None:
            r = r - np.multiply.outer(r @ self.axis, self.axis)
        return r

    def distance(self, x) -> np.ndarray:
        return np.linalg.norm(self._radial(x), axis=-1) - self.radius

    def normal_at(self, x) -> np.ndarray:
        r = self._radial(x)
        norm = np.linalg.norm(r, axis=-1, keepdims=True)
        if np.any(norm == 0.0):
            _v.fail("x", x, "a point off the surface's centre (axis), where the normal is defined")
        return r / norm

    def project(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return x - self.distance(x)[..., None] * self.normal_at(x)

    def moved(self, R, t) -> CurvedSurface:
        """This surface moved rigidly by ``x -> R x + t``."""
        R = np.asarray(R, dtype=float)
        axis = None if self.axis is None else R @ self.axis
        return CurvedSurface(R @ self.point + t, self.radius, axis)

    def local_frame(self, X) -> tuple[np.ndarray, np.ndarray]:
        X = np.asarray(X, dtype=float)
        return self.distance(X), orthonormal_bases(self.normal_at(X))

    def normal_rate(self, X, V) -> np.ndarray:
        """``xdot^T (d q1 / dx) xdot = |v_perp|^2 / r``: how fast the normal turns under the tool.

        ``v_perp`` is the velocity across the normal (and, for a cylinder, across the axis) and
        ``r`` the distance to the centre (axis). ``d vn / dt = q1^T xddot + normal_rate``.
        """
        V = np.asarray(V, dtype=float)
        r = self._radial(X)
        dist = np.linalg.norm(r, axis=-1)
        if self.axis is not None:
            V = V - np.multiply.outer(V @ self.axis, self.axis)
        vn = np.einsum("ni,ni->n", V, r) / dist
        return (np.einsum("ni,ni->n", V, V) - vn * vn) / dist
