"""Every parameter check names the parameter, its value and the allowed range."""

import numpy as np
import pytest

from drake_contact.law import (
    ContactTransitionLaw,
    ModulationParams,
    PlaneSurface,
    Task,
    proposition1,
    proposition4,
)


@pytest.mark.parametrize(
    "kwargs, name, allowed",
    [
        ({"rho": 0.0}, "modulation.rho", "> 0"),
        ({"rho": -1.0}, "modulation.rho", "> 0"),
        ({"sigma": 0.0}, "modulation.sigma", "> 0"),
        ({"omega": -2.0}, "modulation.omega", "> 0"),
        ({"v": 0.0}, "modulation.v", "> 0"),
        ({"delta": 0.01}, "modulation.delta", "<= 0"),
        ({"rho": float("nan")}, "modulation.rho", "finite"),
        ({"omega": float("inf")}, "modulation.omega", "finite"),
        ({"elastic": "yes"}, "modulation.elastic", "true or false"),
        ({"tangential": "sideways"}, "modulation.tangential", "one of"),
        ({"departure": "jump"}, "modulation.departure", "one of"),
        ({"Sigma": [[1.0, 0.5], [0.4, 1.0]]}, "modulation.Sigma", "symmetric"),
        ({"Sigma": [[1.0, 0.0], [0.0, -1.0]]}, "modulation.Sigma", "positive definite"),
        ({"Sigma": [[1.0, 0.0], [0.0, np.nan]]}, "modulation.Sigma", "finite"),
        ({"contact_tolerance": -1e-3}, "modulation.contact_tolerance", ">= 0"),
        ({"approach_depth": -0.01}, "modulation.approach_depth", ">= 0"),
        ({"approach_depth": float("nan")}, "modulation.approach_depth", "finite"),
        ({"contact_force": -2.0}, "modulation.contact_force", ">= 0"),
        ({"force_gain": 0.0}, "modulation.force_gain", "> 0"),
        ({"force_damping": -1.0}, "modulation.force_damping", ">= 0"),
        ({"force_rate_time": -0.01}, "modulation.force_rate_time", ">= 0"),
        ({"slide_speed": 0.0}, "modulation.slide_speed", "> 0"),
        ({"entry_acceleration_limit": -1.0}, "modulation.entry_acceleration_limit", "> 0"),
        ({"eta_bar": -0.01, "v": 0.02}, "modulation.eta_bar", ">= 0"),
        ({"eta_bar": 0.1, "rho": 0.1, "v": 0.02}, "modulation.eta_bar", "< modulation.rho"),
        ({"v": 0.01, "eta_bar": 0.05}, "modulation.v", "-modulation.delta"),
        ({"anchor_at_touch": "yes"}, "modulation.anchor_at_touch", "true or false"),
        ({"approach_depth": 0.01, "elastic": True}, "modulation.approach_depth", "elastic"),
    ],
)
def test_bad_parameters_are_named(kwargs, name, allowed):
    with pytest.raises(ValueError) as info:
        ModulationParams(**kwargs)
    message = str(info.value)
    assert message.startswith(name + " = ")
    assert allowed in message
    value = next(iter(kwargs.values()))
    if np.ndim(value) == 0 and not isinstance(value, str):
        assert str(value) in message


@pytest.mark.parametrize(
    "normal, point, name, allowed",
    [
        ([0.0, 0.0, 0.0], [0, 0, 0], "surface.normal", "non-zero"),
        ([0.0, np.nan, 1.0], [0, 0, 0], "surface.normal", "finite"),
        ([1.0], [0], "surface.normal", "d >= 2"),
        ([0.0, 0.0, 1.0], [0, 0], "surface.point", "3 finite numbers"),
        ([0.0, 0.0, 1.0], [0, 0, np.inf], "surface.point", "finite"),
    ],
)
def test_bad_surfaces_are_named(normal, point, name, allowed):
    with pytest.raises(ValueError, match=rf"^(--set )?{name} = .*allowed .*{allowed}"):
        PlaneSurface(normal, point)


