"""The contact controller closed on a simulated arm: the plant's arm state is its measured joint
state, a simulated wrist F/T sensor its measured force, and a joint velocity servo with an
inverse-dynamics feed-forward (a stand-in for a robot's joint position control) realizes its
commands. On a robot the robot's own servo and sensor take their places.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.primitives import Adder

from drake_contact.controllers.contact_controller import (
    AddContactController,
    ContactController,
    SetContactControllerState,
)
from drake_contact.controllers.kinematics import JOINT_CENTERING_GAIN
from drake_contact.systems.force_sensor import ForceSensor
from drake_contact.systems.joint_servo_command import JointServoCommand, SetJointServoSample

#: ``Kd = SERVO_DAMPING M_jj omega_s``: the velocity servo's joint damping for a
#: ``servo_bandwidth`` omega_s; its first-order rate on a joint is then ``SERVO_DAMPING omega_s``.
SERVO_DAMPING = 2.0


def SetVelocityServoGains(plant, *, arm, joint_actuators, M_jj, servo_bandwidth) -> None:
    """The plant's joint PD of ``arm`` as a velocity servo: ``Kp = 0``, ``Kd = 2 M_jj omega_s``
    for each named joint actuator. Call before ``plant.Finalize()`` (the PD's desired-state input
    exists only for actuators given gains by then)."""
    for name, m in zip(joint_actuators, M_jj, strict=True):
        plant.GetJointActuatorByName(name, arm).set_controller_gains(
            PdControllerGains(p=0.0, d=SERVO_DAMPING * m * float(servo_bandwidth))
        )


@dataclass(frozen=True)
class JointServo:
    """What ``AddJointServo`` added: the servo's command, the feed-forward and their sum."""

    command: object  # JointServoCommand
    feedforward: InverseDynamics
    actuation: Adder  # feedforward + the contact torques


def AddJointServo(
    builder, *, plant, arm, control_plant, position_command, torque_command, period: float,
    servo_bandwidth: float,
) -> JointServo:  # fmt: skip
    """A simulated arm's joint servo, closed on ``plant``'s ``arm`` (its velocity-servo gains set,
    ``SetVelocityServoGains``): ``q_cmd`` from the output port ``position_command``, the torques
    of ``torque_command`` added to the actuation.

    - ``servo_command`` (``JointServoCommand`` for the plant's time step): ``q_cmd`` <- ``position_command``, ``state`` <- the arm's state; output
      ``desired_state`` -> ``plant``'s desired-state input of ``arm``.
    - ``feedforward`` (``InverseDynamics`` of ``control_plant``):
      ``desired_acceleration`` <- ``servo_command``, ``estimated_state`` <- the arm's state.
    - ``actuation`` (an ``Adder``): ``feedforward`` + ``torque_command`` -> ``plant``'s actuation
      input of ``arm``. Without the contact torques the velocity servo needs a velocity error to
      carry a held force, and the tool gives way in proportion to it.
    """
    n = plant.num_positions(arm)
    arm_state = plant.get_state_output_port(arm)
    servo = builder.AddNamedSystem(
        "servo_command",
        JointServoCommand(n, period, SERVO_DAMPING * servo_bandwidth, plant.time_step()),
    )
    builder.Connect(position_command, servo.GetInputPort("q_cmd"))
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
    builder.Connect(torque_command, actuation.get_input_port(1))
    builder.Connect(actuation.get_output_port(), plant.get_actuation_input_port(arm))
    return JointServo(command=servo, feedforward=feedforward, actuation=actuation)


def AddWristForceSensor(
    builder, *, plant, tool_body, period: float, delay: float = 0.0, noise: float = 0.0, seed=0
) -> ForceSensor:
    """A simulated wrist F/T sensor named ``force_sensor``: the net contact force on
    ``tool_body`` from ``plant``'s contact results, sampled every ``period``, ``delay`` s late,
    ``noise`` N per axis from ``default_rng(seed)`` (``ForceSensor``). Its ``F_W_sensed`` is
    what a controller reads, ``F_W_sampled`` the true force of the last sample."""
    sensor = builder.AddNamedSystem(
        "force_sensor",
        ForceSensor(
            period=period, delay=delay, noise=noise, seed=seed, plant=plant, tool_body=tool_body
        ),
    )
    builder.Connect(plant.get_contact_results_output_port(), sensor.get_input_port())
    return sensor


