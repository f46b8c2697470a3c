"""An arm's controller tick as one Python system: the tool's force sampled, the tool measured, the
modulated DS evaluated, the tool's next pose aimed and the held force turned into joint torques."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import EventStatus, ValueProducer

from drake_contact.law import ContactTransitionLaw
from drake_contact.law.nominal import NominalDS
from drake_contact.systems.contact_force import NetContactForce
from drake_contact.systems.force_sensor import ForceSampler
from drake_contact.systems.modulated_ds import DsState, LawStep
from drake_contact.systems.tool_pose_command import AimedKinematics, ToolAim


class ArmTick(AimedKinematics):
    """``ModulatedDS``, ``ToolPoseCommand`` and (with ``tool_body``) a ``ForceSensor`` of an arm
    as one system: one evaluation a tick, from the plant's state read once.

    .. pydrake_system::

        name: ArmTick
        input_ports:
        - state
        - contact_results (with tool_body)
        - F_T_W (optional, without tool_body)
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
        - tau_contact (with arm)
        - F_T_W_sampled (with tool_body)
        - F_T_W_sensed (with tool_body)

    Every ``period`` seconds (and at initialization) one cached evaluation, from the current
    inputs and the latched state, does what the three systems would do in that tick, in their
    order and with their numbers (``ForceSampler``, ``LawStep``, ``ToolAim``):

    1. With ``tool_body``: samples the net contact force on it from the plant's
       ``contact_results`` (``NetContactForce``), ``force_delay`` late and with ``force_noise``
       N per axis from ``default_rng(force_seed)``, as a ``ForceSensor`` of ``period``; the
       reading is the DS's ``F_T_W``. Without it ``F_T_W`` is an optional input, as on
       ``ModulatedDS``.
    2. Measures frame E (``frame_E``, the tool point): ``x_WF = [p_WE, v_WE]`` from ``state``, the
       plant's ``[q, v]`` (a ``FrameKinematics``); what the DS closes on.
    3. Evaluates the DS (``ModulatedDS(law, nominal, period, modulated, baseline, X_WS0)``) on
       it, with the optional ``X_WS``, ``V_WS`` of a moving surface.
    4. Aims E: ``X_WE_desired`` as ``ToolPoseCommand(plant, frame_E, R_WE, period, surface)``
       makes it from the DS's ``x_cmd``.
    5. With ``arm``: ``tau_contact = -J_v^T F_ff`` over the arm's velocities, ``F_ff`` the
       sensed force the law holds (zero when it holds none).

    ``X_WE_desired`` is computed from the current inputs (a live output sharing the evaluation),
    so DiffIK, ticking at the same instants, sees this tick's pose. Everything else is the
    latched state, output without a Python call: the DS's ``phase``, ``gamma``, ``omega``,
    ``last_a_cmd``, ``last_x_cmd`` (``ModulatedDS``'s ports); ``tau_contact``, the torques of the
    last periodic tick (zero before the first): what a zero-order hold of the live torques would
    output, to add to the inverse dynamics; the sensor's ``F_T_W_sampled`` (the true force of the
    last sample, noiseless, not delayed) and ``F_T_W_sensed`` (the reading). ``x_WF`` is a
    function of ``state`` alone, for a logger or a ``SplitFrameState``; the tick does not read it.

    The force is sampled in an unrestricted update, beside the plant's own (with sampled output
    ports the plant steps in one), from the contact results before the step; the evaluation runs
    in the discrete update after it, on the state after the step: the order the separate systems
    have. Per tick a simulation calls Python four times (the sample, the evaluation, the latch,
    the pose), where the separate systems need eight, and the Simulator's per-step queries see
    one Python system instead of three. ``ModulatedDS``, ``ToolPoseCommand`` and ``ForceSensor``
    stay the parts for a diagram of one's own.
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
        arm=None,
        tool_body=None,
        force_delay: float = 0.0,
        force_noise: float = 0.0,
        force_seed=0,
        state_context=None,
    ):
        super().__init__(plant, frame_E, state_context=state_context)
        if law.dim != 3:
            raise ValueError(f"law.dim = {law.dim!r} is invalid: allowed 3 (an arm's tool point)")
        self._law = law
        self._step = LawStep(law, nominal, period, modulated, baseline, X_WS0)
        self._aim = ToolAim(plant, frame_E, R_WE, period, surface=surface, arm=arm)
        self._X_WS = self.DeclareAbstractInputPort("X_WS", AbstractValue.Make(RigidTransform()))
        self._V_WS = self.DeclareVectorInputPort("V_WS", 6)
        self._ds_state = DsState(self, law)
        reads = self._ds_state.tickets(self)
        self._force = None if tool_body is None else NetContactForce(plant, tool_body)
        if self._force is None:
            self._F_T_W = self.DeclareVectorInputPort("F_T_W", 3)
        else:
            self._results = self.DeclareAbstractInputPort(
                "contact_results", AbstractValue.Make(ContactResults())
            )
            self._sampler = ForceSampler(
                period=period, delay=force_delay, noise=force_noise, seed=force_seed
            )
            self._reading = self.DeclareDiscreteState(3)
            # An exact sensor reports its sample: the reading is the sample, no count nor buffer.
            self._sampled = self._reading
            if not self._sampler.exact:
                self._sampled = self.DeclareDiscreteState(3)
                self._count = self.DeclareDiscreteState(1)
                self._buffer = self.DeclareDiscreteState(self._sampler.buffer_size)
            # Sampled as the plant steps (both unrestricted updates, from the state before the
            # step), read by the DS after it, as a ForceSensor beside it would be.
            self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self.Sample)
            self.DeclareInitializationUnrestrictedUpdateEvent(self.Sample)
            reads.add(self.discrete_state_ticket(self._reading))
        self._tau = None
        if arm is not None:
            self._tau = self.DeclareDiscreteState(self._aim.num_arm_velocities)
            self._no_torque = np.zeros(self._aim.num_arm_velocities)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self.Latch)
        self.DeclareInitializationDiscreteUpdateEvent(self.LatchInitial)
        self._eval = self.DeclareCacheEntry(
            "tick_evaluation",
            ValueProducer(allocate=lambda: AbstractValue.Make(()), calc=self.CalcTick),
            prerequisites_of_calc={self.all_input_ports_ticket()} | reads,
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
        if self._force is not None:
            self.DeclareStateOutputPort("F_T_W_sampled", self._sampled)
            self.DeclareStateOutputPort("F_T_W_sensed", self._reading)

    @property
    def law(self) -> ContactTransitionLaw:
        return self._law

    def anchor_offset(self, context):
        """The shift of the law's surface that the touch found (``anchor_at_touch``; law frame,
        m): the nominal DS's target moves with it. None without the anchor (``ModulatedDS``'s)."""
        return self._ds_state.AnchorOffset(context)

    def _sensed_force(self, context):
        """The DS's ``F_T_W``: the sensor's reading, the input, or None (not connected)."""
        if self._force is not None:
            return context.get_discrete_state(self._reading).CopyToVector()
        if self._F_T_W.HasValue(context):
            return self._F_T_W.Eval(context)
        return None

    def measured_normal_force(self, context):
        """``F_T_W . n`` (N) at the measured tool position, n the normal of the law's surface as
        it is now (moved with ``X_WS``), or None without a sensed force (``ModulatedDS``'s)."""
        F = self._sensed_force(context)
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
        F_T_W = self._sensed_force(context)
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

    def Sample(self, context, state):
        # ForceSensor.Sample of the tool's net contact force.
        F = self._force(self._results.Eval(context))
        discrete = state.get_mutable_discrete_state()
        if self._sampler.exact:
            discrete.set_value(self._reading, F)
            return
        discrete.set_value(self._sampled, F)
        n = int(context.get_discrete_state(self._count).GetAtIndex(0))
        buffer = self._sampler.sample(F, n, context.get_discrete_state(self._buffer).get_value())
        discrete.get_mutable_vector(self._count).SetAtIndex(0, n + 1)
        discrete.get_mutable_vector(self._buffer).SetFromVector(buffer.ravel())
        discrete.get_mutable_vector(self._reading).SetFromVector(buffer[0])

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
