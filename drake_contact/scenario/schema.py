"""The typed scenario: every block a run needs, as dataclasses that embed Drake's own config structs
(``MultibodyPlantConfig``, ``SimulatorConfig``), loaded and dumped with ``pydrake.common.yaml``."""

from dataclasses import dataclass, field

from pydrake.common.yaml import yaml_dump_typed
from pydrake.lcm import DrakeLcmParams
from pydrake.manipulation import IiwaDriver
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig


@dataclass
class ModulationConfig:
    """The law's parameters (``drake_contact.law.ModulationParams``) and the M = I switch."""

    enabled: bool = True  # False: run the baseline instead of the law
    baseline: str = "identity"  # when enabled is false: a registered baseline (registry.py)
    rho: float = 0.1  # m: the transition region's depth (Eq 3); Proposition 1's with normal_limits
    sigma: float = 0.01  # m: the length over which the modulation fades beyond rho (Eq 3)
    omega: float = 10.0  # 1/s: the normal law's rate (Eqs 4, 12-14) and Eq 6's; see normal_limits
    v: float = 0.01  # m/s, > 0: the inelastic law's velocity offset (Eqs 12-13); -delta for Eq 16
    delta: float = -0.02  # m/s, <= 0: the bound on the normal velocity at the touch (Eq 11)
    elastic: bool = False  # true: Theorem 1's law (Eq 4); false: Theorem 2's (Eqs 12-14)
    #: "attractor": Eq 6 (the tangential rows steer to x^c, then to Eq 8's or Eq 9's x*);
    #: "normal_only": Eq 7 (the nominal DS's own tangential motion).
    tangential: str = "attractor"
    #: "latch": a latched departure at x^l (docs/theory/departure.md); "bump": Eq 10 alone.
    departure: str = "latch"
    Sigma: list[list[float]] | None = None  # Eq 10, d x d; None = identity
    #: m, >= 0: the position latch: CONTACT when xn <= contact_tolerance (see contact_detection).
    contact_tolerance: float = 0.0
    #: m, >= 0: without a force row, the penetration the position law holds once in contact.
    contact_depth: float = 0.0
    #: m, >= 0, < rho, or None: Proposition 4 at every entry (``ModulationParams.eta_bar``): an
    #: entry faster than delta takes Eq 16's omega of its own state, so vn reaches delta eta_bar
    #: above the believed surface (v must be -delta). None: omega is fixed (Theorem 2).
    eta_bar: float | None = None
    #: m/s^2, > 0, or None: caps Eq 16's omega so the entry's deceleration stays within it;
    #: derived from normal_limits' an_max when those are set.
    entry_acceleration_limit: float | None = None
    #: [vn_max (m/s), an_max (m/s^2)]: the arm's normal velocity and acceleration limits over the
    #: task (``drake-contact reach``, ``studies.arm_limits.ArmNormalLimits``). When set, rho and omega are
    #: derived from them by Proposition 1 (ERRATA item 1) at load, and the dump shows both.
    normal_limits: list[float] | None = None
    #: m: STOPPED latches within stop_tolerance of x^s across the surface's normal, with the
    #: tool slower than stop_speed (m/s).
    stop_tolerance: float = 2e-3
    stop_speed: float = 5e-3
    #: m, >= 0 (beyond the paper, docs/theory/approach.md): the approach's band acts on the height
    #: above a plane this far below the surface, so the touch is near delta in bounded time.
    approach_depth: float = 0.0
    #: N, >= 0: the normal force the force row holds in contact, from the measured force, while
    #: the tool is loaded (0: the paper's law; docs/theory/force-row.md).
    contact_force: float = 0.0
    #: m/s^2 per N, > 0: the force row's gain g (derived with a force_design block).
    force_gain: float = 9e-3
    #: 1/s, >= 0: its velocity feedback c (derived with force_design: the commanded normal
    #: velocity g (F - F_d) / c is reached in one tick).
    force_damping: float = 30.0
    force_rate_time: float = 0.0  # s, >= 0: its rate time tau of the filtered force
    #: s, >= 0: depart when x + lead xdot reaches x^l (0: the paper), so that a preloaded tool,
    #: which takes that long to unload, lifts off at x^l (derived with force_design).
    departure_lead: float = 0.0
    #: m/s, > 0, or None: in contact the tangential attractor slides no faster (None: Eq 6).
    slide_speed: float | None = None
    #: Beyond the paper: at the contact latch the law (and the nominal's target) moves onto the
    #: surface the touch found (false: the believed surface throughout).
    anchor_at_touch: bool = False
    #: Beyond the paper: "position" (the paper: CONTACT when xn <= contact_tolerance), "force"
    #: (when the sensed normal force reaches contact_detection_force, N) or "either".
    contact_detection: str = "position"
    #: N, > 0: the force latch's level, and the force below which the tool counts as unloaded
    #: (the force row then gives way to the approach's band): below every preload, above a
    #: sensor's noise.
    contact_detection_force: float = 0.1
    #: rad/s, > 0, or None: the sensed force's low-pass w^2 / (s + w)^2; its rate is the
    #: filter's (derived with force_design; None: the raw reading).
    force_filter_bandwidth: float | None = None
    #: m/s^2 per N s, >= 0: the force row's integral gain (derived with force_design).
    force_integral_gain: float = 0.0
    #: s, > 0, or None (beyond the paper): the force row's damping acts on the normal velocity
    #: relative to the surface's, estimated as the tool's own while loaded, low-passed over this
    #: time (``law.force_filter.ForceReading``); None: on the absolute normal velocity.
    force_washout_time: float | None = None
    #: m/s, > 0, or None: the normal speed at which a departing tool is lifted off while still
    #: loaded (derived with force_design; None: the force row unloads it toward -contact_force).
    lift_speed: float | None = None
    #: N, >= 0, or None: a departing tool is lifted while its reading is above this (derived
    #: with force_design: the filtered noise's 5 sigma; None: contact_detection_force).
    release_force: float | None = None


