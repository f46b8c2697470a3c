"""Robustness of the held contact: a grid over the tool tip's modulus, the contact's dissipation,
Drake's contact solver, the force sensor's noise and delay and the preload, on one scenario.

Every cell is the scenario with its simulated contact and sensor changed (``contact``,
``sensing``, ``plant.discrete_contact_approximation``, ``modulation.contact_force``); its force
row is whatever the scenario's ``force_design`` derives at that preload, so the grid measures a
design against the contacts and sensors it meets. Each cell is resolved before anything runs: a
cell the design refuses is recorded with the reason and not simulated. The rest run through the
campaign machinery (workers, Dask, resume), one trial a cell at the scenario's own start.

A cell is *held* when the contact is stable (one impact, no hop), the force's peak from the touch
to the departure switch (``peak_normal_force``: the touch's transient, and the slide's) is within
the design's ``peak_ratio`` of ``contact_force``, the held force (from the contact loaded to the
departure switch) within ``FORCE_BAND`` of it at every plant step, and the tool lifts off within ``LIFTOFF_BOUND`` of x^l on the true surface (a stop task: it stops
within ``STOP_BOUND`` of x^s): issue 26's bars, every number beside the verdict.
"""

from __future__ import annotations

import itertools
from dataclasses import asdict, dataclass, field

from pydrake.common.yaml import yaml_dump_typed

from drake_contact import checks as _v
from drake_contact import registry
from drake_contact.scenario import Setup
from drake_contact.scenario.derive import underived_force_row
from drake_contact.scenario.load import checked_overrides, trial_setup
from drake_contact.studies.campaign import MAX_SEED, RunTrials
from drake_contact.studies.trials import TrialSpec

#: The held force within this fraction of contact_force at every plant step.
FORCE_BAND = 0.2
#: m: the lift-off within this of x^l (on the true surface); a stop within STOP_BOUND of x^s.
LIFTOFF_BOUND = 5e-3
STOP_BOUND = 2e-3
#: s per (s/m): SAP's relaxation time for a Hunt-Crossley dissipation, the ratio of the damped
#: preset's (0.1 s for 50 s/m), so one dissipation axis serves every solver.
SAP_RELAXATION_PER_DISSIPATION = 0.1 / 50.0
SOLVERS = ("lagged", "sap", "similar", "tamsi")


@dataclass
class RobustnessGrid:
    """The grid's axes. ``sensors`` (pairs ``[noise N, delay s]``) replaces the product of
    ``force_noise`` and ``force_delay`` when given."""

    modulus: list[float] = field(default_factory=lambda: [1e7, 1e8, 1e9])
    dissipation: list[float] = field(default_factory=lambda: [0.0, 50.0])
    solver: list[str] = field(default_factory=lambda: ["lagged"])
    force_noise: list[float] = field(default_factory=lambda: [0.0])
    force_delay: list[float] = field(default_factory=lambda: [0.0])
    sensors: list[list[float]] | None = None
    forces: list[float] = field(default_factory=lambda: [0.5, 2.0, 5.0])

    def __post_init__(self):
        for name in ("modulus", "dissipation", "solver", "force_noise", "force_delay", "forces"):
            if not getattr(self, name):
                _v.fail(f"robustness.{name}", getattr(self, name), "at least one value")
        for E in self.modulus:
            _v.positive("robustness.modulus", E)
        for d in self.dissipation:
            _v.nonnegative("robustness.dissipation", d)
        for s in self.solver:
            _v.choice("robustness.solver", s, SOLVERS)
        for F in self.forces:
            _v.positive("robustness.forces", F)
        for noise, delay in self.sensor_pairs():
            _v.nonnegative("robustness.force_noise", noise)
            _v.nonnegative("robustness.force_delay", delay)

    def sensor_pairs(self) -> list[tuple[float, float]]:
        if self.sensors is not None:
            pairs = []
            for pair in self.sensors:
                if len(pair) != 2:
                    _v.fail("robustness.sensors", pair, "[noise N, delay s] pairs")
                pairs.append((float(pair[0]), float(pair[1])))
            return pairs
        return list(itertools.product(self.force_noise, self.force_delay))

    def cells(self) -> list[dict]:
        """Every cell, preload outermost: ``{force, modulus, dissipation, solver, noise, delay}``."""
        return [
            dict(force=F, modulus=E, dissipation=d, solver=s, noise=n, delay=t)
            for F, E, d, s, (n, t) in itertools.product(
                self.forces, self.modulus, self.dissipation, self.solver, self.sensor_pairs()
            )
        ]


def cell_overrides(cell: dict) -> tuple[str, ...]:
    """The scenario fields a cell sets (a custom contact: its dissipation on every solver)."""
    d = cell["dissipation"]
    return (
        "contact.preset=custom",
        f"contact.hydroelastic_modulus={cell['modulus']!r}",
        f"contact.hunt_crossley_dissipation={d!r}",
        f"contact.relaxation_time={d * SAP_RELAXATION_PER_DISSIPATION!r}",
        f"plant.discrete_contact_approximation={cell['solver']}",
        f"sensing.force_noise={cell['noise']!r}",
        f"sensing.force_delay={cell['delay']!r}",
        f"modulation.contact_force={cell['force']!r}",
    )


