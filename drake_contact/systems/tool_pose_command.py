"""The desired tool pose for differential IK, from the DS command and the measured arm state."""

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.tree import JacobianWrtVariable

from drake_contact.systems.frame_state import FrameKinematics

#: ``ToolAim``'s ``arm`` for torques over every velocity of its plant: a control plant's, which are
#: all the arm's.
ALL_VELOCITIES = "all velocities"


def turned_to_normal(R_ref: RotationMatrix, normal) -> RotationMatrix:
    """``R_ref`` turned by the smallest rotation that takes its +z to ``-normal``.

    The tool held normal to a surface: its +z (the tool axis, pointing into the surface) along
    ``-normal``, its spin about that axis the one of ``R_ref`` carried along by the minimal turn.
    Smooth and deterministic in ``normal`` everywhere except at ``normal = R_ref`` z (the tool
    would have to point straight back at itself), where the turn is a half turn about ``R_ref``'s
    x axis.
    """
    R_ref = RotationMatrix(R_ref)
    z = R_ref.col(2)
    n = np.asarray(normal, float)
    target = -n / np.linalg.norm(n)
    axis = np.cross(z, target)
    s, c = np.linalg.norm(axis), float(z @ target)
    if s < 1e-12:
        if c > 0.0:
            return R_ref
        axis, s = R_ref.col(0), 0.0  # a half turn about the reference's x axis
    turn = RotationMatrix(AngleAxis(np.arctan2(s, c), axis / np.linalg.norm(axis)))
    return turn @ R_ref


class AimedKinematics(FrameKinematics):
    """A ``FrameKinematics`` that also aims the tool: a subclass sets ``self._aim`` (a
    ``ToolAim``), whose commanded orientation these read."""

    @property
    def R_WE(self) -> RotationMatrix:
        """The fixed orientation, or the reference one when the tool follows a surface."""
        return self._aim.R_WE

    @property
    def surface(self):
        return self._aim.surface

    def orientation_at(self, p_WE) -> RotationMatrix:
        """The commanded ``R_WE`` with E at ``p_WE`` (the fixed one without a surface)."""
        return self._aim.orientation_at(p_WE)


class ToolPoseCommand(AimedKinematics):
    """``X_WE_desired``: where frame E must be aimed for it to reach the DS's next velocity; and
    ``x_WF``, frame E's measured kinematics (a ``FrameKinematics`` of E).

    .. pydrake_system::

        name: ToolPoseCommand
        input_ports:
        - state
        - x_cmd
        - F_ff_W (with arm)
        output_ports:
        - x_WF
        - X_WE_desired
        - tau_contact (with arm)

    Ports (SI units, world frame W):

    - ``x_WF`` (6): ``[p_WE, v_WE]``, the measured position and velocity of E's origin
      (``FrameKinematics``; a function of ``state`` alone): what the DS closes on, through a
      ``SplitFrameState``. One Python system measures the tool and commands it, from one plant
      context a tick: a ``FrameState`` beside it would be a second Python system in the loop.
    - ``x_cmd`` (6): the DS command ``[p + h v + h^2 a / 2, v_cmd]`` of ``ModulatedDS``, with
      ``v_cmd = v + h a`` the velocity the tool point should have one period ``h`` later.
    - ``state``: the plant's state ``[q, v]``.
    - ``X_WE_desired`` (abstract ``RigidTransform``): position ``p_cmd = p_WE + h (v_cmd - h b)``,
      with ``p_WE`` the measured origin of E and ``b = Jdot v`` its bias acceleration (the
      acceleration of E when the joint velocities are held); rotation ``R_WE``, fixed, or, when a
      ``surface`` is given, ``turned_to_normal(R_WE, n(p_cmd))``: the tool's +z along the surface's
      local outward normal ``n`` at the commanded point (``surface.normal_at``, e.g. a
      ``drake_contact.law.CurvedSurface``), recomputed every evaluation. ``R_WE`` is then
      the reference whose spin about the tool axis the minimal turn carries along (a function of
      ``n`` alone: no state, the same command for the same point).

    - ``F_ff_W`` (3) and ``tau_contact`` (the ``arm`` instance's velocities), when ``arm`` is
      given: ``tau_contact = -J_v^T F_ff_W``, with ``J_v`` the translational Jacobian of E's origin
      over the arm's joint velocities at the measured state: the joint torques that cancel a
      force ``F_ff_W`` on the tool (world frame, N; the force the law holds, ``ModulatedDS``).
      Computed from the current inputs; a hold sampling it at the ticks keeps it to one Python
      call a tick.

    A differential-IK integrator that integrates from the measured state turns this pose into the
    joint velocity ``v_ik`` with ``J v_ik = v_cmd - h b``; held for the period by a velocity servo,
    it gives E the velocity ``J v_ik + h Jdot v_ik = v_cmd`` at the next tick. So the tool's velocity
    tracks the DS's velocity one period ahead: the tool's acceleration is the DS's ``a``. Without
    the ``- h b`` term the held joint velocities would add ``Jdot v`` to every command. The position half of ``x_cmd`` is not used: it is
    ``p + h (v + v_cmd) / 2``, the period's mean velocity, which would realize only half of ``a``.
    Aiming the orientation at the normal of the commanded (next) point, not the measured one,
    keeps the tool normal while it slides over a curved surface instead of a tick behind.

    The output is computed from the current inputs (no state), so a discrete consumer ticking at
    the DS's instants sees this tick's command, not the last one's. ``state_context`` (a
    ``StateContext``), when given, is the plant context the kinematics are computed in, shared
    with other systems reading the same state.
    """

    def __init__(
        self,
        plant,
        frame_E,
        R_WE: RotationMatrix,
        period: float,
        surface=None,
        state_context=None,
        arm=None,
    ):
        super().__init__(plant, frame_E, state_context=state_context)
        self._aim = ToolAim(plant, frame_E, R_WE, period, surface=surface, arm=arm)
        self._x_cmd = self.DeclareVectorInputPort("x_cmd", 6)
        self.DeclareAbstractOutputPort(
            "X_WE_desired", lambda: AbstractValue.Make(RigidTransform()), self.CalcPose
        )
        if arm is not None:
            self._F_ff = self.DeclareVectorInputPort("F_ff_W", 3)
            self.DeclareVectorOutputPort(
                "tau_contact", self._aim.num_arm_velocities, self.CalcContactTorque
            )

    def CalcPose(self, context, output):
        ctx = self._state_context.at(self._state.Eval(context))
        # p_WE as x_WF holds it (cached for this state: the DS read it this tick).
        p_WE = self._x_WF.Eval(context)[:3]
        R, p_cmd = self._aim.pose(ctx, p_WE, self._x_cmd.Eval(context)[3:])
        output.get_mutable_value().set(R, p_cmd)

    def CalcContactTorque(self, context, output):
        ctx = self._state_context.at(self._state.Eval(context))
        output.SetFromVector(self._aim.contact_torque(ctx, self._F_ff.Eval(context)))


