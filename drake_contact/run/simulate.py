"""One run of a ``Setup``: build its station, simulate, collect the logs, measure the metrics."""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_contact.metrics.analysis import (
    ImpactSpec,
    arm_metrics,
    impact_metrics,
    objective1_metrics,
)
from drake_contact.metrics.records import RunMetrics, values
from drake_contact.metrics.signals import RunLogs
from drake_contact.outputs.files import save_npz, write_json
from drake_contact.run.ending import EndReason, TaskEnd, TaskEndMonitor
from drake_contact.run.logs import collect_logs
from drake_contact.run.stations import CachedStation
from drake_contact.scenario import Scenario, Setup, dump_scenario
from drake_contact.stations.station import MakeStation, SetInitialState


@dataclass
class RunResult:
    """A run of ``setup``: its logs (``metrics.signals.RunLogs``) and metrics."""

    setup: Setup
    logs: RunLogs
    metrics: RunMetrics

    @property
    def scenario(self) -> Scenario:
        """The scenario simulated (``setup.scenario``, what ``write_result`` dumps)."""
        return self.setup.scenario


def impact_spec(setup: Setup) -> ImpactSpec:
    """What the analysis needs of ``setup``: the task's points, and the same points projected
    onto the true surface (``Setup.true_surface.project``)."""
    scenario = setup.scenario

    def arr(x):
        return None if x is None else np.asarray(x, float)

    def on_true(x):
        return None if x is None else np.asarray(setup.true_surface.project(arr(x)), float)

    return ImpactSpec(
        rho=scenario.modulation.rho,
        contact_point=arr(scenario.contact_point),
        leave_point=arr(scenario.leave_point),
        stop_point=arr(scenario.stop_point),
        true_contact_point=on_true(scenario.contact_point),
        true_leave_point=on_true(scenario.leave_point),
        true_stop_point=on_true(scenario.stop_point),
        contact_force=scenario.modulation.contact_force if scenario.modulation.enabled else 0.0,
    )


def arm_limits(station) -> dict:
    """``arm_metrics``' joint limits: the arm's joints (the position indices of its model
    instance in the plant's state, with the limits its DiffIK uses) on an arm station (its
    ``control_loop``); none on the planar station, which has no IK."""
    if station.control_loop is None:
        return {}
    plant, arm = station.plant, station.control_loop.arm
    joints = plant.GetPositionsFromArray(arm, np.arange(plant.num_positions(), dtype=float))
    return {
        "q_lower": plant.GetPositionsFromArray(arm, plant.GetPositionLowerLimits()),
        "q_upper": plant.GetPositionsFromArray(arm, plant.GetPositionUpperLimits()),
        "v_limit": plant.GetVelocitiesFromArray(arm, plant.GetVelocityUpperLimits()),
        "joints": joints.astype(int),
    }


def RunScenario(
    setup: Setup, meshcat=None, recording: bool = False, reuse: bool = False
) -> RunResult:
    """Simulates ``setup`` (a ``Setup``: ``scenario.load_setup``) until its task has ended
    (``run.ending``; at most ``duration`` seconds) and measures its impacts over the task.

    With ``ending.enabled`` false the run goes on to ``duration`` and its logs hold all of it; the
    metrics still measure the task up to the end found (``task_end_time``).

    ``reuse``: the station comes from this thread's cache (``run.stations``), built once for every
    setup with the same diagram; the run has a fresh Simulator and context either way. Ignored with
    ``meshcat`` (the visualizer is part of the diagram)."""
    if not isinstance(setup, Setup):
        raise TypeError(
            f"setup = a {type(setup).__name__} is invalid: allowed a Setup (scenario.load_setup)"
        )
    if reuse and meshcat is None:
        with CachedStation(setup) as station:
            return RunOnStation(station, setup)
    return RunOnStation(MakeStation(setup, meshcat=meshcat), setup, meshcat, recording)


