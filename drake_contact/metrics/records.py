"""The schema of a run's metrics and of a campaign trial's record, declared once (plain Python).

``RunMetrics`` is what ``metrics.json`` holds and what every ``trials.jsonl`` record carries, in
field order; ``TrialDraw`` is what a campaign drew for a trial beside them, and ``TrialRecord``
one line of ``trials.jsonl`` (``read_records`` reads them back). Each field's ``metadata`` says
its unit, the function that measures it (``source``: ``ImpactMetrics``, ``ArmMetrics`` and
``Objective1Metrics`` are its parts that ``metrics.analysis`` returns), its label in Table I
(``row`` orders the table), whether the assessment summarises it (``"scalar"`` as mean +- std,
``"vector"`` per axis), its convergence floor (the scale below which a change is measured
against that scale instead of the value: a 0.6 mm error changing by 0.1 mm is not 17 %), how the
CLI's summary line (``line``) and the report's trial tables (``column``) show it, and whether it
is a wall-clock time (``wall_clock``: not reproduced by a rerun). Every list of metric names is
derived from here. The meaning of each metric is documented in ``metrics.analysis``.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

from drake_contact import registry


def metric(
    *,
    unit: str = "",
    summary: str | None = None,
    label: str | None = None,
    row: int | None = None,
    absolute: bool = False,
    convergence: float | None = None,
    in_map: bool = False,
    source: str = "impact",
    line: str | None = None,
    column: tuple[str, str] | None = None,
    wall_clock: bool = False,
):
    """A field of a record (None until measured). ``absolute``: Table I shows its magnitude;
    ``in_map``: the stability map averages it per cell; ``source``: the function that measures
    it (``impact``, ``arm``, ``objective1`` or ``run``); ``line``: its format in the CLI's summary
    line; ``column``: ``(title, format)`` of its column in the report's trial tables."""
    assert summary in (None, "scalar", "vector")
    return dataclasses.field(
        default=None,
        metadata={
            "unit": unit,
            "summary": summary,
            "label": label,
            "row": row,
            "absolute": absolute,
            "convergence": convergence,
            "in_map": in_map,
            "source": source,
            "line": line,
            "column": column,
            "wall_clock": wall_clock,
        },
    )


S, V = "scalar", "vector"


