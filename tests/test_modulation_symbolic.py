"""The derivation itself, checked with pydrake.symbolic: Lambda of the paper substituted into Eq 1."""

import numpy as np
import pytest
from pydrake.symbolic import Expression, Variable, exp, log

from drake_contact import law

xn, vn = Variable("xn"), Variable("vn")
w, v, delta, t = Variable("omega"), Variable("v"), Variable("delta"), Variable("t")
xn0, vn0, eta = Variable("xn0"), Variable("vn0"), Variable("eta_bar")


def same(a, b, env=None):
    """``a == b`` as functions: exactly when ``a - b`` expands to 0 (a polynomial identity), else
    on 20 random points of its variables (a rational identity that fails holds nowhere but on a
    measure-zero set, so random points expose it); ``env`` pins some variables first."""
    diff = (Expression(0.0) + a - b).Expand()
    if env is None and diff.EqualTo(Expression(0.0)):
        return True
    rng = np.random.default_rng(7)
    for _ in range(20):
        pinned = {var.get_id(): value for var, value in (env or {}).items()}
        point = {
            var: pinned.get(var.get_id(), rng.uniform(-2.0, -0.1)) for var in diff.GetVariables()
        }
        if abs(diff.Evaluate(point)) > 1e-12:
            return False
    return True


def dot(a, b):
    """``a^T b`` for floats and symbolic entries (numpy's object matmul mishandles Expressions)."""
    total = Expression(0.0)
    for ai, bi in zip(a, b, strict=True):
        total = total + (float(ai) if isinstance(ai, np.floating | float) else ai) * bi
    return total


#: A basis whose normal lies along no axis, q1 = (1, -2, 2) / 3, so Q Lambda Q^T mixes every
#: component of f and the projection q1^T Q = e1^T is exercised, not assumed.
Q_ROT = law.orthonormal_basis([1.0, -2.0, 2.0])


def modulated_times_f(row0_factor, d=3, tangential="attractor"):
    """``Q Lambda Q^T f`` times ``f^T f`` for symbolic f, with Lambda of the paper.

    Row 1 of Lambda is ``row0_factor * f_j`` and rows i >= 2 are ``g_i f_j`` (Eq 6, symbolic
    g_i) or the identity (Eq 7), with ``f_j = q_j^T f / f^T f`` (Eq 4) in the rotated basis
    ``Q_ROT``. Returns (``Q (Lambda f^T f) Q^T f`` (d,), ``f^T f``, f, the g_i).
    """
    Q = Q_ROT
    f = [Variable(f"f{j}") for j in range(d)]
    ff = dot(f, f)
    c = [dot(Q[:, j], f) for j in range(d)]  # q_j^T f
    g = [Variable(f"g{i}") for i in range(1, d)]
    Lam_ff = [[None] * d for _ in range(d)]  # Lambda times f^T f: polynomial entries
    for j in range(d):
        Lam_ff[0][j] = row0_factor * c[j]
        for i in range(1, d):
            if tangential == "attractor":
                Lam_ff[i][j] = g[i - 1] * c[j]
            else:
                Lam_ff[i][j] = ff if i == j else Expression(0.0)
    inner = [dot(Lam_ff[i], c) for i in range(d)]  # Lambda Q^T f
    return [dot(Q[k, :], inner) for k in range(d)], ff, f, g


def normal_row_times_f(lambda_1j_over_fj, d=3):
    """``q1^T Q Lambda Q^T f`` times ``f^T f``, and ``f^T f``."""
    Mf_ff, ff, _, _ = modulated_times_f(lambda_1j_over_fj, d)
    return dot(Q_ROT[:, 0], Mf_ff), ff


def test_tangential_rows_give_eq19_and_eq7_in_a_rotated_basis():
    c = -2 * w * vn - w**2 * xn
    Mf_ff, ff, f, g = modulated_times_f(c)
    for i in range(1, 3):
        assert same(dot(Q_ROT[:, i], Mf_ff), g[i - 1] * ff)  # Eq 6 rows: q_i^T (M f) = g_i
    Mf_ff, ff, f, _ = modulated_times_f(c, tangential="normal_only")
    for i in range(1, 3):
        assert same(dot(Q_ROT[:, i], Mf_ff), dot(Q_ROT[:, i], f) * ff)  # Eq 7: the nominal's own
    assert same(dot(Q_ROT[:, 0], Mf_ff), c * ff)


def test_eq4_gives_eq17():
    c = -2 * w * vn - w**2 * xn  # Eq 4's factor
    numerator, ff = normal_row_times_f(c)
    assert same(numerator, c * ff)
    assert same(law.normal_gain_critically_damped(xn, vn, w), -2 * w * vn - w**2 * xn)


