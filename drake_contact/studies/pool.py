"""A local pool of worker processes that survives a worker's death (``run_local``): a trial whose
worker dies is run again once, alone on a fresh worker, then recorded failed with the worker's exit
code; the campaign goes on (``studies.campaign``)."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass

from drake_contact.studies.trials import TrialSpec, failed_record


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


class Pool:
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


def trial_name(spec: TrialSpec) -> str:
    return f"trial {spec.index} ({spec.case})"


def _run_round(groups, trial, sink, pools: list) -> list[_Break]:
    """Runs each ``(workers, specs)`` of ``groups`` at once, each on a fresh pool of its own, and
    sinks the records as they come; returns the pools that broke (``_Break``)."""
    futures, mine = {}, []
    for workers, specs in groups:
        pool = Pool(min(workers, len(specs)))
        pools.append(pool)
        mine.append(pool)
        for spec in specs:
            futures[pool.submit(trial, spec)] = (pool, spec)
    lost: dict[Pool, list] = {}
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


def run_local(specs, workers: int, trial, sink, say, pools: list) -> None:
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
                say(
                    f"{trial_name(spec)} failed: its worker died again, on a fresh worker ({cause})"
                )
            if first:
                died = b.died()
                culprits = [s for s in first if b.started[s.key] in died]
                where = f" running {', '.join(map(trial_name, culprits))}" if culprits else ""
                cause = "; ".join(sorted({_death(c) for c in died.values()})) or "exit code unknown"
                say(
                    f"a worker process died ({cause}){where}; in flight on its pool: "
                    f"{', '.join(map(trial_name, first))}, each run again once, alone on a fresh worker"
                )
                again.extend(first)
        fresh.sort(key=lambda s: order[s.key])
