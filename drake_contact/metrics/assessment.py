"""Summaries of a campaign's trials per case (``assessment.json``), in the layout of Table I.

Plain numpy over the records of ``trials.jsonl``; every number is recomputable from that file.
"""

from __future__ import annotations

import math

import numpy as np

from drake_contact import registry
from drake_contact.metrics import records

#: Metrics that are summarised as mean +- std (the vector ones are summarised per axis), and
#: Table I's ``(label, key, absolute)`` rows: derived from ``metrics.records.RunMetrics`` and
#: ``metrics.records.TrialDraw``.
SCALAR_METRICS = records.summarised("scalar")
VECTOR_METRICS = records.summarised("vector")
TABLE_ROWS = records.table_rows()

#: The paper's numbers (Table I, both set-ups as the text names them, ERRATA item 10; Table II), as
#: (mean, std). The paper reports velocities as magnitudes.
PAPER = {
    "leave": {
        "initial_position": "[-0.5 +- 0.2, 0.0 +- 0.4, 0.8 +- 0.1]",
        "contact_error": (0.0, 0.03),
        "leave_error": (0.0, 0.01),
        "pre_contact_velocity": (0.008, 0.006),
        "pre_transition_velocity": (0.24, 0.14),
    },
    "stop": {
        "initial_position": "[-0.5 +- 0.1, 0.0 +- 0.3, 0.8 +- 0.1]",
        "contact_error": (0.0, 2e-3),
        "stop_error": (0.0, 4e-3),
        "pre_contact_velocity": (0.007, 0.001),
        "pre_transition_velocity": (0.25, 0.13),
    },
    # Table I, set-up 2 (the bumpy fender, ERRATA item 10), Scenario 1. Its pre-contact velocity
    # is printed "0.006 +- 0.00".
    "fender": {
        "initial_position": "[-0.5 +- 0.1, -0.2 +- 0.3, 0.8 +- 0.2]",
        "contact_error": (0.0, 0.02),
        "leave_error": (0.0, 6e-3),
        "pre_contact_velocity": (0.006, 0.0),
        "pre_transition_velocity": (0.29, 0.02),
    },
    "uncertain": {
        "initial_position": "[-0.5 +- 0.1, -0.1 +- 0.3, 0.8 +- 0.2]",
        "surface_offset": (0.06, 0.04),
        "contact_error": (0.0764, 0.13),
        "pre_contact_velocity": (0.006, 0.005),
        "pre_transition_velocity": (0.13, 0.013),
    },
}


def _stats(values) -> dict | None:
    values = [v for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))]
    if not values:
        return None
    array = np.asarray(values, float)
    return {
        "n": int(array.shape[0]),
        "mean": array.mean(axis=0).tolist(),
        "std": array.std(axis=0).tolist(),
        "min": array.min(axis=0).tolist(),
        "max": array.max(axis=0).tolist(),
    }


def summarize_case(records: list[dict]) -> dict:
    ok = [r for r in records if r["status"] == "ok"]
    out = {
        "N": len(records),
        "failures": len(records) - len(ok),
        "stable": sum(bool(r["stable"]) for r in ok),
        "stable_fraction": (sum(bool(r["stable"]) for r in ok) / len(ok)) if ok else None,
        "errors": sorted({r["error"] for r in records if r["status"] == "failed"}),
        # The arm could not follow (analysis.arm_metrics: tracking error above |delta| h / 2);
        # those counted stable are flagged beside the stable count, never silently counted.
        "arm_not_followed": sum(r.get("arm_followed") is False for r in ok),
        "stable_arm_not_followed": sum(
            bool(r["stable"]) and r.get("arm_followed") is False for r in ok
        ),
        "ik_limited_trials": sum((r.get("ik_limited_fraction") or 0.0) > 0.0 for r in ok),
        # Entries that did not meet the condition keeping Objective 1 (Eq 26 with the entry).
        "objective1_violations": sum(r.get("objective1_condition") is False for r in ok),
        "objective1_checked": sum(r.get("objective1_condition") is not None for r in ok),
    }
    for key in SCALAR_METRICS + VECTOR_METRICS:
        out[key] = _stats(r.get(key) for r in ok)
    return out


def summarize(records: list[dict]) -> dict:
    cases = sorted({r["case"] for r in records}, key=lambda c: c != registry.LAW)
    return {case: summarize_case([r for r in records if r["case"] == case]) for case in cases}
