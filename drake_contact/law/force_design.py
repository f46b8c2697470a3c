"""The force row designed for a range of contacts and a sensor (docs/theory/force-row.md).

The row is integral force control with velocity feedback: in contact the normal acceleration is
``h = g ((F_f - F_d) + tau dF_f/dt) - c vn``, i.e. a commanded normal velocity
``K_f (F_f - F_d)`` (``K_f = g / c``) reached at the rate ``c``, from the sensed force filtered by
``ForceFilter`` (``F_f``, its rate from the filter's state). What it is designed for:

* the contact: Hunt-Crossley, ``F = F_e(e) (1 + d de/dt)``, ``F_e`` a press curve of the tool
  (``PressCurve``) anywhere between the softest and the stiffest given, ``d`` in a range;
* the sensor: sampled every controller period, ``delay`` s late (whole ticks), ``noise`` N per
  axis;
* the arm: an acceleration source at the tool point (what the stations' servo and feed-forward
  make of it), or with ``ArmAdmittance`` the mass and servo damping along the normal through
  which a force the feed-forward has not cancelled moves the tool.

``design_force_row`` chooses the gains so that the loop keeps a stated margin over that whole
range (stable with the stiffness ``stiffness_margin`` times the stiffest and with
``delay_margin_ticks`` more ticks of delay than the sensor's) and the touch's force peak stays
within ``peak_ratio`` ``F_d``; ``check_force_row`` verifies given gains the same way. Plain numpy.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from drake_contact import checks as _v
from drake_contact.law.force_loop import (
    LoopCheck,
    cached_filter,
    check_force_row,
    closed_loop_matrix,
    loop_radius,
    spectral_radius,
)
from drake_contact.law.force_models import (
    ArmAdmittance,
    ContactRange,
    PositionServo,
    SensorModel,
    as_ranges,
    stiffness_span,
)
from drake_contact.law.force_transients import touch_peak, unload_time, worst_touch
from drake_contact.law.params import ModulationParams

# The design's parts, importable from here as before the split.
__all__ = [
    "ArmAdmittance", "ContactRange", "DesignRequest", "ForceRowDesign", "LoopCheck",
    "PositionServo",
    "SensorModel", "as_ranges", "border_markdown", "check_force_row", "closed_loop_matrix",
    "design_border", "design_force_row", "loop_radius", "spectral_radius", "stiffness_span",
    "touch_peak", "unload_time", "worst_touch",
]  # fmt: skip

#: Filter bandwidths (rad/s) a design tries, widest first (None: the reading unfiltered).
FILTER_BANDWIDTHS = (None, 400.0, 300.0, 200.0, 150.0, 100.0, 70.0, 50.0, 35.0)
#: The detection level is this many standard deviations of the filtered noise (a false latch in
#: the air has a probability of about 3e-7 a tick).
DETECTION_SIGMAS = 5.0
#: ... and at least this fraction of F_d; at most ``MAX_DETECTION_FRACTION`` of it, above which a
#: loaded tool cannot be told from an unloaded one.
MIN_DETECTION_FRACTION = 0.1
MAX_DETECTION_FRACTION = 0.5
#: The unloading at the departure takes about this many ticks on the deepest contact of the range.
UNLOAD_TICKS = 4


@dataclass(frozen=True)
class ForceRowDesign:
    """The force row a design chose, and what it guarantees (SI units)."""

    force_gain: float  # g, m/s^2 per N
    force_damping: float  # c, 1/s
    force_rate_time: float  # tau, s (0: the rate term is not needed beside c)
    force_integral_gain: float  # g_I, m/s^2 per N s
    force_washout_time: float  # s, the surface velocity estimate's time constant
    force_filter_bandwidth: float | None  # rad/s (None: unfiltered)
    contact_detection_force: float  # N
    #: N: a departing tool is lifted while its reading is above this: the filtered noise's
    #: DETECTION_SIGMAS, 0 for an exact sensor (lifted until the reading is zero).
    release_force: float
    lift_speed: float  # m/s
    departure_lead: float  # s
    #: N/m: the softest and stiffest contact slope at F_d the gains hold for.
    stiffness: tuple
    #: rad/s: the force loop's rate ``K_f k`` on the stiffest and on the softest contact.
    loop_rate: tuple
    #: The largest closed-loop eigenvalue modulus a tick over the range (< 1: stable).
    spectral_radius: float
    #: ... and at the margins (stiffness times stiffness_margin, delay_margin_ticks more delay).
    margin_spectral_radius: float
    #: m/s: the fastest touch (force latch) whose peak stays within peak_ratio F_d; the
    #: unloaded contact's own approach speed ``K_f F_d``.
    touch_speed_limit: float
    unloaded_speed: float
    #: The touch's peak force over F_d at the scenario's approach (the worst of the range).
    touch_peak_ratio: float

    def lines(self, req: DesignRequest) -> list[str]:
        """What the design is for and what it guarantees, a line each (``drake-contact design``)."""
        F_d, h = req.contact_force, req.period
        k_lo, k_hi = self.stiffness
        w = (
            "none (the reading itself)"
            if self.force_filter_bandwidth is None
            else (f"w^2/(s+w)^2, w = {self.force_filter_bandwidth:g} rad/s")
        )
        return [
            f"designed for: contact_force {F_d:g} N; contact slope {k_lo:.4g} to {k_hi:.4g} N/m "
            f"at it; sensor {req.sensor.noise:g} N noise, {req.sensor.ticks(h)} tick(s) late; "
            f"period {h:g} s",
            *(
                f"  contacts: slope {c.stiffness(F_d)[0]:.4g} to {c.stiffness(F_d)[1]:.4g} N/m "
                f"({len(c.press_curves)} press curves), Hunt-Crossley {c.dissipation[0]:g} to "
                f"{c.dissipation[1]:g} s/m, relaxation {c.relaxation[0]:g} to "
                f"{c.relaxation[1]:g} s"
                for c in req.contact
            ),
            f"gains: force_gain {self.force_gain:.5g} m/s^2/N, force_damping "
            f"{self.force_damping:.5g} 1/s (K_f = {self.force_gain / self.force_damping:.4g} "
            f"m/s/N), force_integral_gain {self.force_integral_gain:.5g} m/s^2/(N s), "
            f"force_washout_time {self.force_washout_time:.4g} s, force_rate_time "
            f"{self.force_rate_time:g} s; filter {w}",
            f"loop rate K_f k: {self.loop_rate[0]:.4g} rad/s on the stiffest contact, "
            f"{self.loop_rate[1]:.4g} on the softest (settles in about "
            f"{3.0 / self.loop_rate[1]:.3g} s there)",
            f"stability: largest closed-loop eigenvalue modulus {self.spectral_radius:.4f} a tick "
            f"over the range; {self.margin_spectral_radius:.4f} at the margins "
            f"({req.stiffness_margin:g} x the stiffest slope, {req.delay_margin_ticks} more "
            "tick(s) of delay)",
            f"detection: contact_detection_force {self.contact_detection_force:.4g} N, "
            f"release_force {self.release_force:.4g} N",
            f"touch: unloaded in contact the row approaches at {self.unloaded_speed * 1e3:.4g} mm/s; "
            f"a touch found by force peaks within {req.peak_ratio:g} x contact_force up to "
            f"{self.touch_speed_limit * 1e3:.4g} mm/s; at |delta| = {abs(req.delta) * 1e3:g} mm/s "
            f"({req.latch} latch) the peak is {self.touch_peak_ratio:.3g} x",
            f"departure: lift_speed {self.lift_speed * 1e3:.4g} mm/s, departure_lead "
            f"{self.departure_lead * 1e3:.4g} ms",
        ]

    def apply(self, params: ModulationParams) -> ModulationParams:
        """``params`` with this row's gains, filter, detection level, lift and lead."""
        return dataclasses.replace(
            params,
            force_gain=self.force_gain,
            force_damping=self.force_damping,
            force_rate_time=self.force_rate_time,
            force_integral_gain=self.force_integral_gain,
            force_washout_time=self.force_washout_time,
            force_filter_bandwidth=self.force_filter_bandwidth,
            contact_detection_force=self.contact_detection_force,
            release_force=self.release_force,
            lift_speed=self.lift_speed,
            departure_lead=self.departure_lead,
        )


