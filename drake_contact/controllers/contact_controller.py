"""The contact controller of any arm, as a robot sees it: the arm's measured joint state and a
measured wrist force in; DiffIK's joint position command and the contact feed-forward torques out.

Nothing here knows a particular robot, nor whether the robot is simulated: the arm is its
*control plant* (the arm and its tool alone, finalized: ``MakeControlPlant``), the tool point a
frame of it. Two wirings close it: on a simulated plant, with that plant's servo and a simulated
F/T sensor (``control_loop.AddContactControlLoop``: the stations, ``examples/compose.py``), and
on a robot, from its status and its F/T sensor's channel, its own servo realizing the commands.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import DifferentialInverseKinematicsIntegrator
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.primitives import ConstantValueSource, PassThrough

from drake_contact.controllers.kinematics import JOINT_CENTERING_GAIN, MakeToolDiffIK
from drake_contact.controllers.tick import ArmTick
from drake_contact.systems.frame_state import SplitFrameState
from drake_contact.systems.tool_pose_command import turned_to_normal


@dataclass(frozen=True)
class ContactController:
    """What ``AddContactController`` added (owned by the builder, then by its Diagram), the ports
    a wiring connects, and the constants a start needs.

    Inputs: ``measured_state`` (``[q, v]`` of the arm, 2n: rad, rad/s) and ``measured_force``
    (``F_T_W``, the wrist force on the tool, world frame, N; optional: without it no force row
    and no force latch); the tick's ``X_WS``, ``V_WS`` (a moving surface) are optional too.
    Outputs: ``position_command`` (DiffIK's ``q_cmd``, n, rad: where the joints should be at the
    next tick) and ``torque_command`` (``tau_contact``, n, N m: the joint torques that cancel the
    contact force the law holds, held from tick to tick; zero when it holds none).

    Subsystems (their names, ``"<name>.<port>"`` in what follows):

    - ``measured_state`` (a ``PassThrough``): the arm's measured ``[q, v]``, to the tick and
      DiffIK.
    - ``tick`` (``ArmTick``: the DS ``ModulatedDS(law, nominal, period, modulated, baseline,
      X_WS0)`` and the tool's pose command as one Python system a tick on the control plant):
      ``state`` <- ``measured_state``. It measures the tool frame (``x_WF``), evaluates the DS on
      it with the measured force ``F_T_W`` and commands ``X_WE_desired``: the tool frame's
      orientation at the nominal posture turned by the smallest rotation that takes its +z to
      ``-normal`` (``turned_to_normal``; unturned when None), or with ``follow_surface`` turned
      onto the local normal of ``law.surface`` at the commanded point, every tick.
      ``tau_contact``: the torques cancelling the force the law holds. ``ds`` is this system.
    - ``tool_state`` (``SplitFrameState``): ``x_WF`` <- ``tick.x_WF``; outputs ``p_WF``,
      ``v_WF`` (the measured tool point, world frame), split in C++ for loggers.
    - ``diff_ik`` (``DifferentialInverseKinematicsIntegrator`` on the control plant at
      ``period``, integrating from the measured state: ``robot_state`` <- ``measured_state``,
      ``use_robot_state`` <- a constant True, ``X_AE_desired`` <- ``tick.X_WE_desired``; the
      control plant's joint position and velocity limits, a null-space pull
      ``joint_centering_gain`` toward the nominal posture). Output ``joint_positions``.
    """

    tick: ArmTick
    tool_state: object  # SplitFrameState of tick's x_WF
    diff_ik: DifferentialInverseKinematicsIntegrator
    measured: PassThrough  # the measured [q, v], to the tick and DiffIK
    control_plant: MultibodyPlant
    control_tool_frame: object  # the tool frame in control_plant
    nominal_posture: np.ndarray
    R_WE_nominal: RotationMatrix  # the tool frame's orientation at nominal_posture

    @property
    def ds(self) -> ArmTick:
        """The system with the DS's ports (``phase``, ``gamma``, ``omega``, ``last_a_cmd``,
        ``last_x_cmd``, the inputs ``X_WS``, ``V_WS``): the tick."""
        return self.tick

    @property
    def measured_state(self):
        """The input port of the arm's measured ``[q, v]``."""
        return self.measured.get_input_port()

    @property
    def measured_force(self):
        """The input port of the measured wrist force ``F_T_W`` (N, world frame)."""
        return self.tick.GetInputPort("F_T_W")

    @property
    def position_command(self):
        """The output port of DiffIK's joint position command ``q_cmd`` (rad)."""
        return self.diff_ik.GetOutputPort("joint_positions")

    @property
    def torque_command(self):
        """The output port of the contact feed-forward ``tau_contact`` (N m)."""
        return self.tick.GetOutputPort("tau_contact")