@dataclass
class SurfaceConfig:
    """A plane (``normal``, ``point`` on it) or a curved surface: a sphere or a cylinder of
    ``radius`` about ``point`` (the centre; for a cylinder a point of its ``axis``). In 2-D both
    curved shapes are a circle; ``normal`` then only fixes the dimension."""

    shape: str = "plane"  # a registered surface shape: "plane", "sphere", "cylinder", ...
    #: The plane's outward normal (normalised; it points into free space). For a curved shape
    #: it only fixes the dimension.
    normal: list[float] = field(default_factory=lambda: [0.0, 1.0])
    #: m: a point of the plane; a sphere's centre, a point of a cylinder's axis.
    point: list[float] = field(default_factory=lambda: [0.0, 0.0])
    radius: float = 0.0  # m, curved shapes
    axis: list[float] | None = None  # cylinder axis (3-D)
    #: The physical surface's collision geometry: "box" (the model file's table top / plate, or
    #: the curved body itself) or "halfspace" (a rigid ``HalfSpace`` through its top face that
    #: touches the tool only; planes only): the same contact on the top face, a faster plant step
    #: with the tip in contact (``drake-contact bench station`` times both).
    collision_geometry: str = "box"


@dataclass
class FenderConfig:
    """Set-up 2 (Section IV): the TRUE surface is the bumpy panel ``drake_contact.law.surfaces.FENDER``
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

    #: D and K: the damping (1/s) and stiffness (1/s^2) matrices, d x d, world frame (with
    #: form: paper, the derived ones).
    D: list[list[float]] = field(default_factory=lambda: [[1.0, 0.0], [0.0, 1.0]])
    K: list[list[float]] = field(default_factory=lambda: [[1.0, 0.0], [0.0, 1.0]])
    target: list[float] = field(default_factory=lambda: [0.0, 0.0])  # m: x^t, the DS's target
    time_scale: float = 1.0  # c: f = -c D xdot - c^2 K (x - target), all speeds times c
    #: "matrices": D and K as written. "paper": Section IV's DS (``nominal.PAPER_D``,
    #: ``PAPER_K``, in ``nominal.paper_frame`` of the surface normal, the start and the target),
    #: time-scaled at load so that its path from ``initial_position`` down to the transition
    #: region peaks at ``peak_speed`` (m/s) or ``peak_acceleration`` (m/s^2), whichever binds
    #: (``nominal.fitted_time_scale``); D and K are then the derived ones, which is what
    #: ``scenario.yaml`` records (``time_scale`` still multiplies them). 3-D scenarios only.
    form: str = "matrices"
    peak_speed: float | None = None  # m/s: with form: paper, the path's peak tool speed
    peak_acceleration: float | None = None  # m/s^2: with form: paper, its peak acceleration


@dataclass
class ContactConfig:
    """The compliant hydroelastic contact between the tool tip and the (rigid) surface.

    ``preset`` names a set of dissipation values (``CONTACT_PRESETS``); a field it sets that is left
    ``None`` takes the preset's value when the scenario is resolved (``resolve_contact``), so a
    loaded scenario holds, and dumps, the numbers that are simulated. A value written beside a
    named preset that differs from the preset's is an error: ``preset: custom`` takes the fields as
    written (a field left out is then 0).
    """

    preset: str = "elastic"  # a name of CONTACT_PRESETS ("elastic", "damped") or "custom"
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
    """The controller's rate and its joint velocity servo."""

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
    start: float = 0.0  # s: when the motion begins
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
    #: s, a whole number of controller periods; None: one period (a command computed from a
    #: reading is a tick late on every robot), written as that number at load.
    force_delay: float | None = None


