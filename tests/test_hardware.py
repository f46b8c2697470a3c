"""The controller on a robot over LCM (``drake_contact.hardware``), tested without one: both sides in
one process in lockstep (deterministic), the two processes over UDP multicast, and one
fault-injection test per safety rule, each with the rule relaxed to show what it prevents."""

from __future__ import annotations

import numpy as np
import pytest
from drake import lcmt_iiwa_command

from drake_contact.hardware.lockstep import RunLockstep, lockstep_truth
from drake_contact.hardware.robot import robot_start_posture
from drake_contact.hardware.safety import EXT_TORQUE_SCALE, StartRefusedError
from drake_contact.scenario import load_setup

#: The driver's own start guard (drake-iiwa-driver's ``--start_command_guard`` default, s).
DRIVER_START_GUARD = 0.25

#: Each scenario's task, short enough for the suite: its duration bounds the run (the station's
#: task ends by then: ``run.ending``), and uncertain's table is 0.1 m above the believed one.
PHYSICS = {
    "leave": ["duration=8.6"],
    "stop": ["duration=10.2"],
    "uncertain": ["surface_offset=0.1", "duration=10.1"],
    "fender": ["duration=25"],
}


def _commands(run):
    """``(robot time, lcmt_iiwa_command)`` of every command the link carried."""
    return [(t, lcmt_iiwa_command.decode(b)) for t, b in run.link.commands]


@pytest.fixture(scope="module")
def lockstep_runs():
    return {}


def _physics_run(name, lockstep_runs):
    if name not in lockstep_runs:
        setup = load_setup(name, overrides=PHYSICS[name])
        run = RunLockstep(setup)
        lockstep_runs[name] = (setup, run, lockstep_truth(run, setup))
    return lockstep_runs[name]


def _assert_physics_bars(setup, m):
    """The station's bars (the issue's), on a lockstep run's truth ``m``."""
    scenario = setup.scenario
    assert m.impacts == 1 and m.hops == 0 and m.stable
    assert abs(m.pre_contact_velocity) <= abs(scenario.modulation.delta)
    F_d = scenario.modulation.contact_force
    assert 0.8 * F_d <= m.held_force_min <= m.held_force_max <= 1.2 * F_d
    if scenario.stop_point is not None:
        assert m.stopped and m.stop_error_true <= 2e-3
    else:
        assert m.liftoff_error_true <= 5e-3


@pytest.mark.parametrize("name", list(PHYSICS))
def test_the_lcm_coupled_run_meets_the_stations_physics_bars(name, lockstep_runs):
    """At every plant step of the robot side, against the true surface: one impact at no more
    than |delta|, the preload held within 20 %, lift-off within 5 mm of x^l (stop within 2 mm of
    x^s), the controller's commands one status late over LCM."""
    setup, run, m = _physics_run(name, lockstep_runs)
    assert run.loop.log.end_reason == "duration"
    _assert_physics_bars(setup, m)


def _on_drakes_driver(tmp_path, name, closes_on, overrides=()):
    """``name`` with Drake's own ``IiwaDriver`` on the robot side (a scenario file, as a lab
    writes it) and the controller closing on ``closes_on``."""
    path = tmp_path / f"{name}_drake_driver.yaml"
    path.write_text(
        f"base: {name}\nmodel_drivers:\n  iiwa14: !IiwaDriver\n"
        "    hand_model_name: contact_tool\n    control_mode: position_and_torque\n"
        "    lcm_bus: default\n    lcm_status_period: 0.005\n"
    )
    return load_setup(
        None, path, overrides=[*PHYSICS[name], f"hardware.closes_on={closes_on}", *overrides]
    )


#: On Drake's driver the force row is designed on its servo (``stations.servo``): leave's and
#: stop's design range (tips up to 1e9 Pa) is refused at their 10 mm/s touch there
#: (``test_on_drakes_driver_the_row_is_designed_on_its_servo``), so those two are designed for
#: the tool they have; the fender's slow touch and uncertain's own design hold as written.
OWN_TOOL = {"leave": ["force_design.contacts=null"], "stop": ["force_design.contacts=null"]}


