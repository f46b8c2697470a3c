"""A push: a constant force on a body for a while (an externally applied spatial force)."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem


class ForcePulse(LeafSystem):
    """``force`` (N, world frame) on ``body`` at its origin during ``[start, start + duration)``.

    .. pydrake_system::

        name: ForcePulse
        output_ports:
        - spatial_forces

    Connect ``spatial_forces`` to the plant's ``applied_spatial_force`` input.
    """

    def __init__(self, body, force, start: float, duration: float):
        super().__init__()
        self._index = body.index()
        self._force = np.asarray(force, float)
        self._start, self._end = float(start), float(start) + float(duration)
        self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self.CalcForces,
        )

    def CalcForces(self, context, output):
        push = ExternallyAppliedSpatialForce()
        push.body_index = self._index
        push.p_BoBq_B = np.zeros(3)
        t = context.get_time()
        on = self._start <= t < self._end
        push.F_Bq_W = SpatialForce(np.zeros(3), self._force if on else np.zeros(3))
        output.set_value([push])
