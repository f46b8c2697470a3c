"""One schema for a run's metrics and logs (``metrics.records``, ``metrics.signals``): every list of
metric or log names in the package is derived from ``RunMetrics`` / ``TrialDraw`` / ``RunLogs``,
and what a run writes is that schema."""

import dataclasses
import json

import numpy as np
import pytest

from drake_contact import run
from drake_contact.bench import station as bench_station
from drake_contact.metrics import analysis, assessment, records, signals
from drake_contact.metrics.records import RunMetrics, TrialDraw, TrialRecord
from drake_contact.outputs import report
from drake_contact.run import simulate
from drake_contact.scenario import load_setup
from drake_contact.studies import convergence as convergence_study
from drake_contact.studies import maps

FIELDS = [f.name for f in dataclasses.fields(RunMetrics)]
ALL = dataclasses.fields(TrialDraw) + dataclasses.fields(RunMetrics)


def _where(key, value, negate=False):
    return [f.name for f in ALL if (f.metadata[key] == value) != negate]


def test_derived_lists_are_the_fields():
    assert list(analysis.METRIC_KEYS) == FIELDS
    sources = [records.keys(RunMetrics, s) for s in ("run", "impact", "arm", "objective1")]
    assert sorted(sum(sources, ())) == sorted(FIELDS)  # each field measured by exactly one step
    assert list(assessment.SCALAR_METRICS) == _where("summary", "scalar")
    assert list(assessment.VECTOR_METRICS) == _where("summary", "vector")
    assert set(assessment.SCALAR_METRICS).isdisjoint(assessment.VECTOR_METRICS)
    convergence = {f.name: f.metadata["convergence"] for f in dataclasses.fields(RunMetrics)}
    assert convergence_study.CONVERGENCE_METRICS == {
        k: v for k, v in convergence.items() if v is not None
    }
    assert all(v > 0 for v in convergence_study.CONVERGENCE_METRICS.values())
    assert list(maps.MAP_METRICS) == [
        f.name for f in dataclasses.fields(RunMetrics) if f.metadata["in_map"]
    ]
    assert set(bench_station.STATION_CHECKS) <= set(FIELDS)
    assert list(report.TRIAL_COLUMNS) == _where("column", None, negate=True)
    assert set(report.REPLAY_CHECKED) == set(FIELDS) - {"wall_time", "realtime_factor"}
    # What each measuring step returns is its part of the schema, field for field.
    for part, source in (
        (records.ImpactMetrics, "impact"),
        (records.ArmMetrics, "arm"),
        (records.Objective1Metrics, "objective1"),
    ):
        assert records.keys(part) == records.keys(RunMetrics, source)


def test_the_log_names_are_the_signals_fields():
    names = [f.name for f in dataclasses.fields(signals.RunLogs)]
    assert set(signals.logged()) | set(signals.derived()) <= set(names)
    assert set(signals.latched()) <= set(signals.logged())
    assert [f"{n}_plant" for n in signals.plant_step()] == [
        n for n in names if n.endswith("_plant") and n != "t_plant"
    ]
    assert list(signals.trace_names().values()) == ["t", "height", "vn", "f_normal"]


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
    """A short planar run (the baseline touches within it): ``metrics.json`` holds exactly the
    fields, in order, each measuring step returns its own part, and ``logs.npz`` holds exactly
    the signals of ``RunLogs``, in order."""
    setup = run.without_modulation(load_setup("planar", overrides=["duration=1.0"]))
    result = run.RunScenario(setup)
    assert isinstance(result.metrics, RunMetrics)
    run.write_result(result, tmp_path)
    written = json.loads((tmp_path / "metrics.json").read_text())
    assert list(written) == FIELDS
    assert dataclasses.asdict(result.metrics) == written
    assert result.metrics.impacts >= 1 and result.metrics.contact_point is not None
    logs = result.logs
    assert list(logs.arrays()) == [f.name for f in dataclasses.fields(signals.RunLogs)]
    again = signals.RunLogs.load(tmp_path / "logs.npz").arrays()  # logs.npz read back, typed
    assert list(again) == list(logs.arrays())
    assert all(np.array_equal(again[k], v) for k, v in logs.arrays().items())
    impact = analysis.impact_metrics(logs, simulate.impact_spec(setup))
    assert isinstance(impact, records.ImpactMetrics) and impact.impacts == result.metrics.impacts
    arm = analysis.arm_metrics(logs, setup.scenario.modulation.delta)
    assert isinstance(arm, records.ArmMetrics)
    objective1 = analysis.objective1_metrics(logs, result.setup.law.params)
    assert isinstance(objective1, records.Objective1Metrics)


def test_trial_record_layout():
    """A trial line is flat: the keys before the status, then the metrics and trace (ok) or the
    error (failed); a status that does not match the metrics is refused."""
    head = {"trial": 3, "case": "identity", "overrides": ["duration=1"], "seed": [0, 3]}
    draw = TrialDraw(initial_position=[0.1, 0.2], surface_offset=0.0)
    ok = records.TrialRecord(**head, draw=draw, status="ok", metrics=RunMetrics(impacts=2))
    line = ok.as_json()
    assert list(line) == [*head, *dataclasses.asdict(draw), "status", *FIELDS, "trace"]
    assert line["impacts"] == 2 and line["initial_position"] == [0.1, 0.2]
    # Read back from the JSON line, the same record; its fields by name.
    again = TrialRecord.from_json(json.loads(json.dumps(line)))
    assert again == ok and again.as_json() == line
    assert again.value("impacts") == 2 and again.value("surface_offset") == 0.0
    with pytest.raises(KeyError, match="unknown"):
        again.value("impact")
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