# -- the design ------------------------------------------------------------------------------------


#: The most controller ticks of delay a force row's loop is checked at (its sensor's delay and
#: the design's margin): the loop's matrix grows with them, and a design at this many takes
#: seconds; a longer delay is refused, with the number.
MAX_DELAY_TICKS = 40


@dataclass(frozen=True)
class DesignRequest:
    """What ``design_force_row`` is asked for (one hashable record, so designs are cached)."""

    contact_force: float
    period: float
    #: A ``ContactRange``, or several: the contacts the tool may have are their union.
    contact: object
    sensor: SensorModel
    #: The arm at the tool (None: an acceleration source; ``PositionServo``: a position-servoed
    #: robot closed on its reference).
    arm: ArmAdmittance | PositionServo | None = None
    #: m/s (<= 0): the approach's bound on vn at the touch (the scenario's delta).
    delta: float = -0.01
    latch: str = "force"
    peak_ratio: float = 1.5
    stiffness_margin: float = 2.0
    delay_margin_ticks: int = 1

    def __post_init__(self):
        object.__setattr__(self, "contact", as_ranges(self.contact))
        h = _v.positive("controller.period", self.period)
        if not _v.finite_scalar("peak_ratio", self.peak_ratio) > 1.0:
            _v.fail("peak_ratio", self.peak_ratio, "> 1 (the held force itself is 1)")
        if not _v.finite_scalar("stiffness_margin", self.stiffness_margin) >= 1.0:
            _v.fail("stiffness_margin", self.stiffness_margin, ">= 1")
        margin = self.delay_margin_ticks
        if isinstance(margin, bool) or not isinstance(margin, int | np.integer) or margin < 0:
            _v.fail("delay_margin_ticks", margin, "a whole number >= 0")
        if margin > MAX_DELAY_TICKS:
            _v.fail(
                "delay_margin_ticks", margin,
                f"<= {MAX_DELAY_TICKS} (MAX_DELAY_TICKS: the most ticks of delay a loop is "
                "checked at)",
            )  # fmt: skip
        ticks = self.sensor.delay / h
        if abs(ticks - round(ticks)) > 1e-6 * max(1.0, ticks):
            _v.fail(
                self.sensor.delay_name, self.sensor.delay,
                f"a whole multiple of controller.period = {h:g} s",
            )  # fmt: skip
        if round(ticks) + margin > MAX_DELAY_TICKS:
            _v.fail(
                self.sensor.delay_name, self.sensor.delay,
                f"<= {(MAX_DELAY_TICKS - margin) * h:g} s: a force row's loop is checked at "
                f"most {MAX_DELAY_TICKS} ticks late (MAX_DELAY_TICKS), this delay's and "
                f"delay_margin_ticks = {margin} more",
            )  # fmt: skip


