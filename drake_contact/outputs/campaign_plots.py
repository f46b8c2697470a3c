"""A campaign's and a stability map's figures from their trial records (matplotlib, no Drake)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_contact import registry  # noqa: E402
from drake_contact.metrics.records import TrialRecord  # noqa: E402
from drake_contact.outputs.run_plots import save_figure  # noqa: E402


def _style(case):
    """A case's colour and label, from its registry entry."""
    return registry.case_color(case), registry.case_label(case)


#: Up to this many trials a case, the impacts plot has a bar per trial; beyond, a histogram.
BARS_PER_TRIAL = 200


def _ok(records, case):
    return [r for r in records if r.case == case and r.ok]


def save_campaign_plots(records: list[TrialRecord], scenario, output_dir: Path) -> list[Path]:
    """Histogram of pre-contact vn (delta marked), all vn traces (Fig. 4), impacts per trial, and,
    when the surface offset varies, contact error and impact velocity against eta."""
    cases = [c for c in registry.case_names() if _ok(records, c)]
    if not cases:  # every trial failed: the records say why, there is nothing to plot
        return []
    plots = [
        (_pre_contact_velocity, "pre_contact_velocity.png"),
        (_normal_velocity_traces, "normal_velocity_traces.png"),
        (_impacts_per_trial, "impacts_per_trial.png"),
    ]
    if scenario.surface_offset_range is not None:
        plots.append((_versus_surface_offset, "versus_surface_offset.png"))
    return [save_figure(plot(records, cases, scenario), output_dir / name) for plot, name in plots]


def _pre_contact_velocity(records, cases, scenario):
    delta = scenario.modulation.delta
    fig, ax = plt.subplots(figsize=(7, 4))
    values = [np.array([r.metrics.pre_contact_velocity for r in _ok(records, c)
                        if r.metrics.pre_contact_velocity is not None]) for c in cases]  # fmt: skip
    finite = np.concatenate([v for v in values if v.size] or [np.zeros(1)])
    bins = np.linspace(min(finite.min(), delta) * 1.1, max(finite.max(), 0.0) + 1e-3, 40)
    for case, v in zip(cases, values, strict=True):
        color, label = _style(case)
        ax.hist(v, bins=bins, color=color, alpha=0.6, label=f"{label} (N={v.size})")
    ax.axvline(delta, color="k", ls="--", label="δ")
    ax.set_xlabel("pre-contact normal velocity [m/s]")
    ax.set_ylabel("trials")
    ax.legend(fontsize=8)
    return fig


def _normal_velocity_traces(records, cases, scenario):
    fig, axes = plt.subplots(1, len(cases), figsize=(6.5 * len(cases), 4.5), squeeze=False)
    for ax, case in zip(axes[0], cases, strict=True):
        color, label = _style(case)
        for r in _ok(records, case):
            trace = r.trace
            if trace:
                ax.plot(trace["height"], trace["vn"], color=color, alpha=0.35, lw=0.8)
        ax.axhline(scenario.modulation.delta, color="k", ls="--", lw=1, label="δ")
        ax.axvline(scenario.modulation.rho, color="tab:orange", ls=":", lw=1, label="ρ")
        ax.set_xlim(-0.005, scenario.modulation.rho * 1.5)
        ax.set_xlabel("height above the believed surface [m]")
        ax.set_ylabel("normal velocity [m/s]")
        ax.set_title(f"{label}: every trial")
        ax.legend(fontsize=8)
    return fig


def _impacts_per_trial(records, cases, scenario):
    fig, ax = plt.subplots(figsize=(7, 3.5))
    width = 0.8 / max(len(cases), 1)
    many = max(len(_ok(records, c)) for c in cases) > BARS_PER_TRIAL
    for k, case in enumerate(cases):
        color, label = _style(case)
        rs = _ok(records, case)
        impacts = np.array([r.metrics.impacts for r in rs], dtype=float)
        if many:  # too many trials for a bar each: how many trials had each count
            counts = np.bincount(impacts[np.isfinite(impacts)].astype(int))
            ax.bar(np.arange(counts.size) + k * width, counts, width=width, color=color,
                   label=f"{label} (N={len(rs)})")  # fmt: skip
        else:
            ax.bar([r.trial + k * width for r in rs], impacts, width=width, color=color,
                   label=label)  # fmt: skip
    ax.set_xlabel("impacts in a trial" if many else "trial")
    ax.set_ylabel("trials" if many else "impacts")
    ax.legend(fontsize=8)
    return fig


def _versus_surface_offset(records, cases, scenario):
    """Both signs of eta (issue 12 item 7): the touch (contact error, touch speed, time to
    contact) against eta, the trials that never touched marked at the run's end."""
    fig, axes = plt.subplots(1, 3, figsize=(17, 4))
    for case in cases:
        _plot_against_eta(axes, _ok(records, case), case, scenario)
    axes[0].set_ylabel("contact error, along the true surface [m]")
    axes[1].axhline(scenario.modulation.delta, color="k", ls="--", label="δ")
    axes[1].set_ylabel("pre-contact normal velocity [m/s]")
    axes[2].set_ylabel("time to contact [s]")
    depth = scenario.modulation.approach_depth
    for ax in axes:
        ax.set_xlabel("η: true surface above the believed one [m]")
        if depth > 0.0:
            ax.axvline(-depth, color="tab:gray", ls=":", lw=1, label="η = -approach_depth")
        ax.legend(fontsize=8)
    return fig


