"""Numerical convergence of ``leave`` on the iiwa 14: the headline metrics with the plant step halved
and the hydroelastic mesh twice as fine (``drake_contact.run.refined``).

Measured with leave's defaults (the held contact: approach_depth 20 mm, contact_force 0.5 N, force
gain 0.6, damping 40 1/s, departure lead 0.065 s; Proposition 1's rho and omega), 1 ms -> 0.5 ms plant
step, resolution hint 10 -> 5 mm (base / refined, relative change):

=========================  =================  =================  ======
impacts                    1                  1                  0
hops                       0                  0                  0
time_to_contact            3.708 s            3.573 s            3.6 %
pre_contact_velocity       -8.033 mm/s        -8.034 mm/s        0.01 %
pre_transition_velocity    -0.1899 m/s        -0.1888 m/s        0.6 %
peak_normal_force          0.705 N            0.936 N            33 %
slide_contact_fraction     1.0                1.0                0
slide_force_mean           0.4384 N           0.4420 N           0.80 %
slide_force_min            3.2e-6 N           1.5e-5 N           0.01 %  (of the 0.1 N scale)
slide_force_max            0.491 N            0.483 N            1.6 %
contact_error              0.53 mm            0.58 mm            4.6 %  (of the 1 mm scale)
leave_error (lift-off)     3.71 mm            1.16 mm            69 %  (of the 1 mm scale)
=========================  =================  =================  ======

Measured at the plant step (``drake_contact.analysis``). The velocities and the held force converge
(< 5 %: with a preload the slide force is a real quantity); the touch's force, instant and place do
not, for reasons that are properties of the discretisation of the tip and of the arm's servo, not of
the law; each is explained, with the measurement, where its bound is asserted below. (Under the
paper's law, whose slide carries no force, the slide force changed by 54 % and the lift-off by 63 %.)

Except the impact and hop counts (facts: one touch, no hop at both resolutions), every bound here is a regression
guard: set above today's measurement, which stands beside it. The measurements are printed by
``drake-contact run leave --check-convergence`` (it writes the same report to convergence.json).
"""

import numpy as np
import pytest

from drake_contact.run import CheckConvergence
from drake_contact.scenario import load_setup

#: Relative change (``convergence_report``) allowed per headline metric, and the measured change.
#: Regression guards (see the module docstring), except ``impacts``.
GUARDS = {
    "impacts": (0.0, 0.0),  # a fact, not a guard: the same single touch at both resolutions
    "hops": (0.0, 0.0),  # a fact: no hop at either resolution
    # The instant of the creeping touch moves with the plant step (see contact_error).
    "time_to_contact": (0.1, 0.036),  # measured 3.6 % (3.708 -> 3.573 s)
    "slide_contact_fraction": (0.0, 0.0),  # a fact: force at every step of both slides
    # The held preload converges: the 5 % for the mean (not a guard: its criterion).
    "slide_force_mean": (0.05, 0.0080),  # measured 0.80 % (0.4384 -> 0.4420 N)
    "slide_force_max": (0.05, 0.0163),  # measured 1.6 % (0.491 -> 0.483 N)
    # The minimum is the last step of the unloading after the switch (the slide runs to the
    # lift-off), a zero-ish force: measured 3.2e-6 -> 1.5e-5 N, 0.01 % of the 0.1 N scale.
    "slide_force_min": (0.05, 0.0001),
    "pre_contact_velocity": (0.05, 0.0001),  # measured 0.01 %
    "pre_transition_velocity": (0.05, 0.006),  # measured 0.60 %
    # The force of the touch is that of a ~0.2-0.3 mm penetration of the compliant 20 mm tip
    # sphere, whose piecewise-linear pressure field lives on a tetrahedral mesh of edge ~hint. At
    # the default hint (10 mm, half the tip's radius) the mesh near the tip's pole is a few coarse
    # tets, much softer at sub-mm depth than the sphere: peak force 0.22, 0.39, 0.57, 0.58 N at
    # hints 10, 5, 2.5, 1.25 mm (1 ms step), against pi E d^2 = 0.65 N for a smooth sphere at the
    # measured d = 0.14 mm; the plant step alone changes it by 3 % (0.224 -> 0.232 N). So the
    # force converges only for hints <= 2.5 mm (then base -> refined: 6.6 %). Either way it is a
    # tap, three orders of magnitude below the unmodulated 320 N. (Those figures are the paper's
    # law's creeping touch; the held contact's touch at 0.8 |delta| overshoots the 0.5 N preload:
    # measured 33 %, 0.705 -> 0.936 N.)
    "peak_normal_force": (1.0, 0.33),
    # The tool creeps onto the table at vn ~ -1.5 mm/s, so the instant of the first touch (and,
    # with it, where the tangential attractor has brought y by then: y - y^c decays as e^-omega t)
    # is set by sub-mm differences in the approach: the refined tool creeps 1.5-2.3 mm closer to
    # the table from t = 2 s on, because the arm realises each tick's velocity command to ~1e-4
    # of the speed and that residual depends on the plant step (the joint velocity servo is the
    # plant's own PD, integrated at the plant step). It converges to first order in the plant
    # step: the touch at 7.11, 6.66, 6.43 s at 1, 0.5, 0.25 ms (7.11, 7.105, 7.10 s at hints 10,
    # 5, 2.5 mm: the mesh does not move it); contact error 0.19, 0.32 mm at 1, 0.5 ms (0.52 mm at
    # 0.25 ms with a 2.5 mm hint; the mesh alone: 0.19 -> 0.25 mm). A 0.2 mm change of a 0.2 mm
    # error; the objective is 5 mm. (Those figures are the paper's law's with rho = 0.2 and its
    # earlier nominal DS; with the defaults the touch comes 0.14 s sooner in the refined run,
    # 3.708 -> 3.573 s, once the tangential attractor has pulled y to y^c.) Measured 4.6 % (of the
    # 1 mm scale; 0.53 -> 0.58 mm).
    "contact_error": (0.5, 0.046),
    # The physical lift-off, 3.7 / 1.2 mm from x^l: after the switch the nominal DS lifts the
    # preloaded tip gently (0.08 m/s^2), so the instant the tip unloads, and with it the point,
    # depends on the step's resolution of that unloading. Measured 69 % (of the 1 mm scale).
    "leave_error": (0.8, 0.69),
}


