"""Proposition 4 on the iiwa: a surface up to eta_bar above the believed one is touched once, slowly."""

import numpy as np
import pytest

from drake_contact.law import proposition4
from drake_contact.run import RunScenario
from drake_contact.scenario import load_setup


def test_uncertain_derives_v_and_omega_from_eq16():
    s = load_setup("uncertain").scenario
    v, omega = proposition4(s.modulation.rho, -0.162, s.modulation.delta, 0.15)
    assert (s.modulation.v, s.modulation.omega) == pytest.approx((v, omega))
    assert omega == pytest.approx((-0.01 + 0.162) / (0.2 - 0.15))


@pytest.fixture(scope="module")
def near_eta_bar():
    return RunScenario(load_setup("uncertain", overrides=["surface_offset=0.14", "duration=4"]))


def test_surface_near_eta_bar_is_touched_once_within_delta(near_eta_bar):
    eta, result = 0.14, near_eta_bar
    m = result.metrics
    assert m.impacts == 1 and m.stable
    # Eq. 16 puts vn = delta at xn = eta_bar = 0.15, above this surface: the touch is within the band
    # (measured -0.0099 m/s); 1 mm/s of servo lag allowed, as for `leave`.
    assert -0.011 <= m.pre_contact_velocity <= 0.0
    # It touched the true surface, eta above the believed one (compliant tip: < 1 mm into it).
    touch = np.argmax(result.logs["f_normal"] > 1e-4)
    assert result.logs["xn"][touch] == pytest.approx(eta, abs=1e-3)


def test_force_latch_enters_contact_at_the_touch_of_the_true_surface(near_eta_bar):
    """uncertain's contact_detection = force: CONTACT latches when the sensed normal force reaches
    0.1 N, eta above the believed plane; the position latch (the paper's) never does there: the law
    never sees xn <= 0, so the tool presses where it touched and does not slide on to x^l (as in 28
    of the paper's 30 trials)."""
    logs = near_eta_bar.logs
    t, phase = logs["t"], logs["phase"].ravel()
    touch = logs["t_plant"][np.argmax(logs["f_normal_plant"] > 0.0)]
    latched = t[np.argmax(phase >= 2)]
    # CONTACT, then (omega = 5.06: the slide takes ~0.3 s) DEPARTED at x^l within the 4 s.
    assert {2, 3} <= set(phase.tolist())
    # The latch follows the touch by the time the tip needs to carry 0.1 N (~56 um into a smooth
    # sphere, more into the tip's coarse tet mesh, at ~|delta|) plus a 5 ms tick: a regression
    # guard, measured 22 ms (30 ms on the fender).
    assert 0.0 <= latched - touch <= 0.05
    assert logs["xn"][np.argmax(phase >= 2)] == pytest.approx(0.14, abs=1e-3)
    position = RunScenario(
        load_setup(
            "uncertain",
            overrides=[
                "surface_offset=0.14",
                "duration=4",
                "modulation.contact_detection=position",
            ],
        )
    )
    assert position.metrics.impacts == 1 and position.metrics.leave_point is None
    assert position.logs["phase"].max() < 2


def test_surface_below_the_believed_one_is_approached_slowly():
    eta = -0.02
    result = RunScenario(
        load_setup("uncertain", overrides=[f"surface_offset={eta}", "duration=12"])
    )
    assert result.metrics.impacts == 0
    # Below eta_bar the tool creeps at about |delta|: after 12 s it is still above the believed
    # plane, |eta| above the true surface. (With the force latch and the 20 mm approach depth it
    # touches later, eta = -0.019 m at 19.3 s; a table deeper than the depth, eta = -0.03 m, is
    # never touched: README, "Uncertain surface".)
    height_above_true = result.logs["xn"] - eta
    assert height_above_true.min() > 0.9 * abs(eta)
