"""The law of drake_contact.law against the identities and closed forms of the paper."""

import numpy as np
import pytest

from drake_contact.law import (
    F_ZERO,
    ContactTransitionLaw,
    CurvedSurface,
    ModulationParams,
    Phase,
    PlaneSurface,
    Task,
    fade_factor,
    ideal_touch,
    orthonormal_basis,
    proposition1,
    proposition4,
)
from drake_contact.law.integration import rk4_step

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
    # The law computes its acceleration without M (f + s (h q1 + P w - f), no basis): M f built
    # from Q Lambda Q^T is an independent computation of the same vector (Eq 2).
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
    # The vectorised call agrees with the single-state ones (evaluate, and tick in plain floats).
    for k in range(0, 1500, 149):
        one = law.evaluate(X[k], V[k], F[k], Phase.TRANSITION)
        scale = np.abs(out.M[k]).max() * np.abs(F[k]).max()
        np.testing.assert_allclose(one.acceleration, out.acceleration[k], atol=1e-13 * scale)
        np.testing.assert_allclose(one.M, out.M[k], atol=1e-13 * np.abs(out.M[k]).max())
        tick = law.tick(Phase.TRANSITION, X[k], V[k], F[k])
        if xn[k] > 0.0:  # tick updates the phase: at xn <= 0 it latches CONTACT
            assert tick.phase == Phase.TRANSITION
            np.testing.assert_allclose(tick.acceleration, MF[k], atol=1e-12 * scale)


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
        x, v = rk4_step(acc, x, v, dt)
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


@pytest.mark.slow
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
    q1 = law.surface.q1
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


@pytest.mark.slow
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
    from drake_contact.law import theorem1_omega_ok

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


def test_phase_machine_latches_contact_on_the_measured_force():
    """contact_detection: "position" latches on xn <= 0 alone, "force" on f_measured >= the level
    alone (on a true surface above the believed plane, and never in the air below it), "either"
    on the first; tick and next_phase agree."""
    xc, xl = np.array([-0.3, 0.0]), np.array([0.0, 0.0])
    v, f = np.array([0.0, -0.01]), np.array([0.0, -1.0])
    above, below = np.array([-0.3, 0.004]), np.array([-0.3, -0.004])  # 4 mm off the believed plane
    cases = {  # (state, f_measured) -> phase after TRANSITION, per mode
        (0, 0.0): {"position": 1, "force": 1, "either": 1},
        (0, 0.2): {"position": 1, "force": 2, "either": 2},  # touched a surface above the plane
        (1, 0.0): {"position": 2, "force": 1, "either": 2},  # below the plane, in the air
        (1, 0.2): {"position": 2, "force": 2, "either": 2},
        (0, 0.1): {"position": 1, "force": 2, "either": 2},  # the level itself latches
        (0, 0.0999): {"position": 1, "force": 1, "either": 1},
    }
    for mode in ("position", "force", "either"):
        params = ModulationParams(rho=0.1, contact_detection=mode, contact_detection_force=0.1)
        law = ContactTransitionLaw(PlaneSurface([0.0, 1.0], [0.0, 0.0]), params, Task(xc, xl))
        for (where, fm), expected in cases.items():
            x = (above, below)[where]
            assert law.next_phase(Phase.TRANSITION, x, v, fm) == expected[mode], (mode, where, fm)
            assert law.tick(Phase.TRANSITION, x, v, f, f_measured=fm).phase == expected[mode]
        # Latched: the force vanishing (a hop) does not undo CONTACT; x^l still departs.
        assert law.next_phase(Phase.CONTACT, [-0.2, 0.003], v, 0.0) == Phase.CONTACT
        assert law.next_phase(Phase.CONTACT, [0.001, 0.003], v, 0.0) == Phase.DEPARTED
        if mode != "position":
            with pytest.raises(ValueError, match="f_measured.*contact_detection"):
                law.next_phase(Phase.TRANSITION, above, v)
            with pytest.raises(ValueError, match="f_measured.*contact_detection"):
                law.tick(Phase.TRANSITION, above, v, f)
    with pytest.raises(ValueError, match="modulation.contact_detection ="):
        ModulationParams(contact_detection="touch")
    with pytest.raises(ValueError, match="modulation.contact_detection_force"):
        ModulationParams(contact_detection_force=0.0)