#: The velocity feedback c a design tries, as a fraction of 1/h (1: the commanded normal velocity
#: is reached in one tick), largest first: a strongly damped contact adds to it through the force.
VELOCITY_FRACTIONS = (1.0, 0.5, 0.25)
#: The force error's integral enters the commanded velocity at this fraction of the loop's rate
#: on the softest contact (the PI zero there): a surface rising or falling under the tool unknown
#: to the law leaves no steady force error.
INTEGRAL_FRACTION = 0.25
#: The row's damping acts on the velocity relative to the surface's estimate, the tool's own
#: low-passed at this fraction of the loop's rate on the softest contact: it damps the loop,
#: and lets a surface that rises or falls under the tool be followed.
WASHOUT_FRACTION = 0.1


def _row(
    req: DesignRequest,
    rate: float,
    k_hi: float,
    bandwidth,
    level: float,
    fraction: float = 1.0,
    integral: float = INTEGRAL_FRACTION,
) -> ModulationParams:
    c = fraction / req.period
    g = c * rate / k_hi
    # The integral's zero and the washout's corner sit below the loop's rate on the SOFTEST
    # contact, where the loop is slowest: there they would otherwise eat its phase and ring.
    soft = rate * stiffness_span(req.contact, req.contact_force)[0] / k_hi
    return ModulationParams(
        contact_force=req.contact_force,
        force_gain=g,
        force_integral_gain=g * integral * soft,
        force_washout_time=1.0 / (WASHOUT_FRACTION * soft) if WASHOUT_FRACTION else None,
        force_damping=c,
        force_rate_time=0.0,
        force_filter_bandwidth=bandwidth,
        contact_detection_force=level,
    )


