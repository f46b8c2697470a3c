"""``drake-contact bench campaign``: a campaign's wall time end to end and its ratio to the all-C++
yardstick loop of ``bench station`` timed just before it (machine-independent), or its speed-up on 2
workers."""

import os
import time
from pathlib import Path

from drake_contact.bench.timing import write_bench


def bench_campaign(
    scenario_name: str = "leave", trials: int = 8, output_dir: Path | None = None
) -> dict:
    """The same campaign on 1 and on 2 workers, in one run: wall times, speed-up, time per trial."""
    import tempfile

    from drake_contact.scenario import load_setup
    from drake_contact.studies.campaign import RunCampaign

    setup = load_setup(scenario_name)
    walls = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as folder:
            start = time.perf_counter()
            records = RunCampaign(setup, trials, Path(folder), workers=workers, progress=False)
            walls[workers] = time.perf_counter() - start
            failures = sum(not r.ok for r in records)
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
    write_bench(result, output_dir)
    return result


#: How far RTF(c) may move between just before and just after a campaign before the ratio is said
#: to be uncertain by that much (issue 30).
RTF_C_MOVE = 0.10
#: The share of the workers' time outside the trials' simulation that issue 30 aims at most for.
TARGET_OUTSIDE_SIMULATION = 0.08

#: The ratio's targets of issue 22 (``wall x workers x RTF(c) / (runs x duration)``), by scenario:
#: ``(at most, aim)``.
TARGET_RATIO = {"leave": (0.9, 0.6), "table1_leave": (1.0, None)}


def campaign_ratio(wall_s: float, workers: int, rtf_c: float, durations) -> float:
    """``wall x workers x RTF(c) / sum(durations)``: the campaign's wall time over what the
    all-C++ yardstick loop (real-time factor ``rtf_c`` on this machine) would take to simulate
    every run's full ``duration`` on all ``workers`` (a paired trial is two runs). 1.0 is the
    C++ loop's time; the machine's speed cancels out."""
    return wall_s * workers * rtf_c / float(sum(durations))


def campaign_figures(records, duration: float, wall_s: float, workers: int, rtf_c: float) -> dict:
    """What ``bench campaign`` reports of a campaign's ``records`` (every run's ``duration`` the
    scenario's): its ratio (``campaign_ratio``), and the simulated seconds of its ok runs (their
    records' ``sim_time``) beside their durations, whose difference early ending will save."""
    ok = [r for r in records if r.ok]
    simulated = sum(r.metrics.sim_time for r in ok)
    return {
        "runs": len(records),
        "duration_s": duration,
        "runs_duration_s": duration * len(records),
        "rtf_c": rtf_c,
        "ratio": campaign_ratio(wall_s, workers, rtf_c, [duration] * len(records)),
        "ok_runs_duration_s": duration * len(ok),
        "simulated_s": simulated,
        "saved_by_early_ending_s": duration * len(ok) - simulated,
    }


def outside_simulation(records, workers_cpu_s: float, workers: int, campaign_wall_s: float) -> dict:
    """What the workers did besides simulating: the ok runs' ``Simulator.AdvanceTo`` time (their
    records' ``wall_time``) against the workers' CPU time and against the time the campaign gave
    them (``workers x`` its wall time, idle tails included). The rest is building stations,
    analysing runs, sending records and waiting."""
    simulated = sum(r.metrics.wall_time for r in records if r.ok and r.metrics.wall_time)
    given = workers * campaign_wall_s
    return {
        "simulation_wall_s": simulated,
        "outside_simulation_of_cpu": 1.0 - simulated / workers_cpu_s if workers_cpu_s > 0 else None,
        "outside_simulation_of_given": 1.0 - simulated / given if given > 0 else None,
        "target_outside_simulation": TARGET_OUTSIDE_SIMULATION,
    }


