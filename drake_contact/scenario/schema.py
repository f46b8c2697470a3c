"""The typed scenario: every block a run needs, as dataclasses that embed Drake's own config structs
(``MultibodyPlantConfig``, ``SimulatorConfig``), loaded and dumped with ``pydrake.common.yaml``."""

from dataclasses import dataclass, field

from pydrake.common.yaml import yaml_dump_typed
from pydrake.lcm import DrakeLcmParams
from pydrake.manipulation import IiwaDriver
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from drake_contact.declared import Declaration, Rule, block_with, declare_struct, declared
from drake_contact.law.force_design import MAX_DELAY_TICKS
from drake_contact.law.params import ModulationParams


def _baselines() -> tuple:
    from drake_contact import registry

    return tuple(registry.baseline_names())


@block_with(ModulationParams, before=("enabled", "baseline"))
class ModulationConfig:
    """The law's parameters and the M = I switch. Every field of
    ``drake_contact.law.ModulationParams`` is a field here, declared there once (type, default,
    unit, range, meaning); the fields below are the scenario's own: the switch to a baseline and
    the arm's and tool's values from which some of the law's are derived at load
    (``scenario.derive``)."""

    enabled: bool = declared(True, doc="false: run the baseline instead of the law")
    baseline: str = declared(
        "identity", choices=_baselines,
        doc="when enabled is false: a registered baseline (registry.py)",
    )  # fmt: skip
    normal_limits: list[float] | None = declared(
        None, size=2, gt=0.0, derives=("rho", "omega", "entry_acceleration_limit"),
        doc="[vn_max (m/s), an_max (m/s^2)]: the arm's normal velocity and acceleration limits "
        "over the task (drake-contact reach, studies.arm_limits.ArmNormalLimits). When set, rho "
        "and omega are derived from them by Proposition 1 (ERRATA item 1) at load (with eta_bar, "
        "entry_acceleration_limit is an_max), and the dump shows both",
    )  # fmt: skip


#: The modulation fields a ``force_design`` block derives (``scenario.derive.derive_force_row``).
FORCE_DESIGN_FIELDS = (
    "force_gain", "force_damping", "force_rate_time", "force_integral_gain",
    "force_washout_time", "force_filter_bandwidth",
    "contact_detection_force", "release_force", "lift_speed", "departure_lead",
)  # fmt: skip


def _is_identifier(b, root) -> bool:
    return b.name.isascii() and b.name.isidentifier()


def _station_dim(root) -> int | None:
    from drake_contact import registry

    try:
        return registry.station(root.station).dim
    except (KeyError, ValueError, TypeError):
        return None


def _dim(root) -> int:
    """The scenario's dimension: its surface normal's."""
    return len(root.surface.normal)


def _of_dim(name: str) -> Rule:
    """A vector of the scenario's dimension (its surface normal's)."""

    def test(b, root):
        value = getattr(b, name)
        return value is None or len(value) == _dim(root)

    return Rule(test, lambda b, root, at: f"a list of {_dim(root)} finite numbers (m), the "
                "dimension of surface.normal")  # fmt: skip


def _square_of_dim(name: str) -> Rule:
    def test(b, root):
        value = getattr(b, name)
        return value is None or len(value) == _dim(root)

    return Rule(test, lambda b, root, at: f"a {_dim(root)} x {_dim(root)} matrix, the "
                "dimension of surface.normal")  # fmt: skip


@dataclass
class SurfaceConfig:
    """A plane (``normal``, ``point`` on it) or a curved surface: a sphere or a cylinder of
    ``radius`` about ``point`` (the centre; for a cylinder a point of its ``axis``). In 2-D both
    curved shapes are a circle; ``normal`` then only fixes the dimension."""

    shape: str = declared(
        "plane", choices=lambda: tuple(_registry().surface_shape_names()),
        doc='a registered surface shape: "plane", "sphere", "cylinder", ...',
    )  # fmt: skip
    normal: list[float] = declared(
        factory=lambda: [0.0, 1.0],
        rules=(
            Rule(lambda b, root: len(b.normal) in (2, 3) and any(x != 0.0 for x in b.normal),
                 "a non-zero vector of 2 or 3 numbers"),
            Rule(lambda b, root: _station_dim(root) in (None, len(b.normal)),
                 lambda b, root, at: f"{_station_dim(root)} numbers for the {root.station} "
                 "station"),
        ),
        doc="the plane's outward normal (normalised; it points into free space). For a curved "
        "shape it only fixes the dimension of the scenario",
    )  # fmt: skip
    point: list[float] = declared(
        factory=lambda: [0.0, 0.0], unit="m",
        rules=(_of_dim("point"),),
        doc="a point of the plane; a sphere's centre, a point of a cylinder's axis",
    )  # fmt: skip
    radius: float = declared(
        0.0, unit="m", ge=0.0,
        rules=(Rule(lambda b, root: b.radius > 0.0 if not _flat(b) else b.radius == 0.0,
                    lambda b, root, at: "0 for a plane (it has no radius)" if _flat(b)
                    else "> 0 for a curved shape", reads=("shape",)),),
        doc="curved shapes' radius",
    )  # fmt: skip
    axis: list[float] | None = declared(
        None, size=3, doc="a cylinder's axis (3-D)",
        rules=(Rule(lambda b, root: b.axis is None or any(x != 0.0 for x in b.axis),
                    "a non-zero vector"),),
    )  # fmt: skip
    collision_geometry: str = declared(
        "box", choices=("box", "halfspace"),
        rules=(Rule(lambda b, root: b.collision_geometry == "box"
                    or _registry().surface_shape(b.shape).flat, "'box' for a curved surface",
                    reads=("shape",)),),
        doc='the physical surface\'s collision geometry: "box" (the model file\'s table top / '
        'plate, or the curved body itself) or "halfspace" (a rigid HalfSpace through its top '
        "face that touches the tool only; planes only): the same contact on the top face, a "
        "faster plant step with the tip in contact (drake-contact bench station times both)",
    )  # fmt: skip


