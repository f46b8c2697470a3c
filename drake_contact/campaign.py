"""Randomised campaigns (Tables I and II): many trials, in parallel, resumable, never losing one.

Each trial is one ``RunScenario`` of the scenario with its initial position (and, for an uncertain
surface, its offset eta) drawn from the scenario's ranges with a generator seeded by
``(seed, trial index)``, so a trial's numbers do not depend on the number of workers or on the
order in which trials finish. ``baseline="identity"`` runs M = I on the very same draws (paired).

Trials run in separate processes (a ``concurrent.futures`` executor: a local spawn-started process
pool, or a Dask cluster's executor: one code path). Every finished trial is appended to
``trials.jsonl`` at once (one line, flushed and synced); a trial that raises is recorded with its
error and the campaign goes on; ``resume=True`` runs only the trials that are not in the file.
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import json
import multiprocessing
import os
import signal
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from drake_contact.scenario import Scenario, apply_overrides, dump_scenario, validate_scenario

#: Campaign cases: the law and the baselines it is compared with on the same draws.
CASES = ("modulated", "identity", "slowdown")


@dataclass(frozen=True)
class TrialSpec:
    index: int
    case: str  # one of CASES
    seed: list[int]
    initial_position: list[float]
    surface_offset: float
    scenario_yaml: str  # the campaign's scenario; the trial applies its draws to it
    #: dotted ``KEY=VALUE`` overrides of this trial (a stability map's cell), applied first
    overrides: tuple[str, ...] = ()

    @property
    def key(self) -> tuple[int, str]:
        return (self.index, self.case)


def draw_trial(scenario: Scenario, seed: int, index: int) -> tuple[list[float], float, tuple]:
    """Trial ``index``'s draws, a function of (seed, index) alone: its initial position, surface
    offset, and overrides for a push or a surface motion whose direction is random."""
    rng = np.random.default_rng([seed, index])
    center = np.asarray(scenario.initial_position, float)
    spread = np.zeros_like(center)
    if scenario.initial_position_range is not None:
        spread = np.asarray(scenario.initial_position_range, float)
    position = center + rng.uniform(-1.0, 1.0, center.shape) * spread
    offset = scenario.surface_offset
    if scenario.surface_offset_range is not None:
        offset = float(rng.uniform(*scenario.surface_offset_range))
    overrides = []
    d = center.shape[0]
    push, motion = scenario.push, scenario.surface_motion
    if push is not None and push.random_direction:
        overrides.append(f"push.force={_random_like(rng, push.force, d)}")
    if motion is not None and motion.random_direction:
        overrides.append(f"surface_motion.translation={_random_like(rng, motion.translation, d)}")
    return [float(x) for x in position], float(offset), tuple(overrides)


def _random_like(rng, vector, d: int) -> list[float]:
    """A vector of the same magnitude in a uniformly random direction (in the plane when d = 2)."""
    direction = np.zeros(3)
    direction[:d] = rng.normal(size=d)
    direction /= np.linalg.norm(direction)
    return [float(x) for x in np.linalg.norm(vector) * direction]


def trial_specs(
    scenario: Scenario, trials: int, seed: int, baseline: str | None
) -> list[TrialSpec]:
    text = yaml_dump_typed(scenario)
    cases = ["modulated"] + ([baseline] if baseline else [])
    specs = []
    for index in range(trials):
        position, offset, overrides = draw_trial(scenario, seed, index)
        for case in cases:
            specs.append(TrialSpec(index, case, [seed, index], position, offset, text, overrides))
    return specs


def trial_scenario(spec: TrialSpec) -> Scenario:
    scenario = yaml_load_typed(schema=Scenario, data=spec.scenario_yaml)
    if spec.overrides:
        scenario = apply_overrides(scenario, spec.overrides)
    if spec.case == "modulated":
        modulation = dataclasses.replace(scenario.modulation, enabled=True)
    else:
        modulation = dataclasses.replace(scenario.modulation, enabled=False, baseline=spec.case)
    return dataclasses.replace(
        scenario,
        modulation=modulation,
        initial_position=list(spec.initial_position),
        surface_offset=spec.surface_offset,
        seed=spec.index,
    )


def run_trial(spec: TrialSpec) -> dict:
    """One trial, in a worker. Returns its record; never raises (a failure is a record too)."""
    from drake_contact.run import RunScenario

    record = {
        "trial": spec.index,
        "case": spec.case,
        "overrides": list(spec.overrides),
        "seed": spec.seed,
        "initial_position": spec.initial_position,
        "surface_offset": spec.surface_offset,
    }
    try:
        result = RunScenario(trial_scenario(spec))
    except Exception as error:  # noqa: BLE001 - a failed trial is data, not a crash
        record.update(status="failed", error=f"{type(error).__name__}: {error}")
        record["traceback"] = traceback.format_exc(limit=5)
        return record
    record.update(status="ok", **result.metrics)
    logs = result.logs
    record["trace"] = {
        "t": logs["t"].tolist(),
        "height": logs["xn"].tolist(),
        "vn": logs["vn"].tolist(),
        "f_normal": logs["f_normal"].tolist(),
    }
    return record


def read_records(path: Path) -> list[dict]:
    """The complete lines of ``trials.jsonl`` (a line cut short by a kill is dropped)."""
    if not path.exists():
        return []
    records = []
    for line in path.read_text().splitlines():
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return records


def _append(path: Path, record: dict) -> None:
    with open(path, "a") as f:
        f.write(json.dumps(record) + "\n")
        f.flush()
        os.fsync(f.fileno())


def _repair(path: Path) -> None:
    """Drops a trailing partial line, so appends start on a line of their own."""
    if path.exists():
        text = path.read_text()
        if text and not text.endswith("\n"):
            path.write_text(text[: text.rfind("\n") + 1])


def make_executor(workers: int, dask_address: str | None):
    """A concurrent.futures executor: a Dask cluster's, or a local spawn-started process pool."""
    if dask_address:
        from dask.distributed import Client

        client = Client(dask_address)
        return client.get_executor(), client
    context = multiprocessing.get_context("spawn")  # no fork of a process holding Drake threads
    return cf.ProcessPoolExecutor(max_workers=workers, mp_context=context), None


