"""The reachability check of the iiwa task: the law's path, postures by forward kinematics, the
start box, the map's share and the sampler's determinism (small grids: each start costs an IK)."""

import dataclasses

import numpy as np
import pytest

from drake_contact.law import Phase
from drake_contact.scenario import load_setup, resolve
from drake_contact.studies.reach import (
    ReachabilityMap,
    TaskChecker,
    draw_start,
    ideal_path,
    with_placement,
)
from drake_contact.studies.trials import draw_trial


def varied(setup, **changes):
    """``setup``'s scenario with ``changes``, resolved (a Setup of its own)."""
    return resolve(dataclasses.replace(setup.scenario, **changes))


@pytest.fixture(scope="module")
def leave():
    return load_setup("leave")


@pytest.fixture(scope="module")
def checker(leave):
    return TaskChecker(leave)


@pytest.fixture(scope="module")
def nominal_check(checker, leave):
    return checker.check(leave.scenario.initial_position)


def test_ideal_path_does_the_whole_task(leave):
    s = leave.scenario
    path = ideal_path(leave, s.initial_position)
    n, p0, rho = np.array([0.0, 0.0, 1.0]), np.array(s.surface.point), s.modulation.rho
    np.testing.assert_array_equal(path.x[0], s.initial_position)
    np.testing.assert_array_equal(path.v[0], np.zeros(3))
    assert path.complete
    # The phases only move forward and the path touches, slides and departs.
    assert np.all(np.diff(path.phase) >= 0)
    assert {Phase.CONTACT, Phase.DEPARTED} <= set(path.phase.tolist())
    xn = (path.x - p0) @ n
    assert np.min(xn) == pytest.approx(0.0, abs=1e-12)
    assert xn[-1] >= rho or np.linalg.norm(path.v[-1]) <= s.modulation.stop_speed
    # Samples are a path length of step apart: a chord is no longer than its arc (+ one tick).
    chord = np.linalg.norm(np.diff(path.x, axis=0), axis=1)
    tick = s.controller.period * np.max(np.linalg.norm(path.v, axis=1))
    assert np.all(chord <= 0.02 + tick + 1e-12)


def test_postures_put_the_tool_on_the_path_normal_to_the_surface(checker, nominal_check):
    assert nominal_check.feasible, nominal_check.reason
    plant, tip, context = checker.plant, checker.tip, checker.plant.CreateDefaultContext()
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    for p, q in zip(nominal_check.points, nominal_check.postures, strict=True):
        assert np.all(q >= lower) and np.all(q <= upper)
        plant.SetPositions(context, q)
        X = tip.CalcPoseInWorld(context)
        np.testing.assert_allclose(X.translation(), p, atol=1e-6)
        # The tool's +z points into the surface (along -normal).
        z_tool = X.rotation().matrix()[:, 2]
        assert np.arccos(np.clip(-z_tool @ checker.normal, -1, 1)) < 1e-3
    assert 0.0 < nominal_check.joint_speed_ratio <= 1.0


def test_joint_steps_are_within_the_speed_limits(checker, leave, nominal_check):
    """Recomputed from the postures and the path's timing: each step fits in its dt."""
    path = ideal_path(leave, leave.scenario.initial_position)
    dq = np.abs(np.diff(nominal_check.postures, axis=0)) / checker.qdot_max
    dt = np.diff(path.t)
    assert np.all(dq.max(axis=1) <= dt + 1e-12)


def test_an_unreachable_start_fails_at_the_start(checker):
    result = checker.check([1.6, 0.0, 0.6])
    assert not result.feasible and result.reason == "start: no IK"
    assert len(result.postures) == 0


def test_a_box_dipping_into_the_transition_region_is_named(leave):
    deep = varied(leave, initial_position_range=[0.0, 0.0, 0.2])
    with pytest.raises(ValueError, match="initial_position_range"):
        ReachabilityMap(deep, (1, 1, 1))


@pytest.fixture(scope="module")
def strip(leave):
    """Starts along x at the nominal start's y and z, from inside to outside the arm's reach."""
    return varied(
        leave, initial_position=[0.75, -0.35, 0.6], initial_position_range=[0.45, 0.0, 0.0]
    )


def test_map_share_is_the_feasible_fraction(strip, checker):
    result = ReachabilityMap(strip, (3, 1, 1), checker=checker)
    xs = [p[0] for p in result.points]
    np.testing.assert_allclose(xs, [0.45, 0.75, 1.05])
    assert result.share == pytest.approx(np.mean(result.feasible))
    assert result.feasible[0] and not result.feasible[-1]
    assert sum(result.failures.values()) == result.feasible.count(False)


@pytest.mark.slow
def test_draw_start_is_deterministic_feasible_and_in_the_box(strip, checker):
    s = strip.scenario
    centre, half = np.array(s.initial_position), np.array(s.initial_position_range)
    for index in range(1):
        start, draws = draw_start(strip, 5, index, checker=checker)
        again, draws_again = draw_start(strip, 5, index, checker=checker)
        assert (start, draws) == (again, draws_again)
        assert np.all(np.abs(np.array(start) - centre) <= half + 1e-12)
        assert checker.check(start).feasible
        if draws == 1:  # the campaign's own first draw from the same generator
            np.testing.assert_array_equal(start, draw_trial(strip, 5, index)[0])


