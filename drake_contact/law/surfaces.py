"""The surfaces, each with its local frame ``(xn, Q)`` at any point (plain numpy): those the law acts
on, a plane and a curved surface (sphere, cylinder), and set-up 2's fender, a true surface the
analysis measures against (its mesh: ``scenario.fender``)."""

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


# -- set-up 2: the fender (a true surface; the law believes a plane through its markers) ---------


@dataclass(frozen=True)
class FenderShape:
    """The panel's shape in its frame F (SI units); see the module docstring."""

    radius: float  # R, m: the crown's radius of curvature (about x_F)
    amplitude: float  # A, m: the bumps' amplitude
    wavelength: tuple[float, float]  # (L_u, L_v), m
    phase: tuple[float, float]  # (phi_u, phi_v), rad
    u_range: tuple[float, float]  # m, the panel's extent along x_F
    v_range: tuple[float, float]  # m, along y_F
    step: tuple[float, float]  # m, the mesh's grid step along u and v
    bottom: float  # m, z_F of the slab's flat bottom (below the lowest point of the top)


#: The fender of the ``fender`` scenario. R = 2.5 m is a gently curved panel: it sags 3.1 mm 0.125 m
#: from the crown (at x^c and x^l) and 46 mm under the start (0.475 m from it). A = 3 mm bumps with
#: wavelengths of 0.2 and 0.16 m slope by at most 5.4 deg (the crown adds 2.9 deg at x^c and x^l).
#: The grid, 10 mm across the slide (u) and 5 mm along it (v), keeps the flat triangles within
#: 0.24 mm of the smooth surface (``chord_error_bound``; 52 um at their centroids and diagonals).
FENDER = FenderShape(
    radius=2.5,
    amplitude=3e-3,
    wavelength=(0.2, 0.16),
    phase=(0.3, 1.1),
    u_range=(-0.15, 0.15),
    v_range=(-0.55, 0.45),
    step=(0.01, 0.005),
    bottom=-0.12,
)


def fender_height(u, v, shape: FenderShape = FENDER) -> np.ndarray:
    """``z_F`` of the panel's top at ``(u, v)`` (m, frame F)."""
    u, v = np.asarray(u, float), np.asarray(v, float)
    crown = -(shape.radius - np.sqrt(shape.radius**2 - v**2))
    ku, kv = (2 * math.pi / w for w in shape.wavelength)
    pu, pv = shape.phase
    return crown + shape.amplitude * np.sin(ku * u + pu) * np.sin(kv * v + pv)


def fender_gradient(u, v, shape: FenderShape = FENDER) -> tuple[np.ndarray, np.ndarray]:
    """``(dz/du, dz/dv)`` of ``fender_height``."""
    u, v = np.asarray(u, float), np.asarray(v, float)
    ku, kv = (2 * math.pi / w for w in shape.wavelength)
    pu, pv = shape.phase
    A = shape.amplitude
    dz_du = A * ku * np.cos(ku * u + pu) * np.sin(kv * v + pv)
    dz_dv = -v / np.sqrt(shape.radius**2 - v**2) + A * kv * np.sin(ku * u + pu) * np.cos(
        kv * v + pv
    )
    return dz_du, dz_dv


@dataclass(frozen=True)
class FenderSurface:
    """The panel ``shape`` with its frame F at ``origin`` (world, no rotation): the true surface.

    ``local_frame`` gives the signed distance to the smooth surface (its closest point, found by
    Gauss-Newton from the point below) and the bases whose first column is the normal there, like
    the law's surfaces, so the analysis measures against it the same way."""

    origin: tuple[float, float, float]
    shape: FenderShape = FENDER

    @property
    def dim(self) -> int:
        return 3

    def height(self, X) -> np.ndarray:
        """World z of the top below each point ``X[..., :2]``."""
        X = np.asarray(X, float)
        o = np.asarray(self.origin, float)
        return o[2] + fender_height(X[..., 0] - o[0], X[..., 1] - o[1], self.shape)

    def normal_at_uv(self, u, v) -> np.ndarray:
        gu, gv = fender_gradient(u, v, self.shape)
        n = np.stack([-gu, -gv, np.ones_like(gu)], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def closest_uv(self, X, iterations: int = 8) -> tuple[np.ndarray, np.ndarray]:
        """``(u, v)`` of the surface point closest to each ``X`` (frame F), by Gauss-Newton."""
        X = np.atleast_2d(np.asarray(X, float))
        r = X - np.asarray(self.origin, float)
        u, v = r[:, 0].copy(), r[:, 1].copy()
        for _ in range(iterations):
            z = fender_height(u, v, self.shape)
            gu, gv = fender_gradient(u, v, self.shape)
            # Minimise |r - s(u, v)|^2 with s = (u, v, z): the Jacobian of s is [[1,0],[0,1],[gu,gv]].
            e = np.stack([r[:, 0] - u, r[:, 1] - v, r[:, 2] - z], axis=-1)
            a, b, c = 1 + gu * gu, gu * gv, 1 + gv * gv
            ru = e[:, 0] + gu * e[:, 2]
            rv = e[:, 1] + gv * e[:, 2]
            det = a * c - b * b
            u = u + (c * ru - b * rv) / det
            v = v + (a * rv - b * ru) / det
        return u, v

    def local_frame(self, X) -> tuple[np.ndarray, np.ndarray]:
        """``(xn, Q)``: the signed distance of each point to the surface (positive above) and the
        orthonormal bases with the surface's normal at the closest point as first column."""
        X = np.atleast_2d(np.asarray(X, float))
        u, v = self.closest_uv(X)
        o = np.asarray(self.origin, float)
        s = np.stack([u, v, fender_height(u, v, self.shape)], axis=-1) + o
        n = self.normal_at_uv(u, v)
        xn = np.einsum("ni,ni->n", X - s, n)
        return xn, orthonormal_bases(n)

    def distance(self, x) -> np.ndarray:
        x = np.asarray(x, float)
        xn = self.local_frame(x.reshape(-1, 3))[0]
        return xn[0] if x.ndim == 1 else xn

    def project(self, x) -> np.ndarray:
        """The surface point closest to ``x`` (one point (3,) or N points (N, 3))."""
        x = np.asarray(x, float)
        u, v = self.closest_uv(x.reshape(-1, 3))
        s = np.stack([u, v, fender_height(u, v, self.shape)], axis=-1) + np.asarray(self.origin)
        return s[0] if x.ndim == 1 else s
