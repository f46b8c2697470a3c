"""Randomised campaigns (Tables I and II): many trials, in parallel, resumable, never losing one.

Each trial is one ``RunScenario`` of the scenario with its initial position (and, for an uncertain
surface, its offset eta) drawn from the scenario's ranges with a generator seeded by
``(seed, trial index)``, so a trial's numbers do not depend on the number of workers or on the
order in which trials finish. ``baseline="identity"`` runs M = I on the very same draws (paired).

Trials run in separate processes (``concurrent.futures``: local spawn-started process pools, or a
Dask cluster's executor). Every finished trial is appended to ``trials.jsonl`` at once (one line,
flushed and synced); a trial that raises is recorded with its error and the campaign goes on;
``resume=True`` runs only the trials that are not in the file. A worker process that dies mid-trial
(killed, out of memory) does not end the campaign: the trials it cut short run again once on a
fresh worker (``_run_local``; through Dask, the scheduler's own rerun: ``_run_dask``), and one whose
worker dies again is recorded failed with the cause (``WorkerDied: ...``). A trial is a function of
(seed, index) alone, so one run again gives the numbers it would have given.

A folder is one campaign: ``resume`` refuses, naming the field, a folder whose ``campaign.json``
(scenario name, seed, baseline, overrides, package version) or ``scenario.yaml`` differ from the
request; a larger ``trials`` extends it (trial i's draws depend on the seed and i alone). A line of
``trials.jsonl`` that is not a trial record is reported with its line number and moved to
``trials.corrupt``; its trial runs again. A record whose draws are not this campaign's is refused.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import multiprocessing
import os
import signal
import sys
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from drake_contact import __version__, registry
from drake_contact import checks as _v
from drake_contact.metrics.records import TrialDraw, TrialRecord, keys, read_records, scan_records
from drake_contact.scenario import Scenario, Setup, dump_scenario, scenario_to_dict
from drake_contact.studies.trials import TrialSpec, failed_record, run_trial, trial_specs

#: s: how long a Dask scheduler has to answer before the campaign is refused (it starts nothing)
DASK_CONNECT_TIMEOUT = 5.0


def _append(path: Path, record: dict) -> None:
    with open(path, "a") as f:
        f.write(json.dumps(record) + "\n")
        f.flush()
        os.fsync(f.fileno())


def _set_aside(path: Path, records, corrupt) -> None:
    """Moves the corrupt lines to ``trials.corrupt`` (reported on stderr, one line each) and
    rewrites ``trials.jsonl`` with the records alone, so appends start on a line of their own."""
    with open(path.with_suffix(".corrupt"), "a") as f:
        for number, line in corrupt:
            f.write(f"{path.name} line {number}: {line}\n")
            print(
                f"drake-contact: warning: {path} line {number} is not a trial record "
                f"({line[:40]!r}); moved to {path.with_suffix('.corrupt').name}, its trial runs "
                "again",
                file=sys.stderr,
            )
    temporary = path.with_suffix(".jsonl.tmp")
    temporary.write_text("".join(json.dumps(r) + "\n" for _, r in records))
    os.replace(temporary, path)


def connect(dask_address: str | None):
    """A client of the Dask scheduler at ``dask_address`` (None without one: the trials then run
    on local process pools, made as they are needed).

    An unreachable scheduler is a ValueError after ``DASK_CONNECT_TIMEOUT`` s."""
    if not dask_address:
        return None
    import logging

    from dask.distributed import Client

    # distributed logs each failed attempt; the error below says it in one line
    logger = logging.getLogger("distributed")
    level = logger.level
    logger.setLevel(logging.CRITICAL)
    try:
        return Client(dask_address, timeout=DASK_CONNECT_TIMEOUT)
    except Exception as error:  # noqa: BLE001 - any failure to connect is the same user error
        _v.fail(
            "dask_address",
            dask_address,
            f"the address of a running Dask scheduler (none answered within "
            f"{DASK_CONNECT_TIMEOUT:g} s: {type(error).__name__})",
        )
    finally:
        logger.setLevel(level)


class _TerminatedError(Exception):
    pass


def _on_sigterm(signum, frame):
    raise _TerminatedError()


def RunCampaign(
    setup: Setup,
    trials: int,
    output_dir: Path,
    seed: int = 0,
    workers: int = 1,
    baseline: str | None = None,
    resume: bool = False,
    dask_address: str | None = None,
    progress: bool = True,
    overrides: tuple[str, ...] | list[str] = (),
) -> list[TrialRecord]:
    """Runs (or completes) a campaign; returns every record of ``trials.jsonl`` in trial order.

    ``overrides`` (the ``--set`` texts the scenario was loaded with) are recorded in
    ``campaign.json`` so that a resume with others is refused by name."""
    if not isinstance(seed, int) or seed < 0:
        _v.fail("seed", seed, "a whole number >= 0")
    if not isinstance(trials, int) or trials < 1:
        _v.fail("trials", trials, "a whole number >= 1")
    if not isinstance(workers, int) or workers < 1:
        _v.fail("workers", workers, "a whole number >= 1")
    if baseline is not None:
        _v.choice("baseline", baseline, registry.baseline_names())
    specs = trial_specs(setup, trials, seed, baseline)
    about = {"seed": seed, "baseline": baseline, "overrides": list(overrides), "trials": trials}
    return RunTrials(setup, specs, output_dir, about, workers, resume, dask_address, progress)


def RunTrials(
    setup: Setup,
    specs: list[TrialSpec],
    output_dir: Path,
    about: dict,
    workers: int = 1,
    resume: bool = False,
    dask_address: str | None = None,
    progress: bool = True,
) -> list[TrialRecord]:
    """Runs the specs not yet in ``output_dir/trials.jsonl``; returns all its records, in order.

    The one path every campaign (``assess``, ``map``) takes: the executor, the append-at-once
    file, the failure records, ``resume``. ``about`` (with the scenario's name and the package
    version added) is written to ``campaign.json``; every check runs before anything is written.
    """
    scenario = setup.scenario
    if not isinstance(workers, int) or workers < 1:
        _v.fail("workers", workers, "a whole number >= 1")
    about = {"scenario": scenario.name, **about, "version": __version__}
    path = output_dir / "trials.jsonl"
    records, corrupt = [], []
    if path.exists():
        if not resume:
            _v.fail("output_dir", str(output_dir), "a folder without trials.jsonl, or use --resume")
        _check_same_campaign(output_dir, about, scenario)
        records, corrupt = scan_records(path)
        _check_draws(path, records, specs)
    done = {(r["trial"], r["case"]) for _, r in records}
    todo = [s for s in specs if s.key not in done]
    client = connect(dask_address) if todo else None
    output_dir.mkdir(parents=True, exist_ok=True)
    if corrupt or (path.exists() and not path.read_text().endswith("\n")):
        _set_aside(path, records, corrupt)
    dump_scenario(scenario, output_dir / "scenario.yaml")
    (output_dir / "campaign.json").write_text(json.dumps(about, indent=2) + "\n")
    if todo:
        _execute(todo, path, workers, client, progress, total=len(specs))
    records = read_records(path)
    records.sort(key=lambda r: (r.trial, r.case != registry.LAW, r.case))
    return records


def _check_same_campaign(output_dir: Path, about: dict, scenario: Scenario) -> None:
    """Refuses, naming the first field that differs, to resume another campaign in this folder."""
    where = f"the campaign in {output_dir} (--resume continues it; use another --output-dir)"
    try:
        before = json.loads((output_dir / "campaign.json").read_text())
    except (OSError, json.JSONDecodeError):
        _v.fail(
            "output_dir", str(output_dir), "a folder whose campaign.json is readable, to resume"
        )
    for key, value in about.items():
        old = before.get(key)
        if key == "trials":
            if isinstance(old, int) and value < old:
                _v.fail("trials", value, f">= {old}, the trials of {where}; more extends it")
        elif old != value:
            _v.fail(key, value, f"{old!r}, the {key} of {where}")
    try:
        dumped = yaml_load_typed(schema=Scenario, data=(output_dir / "scenario.yaml").read_text())
    except (OSError, RuntimeError) as error:
        _v.fail("output_dir", str(output_dir), f"a readable scenario.yaml ({type(error).__name__})")
    key, old, new = _first_difference(scenario_to_dict(dumped), scenario_to_dict(scenario))
    if key is not None:
        _v.fail(f"scenario.{key}", new, f"{old!r}, as in {output_dir / 'scenario.yaml'} of {where}")


def _first_difference(a, b, prefix=""):
    """``(dotted key, a's value, b's value)`` of the first difference, or ``(None, None, None)``."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in list(a) + [k for k in b if k not in a]:
            found = _first_difference(a.get(key), b.get(key), f"{prefix}{key}.")
            if found[0] is not None:
                return found
        return None, None, None
    return (None, None, None) if a == b else (prefix.rstrip("."), a, b)