def test_task_points_have_the_surface_dimension():
    surface = PlaneSurface([0, 0, 1.0], [0, 0, 0])
    with pytest.raises(ValueError, match=r"^(--set )?contact_point = .*3 finite numbers"):
        ContactTransitionLaw(surface, ModulationParams(), Task(contact_point=[0.0, 0.0]))
    with pytest.raises(ValueError, match=r"^(--set )?leave_point = .*different from contact_point"):
        ContactTransitionLaw(surface, ModulationParams(), Task([0, 0, 0.0], [0, 0, 0.0]))
    with pytest.raises(ValueError, match=r"^(--set )?leave_point/stop_point"):
        Task([0, 0, 0.0], [1, 0, 0.0], [2, 0, 0.0])
    with pytest.raises(ValueError, match=r"^(--set )?modulation.Sigma = .*3x3"):
        ContactTransitionLaw(
            surface, ModulationParams(Sigma=np.eye(2)), Task([0, 0, 0.0], [1, 0, 0.0])
        )
    with pytest.raises(ValueError, match=r"^(--set )?contact_point = None .*attractor"):
        ContactTransitionLaw(surface, ModulationParams(), Task())


def test_state_shapes_are_checked():
    law = ContactTransitionLaw(
        PlaneSurface([0, 1.0], [0, 0]), ModulationParams(), Task(contact_point=[0, 0.0])
    )
    with pytest.raises(ValueError, match=r"^(--set )?x = .*shape \(2,\)"):
        law.evaluate(np.zeros(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match=r"^(--set )?x = .*allowed a vector of 2 finite numbers"):
        law.tick(0, np.zeros(3), np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match=r"^(--set )?f = .*allowed a vector of 2 finite numbers"):
        law.tick(0, np.zeros(2), np.zeros(2), np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"^(--set )?R = .*allowed a 2x2 rotation"):
        law.tick(0, np.zeros(2), np.zeros(2), np.zeros(2), R=np.eye(3), t=np.zeros(2))
    with pytest.raises(ValueError, match=r"^(--set )?t = .*allowed a vector of 2 finite numbers"):
        law.tick(0, np.zeros(2), np.zeros(2), np.zeros(2), R=np.eye(2), t=np.zeros(3))


def test_parameter_helpers_reject_their_premises():
    with pytest.raises(ValueError, match=r"^(--set )?vn_max = 0.0 .*non-zero"):
        proposition1(0.0, 1.0)
    with pytest.raises(ValueError, match=r"^(--set )?vn0 = -0.005 .*< delta = -0.01"):
        proposition4(0.2, -0.005, -0.01, 0.1)
    with pytest.raises(ValueError, match=r"^(--set )?xn0 = 0.1 .*> eta_bar = 0.15"):
        proposition4(0.1, -0.4, -0.01, 0.15)
    with pytest.raises(ValueError, match=r"^(--set )?eta_bar = -0.1 .*>= 0"):
        proposition4(0.2, -0.4, -0.01, -0.1)
    with pytest.raises(ValueError, match=r"^(--set )?delta = 0.0 .*< 0"):
        proposition4(0.2, -0.4, 0.0, 0.1)


@pytest.mark.parametrize(
    "override, name, allowed",
    [
        ("modulation.approach_depth=-0.01", "modulation.approach_depth", ">= 0"),
        ("modulation.contact_force=-1.0", "modulation.contact_force", ">= 0"),
        ("modulation.force_gain=0.0", "modulation.force_gain", "> 0"),
        ("modulation.force_damping=-1.0", "modulation.force_damping", ">= 0"),
        ("modulation.force_rate_time=-1.0", "modulation.force_rate_time", ">= 0"),
        ("modulation.force_filter_bandwidth=0.0", "modulation.force_filter_bandwidth", "> 0"),
        ("modulation.lift_speed=0.0", "modulation.lift_speed", "> 0"),
        ("modulation.release_force=-0.1", "modulation.release_force", ">= 0"),
        ("modulation.slide_speed=-0.1", "modulation.slide_speed", "> 0"),
        ("modulation.departure_lead=-0.01", "modulation.departure_lead", ">= 0"),
        ("modulation.contact_detection=touch", "modulation.contact_detection", "one of"),
        ("modulation.contact_detection_force=0.0", "modulation.contact_detection_force", "> 0"),
    ],
)
def test_scenario_rejects_bad_extension_fields(override, name, allowed):
    from drake_contact.scenario import load_setup

    # The gains written by hand: the force row is not designed (force_design).
    by_hand = "force_design=null"
    with pytest.raises(ValueError, match=rf"^(--set )?{name} = .*allowed {allowed}"):
        load_setup("planar", overrides=[by_hand, override])


@pytest.mark.parametrize("field", ["force_gain", "force_damping", "lift_speed", "departure_lead"])
def test_a_gain_written_beside_force_design_is_refused(field):
    from drake_contact.scenario import load_setup

    derived = getattr(load_setup("planar").scenario.modulation, field)
    with pytest.raises(
        ValueError, match=rf"^(--set )?modulation.{field} = 0.123 .*force_design=null"
    ):
        load_setup("planar", overrides=[f"modulation.{field}=0.123"])
    # The derived value itself (a dumped scenario) is accepted.
    again = load_setup("planar", overrides=[f"modulation.{field}={derived!r}"])
    assert getattr(again.scenario.modulation, field) == derived


def test_make_law_passes_the_extension_fields():
    from drake_contact.scenario import load_setup, make_law

    overrides = [
        "force_design=null",
        "modulation.approach_depth=0.004",
        "modulation.contact_force=3.5",
        "modulation.force_gain=0.02",
        "modulation.force_damping=12.0",
    ]
    p = make_law(load_setup("planar", overrides=overrides).scenario).params
    fields = (p.approach_depth, p.contact_force, p.force_gain, p.force_damping)
    assert fields == (0.004, 3.5, 0.02, 12.0)
    overrides = [
        "force_design=null",
        "modulation.force_gain=0.4",
        "modulation.force_damping=200",
        "modulation.contact_detection=either",
        "modulation.contact_detection_force=0.3",
    ]
    p = make_law(load_setup("planar", overrides=overrides).scenario).params
    assert (p.contact_detection, p.contact_detection_force) == ("either", 0.3)


def test_force_latch_level_must_clear_the_sensor_noise():
    """Below 5 sigma of the force sensor's noise the force latch would fire in the air."""
    from drake_contact.scenario import load_setup

    # Gains by hand (a design sets the level itself, 5 sigma of the filtered noise or above).
    by_hand = ["force_design=null", "modulation.force_gain=0.4", "modulation.force_damping=200"]
    ok = [*by_hand, "modulation.contact_detection=force", "modulation.delta=-0.005",
          "modulation.v=0.005", "sensing.force_noise=0.02"]  # fmt: skip
    assert load_setup("planar", overrides=ok).scenario.modulation.contact_detection_force == 0.1
    with pytest.raises(
        ValueError, match=r"^(--set )?modulation.contact_detection_force = 0.1 .*>= 5 sig"
    ):
        load_setup("planar", overrides=[*ok[:-1], "sensing.force_noise=0.03"])
    # The paper's position latch does not read the sensor: any noise is allowed.
    load_setup("planar", overrides=[*by_hand, "sensing.force_noise=0.03"])
    # A design's level clears the noise by construction.
    designed = load_setup("planar", overrides=["sensing.force_noise=0.03"]).scenario.modulation
    assert designed.contact_detection_force >= 5 * 0.03 * 0.35


def test_rho_or_omega_written_beside_normal_limits_is_refused():
    from drake_contact.scenario import load_setup

    derived = load_setup("leave").scenario.modulation
    with pytest.raises(ValueError, match=r"^(--set )?modulation.omega = 5.0 .*normal_limits=null"):
        load_setup("leave", overrides=["modulation.omega=5.0"])
    # Proposition 1's own value (a dumped scenario) is accepted; with normal_limits off, any is.
    assert (
        load_setup("leave", overrides=[f"modulation.rho={derived.rho!r}"]).scenario.modulation.rho
        == derived.rho
    )
    free = load_setup("leave", overrides=["modulation.normal_limits=null", "modulation.omega=5.0"])
    assert free.scenario.modulation.omega == 5.0


@pytest.mark.parametrize(
    "name, overrides, message",
    [
        # the design's refusals name where the sensor's value was written
        ("leave", ["force_design.force_noise=50"], r"^force_design.force_noise = 50.0 is invalid"),
        ("planar", ["sensing.force_noise=50"], r"^sensing.force_noise = 50.0 is invalid"),
        # a loop is checked at most MAX_DELAY_TICKS late: a longer delay is refused at once
        ("uncertain", ["sensing.force_delay=0.5"], r"^sensing.force_delay = 0.5 .*MAX_DELAY_TICKS"),
        ("leave", ["force_design.force_delay=0.5"], r"^force_design.force_delay = 0.5 .*40 ticks"),
        # a level the design derived is not the user's: the noise above it is named
        ("leave", ["sensing.force_noise=5"], r"^sensing.force_noise = 5.0 .*force_design derived"),
    ],
)
def test_the_force_design_names_what_was_written(name, overrides, message):
    from drake_contact.scenario import load_setup

    with pytest.raises(ValueError, match=message):
        load_setup(name, overrides=overrides)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"params": {"contact_force": 0.5}}, "params"),
        ({"period": 0.0}, "period"),
        ({"period": float("nan")}, "period"),
        ({"tip_radius": -0.01}, "tip_radius"),
        ({"modulus": [1e7, 1e8, 1e9]}, "modulus"),
        ({"modulus": [1e8, 1e7]}, "modulus"),
        ({"modulus": -1.0}, "modulus"),
        ({"modulus": "soft"}, "modulus"),
        ({"modulus": float("inf")}, "modulus"),
        ({"dissipation": [5.0, 1.0]}, "dissipation"),
        ({"dissipation": "lagged"}, "dissipation"),
        ({"relaxation_time": [0.0, float("nan")]}, "relaxation_time"),
        ({"force_noise": -1.0}, "force_noise"),
        ({"force_delay": 0.003}, "force_delay"),
        ({"peak_ratio": 1.0}, "peak_ratio"),
        ({"arm": "iiwa"}, "arm"),
    ],
)
def test_design_force_row_names_its_argument(kwargs, name):
    from drake_contact.controllers import DesignForceRow

    call = {"params": ModulationParams(contact_force=0.5), "period": 0.005, "tip_radius": 0.01}
    call.update({"modulus": [1e7, 1e8]}, **kwargs)
    with pytest.raises((TypeError, ValueError), match=rf"^{name} = .* is invalid: allowed "):
        DesignForceRow(call.pop("params"), **call)


