"""Scenario files as YAML (``scenario.yaml_text``, ``scenario.load``): a key given twice is refused
with its lines, an unreadable file is named, an empty file is no overrides, a ``base:`` chain that
loops is named; ``map`` checks every cell before the first trial."""

import pytest

from drake_contact.scenario import load_setup


def _file(tmp_path, name, text):
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def test_duplicate_keys_are_refused_with_their_lines(tmp_path):
    path = _file(
        tmp_path, "a.yaml", "duration: 1\nplant:\n  time_step: 0.001\n  time_step: 0.002\n"
    )
    with pytest.raises(
        ValueError, match=r"a\.yaml.*key 'time_step' is given twice \(lines 3 and 4\)"
    ):
        load_setup("planar", path)


def test_an_unreadable_file_is_named(tmp_path):
    path = _file(tmp_path, "b.yaml", b"name: caf\xe9\n")
    with pytest.raises(ValueError, match=r"^--scenario-file = .*b\.yaml.* UTF-8"):
        load_setup("planar", path)
    with pytest.raises(ValueError, match=r"^--scenario-file = .*missing\.yaml.* existing file"):
        load_setup("planar", tmp_path / "missing.yaml")


def test_an_empty_file_is_no_overrides(tmp_path):
    path = _file(tmp_path, "empty.yaml", "")
    assert load_setup("planar", path).scenario == load_setup("planar").scenario


def test_a_field_of_a_file_is_named_with_the_file(tmp_path):
    path = _file(tmp_path, "c.yaml", "modulation: 5\n")
    with pytest.raises(ValueError, match=r"c\.yaml': modulation = 5 is invalid"):
        load_setup("planar", path)


def test_a_base_chain_that_loops_is_named(tmp_path):
    _file(tmp_path, "x.yaml", "base: y.yaml\n")
    _file(tmp_path, "y.yaml", "base: x.yaml\n")
    with pytest.raises(
        ValueError, match=r"the base: chain loops \(.*x\.yaml -> .*y\.yaml -> .*x\.yaml\)"
    ):
        load_setup(None, tmp_path / "x.yaml")
    # a file starting from a named scenario
    path = _file(tmp_path, "z.yaml", "base: stop\nduration: 3\n")
    setup = load_setup(None, path)
    assert setup.scenario.name == "stop" and setup.scenario.duration == 3.0


def test_a_map_whose_cells_cannot_run_is_refused_before_any_trial(tmp_path):
    from drake_contact.studies.maps import MapGrid, RunStabilityMap

    setup = load_setup("planar")
    with pytest.raises(ValueError, match=r"^map cell \(.*time_scale=1000\): .*nominal\.time_scale"):
        RunStabilityMap(setup, MapGrid(time_scale=[1000.0]), tmp_path / "map", progress=False)
    assert not (tmp_path / "map").exists()


DRIVER = """base: leave
model_drivers:
  iiwa14: {tag}
    hand_model_name: contact_tool
    lcm_bus: default
    lcm_status_period: 0.005
    ext_joint_filter_tau: 0.02
"""


def test_a_driver_in_a_file_is_the_block_its_tag_names_and_its_dump_keeps_the_tag(tmp_path):
    from pydrake.manipulation import IiwaDriver

    from drake_contact.scenario.load import scenario_yaml
    from drake_contact.scenario.schema import StationServoDriver

    path = _file(tmp_path, "drake.yaml", DRIVER.format(tag="!IiwaDriver"))
    scenario = load_setup(None, path).scenario
    driver = scenario.model_drivers["iiwa14"]
    assert isinstance(driver, IiwaDriver) and driver.ext_joint_filter_tau == 0.02
    # What is written beside a result names the driver that ran, and reads back to it.
    text = scenario_yaml(scenario)
    assert "iiwa14: !IiwaDriver\n" in text
    again = load_setup(None, _file(tmp_path, "dump.yaml", text)).scenario
    assert isinstance(again.model_drivers["iiwa14"], IiwaDriver)
    assert scenario_yaml(again) == text
    servo = _file(
        tmp_path, "servo.yaml", "base: leave\nmodel_drivers:\n  iiwa14: !StationServoDriver {}\n"
    )
    assert isinstance(load_setup(None, servo).scenario.model_drivers["iiwa14"], StationServoDriver)


def test_a_tag_that_names_no_block_or_tags_a_value_is_refused_in_one_line(tmp_path):
    path = _file(tmp_path, "bogus.yaml", DRIVER.format(tag="!Bogus"))
    with pytest.raises(
        ValueError, match=r"model_drivers\.iiwa14 = !Bogus is unknown: allowed one of"
    ):
        load_setup(None, path)
    scalar = _file(tmp_path, "scalar.yaml", "duration: !IiwaDriver 5\n")
    with pytest.raises(
        ValueError, match=r"scalar\.yaml.*line 1: the tag !IiwaDriver is allowed on a mapping only"
    ) as error:
        load_setup("leave", scalar)
    assert "\n" not in str(error.value)
