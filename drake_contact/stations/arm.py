"""What every arm station shares: the arm and its contact tool in the station's plant (one builder
for every arm), its velocity servo, the contact controller closed on it
(``controllers.AddContactControlLoop``), and the initial state with the tool normal to the surface.

An arm is an ``ArmModel`` (its model file, frames, joint actuators and nominal posture); a station
is one ``ArmModel`` and a registry entry (``stations.iiwa``, ``stations.ur5e``)."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import DiagramBuilder

from drake_contact import checks as _v
from drake_contact import registry
from drake_contact.controllers import (
    JOINT_CENTERING_GAIN,
    AddContactControlLoop,
    MakeControlPlant,
    MakeToolDiffIK,
    SetContactControlLoopState,
    SetVelocityServoGains,
    SolveToolIK,
    mass_matrix_diagonal,
)
from drake_contact.scenario import (
    ContactConfig,
    FenderConfig,
    SurfaceConfig,
    SurfaceMotionConfig,
    surface_normal_at,
)
from drake_contact.stations.plant import AddStationPlant, ApplyContactProperties
from drake_contact.stations.station import FinishStation, Station
from drake_contact.stations.surfaces import SURFACE, AddSurfaceModel
from drake_contact.stations.wiring import FORCE_SENSOR_STREAM, ConnectModulatedDS, DsBlocks
from drake_contact.systems.frame_state import FrameKinematics
from drake_contact.systems.tool_pose_command import turned_to_normal

#: The contact tool's model instance, and the frame of it that tracks the DS (its +z points into
#: the surface, along -normal).
TOOL = "contact_tool"
TIP_FRAME = "tool_tip"


@dataclass(frozen=True, eq=False)
class ArmModel:
    """An arm carrying the contact tool: ``model_file`` (in ``models/``) adds the model instance
    ``instance``, welded to the world at ``base_frame``, the tool welded at ``flange_frame``;
    ``joint_actuators`` name its joints' actuators in order; ``nominal_posture`` (rad) is the IK
    seed, DiffIK's null-space target and the posture of the servo's gains."""

    instance: str
    model_file: str
    base_frame: str
    flange_frame: str
    joint_actuators: tuple[str, ...]
    nominal_posture: np.ndarray
    #: 1/s: DiffIK's null-space pull toward the nominal posture (a redundant arm only).
    joint_centering_gain: float = JOINT_CENTERING_GAIN


def AddArmWithTool(plant, arm: ArmModel):
    """``arm`` (its model file of ``models/``) with its base frame welded to the world and
    drake_contact's contact tool welded to its flange, in ``plant``; returns ``(parser, arm
    instance, tool instance)``."""
    from drake_contact.resources import AddPackageModel, MakeParser

    parser = MakeParser(plant)
    (arm_instance,) = AddPackageModel(parser, arm.model_file)
    (tool,) = AddPackageModel(parser, "contact_tool.sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(arm.base_frame, arm_instance))
    plant.WeldFrames(
        plant.GetFrameByName(arm.flange_frame, arm_instance),
        plant.GetFrameByName("tool_mount", tool),
    )
    return parser, arm_instance, tool


def MakeStationControlPlant(arm: ArmModel, *, gravity=None) -> MultibodyPlant:
    """The arm and its tool alone (no surface), finalized, under ``gravity`` (m/s^2, world; Drake's
    default when None): what DiffIK, the feed-forward and the reach checks use."""
    return MakeControlPlant(lambda plant: AddArmWithTool(plant, arm), gravity=gravity)


def nominal_mass_matrix_diagonal(arm: ArmModel) -> np.ndarray:
    """``M_jj`` (kg m^2) of the arm with its tool at its nominal posture, reflected rotor inertia
    included: the servo's damping is ``2 M_jj omega_s`` per joint."""
    return _mass_matrix_diagonal(arm).copy()


@functools.cache
def _mass_matrix_diagonal(arm: ArmModel) -> np.ndarray:
    # A constant of the models: computed once a process (a campaign worker runs many stations).
    return mass_matrix_diagonal(MakeStationControlPlant(arm), arm.nominal_posture)


def AddArmPlant(
    builder,
    arm: ArmModel,
    *,
    plant_config,
    gravity,
    contact: ContactConfig,
    surface: SurfaceConfig,
    true_surface,
    surface_motion: SurfaceMotionConfig | None = None,
    fender: FenderConfig | None = None,
):
    """The station's plant and scene graph in ``builder``, not finalized: ``arm`` and its tool
    (Drake's ``plant_config``, ``gravity``), the physical surface (``AddSurfaceModel``), the
    ``contact`` model between the tool and it (no actuator gains). Returns ``(plant, scene_graph,
    arm instance, tool_body)``; also what ``bench station`` times (``PlantBlocks`` gives the
    keyword arguments)."""
    plant, scene_graph = AddStationPlant(builder, plant_config=plant_config, gravity=gravity)
    parser, arm_instance, tool = AddArmWithTool(plant, arm)
    instance = AddSurfaceModel(
        plant, parser, surface=surface, true_surface=true_surface,
        surface_motion=surface_motion, fender=fender,
    )  # fmt: skip
    tool_body = plant.GetBodyByName("tool", tool)
    surface_body = plant.GetBodyByName(SURFACE, instance)
    ApplyContactProperties(
        plant,
        scene_graph,
        tool_body,
        surface_body,
        contact=contact,
        collision_geometry=surface.collision_geometry,
    )
    return plant, scene_graph, arm_instance, tool_body


