"""One run of a scenario: build the station, simulate, collect the logs and the metrics."""

from __future__ import annotations

import copy
import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_contact import records
from drake_contact.analysis import (
    ImpactSpec,
    arm_metrics,
    impact_metrics,
    objective1_metrics,
)
from drake_contact.records import RunMetrics
from drake_contact.scenario import Scenario, Setup, dump_scenario, law_name, resolve


@dataclass
class RunResult:
    """A run: the scenario simulated (``setup.scenario``, what ``write_result`` dumps), its logs and
    metrics, and the ``Setup`` it ran."""

    scenario: Scenario
    logs: dict
    metrics: dict
    setup: Setup | None = None


def MakeStation(setup: Setup | Scenario, meshcat=None):
    """The station's Diagram for ``setup`` (a Scenario is resolved first): its
    ``registry.StationEntry``'s ``make_station``."""
    setup = resolve(setup)
    return setup.station.make_station(setup, meshcat=meshcat)


def SetInitialState(diagram, context, setup: Setup | Scenario) -> None:
    setup = resolve(setup)
    setup.station.set_initial_state(diagram, context, setup)


def impact_spec(scenario: Scenario) -> ImpactSpec:
    def arr(x):
        return None if x is None else np.asarray(x, float)

    return ImpactSpec(
        rho=scenario.modulation.rho,
        contact_point=arr(scenario.contact_point),
        leave_point=arr(scenario.leave_point),
        stop_point=arr(scenario.stop_point),
    )


def arm_limits(diagram) -> dict:
    """``arm_metrics``' joint limits: the arm's joints (the position indices of its model
    instance in the plant's state, with the limits its DiffIK uses) on a station built around
    ``arm_controller.AddContactController`` (iiwa, UR5e); none on the planar station, which has
    no IK."""
    plant = diagram.GetSubsystemByName("plant")
    controller = getattr(diagram, "contact_controller", None)
    if controller is None:
        return {}
    arm = controller.arm
    joints = plant.GetPositionsFromArray(arm, np.arange(plant.num_positions(), dtype=float))
    return {
        "q_lower": plant.GetPositionsFromArray(arm, plant.GetPositionLowerLimits()),
        "q_upper": plant.GetPositionsFromArray(arm, plant.GetPositionUpperLimits()),
        "v_limit": plant.GetVelocitiesFromArray(arm, plant.GetVelocityUpperLimits()),
        "joints": joints.astype(int),
    }


def collect_logs(diagram, context, setup: Setup | Scenario) -> dict:
    """Every ``logger.<name>`` as an array with one row per controller tick, plus derived signals."""
    from drake_contact.stations.common import DERIVED, LATCHED, LOGGED

    setup = resolve(setup)
    logs = {}
    for name in LOGGED:
        if not diagram.HasSubsystemNamed(f"logger.{name}"):
            continue
        log = diagram.GetSubsystemByName(f"logger.{name}").FindLog(context)
        logs.setdefault("t", log.sample_times().copy())
        logs[name] = log.data().T.copy()
    # Row k is tick k: the DS's latched signals sampled at t_(k+1) are what tick k computed (from
    # the state it measured, x(t_k + time_step) with sampled output ports); the last tick's command
    # is not logged, so the last row goes.
    for name in logs:
        logs[name] = logs[name][1:] if name in LATCHED else logs[name][:-1]
    logs.update(_derived_logs(diagram, logs["state"], DERIVED))
    logs["phase"] = logs["phase"][:, 0]
    logs["gamma"] = logs["gamma"][:, 0]
    add_surface_kinematics(logs, setup.surface)
    logs.update(plant_step_logs(diagram, context, setup))
    return logs


def _derived_logs(diagram, states, derived: dict) -> dict:
    """``derived``'s ``"<name>": "tool.<port>"`` signals, evaluated on each logged plant state by the
    station's ``tool_state`` (a fresh context of it, the state fixed on its input)."""
    x_WF = _frame_kinematics(diagram, states)
    d = x_WF.shape[1] // 2
    columns = {"tool.p_WT": slice(0, d), "tool.v_WT": slice(d, 2 * d)}
    return {name: x_WF[:, columns[port]].copy() for name, port in derived.items()}


