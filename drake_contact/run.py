"""One run of a scenario: build the station, simulate, collect the logs and the metrics."""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from drake_contact.analysis import METRIC_KEYS, ImpactSpec, impact_metrics
from drake_contact.scenario import (
    Scenario,
    dump_scenario,
    law_name,
    make_law,
    validate_scenario,
)


@dataclass
class RunResult:
    scenario: Scenario
    logs: dict
    metrics: dict


def MakeStation(scenario: Scenario, meshcat=None):
    """The station's Diagram for ``scenario.station``."""
    if scenario.station == "planar":
        from drake_contact.stations.planar import MakePlanarStation

        return MakePlanarStation(scenario, meshcat=meshcat)
    from drake_contact.stations.iiwa import MakeContactStation

    return MakeContactStation(scenario, meshcat=meshcat)


def SetInitialState(diagram, context, scenario: Scenario) -> None:
    if scenario.station == "planar":
        from drake_contact.stations.planar import SetPlanarInitialState

        SetPlanarInitialState(diagram, context, scenario)
    else:
        from drake_contact.stations.iiwa import SetIiwaInitialState

        SetIiwaInitialState(diagram, context, scenario)


def impact_spec(scenario: Scenario) -> ImpactSpec:
    def arr(x):
        return None if x is None else np.asarray(x, float)

    return ImpactSpec(
        rho=scenario.modulation.rho,
        contact_point=arr(scenario.contact_point),
        leave_point=arr(scenario.leave_point),
        stop_point=arr(scenario.stop_point),
    )


def collect_logs(diagram, context, scenario: Scenario) -> dict:
    """Every ``logger.<name>`` as an array with one row per controller tick, plus derived signals."""
    from drake_contact.stations.common import LOGGED

    logs = {}
    for name in LOGGED:
        log = diagram.GetSubsystemByName(f"logger.{name}").FindLog(context)
        logs.setdefault("t", log.sample_times().copy())
        logs[name] = log.data().T.copy()
    logs["phase"] = logs["phase"][:, 0]
    logs["gamma"] = logs["gamma"][:, 0]
    add_surface_kinematics(logs, make_law(scenario).surface)
    return logs


def add_surface_kinematics(logs: dict, surface) -> None:
    """``xn``, ``vn``, ``n_W`` and ``f_normal``: the tool's distance, normal velocity, the local
    normal and the contact force along it, at every tick, from the surface the law believes in."""
    p, v = logs["p_WT"], logs["v_WT"]
    xn, Q = surface.local_frame(p)
    n = Q[:, :, 0]
    logs["xn"] = xn
    logs["n_W"] = np.ascontiguousarray(n)
    logs["vn"] = np.einsum("ni,ni->n", v, n)
    n3 = np.zeros((n.shape[0], 3))
    n3[:, : n.shape[1]] = n
    logs["f_normal"] = np.einsum("ni,ni->n", logs["F_T_W"], n3)


def RunScenario(scenario: Scenario, meshcat=None, recording: bool = False) -> RunResult:
    """Simulates ``scenario`` for ``scenario.duration`` seconds and measures its impacts."""
    validate_scenario(scenario)
    diagram = MakeStation(scenario, meshcat=meshcat)
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    SetInitialState(diagram, context, scenario)
    if meshcat is not None and recording:
        meshcat.StartRecording(set_visualizations_while_recording=False)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(scenario.duration)
    wall = time.perf_counter() - start
    if meshcat is not None and recording:
        meshcat.StopRecording()
        meshcat.PublishRecording()
    logs = collect_logs(diagram, context, scenario)
    metrics = {
        "scenario": scenario.name,
        "modulated": scenario.modulation.enabled,
        "law": law_name(scenario),
    }
    metrics.update(impact_metrics(logs, impact_spec(scenario)))
    metrics["sim_time"] = float(scenario.duration)
    metrics["wall_time"] = wall
    metrics["realtime_factor"] = scenario.duration / wall if wall > 0 else None
    metrics = {key: metrics[key] for key in METRIC_KEYS}
    return RunResult(scenario, logs, metrics)


def without_modulation(scenario: Scenario, baseline: str | None = None) -> Scenario:
    """The same scenario with the law off: its baseline (M = I unless ``baseline`` says else)."""
    modulation = dataclasses.replace(
        scenario.modulation, enabled=False, baseline=baseline or scenario.modulation.baseline
    )
    return dataclasses.replace(scenario, modulation=modulation)


def write_result(result: RunResult, output_dir: Path) -> None:
    """``metrics.json``, ``logs.npz`` and ``scenario.yaml`` in ``output_dir``."""
    output_dir.mkdir(parents=True, exist_ok=True)
    (output_dir / "metrics.json").write_text(json.dumps(result.metrics, indent=2) + "\n")
    np.savez_compressed(output_dir / "logs.npz", **result.logs)
    dump_scenario(result.scenario, output_dir / "scenario.yaml")


#: Headline metrics of a convergence check, with the scale below which a change is measured
#: against that scale instead of the value (a 0.6 mm error changing by 0.1 mm is not 17 %).
CONVERGENCE_METRICS = {
    "impacts": 1.0,
    "pre_contact_velocity": 1e-3,  # m/s
    "pre_transition_velocity": 1e-3,  # m/s
    "peak_normal_force": 0.1,  # N
    "contact_error": 1e-3,  # m
    "leave_error": 1e-3,  # m
    "stop_error": 1e-3,  # m
}


def refined(scenario: Scenario) -> Scenario:
    """The same scenario with the plant step halved and the hydroelastic mesh twice as fine."""
    contact = dataclasses.replace(
        scenario.plant.contact, resolution_hint=scenario.plant.contact.resolution_hint / 2
    )
    plant = dataclasses.replace(
        scenario.plant, time_step=scenario.plant.time_step / 2, contact=contact
    )
    return dataclasses.replace(scenario, plant=plant)


def convergence_report(base: dict, fine: dict) -> dict:
    """Per headline metric: both values and the relative change (None where a value is missing)."""
    report = {}
    for key, scale in CONVERGENCE_METRICS.items():
        a, b = base.get(key), fine.get(key)
        change = None
        if a is not None and b is not None:
            change = abs(b - a) / max(abs(a), scale)
        report[key] = {"base": a, "refined": b, "relative_change": change}
    return report


def CheckConvergence(scenario: Scenario) -> tuple[RunResult, RunResult, dict]:
    """Runs ``scenario`` and its refinement; returns both results and the report."""
    base = RunScenario(scenario)
    fine = RunScenario(refined(scenario))
    return base, fine, convergence_report(base.metrics, fine.metrics)