@dataclass(frozen=True, slots=True)
class RunMetrics:
    """One run's metrics (``metrics.json``), in this order."""

    scenario: str | None = metric(source="run")
    modulated: bool | None = metric(source="run")
    law: str | None = metric(source="run")
    impacts: int | None = metric(
        in_map=True, summary=S, label="Impacts per trial", row=13, convergence=1.0, line="{}",
        column=("impacts", "{}"),
    )  # fmt: skip
    stable: bool | None = metric(line="{}", column=("stable", "{}"))
    hops: int | None = metric(summary=S, label="Hops per trial", row=14, convergence=1.0, line="{}")
    hop_max_rise: float | None = metric(unit="m", summary=S, label="Highest hop [m]", row=15)
    time_to_contact: float | None = metric(
        unit="s", summary=S, label="Time to contact [s]", row=9, convergence=0.1, line="{:.4g} s"
    )
    pre_contact_velocity: float | None = metric(
        in_map=True,
        unit="m/s",
        summary=S,
        label="Pre-contact velocity, \\|vn\\| [m/s]",
        row=7,
        absolute=True,
        convergence=1e-3,
        line="{:.4g} m/s",
        column=("pre-contact vn [m/s]", "{:.4g}"),
    )
    pre_transition_velocity: float | None = metric(
        in_map=True,
        unit="m/s",
        summary=S,
        label="Pre-transition velocity, \\|vn\\| [m/s]",
        row=8,
        absolute=True,
        convergence=1e-3,
    )
    peak_normal_force: float | None = metric(
        in_map=True, unit="N", summary=S, label="Peak normal force [N]", row=12, convergence=0.1,
        line="{:.4g} N", column=("peak force [N]", "{:.4g}"),
    )  # fmt: skip
    slide_contact_fraction: float | None = metric(
        summary=S, label="Slide steps in contact", row=16, convergence=0.01, line="{:.4g}"
    )
    slide_force_mean: float | None = metric(
        unit="N", summary=S, label="Slide force, mean [N]", row=17, convergence=0.1,
        line="{:.4g} N",
    )  # fmt: skip
    slide_force_min: float | None = metric(
        unit="N", summary=S, label="Slide force, min [N]", row=18, convergence=0.1
    )
    slide_force_max: float | None = metric(
        unit="N", summary=S, label="Slide force, max [N]", row=19, convergence=0.1
    )
    #: s: from the first touch to the contact loaded, its force first within 10 % of the preload
    #: (``metrics.analysis.load_time``; None without a preload).
    load_time: float | None = metric(
        unit="s", summary=S, label="Load time [s]", convergence=0.1, line="{:.3g} s"
    )
    #: The force the law held: from the contact loaded (and at least 0.2 s after the touch) to
    #: the departure switch (the end of the run without one), at every plant step
    #: (``metrics.analysis.held_force``).
    held_force_mean: float | None = metric(
        unit="N", summary=S, label="Held force, mean [N]", row=20, convergence=0.1
    )
    held_force_min: float | None = metric(
        unit="N", summary=S, label="Held force, min [N]", row=21, convergence=0.1
    )
    held_force_max: float | None = metric(
        unit="N", summary=S, label="Held force, max [N]", row=22, convergence=0.1
    )
    contact_point: list | None = metric(unit="m", summary=V)
    contact_error: float | None = metric(
        unit="m", summary=S, label="Contact error [m]", row=2, convergence=1e-3, line="{:.4g} m",
        column=("contact error [m]", "{:.3g}"),
    )  # fmt: skip
    contact_error_true: float | None = metric(
        unit="m", summary=S, label="Contact error, x^c on the true surface [m]", row=3
    )
    liftoff_point: list | None = metric(unit="m", summary=V)
    liftoff_error: float | None = metric(unit="m", summary=S)
    leave_point: list | None = metric(unit="m", summary=V)
    leave_error: float | None = metric(
        unit="m",
        summary=S,
        label="Leaving error (physical lift-off) [m]",
        row=4,
        convergence=1e-3,
        line="{:.4g} m",
        column=("leave error [m]", "{:.3g}"),
    )
    liftoff_error_true: float | None = metric(
        unit="m", summary=S, label="Leaving error, x^l on the true surface [m]", row=5
    )
    departure_switch_point: list | None = metric(unit="m", summary=V)
    stop_point: list | None = metric(unit="m", summary=V)
    stop_error: float | None = metric(
        unit="m", summary=S, label="Stopping error [m]", row=6, convergence=1e-3, line="{:.4g} m",
        column=("stop error [m]", "{:.3g}"),
    )  # fmt: skip
    stop_error_true: float | None = metric(unit="m", summary=S)
    stopped: bool | None = metric(line="{}")
    stop_force_min: float | None = metric(
        unit="N", summary=S, label="Force from the stop to the end, min [N]", row=23
    )
    stop_force_max: float | None = metric(
        unit="N", summary=S, label="Force from the stop to the end, max [N]", row=24
    )
    lowest_height: float | None = metric(unit="m", summary=S)
    #: Contact intervals after the physical lift-off, within the run (the nominal DS's, once the
    #: law has let the tool go); None without a lift-off.
    contacts_after_liftoff: int | None = metric(summary=S)
    ik_limited_fraction: float | None = metric(
        summary=S, label="Ticks at a joint limit (DiffIK)", row=25, source="arm"
    )
    max_tracking_error: float | None = metric(
        unit="m", summary=S, label="Max tracking error [m]", row=26, source="arm"
    )
    tracking_error_bound: float | None = metric(unit="m", source="arm")
    arm_followed: bool | None = metric(source="arm")
    entry_state: list | None = metric(unit="[m, m/s]", source="objective1")
    objective1_condition: bool | None = metric(source="objective1")
    objective1_margin: float | None = metric(
        unit="m", summary=S, label="Eq 26 margin at entry [m]", row=27, source="objective1"
    )
    entry_omega: float | None = metric(
        unit="1/s", summary=S, label="omega at entry [1/s]", row=28, source="objective1"
    )
    entry_omegas: list | None = metric(unit="1/s", source="objective1")
    touch_time_bound: float | None = metric(
        unit="s", summary=S, label="Least time to contact (the law) [s]", row=10,
        source="objective1",
    )  # fmt: skip
    #: time_to_contact / touch_time_bound: how much longer than the law's least time the touch took
    touch_time_ratio: float | None = metric(
        summary=S, label="Time to contact over its least time", row=11, source="run"
    )
    beyond_eta_bar: bool | None = metric(source="run")
    #: s: when the task ended (``run.ending``): what the metrics measure is up to it
    task_end_time: float | None = metric(unit="s", source="run", line="{:.4g} s")
    #: why it ended: ``departed_clear``, ``at_rest`` or ``duration`` (``run.ending.EndReason``)
    end_reason: str | None = metric(source="run", line="{}")
    sim_time: float | None = metric(unit="s", source="run")  # s: simulated (= task_end_time
    # when the run ended with its task)
    wall_time: float | None = metric(unit="s", summary=S, source="run", wall_clock=True)
    realtime_factor: float | None = metric(summary=S, source="run", line="{:.3g}x", wall_clock=True)


