"""The modulated DS as a Drake system: a thin wrapper of ``drake_contact.law``."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem, ValueProducer

from drake_contact import registry
from drake_contact.law import (
    ContactTransitionLaw,
    Phase,
    PlaneSurface,
)
from drake_contact.law.force_filter import ForceReading
from drake_contact.law.nominal import NominalDS


class ModulatedDS(LeafSystem):
    """``xddot = M(x, xdot) f(x, xdot)``, closed on the measured tool state.

    .. pydrake_system::

        name: ModulatedDS
        input_ports:
        - p_WT
        - v_WT
        - X_WS (optional)
        - V_WS (optional)
        - F_T_W (optional)
        output_ports:
        - a_cmd
        - x_cmd
        - F_ff_W
        - phase
        - gamma
        - omega
        - last_a_cmd
        - last_x_cmd

    Ports (d is the law's dimension; SI units, world frame W):

    - ``p_WT`` (d): measured tool point position, m.
    - ``v_WT`` (d): measured tool point velocity, m/s.
    - ``X_WS`` (abstract ``RigidTransform``, optional): the pose of the body carrying the surface,
      read every evaluation when connected (a moving or re-oriented surface, true or sensed). The
      law's surface and task points were given at ``X_WS0``; they move with ``X_WS X_WS0^-1``. In
      2-D the pose's x-y translation and rotation about z are used.
    - ``V_WS`` (6, optional): that body's spatial velocity ``[w, v]`` (world frame, at its origin).
      When connected the law acts on the tool's velocity relative to the surface point under it,
      so the normal velocity at impact is the relative one.
    - ``F_T_W`` (3, optional): the measured contact force on the tool (world frame, N; a
      ``ForceSensor``'s output). When connected, its component along the law's surface normal at
      the tool (``F_T_W . n``, positive when the surface pushes the tool out) is the law's
      ``f_measured``: the force its contact row tracks (``modulation.contact_force``).
    - ``a_cmd`` (d): the commanded acceleration, ``M f`` (or ``f`` when ``modulated=False``),
      computed from the current inputs.
    - ``x_cmd`` (2d): the state the tool should have one period ``h`` later,
      ``[p + h v + h^2 a / 2, v + h a]``: the command a position/velocity servo tracks; computed
      from the current inputs.
    - ``phase`` (1): the ``drake_contact.law.Phase`` the last tick chose, as a number.
    - ``gamma`` (1): ``Gamma(x)`` of the law at the last tick, m.
    - ``last_a_cmd`` (d), ``last_x_cmd`` (2d): ``a_cmd`` and ``x_cmd`` as the last tick computed
      them: the command in force.

    Evaluation scheme: the law is evaluated once per tick. A periodic discrete update every
    ``period`` seconds (and an initialization event) evaluates it from the current inputs and the
    held phase and latches the whole evaluation (phase, a, x_cmd, gamma) into discrete state.
    ``a_cmd`` and ``x_cmd`` are computed from the current inputs through one cache entry, so a
    discrete consumer ticking at the same instants (a zero-order hold, DiffIK) sees this tick's
    command, not the last one's, and shares that evaluation with the update. ``phase``, ``gamma``,
    ``last_a_cmd`` and ``last_x_cmd`` are the latched state (no Python runs to read them): what
    loggers read, at any instant, without evaluating the law again.

    ``modulated=False`` runs a baseline with every other part the
    same: ``baseline`` names a registered ``registry.BaselineEntry`` (``drake_contact.law.baselines``):
    ``"identity"`` is ``M = I`` (``a = f``); ``"slowdown"`` caps the speed at ``|delta|`` near the
    surface with no modulation of direction (``law.baselines.speed_cap_acceleration``).
    """

    def __init__(
        self,
        law: ContactTransitionLaw,
        nominal: NominalDS,
        period: float = 0.005,
        modulated: bool = True,
        baseline: str = "identity",
        X_WS0=None,
    ):
        super().__init__()
        self._step = LawStep(law, nominal, period, modulated, baseline, X_WS0)
        self._law = law
        self._h = float(period)
        d = law.dim
        self._d = d
        self._p = self.DeclareVectorInputPort("p_WT", d)
        self._v = self.DeclareVectorInputPort("v_WT", d)
        self._X_WS = self.DeclareAbstractInputPort("X_WS", AbstractValue.Make(RigidTransform()))
        self._V_WS = self.DeclareVectorInputPort("V_WS", 6)
        self._F_T_W = self.DeclareVectorInputPort("F_T_W", 3)
        # The latched evaluation of the last tick, one group per signal (``DsState``).
        self._state = DsState(self, law)
        self._offset, self._anchor = self._state.offset, self._state.anchor
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self.Latch)
        self.DeclareInitializationDiscreteUpdateEvent(self.Latch)
        # Every live output is a function of the same evaluation; cache it once per context
        # change. Only the law's own state is read from the state (the other groups are outputs).
        self._eval = self.DeclareCacheEntry(
            "law_evaluation",
            ValueProducer(allocate=lambda: AbstractValue.Make(()), calc=self.CalcLaw),
            prerequisites_of_calc={self.all_input_ports_ticket()} | self._state.tickets(self),
        )
        live = {self.cache_entry_ticket(self._eval.cache_index())}
        self.DeclareVectorOutputPort("a_cmd", d, self.CalcAcceleration, prerequisites_of_calc=live)
        self.DeclareVectorOutputPort("x_cmd", 2 * d, self.CalcCommand, prerequisites_of_calc=live)
        self.DeclareVectorOutputPort("F_ff_W", 3, self.CalcHeldForce, prerequisites_of_calc=live)
        self._state.DeclareOutputPorts(self)

    @property
    def law(self) -> ContactTransitionLaw:
        return self._law

    def _motion(self, context):
        """``(R, t)``: the surface's rigid motion since ``X_WS0`` (None when it does not move)."""
        if not self._X_WS.HasValue(context):
            return None, None
        return self._step.motion_of(self._X_WS.Eval(context))

    def anchor_offset(self, context) -> np.ndarray | None:
        """The shift of the law's surface that the touch found (``anchor_at_touch``; law frame,
        m): the nominal DS's target moves with it. None without the anchor."""
        if not self._anchor:
            return None
        return context.get_discrete_state(self._offset).CopyToVector()

    def measured_normal_force(self, context):
        """``F_T_W . n`` (N) at the measured tool position, n the normal of the law's surface as
        it is now (moved with ``X_WS``), or None when ``F_T_W`` is not connected."""
        if not self._F_T_W.HasValue(context):
            return None
        R, t = self._motion(context)
        return self._step.normal_force(self._p.Eval(context), self._F_T_W.Eval(context), R, t)

    def Latch(self, context, discrete_state):
        # The cached evaluation already holds next_phase(phase, x, xdot) of this context, and the
        # consumers ticking at the same instant (DiffIK) need that evaluation anyway.
        self._state.Write(discrete_state, self._cached(context))
        return EventStatus.Succeeded()

    def CalcLaw(self, context, cache):
        # Each port is read once (every pybind11 call costs microseconds in the loop, where the
        # plant's step leaves the caches cold).
        x, xdot = self._p.Eval(context), self._v.Eval(context)
        X_WS = self._X_WS.Eval(context) if self._X_WS.HasValue(context) else None
        V_WS = None
        if X_WS is not None and self._V_WS.HasValue(context):
            V_WS = self._V_WS.Eval(context)
        F_T_W = self._F_T_W.Eval(context) if self._F_T_W.HasValue(context) else None
        cache.set_value(self._step(x, xdot, X_WS, V_WS, F_T_W, *self._state.Read(context)))

    def _cached(self, context) -> tuple:
        return self._eval.Eval(context)

    def CalcAcceleration(self, context, output):
        output.SetFromVector(self._cached(context)[2])

    def CalcCommand(self, context, output):
        output.SetFromVector(self._cached(context)[3])

    def CalcHeldForce(self, context, output):
        held = self._cached(context)[4]
        if held is None:
            output.SetZero()
        else:
            output.SetFromVector(held)


class LawStep:
    """One tick of the modulated DS as plain numbers: what ``ModulatedDS`` and ``ArmTick``
    evaluate from their inputs and latched state (``law.tick`` with the nominal DS, the surface's
    motion and the sensed force around it; the baseline when ``modulated`` is false).

    Called as ``step(x, xdot, X_WS, V_WS, F_T_W, phase, omega, offset, f_state)`` (None for what
    is not connected: ``X_WS`` a ``RigidTransform``, ``V_WS`` ``[w, v]``, ``F_T_W`` the sensed
    force; ``offset`` None unless the law anchors at the touch), it returns the evaluation
    ``(phase, gamma, a, x_cmd, held, omega, offset, f_state)``: the next phase and ``Gamma``, the
    acceleration and ``x_cmd = [x + h xdot + h^2 a / 2, xdot + h a]``, the sensed force held
    (None when the law holds none), and the law's state to latch (omega, the offset, the force
    read and the row's own state: ``f_state = (F_f, dF_f, I, u, held)``, ``law.force_filter.ForceReading``'s).
    """

    def __init__(self, law, nominal, period, modulated=True, baseline="identity", X_WS0=None):
        self._law = law
        self._nominal = nominal
        self._h = float(period)
        self._modulated = bool(modulated)
        # A registered baseline (``drake_contact.registry``); raises ValueError naming it.
        self._baseline = registry.baseline(baseline)
        self._d = law.dim
        self._X_S0W = (RigidTransform() if X_WS0 is None else X_WS0).inverse()
        self._reading = ForceReading(law.params, period)

    def motion_of(self, X_WS):
        """``(R, t)``: the surface's rigid motion from ``X_WS0`` to ``X_WS``."""
        motion = X_WS.multiply(self._X_S0W)
        d = self._d
        return motion.rotation().matrix()[:d, :d], motion.translation()[:d]

    def _relative(self, x, xdot, X_WS, V):
        """The tool's velocity relative to the surface point under it, the surface body at
        ``X_WS`` moving at ``V = [w, v]``."""
        d = self._d
        r = np.zeros(3)
        r[:d] = x - X_WS.translation()[:d]
        return xdot - (V[3:] + np.cross(V[:3], r))[:d]

    def normal_force(self, x, F, R, t) -> float:
        """``F . n`` at ``x``, n the normal of the law's surface moved by ``(R, t)``."""
        F = F[: self._d]
        if R is not None:  # into the frame the law was given in, as tick does
            x, F = R.T @ (x - t), R.T @ F
        surface = self._law.surface
        if isinstance(surface, PlaneSurface):  # one normal everywhere: no frame to build
            return float(F @ surface.Q[:, 0])
        _, Q = surface.local_frame(np.atleast_2d(x))
        return float(F @ Q[0, :, 0])

    def __call__(self, x, xdot, X_WS, V_WS, F_T_W, phase, omega, offset, f_state) -> tuple:
        R, t = (None, None) if X_WS is None else self.motion_of(X_WS)
        # The law acts on the velocity relative to the surface; the nominal DS is the world's,
        # anchored with the law on the surface the touch found.
        x_nominal = x if offset is None else x - (offset if R is None else R @ offset)
        f = np.asarray(self._nominal(x_nominal, xdot), dtype=float)
        f_measured, f_rate, bias = None, 0.0, 0.0
        if F_T_W is not None:
            reading = self.normal_force(x, F_T_W, R, t)
            f_measured, f_rate = self._reading.step(f_state, reading)
            bias = self._reading.bias(f_state, f_measured)
        xdot_rel = xdot
        if V_WS is not None:
            xdot_rel = self._relative(x, xdot, X_WS, V_WS)
        out = self._law.tick(
            phase, x, xdot_rel, f, f_measured, R, t, f_rate=f_rate, omega=omega, offset=offset,
            force_bias=bias, pressed=self._reading.pressed(f_state),
        )  # fmt: skip
        f_state_next = (0.0, 0.0, 0.0, 0.0, 0.0)
        if f_measured is not None:
            now = (f_measured, f_rate, *f_state[2:])
            f_state_next = (f_measured, f_rate, *self._reading.advance(now, out.phase, out.vn))
        held = None
        if self._modulated:
            a = np.asarray(out.acceleration, dtype=float)
            if out.holds_force and F_T_W is not None:
                held = np.array(F_T_W, dtype=float)
        else:
            a = self._baseline.acceleration(f, xdot, out.fade, self._law.params)
        h = self._h
        x_cmd = np.concatenate([x + h * xdot + 0.5 * h * h * a, xdot + h * a])
        return (
            float(out.phase),
            float(out.gamma),
            a,
            x_cmd,
            held,
            out.omega,
            out.offset,
            f_state_next,
        )


class DsState:
    """The modulated DS's latched state, declared on ``system`` (a ``ModulatedDS`` or an
    ``ArmTick``): the last tick's phase, ``Gamma``, acceleration and ``x_cmd`` (outputs), and the
    law's own state beyond the phase (``ContactTransitionLaw.tick``): the approach's omega, the
    surface found at the touch (law frame), the last normal force read (for its rate). One group
    per signal, so state output ports copy them without a Python call."""

    def __init__(self, system, law):
        d = law.dim
        self._phase = system.DeclareDiscreteState(BasicVector([float(Phase.FREE)]))
        self._gamma = system.DeclareDiscreteState(1)
        self._a = system.DeclareDiscreteState(d)
        self._x_cmd = system.DeclareDiscreteState(2 * d)
        self._omega = system.DeclareDiscreteState(BasicVector([law.params.omega]))
        self._offset = system.DeclareDiscreteState(d)
        self._f_state = system.DeclareDiscreteState(5)
        self._anchor = bool(law.params.anchor_at_touch)

    @property
    def offset(self):
        """The discrete-state group of the surface shift the touch found."""
        return self._offset

    @property
    def anchor(self) -> bool:
        """Whether the law anchors its task at the touch (``anchor_at_touch``)."""
        return self._anchor

    def AnchorOffset(self, context):
        """The shift of the law's surface that the touch found (law frame, m), or None without
        the anchor."""
        if not self._anchor:
            return None
        return context.get_discrete_state(self._offset).CopyToVector()

    def tickets(self, system) -> set:
        """What an evaluation reads of the state (the law's own state)."""
        return {
            system.discrete_state_ticket(i)
            for i in (self._phase, self._omega, self._offset, self._f_state)
        }

    def DeclareOutputPorts(self, system) -> None:
        """``phase``, ``gamma``, ``omega``, ``last_a_cmd``, ``last_x_cmd``: state outputs."""
        system.DeclareStateOutputPort("phase", self._phase)
        system.DeclareStateOutputPort("gamma", self._gamma)
        system.DeclareStateOutputPort("omega", self._omega)
        system.DeclareStateOutputPort("last_a_cmd", self._a)
        system.DeclareStateOutputPort("last_x_cmd", self._x_cmd)

    def Read(self, context) -> tuple:
        """``(phase, omega, offset, f_state)`` of ``context`` (offset None unless the law anchors
        its task at the touch): ``LawStep``'s last arguments."""
        state = context.get_discrete_state()
        phase = int(state.get_vector(self._phase).GetAtIndex(0))
        omega = state.get_vector(self._omega).GetAtIndex(0)
        offset = None
        if self._anchor:
            offset = state.get_vector(self._offset).CopyToVector()
        return phase, omega, offset, tuple(state.get_vector(self._f_state).CopyToVector())

    def Write(self, discrete_state, evaluation) -> None:
        """Latches a ``LawStep`` evaluation into ``discrete_state``."""
        phase, gamma, a, x_cmd, _, omega, offset, f_state = evaluation
        discrete_state.get_mutable_vector(self._phase).SetAtIndex(0, phase)
        discrete_state.get_mutable_vector(self._gamma).SetAtIndex(0, gamma)
        discrete_state.set_value(self._a, a)
        discrete_state.set_value(self._x_cmd, x_cmd)
        discrete_state.get_mutable_vector(self._omega).SetAtIndex(0, omega)
        discrete_state.set_value(self._f_state, f_state)
        if offset is not None:
            discrete_state.set_value(self._offset, offset)
