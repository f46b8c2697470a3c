"""The planar station: a spherical tool on two prismatic joints above a plane (the paper's Fig. 2)."""

from __future__ import annotations

import functools

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, MatrixGain, ZeroOrderHold

from drake_contact import registry
from drake_contact.registry import StationEntry, register_station
from drake_contact.resources import AddPackageModel, MakeParser
from drake_contact.stations.moving_surface import AddDrivenSurface
from drake_contact.stations.plant import AddStationPlant, ApplyContactProperties, ToolPressCurve
from drake_contact.stations.station import FinishStation, Station
from drake_contact.stations.surfaces import SURFACE, AddCurvedSurfaceBody
from drake_contact.stations.wiring import AddModulatedDS, DsBlocks
from drake_contact.systems import VelocityServoCommand
from drake_contact.systems.frame_state import FrameKinematics, FrameStateOf


def X_WSurface_planar(normal, point) -> RigidTransform:
    """The planar surface frame: its +y along the (x-y plane) normal, origin at the point."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    angle = np.arctan2(-n[0], n[1])  # rotation about z taking +y to n
    return RigidTransform(RotationMatrix.MakeZRotation(angle), [point[0], point[1], 0.0])


def MakePlanarStation(setup, meshcat=None) -> Station:
    """Builds the planar closed loop of ``setup``; returns the ``Station``. The one place that
    hands the scenario's blocks to the builders.

    Exported output ports (``"<instance>.<port>"``): ``tool.p_WT``, ``tool.v_WT`` (the measured tool
    point, x-y), ``tool.F_T_W`` (net contact force on the tool, N, 3-D), ``ds.a_cmd``, ``ds.x_cmd``,
    ``ds.phase``, ``ds.gamma`` (the command in force: the DS's state latched at the last tick),
    ``plant.state``, ``plant.contact_results``. Each logged signal also has a VectorLogSink named
    ``"logger.<name>"`` (``metrics.signals.logged``), sampled every controller period; ``p_WT`` and
    ``v_WT`` are derived after the run from the logged state.

    The servo is velocity-resolved: the plant's joint PD with ``Kp = 0`` and
    ``Kd = 2 m omega_s`` (m the moved mass, ``omega_s = controller.servo_bandwidth``) drives the joints
    at the velocity that reaches the DS's next position in one period (``VelocityServoCommand``),
    held for the period, plus inverse-dynamics feed-forward of the commanded acceleration (gravity
    included): a stand-in for a dynamics-compensated position-controlled robot.
    """
    scenario = setup.scenario
    h = scenario.controller.period
    builder = DiagramBuilder()
    plant, scene_graph, tool_instance, surface_body = AddPlanarPlant(builder, setup)
    flat = registry.surface_shape(scenario.surface.shape).flat
    tool_body = plant.GetBodyByName("tool", tool_instance)
    # The tool point is the sphere's point nearest the surface, centre - r n: on a tilted or curved
    # surface that is not the model's tool_tip (its lowest point along -y).
    center = tool_body.body_frame()
    offset_W = _tip_offset(plant, tool_instance, setup.surface, flat=flat)
    kinematics = FrameKinematics(plant, center, components=(0, 1), offset_W=offset_W)
    tool_state = builder.AddNamedSystem("tool_state", FrameStateOf(kinematics))
    builder.Connect(plant.get_state_output_port(), tool_state.get_input_port())

    ds, wiring = AddModulatedDS(
        builder, plant=plant, law=setup.law, nominal=setup.nominal,
        modulation=scenario.modulation, tool_state=tool_state, tool_body=tool_body,
        surface_body=surface_body, dim=2, **DsBlocks(setup),
    )  # fmt: skip

    # The joints are the tip's coordinates up to a constant offset (the tool does not rotate).
    context = plant.CreateDefaultContext()
    p_center0 = center.CalcPoseInWorld(context).translation()
    p_tip0 = (p_center0 + (offset_W(p_center0) if callable(offset_W) else offset_W))[:2]
    servo_command = builder.AddNamedSystem("servo_command", VelocityServoCommand(2, h, -p_tip0))
    hold_state = builder.AddNamedSystem("servo_hold", ZeroOrderHold(h, 4))
    builder.Connect(ds.GetOutputPort("x_cmd"), servo_command.GetInputPort("x_cmd"))
    builder.Connect(tool_state.GetOutputPort("p_WF"), servo_command.GetInputPort("x"))
    builder.Connect(servo_command.get_output_port(), hold_state.get_input_port())
    builder.Connect(hold_state.get_output_port(), plant.get_desired_state_input_port(tool_instance))
    AddPlanarFeedForward(builder, setup, plant, tool_instance, ds)
    return FinishStation(
        builder, plant=plant, scene_graph=scene_graph, wiring=wiring, tool_body=tool_body,
        tool_kinematics=kinematics, period=h, setup=setup, meshcat=meshcat, ds=ds,
    )  # fmt: skip


def AddPlanarPlant(builder, setup):
    """The planar tool and the surface (a plane welded or driven along ``surface_motion``, or a
    curved body) in a finalized plant, their contact, and the joints' velocity servo (its
    ``Kd = 2 m omega_s``). Returns ``(plant, scene_graph, tool instance, surface body)``."""
    scenario = setup.scenario
    plant, scene_graph = AddStationPlant(
        builder, plant_config=scenario.plant, gravity=scenario.gravity
    )
    parser = MakeParser(plant)
    (tool_instance,) = AddPackageModel(parser, "planar_tool.sdf")
    motion = scenario.surface_motion
    if registry.surface_shape(scenario.surface.shape).flat:
        (surface_instance,) = AddPackageModel(parser, "planar_surface.sdf")
        surface_body = plant.GetBodyByName(SURFACE, surface_instance)
        X_WS0 = X_WSurface_planar(scenario.surface.normal, setup.true_surface.point)
        if motion is None:
            plant.WeldFrames(plant.world_frame(), surface_body.body_frame(), X_WS0)
        else:
            AddDrivenSurface(plant, surface_body, X_WS0, motion, dim=2)
    else:
        surface_body = AddCurvedSurfaceBody(
            plant, surface=scenario.surface, radius=setup.true_surface.radius,
            instance_name="planar_curved_surface", color=(0.6, 0.6, 0.6, 1.0),
        )  # fmt: skip
    tool_body = plant.GetBodyByName("tool", tool_instance)
    ApplyContactProperties(
        plant, scene_graph, tool_body, surface_body, contact=scenario.contact,
        collision_geometry=scenario.surface.collision_geometry, surface_normal_B=(0.0, 1.0, 0.0),
    )  # fmt: skip
    carriage = plant.GetBodyByName("carriage_x", tool_instance)
    moved_mass = {
        "tool_x": carriage.default_mass() + tool_body.default_mass(),
        "tool_y": tool_body.default_mass(),
    }
    for name, mass in moved_mass.items():
        plant.GetJointActuatorByName(name, tool_instance).set_controller_gains(
            PdControllerGains(p=0.0, d=2.0 * mass * scenario.controller.servo_bandwidth)
        )
    plant.Finalize()
    plant.set_name("plant")
    return plant, scene_graph, tool_instance, surface_body


def AddPlanarFeedForward(builder, setup, plant, tool_instance, ds) -> None:
    """Inverse-dynamics feed-forward of the DS's commanded acceleration (gravity included), on the
    tool alone (a control plant, as the iiwa's: a driven surface's joints are not the tool's),
    plus the contact force the law holds, sampled at the ticks, into the tool's actuation."""
    h = setup.scenario.controller.period
    hold_accel = builder.AddNamedSystem("feedforward_hold", ZeroOrderHold(h, 2))
    tool_plant = setup.station.make_control_plant(gravity=setup.scenario.gravity)
    feedforward = builder.AddNamedSystem("feedforward", InverseDynamics(tool_plant))
    feedforward.control_plant = tool_plant  # the binding keeps no reference to its plant
    builder.Connect(ds.GetOutputPort("a_cmd"), hold_accel.get_input_port())
    builder.Connect(hold_accel.get_output_port(), feedforward.get_input_port_desired_acceleration())
    builder.Connect(
        plant.get_state_output_port(tool_instance), feedforward.get_input_port_estimated_state()
    )
    # The held force (the tool's joints are its x and y): the servo then needs no velocity error
    # to carry it.
    held = builder.AddNamedSystem("contact_force_hold", ZeroOrderHold(h, 3))
    builder.Connect(ds.GetOutputPort("F_ff_W"), held.get_input_port())
    cancel = builder.AddNamedSystem("contact_feedforward", MatrixGain(-np.eye(2, 3)))
    builder.Connect(held.get_output_port(), cancel.get_input_port())
    actuation = builder.AddNamedSystem("actuation", Adder(2, 2))
    builder.Connect(feedforward.get_output_port(), actuation.get_input_port(0))
    builder.Connect(cancel.get_output_port(), actuation.get_input_port(1))
    builder.Connect(actuation.get_output_port(), plant.get_actuation_input_port(tool_instance))


def MakeToolPlant(*, gravity):
    """The planar tool alone, finalized, under ``gravity`` (m/s^2, world): the feed-forward's
    model."""
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    AddPackageModel(MakeParser(plant), "planar_tool.sdf")
    plant.mutable_gravity_field().set_gravity_vector(np.asarray(gravity, float))
    plant.Finalize()
    return plant


def _tip_offset(plant, tool_instance, surface, *, flat: bool):
    """``-r n`` (3-D, world) from the sphere's centre to its point nearest the law's ``surface``: a
    constant for a plane (``flat``), a function of the centre's position for a curved surface."""
    tip = plant.GetFrameByName("tool_tip", tool_instance)
    radius = np.linalg.norm(tip.GetFixedPoseInBodyFrame().translation())

    def offset(p_center):
        n = np.zeros(3)
        n[:2] = surface.local_frame(np.asarray(p_center, float)[None, :2])[1][0, :, 0]
        return -radius * n

    return offset if not flat else offset(np.zeros(3))


def SetPlanarInitialState(station: Station, context, setup) -> None:
    """Puts the tool tip at ``initial_position`` (x-y) with ``initial_velocity`` (default rest)."""
    scenario = setup.scenario
    plant = station.plant
    plant_context = plant.GetMyMutableContextFromRoot(context)
    tool = station.tool_body.model_instance()
    center = plant.GetBodyByName("tool", tool).body_frame()
    p_center0 = center.CalcPoseInWorld(plant.CreateDefaultContext()).translation()[:2]
    # Solve p_WT = centre - r n(centre) for the centre: the nearest point's normal is the centre's.
    radius = np.linalg.norm(
        plant.GetFrameByName("tool_tip", tool).GetFixedPoseInBodyFrame().translation()
    )
    start = np.asarray(scenario.initial_position, float)
    n = setup.surface.local_frame(start[None, :])[1][0, :, 0]
    q = start + radius * n - p_center0
    v = np.zeros(2) if scenario.initial_velocity is None else np.asarray(scenario.initial_velocity)
    plant.SetPositions(plant_context, tool, q)
    plant.SetVelocities(plant_context, tool, v)


STATION = register_station(
    StationEntry(
        name="planar",
        dim=2,
        make_station=MakePlanarStation,
        set_initial_state=SetPlanarInitialState,
        tool_body="planar_tool",
        make_control_plant=MakeToolPlant,
        press_curve=functools.partial(ToolPressCurve, "planar_tool.sdf"),
        description="a spherical tool on two prismatic joints above a plane (Fig. 2)",
    )
)
