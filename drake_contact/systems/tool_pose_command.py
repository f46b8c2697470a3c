"""The desired tool pose for differential IK, from the DS command and the measured tool point."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem


class ToolPoseCommand(LeafSystem):
    """``X_WE_desired``: the tool point moved by ``h v_cmd`` from where it is, at a fixed orientation.

    .. pydrake_system::

        name: ToolPoseCommand
        input_ports:
        - x_cmd
        - p_WT
        output_ports:
        - X_WE_desired

    Ports (SI units, world frame W):

    - ``x_cmd`` (6): the DS command ``[p + h v + h^2 a / 2, v_cmd]`` of ``ModulatedDS``, with
      ``v_cmd = v + h a`` the velocity the tool should have one period ``h`` later.
    - ``p_WT`` (3): the measured tool point, m.
    - ``X_WE_desired`` (abstract ``RigidTransform``): position ``p_WT + h v_cmd``, rotation ``R_WE``.

    A differential-IK integrator that integrates from the measured state turns this pose into the
    spatial velocity ``(X_WE_desired - X_WE) / h``, i.e. exactly the tool velocity ``v_cmd`` for the
    coming period (and a one-period correction of any orientation error). The position half of
    ``x_cmd`` is not used: it is ``p + h (v + v_cmd) / 2``, which would make the tool move at the
    period's mean velocity and so realize only half of the commanded acceleration.

    The output is computed from the current inputs (no state), so a discrete consumer ticking at
    the DS's instants sees this tick's command, not the last one's.
    """

    def __init__(self, R_WE: RotationMatrix, period: float):
        super().__init__()
        self._R_WE = RotationMatrix(R_WE)
        self._h = float(period)
        self._x_cmd = self.DeclareVectorInputPort("x_cmd", 6)
        self._p = self.DeclareVectorInputPort("p_WT", 3)
        self.DeclareAbstractOutputPort(
            "X_WE_desired", lambda: AbstractValue.Make(RigidTransform()), self.CalcPose
        )

    @property
    def R_WE(self) -> RotationMatrix:
        return self._R_WE

    def CalcPose(self, context, output):
        x_cmd = self._x_cmd.Eval(context)
        p = np.asarray(self._p.Eval(context)) + self._h * np.asarray(x_cmd[3:])
        output.set_value(RigidTransform(self._R_WE, p))
