"""The law of drake_contact.modulation against the identities and closed forms of the paper."""

import numpy as np
import pytest

from drake_contact.modulation import (
    F_ZERO,
    ContactTransitionLaw,
    ModulationParams,
    Phase,
    PlaneSurface,
    Task,
    fade_factor,
    orthonormal_basis,
    proposition1,
    proposition4,
)

RNG_SEED = 20180101


def random_surface(rng, d):
    return PlaneSurface(rng.normal(size=d), rng.normal(size=d))


def make_law(rng, d, **params):
    surface = random_surface(rng, d)
    xc = surface.project(rng.normal(size=d))
    return ContactTransitionLaw(surface, ModulationParams(**params), Task(contact_point=xc))


def states_in_branch(rng, law, n, vn_low, vn_high, x_star_phase=Phase.TRANSITION):
    """n random states inside the transition region (0 < Gamma <= rho) with vn in [low, high]."""
    d, q1, p = law.dim, law.surface.q1, law.surface.point
    xn = rng.uniform(-0.01, law.params.rho, n)  # includes compliant penetration, xn < 0
    vn = rng.uniform(vn_low, vn_high, n)
    X = p + rng.normal(size=(n, d))
    X += (xn - (X - p) @ q1)[:, None] * q1
    V = rng.normal(size=(n, d))
    V += (vn - V @ q1)[:, None] * q1
    F = rng.normal(scale=3.0, size=(n, d))
    return X, V, F, xn, vn


def eq22_24(xn, vn, w, v, delta):
    """Theorem 2's normal acceleration, Eqs 22-24, written out independently of the package."""
    return np.select(
        [vn < delta, vn <= 0.0],
        [-w * (vn - (delta + v)), (w**2 * xn + v * w) / delta * vn - w**2 * xn],
        -2 * w * vn - w**2 * xn,
    )


def rel_close(a, b, rtol=1e-9):
    scale = np.maximum(np.abs(b), 1.0)
    return np.max(np.abs(a - b) / scale) < rtol


@pytest.mark.parametrize("d", [2, 3, 5])
@pytest.mark.parametrize(
    "branch", ["elastic", "region1", "band", "receding"], ids=lambda b: f"branch={b}"
)
def test_normal_and_tangential_identities(d, branch):
    rng = np.random.default_rng(RNG_SEED + d)
    w, v, delta = 7.3, 0.015, -0.02
    law = make_law(rng, d, rho=0.2, omega=w, v=v, delta=delta, elastic=branch == "elastic")
    vn_range = {
        "elastic": (-1.0, 1.0),
        "region1": (-1.0, delta - 1e-9),
        "band": (delta, 0.0),
        "receding": (1e-9, 1.0),
    }[branch]
    X, V, F, xn, vn = states_in_branch(rng, law, 1500, *vn_range)
    out = law.evaluate(X, V, F, Phase.TRANSITION)
    assert np.all(out.fade == 1.0)
    MF = np.einsum("nij,nj->ni", out.M, F)
    assert rel_close(out.acceleration, MF, 1e-12)
    q1 = law.surface.q1
    if branch == "elastic":
        expected = -2 * w * vn - w**2 * xn  # Eq 17
    else:
        expected = eq22_24(xn, vn, w, v, delta)
    assert rel_close(MF @ q1, expected)
    # Eq 19 for every tangential direction of the basis, toward x* = x^c before contact.
    xc = law.task.contact_point
    for i in range(1, d):
        qi = law.surface.Q[:, i]
        eq19 = -2 * w * (V @ qi) - w**2 * ((X - xc) @ qi)
        assert rel_close(MF @ qi, eq19)
    # The vectorised call agrees with the single-state one.
    for k in range(0, 1500, 149):
        one = law.evaluate(X[k], V[k], F[k], Phase.TRANSITION)
        scale = np.abs(out.M[k]).max() * np.abs(F[k]).max()
        np.testing.assert_allclose(one.acceleration, out.acceleration[k], atol=1e-13 * scale)
        np.testing.assert_allclose(one.M, out.M[k], atol=1e-13 * np.abs(out.M[k]).max())


def test_basis_is_orthonormal_with_q1_the_normal():
    rng = np.random.default_rng(RNG_SEED)
    for d in (2, 3, 4, 7):
        for _ in range(50):
            n = rng.normal(size=d)
            Q = orthonormal_basis(n)
            np.testing.assert_allclose(Q.T @ Q, np.eye(d), atol=1e-14)
            np.testing.assert_allclose(Q[:, 0], n / np.linalg.norm(n), atol=1e-15)
    np.testing.assert_allclose(orthonormal_basis([3.0, 0, 0]), np.eye(3))


