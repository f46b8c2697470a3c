"""The registries: a baseline, a surface shape and a station registered in-process (no other
module touched) are accepted by scenario validation, the CLI's choices and the run's dispatch."""

import numpy as np
import pytest
from pydrake.math import RigidTransform

from drake_contact import registry
from drake_contact.cli import build_parser
from drake_contact.scenario import load_setup, make_law, make_nominal, validate_scenario
from drake_contact.systems import ModulatedDS


def load_scenario(*args, **kwargs):
    return load_setup(*args, **kwargs).scenario


def half_acceleration(f, xdot, fade, params):
    return 0.5 * np.asarray(f, float)


@pytest.fixture
def toy_baseline():
    entry = registry.BaselineEntry(
        name="half", label="f / 2", color="tab:purple", acceleration=half_acceleration
    )
    registry.register_baseline(entry)
    yield entry
    registry.unregister("baseline", "half")


def a_cmd(scenario, baseline):
    ds = ModulatedDS(make_law(scenario), make_nominal(scenario), modulated=False, baseline=baseline)
    context = ds.CreateDefaultContext()
    ds.GetInputPort("p_WT").FixValue(context, np.asarray(scenario.initial_position, float))
    ds.GetInputPort("v_WT").FixValue(context, np.zeros(2))
    ds.GetInputPort("X_WS").FixValue(context, RigidTransform())
    ds.GetInputPort("V_WS").FixValue(context, np.zeros(6))
    ds.GetInputPort("F_T_W").FixValue(context, np.zeros(3))
    return ds.GetOutputPort("a_cmd").Eval(context)


def test_a_registered_baseline_is_a_choice_a_valid_field_and_what_the_ds_commands(toy_baseline):
    assert "half" in registry.baseline_names()
    assert registry.case_label("half") == "f / 2"
    args = build_parser().parse_args(["run", "planar", "--compare", "--baseline", "half"])
    assert args.baseline == "half"
    scenario = load_scenario(
        "planar", overrides=["modulation.enabled=false", "modulation.baseline=half"]
    )
    validate_scenario(scenario)
    # The baseline's own law: half the nominal DS's acceleration, which "identity" commands as is.
    identity = a_cmd(scenario, "identity")
    assert np.linalg.norm(identity) > 0
    np.testing.assert_array_equal(a_cmd(scenario, "half"), 0.5 * identity)


def test_an_unregistered_baseline_is_refused_naming_the_field_and_the_choices():
    with pytest.raises(ValueError, match=r"modulation\.baseline.*'identity', 'slowdown'"):
        validate_scenario(load_scenario("planar", overrides=["modulation.baseline=half"]))
    with pytest.raises(SystemExit) as refused:
        build_parser().parse_args(["run", "planar", "--baseline", "half"])
    assert refused.value.code == 2


def test_the_law_cannot_be_registered_as_a_baseline():
    with pytest.raises(ValueError, match="already registered"):
        registry.register_baseline(
            registry.BaselineEntry("modulated", "x", "k", acceleration=half_acceleration)
        )


def test_a_registered_surface_shape_builds_the_law_surface_and_is_validated():
    plane = registry.surface_shape("plane")
    entry = registry.SurfaceShapeEntry(
        name="table", make_law_surface=plane.make_law_surface, flat=True
    )
    registry.register_surface_shape(entry)
    try:
        scenario = load_scenario("planar", overrides=["surface.shape=table"])
        validate_scenario(scenario)
        law = make_law(scenario)
        reference = make_law(load_scenario("planar"))
        np.testing.assert_array_equal(law.surface.normal, reference.surface.normal)
    finally:
        registry.unregister("surface shape", "table")
    with pytest.raises(ValueError, match=r"surface\.shape = 'table'"):
        validate_scenario(scenario)


def test_a_registered_station_is_validated_and_dispatched(tmp_path):
    planar = registry.station("planar")
    built = []

    def make(setup, meshcat=None):
        built.append(setup.scenario.station)
        return planar.make_station(setup, meshcat=meshcat)

    entry = registry.StationEntry(
        name="planar_copy", dim=2, make_station=make, set_initial_state=planar.set_initial_state,
        tool_body=planar.tool_body, make_control_plant=planar.make_control_plant,
        press_curve=planar.press_curve,
    )  # fmt: skip
    registry.register_station(entry)
    try:
        from drake_contact.stations.station import MakeStation

        setup = load_setup("planar", overrides=["station=planar_copy"])
        assert setup.station is entry
        station = MakeStation(setup)
        assert built == ["planar_copy"]
        assert station.diagram.get_name() == "planar_copy_station[planar]"
        # Its dimension is checked from its entry: a 3-D surface is refused on a 2-D station.
        with pytest.raises(ValueError, match=r"surface\.normal.*2 numbers"):
            load_scenario("sphere", overrides=["station=planar_copy"])
    finally:
        registry.unregister("station", "planar_copy")


def test_a_registered_curved_shape_gives_the_arm_stations_their_rigid_body():
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder

    from drake_contact.stations.surfaces import AddCurvedSurfaceBody

    sphere = registry.surface_shape("sphere")
    calls = []

    def ball_body(config, radius, mass):
        calls.append(radius)
        return sphere.rigid_body(config, radius, mass)

    registry.register_surface_shape(
        registry.SurfaceShapeEntry(
            name="ball", make_law_surface=sphere.make_law_surface, flat=False, rigid_body=ball_body
        )
    )
    try:
        scenario = load_scenario("sphere", overrides=["surface.shape=ball"])
        builder = DiagramBuilder()
        plant, _ = AddMultibodyPlantSceneGraph(builder, 0.001)
        radius = scenario.surface.radius + scenario.surface_offset
        body = AddCurvedSurfaceBody(plant, surface=scenario.surface, radius=radius)
    finally:
        registry.unregister("surface shape", "ball")
    assert calls == [scenario.surface.radius + scenario.surface_offset]
    # A welded body of the sphere entry's mass properties: 2/5 m r^2 about its centre.
    r = calls[0]
    inertia = body.default_spatial_inertia().CalcRotationalInertia().get_moments()
    np.testing.assert_allclose(inertia, 0.4 * body.default_mass() * r**2 * np.ones(3), rtol=1e-12)
