"""The desired state of a velocity-resolved servo that reaches the DS's next position in one period."""

import numpy as np
from pydrake.systems.framework import LeafSystem


class VelocityServoCommand(LeafSystem):
    """``[q_d, v_d] = [x_next + offset, (x_next - x) / h]`` from the DS command.

    .. pydrake_system::

        name: VelocityServoCommand
        input_ports:
        - x_cmd
        - x
        output_ports:
        - desired_state

    ``x_cmd`` is the DS's ``[x_next, v_next]`` (2n) and ``x`` the measured coordinates (n) it was
    computed from; ``offset`` maps coordinates to joint positions (n). With a PD servo of ``Kp = 0``
    and a stiff ``Kd`` plus feed-forward of the commanded acceleration, ``v_d = v + h a / 2`` is the
    velocity at the middle of the period: the servo's correction then averages to zero over a
    period in which the feed-forward produces ``a``, and the tool moves to ``x_next``. (A held
    next-position target under ``Kp > 0`` instead feeds the velocity back positively.)
    """

    def __init__(self, n: int, period: float, offset=None):
        super().__init__()
        self._n = n
        self._h = float(period)
        self._offset = np.zeros(n) if offset is None else np.asarray(offset, float)
        self._cmd = self.DeclareVectorInputPort("x_cmd", 2 * n)
        self._x = self.DeclareVectorInputPort("x", n)
        self.DeclareVectorOutputPort("desired_state", 2 * n, self.CalcDesiredState)

    def CalcDesiredState(self, context, output):
        x_next = self._cmd.Eval(context)[: self._n]
        x = self._x.Eval(context)
        output.SetFromVector(np.concatenate([x_next + self._offset, (x_next - x) / self._h]))
