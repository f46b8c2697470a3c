"""Typed scenarios: loaded and dumped with ``pydrake.common.yaml``, overridable by dotted keys.

A scenario is everything one run needs: the law's parameters, the surface, the nominal DS, the task
points, the plant (Drake's ``MultibodyPlantConfig``), gravity and contact model, the simulator (Drake's
``SimulatorConfig``), the controller and the duration. Named scenarios ship as YAML in
``drake_contact/scenarios/``; ``load_scenario("planar", overrides=["modulation.omega=5"])`` returns a
resolved, validated ``Scenario``.

``resolve(scenario) -> Setup`` is the one step between a scenario and a run: the derived fields
filled (``derive_parameters``), every check run once (``validate_scenario``), and what the builders
use made once: the law, the nominal DS, the law's and the true surface, the station's registry entry.
"""

import copy
import dataclasses
import typing
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump, yaml_dump_typed, yaml_load, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from drake_contact import checks as _v
from drake_contact import registry
from drake_contact.law import (
    ContactTransitionLaw,
    ModulationParams,
    Task,
    proposition1,
    proposition4,
)
from drake_contact.law.nominal import LinearSecondOrderDS


@dataclass
class ModulationConfig:
    """The law's parameters (``drake_contact.law.ModulationParams``) and the M = I switch."""

    enabled: bool = True  # False: run the baseline instead of the law
    baseline: str = "identity"  # when enabled is false: a registered baseline (registry.py)
    rho: float = 0.1  # m
    sigma: float = 0.01  # m
    omega: float = 10.0  # 1/s
    v: float = 0.01  # m/s
    delta: float = -0.02  # m/s
    elastic: bool = False
    tangential: str = "attractor"  # or "normal_only" (Eq 7)
    departure: str = "latch"  # or "bump" (Eq 10 alone)
    Sigma: list[list[float]] | None = None  # Eq 10, d x d; None = identity
    contact_tolerance: float = 0.0  # m
    contact_depth: float = 0.0  # m, penetration held once in contact
    #: m and m/s: when both are set, v and omega are derived from Proposition 4 / Eq 16 with the
    #: entry state (xn0 = rho, vn0 = entry_velocity) and the uncertainty bound eta_bar.
    eta_bar: float | None = None
    entry_velocity: float | None = None
    #: [vn_max (m/s), an_max (m/s^2)]: the arm's normal velocity and acceleration limits over the
    #: task (``drake-contact reach``, ``arm_limits.ArmNormalLimits``). When set, rho and omega are
    #: derived from them by Proposition 1 (ERRATA item 1) at load, and the dump shows both.
    normal_limits: list[float] | None = None
    stop_tolerance: float = 2e-3  # m
    stop_speed: float = 5e-3  # m/s
    #: Beyond the paper (``drake_contact.law``'s docstring): m, >= 0, the approach's band acts on the height
    #: above a plane this far below the surface, so the touch is near delta in bounded time.
    approach_depth: float = 0.0
    #: N, >= 0: the normal force held in contact from the measured force (0: the paper's law).
    contact_force: float = 0.0
    force_gain: float = 9e-3  # m/s^2 per N, > 0: the force row's admittance gain
    force_damping: float = 30.0  # 1/s, > 0: the force row's damping (see ModulationParams)
    departure_lead: float = 0.0  # s, >= 0: depart when x + lead xdot reaches x^l (0: the paper)
    #: Beyond the paper: "position" (the paper: CONTACT when xn <= contact_tolerance), "force"
    #: (when the sensed normal force reaches contact_detection_force, N) or "either".
    contact_detection: str = "position"
    contact_detection_force: float = 0.1  # N, > 0 (ModulationParams: why 0.1 N)


