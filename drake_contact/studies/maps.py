"""Stability maps: where M = I fails and the law holds, over restitution, delta and entry speed.

A grid over the contact's dissipation (Hunt-Crossley d for the "lagged"/"similar" approximations,
the relaxation time for "sap"), the velocity band delta and the nominal DS's time scale c (every
speed of the nominal DS, the entry speed among them, scales by c). Every cell runs the law and a
baseline on the same draws, through the campaign machinery (parallel, resumable, Dask). Each
dissipation is labelled with the coefficient of restitution of a free drop of the tool at the
speed the unmodulated tool hits with, so the axis reads in COR, not only in solver parameters.
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_contact import checks as _v
from drake_contact import registry
from drake_contact.metrics.records import map_metrics
from drake_contact.outputs.files import write_json
from drake_contact.scenario import ContactConfig, Scenario, Setup
from drake_contact.studies.campaign import RunTrials
from drake_contact.studies.trials import TrialSpec, draw_trial, trial_setup

#: The metrics averaged per cell and case (derived from ``metrics.records.RunMetrics``).
MAP_METRICS = map_metrics()


@dataclass
class MapGrid:
    dissipation: list[float] = field(default_factory=lambda: [0.0, 5.0, 20.0])
    delta: list[float] = field(default_factory=lambda: [-0.01, -0.02, -0.05])
    time_scale: list[float] = field(default_factory=lambda: [0.5, 1.0, 1.5])

    def __post_init__(self):
        for name in ("dissipation", "delta", "time_scale"):
            values = getattr(self, name)
            if not values:
                _v.fail(f"map.{name}", values, "at least one value")
        for d in self.dissipation:
            _v.nonnegative("map.dissipation", d)
        for d in self.delta:
            if not _v.nonpositive("map.delta", d) < 0.0:
                _v.fail("map.delta", d, "< 0")
        for c in self.time_scale:
            _v.positive("map.time_scale", c)

    def cells(self):
        return list(itertools.product(self.dissipation, self.delta, self.time_scale))


def dissipation_key(scenario: Scenario) -> str:
    """The contact field the dissipation axis sets for the scenario's discrete approximation."""
    if scenario.plant.discrete_contact_approximation == "sap":
        return "relaxation_time"
    return "hunt_crossley_dissipation"


def cell_overrides(scenario: Scenario, dissipation: float, delta: float, scale: float):
    # Theorem 2 needs 0 < v <= -delta (Appendix E): v follows a smaller band down.
    v = min(scenario.modulation.v, -delta)
    return (
        "contact.preset=custom",
        f"contact.{dissipation_key(scenario)}={dissipation!r}",
        f"modulation.delta={delta!r}",
        f"modulation.v={v!r}",
        f"nominal.time_scale={scale!r}",
    )


def map_specs(setup: Setup, grid: MapGrid, baseline: str, trials_per_cell: int, seed: int):
    """The specs of every cell's trials, each paired with ``baseline``, on the same draws."""
    scenario = setup.scenario
    text = yaml_dump_typed(scenario)
    specs = []
    for cell, (d, delta, c) in enumerate(grid.cells()):
        overrides = cell_overrides(scenario, d, delta, c)
        for k in range(trials_per_cell):
            index = cell * trials_per_cell + k
            position, offset, drawn = draw_trial(setup, seed, index)
            for case in (registry.LAW, baseline):
                specs.append(
                    TrialSpec(index, case, [seed, index], position, offset, text, overrides + drawn)
                )
    return specs


def RunStabilityMap(
    setup: Setup,
    grid: MapGrid,
    output_dir: Path,
    baseline: str = "identity",
    trials_per_cell: int = 1,
    seed: int = 0,
    workers: int = 1,
    resume: bool = False,
    dask_address: str | None = None,
    progress: bool = True,
    overwrite: bool = False,
) -> dict:
    """Runs the map's trials and writes ``map.json``; returns its ``StabilityMap``."""
    _v.choice("baseline", baseline, registry.baseline_names())
    if not isinstance(trials_per_cell, int) or trials_per_cell < 1:
        _v.fail("trials_per_cell", trials_per_cell, "a whole number >= 1")
    specs = map_specs(setup, grid, baseline, trials_per_cell, seed)
    check_cells(grid, specs, trials_per_cell)
    about = {"map": vars(grid), "baseline": baseline, "trials_per_cell": trials_per_cell}
    records = RunTrials(
        setup, specs, output_dir, about, workers, resume, dask_address, progress,
        kind="map", overwrite=overwrite,
    )  # fmt: skip
    result = summarize_map(setup, grid, records, baseline, trials_per_cell)
    write_json(output_dir / "map.json", result.as_json())
    return result


