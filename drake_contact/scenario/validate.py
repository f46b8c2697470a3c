"""Every check a scenario must pass before anything is simulated, each failure a ValueError naming
the field the user wrote. Two passes: ``check_declared``, before any derivation, checks every field
of every block against its declaration (``drake_contact.declared``: type, range, allowed
combinations; Drake's own plant and simulator fields included, before Drake sees them), and
``checked_parts``, on the derived scenario, what needs the parts built (task points on the
surface, a start above it, a fender's markers on its panel)."""

import typing

import numpy as np
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from drake_contact import checks as _v
from drake_contact import registry
from drake_contact.declared import block_type, check_block, fields_of, kind_of
from drake_contact.scenario.build import make_law, make_nominal, surface_is_flat, true_surface
from drake_contact.scenario.schema import (
    ContactConfig,
    EndingConfig,
    Scenario,
)

#: m: how far a task point (contact_point, leave_point, stop_point) may lie from the surface the
#: law believes in. They are where the tool is while in contact, so on that surface; in contact the
#: tool sits within its tip's penetration of it (about ``contact_force`` over the contact's slope when
#: a preload is held), so a point much farther off cannot be reached in contact. 1 mm is also
#: below the default ``modulation.stop_tolerance`` (2 mm), within which a stop point must be
#: reached.
TASK_POINT_TOLERANCE = 1e-3


def _blocks(scenario_cls=Scenario):
    """``(dotted key, block class)`` of every block of the schema, from the top."""
    out, pending = [], [("", scenario_cls)]
    while pending:
        key, cls = pending.pop(0)
        out.append((key, cls))
        for f in fields_of(cls):
            if kind_of(f.type) == "block":
                block = typing.get_args(f.type) or (f.type,)
                pending.append((f"{key}{f.name}.", next(b for b in block if b is not type(None))))
    return out


def derived_fields(scenario) -> dict[str, frozenset[str]]:
    """``{block key: the fields of that block derived at load}`` from the fields set in
    ``scenario`` (a ``Scenario`` or its mapping): each declared ``derives`` of a field that is not
    null, a name of the field's own block or a dotted one from the top (``force_design``
    derives ``modulation.force_gain``, ...)."""
    out: dict[str, set[str]] = {}
    raw = isinstance(scenario, dict)
    for key, cls in _blocks():
        block = _block_at(scenario, key, raw)
        if block is None or (raw and not isinstance(block, dict)):
            continue
        for f in fields_of(cls):
            if not f.declaration.derives:
                continue
            value = block.get(f.name) if raw else getattr(block, f.name)
            if value is None:
                continue
            for name in f.declaration.derives:
                where, _, field = (name if "." in name else key + name).rpartition(".")
                out.setdefault(where + "." if where else "", set()).add(field)
    return {k: frozenset(v) for k, v in out.items()}


def _block_at(scenario, key: str, raw: bool):
    block = scenario
    for part in key.rstrip(".").split(".") if key else ():
        if raw and not isinstance(block, dict):
            return None  # a block written as something else: check_declared names it
        block = block.get(part) if raw else getattr(block, part)
        if block is None:
            return None
    return block


def check_declared(scenario) -> None:
    """Every declared field of ``scenario`` (a ``Scenario``, or the mapping of its fields a YAML
    file gave) and of its blocks, then their rules: before any derivation, so a message names the
    field as the user wrote it. A mapping's values are checked (not its rules: the typed scenario
    is checked again, whole). Rules that read a field the scenario derives (Proposition 1's rho
    and omega from normal_limits, the force row from force_design) are checked after the
    derivation, by the law's own parameters."""
    raw = isinstance(scenario, dict)
    derived = derived_fields(scenario)
    for key, cls in _blocks():
        block = _block_at(scenario, key, raw)
        if block is None or (raw and not isinstance(block, dict)):
            continue
        check_block(cls, block, key, root=scenario, derived=derived.get(key, frozenset()),
                    rules=not raw)  # fmt: skip
        for f in fields_of(cls):  # a list of blocks (force_design.contacts): each is checked
            items = block.get(f.name) if raw else getattr(block, f.name)
            if kind_of(f.type) == "blocks" and items is not None:
                for i, item in enumerate(items):
                    check_block(block_type(f.type), item, f"{key}{f.name}[{i}].", root=scenario,
                                rules=not raw)  # fmt: skip


