"""The reach map's figure: which starts of the box can do the whole task (``studies.reach``)."""

import numpy as np

from drake_contact.outputs.files import save_figure


def save_reach_plot(result, path) -> None:
    """``result`` is a ``studies.reach.ReachMap``. One panel per height of the grid: the starts (x, y) feasible (filled) or not (crossed,
    coloured by the phase that failed), with x^c, the slide's end and the arm's base axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    points = np.asarray(result.points)
    feasible = np.asarray(result.feasible)
    reasons = np.asarray(result.reasons)
    heights = result.axes[2]
    fig, axes = plt.subplots(1, len(heights), figsize=(3.6 * len(heights), 4.2), squeeze=False)
    colours = {"no IK": "tab:red", "too fast": "tab:orange", "joint limit": "tab:purple"}
    for ax, z in zip(axes[0], heights, strict=True):
        here = np.isclose(points[:, 2], z)
        ok = here & feasible
        ax.plot(points[ok, 0], points[ok, 1], "o", color="tab:green", ms=5, label="whole task")
        for why, colour in colours.items():
            bad = here & ~feasible & np.char.endswith(reasons.astype(str), why)
            if bad.any():
                ax.plot(points[bad, 0], points[bad, 1], "x", color=colour, ms=6, label=why)
        other = (
            here
            & ~feasible
            & ~np.any([np.char.endswith(reasons.astype(str), w) for w in colours], axis=0)
        )
        if other.any():
            ax.plot(points[other, 0], points[other, 1], "x", color="k", ms=6, label="other")
        x_c, x_e = result.contact_point, result.end_point
        ax.plot([x_c[0], x_e[0]], [x_c[1], x_e[1]], "-", color="tab:blue", lw=2, label="slide")
        ax.plot(*x_c[:2], "s", color="tab:blue", ms=6)
        ax.plot(0.0, 0.0, "k+", ms=10, label="base axis")
        share = ok.sum() / max(here.sum(), 1)
        ax.set_title(f"z = {z:.3f} m: {100 * share:.0f} % feasible")
        ax.set_xlabel("x (m)")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("y (m)")
    axes[0][-1].legend(fontsize=7, loc="best")
    fig.suptitle(
        f"{result.scenario}: the whole task from {100 * result.share:.1f} % of the start box "
        f"{result.centre} +- {result.half_widths} m"
    )
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