def test_with_placement_moves_the_task_together(leave):
    s = leave.scenario
    moved = with_placement(
        s, table_height=0.1, task_x=0.5, centre=[0.47, 0.0, 0.4], half_widths=[0.2, 0.4, 0.1]
    )
    assert moved.surface.point[2] == 0.1
    assert moved.contact_point == [0.5, 0.0, 0.1] and moved.leave_point == [0.5, 0.25, 0.1]
    # The nominal target keeps its height above x^c.
    rise = s.nominal.target[2] - s.contact_point[2]
    assert moved.nominal.target[2] - moved.contact_point[2] == pytest.approx(rise)


def test_cli_writes_the_map_and_the_derived_limits(tmp_path, capsys):
    import json

    from drake_contact.cli import main

    assert main(["reach", "leave", "--grid", "1,1,1", "--output-dir", str(tmp_path)]) == 0
    result = json.loads((tmp_path / "reach.json").read_text())
    assert result["points"] == [load_setup("leave").scenario.initial_position]
    assert result["share"] == 1.0 and result["feasible"] == [True]
    held = result["limits"]["held"]
    assert held["rho"] == pytest.approx(3 * held["vn_max"] ** 2 / held["an_max"])
    # Holding the tool normal can only lower the normal speed the arm reaches.
    assert held["vn_max"] <= result["limits"]["box_no_bias"]["vn_max"]
    assert (tmp_path / "reach.png").stat().st_size > 0
    assert main(["reach", "leave", "--set", "initial_position_range=[0, 0, 0.2]"]) == 2
    assert "initial_position_range" in capsys.readouterr().err


@pytest.mark.slow
def test_a_feasible_draw_campaign_uses_draw_start(strip, checker):
    # initial_position_draw: feasible makes campaign.draw_trial return draw_start's start (the
    # same generator, redrawn until the whole task is feasible), other draws unchanged.
    feasible = varied(strip, initial_position_draw="feasible")
    for index in range(2):
        start, offset, overrides = draw_trial(feasible, 5, index, checker)
        assert start == draw_start(feasible, 5, index, checker=checker)[0]
        assert checker.check(start).feasible
        assert (offset, overrides) == draw_trial(strip, 5, index)[1:]


def test_proposition1_limits_give_rho_and_omega_and_are_recorded():
    # leave.yaml states the arm's normal limits (`drake-contact reach leave`); rho and omega are
    # Proposition 1's closed form of them, and the dumped scenario re-derives the same values.
    from drake_contact.law import proposition1
    from drake_contact.scenario import apply_overrides

    s = load_setup("leave").scenario
    vn_max, an_max = s.modulation.normal_limits
    assert (s.modulation.rho, s.modulation.omega) == pytest.approx(
        (3 * vn_max**2 / an_max, an_max / (3 * vn_max))
    )
    assert (s.modulation.rho, s.modulation.omega) == proposition1(vn_max, an_max)
    again = apply_overrides(s, ["duration=1.0"])
    assert (again.modulation.rho, again.modulation.omega) == (s.modulation.rho, s.modulation.omega)
    # Proposition 1's rho omega is vn_max: the fastest entry Eq 26 can bring to delta.
    assert s.modulation.rho * s.modulation.omega == pytest.approx(vn_max)
    with pytest.raises(ValueError, match="modulation.normal_limits"):
        load_setup("leave", overrides=["modulation.normal_limits=[-0.2, 1.0]"])


@pytest.mark.slow
def test_on_an_uncertain_table_each_start_is_drawn_for_the_trials_true_table():
    """table2: a trial draws eta first, then a start whose whole task is feasible on its true
    table: above it, and the law's path moved onto it reachable. A start below the true table is
    refused whatever the arm can reach; eta = 0 is the plain check."""
    setup = load_setup("table2")
    checker = TaskChecker(setup)
    s = setup.scenario
    n, p0 = np.array([0.0, 0.0, 1.0]), np.array(s.surface.point)
    low = np.array(s.initial_position) - np.array([0.0, 0.0, s.initial_position_range[2]])
    eta = (low - p0) @ n + 0.01  # the true table 10 mm above the lowest start
    refused = checker.check_on_true_surface(low, eta)
    assert not refused.feasible and refused.reason == "start: below the true surface"
    plain = checker.check(s.initial_position)
    same = checker.check_on_true_surface(s.initial_position, 0.0)
    np.testing.assert_array_equal(same.postures, plain.postures)
    for index in range(4):
        position, offset, _ = draw_trial(setup, 0, index, checker)
        assert (np.asarray(position) - p0) @ n > offset  # above the trial's true table
        assert checker.check_on_true_surface(position, offset).feasible