def _flat(surface) -> bool:
    try:
        return _registry().surface_shape(surface.shape).flat
    except (KeyError, ValueError):
        return True


def _registry():
    from drake_contact import registry

    return registry


@dataclass
class FenderConfig:
    """Set-up 2 (Section IV): the TRUE surface is the bumpy panel ``drake_contact.law.surfaces.FENDER``
    (its mesh ``models/fender.obj``) with its frame at ``point`` (world, no rotation); the law's
    ``surface`` is the plane through the three ``markers`` (on the true surface), each measured
    with Gaussian noise of ``marker_noise`` (m, per coordinate) drawn from the scenario's ``seed``.
    The plane is computed at load and written in ``surface``; ``surface`` as given is replaced."""

    point: list[float] = declared(
        factory=lambda: [0.0, 0.0, 0.0], unit="m", size=3, doc="the panel's frame, world"
    )
    markers: list[list[float]] = declared(
        factory=list, unit="m", size=3,
        doc="3 points on the panel, world: the law's plane passes through them as measured",
    )  # fmt: skip
    marker_noise: float = declared(
        0.0, unit="m", ge=0.0, le=0.05, doc="each marker coordinate's measurement noise"
    )


@dataclass
class NominalConfig:
    """``f = -D xdot - K (x - target)``; D and K are full d x d matrices."""

    D: list[list[float]] = declared(
        factory=lambda: [[1.0, 0.0], [0.0, 1.0]], unit="1/s", rules=(_square_of_dim("D"),),
        doc="the damping matrix, d x d, world frame (with form: paper, the derived one)",
    )  # fmt: skip
    K: list[list[float]] = declared(
        factory=lambda: [[1.0, 0.0], [0.0, 1.0]], unit="1/s^2", rules=(_square_of_dim("K"),),
        doc="the stiffness matrix, d x d, world frame (with form: paper, the derived one)",
    )  # fmt: skip
    target: list[float] = declared(
        factory=lambda: [0.0, 0.0], unit="m", rules=(_of_dim("target"),),
        doc="x^t, the DS's target",
    )  # fmt: skip
    time_scale: float = declared(
        1.0, gt=0.0, le=100.0,
        doc="c: f = -c D xdot - c^2 K (x - target), all speeds times c",
    )  # fmt: skip
    form: str = declared(
        "matrices", choices=("matrices", "paper"),
        rules=(Rule(lambda b, root: b.form != "paper" or _dim(root) == 3,
                    "'matrices' for a 2-D scenario (the paper's DS is 3-D)"),),
        doc='"matrices": D and K as written. "paper": Section IV\'s DS (nominal.PAPER_D, '
        "PAPER_K, in nominal.paper_frame of the surface normal, the start and the target), "
        "time-scaled at load so that its path from initial_position down to the transition "
        "region peaks at peak_speed or peak_acceleration, whichever binds "
        "(nominal.fitted_time_scale); D and K are then the derived ones, which is what "
        "scenario.yaml records (time_scale still multiplies them). 3-D scenarios only",
    )  # fmt: skip
    peak_speed: float | None = declared(
        None, unit="m/s", gt=0.0,
        rules=(Rule(lambda b, root: b.form != "paper" or b.peak_speed is not None,
                    "a number > 0 with nominal.form = 'paper'", reads=("form",)),),
        doc="with form: paper, the path's peak tool speed",
    )  # fmt: skip
    peak_acceleration: float | None = declared(
        None, unit="m/s^2", gt=0.0,
        rules=(Rule(lambda b, root: b.form != "paper" or b.peak_acceleration is not None,
                    "a number > 0 with nominal.form = 'paper'", reads=("form",)),),
        doc="with form: paper, the path's peak acceleration",
    )  # fmt: skip


