"""The free-drop rig of ``studies.restitution``: a tool alone above a welded surface, no gravity,
its contact force and state logged at every plant step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from drake_contact.resources import MakeParser, model_url
from drake_contact.stations.plant import AddStationPlant, ApplyContactProperties
from drake_contact.systems import ToolContactForce

#: The tools a drop can use: model file, body, tip frame. The contact tool falls free (6 DoF),
#: the planar tool on its prismatic joints onto the planar surface (normal +y).
DROP_TOOLS = {
    "contact_tool": ("contact_tool.sdf", "tool", "tool_tip"),
    "planar_tool": ("planar_tool.sdf", "tool", "tool_tip"),
}


@dataclass(frozen=True)
class DropStation:
    """The rig's Diagram and handles: its plant, the tool body and tip frame, the loggers of the
    tool's contact force and of the plant's state; ``planar`` when the tool is the planar one."""

    diagram: object
    plant: object
    tool_body: object
    tip: object
    force_logger: object
    state_logger: object
    planar: bool


def MakeDropStation(contact, plant_config, tool: str = "contact_tool") -> DropStation:
    """The rig of ``tool`` (a ``DROP_TOOLS`` name) on Drake's ``plant_config`` without gravity,
    the contact between the tool tip and the surface ``contact`` (its preset applied)."""
    gravity = [0.0, 0.0, 0.0]
    builder = DiagramBuilder()
    mbp, scene_graph = AddStationPlant(builder, plant_config=plant_config, gravity=gravity)
    parser = MakeParser(mbp)
    filename, body_name, tip_name = DROP_TOOLS[tool]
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
    tip = mbp.GetFrameByName(tip_name)
    return DropStation(diagram, mbp, tool_body, tip, force_log, state_log, planar)


def SetDropState(drop: DropStation, context, speed: float) -> int:
    """The tool tip just above the surface, moving into it at ``speed`` (m/s), in the root
    ``context``; returns the index of its normal velocity in the plant's state."""
    mbp, tool_body = drop.plant, drop.tool_body
    plant_context = mbp.GetMyMutableContextFromRoot(context)
    p_BT = drop.tip.GetFixedPoseInBodyFrame().translation()
    gap = min(1e-3, 0.01 * speed)  # m: it touches within 10 ms at any speed
    if drop.planar:
        # On its joints: the tip (the sphere's lowest point) just above y = 0, falling along -y.
        mbp.SetPositions(plant_context, [0.0, gap - p_BT[1]])
        mbp.SetVelocities(plant_context, [0.0, -speed])
        return mbp.num_positions() + 1
    # Free, tip down (the tool's +z along world -z), the tip just above the plane.
    R = RotationMatrix.MakeXRotation(np.pi)
    p_WB = np.array([0.0, 0.0, gap]) - R.multiply(p_BT)
    mbp.SetFreeBodyPose(plant_context, tool_body, RigidTransform(R, p_WB))
    mbp.SetFreeBodySpatialVelocity(
        plant_context, tool_body, SpatialVelocity(np.zeros(3), np.array([0.0, 0.0, -speed]))
    )
    # A free body's velocity is [w, v]: the normal velocity is its last component.
    return mbp.num_positions() + 5
