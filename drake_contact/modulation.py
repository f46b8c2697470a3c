"""The contact-transition modulation law, in plain numpy (no Drake).

This is the single source of truth for the law of Mirrazavi Salehian & Billard, "A Dynamical System
Based Approach for Controlling Robotic Manipulators During Non-contact/Contact Transitions"
(RA-L 2018), as corrected by ``shared/paper/ERRATA.md``. Drake systems wrap it; they never re-derive
it.

Conventions (SI units throughout: m, m/s, m/s^2, s)
----------------------------------------------------
* The surface is the plane ``q1^T (x - p) = 0``; ``q1`` is its unit normal, pointing into free space.
* ``xn = q1^T (x - p)`` is the signed distance to the plane (negative when a compliant contact
  penetrates), ``vn = q1^T xdot`` the normal velocity (negative when approaching).
* ``Q = [q1 ... qd]`` is an orthonormal basis whose first column is ``q1``.
* The DS is ``xddot = M(x, xdot) f(x, xdot)`` with ``M = Q Lambda Q^T`` (Eq 2).
* ``delta`` (the paper's delta_xdot) is a small velocity bound <= 0; ``v > 0`` and ``omega > 0`` (1/s)
  are the inelastic law's parameters; ``rho > 0`` (m) is the depth of the transition region and
  ``sigma > 0`` (m) the length over which the modulation fades outside it (Eq 3).

Normal law (first row of Lambda, ``lambda_1j = h(xn, vn) * f_j`` with ``f_j = f^T q_j / f^T f``):

* elastic (Eq 4):   ``h = -2 omega vn - omega^2 xn``
* inelastic (Eqs 12-14):
    - ``vn < delta``:          ``h = -omega (vn - (delta + v))``                      (Eq 22)
    - ``delta <= vn <= 0``:    ``h = (omega^2 xn + v omega) vn / delta - omega^2 xn``  (Eq 23)
    - ``0 < vn``:              ``h = -2 omega vn - omega^2 xn``                        (Eq 24)

so that ``q1^T (M f) = h`` whenever the modulation is fully active (on a curved surface
``q1^T (M f) = h - xdot^T (d q1/dx) xdot``, so that ``d vn / dt = h`` in the local frame). Tangential rows (i >= 2) either
steer toward the attractor ``x*`` (Eq 6, ``lambda_ij = g_i f_j`` with
``g_i = -2 omega q_i^T xdot - omega^2 q_i^T (x - x*)``) or leave the nominal DS alone (Eq 7, identity
rows). Outside the transition region (``Gamma > rho``) Eq 3 fades ``Lambda`` toward the identity:
``Lambda <- I + s (Lambda - I)`` with ``s = exp((rho - Gamma) / sigma)``.

Where the paper is silent
-------------------------
* ``f = 0`` (``|f| < F_ZERO``): ``f_j`` is undefined and ``M`` unbounded as ``f -> 0``. The returned
  acceleration is the continuous limit of ``M f`` as ``f -> 0`` (the normal and Eq-6 tangential
  components do not depend on ``|f|``), so the command stays finite and continuous; ``M`` is reported
  with ``f_j = 0`` (finite, but then ``acceleration != M @ f``).
* ``xn <= 0`` (penetration of a compliant contact): the formulas are applied unchanged. With
  ``xn < 0`` the ``-omega^2 xn`` term pushes the tool back out toward the plane, i.e. the law keeps
  regulating toward ``xn = 0, vn = 0``.
* ``vn == delta`` and ``vn == 0`` belong to the middle band (Eq 23); both joins are continuous
  (values ``omega v`` and ``-omega^2 xn``, ERRATA item 7). With ``delta == 0`` the band collapses to
  ``vn == 0`` and the law takes the Eq-24 value ``-omega^2 xn`` there (the law is then discontinuous at
  ``vn = 0``: use ``delta < 0`` for the continuity of Theorem 2).

Phases
------
``Phase`` is a small latching machine ``FREE -> TRANSITION -> CONTACT -> DEPARTED | STOPPED``.
Contact latches when ``xn <= contact_tolerance``; from then on ``x*`` switches as in Eq 8 (stop at
``x^s``) or Eq 9 (``x* = 2 x^l - x^c``), and the normal law regulates to ``xn = -contact_depth``
(default 0, the paper's plane; a small depth keeps a compliant contact loaded, since at ``xn = 0`` a
compliant contact carries no force). With ``departure="latch"`` (the default) the tool departs when
its progress along ``x^c -> x^l`` reaches ``x^l`` and from then on ``Lambda = I`` (the nominal DS takes
it away). With ``departure="bump"`` the paper's Eq 10 alone is used: ``Gamma`` gets the bump near
``x^l`` and leaving happens only if that lifts ``Gamma`` above ``rho`` by several ``sigma``
(ERRATA item 6 shows it often does not).
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass, field

import numpy as np

from drake_contact import validation as _v

#: Below this norm of f (m/s^2) the nominal acceleration is treated as zero (see module docstring).
F_ZERO = 1e-12


class Phase(enum.IntEnum):
    FREE = 0
    TRANSITION = 1
    CONTACT = 2
    DEPARTED = 3
    STOPPED = 4


def orthonormal_basis(normal) -> np.ndarray:
    """``Q = [q1 ... qd]`` with ``q1 = normal / |normal|`` (a Householder reflection of ``e1``).

    Deterministic and smooth in ``normal`` except where ``q1`` passes through ``e1``.
    """
    n = _v.vector("surface.normal", normal)
    norm = np.linalg.norm(n)
    if not norm > 0.0:
        _v.fail("surface.normal", normal, "a non-zero vector")
    q1 = n / norm
    d = q1.shape[0]
    w = -q1.copy()
    w[0] += 1.0
    ww = w @ w
    if ww < 1e-24:
        return np.eye(d)
    return np.eye(d) - 2.0 * np.outer(w, w) / ww


@dataclass(frozen=True)
class PlaneSurface:
    """The plane through ``point`` with outward ``normal`` (any dimension d >= 2)."""

    normal: np.ndarray
    point: np.ndarray
    Q: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        Q = orthonormal_basis(self.normal)
        point = _v.vector("surface.point", self.point, Q.shape[0])
        object.__setattr__(self, "Q", Q)
        object.__setattr__(self, "normal", Q[:, 0].copy())
        object.__setattr__(self, "point", point)

    @property
    def dim(self) -> int:
        return self.Q.shape[0]

    @property
    def q1(self) -> np.ndarray:
        return self.Q[:, 0]

    def distance(self, x) -> np.ndarray:
        """Signed distance ``q1^T (x - p)`` of one point (d,) or of N points (N, d)."""
        return (np.asarray(x, dtype=float) - self.point) @ self.q1

    def project(self, x) -> np.ndarray:
        """The foot of the normal through ``x`` on the plane."""
        x = np.asarray(x, dtype=float)
        return x - np.multiply.outer(self.distance(x), self.q1)

    def moved(self, R, t) -> PlaneSurface:
        """This plane moved rigidly by ``x -> R x + t``."""
        return PlaneSurface(np.asarray(R) @ self.normal, np.asarray(R) @ self.point + t)

    def local_frame(self, X) -> tuple[np.ndarray, np.ndarray]:
        """``(xn, Q)`` at N points (N, d): distances (N,) and the basis, (N, d, d) (a view)."""
        X = np.asarray(X, dtype=float)
        return self.distance(X), np.broadcast_to(self.Q, (X.shape[0], *self.Q.shape))

    def normal_rate(self, X, V) -> np.ndarray:
        """``xdot^T (d q1 / dx) xdot``: zero, the normal of a plane does not turn."""
        return np.zeros(np.asarray(X).shape[0])


def orthonormal_bases(normals) -> np.ndarray:
    """``orthonormal_basis`` of N unit normals at once: (N, d) -> (N, d, d)."""
    q1 = np.asarray(normals, dtype=float)
    n, d = q1.shape
    w = -q1.copy()
    w[:, 0] += 1.0
    ww = np.einsum("ni,ni->n", w, w)
    flat = ww < 1e-24
    Q = np.eye(d) - 2.0 * np.einsum("ni,nj->nij", w, w) / np.where(flat, 1.0, ww)[:, None, None]
    Q[flat] = np.eye(d)
    return Q


@dataclass(frozen=True)
class CurvedSurface:
    """A sphere (``axis=None``) or a cylinder (``axis`` its direction) of ``radius`` about ``point``.

    ``Gamma``'s distance is the signed distance to the surface (positive outside, where the tool
    is), ``q1`` its gradient, the outward normal at the nearest point; the basis is rebuilt at every
    state, so the normal-velocity law acts along the local normal. In 2-D both are a circle.
    """

    point: np.ndarray
    radius: float
    axis: np.ndarray | None = None

    def __post_init__(self):
        point = _v.vector("surface.point", self.point)
        object.__setattr__(self, "point", point)
        object.__setattr__(self, "radius", _v.positive("surface.radius", self.radius))
        if self.axis is not None:
            axis = _v.vector("surface.axis", self.axis, point.shape[0])
            norm = np.linalg.norm(axis)
            if not norm > 0.0:
                _v.fail("surface.axis", self.axis, "a non-zero vector")
            object.__setattr__(self, "axis", axis / norm)

    @property
    def dim(self) -> int:
        return self.point.shape[0]

    def _radial(self, X) -> np.ndarray:
        r = np.asarray(X, dtype=float) - self.point
        if self.axis is not None:
            r = r - np.multiply.outer(r @ self.axis, self.axis)
        return r

    def distance(self, x) -> np.ndarray:
        return np.linalg.norm(self._radial(x), axis=-1) - self.radius

    def normal_at(self, x) -> np.ndarray:
        r = self._radial(x)
        norm = np.linalg.norm(r, axis=-1, keepdims=True)
        if np.any(norm == 0.0):
            _v.fail("x", x, "a point off the surface's centre (axis), where the normal is defined")
        return r / norm

    def project(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return x - self.distance(x)[..., None] * self.normal_at(x)

    def moved(self, R, t) -> CurvedSurface:
        """This surface moved rigidly by ``x -> R x + t``."""
        R = np.asarray(R, dtype=float)
        axis = None if self.axis is None else R @ self.axis
        return CurvedSurface(R @ self.point + t, self.radius, axis)

    def local_frame(self, X) -> tuple[np.ndarray, np.ndarray]:
        X = np.asarray(X, dtype=float)
        return self.distance(X), orthonormal_bases(self.normal_at(X))

    def normal_rate(self, X, V) -> np.ndarray:
        """``xdot^T (d q1 / dx) xdot = |v_perp|^2 / r``: how fast the normal turns under the tool.

        ``v_perp`` is the velocity across the normal (and, for a cylinder, across the axis) and
        ``r`` the distance to the centre (axis). ``d vn / dt = q1^T xddot + normal_rate``.
        """
        V = np.asarray(V, dtype=float)
        r = self._radial(X)
        dist = np.linalg.norm(r, axis=-1)
        if self.axis is not None:
            V = V - np.multiply.outer(V @ self.axis, self.axis)
        vn = np.einsum("ni,ni->n", V, r) / dist
        return (np.einsum("ni,ni->n", V, V) - vn * vn) / dist


@dataclass(frozen=True)
class ModulationParams:
    """The law's parameters. See the module docstring for units and meaning."""

    rho: float = 0.1
    sigma: float = 0.01
    omega: float = 10.0
    v: float = 0.01
    delta: float = -0.02
    elastic: bool = False
    #: "attractor": Eq 6 (steer toward x*); "normal_only": Eq 7 (tangential rows are identity).
    tangential: str = "attractor"
    #: "latch": latched departure at x^l; "bump": the paper's Eq 10 alone.
    departure: str = "latch"
    #: Eq 10's Sigma (d x d, SPD) for departure="bump"; None means the identity.
    Sigma: np.ndarray | None = None
    #: Contact latches when xn <= contact_tolerance (m). Compliant contact penetrates, so >= 0.
    contact_tolerance: float = 0.0
    #: m, >= 0: once in contact the normal law regulates to xn = -contact_depth instead of 0, a
    #: penetration that keeps a compliant contact loaded (0 is the paper: xn -> 0, zero force).
    contact_depth: float = 0.0
    #: STOPPED latches when |x - x^s| <= stop_tolerance (m) and |xdot| <= stop_speed (m/s).
    stop_tolerance: float = 2e-3
    stop_speed: float = 5e-3

    def __post_init__(self):
        for name in ("rho", "sigma", "omega", "v"):
            _v.positive(f"modulation.{name}", getattr(self, name))
        _v.nonpositive("modulation.delta", self.delta)
        _v.nonnegative("modulation.contact_tolerance", self.contact_tolerance)
        _v.nonnegative("modulation.contact_depth", self.contact_depth)
        _v.positive("modulation.stop_tolerance", self.stop_tolerance)
        _v.positive("modulation.stop_speed", self.stop_speed)
        if not isinstance(self.elastic, bool | np.bool_):
            _v.fail("modulation.elastic", self.elastic, "true or false")
        _v.choice("modulation.tangential", self.tangential, ("attractor", "normal_only"))
        _v.choice("modulation.departure", self.departure, ("latch", "bump"))
        if self.Sigma is not None:
            dim = np.shape(self.Sigma)[0] if np.ndim(self.Sigma) == 2 else 0
            object.__setattr__(self, "Sigma", _v.spd_matrix("modulation.Sigma", self.Sigma, dim))