@dataclass
class ContactConfig:
    """The compliant hydroelastic contact between the tool tip and the (rigid) surface.

    ``preset`` names a set of dissipation values (``CONTACT_PRESETS``); a field it sets that is left
    ``None`` takes the preset's value when the scenario is resolved (``resolve_contact``), so a
    loaded scenario holds, and dumps, the numbers that are simulated. A value written beside a
    named preset that differs from the preset's is an error: ``preset: custom`` takes the fields as
    written (a field left out is then 0).
    """

    preset: str = declared(
        "elastic", choices=lambda: (*CONTACT_PRESETS, "custom"),
        doc='a name of CONTACT_PRESETS ("elastic", "damped") or "custom"',
    )  # fmt: skip
    hydroelastic_modulus: float = declared(
        1e7,
        unit="Pa",
        ge=1e4,
        le=1e12,
        doc="of the compliant tool tip (from a soft foam's to a steel's)",
    )
    hunt_crossley_dissipation: float | None = declared(
        None, unit="s/m", ge=0.0, le=1e4,
        doc='used by the "lagged" and "similar" approximations; null: the preset\'s',
    )  # fmt: skip
    relaxation_time: float | None = declared(
        None, unit="s", ge=0.0, le=10.0,
        doc='used by the "sap" approximation; null: the preset\'s',
    )  # fmt: skip
    friction: float = declared(0.2, ge=0.0, le=10.0, doc="static = dynamic Coulomb coefficient")
    margin: float = declared(0.0, unit="m", ge=0.0, le=0.01, doc="hydroelastic margin")
    resolution_hint: float = declared(
        0.01, unit="m", gt=1e-4, le=0.1, doc="the compliant tip's mesh resolution"
    )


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


#: The most plant steps one run may take (``duration / plant.time_step``): a run longer than that
#: is refused before it starts, with the number. A run simulates about as fast as real time at a
#: 1 ms step (``drake-contact bench station``), so this is a few tens of minutes of one core, and
#: ten times the longest shipped scenario's steps.
MAX_PLANT_STEPS = 500_000

#: Drake's ``MultibodyPlantConfig`` fields, declared here (Drake states no ranges): what the
#: stations support. Every field of Drake's struct must have one (a test says so).
PLANT_DECLARATIONS = declare_struct(
    MultibodyPlantConfig,
    time_step=Declaration(
        unit="s",
        gt=0.0,
        le=0.005,
        doc="the discrete plant's step: > 0 (the stations' plants are discrete), at most the "
        "controller's period",
    ),  # fmt: skip
    use_sampled_output_ports=Declaration(doc="Drake's: see default_plant_config"),
    penetration_allowance=Declaration(unit="m", gt=0.0, le=0.1, doc="Drake's (point contact)"),
    stiction_tolerance=Declaration(unit="m/s", gt=0.0, le=1.0, doc="Drake's (TAMSI, lagged)"),
    contact_model=Declaration(
        choices=("hydroelastic_with_fallback", "hydroelastic", "point"),
        doc="the tool tip is compliant hydroelastic",
    ),  # fmt: skip
    discrete_contact_approximation=Declaration(
        choices=("sap", "lagged", "similar"),
        doc="the approximations the stations support (TAMSI has no hydroelastic margin)",
    ),  # fmt: skip
    sap_near_rigid_threshold=Declaration(ge=0.0, le=1.0, doc="Drake's (SAP)"),
    contact_surface_representation=Declaration(choices=("polygon", "triangle"), doc="Drake's"),
    adjacent_bodies_collision_filters=Declaration(doc="Drake's"),
)

#: Drake's ``SimulatorConfig`` fields, declared here. The stations' Diagrams are discrete, so the
#: integrator's fields do not change a run; they are still checked before Drake sees them.
SIMULATOR_DECLARATIONS = declare_struct(
    SimulatorConfig,
    integration_scheme=Declaration(
        choices=lambda: tuple(_integration_schemes()), doc="Drake's integrator"
    ),
    max_step_size=Declaration(unit="s", gt=0.0, le=1.0, doc="Drake's"),
    accuracy=Declaration(gt=0.0, le=1.0, doc="Drake's"),
    use_error_control=Declaration(doc="Drake's"),
    start_time=Declaration(
        unit="s",
        ge=0.0,
        le=0.0,
        doc="0: a run starts at t = 0 s (its logs and duration count from there)",
    ),  # fmt: skip
    target_realtime_rate=Declaration(ge=0.0, doc="Drake's: 0 runs as fast as it can"),
    publish_every_time_step=Declaration(doc="Drake's"),
)


