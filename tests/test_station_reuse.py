"""A worker's stations built once (``run.stations``): trials run on a kept station measure and log
exactly what they do on a station built for them, and a station is kept only for trials whose
diagram is the same (issue 30)."""

import dataclasses

import numpy as np
import pytest

from drake_contact.metrics.records import reproduced
from drake_contact.run import RunScenario
from drake_contact.run import stations as station_cache
from drake_contact.scenario import load_setup
from drake_contact.studies.trials import run_trial, trial_setup, trial_specs

#: s: long enough for the leave trials to touch the table (about 3 s), short enough for one core.
DURATION = "duration=4.0"


@pytest.fixture
def cache(monkeypatch):
    """A fresh, empty station cache for this thread (its counts are this test's alone)."""
    fresh = station_cache.StationCache()
    monkeypatch.setattr(station_cache._local, "cache", fresh, raising=False)
    return fresh


def assert_same_run(reused, fresh):
    """Every metric but the wall-clock ones equal (NaN equal to NaN), every log bit for bit."""
    a, b = dataclasses.asdict(reused.metrics), dataclasses.asdict(fresh.metrics)
    for name in reproduced():
        x, y = a[name], b[name]
        same = x == y or (
            isinstance(x, float) and isinstance(y, float) and np.isnan(x) and np.isnan(y)
        )
        assert same, f"{name}: reused {x!r} != fresh {y!r}"
    la, lb = reused.logs.arrays(), fresh.logs.arrays()
    assert la.keys() == lb.keys()
    for name in la:
        assert la[name].dtype == lb[name].dtype and la[name].shape == lb[name].shape, name
        assert np.array_equal(la[name], lb[name], equal_nan=True), name


def run_both(order, specs):
    """The trials ``specs[i]`` for i in ``order`` on kept stations, then each on its own build."""
    reused = [(i, RunScenario(trial_setup(specs[i]), reuse=True)) for i in order]
    fresh = {i: RunScenario(trial_setup(specs[i])) for i in sorted(set(order))}
    for i, result in reused:
        assert_same_run(result, fresh[i])
    return fresh


@pytest.mark.slow
def test_leave_trials_on_a_kept_station_are_the_trials(cache):
    setup = load_setup("leave", overrides=[DURATION])
    specs = trial_specs(setup, 3, 11, "identity")
    fresh = run_both(range(len(specs)), specs)
    # One station per case (the law and its baseline), every later trial on it.
    assert (cache.builds, cache.reuses) == (2, len(specs) - 2)
    assert any(r.metrics.time_to_contact is not None for r in fresh.values())


@pytest.mark.slow
@pytest.mark.parametrize(
    "name, noise",
    [
        ("leave", ["sensing.force_noise=0.05"]),  # the wrist force sensor's
        ("moving", ["sensing.position_noise=0.001", "sensing.angle_noise_deg=0.2"]),  # the pose's
    ],
)
def test_noisy_sensor_trials_keep_their_own_seed(cache, name, noise):
    # A sensor's noise is drawn from the seed at its build: each seed its own station, and a
    # station run again with its seed (its noise table already drawn) measures the same.
    setup = load_setup(name, overrides=[DURATION, *noise])
    specs = trial_specs(setup, 2, 5, None)
    run_both([0, 1, 0], specs)
    assert (cache.builds, cache.reuses) == (2, 1)


@pytest.mark.slow
def test_uncertain_trials_rebuild_for_their_surface(cache):
    # The surface offset moves the table in the plant: a station per offset.
    setup = load_setup("uncertain", overrides=[DURATION])
    specs = trial_specs(setup, 2, 3, None)
    assert specs[0].surface_offset != specs[1].surface_offset
    run_both([0, 1, 1], specs)
    assert (cache.builds, cache.reuses) == (2, 1)


def test_the_key_ignores_the_start_alone():
    setup = load_setup("leave", overrides=[DURATION])
    law, baseline = trial_specs(setup, 2, 11, "identity")[:2]
    key = station_cache.diagram_key
    other_start = dataclasses.replace(law, initial_position=[0.44, -0.33, 0.61])
    assert key(trial_setup(law)) == key(trial_setup(other_start))
    assert key(trial_setup(law)) != key(trial_setup(baseline))
    # No sensor noise: the seed does not reach the diagram; with noise it does.
    other_seed = dataclasses.replace(law, seed=[12, 0])
    assert key(trial_setup(law)) == key(trial_setup(other_seed))
    noisy = dataclasses.replace(law, overrides=("sensing.force_noise=0.05",))
    noisy_other_seed = dataclasses.replace(noisy, seed=[12, 0])
    assert key(trial_setup(noisy)) != key(trial_setup(noisy_other_seed))


@pytest.mark.slow
def test_a_campaign_trial_reuses_its_station(cache):
    setup = load_setup("leave", overrides=["duration=1.0"])
    specs = trial_specs(setup, 2, 11, None)
    records = [run_trial(spec) for spec in specs]
    assert all(r["status"] == "ok" for r in records)
    assert (cache.builds, cache.reuses) == (1, 1)


def test_the_cache_is_bounded():
    cache = station_cache.StationCache(size=1)
    setup = load_setup("leave", overrides=["duration=1.0"])
    law, baseline = trial_specs(setup, 1, 11, "identity")
    for spec in (law, baseline, law):
        cache.station(trial_setup(spec))
    assert (cache.builds, cache.reuses) == (3, 0)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["planar", "sphere", "ur5e_leave"])
def test_other_stations_on_a_kept_station_are_the_trials(cache, name):
    # The planar station's own DS and servo, a curved surface the tool follows, another arm.
    setup = load_setup(name, overrides=[DURATION])
    spec = trial_specs(setup, 1, 2, None)[0]
    start = list(spec.initial_position)
    start[0] += 0.01  # m: another start
    specs = [spec, dataclasses.replace(spec, index=1, initial_position=start)]
    run_both([0, 1], specs)
    assert (cache.builds, cache.reuses) == (1, 1)


def test_a_run_that_raises_drops_its_station(cache):
    # It may have left a Python system's cache half updated: the next trial builds its own.
    from drake_contact.stations.arm import UnreachableStartError

    setup = load_setup("leave", overrides=["duration=0.5"])
    spec = trial_specs(setup, 1, 11, None)[0]
    far = dataclasses.replace(spec, initial_position=[1.5, 0.0, 0.6])  # beyond the iiwa's reach
    with pytest.raises(UnreachableStartError):
        RunScenario(trial_setup(far), reuse=True)
    RunScenario(trial_setup(spec), reuse=True)
    assert (cache.builds, cache.reuses) == (2, 0)
