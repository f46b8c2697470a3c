"""Impact analysis: metrics from logged signals (plain numpy, no Drake).

Contact is read from the normal contact force ``f_normal`` (N, positive when the surface pushes the
tool out), not from positions: a compliant contact penetrates and a bouncing tool can stay within
a millimetre of the plane while it has lost contact.

* An interval of contact is a run of ticks with ``f_normal > force_threshold``. Two runs are one
  contact unless the gap between them lasts at least ``min_separation`` seconds and the tool rises
  at least ``min_lift`` metres during it (the law holds the tool at xn -> 0, where a compliant
  contact carries almost no force and its overlap may flicker without the tool leaving the plane);
  otherwise the gap is a loss of contact and the next run a new impact (a bounce). Chatter that
  never exceeds the threshold is no contact at all.
* ``impacts`` is the number of intervals that start before the planned departure (all of them when
  there is none: after departure the nominal DS, not the transition, decides); ``stable`` means exactly one impact and contact kept from
  it until the planned departure (the tick the law entered DEPARTED), or until the end of the run
  when there is no departure.
* The first touch is the first tick of the first interval. ``contact_point`` is the tool position
  there, ``pre_contact_velocity`` vn at the last tick before it; ``peak_normal_force`` is the largest
  force from the start until the planned departure (or the end); ``pre_transition_velocity``
  is vn at the first tick where Gamma <= rho.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_contact.modulation import Phase

#: Keys of ``metrics.json``, in order.
METRIC_KEYS = (
    "scenario",
    "modulated",
    "law",
    "impacts",
    "stable",
    "pre_contact_velocity",
    "pre_transition_velocity",
    "peak_normal_force",
    "contact_point",
    "contact_error",
    "leave_point",
    "leave_error",
    "stop_point",
    "stop_error",
    "liftoff_point",
    "sim_time",
    "wall_time",
    "realtime_factor",
)


@dataclass(frozen=True)
class ImpactSpec:
    """What the analysis needs to know of the scenario (SI units)."""

    rho: float
    contact_point: np.ndarray | None = None
    leave_point: np.ndarray | None = None
    stop_point: np.ndarray | None = None
    #: N: a contact force above this is contact. A hydroelastic force is exactly zero without
    #: overlap, so this only rejects round-off. It must be this low: the law regulates the tool to
    #: xn -> 0, the plane itself, so a sliding contact under the law carries only ~1e-3 to 0.5 N.
    force_threshold: float = 1e-4
    #: s: shorter gaps below the threshold are not a loss of contact (two controller ticks).
    min_separation: float = 0.01
    #: m: a gap in the force is a loss of contact only if the tool also rises this far from where it
    #: left the surface. The law holds the tool at xn -> 0, where a compliant contact carries almost
    #: no force and may lose its overlap for a few ticks without leaving the plane; a bounce lifts
    #: the tool by millimetres.
    min_lift: float = 5e-4


def contact_intervals(
    t, f_normal, force_threshold: float, min_separation: float, lift=None, min_lift: float = 0.0
):
    """``[(i_start, i_end), ...]``: index ranges (inclusive) of contact, merged over short gaps.

    A gap between two runs of ``f_normal > force_threshold`` is a loss of contact only if it lasts
    at least ``min_separation`` seconds and, when ``lift`` (the tool's height along the normal, m)
    is given, the tool rises at least ``min_lift`` above where it left during the gap.
    """
    t = np.asarray(t, float)
    touching = np.asarray(f_normal, float) > force_threshold
    if not touching.any():
        return []
    edges = np.diff(touching.astype(int))
    starts = list(np.flatnonzero(edges == 1) + 1)
    ends = list(np.flatnonzero(edges == -1))
    if touching[0]:
        starts.insert(0, 0)
    if touching[-1]:
        ends.append(len(t) - 1)
    intervals = [[starts[0], ends[0]]]
    for s, e in zip(starts[1:], ends[1:], strict=True):
        last = intervals[-1][1]
        # A tolerance of a microsecond keeps a gap of exactly min_separation a separation.
        short = t[s] - t[last] < min_separation - 1e-6
        grounded = lift is not None and _rise(lift, last, s) < min_lift
        if short or grounded:
            intervals[-1][1] = e
        else:
            intervals.append([s, e])
    return [tuple(i) for i in intervals]


def _rise(lift, i_from, i_to) -> float:
    """How far the tool rose above its height at ``i_from`` before ``i_to`` (m)."""
    lift = np.asarray(lift, float)
    if i_to <= i_from + 1:
        return 0.0
    return float(lift[i_from + 1 : i_to].max() - lift[i_from])


def _point(value):
    return None if value is None else [float(x) for x in value]


def _error(a, b):
    return None if a is None or b is None else float(np.linalg.norm(np.asarray(a) - b))


def impact_metrics(logs: dict, spec: ImpactSpec) -> dict:
    """Metrics of one run from its logs (``t, p_WT, xn, vn, phase, gamma, f_normal``).

    ``xn`` and ``vn`` are the tool's distance to the (believed) surface and its velocity along the
    surface's local normal (relative to a moving surface) at each tick; ``f_normal`` the contact
    force along that normal; ``p_task`` (optional) the tool's position in the task's frame.
    """
    t = np.asarray(logs["t"], float)
    # Points are measured in the task's frame (the moving surface's, when it moves).
    p = np.asarray(logs.get("p_task", logs["p_WT"]), float)
    vn = np.asarray(logs["vn"], float)
    f = np.asarray(logs["f_normal"], float)
    phase = np.asarray(logs["phase"]).astype(int)
    gamma = np.asarray(logs["gamma"], float)

    height = np.asarray(logs["xn"], float)
    intervals = contact_intervals(
        t, f, spec.force_threshold, spec.min_separation, height, spec.min_lift
    )
    out = {
        "pre_contact_velocity": None,
        "pre_transition_velocity": None,
        "contact_point": None,
        "leave_point": None,
        "stop_point": None,
        "liftoff_point": None,
    }
    entered = np.flatnonzero(gamma <= spec.rho)
    if entered.size:
        out["pre_transition_velocity"] = float(vn[entered[0]])

    departure = None
    if intervals:
        first = intervals[0][0]
        out["pre_contact_velocity"] = float(vn[max(first - 1, 0)])
        out["contact_point"] = _point(p[first])
        departed = np.flatnonzero((phase == Phase.DEPARTED) & (np.arange(len(t)) >= first))
        if departed.size:
            departure = departed[0]
        last_end = intervals[-1][1]
        if last_end < len(t) - 1:
            out["liftoff_point"] = _point(p[last_end])
    if spec.leave_point is not None and departure is not None:
        out["leave_point"] = _point(p[departure])
    if spec.stop_point is not None and intervals:
        out["stop_point"] = _point(p[-1])
    kept_until = departure if departure is not None else len(t) - 1
    # What happens after the planned departure is the nominal DS's business, not the transition's.
    before = [i for i in intervals if i[0] <= kept_until]
    out["impacts"] = len(before)
    out["peak_normal_force"] = float(f[: kept_until + 1].max()) if f.size else 0.0
    kept = bool(before) and (
        before[0][1] >= kept_until or _rise(height, before[0][1], kept_until + 1) < spec.min_lift
    )
    out["stable"] = bool(len(before) == 1 and kept)
    out["contact_error"] = _error(out["contact_point"], spec.contact_point)
    out["leave_error"] = _error(out["leave_point"], spec.leave_point)
    out["stop_error"] = _error(out["stop_point"], spec.stop_point)
    return out
