"""Benchmarks (``drake-contact bench ...``): speed is measured here, never in tests."""

import json
import time
from pathlib import Path

import numpy as np

from drake_contact.modulation import ContactTransitionLaw, ModulationParams, PlaneSurface, Task


def _best_of(fn, repeats: int, number: int) -> float:
    """The best per-call time (s) of ``number`` calls, over ``repeats`` rounds."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def bench_law(dim: int = 3, batch: int = 200_000, output_dir: Path | None = None) -> dict:
    """Time one single-state call of the law and the throughput of the vectorised form."""
    rng = np.random.default_rng(0)
    surface = PlaneSurface(np.eye(dim)[-1], np.zeros(dim))
    law = ContactTransitionLaw(
        surface, ModulationParams(rho=0.2), Task(contact_point=np.zeros(dim))
    )
    x = rng.uniform(-0.5, 0.5, (batch, dim))
    x[:, -1] = rng.uniform(-0.01, 0.3, batch)
    xdot = rng.normal(scale=0.3, size=(batch, dim))
    f = rng.normal(size=(batch, dim))
    phases = rng.integers(0, 3, batch)
    single = _best_of(lambda: law.evaluate(x[0], xdot[0], f[0], 1), repeats=5, number=2000)
    step = _best_of(lambda: law.step(1, x[0], xdot[0], f[0]), repeats=5, number=2000)
    vectorised = _best_of(lambda: law.evaluate(x, xdot, f, phases), repeats=5, number=3)
    result = {
        "benchmark": "law",
        "dim": dim,
        "single_call_us": single * 1e6,
        "single_step_us": step * 1e6,
        "batch": batch,
        "batch_states_per_s": batch / vectorised,
        "target_states_per_s": 1e6,
    }
    if output_dir is not None:
        output_dir.mkdir(parents=True, exist_ok=True)
        (output_dir / "bench.json").write_text(json.dumps(result, indent=2) + "\n")
    return result


def print_law(result: dict) -> None:
    print(f"law, d = {result['dim']}")
    print(f"  single-state evaluate: {result['single_call_us']:.1f} us per call")
    print(f"  single-state step (phase + law): {result['single_step_us']:.1f} us per call")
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
    if output_dir is not None:
        output_dir.mkdir(parents=True, exist_ok=True)
        (output_dir / "bench.json").write_text(json.dumps(result, indent=2) + "\n")
    return result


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