@dataclass
class SurfaceConfig:
    """A plane (``normal``, ``point`` on it) or a curved surface: a sphere or a cylinder of
    ``radius`` about ``point`` (the centre; for a cylinder a point of its ``axis``). In 2-D both
    curved shapes are a circle; ``normal`` then only fixes the dimension."""

    shape: str = "plane"  # a registered surface shape: "plane", "sphere", "cylinder", ...
    normal: list[float] = field(default_factory=lambda: [0.0, 1.0])
    point: list[float] = field(default_factory=lambda: [0.0, 0.0])
    radius: float = 0.0  # m, curved shapes
    axis: list[float] | None = None  # cylinder axis (3-D)
    #: The physical surface's collision geometry: "box" (the model file's table top / plate, or
    #: the curved body itself) or "halfspace" (a rigid ``HalfSpace`` through its top face that
    #: touches the tool only; planes only). The same contact on the top face (leave: logs equal to
    #: 1e-12), the tip-in-contact plant step about twice as fast (``drake-contact bench station``).
    collision_geometry: str = "box"


@dataclass
class FenderConfig:
    """Set-up 2 (Section IV): the TRUE surface is the bumpy panel ``drake_contact.fender.FENDER``
    (its mesh ``models/fender.obj``) with its frame at ``point`` (world, no rotation); the law's
    ``surface`` is the plane through the three ``markers`` (on the true surface), each measured
    with Gaussian noise of ``marker_noise`` (m, per coordinate) drawn from the scenario's ``seed``.
    The plane is computed at load and written in ``surface``; ``surface`` as given is replaced."""

    point: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # m, world
    markers: list[list[float]] = field(default_factory=list)  # 3 x 3, m, world
    marker_noise: float = 0.0  # m, >= 0


@dataclass
class NominalConfig:
    """``f = -D xdot - K (x - target)``; D and K are full d x d matrices."""

    D: list[list[float]] = field(default_factory=lambda: [[1.0, 0.0], [0.0, 1.0]])
    K: list[list[float]] = field(default_factory=lambda: [[1.0, 0.0], [0.0, 1.0]])
    target: list[float] = field(default_factory=lambda: [0.0, 0.0])
    time_scale: float = 1.0  # c: f = -c D xdot - c^2 K (x - target), all speeds times c
    #: "matrices": D and K as written. "paper": Section IV's DS (``nominal.PAPER_D``,
    #: ``PAPER_K``, in ``nominal.paper_frame`` of the surface normal, the start and the target),
    #: time-scaled at load so that its path from ``initial_position`` down to the transition
    #: region peaks at ``peak_speed`` (m/s) or ``peak_acceleration`` (m/s^2), whichever binds
    #: (``nominal.fitted_time_scale``); D and K are then the derived ones, which is what
    #: ``scenario.yaml`` records (``time_scale`` still multiplies them). 3-D scenarios only.
    form: str = "matrices"
    peak_speed: float | None = None
    peak_acceleration: float | None = None


@dataclass
class ContactConfig:
    """The compliant hydroelastic contact between the tool tip and the (rigid) surface.

    ``preset`` names a set of dissipation values (``CONTACT_PRESETS``); a field it sets that is left
    ``None`` takes the preset's value when the scenario is resolved (``resolve_contact``), so a
    loaded scenario holds, and dumps, the numbers that are simulated. A value written beside a
    named preset that differs from the preset's is an error: ``preset: custom`` takes the fields as
    written (a field left out is then 0).
    """

    preset: str = "elastic"
    hydroelastic_modulus: float = 1e7  # Pa, of the compliant tool tip
    #: s/m, used by the "lagged" and "similar" approximations; None: the preset's
    hunt_crossley_dissipation: float | None = None
    relaxation_time: float | None = None  # s, used by the "sap" approximation; None: the preset's
    friction: float = 0.2  # static = dynamic Coulomb coefficient
    margin: float = 0.0  # m, hydroelastic margin
    resolution_hint: float = 0.01  # m, compliant tip mesh resolution


