"""The law's parameters, its task points and its phases."""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from drake_contact import checks as _v
from drake_contact.declared import Rule, check_block, declared


class Phase(enum.IntEnum):
    FREE = 0
    TRANSITION = 1
    CONTACT = 2
    DEPARTED = 3
    STOPPED = 4


def _proposition4(p, root) -> bool:
    return p.eta_bar is None or p.eta_bar < p.rho


def _eq16_offset(p, root) -> bool:
    return p.eta_bar is None or (p.delta < 0.0 and abs(p.v + p.delta) <= 1e-12 * abs(p.delta))


@dataclass(frozen=True)
class ModulationParams:
    """The law's parameters (SI units). Their meaning: ``docs/theory/`` (the paper's in
    ``law.md`` and ``inelastic.md``, those beyond it in ``extensions.md``); each default beyond
    the paper is the paper's law.

    Each field is declared once, here (``drake_contact.declared``): its type, unit, range, the
    combinations it allows and its meaning; the scenario's ``modulation`` block is made from these
    declarations (``scenario.schema.ModulationConfig``), so a field added here is one there."""

    rho: float = declared(
        0.1, unit="m", gt=0.0,
        doc="the transition region's depth (Eq 3); Proposition 1's with normal_limits",
    )  # fmt: skip
    sigma: float = declared(
        0.01, unit="m", gt=0.0, doc="the length over which the modulation fades beyond rho (Eq 3)"
    )
    omega: float = declared(
        10.0, unit="1/s", gt=0.0,
        doc="the normal law's rate (Eqs 4, 12-14; the approach's, unless an entry latches "
        "Eq 16's) and Eq 6's",
    )  # fmt: skip
    v: float = declared(
        0.01, unit="m/s", gt=0.0,
        doc="the inelastic law's velocity offset (Eqs 12-13); -delta for Eq 16",
        rules=(Rule(_eq16_offset, lambda p, root, at: f"-{at}delta = {-p.delta} with "
                    f"{at}eta_bar set (Eq 16), and {at}delta < 0", reads=("delta", "eta_bar")),),
    )  # fmt: skip
    delta: float = declared(
        -0.02, unit="m/s", le=0.0, doc="the bound on the normal velocity at the touch (Eq 11)"
    )
    elastic: bool = declared(
        False, doc="true: Theorem 1's law (Eq 4); false: Theorem 2's (Eqs 12-14)"
    )
    tangential: str = declared(
        "attractor", choices=("attractor", "normal_only"),
        doc='"attractor": Eq 6 (the tangential rows steer to x^c, then to Eq 8\'s or Eq 9\'s x*); '
        '"normal_only": Eq 7 (the nominal DS\'s own tangential motion)',
    )  # fmt: skip
    departure: str = declared(
        "latch", choices=("latch", "bump"),
        doc='"latch": a latched departure at x^l (docs/theory/departure.md); "bump": Eq 10 alone',
    )  # fmt: skip
    Sigma: np.ndarray | None = declared(
        None, spd=True, doc="Eq 10's Sigma (d x d, SPD) for departure = bump; null: the identity"
    )
    contact_tolerance: float = declared(
        0.0, unit="m", ge=0.0,
        rules=(Rule(lambda p, root: p.contact_tolerance < p.rho,
                    "< {prefix}rho = {rho} (the latch lies inside the transition region)",
                    reads=("rho",)),),
        doc="the position latch: CONTACT when xn <= contact_tolerance (compliant contact "
        "penetrates; see contact_detection)",
    )  # fmt: skip
    contact_depth: float = declared(
        0.0, unit="m", ge=0.0,
        doc="once in contact the normal law regulates to xn = -contact_depth instead of 0, a "
        "penetration that keeps a compliant contact loaded (0: the paper, zero force)",
    )  # fmt: skip
    stop_tolerance: float = declared(
        2e-3, unit="m", gt=0.0,
        doc="STOPPED latches when x is within stop_tolerance of x^s along the surface (across "
        "its normal) and the tool is slower than stop_speed",
    )  # fmt: skip
    stop_speed: float = declared(5e-3, unit="m/s", gt=0.0, doc="see stop_tolerance")
    approach_depth: float = declared(
        0.0, unit="m", ge=0.0,
        doc="beyond the paper: before contact the inelastic normal law acts on the height "
        "xn + approach_depth above a plane this far below the surface, so the tool touches at "
        "a normal speed near delta in bounded time (0: Theorem 2; docs/theory/approach.md)",
        rules=(Rule(lambda p, root: not (p.elastic and p.approach_depth > 0.0),
                    "0 when {prefix}elastic is true (it shifts the inelastic band, Eqs 23-24)",
                    reads=("elastic",)),),
    )  # fmt: skip
    contact_force: float = declared(
        0.0, unit="N", ge=0.0,
        doc="beyond the paper: in CONTACT and STOPPED the normal row tracks this normal force "
        "from the measured one, f_measured, while the tool is loaded (0: the paper's position "
        "law; docs/theory/force-row.md)",
    )  # fmt: skip
    force_gain: float = declared(
        9e-3, unit="m/s^2 per N", gt=0.0,
        doc="the force row's gain g: the row is g ((F_m - F_d) + tau dF_m/dt) - c vn "
        "(docs/theory/force-row.md); on a contact of stiffness k the loop "
        "s^2 + (g tau k + c) s + g k",
    )  # fmt: skip
    force_damping: float = declared(
        30.0, unit="1/s", ge=0.0, le=1e4,
        doc="the force row's damping c of the absolute normal velocity: on a surface moving at "
        "u it leaves a steady force error c u / g, which the rate term does not",
    )  # fmt: skip
    force_rate_time: float = declared(
        0.0, unit="s", ge=0.0,
        doc="the force row's rate time tau of the measured force: it damps the tool's motion "
        "relative to the surface",
    )  # fmt: skip
    departure_lead: float = declared(
        0.0, unit="s", ge=0.0,
        doc="beyond the paper: the latched departure switches when x + departure_lead xdot "
        "reaches x^l, so that a preloaded tool, which takes that long to unload, lifts off at "
        "x^l (0: the paper)",
    )  # fmt: skip
    slide_speed: float | None = declared(
        None, unit="m/s", gt=0.0,
        doc="beyond the paper: in contact the tangential attractor (Eq 6) slides no faster "
        "(null: Eq 6 as the paper writes it)",
    )  # fmt: skip
    eta_bar: float | None = declared(
        None, unit="m", ge=0.0,
        doc="Proposition 4 at every entry: an entry faster than delta takes Eq 16's omega, "
        "(delta - vn0) / (xn0 - eta_bar) of its own state, so vn reaches delta eta_bar above the "
        "believed surface, held until the next entry; requires v = -delta (null: omega is "
        "fixed, Theorem 2)",
        rules=(Rule(_proposition4, "< {prefix}rho = {rho} (Proposition 4)", reads=("rho",)),),
    )  # fmt: skip
    entry_acceleration_limit: float | None = declared(
        None, unit="m/s^2", gt=0.0,
        doc="the arm's normal acceleration limit: Eq 16's omega is capped so the deceleration "
        "it asks at the entry, omega |vn0 - (delta + v)|, stays within it (derived from "
        "normal_limits' an_max when those are set)",
    )  # fmt: skip
    anchor_at_touch: bool = declared(
        False,
        doc="beyond the paper: at the contact latch the law moves its surface and task (and the "
        "DS its nominal's target) onto the surface the touch found (false: the believed surface "
        "throughout, the paper)",
    )  # fmt: skip
    contact_detection: str = declared(
        "position", choices=("position", "force", "either"),
        doc='how CONTACT latches: "position" (the paper) when xn <= contact_tolerance; "force" '
        "(beyond the paper) when the measured normal force reaches contact_detection_force, "
        'i.e. on the TRUE surface; "either": whichever comes first ("force" and "either" need '
        "f_measured every tick)",
    )  # fmt: skip
    contact_detection_force: float = declared(
        0.1, unit="N", gt=0.0,
        doc="the force latch's level, and the force below which the tool counts as unloaded "
        "(the force row then gives way to the approach's band): below every preload, above a "
        "sensor's noise",
    )  # fmt: skip

    force_filter_bandwidth: float | None = declared(
        None, unit="rad/s", gt=0.0,
        doc="beyond the paper: the sensed normal force is filtered by w^2 / (s + w)^2 "
        "(law.force_filter) and its rate taken from the filter's state (null: the reading "
        "itself, its rate from differences; derived with force_design)",
    )  # fmt: skip
    force_integral_gain: float = declared(
        0.0, unit="m/s^2 per N s", ge=0.0,
        doc="beyond the paper: the force row's integral gain g_I on the integral of the filtered "
        "force's error over the contact (law.force_filter.ForceReading), so a surface that "
        "rises or falls under the tool unknown to the law leaves no steady error (derived with "
        "force_design)",
    )  # fmt: skip
    force_washout_time: float | None = declared(
        None, unit="s", gt=0.0,
        doc="beyond the paper: the force row's damping acts on the normal velocity relative to "
        "the surface's, estimated as the tool's own while loaded, low-passed over this time "
        "(law.force_filter.ForceReading); null: on the absolute normal velocity",
    )  # fmt: skip
    lift_speed: float | None = declared(
        None, unit="m/s", gt=0.0,
        doc="beyond the paper: a departing tool still loaded is lifted at this normal speed "
        "(null: the force row unloads it toward -contact_force; derived with force_design)",
    )  # fmt: skip
    release_force: float | None = declared(
        None, unit="N", ge=0.0,
        doc="a departing tool counts as loaded (lifted, its force held) while its reading is "
        "above this (null: contact_detection_force; derived with force_design)",
    )  # fmt: skip

    def __post_init__(self):
        check_block(ModulationParams, self, "modulation.")
        if self.Sigma is not None:
            object.__setattr__(self, "Sigma", np.array(self.Sigma, dtype=float))


@dataclass(frozen=True)
class Task:
    """Where to touch (x^c) and, optionally, where to leave (x^l) or stop (x^s)."""

    contact_point: np.ndarray | None = None
    leave_point: np.ndarray | None = None
    stop_point: np.ndarray | None = None

    def __post_init__(self):
        for name in ("contact_point", "leave_point", "stop_point"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _v.vector(name, value))
        if self.leave_point is not None and self.stop_point is not None:
            _v.fail("leave_point/stop_point", [self.leave_point, self.stop_point], "at most one")
        if self.contact_point is None and (
            self.leave_point is not None or self.stop_point is not None
        ):
            _v.fail("contact_point", None, "a point when leave_point or stop_point is given")
