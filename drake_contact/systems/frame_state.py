"""The world position and velocity of a point fixed in a body, from the plant's state."""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Demultiplexer

from drake_contact.systems.state_context import StateContext


class FrameKinematics(LeafSystem):
    """``x_WF = [p_WF, v_WF]`` of a frame F, selected components only: one Python call per state.

    .. pydrake_system::

        name: FrameKinematics
        input_ports:
        - state
        output_ports:
        - x_WF

    See ``FrameState`` (which splits ``x_WF`` into ``p_WF`` and ``v_WF`` in C++).
    """

    def __init__(self, plant, frame, components=(0, 1, 2), offset_W=None, state_context=None):
        super().__init__()
        self._plant = plant
        self._frame = frame
        self._rows = np.asarray(components, dtype=int)
        self.components = tuple(components)
        # The frame's own point, all three axes: no offset nor selection to apply (each numpy
        # operation costs a few us in the loop, where the plant's work keeps the caches cold).
        self._whole = offset_W is None and tuple(components) == (0, 1, 2)
        if offset_W is None:
            offset_W = np.zeros(3)
        self._offset_W = offset_W if callable(offset_W) else np.asarray(offset_W, float)
        # A plant context made once (or shared, ``StateContext``): the callback only writes the
        # state into it.
        self._state_context = StateContext(plant) if state_context is None else state_context
        self._state = self.DeclareVectorInputPort("state", plant.num_multibody_states())
        # A function of the state alone (a subclass may declare more inputs: ToolPoseCommand).
        self._x_WF = self.DeclareVectorOutputPort(
            "x_WF",
            2 * len(self._rows),
            self.CalcKinematics,
            prerequisites_of_calc={self.input_port_ticket(self._state.get_index())},
        )

    def kinematics(self, x) -> np.ndarray:
        """``x_WF`` for the plant state ``x``: what ``x_WF`` outputs, without a context of this
        system (``run.logs.plant_step_logs`` calls it on every logged plant step)."""
        ctx = self._state_context.at(x)
        p = self._frame.CalcPoseInWorld(ctx).translation()
        if self._whole:
            return np.concatenate([p, self._frame.CalcSpatialVelocityInWorld(ctx).translational()])
        offset = self._offset_W(p) if callable(self._offset_W) else self._offset_W
        v = self._frame.CalcSpatialVelocityInWorld(ctx).translational()
        return np.concatenate([(p + offset)[self._rows], v[self._rows]])

    def CalcKinematics(self, context, output):
        output.SetFromVector(self.kinematics(self._state.Eval(context)))


def FrameState(plant, frame, components=(0, 1, 2), offset_W=None, state_context=None) -> Diagram:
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
    curved surface); the velocity is then the frame's. ``state_context`` (a ``StateContext``),
    when given, is the plant context the kinematics are computed in, shared with other systems.

    A Diagram: ``FrameKinematics`` computes both in one Python call per state (its output is
    cached), a ``SplitFrameState`` splits them without one (``FrameStateOf``).
    """
    return FrameStateOf(FrameKinematics(plant, frame, components, offset_W, state_context))


def FrameStateOf(kinematics: FrameKinematics) -> Diagram:
    """``FrameState``'s Diagram around a ``FrameKinematics`` made by the caller, who keeps it (a
    station's handle on what measures its tool)."""
    builder = DiagramBuilder()
    builder.AddNamedSystem("kinematics", kinematics)
    split = builder.AddNamedSystem("split", SplitFrameState(len(kinematics.components)))
    builder.Connect(kinematics.get_output_port(), split.get_input_port())
    builder.ExportInput(kinematics.get_input_port(), "state")
    builder.ExportOutput(split.GetOutputPort("p_WF"), "p_WF")
    builder.ExportOutput(split.GetOutputPort("v_WF"), "v_WF")
    diagram = builder.Build()
    diagram.set_name("FrameState")
    return diagram


def SplitFrameState(size: int) -> Diagram:
    """``p_WF`` and ``v_WF`` from ``x_WF = [p_WF, v_WF]`` (``size`` each), in C++: the ports of a
    ``FrameState`` on the kinematics a ``FrameKinematics`` computes elsewhere (an arm's
    ``ToolPoseCommand``, which measures its frame and commands it in one Python system).

    .. pydrake_system::

        name: SplitFrameState
        input_ports:
        - x_WF
        output_ports:
        - p_WF
        - v_WF
    """
    k = int(size)
    builder = DiagramBuilder()
    split = builder.AddNamedSystem("split", Demultiplexer([k, k]))
    builder.ExportInput(split.get_input_port(), "x_WF")
    builder.ExportOutput(split.get_output_port(0), "p_WF")
    builder.ExportOutput(split.get_output_port(1), "v_WF")
    diagram = builder.Build()
    diagram.set_name("SplitFrameState")
    return diagram