def _check_draws(path: Path, records, specs) -> None:
    """A record must hold its spec's draws: one written by another campaign is refused by line."""
    by_key = {s.key: s for s in specs}
    for number, record in records:
        spec = by_key.get((record["trial"], record["case"]))
        if spec is None:
            continue
        draws = {"seed": list(spec.seed)} | {k: getattr(spec, k) for k in keys(TrialDraw)}
        for field, drawn in (draws | {"overrides": list(spec.overrides)}).items():
            if record.get(field) != drawn:
                _v.fail(
                    f"{path.name} line {number}: trial {record['trial']} {field}",
                    record.get(field),
                    f"{drawn!r}, this campaign's draw",
                )


def _execute(specs, path, workers, client, progress, total):
    """Runs ``specs`` on local process pools of ``workers`` (or through ``client``'s cluster),
    appending each record to ``path`` as it comes; a trial whose worker dies is run again once,
    then recorded failed (``_run_local``, ``_run_dask``)."""
    from tqdm import tqdm

    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    bar = tqdm(
        total=total, initial=total - len(specs), disable=not progress, unit="trial", mininterval=1.0
    )
    count = {"failed": 0, "stable": 0, "finished": 0}

    def sink(record: dict) -> None:
        _append(path, record)
        count["finished"] += 1
        count["failed"] += record["status"] == "failed"
        count["stable"] += bool(record.get("stable"))
        bar.update(1)
        bar.set_postfix(
            failed=count["failed"],
            remaining=len(specs) - count["finished"],
            stable=f"{count['stable'] / count['finished']:.2f}",
        )

    def say(message: str) -> None:  # one line, above the progress bar
        tqdm.write(f"drake-contact: warning: {message}", file=sys.stderr)

    # The module's name, looked up when the campaign runs: a test swaps it for a trial that kills
    # its worker.
    trial = run_trial
    pools: list[_Pool] = []  # the local pools alive now: stopped at once on SIGTERM
    try:
        if client is None:
            _run_local(specs, workers, trial, sink, say, pools)
        else:
            _run_dask(specs, client, trial, sink, say)
    except (_TerminatedError, KeyboardInterrupt):
        for pool in pools:
            pool.abandon()
        raise SystemExit(143) from None
    finally:
        bar.close()
        signal.signal(signal.SIGTERM, previous)
        for pool in pools:
            pool.close()
        if client is not None:
            client.close()


