"""The iiwa 14 station: the contact tool on a KUKA LBR iiwa 14 above a table top (Section IV), or
above a rigid sphere or cylinder (``surface.shape``), the tool held along the local normal."""

from __future__ import annotations

import functools

import numpy as np
from pydrake.geometry import ProximityProperties
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import (
    DifferentialInverseKinematicsIntegrator,
)
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import DiagramBuilder

from drake_contact import checks as _v
from drake_contact import registry
from drake_contact.registry import StationEntry, register_station
from drake_contact.resources import model_url
from drake_contact.scenario import (
    ContactConfig,
    FenderConfig,
    Scenario,
    Setup,
    SurfaceConfig,
    SurfaceMotionConfig,
    resolve,
    surface_is_flat,
)
from drake_contact.stations import arm_controller
from drake_contact.stations.common import (
    AddPackageModel,
    ConnectModulatedDS,
    DsBlocks,
    FinishStation,
)
from drake_contact.stations.contact import AddStationPlant, ApplyContactProperties
from drake_contact.stations.moving_surface import (
    AddDrivenSurface,
)
from drake_contact.surfaces import CYLINDER_LENGTH  # noqa: F401 (its historical home)
from drake_contact.systems.tool_pose_command import turned_to_normal

ARM = "iiwa14"
TOOL = "contact_tool"
SURFACE = "surface"
JOINTS = [f"iiwa_joint_{i}" for i in range(1, 8)]

#: rad: elbow up, the tool pointing straight down (pitches q2 - q4 + q6 = pi) with its tip at about
#: (0.56, 0, 0.36) m. The DiffIK null-space target, the IK seed and the posture of the servo gains.
NOMINAL_POSTURE = np.array([0.0, 0.45, 0.0, -1.45, 0.0, np.pi - 1.9, 0.0])

#: 1/s: DiffIK's null-space pull toward NOMINAL_POSTURE (the arm is redundant by one joint).
JOINT_CENTERING_GAIN = 2.0

#: How the arm holds its tool: the tool_tip frame tracks the DS; the tool's +z points into the
#: surface (along -normal).
TIP_FRAME = "tool_tip"

#: kg: the mass given to a curved surface body (welded: it only fills the mass properties).
CURVED_SURFACE_MASS = 10.0


def X_WSurface(normal, point) -> RigidTransform:
    """The surface frame: its +z along ``normal``, its origin (the top face's centre) at ``point``."""
    return RigidTransform(RotationMatrix.MakeFromOneVector(np.asarray(normal, float), 2), point)


def _add_models(plant):
    parser, arm, tool = arm_controller.AddArmAndTool(
        plant, arm_model="iiwa14.sdf", base_frame="iiwa_link_0", flange_frame="iiwa_flange"
    )
    return parser, arm, tool


def AddSurfaceModel(
    plant,
    parser,
    *,
    surface: SurfaceConfig,
    true_surface,
    surface_motion: SurfaceMotionConfig | None = None,
    fender: FenderConfig | None = None,
):
    """The physical surface in ``plant`` (any arm station's): the ``fender`` of set-up 2
    (``AddFenderModel``), or the shape of ``surface`` where ``true_surface`` (its law surface moved
    by ``surface_offset``, ``Setup.true_surface``) is: the table top ``surface.sdf`` welded at
    ``X_WSurface`` of the plane (or driven along ``surface_motion``), or a curved body
    (``AddCurvedSurfaceBody``) of its radius. Returns its model instance."""
    if fender is not None:
        return AddFenderModel(parser, plant, fender=fender)
    if surface_is_flat(surface):
        (instance,) = AddPackageModel(parser, "surface.sdf")
        surface_body = plant.GetBodyByName(SURFACE, instance)
        X_WS0 = X_WSurface(surface.normal, true_surface.point)
        if surface_motion is None:
            plant.WeldFrames(plant.world_frame(), surface_body.body_frame(), X_WS0)
        else:
            AddDrivenSurface(plant, surface_body, X_WS0, surface_motion, dim=3)
        return instance
    return AddCurvedSurfaceBody(plant, surface=surface, radius=true_surface.radius).model_instance()


