"""Numerical convergence of ``leave`` on the iiwa 14: the headline metrics with the plant step halved
and the hydroelastic mesh twice as fine (``drake_contact.studies.convergence.refined``).

With leave's defaults (the held contact; Proposition 1's rho and omega), base against refined: the
plant step 1 ms -> 0.5 ms, the resolution hint 10 -> 5 mm.

Measured at the plant step (``drake_contact.analysis``). The velocities and the held force converge
(with a preload the held force is a real quantity); the loading after the touch and the touch's
instant and place do not, for reasons that are properties of the discretisation of the tip and of
the arm's servo, not of the law; each is explained where its bound is asserted below.

Except the impact, hop and slide-contact counts (facts: one touch, no hop, force at every step of
the slide at both resolutions) and the 5 % of the held force (the issue's criterion), every bound
here is a regression guard: a limit a little above what the code gives today, not a physical
bound, there to catch a change. What the code gives (base, refined and the relative change of every
headline metric) is printed by ``drake-contact run leave --check-convergence``, which writes the
same report to convergence.json (``docs/results/convergence/``).
"""

import numpy as np
import pytest

from drake_contact.scenario import load_setup
from drake_contact.studies.convergence import CheckConvergence

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow

#: Relative change (``convergence_report``) allowed per headline metric: regression guards (see the
#: module docstring), except the facts and the criterion said so.
GUARDS = {
    "impacts": 0.0,  # a fact, not a guard: the same single touch at both resolutions
    "hops": 0.0,  # a fact: no hop at either resolution
    # The instant of the creeping touch moves with the plant step (see contact_error).
    "time_to_contact": 0.1,
    "slide_contact_fraction": 0.0,  # a fact: force at every step of both slides
    # The held preload converges: the 5 % (not a guard: its criterion), from the contact
    # loaded to the departure switch, at every plant step.
    "held_force_mean": 0.05,
    "held_force_min": 0.05,
    "held_force_max": 0.05,
    # The loading after the touch is a sub-millimetre press of the compliant tip sphere, whose
    # piecewise-linear pressure field lives on a tetrahedral mesh of edge ~hint: at the default
    # hint (half the tip's radius) the few coarse tets at the pole are softer at sub-mm depth than
    # the finer mesh's, so the tip presses deeper, at the FORCE row's creep, before it is loaded.
    # The load time shrinks with the hint and settles only below the refined run's (``drake-contact
    # run leave --check-convergence`` prints both); the slide's mean, which counts the loading,
    # moves with it. The slide's peak is the held force's.
    "load_time": 0.6,
    "slide_force_mean": 0.1,
    "slide_force_max": 0.05,
    # The minimum is the last step of the unloading after the switch (the slide runs to the
    # lift-off), a near-zero force: its change is a tiny fraction of the 0.1 N scale.
    "slide_force_min": 0.05,
    "pre_contact_velocity": 0.05,
    "pre_transition_velocity": 0.05,
    # The force of the touch is that of a sub-millimetre penetration of the compliant tip sphere,
    # whose piecewise-linear pressure field lives on a tetrahedral mesh of edge ~hint. At the
    # default hint (half the tip's radius) the mesh near the tip's pole is a few coarse tets, much
    # softer at sub-mm depth than the sphere, so the peak force grows as the hint shrinks and
    # converges only for hints finer than the refined run's; the plant step alone changes it
    # little. Either way it is a tap, orders of magnitude below the unmodulated impact; the held
    # contact's touch near |delta| overshoots the preload.
    "peak_normal_force": 1.0,
    # The instant of the first touch (and, with it, where the tangential attractor has brought y
    # by then: y - y^c decays as e^-omega t) is set by sub-mm differences in the approach: the arm
    # realises each tick's velocity command up to a small residual that depends on the plant step
    # (the joint velocity servo is the plant's own PD, integrated at the plant step), so the
    # refined tool approaches the table slightly differently; the mesh hardly moves the touch.
    # The change is a fraction of a millimetre (of the 1 mm scale) against the 5 mm objective.
    "contact_error": 0.5,
    # The physical lift-off: the departure lead is designed on the base mesh's press curve; the
    # refined tip (another press curve) unloads under the same lead at another point (of the
    # 1 mm scale), while the plant step alone hardly moves it. Beyond the 0.5 mm: see
    # the strict xfail below.
    "leave_error": 0.9,
}


@pytest.fixture(scope="module")
def convergence():
    return CheckConvergence(load_setup("leave"))


def test_every_headline_metric_of_leave_is_within_its_bound(convergence):
    _, _, report = convergence
    present = {k for k, row in report.items() if row.relative_change is not None}
    assert present == set(GUARDS)  # stop_error is absent: leave has no stop point
    assert report["impacts"].base == report["impacts"].refined == 1
    for key, guard in GUARDS.items():
        assert report[key].relative_change <= guard, (key, report[key])


def test_the_unconverged_metrics_change_by_fractions_of_a_millimetre_and_newton(convergence):
    base, fine, report = convergence
    # Both touches are taps (the law's), both runs land near x^c: regression guards (a little above
    # what ``--check-convergence`` prints today).
    for result in (base, fine):
        m = result.metrics
        assert m.impacts == 1 and m.hops == 0
        assert m.peak_normal_force < 1.0
        assert m.contact_error < 2.5e-3
    # Regression guard: a little above today's change.
    assert abs(report["contact_error"].refined - report["contact_error"].base) < 1e-3


def test_both_runs_keep_contact_until_xl(convergence):
    # One contact interval to a lift-off within the 5 mm of x^l at both resolutions (under
    # the paper's law the tool lifts off well before x^l).
    base, fine, _ = convergence
    for result in (base, fine):
        assert result.metrics.stable and result.metrics.leave_error < 5e-3


def test_leave_point_overshoot_is_one_controller_tick_of_sliding(convergence):
    """The departure latches on the first tick at which x + lead xdot is past x^l: that point's
    overshoot along the slide is less than one tick of sliding in both runs (it is the
    controller's rate, whatever the plant's step), so the two differ by less than a tick's."""
    base, fine, _ = convergence
    overshoots = []
    for result in (base, fine):
        s, logs = result.scenario, result.logs
        line = np.subtract(s.leave_point, s.contact_point)
        line /= np.linalg.norm(line)
        k = np.flatnonzero(logs.phase == 3)[0]  # the departure tick
        ahead = logs.p_WT[k] + s.modulation.departure_lead * logs.v_WT[k]
        overshoot = (ahead - s.leave_point) @ line
        # The log's tool point is the state at the tick, the law's one plant step later (sampled
        # output ports): the overshoot seen from the log may fall short by that step's travel.
        speed = np.linalg.norm(logs.v_WT[k])
        assert -speed * s.plant.time_step <= overshoot < speed * s.controller.period
        overshoots.append((overshoot, speed * (s.controller.period + s.plant.time_step)))
    (a, tick_a), (b, tick_b) = overshoots
    assert abs(a - b) < max(tick_a, tick_b), overshoots


@pytest.mark.xfail(
    strict=True,
    reason="the lift-off point moves 0.87 mm (leave_error 0.908 -> 0.038 mm) with the tip meshed "
    "at 5 mm instead of 10 mm, the issue's target is 0.5 mm: the departure lead is designed on "
    "the base mesh's press curve (the plant step alone moves it 0.01 mm)",
)
def test_the_lift_off_point_moves_less_than_half_a_millimetre(convergence):
    _, _, report = convergence
    row = report["leave_error"]
    assert abs(row.refined - row.base) < 0.5e-3
