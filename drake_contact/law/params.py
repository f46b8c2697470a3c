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
    """The law's parameters. See ``drake_contact.law``'s docstring for units and meaning."""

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
    #: normal speed near delta in bounded time (0 is the paper's Theorem 2; see ``drake_contact.law``'s docstring).
    approach_depth: float = 0.0
    #: N, >= 0 (beyond the paper): in CONTACT and STOPPED the normal row tracks this normal force
    #: from the measured one, ``f_measured`` (0 is the paper's position law; see ``drake_contact.law``'s docstring).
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