def PlantBlocks(setup) -> dict:
    """The blocks ``AddArmPlant`` takes, from a ``Setup``."""
    scenario = setup.scenario
    return dict(
        plant_config=scenario.plant,
        gravity=scenario.gravity,
        contact=scenario.contact,
        surface=scenario.surface,
        true_surface=setup.true_surface,
        surface_motion=scenario.surface_motion,
        fender=scenario.fender,
    )


def AddServoedArmPlant(builder, arm: ArmModel, setup):
    """The station's plant (``AddArmPlant`` of ``PlantBlocks(setup)``) with its joints' velocity
    servo (``controllers.SetVelocityServoGains``, Kd = 2 M_jj ``controller.servo_bandwidth``),
    finalized and named ``"plant"``: what the station simulates and what ``bench station`` times
    apart. Returns ``(plant, scene_graph, arm instance, tool_body)``."""
    plant, scene_graph, arm_instance, tool_body = AddArmPlant(builder, arm, **PlantBlocks(setup))
    SetVelocityServoGains(
        plant,
        arm=arm_instance,
        joint_actuators=arm.joint_actuators,
        M_jj=nominal_mass_matrix_diagonal(arm),
        servo_bandwidth=setup.scenario.controller.servo_bandwidth,
    )
    plant.Finalize()
    plant.set_name("plant")
    return plant, scene_graph, arm_instance, tool_body


def MakeStationDiffIK(arm: ArmModel, control, period: float):
    """The station's differential IK of the tool tip on ``control`` (``MakeStationControlPlant``)
    at ``period``: joint position and velocity limits, null-space pull to the nominal posture."""
    return MakeToolDiffIK(
        control,
        control.GetFrameByName(TIP_FRAME),
        period=period,
        nominal_posture=arm.nominal_posture,
        joint_centering_gain=arm.joint_centering_gain,
    )