class WorkerError(RuntimeError):
    """Local worker processes die before they start any trial: the campaign stops (the finished
    trials are kept)."""


#: Pools in a row that may break before any of their trials starts (a worker that dies as it
#: starts up, not in a trial), before the campaign stops with ``WorkerError``.
IDLE_BREAKS = 3

# In a local pool's worker: the queue where it reports each trial it starts (``_Pool``).
_starts = None


def _report_starts_to(queue) -> None:
    global _starts
    _starts = queue


def _reported(trial, spec: TrialSpec) -> dict:
    """In a local pool's worker: reports that ``spec`` starts here (its key and this process's
    pid; a SimpleQueue writes at once, so the report is out before the trial can die), then
    runs it."""
    _starts.put((spec.key, os.getpid()))
    return trial(spec)


class _Pool:
    """A fresh local pool of worker processes (spawn-started: no fork of a process holding Drake
    threads) whose workers report each trial they start, so that when one dies (the pool breaks
    and every trial not done on it is lost) the trials that were running are told from those
    merely queued, and the dead worker's exit code is known."""

    def __init__(self, workers: int):
        context = multiprocessing.get_context("spawn")
        self._starts = context.SimpleQueue()
        self.executor = cf.ProcessPoolExecutor(
            max_workers=workers,
            mp_context=context,
            initializer=_report_starts_to,
            initargs=(self._starts,),
        )
        # Its processes by pid, kept here: shutting the executor down drops its own reference.
        self._processes = getattr(self.executor, "_processes", None)
        self.started: dict[tuple, int] = {}  # a trial's key -> the pid of the worker it ran on
        self._closed = False

    def submit(self, trial, spec: TrialSpec):
        return self.executor.submit(_reported, trial, spec)

    def drain(self) -> None:
        """Reads the start reports (done after each finished trial: the pipe never fills)."""
        while not self._closed and not self._starts.empty():
            key, pid = self._starts.get()
            self.started[tuple(key)] = pid

    def close(self) -> dict[int, int | None]:
        """Shuts the pool down (its workers joined); returns their exit codes by pid."""
        if not self._closed:
            self.drain()
            self.executor.shutdown(wait=True, cancel_futures=True)
            self.drain()
            self._closed = True
            self._starts.close()
        return {pid: p.exitcode for pid, p in (self._processes or {}).items()}

    def abandon(self) -> None:
        """Stops the workers now: what they were running is lost, what was written stays."""
        for process in list((self._processes or {}).values()):
            process.terminate()
        self.executor.shutdown(wait=False, cancel_futures=True)