def _integration_schemes():
    from pydrake.systems.analysis import GetIntegrationSchemes

    return GetIntegrationSchemes()


@dataclass
class ControllerConfig:
    """The controller's rate and its joint velocity servo."""

    period: float = declared(
        0.005, unit="s", gt=0.0, le=0.1,
        rules=(Rule(lambda b, root: _whole(b.period / root.plant.time_step) >= 1,
                    lambda b, root, at: "a whole multiple of plant.time_step = "
                    f"{root.plant.time_step}"),),
        doc="the DS and servo rate (200 Hz as on the paper's robot)",
    )  # fmt: skip
    servo_bandwidth: float = declared(
        100.0, unit="rad/s", gt=0.0, le=1e4,
        doc="the velocity servo's bandwidth; joint damping Kd = 2 M_jj servo_bandwidth (Kp = 0)",
    )  # fmt: skip


def _whole(ratio: float) -> int:
    """``ratio`` as a whole number, or 0 when it is not one (to 1e-9)."""
    if not abs(ratio - round(ratio)) <= 1e-9:
        return 0
    return int(round(ratio))


@dataclass
class SurfaceMotionConfig:
    """The surface carried by a moving body (Section IV-2: the fender moved by hand): its offset is
    ``translation * s(t)`` and its rotation ``tilt_deg * s(t)`` about ``tilt_axis`` through the
    surface point, with ``s = (1 - cos(2 pi frequency (t - start))) / 2`` (0 before ``start``)."""

    translation: list[float] = declared(
        factory=lambda: [0.0, 0.0, 0.0], unit="m", size=3, ge=-1.0, le=1.0, doc="peak, world"
    )
    tilt_deg: float = declared(0.0, unit="deg", ge=-45.0, le=45.0, doc="peak")
    tilt_axis: list[float] = declared(
        factory=lambda: [1.0, 0.0, 0.0], size=3,
        rules=(Rule(lambda b, root: any(x != 0.0 for x in b.tilt_axis), "a non-zero vector"),),
        doc="world (3-D; 2-D: z)",
    )  # fmt: skip
    frequency: float = declared(
        0.1, unit="Hz", gt=0.0, le=100.0, doc="the peak comes at t = start + 1 / (2 frequency)"
    )
    start: float = declared(0.0, unit="s", ge=0.0, doc="when the motion begins")
    #: campaigns: draw the translation's direction uniformly (same magnitude)
    random_direction: bool = declared(
        False, doc="campaigns: draw the translation's direction uniformly (same magnitude)"
    )


def _within_duration(name: str) -> Rule:
    return Rule(lambda b, root: getattr(b, name) < root.duration,
                lambda b, root, at: f"< duration = {root.duration} s (the run's length)")  # fmt: skip


def _whole_periods(name: str) -> Rule:
    """A delay of whole controller periods (0 included; null: the field's default)."""

    def test(b, root):
        value = getattr(b, name)
        return value is None or value == 0.0 or _whole(value / root.controller.period) > 0

    return Rule(test, lambda b, root, at: "a whole multiple of controller.period = "
                f"{root.controller.period}")  # fmt: skip


@dataclass
class SensingConfig:
    """How the controller sees a moving surface (the true pose, or a tracker's: delayed, noisy)
    and the tool's contact force (a wrist F/T sensor's: sampled every controller period, delayed,
    noisy; ``drake_contact.systems.ForceSensor``)."""

    delay: float = declared(
        0.0, unit="s", ge=0.0, rules=(_within_duration("delay"),),
        doc="rounded to whole controller periods",
    )  # fmt: skip
    position_noise: float = declared(0.0, unit="m", ge=0.0, le=0.1, doc="per axis, per sample")
    angle_noise_deg: float = declared(0.0, unit="deg", ge=0.0, le=45.0, doc="per sample")
    use_velocity: bool = declared(True, doc="the law acts on the velocity relative to the surface")
    force_noise: float = declared(
        0.0, unit="N", ge=0.0, le=100.0, doc="per axis, per sample (Gaussian)"
    )
    force_delay: float | None = declared(
        None, unit="s", ge=0.0,
        rules=(
            Rule(lambda b, root: b.force_delay is None or b.force_delay < root.duration,
                 lambda b, root, at: f"< duration = {root.duration} s (the run's length)"),
            _whole_periods("force_delay"),
        ),
        doc="a whole number of controller periods; null: one period (a command computed from a "
        "reading is a tick late on every robot), written as that number at load",
    )  # fmt: skip


def _low_high(name: str) -> Rule:
    def test(b, root):
        value = getattr(b, name)
        return value is None or value[0] <= value[1]

    return Rule(test, "[low, high], low <= high")


