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
fresh worker (``studies.pool.run_local``; through Dask, the scheduler's own rerun:
``studies.dask_runs.run_dask``), and one whose worker dies again is recorded failed with the cause
(``WorkerDied: ...``). A trial is a function of
(seed, index) alone, so one run again gives the numbers it would have given.

This module is the campaign and its folder; the pools and the cluster that run its trials are
``studies.pool`` and ``studies.dask_runs``. A folder is one campaign: ``resume`` refuses, naming the field, a folder whose ``campaign.json``
(scenario name, seed, baseline, overrides, package version) or ``scenario.yaml`` differ from the
request; a larger ``trials`` extends it (trial i's draws depend on the seed and i alone). A line of
``trials.jsonl`` that is not a trial record is reported with its line number and moved to
``trials.corrupt``; its trial runs again. A record whose draws are not this campaign's is refused.
"""

from __future__ import annotations

import json
import signal
import sys
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from drake_contact import __version__, registry
from drake_contact import checks as _v
from drake_contact.metrics.records import TrialDraw, TrialRecord, keys, read_records, scan_records
from drake_contact.outputs.files import append_line, claim_folder, write_json, write_text
from drake_contact.scenario import Scenario, Setup, dump_scenario, scenario_to_dict
from drake_contact.studies.dask_runs import connect, run_dask
from drake_contact.studies.pool import run_local
from drake_contact.studies.trials import TrialSpec, run_trial, trial_specs

#: The largest campaign seed (as a scenario's ``seed``: 32 bits).
MAX_SEED = 2**32 - 1


def _append(path: Path, record: dict) -> None:
    append_line(path, json.dumps(record))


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
    write_text(path, "".join(json.dumps(r) + "\n" for _, r in records))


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
    overwrite: bool = False,
) -> list[TrialRecord]:
    """Runs (or completes) a campaign; returns every record of ``trials.jsonl`` in trial order.

    ``overrides`` (the ``--set`` texts the scenario was loaded with) are recorded in
    ``campaign.json`` so that a resume with others is refused by name. ``output_dir`` must be
    empty, or hold this campaign (``resume``) or a campaign to replace (``overwrite``):
    ``outputs.files.claim_folder``."""
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        _v.fail("seed", seed, f"a whole number >= 0, <= {MAX_SEED}")
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        _v.fail("trials", trials, "a whole number >= 1")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        _v.fail("workers", workers, "a whole number >= 1")
    if baseline is not None:
        _v.choice("baseline", baseline, registry.baseline_names())
    specs = trial_specs(setup, trials, seed, baseline)
    about = {"seed": seed, "baseline": baseline, "overrides": list(overrides), "trials": trials}
    return RunTrials(
        setup, specs, output_dir, about, workers, resume, dask_address, progress,
        overwrite=overwrite,
    )  # fmt: skip


def RunTrials(
    setup: Setup,
    specs: list[TrialSpec],
    output_dir: Path,
    about: dict,
    workers: int = 1,
    resume: bool = False,
    dask_address: str | None = None,
    progress: bool = True,
    *,
    kind: str = "campaign",
    overwrite: bool = False,
) -> list[TrialRecord]:
    """Runs the specs not yet in ``output_dir/trials.jsonl``; returns all its records, in order.

    The one path every campaign (``assess``, ``map``) takes: the executor, the append-at-once
    file, the failure records, ``resume``. ``about`` (with the scenario's name and the package
    version added) is written to ``campaign.json``; every check runs before anything is written.
    """
    scenario = setup.scenario
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        _v.fail("workers", workers, "a whole number >= 1")
    about = {"scenario": scenario.name, **about, "version": __version__}
    output_dir = Path(output_dir)
    claim_folder(
        output_dir, kind, name="output_dir", resume=resume, overwrite=overwrite, create=False
    )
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
    claim_folder(output_dir, kind, name="output_dir", resume=resume, overwrite=overwrite,
                 scenario=scenario.name)  # fmt: skip
    if corrupt or (path.exists() and not path.read_text().endswith("\n")):
        _set_aside(path, records, corrupt)
    dump_scenario(scenario, output_dir / "scenario.yaml")
    write_json(output_dir / "campaign.json", about)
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
        drawn = [k for k in keys(TrialDraw) if hasattr(spec, k)]
        if record.get("start_redraws"):  # the run refused the drawn start: another was drawn
            drawn.remove("initial_position")
        draws = {"seed": list(spec.seed)} | {k: getattr(spec, k) for k in drawn}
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
    then recorded failed (``pool.run_local``, ``dask_runs.run_dask``)."""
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
    pools: list = []  # the local pools alive now (``pool.Pool``): stopped at once on SIGTERM
    try:
        if client is None:
            run_local(specs, workers, trial, sink, say, pools)
        else:
            run_dask(specs, client, trial, sink, say)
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
