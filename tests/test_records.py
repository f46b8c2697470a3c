"""One schema for a run's metrics (``drake_contact.records``): every list of metric names in the
package is derived from ``RunMetrics`` / ``TrialDraw``, and what a run writes is that schema."""

import dataclasses
import json

import pytest

from drake_contact import analysis, assessment, benchmarks, records, run, stability_map
from drake_contact.records import RunMetrics, TrialDraw
from drake_contact.scenario import load_scenario

FIELDS = [f.name for f in dataclasses.fields(RunMetrics)]
ALL = dataclasses.fields(TrialDraw) + dataclasses.fields(RunMetrics)


def _where(key, value):
    return [f.name for f in ALL if f.metadata[key] == value]


def test_derived_lists_are_the_fields():
    assert list(analysis.METRIC_KEYS) == FIELDS
    sources = [records.keys(RunMetrics, s) for s in ("run", "impact", "arm", "objective1")]
    assert sorted(sum(sources, ())) == sorted(FIELDS)  # each field measured by exactly one step
    assert list(assessment.SCALAR_METRICS) == _where("summary", "scalar")
    assert list(assessment.VECTOR_METRICS) == _where("summary", "vector")
    assert set(assessment.SCALAR_METRICS).isdisjoint(assessment.VECTOR_METRICS)
    convergence = {f.name: f.metadata["convergence"] for f in dataclasses.fields(RunMetrics)}
    assert run.CONVERGENCE_METRICS == {k: v for k, v in convergence.items() if v is not None}
    assert all(v > 0 for v in run.CONVERGENCE_METRICS.values())
    assert list(stability_map.MAP_METRICS) == [
        f.name for f in dataclasses.fields(RunMetrics) if f.metadata["in_map"]
    ]
    assert set(benchmarks.STATION_CHECKS) <= set(FIELDS)


def test_table_rows_are_summarised_fields_in_row_order():
    rows = assessment.TABLE_ROWS
    keys = [key for _, key, _ in rows]
    assert len(set(keys)) == len(keys)
    assert set(keys) <= set(assessment.SCALAR_METRICS + assessment.VECTOR_METRICS)
    by_name = {f.name: f for f in ALL}
    assert [by_name[k].metadata["row"] for k in keys] == list(range(len(rows)))
    assert all(label and by_name[k].metadata["label"] == label for label, k, _ in rows)
    # A unit in the schema is the one the table's label states.
    for label, key, _ in rows:
        unit = by_name[key].metadata["unit"]
        assert (f"[{unit}]" in label) == bool(unit), (key, unit, label)


def test_a_run_writes_the_schema(tmp_path):
    """A short planar run (the baseline touches at 0.19 s): ``metrics.json`` holds exactly the
    fields, in order, and each measuring step returns exactly its own fields."""
    scenario = dataclasses.replace(run.without_modulation(load_scenario("planar")), duration=1.0)
    result = run.RunScenario(scenario)
    run.write_result(result, tmp_path)
    written = json.loads((tmp_path / "metrics.json").read_text())
    assert list(written) == FIELDS
    assert dataclasses.asdict(RunMetrics(**written)) == written
    assert written["impacts"] >= 1 and written["contact_point"] is not None
    logs = result.logs
    impact = analysis.impact_metrics(logs, run.impact_spec(scenario))
    assert tuple(impact) == records.keys(RunMetrics, "impact")
    delta = scenario.modulation.delta
    arm = analysis.arm_metrics(logs, delta)
    assert set(arm) == set(records.keys(RunMetrics, "arm"))
    objective1 = analysis.objective1_metrics(logs, result.setup.law.params)
    assert set(objective1) == set(records.keys(RunMetrics, "objective1"))


def test_trial_record_layout():
    """A trial line is flat: the keys before the status, then the metrics and trace (ok) or the
    error (failed); a status that does not match the metrics is refused."""
    head = {"trial": 3, "case": "identity", "overrides": ["duration=1"], "seed": [0, 3]}
    draw = TrialDraw(initial_position=[0.1, 0.2], surface_offset=0.0)
    ok = records.TrialRecord(**head, draw=draw, status="ok", metrics=RunMetrics(impacts=2))
    line = ok.as_json()
    assert list(line) == [*head, *dataclasses.asdict(draw), "status", *FIELDS, "trace"]
    assert line["impacts"] == 2 and line["initial_position"] == [0.1, 0.2]
    failed = records.TrialRecord(**head, draw=draw, status="failed", error="E: x", traceback="tb")
    assert list(failed.as_json()) == [
        *head,
        *dataclasses.asdict(draw),
        "status",
        "error",
        "traceback",
    ]
    for status, metrics in (("ok", None), ("failed", RunMetrics()), ("done", None)):
        with pytest.raises(ValueError, match="status"):
            records.TrialRecord(**head, draw=draw, status=status, metrics=metrics)
