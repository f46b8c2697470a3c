"""Summaries of a campaign's trials per case (``assessment.json``), in the layout of Table I.

Plain numpy over the ``TrialRecord``s of ``trials.jsonl``; every number is recomputable from that
file. ``outputs.tables`` writes them with the paper's column (the scenario's ``paper`` values).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from drake_contact import registry
from drake_contact.metrics import records
from drake_contact.metrics.records import TrialDraw, TrialRecord

#: Metrics that are summarised as mean +- std (the vector ones are summarised per axis), and
#: Table I's ``(label, key, absolute)`` rows: derived from ``metrics.records.RunMetrics`` and
#: ``metrics.records.TrialDraw``.
SCALAR_METRICS = records.summarised("scalar")
VECTOR_METRICS = records.summarised("vector")
TABLE_ROWS = records.table_rows()


@dataclass(frozen=True)
class Stats:
    """A metric over a case's trials: their count and mean, std, min and max (per axis for a
    vector)."""

    n: int
    mean: float | list
    std: float | list
    min: float | list
    max: float | list


@dataclass(frozen=True)
class CaseSummary:
    """One case of a campaign (the law or a baseline) over its trials; ``as_json`` is its entry of
    ``assessment.json``."""

    trials: int
    failures: int
    stable: int
    stable_fraction: float | None
    errors: list
    #: The arm could not follow (``analysis.arm_metrics``: tracking error above |delta| h / 2);
    #: those counted stable are flagged beside the stable count, never silently counted.
    arm_not_followed: int
    stable_arm_not_followed: int
    ik_limited_trials: int
    #: Entries that did not meet the condition keeping Objective 1 (Eq 26 with the entry).
    objective1_violations: int
    objective1_checked: int
    #: ``{metric: Stats or None}`` of every summarised field (``SCALAR_METRICS``, ``VECTOR_METRICS``)
    stats: dict

    def as_json(self) -> dict:
        out = {"N": self.trials}
        out |= {f.name: getattr(self, f.name) for f in dataclasses.fields(self)[1:-1]}
        return out | {
            k: None if s is None else dataclasses.asdict(s) for k, s in self.stats.items()
        }


_DRAW_KEYS = frozenset(f.name for f in dataclasses.fields(TrialDraw))


def _stats(values) -> Stats | None:
    values = [v for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))]
    if not values:
        return None
    array = np.asarray(values, float)
    return Stats(
        n=int(array.shape[0]),
        mean=array.mean(axis=0).tolist(),
        std=array.std(axis=0).tolist(),
        min=array.min(axis=0).tolist(),
        max=array.max(axis=0).tolist(),
    )


def _column(records: list[TrialRecord], key: str) -> list:
    """One metric or draw of every record (a column: one pass, no per-record look-up)."""
    if key in _DRAW_KEYS:
        return [getattr(r.draw, key) for r in records]
    return [getattr(r.metrics, key) for r in records]


def summarize_case(trials: list[TrialRecord]) -> CaseSummary:
    done = [r for r in trials if r.ok]
    ok = [r.metrics for r in done]
    stable = sum(bool(m.stable) for m in ok)
    return CaseSummary(
        trials=len(trials),
        failures=len(trials) - len(ok),
        stable=stable,
        stable_fraction=stable / len(ok) if ok else None,
        errors=sorted({r.error for r in trials if not r.ok}),
        arm_not_followed=sum(m.arm_followed is False for m in ok),
        stable_arm_not_followed=sum(bool(m.stable) and m.arm_followed is False for m in ok),
        ik_limited_trials=sum((m.ik_limited_fraction or 0.0) > 0.0 for m in ok),
        objective1_violations=sum(m.objective1_condition is False for m in ok),
        objective1_checked=sum(m.objective1_condition is not None for m in ok),
        stats={key: _stats(_column(done, key)) for key in SCALAR_METRICS + VECTOR_METRICS},
    )


def summarize(trials: list[TrialRecord]) -> dict[str, CaseSummary]:
    """``{case: CaseSummary}``, the law's first."""
    cases = sorted({r.case for r in trials}, key=lambda c: c != registry.LAW)
    return {case: summarize_case([r for r in trials if r.case == case]) for case in cases}