@pytest.mark.parametrize(
    "eq_lambda, code_gain",
    [
        # Eq 12 -> Eq 22
        (w * (-vn + (delta + v)), law.normal_gain_region1(xn, vn, w, v, delta)),
        # Eq 13 -> Eq 23
        (
            w * (v / delta * vn - w * (1 - vn / delta) * xn),
            law.normal_gain_band(xn, vn, w, v, delta),
        ),
        # Eq 14 -> Eq 24
        (w * (-2 * vn - w * xn), law.normal_gain_critically_damped(xn, vn, w)),
    ],
    ids=["eq12-eq22", "eq13-eq23", "eq14-eq24"],
)
def test_theorem2_rows_give_the_normal_laws_the_code_uses(eq_lambda, code_gain):
    numerator, ff = normal_row_times_f(eq_lambda)
    # q1^T (M f) equals the paper's lambda factor ...
    assert same(numerator, eq_lambda * ff)
    # ... which equals the normal gain in drake_contact.law, multiplied out by delta.
    assert same(eq_lambda * delta, code_gain * delta)


def test_theorem2_law_is_continuous_at_its_joins():
    band = law.normal_gain_band(xn, vn, w, v, delta)
    region1 = law.normal_gain_region1(xn, vn, w, v, delta)
    damped = law.normal_gain_critically_damped(xn, vn, w)
    at_delta = {vn: delta}
    assert same(band.Substitute(at_delta) * delta, w * v * delta)
    assert same(region1.Substitute(at_delta), w * v)
    assert same(band.Substitute({vn: Expression(0.0)}), -(w**2) * xn)
    assert same(damped.Substitute({vn: Expression(0.0)}), -(w**2) * xn)


def test_eq18_solves_eq17():
    x = exp(-w * t) * (xn0 + (xn0 * w + vn0) * t)
    xd, xdd = x.Differentiate(t), x.Differentiate(t).Differentiate(t)
    residual = xdd - law.normal_gain_critically_damped(x, xd, w)
    env = {w: 3.7, t: 0.41, xn0: 0.2, vn0: -0.5}
    assert same(residual, 0.0, env)
    assert same(x.Substitute({t: Expression(0.0)}), xn0)
    assert same(xd.Substitute({t: Expression(0.0)}), vn0, env)


def test_eq25b_solves_eq22_and_t_star_reaches_delta():
    vel = (vn0 - v - delta) * exp(-w * t) + delta + v
    residual = vel.Differentiate(t) - law.normal_gain_region1(xn, vel, w, v, delta)
    env = {w: 7.8, t: 0.3, vn0: -0.4, v: 0.01, delta: -0.01, xn: 0.1}
    assert same(residual, 0.0, env)
    t_star = -log(v / (v + delta - vn0)) / w
    assert same(vel.Substitute({t: t_star}), delta, env)


def test_eq16_places_the_delta_crossing_at_eta_bar():
    # First line of Eq 26 (ERRATA 9) is x(t*); with Eq 16, v = -delta and it equals eta_bar.
    v16 = -delta
    w16 = (delta - vn0) / (xn0 - eta)
    t_star = -log(v16 / (v16 + delta - vn0)) / w16
    x_at = (delta + v16) * t_star + (vn0 - delta) / w16 + xn0
    env = {delta: -0.01, vn0: -0.4, xn0: 0.2, eta: 0.15}
    assert same(x_at, eta, env)
    assert law.proposition4(0.2, -0.4, -0.01, 0.15) == pytest.approx(
        (-env[delta], w16.Evaluate(env))
    )


def test_approach_depth_algebra_of_the_module_docstring():
    """Eq 23 on xn' = xn + D: omega v at vn = delta, -omega^2 xn' at vn = 0 (Objective 1), and the
    factored form ((omega^2 xn' + v omega) / delta) (vn - vn*) with vn* = delta xn' / (xn' + v/omega)."""
    D = Variable("D")
    xs = xn + D
    band = law.normal_gain_band(xs, vn, w, v, delta)
    assert same(band.Substitute({vn: delta}) * delta, w * v * delta)
    assert same(band.Substitute({vn: Expression(0.0)}), -(w**2) * (xn + D))
    assert same(law.normal_gain_critically_damped(xs, 0.0 * vn, w), -(w**2) * (xn + D))
    vn_star = delta * xs / (xs + v / w)
    factored = (w**2 * xs + v * w) / delta * (vn - vn_star)
    assert same(band * delta, factored * delta)
