"""A convergence check: a run against its refinement (the plant step halved, the contact mesh twice
as fine), headline metric by headline metric."""

from __future__ import annotations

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
        modulation={"force_bandwidth": None},
    )


def convergence_report(base: records.RunMetrics, fine: records.RunMetrics) -> dict:
    """Per headline metric: both values and the relative change (None where a value is missing)."""
    report = {}
    for key, scale in CONVERGENCE_METRICS.items():
        a, b = getattr(base, key), getattr(fine, key)
        change = None
        if a is not None and b is not None:
            change = abs(b - a) / max(abs(a), scale)
        report[key] = {"base": a, "refined": b, "relative_change": change}
    return report


def CheckConvergence(setup: Setup) -> tuple[RunResult, RunResult, dict]:
    """Runs ``setup`` and its refinement; returns both results and the report."""
    base = RunScenario(setup)
    fine = RunScenario(refined(setup))
    return base, fine, convergence_report(base.metrics, fine.metrics)
