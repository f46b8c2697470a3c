"""Campaigns: worker-independent results, kill and resume, Dask, summaries that recompute."""

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from drake_contact.metrics.assessment import summarize
from drake_contact.metrics.records import TrialRecord, read_records
from drake_contact.scenario import load_setup, parse_override
from drake_contact.studies.campaign import RunCampaign
from drake_contact.studies.trials import draw_trial, trial_setup, trial_specs

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow

# A short planar span still holds the whole approach and the touch.
SETS = ["duration=4.3", "initial_position_range=[0.05, 0.04]"]


def key_metrics(records):
    drop = {"wall_time", "realtime_factor", "trace"}
    return {
        (r.trial, r.case): {k: v for k, v in r.as_json().items() if k not in drop} for r in records
    }


@pytest.fixture(scope="module")
def setup():
    return load_setup("planar", overrides=SETS)


@pytest.fixture(scope="module")
def one_worker(setup, tmp_path_factory):
    out = tmp_path_factory.mktemp("one")
    return RunCampaign(setup, 3, out, seed=5, workers=1, baseline="identity", progress=False)


def test_draws_depend_only_on_seed_and_index(setup):
    a = draw_trial(setup, 5, 2)
    assert a == draw_trial(setup, 5, 2)
    assert a != draw_trial(setup, 5, 3) and a != draw_trial(setup, 6, 2)
    center, spread = np.array(setup.scenario.initial_position), np.array([0.05, 0.04])
    assert np.all(np.abs(np.array(a[0]) - center) <= spread)
    assert a[2] == ()  # no random push or surface motion in this scenario


def test_random_push_directions_keep_the_magnitude():
    s = load_setup(
        "planar",
        overrides=[
            "push={force: [0.0, -3.0, 0.0], start: 0.5, duration: 0.1, random_direction: true}"
        ],
    )
    forces = [np.array(parse_override(draw_trial(s, 1, i)[2][0])[1]) for i in range(20)]
    assert all(np.linalg.norm(f) == pytest.approx(3.0) and f[2] == 0.0 for f in forces)
    assert np.std([f[0] for f in forces]) > 0.5  # directions differ


def test_one_and_two_workers_give_identical_trials(setup, one_worker, tmp_path):
    two = RunCampaign(setup, 3, tmp_path, seed=5, workers=2, baseline="identity", progress=False)
    assert key_metrics(two) == key_metrics(one_worker)
    assert len(one_worker) == 6 and all(r.ok for r in one_worker)
    # Paired: the baseline ran on the same draws.
    by_trial = {}
    for r in one_worker:
        by_trial.setdefault(r.trial, []).append(r.draw.initial_position)
    assert all(a == b for a, b in by_trial.values())


def test_summary_matches_a_recomputation(one_worker):
    summary = summarize(one_worker)
    for case in ("modulated", "identity"):
        ms = [r.metrics for r in one_worker if r.case == case]
        vn = np.array([m.pre_contact_velocity for m in ms])
        stats = summary[case].stats
        assert stats["pre_contact_velocity"].mean == pytest.approx(vn.mean())
        assert stats["pre_contact_velocity"].std == pytest.approx(vn.std())
        assert summary[case].stable_fraction == np.mean([m.stable for m in ms])
        hops = np.array([m.hops for m in ms])
        assert stats["hops"].mean == pytest.approx(hops.mean())
        fraction = np.array([m.slide_contact_fraction for m in ms])
        assert stats["slide_contact_fraction"].max == pytest.approx(fraction.max())
    assert summary["identity"].stable_fraction == 0.0
    assert summary["identity"].stats["hops"].min >= 1  # M = I bounces in every trial


def test_modulated_trials_are_stable(one_worker):
    # The held contact (planar's defaults): one contact interval from the touch to the switch in
    # every trial (under the paper's law none was: the tool lifted off well before x^l).
    assert summarize(one_worker)["modulated"].stable_fraction == 1.0


