"""Drake LeafSystems, one a module; each wraps plain-numpy logic from the package."""

from drake_contact.systems.contact_force import ToolContactForce
from drake_contact.systems.frame_state import FrameState
from drake_contact.systems.modulated_ds import ModulatedDS
from drake_contact.systems.servo_command import VelocityServoCommand

__all__ = ["FrameState", "ModulatedDS", "ToolContactForce", "VelocityServoCommand"]
