"""Proposition 4 on the iiwa: a surface up to eta_bar above the believed one is touched once, slowly."""

import numpy as np
import pytest

from drake_contact.modulation import proposition4
from drake_contact.run import RunScenario
from drake_contact.scenario import load_scenario


def test_uncertain_derives_v_and_omega_from_eq16():
    s = load_scenario("uncertain")
    v, omega = proposition4(s.modulation.rho, -0.263, s.modulation.delta, 0.15)
    assert (s.modulation.v, s.modulation.omega) == pytest.approx((v, omega))
    assert omega == pytest.approx((-0.01 + 0.263) / (0.2 - 0.15))


def test_surface_near_eta_bar_is_touched_once_within_delta():
    eta = 0.14
    result = RunScenario(
        load_scenario("uncertain", overrides=[f"surface_offset={eta}", "duration=4"])
    )
    m = result.metrics
    assert m["impacts"] == 1 and m["stable"]
    # Eq. 16 puts vn = delta at xn = eta_bar = 0.15, above this surface: the touch is within the band
    # (measured -0.0099 m/s); 1 mm/s of servo lag allowed, as for `leave`.
    assert -0.011 <= m["pre_contact_velocity"] <= 0.0
    # It touched the true surface, eta above the believed one (compliant tip: < 1 mm into it).
    touch = np.argmax(result.logs["f_normal"] > 1e-4)
    assert result.logs["xn"][touch] == pytest.approx(eta, abs=1e-3)
    # The law never sees xn <= 0, so it never enters contact and does not slide on to x^l (as in
    # 28 of the paper's 30 trials).
    assert m["leave_point"] is None
    assert result.logs["phase"].max() < 2


def test_surface_below_the_believed_one_is_never_touched():
    eta = -0.02
    result = RunScenario(
        load_scenario("uncertain", overrides=[f"surface_offset={eta}", "duration=12"])
    )
    assert result.metrics["impacts"] == 0
    # The law's equilibrium is the believed plane: the tool approaches it ever more slowly and
    # stays |eta| above the true surface (given long enough it latches "contact" at xn = 0 and does
    # its task in the air: with eta = -0.03 m it latched at 18.1 s and departed at x^l at 18.4 s).
    height_above_true = result.logs["xn"] - eta
    assert height_above_true.min() > 0.9 * abs(eta)
