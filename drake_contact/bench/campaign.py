"""``drake-contact bench campaign``: a campaign's wall time end to end, and its speed-up on 2 workers."""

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

    from drake_contact.outputs.campaign_plots import save_campaign_plots
    from drake_contact.outputs.tables import write_assessment
    from drake_contact.scenario import load_setup
    from drake_contact.studies.campaign import RunCampaign

    setup = load_setup(scenario_name)
    scenario = setup.scenario

    def cpu(who):
        usage = resource.getrusage(who)
        return usage.ru_utime + usage.ru_stime

    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        cpu_self, cpu_workers = cpu(resource.RUSAGE_SELF), cpu(resource.RUSAGE_CHILDREN)
        records = RunCampaign(
            setup, trials, Path(folder), workers=workers, baseline=baseline, progress=False
        )
        # The workers have exited (the pool is shut down): their CPU time is the children's.
        cpu_workers = cpu(resource.RUSAGE_CHILDREN) - cpu_workers
        write_assessment(records, scenario, Path(folder))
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
        "failures": sum(not r.ok for r in records),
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
    write_bench(result, output_dir)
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
