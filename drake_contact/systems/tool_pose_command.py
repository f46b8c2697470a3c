"""The desired tool pose for differential IK, from the DS command and the measured arm state."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import LeafSystem


class ToolPoseCommand(LeafSystem):
    """``X_WE_desired``: where frame E must be aimed for it to reach the DS's next velocity.

    .. pydrake_system::

        name: ToolPoseCommand
        input_ports:
        - x_cmd
        - state
        output_ports:
        - X_WE_desired

    Ports (SI units, world frame W):

    - ``x_cmd`` (6): the DS command ``[p + h v + h^2 a / 2, v_cmd]`` of ``ModulatedDS``, with
      ``v_cmd = v + h a`` the velocity the tool point should have one period ``h`` later.
    - ``state``: the plant's state ``[q, v]``.
    - ``X_WE_desired`` (abstract ``RigidTransform``): rotation ``R_WE`` (fixed), position
      ``p_WE + h (v_cmd - h b)``, with ``p_WE`` the measured origin of E and
      ``b = Jdot v`` its bias acceleration (the acceleration of E when the joint velocities are held).

    A differential-IK integrator that integrates from the measured state turns this pose into the
    joint velocity ``v_ik`` with ``J v_ik = v_cmd - h b``; held for the period by a velocity servo,
    it gives E the velocity ``J v_ik + h Jdot v_ik = v_cmd`` at the next tick. So the tool's velocity
    tracks the DS's velocity one period ahead: the tool's acceleration is the DS's ``a``. Without
    the ``- h b`` term the held joint velocities would add ``Jdot v`` (about 0.2 m/s^2 on the iiwa
    at 0.3 m/s) to every command. The position half of ``x_cmd`` is not used: it is
    ``p + h (v + v_cmd) / 2``, the period's mean velocity, which would realize only half of ``a``.

    The output is computed from the current inputs (no state), so a discrete consumer ticking at
    the DS's instants sees this tick's command, not the last one's.
    """

    def __init__(self, plant, frame_E, R_WE: RotationMatrix, period: float):
        super().__init__()
        self._plant = plant
        self._frame = frame_E
        self._world = plant.world_frame()
        self._R_WE = RotationMatrix(R_WE)
        self._h = float(period)
        # A context of our own, made once: the callback only writes the state into it.
        self._plant_context = plant.CreateDefaultContext()
        self._x_cmd = self.DeclareVectorInputPort("x_cmd", 6)
        self._state = self.DeclareVectorInputPort("state", plant.num_multibody_states())
        self.DeclareAbstractOutputPort(
            "X_WE_desired", lambda: AbstractValue.Make(RigidTransform()), self.CalcPose
        )

    @property
    def R_WE(self) -> RotationMatrix:
        return self._R_WE

    def CalcPose(self, context, output):
        plant, ctx = self._plant, self._plant_context
        plant.SetPositionsAndVelocities(ctx, self._state.Eval(context))
        p_WE = self._frame.CalcPoseInWorld(ctx).translation()
        bias = plant.CalcBiasTranslationalAcceleration(
            ctx, JacobianWrtVariable.kV, self._frame, np.zeros(3), self._world, self._world
        )[:, 0]
        v_cmd = np.asarray(self._x_cmd.Eval(context)[3:])
        h = self._h
        output.set_value(RigidTransform(self._R_WE, p_WE + h * (v_cmd - h * bias)))
