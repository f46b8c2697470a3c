"""``drake-contact bench station``: the iiwa station's cost over its plant's, in one process.

The diagrams it times beside the station are ``bench.yardstick``'s: the plant alone, an all-C++
yardstick loop, and the station's plant replayed open loop."""

import os
from pathlib import Path

import numpy as np

from drake_contact import registry
from drake_contact.bench.timing import timed_advance, timing, write_bench

#: s: the simulated time of each timed run of the plant alone (a) and of the closed loop (b).
STATION_SIM_TIME = 3.0
#: The physics that a faster configuration must keep (``tests/test_iiwa_station.py``'s bounds).
#: The leave error is reported, not checked: it is the physical lift-off, which the paper's law
#: does not place at x^l (issue 10).
STATION_CHECKS = {"pre_contact_velocity": 0.011, "contact_error": 0.005}
#: Interleaved (b, c) pairs ``bench station`` takes by default: their median ratio is its measure
#: (issue 30: a best-of ratio moved 30-44 % with the load between (b) and (c)).
STATION_PAIRS = 5
#: s: the M = I run of the physics check, an upper bound: it ends once the unmodulated tool has hit
#: and rebounded off the table for good (``run.ending``; ``tests/test_iiwa_station.py``'s
#: ``leave_identity``).
IDENTITY_CHECK_DURATION = 6.5


def _tool_contact(rig, context, tool_body) -> dict:
    """Where the tool tip ended and the contact force on it at the end of a plant-alone run."""
    from drake_contact.stations.arm import TIP_FRAME

    plant = rig.plant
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


def _rest(rig, q):
    """Sets ``rig`` at rest at the posture ``q`` (its DiffIK and servo from that state)."""
    from drake_contact.systems.joint_servo_command import SetJointServoSample

    def set_state(context):
        plant_context = rig.plant.GetMyMutableContextFromRoot(context)
        rig.plant.SetPositions(plant_context, q)
        rig.plant.SetVelocities(plant_context, np.zeros_like(q))
        if rig.diff_ik is not None:
            rig.diff_ik.SetPositions(rig.diff_ik.GetMyMutableContextFromRoot(context), q)
        if rig.servo is not None:
            SetJointServoSample(rig.servo, context, np.concatenate([q, np.zeros_like(q)]))

    return set_state


