"""The two hardware commands' runs: the robot side paced at its real-time rate
(``RunRobotSide``), the controller side stepped by the statuses it receives
(``RunControllerSide``), each on the scenario's LCM bus."""

from __future__ import annotations

import math
import time

import numpy as np
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_contact import checks as _v
from drake_contact.hardware.analysis import hardware_record
from drake_contact.hardware.drivers import robot_drivers
from drake_contact.hardware.loop import ControllerLoop, RunControllerLoop
from drake_contact.hardware.robot import MakeRobotSide, SetRobotSideState
from drake_contact.hardware.scheduling import Scheduled, check_cpu


def check_hardware(setup) -> dict:
    """What the hardware path refuses, before anything runs (each naming its field); returns the
    robot-side drivers."""
    scenario = setup.scenario
    drivers = robot_drivers(setup)
    if scenario.surface_motion is not None:
        _v.fail(
            "surface_motion", "set", "none on the hardware path (no tracker of a moving surface)"
        )
    if scenario.push is not None:
        _v.fail("push", "set", "none on the hardware path")
    if len(drivers) != 1:
        _v.fail("model_drivers", sorted(drivers), "one driver, the arm's")
    check_cpu("hardware.controller_cpu", scenario.hardware.controller_cpu)
    check_cpu("hardware.robot_cpu", scenario.hardware.robot_cpu)
    return drivers


def controller_bus(setup) -> DrakeLcm:
    """A ``DrakeLcm`` of the arm driver's bus (``lcm_buses[model_drivers.<arm>.lcm_bus]``)."""
    scenario = setup.scenario
    driver = next(iter(check_hardware(setup).values()))
    return DrakeLcm(scenario.lcm_buses[driver.lcm_bus])


def AdvancePaced(
    simulator, end: float, *, period: float, rate: float, clock=time.perf_counter, sleep=time.sleep
) -> None:
    """Advances ``simulator`` to ``end`` one ``period`` at a time, each step starting no sooner
    than ``period / rate`` of wall time after the previous one started. A step that falls behind
    is not made up: Drake's real-time rate would run the next ones back to back to catch up,
    publishing their statuses closer together than a period, which a robot never does (and a
    subscriber that keeps one message drops some)."""
    t0 = simulator.get_context().get_time()
    steps = math.ceil((end - t0) / period - 1e-9)  # counted, so that no sliver of a step is left
    due = clock()
    for k in range(1, steps + 1):
        simulator.AdvanceTo(min(t0 + k * period, end))
        due += period / rate
        now = clock()
        if now < due:
            sleep(due - now)
        else:
            due = now


def RunRobotSide(setup, *, until: float | None = None):
    """Simulates the robot side of ``setup`` at ``hardware.realtime_rate``, one status period
    at a time (``AdvancePaced``), until ``until`` s (default: the start guard, the task's
    duration and a second more) or Ctrl-C; returns ``(robot, context)`` for its logs."""
    driver = next(iter(check_hardware(setup).values()))
    scenario = setup.scenario
    robot = MakeRobotSide(setup)
    simulator = Simulator(robot.diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    simulator.set_target_realtime_rate(0.0)  # paced here, a period at a time
    context = simulator.get_mutable_context()
    SetRobotSideState(robot, context, setup)
    simulator.Initialize()
    end = (
        until
        if until is not None
        else scenario.hardware.safety.start_guard + scenario.duration + 1.0
    )
    with Scheduled(cpu=scenario.hardware.robot_cpu, cpu_name="hardware.robot_cpu"):
        try:
            AdvancePaced(
                simulator, end, period=float(driver.lcm_status_period),
                rate=scenario.hardware.realtime_rate,
            )  # fmt: skip
        except KeyboardInterrupt:
            pass
    return robot, context


def RunControllerSide(setup, *, timeout: float = 10.0, lcm=None, fault=None, spin=False):
    """Runs the controller side of ``setup`` on its bus (or ``lcm``) until its task ends, a fault
    or Ctrl-C (``hardware.loop``); ``timeout`` s without a first status ends it; ``spin``: the
    loop waits for statuses by polling (``RunControllerLoop``). Returns
    ``(HardwareRunRecord, logs, loop)``."""
    check_hardware(setup)
    hardware = setup.scenario.hardware
    loop = ControllerLoop(setup, lcm if lcm is not None else controller_bus(setup), fault=fault)
    with Scheduled(cpu=hardware.controller_cpu, priority=hardware.controller_priority):
        RunControllerLoop(loop, timeout=timeout, spin=spin)
    record, logs = hardware_record(setup, loop.log, loop.side)
    return record, logs, loop


def robot_logs(robot, context, setup) -> dict:
    """The robot side's truth at every plant step (``run.logs.plant_step_logs``: the tool's
    contact force, height and velocity against the true surface)."""
    from drake_contact.run.logs import logged, plant_step_logs

    logs = plant_step_logs(robot, context, setup)
    logs["state_plant"] = logged(robot.plant_logger, context)[1]
    return {k: np.asarray(v) for k, v in logs.items()}
