"""The wrist force on the wire: the robot side's F/T channel (``lcmt_force_torque``, the contact
force on the tool in its mount's frame) and the controller side's two ways of getting the world
force the law reads: that channel, or the status's external joint torques."""

from __future__ import annotations

import numpy as np
from drake import lcmt_force_torque
from pydrake.common.value import AbstractValue
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import LeafSystem

from drake_contact.systems.state_context import StateContext

#: The frame of the tool an F/T sensor at the wrist measures in: the tool's mounting face.
SENSOR_FRAME = "tool_mount"


class ForceTorqueMessage(LeafSystem):
    """The robot side's F/T message: ``F_W`` (3, N, world: a ``ForceSensor``'s reading of the
    contact force on the tool) in the sensor frame ``frame`` (a frame of ``plant``, rotated with
    its body's pose from the plant's ``body_poses``), as an ``lcmt_force_torque`` stamped with the
    context time (us). The torques are not measured (zero): the law reads the force only.

    .. pydrake_system::

        name: ForceTorqueMessage
        input_ports:
        - F_W
        - body_poses
        output_ports:
        - lcmt_force_torque
    """

    def __init__(self, plant, frame):
        super().__init__()
        self._F = self.DeclareVectorInputPort("F_W", 3)
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", plant.get_body_poses_output_port().Allocate()
        )
        self._body = int(frame.body().index())
        self._R_BS = frame.GetFixedPoseInBodyFrame().rotation().matrix()
        self.DeclareAbstractOutputPort(
            "lcmt_force_torque", lambda: AbstractValue.Make(lcmt_force_torque()), self.CalcMessage
        )

    def CalcMessage(self, context, output):
        R_WB = self._poses.Eval(context)[self._body].rotation().matrix()
        F_S = (R_WB @ self._R_BS).T @ self._F.Eval(context)
        message = lcmt_force_torque()
        message.timestamp = int(round(context.get_time() * 1e6))
        message.fx, message.fy, message.fz = (float(f) for f in F_S)
        output.set_value(message)


class WristForceFromChannel(LeafSystem):
    """The controller side's measured wrist force from the F/T channel: the message's force
    ``F_S`` (3, N, in the sensor frame ``frame`` of the control plant: ``force_of_message``)
    rotated into the world by the measured ``state`` ``[q, v]``; zero before the first message.
    The loop fixes ``F_S`` as a vector (a message held as a Python value is deep-copied by every
    fix, a vector is not).

    .. pydrake_system::

        name: WristForceFromChannel
        input_ports:
        - F_S
        - state
        output_ports:
        - F_T_W
    """

    def __init__(self, control_plant, frame):
        super().__init__()
        self._F_S = self.DeclareVectorInputPort("F_S", 3)
        self._state = self.DeclareVectorInputPort("state", control_plant.num_multibody_states())
        self._frame = frame
        self._context = StateContext(control_plant)
        self.DeclareVectorOutputPort("F_T_W", 3, self.CalcForce)

    def CalcForce(self, context, output):
        ctx = self._context.at(self._state.Eval(context))
        R_WS = self._frame.CalcPoseInWorld(ctx).rotation().matrix()
        output.SetFromVector(R_WS @ self._F_S.Eval(context))


def force_of_message(message) -> np.ndarray:
    """An ``lcmt_force_torque``'s force (3, N, its sensor frame)."""
    return np.array([message.fx, message.fy, message.fz], float)


class WristForceFromExternalTorque(LeafSystem):
    """The controller side's measured wrist force from the status's external joint torques:
    ``F = [pinv(J^T) tau_ext]_force``, the force of the wrench at ``frame``'s origin (the tool
    point) that ``tau_ext`` balances in least squares, ``J`` that point's spatial-velocity
    Jacobian at the measured ``state``.

    .. pydrake_system::

        name: WristForceFromExternalTorque
        input_ports:
        - torque_external
        - state
        output_ports:
        - F_T_W
    """

    def __init__(self, control_plant, frame):
        super().__init__()
        self._plant = control_plant
        self._frame = frame
        self._world = control_plant.world_frame()
        self._tau = self.DeclareVectorInputPort("torque_external", control_plant.num_velocities())
        self._state = self.DeclareVectorInputPort("state", control_plant.num_multibody_states())
        self._context = StateContext(control_plant)
        self.DeclareVectorOutputPort("F_T_W", 3, self.CalcForce)

    def CalcForce(self, context, output):
        ctx = self._context.at(self._state.Eval(context))
        J = self._plant.CalcJacobianSpatialVelocity(
            ctx, JacobianWrtVariable.kV, self._frame, np.zeros(3), self._world, self._world
        )
        W = np.linalg.lstsq(J.T, self._tau.Eval(context), rcond=None)[0]
        output.SetFromVector(W[3:])
