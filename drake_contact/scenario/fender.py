"""Set-up 2 of the paper (Section IV): a bumpy metallic fender, and the plane the law believes in.

The paper approximates the fender by the plane through three motion-capture markers on it and names
that approximation as the main cause of its errors. Here the TRUE surface is a fixed panel model: a
section of a large-radius cylinder (a fender's crown) with smooth bumps, in its own frame F (+z up,
the crown line along +x_F, through the origin)::

    z_F(u, v) = -(R - sqrt(R^2 - v^2)) + A sin(2 pi u / L_u + phi_u) sin(2 pi v / L_v + phi_v)

It is meshed by ``fender_obj_text`` into a closed slab (the bumpy top, flat sides and bottom), the
file ``models/fender.obj`` that the station loads as a rigid hydroelastic mesh; a test regenerates it.
``law.surfaces.FenderSurface`` is the same surface placed in the world (a translation of F), measured
by the analysis (``law.surfaces.FENDER`` its shape); ``plane_through_points`` is the law's plane.
Plain numpy, no Drake.
"""

from __future__ import annotations

import math

import numpy as np

from drake_contact import checks as _v
from drake_contact.law.surfaces import FENDER, FenderShape, fender_height
from drake_contact.resources import FENDER_MESH


def _grid(lo: float, hi: float, step: float) -> np.ndarray:
    n = int(round((hi - lo) / step))
    if n < 1 or abs(lo + n * step - hi) > 1e-9:
        _v.fail("FenderShape.step", step, f"a step that divides [{lo}, {hi}] into whole cells")
    return lo + step * np.arange(n + 1)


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
