"""``drake-contact bench law``: the cost of one law evaluation, one tick and a vectorised batch."""

from pathlib import Path

import numpy as np

from drake_contact.bench.timing import best_of, write_bench
from drake_contact.law import (
    ContactTransitionLaw,
    CurvedSurface,
    ModulationParams,
    PlaneSurface,
    Task,
)


def _tick_costs(law, x, xdot, f, R, t, f_measured=None) -> dict:
    """Per-call cost (us) of ``tick`` on a static, a moved (R, t) and a translated (I, t) surface,
    and of ``moved`` + ``step``."""
    identity = np.eye(R.shape[0])
    best = {
        "static": best_of(lambda: law.tick(1, x, xdot, f, f_measured), repeats=7, number=5000),
        "moved": best_of(
            lambda: law.tick(1, x, xdot, f, f_measured, R=R, t=t), repeats=7, number=5000
        ),
        "translated": best_of(
            lambda: law.tick(1, x, xdot, f, f_measured, R=identity, t=t), repeats=7, number=5000
        ),
        "moved_then_step": best_of(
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
    single = best_of(lambda: law.evaluate(x0, v0, f0, 1), repeats=5, number=2000)
    step = best_of(lambda: law.step(1, x0, v0, f0), repeats=5, number=2000)
    vectorised = best_of(lambda: law.evaluate(x, xdot, f, phases), repeats=5, number=3)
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
    write_bench(result, output_dir)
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