@dataclass
class ForceDesignContact:
    """One box of contacts the tool may have; a field left null is the scenario's own."""

    modulus: list[float] | None = declared(
        None, unit="Pa", size=2, ge=1e4, le=1e12, rules=(_low_high("modulus"),),
        doc="[low, high]: the tool tip's hydroelastic modulus (press curves of the station's "
        "tool; as contact.hydroelastic_modulus)",
    )  # fmt: skip
    dissipation: list[float] | None = declared(
        None, unit="s/m", size=2, ge=0.0, le=1e4, rules=(_low_high("dissipation"),),
        doc='[low, high]: Hunt-Crossley dissipation ("lagged", "similar")',
    )  # fmt: skip
    relaxation_time: list[float] | None = declared(
        None, unit="s", size=2, ge=0.0, le=10.0, rules=(_low_high("relaxation_time"),),
        doc="[low, high]: SAP's linear dissipation",
    )  # fmt: skip


@dataclass
class ForceDesignConfig:
    """What the force row is designed for (``law.force_design``): the contacts the tool may have
    and the sensor that reads them. With this block the row's gains, filter, detection level,
    release level, lift speed and departure lead are derived at load, and a different value
    written beside it in ``modulation`` is refused; a field left null takes the scenario's own
    (``contact``, ``sensing``), so an empty block designs for exactly what is simulated."""

    contacts: list[ForceDesignContact] | None = declared(
        None,
        doc="the contacts, their union: each a box of modulus, dissipation and relaxation time "
        "(null: one box, the scenario's own contact)",
    )  # fmt: skip
    force_noise: float | None = declared(
        None, unit="N", ge=0.0, le=100.0,
        doc="the sensor's noise, per axis, per reading (null: sensing.force_noise)",
    )  # fmt: skip
    force_delay: float | None = declared(
        None, unit="s", ge=0.0, le=1.0, rules=(_whole_periods("force_delay"),),
        doc="the latest reading, whole controller periods (null: sensing.force_delay)",
    )  # fmt: skip
    peak_ratio: float = declared(
        1.5, gt=1.0, le=100.0,
        doc="the touch's force peak allowed, over contact_force (> 1: the held force itself "
        "is 1)",
    )  # fmt: skip
    stiffness_margin: float = declared(
        2.0, ge=1.0, le=100.0, doc="stable up to this times the stiffest contact"
    )
    delay_margin_ticks: int = declared(
        1, ge=0, le=MAX_DELAY_TICKS,
        doc="... and with this many more controller ticks of delay (the loop is checked at "
        "most MAX_DELAY_TICKS late)",
    )  # fmt: skip


@dataclass
class PushConfig:
    """A push on the end effector: ``force`` (N, world) on the tool during [start, start + duration)."""

    force: list[float] = declared(
        factory=lambda: [0.0, 0.0, 0.0], unit="N", size=3, ge=-500.0, le=500.0,
        doc="world: on the tool",
    )  # fmt: skip
    start: float = declared(
        0.0, unit="s", ge=0.0,
        rules=(Rule(lambda b, root: b.start < root.duration,
                    lambda b, root, at: f"< duration = {root.duration} s (the push begins within "
                    "the run)"),),
        doc="when the push begins (within the run)",
    )  # fmt: skip
    duration: float = declared(
        0.0, unit="s", ge=0.0,
        rules=(Rule(lambda b, root: b.start + b.duration <= root.duration,
                    lambda b, root, at: f"<= {root.duration - b.start:g} s: the push ends within "
                    f"the run (push.start + push.duration <= duration = {root.duration} s)"),),
        doc="how long it lasts (it ends within the run)",
    )  # fmt: skip
    random_direction: bool = declared(
        False, doc="campaigns: draw the force's direction uniformly (same magnitude)"
    )


@dataclass
class EndingConfig:
    """When a run stops before ``duration`` (its upper bound): once its task has ended
    (``run.ending``). The metrics measure the task up to that instant either way."""

    enabled: bool = declared(
        True, doc="false: simulate the whole duration (the same metrics, longer logs)"
    )
    check_ticks: int = declared(
        10, ge=1, le=100_000, doc="controller ticks between two checks of the end"
    )
    clearance: float = declared(
        5e-3, unit="m", gt=0.0, le=1.0,
        doc="a departed (or baseline) tool's predicted free path must stay this far above the "
        "true surface: room for the arm's lag behind the ideal DS and for the path's sampling "
        "at the ticks",
    )  # fmt: skip
    rest_speed: float = declared(
        1e-3, unit="m/s", gt=0.0, le=1.0,
        doc="below it, at every plant step, the tool is at rest",
    )  # fmt: skip
    rest_time: float = declared(
        0.5, unit="s", gt=0.0, doc="how long the tool rests, phase and contact unchanged"
    )


