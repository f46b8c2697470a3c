"""Table I in Markdown (``table.md``): a campaign's cases beside the paper's values (the row of
``scenario.paper.PAPER`` its scenario names), and ``assessment.json``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from drake_contact import registry
from drake_contact.metrics.assessment import TABLE_ROWS, CaseSummary, summarize
from drake_contact.metrics.records import TrialRecord
from drake_contact.outputs.files import write_json, write_text
from drake_contact.scenario.paper import PAPER


def _pm(stats, digits=3, absolute=False) -> str:
    if stats is None:
        return "-"
    mean, std = np.asarray(stats.mean), np.asarray(stats.std)
    if absolute:
        mean = np.abs(mean)
    if mean.ndim == 0:
        return f"{mean:.{digits}g} ± {std:.{digits}g}"
    inner = ", ".join(f"{m:.{digits}g} ± {s:.{digits}g}" for m, s in zip(mean, std, strict=True))
    return f"[{inner}]"


def _paper_text(value) -> str:
    if value is None:
        return "-"
    return value if isinstance(value, str) else f"{value[0]:g} ± {value[1]:g}"


def table_markdown(scenario, summary: dict[str, CaseSummary]) -> str:
    """Table I's rows for our cases of a campaign of ``scenario``, with the paper's column beside
    them (the row ``scenario.paper`` names: none when the paper has no such task)."""
    paper = None if scenario.paper is None else PAPER[scenario.paper]
    cases = list(summary)
    header = "| | " + " | ".join(_case_title(c) for c in cases) + " | paper |"
    lines = [f"### {scenario.name}", "", header, "|---" * (len(cases) + 2) + "|"]
    for label, key, absolute in TABLE_ROWS:
        ref = getattr(paper, key, None)
        if ref is None and all(_blank(summary[c].stats.get(key)) for c in cases):
            continue
        ours = [_pm(summary[c].stats.get(key), absolute=absolute) for c in cases]
        lines.append(f"| {label} | " + " | ".join(ours) + f" | {_paper_text(ref)} |")
    stable = [
        "-" if summary[c].stable_fraction is None else
        f"{summary[c].stable}/{summary[c].trials - summary[c].failures}"
        for c in cases
    ]  # fmt: skip
    for i, c in enumerate(cases):
        flagged = summary[c].stable_arm_not_followed
        if flagged:
            stable[i] += f" ({flagged} with the arm not following)"
    paper_stable = "-" if paper is None else paper.stable_contacts
    lines.append("| Stable contacts | " + " | ".join(stable) + f" | {paper_stable} |")
    followed = [
        f"{summary[c].arm_not_followed} ({summary[c].ik_limited_trials} with "
        "ticks at a joint limit)"
        for c in cases
    ]
    lines.append("| Arm could not follow (tracking error > \\|δ\\| h / 2) | "
                 + " | ".join(followed) + " | - |")  # fmt: skip
    violations = [
        f"{summary[c].objective1_violations}/{summary[c].objective1_checked}" for c in cases
    ]
    lines.append("| Entries violating Objective 1's condition (Eq 26) | "
                 + " | ".join(violations) + " | - |")  # fmt: skip
    failures = [str(summary[c].failures) for c in cases]
    lines.append("| Failed trials | " + " | ".join(failures) + " | - |")
    delta = scenario.modulation.delta
    lines += ["", f"δ = {delta} m/s; our velocities are magnitudes of the signed normal velocity."]
    return "\n".join(lines) + "\n"


def _blank(stats) -> bool:
    """No value, or a quantity that was zero in every trial (e.g. eta for a known surface)."""
    return stats is None or (not np.any(stats.mean) and not np.any(stats.std))


def _case_title(case: str) -> str:
    return f"{registry.case_label(case)} (ours)"


def write_assessment(
    trials: list[TrialRecord], scenario, output_dir: Path
) -> dict[str, CaseSummary]:
    """The summary of ``trials`` (``metrics.assessment.summarize``) in ``assessment.json`` and its
    Table I (``table_markdown``) in ``table.md``; returns the summary."""
    summary = summarize(trials)
    layout = {case: s.as_json() for case, s in summary.items()}
    write_json(output_dir / "assessment.json", layout)
    write_text(output_dir / "table.md", table_markdown(scenario, summary))
    return summary