def _plot_against_eta(axes, records, case, scenario) -> None:
    """One case's trials on the three axes of ``_versus_surface_offset``."""
    color, label = _style(case)
    rs = [r for r in records if r.metrics.contact_error is not None]
    eta = [r.draw.surface_offset for r in rs]
    # Along the true surface: x^c projected onto it (where a touch can be).
    errors = [
        r.metrics.contact_error if r.metrics.contact_error_true is None
        else r.metrics.contact_error_true
        for r in rs
    ]  # fmt: skip
    axes[0].plot(eta, errors, "o", color=color, label=label)
    axes[1].plot(eta, [r.metrics.pre_contact_velocity for r in rs], "o", color=color, label=label)
    timed = [r for r in rs if r.metrics.time_to_contact is not None]
    bound = [r for r in timed if r.metrics.touch_time_bound is not None and r.metrics.modulated]
    if bound:
        axes[2].plot(
            [r.draw.surface_offset for r in bound],
            [r.metrics.touch_time_bound for r in bound],
            "_", color="k", ms=12, label="the law's least time (touch_time_bound)",
        )  # fmt: skip
    axes[2].plot(
        [r.draw.surface_offset for r in timed],
        [r.metrics.time_to_contact for r in timed],
        "o",
        color=color,
        label=label,
    )
    missed = [r.draw.surface_offset for r in records if r.metrics.contact_error is None]
    if missed:
        axes[2].plot(
            missed,
            [scenario.duration] * len(missed),
            "x",
            color=color,
            ms=9,
            label=f"{label}: not touched in {scenario.duration:g} s",
        )


# -- stability maps -----------------------------------------------------------------------------


def save_map_plots(result, output_dir: Path) -> list[Path]:
    """Heat maps of stable fraction, peak force and impacts: one row per law, one panel per delta;
    x the dissipation (labelled with its COR), y the nominal time scale (labelled with the
    unmodulated entry speed). ``result``: a ``studies.maps.StabilityMap``."""
    grid = result.grid
    laws = [registry.LAW, result.baseline]
    cells = {(c.dissipation, c.delta, c.time_scale): c for c in result.cells}
    paths = []
    for metric, cmap, label in (
        ("stable_fraction", "RdYlGn", "stable fraction"),
        ("touched_fraction", "Blues", "touched within the run"),
        ("peak_normal_force", "viridis", "peak normal force [N]"),
        ("impacts", "magma_r", "impacts"),
    ):
        fig, axes = plt.subplots(
            len(laws), len(grid["delta"]), figsize=(4.2 * len(grid["delta"]), 3.6 * len(laws)),
            squeeze=False,
        )  # fmt: skip
        values = [
            cells[(d, delta, c)].cases[law][metric]
            for law in laws for d in grid["dissipation"] for delta in grid["delta"]
            for c in grid["time_scale"]
        ]  # fmt: skip
        finite = [v for v in values if v is not None]
        fraction = metric.endswith("_fraction")
        vmin, vmax = (0.0, 1.0) if fraction else (0.0, max(finite or [1.0]))
        for row, law in enumerate(laws):
            for col, delta in enumerate(grid["delta"]):
                ax = axes[row, col]
                image = np.array(
                    [[_nan(cells[(d, delta, c)].cases[law][metric]) for d in grid["dissipation"]]
                     for c in grid["time_scale"]]
                )  # fmt: skip
                mesh = ax.imshow(
                    image, origin="lower", cmap=cmap, vmin=vmin, vmax=vmax, aspect="auto"
                )
                for (i, j), value in np.ndenumerate(image):
                    if np.isfinite(value):
                        ax.text(j, i, f"{value:.2g}", ha="center", va="center", fontsize=8)
                cors = [cells[(d, delta, grid["time_scale"][0])].cor for d in grid["dissipation"]]
                ax.set_xticks(range(len(grid["dissipation"])))
                ax.set_xticklabels(
                    [f"d={d:g}\nCOR={'?' if e is None else f'{e:.2f}'}"
                     for d, e in zip(grid["dissipation"], cors, strict=True)], fontsize=7
                )  # fmt: skip
                speeds = [
                    cells[(grid["dissipation"][0], delta, c)].impact_speed
                    for c in grid["time_scale"]
                ]
                ax.set_yticks(range(len(grid["time_scale"])))
                ax.set_yticklabels(
                    [f"c={c:g}\n{'?' if s is None else f'{s:.2f} m/s'}"
                     for c, s in zip(grid["time_scale"], speeds, strict=True)], fontsize=7
                )  # fmt: skip
                ax.set_title(f"{registry.case_label(law)}, δ = {delta:g} m/s", fontsize=9)
                fig.colorbar(mesh, ax=ax, label=label)
        paths.append(save_figure(fig, output_dir / f"map_{metric}.png"))
    return paths


def _nan(value):
    return np.nan if value is None else value