def design_force_row(req: DesignRequest) -> ForceRowDesign:
    """The fastest force row that keeps the margins over ``req``'s range, or ValueError naming
    what cannot be held (``modulation.delta`` for a touch too fast for the sensor and the tool,
    ``sensing.force_noise`` for noise the detection cannot tell from a load, ...)."""
    return _design(req)


def _fastest_row(req, fraction, nd, k_hi, approach, integral=INTEGRAL_FRACTION):
    """``(rate, bandwidth, level, fraction, integral)`` of the fastest row at this velocity
    feedback and integral over the filters (widest first; none at all is the widest), or None when
    none keeps the margins."""
    h, F_d, contact = req.period, req.contact_force, req.contact
    best = None
    for bandwidth in FILTER_BANDWIDTHS:
        if bandwidth is not None and bandwidth * h > 2.0:
            continue
        gain = 1.0 if bandwidth is None else cached_filter(bandwidth, h).noise_gain
        level = max(DETECTION_SIGMAS * gain * req.sensor.noise, MIN_DETECTION_FRACTION * F_d)
        if level > MAX_DETECTION_FRACTION * F_d:
            continue  # the noise is too large for this filter: a narrower one may do

        def holds(rate, bandwidth=bandwidth, level=level):
            row = _row(req, rate, k_hi, bandwidth, level, fraction, integral)
            margin = loop_radius(
                row, h, contact, F_d, nd + req.delay_margin_ticks, req.arm,
                req.stiffness_margin,
            )  # fmt: skip
            if margin >= 1.0:
                return False
            peak = worst_touch(row, h, contact, nd, approach, latch="position", arm=req.arm)
            return peak <= req.peak_ratio * F_d

        if not holds(1e-3):
            continue
        lo, hi = 1e-3, 0.5 / h  # rad/s: the loop's rate on the stiffest contact
        while hi - lo >= 1e-2 * hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if holds(mid) else (lo, mid)
        if best is None or lo > best[0]:
            best = (lo, bandwidth, level, fraction, integral)
    return best


#: On a position servo the loop's slowest modes are the servo's own, and the touch's transient
#: outlasts its peak: the force must be within this fraction of F_d from ``SERVO_SETTLING_TIME``
#: after the touch on (the analysis reads the held force from 0.2 s after the touch within a
#: 20 % band; three quarters of it, for what the one-degree-of-freedom servo model leaves out).
SERVO_SETTLED_FRACTION = 0.15
SERVO_SETTLING_TIME = 0.2
#: ... which the force error's integral, winding up while the servo loads the contact, may
#: overshoot: on a servo a design tries these integral fractions, the largest first, and keeps
#: the first whose touch settles so (the first of all when none does: the model's settling is a
#: preference, its margins and peak are the guarantees).
SERVO_INTEGRAL_FRACTIONS = (INTEGRAL_FRACTION, 0.1, 0.05, 0.0)


def _servo_settles(row, req: DesignRequest, nd: int, approach: float) -> bool:
    F_d = req.contact_force
    return all(
        touch_peak(
            row, req.period, curve, c.dissipation[1], nd, approach,
            relaxation=c.relaxation[1], latch=req.latch, arm=req.arm,
            settled_after=SERVO_SETTLING_TIME,
        ) <= SERVO_SETTLED_FRACTION * F_d
        for c in req.contact
        for curve in (c.stiffest(F_d), c.softest(F_d))
    )  # fmt: skip