def check_cells(grid: MapGrid, specs, trials_per_cell: int) -> None:
    """Resolves every cell's first trial before the first simulation, so a cell the scenario
    cannot run is refused, named by its grid values, instead of recorded failed."""
    first = {}
    for spec in specs:
        first.setdefault(spec.index // trials_per_cell, spec)
    for cell, (d, delta, c) in enumerate(grid.cells()):
        try:
            trial_setup(first[cell])
        except ValueError as error:
            raise ValueError(
                f"map cell (dissipation={d:g}, delta={delta:g}, time_scale={c:g}): {error}"
            ) from None


@dataclass(frozen=True)
class MapCell:
    """One cell of a stability map: its grid values; per case (the law's and the baseline's)
    ``trials``, ``failures``, ``stable_fraction``, ``touched_fraction`` and the mean of each of
    ``MAP_METRICS``; the unmodulated impact speed and the contact's COR at it and at |delta|."""

    dissipation: float
    delta: float
    time_scale: float
    cases: dict
    impact_speed: float | None
    cor: float | None
    cor_at_delta: float | None

    def as_json(self) -> dict:
        grid = {"dissipation": self.dissipation, "delta": self.delta, "time_scale": self.time_scale}
        tail = {
            "impact_speed": self.impact_speed,
            "cor": self.cor,
            "cor_at_delta": self.cor_at_delta,
        }
        return grid | self.cases | tail

    @classmethod
    def from_json(cls, data: dict) -> MapCell:
        named = {"dissipation", "delta", "time_scale", "impact_speed", "cor", "cor_at_delta"}
        cases = {k: v for k, v in data.items() if k not in named}
        return cls(cases=cases, **{k: data[k] for k in named})


@dataclass(frozen=True)
class StabilityMap:
    """A stability map (``RunStabilityMap``): the scenario, the baseline, the contact's
    dissipation field the grid varies, the grid, the trials per cell and the cells in grid order.
    ``as_json`` is ``map.json``; ``from_json`` reads one back."""

    scenario: str
    baseline: str
    dissipation_key: str
    grid: dict
    trials_per_cell: int
    cells: list[MapCell]

    def cell(self, dissipation: float, delta: float, time_scale: float) -> MapCell:
        for c in self.cells:
            if (c.dissipation, c.delta, c.time_scale) == (dissipation, delta, time_scale):
                return c
        raise KeyError((dissipation, delta, time_scale))

    def as_json(self) -> dict:
        return dataclasses.asdict(self) | {"cells": [c.as_json() for c in self.cells]}

    @classmethod
    def from_json(cls, data: dict) -> StabilityMap:
        return cls(**(data | {"cells": [MapCell.from_json(c) for c in data["cells"]]}))


def summarize_map(setup: Setup, grid, records, baseline, trials_per_cell) -> StabilityMap:
    """The ``StabilityMap`` of a map's records, each cell's COR measured by a free drop."""
    scenario = setup.scenario
    by_key = {(r.trial, r.case): r for r in records}
    cells = []
    for cell, (d, delta, c) in enumerate(grid.cells()):
        indices = range(cell * trials_per_cell, (cell + 1) * trials_per_cell)
        cases = {}
        for case in (registry.LAW, baseline):
            rs = [by_key.get((i, case)) for i in indices]
            ok = [r for r in rs if r is not None and r.ok]
            cases[case] = {
                "trials": len(ok),
                "failures": sum(r is not None and not r.ok for r in rs),
                "stable_fraction": float(np.mean([r.metrics.stable for r in ok])) if ok else None,
                # Not touching within the run (a slow creep at a small |delta|) is not a bounce.
                "touched_fraction": (
                    float(np.mean([r.metrics.impacts > 0 for r in ok])) if ok else None
                ),
            }
            cases[case].update({key: _mean(r.value(key) for r in ok) for key in MAP_METRICS})
        speed = (
            cases[baseline]["pre_contact_velocity"]
            or cases[registry.LAW]["pre_transition_velocity"]
        )
        impact_speed = abs(speed) if speed else None
        cor, cor_at_delta = _restitutions(setup, d, delta, impact_speed)
        cells.append(MapCell(d, delta, c, cases, impact_speed, cor, cor_at_delta))
    return StabilityMap(
        scenario=scenario.name,
        baseline=baseline,
        dissipation_key=dissipation_key(scenario),
        grid=vars(grid),
        trials_per_cell=trials_per_cell,
        cells=cells,
    )


def _restitutions(setup: Setup, dissipation: float, delta: float, impact_speed):
    """The COR of the cell's contact (a free drop of the tool) at the unmodulated impact speed
    (None without one) and at |delta|."""
    from drake_contact.studies.restitution import MeasureRestitution

    scenario = setup.scenario
    tool = setup.station.tool_body
    contact = ContactConfig(**(vars(scenario.contact) | {"preset": "custom"}))
    setattr(contact, dissipation_key(scenario), dissipation)
    cor = None
    if impact_speed:
        cor = MeasureRestitution(
            contact, scenario.plant, impact_speed, tool=tool, simulator_config=scenario.simulator
        ).cor
    # Hunt-Crossley restitution depends on speed (about 1 - 2 d v / 3): at the law's |delta|
    # a dissipative contact is nearly elastic again.
    at_delta = MeasureRestitution(
        contact, scenario.plant, -delta, tool=tool, simulator_config=scenario.simulator
    ).cor
    return cor, at_delta


def _mean(values):
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else None
