"""The contact controller of any arm (``contact_controller``: the arm's measured joint state and
wrist force in, a joint position command and contact torques out), its tick (``tick``), what it
computes on its control plant (``kinematics``), its wiring on a simulated arm (``control_loop``)
and its force row designed for one's own tool and sensor (``force_row``)."""

from drake_contact.controllers.contact_controller import (
    AddContactController,
    ContactController,
    SetContactControllerState,
)
from drake_contact.controllers.control_loop import (
    AddContactControlLoop,
    AddJointServo,
    AddWristForceSensor,
    ContactControlLoop,
    JointServo,
    SetContactControlLoopState,
    SetVelocityServoGains,
)
from drake_contact.controllers.force_row import DesignForceRow
from drake_contact.controllers.kinematics import (
    JOINT_CENTERING_GAIN,
    MakeControlPlant,
    MakeToolDiffIK,
    SolveToolIK,
    mass_matrix_diagonal,
)
from drake_contact.controllers.tick import ArmTick

__all__ = [
    "JOINT_CENTERING_GAIN",
    "AddContactControlLoop",
    "AddContactController",
    "AddJointServo",
    "AddWristForceSensor",
    "ArmTick",
    "ContactControlLoop",
    "ContactController",
    "DesignForceRow",
    "JointServo",
    "MakeControlPlant",
    "MakeToolDiffIK",
    "SetContactControlLoopState",
    "SetContactControllerState",
    "SetVelocityServoGains",
    "SolveToolIK",
    "mass_matrix_diagonal",
]