@pytest.mark.slow
@pytest.mark.parametrize("name", ["leave", "stop", "fender", "uncertain"])
def test_on_drakes_iiwa_driver_the_controller_closing_on_its_commands_meets_the_bars(
    tmp_path, name
):
    """A position servo (Drake's ``IiwaDriver``: a PD on the commanded position, as FRI's
    position mode) tracks the commands: closing on its own last command (``hardware.closes_on:
    commanded``) the DS integrates its reference, the force row designed on that servo, and the
    arm follows it to the station's bars."""
    setup = _on_drakes_driver(tmp_path, name, "commanded", OWN_TOOL.get(name, ()))
    run = RunLockstep(setup)
    assert run.loop.log.end_reason == "duration"
    _assert_physics_bars(setup, lockstep_truth(run, setup))


def test_on_drakes_driver_the_row_is_designed_on_its_servo(tmp_path):
    """Closed on its commands on Drake's ``IiwaDriver``, the scenario's force row is designed on
    that driver's servo at the tool (its gains, the arm's mass along the normal): other gains
    than the station's; a touch its lag presses past the peak bound is refused naming delta."""
    from drake_contact.stations.iiwa import IiwaPositionServo

    on_servo = _on_drakes_driver(tmp_path, "uncertain", "commanded").scenario
    station = load_setup("uncertain", overrides=PHYSICS["uncertain"]).scenario
    assert on_servo.modulation.force_gain < station.modulation.force_gain
    servo = IiwaPositionServo(on_servo, np.array(on_servo.contact_point), np.array([0, 0, 1.0]))
    assert servo is not None and 20.0 < np.sqrt(servo.stiffness / servo.mass) < 45.0
    assert (
        IiwaPositionServo(station, np.array(station.contact_point), np.array([0, 0, 1.0])) is None
    )
    with pytest.raises(
        ValueError, match=r"^modulation\.delta = -0\.01 is invalid: allowed >= -0\.00"
    ):
        _on_drakes_driver(tmp_path, "leave", "commanded")


@pytest.mark.slow
@pytest.mark.parametrize("name", ["leave", "uncertain"])
def test_on_the_stations_servo_closing_on_the_commands_meets_the_bars_too(name):
    """The station's servo realizes each command from its status, so either state holds it."""
    setup = load_setup(name, overrides=[*PHYSICS[name], "hardware.closes_on=commanded"])
    run = RunLockstep(setup)
    assert run.loop.log.end_reason == "duration"
    _assert_physics_bars(setup, lockstep_truth(run, setup))


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="closed on the measured state, on Drake's IiwaDriver (a PD on the commanded position) "
    "the arm does not follow the DS, whose command is re-anchored to the measured state every "
    "tick: measured 0 impacts in leave's 8.6 s (DiffIK 'stuck' from 2.5 s)",
)
def test_on_drakes_iiwa_driver_the_controller_closing_on_the_measured_state_meets_the_bars(
    tmp_path,
):
    setup = _on_drakes_driver(tmp_path, "leave", "measured")
    run = RunLockstep(setup)
    _assert_physics_bars(setup, lockstep_truth(run, setup))


def test_the_lockstep_run_is_deterministic():
    setup = load_setup("leave", overrides=["duration=0.6", "hardware.safety.start_guard=0.3"])
    a, b = RunLockstep(setup), RunLockstep(setup)
    assert len(a.loop.log.rows) == len(b.loop.log.rows) > 50
    for ra, rb in zip(a.loop.log.rows, b.loop.log.rows, strict=True):
        for key in ("q", "v", "q_sent", "tau_sent", "x_cmd", "F_T_W_sensed"):
            np.testing.assert_array_equal(ra[key], rb[key])
    assert [c for _, c in a.link.commands] == [c for _, c in b.link.commands]


def test_the_lcm_coupled_leave_is_the_stations_one_status_late(lockstep_runs):
    """The issue's target, as a regression guard on the comparison: the touch speed within 5 %
    and the contact and lift-off points within 2 mm of the simulated station's."""
    from drake_contact.run import RunScenario

    setup, _, m = _physics_run("leave", lockstep_runs)
    station = RunScenario(setup).metrics
    assert m.pre_contact_velocity == pytest.approx(station.pre_contact_velocity, rel=0.05)
    assert np.linalg.norm(np.subtract(m.contact_point, station.contact_point)) <= 2e-3
    assert np.linalg.norm(np.subtract(m.liftoff_point, station.liftoff_point)) <= 2e-3


# ---- safety rules, each by injecting its fault ---------------------------------------------


