"""The scenario's layout (Drake's own config structs embedded) and the one resolve step."""

import copy
import dataclasses

import pytest
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from drake_contact.run import RunScenario
from drake_contact.scenario import (
    Scenario,
    Setup,
    apply_overrides,
    build,
    derive,
    load_setup,
    resolve,
    scenario_names,
    validate,
)
from drake_contact.scenario import setup as setup_step


def load_scenario(*args, **kwargs) -> Scenario:
    return load_setup(*args, **kwargs).scenario


def test_the_plant_and_simulator_blocks_are_drakes_own_structs():
    scenario = load_scenario("leave")
    assert isinstance(scenario.plant, MultibodyPlantConfig)
    assert isinstance(scenario.simulator, SimulatorConfig)
    # What the stations simulate, stated in the YAML (Drake's defaults are not relied on).
    plant = scenario.plant
    assert (plant.time_step, plant.discrete_contact_approximation, plant.contact_model) == (
        0.001,
        "lagged",
        "hydroelastic_with_fallback",
    )
    assert scenario.gravity == [0.0, 0.0, -9.81]
    assert scenario.contact.preset == "elastic"
    assert scenario.surface.collision_geometry == "halfspace"


@pytest.mark.parametrize("name", scenario_names())
def test_every_named_scenario_copies_compares_and_reloads_equal(name):
    """Drake's structs compare by identity; a Scenario compares by its dump, so a deep copy, a
    replace and a dump reloaded are equal, and a changed Drake field is not."""
    scenario = load_scenario(name)
    assert copy.deepcopy(scenario) == scenario
    assert dataclasses.replace(scenario) == scenario
    assert yaml_load_typed(schema=Scenario, data=yaml_dump_typed(scenario)) == scenario
    other = copy.deepcopy(scenario)
    other.plant.time_step = 0.0005
    assert other != scenario and scenario.plant.time_step == 0.001


def test_drakes_fields_are_overridden_by_dotted_keys():
    scenario = load_scenario(
        "planar", overrides=["plant.time_step=0.0005", "controller.period=0.005"]
    )
    assert scenario.plant.time_step == 0.0005
    again = apply_overrides(scenario, ["plant.discrete_contact_approximation=sap"])
    assert again.plant.discrete_contact_approximation == "sap" and again.plant.time_step == 0.0005
    assert load_scenario("planar", overrides=["simulator.target_realtime_rate=1.0"]).simulator.target_realtime_rate == 1.0  # fmt: skip


@pytest.mark.parametrize(
    "override, named",
    [
        ("plant.gravity=[0,0,-9.81]", "plant.gravity"),  # the old layout's keys are unknown
        ("plant.contact.preset=damped", "plant.contact.preset"),
        ("plant.surface_geometry=box", "plant.surface_geometry"),
        ("plant.time_step=0", "plant.time_step"),
        ("plant.discrete_contact_approximation=tamsi", "plant.discrete_contact_approximation"),
        ("plant.contact_model=rigid", "plant.contact_model"),
        ("plant.time_step=fast", "plant.time_step"),
        ("simulator.start_time=1.0", "simulator.start_time"),
        ("gravity=[0,-9.81]", "gravity"),
        ("contact.friction=-1", "contact.friction"),
        ("surface.collision_geometry=mesh", "surface.collision_geometry"),
    ],
)
def test_a_bad_field_of_the_new_layout_is_named(override, named):
    with pytest.raises(ValueError, match=named.replace(".", r"\.")):
        load_scenario("planar", overrides=[override])


def test_resolve_gives_a_frozen_setup_of_a_copy_and_refuses_a_setup():
    scenario = load_scenario("uncertain")
    setup = resolve(scenario)
    assert isinstance(setup, Setup)
    with pytest.raises(TypeError, match="allowed a Scenario"):
        resolve(setup)  # a setup is resolved once, at the edge
    assert setup.scenario == scenario and setup.scenario is not scenario
    with pytest.raises(dataclasses.FrozenInstanceError):
        setup.law = None
    before = list(scenario.initial_position)
    scenario.initial_position[0] += 1.0  # the user's object changes, the setup's does not
    assert setup.scenario.initial_position == before
    # The law believes in the surface; the true one is moved by surface_offset along its normal.
    assert setup.surface is setup.law.surface
    offset = setup.scenario.surface_offset
    assert setup.true_surface.point == pytest.approx(setup.surface.point + offset * setup.surface.normal)  # fmt: skip
    assert setup.station.name == setup.scenario.station == "iiwa"


def test_a_setup_cannot_drift_from_its_scenario_and_a_variant_is_resolved_again():
    """What a setup's scenario says is what its parts were built from: changing the scenario read
    from it changes neither; ``varied`` builds the changed scenario's own parts."""
    setup = load_setup("planar")
    omega = setup.law.params.omega
    scenario = setup.scenario
    scenario.modulation.omega = 2 * omega
    scenario.plant.time_step = 1e-4
    assert setup.scenario.modulation.omega == setup.law.params.omega == omega
    assert setup.scenario.plant.time_step == load_setup("planar").scenario.plant.time_step
    faster = setup.varied(modulation={"omega": 2 * omega}, simulator={"max_step_size": 0.02})
    assert faster.law.params.omega == faster.scenario.modulation.omega == 2 * omega
    assert faster.scenario.simulator.max_step_size == 0.02 and setup.law.params.omega == omega
    with pytest.raises(ValueError, match="modulation.omega"):
        setup.varied(modulation={"omega": -1.0})
    with pytest.raises(ValueError, match="no_such_field"):
        setup.varied(no_such_field=1)


