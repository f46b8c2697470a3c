"""The law's parameters, its task points and its phases."""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from drake_contact import checks as _v


class Phase(enum.IntEnum):
    FREE = 0
    TRANSITION = 1
    CONTACT = 2
    DEPARTED = 3
    STOPPED = 4


@dataclass(frozen=True)
class ModulationParams:
    """The law's parameters (SI units). Their meaning: ``docs/theory/`` (the paper's in
    ``law.md`` and ``inelastic.md``, those beyond it in ``extensions.md``); each default beyond
    the paper is the paper's law."""

    #: m: the transition region's depth and the length over which Eq 3 fades it beyond.
    rho: float = 0.1
    sigma: float = 0.01
    #: 1/s: the normal law's rate (Eqs 4, 12-14; the approach's, unless an entry latches Eq 16's)
    #: and Eq 6's.
    omega: float = 10.0
    #: m/s: the inelastic law's velocity offset v > 0 and the bound delta <= 0 at the touch (Eq 11).
    v: float = 0.01
    delta: float = -0.02
    #: True: Theorem 1's law (Eq 4); False: Theorem 2's (Eqs 12-14).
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
    #: STOPPED latches when x is within stop_tolerance (m) of x^s along the surface (across its
    #: normal) and |xdot| <= stop_speed (m/s).
    stop_tolerance: float = 2e-3
    stop_speed: float = 5e-3
    #: m, >= 0 (beyond the paper): before contact the inelastic normal law acts on the height
    #: xn + approach_depth above a plane this far below the surface, so the tool touches at a
    #: normal speed near delta in bounded time (0 is the paper's Theorem 2;
    #: docs/theory/approach.md).
    approach_depth: float = 0.0
    #: N, >= 0 (beyond the paper): in CONTACT and STOPPED the normal row tracks this normal force
    #: from the measured one, ``f_measured``, while the tool is loaded (0 is the paper's position
    #: law; docs/theory/force-row.md).
    contact_force: float = 0.0
    #: m/s^2 per N, > 0: the force row's gain g; 1/s, >= 0: its damping c of the absolute normal
    #: velocity; s, >= 0: its rate time tau of the measured force (the force row is
    #: ``g ((F_m - F_d) + tau dF_m/dt) - c vn``, docs/theory/force-row.md). On a contact
    #: of stiffness k it is the loop ``s^2 + (g tau k + c) s + g k``: the rate term damps the
    #: tool's motion relative to the surface, so a surface that falls away or rises is followed
    #: without a steady force error, which a damping ``c`` of the absolute velocity would leave.
    force_gain: float = 9e-3
    force_damping: float = 30.0
    force_rate_time: float = 0.0
    #: s, >= 0 (beyond the paper): the latched departure switches when the tool's position
    #: ``departure_lead`` s ahead (``x + lead xdot``) reaches x^l, so that a preloaded tool, which
    #: takes that long to unload and lift off after the switch, lifts off physically at x^l.
    departure_lead: float = 0.0
    #: m/s, > 0, or None (beyond the paper): in contact the tangential attractor (Eq 6) slides
    #: no faster than this (None: Eq 6 as the paper writes it).
    slide_speed: float | None = None
    #: m, >= 0, or None: Proposition 4 at every entry. When the tool enters the transition region
    #: faster than delta, omega is Eq 16's ``(delta - vn0) / (xn0 - eta_bar)`` of that entry state,
    #: so vn reaches delta eta_bar above the believed surface, and it holds until the next entry
    #: (None: omega is fixed, Theorem 2). Requires ``v = -delta``.
    eta_bar: float | None = None
    #: m/s^2, > 0, or None: the arm's normal acceleration limit; Eq 16's omega is capped so the
    #: deceleration it asks at the entry, ``omega |vn0 - (delta + v)|``, stays within it.
    entry_acceleration_limit: float | None = None
    #: Beyond the paper: at the contact latch the law moves its surface and task (and the DS its
    #: nominal's target) by the tool's height above the believed surface there, onto the surface
    #: the touch found (false: the believed surface throughout, the paper).
    anchor_at_touch: bool = False
    #: How CONTACT latches: "position" (the paper) when xn <= contact_tolerance on the law's
    #: surface; "force" (beyond the paper) when the measured normal force ``f_measured`` reaches
    #: ``contact_detection_force``, i.e. on the TRUE surface wherever the believed one lies;
    #: "either": whichever comes first. "force" and "either" require ``f_measured`` every tick.
    contact_detection: str = "position"
    #: N, > 0: the force level of the "force" latch, and the level below which the tool counts as
    #: unloaded (in contact the approach's band acts again, a departing tool gets Lambda = I;
    #: docs/theory/force-row.md). A noiseless reading is exactly 0 off contact, so any level > 0
    #: latches only on a real touch; it sits below every preload and well above a sensor's noise.
    contact_detection_force: float = 0.1
    #: rad/s, > 0, or None (beyond the paper): the sensed normal force is filtered by
    #: ``w^2 / (s + w)^2`` (``law.force_filter``) and its rate taken from the filter's state
    #: (None: the reading itself, its rate from differences).
    force_filter_bandwidth: float | None = None
    #: m/s^2 per N s, >= 0 (beyond the paper): the force row's integral gain g_I on the integral
    #: of the filtered force's error over the contact (``law.force_filter.ForceReading``), so a
    #: surface that rises or falls under the tool unknown to the law leaves no steady error.
    force_integral_gain: float = 0.0
    #: s, > 0, or None (beyond the paper): the force row's damping acts on the normal velocity
    #: relative to the surface's, estimated as the tool's own while loaded, low-passed over this
    #: time (``law.force_filter.ForceReading``); None: on the absolute normal velocity.
    force_washout_time: float | None = None
    #: m/s, > 0, or None (beyond the paper): a departing tool still loaded is lifted at this
    #: normal speed (None: the force row unloads it toward -contact_force).
    lift_speed: float | None = None
    #: N, >= 0, or None: a departing tool counts as loaded (lifted, its force held) while its
    #: reading is above this (None: contact_detection_force).
    release_force: float | None = None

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
        _v.nonnegative("modulation.force_damping", self.force_damping)
        _v.nonnegative("modulation.force_rate_time", self.force_rate_time)
        _v.nonnegative("modulation.departure_lead", self.departure_lead)
        if self.slide_speed is not None:
            _v.positive("modulation.slide_speed", self.slide_speed)
        if self.entry_acceleration_limit is not None:
            _v.positive("modulation.entry_acceleration_limit", self.entry_acceleration_limit)
        if self.eta_bar is not None:
            _v.nonnegative("modulation.eta_bar", self.eta_bar)
            if not self.eta_bar < self.rho:
                _v.fail("modulation.eta_bar", self.eta_bar, f"< rho = {self.rho} (Proposition 4)")
            if self.delta >= 0.0 or abs(self.v + self.delta) > 1e-12 * abs(self.delta):
                _v.fail(
                    "modulation.v",
                    self.v,
                    f"-delta = {-self.delta} with modulation.eta_bar set (Eq 16), and delta < 0",
                )
        if not isinstance(self.anchor_at_touch, bool | np.bool_):
            _v.fail("modulation.anchor_at_touch", self.anchor_at_touch, "true or false")
        _v.choice(
            "modulation.contact_detection", self.contact_detection, ("position", "force", "either")
        )
        _v.positive("modulation.contact_detection_force", self.contact_detection_force)
        if self.force_filter_bandwidth is not None:
            _v.positive("modulation.force_filter_bandwidth", self.force_filter_bandwidth)
        _v.nonnegative("modulation.force_integral_gain", self.force_integral_gain)
        if self.force_washout_time is not None:
            _v.positive("modulation.force_washout_time", self.force_washout_time)
        if self.lift_speed is not None:
            _v.positive("modulation.lift_speed", self.lift_speed)
        if self.release_force is not None:
            _v.nonnegative("modulation.release_force", self.release_force)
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