def RunOnStation(station, setup: Setup, meshcat=None, recording: bool = False) -> RunResult:
    """``RunScenario`` on ``station``, built for ``setup`` (or for a setup of the same diagram:
    ``run.stations.diagram_key``), with ``meshcat`` when the station has it: a fresh Simulator
    and context, ``setup``'s initial state set in it."""
    scenario = setup.scenario
    simulator = Simulator(station.diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    SetInitialState(station, context, setup)
    if meshcat is not None and recording:
        meshcat.StartRecording(set_visualizations_while_recording=False)
    simulator.Initialize()
    start = time.perf_counter()
    end = AdvanceToTaskEnd(simulator, station, setup)
    wall = time.perf_counter() - start
    if meshcat is not None and recording:
        meshcat.StopRecording()  # published by ``outputs.replay.WriteReplay``, with the force arrow
    sim_time = context.get_time()
    logs = collect_logs(station, context, setup)
    task_logs = logs if end.time >= sim_time else collect_logs(station, context, setup, end.time)
    impact = impact_metrics(task_logs, impact_spec(setup))
    objective1 = objective1_metrics(task_logs, setup.law.params, scenario.surface_offset)
    metrics = RunMetrics(
        scenario=scenario.name,
        modulated=scenario.modulation.enabled,
        law=setup.case,
        **values(impact),
        **values(arm_metrics(task_logs, scenario.modulation.delta, **arm_limits(station))),
        **values(objective1),
        touch_time_ratio=_ratio(impact.time_to_contact, objective1.touch_time_bound),
        beyond_eta_bar=_beyond_eta_bar(scenario),
        task_end_time=end.time,
        end_reason=end.reason.value,
        sim_time=sim_time,
        wall_time=wall,
        realtime_factor=sim_time / wall if wall > 0 else None,
    )
    return RunResult(setup, logs, metrics)


def AdvanceToTaskEnd(simulator, station, setup: Setup) -> TaskEnd:
    """Advances ``simulator`` (initialized) in steps of ``ending.check_ticks`` controller periods
    until ``setup``'s task has ended (``run.ending.TaskEndMonitor``) or its ``duration``; returns
    the end. With ``ending.enabled`` false it goes on to ``duration`` after the end is found."""
    scenario = setup.scenario
    ending = scenario.ending
    monitor = TaskEndMonitor(station, setup)
    chunk = ending.check_ticks * scenario.controller.period
    duration = float(scenario.duration)
    found = None
    k = 0
    while simulator.get_context().get_time() < duration - 1e-12:
        k += 1
        # Whole tick multiples from t = 0 (not accumulated), so every check lands on a tick.
        simulator.AdvanceTo(min(k * chunk, duration))
        if found is None:
            found = monitor.check(simulator.get_context())
            if found is not None and ending.enabled:
                return found
    return found or TaskEnd(duration, EndReason.DURATION)


def _ratio(a, b) -> float | None:
    return None if a is None or not b else float(a / b)


def _beyond_eta_bar(scenario: Scenario) -> bool | None:
    """Whether the true surface lies farther from the believed one than Proposition 4's bound
    (a study of what it does not cover); None without a bound."""
    eta_bar = scenario.modulation.eta_bar
    return None if eta_bar is None else bool(abs(scenario.surface_offset) > eta_bar)


def without_modulation(setup: Setup, baseline: str | None = None) -> Setup:
    """The same setup with the law off: its baseline (M = I unless ``baseline`` says else)."""
    baseline = baseline or setup.scenario.modulation.baseline
    return setup.varied(modulation={"enabled": False, "baseline": baseline})


def paper_law(setup: Setup) -> Setup:
    """The same setup under the paper's law exactly: the extensions beyond it off
    (``modulation.approach_depth = 0``, ``contact_force = 0`` and its force row and design,
    ``departure_lead = 0``, no slide cap, no anchor) and omega fixed (Theorem 2: no
    ``eta_bar``)."""
    return setup.varied(
        force_design=None,
        modulation=dict(
            approach_depth=0.0, contact_force=0.0, departure_lead=0.0, slide_speed=None,
            anchor_at_touch=False, eta_bar=None, entry_acceleration_limit=None,
        ),
    )  # fmt: skip


def RunModes(setup: Setup) -> dict:
    """``{"held contact": ..., "paper's law": ...}``: ``setup`` as given (its extensions beyond
    the paper at their values) and under ``paper_law``, two ``RunResult``s."""
    return {"held contact": RunScenario(setup), "paper's law": RunScenario(paper_law(setup))}


def write_result(result: RunResult, output_dir: Path) -> None:
    """``metrics.json``, ``logs.npz`` and ``scenario.yaml`` in ``output_dir``."""
    output_dir.mkdir(parents=True, exist_ok=True)
    metrics = dataclasses.asdict(result.metrics)
    write_json(output_dir / "metrics.json", metrics)
    save_npz(output_dir / "logs.npz", **result.logs.arrays())
    dump_scenario(result.scenario, output_dir / "scenario.yaml")