def _steps(root) -> float:
    return root.duration / root.plant.time_step


@dataclass
class SafetyConfig:
    """The controller side's rules on a robot (``drake-contact hardware control``): what it sends,
    and when it stops sending (``hardware.safety``; each rule has a fault-injection test)."""

    start_guard: float = declared(
        0.5, unit="s", gt=0.0,
        doc="nothing is sent before the first status, nor within this long after it: the real "
        "driver aborts on a command within its --start_command_guard (0.25 s by default)",
    )  # fmt: skip
    start_tolerance: float = declared(
        0.005, unit="m", gt=0.0,
        doc="the measured tool tip farther than this from initial_position (or its axis farther "
        "than start_angle_tolerance_deg from the start's): the start is refused",
    )  # fmt: skip
    start_angle_tolerance_deg: float = declared(
        3.0, unit="deg", gt=0.0, le=180.0, doc="see start_tolerance"
    )
    approach: bool = declared(
        False,
        doc="true: a start off the scenario's is first approached, in joint space at no more "
        "than approach_speed on any joint, instead of refused",
    )  # fmt: skip
    approach_speed: float = declared(0.1, unit="rad/s", gt=0.0, doc="see approach")
    joint_velocity_fraction: float = declared(
        1.0, gt=0.0, le=1.0,
        doc="each tick's commanded joint step stays within this fraction of the joint velocity "
        "limits times the period (from the last command sent)",
    )  # fmt: skip
    ext_torque_limit: float = declared(
        60.0, unit="N m", gt=0.0,
        doc="the driver's external-torque stop (--ext_trq_limit), scaled per joint by "
        "hardware.safety.EXT_TORQUE_SCALE; the commanded torque stays within torque_fraction "
        "of it",
    )  # fmt: skip
    torque_fraction: float = declared(0.5, gt=0.0, lt=1.0, doc="see ext_torque_limit")
    status_timeout_periods: int = declared(
        5, gt=0,
        doc="no fresh status (missing, or with a time not after the last one's) for more than "
        "this many periods: the controller holds the last measured position, stops the task "
        "and says so",
    )  # fmt: skip


@dataclass
class StationServoDriver:
    """A robot-side driver (``model_drivers``, tag ``!StationServoDriver``): the station's own joint
    velocity servo and inverse-dynamics feed-forward (``controllers.AddJointServo``'s) behind the
    iiwa's LCM messages, in place of Drake's ``IiwaDriver``. It realizes each ``IIWA_COMMAND``
    relative to the status it answers (the command's ``utime``), publishes ``IIWA_STATUS`` every
    ``lcm_status_period`` and the contact's joint torques low-passed by ``ext_joint_filter_tau``
    (s) as the external torques, as the iiwa's simulated driver does."""

    lcm_bus: str = "default"
    lcm_status_period: float = 0.005  # s: the status period; the controller's period
    ext_joint_filter_tau: float = 0.01  # s, > 0
    servo_bandwidth: float | None = None  # rad/s, > 0; None: controller.servo_bandwidth


@dataclass
class HardwareConfig:
    """The LCM channels and rates beside Drake's own driver blocks (``lcm_buses``,
    ``model_drivers``) for ``drake-contact hardware sim`` (the robot side) and ``hardware
    control`` (the controller side)."""

    force_channel: str = declared(
        "FT_SENSOR",
        doc="the wrist F/T sensor's channel (lcmt_force_torque: the contact force on the tool in "
        "the tool mount's frame, N), on the arm driver's bus",
    )  # fmt: skip
    force_period: float = declared(
        0.001, unit="s", gt=0.0,
        rules=(Rule(lambda b, root: b.force_period <= root.controller.period,
                    lambda b, root, at: f"<= controller.period = {root.controller.period:g} s "
                    "(the controller reads a fresh force every tick)"),),
        doc="the simulated F/T sensor's publishing period, at most the controller's",
    )  # fmt: skip
    force: str = declared(
        "channel", choices=("channel", "torque_external"),
        doc='where the controller\'s measured wrist force comes from: "channel" (the F/T '
        'channel) or "torque_external" (pinv(J^T) tau_ext of the status\'s external joint '
        "torques)",
    )  # fmt: skip
    closes_on: str = declared(
        "measured", choices=("measured", "commanded"),
        doc='what the controller side closes its DS and DiffIK on: "measured" (the status\'s '
        "joint positions and velocities: a robot side that realizes each command from the status "
        'it answers, as the station\'s servo does) or "commanded" (its own last command sent and '
        "its rate: a position-servoed robot that tracks the commands, as Drake's IiwaDriver and "
        "FRI's joint position mode do); the wrist force is measured either way",
    )  # fmt: skip
    contact_force_floor: float | None = declared(
        None, unit="N", ge=0.0,
        doc="the analysis counts a contact where the measured normal force exceeds this (null: "
        "1e-12 N without force noise, else 5 sensing.force_noise)",
    )  # fmt: skip
    realtime_rate: float = declared(1.0, gt=0.0, doc="the robot side's pace (1: real time)")
    controller_cpu: int | None = declared(
        None, ge=0,
        doc="the CPU the controller side's process runs on (os.sched_setaffinity; null: wherever "
        "the kernel puts it): a loop that answers each status within a period is not moved "
        "between CPUs nor shares one with the robot side (robot_cpu)",
    )  # fmt: skip
    controller_priority: int | None = declared(
        None, ge=1, le=99,
        doc="the controller side's real-time priority (SCHED_FIFO, 1-99; null: the default "
        "scheduler); setting it needs the right to (root, or CAP_SYS_NICE)",
    )  # fmt: skip
    robot_cpu: int | None = declared(
        None, ge=0,
        doc="the CPU the simulated robot side runs on (null: wherever the kernel puts it)",
    )  # fmt: skip
    robot_start: list[float] | None = declared(
        None, unit="m", rules=(_of_dim("robot_start"),),
        doc="where the simulated robot's tool tip starts (null: initial_position), held normal "
        "to the surface: a start the controller must refuse or approach",
    )  # fmt: skip
    safety: SafetyConfig = declared(
        factory=SafetyConfig, doc="the controller side's rules on a robot"
    )


