"""The diagrams ``drake-contact bench station`` times beside an arm station (``bench.station``): its
plant alone, the all-C++ yardstick loop, and its plant replayed open loop. Each is built from the station's own
plant builder and parameters (``stations.arm``), so the comparison is of like with like."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    ConstantValueSource,
    ConstantVectorSource,
    LogVectorOutput,
    TrajectorySource,
    ZeroOrderHold,
)
from pydrake.trajectories import PiecewisePolynomial

from drake_contact.controllers.control_loop import SERVO_DAMPING
from drake_contact.stations.arm import (
    TIP_FRAME,
    AddArmPlant,
    AddServoedArmPlant,
    MakeStationDiffIK,
    PlantBlocks,
    SolveToolNormalIK,
    nominal_mass_matrix_diagonal,
)
from drake_contact.systems.joint_servo_command import JointServoCommand

#: m: how far the resting tool tip is set into the table top at the start of every timed run.
REST_DEPTH = 1e-4


@dataclass(frozen=True)
class BenchRig:
    """A diagram to time and what starting it needs: its plant and arm instance, and its DiffIK
    and servo command when it has them (their state starts from the arm's)."""

    diagram: object
    plant: object
    arm: object  # ModelInstanceIndex
    diff_ik: object | None = None
    servo: object | None = None


def StationRig(station) -> BenchRig:
    """An arm ``stations.Station`` as a ``BenchRig``."""
    loop = station.control_loop
    return BenchRig(
        station.diagram, station.plant, loop.arm, loop.controller.diff_ik, loop.servo.command
    )


def rest_posture(plant, setup, in_contact: bool = True) -> np.ndarray:
    """The arm's joint positions with the tool normal to the table, its tip at the contact point
    moved onto the physical table top and ``REST_DEPTH`` into it (or, ``in_contact`` false, at the
    scenario's ``initial_position``, clear of the table)."""
    scenario = setup.scenario
    n = np.asarray(scenario.surface.normal, float)
    n = n / np.linalg.norm(n)
    c = np.asarray(scenario.contact_point, float)
    # The table top: the law's plane moved by surface_offset (a fender's: its markers' plane).
    table = setup.surface.point + scenario.surface_offset * setup.surface.normal
    p = c + (n @ (table - c) - REST_DEPTH) * n
    if not in_contact:
        p = np.asarray(scenario.initial_position, float)
    q0 = SolveToolNormalIK(plant, setup.station.arm, p, n)
    if q0 is None:
        raise ValueError(
            f"{p.tolist()} is out of the arm's reach with the tool normal to the table"
        )
    return q0


def MakePlantAlone(setup, in_contact: bool = True) -> tuple[BenchRig, np.ndarray, object]:
    """(a): the station's plant and scene graph (``AddArmPlant``) alone, the tool resting on the
    table: the joint servo (the station's ``Kd = 2 M_jj omega_s`` with ``Kp = M_jj omega_s^2``)
    holds the rest posture, a constant actuation cancels gravity there. No controller systems.
    ``in_contact`` false: the same, the tool held at ``initial_position`` instead. Returns
    ``(rig, rest posture, tool body)``."""
    scenario = setup.scenario
    arm = setup.station.arm
    builder = DiagramBuilder()
    plant, _, arm_instance, tool_body = AddArmPlant(builder, arm, **PlantBlocks(setup))
    w = scenario.controller.servo_bandwidth
    for name, m in zip(arm.joint_actuators, nominal_mass_matrix_diagonal(arm), strict=True):
        plant.GetJointActuatorByName(name, arm_instance).set_controller_gains(
            PdControllerGains(p=m * w * w, d=2.0 * m * w)
        )
    plant.Finalize()
    plant.set_name("plant")
    q0 = rest_posture(plant, setup, in_contact)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    tau = -plant.CalcGravityGeneralizedForces(context)
    u = np.linalg.lstsq(plant.MakeActuationMatrix(), tau, rcond=None)[0]
    desired = builder.AddNamedSystem(
        "desired_state", ConstantVectorSource(np.concatenate([q0, np.zeros_like(q0)]))
    )
    builder.Connect(desired.get_output_port(), plant.get_desired_state_input_port(arm_instance))
    actuation = builder.AddNamedSystem("gravity_compensation", ConstantVectorSource(u))
    builder.Connect(actuation.get_output_port(), plant.get_actuation_input_port())
    diagram = builder.Build()
    diagram.set_name(f"plant_alone[{scenario.name}]")
    return BenchRig(diagram, plant, arm_instance), q0, tool_body


def MakeCxxYardstick(setup) -> BenchRig:
    """(c): the closed loop a user would have written without Python, from the station's own
    plant (``AddServoedArmPlant``) and parameters: the station's velocity servo gains
    (``Kp = 0``, ``Kd = 2 M_jj omega_s``), its ``JointServoCommand`` (C++), ``InverseDynamics``
    feed-forward on the same control plant, a ``DifferentialInverseKinematicsIntegrator`` with the
    station's parameters holding the tool tip's rest pose, and six ``VectorLogSink`` at the
    controller period. Its actuation is the station's: the inverse dynamics plus a contact
    torque held over each tick (``AddJointServo``'s ``actuation`` adds the tick's latched
    ``tau_contact``; here a ``ZeroOrderHold`` of zero torques, sampled every period, in C++),
    through an ``Adder``. Start it like the station, with the tool resting at x^c."""
    scenario = setup.scenario
    arm = setup.station.arm
    h, w = scenario.controller.period, scenario.controller.servo_bandwidth
    builder = DiagramBuilder()
    plant, _, arm_instance, _ = AddServoedArmPlant(builder, arm, setup)
    control = setup.station.make_control_plant(gravity=scenario.gravity)
    q0 = rest_posture(control, setup)
    control_context = control.CreateDefaultContext()
    control.SetPositions(control_context, q0)
    X_WE = control.GetFrameByName(TIP_FRAME).CalcPoseInWorld(control_context)
    diff_ik = builder.AddNamedSystem("diff_ik", MakeStationDiffIK(arm, control, h))
    pose = builder.AddNamedSystem("pose", ConstantValueSource(AbstractValue.Make(X_WE)))
    use_state = builder.AddNamedSystem("use_state", ConstantValueSource(AbstractValue.Make(True)))
    arm_state = plant.get_state_output_port(arm_instance)
    builder.Connect(pose.get_output_port(), diff_ik.GetInputPort("X_AE_desired"))
    builder.Connect(use_state.get_output_port(), diff_ik.GetInputPort("use_robot_state"))
    builder.Connect(arm_state, diff_ik.GetInputPort("robot_state"))
    servo = builder.AddNamedSystem(
        "servo_command",
        JointServoCommand(len(arm.joint_actuators), h, SERVO_DAMPING * w, scenario.plant.time_step),
    )
    builder.Connect(diff_ik.GetOutputPort("joint_positions"), servo.GetInputPort("q_cmd"))
    builder.Connect(arm_state, servo.GetInputPort("state"))
    builder.Connect(
        servo.GetOutputPort("desired_state"), plant.get_desired_state_input_port(arm_instance)
    )
    feedforward = builder.AddNamedSystem("feedforward", InverseDynamics(control))
    feedforward.control_plant = control  # the binding keeps no reference to its plant
    builder.Connect(
        servo.GetOutputPort("desired_acceleration"),
        feedforward.get_input_port_desired_acceleration(),
    )
    builder.Connect(arm_state, feedforward.get_input_port_estimated_state())
    # The contact force feed-forward path: a held torque (zero: this loop holds no sensed
    # force) summed with the inverse dynamics, as the station's actuation is.
    n = len(arm.joint_actuators)
    no_force = builder.AddNamedSystem("no_contact_force", ConstantVectorSource(np.zeros(n)))
    contact = builder.AddNamedSystem("contact_feedforward", ZeroOrderHold(h, n))
    builder.Connect(no_force.get_output_port(), contact.get_input_port())
    actuation = builder.AddNamedSystem("actuation", Adder(2, n))
    builder.Connect(feedforward.get_output_port(), actuation.get_input_port(0))
    builder.Connect(contact.get_output_port(), actuation.get_input_port(1))
    builder.Connect(actuation.get_output_port(), plant.get_actuation_input_port(arm_instance))
    for port in (
        plant.get_state_output_port(),
        arm_state,
        diff_ik.GetOutputPort("joint_positions"),
        servo.GetOutputPort("desired_state"),
        servo.GetOutputPort("desired_acceleration"),
        feedforward.get_output_port(),
    ):
        LogVectorOutput(port, builder, publish_period=h)
    diagram = builder.Build()
    diagram.set_name(f"cxx_yardstick[{scenario.name}]")
    return BenchRig(diagram, plant, arm_instance, diff_ik, servo)


def MakePlantReplay(setup, times, desired, actuation) -> BenchRig:
    """The station's plant (``AddServoedArmPlant``) driven open loop by ``desired`` states and
    ``actuation`` recorded at the plant steps ``times`` of a station's run, replayed by C++
    ``TrajectorySource``s (zero-order holds at the plant steps)."""
    builder = DiagramBuilder()
    replay, _, replay_arm, _ = AddServoedArmPlant(builder, setup.station.arm, setup)
    h = replay.time_step()
    breaks = np.append(times, times[-1] + h)
    for values, port in (
        (desired, replay.get_desired_state_input_port(replay_arm)),
        (actuation, replay.get_actuation_input_port(replay_arm)),
    ):
        samples = np.array(values + values[-1:]).T
        source = builder.AddSystem(
            TrajectorySource(PiecewisePolynomial.ZeroOrderHold(breaks, samples))
        )
        builder.Connect(source.get_output_port(), port)
    diagram = builder.Build()
    diagram.set_name(f"plant_replay[{setup.scenario.name}]")
    return BenchRig(diagram, replay, replay_arm)