def test_a_failing_trial_is_recorded_and_the_campaign_goes_on(tmp_path):
    # Starts drawn up to 0.6 m below y = 0.3 put some inside the surface (seed 1: trial 3), which
    # is rejected when that trial starts: it fails, the others run.
    bad = load_setup("planar", overrides=["duration=0.3", "initial_position_range=[0.0, 0.6]"])
    records = RunCampaign(bad, 6, tmp_path, seed=1, workers=1, progress=False)
    failed = [r for r in records if not r.ok]
    assert failed and len(failed) < len(records) == 6
    assert all("initial_position" in r.error for r in failed)


def test_killed_campaign_resumes_without_losing_or_repeating(tmp_path):
    out = tmp_path / "killed"
    args = [sys.executable, "-m", "drake_contact.cli", "assess", "planar", "--trials", "5",
            "--workers", "1", "--output-dir", str(out)] + [a for s in SETS for a in ("--set", s)]  # fmt: skip
    env = dict(os.environ)
    proc = subprocess.Popen(args, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    path = out / "trials.jsonl"
    deadline = time.time() + 240
    while time.time() < deadline and len(read_records(path)) < 2:
        time.sleep(0.2)
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    before = read_records(path)
    assert 2 <= len(before) < 5, "the kill should land part-way"
    done = subprocess.run(args + ["--resume"], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    after = read_records(path)
    keys = [(r.trial, r.case) for r in after]
    assert sorted(keys) == [(i, "modulated") for i in range(5)]
    first = {(r.trial, r.case): r for r in after}
    for r in before:
        assert first[(r.trial, r.case)] == r  # earlier lines unchanged
    assert (out / "assessment.json").exists() and (out / "table.md").exists()


def test_dask_local_cluster_gives_the_same_trials(setup, one_worker, tmp_path):
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster:
        records = RunCampaign(
            setup, 3, tmp_path, seed=5, baseline="identity", dask_address=cluster.scheduler_address,
            progress=False,
        )  # fmt: skip
    assert key_metrics(records) == key_metrics(one_worker)


# -- a worker that dies mid-trial --------------------------------------------------------------

#: A 1 s planar trial (no touch yet): complete records, quickly.
SHORT = ["duration=1.0", "initial_position_range=[0.05, 0.04]"]


def kill_then_run(marker_dir, deaths, spec):
    """A campaign's trial function (run in a worker): trial i of ``deaths`` kills its own worker
    process (SIGKILL) on its first ``deaths[i]`` runs, counted in a file of ``marker_dir``; then
    it, and every other trial, runs as ``run_trial``."""
    from drake_contact.studies.trials import run_trial

    if spec.index in deaths:
        runs = Path(marker_dir) / f"{spec.index}.runs"
        with open(runs, "a") as f:
            f.write("run\n")
        if len(runs.read_text().splitlines()) <= deaths[spec.index]:
            os.kill(os.getpid(), signal.SIGKILL)
    return run_trial(spec)


def killing(monkeypatch, marker_dir, deaths):
    """Makes the campaigns' workers run ``kill_then_run`` with ``deaths`` ({trial: how many of
    its runs die}); returns ``runs(trial)``, how many times that trial was started."""
    import functools

    from drake_contact.studies import campaign

    trial = functools.partial(kill_then_run, str(marker_dir), deaths)
    monkeypatch.setattr(campaign, "run_trial", trial)
    return lambda index: (marker_dir / f"{index}.runs").read_text().count("run")


@pytest.fixture(scope="module")
def short():
    """The short setup and its 3 trials' records made here, in this process: what any worker,
    first or fresh, must give."""
    from drake_contact.studies.trials import run_trial

    setup = load_setup("planar", overrides=SHORT)
    specs = trial_specs(setup, 3, seed=4, baseline=None)
    return setup, key_metrics([TrialRecord.from_json(run_trial(s)) for s in specs])


def warnings(err: str, ours_only: bool = False) -> list[str]:
    """The campaign's warning lines of ``err``; none of it a traceback (unless ``ours_only``: a
    Dask cluster in this process logs its own)."""
    assert ours_only or "Traceback" not in err, err
    return [line for line in err.splitlines() if line.startswith("drake-contact: warning:")]


def test_a_killed_workers_trial_runs_again_with_the_same_numbers(
    short, tmp_path, monkeypatch, capfd
):
    setup, expected = short
    runs = killing(monkeypatch, tmp_path, {1: 1})
    records = RunCampaign(setup, 3, tmp_path / "out", seed=4, workers=2, progress=False)
    # Before: BrokenProcessPool ended the campaign. Now every trial is done, and the killed one,
    # run again on a fresh worker, has exactly the numbers it has in this process.
    assert runs(1) == 2
    assert all(r.ok for r in records) and key_metrics(records) == expected
    lines = warnings(capfd.readouterr().err)
    assert len(lines) == 1 and "SIGKILL" in lines[0] and "trial 1 (modulated)" in lines[0], lines


def test_a_trial_whose_worker_dies_again_is_recorded_failed_and_assess_goes_on(
    short, tmp_path, monkeypatch, capfd
):
    from drake_contact.cli import main

    _, expected = short
    runs = killing(monkeypatch, tmp_path, {1: 5})
    out = tmp_path / "out"
    sets = [a for s in SHORT for a in ("--set", s)]
    args = ["assess", "planar", "--trials", "3", "--seed", "4", "--workers", "2", *sets]
    code = main([*args, "--output-dir", str(out)])
    captured = capfd.readouterr()
    assert runs(1) == 2  # run again once, not more
    records = {(r.trial, r.case): r for r in read_records(out / "trials.jsonl")}
    dead = records.pop((1, "modulated"))
    assert not dead.ok and dead.error.startswith("WorkerDied:") and "SIGKILL" in dead.error
    assert key_metrics(records.values()) == {k: v for k, v in expected.items() if k[0] != 1}
    # As for a trial that raises: exit 0, the failure counted in the summary.
    assert code == 0 and "N=3 failures=1" in captured.out
    lines = warnings(captured.err)
    assert len(lines) == 2 and lines[1].startswith(
        "drake-contact: warning: trial 1 (modulated) failed"
    )


def die_at_start(queue):
    """A local pool's worker initializer that kills its own process: a worker that never runs."""
    os.kill(os.getpid(), signal.SIGKILL)


def test_workers_that_die_before_any_trial_stop_the_campaign_in_one_line(
    tmp_path, monkeypatch, capfd
):
    from drake_contact.cli import main
    from drake_contact.studies import pool

    monkeypatch.setattr(pool, "_report_starts_to", die_at_start)
    out = tmp_path / "out"
    sets = [a for s in SHORT for a in ("--set", s)]
    code = main(
        ["assess", "planar", "--trials", "2", "--workers", "2", *sets, "--output-dir", str(out)]
    )
    err = capfd.readouterr().err
    # No trial started, so none is charged or recorded; the pools are not remade for ever.
    assert code == 1 and read_records(out / "trials.jsonl") == []
    lines = [x for x in err.splitlines() if x.startswith("drake-contact:")]  # not the bar's
    assert "Traceback" not in err and len(lines) == 1, err
    assert lines[0].startswith("drake-contact: error: local worker processes died 3 times")
    assert "before starting any trial" in lines[0] and "SIGKILL" in lines[0]


def test_dask_runs_a_killed_workers_trial_again_then_records_it_failed(
    short, tmp_path, monkeypatch, capfd
):
    import dask
    from dask.distributed import LocalCluster

    setup, expected = short
    (tmp_path / "once").mkdir()
    (tmp_path / "always").mkdir()
    # The scheduler runs a task whose worker died again on another worker, here once
    # (allowed-failures 1; Dask's default is 3). It charges every task its dying worker held,
    # queued or running: one death per campaign below, so that no other trial is charged twice.
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 1}),
        LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster,
    ):
        address = cluster.scheduler_address
        runs = killing(monkeypatch, tmp_path / "once", {0: 1})
        records = RunCampaign(
            setup, 3, tmp_path / "a", seed=4, dask_address=address, progress=False
        )
        assert runs(0) == 2
        assert all(r.ok for r in records) and key_metrics(records) == expected
        # The scheduler's rerun is not seen here.
        assert warnings(capfd.readouterr().err, ours_only=True) == []
        runs = killing(monkeypatch, tmp_path / "always", {0: 5})
        (dead,) = RunCampaign(
            setup, 1, tmp_path / "b", seed=4, dask_address=address, progress=False
        )
    assert runs(0) == 2
    assert not dead.ok and dead.error.startswith("WorkerDied: 2 Dask workers died"), dead.error
    lines = warnings(capfd.readouterr().err, ours_only=True)
    assert len(lines) == 1 and "trial 0 (modulated) failed" in lines[0], lines


