"""The joint velocity servo's command, from a joint position command integrated from measurement."""

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem


class JointServoCommand(LeafSystem):
    """Desired joint state and acceleration for a velocity-resolved joint servo.

    .. pydrake_system::

        name: JointServoCommand
        input_ports:
        - q_cmd
        - state
        output_ports:
        - desired_state
        - desired_acceleration

    Ports (n joints; rad, rad/s, rad/s^2):

    - ``q_cmd`` (n): the position the joints should reach at the next tick, as a differential-IK
      integrator running from the measured state produces it: ``q_cmd = q(t_k) + h v_ik``.
    - ``state`` (2n): the measured joint state ``[q, v]``.
    - ``desired_state`` (2n): ``[q_cmd, v_d]`` with ``v_d = (q_cmd - q(t_k)) / h = v_ik``.
    - ``desired_acceleration`` (n): ``(v_d - v(t_k)) / h``, the constant joint acceleration that
      takes the joints from their measured velocity to ``v_d`` in one period.

    ``q(t_k)`` and ``v(t_k)`` are the measured state sampled at the controller ticks (every
    ``period`` seconds, and at initialization) and held in discrete state, so ``v_d`` stays the
    velocity the IK asked for during the whole period, instead of shrinking as the joints move
    toward ``q_cmd``. Both halves of the sample are taken at the same instants as the IK's update,
    so ``q_cmd`` and the sample belong to the same tick. Used with ``Kp = 0`` (a velocity servo):
    the position half of ``desired_state`` then has no effect; it is there because the plant's
    desired-state port is ``[q, v]``.
    """

    def __init__(self, num_joints: int, period: float):
        super().__init__()
        n = int(num_joints)
        self._n = n
        self._h = float(period)
        self._q_cmd = self.DeclareVectorInputPort("q_cmd", n)
        self._state = self.DeclareVectorInputPort("state", 2 * n)
        self._sample = self.DeclareDiscreteState(BasicVector(np.zeros(2 * n)))
        self.DeclarePeriodicDiscreteUpdateEvent(self._h, 0.0, self.Sample)
        self.DeclareInitializationDiscreteUpdateEvent(self.Sample)
        self.DeclareVectorOutputPort(
            "desired_state",
            2 * n,
            self.CalcDesiredState,
            prerequisites_of_calc={
                self.input_port_ticket(self._q_cmd.get_index()),
                self.xd_ticket(),
            },
        )
        self.DeclareVectorOutputPort(
            "desired_acceleration",
            n,
            self.CalcDesiredAcceleration,
            prerequisites_of_calc={
                self.input_port_ticket(self._q_cmd.get_index()),
                self.xd_ticket(),
            },
        )

    def Sample(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._sample).SetFromVector(self._state.Eval(context))
        return EventStatus.Succeeded()

    def _velocity(self, context):
        sample = context.get_discrete_state(self._sample).get_value()
        q_cmd = self._q_cmd.Eval(context)
        return q_cmd, (q_cmd - sample[: self._n]) / self._h, sample[self._n :]

    def CalcDesiredState(self, context, output):
        q_cmd, v_d, _ = self._velocity(context)
        output.SetFromVector(np.concatenate([q_cmd, v_d]))

    def CalcDesiredAcceleration(self, context, output):
        _, v_d, v_sample = self._velocity(context)
        output.SetFromVector((v_d - v_sample) / self._h)