class _TerminatedError(Exception):
    pass


def _on_sigterm(signum, frame):
    raise _TerminatedError()


def RunCampaign(
    scenario: Scenario,
    trials: int,
    output_dir: Path,
    seed: int = 0,
    workers: int = 1,
    baseline: str | None = None,
    resume: bool = False,
    dask_address: str | None = None,
    progress: bool = True,
) -> list[dict]:
    """Runs (or completes) a campaign; returns every record of ``trials.jsonl`` in trial order."""
    from drake_contact import validation as _v

    validate_scenario(scenario)
    if not isinstance(trials, int) or trials < 1:
        _v.fail("trials", trials, "a whole number >= 1")
    if not isinstance(workers, int) or workers < 1:
        _v.fail("workers", workers, "a whole number >= 1")
    if baseline not in (None, "identity", "slowdown"):
        _v.fail("baseline", baseline, "'identity' or 'slowdown' (or none)")
    specs = trial_specs(scenario, trials, seed, baseline)
    about = {"trials": trials, "seed": seed, "baseline": baseline}
    return RunTrials(scenario, specs, output_dir, about, workers, resume, dask_address, progress)


def RunTrials(
    scenario: Scenario,
    specs: list[TrialSpec],
    output_dir: Path,
    about: dict,
    workers: int = 1,
    resume: bool = False,
    dask_address: str | None = None,
    progress: bool = True,
) -> list[dict]:
    """Runs the specs not yet in ``output_dir/trials.jsonl``; returns all its records, in order.

    The one path every campaign (``assess``, ``map``) takes: the executor, the append-at-once
    file, the failure records, ``resume``. ``about`` is written to ``campaign.json``.
    """
    from drake_contact import validation as _v

    if not isinstance(workers, int) or workers < 1:
        _v.fail("workers", workers, "a whole number >= 1")
    output_dir.mkdir(parents=True, exist_ok=True)
    path = output_dir / "trials.jsonl"
    if path.exists() and not resume:
        _v.fail("output_dir", str(output_dir), "a folder without trials.jsonl, or use --resume")
    _repair(path)
    done = {(r["trial"], r["case"]) for r in read_records(path)}
    todo = [s for s in specs if s.key not in done]
    dump_scenario(scenario, output_dir / "scenario.yaml")
    (output_dir / "campaign.json").write_text(json.dumps(about, indent=2) + "\n")
    if todo:
        _execute(todo, path, workers, dask_address, progress, total=len(specs))
    records = read_records(path)
    records.sort(key=lambda r: (r["trial"], r["case"] != "modulated", r["case"]))
    return records


def _execute(specs, path, workers, dask_address, progress, total):
    from tqdm import tqdm

    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    executor, client = make_executor(workers, dask_address)
    bar = tqdm(
        total=total, initial=total - len(specs), disable=not progress, unit="trial", mininterval=1.0
    )
    failed = stable = finished = 0
    try:
        futures = [executor.submit(run_trial, spec) for spec in specs]
        for future in cf.as_completed(futures):
            record = future.result()
            _append(path, record)
            finished += 1
            failed += record["status"] == "failed"
            stable += bool(record.get("stable"))
            bar.update(1)
            bar.set_postfix(
                failed=failed, remaining=len(specs) - finished, stable=f"{stable / finished:.2f}"
            )
    except (_TerminatedError, KeyboardInterrupt):
        _abandon(executor)
        raise SystemExit(143) from None
    finally:
        bar.close()
        signal.signal(signal.SIGTERM, previous)
        _shutdown(executor, wait=True)
        if client is not None:
            client.close()


def _abandon(executor) -> None:
    """Stops the workers now: what they were running is lost, what was written stays."""
    processes = getattr(executor, "_processes", None) or {}
    for process in list(processes.values()):
        process.terminate()
    _shutdown(executor, wait=False)


def _shutdown(executor, wait: bool) -> None:
    if isinstance(executor, cf.ProcessPoolExecutor):
        executor.shutdown(wait=wait, cancel_futures=True)
    else:  # a Dask ClientExecutor knows only ``wait``
        executor.shutdown(wait=wait)