def _frame_kinematics(diagram, states) -> np.ndarray:
    """``x_WF = [p_WF, v_WF]`` of the station's ``tool_state`` on each plant state: its
    ``FrameKinematics`` computation called directly (the numbers its ports give, ~10x faster than
    fixing the input and evaluating the ports)."""
    kinematics = tool_kinematics(diagram)
    return np.array([kinematics.kinematics(x) for x in states])


def tool_kinematics(diagram):
    """The ``FrameKinematics`` measuring a station's tool: ``tool_state``'s own (a
    ``FrameState``), or, on an arm station, its ``tool_pose`` (a ``ToolPoseCommand``, which
    measures the tool for ``tool_state``)."""
    tool_state = diagram.GetSubsystemByName("tool_state")
    if tool_state.HasSubsystemNamed("kinematics"):
        return tool_state.GetSubsystemByName("kinematics")
    return diagram.GetSubsystemByName("tool_pose")


def plant_step_logs(diagram, context, setup: Setup) -> dict:
    """The tool's contact at every plant step, from the plant-step loggers (``LogPlantSteps``).

    ``t_plant``; ``F_T_W_plant`` (N, world): the net contact force on the tool, the force part of
    the wrench W at the tool body's origin solving ``tau_c = J^T W`` in least squares (``tau_c``
    the logged generalized contact forces, J the tool body's spatial-velocity Jacobian: exact when
    only the tool touches; on the planar station its two prismatic joints give the force itself,
    on the iiwa 7 joints determine the 6 components); ``p_WT_plant``, ``v_WT_plant``: the tool
    point as ``tool_state`` measures it; and, against the TRUE surface (the scenario's moved by
    ``surface_offset``, following the surface body when it moves), ``xn_plant`` (m,
    a fender's: the distance to its smooth surface),
    ``vn_plant`` (m/s), ``f_normal_plant`` (N) and ``p_task_plant`` (see
    ``add_surface_kinematics``). Python runs here after the simulation, never during it.
    """
    from pydrake.multibody.tree import JacobianWrtVariable

    from drake_contact.stations.common import PLANT_LOGGER

    plant = diagram.GetSubsystemByName("plant")
    log = diagram.GetSubsystemByName(f"{PLANT_LOGGER}.state").FindLog(context)
    t, x = log.sample_times().copy(), log.data().T.copy()
    nv = plant.num_velocities()
    tau = np.zeros((len(t), nv))
    for i in range(plant.num_model_instances()):
        instance = ModelInstanceIndex(i)
        name = f"{PLANT_LOGGER}.tau_contact.{plant.GetModelInstanceName(instance)}"
        if not diagram.HasSubsystemNamed(name):
            continue
        rows = plant.GetVelocitiesFromArray(instance, np.arange(nv, dtype=float)).astype(int)
        tau[:, rows] = diagram.GetSubsystemByName(name).FindLog(context).data().T
    tool_body = plant.GetBodyByName("tool")
    # With sampled output ports the forces logged at t_k are those of the step from t_(k-1), whose
    # Jacobian is the one at q(t_(k-1)) (at q(t_k) the reconstruction differs by ~1e-4 relative on
    # the moving iiwa; at q(t_(k-1)) it matches the contact results to round-off).
    lag = 1 if setup.scenario.plant.use_sampled_output_ports else 0
    plant_context = plant.CreateDefaultContext()
    x_WF = _frame_kinematics(diagram, x)
    d = x_WF.shape[1] // 2
    p, v = x_WF[:, :d], x_WF[:, d:]
    if diagram.HasSubsystemNamed("surface_state"):  # a driven surface
        surface_state = diagram.GetSubsystemByName("surface_state")
        pose_twist = [surface_state.flat_pose_and_velocity(x_k) for x_k in x]
        pose = np.array([pose_k for pose_k, _ in pose_twist])
        twist = np.array([twist_k for _, twist_k in pose_twist])
    else:
        # A welded surface: its pose is the constant the station logs (X_WB of a body welded to
        # the world does not depend on q), its velocity zero.
        source = diagram.GetSubsystemByName("surface_pose")
        flat = source.get_source_value(source.GetMyContextFromRoot(context)).value()
        pose, twist = np.tile(flat, (len(t), 1)), np.zeros((len(t), 6))
    F = np.zeros((len(t), 3))
    # Only the steps with a contact force need the Jacobian: W = 0 exactly where tau_c = 0.
    steps = np.flatnonzero(tau.any(axis=1))
    J = np.empty((len(steps), 6, nv))
    for i, k in enumerate(steps):
        plant.SetPositionsAndVelocities(plant_context, x[max(k - lag, 0)])
        J[i] = plant.CalcJacobianSpatialVelocity(
            plant_context, JacobianWrtVariable.kV, tool_body.body_frame(), np.zeros(3),
            plant.world_frame(), plant.world_frame(),
        )  # fmt: skip
    if len(steps):
        F[steps] = _least_squares_wrenches(J, tau[steps])[:, 3:]
    plant_logs = {
        "p_WT": p, "v_WT": v, "F_T_W": F, "surface_pose": pose, "surface_velocity": twist,
    }  # fmt: skip
    add_surface_kinematics(plant_logs, setup.true_surface)
    out = {"t_plant": t}
    for name in ("F_T_W", "p_WT", "v_WT", "xn", "vn", "f_normal", "p_task"):
        out[f"{name}_plant"] = plant_logs[name]
    return out


