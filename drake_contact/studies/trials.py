"""A campaign's trials: what each one draws (a function of the campaign's seed and its index alone),
the ``Setup`` it runs (the edge where a trial's scenario is resolved) and its record."""

from __future__ import annotations

import dataclasses
import functools
import traceback
from dataclasses import dataclass

import numpy as np
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from drake_contact import registry
from drake_contact.metrics import signals
from drake_contact.metrics.records import TrialDraw, TrialRecord
from drake_contact.scenario import Scenario, Setup, load


@dataclass(frozen=True)
class TrialSpec:
    index: int
    case: str  # registry.LAW or a registered baseline (registry.case_names())
    seed: list[int]
    initial_position: list[float]
    surface_offset: float
    scenario_yaml: str  # the campaign's scenario; the trial applies its draws to it
    #: dotted ``KEY=VALUE`` overrides of this trial (a stability map's cell), applied first
    overrides: tuple[str, ...] = ()
    #: whether its record keeps a trace of its signals (a large campaign keeps a sample's)
    trace: bool = True

    @property
    def key(self) -> tuple[int, str]:
        return (self.index, self.case)


def draw_trial(
    setup: Setup, seed: int, index: int, checker=None
) -> tuple[list[float], float, tuple]:
    """Trial ``index``'s draws, a function of (seed, index) alone: its initial position, surface
    offset, and overrides for a push or a surface motion whose direction is random.

    With ``initial_position_draw: feasible`` the start is ``studies.reach.draw_start``'s (redrawn
    until the whole task is feasible on the trial's true surface; ``checker`` is its
    ``TaskChecker``, built once per campaign); the other draws come from the same generator after
    the box's first draw."""
    scenario = setup.scenario
    rng = np.random.default_rng([seed, index])
    center = np.asarray(scenario.initial_position, float)
    spread = np.zeros_like(center)
    if scenario.initial_position_range is not None:
        spread = np.asarray(scenario.initial_position_range, float)
    position = center + rng.uniform(-1.0, 1.0, center.shape) * spread
    offset = scenario.surface_offset
    if scenario.surface_offset_range is not None:
        offset = float(rng.uniform(*scenario.surface_offset_range))
    if scenario.initial_position_draw == "feasible":
        from drake_contact.studies.reach import draw_start

        position, _ = draw_start(setup, seed, index, checker=checker, surface_offset=offset)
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


def trial_seed(seed: int, index: int) -> int:
    """The seed of trial ``index``'s sensor noise: from (campaign seed, index), like its draws,
    but a stream of its own (``spawn_key``), so it is independent of the draws."""
    sequence = np.random.SeedSequence(entropy=[int(seed), int(index)], spawn_key=(1,))
    return int(sequence.generate_state(1)[0])


#: A campaign's trials whose records keep their traces (the plots' every-trial traces): the
#: first ones, so a campaign of any size keeps a bounded sample (a full-length trace is tens of
#: KB, the rest of a record a few).
TRACE_SAMPLE = 200


def trial_specs(setup: Setup, trials: int, seed: int, baseline: str | None) -> list[TrialSpec]:
    """The specs of ``trials`` trials of ``setup`` (each paired with ``baseline`` when given)."""
    scenario = setup.scenario
    text = yaml_dump_typed(scenario)
    cases = [registry.LAW] + ([baseline] if baseline else [])
    specs = []
    checker = None
    if scenario.initial_position_draw == "feasible":
        from drake_contact.studies.reach import TaskChecker

        checker = TaskChecker(setup)
    for index in range(trials):
        if checker is not None and scenario.fender is not None:
            # the trial measures the markers with its own seed: its start is checked on the plane
            # its law will believe in, as its run checks it
            checker = _own_checker(setup, text, seed, index)
        position, offset, overrides = draw_trial(setup, seed, index, checker)
        for case in cases:
            specs.append(
                TrialSpec(index, case, [seed, index], position, offset, text, overrides,
                          trace=index < TRACE_SAMPLE)
            )  # fmt: skip
    return specs


def _own_checker(setup: Setup, text: str, seed: int, index: int):
    """The ``TaskChecker`` of trial ``index``'s own set-up (its seed's fender plane), at the box's
    centre."""
    from drake_contact.studies.reach import TaskChecker

    centre = list(setup.scenario.initial_position)
    spec = TrialSpec(
        index, registry.LAW, [seed, index], centre, setup.scenario.surface_offset, text
    )
    return TaskChecker(trial_setup(spec))