#: The scenario fields each axis of the grid sets (``cell_overrides``), checked per value
#: against their declarations before anything runs.
AXIS_FIELDS = {
    "modulus": ("contact.hydroelastic_modulus",),
    "dissipation": ("contact.hunt_crossley_dissipation", "contact.relaxation_time"),
    "solver": ("plant.discrete_contact_approximation",),
    "force_noise": ("sensing.force_noise",),
    "force_delay": ("sensing.force_delay",),
    "forces": ("modulation.contact_force",),
}


def check_axes(scenario, grid: RobustnessGrid) -> None:
    """Every value of every axis, set alone on ``scenario``, against the declaration of each field
    it sets (a delay of whole controller periods, a modulus within the contact's range, ...): a
    ValueError naming the axis (``robustness.force_delay``) and the field, before any cell is
    resolved or run. What the force row's design refuses is a cell's result (``refusal``)."""
    pairs = grid.sensor_pairs()
    values = {
        "modulus": grid.modulus, "dissipation": grid.dissipation, "solver": grid.solver,
        "force_noise": sorted({n for n, _ in pairs}), "force_delay": sorted({t for _, t in pairs}),
        "forces": grid.forces,
    }  # fmt: skip
    for axis, axis_values in values.items():
        for value in axis_values:
            cell = dict(force=1.0, modulus=1e7, dissipation=0.0, solver="lagged", noise=0.0,
                        delay=0.0)  # fmt: skip
            cell[_CELL_KEYS[axis]] = value
            overrides = [o for o in cell_overrides(cell) if o.split("=")[0] in AXIS_FIELDS[axis]]
            if axis in ("modulus", "dissipation"):
                overrides.insert(0, "contact.preset=custom")
            try:
                checked_overrides(scenario, overrides)
            except ValueError as error:
                _v.fail(f"robustness.{axis}", value, f"a value its field takes ({error})")
            if axis == "force_delay":
                _check_design_delay(scenario, value)


def _check_design_delay(scenario, delay: float) -> None:
    """A sensor delay that the cells' force row is designed (or checked, by hand) for stays
    within the loop's tick budget (``law.force_design.MAX_DELAY_TICKS``)."""
    from drake_contact.law.force_design import MAX_DELAY_TICKS

    design = scenario.force_design
    if scenario.modulation.contact_force <= 0.0 and design is None:
        return
    if design is not None and design.force_delay is not None:
        return  # designed for its own delay: the cell's is only simulated
    margin = 1 if design is None else design.delay_margin_ticks
    period = scenario.controller.period
    if round(delay / period) + margin > MAX_DELAY_TICKS:
        _v.fail(
            "robustness.force_delay",
            delay,
            f"<= {(MAX_DELAY_TICKS - margin) * period:g} s: the cells' force row is designed for "
            f"the sensor's delay, and a loop is checked at most {MAX_DELAY_TICKS} ticks late "
            "(MAX_DELAY_TICKS)",
        )


_CELL_KEYS = {
    "modulus": "modulus", "dissipation": "dissipation", "solver": "solver",
    "force_noise": "noise", "force_delay": "delay", "forces": "force",
}  # fmt: skip


def refusal(scenario_yaml: str, cell: dict) -> str | None:
    """Why the cell's scenario (the campaign's, with the cell's fields, as its trial resolves it)
    cannot run (the design's or the scenario's refusal), or None."""
    try:
        trial_setup(scenario_yaml, cell_overrides(cell))
    except ValueError as error:
        return str(error)
    return None


def RunRobustness(
    setup: Setup,
    grid: RobustnessGrid,
    output_dir,
    *,
    seed: int = 0,
    workers: int = 1,
    resume: bool = False,
    dask_address: str | None = None,
    progress: bool = True,
    overwrite: bool = False,
) -> dict:
    """Checks every cell, runs those that resolve and returns the summary (``summarize``).
    ``output_dir`` must be empty, or hold this grid (``resume``) or a grid to replace
    (``overwrite``): ``outputs.files.claim_folder``."""
    scenario = setup.scenario
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        _v.fail("seed", seed, f"a whole number >= 0, <= {MAX_SEED}")
    if not isinstance(grid, RobustnessGrid):
        raise TypeError(f"grid = {grid!r} is invalid: allowed a RobustnessGrid")
    check_axes(scenario, grid)
    # Each cell's force row is derived again for its own preload, contact and sensor.
    text = yaml_dump_typed(underived_force_row(scenario))
    cells = grid.cells()
    refused = [refusal(text, c) for c in cells]
    start = [float(x) for x in scenario.initial_position]
    specs = [
        TrialSpec(
            i, registry.LAW, [seed, i], start, scenario.surface_offset, text, cell_overrides(c)
        )  # fmt: skip
        for i, (c, why) in enumerate(zip(cells, refused, strict=True))
        if why is None
    ]
    about = {"robustness": asdict(grid), "seed": seed}
    records = RunTrials(
        setup, specs, output_dir, about, workers, resume, dask_address, progress,
        kind="robustness", overwrite=overwrite,
    )  # fmt: skip
    return summarize(setup, cells, refused, records)