def AddFenderModel(parser, plant, *, fender: FenderConfig):
    """The fender of set-up 2 (``models/fender.sdf``: its body ``surface`` carries the rigid
    mesh ``models/fender.obj``), welded with its frame at ``fender.point``; returns its model
    instance. ``ApplyContactProperties`` then sets its proximity properties like the table's (a
    rigid mesh is used as written: the resolution hint has no effect on it)."""
    from drake_contact.fender import FENDER_MODEL

    (instance,) = parser.AddModels(url=model_url(FENDER_MODEL))
    X_WF = RigidTransform(np.asarray(fender.point, float))
    plant.WeldFrames(plant.world_frame(), plant.GetBodyByName(SURFACE, instance).body_frame(), X_WF)
    return instance


def AddCurvedSurfaceBody(plant, *, surface: SurfaceConfig, radius: float):
    """A welded rigid sphere, or cylinder (``CYLINDER_LENGTH`` long, centred at ``surface.point``
    along ``surface.axis``), named ``surface``, of ``radius`` (the physical one:
    ``surface.radius + surface_offset``).

    Its collision geometry gets empty proximity properties here: ``ApplyContactProperties`` makes
    it rigid hydroelastic with the scenario's resolution hint (which sizes its surface mesh), like
    the table top.
    """
    c = surface
    instance = plant.AddModelInstance("curved_surface")
    # The shape's registry entry gives the body (``drake_contact.surfaces``).
    shape, inertia, X_WS = registry.surface_shape(c.shape).rigid_body(
        c, radius, CURVED_SURFACE_MASS
    )
    body = plant.AddRigidBody(SURFACE, instance, inertia)
    plant.WeldFrames(plant.world_frame(), body.body_frame(), X_WS)
    plant.RegisterCollisionGeometry(
        body, RigidTransform(), shape, "surface_collision", ProximityProperties()
    )
    plant.RegisterVisualGeometry(
        body, RigidTransform(), shape, "surface_visual", [0.76, 0.65, 0.5, 1.0]
    )
    return body


def start_normal(setup: Setup | Scenario) -> np.ndarray:
    """The surface's outward normal at ``initial_position``: the plane's normal, or the local
    normal of a curved surface there (the one the tool starts along)."""
    setup = resolve(setup)
    scenario = setup.scenario
    if surface_is_flat(scenario.surface):
        n = np.asarray(scenario.surface.normal, float)
        return n / np.linalg.norm(n)
    return setup.surface.normal_at(np.asarray(scenario.initial_position, float))


def AddIiwaPlant(
    builder,
    *,
    plant_config,
    gravity,
    contact: ContactConfig,
    surface: SurfaceConfig,
    true_surface,
    surface_motion: SurfaceMotionConfig | None = None,
    fender: FenderConfig | None = None,
):
    """The station's plant and scene graph in ``builder``, not finalized: the arm and its tool
    (Drake's ``plant_config``, ``gravity``), the physical surface (``AddSurfaceModel``), the
    ``contact`` model between the tool and it (no actuator gains). Returns ``(plant, scene_graph,
    arm, tool_body)``; also what ``bench station`` times (``PlantBlocks`` gives the arguments)."""
    plant, scene_graph = AddStationPlant(builder, plant_config=plant_config, gravity=gravity)
    parser, arm, tool = _add_models(plant)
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
    return plant, scene_graph, arm, tool_body


def AddServoedIiwaPlant(builder, setup: Setup | Scenario):
    """The station's plant (``AddIiwaPlant`` of ``PlantBlocks(setup)``) with its joints' velocity
    servo (``arm_controller.SetVelocityServoGains``, Kd = 2 M_jj ``controller.servo_bandwidth``),
    finalized and named ``"plant"``: what the station simulates and what ``bench station`` times
    apart. Returns ``(plant, scene_graph, arm, tool_body)``."""
    setup = resolve(setup)
    plant, scene_graph, arm, tool_body = AddIiwaPlant(builder, **PlantBlocks(setup))
    arm_controller.SetVelocityServoGains(
        plant,
        arm=arm,
        joint_actuators=JOINTS,
        M_jj=nominal_mass_matrix_diagonal(),
        servo_bandwidth=setup.scenario.controller.servo_bandwidth,
    )
    plant.Finalize()
    plant.set_name("plant")
    return plant, scene_graph, arm, tool_body