def _refuse_sensor(req: DesignRequest, nd: int, k_hi: float) -> None:
    """Raises the ValueError of a sensor no row holds: its noise (no filter brings the detection
    within the bound) or else its delay."""
    h, F_d = req.period, req.contact_force
    quiet = [b for b in FILTER_BANDWIDTHS if b is None or b * h <= 2.0]
    gains = [1.0 if b is None else cached_filter(b, h).noise_gain for b in quiet]
    if all(
        max(DETECTION_SIGMAS * g * req.sensor.noise, MIN_DETECTION_FRACTION * F_d)
        > MAX_DETECTION_FRACTION * F_d
        for g in gains
    ):
        _v.fail(
            req.sensor.noise_name,
            req.sensor.noise,
            f"a noise no filter brings below {MAX_DETECTION_FRACTION:g} contact_force / "
            f"{DETECTION_SIGMAS:g} = {MAX_DETECTION_FRACTION * F_d / DETECTION_SIGMAS:.4g} N",
        )
    # A row too slow to matter that keeps the margins: then the touch's peak is what no row holds.
    slow = _row(req, 1e-3, k_hi, None, MIN_DETECTION_FRACTION * F_d)
    margins = loop_radius(
        slow, h, req.contact, F_d, nd + req.delay_margin_ticks, req.arm, req.stiffness_margin
    )
    if margins < 1.0:
        # The slow row latches by position, as the design's candidates are tried.
        limit = _touch_speed_limit(req, slow, nd, latch="position", top=abs(float(req.delta)))
        on = "on the robot's position servo" if isinstance(req.arm, PositionServo) else ""
        _v.fail(
            "modulation.delta", req.delta,
            f">= {-limit:.4g} m/s: no row keeps a touch at {abs(float(req.delta)):g} m/s within "
            f"{req.peak_ratio:g} x contact_force on the stiffest contact of the design {on}".rstrip(),
        )  # fmt: skip
    _v.fail(
        req.sensor.delay_name,
        req.sensor.delay,
        f"a delay the row holds with its margins on this range (no gain, filter or velocity "
        f"feedback is stable at {nd} + {req.delay_margin_ticks} tick(s) on slopes up to "
        f"{req.stiffness_margin:g} x {k_hi:.4g} N/m with this dissipation)",
    )


def _touch_speed_limit(
    req: DesignRequest, row: ModulationParams, nd: int, latch: str = "force", top: float = 0.1
) -> float:
    """The fastest touch at ``latch`` whose peak stays within the bound (on the stiffest contact,
    the most dissipative, the latest sensor), by bisection on the approach speed up to ``top``
    (m/s)."""

    def touch_ok(speed):
        peak = worst_touch(row, req.period, req.contact, nd, speed, latch=latch, arm=req.arm)
        return peak <= req.peak_ratio * req.contact_force

    lo, hi = 0.0, top
    for _ in range(14):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if touch_ok(mid) else (lo, mid)
    return lo