def _short(*overrides):
    return load_setup(
        "leave", overrides=["duration=0.3", "hardware.safety.start_guard=0.3", *overrides]
    )


def test_the_start_check_holds_the_start_axis_whatever_is_allocated_after():
    """The start's tool axis is the loop's own copy: pydrake's ``RotationMatrix.col`` is a view
    that does not keep its rotation alive, so an axis kept as one reads whatever the freed memory
    later holds (a full suite once refused fender's start with its axis read as zeros, 90 deg)."""
    from pydrake.lcm import DrakeLcm
    from pydrake.math import RotationMatrix

    from drake_contact.hardware.loop import ControllerLoop
    from drake_contact.stations.arm import start_normal

    view = RotationMatrix.MakeXRotation(0.3).col(2)
    assert not view.flags.owndata and view.base is None  # the pydrake behaviour guarded against
    setup = _short()
    loop = ControllerLoop(setup, DrakeLcm("memq://start_axis"))
    z = loop._z_start
    assert z.flags.owndata or z.base is not None  # its memory owned, or kept alive by its owner
    churn = [RotationMatrix.MakeYRotation(0.1 * i) for i in range(2000)]
    np.testing.assert_allclose(z, -start_normal(setup), atol=1e-12)
    distance, angle = loop._tool_offset(loop._q_start)
    assert distance < 1e-6 and angle < 1e-3
    del churn


@pytest.mark.parametrize("guard", [0.3, 0.01])
def test_nothing_is_sent_before_the_first_status_nor_within_the_guard(guard):
    """With the rule (``start_guard`` above the driver's own 0.25 s) the first command leaves
    after it; relaxed, it would leave within it and the real driver would abort."""
    run = RunLockstep(_short(f"hardware.safety.start_guard={guard}"))
    first_status = run.loop._first  # the robot time the first status reached the controller
    first_command = min(t for t, _ in run.link.commands)
    assert first_command >= first_status
    if guard >= DRIVER_START_GUARD:
        assert first_command - first_status >= DRIVER_START_GUARD
    else:
        assert first_command - first_status < DRIVER_START_GUARD


def test_a_start_that_is_not_the_scenarios_is_refused_in_one_line():
    setup = _short("hardware.robot_start=[0.45, -0.32, 0.6]")  # 30 mm off the start
    with pytest.raises(StartRefusedError, match=r"30\.0 mm .*allowed 5 mm"):
        RunLockstep(setup)
    # Relaxed, the same start is taken as the task's.
    run = RunLockstep(
        _short("hardware.robot_start=[0.45, -0.32, 0.6]", "hardware.safety.start_tolerance=0.05")
    )
    assert run.loop.log.rows


def _approach(speed):
    """A lockstep run from a robot start off the scenario's, approached at ``speed`` (rad/s):
    ``(setup, run, the approach's commanded postures)``; it approached, then the task started."""
    setup = _short(
        "hardware.robot_start=[0.45, -0.33, 0.6]", "hardware.safety.approach=true",
        f"hardware.safety.approach_speed={speed}", "duration=0.05",
    )  # fmt: skip
    run = RunLockstep(setup)
    log = run.loop.log
    assert log.approach_steps > 0 and log.rows
    return setup, run, np.array([c.joint_position for _, c in _commands(run)])[: log.approach_steps]


def test_an_asked_approach_moves_to_the_start_within_its_speed():
    setup, run, q = _approach(0.2)
    log = run.loop.log
    steps = np.abs(np.diff(q, axis=0)).max()
    assert steps <= 0.2 * run.loop.h + 1e-12
    distance, _ = run.loop._tool_offset(log.rows[0]["q"])
    assert distance <= setup.scenario.hardware.safety.start_tolerance


def test_an_approach_faster_than_the_joints_is_sent_within_their_limits():
    # approach_speed is the user's bound; the joints' velocity limits still bound every step
    setup, run, sent = _approach(1000.0)
    v_limit = setup.station.make_control_plant().GetVelocityUpperLimits()
    bound = setup.scenario.hardware.safety.joint_velocity_fraction * v_limit * run.loop.h
    # from the posture the robot starts at rest in (measured there within 1e-6 rad)
    q = np.vstack([robot_start_posture(setup), sent])
    assert np.all(np.abs(np.diff(q, axis=0)) <= bound + 1e-6)