class ToolAim:
    """``ToolPoseCommand``'s computations as plain functions of a plant context: the pose that
    aims frame E at the DS's next velocity, and the joint torques cancelling a force on E
    (``ArmTick`` calls them in its one evaluation a tick). ``arm``: the model instance whose
    velocities ``contact_torque`` covers, ``ALL_VELOCITIES`` (every velocity of ``plant``), or
    None (no torques)."""

    def __init__(self, plant, frame_E, R_WE: RotationMatrix, period: float, surface=None, arm=None):
        self._plant = plant
        self._frame = frame_E
        self._world = plant.world_frame()
        self.R_WE = RotationMatrix(R_WE)
        self.surface = surface
        if surface is not None and not callable(getattr(surface, "normal_at", None)):
            raise ValueError(
                f"surface = {surface!r} is invalid: allowed None or a surface with normal_at(x)"
            )
        self._h = float(period)
        self._p_EoEo_E = np.zeros(3)
        self.num_arm_velocities = 0
        if arm is ALL_VELOCITIES:
            self._arm_v = np.arange(plant.num_velocities())
            self.num_arm_velocities = len(self._arm_v)
        elif arm is not None:
            # The arm's columns of the plant's velocity vector (a driven surface has its own).
            every = np.arange(plant.num_velocities(), dtype=float)
            self._arm_v = plant.GetVelocitiesFromArray(arm, every).astype(int)
            self.num_arm_velocities = len(self._arm_v)

    def orientation_at(self, p_WE) -> RotationMatrix:
        """The commanded ``R_WE`` with E at ``p_WE`` (the fixed one without a surface)."""
        if self.surface is None:
            return self.R_WE
        return turned_to_normal(self.R_WE, self.surface.normal_at(np.asarray(p_WE, float)))

    def pose(self, ctx, p_WE, v_cmd) -> tuple:
        """``(R_WE, p_cmd)``: ``X_WE_desired`` with E measured at ``p_WE`` in the plant context
        ``ctx`` and the DS's next velocity ``v_cmd``."""
        bias = self._plant.CalcBiasTranslationalAcceleration(
            ctx, JacobianWrtVariable.kV, self._frame, self._p_EoEo_E, self._world, self._world
        )[:, 0]
        h = self._h
        p_cmd = p_WE + h * (v_cmd - h * bias)
        return self.orientation_at(p_cmd), p_cmd

    def contact_torque(self, ctx, F_W) -> np.ndarray:
        """``tau_contact = -J_v^T F_W`` over the arm's velocities in the plant context ``ctx``."""
        J = self._plant.CalcJacobianTranslationalVelocity(
            ctx, JacobianWrtVariable.kV, self._frame, self._p_EoEo_E, self._world, self._world
        )
        return -J[:, self._arm_v].T @ F_W