def default_plant_config() -> MultibodyPlantConfig:
    """What the stations simulate unless a scenario says otherwise: a 1 ms discrete plant, the
    "lagged" approximation, hydroelastic contact with point-contact fallback (the tool tip is
    compliant hydroelastic, ``ContactConfig``).

    ``use_sampled_output_ports`` (Drake's default, True): the plant's update is an unrestricted
    update, which the simulator runs before the controllers' discrete updates, so at a tick t_k
    they read the state x(t_k + time_step) while the loggers record x(t_k). False: one
    simultaneous discrete update, the controllers read x(t_k) (a different closed loop; contact
    results are then those of the step from the current state)."""
    return MultibodyPlantConfig(
        time_step=1e-3,
        discrete_contact_approximation="lagged",
        contact_model="hydroelastic_with_fallback",
        use_sampled_output_ports=True,
    )


@dataclass
class ControllerConfig:
    period: float = 0.005  # s, the DS and servo rate (200 Hz as on the paper's robot)
    #: rad/s: the velocity servo's bandwidth; joint damping Kd = 2 M_jj servo_bandwidth (Kp = 0).
    servo_bandwidth: float = 100.0


@dataclass
class SurfaceMotionConfig:
    """The surface carried by a moving body (Section IV-2: the fender moved by hand): its offset is
    ``translation * s(t)`` and its rotation ``tilt_deg * s(t)`` about ``tilt_axis`` through the
    surface point, with ``s = (1 - cos(2 pi frequency (t - start))) / 2`` (0 before ``start``)."""

    translation: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # m, peak, world
    tilt_deg: float = 0.0  # deg, peak
    tilt_axis: list[float] = field(default_factory=lambda: [1.0, 0.0, 0.0])  # world (3-D; 2-D: z)
    frequency: float = 0.1  # Hz: the peak comes at t = start + 1 / (2 frequency)
    start: float = 0.0  # s
    #: campaigns: draw the translation's direction uniformly (same magnitude)
    random_direction: bool = False


@dataclass
class SensingConfig:
    """How the controller sees a moving surface (the true pose, or a tracker's: delayed, noisy)
    and the tool's contact force (a wrist F/T sensor's: sampled every controller period, delayed,
    noisy; ``drake_contact.systems.ForceSensor``)."""

    delay: float = 0.0  # s, rounded to whole controller periods
    position_noise: float = 0.0  # m, per axis, per sample
    angle_noise_deg: float = 0.0  # deg, per sample
    use_velocity: bool = True  # the law acts on the velocity relative to the surface
    force_noise: float = 0.0  # N, per axis, per sample (Gaussian)
    force_delay: float = 0.0  # s, a whole number of controller periods


@dataclass
class PushConfig:
    """A push on the end effector: ``force`` (N, world) on the tool during [start, start + duration)."""

    force: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    start: float = 0.0  # s
    duration: float = 0.0  # s
    #: campaigns: draw the force's direction uniformly (same magnitude)
    random_direction: bool = False


