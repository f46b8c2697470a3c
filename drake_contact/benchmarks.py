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
