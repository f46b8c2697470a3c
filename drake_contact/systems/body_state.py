"""A body's pose and spatial velocity in the world, from the plant's state."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem


class BodyState(LeafSystem):
    """``X_WB``, ``V_WB`` and a flat ``X_WB`` of one body.

    .. pydrake_system::

        name: BodyState
        input_ports:
        - state
        output_ports:
        - X_WB
        - V_WB
        - X_WB_flat

    ``state`` is the plant's full state. ``X_WB`` is an abstract ``RigidTransform``; ``V_WB`` the
    spatial velocity ``[w, v]`` (6, world frame, at the body origin); ``X_WB_flat`` the pose as 12
    numbers ``[p_WB, R_WB row by row]`` for a vector logger.
    """

    def __init__(self, plant, body):
        super().__init__()
        self._plant = plant
        self._body = body
        self._plant_context = plant.CreateDefaultContext()
        self._state = self.DeclareVectorInputPort("state", plant.num_multibody_states())
        self.DeclareAbstractOutputPort(
            "X_WB", lambda: AbstractValue.Make(RigidTransform()), self.CalcPose
        )
        self.DeclareVectorOutputPort("V_WB", 6, self.CalcVelocity)
        self.DeclareVectorOutputPort("X_WB_flat", 12, self.CalcFlatPose)

    def _pose(self, context) -> RigidTransform:
        self._plant.SetPositionsAndVelocities(self._plant_context, self._state.Eval(context))
        return self._body.EvalPoseInWorld(self._plant_context)

    def flat_pose_and_velocity(self, x) -> tuple[np.ndarray, np.ndarray]:
        """``X_WB_flat`` and ``V_WB`` for the plant state ``x``, without a context of this system
        (``run.logs.plant_step_logs`` calls it on every logged plant step)."""
        self._plant.SetPositionsAndVelocities(self._plant_context, x)
        X = self._body.EvalPoseInWorld(self._plant_context)
        V = self._body.EvalSpatialVelocityInWorld(self._plant_context).get_coeffs()
        return np.concatenate([X.translation(), X.rotation().matrix().ravel()]), V

    def CalcPose(self, context, output):
        output.set_value(self._pose(context))

    def CalcFlatPose(self, context, output):
        X = self._pose(context)
        output.SetFromVector(np.concatenate([X.translation(), X.rotation().matrix().ravel()]))

    def CalcVelocity(self, context, output):
        self._plant.SetPositionsAndVelocities(self._plant_context, self._state.Eval(context))
        output.SetFromVector(
            self._body.EvalSpatialVelocityInWorld(self._plant_context).get_coeffs()
        )