@dataclass
class Scenario:
    name: str = "custom"
    station: str = "planar"  # a registered station: "planar", "iiwa", "ur5e", ...
    description: str = ""
    modulation: ModulationConfig = field(default_factory=ModulationConfig)
    surface: SurfaceConfig = field(default_factory=SurfaceConfig)
    nominal: NominalConfig = field(default_factory=NominalConfig)
    #: Drake's own plant config, applied as is (``AddMultibodyPlant``); see
    #: ``default_plant_config`` for what the stations simulate.
    plant: MultibodyPlantConfig = field(default_factory=default_plant_config)
    #: Drake's own simulator config (``ApplySimulatorConfig`` wherever a run's Simulator is made).
    #: The stations' Diagrams have no continuous state, so its integrator fields do not matter.
    simulator: SimulatorConfig = field(default_factory=SimulatorConfig)
    gravity: list[float] = field(default_factory=lambda: [0.0, -9.81, 0.0])  # m/s^2, world frame
    contact: ContactConfig = field(default_factory=ContactConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    initial_position: list[float] = field(default_factory=lambda: [0.0, 0.3])
    initial_velocity: list[float] | None = None
    #: m: campaigns draw initial positions uniformly in initial_position +- this (per axis).
    initial_position_range: list[float] | None = None
    #: campaigns: "box" draws starts uniformly in the box; "feasible" redraws a start until the
    #: whole task is feasible from it (``reachability.draw_start``; iiwa scenarios on a plane).
    initial_position_draw: str = "box"
    #: m: where the true surface is, along the normal, from the plane the law believes in
    #: (Proposition 4's eta; 0 = known surface). The law always uses ``surface``.
    surface_offset: float = 0.0
    #: m: campaigns draw surface_offset uniformly in [low, high].
    surface_offset_range: list[float] | None = None
    contact_point: list[float] | None = None
    leave_point: list[float] | None = None
    stop_point: list[float] | None = None
    surface_motion: SurfaceMotionConfig | None = None
    sensing: SensingConfig = field(default_factory=SensingConfig)
    push: PushConfig | None = None
    #: Set-up 2: a bumpy fender is the true surface, the law's is the plane through its markers.
    fender: FenderConfig | None = None
    #: deg: rotates the whole task (surface, task points, start, nominal DS) about the surface
    #: point: about z for the planar station, about the world x axis for the iiwa. Gravity stays.
    #: Applied at load; the resolved scenario holds the rotated values and tilt_deg = 0.
    tilt_deg: float = 0.0
    duration: float = 8.0  # s, simulated
    seed: int = 0

    def __eq__(self, other):
        # Drake's config structs compare by identity: two scenarios are equal when they dump the
        # same (every field, Drake's included).
        if other.__class__ is not self.__class__:
            return NotImplemented
        return yaml_dump_typed(self) == yaml_dump_typed(other)


#: Named sets of contact properties. "elastic" lets an unmodulated impact bounce; "damped" is the
#: dissipative contact most simulations default to. The restitution each gives is measured by the
#: free-drop test and reported in the README.
CONTACT_PRESETS = {
    "elastic": dict(hunt_crossley_dissipation=0.0, relaxation_time=0.0),
    "damped": dict(hunt_crossley_dissipation=50.0, relaxation_time=0.1),
}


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


def _preset_layer(data: dict, layer: dict) -> None:
    """A layer (a scenario file, the ``--set`` overrides) that names a contact preset resets the
    preset's fields it does not give itself, so they take the new preset's values."""
    contact = layer.get("contact") or {}
    if not isinstance(contact, dict) or "preset" not in contact:
        return
    target = data.get("contact") or {}
    if isinstance(target, dict):
        for key in CONTACT_PRESETS.get(contact["preset"], {}):
            if key not in contact:
                target.pop(key, None)


#: m: how far a task point (contact_point, leave_point, stop_point) may lie from the surface the
#: law believes in. They are where the tool is while in contact, so on that surface; in contact the
#: tool sits within its tip's penetration of it (sub-millimetre, see ``contact_error`` in the
#: README), so a point farther than 1 mm off cannot be reached in contact. 1 mm is also below the
#: default ``modulation.stop_tolerance`` (2 mm), within which a stop point must be reached.
TASK_POINT_TOLERANCE = 1e-3


def scenario_names() -> list[str]:
    folder = resources.files("drake_contact") / "scenarios"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


def _named_yaml(name: str) -> str:
    if name not in scenario_names():
        raise ValueError(
            f"scenario = {name!r} is unknown: allowed one of {', '.join(scenario_names())}"
        )
    return (resources.files("drake_contact") / "scenarios" / f"{name}.yaml").read_text()


#: Keys of the layout before Drake's ``MultibodyPlantConfig`` was embedded, and where they are now.
MOVED_KEYS = {
    "plant.gravity": "gravity",
    "plant.contact": "contact",
    "plant.surface_geometry": "surface.collision_geometry",
}


def _unknown_key(key: str, known) -> ValueError:
    for old, new in MOVED_KEYS.items():
        if key == old or key.startswith(old + "."):
            return ValueError(f"key = {key!r} is unknown: it moved to {new + key[len(old) :]!r}")
    return ValueError(f"key = {key!r} is unknown: allowed fields {', '.join(sorted(known))}")


def _check_keys(data, cls, prefix: str = "") -> None:
    """Names the first key of ``data`` that ``cls``'s schema does not have (dotted, from the top)."""
    if not isinstance(data, dict):
        return
    fields = _fields_of(cls)
    for key, value in data.items():
        dotted = f"{prefix}{key}"
        if key not in fields:
            raise _unknown_key(dotted, fields)
        block = _block_of(fields[key])
        if block is not None:
            _check_keys(value, block, dotted + ".")


def _from_data(data: dict, where: str) -> Scenario:
    try:
        _check_keys(data, Scenario)
    except ValueError as error:
        raise ValueError(f"{where} is invalid: {error}") from None
    try:
        return yaml_load_typed(schema=Scenario, data=yaml_dump_plain(data))
    except (RuntimeError, ValueError, TypeError, AssertionError) as error:
        raise ValueError(f"{where} is invalid: {' '.join(str(error).split())}") from None


def yaml_dump_plain(data) -> str:
    """Plain data (dicts, lists, scalars) as YAML text, with Drake's writer (no PyYAML)."""
    return yaml_dump(data)


def scenario_to_dict(scenario: Scenario) -> dict:
    return yaml_load(data=yaml_dump_typed(scenario)) or {}


def _set_dotted(data: dict, key: str, value) -> None:
    """Sets ``data[a][b]...[leaf] = value`` for ``key = "a.b...leaf"``, checked against the
    schema (a block that is ``None`` by default, like ``push``, is created)."""
    node, cls = data, Scenario
    parts = key.split(".")
    for part in parts[:-1]:
        block = _block_of(_fields_of(cls).get(part))
        if block is None:
            if any(key.startswith(old + ".") or key == old for old in MOVED_KEYS):
                raise _unknown_key(key, ())
            raise ValueError(f"key = {key!r} is unknown: no block {part!r}")
        if not isinstance(node.get(part), dict):
            node[part] = {}
        node, cls = node[part], block
    known = set(_fields_of(cls))
    if parts[-1] not in known:
        raise _unknown_key(key, known)
    node[parts[-1]] = value


def _is_block(cls) -> bool:
    """A dataclass of ours or a Drake config struct (``__fields__``, as ``yaml_load_typed``)."""
    return dataclasses.is_dataclass(cls) or hasattr(cls, "__fields__")


def _fields_of(cls) -> dict:
    """``{name: type}`` of a block's fields."""
    if dataclasses.is_dataclass(cls):
        return {f.name: f.type for f in dataclasses.fields(cls)}
    return {f.name: f.type for f in cls.__fields__}


def _block_of(field_type):
    """The block a field holds (``X`` or ``X | None``), or None for a plain value."""
    if isinstance(field_type, str):
        field_type = globals().get(field_type)
    if isinstance(field_type, type) and _is_block(field_type):
        return field_type
    for arg in typing.get_args(field_type):
        if isinstance(arg, type) and _is_block(arg):
            return arg
    return None


def _schema_at(parts: list[str]):
    cls = Scenario
    for part in parts:
        cls = _block_of(_fields_of(cls)[part])
    return cls


def parse_override(text: str) -> tuple[str, object]:
    """``"modulation.omega=5"`` -> ``("modulation.omega", 5)``; the value is read as YAML."""
    if "=" not in text:
        raise ValueError(f"--set {text!r} is invalid: allowed KEY=VALUE, e.g. modulation.omega=5")
    key, raw = text.split("=", 1)
    try:
        value = yaml_load(data=f"value: {raw}")["value"]
    except Exception as error:  # noqa: BLE001 - pydrake raises PyYAML's errors, or RuntimeError
        raise ValueError(f"--set {key} = {raw!r} is not a YAML value: {error}") from None
    return key.strip(), value


def load_scenario(
    name: str | None = None,
    scenario_file: str | Path | None = None,
    overrides: list[str] = (),
) -> Scenario:
    """A named scenario, then a YAML file's fields over it, then ``KEY=VALUE`` overrides; resolved
    and validated (``load_setup``'s scenario)."""
    return load_setup(name, scenario_file, overrides).scenario


def load_setup(
    name: str | None = None,
    scenario_file: str | Path | None = None,
    overrides: list[str] = (),
) -> "Setup":
    """``load_scenario``'s scenario as a ``Setup`` (``resolve``): what a run takes."""
    data = _resolve_base(_read_yaml(_named_yaml(name), f"scenario = {name!r}")) if name else {}
    if scenario_file is not None:
        path = Path(scenario_file)
        if not path.is_file():
            raise ValueError(
                f"--scenario-file = {str(path)!r} is invalid: allowed an existing file"
            )
        extra = _read_yaml(path.read_text(), f"--scenario-file = {str(path)!r}")
        _preset_layer(data, extra)
        _merge(data, extra)
    base = copy.deepcopy(data)
    layer = {}
    for text in overrides:
        _set_dotted(layer, *parse_override(text))
    _preset_layer(data, layer)
    for text in overrides:
        key, value = parse_override(text)
        _set_dotted(data, key, value)
        # Type-check each override alone, so a bad one is named.
        alone = copy.deepcopy(base)
        _set_dotted(alone, key, value)
        parts = key.split(".")
        field_type = _fields_of(_schema_at(parts[:-1]))[parts[-1]]
        _from_data(alone, f"--set {key} = {value!r} (a {_type_name(field_type)})")
    return resolve(_from_data(data, f"scenario {name or scenario_file}"))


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


def apply_overrides(scenario: Scenario, overrides) -> Scenario:
    """``scenario`` with dotted ``KEY=VALUE`` overrides applied, derived fields refreshed."""
    data = scenario_to_dict(scenario)
    layer = {}
    for text in overrides:
        _set_dotted(layer, *parse_override(text))
    _preset_layer(data, layer)
    for text in overrides:
        key, value = parse_override(text)
        _set_dotted(data, key, value)
    return derive_parameters(_from_data(data, f"scenario {scenario.name}"))


def derive_parameters(scenario: Scenario) -> Scenario:
    """Applies ``tilt_deg`` and the contact preset (``resolve_contact``), then fills rho and omega
    from Proposition 1 when ``modulation.normal_limits`` is set (ERRATA 1), and v and omega from
    Proposition 4 when ``modulation.eta_bar`` is set (ERRATA 2, 3)."""
    scenario = apply_tilt(apply_fender_plane(scenario))
    scenario = dataclasses.replace(scenario, contact=resolve_contact(scenario.contact))
    m = scenario.modulation
    if m.normal_limits is not None:
        limits = _v.vector("modulation.normal_limits", m.normal_limits, 2)
        if not np.all(limits > 0.0):
            _v.fail("modulation.normal_limits", m.normal_limits, "[vn_max, an_max], both > 0")
        rho, omega = proposition1(*limits)
        m = dataclasses.replace(m, rho=rho, omega=omega)
        scenario = dataclasses.replace(scenario, modulation=m)
    scenario = derive_paper_nominal(scenario)
    m = scenario.modulation
    if m.eta_bar is None and m.entry_velocity is None:
        return scenario
    if m.eta_bar is None or m.entry_velocity is None:
        _v.fail(
            "modulation.eta_bar/entry_velocity",
            [m.eta_bar, m.entry_velocity],
            "both set, or neither",
        )
    v, omega = proposition4(m.rho, m.entry_velocity, m.delta, m.eta_bar)
    return dataclasses.replace(scenario, modulation=dataclasses.replace(m, v=v, omega=omega))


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
    from drake_contact.fender import plane_through_points

    if scenario.tilt_deg != 0.0:
        _v.fail("tilt_deg", scenario.tilt_deg, "0 with a fender (the panel is fixed)")

    normal, point = plane_through_points(measured_markers(scenario))
    surface = dataclasses.replace(
        scenario.surface, shape="plane", normal=normal.tolist(), point=point.tolist()
    )
    return dataclasses.replace(scenario, surface=surface)


def true_surface(scenario: Scenario, law_surface=None):
    """The physical surface: the fender's (``fender.FenderSurface``), or the law's moved by
    ``surface_offset`` along its normal (``law_surface`` itself, when given, for no offset)."""
    if scenario.fender is not None:
        from drake_contact.fender import FenderSurface

        return FenderSurface(tuple(_v.vector("fender.point", scenario.fender.point, 3)))
    if law_surface is not None and scenario.surface_offset == 0.0:
        return law_surface
    return make_surface(scenario.surface, scenario.surface_offset)


def derive_paper_nominal(scenario: Scenario) -> Scenario:
    """``nominal.form: paper``: D and K of Section IV's DS scaled to this arm (``NominalConfig``)."""
    from drake_contact.law import nominal as _nominal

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
    D, K = _nominal.paper_gains(Q[0, :, 0], start, target)
    rho = scenario.modulation.rho

    def above(x):
        return float(surface.distance(x)) > rho

    c = _nominal.fitted_time_scale(
        D, K, start, target, _required(n.peak_speed, "nominal.peak_speed"),
        _required(n.peak_acceleration, "nominal.peak_acceleration"), above,
    )  # fmt: skip
    derived = dataclasses.replace(n, D=(c * D).tolist(), K=(c * c * K).tolist())
    return dataclasses.replace(scenario, nominal=derived)


def _required(value, name):
    if value is None:
        _v.fail(name, value, "a positive number with nominal.form = 'paper'")
    return value


def _resolve_base(data: dict) -> dict:
    """A scenario file may start from another: ``base: leave`` loads it, then this file's fields
    are merged over it (nested blocks field by field)."""
    base = data.pop("base", None)
    if base is None:
        return data
    merged = _resolve_base(_read_yaml(_named_yaml(base), f"scenario = {base!r}"))
    _preset_layer(merged, data)
    _merge(merged, data)
    return merged


def _read_yaml(text: str, where: str) -> dict:
    """A scenario file's mapping; malformed YAML is a one-line ValueError naming the file."""
    try:
        data = yaml_load(data=text)
    except Exception as error:  # noqa: BLE001 - pydrake raises PyYAML's errors, or RuntimeError
        first = " ".join(str(error).split())[:200]
        raise ValueError(f"{where} is invalid: allowed a YAML mapping ({first})") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError(f"{where} is invalid: allowed a YAML mapping of fields, not {data!r}")
    return data


def _type_name(field_type) -> str:
    return getattr(field_type, "__name__", None) or str(field_type).replace("typing.", "")


def _merge(base: dict, extra: dict) -> None:
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            _merge(base[key], value)
        else:
            base[key] = value


def dump_scenario(scenario: Scenario, path: Path) -> None:
    path.write_text(yaml_dump_typed(scenario))


def law_name(scenario: Scenario) -> str:
    """``registry.LAW`` ("modulated"), or the registered baseline that runs instead."""
    m = scenario.modulation
    return registry.LAW if m.enabled else m.baseline


def surface_is_flat(config: SurfaceConfig) -> bool:
    """Whether ``config.shape`` is a plane (``registry.SurfaceShapeEntry.flat``)."""
    return registry.surface_shape(config.shape).flat


def make_surface(config: SurfaceConfig, offset: float = 0.0):
    """The law's surface; ``offset`` (m) moves it outward along its normal (a plane's point, a
    curved surface's radius)."""
    _v.choice("surface.shape", config.shape, registry.surface_shape_names())
    return registry.surface_shape(config.shape).make_law_surface(config, offset)


def make_law(scenario: Scenario) -> ContactTransitionLaw:
    """The law the scenario describes (raises ValueError naming any bad field)."""
    m = scenario.modulation
    surface = make_surface(scenario.surface)
    params = ModulationParams(
        rho=m.rho,
        sigma=m.sigma,
        omega=m.omega,
        v=m.v,
        delta=m.delta,
        elastic=m.elastic,
        tangential=m.tangential,
        departure=m.departure,
        Sigma=None if m.Sigma is None else np.array(m.Sigma),
        contact_tolerance=m.contact_tolerance,
        contact_depth=m.contact_depth,
        stop_tolerance=m.stop_tolerance,
        stop_speed=m.stop_speed,
        approach_depth=m.approach_depth,
        contact_force=m.contact_force,
        force_gain=m.force_gain,
        force_damping=m.force_damping,
        departure_lead=m.departure_lead,
        contact_detection=m.contact_detection,
        contact_detection_force=m.contact_detection_force,
    )
    task = Task(scenario.contact_point, scenario.leave_point, scenario.stop_point)
    return ContactTransitionLaw(surface, params, task)


@dataclass(frozen=True, eq=False)
class Setup:
    """A scenario resolved once (``resolve``): what every builder, the run and its analysis read.

    ``scenario`` is the resolved scenario (presets applied, tilt, fender plane, the paper's nominal
    and Proposition 4 derived, validated; a copy of its own): what is simulated and what is dumped.
    ``law`` (its ``surface`` is the one the law believes in), ``nominal``, ``true_surface`` (the
    physical one: moved by ``surface_offset``, or the fender's) and ``station`` (the registry entry)
    are built from it here, once."""

    scenario: Scenario
    law: ContactTransitionLaw
    nominal: LinearSecondOrderDS
    true_surface: object
    station: registry.StationEntry

    @property
    def surface(self):
        """The surface the law believes in (``law.surface``)."""
        return self.law.surface


def resolve(scenario: "Scenario | Setup") -> Setup:
    """The ``Setup`` of ``scenario`` (a ``Setup`` is returned as it is): derived
    (``derive_parameters``) and validated once, the law, nominal DS and surfaces built once.
    Raises ValueError naming a bad field."""
    if isinstance(scenario, Setup):
        return scenario
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario = {scenario!r} is invalid: allowed a Scenario or a Setup")
    resolved = copy.deepcopy(derive_parameters(scenario))
    law, true, nominal = _checked(resolved)
    return Setup(
        scenario=resolved,
        law=law,
        nominal=nominal,
        true_surface=true,
        station=registry.station(resolved.station),
    )


def make_nominal(scenario: Scenario) -> LinearSecondOrderDS:
    n = scenario.nominal
    return LinearSecondOrderDS(n.D, n.K, n.target, n.time_scale)


def validate_scenario(scenario: Scenario) -> None:
    """Every check that can fail, run before any simulation starts (``resolve`` runs them once)."""
    _checked(scenario)


def _checked(scenario: Scenario):
    """``validate_scenario``'s checks; returns what they built: ``(law, true surface, nominal)``."""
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
    _v.nonnegative("sensing.force_delay", sensing.force_delay)
    m = scenario.modulation
    if m.contact_detection != "position" and m.contact_detection_force < 5.0 * sensing.force_noise:
        # Below 5 sigma the sensor's noise alone latches a contact in the air (p ~ 3e-7 a tick).
        _v.fail(
            "modulation.contact_detection_force",
            m.contact_detection_force,
            f">= 5 sensing.force_noise = {5.0 * sensing.force_noise} N with contact_detection = "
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
    if not (law.surface.distance(start) > 0.0 and true.distance(start) > 0.0):
        _v.fail("initial_position", scenario.initial_position, "a point above the surface")
    _v.positive("duration", scenario.duration)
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
    return law, true, nominal


def validate_fender(scenario: Scenario):
    """A fender's checks: its block's values, markers on the panel, and what it cannot combine
    with (the law's surface is the markers' plane; the panel does not move). Returns the panel
    (``true_surface``)."""
    from drake_contact.fender import plane_through_points

    f = scenario.fender
    if not registry.station(scenario.station).supports_fender:
        fenders = [n for n in registry.station_names() if registry.station(n).supports_fender]
        _v.fail("fender", "set", "none unless station is " + " or ".join(map(repr, fenders)))
    panel = true_surface(scenario)
    measured_markers(scenario)  # the markers' and the noise's checks
    markers = np.asarray(f.markers, float)
    plane_through_points(markers)  # not collinear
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
    c = resolve_contact(contact)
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