@dataclass
class ForceDesignContact:
    """One box of contacts the tool may have; a field left None is the scenario's own."""

    #: Pa, [low, high]: the tool tip's hydroelastic modulus (press curves of the station's tool).
    modulus: list[float] | None = None
    dissipation: list[float] | None = None  # s/m, [low, high]: Hunt-Crossley ("lagged", "similar")
    relaxation_time: list[float] | None = None  # s, [low, high]: SAP's linear dissipation


@dataclass
class ForceDesignConfig:
    """What the force row is designed for (``law.force_design``): the contacts the tool may have
    and the sensor that reads them. With this block the row's gains, filter, detection level,
    release level, lift speed and departure lead are derived at load, and a different value
    written beside it in ``modulation`` is refused; a field left None takes the scenario's own
    (``contact``, ``sensing``), so an empty block designs for exactly what is simulated."""

    #: The contacts, their union: each a box of modulus, dissipation and relaxation time
    #: (None: one box, the scenario's own contact).
    contacts: list[ForceDesignContact] | None = None
    force_noise: float | None = None  # N, per axis, per reading
    force_delay: float | None = None  # s, the latest reading (whole controller periods)
    peak_ratio: float = 1.5  # the touch's force peak allowed, over contact_force
    stiffness_margin: float = 2.0  # stable up to this times the stiffest contact
    delay_margin_ticks: int = 1  # ... and with this many more ticks of delay


@dataclass
class PushConfig:
    """A push on the end effector: ``force`` (N, world) on the tool during [start, start + duration)."""

    force: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # N, world: on the tool
    start: float = 0.0  # s: when the push begins
    duration: float = 0.0  # s: how long it lasts
    #: campaigns: draw the force's direction uniformly (same magnitude)
    random_direction: bool = False


@dataclass
class EndingConfig:
    """When a run stops before ``duration`` (its upper bound): once its task has ended
    (``run.ending``). The metrics measure the task up to that instant either way."""

    enabled: bool = True  # false: simulate the whole duration (the same metrics, longer logs)
    check_ticks: int = 10  # controller ticks between two checks of the end
    #: m: a departed (or baseline) tool's predicted free path must stay this far above the true
    #: surface: room for the arm's lag behind the ideal DS and for the path's sampling at the ticks
    clearance: float = 5e-3
    rest_speed: float = 1e-3  # m/s: below it, at every plant step, the tool is at rest
    rest_time: float = 0.5  # s: how long the tool rests, phase and contact unchanged


