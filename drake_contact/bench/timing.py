"""What every benchmark shares: best-of timing, a timed simulation and ``bench.json``."""

import time
from pathlib import Path

import numpy as np

from drake_contact.outputs.files import write_json


def best_of(fn, repeats: int, number: int) -> float:
    """The best per-call time (s) of ``number`` calls, over ``repeats`` rounds."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def write_bench(result: dict, output_dir: Path | None) -> None:
    """``output_dir/bench.json``, when a folder is given."""
    if output_dir is not None:
        output_dir.mkdir(parents=True, exist_ok=True)
        write_json(output_dir / "bench.json", result)


def timed_advance(diagram, set_state, sim_time: float, simulator_config=None):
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


def timing(samples: list[tuple[float, float]], sim_time: float) -> dict:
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