@dataclass
class Scenario:
    name: str = declared(
        "custom",
        rules=(Rule(_is_identifier, "an identifier (letters, digits and _, not starting with a "
                    "digit): it names the output folder out/NAME"),),
        doc="the scenario's name: its output folder (out/NAME) and its tables' label",
    )  # fmt: skip
    station: str = declared(
        "planar", choices=lambda: tuple(_registry().station_names()),
        doc='a registered station: "planar", "iiwa", "ur5e", ...',
    )  # fmt: skip
    description: str = declared("", doc="what the scenario does, in a paragraph")
    modulation: ModulationConfig = declared(factory=ModulationConfig, doc="the law's parameters")
    surface: SurfaceConfig = declared(factory=SurfaceConfig, doc="the surface the law believes in")
    nominal: NominalConfig = declared(factory=NominalConfig, doc="the nominal DS")
    plant: MultibodyPlantConfig = declared(
        factory=default_plant_config,
        doc="Drake's own plant config, applied as is (AddMultibodyPlant); see "
        "default_plant_config for what the stations simulate",
    )  # fmt: skip
    simulator: SimulatorConfig = declared(
        factory=SimulatorConfig,
        doc="Drake's own simulator config (ApplySimulatorConfig wherever a run's Simulator is "
        "made). The stations' Diagrams have no continuous state, so its integrator fields do not "
        "matter",
    )  # fmt: skip
    gravity: list[float] = declared(
        factory=lambda: [0.0, -9.81, 0.0], unit="m/s^2", size=3, ge=-30.0, le=30.0,
        doc="world frame; each component within 3 g (the arms hold their own weight there)",
    )  # fmt: skip
    contact: ContactConfig = declared(factory=ContactConfig, doc="the tool tip's contact")
    controller: ControllerConfig = declared(factory=ControllerConfig, doc="its rate and servo")
    initial_position: list[float] = declared(
        factory=lambda: [0.0, 0.3], unit="m", rules=(_of_dim("initial_position"),),
        doc="the tool's start",
    )  # fmt: skip
    initial_velocity: list[float] | None = declared(
        None, unit="m/s", ge=-10.0, le=10.0, rules=(_of_dim("initial_velocity"),),
        doc="the start's velocity (null: at rest)",
    )  # fmt: skip
    initial_position_range: list[float] | None = declared(
        None, unit="m", ge=0.0, le=10.0, rules=(_of_dim("initial_position_range"),),
        doc="campaigns draw initial positions uniformly in initial_position +- this (per axis)",
    )  # fmt: skip
    initial_position_draw: str = declared(
        "box", choices=("box", "feasible"),
        doc='campaigns: "box" draws starts uniformly in the box; "feasible" redraws a start '
        "until the whole task is feasible from it (studies.reach.draw_start; a station that "
        "supports reach, on a plane)",
    )  # fmt: skip
    surface_offset: float = declared(
        0.0, unit="m", ge=-10.0, le=10.0,
        doc="where the true surface is, along the normal, from the plane the law believes in "
        "(Proposition 4's eta; 0 = known surface). The law always uses surface",
    )  # fmt: skip
    surface_offset_range: list[float] | None = declared(
        None, unit="m", size=2, ge=-10.0, le=10.0,
        rules=(Rule(lambda b, root: b.surface_offset_range is None
                    or b.surface_offset_range[0] <= b.surface_offset_range[1],
                    "[low, high], low <= high"),),
        doc="campaigns draw surface_offset uniformly in [low, high]",
    )  # fmt: skip
    contact_point: list[float] | None = declared(
        None, unit="m", rules=(_of_dim("contact_point"),),
        doc="x^c, where to touch (on the surface the law believes in; world frame, as x^l and "
        "x^s)",
    )  # fmt: skip
    leave_point: list[float] | None = declared(
        None, unit="m", rules=(_of_dim("leave_point"),), doc="x^l, where to leave (Scenario 1)"
    )
    stop_point: list[float] | None = declared(
        None, unit="m", rules=(_of_dim("stop_point"),),
        doc="x^s, where to stop (Scenario 2; x^l or x^s)",
    )  # fmt: skip
    surface_motion: SurfaceMotionConfig | None = declared(
        None, doc="the surface carried by a moving body"
    )
    sensing: SensingConfig = declared(factory=SensingConfig, doc="what the controller measures")
    force_design: ForceDesignConfig | None = declared(
        None,
        derives=tuple(f"modulation.{name}" for name in FORCE_DESIGN_FIELDS),
        doc="the contacts and sensor the force row is designed for: its gains, filter, "
        "detection and release levels, lift speed and departure lead are derived from them at "
        "load (null: the gains as written in modulation)",
    )  # fmt: skip
    push: PushConfig | None = declared(None, doc="a push on the tool")
    fender: FenderConfig | None = declared(
        None,
        doc="set-up 2: a bumpy fender is the true surface, the law's is the plane through its "
        "markers",
    )  # fmt: skip
    tilt_deg: float = declared(
        0.0, unit="deg", ge=-90.0, le=90.0,
        doc="rotates the whole task (surface, task points, start, nominal DS) about the surface "
        "point: about z for the planar station, about the world x axis for the iiwa. Gravity "
        "stays. Applied at load; the resolved scenario holds the rotated values and "
        "tilt_deg = 0",
    )  # fmt: skip
    duration: float = declared(
        8.0, unit="s", gt=0.0,
        rules=(Rule(lambda b, root: _steps(root) <= MAX_PLANT_STEPS,
                    lambda b, root, at: f"at most {MAX_PLANT_STEPS} plant steps (MAX_PLANT_STEPS): "
                    f"duration / plant.time_step = {_steps(root):.4g} steps"),),
        doc="the longest the run simulates (ending may stop it sooner); at most MAX_PLANT_STEPS "
        "plant steps",
    )  # fmt: skip
    ending: EndingConfig = declared(factory=EndingConfig, doc="when a run ends before duration")
    seed: int = declared(
        0, ge=0, le=2**32 - 1,
        doc="the random streams' seed (sensor and marker noise; a trial has its own)",
    )  # fmt: skip
    paper: str | None = declared(
        None, choices=lambda: tuple(_paper()),
        doc="the row of the paper's tables this task reproduces (a key of scenario.paper.PAPER): "
        "its values are the paper column beside ours. null when the paper has no such task",
    )  # fmt: skip
    #: Drake's LCM buses, ``{name: DrakeLcmParams}`` (``ApplyLcmBusConfig``), for the hardware
    #: commands; the default bus is LCM's default URL.
    lcm_buses: dict[str, DrakeLcmParams] = field(
        default_factory=lambda: {"default": DrakeLcmParams()}
    )
    #: Drake's driver configs by model instance (``ApplyDriverConfigs``): the arm's
    #: ``IiwaDriver`` on the robot side, whose ``lcm_bus`` the controller side uses too. Empty:
    #: the station's own (its registry entry's ``drivers``), written beside a hardware run.
    model_drivers: dict[str, StationServoDriver | IiwaDriver] = field(default_factory=dict)
    hardware: HardwareConfig = field(default_factory=HardwareConfig)

    def __eq__(self, other):
        # Drake's config structs compare by identity: two scenarios are equal when they dump the
        # same (every field, Drake's included).
        if other.__class__ is not self.__class__:
            return NotImplemented
        return yaml_dump_typed(self) == yaml_dump_typed(other)


def _paper():
    from drake_contact.scenario.paper import PAPER

    return PAPER


#: Named sets of contact properties. "elastic" lets an unmodulated impact bounce; "damped" is the
#: dissipative contact most simulations default to. ``drake-contact restitution`` measures the
#: restitution each gives in a free drop.
CONTACT_PRESETS = {
    "elastic": dict(hunt_crossley_dissipation=0.0, relaxation_time=0.0),
    "damped": dict(hunt_crossley_dissipation=50.0, relaxation_time=0.1),
}
