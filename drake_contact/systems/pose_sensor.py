"""A tracker's view of a moving body: its pose and velocity, delayed and noisy."""

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem


class PoseSensor(LeafSystem):
    """Samples ``X_WB`` and ``V_WB`` every ``period`` and reports them ``delay`` seconds late.

    .. pydrake_system::

        name: PoseSensor
        input_ports:
        - X_WB
        - V_WB
        output_ports:
        - X_WB_sensed
        - V_WB_sensed

    Like a motion-capture system: each sample gets Gaussian noise (``position_noise`` m per axis,
    ``angle_noise`` rad about a random axis) from a generator seeded with ``seed``, so a run is
    reproducible. The delay is a whole number of periods (rounded); until the first delayed sample
    exists the first sample is reported. The velocity (a tracker's estimate) is delayed, not noisy.
    """

    def __init__(self, period, delay=0.0, position_noise=0.0, angle_noise=0.0, seed=0):
        super().__init__()
        self._ticks = int(round(delay / period))
        self._position_noise = float(position_noise)
        self._angle_noise = float(angle_noise)
        self._seed = int(seed)
        self._X = self.DeclareAbstractInputPort("X_WB", AbstractValue.Make(RigidTransform()))
        self._V = self.DeclareVectorInputPort("V_WB", 6)
        # The last ticks + 1 samples (pose, velocity), newest last, and the noise generator.
        self._buffer = self.DeclareAbstractState(AbstractValue.Make([]))
        self._rng = self.DeclareAbstractState(AbstractValue.Make(np.random.default_rng(self._seed)))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self.Sample)
        self.DeclareInitializationUnrestrictedUpdateEvent(self.Sample)
        self.DeclareAbstractOutputPort(
            "X_WB_sensed", lambda: AbstractValue.Make(RigidTransform()), self.CalcPose
        )
        self.DeclareVectorOutputPort("V_WB_sensed", 6, self.CalcVelocity)

    def Sample(self, context, state):
        rng = state.get_mutable_abstract_state(int(self._rng)).get_value()
        X = self._X.Eval(context)
        if self._position_noise > 0.0 or self._angle_noise > 0.0:
            axis = rng.normal(size=3)
            axis /= np.linalg.norm(axis)
            angle = rng.normal() * self._angle_noise
            R = RotationMatrix(AngleAxis(angle, axis)).multiply(X.rotation())
            X = RigidTransform(R, X.translation() + rng.normal(size=3) * self._position_noise)
        buffer = list(state.get_mutable_abstract_state(int(self._buffer)).get_value())
        buffer.append((X, np.array(self._V.Eval(context))))
        del buffer[: max(0, len(buffer) - (self._ticks + 1))]
        state.get_mutable_abstract_state(int(self._buffer)).set_value(buffer)

    def _sample(self, context):
        buffer = context.get_abstract_state(int(self._buffer)).get_value()
        return buffer[0]

    def CalcPose(self, context, output):
        output.set_value(self._sample(context)[0])

    def CalcVelocity(self, context, output):
        output.SetFromVector(self._sample(context)[1])
