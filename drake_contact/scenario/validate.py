"""Every check a scenario must pass before anything is simulated: one pass over the derived scenario
(``resolve`` runs it after ``derive_parameters``), each failure a ValueError naming the field."""

import numpy as np
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from drake_contact import checks as _v
from drake_contact import registry
from drake_contact.scenario.build import make_law, make_nominal, surface_is_flat, true_surface
from drake_contact.scenario.paper import PAPER
from drake_contact.scenario.schema import ContactConfig, EndingConfig, Scenario

#: m: how far a task point (contact_point, leave_point, stop_point) may lie from the surface the
#: law believes in. They are where the tool is while in contact, so on that surface; in contact the
#: tool sits within its tip's penetration of it (about ``contact_force`` over the contact's slope when
#: a preload is held), so a point much farther off cannot be reached in contact. 1 mm is also
#: below the default ``modulation.stop_tolerance`` (2 mm), within which a stop point must be
#: reached.
TASK_POINT_TOLERANCE = 1e-3


def validate_scenario(scenario: Scenario) -> None:
    """Every check that can fail, run before any simulation starts (``resolve`` runs them once,
    on the derived scenario)."""
    checked_parts(scenario)


def checked_parts(scenario: Scenario):
    """``validate_scenario``'s checks, in order; returns the parts they built to check them:
    ``(law, true surface, nominal)`` (``resolve`` keeps them in the ``Setup``)."""
    _v.choice("station", scenario.station, registry.station_names())
    _v.choice("modulation.baseline", scenario.modulation.baseline, registry.baseline_names())
    fender = scenario.fender
    panel = None
    if fender is not None:
        panel = validate_fender(scenario)
    law = make_law(scenario)
    true = panel if panel is not None else true_surface(scenario, law.surface)
    d = law.dim
    # A fender's task points are on the panel the tool touches, not on the law's plane.
    on = law.surface if fender is None else true
    for name in ("contact_point", "leave_point", "stop_point"):
        point = getattr(law.task, name)
        if point is not None:
            off = float(on.distance(point))
            if not abs(off) <= TASK_POINT_TOLERANCE:
                _v.fail(
                    name,
                    getattr(scenario, name),
                    f"a point on the surface, within {TASK_POINT_TOLERANCE * 1e3:g} mm "
                    f"(it is {off * 1e3:.4g} mm off; the tool reaches it in contact)",
                )
    station_dim = registry.station(scenario.station).dim
    if d != station_dim:
        _v.fail(
            "surface.normal",
            scenario.surface.normal,
            f"{station_dim} numbers for the {scenario.station} station",
        )
    nominal = make_nominal(scenario)
    if nominal.target.shape[0] != d:
        _v.fail("nominal.target", scenario.nominal.target, f"a vector of {d} numbers")
    _v.vector("initial_position", scenario.initial_position, d)
    if scenario.initial_velocity is not None:
        _v.vector("initial_velocity", scenario.initial_velocity, d)
    if scenario.initial_position_range is not None:
        spread = _v.vector("initial_position_range", scenario.initial_position_range, d)
        if np.any(spread < 0):
            _v.fail("initial_position_range", spread, "half-widths >= 0")
    _v.choice("initial_position_draw", scenario.initial_position_draw, ("box", "feasible"))
    _v.finite_scalar("surface_offset", scenario.surface_offset)
    motion = scenario.surface_motion
    if motion is not None:
        _v.vector("surface_motion.translation", motion.translation, 3)
        _v.finite_scalar("surface_motion.tilt_deg", motion.tilt_deg)
        axis = _v.vector("surface_motion.tilt_axis", motion.tilt_axis, 3)
        if not np.linalg.norm(axis) > 0:
            _v.fail("surface_motion.tilt_axis", motion.tilt_axis, "a non-zero vector")
        _v.positive("surface_motion.frequency", motion.frequency)
        _v.nonnegative("surface_motion.start", motion.start)
        if not surface_is_flat(scenario.surface):
            _v.fail("surface_motion", "set", "none for a curved surface (planes only)")
    sensing = scenario.sensing
    _v.nonnegative("sensing.delay", sensing.delay)
    _v.nonnegative("sensing.position_noise", sensing.position_noise)
    _v.nonnegative("sensing.angle_noise_deg", sensing.angle_noise_deg)
    _v.nonnegative("sensing.force_noise", sensing.force_noise)
    if sensing.force_delay is not None:
        _v.nonnegative("sensing.force_delay", sensing.force_delay)
    m = scenario.modulation
    noise = sensing.force_noise
    if m.force_filter_bandwidth is not None:
        from drake_contact.law.force_filter import ForceFilter

        noise *= ForceFilter(m.force_filter_bandwidth, scenario.controller.period).noise_gain
    if m.contact_detection != "position" and m.contact_detection_force < 5.0 * noise:
        # Below 5 sigma the sensor's noise alone latches a contact in the air (p ~ 3e-7 a tick).
        _v.fail(
            "modulation.contact_detection_force",
            m.contact_detection_force,
            f">= 5 sigma of the (filtered) sensed force = {5.0 * noise} N with contact_detection = "
            f"{m.contact_detection!r}",
        )
    if scenario.push is not None:
        _v.vector("push.force", scenario.push.force, 3)
        _v.nonnegative("push.start", scenario.push.start)
        _v.nonnegative("push.duration", scenario.push.duration)
    if scenario.surface_offset_range is not None:
        lo, hi = _v.vector("surface_offset_range", scenario.surface_offset_range, 2)
        if not lo <= hi:
            _v.fail(
                "surface_offset_range", scenario.surface_offset_range, "[low, high], low <= high"
            )
    start = np.array(scenario.initial_position, float)
    height = float(law.surface.distance(start))
    if not height > 0.0:
        _v.fail("initial_position", scenario.initial_position, "a point above the surface")
    if not float(true.distance(start)) > 0.0:
        if fender is None and scenario.surface_offset != 0.0:
            _v.fail(
                "surface_offset",
                scenario.surface_offset,
                f"< {height:.4g} m, the start's height above the believed surface (the true "
                "surface must lie below the start)",
            )
        _v.fail("initial_position", scenario.initial_position, "a point above the surface")
    if scenario.surface_offset_range is not None and fender is None:
        if not scenario.surface_offset_range[1] < height:
            _v.fail(
                "surface_offset_range",
                scenario.surface_offset_range,
                f"[low, high] with high < {height:.4g} m, the start's height above the believed "
                "surface",
            )
    _v.positive("duration", scenario.duration)
    validate_ending(scenario.ending)
    if scenario.paper is not None:
        _v.choice("paper", scenario.paper, tuple(PAPER))
    if scenario.seed < 0:
        _v.fail("seed", scenario.seed, ">= 0")
    validate_plant(scenario.plant, contact=scenario.contact, gravity=scenario.gravity)
    validate_simulator(scenario.simulator)
    p = scenario.plant
    geometry = scenario.surface.collision_geometry
    _v.choice("surface.collision_geometry", geometry, ("box", "halfspace"))
    if geometry == "halfspace" and not surface_is_flat(scenario.surface):
        _v.fail("surface.collision_geometry", geometry, "'box' for a curved surface")
    k = scenario.controller
    period = _v.positive("controller.period", k.period)
    ratio = period / p.time_step
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        _v.fail(
            "controller.period", k.period, f"a whole multiple of plant.time_step = {p.time_step}"
        )
    _v.positive("controller.servo_bandwidth", k.servo_bandwidth)
    ticks = sensing.force_delay / period
    if abs(ticks - round(ticks)) > 1e-9:
        _v.fail(
            "sensing.force_delay",
            sensing.force_delay,
            f"a whole multiple of controller.period = {period}",
        )
    validate_hardware(scenario)
    return law, true, nominal


