"""The world position and velocity of a point fixed in a body, from the plant's state."""

import numpy as np
from pydrake.systems.framework import LeafSystem


class FrameState(LeafSystem):
    """Measured ``p_WF`` and ``v_WF`` of a frame F, selected components only.

    .. pydrake_system::

        name: FrameState
        input_ports:
        - state
        output_ports:
        - p_WF
        - v_WF

    ``state`` is the plant's full state ``[q, v]``. ``v_WF`` is the translational part of the
    frame's spatial velocity from the plant's kinematics (not a finite difference of positions,
    whose noise breaks the normal-velocity law). ``components`` picks the world axes to output
    (e.g. ``[0, 1]`` for a planar station in the x-y plane). ``offset_W`` (3) is a constant
    world-frame vector added to the position, for a point fixed in a body that does not rotate
    (the point of a sphere nearest a plane), or a function of the frame's position (nearest a
    curved surface); the velocity is then the frame's.
    """

    def __init__(self, plant, frame, components=(0, 1, 2), offset_W=None):
        super().__init__()
        self._plant = plant
        self._frame = frame
        self._world = plant.world_frame()
        self._rows = np.asarray(components, dtype=int)
        if offset_W is None:
            offset_W = np.zeros(3)
        self._offset_W = offset_W if callable(offset_W) else np.asarray(offset_W, float)
        # A context of our own, made once: callbacks only write the state into it.
        self._plant_context = plant.CreateDefaultContext()
        n = plant.num_multibody_states()
        self._state = self.DeclareVectorInputPort("state", n)
        k = len(self._rows)
        self.DeclareVectorOutputPort("p_WF", k, self.CalcPosition)
        self.DeclareVectorOutputPort("v_WF", k, self.CalcVelocity)

    def _set(self, context):
        self._plant.SetPositionsAndVelocities(self._plant_context, self._state.Eval(context))

    def CalcPosition(self, context, output):
        self._set(context)
        p = self._frame.CalcPoseInWorld(self._plant_context).translation()
        offset = self._offset_W(p) if callable(self._offset_W) else self._offset_W
        output.SetFromVector((p + offset)[self._rows])

    def CalcVelocity(self, context, output):
        self._set(context)
        V = self._frame.CalcSpatialVelocityInWorld(self._plant_context)
        output.SetFromVector(V.translational()[self._rows])