def test_existing_output_needs_resume(setup, tmp_path):
    (tmp_path / "trials.jsonl").write_text(json.dumps({"trial": 0, "case": "modulated"}) + "\n")
    with pytest.raises(ValueError, match=r"^output_dir = .*not drake-contact results"):
        RunCampaign(setup, 1, tmp_path, progress=False)
    (tmp_path / "campaign.json").write_text("{}")  # a campaign's folder: resumed, or replaced
    with pytest.raises(ValueError, match=r"^output_dir = .*--overwrite replaces it.*--resume"):
        RunCampaign(setup, 1, tmp_path, progress=False)
    with pytest.raises(ValueError, match=r"^output_dir = .*a folder holding a campaign to resume"):
        RunCampaign(setup, 1, tmp_path / "nothing", progress=False, resume=True)


def test_random_directions_reach_the_trials_scenario():
    for name, get in (
        ("push", lambda s: s.push.force),
        ("moving", lambda s: s.surface_motion.translation),
    ):
        base = load_setup(name)
        specs = trial_specs(base, 3, seed=2, baseline=None)
        vectors = [np.array(get(trial_setup(spec).scenario)) for spec in specs]
        magnitude = np.linalg.norm(get(base.scenario))
        assert all(np.linalg.norm(v) == pytest.approx(magnitude) for v in vectors)
        assert not np.allclose(vectors[0], vectors[1])