@dataclass(frozen=True, slots=True)
class TrialDraw:
    """What a campaign drew for one trial, written beside its metrics in ``trials.jsonl``."""

    initial_position: list | None = metric(
        unit="m", summary=V, label="Initial position [m]", row=0, source="campaign"
    )
    surface_offset: float | None = metric(
        unit="m", summary=S, label="η (surface offset) [m]", row=1, source="campaign"
    )
    #: The starts the trial's run refused before ``initial_position`` (the arm could not put its
    #: tool there normal to its surface), each redrawn from the trial's own seed stream.
    start_redraws: int | None = metric(source="campaign")


def _fields(*records):
    return [f for record in records for f in dataclasses.fields(record)]


def keys(record, source: str | None = None) -> tuple[str, ...]:
    """The field names of ``record`` (those measured by ``source`` when given), in order."""
    return tuple(
        f.name for f in _fields(record) if source is None or f.metadata["source"] == source
    )


def summarised(kind: str) -> tuple[str, ...]:
    """The fields of a trial record that the assessment summarises as ``kind``."""
    return tuple(f.name for f in _fields(TrialDraw, RunMetrics) if f.metadata["summary"] == kind)


def table_rows() -> list[tuple[str, str, bool]]:
    """Table I's ``(label, key, absolute)`` rows, in ``row`` order."""
    rows = sorted(
        (f for f in _fields(TrialDraw, RunMetrics) if f.metadata["row"] is not None),
        key=lambda f: f.metadata["row"],
    )
    return [(f.metadata["label"], f.name, f.metadata["absolute"]) for f in rows]


def line_formats() -> dict[str, str]:
    """``{metric: format}`` of the CLI's summary line of a run, in field order."""
    return {
        f.name: f.metadata["line"] for f in dataclasses.fields(RunMetrics) if f.metadata["line"]
    }


def columns() -> dict[str, tuple[str, str]]:
    """``{metric: (title, format)}`` of the report's trial tables, in field order."""
    return {
        f.name: f.metadata["column"] for f in dataclasses.fields(RunMetrics) if f.metadata["column"]
    }


def reproduced() -> tuple[str, ...]:
    """The metrics a rerun of the same trial reproduces exactly (all but the wall-clock ones)."""
    return tuple(f.name for f in dataclasses.fields(RunMetrics) if not f.metadata["wall_clock"])


def map_metrics() -> tuple[str, ...]:
    """The metrics the stability map averages over a cell's trials."""
    return tuple(f.name for f in dataclasses.fields(RunMetrics) if f.metadata["in_map"])


def convergence_floors() -> dict[str, float]:
    """The headline metrics of a convergence check and their floors."""
    return {
        f.name: f.metadata["convergence"]
        for f in dataclasses.fields(RunMetrics)
        if f.metadata["convergence"] is not None
    }


def _part(name: str, source: str, doc: str):
    """The dataclass of ``RunMetrics``'s fields measured by ``source`` (same names, types and
    metadata): what that source's function in ``metrics.analysis`` returns."""
    fields = [
        (f.name, f.type, dataclasses.field(default=None, metadata=f.metadata))
        for f in dataclasses.fields(RunMetrics)
        if f.metadata["source"] == source
    ]
    part = dataclasses.make_dataclass(name, fields, frozen=True, namespace={"__doc__": doc})
    part.__module__ = __name__
    return part


ImpactMetrics = _part(
    "ImpactMetrics", "impact", "``RunMetrics``' fields that ``analysis.impact_metrics`` measures."
)
ArmMetrics = _part(
    "ArmMetrics", "arm", "``RunMetrics``' fields that ``analysis.arm_metrics`` measures."
)
Objective1Metrics = _part(
    "Objective1Metrics",
    "objective1",
    "``RunMetrics``' fields that ``analysis.objective1_metrics`` measures.",
)


def values(record) -> dict:
    """``{field: value}`` of a record dataclass, shallow (what ``RunMetrics(**...)`` takes)."""
    return {f.name: getattr(record, f.name) for f in dataclasses.fields(record)}