def trial_setup(spec: TrialSpec) -> Setup:
    """The ``Setup`` trial ``spec`` runs: the campaign's scenario, the trial's overrides, its case
    and its draws (``scenario.load.trial_setup``, the edge where a trial's scenario is resolved).
    Resolving measures a fender's markers again with the trial's seed: the law's plane is per
    trial."""
    if spec.case == registry.LAW:
        modulation = {"enabled": True}
    else:
        modulation = {"enabled": False, "baseline": spec.case}
    return load.trial_setup(
        spec.scenario_yaml,
        spec.overrides,
        modulation=modulation,
        initial_position=list(spec.initial_position),
        surface_offset=spec.surface_offset,
        seed=trial_seed(*spec.seed),
    )


#: Whether a worker runs its trials on the stations it already built (``run.stations``: the same
#: diagram, a fresh context per trial); the metrics and logs are the same bit for bit
#: (``tests/test_station_reuse.py``).
REUSE_STATIONS = True

#: How many other starts a trial draws when its run refuses the one drawn (``run_trial``).
MAX_START_REDRAWS = 20


def redrawn(spec: TrialSpec, k: int) -> TrialSpec:
    """Trial ``spec`` with its ``k``-th other start (k >= 1): uniform in the campaign's start box
    (its feasible part, checked on the trial's own surface, with ``initial_position_draw:
    feasible``), from the trial's own seed stream ``[seed, index, k]``: a function of (seed,
    index, k) alone, as every draw."""
    centre = yaml_load_typed(schema=Scenario, data=spec.scenario_yaml).initial_position
    box = trial_setup(dataclasses.replace(spec, initial_position=list(centre)))
    scenario = box.scenario
    seed, index = spec.seed
    if scenario.initial_position_draw == "feasible":
        from drake_contact.studies.reach import draw_start

        position, _ = draw_start(box, seed, index, surface_offset=spec.surface_offset, stream=(k,))
    else:
        rng = np.random.default_rng([seed, index, k])
        spread = np.asarray(scenario.initial_position_range or np.zeros(len(centre)), float)
        position = np.asarray(centre, float) + rng.uniform(-1.0, 1.0, len(centre)) * spread
    return dataclasses.replace(spec, initial_position=[float(x) for x in position])


def run_trial(spec: TrialSpec) -> dict:
    """One trial, in a worker. Returns its record (``metrics.records.TrialRecord.as_json``); never raises
    (a failure is a record too). A start the run refuses (the arm cannot put its tool there
    normal to the surface: ``stations.arm.UnreachableStartError``) is not a result of the law: the
    trial draws another (``redrawn``) and records how many it drew (``start_redraws``)."""
    from drake_contact.run import RunScenario
    from drake_contact.stations.arm import UnreachableStartError

    redraws = 0
    try:
        while True:
            try:
                result = RunScenario(trial_setup(spec), reuse=REUSE_STATIONS)
                break
            except UnreachableStartError:
                if redraws >= MAX_START_REDRAWS:
                    raise
                redraws += 1
                spec = redrawn(spec, redraws)
    except Exception as error:  # noqa: BLE001 - a failed trial is data, not a crash
        return _record(spec, redraws)(
            status="failed",
            error=f"{type(error).__name__}: {error}",
            traceback=traceback.format_exc(limit=5),
        ).as_json()
    trace = None
    if spec.trace:
        logs = result.logs
        trace = {n: getattr(logs, signal).tolist() for signal, n in signals.trace_names().items()}
    return _record(spec, redraws)(status="ok", metrics=result.metrics, trace=trace).as_json()


def _record(spec: TrialSpec, redraws: int = 0):
    """``TrialRecord`` with trial ``spec``'s fields filled in."""
    return functools.partial(
        TrialRecord,
        trial=spec.index,
        case=spec.case,
        overrides=list(spec.overrides),
        seed=spec.seed,
        draw=TrialDraw(
            initial_position=spec.initial_position,
            surface_offset=spec.surface_offset,
            start_redraws=redraws,
        ),
    )


def failed_record(spec: TrialSpec, error: str) -> dict:
    """The record (``TrialRecord.as_json``) of trial ``spec`` failed with ``error`` outside the
    trial's own code (its worker died): no traceback of the trial's."""
    return _record(spec)(status="failed", error=error).as_json()
