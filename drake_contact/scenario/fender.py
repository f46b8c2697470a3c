"""Set-up 2 of the paper (Section IV): a bumpy metallic fender, and the plane the law believes in.

The paper approximates the fender by the plane through three motion-capture markers on it and names
that approximation as the main cause of its errors. Here the TRUE surface is a fixed panel model: a
section of a large-radius cylinder (a fender's crown) with smooth bumps, in its own frame F (+z up,
the crown line along +x_F, through the origin)::

    z_F(u, v) = -(R - sqrt(R^2 - v^2)) + A sin(2 pi u / L_u + phi_u) sin(2 pi v / L_v + phi_v)

It is meshed by ``fender_obj_text`` into a closed slab (the bumpy top, flat sides and bottom), the
file ``models/fender.obj`` that the station loads as a rigid hydroelastic mesh; a test regenerates it.
``FenderSurface`` is the same surface placed in the world (a translation of F), measured by the
analysis; ``plane_through_points`` is the law's plane. Plain numpy, no Drake.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drake_contact import checks as _v
from drake_contact.law import orthonormal_bases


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

#: The committed mesh of ``FENDER`` (``models/fender.obj``), loaded through ``models/fender.sdf``.
FENDER_MESH = "fender.obj"
FENDER_MODEL = "fender.sdf"


def _grid(lo: float, hi: float, step: float) -> np.ndarray:
    n = int(round((hi - lo) / step))
    if n < 1 or abs(lo + n * step - hi) > 1e-9:
        _v.fail("FenderShape.step", step, f"a step that divides [{lo}, {hi}] into whole cells")
    return lo + step * np.arange(n + 1)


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


def chord_error_bound(shape: FenderShape = FENDER) -> float:
    """m: an upper bound on how far the mesh's flat triangles lie from the smooth surface:
    ``kappa h^2 / 8`` with h the cells' diagonal and kappa a bound on the surface's curvature
    (its Hessian's norm: the crown's 1/R plus the bumps' A (k_u + k_v)^2)."""
    ku, kv = (2 * math.pi / w for w in shape.wavelength)
    R, v = shape.radius, max(map(abs, shape.v_range))
    kappa = R**2 / (R**2 - v**2) ** 1.5 + shape.amplitude * (ku + kv) ** 2
    h2 = shape.step[0] ** 2 + shape.step[1] ** 2
    return kappa * h2 / 8.0


def fender_obj_text(shape: FenderShape = FENDER) -> str:
    """The panel as a closed triangle mesh in Wavefront OBJ (frame F, m), outward-facing triangles.

    The top is the grid of ``shape.step`` with vertices on ``fender_height`` (each cell two
    triangles); the four sides drop from the top's edge to ``shape.bottom``; the bottom is a fan
    about its centre. Deterministic: fixed order, fixed formatting (``%.9f``)."""
    us = _grid(*shape.u_range, shape.step[0])
    vs = _grid(*shape.v_range, shape.step[1])
    nu, nv = len(us), len(vs)
    U, V = np.meshgrid(us, vs, indexing="ij")
    Z = fender_height(U, V, shape)
    if not shape.bottom < Z.min():
        _v.fail("FenderShape.bottom", shape.bottom, f"< {Z.min():.6g}, the top's lowest point")
    vertices = [(U[i, j], V[i, j], Z[i, j]) for i in range(nu) for j in range(nv)]

    def top(i, j):
        return i * nv + j + 1  # OBJ indices start at 1

    faces = []
    for i in range(nu - 1):
        for j in range(nv - 1):
            a, b, c, d = top(i, j), top(i + 1, j), top(i + 1, j + 1), top(i, j + 1)
            faces += [(a, b, c), (a, c, d)]  # counter-clockwise seen from +z: outward
    # The top's boundary, counter-clockwise seen from +z.
    ring = (
        [(i, 0) for i in range(nu - 1)]
        + [(nu - 1, j) for j in range(nv - 1)]
        + [(i, nv - 1) for i in range(nu - 1, 0, -1)]
        + [(0, j) for j in range(nv - 1, 0, -1)]
    )
    first_bottom = len(vertices) + 1
    for i, j in ring:
        vertices.append((U[i, j], V[i, j], shape.bottom))
    n = len(ring)
    for k in range(n):
        a, b = top(*ring[k]), top(*ring[(k + 1) % n])
        a0, b0 = first_bottom + k, first_bottom + (k + 1) % n
        faces += [(a, a0, b0), (a, b0, b)]  # outward, away from the slab
    centre = len(vertices) + 1
    vertices.append((float(np.mean(shape.u_range)), float(np.mean(shape.v_range)), shape.bottom))
    for k in range(n):
        faces.append((centre, first_bottom + (k + 1) % n, first_bottom + k))  # facing -z
    lines = [
        "# drake_contact fender: written by drake_contact.scenario.fender.fender_obj_text (do not edit)",
        f"# {shape}",
    ]
    lines += [f"v {x:.9f} {y:.9f} {z:.9f}" for x, y, z in vertices]
    lines += [f"f {a} {b} {c}" for a, b, c in faces]
    return "\n".join(lines) + "\n"


def plane_through_points(points) -> tuple[np.ndarray, np.ndarray]:
    """``(normal, point)`` of the plane through three points: the unit normal on the side of
    world +z (the fender faces up) and the points' centroid. Raises ValueError naming ``points``
    when they are (nearly) collinear."""
    P = np.asarray(points, float)
    if P.shape != (3, 3) or not np.all(np.isfinite(P)):
        _v.fail("fender.markers", points, "3 points of 3 finite numbers each (m)")
    n = np.cross(P[1] - P[0], P[2] - P[0])
    scale = np.linalg.norm(P[1] - P[0]) * np.linalg.norm(P[2] - P[0])
    if not np.linalg.norm(n) > 1e-6 * scale or scale == 0.0:
        _v.fail("fender.markers", points, "3 points that are not collinear")
    n /= np.linalg.norm(n)
    if n[2] < 0:
        n = -n
    return n, P.mean(axis=0)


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


def write_fender_mesh(path=None, shape: FenderShape = FENDER):
    """Writes ``fender_obj_text(shape)`` to ``path`` (default: the package's ``models/fender.obj``,
    the committed file; ``python -m drake_contact.scenario.fender`` regenerates it). Returns the path."""
    from pathlib import Path

    from drake_contact.resources import models_dir

    path = Path(path) if path is not None else models_dir() / FENDER_MESH
    path.write_text(fender_obj_text(shape))
    return path


if __name__ == "__main__":
    print(write_fender_mesh())