def _inject(change):
    def fault(loop):
        if loop._k == 20:
            q, tau = loop.pending
            loop.pending = change(np.array(q), np.array(tau))

    return fault


def test_the_commanded_joint_step_is_bounded_and_reported():
    setup = _short()
    run = RunLockstep(
        setup, fault=_inject(lambda q, tau: (q + np.array([0.5, 0, 0, 0, 0, 0, 0]), tau))
    )
    rows = run.loop.log.rows
    bound = setup.station.make_control_plant().GetVelocityUpperLimits()[0] * run.loop.h
    raw = abs(rows[20]["q_cmd"][0] - rows[19]["q_sent"][0])
    sent = abs(rows[20]["q_sent"][0] - rows[19]["q_sent"][0])
    assert raw > bound  # the fault: without the bound this step would be sent
    assert sent <= bound + 1e-12 and rows[20]["step_limited"]
    from drake_contact.hardware.analysis import loop_metrics

    assert loop_metrics(run.loop.log).step_limited >= 1


def test_the_commanded_torque_is_bounded_below_the_drivers_stop():
    setup = _short()
    run = RunLockstep(setup, fault=_inject(lambda q, tau: (q, np.full(7, 100.0))))
    row = run.loop.log.rows[20]
    safety = setup.scenario.hardware.safety
    stop = safety.ext_torque_limit * EXT_TORQUE_SCALE
    assert np.all(row["tau_cmd"] > stop[-1])  # the fault: beyond the driver's stop on joint 7
    assert np.all(np.abs(row["tau_sent"]) <= safety.torque_fraction * stop + 1e-12)
    assert row["torque_limited"]


@pytest.mark.parametrize("periods", [5, 100000])
def test_lost_statuses_hold_the_last_measured_position_and_stop(periods):
    setup = _short("duration=1.5", f"hardware.safety.status_timeout_periods={periods}")
    drop = 0.3 + 0.2  # the guard, then 0.2 s of task
    run = RunLockstep(setup, drop_statuses_after=drop, hold_time=0.0)
    log = run.loop.log
    if periods == 5:
        assert log.end_reason == "status_lost"
        t_end, last = _commands(run)[-1]
        assert t_end - drop <= (periods + 2) * run.loop.h
        np.testing.assert_array_equal(last.joint_position, log.rows[-1]["q"])
        assert not np.any(last.joint_torque)
    else:  # the rule relaxed: the loop waits on, and sends nothing to hold
        assert log.end_reason != "status_lost"


def test_ctrl_c_holds_and_ends_cleanly():
    def interrupt(loop):
        if loop._k == 30:
            raise KeyboardInterrupt

    run = RunLockstep(_short("duration=1.0"), fault=interrupt, hold_time=0.5)
    assert run.loop.log.end_reason == "interrupted"
    _, last = _commands(run)[-1]
    np.testing.assert_array_equal(last.joint_position, run.loop._q_measured)
    assert not np.any(last.joint_torque)
    v = run.robot.plant.GetVelocities(
        run.robot.plant.GetMyContextFromRoot(run.context), run.robot.arm
    )
    assert np.abs(v).max() < 1e-3  # the robot holds


def test_a_controller_that_dies_leaves_the_robot_holding():
    """An error in the controller holds and propagates; a controller gone without a word (killed)
    leaves the driver its last command, one status ahead of the arm, and the arm comes to rest."""

    def die(loop):
        if loop._k == 30:
            raise RuntimeError("the controller died")

    with pytest.raises(RuntimeError, match="died"):
        RunLockstep(_short("duration=1.0"), fault=die)

    def killed(loop):
        if loop._k == 30:
            loop.state = "done"  # no hold sent: the process is gone

    run = RunLockstep(_short("duration=1.0"), fault=killed, hold_time=0.5)
    assert run.loop.log.end_reason is None
    v = run.robot.plant.GetVelocities(
        run.robot.plant.GetMyContextFromRoot(run.context), run.robot.arm
    )
    assert np.abs(v).max() < 1e-3


