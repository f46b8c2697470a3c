"""Campaign trials on a Dask cluster: the client of a scheduler (``connect``) and the trials run
through its executor (``run_dask``), the scheduler running again a trial whose worker died."""

from __future__ import annotations

import concurrent.futures as cf
import itertools

from drake_contact import checks as _v
from drake_contact.studies.pool import trial_name
from drake_contact.studies.trials import failed_record

#: s: how long a Dask scheduler has to answer before the campaign is refused (it starts nothing)
DASK_CONNECT_TIMEOUT = 5.0

#: Trials in flight per Dask worker (``run_dask``): enough to keep each busy, few enough that
#: a campaign of any size holds a bounded number of specs and results at once.
DASK_WINDOW_PER_WORKER = 4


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


def run_dask(specs, client, trial, sink, say) -> None:
    """Runs ``specs`` through ``client``'s cluster. A task whose worker dies is run again on
    another worker by the scheduler itself, as many times as its ``allowed-failures`` (Dask's
    ``distributed.scheduler.allowed-failures``: default 3, 1 runs it again once); when it gives
    up (``KilledWorker``) the trial is recorded failed with Dask's cause. With allowed-failures 0
    the scheduler runs none again: it is submitted once more here."""
    from distributed import KilledWorker

    executor = client.get_executor()
    # A bounded window of trials in flight, topped up as they finish: the scheduler and this
    # process hold a window's specs and results, not the campaign's.
    window = DASK_WINDOW_PER_WORKER * max(1, len(client.scheduler_info().get("workers", {})))
    queue = iter(specs)
    futures = {}
    for spec in itertools.islice(queue, window):
        futures[executor.submit(trial, spec)] = spec
    deaths: dict[tuple, int] = {}
    pending = set(futures)
    try:
        while pending:
            done, pending = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
            for spec in itertools.islice(queue, len(done)):
                future = executor.submit(trial, spec)
                futures[future] = spec
                pending.add(future)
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
                        say(f"the Dask worker running {trial_name(spec)} died; it runs again once")
                        continue
                    record = failed_record(
                        spec,
                        f"WorkerDied: {n} Dask workers died while running this trial, the last "
                        f"{error.last_worker.address} (KilledWorker; the scheduler's "
                        f"allowed-failures is {error.allowed_failures})",
                    )
                    say(f"{trial_name(spec)} failed: {n} Dask workers died running it; recorded")
                sink(record)
    finally:
        executor.shutdown(wait=False)
