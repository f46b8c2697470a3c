"""What is written beside a result is what ran: the dumped ``scenario.yaml`` is complete (its null
fields written), loads back to the same scenario alone or over the named scenario it came from,
and re-runs to identical metrics."""

import dataclasses

import pytest

from drake_contact.metrics.records import reproduced
from drake_contact.run import RunScenario
from drake_contact.scenario import load_setup, scenario_names
from drake_contact.scenario.load import scenario_yaml

#: A field set to null over each scenario's own value, and what its null needs beside it.
NULLED = {
    "leave": ["modulation.normal_limits=null", "modulation.omega=2.0"],
    "uncertain": ["modulation.eta_bar=null"],
    "fender": ["modulation.slide_speed=null"],
    "planar": ["initial_velocity=null"],
}


@pytest.mark.parametrize("name", scenario_names())
def test_every_shipped_dump_loads_back_to_itself(name, tmp_path):
    for overrides in ([], NULLED.get(name, ["modulation.slide_speed=null"])):
        text = scenario_yaml(load_setup(name, overrides=overrides).scenario)
        path = tmp_path / "scenario.yaml"
        path.write_text(text)
        assert scenario_yaml(load_setup(None, path).scenario) == text
        # over its own name: a null in the dump is a null, not the named scenario's value
        assert scenario_yaml(load_setup(name, path).scenario) == text
        for text_set in overrides:
            key, value = text_set.split("=")
            if value == "null":
                assert f"{key.split('.')[-1]}: null" in text


@pytest.mark.slow
@pytest.mark.parametrize("name", scenario_names())
def test_a_dump_reruns_to_identical_metrics(name, tmp_path):
    nulled = NULLED.get(name, ["modulation.slide_speed=null"])
    overrides = [*nulled, "duration=1.5", "ending.enabled=false"]
    first = RunScenario(load_setup(name, overrides=overrides))
    path = tmp_path / "scenario.yaml"
    path.write_text(scenario_yaml(first.setup.scenario))
    again = RunScenario(load_setup(name, path))
    a, b = dataclasses.asdict(first.metrics), dataclasses.asdict(again.metrics)
    assert {k: a[k] for k in reproduced()} == {k: b[k] for k in reproduced()}


def test_a_list_of_blocks_dumps_its_nulls():
    # force_design.contacts: each item's fields written, nulls included, and read back
    overrides = ["force_design.contacts=[{modulus: [1.0e7, 1.0e8]}, {dissipation: [0.0, 5.0]}]"]
    scenario = load_setup("leave", overrides=overrides).scenario
    text = scenario_yaml(scenario)
    assert text.count("relaxation_time: null") == 2
    assert load_setup("leave", overrides=overrides).scenario == scenario
