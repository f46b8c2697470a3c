"""``drake-contact bench scale``: a campaign of many short trials through a local Dask cluster,
measuring the main process's memory as the trials come in (sampled from ``/proc``, every
``SAMPLE_PERIOD`` s) and the time its report takes to build once they are in (the assessment,
the plots and ``report.html``, from the records in memory). Memory that stays flat as trials
finish is the campaign's streaming at work: records go to ``trials.jsonl`` as they come, a
bounded window of trials is in flight (``studies.dask_runs.DASK_WINDOW_PER_WORKER``) and only the
first ``studies.trials.TRACE_SAMPLE`` trials keep their traces."""

from __future__ import annotations

import os
import tempfile
import threading
import time
from pathlib import Path

from drake_contact.bench.timing import write_bench

#: s between two samples of the main process's resident memory.
SAMPLE_PERIOD = 0.5


def _rss_mb() -> float:
    """The resident memory of this process (MB), from ``/proc/self/statm``."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


class _Sampler(threading.Thread):
    def __init__(self, done_lines):
        super().__init__(daemon=True)
        self.samples: list[tuple[float, int, float]] = []  # (t, trials written, RSS MB)
        self._halt = threading.Event()
        self._lines = done_lines

    def run(self):
        start = time.perf_counter()
        while not self._halt.is_set():
            self.samples.append((time.perf_counter() - start, self._lines(), _rss_mb()))
            self._halt.wait(SAMPLE_PERIOD)

    def stop(self):
        self._halt.set()
        self.join()


def bench_scale(
    scenario_name: str = "planar",
    trials: int = 1000,
    workers: int = 2,
    duration: float = 0.2,
    output_dir: Path | None = None,
) -> dict:
    """``trials`` trials of ``scenario_name`` cut to ``duration`` s through a local Dask cluster
    of ``workers`` processes; the main process's memory while they run and the report's time."""
    from dask.distributed import LocalCluster

    from drake_contact.outputs.campaign_plots import save_campaign_plots
    from drake_contact.outputs.report import write_report
    from drake_contact.outputs.tables import write_assessment
    from drake_contact.scenario import load_setup
    from drake_contact.studies.campaign import RunCampaign

    setup = load_setup(scenario_name, overrides=[f"duration={duration}", "ending.enabled=false"])
    with tempfile.TemporaryDirectory(prefix="bench_scale_") as folder:
        out = Path(folder) / "campaign"
        path = out / "trials.jsonl"

        def written() -> int:
            try:
                with open(path, "rb") as f:
                    return sum(chunk.count(b"\n") for chunk in iter(lambda: f.read(1 << 20), b""))
            except OSError:
                return 0

        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        sampler = _Sampler(written)
        before = _rss_mb()
        try:
            sampler.start()
            start = time.perf_counter()
            records = RunCampaign(
                setup, trials, out, workers=workers, dask_address=cluster.scheduler_address,
                progress=False,
            )  # fmt: skip
            campaign_wall = time.perf_counter() - start
            sampler.stop()
        finally:
            cluster.close()
        start = time.perf_counter()
        write_assessment(records, setup.scenario, out)
        save_campaign_plots(records, setup.scenario, out)
        write_report(out, records)
        report_wall = time.perf_counter() - start
        traces = sum(r.trace is not None for r in records)
        file_mb = path.stat().st_size / 2**20
    samples = sampler.samples
    running = [rss for _, n, rss in samples if n > 0]
    tenth = [rss for _, n, rss in samples if 0 < n <= max(1, trials // 10)]
    result = {
        "benchmark": "scale",
        "scenario": scenario_name,
        "trials": trials,
        "workers": workers,
        "trial_duration_s": duration,
        "failures": sum(not r.ok for r in records),
        "campaign_wall_s": campaign_wall,
        "trials_per_s": trials / campaign_wall,
        "rss_before_mb": before,
        "rss_peak_running_mb": max(running) if running else None,
        "rss_at_first_tenth_mb": max(tenth) if tenth else None,
        "rss_after_campaign_mb": _rss_mb(),
        "report_wall_s": report_wall,
        "records_with_trace": traces,
        "trials_jsonl_mb": file_mb,
        "samples": [[round(t, 2), n, round(rss, 1)] for t, n, rss in samples],
        "load_average": os.getloadavg(),
    }
    write_bench(result, output_dir)
    return result


def print_scale(result: dict) -> None:
    r = result
    print(
        f"bench scale: {r['trials']} trials of {r['scenario']} ({r['trial_duration_s']} s each) "
        f"on {r['workers']} Dask workers: {r['campaign_wall_s']:.1f} s "
        f"({r['trials_per_s']:.2f} trials/s), {r['failures']} failed"
    )
    print(
        f"  main process RSS: {r['rss_before_mb']:.0f} MB before, peak while running "
        f"{r['rss_peak_running_mb'] or float('nan'):.0f} MB (first tenth of the trials: "
        f"{r['rss_at_first_tenth_mb'] or float('nan'):.0f} MB), after {r['rss_after_campaign_mb']:.0f} MB"
    )
    print(
        f"  report (assessment, plots, report.html): {r['report_wall_s']:.1f} s; "
        f"{r['records_with_trace']} records keep a trace; trials.jsonl {r['trials_jsonl_mb']:.1f} MB"
    )
    print(f"  load average: {', '.join(f'{x:.2f}' for x in r['load_average'])}")
