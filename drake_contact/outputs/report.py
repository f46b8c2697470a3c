"""``report.html``: one self-contained page for a campaign folder (``assess`` or ``map``).

A pure function of the folder's files: ``scenario.yaml``, ``command.txt``, ``campaign.json``,
``trials.jsonl``, ``table.md`` (assess) or ``map.json`` (map), every ``*.png`` (inlined as base64)
and the replays under ``replays/`` (linked, relative: a replay is a 2 MB page of its own). No
script, no stylesheet or font from the network: the page opens offline.

``WriteTrialReplays`` reruns the worst trials of the law (a trial is a function of its record
and the campaign's scenario, so the rerun is the recorded trial) with Meshcat and writes their
replays.
"""

from __future__ import annotations

import base64
import dataclasses
import html
import json
import math
import re
from pathlib import Path

from drake_contact import registry
from drake_contact.metrics import records as _records
from drake_contact.metrics.records import TrialRecord, read_records
from drake_contact.outputs.files import write_text
from drake_contact.studies.trials import TrialSpec, trial_setup

#: The metric columns of the trial tables, ``{metric: (title, format)}`` (after the trial and
#: its case; ``metrics.records.columns``).
TRIAL_COLUMNS = _records.columns()

#: Metrics a trial's rerun for its replay must reproduce exactly (the simulation is deterministic):
#: all but the wall-clock ones.
REPLAY_CHECKED = _records.reproduced()

STYLE = """
body { font-family: sans-serif; margin: 2em auto; padding: 0 1em; max-width: 1100px; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; }
th { background: #eee; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
img { max-width: 100%; display: block; margin: 0.5em 0 1.5em; border: 1px solid #ddd; }
.bad { background: #fde2e2; }
"""


#: The most rows a table of trials shows (a page stays small at any campaign's size); the
#: campaign's ``trials.jsonl`` holds every record.
TABLE_ROWS = 500


def worst_trials(records: list[TrialRecord], n: int, case: str = registry.LAW) -> list[TrialRecord]:
    """The ``n`` worst finished trials of ``case``: unstable first, then most impacts, then the
    largest peak normal force."""
    ok = [r for r in records if r.case == case and r.ok]

    def badness(r):
        m = r.metrics
        return (bool(m.stable), -m.impacts, -(m.peak_normal_force or 0.0))

    ok.sort(key=badness)
    return ok[: max(n, 0)]


def replay_name(record: TrialRecord) -> str:
    return f"trial_{record.trial:03d}_{record.case}.html"


def record_spec(record: TrialRecord, scenario_yaml: str) -> TrialSpec:
    """The ``TrialSpec`` that produced ``record`` in a campaign of ``scenario_yaml``."""
    return TrialSpec(
        index=record.trial,
        case=record.case,
        seed=list(record.seed),
        initial_position=list(record.draw.initial_position),
        surface_offset=record.draw.surface_offset,
        scenario_yaml=scenario_yaml,
        overrides=tuple(record.overrides or ()),
    )