def test_normal_only_rows_leave_tangential_nominal_dynamics_alone():
    rng = np.random.default_rng(RNG_SEED)
    law = make_law(rng, 3, tangential="normal_only")
    X, V, F, xn, vn = states_in_branch(rng, law, 1000, -0.5, 0.5)
    out = law.evaluate(X, V, F, Phase.TRANSITION)
    Q = law.surface.Q
    # Eq 7: q_i^T (M f) = q_i^T f for i >= 2.
    np.testing.assert_allclose(out.acceleration @ Q[:, 1:], F @ Q[:, 1:], rtol=1e-12, atol=1e-12)


def test_normal_law_is_continuous_at_delta_and_at_zero():
    w, v, delta = 10.0, 0.01, -0.02
    law = ContactTransitionLaw(
        PlaneSurface([0.0, 1.0], [0.0, 0.0]),
        ModulationParams(omega=w, v=v, delta=delta),
        Task(contact_point=[0.0, 0.0]),
    )
    f = np.array([0.3, -1.2])
    for xn in (0.08, 0.01, 0.0, -0.002):
        x = np.array([0.0, xn])

        def an(vn, x=x):
            return law.evaluate(x, np.array([0.0, vn]), f).acceleration[1]

        eps = 1e-10  # the band's slope in vn is up to ~400 1/s here: jumps would be >> 1e-6
        # At vn = delta the value is omega v from both sides (Eq 22 and Eq 23).
        assert an(delta) == pytest.approx(w * v, rel=1e-12)
        assert an(delta - eps) == pytest.approx(w * v, abs=1e-6)
        assert an(delta + eps) == pytest.approx(w * v, abs=1e-6)
        # At vn = 0 the value is -omega^2 xn from both sides (Eq 23 and Eq 24).
        assert an(0.0) == pytest.approx(-(w**2) * xn, abs=1e-12)
        assert an(eps) == pytest.approx(-(w**2) * xn, abs=1e-6)
        assert an(-eps) == pytest.approx(-(w**2) * xn, abs=1e-6)


def integrate(law, x0, v0, f_of, t_end, dt, phase=Phase.TRANSITION, stop=None):
    """RK4 of xddot = M f on the full d-dimensional state; returns times, positions, velocities."""
    x, v = np.array(x0, float), np.array(v0, float)

    def acc(x, v):
        return law.evaluate(x, v, f_of(x, v), phase).acceleration

    ts, xs, vs = [0.0], [x.copy()], [v.copy()]
    t = 0.0
    while t < t_end - 1e-12:
        k1x, k1v = v, acc(x, v)
        k2x, k2v = v + 0.5 * dt * k1v, acc(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v)
        k3x, k3v = v + 0.5 * dt * k2v, acc(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v)
        k4x, k4v = v + dt * k3v, acc(x + dt * k3x, v + dt * k3v)
        x = x + dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        v = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        t += dt
        ts.append(t)
        xs.append(x.copy())
        vs.append(v.copy())
        if stop is not None and stop(x, v):
            break
    return np.array(ts), np.array(xs), np.array(vs)


def linear_ds(x, v):
    """A nominal DS that never vanishes on the runs below (its target is far away)."""
    return -2.0 * v - 4.0 * (x - np.array([5.0, 5.0, 5.0]))


