"""Free-drop restitution of the contact presets: what "elastic" and "damped" mean physically."""

import pytest

from drake_contact.scenario import ContactConfig, default_plant_config
from drake_contact.studies.restitution import MeasureRestitution


def cor(speed=0.5, time_step=1e-3, **contact):
    contact = ContactConfig(**({"preset": "custom"} | contact)) if contact else ContactConfig()
    plant = default_plant_config()
    plant.time_step = time_step
    return MeasureRestitution(contact, plant, speed)


def test_restitution_is_a_fraction_and_the_elastic_preset_bounces_most():
    elastic = cor()
    damped = MeasureRestitution(ContactConfig(preset="damped"), default_plant_config(), 0.5)
    assert elastic.separated and 0.0 < elastic.cor <= 1.0
    assert 0.0 <= damped.cor < elastic.cor
    # Regression guards (at 0.5 m/s and a 1 ms step): limits a little below what the elastic
    # preset gives today and a little above what the damped one gives.
    assert elastic.cor > 0.4 and damped.cor < 0.1
    assert elastic.impact_speed == pytest.approx(0.5, rel=0.01)


def test_dissipation_lowers_restitution_monotonically():
    values = [cor(hunt_crossley_dissipation=d).cor for d in (0.0, 5.0, 20.0)]
    assert values[0] > values[1] > values[2]


def test_the_discrete_solver_itself_dissipates_less_at_a_finer_step():
    # With no material dissipation the energy lost is numerical: halving the step keeps more.
    assert cor(time_step=5e-4).cor > cor(time_step=1e-3).cor + 0.05


def test_bad_speed_is_named():
    with pytest.raises(ValueError, match=r"^impact_speed = -1"):
        MeasureRestitution(ContactConfig(), default_plant_config(), -1.0)