@pytest.fixture(scope="module")
def convergence():
    return CheckConvergence(load_setup("leave"))


def test_every_headline_metric_of_leave_is_within_its_bound(convergence):
    _, _, report = convergence
    present = {k for k, row in report.items() if row["relative_change"] is not None}
    assert present == set(GUARDS)  # stop_error is absent: leave has no stop point
    assert report["impacts"]["base"] == report["impacts"]["refined"] == 1
    for key, (guard, measured) in GUARDS.items():
        assert report[key]["relative_change"] <= guard, (key, report[key], measured)


def test_the_unconverged_metrics_change_by_fractions_of_a_millimetre_and_newton(convergence):
    base, fine, report = convergence
    # Both touches are taps (the law's), both runs land within 2.5 mm of x^c. Regression guards,
    # measured (base / refined): peak force 0.705 / 0.936 N, contact error 0.53 / 0.58 mm.
    for result in (base, fine):
        m = result.metrics
        assert m.impacts == 1 and m.hops == 0
        assert m.peak_normal_force < 1.0
        assert m.contact_error < 2.5e-3
    # Regression guard: measured change 0.05 mm.
    assert abs(report["contact_error"]["refined"] - report["contact_error"]["base"]) < 1e-3


def test_both_runs_keep_contact_until_xl(convergence):
    # One contact interval to a lift-off within the 5 mm of x^l at both resolutions
    # (measured 3.7 / 1.2 mm; under the paper's law 29 mm before x^l at the base step).
    base, fine, _ = convergence
    for result in (base, fine):
        assert result.metrics.stable and result.metrics.leave_error < 5e-3


def test_leave_point_overshoot_is_one_controller_tick_of_sliding(convergence):
    """The departure latches on the first tick at which x + lead xdot is past x^l: that point's
    overshoot along the slide is less than one tick of sliding in both runs, and nearly the same
    (it is the controller's rate)."""
    base, fine, _ = convergence
    overshoots = []
    for result in (base, fine):
        s, logs = result.scenario, result.logs
        line = np.subtract(s.leave_point, s.contact_point)
        line /= np.linalg.norm(line)
        k = np.flatnonzero(logs["phase"] == 3)[0]  # the departure tick
        ahead = logs["p_WT"][k] + s.modulation.departure_lead * logs["v_WT"][k]
        overshoot = (ahead - s.leave_point) @ line
        assert 0.0 <= overshoot < np.linalg.norm(logs["v_WT"][k]) * s.controller.period
        overshoots.append(overshoot)
    # Regression guard: measured 0.70 and 1.17 mm (0.55 and 0.52 mm under the paper's law).
    assert abs(overshoots[0] - overshoots[1]) < 6e-4, overshoots