def test_design_force_row_takes_one_modulus_as_a_range_of_one():
    # "one value or [low, high]": one modulus designs for exactly that tip.
    from drake_contact.controllers import DesignForceRow

    params = ModulationParams(contact_force=0.5)
    one = DesignForceRow(params, period=0.005, tip_radius=0.01, modulus=1e8, dissipation=5.0)
    same = DesignForceRow(
        params, period=0.005, tip_radius=0.01, modulus=[1e8, 1e8], dissipation=[5.0, 5.0]
    )
    assert one[0] == same[0]


@pytest.mark.parametrize(
    "field, value",
    [("peak_ratio", 1.0), ("peak_ratio", float("nan")), ("stiffness_margin", 0.5),
     ("delay_margin_ticks", 41), ("delay_margin_ticks", 1.0), ("delay_margin_ticks", True)],
)  # fmt: skip
def test_a_design_request_names_its_field(field, value):
    from drake_contact.law import PressCurve
    from drake_contact.law.force_design import (
        MAX_DELAY_TICKS,
        ContactRange,
        DesignRequest,
        SensorModel,
    )

    CONTACT = ContactRange((PressCurve((0.0, 1e-3), (0.0, 10.0)),), (0.0, 0.0))

    assert MAX_DELAY_TICKS == 40  # the budget the cases above step over
    with pytest.raises(ValueError, match=rf"^{field} = .* is invalid"):
        DesignRequest(
            contact_force=0.5, period=0.005, contact=CONTACT, sensor=SensorModel(0.0, 0.0),
            **{field: value},
        )  # fmt: skip