@dataclass(frozen=True, slots=True)
class TrialRecord:
    """One line of ``trials.jsonl``: a campaign trial, its draws and its metrics (``status`` ok)
    or its error (``status`` failed). ``as_json`` gives the line's flat layout."""

    trial: int
    case: str
    overrides: list
    seed: list
    draw: TrialDraw
    status: str
    metrics: RunMetrics | None = None
    #: A few logged signals of an ok trial (``t``, ``height``, ``vn``, ``f_normal``) for the plots.
    trace: dict | None = None
    error: str | None = None
    traceback: str | None = None

    def __post_init__(self):
        if self.status not in ("ok", "failed") or (self.status == "ok") != (
            self.metrics is not None
        ):
            raise ValueError(f"TrialRecord: status {self.status!r} with metrics {self.metrics!r}")

    def as_json(self) -> dict:
        """``trial, case, overrides, seed``, the draw's fields, ``status``, then either the
        metrics' fields and ``trace`` or ``error`` and ``traceback``."""
        out = {"trial": self.trial, "case": self.case, "overrides": list(self.overrides)}
        out |= {"seed": self.seed, **dataclasses.asdict(self.draw), "status": self.status}
        if self.metrics is None:
            return out | {"error": self.error, "traceback": self.traceback}
        return out | dataclasses.asdict(self.metrics) | {"trace": self.trace}

    @classmethod
    def from_json(cls, data: dict) -> TrialRecord:
        """The record of a ``trials.jsonl`` line (``as_json``'s layout; a field a record of an
        older schema lacks is None)."""
        draw = TrialDraw(**{name: data.get(name) for name in _DRAW_NAMES})
        metrics = None
        if data["status"] == "ok":
            metrics = RunMetrics(**{name: data.get(name) for name in _METRIC_NAMES})
        return cls(
            trial=data["trial"],
            case=data["case"],
            overrides=list(data.get("overrides") or []),
            seed=data.get("seed"),
            draw=draw,
            status=data["status"],
            metrics=metrics,
            trace=data.get("trace"),
            error=data.get("error"),
            traceback=data.get("traceback"),
        )

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def value(self, key: str):
        """The field ``key`` of the draw or of the metrics (None for a failed trial's metrics)."""
        if key in _DRAW_KEYS:
            return getattr(self.draw, key)
        if key not in _METRIC_KEYS:
            raise KeyError(f"key = {key!r} is unknown: allowed a field of TrialDraw or RunMetrics")
        return None if self.metrics is None else getattr(self.metrics, key)


_DRAW_KEYS = frozenset(f.name for f in dataclasses.fields(TrialDraw))
_METRIC_KEYS = frozenset(f.name for f in dataclasses.fields(RunMetrics))


_DRAW_NAMES = tuple(f.name for f in dataclasses.fields(TrialDraw))
_METRIC_NAMES = tuple(f.name for f in dataclasses.fields(RunMetrics))


def read_records(path: Path, cases=None) -> list[TrialRecord]:
    """The trial records of ``trials.jsonl`` (a line that is not one is left out: see
    ``scan_records``, which reports it). ``cases``: the case names a record may hold
    (``registry.case_names()`` when None)."""
    if not path.exists():
        return []
    if cases is None:
        cases = registry.case_names()
    out = []
    with open(path) as f:  # line by line: a record's text and mapping are dropped as it is read
        for line in f:
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue
            if _is_record(record, cases):
                out.append(TrialRecord.from_json(record))
    return out


def scan_records(path: Path, cases=None) -> tuple[list[tuple[int, dict]], list[tuple[int, str]]]:
    """``([(line number, record)], [(line number, text)])``: the records of ``trials.jsonl`` as
    their JSON mappings, and the lines that are not one (garbage, a line cut short by a kill),
    numbered from 1."""
    if not path.exists():
        return [], []
    if cases is None:
        cases = registry.case_names()
    records, corrupt = [], []
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            record = None
        if _is_record(record, cases):
            records.append((number, record))
        else:
            corrupt.append((number, line))
    return records, corrupt


def _is_record(record, cases) -> bool:
    return (
        isinstance(record, dict)
        and isinstance(record.get("trial"), int)
        and record.get("case") in cases
        and record.get("status") in ("ok", "failed")
    )


@dataclass(frozen=True)
class LoopMetrics:
    """A hardware run's loop (``drake-contact hardware control``): its timing, what it received
    and what its safety bounds did. Latencies are wall-clock (s), from a status's receipt to the
    command that answers it leaving."""

    statuses: int | None = None  # fresh statuses received
    statuses_missed: int | None = None  # statuses the status times skip over
    statuses_stale: int | None = None  # statuses whose time was not after the last one's
    force_messages: int | None = None  # F/T messages received
    latency_median: float | None = None
    latency_p95: float | None = None
    latency_max: float | None = None
    step_limited: int | None = None  # commands the joint-step bound changed
    torque_limited: int | None = None  # commands the torque bound changed
    approach_steps: int | None = None  # commands of the approach move
    end_reason: str | None = None  # hardware.loop.END_REASONS
    message: str | None = None


@dataclass(frozen=True)
class HardwareRunRecord:
    """``metrics.json`` of a hardware run: the analysis of what the controller measured
    (``metrics``: the same analysis as a simulated run, its contacts counted on the F/T channel's
    samples, ``force_period`` apart, above ``force_floor`` N, against the surface the law believes
    in) and the loop's ``LoopMetrics``."""

    metrics: RunMetrics
    loop: LoopMetrics
    force_source: str
    force_period: float
    force_floor: float
    contacts_counted_at: str = "the F/T channel's samples"