def bench_assess(
    scenario_name: str = "leave",
    trials: int = 30,
    workers: int = 2,
    baseline: str = "identity",
    output_dir: Path | None = None,
) -> dict:
    """The paired Table I campaign as ``drake-contact assess <scenario> --trials N --workers W
    --baseline identity`` runs it (each trial modulated and with the baseline, then the table and
    the plots), timed end to end: what a campaign user waits for; and its ratio to the all-C++
    yardstick loop of ``bench station``, timed in this process just before the campaign (and
    again just after: how much the machine's speed moved meanwhile)."""
    import resource
    import tempfile

    from drake_contact import checks as _v
    from drake_contact.bench.station import STATION_SIM_TIME, check_arm, time_yardstick
    from drake_contact.outputs.campaign_plots import save_campaign_plots
    from drake_contact.outputs.tables import write_assessment
    from drake_contact.scenario import load_setup
    from drake_contact.studies.campaign import RunCampaign

    for name, value in (("--trials", trials), ("--workers", workers)):
        if not isinstance(value, int) or value < 1:
            _v.fail(name, value, "a whole number >= 1")
    setup = load_setup(scenario_name)
    scenario = setup.scenario
    check_arm(setup, scenario_name)

    def cpu(who):
        usage = resource.getrusage(who)
        return usage.ru_utime + usage.ru_stime

    before = time_yardstick(setup)
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        cpu_self, cpu_workers = cpu(resource.RUSAGE_SELF), cpu(resource.RUSAGE_CHILDREN)
        records = RunCampaign(
            setup, trials, Path(folder), workers=workers, baseline=baseline, progress=False
        )
        campaign_wall = time.perf_counter() - start
        # The workers have exited (the pool is shut down): their CPU time is the children's.
        cpu_workers = cpu(resource.RUSAGE_CHILDREN) - cpu_workers
        write_assessment(records, scenario, Path(folder))
        save_campaign_plots(records, scenario, Path(folder))
        wall = time.perf_counter() - start
        cpu_self = cpu(resource.RUSAGE_SELF) - cpu_self
    after = time_yardstick(setup)
    rtf_c = before["realtime_factor"]
    target, aim = TARGET_RATIO.get(scenario_name, (None, None))
    result = {
        "benchmark": "assess",
        "scenario": scenario_name,
        "trials": trials,
        "workers": workers,
        "baseline": baseline,
        "failures": sum(not r.ok for r in records),
        "wall_s": wall,
        **campaign_figures(records, scenario.duration, wall, workers, rtf_c),
        "yardstick": {"before": before, "after": after, "sim_time_s": STATION_SIM_TIME},
        "rtf_c_after": after["realtime_factor"],
        "rtf_c_change": after["realtime_factor"] / rtf_c - 1.0,
        "rtf_c_moved": abs(after["realtime_factor"] / rtf_c - 1.0) > RTF_C_MOVE,
        "campaign_wall_s": campaign_wall,
        **outside_simulation(records, cpu_workers, workers, campaign_wall),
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
        "target_ratio": target,
        "aim_ratio": aim,
    }
    write_bench(result, output_dir)
    return result


def print_assess(result: dict) -> None:
    print(
        f"assess '{result['scenario']}' --trials {result['trials']} --workers {result['workers']} "
        f"--baseline {result['baseline']}: {result['runs']} runs, {result['failures']} failures"
    )
    target, aim = result["target_ratio"], result["aim_ratio"]
    goal = ""
    if target is not None:
        met = "met" if result["ratio"] <= target else "NOT met"
        goal = f" (target <= {target:g}{f', aim {aim:g}' if aim else ''}: {met})"
    print(
        f"  wall {result['wall_s']:.1f} s, ratio {result['ratio']:.2f}{goal} = wall x workers x "
        f"RTF(c) / (runs x duration) = {result['wall_s']:.1f} s x {result['workers']} x "
        f"{result['rtf_c']:.2f} / ({result['runs']} x {result['duration_s']:g} s)"
    )
    y = result["yardstick"]
    change = 100.0 * result["rtf_c_change"]
    print(
        f"  RTF(c), bench station's all-C++ yardstick loop (best of {len(y['before']['walls_s'])} "
        f"x {y['sim_time_s']:g} s): {result['rtf_c']:.2f} just before the campaign, "
        f"{result['rtf_c_after']:.2f} just after ({change:+.0f} %)"
    )
    if result["rtf_c_moved"]:
        print(
            f"  the machine's speed moved by more than {100 * RTF_C_MOVE:.0f} % during the "
            f"campaign: the ratio is uncertain by {abs(change):.0f} %"
        )
    outside = result["outside_simulation_of_cpu"]
    if outside is not None:
        target = result["target_outside_simulation"]
        met = "met" if outside <= target else "NOT met"
        print(
            f"  outside the trials' simulation: {100 * outside:.0f} % of the workers' CPU time "
            f"(target <= {100 * target:.0f} %: {met}), "
            f"{100 * result['outside_simulation_of_given']:.0f} % of workers x campaign wall "
            f"({result['simulation_wall_s']:.1f} s simulating)"
        )
    print(
        f"  simulated {result['simulated_s']:.1f} s of its ok runs' {result['ok_runs_duration_s']:.1f} s"
        f" (saved by early ending: {result['saved_by_early_ending_s']:.1f} s); "
        f"{result['wall_per_trial_s']:.2f} s a trial, 30 trials: {result['estimate_30_trials_s']:.0f} s"
    )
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