@dataclass(frozen=True)
class ContactControlLoop:
    """What ``AddContactControlLoop`` added: the controller, the simulated arm's servo, its wrist
    force sensor (None without a tool body) and the arm's model instance in the plant."""

    controller: ContactController
    servo: JointServo
    force_sensor: ForceSensor | None
    arm: object  # ModelInstanceIndex in the plant


def AddContactControlLoop(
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
    X_WS0=None,
    normal=None,
    follow_surface: bool = False,
    joint_centering_gain: float = JOINT_CENTERING_GAIN,
    tool_body=None,
    force_delay: float = 0.0,
    force_noise: float = 0.0,
    force_seed=0,
) -> ContactControlLoop:
    """Adds the contact controller of one arm to ``builder`` and closes it on ``plant`` (one call
    for a simulated arm); returns a ``ContactControlLoop``.

    ``plant`` is finalized, with the velocity-servo gains set on ``arm``'s actuators
    (``SetVelocityServoGains``); ``tool_frame`` is the controlled point, a frame of ``plant``
    rigidly attached to the arm; ``control_plant`` holds the arm and its tool alone with the same
    joints in the same order and a frame of ``tool_frame``'s name in ``tool_frame``'s model
    instance name (``MakeControlPlant``). The controller (``AddContactController``, with ``law``,
    ``nominal``, ``period``, ``nominal_posture`` and the keywords it takes) measures
    ``plant``'s state of ``arm``; its commands go to the arm's joint servo (``AddJointServo``,
    ``servo_bandwidth``).

    ``tool_body`` (a body of ``plant``, None by default) gives the controller its measured force:
    a simulated wrist sensor of the net contact force on it (``AddWristForceSensor``, sampled
    every ``period``, ``force_delay`` s late, ``force_noise`` N per axis from
    ``default_rng(force_seed)``). Without it the controller's ``measured_force`` is left to the
    caller (unconnected: no force row, no force latch). Before simulating set the initial state
    with ``SetContactControlLoopState``.
    """
    instance_name = plant.GetModelInstanceName(tool_frame.model_instance())
    control_tool_frame = control_plant.GetFrameByName(
        tool_frame.name(), control_plant.GetModelInstanceByName(instance_name)
    )
    n = plant.num_positions(arm)
    if control_plant.num_positions() != n:
        raise ValueError(
            f"control_plant with {control_plant.num_positions()} positions is invalid: allowed "
            f"the arm's {n} (the arm and its tool alone)"
        )
    controller = AddContactController(
        builder, control_plant=control_plant, tool_frame=control_tool_frame, law=law,
        nominal=nominal, period=period, nominal_posture=nominal_posture, modulated=modulated,
        baseline=baseline, X_WS0=X_WS0, normal=normal, follow_surface=follow_surface,
        joint_centering_gain=joint_centering_gain,
    )  # fmt: skip
    builder.Connect(plant.get_state_output_port(arm), controller.measured_state)
    force_sensor = None
    if tool_body is not None:
        force_sensor = AddWristForceSensor(
            builder, plant=plant, tool_body=tool_body, period=period, delay=force_delay,
            noise=force_noise, seed=force_seed,
        )  # fmt: skip
        builder.Connect(force_sensor.GetOutputPort("F_W_sensed"), controller.measured_force)
    servo = AddJointServo(
        builder, plant=plant, arm=arm, control_plant=control_plant,
        position_command=controller.position_command, torque_command=controller.torque_command,
        period=period, servo_bandwidth=servo_bandwidth,
    )  # fmt: skip
    return ContactControlLoop(
        controller=controller, servo=servo, force_sensor=force_sensor, arm=arm
    )


def SetContactControlLoopState(loop: ContactControlLoop, plant, root_context, *, q0, v0) -> None:
    """Puts the arm at ``[q0, v0]`` in ``root_context`` and starts the differential IK and the
    servo's held sample from that state (a zero-order hold has no initialization event)."""
    q0, v0 = np.asarray(q0, float), np.asarray(v0, float)
    plant_context = plant.GetMyMutableContextFromRoot(root_context)
    plant.SetPositions(plant_context, loop.arm, q0)
    plant.SetVelocities(plant_context, loop.arm, v0)
    SetContactControllerState(loop.controller, root_context, q0=q0)
    SetJointServoSample(loop.servo.command, root_context, np.concatenate([q0, v0]))