def validate_ending(ending: EndingConfig) -> None:
    if isinstance(ending.check_ticks, bool) or not isinstance(ending.check_ticks, int):
        _v.fail("ending.check_ticks", ending.check_ticks, "a whole number of ticks >= 1")
    if ending.check_ticks < 1:
        _v.fail("ending.check_ticks", ending.check_ticks, "a whole number of ticks >= 1")
    _v.positive("ending.clearance", ending.clearance)
    _v.positive("ending.rest_speed", ending.rest_speed)
    _v.positive("ending.rest_time", ending.rest_time)


def validate_fender(scenario: Scenario):
    """A fender's checks: its block's values, markers on the panel, and what it cannot combine
    with (the law's surface is the markers' plane; the panel does not move). Returns the panel
    (``true_surface``). The markers themselves (three, not collinear, their noise) were checked
    when their plane was derived (``derive.apply_fender_plane``)."""
    f = scenario.fender
    if not registry.station(scenario.station).supports_fender:
        fenders = [n for n in registry.station_names() if registry.station(n).supports_fender]
        _v.fail("fender", "set", "none unless station is " + " or ".join(map(repr, fenders)))
    panel = true_surface(scenario)
    markers = np.asarray(f.markers, float)
    for i, marker in enumerate(markers):
        off = float(panel.distance(marker))
        if not abs(off) <= TASK_POINT_TOLERANCE:
            _v.fail(
                f"fender.markers[{i}]",
                f.markers[i],
                f"a point on the fender, within {TASK_POINT_TOLERANCE * 1e3:g} mm "
                f"(it is {off * 1e3:.4g} mm off)",
            )
    for name, value, allowed in (
        ("surface_offset", scenario.surface_offset, 0.0),
        ("surface_offset_range", scenario.surface_offset_range, None),
        ("surface_motion", scenario.surface_motion, None),
    ):
        if value != allowed:
            _v.fail(name, value, f"{allowed!r} with a fender (the panel is fixed)")
    if scenario.surface.collision_geometry != "box":
        _v.fail(
            "surface.collision_geometry",
            scenario.surface.collision_geometry,
            "'box' with a fender (its model's mesh)",
        )
    return panel


