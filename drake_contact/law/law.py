"""``ContactTransitionLaw``: the modulated DS ``xddot = M(x, xdot) f`` for one surface, parameter
set and task (the equations of ``docs/theory/``), its phase machine and its one-tick form."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from operator import mul, sub
from typing import NamedTuple

import numpy as np

from drake_contact import checks as _v
from drake_contact.law.equations import (
    fade_factor,
    leave_bump,
    lift_gain,
    normal_gain,
    normal_gain_force,
    normal_gain_one,
    slide_attractor,
)
from drake_contact.law.params import ModulationParams, Phase, Task
from drake_contact.law.phases import (
    APPROACH,
    CONTACT,
    FORCE,
    FREE,
    OFF,
    POSITION,
    STOPPED,
    TRANSITION,
    UNLOAD,
    PhaseTables,
)
from drake_contact.law.surfaces import CurvedSurface, PlaneSurface
from drake_contact.law.theory import entry_omega

#: Below this norm of f (m/s^2) the nominal acceleration is treated as zero (docs/theory/silent.md).
F_ZERO = 1e-12


@dataclass
class LawEvaluation:
    """The law at one state (arrays of shape (d,), (d, d), ()) or N states ((N, d), (N, d, d), (N,))."""

    acceleration: np.ndarray  # M f (m/s^2), the commanded acceleration
    M: np.ndarray  # Q Lambda Q^T
    Lambda: np.ndarray  # in the Q basis, after the fade of Eq 3
    gamma: np.ndarray  # Gamma(x) of Eq 10 (or xn), m
    xn: np.ndarray  # q1^T (x - p), m
    vn: np.ndarray  # q1^T xdot, m/s
    fade: np.ndarray  # s in [0, 1]: 1 inside the transition region, 0 = unmodulated
    x_star: np.ndarray  # the tangential attractor in use
    omega: np.ndarray  # the approach's omega in force (1/s)
    holds_force: np.ndarray  # the force row acts (contact, or a departing tool still loaded)


class Tick(NamedTuple):
    """What a controller needs once per tick (``ContactTransitionLaw.tick``)."""

    phase: int  # the new Phase
    acceleration: np.ndarray  # (d,) the commanded acceleration M f, m/s^2
    gamma: float  # Gamma(x), m
    fade: float  # s of Eq 3 (0 once DEPARTED)
    xn: float  # distance to the surface, m
    vn: float  # normal velocity, m/s
    #: 1/s: the approach's omega in force (Proposition 4's of the last entry with eta_bar set)
    omega: float = 0.0
    #: (d,) or None: the surface found at the touch relative to the believed one (law frame, m;
    #: ``anchor_at_touch``): the law acts at ``x - offset``.
    offset: tuple | None = None
    #: True while the force row acts (CONTACT, STOPPED, or DEPARTED still loaded): the measured
    #: contact force is then the law's to hold, and a controller may feed it forward.
    holds_force: bool = False


_F64 = np.dtype(np.float64)


def _floats(name: str, value, d: int) -> list:
    if type(value) is np.ndarray and value.shape == (d,) and value.dtype == _F64:
        out = value.tolist()  # the usual case, checked fast
        if math.isfinite(sum(out)):  # NaN or inf in any entry makes the sum so
            return out
        _v.fail(name, value, f"a vector of {d} finite numbers")
    if isinstance(value, str | dict | bytes):
        _v.fail(name, value, f"a vector of {d} finite numbers")
    try:
        out = np.asarray(value, dtype=float).tolist()
    except (TypeError, ValueError):
        _v.fail(name, value, f"a vector of {d} finite numbers")
    if not isinstance(out, list) or len(out) != d or (out and isinstance(out[0], list)):
        _v.fail(name, value, f"a vector of {d} finite numbers")
    if not math.isfinite(sum(out)):
        _v.fail(name, value, f"a vector of {d} finite numbers")
    return out


def _phase(value) -> int:
    """A phase: a ``Phase`` or its number (a name or a bool is refused, naming ``phase``)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        _v.fail("phase", value, f"a Phase ({', '.join(p.name for p in Phase)}) or its number")
    if not FREE <= value <= STOPPED:
        _v.fail("phase", value, f"a Phase, {int(FREE)} to {int(STOPPED)}")
    return int(value)


