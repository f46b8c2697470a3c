"""The desired state of the joints that carry a moving surface: a smooth there-and-back motion."""

import numpy as np
from pydrake.systems.framework import LeafSystem


class SurfaceTrajectory(LeafSystem):
    """``[q_d, v_d]`` of n joints: ``q_d(t) = A s(t)``, ``s = (1 - cos(2 pi f (t - t0))) / 2``.

    .. pydrake_system::

        name: SurfaceTrajectory
        output_ports:
        - desired_state

    ``amplitudes`` (n) are the joints' peak excursions (m or rad) reached at half a period; the
    motion starts at ``t0`` with zero velocity (nothing moves before), so the surface begins where
    the scenario puts it. Joint PD servos of the plant track it.
    """

    def __init__(self, amplitudes, frequency: float, start: float):
        super().__init__()
        self._A = np.asarray(amplitudes, float)
        self._w = 2.0 * np.pi * float(frequency)
        self._t0 = float(start)
        n = self._A.shape[0]
        self.DeclareVectorOutputPort("desired_state", 2 * n, self.CalcDesiredState)

    def CalcDesiredState(self, context, output):
        tau = max(0.0, context.get_time() - self._t0)
        s = 0.5 * (1.0 - np.cos(self._w * tau))
        sdot = 0.5 * self._w * np.sin(self._w * tau)
        output.SetFromVector(np.concatenate([self._A * s, self._A * sdot]))