def MakeArmStation(arm: ArmModel, setup, meshcat=None) -> Station:
    """Builds the closed loop of ``setup`` on ``arm``; returns the ``Station``.

    Plant (``plant``, discrete at ``plant.time_step``): the arm welded to the world at identity,
    ``contact_tool`` welded at its flange, and the physical surface (``AddSurfaceModel``): the
    table top ``surface`` welded with its top-face frame at ``surface.point`` (moved by
    ``surface_offset`` along the normal: the physical table; the law keeps the believed plane)
    and its +z along ``surface.normal`` (any orientation: a tilted scenario tilts the table); or,
    for ``surface.shape`` sphere or cylinder, a welded rigid body (``AddCurvedSurfaceBody``); a
    compliant-hydroelastic tool tip on a rigid surface, properties from ``contact``.

    Control (``controllers.AddContactControlLoop``), a stand-in for KUKA's dynamics-compensated
    joint position control at 200 Hz (``h = controller.period``): the contact controller
    measures the arm's joint state (the plant's ``<arm>_state``) and the wrist force
    (``force_sensor``: the tool's net contact force sampled every h, ``sensing.force_delay``
    late, ``force_noise`` per axis). Its ``tick`` measures the tool tip, evaluates the
    ModulatedDS on it and aims the tool tip at ``p + h (v_cmd - h Jdot v)`` with
    ``v_cmd = v + h a``, the tool's +z along ``-normal`` (the plane's, or a curved surface's local
    normal at that commanded point, every tick); ``diff_ik`` turns that pose into ``q_cmd``.
    The station's servo realizes it: ``servo_command`` (JointServoCommand:
    ``v_ik = (q_cmd - q(t_k)) / h``) -> the plant's joint PD with ``Kp = 0``,
    ``Kd = 2 M_jj omega_s`` (a velocity servo: ``M_jj`` the mass-matrix diagonal at the nominal
    posture, ``omega_s = controller.servo_bandwidth``) toward ``v(t_k) + beta (v_ik - v(t_k))``,
    plus ``feedforward`` (InverseDynamics of ``(v_ik - v(t_k)) / h``) and the tick's
    ``tau_contact`` (the held force's ``-J_v^T F``) into the actuation input. ``beta``
    (``servo_target_fraction``: the servo's net correction zero on the feed-forward's exact ramp)
    lands both on ``v_ik`` at the next tick, so the tool's acceleration is the DS's.

    Exported output ports (``"<instance>.<port>"``): ``tool.p_WT``, ``tool.v_WT`` (the measured tool
    tip, m and m/s, world frame), ``tool.F_T_W`` (net contact force on the tool, N), ``ds.a_cmd``,
    ``ds.x_cmd``, ``ds.phase``, ``ds.gamma``, ``diff_ik.joint_positions`` (q_cmd, rad),
    ``plant.state`` ([q, v] of the joints), ``plant.contact_results``; ``ds.*`` are the command in
    force (the DS's state latched at the last tick). Each logged signal also has a VectorLogSink
    named ``"logger.<name>"`` (``metrics.signals.logged``), sampled every controller period;
    ``p_WT`` and ``v_WT`` are derived after the run from the logged state.
    """
    builder = DiagramBuilder()
    plant, scene_graph, arm_instance, tool_body = AddServoedArmPlant(builder, arm, setup)
    tip = plant.GetFrameByName(TIP_FRAME, tool_body.model_instance())
    surface_body = plant.GetBodyByName(SURFACE)
    loop = _AddStationControlLoop(
        builder, arm, setup, plant=plant, arm_instance=arm_instance, tip=tip,
        tool_body=tool_body, surface_body=surface_body,
    )  # fmt: skip
    controller = loop.controller
    sensor = loop.force_sensor
    wiring = ConnectModulatedDS(
        builder, plant=plant, ds=controller.tick, tool_state=controller.tool_state,
        tool_body=tool_body, surface_body=surface_body, dim=3, **DsBlocks(setup),
        sensed_force=(sensor.GetOutputPort("F_W_sampled"), sensor.GetOutputPort("F_W_sensed")),
    )  # fmt: skip
    wiring.ports["diff_ik.joint_positions"] = controller.position_command
    # What the run derives the tool's logs from (the plant's logged states): the station plant's
    # own kinematics of the tip, the numbers the tick measures from the arm's state.
    tool_kinematics = FrameKinematics(plant, tip)
    return FinishStation(
        builder, plant=plant, scene_graph=scene_graph, wiring=wiring, tool_body=tool_body,
        tool_kinematics=tool_kinematics, period=setup.scenario.controller.period, setup=setup,
        meshcat=meshcat, control_loop=loop,
    )  # fmt: skip


def _AddStationControlLoop(
    builder, arm: ArmModel, setup, *, plant, arm_instance, tip, tool_body, surface_body
):
    """``controllers.AddContactControlLoop`` of ``setup`` on the station's plant."""
    scenario = setup.scenario
    # DiffIK and the feed-forward see the arm and its tool alone (a control plant): a driven
    # surface's joints are not the robot's.
    control = setup.station.make_control_plant(gravity=scenario.gravity)
    return AddContactControlLoop(
        builder,
        plant=plant,
        arm=arm_instance,
        tool_frame=tip,
        control_plant=control,
        servo_bandwidth=scenario.controller.servo_bandwidth,
        # The wrist F/T sensor.
        tool_body=tool_body,
        force_delay=scenario.sensing.force_delay,
        force_noise=scenario.sensing.force_noise,
        force_seed=(scenario.seed, FORCE_SENSOR_STREAM),
        **ContactControllerBlocks(
            arm, setup, X_WS0=surface_body.EvalPoseInWorld(plant.CreateDefaultContext())
        ),
    )


def ContactControllerBlocks(arm: ArmModel, setup, X_WS0=None) -> dict:
    """What ``controllers.AddContactController`` takes of ``setup`` on ``arm`` (beside its control
    plant and tool frame): the law, the nominal DS, the period, the arm's posture and null-space
    pull, the baseline switch and how the tool is held. The station and the controller side of a
    robot (``hardware.control``) both close the same controller with these. ``X_WS0``: the
    surface body's pose (a moving surface's motion is measured from it)."""
    scenario = setup.scenario
    plane = registry.surface_shape(scenario.surface.shape).flat
    return dict(
        law=setup.law,
        nominal=setup.nominal,
        period=scenario.controller.period,
        nominal_posture=arm.nominal_posture,
        modulated=scenario.modulation.enabled,
        baseline=scenario.modulation.baseline,
        X_WS0=X_WS0,
        # On a plane the tool is held along -normal; on a curved surface it follows the local
        # normal of the surface the law believes in (the true one is concentric: the same normals).
        normal=scenario.surface.normal if plane else None,
        follow_surface=not plane,
        joint_centering_gain=arm.joint_centering_gain,
    )


