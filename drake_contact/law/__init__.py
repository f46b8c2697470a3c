"""The contact-transition modulation law, in plain numpy (no Drake).

The law of Mirrazavi Salehian & Billard, "A Dynamical System Based Approach for Controlling Robotic
Manipulators During Non-contact/Contact Transitions" (RA-L 2018), as corrected by
``shared/paper/ERRATA.md``: ``xddot = M(x, xdot) f(x, xdot)``, the nominal DS ``f`` reshaped near
a surface so that the tool touches it once, at the point asked, slides, and leaves or stops where
asked. It is the single source of truth: Drake systems wrap it and never re-derive it.

SI units throughout (m, m/s, m/s^2, s, N). ``q1`` is the surface's unit normal, pointing into free
space; ``xn`` the signed distance to the surface (negative in a compliant penetration), ``vn`` the
normal velocity (negative when approaching).

The equations, the choices where the paper is silent and the extensions beyond it (each off by
default, which is the paper's law exactly) are derived on the documentation's theory pages:
``docs/theory/law.md`` (Eqs 1-10, the phases), ``inelastic.md`` (Theorem 2, Proposition 4),
``silent.md``, ``errata.md``, and ``extensions.md`` with ``approach.md`` (approach depth, Eq 16
at every entry, the least time to contact), ``force-row.md`` (the force row, its sizing on the
tool, the feed-forward, the slide cap), ``departure.md`` (the unloading departure, its lead, the
stop) and ``uncertain.md`` (the force latch, the anchor at the touch).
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
from drake_contact.law.force_design import (
    ArmAdmittance,
    ContactRange,
    DesignRequest,
    ForceRowDesign,
    PositionServo,
    SensorModel,
    check_force_row,
    design_force_row,
)
from drake_contact.law.force_filter import ForceFilter
from drake_contact.law.law import F_ZERO, ContactTransitionLaw, LawEvaluation, Tick
from drake_contact.law.nominal import LinearSecondOrderDS, NominalDS
from drake_contact.law.params import ModulationParams, Phase, Task
from drake_contact.law.surfaces import (
    CurvedSurface,
    FenderSurface,
    PlaneSurface,
    orthonormal_bases,
    orthonormal_basis,
)
from drake_contact.law.theory import (
    Objective1Check,
    PressCurve,
    entry_omega,
    eq26_height,
    ideal_touch,
    objective1_condition,
    proposition1,
    proposition4,
    theorem1_omega_ok,
    time_to_delta,
    touch_time_bound,
)

__all__ = [
    "F_ZERO",
    "ArmAdmittance",
    "ContactRange",
    "DesignRequest",
    "ForceFilter",
    "ForceRowDesign",
    "PositionServo",
    "SensorModel",
    "check_force_row",
    "design_force_row",
    "ContactTransitionLaw",
    "CurvedSurface",
    "FenderSurface",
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
]
