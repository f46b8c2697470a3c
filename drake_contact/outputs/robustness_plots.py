"""The robustness grid's heat maps: held, hops, held force error and position error per cell."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from drake_contact.outputs.files import save_figure

#: (key, title, colour map, value of a cell): what each heat map shows.
MAPS = (
    (
        "held",
        "held (1) or not (0)",
        "RdYlGn",
        lambda c: None if c["held"] is None else float(c["held"]),
    ),
    ("hops", "hops", "magma_r", lambda c: c.get("hops")),
    (
        "held_force_error",
        "held force error, max |F / F_d - 1| over the held contact",
        "magma_r",
        lambda c: c.get("held_force_error"),
    ),
    (
        "position_error",
        "position error [mm]",
        "magma_r",
        lambda c: None if c.get("position_error") is None else c["position_error"] * 1e3,
    ),
)


def _axes(cells):
    rows = sorted({(c["force"], c["modulus"]) for c in cells})
    cols = sorted({(c["solver"], c["dissipation"], c["noise"], c["delay"]) for c in cells})
    return rows, cols


def save_robustness_plots(result: dict, out: Path) -> list[Path]:
    """One heat map a quantity (``robustness_<key>.png``): rows preload x modulus, columns
    solver x dissipation x sensor; a refused cell is hatched, a cell not run is blank."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cells = result["cells"]
    rows, cols = _axes(cells)
    index = {
        ((c["force"], c["modulus"]), (c["solver"], c["dissipation"], c["noise"], c["delay"])): c
        for c in cells
    }
    paths = []
    for key, title, cmap, value in MAPS:
        grid = np.full((len(rows), len(cols)), np.nan)
        refused = np.zeros_like(grid, dtype=bool)
        for i, r in enumerate(rows):
            for j, k in enumerate(cols):
                c = index.get((r, k))
                if c is None:
                    continue
                refused[i, j] = c["refused"] is not None
                v = value(c)
                if v is not None:
                    grid[i, j] = v
        fig, ax = plt.subplots(figsize=(1.2 + 0.75 * len(cols), 1.0 + 0.45 * len(rows)))
        image = ax.imshow(grid, cmap=cmap, aspect="auto")
        for i, j in zip(*np.nonzero(refused), strict=True):
            ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, hatch="xx"))
        for i in range(len(rows)):
            for j in range(len(cols)):
                if np.isfinite(grid[i, j]):
                    ax.text(j, i, f"{grid[i, j]:.2g}", ha="center", va="center", fontsize=7)
        ax.set_yticks(range(len(rows)), [f"{F:g} N, {E:.0e} Pa" for F, E in rows], fontsize=7)
        ax.set_xticks(
            range(len(cols)),
            [f"{s}\nd={d:g}\n{n:g} N, {t * 1e3:g} ms" for s, d, n, t in cols],
            fontsize=6,
        )
        ax.set_title(f"{result['scenario']}: {title}", fontsize=9)
        fig.colorbar(image, ax=ax, fraction=0.04)
        fig.tight_layout()
        path = out / f"robustness_{key}.png"
        save_figure(fig, path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths
