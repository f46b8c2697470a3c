"""The contact phase beyond the paper, in plain numpy: the force row (with and without its rate
term), the lift at the departure, the capped slide, Proposition 4 at every entry and the anchor at
the touch. Each test is a closed form or an identity of the law."""

import math

import numpy as np
import pytest

from drake_contact.law import (
    ContactTransitionLaw,
    ModulationParams,
    Phase,
    PlaneSurface,
    PressCurve,
    Task,
    entry_omega,
    eq26_height,
    slide_attractor,
)
from drake_contact.law.force_design import unload_time
from drake_contact.law.integration import rk4_step

PLANE = PlaneSurface([0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
XC, XL = np.array([-0.3, 0.0, 0.0]), np.array([0.3, 0.0, 0.0])


def nominal(x, v):
    return -2.0 * v - 4.0 * (x - np.array([5.0, 5.0, 5.0]))


def contact_law(**params):
    base = {"rho": 0.2, "omega": 1.4, "contact_force": 2.0}
    return ContactTransitionLaw(PLANE, ModulationParams(**{**base, **params}), Task(XC, XL))


def second_order(w, zeta, k):
    """``(g, tau)`` of the row with c = 0 whose loop on a spring k is s^2 + 2 zeta w s + w^2."""
    return w * w / k, 2.0 * zeta / w


def run_on_moving_spring(law, k, surface_z, t_end, dt=1e-4):
    """RK4 of the law in CONTACT (the tool an ideal acceleration source) on a spring contact
    ``F_m = k (z_s(t) - xn)`` under a surface at height ``surface_z(t)``; returns t, xn, F_m."""

    def force(t, z, vz):
        zs, vs = surface_z(t)
        return k * (zs - z), k * (vs - vz)

    x, v, t = (
        np.array([-0.2, 0.0, surface_z(0.0)[0] - law.params.contact_force / k]),
        np.zeros(3),
        0.0,
    )
    v[2] = surface_z(0.0)[1]
    ts, zs, fs = [], [], []
    while t < t_end:
        # The law is evaluated on the state at the step's start (a rate the sensor would give).
        F, dF = force(t, x[2], v[2])
        a = law.evaluate(x, v, nominal(x, v), Phase.CONTACT, f_measured=F, f_rate=dF)
        x, v = rk4_step(lambda _x, _v, acc=a.acceleration: acc, x, v, dt)
        t += dt
        ts.append(t)
        zs.append(x[2])
        fs.append(force(t, x[2], v[2])[0])
    return np.array(ts), np.array(zs), np.array(fs)


@pytest.mark.slow
@pytest.mark.parametrize("c", [0.0, 3.0])
def test_a_surface_that_falls_away_is_followed_with_the_force_error_c_u_over_g(c):
    """Force row h = g ((F - F_d) + tau dF/dt) - c vn on F = k (z_s - xn), z_s = -u t: the error
    e = z_s - xn obeys e'' + (g tau k + c) e' + g k e = g F_d - c u, so the steady force is
    F_d - c u / g: with no damping of the absolute velocity (c = 0) the falling surface is followed
    at F_d exactly (a rate term damps the motion relative to the surface only)."""
    w, zeta, k, u = 60.0, 0.9, 4000.0, 0.03
    g, tau = second_order(w, zeta, k)
    law = contact_law(force_gain=g, force_rate_time=tau, force_damping=c)
    t, _, F = run_on_moving_spring(law, k, lambda t: (-u * t, -u), 1.0)
    steady = F[t > 0.7]
    assert np.ptp(steady) < 1e-6
    assert steady.mean() == pytest.approx(2.0 - c * u / g, abs=1e-6)


@pytest.mark.slow
def test_a_step_of_the_force_target_follows_the_second_order_loop():
    """A critically damped loop (zeta = 1) from F0 toward F_d on a linear contact:
    F(t) = F_d + (F0 - F_d) (1 + w t) e^(-w t)."""
    w, k, Fd, F0 = 40.0, 4000.0, 2.0, 3.0
    g, tau = second_order(w, 1.0, k)
    law = contact_law(contact_force=Fd, force_gain=g, force_rate_time=tau, force_damping=0.0)
    x, v, dt = np.array([0.0, 0.0, -F0 / k]), np.zeros(3), 1e-5
    for i in range(int(0.15 / dt)):
        Fm, dF = -k * x[2], -k * v[2]
        a = law.evaluate(x, v, nominal(x, v), Phase.CONTACT, f_measured=Fm, f_rate=dF)
        x, v = rk4_step(lambda _x, _v, a=a.acceleration: a, x, v, dt)
        t = (i + 1) * dt
        if i % 1000 == 999:
            expected = Fd + (F0 - Fd) * (1 + w * t) * math.exp(-w * t)
            assert -k * x[2] == pytest.approx(expected, abs=2e-3 * (F0 - Fd))


def linear_press(k):
    d = np.linspace(0.0, 0.01, 101)
    return PressCurve(tuple(d), tuple(k * d))


def test_press_curve_inverts_and_gives_its_slope():
    press = PressCurve((0.0, 1e-4, 2e-4, 3e-4), (0.0, 0.1, 0.4, 0.9))
    assert press.force(1.5e-4) == pytest.approx(0.25)
    assert press.depth(0.25) == pytest.approx(1.5e-4)
    assert press.stiffness(0.4) == pytest.approx((0.9 - 0.1) / 2e-4)
    assert linear_press(5000.0).stiffness(3.0) == pytest.approx(5000.0)
    with pytest.raises(ValueError, match="modulation.contact_force"):
        press.depth(2.0)


def test_the_row_acts_in_contact_unloaded_and_approaches_at_k_f_f_d():
    """In CONTACT with no force read the row is h = -g F_d - c vn: the tool settles at the
    approach speed v_u = g F_d / c (K_f F_d), toward the surface."""
    g, c = 0.4, 200.0
    law = contact_law(force_gain=g, force_damping=c)
    x, v = np.array([-0.3, 0.0, 1e-3]), np.array([0.0, 0.0, -0.008])
    tick = law.tick(Phase.CONTACT, x, v, nominal(x, v), f_measured=0.0)
    assert tick.acceleration[2] == pytest.approx(-g * 2.0 - c * v[2])
    # Integrated, vn tends to -g F_d / c.
    vn, dt = -0.008, 1e-4
    for _ in range(5000):
        vn += dt * (-g * 2.0 - c * vn)
    assert vn == pytest.approx(-g * 2.0 / c, rel=1e-9)


def test_the_lift_unloads_in_the_penetration_over_the_lift_speed_and_its_rise():
    """The lift's command a_k = c (v_l - v_k), held over each tick h, from rest at the depth e
    that carries F_d: v_k = v_l (1 - (1 - c h)^k) and the tool rises v_k h + a_k h^2 / 2 a tick,
    so it lifts off where that sum reaches e; the simulation lands on the closed form."""
    k, Fd, c, lift, h = 4000.0, 2.0, 200.0, 0.02, 1e-3
    params = ModulationParams(contact_force=Fd, force_damping=c, lift_speed=lift)
    t = unload_time(params, h, linear_press(k), 0)
    e, z, v, tick = Fd / k, 0.0, 0.0, 0
    while True:
        a = c * (lift - v)
        if z + v * h + 0.5 * a * h * h >= e:  # within this tick: z + v s + a s^2 / 2 = e
            s = (-v + math.sqrt(v * v + 2.0 * a * (e - z))) / a
            break
        z, v, tick = z + v * h + 0.5 * a * h * h, v + a * h, tick + 1
    assert t == pytest.approx(tick * h + s, rel=1e-3)
    # The time does not depend on the row's gain, only on the depth: stiffer, sooner.
    assert unload_time(params, h, linear_press(2 * k), 0) < t


def test_a_departed_tool_still_loaded_is_lifted_then_lambda_is_the_identity():
    c, lift, release = 200.0, 0.02, 0.3
    law = contact_law(force_gain=0.4, force_damping=c, lift_speed=lift, release_force=release)
    x, v = np.array([0.31, 0.0, -5e-4]), np.array([0.2, 0.0, 0.003])
    f = nominal(x, v)
    loaded = law.tick(Phase.DEPARTED, x, v, f, f_measured=0.31, f_rate=0.0)
    # The lift: h = c (v_l - vn), the contact's modulation kept.
    assert loaded.holds_force and loaded.fade == 1.0
    assert loaded.acceleration[2] == pytest.approx(c * (lift - v[2]))
    released = law.tick(Phase.DEPARTED, x, v, f, f_measured=release, f_rate=0.0)
    assert not released.holds_force and released.fade == 0.0
    np.testing.assert_array_equal(released.acceleration, f)
    # The batch path takes the same decisions.
    ev = law.evaluate(x, v, f, Phase.DEPARTED, f_measured=0.31)
    assert ev.acceleration[2] == pytest.approx(loaded.acceleration[2])
    # Without a lift speed the row unloads toward -F_d: h = g (F + F_d) - c vn.
    row = contact_law(force_gain=0.4, force_damping=c)
    unloading = row.tick(Phase.DEPARTED, x, v, f, f_measured=2.0, f_rate=0.0)
    assert unloading.acceleration[2] == pytest.approx(0.4 * 4.0 - c * v[2])
    # The paper's law (no force row) departs with Lambda = I at once.
    paper = contact_law(contact_force=0.0)
    np.testing.assert_array_equal(
        paper.tick(Phase.DEPARTED, x, v, f, f_measured=2.0).acceleration, f
    )


def test_the_slide_cap_is_eq6_near_the_attractor_and_a_speed_far_from_it():
    q1 = np.array([[0.0, 0.0, 1.0]])
    x_star, omega = np.array([[1.0, 0.0, 0.0]]), 2.0
    near = np.array([[0.99, 0.0, 0.0]])
    v = np.array([[0.0, 0.0, 0.0]])
    eq6 = -2 * omega * v - omega**2 * (near - x_star)
    np.testing.assert_allclose(slide_attractor(near, v, x_star, q1, omega, 0.1), eq6, rtol=1e-14)
    np.testing.assert_allclose(slide_attractor(near, v, x_star, q1, omega, None), eq6, rtol=1e-14)
    # Far away the tangential pull relaxes the velocity toward slide_speed along x* - x.
    far = np.array([[-1.0, 0.0, 0.0]])
    moving = np.array([[0.1, 0.0, 0.0]])
    w = slide_attractor(far, moving, x_star, q1, omega, 0.1)
    np.testing.assert_allclose(w[0, :2], [0.0, 0.0], atol=1e-15)


def test_the_slide_cap_with_a_path_caps_along_it_and_pulls_back_across_it_at_eq6s_rate():
    q1 = np.array([[0.0, 0.0, 1.0]])
    x_from, x_star, omega, cap = np.array([0.0, 0.0, 0.0]), np.array([[1.0, 0.0, 0.0]]), 2.0, 0.1
    # Off the path by 5 mm across it, far along it: the across pull is Eq 6's, the along is capped.
    x = np.array([[0.2, 0.005, 0.0]])
    v = np.array([[0.03, 0.002, 0.0]])
    w = slide_attractor(x, v, x_star, q1, omega, cap, x_from)
    eq6 = -2 * omega * v - omega**2 * (x - x_star)
    assert w[0, 1] == pytest.approx(eq6[0, 1], rel=1e-14)
    assert w[0, 0] == pytest.approx(-2 * omega * (v[0, 0] - cap), rel=1e-14)
    # Without a path the cap scales the across pull down with the along one (the old cap).
    old = slide_attractor(x, v, x_star, q1, omega, cap)
    u = -0.5 * omega * (x - x_star)[0, :2]
    scale = cap / np.linalg.norm(u)
    assert old[0, 1] == pytest.approx(-2 * omega * (v[0, 1] - scale * u[1]), rel=1e-14)
    # On the path the two caps agree; near x* both are Eq 6; a path of no length is the old cap.
    on = np.array([[0.2, 0.0, 0.0]])
    np.testing.assert_allclose(
        slide_attractor(on, v, x_star, q1, omega, cap, x_from),
        slide_attractor(on, v, x_star, q1, omega, cap), rtol=1e-14, atol=1e-15,
    )  # fmt: skip
    near = np.array([[0.99, 0.001, 0.0]])
    np.testing.assert_allclose(
        slide_attractor(near, v, x_star, q1, omega, cap, x_from),
        -2 * omega * v - omega**2 * (near - x_star), rtol=1e-14,
    )  # fmt: skip
    np.testing.assert_allclose(
        slide_attractor(x, v, x_star, q1, omega, cap, x_star[0]),
        old, rtol=1e-14,
    )  # fmt: skip


def test_entry_omega_is_eq16_of_the_entry_and_capped_by_the_arm():
    p = ModulationParams(rho=0.2, omega=1.97, v=0.01, delta=-0.01, eta_bar=0.15)
    w = entry_omega(0.2, -0.16, p)
    assert w == pytest.approx((-0.01 + 0.16) / (0.2 - 0.15))
    # Eq 29: with that omega Eq 26's height is eta_bar exactly.
    assert eq26_height(0.2, -0.16, w, 0.01, -0.01) == pytest.approx(0.15, abs=1e-12)
    # An entry already slower than delta needs no Eq 22: the scenario's omega.
    assert entry_omega(0.2, -0.005, p) == 1.97
    capped = ModulationParams(**{**p.__dict__, "entry_acceleration_limit": 0.3})
    w_cap = entry_omega(0.2, -0.16, capped)
    assert w_cap * abs(-0.16 - (p.delta + p.v)) == pytest.approx(0.3)
    assert eq26_height(0.2, -0.16, w_cap, 0.01, -0.01) < 0.15  # the arm cannot brake that hard


def test_the_entry_latches_its_omega_until_the_next_entry():
    p = ModulationParams(rho=0.2, omega=1.97, v=0.01, delta=-0.01, eta_bar=0.15)
    law = ContactTransitionLaw(PLANE, p, Task(contact_point=[0.0, 0.0, 0.0]))
    f = np.array([0.0, 0.0, -1.0])
    entry = law.tick(Phase.FREE, [0.0, 0.0, 0.199], [0.0, 0.0, -0.2], f)
    assert entry.phase == Phase.TRANSITION
    assert entry.omega == pytest.approx(0.19 / 0.049)
    later = law.tick(entry.phase, [0.0, 0.0, 0.1], [0.0, 0.0, -0.05], f, omega=entry.omega)
    assert later.omega == entry.omega
    # Eq 22 with the latched omega: -omega (vn - (delta + v)).
    assert later.acceleration[2] == pytest.approx(-entry.omega * (-0.05 - 0.0))


def test_anchor_at_touch_moves_the_law_onto_the_surface_found():
    p = ModulationParams(
        rho=0.2, omega=1.97, v=0.01, delta=-0.01, contact_detection="force", anchor_at_touch=True,
        contact_force=0.5,
    )  # fmt: skip
    xs = np.array([0.25, 0.0, 0.0])
    law = ContactTransitionLaw(PLANE, p, Task(contact_point=[0.0, 0.0, 0.0], stop_point=xs))
    f = np.array([0.0, 0.0, -1.0])
    eta = 0.04  # the true table, above the believed one
    touch = law.tick(Phase.TRANSITION, [0.0, 0.0, eta], [0.0, 0.0, -0.01], f, f_measured=0.2)
    assert touch.phase == Phase.CONTACT
    np.testing.assert_allclose(touch.offset, [0.0, 0.0, eta])
    assert touch.xn == pytest.approx(0.0, abs=1e-15)
    # At x^s on the true table, at rest: STOPPED latches (2 mm, 5 mm/s).
    at_stop = law.tick(
        Phase.CONTACT, xs + [0.0, 0.0, eta], [0.0, 0.0, 0.0], f, f_measured=0.5,
        offset=touch.offset,
    )  # fmt: skip
    assert at_stop.phase == Phase.STOPPED
    # x^s is reached along the surface: eta across the normal does not count, anchored or not.
    p_believed = ModulationParams(**{**p.__dict__, "anchor_at_touch": False})
    believed = ContactTransitionLaw(PLANE, p_believed, law.task)
    held = believed.tick(Phase.CONTACT, xs + [0.0, 0.0, eta], [0.0] * 3, f, f_measured=0.5)
    assert held.phase == Phase.STOPPED
    short = believed.tick(Phase.CONTACT, xs + [-3e-3, 0.0, eta], [0.0] * 3, f, f_measured=0.5)
    assert short.phase == Phase.CONTACT