def test_the_wrist_force_from_external_torques_is_the_wrench_they_balance():
    """``F = [pinv(J^T) tau_ext]_force``: joint torques made of a known force at the tool point
    give that force back."""
    from pydrake.multibody.tree import JacobianWrtVariable

    from drake_contact.hardware.wrist_force import WristForceFromExternalTorque
    from drake_contact.stations.arm import TIP_FRAME
    from drake_contact.stations.iiwa import NOMINAL_POSTURE, MakeIiwaControlPlant

    plant = MakeIiwaControlPlant()
    tip = plant.GetFrameByName(TIP_FRAME)
    system = WristForceFromExternalTorque(plant, tip)
    context = system.CreateDefaultContext()
    x = np.concatenate([NOMINAL_POSTURE, np.zeros(7)])
    pc = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(pc, x)
    J = plant.CalcJacobianSpatialVelocity(
        pc, JacobianWrtVariable.kV, tip, np.zeros(3), plant.world_frame(), plant.world_frame()
    )
    F = np.array([0.3, -0.2, 2.0])
    system.GetInputPort("torque_external").FixValue(context, J.T @ np.concatenate([np.zeros(3), F]))
    system.GetInputPort("state").FixValue(context, x)
    np.testing.assert_allclose(system.get_output_port().Eval(context), F, atol=1e-9)


def test_the_controller_side_builds_with_either_force_source():
    from drake_contact.hardware.control import MakeControllerSide

    for source in ("channel", "torque_external"):
        side = MakeControllerSide(load_setup("leave", overrides=[f"hardware.force={source}"]))
        assert side.diagram.HasSubsystemNamed("wrist_force") and side.force_source == source


def test_a_command_is_the_bytes_drakes_command_sender_makes():
    """The loop encodes ``IIWA_COMMAND`` itself (faster than a sender's context a tick): the
    bytes ``IiwaCommandSender`` (position and torque) makes of the same command, time included."""
    from pydrake.manipulation import IiwaCommandSender, IiwaControlMode
    from pydrake.systems.lcm import _Serializer_

    from drake_contact.hardware.control import CommandCodec

    sender = IiwaCommandSender(7, IiwaControlMode.kPositionAndTorque)
    context = sender.CreateDefaultContext()
    serializer = _Serializer_[lcmt_iiwa_command]()
    codec = CommandCodec(7)
    rng = np.random.default_rng(0)
    for _ in range(200):
        q, tau = rng.uniform(-3, 3, 7), rng.uniform(-50, 50, 7)
        t = float(rng.uniform(0, 1e4)) if _ else 1.234
        sender.get_position_input_port().FixValue(context, q)
        sender.get_torque_input_port().FixValue(context, tau)
        sender.GetInputPort("time").FixValue(context, [t])
        expected = serializer.Serialize(sender.get_output_port().EvalAbstract(context))
        assert codec.encode(q, tau, t) == expected


def test_the_scheduling_fields_name_a_cpu_this_machine_lacks_before_anything_runs():
    import os

    from drake_contact.hardware.run import check_hardware
    from drake_contact.hardware.scheduling import Scheduled, usable_cpus

    missing = max(usable_cpus()) + 1
    for field in ("hardware.controller_cpu", "hardware.robot_cpu"):
        setup = load_setup("leave", overrides=[f"{field}={missing}"])
        with pytest.raises(
            ValueError, match=rf"^{field.replace('.', r'[.]')} = {missing} is invalid"
        ):
            check_hardware(setup)
    for bad in ("hardware.controller_priority=0", "hardware.controller_priority=100",
                "hardware.controller_cpu=-1"):  # fmt: skip
        with pytest.raises(ValueError, match=bad.split("=")[0].replace(".", "[.]")):
            load_setup("leave", overrides=[bad])
    # Pinned for the block, put back after it.
    before = os.sched_getaffinity(0)
    import gc

    with Scheduled(cpu=usable_cpus()[0]):
        assert os.sched_getaffinity(0) == {usable_cpus()[0]}
        assert gc.get_freeze_count() > 0  # what existed is out of the collector's passes
    assert os.sched_getaffinity(0) == before and gc.get_freeze_count() == 0


@pytest.mark.parametrize("spin", [False, True])
def test_the_real_time_loop_without_a_status_ends_status_lost_waiting_either_way(spin):
    """Waiting by polling (a CPU of its own) or by blocking, no status within the timeout ends the
    loop: nothing sent, the reason said."""
    import time

    from pydrake.lcm import DrakeLcm

    from drake_contact.hardware.loop import ControllerLoop, RunControllerLoop

    setup = load_setup("leave", overrides=["duration=0.5"])
    lcm = DrakeLcm(f"memq://silent_{spin}")
    sent = []
    lcm.Subscribe("IIWA_COMMAND", sent.append)
    loop = ControllerLoop(setup, lcm)
    start = time.monotonic()
    log = RunControllerLoop(loop, timeout=0.05, spin=spin)
    lcm.HandleSubscriptions(0)
    assert log.end_reason == "status_lost" and log.statuses == 0 and not sent
    assert time.monotonic() - start < 5.0