@pytest.mark.parametrize("contact", [None, [], "soft", [1.0e7]])
def test_a_design_request_names_its_contact(contact):
    from drake_contact.law.force_design import DesignRequest, SensorModel

    with pytest.raises(ValueError, match=r"^contact = .* is invalid: allowed a ContactRange"):
        DesignRequest(contact_force=0.5, period=0.005, contact=contact, sensor=SensorModel(0, 0))


@pytest.mark.parametrize(
    "overrides, message",
    [
        # the controller reads the sensor once a tick: a slower sensor is refused with the period
        (["hardware.force_period=0.016"], r"^hardware.force_period = 0.016 .*<= controller.period"),
        (["hardware.robot_start=[0.5, 0.0]"], r"^hardware.robot_start = .*a list of 3 finite"),
        (["hardware.safety.torque_fraction=1.0"], r"^--set hardware.safety.torque_fraction = "),
    ],
)
def test_the_hardware_block_is_declared(overrides, message):
    from drake_contact.scenario import load_setup

    with pytest.raises(ValueError, match=message):
        load_setup("leave", overrides=overrides)
    # the sensor's period follows the controller's: both set together are taken
    both = ["controller.period=0.01", "hardware.force_period=0.01", "force_design=null"]
    assert load_setup("planar", overrides=both).scenario.hardware.force_period == 0.01