#: ``MultibodyPlantConfig.discrete_contact_approximation``s the stations support (TAMSI has no
#: hydroelastic margin; "" would be TAMSI).
DISCRETE_CONTACT_APPROXIMATIONS = ("sap", "lagged", "similar")
#: ``MultibodyPlantConfig.contact_model``s: the tool tip is compliant hydroelastic.
CONTACT_MODELS = ("hydroelastic_with_fallback", "hydroelastic", "point")


def validate_plant(
    plant: MultibodyPlantConfig,
    *,
    contact: ContactConfig | None = None,
    gravity=(0.0, 0.0, -9.81),
) -> None:
    """The plant's, contact's and gravity's checks (also used by runs that have no scenario)."""
    _v.positive("plant.time_step", plant.time_step)
    _v.choice(
        "plant.discrete_contact_approximation",
        plant.discrete_contact_approximation,
        DISCRETE_CONTACT_APPROXIMATIONS,
    )
    _v.choice("plant.contact_model", plant.contact_model, CONTACT_MODELS)
    if not isinstance(plant.use_sampled_output_ports, bool):
        _v.fail("plant.use_sampled_output_ports", plant.use_sampled_output_ports, "true or false")
    _v.vector("gravity", gravity, 3)
    if contact is not None:
        validate_contact(contact)


def validate_contact(contact: ContactConfig) -> None:
    """The values of a contact block whose preset is applied (``derive.resolve_contact``)."""
    c = contact
    _v.positive("contact.hydroelastic_modulus", c.hydroelastic_modulus)
    _v.nonnegative("contact.hunt_crossley_dissipation", c.hunt_crossley_dissipation)
    _v.nonnegative("contact.relaxation_time", c.relaxation_time)
    _v.nonnegative("contact.friction", c.friction)
    _v.nonnegative("contact.margin", c.margin)
    _v.positive("contact.resolution_hint", c.resolution_hint)


def validate_simulator(config: SimulatorConfig) -> None:
    """The run starts at t = 0 (its logs and ``duration`` count from there)."""
    if config.start_time != 0.0:
        _v.fail("simulator.start_time", config.start_time, "0 (a run starts at t = 0 s)")
    _v.nonnegative("simulator.target_realtime_rate", config.target_realtime_rate)


def validate_hardware(scenario: Scenario) -> None:
    """The hardware path's blocks (``lcm_buses``, ``model_drivers``, ``hardware``), each failure
    naming its field: checked with the rest of the scenario, before anything runs."""
    from drake_contact.scenario.schema import StationServoDriver

    hw = scenario.hardware
    _v.choice("hardware.force", hw.force, ("channel", "torque_external"))
    _v.positive("hardware.force_period", hw.force_period)
    _v.positive("hardware.realtime_rate", hw.realtime_rate)
    if hw.contact_force_floor is not None:
        _v.nonnegative("hardware.contact_force_floor", hw.contact_force_floor)
    if hw.robot_start is not None:
        _v.vector("hardware.robot_start", hw.robot_start, len(scenario.initial_position))
    s = hw.safety
    _v.positive("hardware.safety.start_guard", s.start_guard)
    _v.positive("hardware.safety.start_tolerance", s.start_tolerance)
    _v.positive("hardware.safety.start_angle_tolerance_deg", s.start_angle_tolerance_deg)
    _v.positive("hardware.safety.approach_speed", s.approach_speed)
    if not 0.0 < s.joint_velocity_fraction <= 1.0:
        _v.fail("hardware.safety.joint_velocity_fraction", s.joint_velocity_fraction, "(0, 1]")
    _v.positive("hardware.safety.ext_torque_limit", s.ext_torque_limit)
    if not 0.0 < s.torque_fraction < 1.0:
        _v.fail("hardware.safety.torque_fraction", s.torque_fraction, "(0, 1)")
    if not (isinstance(s.status_timeout_periods, int) and s.status_timeout_periods > 0):
        _v.fail(
            "hardware.safety.status_timeout_periods", s.status_timeout_periods, "an integer > 0"
        )
    if not scenario.lcm_buses:
        _v.fail("lcm_buses", scenario.lcm_buses, "at least one bus")
    period = scenario.controller.period
    for name, driver in scenario.model_drivers.items():
        where = f"model_drivers.{name}"
        _v.choice(f"{where}.lcm_bus", driver.lcm_bus, tuple(scenario.lcm_buses))
        if abs(driver.lcm_status_period - period) > 1e-12:
            _v.fail(
                f"{where}.lcm_status_period", driver.lcm_status_period,
                f"controller.period = {period:g} s (the controller steps once per status)",
            )  # fmt: skip
        if isinstance(driver, StationServoDriver):
            _v.positive(f"{where}.ext_joint_filter_tau", driver.ext_joint_filter_tau)
            if driver.servo_bandwidth is not None:
                _v.positive(f"{where}.servo_bandwidth", driver.servo_bandwidth)
        elif driver.control_mode != "position_and_torque":
            _v.fail(
                f"{where}.control_mode", driver.control_mode,
                "position_and_torque (the contact feed-forward is a joint torque)",
            )  # fmt: skip
