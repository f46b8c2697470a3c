"""Drake LeafSystems, one a module; each wraps plain-numpy logic from the package."""

from drake_contact.systems.contact_force import ToolContactForce
from drake_contact.systems.frame_state import FrameState
from drake_contact.systems.joint_servo_command import JointServoCommand
from drake_contact.systems.modulated_ds import ModulatedDS
from drake_contact.systems.servo_command import VelocityServoCommand
from drake_contact.systems.tool_pose_command import ToolPoseCommand

__all__ = [
    "FrameState",
    "JointServoCommand",
    "ModulatedDS",
    "ToolContactForce",
    "ToolPoseCommand",
    "VelocityServoCommand",
]