@pytest.mark.slow
def test_force_latch_holds_the_preload_on_a_surface_above_the_believed_plane():
    """A short closed loop: a tool of mass m driven by the law (m xddot = m a + F_m, an arm that
    yields to the contact force, docs/theory/force-row.md "The arm: the held force fed forward") on
    a spring contact of stiffness k whose surface lies eta = 5 mm above the believed plane. The
    position latch never fires: the tool rests on the true surface pressing toward the plane, x*
    stays x^c. The force latch enters CONTACT at the touch, holds the force row's steady state
    F_d m g / (1 + m g) on the true surface, slides and departs at x^l."""
    k, m, eta, F_d, g, dt = 2.5e4, 30.0, 0.005, 2.0, 0.6, 1e-4
    xc, xl = np.array([0.0, 0.0]), np.array([0.1, 0.0])
    base = dict(
        rho=0.05,
        sigma=0.01,
        omega=2.0,
        v=0.02,
        delta=-0.02,
        approach_depth=0.01,
        contact_force=F_d,
        force_gain=g,
        force_damping=40.0,
    )
    surface = PlaneSurface([0.0, 1.0], [0.0, 0.0])
    results = {}
    for mode in ("position", "force"):
        law = ContactTransitionLaw(
            surface, ModulationParams(**base, contact_detection=mode), Task(xc, xl)
        )
        x, xd, phase = np.array([0.0, 0.03]), np.array([0.0, -0.02]), int(Phase.TRANSITION)
        touch, forces = None, []
        for _ in range(int(8.0 / dt)):
            fm = k * max(0.0, eta - x[1])
            tk = law.tick(phase, x, xd, -5.0 * xd, f_measured=fm)
            phase = tk.phase
            if phase == Phase.CONTACT and touch is None:
                touch = x.copy()
            if phase == Phase.CONTACT:
                forces.append(fm)
            if phase == Phase.DEPARTED:
                break
            xd = xd + dt * (tk.acceleration + np.array([0.0, fm / m]))
            x = x + dt * xd
        results[mode] = (phase, touch, np.array(forces), fm, x)
    phase, touch, _, fm, x = results["position"]
    assert phase == Phase.TRANSITION and touch is None
    assert fm > 0.0 and abs(x[0]) < 1e-3  # resting on the true surface at x^c, never sliding
    phase, touch, forces, _, x = results["force"]
    assert phase == Phase.DEPARTED
    assert touch[1] == pytest.approx(eta, abs=1e-4)  # latched at the true surface
    assert x[0] >= xl[0] - 1e-3
    settled = forces[int(0.3 / dt) :]  # the contact mode decays at force_damping / 2 = 20 1/s
    assert settled.size > 0.2 / dt
    held = F_d * m * g / (1.0 + m * g)
    assert settled.mean() == pytest.approx(held, rel=0.01)
    assert np.all(settled > 0.0)  # one contact interval: the slide never hops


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
    from drake_contact.law.baselines import speed_cap_acceleration

    f = np.array([[0.3, -0.2], [0.3, -0.2], [0.3, -0.2]])
    v = np.array([[0.0, -0.5], [0.0, -0.01], [0.3, -0.4]])
    a = speed_cap_acceleration(f, v, np.array([1.0, 1.0, 0.5]), v_cap=0.02, rate=10.0)
    np.testing.assert_allclose(a[0], f[0] - 10.0 * 0.48 * np.array([0.0, -1.0]))
    np.testing.assert_allclose(a[1], f[1])  # below the cap: the nominal DS alone
    # Along the velocity only (no change of direction), scaled by the fade.
    np.testing.assert_allclose(a[2], f[2] - 0.5 * 10.0 * 0.48 * np.array([0.6, -0.8]))


# -- beyond the paper: approach_depth ------------------------------------------------------------


