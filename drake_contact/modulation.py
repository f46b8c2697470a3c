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

Beyond the paper (both zero by default, which is the paper's law exactly)
-------------------------------------------------------------------------
* ``approach_depth = D`` (m): in FREE and TRANSITION the inelastic normal law acts on the height
  ``xn' = xn + D`` above a plane ``D`` below the surface, in the band (Eq 23) and in Eq 24 alike, so
  the law stays continuous at ``vn = 0``. Objective 1 still holds: at ``vn = delta`` Eq 23 gives
  ``(omega^2 xn' + v omega) - omega^2 xn' = omega v > 0``, and at ``vn = 0`` it gives
  ``-omega^2 xn' < 0`` for ``xn > -D`` (above that plane, which includes the whole approach), so vn
  stays in ``[delta, 0]``. Why it touches near delta: Eq 23 is
  ``xn'' = ((omega^2 xn' + v omega) / delta) (vn - vn*)`` with ``vn* = delta xn' / (xn' + v / omega)``,
  so vn relaxes toward vn* at a rate ``>= omega v / |delta|``; vn* rises toward 0 as the tool descends,
  so a tool below vn* stays below it and ``|vn| >= |delta| D / (D + v / omega)`` all the way down to
  the touch (``xn' = D``): the tool touches at a speed in ``[|delta| D / (D + v/omega), |delta|]``
  within ``xn0 (D + v/omega) / (|delta| D)`` s. With ``D = 0`` vn* -> 0 at the touch (ERRATA item 11:
  0.16 |delta| at ``v = -delta``). ``ideal_touch`` integrates these dynamics to choose D.
* ``contact_force = F_d`` (N) with ``force_gain = g`` (m/s^2 per N) and ``force_damping = c`` (1/s):
  in CONTACT and STOPPED the normal row tracks the measured normal force ``F_m`` (``f_measured``,
  positive pushing the tool out), an admittance ``h = g (F_m - F_d) - c vn`` (the tangential rows
  are unchanged). On a spring contact ``F_m = -k xn`` this is ``xn'' + c xn' + g k xn = -g F_d``: its
  steady state is ``xn = -F_d / k``, i.e. ``F_m = F_d`` whatever k, g and c, and its roots
  ``(-c +- sqrt(c^2 - 4 g k)) / 2`` have negative real parts for every ``g, k, c > 0`` (critically
  damped at ``g k = c^2 / 4``). The damping is its own, not the approach's ``2 omega``: with the
  iiwa's omega = 1.97 1/s the force would settle in seconds. With ``F_d > 0`` ``f_measured`` is
  required in contact.
  That is an ideal acceleration source. A servoed arm closed on its measured state every tick
  yields to the contact force instead: roughly ``m xn'' = m* h + F_m`` (m the arm's mass at the
  tool, m* the mass its command drives), i.e. ``m xn'' + m* c xn' + (1 + m* g) k xn = -m* g F_d``:
  a steady force ``F_d m* g / (1 + m* g)`` (a droop that a larger g shrinks) and a contact mode
  ``sqrt((1 + m* g) k / m)`` of damping ratio ``m* c / (2 sqrt((1 + m* g) k m))`` (README, "A
  contact that is held": the values measured on the stations, and the scenarios' g and c).

Phases
------
``Phase`` is a small latching machine ``FREE -> TRANSITION -> CONTACT -> DEPARTED | STOPPED``.
Contact latches when ``xn <= contact_tolerance`` (``contact_detection = "position"``, the paper), or,
beyond the paper, when the measured normal force reaches ``contact_detection_force``
(``"force"``), or at the first of the two (``"either"``). The force latch finds the TRUE surface
when the believed one is wrong (Table II's eta, a plane through markers on a bumpy panel): there
the position latch never fires above the believed plane (the tool presses and never slides) or
fires in the air below it. It is meant with ``contact_force > 0``: the force row then holds
the preload on the surface it found (a position law would press toward the believed plane). From
then on ``x*`` switches as in Eq 8 (stop at
``x^s``) or Eq 9 (``x* = 2 x^l - x^c``), and the normal law regulates to ``xn = -contact_depth``
(default 0, the paper's plane; a small depth keeps a compliant contact loaded, since at ``xn = 0`` a
compliant contact carries no force), or, with ``contact_force > 0``, tracks a normal force. With ``departure="latch"`` (the default) the tool departs when
its progress along ``x^c -> x^l`` reaches ``x^l`` and from then on ``Lambda = I`` (the nominal DS takes
it away); ``departure_lead`` (s, beyond the paper) tests ``x + departure_lead xdot`` instead, for a
preloaded tool that takes that long to lift off after the switch. With ``departure="bump"`` the paper's Eq 10 alone is used: ``Gamma`` gets the bump near
``x^l`` and leaving happens only if that lifts ``Gamma`` above ``rho`` by several ``sigma``
(ERRATA item 6 shows it often does not).
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass, field
from operator import mul, sub
from typing import NamedTuple

import numpy as np

from drake_contact import validation as _v
from drake_contact.integration import rk4_step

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
        object.__setattr__(self, "_q1_floats", tuple(Q[:, 0].tolist()))
        object.__setattr__(self, "_p_floats", tuple(point.tolist()))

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

    def frame_one(self, x, xdot) -> tuple[float, tuple, float, float]:
        """``(xn, q1, vn, normal_rate)`` at one state, in plain floats (x, xdot: d floats each)."""
        q = self._q1_floats
        xn = sum(map(mul, map(sub, x, self._p_floats), q))
        return xn, q, sum(map(mul, xdot, q)), 0.0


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
        object.__setattr__(self, "_p_floats", tuple(self.point.tolist()))
        axis = None if self.axis is None else tuple(self.axis.tolist())
        object.__setattr__(self, "_axis_floats", axis)

    @property
    def dim(self) -> int:
        return self.point.shape[0]

    def frame_one(self, x, xdot) -> tuple[float, list, float, float]:
        """``(xn, q1, vn, normal_rate)`` at one state, in plain floats (as ``local_frame`` and
        ``normal_rate`` do for N states)."""
        r = list(map(sub, x, self._p_floats))
        v = xdot
        axis = self._axis_floats
        if axis is not None:
            ra = sum(map(mul, r, axis))
            r = [ri - ra * ai for ri, ai in zip(r, axis, strict=True)]
            va = sum(map(mul, v, axis))
            v = [vi - va * ai for vi, ai in zip(v, axis, strict=True)]
        dist = math.sqrt(sum(map(mul, r, r)))
        if dist == 0.0:
            _v.fail(
                "x", list(x), "a point off the surface's centre (axis), where the normal is defined"
            )
        q = [ri / dist for ri in r]
        vn = sum(map(mul, xdot, q))
        v_across = sum(map(mul, v, q))
        rate = (sum(map(mul, v, v)) - v_across * v_across) / dist
        return dist - self.radius, q, vn, rate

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
    #: m, >= 0 (beyond the paper): before contact the inelastic normal law acts on the height
    #: xn + approach_depth above a plane this far below the surface, so the tool touches at a
    #: normal speed near delta in bounded time (0 is the paper's Theorem 2; see the module docstring).
    approach_depth: float = 0.0
    #: N, >= 0 (beyond the paper): in CONTACT and STOPPED the normal row tracks this normal force
    #: from the measured one, ``f_measured`` (0 is the paper's position law; see the module docstring).
    contact_force: float = 0.0
    #: m/s^2 per N, > 0, and 1/s, > 0: the force row's gain g and damping c. On a contact of
    #: stiffness k the force loop is s^2 + c s + g k, critically damped at g k = c^2 / 4. The
    #: defaults make it critical with roots at -15 1/s (20 % of a force step left after 0.2 s) for
    #: k = 2.5e4 N/m: the stations' compliant tip (a sphere, E = 1e7 Pa) carries F = pi E d^2 at a
    #: penetration d, so k = 2 sqrt(pi E F) = 2.5e4 N/m at 5 N. Softer (lighter) contacts are
    #: overdamped, stiffer ones underdamped; all are stable.
    force_gain: float = 9e-3
    force_damping: float = 30.0
    #: s, >= 0 (beyond the paper): the latched departure switches when the tool's position
    #: ``departure_lead`` s ahead (``x + lead xdot``) reaches x^l, so that a preloaded tool, which
    #: takes that long to unload and lift off after the switch, lifts off physically at x^l.
    departure_lead: float = 0.0
    #: How CONTACT latches: "position" (the paper) when xn <= contact_tolerance on the law's
    #: surface; "force" (beyond the paper) when the measured normal force ``f_measured`` reaches
    #: ``contact_detection_force``, i.e. on the TRUE surface wherever the believed one lies;
    #: "either": whichever comes first. "force" and "either" require ``f_measured`` every tick.
    contact_detection: str = "position"
    #: N, > 0: the force level of the "force" latch. 0.1 N: a noiseless reading is exactly 0 off
    #: contact (no round-off to exceed), so any level > 0 latches only on a real touch; 0.1 N is
    #: ~56 um into a smooth sphere of the stations' tip (F = pi E d^2, E = 1e7 Pa; its coarse tet
    #: mesh is softer: the latch comes 22-30 ms after the touch at ~|delta|), is below every preload
    #: (F_d = 0.5 N) and is 5 sigma of a sensor noise sigma = 0.02 N (a false latch in ~3.5e6 ticks).
    contact_detection_force: float = 0.1

    def __post_init__(self):
        for name in ("rho", "sigma", "omega", "v"):
            _v.positive(f"modulation.{name}", getattr(self, name))
        _v.nonpositive("modulation.delta", self.delta)
        _v.nonnegative("modulation.contact_tolerance", self.contact_tolerance)
        _v.nonnegative("modulation.contact_depth", self.contact_depth)
        _v.positive("modulation.stop_tolerance", self.stop_tolerance)
        _v.positive("modulation.stop_speed", self.stop_speed)
        _v.nonnegative("modulation.approach_depth", self.approach_depth)
        _v.nonnegative("modulation.contact_force", self.contact_force)
        _v.positive("modulation.force_gain", self.force_gain)
        _v.positive("modulation.force_damping", self.force_damping)
        _v.nonnegative("modulation.departure_lead", self.departure_lead)
        _v.choice(
            "modulation.contact_detection", self.contact_detection, ("position", "force", "either")
        )
        _v.positive("modulation.contact_detection_force", self.contact_detection_force)
        if not isinstance(self.elastic, bool | np.bool_):
            _v.fail("modulation.elastic", self.elastic, "true or false")
        _v.choice("modulation.tangential", self.tangential, ("attractor", "normal_only"))
        _v.choice("modulation.departure", self.departure, ("latch", "bump"))
        if self.elastic and self.approach_depth > 0.0:
            _v.fail(
                "modulation.approach_depth",
                self.approach_depth,
                "0 when modulation.elastic is true (it shifts the inelastic band, Eqs 23-24)",
            )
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
    """``h(xn, vn) = q1^T xddot`` of the fully active law: Eq 17 (elastic) or Eqs 22-24 (inelastic).

    For arrays; ``normal_gain_one`` is the same choice of equation for one state in plain floats.
    """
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


def normal_gain_one(xn: float, vn: float, params: ModulationParams) -> float:
    """``normal_gain`` at one state (floats): the same equations, chosen by ``if``."""
    w, delta = params.omega, params.delta
    if params.elastic or vn > 0.0:
        return normal_gain_critically_damped(xn, vn, w)
    if vn < delta:
        return normal_gain_region1(xn, vn, w, params.v, delta)
    if delta < 0.0:
        return normal_gain_band(xn, vn, w, params.v, delta)
    return -w * w * xn


def normal_gain_force(vn, f_measured, params: ModulationParams):
    """The force row (beyond the paper): ``force_gain (F_m - F_d) - force_damping vn``.

    Floats or arrays. ``F_m`` is the measured normal contact force (N, positive pushing the tool
    out) and ``F_d = contact_force``; see the module docstring for its steady state and stability.
    """
    return params.force_gain * (f_measured - params.contact_force) - params.force_damping * vn


def ideal_touch(
    xn0: float, vn0: float, params: ModulationParams, dt: float = 1e-3, t_max: float = 60.0
) -> tuple[float, float]:
    """``(t_touch, vn_touch)``: when and how fast the ideal pre-contact normal dynamics touch.

    RK4 of ``xn'' = h(xn + approach_depth, vn)`` (the law fully active, Gamma <= rho, on a plane
    and tracked exactly) from ``(xn0, vn0)`` until ``xn = 0``, interpolated within the step.
    Returns ``(inf, nan)`` when it does not touch within ``t_max`` s (e.g. ``v / |delta| >= 2`` at
    ``approach_depth = 0``, ERRATA item 11). For choosing ``approach_depth`` over a spread of entries.
    """
    xn = _v.positive("xn0", xn0)
    vn = _v.finite_scalar("vn0", vn0)
    dt = _v.positive("dt", dt)
    t_max = _v.positive("t_max", t_max)
    shift = params.approach_depth

    def acc(x, v):
        return normal_gain_one(x + shift, v, params)

    t = 0.0
    while t < t_max:
        xn1, vn1 = rk4_step(acc, xn, vn, dt)
        if xn1 <= 0.0:
            frac = xn / (xn - xn1)
            return t + frac * dt, vn + frac * (vn1 - vn)
        xn, vn, t = xn1, vn1, t + dt
    return math.inf, math.nan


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


class Tick(NamedTuple):
    """What a controller needs once per tick (``ContactTransitionLaw.tick``)."""

    phase: int  # the new Phase, as an int
    acceleration: np.ndarray  # (d,) the commanded acceleration M f, m/s^2
    gamma: float  # Gamma(x), m
    fade: float  # s of Eq 3 (0 once DEPARTED)
    xn: float  # distance to the surface, m
    vn: float  # normal velocity, m/s


_F64 = np.dtype(np.float64)


def _floats(name: str, value, d: int) -> list:
    if type(value) is np.ndarray and value.shape == (d,) and value.dtype == _F64:
        return value.tolist()  # the usual case, checked fast
    if isinstance(value, np.ndarray):
        out = value.astype(float).tolist()
    else:
        try:
            out = [float(a) for a in value]
        except (TypeError, ValueError):
            _v.fail(name, value, f"a vector of {d} numbers")
    if len(out) != d or (out and isinstance(out[0], list)):
        _v.fail(name, value, f"a vector of {d} numbers")
    return out


class ContactTransitionLaw:
    """The modulated DS ``xddot = M(x, xdot) f`` for one surface, parameter set and task.

    ``evaluate`` is a pure function of the state, f and the phase; ``next_phase`` is the latching
    phase machine; ``step`` does both, as a controller tick does. All of them accept one state
    (arrays of shape (d,)) or N states (shape (N, d), phases of shape (N,)). ``tick`` is the fast
    single-state form of ``step`` (plain floats, no ``M``): the same equations, the same result.

    The acceleration is written without a basis: with ``P = I - q1 q1^T``,
    ``M f = f + s (h q1 + P w - f)``, ``w = -2 omega xdot - omega^2 (x - x*)`` (Eq 6) or ``w = f``
    (Eq 7), since ``Lambda``'s rank-one rows give ``h`` and ``g_i = q_i^T w`` whatever ``|f|``.
    ``M = Q Lambda Q^T`` itself is built from the basis and returned by ``evaluate`` only.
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
        and STOPPED latch."""
        x = np.asarray(x, dtype=float)
        xdot = np.asarray(xdot, dtype=float)
        phase = np.asarray(phase, dtype=np.int64)
        p = self.params
        xn = self.surface.distance(x)
        approaching = np.where(self.gamma(x) <= p.rho, Phase.TRANSITION, Phase.FREE)
        new = np.where(phase <= Phase.TRANSITION, approaching, phase)
        touched = np.zeros(np.shape(xn), dtype=bool)
        if p.contact_detection != "force":
            touched |= xn <= p.contact_tolerance
        if p.contact_detection != "position" and np.any(new <= Phase.TRANSITION):
            fm = self._measured(f_measured, "contact_detection", p.contact_detection)
            touched |= np.broadcast_to(fm, np.shape(xn)) >= p.contact_detection_force
        new = np.where((new <= Phase.TRANSITION) & touched, Phase.CONTACT, new)
        in_contact = new == Phase.CONTACT
        xl, xc, xs = self.task.leave_point, self.task.contact_point, self.task.stop_point
        if xl is not None and p.departure == "latch":
            line = xl - xc
            ahead = x + p.departure_lead * xdot  # where the tool will be when it has lifted off
            progress = ((ahead - xc) @ line) / (line @ line)
            new = np.where(in_contact & (progress >= 1.0), Phase.DEPARTED, new)
        if xs is not None:
            near = np.linalg.norm(x - xs, axis=-1) <= p.stop_tolerance
            slow = np.linalg.norm(xdot, axis=-1) <= p.stop_speed
            new = np.where(in_contact & near & slow, Phase.STOPPED, new)
        return new.astype(np.int64)

    def _next_phase_one(self, phase: int, x, xdot, xn: float, gamma: float, f_measured) -> int:
        """``next_phase`` of one state (floats), the same rules."""
        p = self.params
        new = phase
        if phase <= 1:  # FREE, TRANSITION
            new = 1 if gamma <= p.rho else 0
            if self._detect_position and xn <= p.contact_tolerance:
                new = 2
            if self._detect_force:
                fm = float(self._measured(f_measured, "contact_detection", p.contact_detection))
                if fm >= p.contact_detection_force:
                    new = 2
        if new == 2:  # CONTACT
            if self._latch:
                lead = p.departure_lead
                ahead = [a + lead * da for a, da in zip(x, xdot, strict=True)] if lead else x
                along = sum(map(mul, map(sub, ahead, self._xc), self._line))
                if along / self._line2 >= 1.0:
                    return 3  # DEPARTED
            if self._xs is not None:
                r = list(map(sub, x, self._xs))
                near = math.sqrt(sum(map(mul, r, r)))
                speed = math.sqrt(sum(map(mul, xdot, xdot)))
                if near <= p.stop_tolerance and speed <= p.stop_speed:
                    return 4  # STOPPED
        return new

    # -- the law ---------------------------------------------------------------------------------

    def _normal_row(self, xn, vn, phases, f_measured) -> np.ndarray:
        """The normal gain h of N states: the approach (with approach_depth), the contact's
        position law (with contact_depth) or, with contact_force > 0, its force row."""
        p = self.params
        in_contact = (phases == Phase.CONTACT) | (phases == Phase.STOPPED)
        h = normal_gain(xn + np.where(in_contact, p.contact_depth, p.approach_depth), vn, p)
        if p.contact_force > 0.0 and np.any(in_contact):
            fm = self._measured(f_measured, "contact_force", p.contact_force)
            fm = np.broadcast_to(np.asarray(fm, dtype=float), np.shape(xn))
            h = np.where(in_contact, normal_gain_force(vn, fm, p), h)
        return h

    def _normal_row_one(self, xn: float, vn: float, phase: int, f_measured) -> float:
        """``_normal_row`` of one state (floats)."""
        p = self.params
        if phase == 2 or phase == 4:  # CONTACT, STOPPED
            if p.contact_force > 0.0:
                fm = float(self._measured(f_measured, "contact_force", p.contact_force))
                return normal_gain_force(vn, fm, p)
            return normal_gain_one(xn + p.contact_depth, vn, p)
        return normal_gain_one(xn + p.approach_depth, vn, p)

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

    def evaluate(self, x, xdot, f, phase=Phase.FREE, *, f_measured=None) -> LawEvaluation:
        """``M`` and ``M f`` at one state or N states, for the given phase(s).

        Args:
            x: tool position(s) in the surface's frame of reference, (d,) or (N, d), m.
            xdot: tool velocity(ies), same shape, m/s.
            f: nominal DS acceleration(s) f(x, xdot), same shape, m/s^2.
            phase: a ``Phase`` (or N of them); it selects x* and DEPARTED switches the law off.
            f_measured: the measured normal contact force (N, positive pushing the tool out), a
                scalar or (N,); required in CONTACT and STOPPED when ``contact_force > 0``.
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
        q1 = Q[:, :, 0]
        vn = np.einsum("ni,ni->n", V, q1)
        gamma = self.gamma(X)
        x_star = self._x_star[phases]
        # On a curved surface the normal turns under a moving tool: d vn/dt = q1^T xddot + rate.
        # Commanding q1^T xddot = h - rate makes the distance itself obey Eqs 17 / 22-24.
        h = self._normal_row(xn, vn, phases, f_measured) - self.surface.normal_rate(X, V)
        s = fade_factor(gamma, p)
        s = np.where(phases == Phase.DEPARTED, 0.0, s)
        if p.tangential == "attractor":
            W = -2.0 * p.omega * V - p.omega**2 * (X - x_star)  # Eq 6: g_i = q_i^T W
        else:
            W = F  # Eq 7: the nominal DS's own tangential components
        Wn = np.einsum("ni,ni->n", W, q1)
        a = F + s[:, None] * (h[:, None] * q1 + W - Wn[:, None] * q1 - F)

        # M = Q Lambda Q^T, with f_j = f^T q_j / f^T f (Eq 4) and f_j = 0 where f vanishes.
        c = np.einsum("ni,nij->nj", F, Q)
        ff = np.einsum("ni,ni->n", F, F)
        f_zero = ff < F_ZERO * F_ZERO
        fj = c / np.where(f_zero, 1.0, ff)[:, None]
        fj[f_zero] = 0.0
        Lam = np.zeros((X.shape[0], d, d))
        Lam[:, 0, :] = h[:, None] * fj
        if p.tangential == "attractor":
            g = np.einsum("ni,nij->nj", W, Q[:, :, 1:])
            Lam[:, 1:, :] = g[:, :, None] * fj[:, None, :]
        else:
            Lam[:, 1:, 1:] = np.eye(d - 1)
        eye = np.eye(d)
        Lam = eye + s[:, None, None] * (Lam - eye)
        M = Q @ Lam @ np.swapaxes(Q, 1, 2)

        out = LawEvaluation(a, M, Lam, gamma, xn, vn, s, x_star)
        if single:
            out = LawEvaluation(*(np.asarray(getattr(out, k))[0] for k in out.__dataclass_fields__))
        return out

    def step(self, phase, x, xdot, f, *, f_measured=None) -> tuple[np.ndarray, LawEvaluation]:
        """One controller tick: update the phase from the state, then evaluate the law in it."""
        new = self.next_phase(phase, x, xdot, f_measured)
        return new, self.evaluate(x, xdot, f, new, f_measured=f_measured)

    def tick(self, phase, x, xdot, f, f_measured=None, R=None, t=None) -> Tick:
        """``step`` for one state, fast (plain floats): the new phase, then the law in it.

        ``x, xdot, f`` (d,) as in ``evaluate``. For a surface moved rigidly by ``x -> R x + t``
        since the law was built (as ``moved(R, t)``), pass ``R`` (d, d) and ``t`` (d,): the
        state is taken into the law's frame, and the acceleration back, which gives ``moved(R,
        t).step(...)`` without building a new law (the law is equivariant under rigid motions).
        """
        d = self.dim
        x = _floats("x", x, d)
        xdot = _floats("xdot", xdot, d)
        f = _floats("f", f, d)
        rotated = False
        if R is not None:
            R = np.asarray(R, dtype=float)
            if R.shape != (d, d):
                _v.fail("R", R, f"a {d}x{d} rotation matrix")
            x = list(map(sub, x, _floats("t", t, d)))
            rotated = R.tolist() != self._eye
            if rotated:
                # x_law = R^T (x - t), and R^T of the velocity and of f (row vectors times R).
                x, xdot, f = np.array([x, xdot, f]).dot(R).tolist()  # .dot: less overhead than @
        xn, q, vn, rate = self.surface.frame_one(x, xdot)
        gamma = self._gamma_one(x, xn)
        new = self._next_phase_one(int(phase), x, xdot, xn, gamma, f_measured)
        if new == 3:  # DEPARTED: Lambda = I
            a, s = f, 0.0
        else:
            p = self.params
            s = math.exp(min(0.0, (p.rho - gamma) / p.sigma))
            h = self._normal_row_one(xn, vn, new, f_measured) - rate
            if p.tangential == "attractor":
                w2, ww = 2.0 * p.omega, p.omega * p.omega
                xs = self._x_star_floats[new]
                w = [-w2 * vi - ww * (xi - si) for vi, xi, si in zip(xdot, x, xs, strict=True)]
            else:
                w = f
            wn = sum(map(mul, w, q))
            a = [fi + s * ((h - wn) * qi + wi - fi) for fi, qi, wi in zip(f, q, w, strict=True)]
        acc = np.array(a)
        return Tick(new, R.dot(acc) if rotated else acc, gamma, s, xn, vn)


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


def eq26_height(xn0: float, vn0: float, omega: float, v: float, delta: float) -> float:
    """Eq 26 (its first line, ERRATA item 9): the height at which Eq 22 brings vn up to delta.

    From ``(xn0, vn0)`` with ``vn0 < delta < 0``, Eq 22 gives (Eq 25b)
    ``vn(t) = (vn0 - v - delta) e^(-omega t) + delta + v``, which reaches delta at
    ``t* = ln((v + delta - vn0) / v) / omega``, and there
    ``xn(t*) = xn0 + (delta + v) t* + (vn0 - delta) / omega``. Eq 22 does not depend on xn, so
    ``approach_depth`` leaves this height unchanged.
    """
    vn0 = _v.finite_scalar("vn0", vn0)
    if not vn0 < delta < 0.0:
        _v.fail("vn0", vn0, f"< delta = {delta} < 0 (region 1 of Theorem 2, Eq 22)")
    t_star = math.log((v + delta - vn0) / v) / omega
    return float(xn0 + (delta + v) * t_star + (vn0 - delta) / omega)


class Objective1Check(NamedTuple):
    """``objective1_condition`` of an entry state: whether it keeps Objective 1 and by how much."""

    holds: bool
    #: m: Eq 26's height minus the true surface's (``eta``) for an entry in region 1; None for an
    #: entry already at or above delta, which needs no condition.
    margin: float | None
    #: 1: vn0 < delta (Eq 22 first); 2: delta <= vn0 <= 0 (the band); 3: vn0 > 0 (Eq 24 first).
    region: int


def objective1_condition(
    xn0: float, vn0: float, params: ModulationParams, eta: float = 0.0
) -> Objective1Check:
    """Does the entry state ``(xn0, vn0)`` (at Gamma = rho, heights above the believed plane) keep
    Objective 1, ``delta <= vn <= 0`` at the touch of the true surface ``xn = eta``?

    Exact for the inelastic law tracked ideally (Appendix D with the actual entry instead of the
    sufficient Eq 15): an entry in region 1 keeps it iff Eq 26's height is above the surface
    (``eq26_height > eta``, Eq 29 with the true eta); in the band (region 2) vn stays in
    ``[delta, 0]`` above the plane ``approach_depth`` below the believed one (module docstring),
    which holds all the way to the touch of any surface above that plane; an entry moving away
    (region 3) turns at vn = 0 into the band above the surface (Eq 24 is continuous with Eq 23
    there), so it too needs nothing. A surface at or below ``-approach_depth`` is never touched
    (vn* -> 0 at that plane): Objective 1 holds vacuously, ``holds`` is True. The elastic law
    (Eq 4) needs condition (5), ``|vn0| / xn0 <= omega`` (Theorem 1, a known surface: eta is not
    used), reported with a None margin.
    """
    xn0 = _v.finite_scalar("xn0", xn0)
    vn0 = _v.finite_scalar("vn0", vn0)
    eta = _v.finite_scalar("eta", eta)
    p = params
    if p.elastic:
        region = 1 if vn0 < p.delta else (2 if vn0 <= 0.0 else 3)
        return Objective1Check(theorem1_omega_ok(xn0, vn0, p.omega), None, region)
    if vn0 > 0.0:
        return Objective1Check(True, None, 3)
    if vn0 >= p.delta:
        return Objective1Check(True, None, 2)
    margin = eq26_height(xn0, vn0, p.omega, p.v, p.delta) - eta
    return Objective1Check(bool(margin > 0.0), margin, 1)