def AddContactController(
    builder,
    *,
    control_plant,
    tool_frame,
    law,
    nominal,
    period: float,
    nominal_posture,
    modulated: bool = True,
    baseline: str = "identity",
    X_WS0: RigidTransform | None = None,
    normal=None,
    follow_surface: bool = False,
    joint_centering_gain: float = JOINT_CENTERING_GAIN,
) -> ContactController:
    """Adds the contact controller of one arm to ``builder``; returns a ``ContactController``
    (its subsystems and ports) whose inputs the caller connects (the measured joint state and
    wrist force) and whose outputs it sends (the joint position command and the contact torques).

    ``control_plant`` holds the arm and its tool alone (``MakeControlPlant``); ``tool_frame``,
    the controlled point, is a frame of it. ``law`` (``ContactTransitionLaw``, 3-D) and
    ``nominal`` (a callable ``f(x, xdot)``) make the DS, ``modulated`` false runs ``baseline``
    instead, ``X_WS0`` is the surface body's pose the law was given at; ``period`` (s) is the
    controller's rate. Every body and frame is looked up here, none in a callback. Before
    simulating, start DiffIK at the arm's posture (``SetContactControllerState``).
    """
    n = control_plant.num_positions()
    nominal_posture = np.asarray(nominal_posture, float)
    if nominal_posture.shape != (n,):
        raise ValueError(
            f"nominal_posture = {nominal_posture.tolist()} is invalid: allowed {n} joint "
            "positions (rad), the arm's"
        )
    context = control_plant.CreateDefaultContext()
    control_plant.SetPositions(context, nominal_posture)
    R_WE_nominal = tool_frame.CalcPoseInWorld(context).rotation()
    measured = builder.AddNamedSystem("measured_state", PassThrough(2 * n))

    # One Python system a tick: the tool measured, the DS evaluated and the pose commanded from
    # the measured state read once (``ArmTick``); ``tool_state`` splits the measurement in C++.
    R_ref = R_WE_nominal if normal is None else turned_to_normal(R_WE_nominal, normal)
    surface = law.surface if follow_surface else None
    tick = builder.AddNamedSystem(
        "tick",
        ArmTick(
            control_plant, tool_frame, law, nominal, R_ref, period, modulated=modulated,
            baseline=baseline, X_WS0=X_WS0, surface=surface,
        ),
    )  # fmt: skip
    builder.Connect(measured.get_output_port(), tick.GetInputPort("state"))
    tool_state = builder.AddNamedSystem("tool_state", SplitFrameState(3))
    builder.Connect(tick.GetOutputPort("x_WF"), tool_state.GetInputPort("x_WF"))
    diff_ik = _AddDiffIK(
        builder, control_plant, tool_frame, period=period, nominal_posture=nominal_posture,
        joint_centering_gain=joint_centering_gain, pose=tick.GetOutputPort("X_WE_desired"),
        measured=measured.get_output_port(),
    )  # fmt: skip
    return ContactController(
        tick=tick,
        tool_state=tool_state,
        diff_ik=diff_ik,
        measured=measured,
        control_plant=control_plant,
        control_tool_frame=tool_frame,
        nominal_posture=nominal_posture,
        R_WE_nominal=R_WE_nominal,
    )


def _AddDiffIK(
    builder, control_plant, tool_frame, *, period, nominal_posture, joint_centering_gain, pose,
    measured,
):  # fmt: skip
    """``diff_ik`` (``MakeToolDiffIK``) aiming at the output port ``pose``, integrating from the
    measured state of the output port ``measured`` (``use_robot_state`` a constant True)."""
    diff_ik = builder.AddNamedSystem(
        "diff_ik",
        MakeToolDiffIK(
            control_plant,
            tool_frame,
            period=float(period),
            nominal_posture=nominal_posture,
            joint_centering_gain=joint_centering_gain,
        ),
    )
    builder.Connect(pose, diff_ik.GetInputPort("X_AE_desired"))
    builder.Connect(measured, diff_ik.GetInputPort("robot_state"))
    use_state = builder.AddNamedSystem(
        "use_robot_state", ConstantValueSource(AbstractValue.Make(True))
    )
    builder.Connect(use_state.get_output_port(), diff_ik.GetInputPort("use_robot_state"))
    return diff_ik


def SetContactControllerState(controller: ContactController, root_context, *, q0) -> None:
    """Starts the controller's differential IK at the arm's joint positions ``q0`` in
    ``root_context`` (its output before its first tick is the posture it holds)."""
    diff_ik = controller.diff_ik
    diff_ik.SetPositions(diff_ik.GetMyMutableContextFromRoot(root_context), np.asarray(q0, float))
