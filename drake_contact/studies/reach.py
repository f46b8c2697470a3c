"""Which starts of a box can do the whole iiwa task with the tool normal to the surface.

The path a start must follow is the law's own: the nominal DS modulated by the scenario's law,
integrated kinematically at the controller's period from rest (``ideal_path``: the tool tracks the
DS one period ahead, so this is what the arm is asked to do), through the approach, the touch, the
slide to x^l (Scenario 1) or x^s (Scenario 2) and, for Scenario 1, the departure until the tool is
rho above the surface again or settled. An inelastic ideal contact: the tool is kept on the believed plane.

A start can do the task when at every point of that path, ``step`` of path length apart:

- there is an IK posture with the tool normal to the surface within the joint limits (less
  ``joint_margin``): the first is ``SolveToolIK`` seeded with ``NOMINAL_POSTURE``, as the station
  starts, each next one seeded with (and pulled toward) the previous posture;
- the arm keeps up with the DS: ``|dq_i| <= qdot_max_i dt`` between successive points, ``dt`` the
  DS's time between them (a branch switch or a near-singular posture fails this), and the joint
  velocity giving the DS's velocity with the orientation held (least norm) is within the limits.

``ReachabilityMap`` checks a cell-centred grid of the box ``initial_position +-
initial_position_range``; ``draw_start`` draws a start from the feasible part of the box
(``numpy.random.default_rng([seed, index])``, rejection with the exact check).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from drake_contact import checks as _v
from drake_contact import registry
from drake_contact.law import Phase
from drake_contact.scenario import Scenario, Setup, surface_is_flat
from drake_contact.stations.arm import TIP_FRAME, SolveToolIK

#: m: path length between the checked points.
PATH_STEP = 0.02
#: s: how long ``ideal_path`` integrates at most (the scenario's ``duration`` is a run's length;
#: here the question is whether the arm can do the task at all).
HORIZON = 60.0
#: the most rejected draws before ``draw_start`` gives up.
MAX_DRAWS = 200


@dataclass
class IdealPath:
    """The law's kinematic trajectory from a start, sampled ``step`` of path length apart."""

    t: np.ndarray  # s
    x: np.ndarray  # m, K x 3
    v: np.ndarray  # m/s, K x 3
    phase: np.ndarray  # Phase per sample
    complete: bool  # False when HORIZON ended before the task did
    time_to_contact: float | None  # s, the first sample on the surface


@dataclass
class TaskCheck:
    feasible: bool
    #: "" when feasible, else where (the start, or the law's phase) and why: "start: no IK",
    #: "FREE: no IK", "TRANSITION: too fast", ...
    reason: str
    #: the tool-tip points checked (m) and their postures (rad), up to the first failure
    points: np.ndarray
    postures: np.ndarray
    #: the largest ``|dq_i| / (qdot_max_i dt)`` and ``|qdot_i| / qdot_max_i`` met (<= 1 to pass)
    joint_speed_ratio: float
    #: s: the ideal path's touch and its end (departed rho above, or stopped), None if never
    time_to_contact: float | None = None
    task_time: float | None = None


def _unit_normal(setup: Setup) -> np.ndarray:
    scenario = setup.scenario
    if not setup.station.supports_reach or not surface_is_flat(scenario.surface):
        reach = [n for n in registry.station_names() if registry.station(n).supports_reach]
        _v.fail(
            "scenario",
            f"{scenario.name} (station {scenario.station}, {scenario.surface.shape})",
            "a scenario of station " + " or ".join(map(repr, reach)) + " on a plane",
        )
    n = np.asarray(scenario.surface.normal, float)
    return n / np.linalg.norm(n)


def ideal_path(setup: Setup, start, step: float = PATH_STEP, horizon: float = HORIZON) -> IdealPath:
    """The nominal DS modulated by the law, from rest at ``start``, Euler-integrated (velocity
    first) at ``controller.period`` for at most ``horizon``; the tool kept on the believed plane
    once it reaches it. Ends after departure once rho above the surface or settled (speed <=
    ``stop_speed``), or when STOPPED."""
    return ideal_paths(setup, [start], step, horizon)[0]


