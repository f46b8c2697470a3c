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

from drake_contact.law.equations import (
    fade_factor,
    leave_bump,
    normal_gain,
    normal_gain_band,
    normal_gain_critically_damped,
    normal_gain_force,
    normal_gain_one,
    normal_gain_region1,
    slide_attractor,
)
from drake_contact.law.law import F_ZERO, ContactTransitionLaw, LawEvaluation, Tick
from drake_contact.law.nominal import LinearSecondOrderDS, NominalDS
from drake_contact.law.params import ModulationParams, Phase, Task
from drake_contact.law.surfaces import (
    CurvedSurface,
    PlaneSurface,
    orthonormal_bases,
    orthonormal_basis,
)
from drake_contact.law.theory import (
    Objective1Check,
    PressCurve,
    entry_omega,
    eq26_height,
    force_row_gains,
    ideal_touch,
    objective1_condition,
    proposition1,
    proposition4,
    theorem1_omega_ok,
    time_to_delta,
    touch_time_bound,
    unload_time,
)

__all__ = [
    "F_ZERO",
    "ContactTransitionLaw",
    "CurvedSurface",
    "LawEvaluation",
    "LinearSecondOrderDS",
    "ModulationParams",
    "NominalDS",
    "Objective1Check",
    "Phase",
    "PressCurve",
    "PlaneSurface",
    "Task",
    "Tick",
    "entry_omega",
    "eq26_height",
    "force_row_gains",
    "fade_factor",
    "ideal_touch",
    "leave_bump",
    "normal_gain",
    "normal_gain_band",
    "normal_gain_critically_damped",
    "normal_gain_force",
    "normal_gain_one",
    "normal_gain_region1",
    "objective1_condition",
    "orthonormal_bases",
    "orthonormal_basis",
    "proposition1",
    "proposition4",
    "slide_attractor",
    "theorem1_omega_ok",
    "time_to_delta",
    "touch_time_bound",
    "unload_time",
]