def _same(a, b) -> bool:
    """Equal, NaN equal to NaN (a JSON round trip keeps both)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def WriteTrialReplays(folder: Path, records: list[TrialRecord], n: int) -> list[Path]:
    """Reruns the ``n`` worst trials of the law with Meshcat; writes ``replays/trial_*.html``."""
    from pydrake.geometry import StartMeshcat

    from drake_contact.outputs.replay import WriteReplay
    from drake_contact.run import RunScenario

    chosen = worst_trials(records, n)
    if not chosen:
        return []
    text = (folder / "scenario.yaml").read_text()
    meshcat = StartMeshcat()
    paths = []
    for record in chosen:
        result = RunScenario(trial_setup(record_spec(record, text)), meshcat, recording=True)
        rerun = json.loads(json.dumps(dataclasses.asdict(result.metrics)))
        changed = [k for k in REPLAY_CHECKED if not _same(rerun[k], record.value(k))]
        if changed:  # a replay of another trial would mislead: stop rather than write it
            raise RuntimeError(
                f"trial {record.trial} ({record.case}) reran with different {changed}: "
                "trials.jsonl is not from this scenario.yaml"
            )
        paths.append(WriteReplay(meshcat, result, folder / "replays" / replay_name(record)))
    return paths


def _esc(value) -> str:
    return html.escape(str(value))


def _cells(line: str) -> list[str]:
    """The cells of a Markdown table row (``\\|`` is a literal bar)."""
    inner = line.strip().strip("|")
    return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", inner)]


def markdown_table_html(text: str) -> str:
    """``table.md`` (headings, pipe tables, paragraphs) as HTML."""
    out, rows = [], []

    def flush():
        if rows:
            head, body = rows[0], [r for r in rows[2:]]
            out.append("<table><tr>" + "".join(f"<th>{_esc(c)}</th>" for c in head) + "</tr>")
            for r in body:
                out.append("<tr>" + "".join(f"<td>{_esc(c)}</td>" for c in r) + "</tr>")
            out.append("</table>")
            rows.clear()

    for line in text.splitlines():
        if line.startswith("|"):
            rows.append(_cells(line))
            continue
        flush()
        if line.startswith("#"):
            out.append(f"<h3>{_esc(line.lstrip('#').strip())}</h3>")
        elif line.strip():
            out.append(f"<p>{_esc(line)}</p>")
    flush()
    return "\n".join(out)


def _value(record: TrialRecord, key) -> str:
    value = record.value(key)
    if value is None:
        return "-"
    title, fmt = TRIAL_COLUMNS[key]
    try:
        return fmt.format(value)
    except (TypeError, ValueError):
        return str(value)


def trials_table(records: list[TrialRecord], links: dict | None = None) -> str:
    keys = [k for k in TRIAL_COLUMNS if any(r.value(k) is not None for r in records)]
    titles = ["trial", "case"] + [TRIAL_COLUMNS[k][0] for k in keys]
    lines = ["<table><tr>" + "".join(f"<th>{_esc(title)}</th>" for title in titles)]
    lines[0] += "<th>replay</th></tr>" if links is not None else "</tr>"
    for r in records:
        bad = not r.ok or not r.metrics.stable
        cells = f"<td>{r.trial}</td><td>{_esc(r.case)}</td>"
        cells += "".join(f"<td>{_esc(_value(r, k))}</td>" for k in keys)
        if links is not None:
            link = links.get((r.trial, r.case))
            cells += f'<td><a href="{_esc(link)}">replay</a></td>' if link else "<td>-</td>"
        lines.append(f'<tr class="{"bad" if bad else ""}">{cells}</tr>')
    lines.append("</table>")
    return "\n".join(lines)


def map_table(result) -> str:
    """The cells of a ``studies.maps.StabilityMap`` as an HTML table."""
    baseline = result.baseline
    head = ["dissipation", "delta [m/s]", "c", "COR", "COR at |delta|", "law stable",
            "law touched", f"{baseline} stable", "law peak force [N]",
            f"{baseline} peak force [N]"]  # fmt: skip
    lines = ["<table><tr>" + "".join(f"<th>{_esc(h)}</th>" for h in head) + "</tr>"]

    def g(x, fmt="{:.3g}"):
        return "-" if x is None else fmt.format(x)

    for c in result.cells:
        m, b = c.cases[registry.LAW], c.cases[baseline]
        row = [g(c.dissipation, "{:g}"), g(c.delta, "{:g}"), g(c.time_scale, "{:g}"),
               g(c.cor), g(c.cor_at_delta), g(m["stable_fraction"]),
               g(m["touched_fraction"]), g(b["stable_fraction"]), g(m["peak_normal_force"]),
               g(b["peak_normal_force"])]  # fmt: skip
        lines.append("<tr>" + "".join(f"<td>{_esc(x)}</td>" for x in row) + "</tr>")
    lines.append("</table>")
    return "\n".join(lines)


def _png(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<h3>{_esc(path.name)}</h3>\n<img alt="{_esc(path.stem)}" src="data:image/png;base64,{data}">'


def report_html(folder: Path, records: list[TrialRecord] | None = None) -> str:
    """The page for the campaign in ``folder`` (see the module docstring for what it reads);
    ``records``: its ``trials.jsonl`` already read (a large campaign's are read once)."""
    folder = Path(folder)
    if records is None:
        records = read_records(folder / "trials.jsonl")
    scenario_text = (folder / "scenario.yaml").read_text()
    name = re.search(r"^name: (.*)$", scenario_text, re.M)
    title = f"drake-contact campaign: {name.group(1) if name else folder.name}"
    command = folder / "command.txt"
    about = folder / "campaign.json"
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{_esc(title)}</title><style>{STYLE}</style></head><body>",
        f"<h1>{_esc(title)}</h1>",
        "<h2>Command</h2>",
        f"<pre>{_esc(command.read_text().strip()) if command.exists() else '(not recorded)'}</pre>",
    ]
    if about.exists():
        parts.append(f"<pre>campaign.json: {_esc(json.dumps(json.loads(about.read_text())))}</pre>")
    parts.append("<h2>Results</h2>")
    if (folder / "table.md").exists():
        parts.append(markdown_table_html((folder / "table.md").read_text()))
    if (folder / "map.json").exists():
        from drake_contact.studies.maps import StabilityMap

        data = json.loads((folder / "map.json").read_text())
        parts.append(map_table(StabilityMap.from_json(data)))
    failed = [r for r in records if not r.ok]
    flagged = [r for r in records if r.ok and r.case == registry.LAW and not r.metrics.stable]
    parts.append(f"<h2>Failed trials ({len(failed)})</h2>")
    if len(failed) > TABLE_ROWS:
        parts.append(f"<p>The first {TABLE_ROWS}; trials.jsonl holds every one.</p>")
    for r in failed[:TABLE_ROWS]:
        parts.append(f"<p>trial {r.trial} ({_esc(r.case)}): {_esc(r.error)}</p>")
        if r.traceback:
            parts.append(f"<pre>{_esc(r.traceback)}</pre>")
    parts.append(f"<h2>Flagged trials ({len(flagged)}): the law did not hold one contact</h2>")
    if flagged:
        parts.append(trials_table(flagged[:TABLE_ROWS]))
    replays = (
        sorted((folder / "replays").glob("trial_*.html")) if (folder / "replays").exists() else []
    )
    links = {}
    for path in replays:
        match = re.match(r"trial_(\d+)_(\w+)\.html$", path.name)
        if match:
            links[(int(match.group(1)), match.group(2))] = f"replays/{path.name}"
    parts.append(f"<h2>Replays of the worst trials ({len(links)})</h2>")
    if links:
        by_key = {(r.trial, r.case): r for r in records}
        shown = [by_key[k] for k in links if k in by_key]
        parts.append(trials_table(shown, links))
    else:
        parts.append("<p>None written (<code>--replays N</code> writes the N worst).</p>")
    parts.append("<h2>Plots</h2>")
    parts += [_png(p) for p in sorted(folder.glob("*.png"))]
    parts.append(f"<h2>Every trial ({len(records)})</h2>")
    if len(records) > TABLE_ROWS:
        parts.append(
            f"<p>The first {TABLE_ROWS} records (of {len(records)}): trials.jsonl holds every one, "
            "a line each.</p>"
        )
    parts.append(trials_table(records[:TABLE_ROWS], links))
    parts.append("<h2>Scenario (scenario.yaml)</h2>")
    parts.append(f"<pre>{_esc(scenario_text)}</pre>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def write_report(folder: Path, records: list[TrialRecord] | None = None) -> Path:
    """Writes ``folder/report.html``; returns its path."""
    path = Path(folder) / "report.html"
    write_text(path, report_html(folder, records))
    return path