def ideal_paths(
    setup: Setup, starts, step: float = PATH_STEP, horizon: float = HORIZON
) -> list[IdealPath]:
    """``ideal_path`` of each of ``starts`` (K x 3), integrated together (the law and the nominal
    DS are vectorised)."""
    n = _unit_normal(setup)
    scenario = setup.scenario
    if scenario.contact_point is None:
        _v.fail("contact_point", None, "a point on the surface (x^c)")
    law, nominal = setup.law, setup.nominal
    rho, h = scenario.modulation.rho, scenario.controller.period
    stop_speed = scenario.modulation.stop_speed
    p0 = np.asarray(scenario.surface.point, float)
    X = np.array([_v.vector("initial_position", s, 3) for s in starts], float)
    V = np.zeros_like(X)
    K = X.shape[0]
    phase = np.full(K, int(Phase.FREE), dtype=np.int64)
    samples = [[(0.0, X[i].copy(), V[i].copy(), int(phase[i]))] for i in range(K)]
    travelled, touch = np.zeros(K), [None] * K
    active = np.ones(K, bool)
    complete = np.zeros(K, bool)
    for k in range(1, int(round(horizon / h)) + 1):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        x, v = X[idx], V[idx]
        F = nominal(x, v)
        # On the ideal plane a held contact tracks its force exactly: F_m = F_d (contact_force);
        # before contact the ideal sensor reads 0 off the plane and, on it, at least the force
        # latch's level (contact_detection = force or either latches at the ideal touch).
        m = scenario.modulation
        on_plane = (x - p0) @ n <= 0.0
        touch_force = max(m.contact_force, m.contact_detection_force)
        f_m = np.where(
            phase[idx] >= Phase.CONTACT, m.contact_force, np.where(on_plane, touch_force, 0.0)
        )
        phase[idx], ev = law.step(phase[idx], x, v, F, f_measured=f_m)
        v = v + h * np.atleast_2d(ev.acceleration)
        x = x + h * v
        xn = (x - p0) @ n
        below = xn < 0.0
        # An ideal inelastic touch on the plane the law believes in.
        x[below] -= xn[below, None] * n
        v[below] -= np.minimum(v[below] @ n, 0.0)[:, None] * n
        xn[below] = 0.0
        X[idx], V[idx] = x, v
        travelled[idx] += h * np.linalg.norm(v, axis=1)
        # After departure the nominal DS takes over: done once out of the transition region or
        # settled (its target may lie inside the region).
        settled = np.linalg.norm(v, axis=1) <= stop_speed
        p = phase[idx]
        done = ((p == Phase.DEPARTED) & ((xn >= rho) | settled)) | (p == Phase.STOPPED)
        for j, i in enumerate(idx):
            if below[j] and touch[i] is None:
                touch[i] = k * h
            if travelled[i] >= step or done[j]:
                samples[i].append((k * h, X[i].copy(), V[i].copy(), int(phase[i])))
                travelled[i] = 0.0
            if done[j]:
                complete[i], active[i] = True, False
    paths = []
    for i in range(K):
        t, Xi, Vi, P = (np.array(a) for a in zip(*samples[i], strict=True))
        paths.append(IdealPath(t, Xi, Vi, P, bool(complete[i]), touch[i]))
    return paths


class TaskChecker:
    """Checks starts of ``setup``'s task on its arm's own kinematics (its station's control
    plant)."""

    def __init__(self, setup: Setup, *, step: float = PATH_STEP, joint_margin: float = 0.0):
        self.setup = setup
        self.scenario = setup.scenario
        self.arm = setup.station.arm
        self.normal = _unit_normal(setup)
        self.step = _v.positive("step", step)
        self.joint_margin = _v.nonnegative("joint_margin", joint_margin)
        self.plant = setup.station.make_control_plant(gravity=self.scenario.gravity)
        self.context = self.plant.CreateDefaultContext()
        self.tip = self.plant.GetFrameByName(TIP_FRAME)
        self.qdot_max = np.minimum(
            -self.plant.GetVelocityLowerLimits(), self.plant.GetVelocityUpperLimits()
        )
        self.lower = self.plant.GetPositionLowerLimits() + self.joint_margin
        self.upper = self.plant.GetPositionUpperLimits() - self.joint_margin

    def _joint_velocity(self, q, v) -> np.ndarray:
        """The least-norm joint velocity giving the tool tip ``v`` with its orientation held."""
        self.plant.SetPositions(self.context, q)
        J = self.plant.CalcJacobianSpatialVelocity(
            self.context,
            JacobianWrtVariable.kV,
            self.tip,
            np.zeros(3),
            self.plant.world_frame(),
            self.plant.world_frame(),
        )
        return np.linalg.lstsq(J, np.concatenate([np.zeros(3), v]), rcond=None)[0]

    def check(self, start, path: IdealPath | None = None) -> TaskCheck:
        """Checks the task from ``start`` along ``path`` (its ``ideal_path`` by default)."""
        points, postures = [], []
        if path is None:
            if SolveToolIK(self.plant, self.arm, start, self.normal) is None:  # before the path
                n = self.plant.num_positions()
                return TaskCheck(False, "start: no IK", np.zeros((0, 3)), np.zeros((0, n)), 0.0)
            path = ideal_path(self.setup, start, self.step)
        q_prev, t_prev, worst = None, 0.0, 0.0

        times = (path.time_to_contact, float(path.t[-1]) if path.complete else None)

        def fail(reason):
            return TaskCheck(False, reason, np.array(points), np.array(postures), worst, *times)

        if not path.complete:
            return fail(f"incomplete: the task does not end within {HORIZON} s")
        for t, p, v, phase in zip(path.t, path.x, path.v, path.phase, strict=True):
            where = "start" if q_prev is None else Phase(int(phase)).name
            q = SolveToolIK(self.plant, self.arm, p, self.normal, q_prev)
            if q is None and q_prev is not None:
                # The solver can miss from one seed; the timing check below still applies.
                q = SolveToolIK(self.plant, self.arm, p, self.normal)
            if q is None:
                return fail(f"{where}: no IK")
            if np.any(q < self.lower) or np.any(q > self.upper):
                return fail(f"{where}: joint limit")
            ratio = np.max(np.abs(self._joint_velocity(q, v)) / self.qdot_max)
            if q_prev is not None:
                ratio = max(ratio, np.max(np.abs(q - q_prev) / self.qdot_max) / (t - t_prev))
            worst = max(worst, float(ratio))
            if ratio > 1.0:
                return fail(f"{where}: too fast")
            points.append(p)
            postures.append(q)
            q_prev, t_prev = q, t
        return TaskCheck(True, "", np.array(points), np.array(postures), worst, *times)