def PlantBlocks(setup: Setup | Scenario) -> dict:
    """The blocks ``AddIiwaPlant`` takes, from ``setup`` (a Scenario is resolved first)."""
    setup = resolve(setup)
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


def MakeControlPlant(*, gravity) -> MultibodyPlant:
    """The arm and its tool alone (no surface), finalized, under ``gravity`` (m/s^2, world): what
    DiffIK and the feed-forward use."""
    return arm_controller.MakeArmControlPlant(_add_models, gravity=gravity)


def nominal_mass_matrix_diagonal() -> np.ndarray:
    """``M_jj`` (kg m^2) of the arm with its tool at ``NOMINAL_POSTURE``, reflected rotor inertia
    included: the servo's damping is ``2 M_jj omega_s`` per joint."""
    return _nominal_mass_matrix_diagonal().copy()


@functools.cache
def _nominal_mass_matrix_diagonal() -> np.ndarray:
    # A constant of the models: parsed once a process (a campaign worker runs many stations).
    plant = MultibodyPlant(0.0)
    _add_models(plant)
    plant.Finalize()
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, NOMINAL_POSTURE)
    return np.diag(plant.CalcMassMatrix(context)).copy()


def nominal_tool_orientation(plant, tip_frame) -> RotationMatrix:
    """``R_WE`` of the tool tip at ``NOMINAL_POSTURE`` (pointing straight down)."""
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, plant.GetModelInstanceByName(ARM), NOMINAL_POSTURE)
    return tip_frame.CalcPoseInWorld(context).rotation()


def tool_orientation(plant, tip_frame, normal) -> RotationMatrix:
    """``R_WE`` of the tool tip held normal to the surface: its +z along ``-normal``.

    The tool's orientation at ``NOMINAL_POSTURE`` turned by the smallest rotation that takes its
    +z to ``-normal`` (so the spin about the tool axis is the nominal posture's), for any normal
    (``turned_to_normal``; a normal pointing straight down is a half turn about the tool's x axis).
    On a curved surface ``ToolPoseCommand`` applies the same turn to the local normal every tick.
    """
    return turned_to_normal(nominal_tool_orientation(plant, tip_frame), normal)


def MakeDiffIK(control, period: float) -> DifferentialInverseKinematicsIntegrator:
    """The station's differential IK of the tool tip on ``control`` (``MakeControlPlant``) at
    ``period``: joint position and velocity limits, null-space pull to ``NOMINAL_POSTURE``."""
    return arm_controller.MakeDiffIK(
        control,
        control.GetFrameByName(TIP_FRAME),
        period=period,
        nominal_posture=NOMINAL_POSTURE,
        joint_centering_gain=JOINT_CENTERING_GAIN,
    )