def summarize(setup: Setup, cells, refused, records) -> dict:
    """The grid's ``robustness.json``: every cell with its verdict and the numbers behind it."""
    scenario = setup.scenario
    design = scenario.force_design
    peak_ratio = 1.5 if design is None else design.peak_ratio
    stop_task = scenario.stop_point is not None
    by_trial = {r.trial: r for r in records}
    out = []
    for i, (cell, why) in enumerate(zip(cells, refused, strict=True)):
        entry = dict(cell, refused=why, failed=None, held=None)
        record = by_trial.get(i)
        if why is None and record is not None and not record.ok:
            entry["failed"] = record.error
        elif why is None and record is not None:
            entry.update(cell_verdict(record.metrics, cell["force"], peak_ratio, stop_task))
        out.append(entry)
    return {
        "scenario": scenario.name,
        "designed_for": designed_for(design),
        "peak_ratio": peak_ratio,
        "force_band": FORCE_BAND,
        "position_bound": STOP_BOUND if stop_task else LIFTOFF_BOUND,
        "task": "stop" if stop_task else "leave",
        "cells": out,
        "held": sum(bool(c["held"]) for c in out),
        "refused": sum(c["refused"] is not None for c in out),
        "total": len(out),
    }


def designed_for(design) -> str:
    """What each cell's force row is designed for: the ``force_design`` block's contacts and
    sensor (one row a preload for the whole grid), or, where the block leaves them null, the
    cell's own (a row a cell)."""
    if design is None:
        return "no design: the scenario's force row as written, in every cell"
    contacts = "the cell's own contact" if design.contacts is None else "the block's contacts"
    noise = "the cell's" if design.force_noise is None else "the block's"
    delay = "the cell's" if design.force_delay is None else "the block's"
    return f"force_design: {contacts}, {noise} sensor noise and {delay} sensor delay"


def cell_verdict(m, force: float, peak_ratio: float, stop_task: bool) -> dict:
    """The numbers of one run against the bars (None where the run has no such number)."""
    peak = None if m.peak_normal_force is None else m.peak_normal_force / force
    held_error = None
    if m.held_force_min is not None:
        held_error = max(abs(m.held_force_min / force - 1.0), abs(m.held_force_max / force - 1.0))
    if stop_task:
        position, bound = m.stop_error_true, STOP_BOUND
    else:
        position = m.liftoff_error_true if m.liftoff_error_true is not None else m.liftoff_error
        bound = LIFTOFF_BOUND
    held = bool(
        m.stable
        and m.impacts == 1
        and m.hops == 0
        and peak is not None
        and peak <= peak_ratio
        and held_error is not None
        and held_error <= FORCE_BAND
        and position is not None
        and position <= bound
    )
    return {
        "held": held,
        "impacts": m.impacts,
        "hops": m.hops,
        "peak_ratio": peak,
        "held_force_error": held_error,
        "held_force_mean": m.held_force_mean,
        "position_error": position,
        "pre_contact_velocity": m.pre_contact_velocity,
        "time_to_contact": m.time_to_contact,
    }


def robustness_markdown(result: dict) -> str:
    """``table.md``: one row a cell."""
    pos = "stop error [mm]" if result["task"] == "stop" else "lift-off error [mm]"
    lines = [
        f"Robustness of `{result['scenario']}`: {result['held']} of {result['total']} cells held "
        f"({result['refused']} refused before simulating). Held: one impact, no hop, peak force "
        f"<= {result['peak_ratio']:g} F_d, held force within +-{result['force_band']:.0%} at every "
        f"plant step, "
        f"{pos.split(' [')[0]} <= {result['position_bound'] * 1e3:g} mm. Each cell's force row: "
        f"{result['designed_for']}.",
        "",
        f"| F_d [N] | modulus [Pa] | dissipation [s/m] | solver | noise [N] | delay [ms] | held "
        f"| impacts | peak force / F_d | held force error | {pos} |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in result["cells"]:
        head = (
            f"| {c['force']:g} | {c['modulus']:.0e} | {c['dissipation']:g} | {c['solver']} | "
            f"{c['noise']:g} | {c['delay'] * 1e3:g} |"
        )
        if c["refused"] is not None:
            lines.append(f"{head} refused: {c['refused']} | | | | |")
        elif c["failed"] is not None:
            lines.append(f"{head} failed: {c['failed']} | | | | |")
        elif c["held"] is None:
            lines.append(f"{head} not run | | | | |")
        else:
            lines.append(
                f"{head} {'yes' if c['held'] else 'no'} | {c['impacts']} | "
                f"{_g(c['peak_ratio'], '.3g')} | {_g(c['held_force_error'], '.1%')} | "
                f"{_g(None if c['position_error'] is None else c['position_error'] * 1e3, '.3g')} |"
            )
    return "\n".join(lines) + "\n"


def _g(value, spec: str) -> str:
    return "-" if value is None else format(value, spec)
