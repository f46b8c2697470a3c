"""Derived fields, filled once before validation (``resolve``): the contact preset's values, the
fender's plane through its measured markers, the tilt, Proposition 1's rho and omega from the arm's
normal limits, the paper's nominal DS fitted to the arm, the force row sized on the tool."""

import dataclasses
import math

import numpy as np

from drake_contact import checks as _v
from drake_contact.law import ModulationParams, proposition1
from drake_contact.law.nominal import fitted_time_scale, paper_gains
from drake_contact.scenario.build import make_surface, surface_is_flat, surface_normal_at
from drake_contact.scenario.fender import plane_through_points
from drake_contact.scenario.schema import (
    CONTACT_PRESETS,
    FORCE_DESIGN_FIELDS,
    ContactConfig,
    ModulationConfig,
    Scenario,
)


def resolve_contact(contact: ContactConfig, where: str = "contact") -> ContactConfig:
    """The contact block with its preset's values in the fields it left ``None``.

    Raises ValueError naming a field whose value differs from its named preset's (an explicit
    value beside a preset is an error, never silently replaced: see ``ContactConfig``)."""
    _v.choice(f"{where}.preset", contact.preset, (*CONTACT_PRESETS, "custom"))
    values = dict(vars(contact))
    preset = CONTACT_PRESETS.get(contact.preset, {})
    for key in ("hunt_crossley_dissipation", "relaxation_time"):
        given = values[key]
        if key not in preset:  # custom: a field left out is 0 (no dissipation)
            values[key] = 0.0 if given is None else given
            continue
        if given is None:
            values[key] = preset[key]
        elif given != preset[key]:
            _v.fail(
                f"{where}.{key}",
                given,
                f"{preset[key]!r}, the value of {where}.preset = {contact.preset!r} "
                f"(set {where}.preset=custom to choose it)",
            )
    return ContactConfig(**values)


def tilt_rotation(d: int, angle_deg: float) -> np.ndarray:
    a = np.radians(angle_deg)
    c, s = np.cos(a), np.sin(a)
    if d == 2:
        return np.array([[c, -s], [s, c]])
    # About the world x axis: +angle turns +z toward -y. The iiwa tasks slide along +y, so the
    # slide runs up (+) or down (-) the slope; a tilt about y puts the start or x^c out of reach.
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def apply_tilt(scenario: Scenario) -> Scenario:
    """The scenario rotated by ``tilt_deg`` about its surface point (see ``Scenario.tilt_deg``)."""
    angle = _v.finite_scalar("tilt_deg", scenario.tilt_deg)
    if angle == 0.0:
        return scenario
    if not surface_is_flat(scenario.surface):
        _v.fail("tilt_deg", angle, "0 for a curved surface (rotate its axis instead)")
    d = len(scenario.surface.normal)
    R = tilt_rotation(d, angle)
    pivot = np.asarray(scenario.surface.point, float)

    def point(x):
        return None if x is None else (pivot + R @ (np.asarray(x, float) - pivot)).tolist()

    def vector(x):
        return None if x is None else (R @ np.asarray(x, float)).tolist()

    def matrix(m):
        return None if m is None else (R @ np.asarray(m, float) @ R.T).tolist()

    n = scenario.nominal
    m = scenario.modulation
    return dataclasses.replace(
        scenario,
        surface=dataclasses.replace(
            scenario.surface, normal=vector(scenario.surface.normal), point=list(pivot)
        ),
        nominal=dataclasses.replace(n, D=matrix(n.D), K=matrix(n.K), target=point(n.target)),
        modulation=dataclasses.replace(m, Sigma=matrix(m.Sigma)),
        initial_position=point(scenario.initial_position),
        initial_velocity=vector(scenario.initial_velocity),
        contact_point=point(scenario.contact_point),
        leave_point=point(scenario.leave_point),
        stop_point=point(scenario.stop_point),
        tilt_deg=0.0,
        description=f"{scenario.description} [tilted by {angle:g} deg]".strip(),
    )


def derive_parameters(scenario: Scenario, press_curve=None, position_servo=None) -> Scenario:
    """Applies ``tilt_deg`` and the contact preset (``resolve_contact``), then fills rho and omega
    from Proposition 1 when ``modulation.normal_limits`` is set (ERRATA 1), Eq 16's cap from them
    with ``eta_bar``, the sensor's default delay, and the force row designed for the
    ``force_design`` block's contacts and sensor.

    ``press_curve(contact) -> law.PressCurve`` is what the derivation needs from the scenario's
    station (``registry.StationEntry.press_curve``): the edge that resolves the scenario hands it
    over (``scenario.setup.derived``); None for a station without one. ``position_servo``
    likewise (``registry.StationEntry.position_servo``): the robot's servo the row is designed
    on when the scenario closes on its commands (``force_design_request``)."""
    scenario = apply_tilt(apply_fender_plane(scenario))
    scenario = dataclasses.replace(scenario, contact=resolve_contact(scenario.contact))
    m = scenario.modulation
    if m.normal_limits is not None:
        limits = _v.vector("modulation.normal_limits", m.normal_limits, 2)
        if not np.all(limits > 0.0):
            _v.fail("modulation.normal_limits", m.normal_limits, "[vn_max, an_max], both > 0")
        rho, omega = proposition1(*limits)
        _refuse_written(
            m, {"rho": rho, "omega": omega}, "modulation.normal_limits", m.normal_limits
        )
        m = dataclasses.replace(m, rho=rho, omega=omega)
        scenario = dataclasses.replace(scenario, modulation=m)
    scenario = derive_paper_nominal(derive_sensing(scenario))
    return derive_force_row(derive_entry_limit(scenario), press_curve, position_servo)


def derive_entry_limit(scenario: Scenario) -> Scenario:
    """With ``eta_bar`` and ``normal_limits``: Eq 16's omega is capped by the arm's an_max."""
    m = scenario.modulation
    if m.eta_bar is None or m.normal_limits is None:
        return scenario
    m = dataclasses.replace(m, entry_acceleration_limit=float(m.normal_limits[1]))
    return dataclasses.replace(scenario, modulation=m)


def derive_sensing(scenario: Scenario) -> Scenario:
    """The force sensor's delay: ``sensing.force_delay`` None is one controller period."""
    if scenario.sensing.force_delay is not None:
        return scenario
    period = _v.positive("controller.period", scenario.controller.period)
    sensing = dataclasses.replace(scenario.sensing, force_delay=period)
    return dataclasses.replace(scenario, sensing=sensing)


#: How many press curves a modulus range is sampled with (geometrically, its ends included).
DESIGN_MODULI = 3


def force_design_request(scenario: Scenario, press_curve, position_servo=None):
    """The ``law.force_design.DesignRequest`` of the scenario's ``force_design`` block (without
    one: of its own contact and sensor): its contacts (``_contact_range``, the station's tool
    pressed by ``press_curve(contact)``), the sensor's noise and delay, the approach's delta and
    latch, and the arm: the robot's own position servo at the contact point
    (``position_servo(scenario, point, normal)``) when the scenario closes on its commands on
    one, else an acceleration source."""
    from drake_contact.law.force_design import DesignRequest, SensorModel
    from drake_contact.scenario.schema import ForceDesignConfig, ForceDesignContact

    design = scenario.force_design or ForceDesignConfig()
    where = "force_design" if scenario.force_design is not None else "modulation.contact_force"
    m, contact = scenario.modulation, scenario.contact
    F_d = _v.positive("modulation.contact_force", m.contact_force)
    if press_curve is None:
        _v.fail(where, "set", f"none on station {scenario.station!r} (no press curve)")
    from drake_contact.scenario.validate import validate_contact

    validate_contact(scenario.contact)  # what the press test is built from, checked first
    boxes = design.contacts if design.contacts else [ForceDesignContact()]
    ranges = tuple(_contact_range(box, i, contact, press_curve) for i, box in enumerate(boxes))
    # Each value is named where it was written: the design's own field, or the sensor's.
    noise, noise_name = design.force_noise, "force_design.force_noise"
    if noise is None:
        noise, noise_name = scenario.sensing.force_noise, "sensing.force_noise"
    delay, delay_name = design.force_delay, "force_design.force_delay"
    if delay is None:
        delay, delay_name = scenario.sensing.force_delay, "sensing.force_delay"
    latch = "force" if m.contact_detection == "force" else "position"
    arm = None
    if position_servo is not None and scenario.contact_point is not None:
        point = np.asarray(scenario.contact_point, float)
        # As written: the servo scales the normal itself.
        normal = surface_normal_at(scenario.surface, point, unit=False)
        arm = position_servo(scenario, point, normal)
    return DesignRequest(
        arm=arm,
        contact_force=F_d,
        period=_v.positive("controller.period", scenario.controller.period),
        contact=ranges,
        sensor=SensorModel(noise, delay, noise_name, delay_name),
        delta=m.delta,
        latch=latch,
        peak_ratio=_v.positive("force_design.peak_ratio", design.peak_ratio),
        stiffness_margin=_v.positive("force_design.stiffness_margin", design.stiffness_margin),
        delay_margin_ticks=int(
            _v.nonnegative("force_design.delay_margin_ticks", design.delay_margin_ticks)
        ),
    )


def _contact_range(box, i: int, contact, press_curve):
    """The ``law.force_design.ContactRange`` of ``force_design.contacts[i]``: the station's tool
    pressed at moduli across the box (its fields left None: the scenario's own contact)."""
    from drake_contact.law.force_design import ContactRange

    where = f"force_design.contacts[{i}]"

    def span(name, own):
        value = getattr(box, name)
        lo, hi = _v.vector(f"{where}.{name}", [own, own] if value is None else value, 2)
        if not 0.0 <= lo <= hi:
            _v.fail(f"{where}.{name}", value, "[low, high], 0 <= low <= high")
        return lo, hi

    lo, hi = span("modulus", contact.hydroelastic_modulus)
    if not lo > 0.0:
        _v.fail(f"{where}.modulus", box.modulus, "[low, high] Pa, 0 < low <= high")
    moduli = np.geomspace(lo, hi, DESIGN_MODULI) if hi > lo else [lo]
    curves = tuple(
        press_curve(dataclasses.replace(contact, hydroelastic_modulus=float(E))) for E in moduli
    )
    return ContactRange(
        curves,
        span("dissipation", contact.hunt_crossley_dissipation),
        span("relaxation_time", contact.relaxation_time),
    )


def check_hand_force_row(scenario: Scenario, press_curve, position_servo=None) -> None:
    """Without a ``force_design``, a force row's gains as written must hold the scenario's own
    contact and sensor (``law.force_design.check_force_row``) and approach no faster than delta
    when unloaded; else ValueError naming ``modulation.force_gain``."""
    from drake_contact.law.force_design import check_force_row

    m = scenario.modulation
    if scenario.force_design is not None or m.contact_force <= 0.0 or not m.enabled:
        return
    req = force_design_request(scenario, press_curve, position_servo)
    params = ModulationParams(
        contact_force=m.contact_force, force_gain=m.force_gain, force_damping=m.force_damping,
        force_rate_time=m.force_rate_time, force_filter_bandwidth=m.force_filter_bandwidth,
        force_integral_gain=m.force_integral_gain, force_washout_time=m.force_washout_time,
    )  # fmt: skip
    check = check_force_row(params, req.period, req.contact, req.sensor, arm=req.arm)
    if not check.stable:
        _v.fail(
            "modulation.force_gain",
            m.force_gain,
            "a force row stable on the scenario's own contact and sensor (its loop's largest "
            f"eigenvalue modulus is {check.spectral_radius:.4g} a tick; a force_design block "
            "derives one that is)",
        )
    unloaded = m.force_gain * m.contact_force / m.force_damping if m.force_damping > 0 else np.inf
    if unloaded > abs(m.delta):
        _v.fail(
            "modulation.force_gain",
            m.force_gain,
            f"<= {abs(m.delta) * m.force_damping / m.contact_force:.4g}: unloaded in contact the "
            f"row approaches at force_gain contact_force / force_damping = {unloaded:.4g} m/s, "
            f"faster than |delta| = {abs(m.delta):g}",
        )


def underived_force_row(scenario: Scenario) -> Scenario:
    """``scenario`` with what its ``force_design`` derived back at the defaults: a resolved
    scenario whose contact, sensor or preload a study changes, derived again from them."""
    if scenario.force_design is None:
        return scenario
    defaults = ModulationConfig()
    reset = {name: getattr(defaults, name) for name in FORCE_DESIGN_FIELDS}
    return dataclasses.replace(
        scenario, modulation=dataclasses.replace(scenario.modulation, **reset)
    )


