"""The controller side (``drake-contact hardware control``): the same contact controller as the
station (``controllers.AddContactController`` of ``stations.arm.ContactControllerBlocks``), fed
by the iiwa's status (``IiwaStatusReceiver``: the measured joint positions and velocities) and a
measured wrist force (the F/T channel, or the status's external joint torques), its commands
encoded as the iiwa's (``IiwaCommandSender``'s bytes). The loop that steps it per status is
``hardware.loop``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from drake import lcmt_iiwa_command, lcmt_iiwa_status
from pydrake.manipulation import IiwaStatusReceiver
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import _Serializer_
from pydrake.systems.primitives import Multiplexer

from drake_contact.controllers import AddContactController, ContactController
from drake_contact.hardware.wrist_force import (
    SENSOR_FRAME,
    WristForceFromChannel,
    WristForceFromExternalTorque,
)
from drake_contact.stations.arm import TIP_FRAME, ContactControllerBlocks

#: Where the controller's measured wrist force comes from (``hardware.force``).
FORCE_SOURCES = ("channel", "torque_external")


@dataclass(frozen=True)
class ControllerSide:
    """What ``MakeControllerSide`` built: the Diagram, its contact controller, the status
    receiver and the force system whose inputs the loop fixes per status, and the encoders."""

    diagram: object
    controller: ContactController
    status: IiwaStatusReceiver
    force: object  # WristForceFromChannel or WristForceFromExternalTorque
    force_source: str
    num_joints: int

    def MakeCodecs(self):
        """``StatusCodec`` and ``CommandCodec`` of this side (own contexts, made once)."""
        return StatusCodec(), CommandCodec(self.num_joints)


def MakeControllerSide(setup) -> ControllerSide:
    """The controller side of ``setup`` on its station's arm (``hardware.force`` says where its
    wrist force comes from)."""
    scenario = setup.scenario
    arm = setup.station.arm
    source = scenario.hardware.force
    control = setup.station.make_control_plant(gravity=scenario.gravity)
    n = control.num_positions()
    builder = DiagramBuilder()
    status = builder.AddNamedSystem("iiwa_status_receiver", IiwaStatusReceiver(n))
    measured = builder.AddNamedSystem("measured", Multiplexer([n, n]))
    builder.Connect(status.GetOutputPort("position_measured"), measured.get_input_port(0))
    builder.Connect(status.GetOutputPort("velocity_estimated"), measured.get_input_port(1))
    controller = AddContactController(
        builder, control_plant=control, tool_frame=control.GetFrameByName(TIP_FRAME),
        **ContactControllerBlocks(arm, setup),
    )  # fmt: skip
    builder.Connect(measured.get_output_port(), controller.measured_state)
    if source == "channel":
        force = WristForceFromChannel(control, control.GetFrameByName(SENSOR_FRAME))
    else:
        force = WristForceFromExternalTorque(control, control.GetFrameByName(TIP_FRAME))
    builder.AddNamedSystem("wrist_force", force)
    if source == "torque_external":
        builder.Connect(
            status.GetOutputPort("torque_external"), force.GetInputPort("torque_external")
        )
    builder.Connect(measured.get_output_port(), force.GetInputPort("state"))
    builder.Connect(force.get_output_port(), controller.measured_force)
    diagram = builder.Build()
    diagram.set_name(f"controller_side[{scenario.name}]")
    return ControllerSide(diagram, controller, status, force, source, n)


class StatusCodec:
    """An ``IIWA_STATUS`` buffer as the C++ message ``IiwaStatusReceiver`` reads, and its numbers
    (the Python message) for the loop's checks and logs."""

    def __init__(self):
        self._serializer = _Serializer_[lcmt_iiwa_status]()
        self._value = self._serializer.CreateDefaultValue()

    def value_of(self, buffer: bytes):
        """The C++ message value ``IiwaStatusReceiver`` reads."""
        self._serializer.Deserialize(buffer, self._value)
        return self._value

    def decode(self, buffer: bytes):
        """``(C++ message value, Python message)``."""
        return self.value_of(buffer), lcmt_iiwa_status.decode(buffer)


class CommandCodec:
    """``IIWA_COMMAND`` buffers from joint positions and torques (position and torque), stamped
    with the time of the status they answer: the bytes ``IiwaCommandSender`` makes of them,
    encoded from the message directly (a sender's context costs several times more a tick)."""

    def __init__(self, num_joints: int):
        self.num_joints = int(num_joints)

    def encode(self, q, tau, status_time: float) -> bytes:
        message = lcmt_iiwa_command()
        message.utime = int(float(status_time) * 1e6)  # truncated, as the C++ sender does
        message.num_joints = message.num_torques = self.num_joints
        message.joint_position = np.asarray(q, float).tolist()
        message.joint_torque = np.asarray(tau, float).tolist()
        return message.encode()
