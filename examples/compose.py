"""Composing your own diagram: the contact-transition law on an arm of your choice, without a
scenario file or a station builder.

A UR5e (``models/ur5e.sdf``) holds the contact tool above a table top; the law of
``drake_contact.law`` (its numpy parameters, task and surface) and a nominal DS are closed
around it by ``controllers.AddContactControlLoop``: measured joint state and wrist force -> tool
point -> ModulatedDS -> tool pose -> differential IK -> joint velocity servo + inverse-dynamics
feed-forward. Its force row is designed for the tool's tip, its contacts and the sensor in one
call (``controllers.DesignForceRow``). Swap the arm's model, its tool frame and its posture to run
the same law on another robot.

    PYTHONPATH=. python examples/compose.py --duration 10
"""

import argparse

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from drake_contact import controllers
from drake_contact.law import ContactTransitionLaw, ModulationParams, PlaneSurface, Task
from drake_contact.law.nominal import LinearSecondOrderDS
from drake_contact.resources import MakeParser, model_url
from drake_contact.systems.tool_pose_command import turned_to_normal

TABLE_HEIGHT = 0.3  # m: the table top is the plane z = 0.3
POSTURE = np.array([2.84, -1.71, 1.62, -1.48, -1.57, -1.87])  # rad: the tool pointing down


def add_arm_and_tool(plant):
    """The UR5e welded to the world and the contact tool at its flange."""
    parser = MakeParser(plant)
    (arm,) = parser.AddModels(url=model_url("ur5e.sdf"))
    (tool,) = parser.AddModels(url=model_url("contact_tool.sdf"))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("ur5e_link_0", arm))
    plant.WeldFrames(
        plant.GetFrameByName("ur5e_flange", arm), plant.GetFrameByName("tool_mount", tool)
    )
    return parser, arm, tool


def build(servo_bandwidth=100.0, period=0.005):
    """The closed loop; returns ``(diagram, loop, plant, loggers)``."""
    builder = DiagramBuilder()
    config = MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="lagged")
    plant, _ = AddMultibodyPlant(config, builder)
    parser, arm, tool = add_arm_and_tool(plant)
    (table,) = parser.AddModels(url=model_url("surface.sdf"))
    X_WTable = RigidTransform([0.8, 0.0, TABLE_HEIGHT])  # the table top's centre
    plant.WeldFrames(
        plant.world_frame(), plant.GetBodyByName("surface", table).body_frame(), X_WTable
    )

    # What DiffIK and the feed-forward see: the arm and its tool alone.
    control = controllers.MakeControlPlant(lambda p: add_arm_and_tool(p))
    names = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
    joints = [f"ur5e_{name}_joint" for name in names]  # each joint's actuator has its name
    controllers.SetVelocityServoGains(
        plant, arm=arm, joint_actuators=joints,
        M_jj=controllers.mass_matrix_diagonal(control, POSTURE), servo_bandwidth=servo_bandwidth,
    )  # fmt: skip
    plant.Finalize()

    # Scenario 1 (touch x^c, slide, leave at x^l): the inelastic law, holding 2 N in contact.
    surface = PlaneSurface([0.0, 0.0, 1.0], [0.8, 0.0, TABLE_HEIGHT])
    params = ModulationParams(
        rho=0.2, omega=1.4, v=0.01, delta=-0.01, approach_depth=0.02, contact_force=2.0,
        contact_detection="either", slide_speed=0.1,
    )  # fmt: skip
    # The force row for this tool's tip (a 20 mm sphere, 1e7 to 1e9 Pa), a contact up to 50 s/m
    # of dissipation and a wrist sensor 10 ms late with 0.1 N of noise: one call.
    params, design = controllers.DesignForceRow(
        params, period=period, tip_radius=0.02, modulus=[1e7, 1e9], dissipation=[0.0, 50.0],
        force_noise=0.1, force_delay=0.01,
    )  # fmt: skip
    task = Task(contact_point=[0.45, 0.0, TABLE_HEIGHT], leave_point=[0.45, 0.25, TABLE_HEIGHT])
    law = ContactTransitionLaw(surface, params, task)
    nominal = LinearSecondOrderDS(
        D=8.0 * np.eye(3), K=[[2, 0, 0], [0, 2, 0], [0, -6, 2]], target=[0.45, 0.0, 0.4]
    )
    loop = controllers.AddContactControlLoop(
        builder, plant=plant, arm=arm, tool_frame=plant.GetFrameByName("tool_tip", tool),
        control_plant=control, law=law, nominal=nominal, period=period,
        servo_bandwidth=servo_bandwidth, nominal_posture=POSTURE, normal=surface.normal,
        tool_body=plant.GetBodyByName("tool", tool), force_delay=0.01, force_noise=0.1,
    )  # fmt: skip
    controller = loop.controller
    # Once a tick: the tool point's position and velocity, and the DS's command in force.
    loggers = {
        "p_WT": LogVectorOutput(controller.tool_state.GetOutputPort("p_WF"), builder, period),
        "v_WT": LogVectorOutput(controller.tool_state.GetOutputPort("v_WF"), builder, period),
        "x_cmd": LogVectorOutput(controller.ds.GetOutputPort("last_x_cmd"), builder, period),
        # The wrist sensor's true sample of the contact force (world frame, N).
        "F_W": LogVectorOutput(loop.force_sensor.GetOutputPort("F_W_sampled"), builder, period),
    }
    return builder.Build(), loop, plant, loggers


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds")
    args = parser.parse_args(argv)
    diagram, loop, plant, loggers = build()
    controller = loop.controller
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    # Start 0.3 m above the table, at rest, the tool normal to it.
    R_WE = turned_to_normal(controller.R_WE_nominal, [0.0, 0.0, 1.0])
    q0 = controllers.SolveToolIK(
        controller.control_plant, controller.control_tool_frame, [0.45, -0.35, 0.6], R_WE, POSTURE
    )
    controllers.SetContactControlLoopState(loop, plant, context, q0=q0, v0=np.zeros(6))
    simulator.AdvanceTo(args.duration)
    logs = {name: logger.FindLog(context).data().T for name, logger in loggers.items()}
    ds_context = controller.ds.GetMyContextFromRoot(context)
    phase = int(controller.ds.GetOutputPort("phase").Eval(ds_context)[0])
    p, F = logs["p_WT"], logs["F_W"][:, 2]
    print(
        f"t = {args.duration:g} s: tool at {np.round(p[-1], 4)} m, lowest "
        f"{p[:, 2].min() - TABLE_HEIGHT:.4f} m above the table, phase {phase}, largest normal "
        f"force {F.max():.3g} N (held {loop.controller.ds.law.params.contact_force:g} N)"
    )
    return logs


if __name__ == "__main__":
    main()