def test_a_priority_the_process_may_not_set_is_named_and_nothing_runs(monkeypatch):
    import os

    from drake_contact.hardware.scheduling import Scheduled

    def refused(*args):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(os, "sched_setscheduler", refused)
    ran = []
    with pytest.raises(ValueError, match=r"^hardware[.]controller_priority = 50 is invalid"):
        with Scheduled(priority=50):
            ran.append(True)
    assert not ran


def test_bad_hardware_fields_are_named_before_anything_runs():
    for bad, field in [
        ("hardware.safety.torque_fraction=1.5", "hardware.safety.torque_fraction"),
        (
            "model_drivers={iiwa14: {lcm_status_period: 0.002}}",
            "model_drivers.iiwa14.lcm_status_period",
        ),
        ("hardware.force=magic", "hardware.force"),
    ]:
        with pytest.raises(ValueError, match=field.replace(".", r"\.")):
            load_setup("leave", overrides=[bad])


def test_two_processes_over_udp_multicast_on_leave():
    """The robot side in a child process (``drake-contact hardware sim``) and the controller side
    here, over UDP multicast, on leave's first second: every status the controller stepped on is
    the robot's state at its time, every command answers one, and every period of the task was
    stepped on or skipped over. The robot side is paced at half real time, so that a test machine
    busy with other tests keeps the pace; the whole task at real time on an idle machine is
    ``drake-contact bench hardware``'s."""
    import tempfile
    from pathlib import Path

    from drake_contact.bench.hardware import RunTwoProcesses, multicast_works

    if not multicast_works():
        pytest.skip("no multicast route on this host (a DrakeLcm probe received nothing)")
    with tempfile.TemporaryDirectory() as tmp:
        record, logs, code = RunTwoProcesses(
            "leave",
            [
                "duration=1.0",
                "hardware.realtime_rate=0.5",
                "hardware.safety.status_timeout_periods=200",
            ],
            robot_output=Path(tmp),
        )
        robot = np.load(Path(tmp) / "robot_logs.npz")
        t_plant, states = robot["t_plant"], robot["state_plant"]
    loop = record.loop
    assert code == 0 and loop.end_reason == "duration"
    assert loop.statuses + loop.statuses_missed >= round(1.0 / 0.005)
    rows = np.searchsorted(t_plant, logs["utime"] * 1e-6 - 1e-9)
    np.testing.assert_array_equal(logs["state"][:, :7], states[rows, :7])
    assert np.all(np.diff(logs["utime"]) > 0)


def test_the_robot_side_does_not_catch_up_after_falling_behind():
    """``AdvancePaced`` on a simulator whose steps take a period, then three periods (a stall),
    then a fifth of one: every step starts a full period (at ``rate``) after the one before or
    later, so after the stall the statuses come a period apart again, not back to back as Drake's
    real-time rate would run them to catch up; and the time simulated is the one asked."""
    from drake_contact.hardware.run import AdvancePaced

    h, rate = 0.005, 0.5
    wall, starts = [0.0], []
    costs = iter([h, 3 * h] + [h / 5] * 8)

    class Simulator:
        t = 0.0

        def get_context(self):
            return self

        def get_time(self):
            return self.t

        def AdvanceTo(self, t):
            starts.append(wall[0])
            wall[0] += next(costs)
            self.t = t

    def sleep(dt):
        assert dt > 0
        wall[0] += dt

    sim = Simulator()
    AdvancePaced(sim, 10 * h, period=h, rate=rate, clock=lambda: wall[0], sleep=sleep)
    assert sim.t == pytest.approx(10 * h) and len(starts) == 10
    gaps = np.diff(starts)
    assert np.all(gaps >= h / rate - 1e-12)
    assert gaps[1] == pytest.approx(3 * h)  # the stall itself: longer than a paced period
    np.testing.assert_allclose(gaps[2:], h / rate, rtol=1e-12)  # and no run to catch up after
