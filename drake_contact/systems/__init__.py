"""Drake LeafSystems, one a module; each wraps plain-numpy logic from the package."""

from drake_contact.systems.body_state import BodyState
from drake_contact.systems.contact_force import ToolContactForce
from drake_contact.systems.force_pulse import ForcePulse
from drake_contact.systems.force_sensor import ForceSensor
from drake_contact.systems.frame_state import FrameState
from drake_contact.systems.joint_servo_command import JointServoCommand
from drake_contact.systems.modulated_ds import ModulatedDS
from drake_contact.systems.pose_sensor import PoseSensor
from drake_contact.systems.servo_command import VelocityServoCommand
from drake_contact.systems.surface_trajectory import SurfaceTrajectory
from drake_contact.systems.tool_pose_command import ToolPoseCommand

__all__ = [
    "BodyState",
    "ForcePulse",
    "ForceSensor",
    "PoseSensor",
    "SurfaceTrajectory",
    "FrameState",
    "JointServoCommand",
    "ModulatedDS",
    "ToolContactForce",
    "ToolPoseCommand",
    "VelocityServoCommand",
]