@dataclass
class _Break:
    """A pool that broke: the specs it lost (not done), which of them had started (key -> pid)
    and its workers' exit codes (pid -> code)."""

    lost: list
    started: dict
    codes: dict

    def running(self) -> list:
        return [spec for spec in self.lost if spec.key in self.started]

    def died(self) -> dict:
        """The workers that died of themselves (pid -> code): those that did not exit at the
        pool's hand (it terminates the others with SIGTERM once one has died)."""
        dead = {pid: code for pid, code in self.codes.items() if code not in (None, 0)}
        own = {pid: code for pid, code in dead.items() if code != -signal.SIGTERM}
        return own or dead


def _death(code: int | None) -> str:
    """How a worker process ended, from its exit code (``multiprocessing``'s: -N is signal N)."""
    if code is None:
        return "exit code unknown"
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"killed by {name}, exit code {code}"
    return f"exit code {code}"


def _name(spec: TrialSpec) -> str:
    return f"trial {spec.index} ({spec.case})"


def _run_round(groups, trial, sink, pools: list) -> list[_Break]:
    """Runs each ``(workers, specs)`` of ``groups`` at once, each on a fresh pool of its own, and
    sinks the records as they come; returns the pools that broke (``_Break``)."""
    futures, mine = {}, []
    for workers, specs in groups:
        pool = _Pool(min(workers, len(specs)))
        pools.append(pool)
        mine.append(pool)
        for spec in specs:
            futures[pool.submit(trial, spec)] = (pool, spec)
    lost: dict[_Pool, list] = {}
    pending = set(futures)
    while pending:
        done, pending = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
        for future in done:
            pool, spec = futures[future]
            pool.drain()
            try:
                record = future.result()
            except BrokenProcessPool:
                lost.setdefault(pool, []).append(spec)
            else:
                sink(record)
    breaks = []
    for pool in mine:
        codes = pool.close()
        pools.remove(pool)
        if pool in lost:
            breaks.append(_Break(lost[pool], dict(pool.started), codes))
    return breaks