@dataclass
class SafetyConfig:
    """The controller side's rules on a robot (``drake-contact hardware control``): what it sends,
    and when it stops sending (``hardware.safety``; each rule has a fault-injection test)."""

    #: s, > 0: nothing is sent before the first status, nor within this long after it: the real
    #: driver aborts on a command within its ``--start_command_guard`` (0.25 s by default).
    start_guard: float = 0.5
    #: m, > 0: the measured tool tip farther than this from ``initial_position`` (or its axis
    #: farther than start_angle_tolerance_deg from the start's): the start is refused.
    start_tolerance: float = 0.005
    start_angle_tolerance_deg: float = 3.0  # deg, > 0
    #: true: a start off the scenario's is first approached, in joint space at no more than
    #: approach_speed (rad/s) on any joint, instead of refused.
    approach: bool = False
    approach_speed: float = 0.1  # rad/s, > 0
    #: (0, 1]: each tick's commanded joint step stays within this fraction of the joint velocity
    #: limits times the period (from the last command sent).
    joint_velocity_fraction: float = 1.0
    #: N m, > 0: the driver's external-torque stop (``--ext_trq_limit``), scaled per joint by
    #: ``hardware.safety.EXT_TORQUE_SCALE``; the commanded torque stays within torque_fraction of it.
    ext_torque_limit: float = 60.0
    torque_fraction: float = 0.5  # (0, 1)
    #: > 0: no fresh status (missing, or with a time not after the last one's) for more than this
    #: many periods: the controller holds the last measured position, stops the task and says so.
    status_timeout_periods: int = 5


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

    #: The wrist F/T sensor's channel (``lcmt_force_torque``: the contact force on the tool in
    #: the tool mount's frame, N), on the arm driver's bus.
    force_channel: str = "FT_SENSOR"
    force_period: float = 0.001  # s, > 0: the simulated F/T sensor's publishing period
    #: Where the controller's measured wrist force comes from: "channel" (the F/T channel) or
    #: "torque_external" (``pinv(J^T) tau_ext`` of the status's external joint torques).
    force: str = "channel"
    #: N, >= 0, or None: the analysis counts a contact where the measured normal force exceeds
    #: this (None: 1e-12 N without force noise, else 5 sensing.force_noise).
    contact_force_floor: float | None = None
    realtime_rate: float = 1.0  # > 0: the robot side's pace (1: real time)
    #: m, or None: where the simulated robot's tool tip starts (None: initial_position), held
    #: normal to the surface: a start the controller must refuse or approach.
    robot_start: list[float] | None = None
    safety: SafetyConfig = field(default_factory=SafetyConfig)


@dataclass
class Scenario:
    name: str = "custom"  # the scenario's name: its output folder (out/NAME) and its tables' label
    station: str = "planar"  # a registered station: "planar", "iiwa", "ur5e", ...
    description: str = ""  # what the scenario does, in a paragraph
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
    initial_position: list[float] = field(default_factory=lambda: [0.0, 0.3])  # m: the tool's start
    initial_velocity: list[float] | None = None  # m/s: the start's velocity (None: at rest)
    #: m: campaigns draw initial positions uniformly in initial_position +- this (per axis).
    initial_position_range: list[float] | None = None
    #: campaigns: "box" draws starts uniformly in the box; "feasible" redraws a start until the
    #: whole task is feasible from it (``studies.reach.draw_start``; a station that supports reach, on a plane).
    initial_position_draw: str = "box"
    #: m: where the true surface is, along the normal, from the plane the law believes in
    #: (Proposition 4's eta; 0 = known surface). The law always uses ``surface``.
    surface_offset: float = 0.0
    #: m: campaigns draw surface_offset uniformly in [low, high].
    surface_offset_range: list[float] | None = None
    #: m: x^c, where to touch (on the surface the law believes in; world frame, as x^l and x^s).
    contact_point: list[float] | None = None
    leave_point: list[float] | None = None  # m: x^l, where to leave (Scenario 1)
    stop_point: list[float] | None = None  # m: x^s, where to stop (Scenario 2; x^l or x^s)
    surface_motion: SurfaceMotionConfig | None = None
    sensing: SensingConfig = field(default_factory=SensingConfig)
    #: The contacts and sensor the force row is designed for (derives its gains; None: the
    #: gains as written in ``modulation``).
    force_design: ForceDesignConfig | None = None
    push: PushConfig | None = None
    #: Set-up 2: a bumpy fender is the true surface, the law's is the plane through its markers.
    fender: FenderConfig | None = None
    #: deg: rotates the whole task (surface, task points, start, nominal DS) about the surface
    #: point: about z for the planar station, about the world x axis for the iiwa. Gravity stays.
    #: Applied at load; the resolved scenario holds the rotated values and tilt_deg = 0.
    tilt_deg: float = 0.0
    duration: float = 8.0  # s: the longest the run simulates (``ending`` may stop it sooner)
    ending: EndingConfig = field(default_factory=EndingConfig)
    seed: int = 0  # the random streams' seed (sensor and marker noise; a trial has its own)
    #: The row of the paper's tables this task reproduces (a key of ``scenario.paper.PAPER``): its
    #: values are the paper column beside ours. None when the paper has no such task.
    paper: str | None = None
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


#: Named sets of contact properties. "elastic" lets an unmodulated impact bounce; "damped" is the
#: dissipative contact most simulations default to. ``drake-contact restitution`` measures the
#: restitution each gives in a free drop.
CONTACT_PRESETS = {
    "elastic": dict(hunt_crossley_dissipation=0.0, relaxation_time=0.0),
    "damped": dict(hunt_crossley_dissipation=50.0, relaxation_time=0.1),
}
