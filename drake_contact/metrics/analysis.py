"""Impact analysis: metrics from logged signals (plain numpy, no Drake).

Contact is read from the tool's normal contact force at every plant step (``f_normal_plant``, N,
positive when the surface pushes the tool out), not from positions, and no rise or duration
decides anything:

* A *contact interval* is a maximal run of plant steps with ``f_normal_plant > force_floor``. A
  hydroelastic force is exactly zero without overlap; ``force_floor`` (1e-12 N) only rejects the
  solver's round-off of a zero force (see ``ImpactSpec.force_floor``). Every gap, however short or
  low, separates two intervals.
* The *slide* runs from the first touch (the first step of the first interval) to the *physical
  lift-off*: the first zero-force step after the last interval that starts before the controller
  switched to DEPARTED (after the switch the nominal DS, not the transition, moves the tool); with
  no switch, after the last interval of the run. No lift-off when that interval lasts to the end.
* ``impacts`` is the number of intervals in the slide (those starting before the switch); ``hops``
  the gaps between them (``impacts - 1``), ``hop_max_rise`` the highest the tool rose above the
  true surface in any of them; ``stable`` means exactly one interval that lasts at least until the
  switch, or to the end of the run when there is no switch (``stop``, a baseline, or a run too short
  to depart): a rebound that has not landed again by the end of the run is lost contact too. Whether
  the tool then left at x^l is ``liftoff_point`` / ``liftoff_error`` (None: it never lifted off).
* ``time_to_contact``: from the first controller tick with Gamma <= rho to the first touch;
  ``pre_contact_velocity``: vn at the plant step before the first touch (the state the first
  contact step started from); ``pre_transition_velocity``: vn at the first tick with Gamma <= rho.
* ``slide_contact_fraction``: the fraction of the slide's steps with force; ``slide_force_mean``,
  ``_min``, ``_max``: the force over the slide after ``slide_settling_time`` (0.2 s) from the touch.
* ``liftoff_point`` (the tool at the lift-off step), ``liftoff_error`` against x^l;
  ``leave_point``/``leave_error`` are the same physical lift-off on a task with x^l (kept for the
  tables); ``departure_switch_point`` is where the controller switched to DEPARTED.

Whether the arm could follow and whether the entry kept Objective 1 (``arm_metrics``,
``objective1_metrics``; ``run.RunScenario`` adds both to every run):

* ``ik_limited_fraction``: the fraction of controller ticks at which some joint of the arm was at a
  limit, so that differential IK had to scale the commanded tool velocity (its QP scales V only
  when a bound is active): a logged joint velocity at >= 99 % of its limit, or a joint within 1 %
  of one tick's travel at full speed (``0.01 h v_max``) of a position limit.
* ``max_tracking_error`` (m): the largest distance between the tool position a tick commanded
  (``x_cmd``'s ``p + h v + h^2 a / 2``) and the measured tip where the command lands (one period
  and one plant step later, from the plant-step log), over the ticks whose period the tool spends
  out of contact (``f_normal_plant`` zero: in contact the surface stops a command into it, which
  is no failure of the arm). ``tracking_error_bound = |delta| h / 2``:
  a landing error e over one period is an acceleration error ``2 e / h^2`` and a velocity error
  ``2 e / h``, so above it tracking alone can carry vn across the band ``[delta, 0]`` that Objective
  1 allows at the touch. ``arm_followed``: ``max_tracking_error <= tracking_error_bound``.
* ``entry_state``: ``[xn, vn]`` at the first tick with Gamma <= rho (heights above the believed
  plane); ``objective1_condition``: ``law.objective1_condition`` of that entry against the
  true surface (Eq 26 for an entry faster than delta); ``objective1_margin`` (m): Eq 26's height
  above the true surface (None for an entry already slower than delta).

Logs without the plant-step arrays (synthetic ones may omit them) are analysed at the controller
rate from ``t, f_normal, xn, vn, p_task``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_contact.law import ModulationParams, Phase, objective1_condition, touch_time_bound
from drake_contact.metrics import records
from drake_contact.metrics.records import (
    ArmMetrics,
    ImpactMetrics,
    Objective1Metrics,
    RunMetrics,
)
from drake_contact.metrics.signals import RunLogs

#: Keys of ``metrics.json``, in order (derived from ``metrics.records.RunMetrics``).
METRIC_KEYS = records.keys(RunMetrics)


@dataclass(frozen=True)
class ImpactSpec:
    """What the analysis needs to know of the scenario (SI units)."""

    rho: float
    contact_point: np.ndarray | None = None
    leave_point: np.ndarray | None = None
    stop_point: np.ndarray | None = None
    #: The task's points projected onto the TRUE surface (where a tool can touch, slide and leave
    #: when the surface is not where the law believes it); None where there is no such point.
    true_contact_point: np.ndarray | None = None
    true_leave_point: np.ndarray | None = None
    true_stop_point: np.ndarray | None = None
    #: N: a force above this is contact. Not a physical threshold: at the separation of a
    #: dissipative contact the solver returns a zero force as a round-off of either sign, far
    #: below this, while a real contact force, however light, is far above it.
    force_floor: float = 1e-12
    #: s: the slide force is measured this long after the first touch (the touch's transient).
    slide_settling_time: float = 0.2
    #: N: the preload the task holds (0: none). The held force is measured once it is loaded:
    #: from the first plant step within ``LOAD_BAND`` of it (``held_force``, ``load_time``).
    contact_force: float = 0.0


def contact_intervals(f_normal, force_floor: float = 0.0):
    """``[(i_start, i_end), ...]``: index ranges (inclusive) of the maximal runs of
    ``f_normal > force_floor``. No gap is merged."""
    touching = np.asarray(f_normal, float) > force_floor
    if not touching.any():
        return []
    edges = np.diff(touching.astype(int))
    starts = list(np.flatnonzero(edges == 1) + 1)
    ends = list(np.flatnonzero(edges == -1))
    if touching[0]:
        starts.insert(0, 0)
    if touching[-1]:
        ends.append(len(touching) - 1)
    return list(zip(starts, ends, strict=True))


def _point(value):
    return None if value is None else [float(x) for x in value]


def _error(a, b):
    return None if a is None or b is None else float(np.linalg.norm(np.asarray(a) - b))


def _plant_signals(logs: RunLogs):
    """``(t, f, xn, vn, p)`` at the plant's rate when logged, else at the controller's."""
    if logs.t_plant is not None:
        p = logs.p_task_plant if logs.p_task_plant is not None else logs.p_WT_plant
        signals = (logs.t_plant, logs.f_normal_plant, logs.xn_plant, logs.vn_plant, p)
    else:
        p = logs.p_task if logs.p_task is not None else logs.p_WT
        signals = (logs.t, logs.f_normal, logs.xn, logs.vn, p)
    return tuple(np.asarray(a, float) for a in signals)


def impact_metrics(logs: RunLogs, spec: ImpactSpec) -> ImpactMetrics:
    """Metrics of one run from its logs.

    Controller ticks: ``t, vn, phase, gamma`` and ``p_task`` (or ``p_WT``), the tool's position in
    the task's frame. Plant steps: ``t_plant, f_normal_plant, xn_plant, vn_plant, p_task_plant``:
    the normal contact force, the height above and the normal velocity relative to the true
    surface, and the position in the task's frame.
    """
    t = np.asarray(logs.t, float)
    p = np.asarray(logs.p_task if logs.p_task is not None else logs.p_WT, float)
    vn = np.asarray(logs.vn, float)
    phase = np.asarray(logs.phase).astype(int)
    gamma = np.asarray(logs.gamma, float)
    tp, f, xn, vnp, pp = _plant_signals(logs)

    intervals = contact_intervals(f, spec.force_floor)
    out = dict.fromkeys(records.keys(ImpactMetrics))
    entered = np.flatnonzero(gamma <= spec.rho)
    if entered.size:
        out["pre_transition_velocity"] = float(vn[entered[0]])
    if intervals:
        _contact_metrics(out, intervals, spec, t, p, phase, entered, (tp, f, xn, vnp, pp))
    else:
        out["impacts"], out["hops"], out["stable"] = 0, 0, False
        out["peak_normal_force"] = float(f.max()) if f.size else 0.0
    _task_errors(out, spec, p, intervals)
    # The lowest the tool went above the believed surface before it first touched (or in the whole
    # run without a touch): how far below that surface it searched.
    before = t < tp[intervals[0][0]] if intervals else np.ones_like(t, dtype=bool)
    if before.any():
        out["lowest_height"] = float(np.asarray(logs.xn, float)[before].min())
    held = None
    if logs.t_plant is not None:
        held = held_force(logs, spec.slide_settling_time, spec.force_floor, spec.contact_force)
        out["load_time"] = load_time(logs, spec.contact_force, spec.force_floor)
    if held is not None:
        out["held_force_mean"], out["held_force_min"] = held.mean, held.min
        out["held_force_max"] = held.max
    stopped = np.flatnonzero(phase == Phase.STOPPED)
    if spec.stop_point is not None:
        out["stopped"] = bool(stopped.size)
    if stopped.size:
        # The force held from the latch of STOPPED to the end of the run, at every plant step.
        held = np.where(f > spec.force_floor, f, 0.0)[tp >= t[stopped[0]]]
        if held.size:
            out["stop_force_min"] = float(held.min())
            out["stop_force_max"] = float(held.max())
    return ImpactMetrics(**out)


def _contact_metrics(out: dict, intervals, spec: ImpactSpec, t, p, phase, entered, plant) -> None:
    """The metrics of a run that touched (``intervals`` of contact at the plant's step): the
    slide up to the controller's switch to DEPARTED, its impacts and hops, the touch and the
    lift-off, the slide's force and the peak force."""
    tp, f, xn, vnp, pp = plant
    switch = None
    first = intervals[0][0]
    t_first = tp[first]
    departed = np.flatnonzero((phase == Phase.DEPARTED) & (t >= t_first))
    if departed.size:
        switch = departed[0]
        out["departure_switch_point"] = _point(p[switch])
    # The slide's intervals: those that start before the controller's switch.
    t_switch = t[switch] if switch is not None else np.inf
    slide = [i for i in intervals if tp[i[0]] < t_switch]
    last_end = slide[-1][1]
    out["impacts"] = len(slide)
    out["hops"] = len(slide) - 1
    if len(slide) > 1:
        out["hop_max_rise"] = float(
            max(xn[a[1] + 1 : b[0]].max() for a, b in zip(slide, slide[1:], strict=False))
        )
    out["pre_contact_velocity"] = float(vnp[max(first - 1, 0)])
    out["contact_point"] = _point(pp[first])
    if entered.size and t[entered[0]] <= t_first:
        out["time_to_contact"] = float(t_first - t[entered[0]])
    touching = f[first : last_end + 1] > spec.force_floor
    out["slide_contact_fraction"] = float(touching.mean())
    # Below the floor a force is zero (its round-off may be negative).
    force = np.where(touching, f[first : last_end + 1], 0.0)
    settled = force[tp[first : last_end + 1] >= t_first + spec.slide_settling_time]
    if settled.size:
        out["slide_force_mean"] = float(settled.mean())
        out["slide_force_min"] = float(settled.min())
        out["slide_force_max"] = float(settled.max())
    if last_end < len(tp) - 1:
        out["liftoff_point"] = _point(pp[last_end + 1])
        out["contacts_after_liftoff"] = sum(1 for a, _ in intervals if a > last_end)
    # Without a switch the contact must last to the end of the run: a rebound that does not
    # land again within the run is lost contact too.
    kept = last_end == len(tp) - 1 if switch is None else tp[last_end] >= t_switch
    out["stable"] = bool(len(slide) == 1 and kept)
    i_peak = np.searchsorted(tp, t_switch, side="right")
    out["peak_normal_force"] = float(f[:i_peak].max())


def _task_errors(out: dict, spec: ImpactSpec, p, intervals) -> None:
    """The task's points reached and their errors against the believed and the true points."""
    if spec.leave_point is not None:
        out["leave_point"] = out["liftoff_point"]
    if spec.stop_point is not None and intervals:
        out["stop_point"] = _point(p[-1])
    out["contact_error"] = _error(out["contact_point"], spec.contact_point)
    out["liftoff_error"] = _error(out["liftoff_point"], spec.leave_point)
    out["leave_error"] = out["liftoff_error"]
    out["stop_error"] = _error(out["stop_point"], spec.stop_point)
    out["contact_error_true"] = _error(out["contact_point"], spec.true_contact_point)
    out["liftoff_error_true"] = _error(out["liftoff_point"], spec.true_leave_point)
    out["stop_error_true"] = _error(out["stop_point"], spec.true_stop_point)


@dataclass(frozen=True)
class HeldForce:
    """The normal force a slide held (N): ``held_force``."""

    mean: float
    min: float
    max: float


#: A preloaded contact is loaded from the first plant step within this fraction of its preload
#: (half the held bars' 20 %, so a force still settling at the edge is not yet held).
LOAD_BAND = 0.1


def load_time(logs: RunLogs, contact_force: float, force_floor: float = 1e-12) -> float | None:
    """s: from the first touch to the first plant step whose force is within ``LOAD_BAND`` of
    ``contact_force`` (the contact loaded); None without a preload, a touch, or that step."""
    if not contact_force > 0.0:
        return None
    tp = np.asarray(logs.t_plant, float)
    f = np.asarray(logs.f_normal_plant, float)
    touching = np.flatnonzero(f > force_floor)
    if not touching.size:
        return None
    first = touching[0]
    loaded = np.flatnonzero(np.abs(f[first:] - contact_force) <= LOAD_BAND * contact_force)
    return float(tp[first + loaded[0]] - tp[first]) if loaded.size else None


def held_force(
    logs: RunLogs, settling: float = 0.2, force_floor: float = 1e-12, contact_force: float = 0.0
) -> HeldForce | None:
    """The normal force the slide held, ``HeldForce`` (N), over the plant steps from ``settling``
    s after the first touch, or from the contact loaded when later (``load_time``, with a
    ``contact_force``), to the controller's switch to DEPARTED (the end of the run without one),
    zero-force steps included; None without a touch, a loaded contact or with a shorter slide.

    ``slide_force_*`` run to the physical lift-off, so they include the loading and the
    unloading that the touch and the departure make; this is the force while the law holds it.
    """
    tp = np.asarray(logs.t_plant, float)
    f = np.asarray(logs.f_normal_plant, float)
    touching = np.flatnonzero(f > force_floor)
    if not touching.size:
        return None
    t, phase = np.asarray(logs.t, float), np.asarray(logs.phase).astype(int)
    t_first = tp[touching[0]]
    start = t_first + settling
    if contact_force > 0.0:
        loading = load_time(logs, contact_force, force_floor)
        if loading is None:
            return None
        start = max(start, t_first + loading)
    departed = np.flatnonzero((phase == Phase.DEPARTED) & (t >= t_first))
    t_switch = t[departed[0]] if departed.size else np.inf
    held = np.where(f > force_floor, f, 0.0)[(tp >= start) & (tp < t_switch)]
    if not held.size:
        return None
    return HeldForce(float(held.mean()), float(held.min()), float(held.max()))


#: ``arm_metrics``: a joint at this fraction of its velocity limit is at the limit.
VELOCITY_LIMIT_FRACTION = 0.99
#: ``arm_metrics``: a joint within this fraction of one tick's full-speed travel of a position limit.
POSITION_LIMIT_FRACTION = 0.01


def arm_metrics(
    logs: RunLogs,
    delta: float,
    q_lower=None,
    q_upper=None,
    v_limit=None,
    joints=None,
    force_floor: float = 1e-12,
) -> ArmMetrics:
    """``ik_limited_fraction``, ``max_tracking_error``, ``tracking_error_bound`` and
    ``arm_followed`` of one run (module docstring), from ``t``, ``x_cmd``, ``state`` and the
    plant-step ``t_plant``, ``p_WT_plant``. ``joints``: the state's position indices of the arm
    whose ``q_lower``, ``q_upper``, ``v_limit`` (rad, rad/s) are given (all positions when None);
    without limits ``ik_limited_fraction`` is None. Python after the run, never a tick."""
    t = np.asarray(logs.t, float)
    out = dict.fromkeys(records.keys(ArmMetrics))
    if len(t) < 2:
        return ArmMetrics(**out)
    h = float(t[1] - t[0])
    out["tracking_error_bound"] = abs(delta) * h / 2.0
    if v_limit is not None:
        state = np.asarray(logs.state, float)
        n = state.shape[1] // 2
        idx = np.arange(n) if joints is None else np.asarray(joints, int)
        q, v = state[:, idx], state[:, n + idx]
        v_limit = np.abs(np.asarray(v_limit, float))
        at_speed = np.abs(v) >= VELOCITY_LIMIT_FRACTION * v_limit
        reach = POSITION_LIMIT_FRACTION * h * v_limit
        at_stop = (q - np.asarray(q_lower, float) <= reach) | (
            np.asarray(q_upper, float) - q <= reach
        )
        out["ik_limited_fraction"] = float((at_speed | at_stop).any(axis=1).mean())
    if logs.t_plant is not None and logs.x_cmd is not None:
        tp = np.asarray(logs.t_plant, float)
        dt = float(tp[1] - tp[0]) if len(tp) > 1 else 0.0
        p_cmd = np.asarray(logs.x_cmd, float)
        p_cmd = p_cmd[:, : p_cmd.shape[1] // 2]
        land = np.searchsorted(tp, t + h + dt - 0.25 * dt)
        ok = land < len(tp)
        if logs.f_normal_plant is not None:
            # Only ticks whose period the tool spends free: in contact the surface, not the arm,
            # stops a command into it.
            f = np.asarray(logs.f_normal_plant, float)
            touching = np.concatenate([[0], np.cumsum(f > force_floor)])
            start = np.searchsorted(tp, t - 0.25 * dt)
            end = np.minimum(land, len(tp) - 1) + 1
            ok &= touching[end] == touching[start]
        if ok.any():
            err = np.linalg.norm(np.asarray(logs.p_WT_plant, float)[land[ok]] - p_cmd[ok], axis=1)
            out["max_tracking_error"] = float(err.max())
            out["arm_followed"] = bool(out["max_tracking_error"] <= out["tracking_error_bound"])
    return ArmMetrics(**out)


def objective1_metrics(
    logs: RunLogs, params: ModulationParams, eta: float = 0.0
) -> Objective1Metrics:
    """``entry_state``, ``objective1_condition``, ``objective1_margin``, ``entry_omega`` and
    ``touch_time_bound`` (module docstring): the entry at the first tick with Gamma <= rho with
    the omega that tick latched (``logs.omega``; ``params.omega`` in logs without it), checked
    against the true surface at ``eta`` (m, its height above the believed plane: the scenario's
    ``surface_offset``); ``entry_omegas``: the omega latched at every entry (a tick that leaves
    FREE)."""
    out = dict.fromkeys(records.keys(Objective1Metrics))
    gamma = np.asarray(logs.gamma, float)
    entered = np.flatnonzero(gamma <= params.rho)
    if not entered.size:
        return Objective1Metrics(**out)
    k = entered[0]
    xn0, vn0 = float(logs.xn[k]), float(logs.vn[k])
    omega = np.full(gamma.shape, params.omega) if logs.omega is None else logs.omega
    omega = np.asarray(omega, float)
    check = objective1_condition(xn0, vn0, params, eta, omega=float(omega[k]))
    out["entry_state"] = [xn0, vn0]
    out["objective1_condition"] = check.holds
    out["objective1_margin"] = check.margin
    out["entry_omega"] = float(omega[k])
    if logs.phase is not None:
        phase = np.asarray(logs.phase).astype(int)
        left_free = np.flatnonzero((phase[1:] != Phase.FREE) & (phase[:-1] == Phase.FREE)) + 1
        if phase[0] != Phase.FREE:
            left_free = np.concatenate([[0], left_free])
        out["entry_omegas"] = [float(omega[i]) for i in left_free]
    if not params.elastic:
        out["touch_time_bound"] = touch_time_bound(xn0, vn0, eta, params, omega=float(omega[k]))
    return Objective1Metrics(**out)