def _run_local(specs, workers: int, trial, sink, say, pools: list) -> None:
    """Runs ``specs`` on a local pool of ``workers`` processes. A worker that dies (killed, out
    of memory) breaks the pool, which loses every trial not done on it: those that had not
    started run on a fresh pool as before; each that was running (the dead worker's, and the
    others' cut short) runs again once, alone on a fresh one-worker pool, so that a second death
    is its own: then it is recorded failed with the worker's exit code. The campaign goes on."""
    order = {spec.key: i for i, spec in enumerate(specs)}
    deaths: dict[tuple, int] = {}  # a trial's key -> how many of its runs a worker's death ended
    fresh, again = list(specs), []  # to run on a pool of `workers`; to run again, each alone
    idle = 0
    while fresh or again:
        if again:
            batch, again = again[:workers], again[workers:]
            groups = [(1, [spec]) for spec in batch]
        else:
            groups, fresh = [(workers, fresh)], []
        breaks = _run_round(groups, trial, sink, pools)
        idle = idle + 1 if breaks and not any(b.running() for b in breaks) else 0
        if idle >= IDLE_BREAKS:
            codes = sorted({_death(c) for b in breaks for c in b.died().values()})
            raise WorkerError(
                f"local worker processes died {idle} times in a row before starting any trial "
                f"({'; '.join(codes) or 'exit code unknown'}); the finished trials are kept, "
                "--resume runs the others"
            )
        for b in breaks:
            first = []
            for spec in b.lost:
                pid = b.started.get(spec.key)
                if pid is None:  # queued, not begun: it runs as if nothing happened
                    (again if deaths.get(spec.key) else fresh).append(spec)
                    continue
                deaths[spec.key] = deaths.get(spec.key, 0) + 1
                if deaths[spec.key] == 1:
                    first.append(spec)
                    continue
                cause = _death(b.codes.get(pid))
                sink(
                    failed_record(
                        spec,
                        f"WorkerDied: the worker process running this trial died ({cause}), "
                        "twice: the second time alone on a fresh worker",
                    )
                )
                say(f"{_name(spec)} failed: its worker died again, on a fresh worker ({cause})")
            if first:
                died = b.died()
                culprits = [s for s in first if b.started[s.key] in died]
                where = f" running {', '.join(map(_name, culprits))}" if culprits else ""
                cause = "; ".join(sorted({_death(c) for c in died.values()})) or "exit code unknown"
                say(
                    f"a worker process died ({cause}){where}; in flight on its pool: "
                    f"{', '.join(map(_name, first))}, each run again once, alone on a fresh worker"
                )
                again.extend(first)
        fresh.sort(key=lambda s: order[s.key])


def _run_dask(specs, client, trial, sink, say) -> None:
    """Runs ``specs`` through ``client``'s cluster. A task whose worker dies is run again on
    another worker by the scheduler itself, as many times as its ``allowed-failures`` (Dask's
    ``distributed.scheduler.allowed-failures``: default 3, 1 runs it again once); when it gives
    up (``KilledWorker``) the trial is recorded failed with Dask's cause. With allowed-failures 0
    the scheduler runs none again: it is submitted once more here."""
    from distributed import KilledWorker

    executor = client.get_executor()
    futures = {executor.submit(trial, spec): spec for spec in specs}
    deaths: dict[tuple, int] = {}
    pending = set(futures)
    try:
        while pending:
            done, pending = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
            for future in done:
                spec = futures.pop(future)
                try:
                    record = future.result()
                except KilledWorker as error:
                    deaths[spec.key] = deaths.get(spec.key, 0) + error.allowed_failures + 1
                    n = deaths[spec.key]
                    if n < 2:
                        retry = executor.submit(trial, spec)
                        futures[retry] = spec
                        pending.add(retry)
                        say(f"the Dask worker running {_name(spec)} died; it runs again once")
                        continue
                    record = failed_record(
                        spec,
                        f"WorkerDied: {n} Dask workers died while running this trial, the last "
                        f"{error.last_worker.address} (KilledWorker; the scheduler's "
                        f"allowed-failures is {error.allowed_failures})",
                    )
                    say(f"{_name(spec)} failed: {n} Dask workers died running it; recorded")
                sink(record)
    finally:
        executor.shutdown(wait=False)
