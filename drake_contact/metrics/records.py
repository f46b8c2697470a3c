"""The schema of a run's metrics and of a campaign trial's draws, declared once (plain Python).

``RunMetrics`` is what ``metrics.json`` holds and what every ``trials.jsonl`` record carries, in
field order; ``TrialDraw`` is what a campaign drew for a trial beside them. Each field's
``metadata`` says its unit, its label in Table I (``row`` orders the table), whether the
assessment summarises it (``"scalar"`` as mean +- std, ``"vector"`` per axis) and its convergence
floor: the scale below which a change is measured against that scale instead of the value (a
0.6 mm error changing by 0.1 mm is not 17 %). ``analysis.METRIC_KEYS``,
``assessment.SCALAR_METRICS`` / ``VECTOR_METRICS`` / its rows and ``run.CONVERGENCE_METRICS`` are
derived from here. The meaning of each metric is documented in ``metrics.analysis``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass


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
):
    """A field of a record (None until measured). ``absolute``: Table I shows its magnitude;
    ``in_map``: the stability map averages it per cell; ``source``: the function that measures
    it (``impact``, ``arm``, ``objective1`` or ``run``)."""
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
        },
    )


S, V = "scalar", "vector"


@dataclass(frozen=True)
class RunMetrics:
    """One run's metrics (``metrics.json``), in this order."""

    scenario: str | None = metric(source="run")
    modulated: bool | None = metric(source="run")
    law: str | None = metric(source="run")
    impacts: int | None = metric(
        in_map=True, summary=S, label="Impacts per trial", row=9, convergence=1.0
    )
    stable: bool | None = metric()
    hops: int | None = metric(summary=S, label="Hops per trial", row=10, convergence=1.0)
    hop_max_rise: float | None = metric(unit="m", summary=S, label="Highest hop [m]", row=11)
    time_to_contact: float | None = metric(
        unit="s", summary=S, label="Time to contact [s]", row=7, convergence=0.1
    )
    pre_contact_velocity: float | None = metric(
        in_map=True,
        unit="m/s",
        summary=S,
        label="Pre-contact velocity, \\|vn\\| [m/s]",
        row=5,
        absolute=True,
        convergence=1e-3,
    )
    pre_transition_velocity: float | None = metric(
        in_map=True,
        unit="m/s",
        summary=S,
        label="Pre-transition velocity, \\|vn\\| [m/s]",
        row=6,
        absolute=True,
        convergence=1e-3,
    )
    peak_normal_force: float | None = metric(
        in_map=True, unit="N", summary=S, label="Peak normal force [N]", row=8, convergence=0.1
    )
    slide_contact_fraction: float | None = metric(
        summary=S, label="Slide steps in contact", row=12, convergence=0.01
    )
    slide_force_mean: float | None = metric(
        unit="N", summary=S, label="Slide force, mean [N]", row=13, convergence=0.1
    )
    slide_force_min: float | None = metric(
        unit="N", summary=S, label="Slide force, min [N]", row=14, convergence=0.1
    )
    slide_force_max: float | None = metric(
        unit="N", summary=S, label="Slide force, max [N]", row=15, convergence=0.1
    )
    contact_point: list | None = metric(unit="m", summary=V)
    contact_error: float | None = metric(
        unit="m", summary=S, label="Contact error [m]", row=2, convergence=1e-3
    )
    liftoff_point: list | None = metric(unit="m", summary=V)
    liftoff_error: float | None = metric(unit="m", summary=S)
    leave_point: list | None = metric(unit="m", summary=V)
    leave_error: float | None = metric(
        unit="m",
        summary=S,
        label="Leaving error (physical lift-off) [m]",
        row=3,
        convergence=1e-3,
    )
    departure_switch_point: list | None = metric(unit="m", summary=V)
    stop_point: list | None = metric(unit="m", summary=V)
    stop_error: float | None = metric(
        unit="m", summary=S, label="Stopping error [m]", row=4, convergence=1e-3
    )
    ik_limited_fraction: float | None = metric(
        summary=S, label="Ticks at a joint limit (DiffIK)", row=16, source="arm"
    )
    max_tracking_error: float | None = metric(
        unit="m", summary=S, label="Max tracking error [m]", row=17, source="arm"
    )
    tracking_error_bound: float | None = metric(unit="m", source="arm")
    arm_followed: bool | None = metric(source="arm")
    entry_state: list | None = metric(unit="[m, m/s]", source="objective1")
    objective1_condition: bool | None = metric(source="objective1")
    objective1_margin: float | None = metric(
        unit="m", summary=S, label="Eq 26 margin at entry [m]", row=18, source="objective1"
    )
    sim_time: float | None = metric(unit="s", source="run")
    wall_time: float | None = metric(unit="s", summary=S, source="run")
    realtime_factor: float | None = metric(summary=S, source="run")


@dataclass(frozen=True)
class TrialDraw:
    """What a campaign drew for one trial, written beside its metrics in ``trials.jsonl``."""

    initial_position: list | None = metric(
        unit="m", summary=V, label="Initial position [m]", row=0, source="campaign"
    )
    surface_offset: float | None = metric(
        unit="m", summary=S, label="η (surface offset) [m]", row=1, source="campaign"
    )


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


@dataclass(frozen=True)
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
