"""Table I in Markdown (``table.md``): a campaign's cases beside the paper's values."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from drake_contact import registry
from drake_contact.metrics.assessment import PAPER, TABLE_ROWS, summarize


def _pm(stats, key="mean", digits=3, absolute=False) -> str:
    if stats is None:
        return "-"
    mean, std = np.asarray(stats["mean"]), np.asarray(stats["std"])
    if absolute:
        mean = np.abs(mean)
    if mean.ndim == 0:
        return f"{mean:.{digits}g} ± {std:.{digits}g}"
    inner = ", ".join(f"{m:.{digits}g} ± {s:.{digits}g}" for m, s in zip(mean, std, strict=True))
    return f"[{inner}]"


def table_markdown(name: str, summary: dict, delta: float | None = None) -> str:
    """Table I's rows for our cases, with the paper's column beside them."""
    paper = PAPER.get(name, {})
    cases = list(summary)
    header = "| | " + " | ".join(_case_title(c) for c in cases) + " | paper |"
    lines = [f"### {name}", "", header, "|---" * (len(cases) + 2) + "|"]
    for label, key, absolute in TABLE_ROWS:
        if key not in paper and all(_blank(summary[c].get(key)) for c in cases):
            continue
        ours = [_pm(summary[c].get(key), absolute=absolute) for c in cases]
        ref = paper.get(key)
        ref_text = (
            ref if isinstance(ref, str) else ("-" if ref is None else f"{ref[0]:g} ± {ref[1]:g}")
        )
        lines.append(f"| {label} | " + " | ".join(ours) + f" | {ref_text} |")
    stable = [
        "-" if summary[c]["stable_fraction"] is None else
        f"{summary[c]['stable']}/{summary[c]['N'] - summary[c]['failures']}"
        for c in cases
    ]  # fmt: skip
    for i, c in enumerate(cases):
        flagged = summary[c].get("stable_arm_not_followed", 0)
        if flagged:
            stable[i] += f" ({flagged} with the arm not following)"
    lines.append("| Stable contacts | " + " | ".join(stable) + f" | {'30/30' if paper else '-'} |")
    followed = [
        f"{summary[c].get('arm_not_followed', 0)} ({summary[c].get('ik_limited_trials', 0)} with "
        "ticks at a joint limit)"
        for c in cases
    ]
    lines.append("| Arm could not follow (tracking error > \\|δ\\| h / 2) | "
                 + " | ".join(followed) + " | - |")  # fmt: skip
    violations = [
        f"{summary[c].get('objective1_violations', 0)}/{summary[c].get('objective1_checked', 0)}"
        for c in cases
    ]
    lines.append("| Entries violating Objective 1's condition (Eq 26) | "
                 + " | ".join(violations) + " | - |")  # fmt: skip
    failures = [str(summary[c]["failures"]) for c in cases]
    lines.append("| Failed trials | " + " | ".join(failures) + " | - |")
    if delta is not None:
        lines += [
            "",
            f"δ = {delta} m/s; our velocities are magnitudes of the signed normal velocity.",
        ]
    return "\n".join(lines) + "\n"


def _blank(stats) -> bool:
    """No value, or a quantity that was zero in every trial (e.g. eta for a known surface)."""
    return stats is None or (not np.any(stats["mean"]) and not np.any(stats["std"]))


def _case_title(case: str) -> str:
    return f"{registry.case_label(case)} (ours)"


def write_assessment(records: list[dict], name: str, output_dir: Path, delta=None) -> dict:
    """The summary of ``records`` (``metrics.assessment.summarize``) in ``assessment.json`` and its
    Table I in ``table.md``; returns the summary."""
    summary = summarize(records)
    (output_dir / "assessment.json").write_text(json.dumps(summary, indent=2) + "\n")
    (output_dir / "table.md").write_text(table_markdown(name, summary, delta))
    return summary