def MakeContactStation(setup: Setup | Scenario, meshcat=None):
    """Builds the iiwa 14 closed loop of ``setup`` (a Scenario is resolved first); returns the
    Diagram. The one place (with ``AddArmContactLoop``) that hands the scenario's blocks to the
    builders.

    Plant (``plant``, discrete at ``plant.time_step``): the iiwa 14 welded to the world at identity,
    ``contact_tool`` welded at ``iiwa_flange``, the table top ``surface`` welded with its top-face
    frame at ``surface.point`` (moved by ``surface_offset`` along the normal: the physical table; the
    law keeps the believed plane) and its +z along ``surface.normal`` (any orientation: a tilted
    scenario tilts the table); or, for ``surface.shape`` sphere or cylinder, a welded rigid sphere
    or cylinder (``AddCurvedSurfaceBody``); a compliant-hydroelastic tool tip on a rigid surface,
    properties from ``contact``.

    Control, a stand-in for KUKA's dynamics-compensated joint position control at 200 Hz
    (``h = controller.period``):

    ``tool_state`` (FrameState of ``tool_tip``: position and body spatial velocity from the plant
    state) -> ``ds`` (ModulatedDS) -> ``tool_pose`` (ToolPoseCommand: the tool tip aimed at
    ``p + h (v_cmd - h Jdot v)`` with ``v_cmd = v + h a``, the tool's +z along ``-normal``: the
    plane's, or a curved surface's local normal at that commanded point, recomputed every tick) ->
    ``diff_ik`` (DifferentialInverseKinematicsIntegrator at period h, integrating from the measured
    state, joint position and velocity limits, null-space pull to ``NOMINAL_POSTURE``) ->
    ``servo_command`` (JointServoCommand: ``v_ik = (q_cmd - q(t_k)) / h``, the joint velocity for
    the next tick) -> the plant's joint PD with ``Kp = 0``, ``Kd = 2 M_jj omega_s`` (a velocity
    servo: ``M_jj`` the mass-matrix diagonal at ``NOMINAL_POSTURE``, reflected rotor inertia
    included, ``omega_s = controller.servo_bandwidth``) toward ``v(t_k) + beta (v_ik - v(t_k))``,
    plus ``feedforward`` (InverseDynamics of the joint acceleration ``(v_ik - v(t_k)) / h``: inertia,
    Coriolis and gravity) into the actuation input. ``beta`` (0.70 at 100 rad/s, h = 5 ms, 1 ms
    plant step) makes the two land on ``v_ik`` at the next tick, so the tool's velocity tracks the
    DS's velocity one period ahead, ``v + h a``: its acceleration is the DS's.

    Exported output ports (``"<instance>.<port>"``): ``tool.p_WT``, ``tool.v_WT`` (the measured tool
    tip, m and m/s, world frame), ``tool.F_T_W`` (net contact force on the tool, N), ``ds.a_cmd``,
    ``ds.x_cmd``, ``ds.phase``, ``ds.gamma``, ``diff_ik.joint_positions`` (q_cmd, rad),
    ``plant.state`` ([q, v] of the 7 joints), ``plant.contact_results``; ``ds.*`` are the command in
    force (the DS's state latched at the last tick). Each logged signal also has a VectorLogSink
    named ``"logger.<name>"`` (see ``drake_contact.stations.common.LOGGED``), sampled every
    controller period; ``p_WT`` and ``v_WT`` are derived after the run from the logged state
    (``common.DERIVED``).
    """
    setup = resolve(setup)
    scenario = setup.scenario
    if scenario.station != STATION.name:
        raise ValueError(f"station = {scenario.station!r} is invalid: allowed 'iiwa' here")
    builder = DiagramBuilder()
    plant, scene_graph, arm, tool_body = AddServoedIiwaPlant(builder, setup)
    # DiffIK and the feed-forward see the arm and its tool alone (a control plant): a driven
    # surface's joints are not the robot's.
    control = MakeControlPlant(gravity=scenario.gravity)
    diagram = AddArmContactLoop(
        builder, setup, plant=plant, scene_graph=scene_graph, arm=arm, tool_body=tool_body,
        control_plant=control, nominal_posture=NOMINAL_POSTURE, meshcat=meshcat, kind="iiwa",
    )  # fmt: skip
    return diagram


def AddArmContactLoop(
    builder,
    setup: Setup,
    *,
    plant,
    scene_graph,
    arm,
    tool_body,
    control_plant,
    nominal_posture,
    meshcat=None,
    kind: str,
):
    """The closed loop of ``setup`` around an arm station's finalized ``plant``: the generic
    ``arm_controller.AddContactController`` on the ``TIP_FRAME`` of ``tool_body``'s instance,
    the tool held normal to the surface (the plane's normal, or a curved surface's local normal
    at the commanded point), and ``common.ConnectModulatedDS`` around its DS. Builds the Diagram
    (named ``"<kind>_station[<scenario>]"``), which keeps the controller as
    ``diagram.contact_controller`` for ``SetArmInitialState``."""
    scenario = setup.scenario
    tip = plant.GetFrameByName(TIP_FRAME, tool_body.model_instance())
    law = setup.law
    surface_body = plant.GetBodyByName(SURFACE)
    plane = surface_is_flat(scenario.surface)
    controller = arm_controller.AddContactController(
        builder,
        plant=plant,
        arm=arm,
        tool_frame=tip,
        control_plant=control_plant,
        law=law,
        nominal=setup.nominal,
        period=scenario.controller.period,
        servo_bandwidth=scenario.controller.servo_bandwidth,
        nominal_posture=nominal_posture,
        modulated=scenario.modulation.enabled,
        baseline=scenario.modulation.baseline,
        X_WS0=surface_body.EvalPoseInWorld(plant.CreateDefaultContext()),
        # On a plane the tool is held along -normal; on a curved surface it follows the local
        # normal of the surface the law believes in (the true one is concentric: the same normals).
        normal=scenario.surface.normal if plane else None,
        follow_surface=not plane,
    )
    ports = ConnectModulatedDS(
        builder, plant=plant, ds=controller.ds, tool_state=controller.tool_state,
        tool_body=tool_body, surface_body=surface_body, dim=3, **DsBlocks(setup),
    )  # fmt: skip
    ports["diff_ik.joint_positions"] = controller.diff_ik.GetOutputPort("joint_positions")
    diagram = FinishStation(
        builder, plant=plant, scene_graph=scene_graph, ports=ports,
        period=scenario.controller.period, name=scenario.name, meshcat=meshcat, kind=kind,
    )  # fmt: skip
    diagram.contact_controller = controller
    return diagram