@dataclass(frozen=True)
class Task:
    """Where to touch (x^c) and, optionally, where to leave (x^l) or stop (x^s)."""

    contact_point: np.ndarray | None = None
    leave_point: np.ndarray | None = None
    stop_point: np.ndarray | None = None

    def __post_init__(self):
        if self.leave_point is not None and self.stop_point is not None:
            _v.fail("leave_point/stop_point", [self.leave_point, self.stop_point], "at most one")
        if self.contact_point is None and (
            self.leave_point is not None or self.stop_point is not None
        ):
            _v.fail("contact_point", None, "a point when leave_point or stop_point is given")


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


# -- scalar pieces of the law, each an equation of the paper -------------------------------------


def normal_gain_critically_damped(xn, vn, omega):
    """Eq 17 / Eq 24: ``-2 omega vn - omega^2 xn``. Works on floats, arrays and symbolic scalars."""
    return -2.0 * omega * vn - omega * omega * xn


def normal_gain_region1(xn, vn, omega, v, delta):
    """Eq 22 (``vn < delta``): ``-omega (vn - (delta + v))``, a first-order pull toward delta + v."""
    return -omega * (vn - (delta + v))


def normal_gain_band(xn, vn, omega, v, delta):
    """Eq 23 (``delta <= vn <= 0``, ``delta < 0``): ``(omega^2 xn + v omega) vn / delta - omega^2 xn``."""
    return (omega * omega * xn + v * omega) * (vn / delta) - omega * omega * xn