def test_the_derivation_designs_the_force_row_on_the_press_curve_it_is_handed():
    """``derive_parameters`` looks no station up: the force row is designed on the press curve
    handed to it (here a linear one of stiffness k: the loop's rate K_f k on it is the design's,
    K_f = g / c)."""
    from drake_contact.law import PressCurve, design_force_row
    from drake_contact.scenario import derive_parameters
    from drake_contact.scenario.derive import force_design_request, underived_force_row

    raw = underived_force_row(load_scenario("planar"))
    k = 5.0e3
    curve = PressCurve(depths=(0.0, 1e-3, 2e-3), forces=(0.0, k * 1e-3, k * 2e-3))
    derived = derive_parameters(raw, lambda contact: curve).modulation
    design = design_force_row(force_design_request(raw, lambda contact: curve))
    assert design.stiffness == (k, k)
    assert derived.force_gain / derived.force_damping * k == pytest.approx(design.loop_rate[0])
    assert derived.departure_lead == design.departure_lead
    with pytest.raises(ValueError, match="force_design = 'set' is invalid"):
        derive_parameters(raw, None)  # a station without a press curve


def test_resolve_applies_the_derivations_to_a_scenario_built_by_hand():
    """A Scenario made in code (not loaded) is derived when resolved: its tilt is applied."""
    raw = dataclasses.replace(load_scenario("planar"), tilt_deg=10.0)
    assert raw.tilt_deg == 10.0
    setup = resolve(raw)
    assert setup.scenario.tilt_deg == 0.0
    assert setup.surface.normal == pytest.approx([-0.17364817766693033, 0.984807753012208])


def test_a_run_of_a_setup_builds_no_law_surface_nor_validation_of_its_own(monkeypatch):
    """Everything a run needs was built by resolve: with the builders of law, surfaces and the
    checks made to fail, a Setup still runs (here 0.2 s of planar)."""
    setup = load_setup("planar", overrides=["duration=0.2"])

    def refuse(*args, **kwargs):
        raise AssertionError("built again during the run")

    for module, name in (
        (build, "make_law"), (build, "make_surface"), (build, "make_nominal"),
        (validate, "checked_parts"), (setup_step, "checked_parts"),
        (derive, "derive_parameters"), (setup_step, "derive_parameters"),
    ):  # fmt: skip
        monkeypatch.setattr(module, name, refuse)
    result = RunScenario(setup)
    assert result.setup is setup and result.scenario == setup.scenario
    assert result.logs.t[-1] == pytest.approx(0.195)


def test_a_campaign_trial_keeps_the_nominal_the_campaign_derived():
    """``nominal.form: paper`` is fitted from the scenario's start; a trial, which starts
    elsewhere, runs the campaign's D and K (resolving it does not fit them again)."""
    from drake_contact.studies.trials import trial_setup, trial_specs

    campaign_setup = load_setup("leave_paper")
    campaign = campaign_setup.scenario
    spec = trial_specs(campaign_setup, trials=2, seed=0, baseline=None)[1]
    assert list(spec.initial_position) != campaign.initial_position
    trial = trial_setup(spec).scenario
    assert trial.nominal.D == campaign.nominal.D and trial.nominal.K == campaign.nominal.K
    refit = resolve(dataclasses.replace(campaign, initial_position=list(spec.initial_position)))
    assert refit.scenario.nominal.D != campaign.nominal.D  # what a re-fit would have run


@pytest.mark.parametrize(
    "old, new",
    [
        ("plant.gravity", "gravity"),
        ("plant.contact.preset", "contact.preset"),
        ("plant.surface_geometry", "surface.collision_geometry"),
    ],
)
def test_a_key_of_the_old_layout_names_where_it_moved(tmp_path, old, new):
    with pytest.raises(ValueError, match=f"key = '{old}' is unknown: it moved to '{new}'"):
        load_scenario("planar", overrides=[f"{old}=1"])
    block, *rest = old.split(".")
    text = f"{block}:\n  {rest[0]}: " + ("{preset: damped}" if len(rest) > 1 else "1")
    file = tmp_path / "old.yaml"
    file.write_text(text + "\n")
    with pytest.raises(ValueError, match="it moved to"):
        load_scenario("planar", scenario_file=file)


def test_a_run_applies_the_scenarios_simulator_config(monkeypatch):
    from drake_contact.run import simulate as run_module

    made = []

    class Simulator(run_module.Simulator):
        def __init__(self, *args):
            super().__init__(*args)
            made.append(self)

    monkeypatch.setattr(run_module, "Simulator", Simulator)
    overrides = ["duration=0.05", "simulator.max_step_size=0.02", "simulator.accuracy=0.01"]
    overrides.append("simulator.target_realtime_rate=1000.0")  # no slow-down of a 50 ms run
    RunScenario(load_setup("planar", overrides=overrides))
    (simulator,) = made
    assert simulator.get_target_realtime_rate() == 1000.0
    integrator = simulator.get_integrator()
    assert integrator.get_maximum_step_size() == 0.02
    assert integrator.get_target_accuracy() == 0.01