def SolveToolIK(plant, p_WT, normal, q_seed=NOMINAL_POSTURE) -> np.ndarray | None:
    """Joint positions putting the tool tip at ``p_WT`` with the tool normal to the surface
    (``tool_orientation``), from ``arm_controller.SolveToolIK`` seeded with ``q_seed``; None when
    no such posture exists within the joint limits."""
    tip = plant.GetFrameByName(TIP_FRAME, plant.GetModelInstanceByName(TOOL))
    R_WE = tool_orientation(plant, tip, normal)
    return arm_controller.SolveToolIK(plant, tip, p_WT, R_WE, q_seed)


def SetArmInitialState(diagram, context, setup: Setup | Scenario) -> None:
    """Puts the tool tip of an arm station (``AddArmContactLoop``) at ``initial_position``, normal
    to the surface, at ``initial_velocity``.

    Normal to the surface means along the local normal there (``start_normal``) on a curved
    surface. The posture comes from ``arm_controller.SolveToolIK`` (seeded with the controller's
    nominal posture, the tool turned from its nominal orientation onto that normal); the joint
    velocity is the least-squares one giving the tool tip ``initial_velocity`` (default rest) and
    the angular velocity that keeps the tool along the local normal as it moves (none on a plane).
    The differential IK and the servo start from that state. Raises ValueError naming
    ``initial_position`` when the arm cannot reach it with the tool normal to the surface.
    """
    setup = resolve(setup)
    scenario = setup.scenario
    controller = diagram.contact_controller
    control, tip = controller.control_plant, controller.control_tool_frame
    normal = start_normal(setup)
    R_WE = turned_to_normal(controller.R_WE_nominal, normal)
    q0 = arm_controller.SolveToolIK(
        control, tip, scenario.initial_position, R_WE, controller.nominal_posture
    )
    if q0 is None:
        _v.fail(
            "initial_position",
            scenario.initial_position,
            "a point the arm reaches with the tool normal to the surface",
        )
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
    plant = diagram.GetSubsystemByName("plant")
    arm_controller.SetContactControllerState(controller, plant, context, q0=q0, v0=v0)


#: The iiwa station's initial state (any ``AddArmContactLoop`` station's).
SetIiwaInitialState = SetArmInitialState


def _normal_turn_rate(setup: Setup, normal, velocity) -> np.ndarray:
    """``w = n x dn/dt``: the angular velocity (rad/s, world) of a tool kept along ``-n`` while
    its tip moves at ``velocity`` from ``initial_position`` (zero on a plane)."""
    scenario = setup.scenario
    if surface_is_flat(scenario.surface):
        return np.zeros(3)
    surface = setup.surface
    x, eps = np.asarray(scenario.initial_position, float), 1e-6
    n_dot = (surface.normal_at(x + eps * velocity) - surface.normal_at(x - eps * velocity)) / (
        2 * eps
    )
    return np.cross(normal, n_dot)


STATION = register_station(
    StationEntry(
        name="iiwa",
        dim=3,
        make_station=MakeContactStation,
        set_initial_state=SetArmInitialState,
        tool_body="contact_tool",
        supports_fender=True,
        description="a KUKA iiwa 14 with its contact tool, DiffIK and a joint velocity servo",
    )
)
