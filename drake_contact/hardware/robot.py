"""The robot side (``drake-contact hardware sim``): the scenario's arm, tool and surface (the true
one: an uncertain surface's offset lives only here) in a ``MultibodyPlant`` driven over LCM by its
driver (``drivers.ApplyRobotDrivers``), publishing the iiwa's status and the tool's wrist force on
an F/T channel, as a robot and its driver would. For labs without a robot, and for the tests."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from drake import lcmt_force_torque
from pydrake.multibody.parsing import (
    AddModel,
    AddWeld,
    ModelDirective,
    ModelDirectives,
    ProcessModelDirectives,
)
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import ApplyLcmBusConfig, LcmBuses, LcmInterfaceSystem, LcmPublisherSystem

from drake_contact.controllers import AddWristForceSensor
from drake_contact.hardware.drivers import (
    ApplyRobotDrivers,
    BeforeFinalize,
    SetStationServoDriverState,
    robot_drivers,
)
from drake_contact.hardware.wrist_force import SENSOR_FRAME, ForceTorqueMessage
from drake_contact.resources import MakeParser, model_url
from drake_contact.stations.arm import TIP_FRAME, TOOL, SolveToolNormalIK, start_normal
from drake_contact.stations.plant import AddStationPlant, ApplyContactProperties
from drake_contact.stations.station import LogPlantSteps
from drake_contact.stations.surfaces import SURFACE, AddSurfaceModel
from drake_contact.stations.wiring import FORCE_SENSOR_STREAM
from drake_contact.systems.frame_state import FrameKinematics


@dataclass(frozen=True)
class RobotSide:
    """What ``MakeRobotSide`` built: the Diagram, its plant and arm, the LCM bus its driver and
    F/T sensor use, the drivers' systems a start needs, and what the run's plant-step logs read
    (``run.logs.plant_step_logs``: the plant's loggers, the tool, a kinematics of the tool tip, the
    welded surface's pose)."""

    diagram: object
    plant: object
    arm: object  # ModelInstanceIndex
    lcm: object  # DrakeLcmInterface of the driver's bus
    drivers: dict
    started: dict  # the drivers' systems a start needs (StationServoDriver)
    tool_body: object
    tool_kinematics: FrameKinematics
    plant_logger: object
    contact_loggers: tuple
    surface_pose: np.ndarray
    surface_state: object | None = None


def ArmDirectives(arm) -> ModelDirectives:
    """``arm`` (a ``stations.arm.ArmModel``) and the contact tool as Drake model directives: the
    form ``ApplyDriverConfigs`` finds a driven model and its hand in."""
    return ModelDirectives(
        directives=[
            ModelDirective(add_model=AddModel(name=arm.instance, file=model_url(arm.model_file))),
            ModelDirective(
                add_weld=AddWeld(parent="world", child=f"{arm.instance}::{arm.base_frame}")
            ),
            ModelDirective(add_model=AddModel(name=TOOL, file=model_url("contact_tool.sdf"))),
            ModelDirective(
                add_weld=AddWeld(
                    parent=f"{arm.instance}::{arm.flange_frame}", child=f"{TOOL}::tool_mount"
                )
            ),
        ]
    )


def _AddLcmBuses(builder, scenario, lcm):
    """The scenario's ``lcm_buses`` (``ApplyLcmBusConfig``), or, for a run in one process, the
    given ``lcm`` as every bus (pumped by an ``LcmInterfaceSystem``)."""
    if lcm is None:
        return ApplyLcmBusConfig(lcm_buses=scenario.lcm_buses, builder=builder)
    buses = LcmBuses()
    for name in scenario.lcm_buses:
        buses.Add(name, lcm)
    builder.AddNamedSystem("lcm", LcmInterfaceSystem(lcm))
    return buses


def MakeRobotSide(setup, lcm=None) -> RobotSide:
    """The robot side of ``setup`` (its station's arm; ``hardware.robot_start`` is where it starts).

    ``lcm``: a ``DrakeLcm`` the robot side and a controller in the same process share (a
    ``memq://`` one: the tests' lockstep); None: the scenario's ``lcm_buses``."""
    scenario = setup.scenario
    arm = setup.station.arm
    drivers = robot_drivers(setup)
    builder = DiagramBuilder()
    plant, scene_graph = AddStationPlant(
        builder, plant_config=scenario.plant, gravity=scenario.gravity
    )
    parser = MakeParser(plant)
    models = ProcessModelDirectives(ArmDirectives(arm), plant, parser)
    instance = AddSurfaceModel(
        plant, parser, surface=scenario.surface, true_surface=setup.true_surface,
        surface_motion=None, fender=scenario.fender,
    )  # fmt: skip
    tool_body = plant.GetBodyByName("tool", plant.GetModelInstanceByName(TOOL))
    ApplyContactProperties(
        plant, scene_graph, tool_body, plant.GetBodyByName(SURFACE, instance),
        contact=scenario.contact, collision_geometry=scenario.surface.collision_geometry,
    )  # fmt: skip
    BeforeFinalize(plant, drivers, arm=arm, scenario=scenario)
    plant.Finalize()
    plant.set_name("plant")
    buses = _AddLcmBuses(builder, scenario, lcm)
    started = ApplyRobotDrivers(
        builder, drivers, plant=plant, models=models, lcm_buses=buses, setup=setup
    )
    bus = next(iter(drivers.values())).lcm_bus
    driver_lcm = buses.Find("the F/T sensor", bus)
    _AddForceTorqueChannel(builder, setup, plant=plant, tool_body=tool_body, lcm=driver_lcm)
    plant_logger, contact_loggers = LogPlantSteps(builder, plant)
    diagram = builder.Build()
    diagram.set_name(f"robot_side[{scenario.name}]")
    X_WS = plant.GetBodyByName(SURFACE, instance).EvalPoseInWorld(plant.CreateDefaultContext())
    return RobotSide(
        diagram=diagram, plant=plant, arm=plant.GetModelInstanceByName(arm.instance),
        lcm=driver_lcm, drivers=drivers, started=started, tool_body=tool_body,
        tool_kinematics=FrameKinematics(plant, plant.GetFrameByName(TIP_FRAME)),
        plant_logger=plant_logger, contact_loggers=contact_loggers,
        surface_pose=np.concatenate([X_WS.translation(), X_WS.rotation().matrix().ravel()]),
    )  # fmt: skip


def _AddForceTorqueChannel(builder, setup, *, plant, tool_body, lcm):
    """The wrist F/T sensor on the robot side: the tool's net contact force sampled every
    ``hardware.force_period`` with the scenario's ``sensing.force_noise`` and ``force_delay``
    (``controllers.AddWristForceSensor``), in the sensor frame (``ForceTorqueMessage``),
    published on ``hardware.force_channel`` at the same period."""
    scenario = setup.scenario
    period = scenario.hardware.force_period
    sensor = AddWristForceSensor(
        builder, plant=plant, tool_body=tool_body, period=period,
        delay=scenario.sensing.force_delay, noise=scenario.sensing.force_noise,
        seed=(scenario.seed, FORCE_SENSOR_STREAM),
    )  # fmt: skip
    frame = plant.GetFrameByName(SENSOR_FRAME, tool_body.model_instance())
    message = builder.AddNamedSystem("force_torque_message", ForceTorqueMessage(plant, frame))
    builder.Connect(sensor.GetOutputPort("F_W_sensed"), message.GetInputPort("F_W"))
    builder.Connect(plant.get_body_poses_output_port(), message.GetInputPort("body_poses"))
    publisher = builder.AddNamedSystem(
        "force_torque_publisher",
        LcmPublisherSystem.Make(
            scenario.hardware.force_channel, lcmt_force_torque, lcm, publish_period=period
        ),
    )
    builder.Connect(message.get_output_port(), publisher.get_input_port())


def robot_start_posture(setup) -> np.ndarray:
    """The arm's joint positions at the robot's start: its tool tip at ``hardware.robot_start``
    (``initial_position`` when None), normal to the surface; raises ValueError naming the field
    when the arm cannot reach it so."""
    from drake_contact import checks as _v

    scenario = setup.scenario
    start = scenario.hardware.robot_start
    field = "hardware.robot_start"
    if start is None:
        start, field = scenario.initial_position, "initial_position"
    control = setup.station.make_control_plant(gravity=scenario.gravity)
    q0 = SolveToolNormalIK(control, setup.station.arm, start, start_normal(setup))
    if q0 is None:
        _v.fail(field, start, "a point the arm reaches with the tool normal to the surface")
    return q0


def SetRobotSideState(robot: RobotSide, root_context, setup) -> np.ndarray:
    """Puts the robot at rest at its start (``robot_start_posture``) in ``root_context``, its
    drivers' samples there; returns the posture."""
    q0 = robot_start_posture(setup)
    plant_context = robot.plant.GetMyMutableContextFromRoot(root_context)
    robot.plant.SetPositions(plant_context, robot.arm, q0)
    robot.plant.SetVelocities(plant_context, robot.arm, np.zeros_like(q0))
    for added in robot.started.values():
        SetStationServoDriverState(added, root_context, np.concatenate([q0, np.zeros_like(q0)]))
    return q0
