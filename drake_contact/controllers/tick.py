"""The contact controller's tick as one Python system: the tool measured from the arm's measured
joint state, the modulated DS evaluated on it with the measured wrist force, the tool's next pose
aimed and the held force turned into joint torques."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import EventStatus, ValueProducer

from drake_contact.law import ContactTransitionLaw
from drake_contact.law.nominal import NominalDS
from drake_contact.systems.modulated_ds import DsState, LawStep
from drake_contact.systems.tool_pose_command import ALL_VELOCITIES, AimedKinematics, ToolAim


class ArmTick(AimedKinematics):
    """``ModulatedDS`` and ``ToolPoseCommand`` of an arm as one system on its control plant: one
    evaluation a tick, from the arm's measured joint state read once.

    .. pydrake_system::

        name: ArmTick
        input_ports:
        - state
        - F_T_W (optional)
        - X_WS (optional)
        - V_WS (optional)
        output_ports:
        - x_WF
        - X_WE_desired
        - phase
        - gamma
        - omega
        - last_a_cmd
        - last_x_cmd
        - tau_contact (with torques)

    ``plant`` is the control plant (the arm and its tool alone, ``MakeControlPlant``) and
    ``state`` its ``[q, v]``: the arm's measured joint positions and velocities, what a robot's
    status gives. ``F_T_W`` (3, N, world) is the measured wrist force on the tool, what a wrist
    F/T sensor gives (a simulated one in a station, an F/T channel on a robot).

    Every ``period`` seconds (and at initialization) one cached evaluation, from the current
    inputs and the latched state, does what the two systems would do in that tick, in their
    order and with their numbers (``LawStep``, ``ToolAim``):

    1. Measures frame E (``frame_E``, the tool point): ``x_WF = [p_WE, v_WE]`` from ``state``
       (a ``FrameKinematics``); what the DS closes on.
    2. Evaluates the DS (``ModulatedDS(law, nominal, period, modulated, baseline, X_WS0)``) on
       it, with ``F_T_W`` and the optional ``X_WS``, ``V_WS`` of a moving surface.
    3. Aims E: ``X_WE_desired`` as ``ToolPoseCommand(plant, frame_E, R_WE, period, surface)``
       makes it from the DS's ``x_cmd``.
    4. With ``torques``: ``tau_contact = -J_v^T F_ff`` over the plant's velocities (the arm's),
       ``F_ff`` the measured force the law holds (zero when it holds none).

    ``X_WE_desired`` is computed from the current inputs (a live output sharing the evaluation),
    so DiffIK, ticking at the same instants, sees this tick's pose. Everything else is the
    latched state, output without a Python call: the DS's ``phase``, ``gamma``, ``omega``,
    ``last_a_cmd``, ``last_x_cmd`` (``ModulatedDS``'s ports); ``tau_contact``, the torques of the
    last periodic tick (zero before the first): what a zero-order hold of the live torques would
    output. ``x_WF`` is a function of ``state`` alone, for a logger or a ``SplitFrameState``; the
    tick does not read it. Per tick a simulation calls Python three times (the evaluation, the
    latch, the pose). ``ModulatedDS`` and ``ToolPoseCommand`` stay the parts for a diagram of
    one's own.
    """

    def __init__(
        self,
        plant,
        frame_E,
        law: ContactTransitionLaw,
        nominal: NominalDS,
        R_WE: RotationMatrix,
        period: float,
        *,
        modulated: bool = True,
        baseline: str = "identity",
        X_WS0=None,
        surface=None,
        torques: bool = True,
        state_context=None,
    ):
        super().__init__(plant, frame_E, state_context=state_context)
        if law.dim != 3:
            raise ValueError(f"law.dim = {law.dim!r} is invalid: allowed 3 (an arm's tool point)")
        self._law = law
        self._step = LawStep(law, nominal, period, modulated, baseline, X_WS0)
        arm = ALL_VELOCITIES if torques else None
        self._aim = ToolAim(plant, frame_E, R_WE, period, surface=surface, arm=arm)
        self._F_T_W = self.DeclareVectorInputPort("F_T_W", 3)
        self._X_WS = self.DeclareAbstractInputPort("X_WS", AbstractValue.Make(RigidTransform()))
        self._V_WS = self.DeclareVectorInputPort("V_WS", 6)
        self._ds_state = DsState(self, law)
        self._tau = None
        if torques:
            self._tau = self.DeclareDiscreteState(self._aim.num_arm_velocities)
            self._no_torque = np.zeros(self._aim.num_arm_velocities)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self.Latch)
        self.DeclareInitializationDiscreteUpdateEvent(self.LatchInitial)
        self._eval = self.DeclareCacheEntry(
            "tick_evaluation",
            ValueProducer(allocate=lambda: AbstractValue.Make(()), calc=self.CalcTick),
            prerequisites_of_calc={self.all_input_ports_ticket()} | self._ds_state.tickets(self),
        )
        self.DeclareAbstractOutputPort(
            "X_WE_desired",
            lambda: AbstractValue.Make(RigidTransform()),
            self.CalcPose,
            prerequisites_of_calc={self.cache_entry_ticket(self._eval.cache_index())},
        )
        self._ds_state.DeclareOutputPorts(self)
        if self._tau is not None:
            self.DeclareStateOutputPort("tau_contact", self._tau)

    @property
    def law(self) -> ContactTransitionLaw:
        return self._law

    def anchor_offset(self, context):
        """The shift of the law's surface that the touch found (``anchor_at_touch``; law frame,
        m): the nominal DS's target moves with it. None without the anchor (``ModulatedDS``'s)."""
        return self._ds_state.AnchorOffset(context)

    def _measured_force(self, context):
        """The DS's ``F_T_W``: the input, or None (not connected)."""
        if self._F_T_W.HasValue(context):
            return self._F_T_W.Eval(context)
        return None

    def measured_normal_force(self, context):
        """``F_T_W . n`` (N) at the measured tool position, n the normal of the law's surface as
        it is now (moved with ``X_WS``), or None without a measured force (``ModulatedDS``'s)."""
        F = self._measured_force(context)
        if F is None:
            return None
        R, t = None, None
        if self._X_WS.HasValue(context):
            R, t = self._step.motion_of(self._X_WS.Eval(context))
        p = self.kinematics(self._state.Eval(context))[:3]
        return self._step.normal_force(p, F, R, t)

    def CalcTick(self, context, cache):
        # Each port is read once (every pybind11 call costs microseconds in the loop).
        x = self._state.Eval(context)
        ctx = self._state_context.at(x)
        x_WF = self.kinematics(x)
        p, v = x_WF[:3], x_WF[3:]
        F_T_W = self._measured_force(context)
        X_WS = self._X_WS.Eval(context) if self._X_WS.HasValue(context) else None
        V_WS = None
        if X_WS is not None and self._V_WS.HasValue(context):
            V_WS = self._V_WS.Eval(context)
        ds = self._step(p, v, X_WS, V_WS, F_T_W, *self._ds_state.Read(context))
        R, p_cmd = self._aim.pose(ctx, p, ds[3][3:])
        tau = None
        if self._tau is not None:
            # No force held: no torques (-J_v^T 0, without the Jacobian).
            held = ds[4]
            tau = self._no_torque if held is None else self._aim.contact_torque(ctx, held)
        cache.set_value((ds, R, p_cmd, tau))

    def CalcPose(self, context, output):
        _, R, p_cmd, *_ = self._eval.Eval(context)
        output.get_mutable_value().set(R, p_cmd)

    def _latch(self, context, discrete_state, periodic: bool):
        ds, _, _, tau = self._eval.Eval(context)
        self._ds_state.Write(discrete_state, ds)
        # The torques are held from the periodic ticks on, as a hold sampling them would.
        if periodic and tau is not None:
            discrete_state.set_value(self._tau, tau)
        return EventStatus.Succeeded()

    def Latch(self, context, discrete_state):
        return self._latch(context, discrete_state, periodic=True)

    def LatchInitial(self, context, discrete_state):
        return self._latch(context, discrete_state, periodic=False)
