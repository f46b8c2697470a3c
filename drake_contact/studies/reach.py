"""Which starts of a box can do the whole task of an arm station (``supports_reach``) with the tool
normal to the surface.

The path a start must follow is the law's own (``studies.ideal_path``).

A start can do the task when at every point of that path, ``step`` of path length apart:

- there is an IK posture with the tool normal to the surface within the joint limits (less
  ``joint_margin``): the first is ``SolveToolNormalIK`` seeded with the arm's nominal posture, as the station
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
from drake_contact.law import Phase
from drake_contact.scenario import Scenario, Setup
from drake_contact.stations.arm import TIP_FRAME, SolveToolNormalIK
from drake_contact.studies.ideal_path import (
    HORIZON,
    PATH_STEP,
    IdealPath,
    ideal_path,
    ideal_paths,
    unit_normal,
)

#: the most rejected draws before ``draw_start`` gives up.
MAX_DRAWS = 200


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


class TaskChecker:
    """Checks starts of ``setup``'s task on its arm's own kinematics (its station's control
    plant)."""

    def __init__(self, setup: Setup, *, step: float = PATH_STEP, joint_margin: float = 0.0):
        self.setup = setup
        self.scenario = setup.scenario
        self.arm = setup.station.arm
        self.normal = unit_normal(setup)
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
            if (
                SolveToolNormalIK(self.plant, self.arm, start, self.normal) is None
            ):  # before the path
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
            q = SolveToolNormalIK(self.plant, self.arm, p, self.normal, q_prev)
            if q is None and q_prev is not None:
                # The solver can miss from one seed; the timing check below still applies.
                q = SolveToolNormalIK(self.plant, self.arm, p, self.normal)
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

    def check_on_true_surface(self, start, surface_offset: float) -> TaskCheck:
        """``check`` of the task on a true surface ``surface_offset`` (eta, m) along the normal
        from the believed one: the start must lie above it, and the path is the law's ideal path
        from ``start - eta n`` moved by ``eta n`` (the law anchors its task on the surface it
        touches, so the slide and the departure run on the true surface)."""
        if surface_offset == 0.0:
            return self.check(start)
        start = np.asarray(start, float)
        shift = surface_offset * self.normal
        point = np.asarray(self.scenario.surface.point, float)
        if not (start - point - shift) @ self.normal > 0.0:
            n = self.plant.num_positions()
            return TaskCheck(
                False, "start: below the true surface", np.zeros((0, 3)), np.zeros((0, n)), 0.0
            )
        if SolveToolNormalIK(self.plant, self.arm, start, self.normal) is None:
            n = self.plant.num_positions()
            return TaskCheck(False, "start: no IK", np.zeros((0, 3)), np.zeros((0, n)), 0.0)
        path = ideal_path(self.setup, start - shift, self.step)
        return self.check(start, dataclasses.replace(path, x=path.x + shift))


def box_of(setup: Setup) -> tuple[np.ndarray, np.ndarray]:
    """``(centre, half_widths)`` of the start box: ``initial_position +- initial_position_range``,
    checked to lie above the transition region (every start at least rho above the surface)."""
    n = unit_normal(setup)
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


@dataclass
class ReachMap:
    """``ReachabilityMap``'s result: the box, its grid, per start ``feasible`` and ``reason`` (and
    the joint speed ratio met, the ideal path's touch and end), the failures by reason, and
    ``share``, the feasible fraction of the grid (the midpoint estimate of the feasible share of
    the box's volume). ``postures`` (the feasible starts' ``(points, postures)``, not JSON) and
    ``limits`` (``DeriveLimits`` of them) when asked for; ``as_json`` is ``reach.json``."""

    scenario: str
    centre: list
    half_widths: list
    surface_point: list
    normal: list
    contact_point: list
    end_point: list
    step: float
    joint_margin: float
    grid: list
    axes: list
    points: list
    feasible: list
    reasons: list
    joint_speed_ratio: list
    time_to_contact: list
    task_time: list
    failures: dict
    share: float
    postures: list | None = None
    limits: dict | None = None

    def as_json(self) -> dict:
        out = {k: v for k, v in dataclasses.asdict(self).items() if k != "postures"}
        if self.limits is None:
            out.pop("limits")
        return out


def ReachabilityMap(
    setup: Setup,
    grid=(5, 9, 3),
    *,
    checker: TaskChecker | None = None,
    keep_postures: bool = False,
) -> ReachMap:
    """Checks the whole task from every start of a cell-centred grid over the start box
    (``ReachMap``). With ``keep_postures`` also ``postures``, the workspace samples
    ``DeriveLimits`` needs."""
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
    return ReachMap(
        scenario=scenario.name,
        centre=centre.tolist(),
        half_widths=half.tolist(),
        surface_point=list(scenario.surface.point),
        normal=checker.normal.tolist(),
        contact_point=list(scenario.contact_point),
        end_point=list(scenario.leave_point or scenario.stop_point or []),
        step=checker.step,
        joint_margin=checker.joint_margin,
        grid=[len(a) for a in axes],
        axes=[a.tolist() for a in axes],
        points=points.tolist(),
        feasible=feasible,
        reasons=reasons,
        joint_speed_ratio=ratios,
        time_to_contact=touch,
        task_time=end,
        failures=counts,
        share=float(np.mean(feasible)),
        postures=postures if keep_postures else None,
    )


def draw_start(
    setup: Setup,
    seed: int,
    index: int,
    *,
    checker: TaskChecker | None = None,
    max_draws: int = MAX_DRAWS,
    surface_offset: float = 0.0,
    stream: tuple[int, ...] = (),
) -> tuple[list[float], int]:
    """Trial ``index``'s start: uniform in the start box, redrawn until the whole task is feasible
    from it (the exact check, not the map) on the true surface, ``surface_offset`` (eta, m) along
    the normal from the believed one. A function of (seed, index) and eta alone (and ``stream``:
    another stream of the trial's seed, for a start its run refused, ``trials.redrawn``).

    Returns ``(start, draws)``. The first draw is the one ``trials.draw_trial`` makes from the
    same generator, so a box the arm fully reaches gives the plain draw's starts. Raises
    ValueError naming ``initial_position_range`` after ``max_draws`` infeasible draws.
    """
    centre, half = box_of(setup)
    checker = checker or TaskChecker(setup)
    rng = np.random.default_rng([seed, index, *stream])
    for k in range(1, int(max_draws) + 1):
        start = centre + rng.uniform(-1.0, 1.0, 3) * half
        if checker.check_on_true_surface(start, surface_offset).feasible:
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