def validate_scenario(scenario: Scenario) -> None:
    """Every check that can fail, run before any simulation starts (``resolve`` runs them:
    ``check_declared`` before the derivation, ``checked_parts`` after it)."""
    from drake_contact.scenario.setup import derived  # setup imports this module

    check_declared(scenario)
    checked_parts(derived(scenario))


def checked_parts(scenario: Scenario):
    """The checks of a derived scenario that need its parts built (``check_declared`` has checked
    every field before the derivation); returns the parts they built: ``(law, true surface,
    nominal)`` (``resolve`` keeps them in the ``Setup``)."""
    check_declared(scenario)  # the derived values too (a derivation cannot leave a range)
    fender = scenario.fender
    panel = None
    if fender is not None:
        panel = validate_fender(scenario)
    law = make_law(scenario)
    true = panel if panel is not None else true_surface(scenario, law.surface)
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
    nominal = make_nominal(scenario)
    motion = scenario.surface_motion
    if motion is not None and not surface_is_flat(scenario.surface):
        _v.fail("surface_motion", "set", "none for a curved surface (planes only)")
    sensing = scenario.sensing
    m = scenario.modulation
    gain = 1.0
    if m.force_filter_bandwidth is not None:
        from drake_contact.law.force_filter import ForceFilter

        gain = ForceFilter(m.force_filter_bandwidth, scenario.controller.period).noise_gain
    noise = sensing.force_noise * gain
    if m.contact_detection != "position" and m.contact_detection_force < 5.0 * noise:
        # Below 5 sigma the sensor's noise alone latches a contact in the air (p ~ 3e-7 a tick).
        if scenario.force_design is not None:  # the level is the design's: the noise is written
            _v.fail(
                "sensing.force_noise",
                sensing.force_noise,
                f"<= {m.contact_detection_force / (5.0 * gain):.4g} N: 5 sigma of the (filtered) "
                f"sensed force below contact_detection_force = {m.contact_detection_force:.4g} N, "
                "the level force_design derived (for its force_noise)",
            )
        _v.fail(
            "modulation.contact_detection_force",
            m.contact_detection_force,
            f">= 5 sigma of the (filtered) sensed force = {5.0 * noise} N with contact_detection = "
            f"{m.contact_detection!r}",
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
    validate_hardware(scenario)
    return law, true, nominal


def validate_ending(ending: EndingConfig) -> None:
    check_block(EndingConfig, ending, "ending.")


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


def validate_plant(
    plant: MultibodyPlantConfig,
    *,
    contact: ContactConfig | None = None,
    gravity=(0.0, 0.0, -9.81),
) -> None:
    """The plant's, contact's and gravity's declared checks (also for runs without a scenario)."""
    check_block(MultibodyPlantConfig, plant, "plant.")
    check_block(Scenario, {"gravity": list(gravity)}, "", rules=False)
    if contact is not None:
        validate_contact(contact)


def validate_contact(contact: ContactConfig) -> None:
    """The values of a contact block (``ContactConfig``'s declarations)."""
    check_block(ContactConfig, contact, "contact.")


def validate_simulator(config: SimulatorConfig) -> None:
    """Drake's simulator config against its declarations (``SIMULATOR_DECLARATIONS``)."""
    check_block(SimulatorConfig, config, "simulator.")


def validate_hardware(scenario: Scenario) -> None:
    """The hardware path's driver blocks (``lcm_buses``, ``model_drivers``: Drake's, checked
    here), each failure naming its field: checked with the rest of the scenario, before anything
    runs. The ``hardware`` block's fields are declared (``schema.HardwareConfig``)."""
    from drake_contact.scenario.schema import StationServoDriver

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
