"""A run's figures from its logs and metrics (matplotlib, no Drake): the paper's Fig. 2 and Fig. 4
views, the modulated run beside its baseline, a moving surface."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_contact import registry  # noqa: E402
from drake_contact.law import Phase  # noqa: E402
from drake_contact.outputs import files  # noqa: E402

#: The task's points as the plots mark them: scenario field, marker, label.
TASK_POINTS = (
    ("contact_point", "o", "x^c"),
    ("leave_point", "s", "x^l"),
    ("stop_point", "D", "x^s"),
)


def _normal(scenario):
    n = np.asarray(scenario.surface.normal, float)
    return n / np.linalg.norm(n)


def _label(scenario, law) -> str:
    if isinstance(law, bool):
        law = registry.LAW if law else "identity"
    return f"{scenario.name}: {registry.case_label(law)}"


def plot_trajectory(ax, logs, scenario, title=None):
    """The tool path with the surface, the transition region, x^c and x^l/x^s (Fig. 2)."""
    p = np.asarray(logs.p_WT)
    n = _normal(scenario)
    point = np.asarray(scenario.surface.point, float)
    if p.shape[1] == 2 and not registry.surface_shape(scenario.surface.shape).flat:
        angle = np.linspace(0.0, 2.0 * np.pi, 361)
        r = scenario.surface.radius
        circle = point + r * np.stack([np.cos(angle), np.sin(angle)], axis=1)
        ring = point + (r + scenario.modulation.rho) * np.stack([np.cos(angle), np.sin(angle)], 1)
        ax.plot(*circle.T, "k-", lw=2, label="surface")
        ax.fill(*np.vstack([ring, circle[::-1]]).T, color="tab:orange", alpha=0.15, label="Γ ≤ ρ")
    elif p.shape[1] == 2:
        u = np.array([n[1], -n[0]])  # the surface's tangent in the plane
        along = (p - point) @ u
        s = np.array([min(along.min(), -0.1) - 0.1, max(along.max(), 0.1) + 0.1])
        surface = point + np.outer(s, u)
        region = surface + scenario.modulation.rho * n
        ax.plot(*surface.T, "k-", lw=2, label="surface")
        ax.fill(
            *np.vstack([surface, region[::-1]]).T, color="tab:orange", alpha=0.15, label="Γ ≤ ρ"
        )
    if p.shape[1] == 2:
        ax.plot(p[:, 0], p[:, 1], "-", color="tab:blue", lw=1.5, label="tool")
        for key, marker, name in TASK_POINTS:
            value = getattr(scenario, key)
            if value is not None:
                ax.plot(*value, marker, color="tab:red", ms=7, label=name)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal", adjustable="datalim")
    else:
        # 3-D: the path seen along the surface (tangent distance) and across it (height).
        height = np.asarray(logs.xn)
        ax.plot(p[:, 0], height, "-", color="tab:blue", lw=1.5, label="tool height")
        ax.axhline(0.0, color="k", lw=2, label="surface")
        ax.axhspan(0.0, scenario.modulation.rho, color="tab:orange", alpha=0.15, label="Γ ≤ ρ")
        for key, marker, name in TASK_POINTS:
            value = getattr(scenario, key)
            if value is not None:
                ax.plot(value[0], 0.0, marker, color="tab:red", label=name)  # on the surface
        ax.set_xlabel("x [m]")
        ax.set_ylabel("height above the surface [m]")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title or "trajectory")


def plot_normal_velocity(ax, logs, scenario, title=None):
    """The normal velocity with delta marked, shaded where the law is in its transition region."""
    t = np.asarray(logs.t)
    vn = np.asarray(logs.vn)
    phase = np.asarray(logs.phase).astype(int)
    ax.plot(t, vn, color="tab:blue", lw=1.2, label="vn")
    ax.axhline(scenario.modulation.delta, color="tab:red", ls="--", lw=1, label="δ")
    ax.axhline(0.0, color="k", lw=0.5)
    inside = phase == Phase.TRANSITION
    if inside.any():
        ax.fill_between(
            t,
            0,
            1,
            where=inside,
            color="tab:orange",
            alpha=0.15,
            transform=ax.get_xaxis_transform(),
            label="transition",
        )
    _mark_departure(ax, logs)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("normal velocity [m/s]")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title or "normal velocity")


def plot_normal_velocity_vs_height(ax, logs, scenario, title=None):
    """Fig. 4 view: vn against the height above the surface, through the transition region."""
    height, vn = np.asarray(logs.xn), np.asarray(logs.vn)
    ax.plot(height, vn, color="tab:blue", lw=1.2)
    ax.axhline(scenario.modulation.delta, color="tab:red", ls="--", lw=1, label="δ")
    ax.axvline(scenario.modulation.rho, color="tab:orange", ls=":", lw=1, label="ρ")
    ax.axvline(0.0, color="k", lw=0.5)
    ax.set_xlim(min(-0.005, height.min()), max(scenario.modulation.rho * 1.5, 0.01))
    ax.set_xlabel("height above the surface [m]")
    ax.set_ylabel("normal velocity [m/s]")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title or "normal velocity through the transition")


def _mark_departure(ax, logs):
    phase = np.asarray(logs.phase).astype(int)
    departed = np.flatnonzero(phase == Phase.DEPARTED)
    if departed.size:
        ax.axvline(logs.t[departed[0]], color="tab:purple", ls=":", lw=1, label="departure")


def plot_normal_force(ax, logs, title=None):
    if logs.t_plant is not None:  # every plant step: hops shorter than a controller tick show
        ax.plot(logs.t_plant, logs.f_normal_plant, color="tab:green", lw=1.2,
                label="f_normal (plant step)")  # fmt: skip
    else:
        ax.plot(logs.t, logs.f_normal, color="tab:green", lw=1.2, label="f_normal")
    _mark_departure(ax, logs)
    ax.legend(loc="best", fontsize=8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("normal contact force [N]")
    ax.set_title(title or "contact force")


def surface_moves(logs) -> bool:
    pose = logs.surface_pose
    return pose is not None and np.ptp(pose, axis=0).max() > 1e-12


def plot_surface_motion(ax, logs, title=None):
    """The tool's and the surface point's world positions over time (a moving surface)."""
    t, p, pose = logs.t, np.asarray(logs.p_WT), np.asarray(logs.surface_pose)
    for i, axis in enumerate("xyz"[: p.shape[1]]):
        (line,) = ax.plot(t, p[:, i], lw=1.2, label=f"tool {axis}")
        ax.plot(t, pose[:, i], ls="--", lw=1.0, color=line.get_color(), label=f"surface {axis}")
    _mark_departure(ax, logs)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("world position [m]")
    ax.legend(loc="best", fontsize=7, ncol=2)
    ax.set_title(title or "tool and surface")


def save_run_plots(result, output_dir: Path) -> list[Path]:
    """``trajectory.png`` and ``normal.png`` (velocity, velocity vs height, force) of one run."""
    scenario, logs = result.scenario, result.logs
    label = _label(scenario, result.metrics.law)
    paths = []
    fig, ax = plt.subplots(figsize=(7, 4.5))
    plot_trajectory(ax, logs, scenario, title=label)
    paths.append(save_figure(fig, output_dir / "trajectory.png"))
    fig, axes = plt.subplots(3, 1, figsize=(7, 9))
    plot_normal_velocity(axes[0], logs, scenario, title=label)
    plot_normal_velocity_vs_height(axes[1], logs, scenario)
    plot_normal_force(axes[2], logs)
    paths.append(save_figure(fig, output_dir / "normal.png"))
    if surface_moves(logs):
        fig, axes = plt.subplots(2, 1, figsize=(7, 7))
        plot_surface_motion(axes[0], logs, title=label)
        plot_normal_velocity(axes[1], logs, scenario, "normal velocity relative to the surface")
        paths.append(save_figure(fig, output_dir / "surface_motion.png"))
    return paths


def save_comparison_plots(modulated, identity, output_dir: Path) -> list[Path]:
    """Side by side: the modulated run and M = I (trajectory, normal velocity, force)."""
    paths = []
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5))
    for ax, result in zip(axes, (modulated, identity), strict=True):
        plot_trajectory(
            ax, result.logs, result.scenario, _label(result.scenario, result.metrics.law)
        )
    paths.append(save_figure(fig, output_dir / "compare_trajectory.png"))
    fig, axes = plt.subplots(2, 2, figsize=(13, 7))
    for col, result in enumerate((modulated, identity)):
        label = _label(result.scenario, result.metrics.law)
        plot_normal_velocity(axes[0, col], result.logs, result.scenario, label)
        plot_normal_force(axes[1, col], result.logs, label)
    paths.append(save_figure(fig, output_dir / "compare_normal.png"))
    return paths


def plot_modes(axes, results: dict, time_window=None):
    """Normal velocity (``axes[0]``) and normal contact force (``axes[1]``) against time, one line
    per run of ``results`` (label -> ``RunResult``), e.g. the paper's law and the held contact.

    The force is the plant-rate one (``f_normal_plant``) where the logs have it. ``time_window``
    ``(t0, t1)`` limits the x axis (a touch and a slide are seconds apart from a long approach)."""
    first = next(iter(results.values()))
    axes[0].axhline(first.scenario.modulation.delta, color="tab:red", ls="--", lw=1, label="δ")
    for ax in axes:
        ax.axhline(0.0, color="k", lw=0.5)
    for label, result in results.items():
        logs = result.logs
        (line,) = axes[0].plot(logs.t, logs.vn, lw=1.2, label=label)
        t_f, f = (
            (logs.t_plant, logs.f_normal_plant)
            if logs.t_plant is not None
            else (
                logs.t,
                logs.f_normal,
            )
        )
        axes[1].plot(t_f, f, lw=1.0, color=line.get_color(), label=label)
        F_d = getattr(result.scenario.modulation, "contact_force", 0.0)
        if F_d > 0.0:
            axes[1].axhline(F_d, color=line.get_color(), ls=":", lw=1, label=f"F_d = {F_d:g} N")
    # The creep near delta is the point; the approach and the lift-off run off this scale.
    delta = first.scenario.modulation.delta
    axes[0].set_ylim(3.0 * delta, -2.0 * delta)
    axes[0].set_ylabel("normal velocity [m/s]")
    axes[1].set_ylabel("normal contact force [N]")
    for ax in axes:
        ax.set_xlabel("t [s]")
        ax.legend(loc="best", fontsize=8)
        if time_window is not None:
            ax.set_xlim(*time_window)
    axes[0].set_title(f"{first.scenario.name}: normal velocity")
    axes[1].set_title(f"{first.scenario.name}: normal contact force")


def save_modes_plot(results: dict, path: Path, time_window=None) -> Path:
    """``plot_modes`` in one figure, saved to ``path``."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    plot_modes(axes, results, time_window)
    return save_figure(fig, Path(path))


def save_figure(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    files.save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path