def normal_gain(xn, vn, params: ModulationParams) -> np.ndarray:
    """``h(xn, vn) = q1^T xddot`` of the fully active law: Eq 17 (elastic) or Eqs 22-24 (inelastic)."""
    xn = np.asarray(xn, dtype=float)
    vn = np.asarray(vn, dtype=float)
    w, v, delta = params.omega, params.v, params.delta
    critically_damped = normal_gain_critically_damped(xn, vn, w)
    if params.elastic:
        return critically_damped
    below = normal_gain_region1(xn, vn, w, v, delta)
    if delta < 0.0:
        band = normal_gain_band(xn, vn, w, v, delta)
    else:  # the band collapses to vn == 0 (see the module docstring)
        band = -w * w * xn
    return np.where(vn < delta, below, np.where(vn <= 0.0, band, critically_damped))


def fade_factor(gamma, params: ModulationParams) -> np.ndarray:
    """``s`` of Eq 3: 1 for ``Gamma <= rho``, ``exp((rho - Gamma) / sigma)`` beyond."""
    gamma = np.asarray(gamma, dtype=float)
    return np.exp(np.minimum(0.0, (params.rho - gamma) / params.sigma))


def leave_bump(x, surface: PlaneSurface, task: Task, params: ModulationParams) -> np.ndarray:
    """The term Eq 10 adds to ``q1^T x``.

    ``(rho - (x^l - x^c)^T (x^l - x)) exp(-(x^l - x)^T Sigma^-1 (x^l - x))``, with all points relative
    to an origin on the surface, as in the paper.
    """
    x = np.asarray(x, dtype=float)
    xl, xc = task.leave_point, task.contact_point
    Sigma = np.eye(surface.dim) if params.Sigma is None else params.Sigma
    r = xl - x
    quad = np.einsum("...i,ij,...j->...", r, np.linalg.inv(Sigma), r)
    return (params.rho - r @ (xl - xc)) * np.exp(-quad)


