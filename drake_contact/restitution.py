"""The coefficient of restitution a contact model gives, measured by a free-drop run.

The tool (its compliant tip down) is released just above the rigid surface at the impact speed, with
nothing else attached; COR = (normal speed when it leaves) / (normal speed when it arrives). This
names what a contact preset means physically (Hunt-Crossley d, SAP relaxation time and the discrete
solver's own dissipation all enter), so maps and tables can read in COR, not in solver parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from drake_contact import checks as _v
from drake_contact.resources import MakeParser, model_url
from drake_contact.scenario import ContactConfig, default_plant_config, validate_plant
from drake_contact.stations.contact import AddStationPlant, ApplyContactProperties
from drake_contact.systems import ToolContactForce

#: The tools a drop can use: model file, body, tip frame. The contact tool falls free (6 DoF),
#: the planar tool on its prismatic joints onto the planar surface (normal +y).
TOOLS = {
    "contact_tool": ("contact_tool.sdf", "tool", "tool_tip"),
    "planar_tool": ("planar_tool.sdf", "tool", "tool_tip"),
}


@dataclass
class DropResult:
    impact_speed: float  # m/s, normal speed at arrival (> 0)
    rebound_speed: float  # m/s, normal speed when contact ended (> 0 means it left)
    cor: float  # rebound / impact
    contact_duration: float  # s
    peak_force: float  # N
    separated: bool  # False if the tool never left the surface within the run


def MeasureRestitution(
    contact: ContactConfig,
    plant: MultibodyPlantConfig | None = None,
    impact_speed: float = 0.5,
    tool: str = "contact_tool",
    duration: float = 0.5,
    simulator_config: SimulatorConfig | None = None,
) -> DropResult:
    """Drops the tool onto the surface at ``impact_speed`` (m/s) and measures the restitution, on
    Drake's ``plant`` config (default: the stations', ``scenario.default_plant_config``), without
    gravity, under Drake's ``simulator_config`` (default: Drake's)."""
    speed = _v.positive("impact_speed", impact_speed)
    _v.choice("tool", tool, tuple(TOOLS))
    plant_config = default_plant_config() if plant is None else plant
    gravity = [0.0, 0.0, 0.0]
    validate_plant(plant_config, contact=contact, gravity=gravity)
    builder = DiagramBuilder()
    mbp, scene_graph = AddStationPlant(builder, plant_config=plant_config, gravity=gravity)
    parser = MakeParser(mbp)
    filename, body_name, tip_name = TOOLS[tool]
    parser.AddModels(url=model_url(filename))
    planar = tool == "planar_tool"
    parser.AddModels(url=model_url("planar_surface.sdf" if planar else "surface.sdf"))
    tool_body = mbp.GetBodyByName(body_name)
    surface_body = mbp.GetBodyByName("surface")
    mbp.WeldFrames(mbp.world_frame(), surface_body.body_frame(), RigidTransform())
    ApplyContactProperties(mbp, scene_graph, tool_body, surface_body, contact=contact)
    mbp.Finalize()
    force = builder.AddSystem(ToolContactForce(mbp, tool_body))
    builder.Connect(mbp.get_contact_results_output_port(), force.get_input_port())
    dt = plant_config.time_step
    force_log = LogVectorOutput(force.get_output_port(), builder, publish_period=dt)
    state_log = LogVectorOutput(mbp.get_state_output_port(), builder, publish_period=dt)
    diagram = builder.Build()

    simulator = Simulator(diagram)
    ApplySimulatorConfig(simulator_config or SimulatorConfig(), simulator)
    context = simulator.get_mutable_context()
    plant_context = mbp.GetMyMutableContextFromRoot(context)
    tip = mbp.GetFrameByName(tip_name)
    p_BT = tip.GetFixedPoseInBodyFrame().translation()
    gap = min(1e-3, 0.01 * speed)  # m: it touches within 10 ms at any speed
    if planar:
        # On its joints: the tip (the sphere's lowest point) just above y = 0, falling along -y.
        mbp.SetPositions(plant_context, [0.0, gap - p_BT[1]])
        mbp.SetVelocities(plant_context, [0.0, -speed])
        normal_velocity_index = mbp.num_positions() + 1
    else:
        # Free, tip down (the tool's +z along world -z), the tip just above the plane.
        R = RotationMatrix.MakeXRotation(np.pi)
        p_WB = np.array([0.0, 0.0, gap]) - R.multiply(p_BT)
        mbp.SetFreeBodyPose(plant_context, tool_body, RigidTransform(R, p_WB))
        mbp.SetFreeBodySpatialVelocity(
            plant_context, tool_body, SpatialVelocity(np.zeros(3), np.array([0.0, 0.0, -speed]))
        )
        # A free body's velocity is [w, v]: the normal velocity is its last component.
        normal_velocity_index = mbp.num_positions() + 5
    simulator.AdvanceTo(duration)

    f = force_log.FindLog(context).data()[1 if planar else 2]
    t = force_log.FindLog(context).sample_times()
    states = state_log.FindLog(context).data()
    vz = states[normal_velocity_index]
    touching = np.flatnonzero(f > 1e-4)
    if touching.size == 0:
        raise RuntimeError("the tool never touched the surface in the drop")
    start = touching[0]
    gaps = np.flatnonzero(f[start:] <= 1e-4)
    separated = gaps.size > 0
    end = start + (gaps[0] if separated else len(f) - 1 - start)
    v_in = -vz[max(start - 1, 0)]
    v_out = vz[end] if separated else 0.0
    return DropResult(
        impact_speed=float(v_in),
        rebound_speed=float(v_out),
        cor=float(max(v_out, 0.0) / v_in),
        contact_duration=float(t[end] - t[start]),
        peak_force=float(f.max()),
        separated=bool(separated),
    )