def test_elastic_normal_dynamics_follow_eq18():
    w = 6.0
    surface = PlaneSurface([0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    law = ContactTransitionLaw(
        surface, ModulationParams(rho=0.5, omega=w, elastic=True), Task(contact_point=[0, 0, 0])
    )
    xn0, vn0 = 0.2, -0.9  # |vn0| / xn0 = 4.5 <= omega: condition (5)
    t, X, V = integrate(law, [0.1, -0.1, xn0], [0.3, 0.0, vn0], linear_ds, 2.0, 1e-3)
    eq18 = np.exp(-w * t) * (xn0 + (xn0 * w + vn0) * t)
    np.testing.assert_allclose(X[:, 2], eq18, atol=1e-9)
    assert np.all(X[:, 2] > 0.0)  # Theorem 1: the surface is approached, never crossed


def test_inelastic_region1_follows_eq25b_and_crosses_delta_at_t_star():
    w, v, delta = 5.0, 0.01, -0.02
    law = ContactTransitionLaw(
        PlaneSurface([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]),
        ModulationParams(rho=0.5, omega=w, v=v, delta=delta),
        Task(contact_point=[0, 0, 0]),
    )
    xn0, vn0 = 0.3, -0.4
    t_star = -np.log(v / (v + delta - vn0)) / w  # Appendix D
    t, X, V = integrate(law, [0.0, 0.0, xn0], [0.0, 0.2, vn0], linear_ds, t_star * 0.999, 1e-4)
    eq25b = (vn0 - v - delta) * np.exp(-w * t) + delta + v
    np.testing.assert_allclose(V[:, 2], eq25b, atol=1e-10)
    # First line of Eq 26 (ERRATA item 9): the position where vn reaches delta.
    eq26 = (delta + v) * t_star + (vn0 - delta) / w + xn0
    vn_at = (vn0 - v - delta) * np.exp(-w * t_star) + delta + v
    assert vn_at == pytest.approx(delta, rel=1e-12)
    # Integrating on to t* lands on Eq 26.
    t2, X2, V2 = integrate(law, [0.0, 0.0, xn0], [0.0, 0.2, vn0], linear_ds, t_star, t_star / 4000)
    assert V2[-1, 2] == pytest.approx(delta, abs=1e-9)
    assert X2[-1, 2] == pytest.approx(eq26, abs=1e-9)


def test_fade_is_identity_far_away_and_continuous_at_rho():
    rng = np.random.default_rng(RNG_SEED)
    law = make_law(rng, 3, rho=0.1, sigma=0.01)
    q1, p = law.surface.q1, law.surface.point
    v = np.array([0.1, -0.3, 0.2])
    f = np.array([1.0, 2.0, -0.5])
    base = law.surface.project(rng.normal(size=3))

    def Lam(gamma):
        return law.evaluate(base + gamma * q1, v, f).Lambda

    assert np.max(np.abs(Lam(0.1 + 40 * 0.01) - np.eye(3))) < 1e-15
    assert np.max(np.abs(Lam(5.0) - np.eye(3))) < 1e-200
    eps = 1e-9
    # Lambda's entries reach ~25 and vary by ~|Lambda| / sigma per metre: a jump would show as >> 1e-6.
    jump = np.max(np.abs(Lam(0.1 + eps) - Lam(0.1 - eps)))
    assert jump < 1e-6 * np.abs(Lam(0.1)).max()
    # Eq 3 exactly: Lambda(Gamma) - I = exp((rho - Gamma) / sigma) (Lambda_active - I).
    active = law.evaluate(base + 0.1 * q1, v, f).Lambda - np.eye(3)
    np.testing.assert_allclose(Lam(0.13) - np.eye(3), np.exp(-3.0) * active, rtol=1e-9)
    assert fade_factor(0.1, law.params) == 1.0
    assert p is law.surface.point


def test_proposition4_reaches_delta_by_eta_bar():
    delta, eta_bar = -0.01, 0.15
    xn0, vn0 = 0.2, -0.4
    v, w = proposition4(xn0, vn0, delta, eta_bar)
    assert (v, w) == pytest.approx((0.01, 7.8))  # ERRATA item 2
    law = ContactTransitionLaw(
        PlaneSurface([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]),
        ModulationParams(rho=0.2, omega=w, v=v, delta=delta),
        Task(contact_point=[0, 0, 0]),
    )
    t, X, V = integrate(
        law, [0.0, 0.0, xn0], [0.1, 0.0, vn0], linear_ds, 5.0, 1e-4, stop=lambda x, v: v[2] >= delta
    )
    # Interpolate xn at the tick where vn crosses delta.
    a, b = V[-2, 2], V[-1, 2]
    xn_cross = X[-2, 2] + (X[-1, 2] - X[-2, 2]) * (delta - a) / (b - a)
    assert xn_cross == pytest.approx(eta_bar, abs=1e-6)
    assert np.all(X[:, 2] > eta_bar - 1e-6)


def test_condition5_is_the_elastic_laws_no_overshoot_bound():
    from drake_contact.modulation import theorem1_omega_ok

    assert theorem1_omega_ok(0.2, -0.9, 6.0) and not theorem1_omega_ok(0.2, -0.9, 4.0)


def test_proposition1_is_dimensionally_consistent():
    rho, w = proposition1(-0.4, -2.0)
    assert rho == pytest.approx(3 * 0.16 / 2.0)  # m
    assert w == pytest.approx(2.0 / (3 * 0.4))  # 1/s
    assert w == pytest.approx(0.4 / rho)  # Appendix B: omega = |vn0| / rho


def test_zero_nominal_acceleration_gives_the_finite_limit():
    law = ContactTransitionLaw(
        PlaneSurface([0.0, 1.0], [0.0, 0.0]),
        ModulationParams(omega=10.0, v=0.01, delta=-0.02),
        Task(contact_point=[-0.3, 0.0]),
    )
    x, v = np.array([0.0, 0.05]), np.array([0.02, -0.1])
    at_zero = law.evaluate(x, v, np.zeros(2))
    assert np.all(np.isfinite(at_zero.acceleration)) and np.all(np.isfinite(at_zero.M))
    tiny = law.evaluate(x, v, np.array([3e-12, -4e-12]))
    np.testing.assert_allclose(tiny.acceleration, at_zero.acceleration, rtol=1e-9)
    assert F_ZERO < 5e-12


def test_penetration_pushes_back_out():
    law = ContactTransitionLaw(
        PlaneSurface([0.0, 1.0], [0.0, 0.0]),
        ModulationParams(omega=10.0, v=0.01, delta=-0.02),
        Task(contact_point=[0.0, 0.0]),
    )
    for vn in (-0.05, -0.01, 0.0, 0.005):
        a = law.evaluate([0.0, -0.002], [0.0, vn], [0.5, 0.5], Phase.CONTACT).acceleration
        assert np.all(np.isfinite(a))
        if vn >= -0.02:
            assert a[1] > 0.0


def test_phase_machine_latches_contact_then_departs_at_leave_point():
    xc, xl = np.array([-0.3, 0.0]), np.array([0.0, 0.0])
    law = ContactTransitionLaw(
        PlaneSurface([0.0, 1.0], [0.0, 0.0]), ModulationParams(rho=0.1), Task(xc, leave_point=xl)
    )
    v = np.array([0.1, -0.01])
    assert law.next_phase(Phase.FREE, [-0.5, 0.3], v) == Phase.FREE
    assert law.next_phase(Phase.FREE, [-0.5, 0.05], v) == Phase.TRANSITION
    assert law.next_phase(Phase.TRANSITION, [-0.3, 0.0], v) == Phase.CONTACT
    # Latched: a small lift does not undo contact; x* switches to 2 x^l - x^c (Eq 9).
    assert law.next_phase(Phase.CONTACT, [-0.2, 0.01], v) == Phase.CONTACT
    out = law.evaluate([-0.2, 0.0], v, [1.0, 1.0], Phase.CONTACT)
    np.testing.assert_allclose(out.x_star, 2 * xl - xc)
    assert law.next_phase(Phase.CONTACT, [0.001, 0.0], v) == Phase.DEPARTED
    assert law.next_phase(Phase.DEPARTED, [0.1, 0.0], v) == Phase.DEPARTED
    off = law.evaluate([0.01, 0.0], v, [1.0, 1.0], Phase.DEPARTED)
    np.testing.assert_array_equal(off.M, np.eye(2))


def test_stop_phase_uses_stop_point():
    xc, xs = np.array([-0.3, 0.0, 0.0]), np.array([0.1, 0.2, 0.0])
    law = ContactTransitionLaw(
        PlaneSurface([0, 0, 1.0], [0, 0, 0.0]), ModulationParams(), Task(xc, stop_point=xs)
    )
    out = law.evaluate([0.0, 0.0, 0.0], [0, 0, 0.0], [1.0, 0, 0], Phase.CONTACT)
    np.testing.assert_allclose(out.x_star, xs)  # Eq 8
    assert law.next_phase(Phase.CONTACT, xs + 1e-3, [0, 0, 1e-3]) == Phase.STOPPED
    assert law.next_phase(Phase.CONTACT, xs + 1e-3, [0, 0.1, 0]) == Phase.CONTACT


def test_departure_by_bump_alone_follows_eq10():
    xc, xl = np.array([-0.3, 0.0]), np.array([0.0, 0.0])
    params = ModulationParams(rho=0.1, departure="bump", Sigma=np.eye(2))
    law = ContactTransitionLaw(PlaneSurface([0.0, 1.0], [0.0, 0.0]), params, Task(xc, xl))
    # At x^l on the surface Eq 10 gives Gamma = rho exactly (the bump's peak).
    assert law.gamma(xl) == pytest.approx(0.1)
    x = np.array([-0.1, 0.0])
    expected = (0.1 - (xl - xc) @ (xl - x)) * np.exp(-(xl - x) @ (xl - x))
    assert law.gamma(x) == pytest.approx(expected)
    # No DEPARTED latch in this mode.
    assert law.next_phase(Phase.CONTACT, [0.05, 0.0], [0.1, 0.0]) == Phase.CONTACT


def test_speed_cap_baseline_brakes_only_the_excess_speed():
    from drake_contact.modulation import speed_cap_acceleration

    f = np.array([[0.3, -0.2], [0.3, -0.2], [0.3, -0.2]])
    v = np.array([[0.0, -0.5], [0.0, -0.01], [0.3, -0.4]])
    a = speed_cap_acceleration(f, v, np.array([1.0, 1.0, 0.5]), v_cap=0.02, rate=10.0)
    np.testing.assert_allclose(a[0], f[0] - 10.0 * 0.48 * np.array([0.0, -1.0]))
    np.testing.assert_allclose(a[1], f[1])  # below the cap: the nominal DS alone
    # Along the velocity only (no change of direction), scaled by the fade.
    np.testing.assert_allclose(a[2], f[2] - 0.5 * 10.0 * 0.48 * np.array([0.6, -0.8]))