def test_approach_depth_keeps_objective1_and_continuity():
    """At vn = delta the band gives omega v > 0; at vn = 0 it gives -omega^2 (xn + D) < 0 for
    xn > -D (the whole approach), from both sides of each join; in contact D plays no part."""
    w, v, delta, D = 10.0, 0.01, -0.02, 0.004
    law = ContactTransitionLaw(
        PlaneSurface([0.0, 1.0], [0.0, 0.0]),
        ModulationParams(omega=w, v=v, delta=delta, approach_depth=D),
        Task(contact_point=[0.0, 0.0]),
    )
    f = np.array([0.3, -1.2])
    eps = 1e-10
    for xn in (0.08, 0.01, 0.0, -0.5 * D):
        x = np.array([0.0, xn])

        def an(vn, phase=Phase.TRANSITION, x=x):
            return law.evaluate(x, np.array([0.0, vn]), f, phase).acceleration[1]

        for vn in (delta - eps, delta, delta + eps):
            assert an(vn) == pytest.approx(w * v, abs=1e-6)
        assert an(delta) == pytest.approx(w * v, rel=1e-12)
        for vn in (-eps, 0.0, eps):
            assert an(vn) == pytest.approx(-(w**2) * (xn + D), abs=1e-6)
        assert an(0.0) < 0.0  # xn > -D: it never turns back upward
        # In contact the position law is the paper's (contact_depth 0): -omega^2 xn at vn = 0.
        assert an(0.0, Phase.CONTACT) == pytest.approx(-(w**2) * xn, abs=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize(
    "omega, v, delta, rho, D, dt",
    [(1.4, 0.01, -0.01, 0.2, 0.02, 1e-2), (10.0, 0.01, -0.02, 0.1, 0.004, 2e-3)],
    ids=["leave-20mm", "planar-4mm"],
)
def test_approach_depth_touches_near_delta_in_bounded_time(omega, v, delta, rho, D, dt):
    """The full law (d = 3, RK4, M f) from the region's edge over a spread of entry speeds: the
    touch speed lies in [|delta| D / (D + v/omega), |delta|] (the band's nullcline bound, module
    docstring), >= 0.5 |delta| for D >= v / omega, within xn0 (D + v/omega) / (|delta| D) s."""
    params = ModulationParams(rho=rho, omega=omega, v=v, delta=delta, approach_depth=D)
    law = ContactTransitionLaw(
        PlaneSurface([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]), params, Task(contact_point=[0, 0, 0])
    )
    c = v / omega
    lower = abs(delta) * D / (D + c)
    xn0 = rho
    # Entries slower than Proposition 4's bound reach delta above the surface; the nullcline at
    # the entry is delta (D + rho) / (D + rho + c), so every entry below it is covered.
    vn_null = delta * (xn0 + D) / (xn0 + D + c)
    for vn0 in np.linspace(-0.45 * omega * xn0, vn_null, 4):
        t, X, V = integrate(
            law,
            [0.0, 0.0, xn0],
            [0.02, 0.0, vn0],
            linear_ds,
            60.0,
            dt,
            stop=lambda x, v: x[2] <= 0,
        )
        assert X[-1, 2] <= 0.0, f"no touch within 60 s from vn0 = {vn0}"
        frac = X[-2, 2] / (X[-2, 2] - X[-1, 2])
        vn_touch = V[-2, 2] + frac * (V[-1, 2] - V[-2, 2])
        t_touch = t[-2] + frac * (t[-1] - t[-2])
        assert delta - 1e-9 <= vn_touch <= -lower + 1e-9
        assert t_touch <= xn0 / lower
        # ideal_touch integrates the same normal dynamics (alone, in floats).
        t_ideal, vn_ideal = ideal_touch(xn0, vn0, params, dt=dt)
        assert t_ideal == pytest.approx(t_touch, abs=1e-6)
        assert vn_ideal == pytest.approx(vn_touch, abs=1e-9)
    if D >= c:
        assert lower >= 0.5 * abs(delta)


@pytest.mark.parametrize("kappa, speed", [(0.1, 0.88), (0.25, 0.71), (0.5, 0.48), (1.0, 0.16)])
def test_ideal_touch_reproduces_errata_item11_without_approach_depth(kappa, speed):
    """ERRATA item 11: with D = 0 the touch speed depends on kappa = v / |delta| alone."""
    for omega, delta in ((10.0, -0.02), (1.4, -0.01)):
        params = ModulationParams(rho=0.2, omega=omega, v=kappa * abs(delta), delta=delta)
        t, vn = ideal_touch(0.1, delta, params)
        assert np.isfinite(t)
        assert -vn / abs(delta) == pytest.approx(speed, abs=0.01)
    never = ModulationParams(omega=10.0, v=0.04, delta=-0.02)  # kappa = 2
    assert ideal_touch(0.05, -0.02, never, t_max=20.0)[0] == np.inf


# -- beyond the paper: contact_force -------------------------------------------------------------


def spring_contact_run(law, k, xn0, vn0, t_end, dt=1e-3):
    """RK4 of the full law in CONTACT on a linear spring F_m = -k xn; returns t, X, V."""

    def acc(x, v):
        f = linear_ds(x, v)
        return law.evaluate(x, v, f, Phase.CONTACT, f_measured=-k * x[2]).acceleration

    x, v = np.array([-0.2, 0.0, xn0]), np.array([0.05, 0.0, vn0])
    ts, xs, vs = [0.0], [x], [v]
    for i in range(int(round(t_end / dt))):
        x, v = rk4_step(acc, x, v, dt)
        ts.append((i + 1) * dt)
        xs.append(x)
        vs.append(v)
    return np.array(ts), np.array(xs), np.array(vs)


@pytest.mark.slow
@pytest.mark.parametrize(
    "c, g, k",
    [(30.0, 9e-3, 2.5e4), (30.0, 9e-3, 1e5), (30.0, 9e-3, 5e3), (4.0, 1e-3, 2e4)],
    ids=["defaults-critical", "underdamped", "overdamped", "soft-underdamped"],
)
def test_contact_force_tracks_fd_on_a_spring_contact(c, g, k):
    """xn'' + c xn' + g k xn = -g F_d: the closed form, and F_m -> F_d whatever k, g and c (from a
    loaded start: the force row acts while the tool carries the latch's level)."""
    Fd, omega = 5.0, 1.4
    params = ModulationParams(rho=0.2, omega=omega, contact_force=Fd, force_gain=g, force_damping=c)
    xc, xl = np.array([-0.3, 0.0, 0.0]), np.array([0.3, 0.0, 0.0])
    law = ContactTransitionLaw(PlaneSurface([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]), params, Task(xc, xl))
    xn0, vn0 = -4.0 / k, 0.0
    a = c / 2.0
    disc = a * a - g * k
    critical = abs(disc) < 1e-9 * a * a
    slowest = a - np.sqrt(max(disc, 0.0))  # the decay rate of the slowest mode
    t, X, V = spring_contact_run(law, k, xn0, vn0, 16.0 / slowest, dt=2e-3)
    x_ss = -Fd / k
    e0, de0 = xn0 - x_ss, vn0
    if critical:
        e = np.exp(-a * t) * (e0 + (de0 + a * e0) * t)
    elif disc < 0:
        b = np.sqrt(-disc)
        e = np.exp(-a * t) * (e0 * np.cos(b * t) + (de0 + a * e0) / b * np.sin(b * t))
    else:
        r1, r2 = -a + np.sqrt(disc), -a - np.sqrt(disc)
        B = (de0 - r1 * e0) / (r2 - r1)
        e = (e0 - B) * np.exp(r1 * t) + B * np.exp(r2 * t)
    np.testing.assert_allclose(X[:, 2], x_ss + e, atol=1e-9 + 1e-6 * abs(x_ss))
    # Steady state: after 16 time constants of the slowest mode the measured force is F_d.
    assert abs(-k * X[-1, 2] - Fd) <= 1e-3 * Fd
    # The tangential rows are the paper's: Eq 6 toward x* = 2 x^l - x^c (Eq 9).
    paper = ContactTransitionLaw(law.surface, ModulationParams(rho=0.2, omega=omega), law.task)
    for n in range(0, len(t), max(1, len(t) // 8)):
        f = linear_ds(X[n], V[n])
        a_law = law.evaluate(X[n], V[n], f, Phase.CONTACT, f_measured=-k * X[n, 2]).acceleration
        a_paper = paper.evaluate(X[n], V[n], f, Phase.CONTACT).acceleration
        np.testing.assert_allclose(a_law[:2], a_paper[:2], rtol=1e-14, atol=1e-14)


def test_contact_force_zero_is_the_papers_law_and_needs_a_measurement_otherwise():
    rng = np.random.default_rng(RNG_SEED)
    law = make_law(rng, 3, rho=0.2)
    forced = ContactTransitionLaw(
        law.surface, ModulationParams(rho=0.2, contact_force=2.0), law.task
    )
    X, V, F, xn, vn = states_in_branch(rng, law, 200, -0.3, 0.3)
    for phase in Phase:
        plain = law.evaluate(X, V, F, phase)
        given = law.evaluate(X, V, F, phase, f_measured=rng.uniform(0, 9, 200))
        np.testing.assert_array_equal(plain.acceleration, given.acceleration)
        if phase in (Phase.CONTACT, Phase.STOPPED):
            with pytest.raises(ValueError, match=r"^f_measured = None .*contact_force"):
                forced.evaluate(X, V, F, phase)
            with pytest.raises(ValueError, match=r"^f_measured = None"):
                forced.tick(phase, X[0] - 1.0 * xn[0] * law.surface.q1, V[0], F[0])
        else:  # before contact, and once departed, no measurement is needed
            np.testing.assert_array_equal(
                forced.evaluate(X, V, F, phase).acceleration, plain.acceleration
            )


# -- one law, two paths: the batch (N, d) evaluation and the single-state tick -----------------


def random_rotation(rng, d):
    Q, r = np.linalg.qr(rng.normal(size=(d, d)))
    Q = Q * np.sign(np.diag(r))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    return Q


def surface_cases(rng, d):
    """(surface, a function mapping (n,) distances to n points at those distances)."""
    cases = []
    plane = PlaneSurface(rng.normal(size=d), rng.normal(size=d))

    def on_plane(xn, plane=plane):
        X = plane.project(plane.point + rng.normal(scale=0.3, size=(xn.shape[0], d)))
        return X + xn[:, None] * plane.q1

    cases.append((plane, on_plane))
    centre = rng.normal(size=d)
    axes = [None] if d == 2 else [None, rng.normal(size=d)]
    for axis in axes:
        curved = CurvedSurface(centre, 0.4, axis)

        def on_curved(xn, curved=curved):
            u = rng.normal(size=(xn.shape[0], d))
            if curved.axis is not None:
                u -= np.multiply.outer(u @ curved.axis, curved.axis)
            u /= np.linalg.norm(u, axis=1, keepdims=True)
            X = curved.point + (curved.radius + xn)[:, None] * u
            if curved.axis is not None:
                X += np.multiply.outer(rng.uniform(-0.2, 0.2, xn.shape[0]), curved.axis)
            return X

        cases.append((curved, on_curved))
    return cases


PARAM_CASES = {
    "inelastic": {},
    "elastic": {"elastic": True},
    "normal_only": {"tangential": "normal_only"},
    "delta0": {"delta": 0.0},
    "approach_depth": {"approach_depth": 0.01},
    "contact_depth": {"contact_depth": 1e-3, "contact_tolerance": 1e-3},
    "contact_force": {"contact_force": 4.0, "force_gain": 0.01, "approach_depth": 0.005},
    "bump": {"departure": "bump", "Sigma": "eye"},
    "force_latch": {
        "contact_detection": "force",
        "contact_detection_force": 5.0,
        "contact_force": 4.0,
        "force_gain": 0.01,
    },
    "either_latch": {"contact_detection": "either", "contact_detection_force": 5.0},
    # The force row with its rate term, a departing tool that unloads, a capped slide.
    "force_rate_slide": {
        "contact_force": 4.0, "force_gain": 0.01, "force_rate_time": 0.02, "force_damping": 1.0,
        "slide_speed": 0.05,
    },
    # Proposition 4 at every entry (v = -delta), capped by an acceleration limit.
    "eta_bar": {"eta_bar": 0.05, "v": 0.02, "entry_acceleration_limit": 3.0},
}  # fmt: skip


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("params_case", list(PARAM_CASES))
@pytest.mark.parametrize("task_kind", ["leave", "stop"])
def test_tick_agrees_with_the_batch_law_on_every_branch(d, params_case, task_kind):
    """tick(phase, x, xdot, f) is step() of one state: the same phase, and acceleration, Gamma,
    fade, xn and vn to 1e-12, on random states of every branch, surface and task, static and
    moved by (R, t) or translated by (I, t) (against moved(R, t), a law built on the moved surface)."""
    rng = np.random.default_rng(RNG_SEED + 31 * d + len(params_case))
    kwargs = dict(PARAM_CASES[params_case])
    if kwargs.get("Sigma") == "eye":
        if task_kind == "stop":
            pytest.skip("Eq 10's bump is a departure at x^l")
        kwargs["Sigma"] = 0.05 * np.eye(d)
    base = {"rho": 0.1, "sigma": 0.01, "omega": 7.0, "v": 0.01, "delta": -0.02}
    params = ModulationParams(**{**base, **kwargs})
    seen_phases, seen_faded, seen_f0, n_states = set(), False, False, 0
    for surface, at_distance in surface_cases(rng, d):
        if params.departure == "bump" and not isinstance(surface, PlaneSurface):
            continue
        xc, x2 = at_distance(np.zeros(2))
        task = Task(xc, leave_point=x2) if task_kind == "leave" else Task(xc, stop_point=x2)
        law = ContactTransitionLaw(surface, params, task)
        n = 150
        xn = rng.uniform(-0.01, 0.2, n)
        X = at_distance(xn)
        V = rng.normal(scale=0.1, size=(n, d))
        # A third of the states in the band delta <= vn <= 0 (vn along the local normal). With
        # delta = 0 the band is vn = 0 exactly, where the law jumps (module docstring): a moved
        # frame's round-off picks either side, so those states are left out there.
        if params.delta < 0.0:
            q1 = np.array([law.surface.frame_one(x, x)[1] for x in X])
            band = rng.uniform(params.delta, 0.0, n // 3)
            V[: n // 3] += (band - np.einsum("ni,ni->n", V[: n // 3], q1[: n // 3]))[:, None] * q1[
                : n // 3
            ]
        # Some states at the stop point, slow, so STOPPED latches.
        X[-20:] = x2 + rng.normal(scale=5e-4, size=(20, d))
        V[-20:] = rng.normal(scale=1e-3, size=(20, d))
        F = rng.normal(scale=2.0, size=(n, d))
        F[::10] = 0.0  # f = 0: the finite limit
        phases = rng.integers(0, 5, n)
        phases[-20:] = Phase.CONTACT
        fm = rng.uniform(0.0, 10.0, n)
        fm[::7] = 0.0  # unloaded: a departed tool then leaves Lambda = I
        fr = rng.normal(scale=50.0, size=n)
        R, t = random_rotation(rng, d), rng.normal(size=d)
        for moved in (False, "rotated", "translated"):
            if moved:
                if moved == "translated":  # tick skips the rotation for R = I
                    R = np.eye(d)
                ref = law.moved(R, t)
                Xw, Vw, Fw = X @ R.T + t, V @ R.T, F @ R.T
                extra = {"R": R, "t": t}
            else:
                ref, Xw, Vw, Fw, extra = law, X, V, F, {}
            new, ev = ref.step(phases, Xw, Vw, Fw, f_measured=fm, f_rate=fr)
            for k in range(n):
                tk = law.tick(
                    int(phases[k]), Xw[k], Vw[k], Fw[k], f_measured=fm[k], f_rate=fr[k], **extra
                )
                assert isinstance(tk.phase, int) and tk.phase == new[k]
                assert tk.holds_force == bool(ev.holds_force[k])
                assert tk.omega == pytest.approx(float(ev.omega[k]), rel=1e-12)
                scale = max(1.0, np.abs(ev.acceleration[k]).max())
                np.testing.assert_allclose(
                    tk.acceleration, ev.acceleration[k], rtol=0, atol=1e-12 * scale
                )
                for name in ("gamma", "fade", "xn", "vn"):
                    value = getattr(tk, name)
                    assert isinstance(value, float)
                    assert value == pytest.approx(float(getattr(ev, name)[k]), rel=1e-12, abs=1e-12)
            seen_phases |= set(new.tolist())
            seen_faded |= bool(np.any((ev.fade > 0) & (ev.fade < 1)))
            seen_f0 = True
            n_states += n
    assert seen_phases == set(range(5)) if task_kind == "stop" else seen_phases >= {0, 1, 2, 3}
    assert seen_faded and seen_f0 and n_states >= 300