def box_of(setup: Setup) -> tuple[np.ndarray, np.ndarray]:
    """``(centre, half_widths)`` of the start box: ``initial_position +- initial_position_range``,
    checked to lie above the transition region (every start at least rho above the surface)."""
    n = _unit_normal(setup)
    scenario = setup.scenario
    centre = np.asarray(scenario.initial_position, float)
    half = np.zeros(3)
    if scenario.initial_position_range is not None:
        half = np.asarray(scenario.initial_position_range, float)
    lowest = (centre - np.asarray(scenario.surface.point, float)) @ n - np.abs(n) @ half
    if lowest < scenario.modulation.rho - 1e-12:
        _v.fail(
            "initial_position_range",
            scenario.initial_position_range,
            f"a box whose lowest start is >= rho = {scenario.modulation.rho} m above the surface "
            f"(it is {lowest:.4g} m above)",
        )
    return centre, half


def grid_points(centre, half, shape) -> tuple[list[np.ndarray], np.ndarray]:
    """A cell-centred grid of ``shape`` (nx, ny, nz) in ``centre +- half``: its axes and its
    points (nx*ny*nz x 3, x slowest)."""
    shape = [int(k) for k in shape]
    if len(shape) != 3 or min(shape) < 1:
        _v.fail("grid", shape, "three counts >= 1")
    axes = [
        c + h * ((2 * np.arange(k) + 1) / k - 1.0)
        for c, h, k in zip(centre, half, shape, strict=True)
    ]
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    return axes, np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])


def ReachabilityMap(
    setup: Setup,
    grid=(5, 9, 3),
    *,
    checker: TaskChecker | None = None,
    keep_postures: bool = False,
) -> dict:
    """Checks the whole task from every start of a cell-centred grid over the start box.

    Returns a JSON-able dict: the box, the grid axes, per point ``feasible`` and ``reason``, and
    ``share`` (the feasible fraction of the grid: the midpoint estimate of the feasible share of
    the box's volume). With ``keep_postures`` also ``postures`` (``(points, postures)`` arrays per
    feasible start, not JSON-able), the workspace samples ``DeriveLimits`` needs.
    """
    scenario = setup.scenario
    centre, half = box_of(setup)
    checker = checker or TaskChecker(setup)
    axes, points = grid_points(centre, half, grid)
    feasible, reasons, ratios, touch, end, postures = [], [], [], [], [], []
    for p, path in zip(points, ideal_paths(setup, points, checker.step), strict=True):
        result = checker.check(p, path)
        feasible.append(bool(result.feasible))
        reasons.append(result.reason)
        ratios.append(result.joint_speed_ratio)
        touch.append(result.time_to_contact)
        end.append(result.task_time)
        if keep_postures and result.feasible:
            postures.append((result.points, result.postures))
    counts: dict[str, int] = {}
    for r in reasons:
        if r:
            counts[r] = counts.get(r, 0) + 1
    out = {
        "scenario": scenario.name,
        "centre": centre.tolist(),
        "half_widths": half.tolist(),
        "surface_point": list(scenario.surface.point),
        "normal": checker.normal.tolist(),
        "contact_point": list(scenario.contact_point),
        "end_point": list(scenario.leave_point or scenario.stop_point or []),
        "step": checker.step,
        "joint_margin": checker.joint_margin,
        "grid": [len(a) for a in axes],
        "axes": [a.tolist() for a in axes],
        "points": points.tolist(),
        "feasible": feasible,
        "reasons": reasons,
        "joint_speed_ratio": ratios,
        "time_to_contact": touch,
        "task_time": end,
        "failures": counts,
        "share": float(np.mean(feasible)),
    }
    if keep_postures:
        out["postures"] = postures
    return out