def _least_squares_wrenches(J: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """``W_k`` solving ``tau_k = J_k^T W_k`` in least squares for every k at once (what
    ``np.linalg.lstsq`` solves step by step, ~20 us a step in a Python loop): a stacked QR of
    ``J_k^T`` where it has full column rank (as many joints as wrench components, or more, away
    from a singular posture), ``lstsq`` for the other steps (its minimum-norm solution)."""
    A = J.transpose(0, 2, 1)  # (n, nv, 6)
    W = np.empty((len(A), 6))
    full = np.zeros(len(A), dtype=bool)
    if A.shape[1] >= 6:
        Q, R = np.linalg.qr(A)
        d = np.abs(np.diagonal(R, axis1=1, axis2=2))
        full = d.min(axis=1) > 1e-9 * d.max(axis=1)
        Qt_tau = np.einsum("nji,nj->ni", Q[full], tau[full])
        W[full] = np.linalg.solve(R[full], Qt_tau[..., None])[..., 0]
    for k in np.flatnonzero(~full):
        W[k] = np.linalg.lstsq(A[k], tau[k], rcond=None)[0]
    return W


def add_surface_kinematics(logs: dict, surface) -> None:
    """``xn``, ``vn``, ``n_W``, ``f_normal`` and ``p_task``: the tool's distance to the (believed)
    surface, its normal velocity relative to the surface, the local normal, the contact force along
    it, and the tool's position in the task's frame, at every tick.

    A moving surface (logged ``surface_pose`` not constant) is followed tick by tick: the law's
    surface moves with ``X_WS(t) X_WS(0)^-1`` and the tool's position is mapped back by its inverse,
    so contact and leave points are measured in the moving surface's frame.
    """
    p, v = logs["p_WT"], logs["v_WT"]
    d = p.shape[1]
    pose = logs.get("surface_pose")
    moving = pose is not None and np.ptp(pose, axis=0).max() > 1e-12
    if not moving:
        xn, Q = surface.local_frame(p)
        n = Q[:, :, 0]
        v_rel = v
        p_task = p
    else:
        # All ticks at once: the surface moved by x -> R x + shift, seen from the tool mapped back
        # by the inverse motion (a rigid motion keeps distances; the normal turns with R).
        t0, R0 = pose[0, :3], pose[0, 3:].reshape(3, 3)
        tk, Rk = pose[:, :3], pose[:, 3:].reshape(-1, 3, 3)
        R = Rk @ R0.T  # the motion since t = 0: x -> R x + (tk - R t0)
        shift = tk - R @ t0
        Rd = R[:, :d, :d]
        p_task = np.einsum("nji,nj->ni", Rd, p - shift[:, :d])
        xn, Q = surface.local_frame(p_task)
        n = np.einsum("nij,nj->ni", Rd, Q[:, :, 0])
        w, vs = logs["surface_velocity"][:, :3], logs["surface_velocity"][:, 3:]
        r = np.zeros((len(p), 3))
        r[:, :d] = p - tk[:, :d]
        v_rel = v - (vs + np.cross(w, r))[:, :d]
    logs["xn"] = xn
    logs["n_W"] = np.ascontiguousarray(n)
    logs["vn"] = np.einsum("ni,ni->n", v_rel, n)
    logs["p_task"] = p_task
    n3 = np.zeros((n.shape[0], 3))
    n3[:, :d] = n
    logs["f_normal"] = np.einsum("ni,ni->n", logs["F_T_W"], n3)


def RunScenario(scenario: Scenario | Setup, meshcat=None, recording: bool = False) -> RunResult:
    """Simulates ``scenario`` (resolved once here, unless it is a ``Setup`` already) for its
    ``duration`` seconds and measures its impacts."""
    setup = resolve(scenario)
    scenario = setup.scenario
    diagram = setup.station.make_station(setup, meshcat=meshcat)
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    setup.station.set_initial_state(diagram, context, setup)
    if meshcat is not None and recording:
        meshcat.StartRecording(set_visualizations_while_recording=False)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(scenario.duration)
    wall = time.perf_counter() - start
    if meshcat is not None and recording:
        meshcat.StopRecording()  # published by ``replay.WriteReplay``, with the force arrow
    logs = collect_logs(diagram, context, setup)
    # Built as the schema: a key that is not a ``RunMetrics`` field is a TypeError here.
    record = RunMetrics(
        scenario=scenario.name,
        modulated=scenario.modulation.enabled,
        law=law_name(scenario),
        **impact_metrics(logs, impact_spec(scenario)),
        **arm_metrics(logs, scenario.modulation.delta, **arm_limits(diagram)),
        **objective1_metrics(logs, setup.law.params, scenario.surface_offset),
        sim_time=float(scenario.duration),
        wall_time=wall,
        realtime_factor=scenario.duration / wall if wall > 0 else None,
    )
    metrics = dataclasses.asdict(record)
    return RunResult(scenario, logs, metrics, setup)


def without_modulation(scenario: Scenario, baseline: str | None = None) -> Scenario:
    """The same scenario with the law off: its baseline (M = I unless ``baseline`` says else)."""
    modulation = dataclasses.replace(
        scenario.modulation, enabled=False, baseline=baseline or scenario.modulation.baseline
    )
    return dataclasses.replace(scenario, modulation=modulation)


def paper_law(scenario: Scenario) -> Scenario:
    """The same scenario under the paper's law exactly: the extensions beyond it off
    (``modulation.approach_depth = 0``, ``contact_force = 0``, ``departure_lead = 0``)."""
    modulation = dataclasses.replace(
        scenario.modulation, approach_depth=0.0, contact_force=0.0, departure_lead=0.0
    )
    return dataclasses.replace(scenario, modulation=modulation)


def RunModes(scenario: Scenario) -> dict:
    """``{"held contact": ..., "paper's law": ...}``: ``scenario`` as given (its extensions beyond
    the paper at their values) and under ``paper_law``, two ``RunResult``s."""
    return {"held contact": RunScenario(scenario), "paper's law": RunScenario(paper_law(scenario))}


def write_result(result: RunResult, output_dir: Path) -> None:
    """``metrics.json``, ``logs.npz`` and ``scenario.yaml`` in ``output_dir``."""
    output_dir.mkdir(parents=True, exist_ok=True)
    (output_dir / "metrics.json").write_text(json.dumps(result.metrics, indent=2) + "\n")
    np.savez_compressed(output_dir / "logs.npz", **result.logs)
    dump_scenario(result.scenario, output_dir / "scenario.yaml")


#: Headline metrics of a convergence check, with the scale below which a change is measured
#: against that scale instead of the value (derived from ``records.RunMetrics``).
CONVERGENCE_METRICS = records.convergence_floors()


def refined(scenario: Scenario) -> Scenario:
    """The same scenario with the plant step halved and the hydroelastic mesh twice as fine."""
    contact = dataclasses.replace(
        scenario.contact, resolution_hint=scenario.contact.resolution_hint / 2
    )
    plant = copy.copy(scenario.plant)  # Drake's struct: copied, then changed
    plant.time_step = scenario.plant.time_step / 2
    return dataclasses.replace(scenario, plant=plant, contact=contact)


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
