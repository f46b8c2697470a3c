"""What a force row is designed for: the contacts a tool may have (``ContactRange``: its press
curves, Hunt-Crossley dissipation, relaxation time), the sensor (``SensorModel``) and the arm at
the tool (``ArmAdmittance``, or ``PositionServo`` for a position-servoed robot closed on its
reference). Plain numpy."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from drake_contact import checks as _v
from drake_contact.law.theory import PressCurve


@dataclass(frozen=True)
class ContactRange:
    """The contacts a tool may have: its press curves (at least one; the stiffest and the softest
    bound the range), the Hunt-Crossley dissipation ``[low, high]`` (s/m: ``F = F_e (1 + d de/dt)``,
    Drake's "lagged" and "similar") and the relaxation time ``[low, high]`` (s: a linear damping
    ``k tau`` on the contact's slope k, Drake's "sap")."""

    press_curves: tuple
    dissipation: tuple = (0.0, 0.0)
    relaxation: tuple = (0.0, 0.0)

    def __post_init__(self):
        curves = tuple(self.press_curves)
        if not curves or not all(isinstance(c, PressCurve) for c in curves):
            _v.fail("press_curves", self.press_curves, "one or more law.PressCurve")
        d = tuple(float(x) for x in self.dissipation)
        if len(d) != 2 or not all(math.isfinite(x) and x >= 0.0 for x in d) or d[0] > d[1]:
            _v.fail("dissipation", self.dissipation, "[low, high] s/m, 0 <= low <= high")
        r = tuple(float(x) for x in self.relaxation)
        if len(r) != 2 or not all(math.isfinite(x) and x >= 0.0 for x in r) or r[0] > r[1]:
            _v.fail("relaxation", self.relaxation, "[low, high] s, 0 <= low <= high")
        object.__setattr__(self, "press_curves", curves)
        object.__setattr__(self, "dissipation", d)
        object.__setattr__(self, "relaxation", r)

    def dampings(self, force: float, k: float) -> list[float]:
        """N s/m: the contact damping about the held force at slope k, at the ends of both
        ranges (Hunt-Crossley's ``d F_d``, SAP's ``k tau``)."""
        values = {d * force for d in self.dissipation} | {k * t for t in self.relaxation}
        return sorted(values)

    def stiffness(self, force: float) -> tuple[float, float]:
        """``(k_low, k_high)`` (N/m): the softest and stiffest slope at ``force`` (N)."""
        ks = [c.stiffness(force) for c in self.press_curves]
        return min(ks), max(ks)

    def stiffest(self, force: float) -> PressCurve:
        return max(self.press_curves, key=lambda c: c.stiffness(force))

    def softest(self, force: float) -> PressCurve:
        return min(self.press_curves, key=lambda c: c.stiffness(force))


def as_ranges(contact) -> tuple:
    """A ``ContactRange`` or several (the contacts a tool may have are their union) as a tuple."""
    if isinstance(contact, ContactRange):
        ranges = (contact,)
    else:
        ranges = tuple(contact) if isinstance(contact, list | tuple) else ()
    if not ranges or not all(isinstance(c, ContactRange) for c in ranges):
        _v.fail("contact", contact, "a ContactRange or a sequence of them")
    return ranges


def stiffness_span(ranges, force: float) -> tuple[float, float]:
    """``(k_low, k_high)`` over every range of ``ranges`` at ``force``."""
    spans = [c.stiffness(force) for c in ranges]
    return min(lo for lo, _ in spans), max(hi for _, hi in spans)


@dataclass(frozen=True)
class SensorModel:
    """A wrist force sensor read every controller period: ``delay`` s late (whole periods),
    Gaussian ``noise`` N per axis."""

    noise: float = 0.0
    delay: float = 0.0
    #: Where the noise and the delay were written (a scenario's ``sensing`` or ``force_design``):
    #: what a refusal names. Not part of the model (designs of equal sensors are equal).
    noise_name: str = field(default="sensing.force_noise", compare=False)
    delay_name: str = field(default="sensing.force_delay", compare=False)

    def __post_init__(self):
        _v.nonnegative(self.noise_name, self.noise)
        _v.nonnegative(self.delay_name, self.delay)

    def ticks(self, period: float) -> int:
        return int(round(self.delay / period))


@dataclass(frozen=True)
class ArmAdmittance:
    """The arm at the tool along the normal: ``mass`` (kg) and the servo's ``damping`` (N s/m)
    through which a force the feed-forward has not cancelled moves it (``None`` anywhere: an
    acceleration source)."""

    mass: float
    damping: float

    def __post_init__(self):
        _v.positive("arm mass", self.mass)
        _v.positive("arm damping", self.damping)


@dataclass(frozen=True)
class PositionServo:
    """The arm as a position servo at the tool along the normal, the controller closing on its own
    reference (``hardware.closes_on: commanded``, Drake's ``IiwaDriver`` or FRI's joint position
    mode): the reference integrates the commanded acceleration; each tick the servo's target is the
    reference at the tick's end, its velocity the tick's difference (as Drake's driver
    interpolates it), and the tool follows through ``stiffness`` (N/m), ``damping`` (N s/m) and
    ``mass`` (kg), moved by the contact force the feed-forward has not cancelled:
    ``m z'' = K (z_d - z) + B (v_d - v) + F - F_ff``."""

    stiffness: float
    damping: float
    mass: float

    def __post_init__(self):
        _v.positive("servo stiffness", self.stiffness)
        _v.positive("servo damping", self.damping)
        _v.positive("servo mass", self.mass)