def derive_force_row(scenario: Scenario, press_curve=None, position_servo=None) -> Scenario:
    """With a ``force_design`` block: the force row designed for its contacts and sensor
    (``law.force_design.design_force_row``): gains, filter, detection level, lift speed and
    departure lead, written into ``modulation`` (a different value written there is refused)."""
    from drake_contact.law.force_design import design_force_row

    if scenario.force_design is None:
        check_hand_force_row(scenario, press_curve, position_servo)
        return scenario
    design = design_force_row(force_design_request(scenario, press_curve, position_servo))
    m = scenario.modulation
    derived = {name: getattr(design, name) for name in FORCE_DESIGN_FIELDS}
    _refuse_written(m, derived, "force_design", "set")
    return dataclasses.replace(scenario, modulation=dataclasses.replace(m, **derived))


def _refuse_written(m, derived: dict, source: str, value) -> None:
    """A field that ``source`` derives may hold its default or the derived value itself (a dumped
    scenario carries it); anything else written there is refused, never silently replaced."""
    defaults = ModulationConfig()
    for name, derived_value in derived.items():
        given = getattr(m, name)
        if given == getattr(defaults, name) or given == derived_value:
            continue
        if None in (given, derived_value) or not math.isclose(given, derived_value, rel_tol=1e-9):
            _v.fail(
                f"modulation.{name}",
                given,
                f"{derived_value!r}, what {source} derives (set {source}=null to choose it)",
            )


#: The marker noise's own stream of the scenario's seed (the sensor noise has another).
MARKER_NOISE_STREAM = 2


def measured_markers(scenario: Scenario) -> np.ndarray:
    """The fender's markers as the motion capture measures them: ``fender.markers`` plus Gaussian
    noise of ``fender.marker_noise`` per coordinate, from ``seed`` (its ``MARKER_NOISE_STREAM``)."""
    f = scenario.fender
    markers = np.asarray(f.markers, float)
    if markers.shape != (3, 3) or not np.all(np.isfinite(markers)):
        _v.fail("fender.markers", f.markers, "3 points of 3 finite numbers each (m)")
    noise = _v.nonnegative("fender.marker_noise", f.marker_noise)
    if scenario.seed < 0:
        _v.fail("seed", scenario.seed, ">= 0")
    sequence = np.random.SeedSequence(entropy=int(scenario.seed), spawn_key=(MARKER_NOISE_STREAM,))
    return markers + noise * np.random.default_rng(sequence).standard_normal((3, 3))


def apply_fender_plane(scenario: Scenario) -> Scenario:
    """With a ``fender``: ``surface`` becomes the plane through its measured markers (the same
    for the same markers, noise and seed, so re-deriving a dumped scenario changes nothing)."""
    if scenario.fender is None:
        return scenario
    if scenario.tilt_deg != 0.0:
        _v.fail("tilt_deg", scenario.tilt_deg, "0 with a fender (the panel is fixed)")

    normal, point = plane_through_points(measured_markers(scenario))
    surface = dataclasses.replace(
        scenario.surface, shape="plane", normal=normal.tolist(), point=point.tolist()
    )
    return dataclasses.replace(scenario, surface=surface)


def derive_paper_nominal(scenario: Scenario) -> Scenario:
    """``nominal.form: paper``: D and K of Section IV's DS scaled to this arm (``NominalConfig``)."""
    n = scenario.nominal
    _v.choice("nominal.form", n.form, ("matrices", "paper"))
    if n.form != "paper":
        return scenario
    start = np.asarray(scenario.initial_position, float)
    target = _v.vector("nominal.target", n.target)
    if start.shape != (3,) or target.shape != (3,):
        _v.fail("nominal.form", n.form, "'matrices' for a 2-D scenario (the paper's DS is 3-D)")
    surface = make_surface(scenario.surface)
    _, Q = surface.local_frame(start[None, :])
    D, K = paper_gains(Q[0, :, 0], start, target)
    rho = scenario.modulation.rho

    def above(x):
        return float(surface.distance(x)) > rho

    c = fitted_time_scale(
        D, K, start, target, _required(n.peak_speed, "nominal.peak_speed"),
        _required(n.peak_acceleration, "nominal.peak_acceleration"), above,
    )  # fmt: skip
    derived = dataclasses.replace(n, D=(c * D).tolist(), K=(c * c * K).tolist())
    return dataclasses.replace(scenario, nominal=derived)


def _required(value, name):
    if value is None:
        _v.fail(name, value, "a positive number with nominal.form = 'paper'")
    return value
