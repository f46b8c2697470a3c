"""The derivation itself, checked with pydrake.symbolic: Lambda of the paper substituted into Eq 1."""

import numpy as np
import pytest
from pydrake.symbolic import Expression, Variable, exp, log

from drake_contact import modulation as law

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


def normal_row_times_f(lambda_1j_over_fj, d=3):
    """q1^T Q Lambda Q^T f with lambda_1j = c(xn, vn) f_j, f_j = f^T q_j / f^T f, for symbolic f.

    Q is the identity here, so q_j^T f = f_j's numerator; the result times f^T f is a polynomial.
    """
    f = [Variable(f"f{j}") for j in range(d)]
    ff = sum(fi * fi for fi in f)
    # sum_j lambda_1j q_j^T f = c * sum_j (f_j^T q_j / ff) * f_j  -> times ff:
    return sum(lambda_1j_over_fj * fi * fi for fi in f), ff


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
    # ... which equals the normal gain in drake_contact.modulation, multiplied out by delta.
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