def test_plots_of_a_campaign_where_every_trial_failed_are_skipped(tmp_path):
    from drake_contact.outputs.campaign_plots import save_campaign_plots

    record = {"trial": 0, "case": "modulated", "status": "failed", "error": "ValueError: x"}
    records = [TrialRecord.from_json(record)]
    assert save_campaign_plots(records, load_setup("planar").scenario, tmp_path) == []


# -- integrity: a folder is one campaign ------------------------------------------------------

#: A 0.2 s planar trial: no touch, but a complete record (the checks below run before any trial).
TINY = ["--set", "duration=0.2", "--set", "initial_position_range=[0.05, 0.04]"]
OTHER_SETS = ["--set", "duration=0.25", "--set", "initial_position_range=[0.05, 0.04]"]


def assess(out, *extra):
    from drake_contact.cli import main

    return main(["assess", "planar", "--trials", "1", *TINY, "--output-dir", str(out), *extra])


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("tiny") / "campaign"
    assert assess(out) == 0
    return out


@pytest.fixture()
def folder(tiny, tmp_path):
    import shutil

    return Path(shutil.copytree(tiny, tmp_path / "copy"))


def refused(capfd, code, named):
    err = capfd.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and named in lines[0], err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize(
    "args, named",
    [
        (["assess", "leave", "--trials", "1"], "scenario = 'leave' is invalid: allowed 'planar'"),
        (["assess", "planar", "--trials", "1", *TINY, "--seed", "9"], "seed = 9"),
        (["assess", "planar", "--trials", "1", *TINY, "--baseline", "identity"], "baseline"),
        (["assess", "planar", "--trials", "1", *OTHER_SETS], "overrides"),
    ],
)
def test_resume_refuses_another_campaign_naming_the_field(folder, capfd, args, named):
    from drake_contact.cli import main

    before = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
    line = refused(capfd, main([*args, "--output-dir", str(folder), "--resume"]), named)
    assert str(folder) in line
    # Nothing was run or rewritten (before: `assess leave` rewrote the planar table as its own).
    assert {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()} == before