def _plant_replay(setup, rig, set_state, sim_time: float, simulator_config):
    """(b)'s plant alone: the station's plant driven open loop by the desired state and actuation
    its plant received at every plant step of (b), recorded here in a run of (b) stepped one
    plant step at a time (``bench.yardstick.MakePlantReplay``). The same motion, bit for bit
    (checked: the final states are equal), so its time is what (b)'s plant costs alone: the
    sliding, lifting tool of (b), not (a)'s resting one. Returns ``(rig, x_final_of_b)``."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

    from drake_contact.bench.yardstick import MakePlantReplay

    plant, arm = rig.plant, rig.arm
    simulator = Simulator(rig.diagram)
    ApplySimulatorConfig(simulator_config, simulator)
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
    return MakePlantReplay(setup, times, desired, actuation), x_final


def check_arm(setup, scenario_name: str) -> None:
    """Refuses, in one line naming ``--scenario``, a scenario whose station has no arm (no
    yardstick to build)."""
    from drake_contact import checks as _v

    if setup.station.arm is None:
        arms = [n for n in registry.station_names() if registry.station(n).arm is not None]
        _v.fail(
            "--scenario", scenario_name, "a scenario of station " + " or ".join(map(repr, arms))
        )


def time_yardstick(setup, sim_time: float = STATION_SIM_TIME, repeats: int = 3) -> dict:
    """(c) alone: the all-C++ yardstick loop of ``bench_station``
    (``bench.yardstick.MakeCxxYardstick``) from the same rest state, best of ``repeats`` runs of
    ``sim_time`` s (``timing``'s dict: ``realtime_factor`` is RTF(c), what ``bench campaign``
    measures a campaign against)."""
    from drake_contact.bench import yardstick as diagrams

    yardstick = diagrams.MakeCxxYardstick(setup)
    state = _rest(yardstick, diagrams.rest_posture(yardstick.plant, setup))
    samples = [
        timed_advance(yardstick.diagram, state, sim_time, setup.scenario.simulator)[:2]
        for _ in range(repeats)
    ]
    return timing(samples, sim_time)


def bench_station(
    scenario_name: str = "leave",
    overrides=(),
    sim_time: float = STATION_SIM_TIME,
    repeats: int = STATION_PAIRS,
    full_run: bool = True,
    output_dir: Path | None = None,
) -> dict:
    """An arm station's cost over its plant's, in one process: ``repeats`` interleaved rounds,
    each diagram's best, and the median of the rounds' own b/c ratios (``pair_ratios``).

    (a) the plant alone (``bench.yardstick.MakePlantAlone``), (c) the all-C++ yardstick loop
    (``MakeCxxYardstick``), (b) the full closed loop (the station) and (b)'s plant replayed open
    loop (``MakePlantReplay``), interleaved, all from the same state: at rest, the tool tip
    ``bench.yardstick.REST_DEPTH`` into the table at the contact point, for ``sim_time`` s; in (b)
    the law slides the tool to x^l and lifts it off. With ``full_run`` also the scenario as
    ``RunScenario`` runs it (its own start and duration), whose metrics, with those of an
    ``IDENTITY_CHECK_DURATION`` M = I run, check that the configuration keeps the physics.
    Wall times are of ``Simulator.AdvanceTo`` alone (not building nor initializing).
    """

    from drake_contact.bench import yardstick as diagrams
    from drake_contact.scenario import load_setup, scenario_to_dict

    setup = load_setup(scenario_name, overrides=list(overrides))
    scenario = setup.scenario
    check_arm(setup, scenario_name)
    rigs = _StationRigs(setup)
    samples, contexts, last_run = rigs.sample(sim_time, repeats, full_run)
    a = timing(samples["a"], sim_time)
    a.update(_tool_contact(rigs.plant_alone, contexts["a"], rigs.tool_body))
    a_free = timing(samples["a_free"], sim_time)
    c = timing(samples["c"], sim_time)
    b = timing(samples["b"], sim_time)
    b_plant = timing(samples["b_plant"], sim_time)
    b_plant["same_motion"] = rigs.replay_is_the_same_motion(contexts["b_plant"])
    ticks = round(sim_time / scenario.controller.period)
    _closed_loop_shares(b, a, a_free, c, b_plant, rigs.contact_logs(contexts["b"]), ticks)
    result = {
        "benchmark": "station",
        "scenario": scenario.name,
        "overrides": list(overrides),
        "plant": scenario_to_dict(scenario)["plant"],
        "contact": scenario_to_dict(scenario)["contact"],
        "collision_geometry": scenario.surface.collision_geometry,
        "start": "both at rest, tool tip at the contact point "
        f"{diagrams.REST_DEPTH * 1e3:g} mm into the table",
        "a_plant_alone": a,
        "a_plant_alone_free": a_free,
        "b_plant_replay": b_plant,
        "c_cxx_yardstick": c,
        "b_closed_loop": b,
        "b_over_a": b["wall_s"] / a["wall_s"],
        "b_over_c": b["wall_s"] / c["wall_s"],
        **pair_ratios(b["walls_s"], c["walls_s"]),
        "b_over_c_cpu": b["cpu_min_s"] / c["cpu_min_s"],
        "b_realtime_factor_cpu": sim_time / b["cpu_min_s"],
        "load_average": list(os.getloadavg()),
        "target_b_over_c": 1.3,  # issue 30, on the median of the pairs
        "aim_b_over_c": 1.15,
        "target_realtime_factor": 6.0,
        "target_controller_per_tick_us": 150.0,
    }
    if full_run:
        r = timing(samples["run"], scenario.duration)
        r.pop("cpu_s")
        r["physics"] = physics_check(setup, last_run)
        result["scenario_run"] = r
    write_bench(result, output_dir)
    return result


def pair_ratios(b_walls, c_walls) -> dict:
    """The b/c ratio of each interleaved round (its (b) over the (c) timed just before it, under
    the same load), their median and spread (``max / min - 1``): a change of the machine's load
    between rounds moves every case of a round alike, so the rounds' ratios hold stiller than a
    ratio of two bests taken at different moments."""
    if len(b_walls) != len(c_walls) or not b_walls:
        raise ValueError(f"pair_ratios: {len(b_walls)} (b) and {len(c_walls)} (c) timings")
    ratios = [float(b) / float(c) for b, c in zip(b_walls, c_walls, strict=True)]
    return {
        "b_over_c_pairs": ratios,
        "b_over_c_median": float(np.median(ratios)),
        "b_over_c_pair_spread": max(ratios) / min(ratios) - 1.0,
    }


class _StationRigs:
    """The four diagrams ``bench_station`` times, built once from ``setup``, and their runs."""

    def __init__(self, setup):
        from drake_contact.bench import yardstick as diagrams
        from drake_contact.stations.station import MakeStation

        self.setup = setup
        self.plant_alone, self.q0, self.tool_body = diagrams.MakePlantAlone(setup)
        self.plant_free, self.q_free, _ = diagrams.MakePlantAlone(setup, in_contact=False)
        self.yardstick = diagrams.MakeCxxYardstick(setup)
        self.station = MakeStation(setup)
        self.closed_loop = diagrams.StationRig(self.station)
        self.replay = None

    def sample(self, sim_time: float, repeats: int, full_run: bool):
        """``repeats`` interleaved timings of each diagram (and of the scenario's own run with
        ``full_run``): ``(samples, last contexts, last run)``."""
        from drake_contact.run import RunScenario

        simulator = self.setup.scenario.simulator
        self.replay, self.x_final_b = _plant_replay(
            self.setup, self.closed_loop, _rest(self.closed_loop, self.q0), sim_time, simulator
        )
        cases = {
            "a": (self.plant_alone, self.q0),
            "a_free": (self.plant_free, self.q_free),
            "c": (self.yardstick, self.q0),
            "b": (self.closed_loop, self.q0),
            "b_plant": (self.replay, self.q0),
        }
        samples = {name: [] for name in (*cases, "run")}
        contexts, run = {}, None
        for _ in range(repeats):  # interleaved, so a change of load hits every case alike
            for name, (rig, q) in cases.items():
                wall, cpu, contexts[name] = timed_advance(
                    rig.diagram, _rest(rig, q), sim_time, simulator
                )
                samples[name].append((wall, cpu))
            if full_run:
                run = RunScenario(self.setup)
                samples["run"].append((run.metrics.wall_time, run.metrics.wall_time))
        return samples, contexts, run

    def replay_is_the_same_motion(self, context) -> bool:
        """(b)'s plant replayed ended in (b)'s final state, bit for bit."""
        plant = self.replay.plant
        x = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(context))
        return bool(np.array_equal(x, self.x_final_b))

    def contact_logs(self, context):
        from drake_contact.run import collect_logs

        return collect_logs(self.station, context, self.setup)


def _closed_loop_shares(b: dict, a: dict, a_free: dict, c: dict, b_plant: dict, logs, ticks):
    """(b)'s time split into its plant's share and the controller's and loggers', per tick."""
    b["contact_fraction"] = float(np.mean(logs.f_normal > 0.0))
    b["max_normal_force_N"] = float(np.max(logs.f_normal))
    # The plant's share of (b), estimated from (a) and the free plant in (b)'s contact mix; the
    # rest is what the controller systems, the loggers and their events cost.
    f = b["contact_fraction"]
    plant_share = f * a["wall_s"] + (1.0 - f) * a_free["wall_s"]
    b["plant_estimate_s"] = plant_share
    b["controller_s"] = b["wall_s"] - plant_share
    b["controller_per_tick_us"] = 1e6 * (b["wall_s"] - plant_share) / ticks
    # What (b) costs beyond the all-C++ loop: the Python systems, their crossings, the extra
    # loggers (and the plant's extra work while the tool slides, which (c) does not do).
    b["beyond_yardstick_per_tick_us"] = 1e6 * (b["wall_s"] - c["wall_s"]) / ticks
    # (b)'s own plant, replayed open loop: what the controller and logging cost beyond it.
    b["plant_replay_s"] = b_plant["wall_s"]
    b["controller_per_tick_us_replay"] = 1e6 * (b["wall_s"] - b_plant["wall_s"]) / ticks


def physics_check(setup, run) -> dict:
    """The scenario's run ``run`` and an ``IDENTITY_CHECK_DURATION`` M = I run of it: the physics
    a faster configuration must keep (``STATION_CHECKS``, one impact, no hop, M = I bounces)."""
    from drake_contact.run import RunScenario, without_modulation

    m = run.metrics
    identity = RunScenario(without_modulation(setup.varied(duration=IDENTITY_CHECK_DURATION)))
    checks = {
        "modulated_impacts": m.impacts,
        "pre_contact_velocity": m.pre_contact_velocity,
        "contact_error": m.contact_error,
        "leave_error": m.leave_error,
        "identity_impacts": identity.metrics.impacts,
        "identity_stable": identity.metrics.stable,
        "hops": m.hops,
    }
    bounded = [(getattr(m, k), bound) for k, bound in STATION_CHECKS.items()]
    checks["ok"] = bool(
        m.impacts == 1
        and not m.hops
        and identity.metrics.impacts >= 1
        and not identity.metrics.stable
        and all(v is not None and abs(v) <= bound for v, bound in bounded)
    )
    return checks


def print_station(result: dict) -> None:
    a, b = result["a_plant_alone"], result["b_closed_loop"]
    extra = f" ({', '.join(result['overrides'])})" if result["overrides"] else ""
    print(
        f"station '{result['scenario']}'{extra}: {result['start']}, {len(a['walls_s'])} "
        "interleaved rounds (each line: its best)"
    )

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
    ratio, pairs = result["b_over_c_median"], result["b_over_c_pairs"]
    met = "met" if ratio <= result["target_b_over_c"] else "NOT met"
    print(
        f"  b/c = {ratio:.2f}, the median of {len(pairs)} rounds' ratios "
        f"({', '.join(f'{r:.2f}' for r in pairs)}; spread {100 * result['b_over_c_pair_spread']:.0f} %)"
        f" (target <= {result['target_b_over_c']}, aim {result['aim_b_over_c']}: {met})"
    )
    if len(pairs) < STATION_PAIRS:
        print(f"  (fewer than {STATION_PAIRS} rounds: --repeats {STATION_PAIRS} for the measure)")
    print(f"  b/c of the bests: {result['b_over_c']:.2f}")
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
            f"M = I {p['identity_impacts']} impact(s), "
            f"{'contact kept' if p['identity_stable'] else 'contact lost'}"
        )