def _states(d: int, phase, **arrays) -> None:
    """The batch methods' inputs: each array (d,) or (N, d) of finite numbers, all one shape,
    the phase(s) valid; a ValueError or TypeError naming the argument otherwise."""
    shape = _v.states(d, **arrays)
    phases = np.asarray(phase, dtype=object) if phase is None else np.asarray(phase)
    if phases.ndim == 0:
        _phase(phase.item() if isinstance(phase, np.ndarray) else phase)
    else:
        if phases.dtype.kind not in "iu" or phases.shape != shape[:1]:
            _v.fail("phase", phase, f"a Phase, or {shape[0]} of them (integers)")
        if np.any(phases < FREE) or np.any(phases > STOPPED):
            _v.fail("phase", phase, f"phases {int(FREE)} to {int(STOPPED)}")


class ContactTransitionLaw:
    """The modulated DS ``xddot = M(x, xdot) f`` for one surface, parameter set and task.

    ``evaluate`` is a pure function of the state, f and the phase; ``next_phase`` is the latching
    phase machine; ``step`` does both, as a controller tick does. All of them accept one state
    (arrays of shape (d,)) or N states (shape (N, d), phases of shape (N,)). ``tick`` is the fast
    single-state form of ``step`` (plain floats, no ``M``): the same equations, the same result.
    Both take their decisions (the phase machine, the normal row of each phase) from the rules
    of ``law.phases``, written once.

    The acceleration is written without a basis: with ``P = I - q1 q1^T``,
    ``M f = f + s (h q1 + P w - f)``, ``w = -2 omega xdot - omega^2 (x - x*)`` (Eq 6) or ``w = f``
    (Eq 7), since ``Lambda``'s rank-one rows give ``h`` and ``g_i = q_i^T w`` whatever ``|f|``.
    ``M = Q Lambda Q^T`` itself is built from the basis and returned by ``evaluate`` only.
    """

    def __init__(self, surface, params: ModulationParams, task: Task = Task()):  # noqa: B008 - frozen
        """``surface`` is a ``PlaneSurface`` or a ``CurvedSurface``."""
        for name, value, kind in (
            ("surface", surface, (PlaneSurface, CurvedSurface)),
            ("params", params, (ModulationParams,)),
            ("task", task, (Task,)),
        ):
            if not isinstance(value, kind):
                raise TypeError(
                    f"{name} = a {type(value).__name__} is invalid: allowed a "
                    + " or a ".join(k.__name__ for k in kind)
                )
        self.surface = surface
        self.params = params
        d = surface.dim
        points = {}
        for name in ("contact_point", "leave_point", "stop_point"):
            value = getattr(task, name)
            points[name] = None if value is None else _v.vector(name, value, d)
        self.task = Task(**points)
        if params.Sigma is not None and params.Sigma.shape != (d, d):
            _v.fail("modulation.Sigma", params.Sigma, f"a {d}x{d} matrix (the surface's dimension)")
        if params.tangential == "attractor" and self.task.contact_point is None:
            _v.fail("contact_point", None, "a point when modulation.tangential = 'attractor'")
        xc, xl = self.task.contact_point, self.task.leave_point
        if xl is not None and not np.linalg.norm(xl - xc) > 0.0:
            _v.fail("leave_point", xl, "a point different from contact_point")
        self._use_bump = xl is not None and params.departure == "bump"
        if self._use_bump and not isinstance(surface, PlaneSurface):
            _v.fail("modulation.departure", "bump", "'latch' on a curved surface (Eq 10 is planar)")
        if self._use_bump:
            # Eq 10 puts the origin on the surface: its points are taken relative to the plane's.
            self._bump_task = Task(xc - surface.point, xl - surface.point)
        # Attractors per phase (Eqs 8 and 9); DEPARTED uses none (Lambda = I).
        before = xc if xc is not None else np.zeros(d)
        if self.task.stop_point is not None:
            after = self.task.stop_point
        elif xl is not None:
            after = 2.0 * xl - xc
        else:
            after = before
        self._x_star = np.stack([before, before, after, after, after])
        self._slide_from = xc  # the slide's path runs from x^c to its attractor
        self._force_row = params.contact_force > 0.0
        release = params.release_force
        self._release = params.contact_detection_force if release is None else release
        self._tables = PhaseTables(self._force_row)
        self._init_floats()

    def _init_floats(self):
        """The task and parameters as plain floats, for ``tick``."""
        t, p = self.task, self.params
        self._x_star_floats = [tuple(row) for row in self._x_star.tolist()]
        self._eye = np.eye(self.dim).tolist()  # a translated, unrotated surface skips R
        self._xc = None if t.contact_point is None else t.contact_point.tolist()
        self._xl = None if t.leave_point is None else t.leave_point.tolist()
        self._xs = None if t.stop_point is None else t.stop_point.tolist()
        self._latch = self._xl is not None and p.departure == "latch"
        self._detect_position = p.contact_detection != "force"
        self._detect_force = p.contact_detection != "position"
        # The tables of ``law.phases`` as nested tuples: one state's look-up, faster than a call.
        tables = self._tables
        self._before_contact = _nested(tables.before_contact)
        self._in_contact = _nested(tables.in_contact)
        self._row = _nested(tables.row)
        self._holds = _nested(tables.holds)
        if self._xl is not None:
            line = [a - b for a, b in zip(self._xl, self._xc, strict=True)]
            self._line = line
            self._line2 = sum(a * a for a in line)
        if self._use_bump:
            Sigma = np.eye(self.dim) if p.Sigma is None else p.Sigma
            self._Sigma_inv = np.linalg.inv(Sigma).tolist()

    @property
    def dim(self) -> int:
        return self.surface.dim

    def moved(self, R, t) -> ContactTransitionLaw:
        """The law of a surface moved rigidly by ``x -> R x + t``, its task points moving with it.

        For a surface carried by a moving body: ``R, t`` is the body's motion since the law's
        surface and points were given (``X_WS(now) X_WS(0)^-1``). It builds a new law (tens of
        microseconds); per tick, ``tick(..., R=R, t=t)`` gives the same result for far less.
        """
        R = np.asarray(R, dtype=float)
        t = np.asarray(t, dtype=float)

        def point(x):
            return None if x is None else R @ x + t

        surface = self.surface.moved(R, t)
        task = Task(
            *(point(getattr(self.task, k)) for k in ("contact_point", "leave_point", "stop_point"))
        )
        params = self.params
        if params.Sigma is not None:
            params = dataclasses.replace(params, Sigma=R @ params.Sigma @ R.T)
        return ContactTransitionLaw(surface, params, task)

    # -- Gamma and the phase machine -------------------------------------------------------------

    def gamma(self, x) -> np.ndarray:
        """``Gamma(x)``: ``q1^T (x - p)``, plus Eq 10's bump when departure = "bump"."""
        xn = self.surface.distance(x)
        if self._use_bump:
            xr = np.asarray(x, dtype=float) - self.surface.point
            xn = xn + leave_bump(xr, self.surface, self._bump_task, self.params)
        return xn

    def _gamma_one(self, x, xn: float) -> float:
        if not self._use_bump:
            return xn
        # Eq 10 (as leave_bump): points relative to the surface's cancel in x^l - x.
        r = list(map(sub, self._xl, x))
        quad = sum(map(mul, r, [sum(map(mul, row, r)) for row in self._Sigma_inv]))
        along = sum(map(mul, r, self._line))
        return xn + (self.params.rho - along) * math.exp(-quad)

    def next_phase(self, phase, x, xdot, f_measured=None) -> np.ndarray:
        """The phase after observing ``(x, xdot)`` (and, with ``contact_detection`` "force" or
        "either", the measured normal force ``f_measured``, N, scalar or (N,)); CONTACT, DEPARTED
        and STOPPED latch (``law.phases``' rules)."""
        _states(self.dim, phase, x=x, xdot=xdot)
        x = np.asarray(x, dtype=float)
        xdot = np.asarray(xdot, dtype=float)
        phase = np.asarray(phase, dtype=np.int64)
        p = self.params
        xn = self.surface.distance(x)
        touched = np.zeros(np.shape(xn), dtype=bool)
        if self._detect_position:
            touched |= xn <= p.contact_tolerance
        if self._detect_force and np.any(phase <= TRANSITION):
            fm = self._measured(f_measured, "contact_detection", p.contact_detection)
            touched |= np.broadcast_to(fm, np.shape(xn)) >= p.contact_detection_force
        in_region = self.gamma(x) <= p.rho
        new = self._tables.before_contact[phase, _index(in_region), _index(touched)]
        in_contact = new == CONTACT
        if not np.any(in_contact):
            return new.astype(np.int64)
        leave = np.zeros(np.shape(xn), dtype=bool)
        if self._latch:
            line = self.task.leave_point - self.task.contact_point
            ahead = x + p.departure_lead * xdot  # where the tool will be when it has lifted off
            leave = ((ahead - self.task.contact_point) @ line) / (line @ line) >= 1.0
        stop = np.zeros(np.shape(xn), dtype=bool)
        if self._xs is not None:
            # Reached x^s along the surface: the distance across the normal (the normal part is
            # the contact's penetration, or where the true surface lies).
            _, Q = self.surface.local_frame(np.atleast_2d(x))
            r = np.atleast_2d(x - self.task.stop_point)
            across = r - np.einsum("ni,ni->n", r, Q[:, :, 0])[:, None] * Q[:, :, 0]
            near = np.linalg.norm(across, axis=-1).reshape(np.shape(xn)) <= p.stop_tolerance
            stop = near & (np.linalg.norm(xdot, axis=-1) <= p.stop_speed)
        after = self._tables.in_contact[_index(leave), _index(stop)]
        return np.where(in_contact, after, new).astype(np.int64)

    def _phase_one(self, phase: int, x, xdot, xn: float, gamma: float, f_measured, q1) -> int:
        """``next_phase`` of one state (floats): the same rules (``q1``: the normal at ``x``)."""
        p = self.params
        if phase <= TRANSITION:
            touched = self._detect_position and xn <= p.contact_tolerance
            if self._detect_force:
                fm = float(self._measured(f_measured, "contact_detection", p.contact_detection))
                touched = touched or fm >= p.contact_detection_force
            phase = self._before_contact[phase][gamma <= p.rho][touched]
        if phase != CONTACT:
            return phase
        leave = self._reached_leave_one(x, xdot)
        return self._in_contact[leave][not leave and self._reached_stop_one(x, xdot, q1)]

    def _reached_leave_one(self, x, xdot) -> bool:
        """The latched departure's event: the tool ``departure_lead`` s ahead is past x^l."""
        if not self._latch:
            return False
        lead = self.params.departure_lead
        ahead = [a + lead * da for a, da in zip(x, xdot, strict=True)] if lead else x
        return sum(map(mul, map(sub, ahead, self._xc), self._line)) / self._line2 >= 1.0

    def _reached_stop_one(self, x, xdot, q1) -> bool:
        """The stop's event: within ``stop_tolerance`` of x^s across the normal, slower than
        ``stop_speed``."""
        if self._xs is None:
            return False
        r = list(map(sub, x, self._xs))
        rn = sum(map(mul, r, q1))
        near = math.sqrt(max(0.0, sum(map(mul, r, r)) - rn * rn))
        speed = math.sqrt(sum(map(mul, xdot, xdot)))
        return near <= self.params.stop_tolerance and speed <= self.params.stop_speed

    # -- the law ---------------------------------------------------------------------------------

    def _rows(self, phases, f_measured) -> np.ndarray:
        """N states: each one's normal row (``law.phases.normal_row``)."""
        p = self.params
        loaded = np.zeros(np.shape(phases), dtype=bool)
        if self._force_row and np.any((phases == CONTACT) | (phases == STOPPED)):
            self._measured(f_measured, "contact_force", p.contact_force)  # the row tracks it
        if self._force_row and f_measured is not None:
            fm = np.broadcast_to(np.asarray(f_measured, dtype=float), np.shape(phases))
            loaded = fm > self._release
        return self._tables.row[phases, _index(loaded)]

    def _normal_row(
        self, xn, vn, rows, f_measured, f_rate=0.0, omega=None, force_bias=0.0
    ) -> np.ndarray:
        """The normal gain h of N states in their rows: the approach (with approach_depth), the
        contact's position law (with contact_depth) or the force row (toward ``contact_force``,
        or ``-contact_force`` for a departing tool still loaded)."""
        p = self.params
        h = normal_gain(xn + p.approach_depth, vn, p, omega)
        if np.any(rows == POSITION):
            h = np.where(rows == POSITION, normal_gain(xn + p.contact_depth, vn, p), h)
        for row, target in ((FORCE, p.contact_force), (UNLOAD, -p.contact_force)):
            if np.any(rows == row):
                fm = np.broadcast_to(np.asarray(f_measured, dtype=float), np.shape(xn))
                if row == UNLOAD and p.lift_speed is not None:
                    gain = lift_gain(vn, p)
                else:
                    bias = force_bias if row == FORCE else 0.0
                    gain = normal_gain_force(vn, fm, p, f_rate, target, bias)
                h = np.where(rows == row, gain, h)
        return h

    def _normal_row_one(
        self, xn: float, vn: float, row: int, f_measured, f_rate, omega, force_bias=0.0
    ) -> float:
        """``_normal_row`` of one state (floats) in its ``row``."""
        p = self.params
        if row == APPROACH:
            return normal_gain_one(xn + p.approach_depth, vn, p, omega)
        if row == POSITION:
            return normal_gain_one(xn + p.contact_depth, vn, p)
        if row == UNLOAD and p.lift_speed is not None:
            return lift_gain(vn, p)
        if row == FORCE:
            return normal_gain_force(vn, float(f_measured), p, f_rate, None, force_bias)
        return normal_gain_force(vn, float(f_measured), p, f_rate, -p.contact_force)

    def _measured(self, f_measured, option: str, value):
        if f_measured is None:
            why = "tracks it in contact" if option == "contact_force" else "latches contact on it"
            _v.fail(
                "f_measured",
                None,
                f"a measured normal force (N): modulation.{option} = {value!r} {why}",
            )
        fm = np.asarray(f_measured, dtype=float)
        if not np.all(np.isfinite(fm)):
            _v.fail("f_measured", f_measured, "finite forces (N)")
        return fm

    def evaluate(
        self,
        x,
        xdot,
        f,
        phase=Phase.FREE,
        *,
        f_measured=None,
        f_rate=0.0,
        omega=None,
        force_bias=0.0,
        pressed=True,
    ) -> LawEvaluation:
        """``M`` and ``M f`` at one state or N states, for the given phase(s).

        Args:
            x: tool position(s) in the surface's frame of reference, (d,) or (N, d), m.
            xdot: tool velocity(ies), same shape, m/s.
            f: nominal DS acceleration(s) f(x, xdot), same shape, m/s^2.
            phase: a ``Phase`` (or N of them); it selects x* and DEPARTED switches the law off.
            f_measured: the measured normal contact force (N, positive pushing the tool out), a
                scalar or (N,); required in CONTACT and STOPPED when ``contact_force > 0``.
            f_rate: its rate (N/s), for the force row's ``force_rate_time``.
            force_bias: the force row's terms of its own state (m/s^2,
                ``law.force_filter.ForceReading``): the integral term and the surface's
                estimated normal velocity times the row's damping.
            pressed: whether the contact has been loaded (a bool or (N,)): in CONTACT with a
                force row the slide toward Eq 8's or Eq 9's x* waits for it, the tool held at x^c
                while it loads (``ForceReading``'s flag).
            omega: the approach's omega in force (a scalar or (N,)); default ``params.omega``.
        """
        _states(self.dim, phase, x=x, xdot=xdot, f=f)
        single = np.ndim(x) == 1
        X, V, F = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (x, xdot, f))
        d = self.dim
        if X.shape[1] != d or V.shape != X.shape or F.shape != X.shape:
            _v.fail("x/xdot/f shapes", [X.shape, V.shape, F.shape], f"equal shapes (N, {d})")
        phases = np.broadcast_to(np.asarray(phase, dtype=np.int64), X.shape[:1])
        p = self.params
        # The surface's local frame at every state: Q[n] = [q1 ... qd] with q1 the normal there
        # (constant for a plane, rebuilt per state for a curved surface).
        xn, Q = self.surface.local_frame(X)
        q1 = Q[:, :, 0]
        vn = np.einsum("ni,ni->n", V, q1)
        gamma = self.gamma(X)
        x_star = self._x_star[phases]
        waiting = np.zeros(phases.shape, dtype=bool)
        if self._force_row:
            loaded = np.broadcast_to(np.asarray(pressed, dtype=bool), phases.shape)
            waiting = (phases == CONTACT) & ~loaded
            x_star = np.where(waiting[:, None], self._x_star[TRANSITION], x_star)
        # On a curved surface the normal turns under a moving tool: d vn/dt = q1^T xddot + rate.
        # Commanding q1^T xddot = h - rate makes the distance itself obey Eqs 17 / 22-24.
        w = np.broadcast_to(
            np.asarray(p.omega if omega is None else omega, dtype=float), X.shape[:1]
        )
        rows = self._rows(phases, f_measured)
        h = self._normal_row(xn, vn, rows, f_measured, f_rate, w, force_bias)
        h = h - self.surface.normal_rate(X, V)
        s = np.where(rows == OFF, 0.0, fade_factor(gamma, p))
        holds = self._tables.holds[rows]
        if p.tangential == "attractor":
            W = -2.0 * p.omega * V - p.omega**2 * (X - x_star)  # Eq 6: g_i = q_i^T W
            sliding = (phases >= CONTACT) & ~waiting
            if p.slide_speed is not None and np.any(sliding):
                capped = slide_attractor(X, V, x_star, q1, p.omega, p.slide_speed, self._slide_from)
                W = np.where(sliding[:, None], capped, W)
        else:
            W = F  # Eq 7: the nominal DS's own tangential components
        Wn = np.einsum("ni,ni->n", W, q1)
        a = F + s[:, None] * (h[:, None] * q1 + W - Wn[:, None] * q1 - F)

        M, Lam = self._modulation(F, Q, h, W, s)

        out = LawEvaluation(a, M, Lam, gamma, xn, vn, s, x_star, w.copy(), holds)
        if single:
            out = LawEvaluation(*(np.asarray(getattr(out, k))[0] for k in out.__dataclass_fields__))
        return out

    def _modulation(self, F, Q, h, W, s):
        """``(M, Lambda)`` at N states: M = Q Lambda Q^T, with f_j = f^T q_j / f^T f (Eq 4) and
        f_j = 0 where f vanishes; the normal row ``h``, the tangential targets ``W`` and the fade
        ``s`` as ``evaluate`` computed them."""
        p, d = self.params, self.dim
        c = np.einsum("ni,nij->nj", F, Q)
        ff = np.einsum("ni,ni->n", F, F)
        f_zero = ff < F_ZERO * F_ZERO
        fj = c / np.where(f_zero, 1.0, ff)[:, None]
        fj[f_zero] = 0.0
        Lam = np.zeros((F.shape[0], d, d))
        Lam[:, 0, :] = h[:, None] * fj
        if p.tangential == "attractor":
            g = np.einsum("ni,nij->nj", W, Q[:, :, 1:])
            Lam[:, 1:, :] = g[:, :, None] * fj[:, None, :]
        else:
            Lam[:, 1:, 1:] = np.eye(d - 1)
        eye = np.eye(d)
        Lam = eye + s[:, None, None] * (Lam - eye)
        M = Q @ Lam @ np.swapaxes(Q, 1, 2)
        return M, Lam

    def step(
        self,
        phase,
        x,
        xdot,
        f,
        *,
        f_measured=None,
        f_rate=0.0,
        omega=None,
        force_bias=0.0,
        pressed=True,
    ) -> tuple[np.ndarray, LawEvaluation]:
        """One controller tick: update the phase from the state, then evaluate the law in it.

        ``omega`` is the approach's omega in force before the tick (default ``params.omega``); a
        state still FREE before the tick takes ``entry_omega`` of its own state (Proposition 4
        with ``eta_bar``), as ``tick`` does. The evaluation's ``omega`` is the one after.
        """
        new = self.next_phase(phase, x, xdot, f_measured)
        X, V = np.atleast_2d(np.asarray(x, float)), np.atleast_2d(np.asarray(xdot, float))
        old = np.broadcast_to(np.asarray(phase, dtype=np.int64), X.shape[:1])
        w = np.broadcast_to(
            np.asarray(self.params.omega if omega is None else omega, float), X.shape[:1]
        ).copy()
        if self.params.eta_bar is not None and np.any(old == FREE):
            xn, Q = self.surface.local_frame(X)
            vn = np.einsum("ni,ni->n", V, Q[:, :, 0])
            for i in np.flatnonzero(old == FREE):
                w[i] = entry_omega(float(xn[i]), float(vn[i]), self.params)
        if np.ndim(x) == 1:
            w = w[0]
        return new, self.evaluate(
            x,
            xdot,
            f,
            new,
            f_measured=f_measured,
            f_rate=f_rate,
            omega=w,
            force_bias=force_bias,
            pressed=pressed,
        )

    def tick(
        self,
        phase,
        x,
        xdot,
        f,
        f_measured=None,
        R=None,
        t=None,
        *,
        f_rate=0.0,
        omega=None,
        offset=None,
        force_bias=0.0,
        pressed=True,
    ) -> Tick:
        """``step`` for one state, fast (plain floats): the new phase, then the law in it.

        ``x, xdot, f`` (d,) as in ``evaluate``. For a surface moved rigidly by ``x -> R x + t``
        since the law was built (as ``moved(R, t)``), pass ``R`` (d, d) and ``t`` (d,): the
        state is taken into the law's frame, and the acceleration back, which gives ``moved(R,
        t).step(...)`` without building a new law (the law is equivariant under rigid motions).

        The law's other state, what the last tick returned: ``omega`` (``Tick.omega``: the
        approach's omega in force; a tool still FREE takes ``entry_omega`` of its state, so the
        entry latches it) and ``offset`` (``Tick.offset``, ``anchor_at_touch``: the law acts at
        ``x - offset``, set at the contact latch). ``f_rate`` is the measured force's rate (N/s),
        ``force_bias`` the row's terms of its own state (m/s^2, ``ForceReading.bias``).
        """
        x, xdot, f, R = self._law_frame_one(x, xdot, f, R, t)
        if offset is not None:
            offset = _floats("offset", offset, self.dim)
            x = list(map(sub, x, offset))
        p = self.params
        xn, q, vn, rate = self.surface.frame_one(x, xdot)
        gamma = self._gamma_one(x, xn)
        old = phase if type(phase) is int and FREE <= phase <= STOPPED else _phase(phase)
        new = self._phase_one(old, x, xdot, xn, gamma, f_measured, q)
        if old == FREE and p.eta_bar is not None:  # the entry's omega, latched by the entry
            omega = entry_omega(xn, vn, p)
        elif omega is None:
            omega = p.omega
        if p.anchor_at_touch and old <= TRANSITION and new == CONTACT:
            # The touch found the surface xn along q1: the law moves onto it from this tick on.
            shift = [xn * qi for qi in q]
            offset = shift if offset is None else list(map(sum, zip(offset, shift, strict=True)))
            x = list(map(sub, x, shift))
            xn, q, vn, rate = self.surface.frame_one(x, xdot)
            gamma = self._gamma_one(x, xn)
        if self._force_row and (new == CONTACT or new == STOPPED):
            self._measured(f_measured, "contact_force", p.contact_force)  # the row tracks it
        loaded = self._force_row and f_measured is not None
        row = self._row[new][loaded and bool(f_measured > self._release)]
        if row == OFF:  # Lambda = I
            a, s = f, 0.0
        else:
            s = math.exp(min(0.0, (p.rho - gamma) / p.sigma))
            h = self._normal_row_one(xn, vn, row, f_measured, f_rate, omega, force_bias) - rate
            waits = self._force_row and new == CONTACT and not pressed
            a = self._acceleration_one(x, xdot, f, q, s, h, TRANSITION if waits else new)
        acc = np.array(a)
        offset = None if offset is None else tuple(offset)
        held = self._holds[row]
        return Tick(new, acc if R is None else R.dot(acc), gamma, s, xn, vn, omega, offset, held)

    def _law_frame_one(self, x, xdot, f, R, t):
        """``x, xdot, f`` as float lists in the law's frame, and ``R`` where the state was
        rotated into it (None for a static or translated surface, which needs no rotation back).
        """
        d = self.dim
        x = _floats("x", x, d)
        xdot = _floats("xdot", xdot, d)
        f = _floats("f", f, d)
        if R is None:
            return x, xdot, f, None
        R = np.asarray(R, dtype=float)
        if R.shape != (d, d):
            _v.fail("R", R, f"a {d}x{d} rotation matrix")
        x = list(map(sub, x, _floats("t", t, d)))
        if R.tolist() == self._eye:  # a translated, unrotated surface
            return x, xdot, f, None
        # x_law = R^T (x - t), and R^T of the velocity and of f (row vectors times R).
        x, xdot, f = np.array([x, xdot, f]).dot(R).tolist()  # .dot: less overhead than @
        return x, xdot, f, R

    def _acceleration_one(self, x, xdot, f, q, s: float, h: float, phase: int) -> list:
        """``M f = f + s (h q1 + P w - f)`` of one state (floats), ``w`` Eq 6's or Eq 7's."""
        p = self.params
        if p.tangential == "attractor":
            xs = self._x_star_floats[phase]
            if p.slide_speed is not None and phase >= CONTACT:
                w = slide_attractor(
                    [x], [xdot], [xs], [q], p.omega, p.slide_speed, self._slide_from
                )[0].tolist()
            else:
                w2, ww = 2.0 * p.omega, p.omega * p.omega
                w = [-w2 * vi - ww * (xi - si) for vi, xi, si in zip(xdot, x, xs, strict=True)]
        else:
            w = f
        wn = sum(map(mul, w, q))
        return [fi + s * ((h - wn) * qi + wi - fi) for fi, qi, wi in zip(f, q, w, strict=True)]


def _index(flags) -> np.ndarray:
    """Booleans as the 0/1 indices of a ``PhaseTables`` look-up."""
    return np.asarray(flags).astype(np.intp)


def _nested(table: np.ndarray):
    """A table as nested tuples of Python ints and bools (indexed by ints and bools)."""
    if table.ndim == 0:
        return table.item()
    return tuple(_nested(row) for row in table)
