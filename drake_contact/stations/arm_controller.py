"""A contact controller for any arm: the measured tool point -> the modulated DS -> tool pose ->
differential IK -> joint velocity servo and inverse-dynamics feed-forward.

Nothing here knows a particular robot: the arm is a model instance of a ``MultibodyPlant``, the
tool point a frame welded to it, and a *control plant* (the arm and its tool alone, finalized) is
what DiffIK and the feed-forward see. ``stations.iiwa`` and ``stations.ur5e`` are its users.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import (
    DifferentialInverseKinematicsIntegrator,
    DifferentialInverseKinematicsParameters,
    InverseKinematics,
)
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import PdControllerGains
from pydrake.solvers import Solve
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.primitives import Adder, ConstantValueSource

from drake_contact.systems.arm_tick import ArmTick
from drake_contact.systems.frame_state import SplitFrameState
from drake_contact.systems.joint_servo_command import JointServoCommand, SetJointServoSample
from drake_contact.systems.tool_pose_command import turned_to_normal

#: 1/s: DiffIK's default null-space pull toward the nominal posture (a redundant arm only).
JOINT_CENTERING_GAIN = 2.0

#: m and rad: how far ``SolveToolIK`` may miss the requested tool pose (the solver's orientation
#: constraint is met to its own tolerance; the first DiffIK tick corrects what remains).
IK_POSITION_TOLERANCE = 1e-6
IK_ANGLE_TOLERANCE = 1e-3


def AddArmAndTool(plant, *, arm_model: str, base_frame: str, flange_frame: str):
    """Adds the arm model ``arm_model`` (a file of ``models/``) with its base frame welded to the world
    and drake_contact's contact tool welded to its flange. Returns ``(parser, arm, tool)``."""
    from drake_contact.resources import AddPackageModel, MakeParser

    parser = MakeParser(plant)
    (arm,) = AddPackageModel(parser, arm_model)
    (tool,) = AddPackageModel(parser, "contact_tool.sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(base_frame, arm))
    plant.WeldFrames(
        plant.GetFrameByName(flange_frame, arm), plant.GetFrameByName("tool_mount", tool)
    )
    return parser, arm, tool


def MakeArmControlPlant(add_models, *, gravity=None) -> MultibodyPlant:
    """The control plant: a continuous ``MultibodyPlant`` holding what ``add_models(plant)`` adds
    (the arm and its tool, welded to the world), finalized. ``gravity``: the world's (default
    Drake's -9.81 m/s^2 along z)."""
    plant = MultibodyPlant(0.0)
    add_models(plant)
    if gravity is not None:
        plant.mutable_gravity_field().set_gravity_vector(np.asarray(gravity, float))
    plant.Finalize()
    return plant


def mass_matrix_diagonal(control_plant, nominal_posture) -> np.ndarray:
    """``M_jj`` (kg m^2) of the control plant at ``nominal_posture``, reflected rotor inertia
    included: what sizes the velocity servo's damping."""
    context = control_plant.CreateDefaultContext()
    control_plant.SetPositions(context, np.asarray(nominal_posture, float))
    return np.diag(control_plant.CalcMassMatrix(context)).copy()


def SetVelocityServoGains(plant, *, arm, joint_actuators, M_jj, servo_bandwidth) -> None:
    """The plant's joint PD of ``arm`` as a velocity servo: ``Kp = 0``, ``Kd = 2 M_jj omega_s``
    for each named joint actuator. Call before ``plant.Finalize()`` (the PD's desired-state input
    exists only for actuators given gains by then)."""
    for name, m in zip(joint_actuators, M_jj, strict=True):
        plant.GetJointActuatorByName(name, arm).set_controller_gains(
            PdControllerGains(p=0.0, d=2.0 * m * float(servo_bandwidth))
        )


@dataclass(frozen=True)
class ContactController:
    """What ``AddContactController`` added: the subsystems (owned by the builder, then by its
    Diagram) and the constants the initial state needs."""

    tick: ArmTick
    tool_state: object  # SplitFrameState of tick's x_WF
    diff_ik: DifferentialInverseKinematicsIntegrator
    servo: object  # JointServoCommand
    feedforward: InverseDynamics
    actuation: Adder  # feedforward + tick.tau_contact
    control_plant: MultibodyPlant
    control_tool_frame: object  # the tool frame in control_plant
    arm: object  # ModelInstanceIndex in the station's plant
    nominal_posture: np.ndarray
    R_WE_nominal: RotationMatrix  # the tool frame's orientation at nominal_posture

    @property
    def ds(self) -> ArmTick:
        """The system with the DS's ports (``phase``, ``gamma``, ``omega``, ``last_a_cmd``,
        ``last_x_cmd``, the inputs ``X_WS``, ``V_WS``): the tick."""
        return self.tick


def AddContactController(
    builder,
    *,
    plant,
    arm,
    tool_frame,
    control_plant,
    law,
    nominal,
    period: float,
    servo_bandwidth: float,
    nominal_posture,
    modulated: bool = True,
    baseline: str = "identity",
    X_WS0: RigidTransform | None = None,
    normal=None,
    follow_surface: bool = False,
    joint_centering_gain: float = JOINT_CENTERING_GAIN,
    tool_body=None,
    force_delay: float = 0.0,
    force_noise: float = 0.0,
    force_seed=0,
) -> ContactController:
    """Adds the contact controller of one arm to ``builder``, closed on ``plant``; returns a
    ``ContactController``.

    ``plant`` is finalized, with the velocity-servo gains set on ``arm``'s actuators
    (``SetVelocityServoGains``); ``tool_frame`` is the controlled point, a frame of ``plant``
    rigidly attached to the arm; ``control_plant`` holds the arm and its tool alone with the same
    joints in the same order and a frame of ``tool_frame``'s name in ``tool_frame``'s model
    instance name (``MakeArmControlPlant``). ``law`` (``ContactTransitionLaw``, 3-D) and
    ``nominal`` (a callable ``f(x, xdot)``) make the DS; ``period`` (s) is the controller's rate.

    ``tool_body`` (a body of ``plant``, None by default) gives the controller a wrist force
    sensor: the net contact force on it, sampled every ``period``, ``force_delay`` s late (whole
    periods), with ``force_noise`` N per axis from ``default_rng(force_seed)``: the law's sensed
    force (``ForceSensor``'s sampling). Without it the DS's ``F_T_W`` is an input left to the
    caller (unconnected: no force row, no force latch).

    Subsystems added (their names, ``"<name>.<port>"`` in what follows):

    - ``tick`` (``ArmTick``: the DS ``ModulatedDS(law, nominal, period, modulated, baseline,
      X_WS0)``, the tool's pose command and the force sensor as one Python system a tick):
      ``state`` <- ``plant.state``, ``contact_results`` <- ``plant.contact_results`` (with
      ``tool_body``). It measures ``tool_frame`` (``x_WF``, the measured tool point), evaluates
      the DS on it and commands ``X_WE_desired``. The tool frame's orientation is the one it has
      at ``nominal_posture`` turned by the smallest rotation that takes its +z to ``-normal``
      (``turned_to_normal``: the tool held normal to a plane of outward ``normal``; unturned when
      None), or with ``follow_surface`` turned onto the local normal of ``law.surface`` at the
      commanded point, every tick. Its optional inputs are the caller's to connect: ``X_WS``,
      ``V_WS`` (a moving or sensed surface), and ``F_T_W`` without ``tool_body``. Its DS outputs
      are ``ModulatedDS``'s latched ones: ``phase``, ``gamma``, ``omega``, ``last_a_cmd``,
      ``last_x_cmd``; the sensor's ``F_T_W_sampled``, ``F_T_W_sensed`` with ``tool_body``.
      ``ContactController.ds`` is this system.
    - ``tool_state`` (``SplitFrameState``): ``x_WF`` <- ``tick.x_WF``; outputs ``p_WF``,
      ``v_WF`` (the measured tool point, world frame), split in C++; nothing in the loop reads
      them (the tick measures the tool itself): they are for loggers.
    - ``diff_ik`` (``DifferentialInverseKinematicsIntegrator`` on ``control_plant`` at ``period``,
      integrating from the measured state: ``robot_state`` <- ``plant.<arm>_state``,
      ``use_robot_state`` <- a constant True, ``X_AE_desired`` <- ``tick.X_WE_desired``; joint
      position and velocity limits of ``control_plant``, null-space pull
      ``joint_centering_gain`` toward ``nominal_posture``). Output ``joint_positions`` (q_cmd).
    - ``servo_command`` (``JointServoCommand``, ``servo_bandwidth``, a command delay of one plant
      step): ``q_cmd`` <- ``diff_ik.joint_positions``, ``state`` <- the arm's state; output
      ``desired_state`` -> ``plant``'s desired-state input of ``arm``.
    - ``feedforward`` (``InverseDynamics`` of ``control_plant``):
      ``desired_acceleration`` <- ``servo_command``, ``estimated_state`` <- the arm's state.
    - ``actuation`` (an ``Adder``): ``feedforward`` + ``tick.tau_contact``, the joint torques
      that cancel the contact force the law holds (zero when it holds none), held from tick to
      tick -> ``plant``'s actuation input of ``arm``. Without them the velocity servo needs a
      velocity error to carry the held force, and the tool gives way in proportion to it.

    Every body and frame is looked up here, none in a callback. Before simulating set the initial
    state with ``SetContactControllerState``.
    """
    h = float(period)
    instance_name = plant.GetModelInstanceName(tool_frame.model_instance())
    control_tool_frame = control_plant.GetFrameByName(
        tool_frame.name(), control_plant.GetModelInstanceByName(instance_name)
    )
    n = plant.num_positions(arm)
    nominal_posture = np.asarray(nominal_posture, float)
    if control_plant.num_positions() != n:
        raise ValueError(
            f"control_plant with {control_plant.num_positions()} positions is invalid: allowed "
            f"the arm's {n} (the arm and its tool alone)"
        )
    if nominal_posture.shape != (n,):
        raise ValueError(
            f"nominal_posture = {nominal_posture.tolist()} is invalid: allowed {n} joint "
            "positions (rad), the arm's"
        )
    context = control_plant.CreateDefaultContext()
    control_plant.SetPositions(context, nominal_posture)
    R_WE_nominal = control_tool_frame.CalcPoseInWorld(context).rotation()
    arm_state = plant.get_state_output_port(arm)

    # One Python system a tick: the force sampled, the tool measured, the DS evaluated and the
    # pose commanded from one plant state read once (``ArmTick``); ``tool_state`` splits the
    # measurement in C++ for whoever logs it.
    R_ref = R_WE_nominal if normal is None else turned_to_normal(R_WE_nominal, normal)
    surface = law.surface if follow_surface else None
    tick = builder.AddNamedSystem(
        "tick",
        ArmTick(
            plant, tool_frame, law, nominal, R_ref, h, modulated=modulated, baseline=baseline,
            X_WS0=X_WS0, surface=surface, arm=arm, tool_body=tool_body,
            force_delay=force_delay, force_noise=force_noise, force_seed=force_seed,
        ),
    )  # fmt: skip
    builder.Connect(plant.get_state_output_port(), tick.GetInputPort("state"))
    if tool_body is not None:
        builder.Connect(
            plant.get_contact_results_output_port(), tick.GetInputPort("contact_results")
        )
    tool_state = builder.AddNamedSystem("tool_state", SplitFrameState(3))
    builder.Connect(tick.GetOutputPort("x_WF"), tool_state.GetInputPort("x_WF"))

    diff_ik = builder.AddNamedSystem(
        "diff_ik",
        MakeDiffIK(
            control_plant,
            control_tool_frame,
            period=h,
            nominal_posture=nominal_posture,
            joint_centering_gain=joint_centering_gain,
        ),
    )
    builder.Connect(tick.GetOutputPort("X_WE_desired"), diff_ik.GetInputPort("X_AE_desired"))
    builder.Connect(arm_state, diff_ik.GetInputPort("robot_state"))
    use_state = builder.AddNamedSystem(
        "use_robot_state", ConstantValueSource(AbstractValue.Make(True))
    )
    builder.Connect(use_state.get_output_port(), diff_ik.GetInputPort("use_robot_state"))

    servo = builder.AddNamedSystem(
        "servo_command", JointServoCommand(n, h, servo_bandwidth, plant.time_step())
    )
    builder.Connect(diff_ik.GetOutputPort("joint_positions"), servo.GetInputPort("q_cmd"))
    builder.Connect(arm_state, servo.GetInputPort("state"))
    builder.Connect(servo.GetOutputPort("desired_state"), plant.get_desired_state_input_port(arm))
    feedforward = builder.AddNamedSystem("feedforward", InverseDynamics(control_plant))
    feedforward.control_plant = control_plant  # the binding keeps no reference to its plant
    builder.Connect(
        servo.GetOutputPort("desired_acceleration"),
        feedforward.get_input_port_desired_acceleration(),
    )
    builder.Connect(arm_state, feedforward.get_input_port_estimated_state())
    actuation = builder.AddNamedSystem("actuation", Adder(2, n))
    builder.Connect(feedforward.get_output_port(), actuation.get_input_port(0))
    builder.Connect(tick.GetOutputPort("tau_contact"), actuation.get_input_port(1))
    builder.Connect(actuation.get_output_port(), plant.get_actuation_input_port(arm))
    return ContactController(
        tick=tick,
        tool_state=tool_state,
        diff_ik=diff_ik,
        servo=servo,
        feedforward=feedforward,
        actuation=actuation,
        control_plant=control_plant,
        control_tool_frame=control_tool_frame,
        arm=arm,
        nominal_posture=nominal_posture,
        R_WE_nominal=R_WE_nominal,
    )


def MakeDiffIK(
    control_plant, tool_frame, *, period, nominal_posture, joint_centering_gain=JOINT_CENTERING_GAIN
) -> DifferentialInverseKinematicsIntegrator:
    """Differential IK of ``tool_frame`` on ``control_plant`` at ``period``: the plant's joint
    position and velocity limits, a null-space pull of ``joint_centering_gain`` (1/s) toward
    ``nominal_posture``."""
    n = control_plant.num_positions()
    params = DifferentialInverseKinematicsParameters(n, n)
    params.set_nominal_joint_position(np.asarray(nominal_posture, float))
    params.set_joint_centering_gain(float(joint_centering_gain) * np.eye(n))
    params.set_joint_position_limits(
        (control_plant.GetPositionLowerLimits(), control_plant.GetPositionUpperLimits())
    )
    params.set_joint_velocity_limits(
        (control_plant.GetVelocityLowerLimits(), control_plant.GetVelocityUpperLimits())
    )
    return DifferentialInverseKinematicsIntegrator(
        control_plant, tool_frame, period, params, log_only_when_result_state_changes=True
    )


def SolveToolIK(control_plant, tool_frame, p_WT, R_WE, q_seed) -> np.ndarray | None:
    """Joint positions of ``control_plant`` putting ``tool_frame`` at ``p_WT`` with orientation
    ``R_WE``.

    Deterministic: the IK is seeded with ``q_seed`` and prefers postures near it. Returns None when
    no such posture exists within the joint limits (checked on the solution itself, to
    ``IK_POSITION_TOLERANCE`` and ``IK_ANGLE_TOLERANCE``).
    """
    p_WT = np.asarray(p_WT, float)
    q_seed = np.asarray(q_seed, float)
    ik = InverseKinematics(control_plant)
    world = control_plant.world_frame()
    ik.AddPositionConstraint(tool_frame, np.zeros(3), world, p_WT, p_WT)
    ik.AddOrientationConstraint(tool_frame, RotationMatrix(), world, R_WE, 1e-6)
    q = ik.q()
    prog = ik.get_mutable_prog()
    prog.AddQuadraticErrorCost(np.eye(len(q_seed)), q_seed, q)
    prog.SetInitialGuess(q, q_seed)
    result = Solve(prog)
    if not result.is_success():
        return None
    q_sol = result.GetSolution(q)
    # Check the solution itself: a solver may report success within its own tolerances only.
    context = control_plant.CreateDefaultContext()
    control_plant.SetPositions(context, q_sol)
    X = tool_frame.CalcPoseInWorld(context)
    angle = RotationMatrix(X.rotation().inverse() @ R_WE).ToAngleAxis().angle()
    if np.linalg.norm(X.translation() - p_WT) > IK_POSITION_TOLERANCE or angle > IK_ANGLE_TOLERANCE:
        return None
    return q_sol


def SetContactControllerState(controller: ContactController, plant, root_context, *, q0, v0):
    """Puts the arm at ``[q0, v0]`` in ``root_context`` and starts the differential IK and the
    servo's held sample from that state (a zero-order hold has no initialization event)."""
    q0, v0 = np.asarray(q0, float), np.asarray(v0, float)
    plant_context = plant.GetMyMutableContextFromRoot(root_context)
    plant.SetPositions(plant_context, controller.arm, q0)
    plant.SetVelocities(plant_context, controller.arm, v0)
    diff_ik = controller.diff_ik
    diff_ik.SetPositions(diff_ik.GetMyMutableContextFromRoot(root_context), q0)
    SetJointServoSample(controller.servo, root_context, np.concatenate([q0, v0]))