def test_resume_refuses_another_package_version_or_scenario_file(folder, capfd):
    about = json.loads((folder / "campaign.json").read_text())
    (folder / "campaign.json").write_text(json.dumps(about | {"version": "0.0.1"}))
    refused(capfd, assess(folder, "--resume"), "version")
    (folder / "campaign.json").write_text(json.dumps(about))
    text = (folder / "scenario.yaml").read_text()
    (folder / "scenario.yaml").write_text(text.replace("omega: 10.0", "omega: 9.0", 1))
    refused(capfd, assess(folder, "--resume"), "scenario.modulation.omega = 10.0")


def test_a_record_with_another_campaigns_draws_is_refused_by_line(folder, capfd):
    path = folder / "trials.jsonl"
    record = json.loads(path.read_text())
    record["initial_position"][0] += 0.01
    path.write_text(json.dumps(record) + "\n")
    refused(capfd, assess(folder, "--resume"), "trials.jsonl line 1: trial 0 initial_position")


def test_a_corrupt_line_is_reported_by_number_and_its_trial_runs_again(tiny, folder, capfd):
    path = folder / "trials.jsonl"
    original = read_records(tiny / "trials.jsonl")
    path.write_text("{garbage\n")  # trial 0's line, corrupted
    assert assess(folder, "--resume") == 0
    err = capfd.readouterr().err
    assert "trials.jsonl line 1 is not a trial record" in err  # before: kept silently
    assert (folder / "trials.corrupt").read_text() == "trials.jsonl line 1: {garbage\n"
    # Re-run from the same (seed, index): the same numbers.
    assert key_metrics(read_records(path)) == key_metrics(original)
    assert path.read_text().count("\n") == 1


def test_a_larger_trials_extends_the_campaign_with_the_same_draws(tiny, folder, capfd):
    first = (tiny / "trials.jsonl").read_text()
    assert assess(folder, "--resume", "--trials", "2") == 0
    records = read_records(folder / "trials.jsonl")
    assert (folder / "trials.jsonl").read_text().startswith(first)  # trial 0 untouched
    setup = load_setup("planar", overrides=TINY[1::2])
    assert [r.draw.initial_position for r in records] == [
        draw_trial(setup, 0, i)[0] for i in (0, 1)
    ]
    capfd.readouterr()
    refused(capfd, assess(folder, "--resume"), "trials = 1 is invalid: allowed >= 2")


def test_sensor_noise_is_seeded_by_the_campaign_seed_and_the_trial_index():
    from drake_contact.studies.trials import trial_seed

    setup = load_setup("moving")
    seeds = {
        seed: [
            trial_setup(s).scenario.seed for s in trial_specs(setup, 3, seed=seed, baseline=None)
        ]
        for seed in (0, 9)
    }
    # Before: the noise seed was the trial index, the same in every campaign.
    assert all(a != b for a, b in zip(seeds[0], seeds[9], strict=True))
    assert len(set(seeds[0])) == 3
    assert seeds[9] == [trial_seed(9, i) for i in range(3)]


def test_a_start_the_run_refuses_is_redrawn_from_the_trials_own_stream():
    from drake_contact.studies.trials import run_trial

    base = load_setup("leave", overrides=["duration=0.5", "ending.enabled=false"])
    (spec,) = trial_specs(base, 1, seed=3, baseline=None)
    # a start the arm cannot put its tool at, normal to the table (test_iiwa_station's)
    far = dataclasses.replace(spec, initial_position=[1.5, 0.0, 0.6])
    records = [run_trial(far), run_trial(dataclasses.replace(far, case="identity"))]
    centre = np.array(base.scenario.initial_position)
    half = np.array(base.scenario.initial_position_range)
    for record in records:
        assert record["status"] == "ok", record.get("error")
        assert record["start_redraws"] >= 1
        assert np.all(np.abs(np.array(record["initial_position"]) - centre) <= half)
    # paired: the baseline runs from the same redrawn start; a rerun draws it again
    assert records[0]["initial_position"] == records[1]["initial_position"]
    assert run_trial(far)["initial_position"] == records[0]["initial_position"]
    assert run_trial(spec)["start_redraws"] == 0
