"""The held contact at several preloads: each scenario run at each ``modulation.contact_force``,
with the force it held, where it lifted off or stopped, and how it touched (``drake-contact
forces``; ``forces.json`` and ``table.md``)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

from drake_contact import checks as _v
from drake_contact.metrics.analysis import held_force


@dataclass(frozen=True)
class HeldRun:
    """One run of a preload sweep (SI units; the held force over the plant steps from 0.2 s after
    the touch to the departure switch, ``metrics.analysis.held_force``)."""

    scenario: str
    contact_force: float  # N, F_d
    impacts: int
    hops: int
    stable: bool
    pre_contact_velocity: float | None  # m/s
    delta: float  # m/s
    held_force_min: float | None  # N
    held_force_mean: float | None  # N
    held_force_max: float | None  # N
    liftoff_error: float | None  # m
    stop_error: float | None  # m
    stopped: bool | None
    force_gain: float  # m/s^2 per N, the row's g at F_d (designed at each preload)
    peak_normal_force: float | None  # N, the largest from the touch to the departure switch


def sweep_forces(scenarios, forces, *, overrides=(), before=None) -> list[HeldRun]:
    """Runs every scenario of ``scenarios`` at every preload of ``forces`` (N, > 0); ``before()``
    is called once every set-up is checked, before the first run (the CLI claims its folder)."""
    from drake_contact.run import RunScenario
    from drake_contact.scenario import load_setup

    forces = [_v.positive("--forces", f) for f in forces]
    # Every setup is resolved (validated) before the first run starts.
    setups = [
        load_setup(name, overrides=[f"modulation.contact_force={force}", *overrides])
        for name in scenarios
        for force in forces
    ]
    if before is not None:
        before()
    runs = []
    for setup in setups:
        result = RunScenario(setup)
        m, p = result.metrics, setup.scenario.modulation
        held = held_force(result.logs, contact_force=p.contact_force)
        runs.append(
            HeldRun(
                scenario=setup.scenario.name,
                contact_force=p.contact_force,
                impacts=m.impacts,
                hops=m.hops,
                stable=m.stable,
                pre_contact_velocity=m.pre_contact_velocity,
                delta=p.delta,
                held_force_min=None if held is None else held.min,
                held_force_mean=None if held is None else held.mean,
                held_force_max=None if held is None else held.max,
                liftoff_error=m.liftoff_error,
                stop_error=m.stop_error,
                stopped=m.stopped,
                force_gain=p.force_gain,
                peak_normal_force=m.peak_normal_force,
            )
        )
    return runs


def _mm(x):
    return "-" if x is None else f"{1e3 * x:.2f}"


def forces_markdown(runs: list[HeldRun]) -> str:
    """The sweep as a Markdown table: one row a run."""
    lines = [
        "| scenario | F_d [N] | impacts, hops | touch \\|vn\\|/\\|δ\\| | held force min / mean / max "
        "[N] | held within F_d ± 20 % | peak force / F_d | lift-off / stop error [mm] | g [m/s²/N] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        touch = (
            "-"
            if r.pre_contact_velocity is None
            else f"{abs(r.pre_contact_velocity / r.delta):.2f}"
        )
        if r.held_force_min is None:
            held, within = "-", "-"
        else:
            held = f"{r.held_force_min:.3g} / {r.held_force_mean:.3g} / {r.held_force_max:.3g}"
            lo, hi = 0.8 * r.contact_force, 1.2 * r.contact_force
            within = "yes" if lo <= r.held_force_min and r.held_force_max <= hi else "no"
        error = _mm(r.liftoff_error) if r.stop_error is None else f"stop {_mm(r.stop_error)}"
        peak = (
            "-" if r.peak_normal_force is None else f"{r.peak_normal_force / r.contact_force:.2f}"
        )
        lines.append(
            f"| {r.scenario} | {r.contact_force:g} | {r.impacts}, {r.hops} | {touch} | {held} | "
            f"{within} | {peak} | {error} | {r.force_gain:.4g} |"
        )
    return "\n".join(lines) + "\n"


def write_forces(runs: list[HeldRun], out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    from drake_contact.outputs.files import write_json, write_text

    write_json(out / "forces.json", [asdict(r) for r in runs])
    write_text(out / "table.md", forces_markdown(runs))