class ContactTransitionLaw:
    """The modulated DS ``xddot = M(x, xdot) f`` for one surface, parameter set and task.

    ``evaluate`` is a pure function of the state, f and the phase; ``next_phase`` is the latching
    phase machine; ``step`` does both, as a controller tick does. All of them accept one state
    (arrays of shape (d,)) or N states (shape (N, d), phases of shape (N,)).
    """

    def __init__(self, surface, params: ModulationParams, task: Task = Task()):
        """``surface`` is a ``PlaneSurface`` or a ``CurvedSurface``."""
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

    @property
    def dim(self) -> int:
        return self.surface.dim

    def moved(self, R, t) -> ContactTransitionLaw:
        """The law of a surface moved rigidly by ``x -> R x + t``, its task points moving with it.

        For a surface carried by a moving body: ``R, t`` is the body's motion since the law's
        surface and points were given (``X_WS(now) X_WS(0)^-1``).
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

    def next_phase(self, phase, x, xdot) -> np.ndarray:
        """The phase after observing ``(x, xdot)``; CONTACT, DEPARTED and STOPPED latch."""
        x = np.asarray(x, dtype=float)
        xdot = np.asarray(xdot, dtype=float)
        phase = np.asarray(phase, dtype=np.int64)
        p = self.params
        xn = self.surface.distance(x)
        approaching = np.where(self.gamma(x) <= p.rho, Phase.TRANSITION, Phase.FREE)
        new = np.where(phase <= Phase.TRANSITION, approaching, phase)
        new = np.where((new <= Phase.TRANSITION) & (xn <= p.contact_tolerance), Phase.CONTACT, new)
        in_contact = new == Phase.CONTACT
        xl, xc, xs = self.task.leave_point, self.task.contact_point, self.task.stop_point
        if xl is not None and p.departure == "latch":
            line = xl - xc
            progress = ((x - xc) @ line) / (line @ line)
            new = np.where(in_contact & (progress >= 1.0), Phase.DEPARTED, new)
        if xs is not None:
            near = np.linalg.norm(x - xs, axis=-1) <= p.stop_tolerance
            slow = np.linalg.norm(xdot, axis=-1) <= p.stop_speed
            new = np.where(in_contact & near & slow, Phase.STOPPED, new)
        return new.astype(np.int64)

    # -- the law ---------------------------------------------------------------------------------

    def evaluate(self, x, xdot, f, phase=Phase.FREE) -> LawEvaluation:
        """``M`` and ``M f`` at one state or N states, for the given phase(s).

        Args:
            x: tool position(s) in the surface's frame of reference, (d,) or (N, d), m.
            xdot: tool velocity(ies), same shape, m/s.
            f: nominal DS acceleration(s) f(x, xdot), same shape, m/s^2.
            phase: a ``Phase`` (or N of them); it selects x* and DEPARTED switches the law off.
        """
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
        vn = np.einsum("ni,ni->n", V, Q[:, :, 0])
        gamma = self.gamma(X)
        x_star = self._x_star[phases]
        in_contact = (phases == Phase.CONTACT) | (phases == Phase.STOPPED)
        h = normal_gain(xn + np.where(in_contact, p.contact_depth, 0.0), vn, p)
        # On a curved surface the normal turns under a moving tool: d vn/dt = q1^T xddot + rate.
        # Commanding q1^T xddot = h - rate makes the distance itself obey Eqs 17 / 22-24.
        h = h - self.surface.normal_rate(X, V)

        # f_j = f^T q_j / f^T f (Eq 4); zero where f vanishes, handled below.
        c = np.einsum("ni,nij->nj", F, Q)
        ff = np.einsum("ni,ni->n", F, F)
        f_zero = ff < F_ZERO * F_ZERO
        fj = c / np.where(f_zero, 1.0, ff)[:, None]
        fj[f_zero] = 0.0

        Lam = np.zeros((X.shape[0], d, d))
        Lam[:, 0, :] = h[:, None] * fj
        if p.tangential == "attractor":
            Qt = Q[:, :, 1:]
            g = -2.0 * p.omega * np.einsum("ni,nij->nj", V, Qt) - p.omega**2 * np.einsum(
                "ni,nij->nj", X - x_star, Qt
            )
            Lam[:, 1:, :] = g[:, :, None] * fj[:, None, :]
        else:
            g = None
            Lam[:, 1:, 1:] = np.eye(d - 1)

        s = fade_factor(gamma, p)
        s = np.where(phases == Phase.DEPARTED, 0.0, s)
        eye = np.eye(d)
        Lam = eye + s[:, None, None] * (Lam - eye)
        M = Q @ Lam @ np.swapaxes(Q, 1, 2)
        a = np.einsum("nij,nj->ni", M, F)
        if np.any(f_zero):
            # The limit of M f as f -> 0: the rank-one rows give h and g regardless of |f|.
            u = np.zeros((X.shape[0], d))
            u[:, 0] = h
            if g is not None:
                u[:, 1:] = g
            a_lim = s[:, None] * np.einsum("nij,nj->ni", Q, u)
            a = np.where(f_zero[:, None], a_lim, a)

        out = LawEvaluation(a, M, Lam, gamma, xn, vn, s, x_star)
        if single:
            out = LawEvaluation(*(np.asarray(getattr(out, k))[0] for k in out.__dataclass_fields__))
        return out

    def step(self, phase, x, xdot, f) -> tuple[np.ndarray, LawEvaluation]:
        """One controller tick: update the phase from the state, then evaluate the law in it."""
        new = self.next_phase(phase, x, xdot)
        return new, self.evaluate(x, xdot, f, new)


# -- the baseline people try first ---------------------------------------------------------------


def speed_cap_acceleration(f, xdot, fade, v_cap: float, rate: float) -> np.ndarray:
    """The ``slowdown`` baseline: the nominal f, plus a brake on the speed above ``v_cap`` (m/s).

    ``a = f - fade * rate * max(0, |xdot| - v_cap) * xdot / |xdot|``: a uniform speed cap that
    fades in with Eq 3's factor near the surface, with no modulation of direction (it slows the
    tangential motion as much as the normal one). ``rate`` (1/s) is the braking gain.
    """
    f = np.asarray(f, float)
    xdot = np.asarray(xdot, float)
    speed = np.linalg.norm(xdot, axis=-1, keepdims=True)
    excess = np.maximum(0.0, speed - v_cap)
    direction = np.divide(xdot, speed, out=np.zeros_like(xdot), where=speed > 0.0)
    return f - np.asarray(fade, float)[..., None] * rate * excess * direction


# -- parameter helpers ---------------------------------------------------------------------------


def proposition1(vn_max: float, an_max: float) -> tuple[float, float]:
    """``(rho, omega)`` from the normal velocity and acceleration limits (ERRATA item 1).

    ``rho = 3 vn_max^2 / |an_max|`` (m) and ``omega = |an_max| / (3 |vn_max|)`` (1/s).
    """
    vmax = abs(_v.finite_scalar("vn_max", vn_max))
    amax = abs(_v.finite_scalar("an_max", an_max))
    if vmax == 0.0:
        _v.fail("vn_max", vn_max, "a non-zero velocity bound (m/s)")
    if amax == 0.0:
        _v.fail("an_max", an_max, "a non-zero acceleration bound (m/s^2)")
    return 3.0 * vmax * vmax / amax, amax / (3.0 * vmax)


def proposition4(xn0: float, vn0: float, delta: float, eta_bar: float) -> tuple[float, float]:
    """``(v, omega)`` of Eq 16, so vn reaches delta by ``xn = eta_bar`` (ERRATA items 2 and 3).

    Requires ``vn0 < delta < 0`` (entering fast, region 1) and ``0 <= eta_bar < xn0``.
    """
    delta = _v.nonpositive("delta", delta)
    if not delta < 0.0:
        _v.fail("delta", delta, "< 0 for Proposition 4")
    vn0 = _v.finite_scalar("vn0", vn0)
    if not vn0 < delta:
        _v.fail("vn0", vn0, f"< delta = {delta} (region 1 of Theorem 2)")
    eta_bar = _v.nonnegative("eta_bar", eta_bar)
    xn0 = _v.finite_scalar("xn0", xn0)
    if not xn0 > eta_bar:
        _v.fail("xn0", xn0, f"> eta_bar = {eta_bar}")
    return -delta, (delta - vn0) / (xn0 - eta_bar)


def theorem1_omega_ok(xn0: float, vn0: float, omega: float) -> bool:
    """Condition (5): ``|vn0| / xn0 <= omega`` (no overshoot of the critically damped approach)."""
    return abs(vn0) / xn0 <= omega
