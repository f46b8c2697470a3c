"""The law on spheres and cylinders: Gamma the signed distance, q1 its gradient, Q rebuilt per state."""

import numpy as np
import pytest
from test_modulation import integrate

from drake_contact.law import (
    ContactTransitionLaw,
    CurvedSurface,
    ModulationParams,
    Phase,
    Task,
)

SURFACES = {
    "sphere": CurvedSurface(point=np.array([0.1, -0.2, 0.3]), radius=0.25),
    "cylinder": CurvedSurface(point=np.array([0.0, 0.1, 0.0]), radius=0.3, axis=[1.0, 1.0, 0.2]),
    "circle": CurvedSurface(point=np.array([0.0, -0.5]), radius=0.5),
}


def random_states(rng, surface, n):
    d = surface.dim
    direction = rng.normal(size=(n, d))
    if surface.axis is not None:
        direction -= np.outer(direction @ surface.axis, surface.axis)
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    along = 0.0 if surface.axis is None else rng.normal(size=(n, 1)) * surface.axis
    xn = rng.uniform(-0.005, 0.2, n)
    X = surface.point + along + (surface.radius + xn)[:, None] * direction
    return X, rng.normal(size=(n, d)), rng.normal(scale=2.0, size=(n, d)), xn


@pytest.mark.parametrize("name", SURFACES)
def test_distance_and_normal_are_the_signed_distance_and_its_gradient(name):
    surface = SURFACES[name]
    rng = np.random.default_rng(3)
    X, _, _, xn = random_states(rng, surface, 200)
    np.testing.assert_allclose(surface.distance(X), xn, atol=1e-12)
    eps = 1e-6
    grad = np.stack(
        [(surface.distance(X + eps * e) - surface.distance(X - eps * e)) / (2 * eps)
         for e in np.eye(surface.dim)], axis=1)  # fmt: skip
    np.testing.assert_allclose(surface.normal_at(X), grad, atol=1e-8)
    _, Q = surface.local_frame(X)
    np.testing.assert_allclose(np.einsum("nji,njk->nik", Q, Q), np.broadcast_to(np.eye(surface.dim), Q.shape), atol=1e-13)  # fmt: skip
    np.testing.assert_allclose(Q[:, :, 0], grad, atol=1e-8)


@pytest.mark.parametrize("name", SURFACES)
def test_normal_velocity_identities_hold_in_the_local_frame(name):
    surface = SURFACES[name]
    rng = np.random.default_rng(4)
    w, v, delta = 6.0, 0.01, -0.02
    xc = surface.project(surface.point + surface.radius * 1.5 * np.eye(surface.dim)[-1] + 0.01)
    law = ContactTransitionLaw(
        surface, ModulationParams(rho=0.2, omega=w, v=v, delta=delta), Task(xc)
    )
    X, V, F, xn = random_states(rng, surface, 1500)
    out = law.evaluate(X, V, F, Phase.TRANSITION)
    q1 = surface.normal_at(X)
    vn = np.einsum("ni,ni->n", V, q1)
    expected = np.select(
        [vn < delta, vn <= 0.0],
        [-w * (vn - (delta + v)), (w**2 * xn + v * w) / delta * vn - w**2 * xn],
        -2 * w * vn - w**2 * xn,
    )
    MF = np.einsum("nij,nj->ni", out.M, F)
    # d vn / dt = q1^T xddot + xdot^T (d q1/dx) xdot; the latter by finite differences of q1.
    eps = 1e-6
    turn = np.einsum(
        "ni,ni->n", V, (surface.normal_at(X + eps * V) - surface.normal_at(X - eps * V)) / (2 * eps)
    )
    dvn_dt = np.einsum("ni,ni->n", MF, q1) + turn
    np.testing.assert_allclose(dvn_dt, expected, rtol=1e-6, atol=1e-6)
    # Eq 19 along the local tangents (the basis at each state).
    _, Q = surface.local_frame(X)
    for i in range(1, surface.dim):
        qi = Q[:, :, i]
        eq19 = -2 * w * np.einsum("ni,ni->n", V, qi) - w**2 * np.einsum("ni,ni->n", X - xc, qi)
        np.testing.assert_allclose(np.einsum("ni,ni->n", MF, qi), eq19, rtol=1e-9, atol=1e-9)


def test_bump_departure_is_refused_on_a_curved_surface():
    surface = SURFACES["sphere"]
    xc = surface.project(surface.point + [0.0, 0.0, 1.0])
    xl = surface.project(surface.point + [0.0, 1.0, 1.0])
    with pytest.raises(ValueError, match=r"^modulation.departure = 'bump'"):
        ContactTransitionLaw(surface, ModulationParams(departure="bump"), Task(xc, xl))


def test_bad_curved_surfaces_are_named():
    with pytest.raises(ValueError, match=r"^surface.radius = 0"):
        CurvedSurface(point=[0.0, 0.0, 0.0], radius=0.0)
    with pytest.raises(ValueError, match=r"^surface.axis = "):
        CurvedSurface(point=[0.0, 0.0, 0.0], radius=1.0, axis=[0.0, 0.0, 0.0])


@pytest.mark.slow
def test_distance_to_a_sphere_follows_eq18_in_the_local_frame():
    """Integrated in 3-D while sliding around the sphere, the distance obeys the elastic closed form."""
    surface = SURFACES["sphere"]
    w = 5.0
    top = surface.point + np.array([0.0, 0.0, surface.radius])
    law = ContactTransitionLaw(
        surface, ModulationParams(rho=0.5, omega=w, elastic=True), Task(contact_point=top)
    )
    x = top + np.array([0.0, 0.0, 0.2])
    v = np.array([0.8, -0.5, -0.6])  # |vn0| / xn0 = 3 <= omega; fast tangential motion
    xn0, vn0 = surface.distance(x), v @ surface.normal_at(x)
    t, X, _ = integrate(law, x, v, lambda x, v: -v - (x - 5.0), 1.0, 1e-4)
    xs = surface.distance(X)
    eq18 = np.exp(-w * t) * (xn0 + (xn0 * w + vn0) * t)
    np.testing.assert_allclose(xs, eq18, atol=1e-8)


@pytest.mark.parametrize("name", ["sphere", "cylinder"])
def test_a_moved_law_is_the_law_in_the_moved_frame(name):
    """Moving the surface and its task rigidly moves the law with them (a moving surface)."""
    from drake_contact.law import PlaneSurface

    rng = np.random.default_rng(8)
    R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    R *= np.sign(np.linalg.det(R))
    t = rng.normal(size=3)
    for surface in (SURFACES[name], PlaneSurface(rng.normal(size=3), rng.normal(size=3))):
        xc = surface.project(rng.normal(size=3) + 1.0)
        law = ContactTransitionLaw(surface, ModulationParams(rho=0.3), Task(xc))
        X, V, F, _ = random_states(rng, SURFACES[name], 50)
        here = law.evaluate(X, V, F, Phase.TRANSITION)
        there = law.moved(R, t).evaluate(X @ R.T + t, V @ R.T, F @ R.T, Phase.TRANSITION)
        np.testing.assert_allclose(there.acceleration, here.acceleration @ R.T, atol=1e-9)
        np.testing.assert_allclose(there.xn, here.xn, atol=1e-12)
