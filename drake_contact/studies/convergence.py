"""A convergence check: a run against its refinement (the plant step halved, the contact mesh twice
as fine), headline metric by headline metric."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from drake_contact.metrics import records
from drake_contact.run.simulate import RunResult, RunScenario
from drake_contact.scenario import Setup

#: Headline metrics of a convergence check, with the scale below which a change is measured
#: against that scale instead of the value (derived from ``metrics.records.RunMetrics``).
CONVERGENCE_METRICS = records.convergence_floors()


def refined(setup: Setup) -> Setup:
    """The same setup with the plant step halved and the hydroelastic mesh twice as fine: the same
    controller (a force row sized on the coarser mesh keeps its gains) on a finer plant."""
    scenario = setup.scenario
    return setup.varied(
        plant={"time_step": scenario.plant.time_step / 2},
        contact={"resolution_hint": scenario.contact.resolution_hint / 2},
        force_design=None,
    )


@dataclass(frozen=True)
class ConvergenceRow:
    """One headline metric of a run and of its refinement, and the relative change: ``|refined -
    base| / max(|base|, floor)`` (None where a value is missing)."""

    base: float | int | None
    refined: float | int | None
    relative_change: float | None


def convergence_report(
    base: records.RunMetrics, fine: records.RunMetrics
) -> dict[str, ConvergenceRow]:
    """Per headline metric (``CONVERGENCE_METRICS``), its ``ConvergenceRow``."""
    report = {}
    for key, scale in CONVERGENCE_METRICS.items():
        a, b = getattr(base, key), getattr(fine, key)
        change = None
        if a is not None and b is not None:
            change = abs(b - a) / max(abs(a), scale)
        report[key] = ConvergenceRow(a, b, change)
    return report


def report_json(report: dict[str, ConvergenceRow]) -> dict:
    """``convergence.json``'s content: each row as ``{base, refined, relative_change}``."""
    return {key: dataclasses.asdict(row) for key, row in report.items()}


def CheckConvergence(setup: Setup) -> tuple[RunResult, RunResult, dict[str, ConvergenceRow]]:
    """Runs ``setup`` and its refinement; returns both results and the report."""
    base = RunScenario(setup)
    fine = RunScenario(refined(setup))
    return base, fine, convergence_report(base.metrics, fine.metrics)