def draw_start(
    setup: Setup,
    seed: int,
    index: int,
    *,
    checker: TaskChecker | None = None,
    max_draws: int = MAX_DRAWS,
) -> tuple[list[float], int]:
    """Trial ``index``'s start: uniform in the start box, redrawn until the whole task is feasible
    from it (the exact check, not the map). A function of (seed, index) alone.

    Returns ``(start, draws)``. The first draw is the one ``trials.draw_trial`` makes from the
    same generator, so a box the arm fully reaches gives today's starts. Raises ValueError naming
    ``initial_position_range`` after ``max_draws`` infeasible draws.
    """
    centre, half = box_of(setup)
    checker = checker or TaskChecker(setup)
    rng = np.random.default_rng([seed, index])
    for k in range(1, int(max_draws) + 1):
        start = centre + rng.uniform(-1.0, 1.0, 3) * half
        if checker.check(start).feasible:
            return [float(x) for x in start], k
    _v.fail(
        "initial_position_range",
        setup.scenario.initial_position_range,
        f"a box where the whole task is feasible somewhere ({max_draws} draws failed)",
    )


def with_placement(
    scenario: Scenario,
    *,
    table_height: float,
    task_x: float,
    centre,
    half_widths,
    contact_y: float = 0.0,
    end_y: float = 0.25,
) -> Scenario:
    """``scenario`` with its table top at ``z = table_height`` and its task along +y at
    ``x = task_x`` (x^c at ``contact_y``, x^l or x^s at ``end_y``), the start box ``centre +-
    half_widths``; the nominal target keeps its height above x^c. For exploring placements."""
    n = scenario.nominal
    rise = np.asarray(n.target, float)[2] - np.asarray(scenario.contact_point, float)[2]
    x_c = [task_x, contact_y, table_height]
    x_e = [task_x, end_y, table_height]
    return dataclasses.replace(
        scenario,
        surface=dataclasses.replace(
            scenario.surface, point=[scenario.surface.point[0], 0.0, table_height]
        ),
        contact_point=x_c,
        leave_point=x_e if scenario.leave_point is not None else None,
        stop_point=x_e if scenario.stop_point is not None else None,
        nominal=dataclasses.replace(n, target=[task_x, contact_y, table_height + float(rise)]),
        initial_position=[float(c) for c in centre],
        initial_position_range=[float(h) for h in half_widths],
    )


#: the most workspace postures ``DeriveLimits`` evaluates (evenly thinned beyond that).
MAX_LIMIT_SAMPLES = 1500


def DeriveLimits(checker: TaskChecker, paths: list[tuple[np.ndarray, np.ndarray]]) -> dict:
    """Proposition 1's rho and omega from the arm's limits along the normal
    (``arm_limits.ArmNormalLimits``) over the workspace postures of the feasible paths
    (``(points, postures)`` each): the tool held normal, with ``Jdot qdot`` (``held``) and without
    (``held_no_bias``), over every posture and over those inside the transition region only
    (``*_transition``: where the law brakes), and the box bound (normal row only, no bias)."""
    from drake_contact.studies.arm_limits import ArmNormalLimits

    if not paths:
        _v.fail("paths", 0, "at least one feasible start to derive the limits from")
    points = np.vstack([p for p, _ in paths])
    postures = np.vstack([q for _, q in paths])
    xn = (points - np.asarray(checker.scenario.surface.point, float)) @ checker.normal
    inside = xn <= checker.scenario.modulation.rho
    out = {}
    for key, hold, bias, where in (
        ("held", True, True, slice(None)),
        ("held_no_bias", True, False, slice(None)),
        ("held_transition", True, True, inside),
        ("held_no_bias_transition", True, False, inside),
        ("box_no_bias", False, False, slice(None)),
    ):
        samples = postures[where]
        samples = samples[:: int(np.ceil(len(samples) / MAX_LIMIT_SAMPLES))]
        limits = ArmNormalLimits(
            checker.plant,
            checker.tip,
            samples,
            checker.normal,
            hold_orientation=hold,
            include_bias=bias,
        )
        out[key] = limits.to_dict()
    return out