@functools.lru_cache(maxsize=256)
def _design(req: DesignRequest) -> ForceRowDesign:
    F_d = _v.positive("modulation.contact_force", req.contact_force)
    h = _v.positive("controller.period", req.period)
    _v.choice("latch", req.latch, ("force", "position"))
    nd = req.sensor.ticks(h)
    contact = req.contact
    k_lo, k_hi = stiffness_span(contact, F_d)
    curves = [curve for c in contact for curve in c.press_curves]
    soft = min(curves, key=lambda curve: curve.stiffness(F_d))
    approach = abs(float(req.delta))
    servo = isinstance(req.arm, PositionServo)
    candidates = []
    for integral in SERVO_INTEGRAL_FRACTIONS if servo else (INTEGRAL_FRACTION,):
        best = None
        for fraction in VELOCITY_FRACTIONS:
            best = _fastest_row(req, fraction, nd, k_hi, approach, integral)
            if best is not None:
                break
        if best is None:
            _refuse_sensor(req, nd, k_hi)
        candidates.append(best)
        if not servo or _servo_settles(_row(req, best[0], k_hi, *best[1:]), req, nd, approach):
            break
    else:
        # None settles in the model: the first (its margins and peak hold all the same).
        best = candidates[0]
    rate, bandwidth, level, fraction, integral = best
    row = _row(req, rate, k_hi, bandwidth, level, fraction, integral)
    noise_gain = 1.0 if bandwidth is None else cached_filter(bandwidth, h).noise_gain
    release = DETECTION_SIGMAS * noise_gain * req.sensor.noise
    unloaded = rate * F_d / k_hi

    touch_limit = _touch_speed_limit(req, row, nd)
    peak_at = worst_touch(row, h, contact, nd, approach, latch=req.latch, arm=req.arm)
    if peak_at > req.peak_ratio * F_d:
        _v.fail(
            "modulation.delta",
            req.delta,
            f">= {-touch_limit:.4g} m/s: a touch at {approach:g} m/s peaks at "
            f"{peak_at / F_d:.3g} x contact_force on the stiffest contact of the design "
            f"(a {req.latch} latch, the reading {nd} tick(s) late; the bound is "
            f"{req.peak_ratio:g} x)",
        )
    # The departure lifts the tool off the deepest contact of the range in about UNLOAD_TICKS.
    lift = max(approach, soft.depth(F_d) / (UNLOAD_TICKS * h))
    row = dataclasses.replace(row, lift_speed=lift)
    leads = [unload_time(row, h, c, nd, arm=req.arm) for c in curves]
    # The switch is by position (no reading's lag): the lift starts at it.
    lead = 0.5 * (min(leads) + max(leads))
    return ForceRowDesign(
        force_gain=row.force_gain,
        force_damping=row.force_damping,
        force_rate_time=row.force_rate_time,
        force_integral_gain=row.force_integral_gain,
        force_washout_time=row.force_washout_time,
        force_filter_bandwidth=bandwidth,
        contact_detection_force=level,
        release_force=release,
        lift_speed=lift,
        departure_lead=lead,
        stiffness=(k_lo, k_hi),
        loop_rate=(rate, rate * k_lo / k_hi),
        spectral_radius=loop_radius(row, h, contact, F_d, nd, req.arm),
        margin_spectral_radius=loop_radius(
            row, h, contact, F_d, nd + req.delay_margin_ticks, req.arm, req.stiffness_margin
        ),
        touch_speed_limit=touch_limit,
        unloaded_speed=unloaded,
        touch_peak_ratio=peak_at / F_d,
    )


def design_border(req: DesignRequest, delays, noises) -> list[dict]:
    """``req`` designed again at every sensor delay (s) and noise (N) of the grid: where the
    design holds (its loop rate on the stiffest contact and its touch speed limit) and where it is
    refused (the reason)."""
    out = []
    for delay in delays:
        for noise in noises:
            sensor = SensorModel(float(noise), float(delay), "border.noises", "border.delays")
            r = dataclasses.replace(req, sensor=sensor)
            cell = {"delay": float(delay), "noise": float(noise)}
            try:
                d = design_force_row(r)
            except ValueError as error:
                cell["refused"] = str(error)
            else:
                cell |= {"loop_rate": d.loop_rate[0], "touch_speed_limit": d.touch_speed_limit}
            out.append(cell)
    return out


def border_markdown(cells: list[dict], req: DesignRequest) -> str:
    """``design_border`` as a table: rows the delay, columns the noise; a cell is the loop's rate
    on the stiffest contact and the fastest force-latched touch, or the field that refuses it."""
    noises = sorted({c["noise"] for c in cells})
    delays = sorted({c["delay"] for c in cells})
    by = {(c["delay"], c["noise"]): c for c in cells}
    lines = [
        f"Where the design holds at contact_force {req.contact_force:g} N (delta "
        f"{req.delta:g} m/s, a {req.latch} latch): per cell the loop rate on the stiffest "
        "contact (rad/s) / the fastest touch a force latch keeps within the peak (mm/s), or the "
        "field that refuses it.",
        "",
        "| delay [ms] | " + " | ".join(f"noise {n:g} N" for n in noises) + " |",
        "|---|" + "---|" * len(noises),
    ]
    for t in delays:
        row = []
        for n in noises:
            c = by[(t, n)]
            if "refused" in c:
                row.append("refused: `" + c["refused"].split(" = ")[0] + "`")
            else:
                row.append(f"{c['loop_rate']:.3g} / {c['touch_speed_limit'] * 1e3:.3g}")
        lines.append(f"| {t * 1e3:g} | " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"