def nominal_tool_orientation(plant, arm: ArmModel, tip_frame) -> RotationMatrix:
    """``R_WE`` of the tool tip at the arm's nominal posture in ``plant`` (any plant holding the
    arm's model instance)."""
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, plant.GetModelInstanceByName(arm.instance), arm.nominal_posture)
    return tip_frame.CalcPoseInWorld(context).rotation()


def tool_orientation(plant, arm: ArmModel, tip_frame, normal) -> RotationMatrix:
    """``R_WE`` of the tool tip held normal to the surface: its +z along ``-normal``.

    The tool's orientation at the nominal posture turned by the smallest rotation that takes its
    +z to ``-normal`` (so the spin about the tool axis is the nominal posture's), for any normal
    (``turned_to_normal``; a normal pointing straight down is a half turn about the tool's x axis).
    On a curved surface ``ToolPoseCommand`` applies the same turn to the local normal every tick.
    """
    return turned_to_normal(nominal_tool_orientation(plant, arm, tip_frame), normal)


def SolveToolNormalIK(plant, arm: ArmModel, p_WT, normal, q_seed=None) -> np.ndarray | None:
    """Joint positions putting the tool tip at ``p_WT`` with the tool normal to the surface
    (``tool_orientation``), from ``controllers.SolveToolIK`` seeded with ``q_seed`` (the
    nominal posture when None); None when no such posture exists within the joint limits."""
    tip = plant.GetFrameByName(TIP_FRAME, plant.GetModelInstanceByName(TOOL))
    R_WE = tool_orientation(plant, arm, tip, normal)
    q_seed = arm.nominal_posture if q_seed is None else q_seed
    return SolveToolIK(plant, tip, p_WT, R_WE, q_seed)


class UnreachableStartError(ValueError):
    """The arm cannot put its tool at ``initial_position`` normal to the surface (a campaign's
    trial draws another start when its run refuses one: ``studies.trials.run_trial``)."""


def start_normal(setup) -> np.ndarray:
    """The surface's outward unit normal at ``initial_position`` (``scenario.surface_normal_at``):
    the plane's normal, or the local normal of a curved surface there (the one the tool starts
    along)."""
    scenario = setup.scenario
    return surface_normal_at(scenario.surface, scenario.initial_position, setup.surface)


def SetArmInitialState(station: Station, context, setup) -> None:
    """Puts the tool tip of an arm station at ``initial_position``, normal to the surface, at
    ``initial_velocity``.

    Normal to the surface means along the local normal there (``start_normal``) on a curved
    surface. The posture comes from ``controllers.SolveToolIK`` (seeded with the controller's
    nominal posture, the tool turned from its nominal orientation onto that normal); the joint
    velocity is the least-squares one giving the tool tip ``initial_velocity`` (default rest) and
    the angular velocity that keeps the tool along the local normal as it moves (none on a plane).
    The differential IK and the servo start from that state. Raises ValueError naming
    ``initial_position`` when the arm cannot reach it with the tool normal to the surface.
    """
    scenario = setup.scenario
    loop = station.control_loop
    controller = loop.controller
    control, tip = controller.control_plant, controller.control_tool_frame
    normal = start_normal(setup)
    R_WE = turned_to_normal(controller.R_WE_nominal, normal)
    q0 = SolveToolIK(control, tip, scenario.initial_position, R_WE, controller.nominal_posture)
    if q0 is None:
        try:
            _v.fail(
                "initial_position",
                scenario.initial_position,
                "a point the arm reaches with the tool normal to the surface",
            )
        except ValueError as error:
            raise UnreachableStartError(str(error)) from None
    v0 = np.zeros(control.num_velocities())
    if scenario.initial_velocity is not None:
        control_context = control.CreateDefaultContext()
        control.SetPositions(control_context, q0)
        J = control.CalcJacobianSpatialVelocity(
            control_context,
            JacobianWrtVariable.kV,
            tip,
            np.zeros(3),
            control.world_frame(),
            control.world_frame(),
        )
        v_start = np.asarray(scenario.initial_velocity, float)
        V = np.concatenate([_normal_turn_rate(setup, normal, v_start), v_start])
        v0 = np.linalg.lstsq(J, V, rcond=None)[0]
    SetContactControlLoopState(loop, station.plant, context, q0=q0, v0=v0)


def _normal_turn_rate(setup, normal, velocity) -> np.ndarray:
    """``w = n x dn/dt``: the angular velocity (rad/s, world) of a tool kept along ``-n`` while
    its tip moves at ``velocity`` from ``initial_position`` (zero on a plane)."""
    scenario = setup.scenario
    if registry.surface_shape(scenario.surface.shape).flat:
        return np.zeros(3)
    surface = setup.surface
    x, eps = np.asarray(scenario.initial_position, float), 1e-6
    n_dot = (surface.normal_at(x + eps * velocity) - surface.normal_at(x - eps * velocity)) / (
        2 * eps
    )
    return np.cross(normal, n_dot)
