"""Benchmarks (``drake-contact bench ...``): speed is measured here, never in tests."""

import json
import os
import time
from pathlib import Path

import numpy as np

from drake_contact.law import (
    ContactTransitionLaw,
    CurvedSurface,
    ModulationParams,
    PlaneSurface,
    Task,
)


def _best_of(fn, repeats: int, number: int) -> float:
    """The best per-call time (s) of ``number`` calls, over ``repeats`` rounds."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def _write_bench(result: dict, output_dir: Path | None) -> None:
    """``output_dir/bench.json``, when a folder is given."""
    if output_dir is not None:
        output_dir.mkdir(parents=True, exist_ok=True)
        (output_dir / "bench.json").write_text(json.dumps(result, indent=2) + "\n")


def _tick_costs(law, x, xdot, f, R, t, f_measured=None) -> dict:
    """Per-call cost (us) of ``tick`` on a static, a moved (R, t) and a translated (I, t) surface,
    and of ``moved`` + ``step``."""
    identity = np.eye(R.shape[0])
    best = {
        "static": _best_of(lambda: law.tick(1, x, xdot, f, f_measured), repeats=7, number=5000),
        "moved": _best_of(
            lambda: law.tick(1, x, xdot, f, f_measured, R=R, t=t), repeats=7, number=5000
        ),
        "translated": _best_of(
            lambda: law.tick(1, x, xdot, f, f_measured, R=identity, t=t), repeats=7, number=5000
        ),
        "moved_then_step": _best_of(
            lambda: law.moved(R, t).step(1, x, xdot, f), repeats=3, number=500
        ),
    }
    return {k: v * 1e6 for k, v in best.items()}


def bench_law(dim: int = 3, batch: int = 200_000, output_dir: Path | None = None) -> dict:
    """Time the single-state paths of the law (``evaluate``, ``step``, ``tick`` on a plane and on
    a sphere, static and moved by ``(R, t)``) and the throughput of the vectorised form."""
    rng = np.random.default_rng(0)
    surface = PlaneSurface(np.eye(dim)[-1], np.zeros(dim))
    task = Task(contact_point=np.zeros(dim), leave_point=0.3 * np.eye(dim)[0])
    law = ContactTransitionLaw(surface, ModulationParams(rho=0.2), task)
    x = rng.uniform(-0.5, 0.5, (batch, dim))
    x[:, -1] = rng.uniform(-0.01, 0.3, batch)
    xdot = rng.normal(scale=0.3, size=(batch, dim))
    f = rng.normal(size=(batch, dim))
    phases = rng.integers(0, 3, batch)
    x0 = np.r_[np.zeros(dim - 1), 0.05]  # inside the transition region, in the band below
    v0 = np.r_[0.05 * np.ones(dim - 1), -0.01]
    f0 = f[0]
    single = _best_of(lambda: law.evaluate(x0, v0, f0, 1), repeats=5, number=2000)
    step = _best_of(lambda: law.step(1, x0, v0, f0), repeats=5, number=2000)
    vectorised = _best_of(lambda: law.evaluate(x, xdot, f, phases), repeats=5, number=3)
    angle = 0.1
    R = np.eye(dim)
    R[:2, :2] = [[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]]
    t = 0.01 * np.ones(dim)
    sphere = CurvedSurface(np.r_[np.zeros(dim - 1), -0.5], 0.5)
    curved = ContactTransitionLaw(sphere, ModulationParams(rho=0.2), task)
    result = {
        "benchmark": "law",
        "dim": dim,
        "single_call_us": single * 1e6,
        "single_step_us": step * 1e6,
        "tick_us": {
            "plane": _tick_costs(law, x0, v0, f0, R, t),
            "sphere": _tick_costs(curved, x0, v0, f0, R, t),
        },
        "tick_target_us": 20.0,
        "batch": batch,
        "batch_states_per_s": batch / vectorised,
        "target_states_per_s": 1e6,
    }
    _write_bench(result, output_dir)
    return result


def print_law(result: dict) -> None:
    print(f"law, d = {result['dim']}")
    print(f"  single-state evaluate: {result['single_call_us']:.1f} us per call")
    print(f"  single-state step (phase + law): {result['single_step_us']:.1f} us per call")
    target = result["tick_target_us"]
    for shape, costs in result["tick_us"].items():
        worst = max(costs["static"], costs["moved"])
        print(
            f"  tick (phase + law), {shape}: static {costs['static']:.1f} us, moved (R, t) "
            f"{costs['moved']:.1f} us, translated (I, t) {costs['translated']:.1f} us "
            f"(target <= {target:.0f}: {'met' if worst <= target else 'NOT met'});"
            f" moved() + step: {costs['moved_then_step']:.0f} us"
        )
    rate = result["batch_states_per_s"]
    print(
        f"  vectorised, N = {result['batch']}: {rate:.3g} states/s "
        f"(target >= {result['target_states_per_s']:.0e}: {'met' if rate >= 1e6 else 'NOT met'})"
    )


def bench_campaign(
    scenario_name: str = "leave", trials: int = 8, output_dir: Path | None = None
) -> dict:
    """The same campaign on 1 and on 2 workers, in one run: wall times, speed-up, time per trial."""
    import tempfile

    from drake_contact.campaign import RunCampaign
    from drake_contact.scenario import load_scenario

    scenario = load_scenario(scenario_name)
    walls = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as folder:
            start = time.perf_counter()
            records = RunCampaign(scenario, trials, Path(folder), workers=workers, progress=False)
            walls[workers] = time.perf_counter() - start
            failures = sum(r["status"] != "ok" for r in records)
    result = {
        "benchmark": "campaign",
        "scenario": scenario_name,
        "trials": trials,
        "wall_1_worker_s": walls[1],
        "wall_2_workers_s": walls[2],
        "speedup": walls[1] / walls[2],
        "time_per_trial_1_worker_s": walls[1] / trials,
        "time_per_trial_2_workers_s": walls[2] / trials,
        "failures": failures,
        "target_speedup": 1.8,
    }
    _write_bench(result, output_dir)
    return result


def bench_assess(
    scenario_name: str = "leave",
    trials: int = 30,
    workers: int = 2,
    baseline: str = "identity",
    output_dir: Path | None = None,
) -> dict:
    """The paired Table I campaign as ``drake-contact assess <scenario> --trials N --workers W
    --baseline identity`` runs it (each trial modulated and with the baseline, then the table and
    the plots), timed end to end: what a campaign user waits for."""
    import resource
    import tempfile

    from drake_contact.assessment import write_assessment
    from drake_contact.campaign import RunCampaign
    from drake_contact.plotting import save_campaign_plots
    from drake_contact.scenario import load_scenario

    scenario = load_scenario(scenario_name)

    def cpu(who):
        usage = resource.getrusage(who)
        return usage.ru_utime + usage.ru_stime

    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        cpu_self, cpu_workers = cpu(resource.RUSAGE_SELF), cpu(resource.RUSAGE_CHILDREN)
        records = RunCampaign(
            scenario, trials, Path(folder), workers=workers, baseline=baseline, progress=False
        )
        # The workers have exited (the pool is shut down): their CPU time is the children's.
        cpu_workers = cpu(resource.RUSAGE_CHILDREN) - cpu_workers
        write_assessment(records, scenario.name, Path(folder), scenario.modulation.delta)
        save_campaign_plots(records, scenario, Path(folder))
        wall = time.perf_counter() - start
        cpu_self = cpu(resource.RUSAGE_SELF) - cpu_self
    runs = len(records)
    result = {
        "benchmark": "assess",
        "scenario": scenario_name,
        "trials": trials,
        "workers": workers,
        "baseline": baseline,
        "runs": runs,
        "failures": sum(r["status"] != "ok" for r in records),
        "wall_s": wall,
        "wall_per_trial_s": wall / trials,
        "estimate_30_trials_s": 30.0 * wall / trials,
        # CPU time of the trials (all workers) and of this process (the table and plots): on a
        # shared machine the wall time depends on the other jobs; this does not, much.
        "workers_cpu_s": cpu_workers,
        "main_cpu_s": cpu_self,
        "cpu_per_trial_s": cpu_workers / trials,
        # What the wall time would be with the workers' cores to themselves.
        "estimate_30_trials_free_cores_s": 30.0 * (cpu_workers / workers + cpu_self) / trials,
        "load_average": list(os.getloadavg()),
        "target_30_trials_s": 90.0,
    }
    _write_bench(result, output_dir)
    return result


def print_assess(result: dict) -> None:
    print(
        f"assess '{result['scenario']}' --trials {result['trials']} --workers {result['workers']} "
        f"--baseline {result['baseline']}: {result['runs']} runs, {result['failures']} failures"
    )
    est = result["estimate_30_trials_s"]
    met = "met" if est <= result["target_30_trials_s"] else "NOT met"
    print(
        f"  wall {result['wall_s']:.1f} s ({result['wall_per_trial_s']:.2f} s a trial); 30 trials: "
        f"{est:.0f} s (target <= {result['target_30_trials_s']:.0f} s: {met})"
    )
    if "workers_cpu_s" in result:
        print(
            f"  CPU: workers {result['workers_cpu_s']:.1f} s ({result['cpu_per_trial_s']:.2f} s a "
            f"trial), table and plots {result['main_cpu_s']:.1f} s; 30 trials with {result['workers']} "
            f"free cores: {result['estimate_30_trials_free_cores_s']:.0f} s"
        )
    print(f"  load average (1, 5, 15 min): {', '.join(f'{x:.2f}' for x in result['load_average'])}")


def print_campaign(result: dict) -> None:
    print(f"campaign '{result['scenario']}', {result['trials']} trials")
    print(
        f"  1 worker: {result['wall_1_worker_s']:.1f} s ({result['time_per_trial_1_worker_s']:.2f} s/trial)"
    )
    print(
        f"  2 workers: {result['wall_2_workers_s']:.1f} s "
        f"({result['time_per_trial_2_workers_s']:.2f} s/trial)"
    )
    met = "met" if result["speedup"] >= result["target_speedup"] else "NOT met"
    print(f"  speed-up: {result['speedup']:.2f} (target >= {result['target_speedup']}: {met})")


#: s: the simulated time of each timed run of the plant alone (a) and of the closed loop (b).
STATION_SIM_TIME = 3.0
#: m: how far the resting tool tip is set into the table top at the start of (a) and (b).
STATION_REST_DEPTH = 1e-4
#: The physics that a faster configuration must keep (``tests/test_iiwa_station.py``'s bounds).
#: The leave error is reported, not checked: it is now the physical lift-off, which under the
#: paper's law is ~110 mm before x^l (issue 10; an xfail in the tests).
STATION_CHECKS = {"pre_contact_velocity": 0.011, "contact_error": 0.005}
#: s: the M = I run of the physics check: leave's unmodulated tool hits at ~1.9 s, rebounds 75 mm and
#: lands again at ~5.7 s (``tests/test_iiwa_station.py``'s ``leave_identity``).
IDENTITY_CHECK_DURATION = 6.5


def _rest_posture(plant, scenario, in_contact: bool = True) -> np.ndarray:
    """The arm's joint positions with the tool normal to the table, its tip at the contact point
    moved onto the physical table top and ``STATION_REST_DEPTH`` into it (or, ``in_contact``
    false, at the scenario's ``initial_position``, clear of the table)."""
    from drake_contact.stations.common import true_surface_point
    from drake_contact.stations.iiwa import SolveToolIK

    n = np.asarray(scenario.surface.normal, float)
    n = n / np.linalg.norm(n)
    c = np.asarray(scenario.contact_point, float)
    p = c + (n @ (true_surface_point(scenario) - c) - STATION_REST_DEPTH) * n
    if not in_contact:
        p = np.asarray(scenario.initial_position, float)
    q0 = SolveToolIK(plant, p, n)
    if q0 is None:
        raise ValueError(
            f"{p.tolist()} is out of the arm's reach with the tool normal to the table"
        )
    return q0


def _plant_alone(scenario, in_contact: bool = True):
    """(a): the station's plant and scene graph (``AddIiwaPlant``) alone, the tool resting on the
    table: the joint servo (the station's ``Kd = 2 M_jj omega_s`` with ``Kp = M_jj omega_s^2``)
    holds the rest posture, a constant actuation cancels gravity there. No controller systems.
    ``in_contact`` false: the same, the tool held at ``initial_position`` instead."""
    from pydrake.multibody.tree import PdControllerGains
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    from drake_contact.stations.iiwa import (
        JOINTS,
        AddIiwaPlant,
        PlantBlocks,
        nominal_mass_matrix_diagonal,
    )

    builder = DiagramBuilder()
    plant, _, arm, tool_body = AddIiwaPlant(builder, **PlantBlocks(scenario))
    w = scenario.controller.servo_bandwidth
    for name, m in zip(JOINTS, nominal_mass_matrix_diagonal(), strict=True):
        plant.GetJointActuatorByName(name, arm).set_controller_gains(
            PdControllerGains(p=m * w * w, d=2.0 * m * w)
        )
    plant.Finalize()
    plant.set_name("plant")
    q0 = _rest_posture(plant, scenario, in_contact)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    tau = -plant.CalcGravityGeneralizedForces(context)
    u = np.linalg.lstsq(plant.MakeActuationMatrix(), tau, rcond=None)[0]
    desired = builder.AddNamedSystem(
        "desired_state", ConstantVectorSource(np.concatenate([q0, np.zeros_like(q0)]))
    )
    builder.Connect(desired.get_output_port(), plant.get_desired_state_input_port(arm))
    actuation = builder.AddNamedSystem("gravity_compensation", ConstantVectorSource(u))
    builder.Connect(actuation.get_output_port(), plant.get_actuation_input_port())
    diagram = builder.Build()
    diagram.set_name(f"plant_alone[{scenario.name}]")
    return diagram, q0, tool_body


def _cxx_yardstick(scenario):
    """(c): the closed loop a user would have written without Python, from the station's own
    plant (``AddServoedIiwaPlant``) and parameters: the station's velocity servo gains
    (``Kp = 0``, ``Kd = 2 M_jj omega_s``), its ``JointServoCommand`` (C++), ``InverseDynamics``
    feed-forward on the same control plant, a ``DifferentialInverseKinematicsIntegrator`` with the
    station's parameters holding the tool tip's rest pose, and six ``VectorLogSink`` at the
    controller period. Returns the Diagram; start it like (b) with the tool resting at x^c."""
    from pydrake.common.value import AbstractValue
    from pydrake.systems.controllers import InverseDynamics
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantValueSource, LogVectorOutput

    from drake_contact.stations.iiwa import (
        JOINTS,
        TIP_FRAME,
        AddServoedIiwaPlant,
        MakeControlPlant,
        MakeDiffIK,
    )
    from drake_contact.systems.joint_servo_command import JointServoCommand

    h, w = scenario.controller.period, scenario.controller.servo_bandwidth
    builder = DiagramBuilder()
    plant, _, arm, tool_body = AddServoedIiwaPlant(builder, scenario)
    control = MakeControlPlant(gravity=scenario.gravity)
    q0 = _rest_posture(control, scenario)
    control_context = control.CreateDefaultContext()
    control.SetPositions(control_context, q0)
    X_WE = control.GetFrameByName(TIP_FRAME).CalcPoseInWorld(control_context)
    diff_ik = builder.AddNamedSystem("diff_ik", MakeDiffIK(control, h))
    pose = builder.AddNamedSystem("pose", ConstantValueSource(AbstractValue.Make(X_WE)))
    use_state = builder.AddNamedSystem("use_state", ConstantValueSource(AbstractValue.Make(True)))
    builder.Connect(pose.get_output_port(), diff_ik.GetInputPort("X_AE_desired"))
    builder.Connect(use_state.get_output_port(), diff_ik.GetInputPort("use_robot_state"))
    builder.Connect(plant.get_state_output_port(arm), diff_ik.GetInputPort("robot_state"))
    servo = builder.AddNamedSystem(
        "servo_command", JointServoCommand(len(JOINTS), h, w, scenario.plant.time_step)
    )
    builder.Connect(diff_ik.GetOutputPort("joint_positions"), servo.GetInputPort("q_cmd"))
    builder.Connect(plant.get_state_output_port(arm), servo.GetInputPort("state"))
    builder.Connect(servo.GetOutputPort("desired_state"), plant.get_desired_state_input_port(arm))
    feedforward = builder.AddNamedSystem("feedforward", InverseDynamics(control))
    feedforward.control_plant = control
    builder.Connect(
        servo.GetOutputPort("desired_acceleration"),
        feedforward.get_input_port_desired_acceleration(),
    )
    builder.Connect(plant.get_state_output_port(arm), feedforward.get_input_port_estimated_state())
    builder.Connect(feedforward.get_output_port(), plant.get_actuation_input_port(arm))
    for port in (
        plant.get_state_output_port(),
        plant.get_state_output_port(arm),
        diff_ik.GetOutputPort("joint_positions"),
        servo.GetOutputPort("desired_state"),
        servo.GetOutputPort("desired_acceleration"),
        feedforward.get_output_port(),
    ):
        LogVectorOutput(port, builder, publish_period=h)
    diagram = builder.Build()
    diagram.set_name(f"cxx_yardstick[{scenario.name}]")
    return diagram


def _plant_replay(scenario, station, set_state, sim_time: float):
    """(b)'s plant alone: the station's plant (``AddIiwaPlant`` with its servo gains) driven open
    loop by the desired state and actuation its plant received at every plant step of (b),
    recorded here in a run of (b) stepped one plant step at a time, and replayed by C++
    ``TrajectorySource``s (zero-order holds at the plant steps). The same motion, bit for bit
    (checked: the final states are equal), so its time is what (b)'s plant costs alone: the
    sliding, lifting tool of (b), not (a)'s resting one. Returns ``(diagram, x_final_of_b)``."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    from drake_contact.stations.iiwa import AddServoedIiwaPlant

    plant = station.GetSubsystemByName("plant")
    arm = plant.GetModelInstanceByName("iiwa14")
    simulator = Simulator(station)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    set_state(context)
    simulator.Initialize()
    plant_context = plant.GetMyContextFromRoot(context)
    h = plant.time_step()
    times, desired, actuation = [], [], []
    for j in range(int(round(sim_time / h))):
        times.append(context.get_time())
        desired.append(plant.get_desired_state_input_port(arm).Eval(plant_context).copy())
        actuation.append(plant.get_actuation_input_port(arm).Eval(plant_context).copy())
        simulator.AdvanceTo((j + 1) * h)
    x_final = plant.GetPositionsAndVelocities(plant_context).copy()
    builder = DiagramBuilder()
    replay, _, replay_arm, _ = AddServoedIiwaPlant(builder, scenario)
    breaks = np.append(times, times[-1] + h)
    for values, port in (
        (desired, replay.get_desired_state_input_port(replay_arm)),
        (actuation, replay.get_actuation_input_port(replay_arm)),
    ):
        samples = np.array(values + values[-1:]).T
        source = builder.AddSystem(
            TrajectorySource(PiecewisePolynomial.ZeroOrderHold(breaks, samples))
        )
        builder.Connect(source.get_output_port(), port)
    diagram = builder.Build()
    diagram.set_name(f"plant_replay[{scenario.name}]")
    return diagram, x_final


def _timed_advance(diagram, set_state, sim_time: float, simulator_config=None):
    """Simulates ``diagram`` from ``set_state`` for ``sim_time`` s under Drake's
    ``simulator_config`` (a scenario's ``simulator``); returns (wall, cpu, context)."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig

    simulator = Simulator(diagram)
    ApplySimulatorConfig(simulator_config or SimulatorConfig(), simulator)
    context = simulator.get_mutable_context()
    set_state(context)
    simulator.Initialize()
    wall, cpu = time.perf_counter(), time.process_time()
    simulator.AdvanceTo(sim_time)
    return time.perf_counter() - wall, time.process_time() - cpu, context


def _tool_contact(diagram, context, tool_body) -> dict:
    """Where the tool tip ended and the contact force on it at the end of a plant-alone run."""
    from drake_contact.stations.iiwa import TIP_FRAME

    plant = diagram.GetSubsystemByName("plant")
    plant_context = plant.GetMyContextFromRoot(context)
    tip = plant.GetFrameByName(TIP_FRAME, tool_body.model_instance())
    results = plant.get_contact_results_output_port().Eval(plant_context)
    force = np.zeros(3)
    for i in range(results.num_hydroelastic_contacts()):
        force += np.abs(results.hydroelastic_contact_info(i).F_Ac_W().translational())
    return {
        "p_tip": tip.CalcPoseInWorld(plant_context).translation().tolist(),
        "contact_force_N": float(np.linalg.norm(force)),
        "hydroelastic_contacts": results.num_hydroelastic_contacts(),
        "point_contacts": results.num_point_pair_contacts(),
    }


def _timing(samples: list[tuple[float, float]], sim_time: float) -> dict:
    walls = [w for w, _ in samples]
    best = int(np.argmin(walls))
    return {
        "wall_s": walls[best],
        "cpu_s": samples[best][1],
        # On a shared machine the process's CPU time is the steadier measure.
        "cpu_min_s": min(c for _, c in samples),
        "walls_s": walls,
        "spread": max(walls) / min(walls) - 1.0,
        "sim_time_s": sim_time,
        "realtime_factor": sim_time / walls[best],
    }


def bench_station(
    scenario_name: str = "leave",
    overrides=(),
    sim_time: float = STATION_SIM_TIME,
    repeats: int = 3,
    full_run: bool = True,
    output_dir: Path | None = None,
) -> dict:
    """The iiwa station's cost over its plant's, in one process, best of ``repeats``.

    (a) the plant alone (``_plant_alone``), (c) the all-C++ yardstick loop (``_cxx_yardstick``),
    (b) the full closed loop (``MakeContactStation``) and (b)'s plant replayed open loop
    (``_plant_replay``), interleaved, all from the same state: at rest, the tool tip ``STATION_REST_DEPTH`` into the table at the
    contact point, for ``sim_time`` s; in (b) the law slides the tool to x^l and lifts it off. With
    ``full_run`` also the scenario as ``RunScenario`` runs it (its own start and duration), whose
    metrics, with those of an ``IDENTITY_CHECK_DURATION`` M = I run, check that the configuration
    keeps the physics.
    Wall times are of ``Simulator.AdvanceTo`` alone (not building nor initializing).
    """
    import dataclasses

    from drake_contact.run import RunScenario, collect_logs, without_modulation
    from drake_contact.scenario import load_setup, scenario_to_dict
    from drake_contact.stations.iiwa import MakeContactStation
    from drake_contact.systems.joint_servo_command import SetJointServoSample

    setup = load_setup(scenario_name, overrides=list(overrides))
    scenario = setup.scenario
    if scenario.station != "iiwa":
        raise ValueError(f"--scenario = {scenario_name!r} is invalid: allowed an iiwa scenario")
    plant_alone, q0, tool_body = _plant_alone(scenario)
    plant_free, q_free, _ = _plant_alone(scenario, in_contact=False)
    yardstick = _cxx_yardstick(scenario)
    station = MakeContactStation(setup)

    def rest(diagram, q=q0):
        def set_state(context):
            plant = diagram.GetSubsystemByName("plant")
            plant_context = plant.GetMyMutableContextFromRoot(context)
            plant.SetPositions(plant_context, q)
            plant.SetVelocities(plant_context, np.zeros_like(q))
            if diagram.HasSubsystemNamed("diff_ik"):
                diff_ik = diagram.GetSubsystemByName("diff_ik")
                diff_ik.SetPositions(diff_ik.GetMyMutableContextFromRoot(context), q)
            if diagram.HasSubsystemNamed("servo_command"):
                SetJointServoSample(
                    diagram.GetSubsystemByName("servo_command"),
                    context,
                    np.concatenate([q, np.zeros_like(q)]),
                )

        return set_state

    replay, x_final_b = _plant_replay(scenario, station, rest(station), sim_time)
    samples = {"a": [], "a_free": [], "c": [], "b": [], "b_plant": [], "run": []}
    for _ in range(repeats):  # interleaved, so a change of load hits every case alike
        wall, cpu, context_a = _timed_advance(
            plant_alone, rest(plant_alone), sim_time, scenario.simulator
        )
        samples["a"].append((wall, cpu))
        wall, cpu, _ = _timed_advance(
            plant_free, rest(plant_free, q_free), sim_time, scenario.simulator
        )
        samples["a_free"].append((wall, cpu))
        wall, cpu, _ = _timed_advance(yardstick, rest(yardstick), sim_time, scenario.simulator)
        samples["c"].append((wall, cpu))
        wall, cpu, context_b = _timed_advance(station, rest(station), sim_time, scenario.simulator)
        samples["b"].append((wall, cpu))
        wall, cpu, context_replay = _timed_advance(
            replay, rest(replay), sim_time, scenario.simulator
        )
        samples["b_plant"].append((wall, cpu))
        if full_run:
            run = RunScenario(setup)
            samples["run"].append((run.metrics["wall_time"], run.metrics["wall_time"]))
    a = _timing(samples["a"], sim_time)
    a.update(_tool_contact(plant_alone, context_a, tool_body))
    a_free = _timing(samples["a_free"], sim_time)
    c = _timing(samples["c"], sim_time)
    b = _timing(samples["b"], sim_time)
    logs = collect_logs(station, context_b, setup)
    b["contact_fraction"] = float(np.mean(logs["f_normal"] > 0.0))
    b["max_normal_force_N"] = float(np.max(logs["f_normal"]))
    # The plant's share of (b), estimated from (a) and the free plant in (b)'s contact mix; the
    # rest is what the controller systems, the loggers and their events cost.
    f = b["contact_fraction"]
    plant_share = f * a["wall_s"] + (1.0 - f) * a_free["wall_s"]
    ticks = round(sim_time / scenario.controller.period)
    b["plant_estimate_s"] = plant_share
    b["controller_s"] = b["wall_s"] - plant_share
    b["controller_per_tick_us"] = 1e6 * (b["wall_s"] - plant_share) / ticks
    # What (b) costs beyond the all-C++ loop: the Python systems, their crossings, the extra
    # loggers (and the plant's extra work while the tool slides, which (c) does not do).
    b["beyond_yardstick_per_tick_us"] = 1e6 * (b["wall_s"] - c["wall_s"]) / ticks
    # (b)'s own plant, replayed open loop: what the controller and logging cost beyond it.
    b_plant = _timing(samples["b_plant"], sim_time)
    replay_plant = replay.GetSubsystemByName("plant")
    b_plant["same_motion"] = bool(
        np.array_equal(
            replay_plant.GetPositionsAndVelocities(
                replay_plant.GetMyContextFromRoot(context_replay)
            ),
            x_final_b,
        )
    )
    b["plant_replay_s"] = b_plant["wall_s"]
    b["controller_per_tick_us_replay"] = 1e6 * (b["wall_s"] - b_plant["wall_s"]) / ticks
    result = {
        "benchmark": "station",
        "scenario": scenario.name,
        "overrides": list(overrides),
        "plant": scenario_to_dict(scenario)["plant"],
        "contact": scenario_to_dict(scenario)["contact"],
        "collision_geometry": scenario.surface.collision_geometry,
        "start": "both at rest, tool tip at the contact point "
        f"{STATION_REST_DEPTH * 1e3:g} mm into the table",
        "a_plant_alone": a,
        "a_plant_alone_free": a_free,
        "b_plant_replay": b_plant,
        "c_cxx_yardstick": c,
        "b_closed_loop": b,
        "b_over_a": b["wall_s"] / a["wall_s"],
        "b_over_c": b["wall_s"] / c["wall_s"],
        "b_over_c_cpu": b["cpu_min_s"] / c["cpu_min_s"],
        "b_realtime_factor_cpu": sim_time / b["cpu_min_s"],
        "load_average": list(os.getloadavg()),
        "target_b_over_c": 1.3,
        "target_realtime_factor": 6.0,
        "target_controller_per_tick_us": 150.0,
    }
    if full_run:
        r = _timing(samples["run"], scenario.duration)
        r.pop("cpu_s")
        m = run.metrics
        identity = RunScenario(
            without_modulation(dataclasses.replace(scenario, duration=IDENTITY_CHECK_DURATION))
        )
        checks = {
            "modulated_impacts": m["impacts"],
            "pre_contact_velocity": m["pre_contact_velocity"],
            "contact_error": m["contact_error"],
            "leave_error": m["leave_error"],
            "identity_impacts": identity.metrics["impacts"],
        }
        checks["hops"] = m.get("hops")
        checks["ok"] = bool(
            m["impacts"] == 1
            and not m.get("hops")
            and identity.metrics["impacts"] >= 2
            and all(m[k] is not None and abs(m[k]) <= bound for k, bound in STATION_CHECKS.items())
        )
        r["physics"] = checks
        result["scenario_run"] = r
    _write_bench(result, output_dir)
    return result


def print_station(result: dict) -> None:
    a, b = result["a_plant_alone"], result["b_closed_loop"]
    extra = f" ({', '.join(result['overrides'])})" if result["overrides"] else ""
    print(f"station '{result['scenario']}'{extra}: {result['start']}, best of {len(a['walls_s'])}")

    def line(label, t):
        print(
            f"  {label}: {t['wall_s']:.3f} s wall for {t['sim_time_s']:g} s "
            f"(real-time factor {t['realtime_factor']:.2f}, spread {100 * t['spread']:.0f} %)"
        )

    line("(a) plant alone ", a)
    print(
        f"      tool resting: {a['contact_force_N']:.2f} N, tip at "
        f"{', '.join(f'{x:.4f}' for x in a['p_tip'])} m"
    )
    line("    out of contact", result["a_plant_alone_free"])
    line("(b) closed loop ", b)
    print(
        f"      in contact {100 * b['contact_fraction']:.0f} % of the ticks; plant ~"
        f"{b['plant_estimate_s']:.3f} s, controller and logging ~{b['controller_s']:.3f} s "
        f"({b['controller_per_tick_us']:.0f} us a tick)"
    )
    if "b_plant_replay" in result:
        line("    (b)'s plant replayed", result["b_plant_replay"])
        same = "the same motion" if result["b_plant_replay"]["same_motion"] else "MOTION DIFFERS"
        print(
            f"      ({same}); controller and logging beyond it: "
            f"{b['controller_per_tick_us_replay']:.0f} us a tick"
        )
    line("(c) C++ yardstick", result["c_cxx_yardstick"])
    tick = b["controller_per_tick_us"]
    met = "met" if tick <= result["target_controller_per_tick_us"] else "NOT met"
    print(f"  controller and logging: {tick:.0f} us a tick (target <= 150: {met})")
    print(f"  (b) beyond (c): {b['beyond_yardstick_per_tick_us']:.0f} us a tick")
    print(f"  b/a = {result['b_over_a']:.2f}")
    ratio = result["b_over_c"]
    met = "met" if ratio <= result["target_b_over_c"] else "NOT met"
    print(f"  b/c = {ratio:.2f} (target <= {result['target_b_over_c']}: {met})")
    rtf = b["realtime_factor"]
    met = "met" if rtf >= result["target_realtime_factor"] else "NOT met"
    print(
        f"  real-time factor of (b): {rtf:.2f} (target >= {result['target_realtime_factor']}: {met})"
    )
    print(
        f"  by CPU time (best of each): b/c = {result['b_over_c_cpu']:.2f}, real-time factor of (b) "
        f"{result['b_realtime_factor_cpu']:.2f}"
    )
    print(f"  load average (1, 5, 15 min): {', '.join(f'{x:.2f}' for x in result['load_average'])}")
    if "scenario_run" in result:
        r = result["scenario_run"]
        line("scenario run    ", r)
        p = r["physics"]

        def value(key, scale, unit):
            return (
                "n/a" if p[key] is None else f"{p[key] * scale:.{4 if scale == 1 else 2}f} {unit}"
            )

        print(
            f"      physics {'kept' if p['ok'] else 'CHANGED'}: law {p['modulated_impacts']} "
            f"impact(s), pre-contact {value('pre_contact_velocity', 1, 'm/s')}, contact error "
            f"{value('contact_error', 1e3, 'mm')}, leave error {value('leave_error', 1e3, 'mm')}; "
            f"M = I {p['identity_impacts']} impacts"
        )
