"""Results pages: numbers only from the files a command wrote.

``metrics-table``: the metrics of one or more runs as one table, read from the ``metrics.json`` or
``comparison.json`` files that ``drake-contact run`` wrote (paths relative to the page). Rows are
the metrics schema's fields that have a Table I label (``conf.metrics_schema``, a dotted path to
the dataclass; labels and units come from its field metadata), or ``:keys:``; a
``comparison.json`` gives one column per case (headed by ``conf.metrics_case_label``), a
``metrics.json`` one column headed by its ``law``, or by ``:headers:`` (comma-separated, one per
column). A missing file is an error, so a page cannot show a result that was not generated.

``results-status``: every result of ``docs/make_results.py``'s ``RESULTS``, its command, and
whether it has been generated (a link to its page) or not yet.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

from dataclass_fields import import_path
from docutils import nodes
from docutils.parsers.rst import directives
from sphinx import addnodes
from sphinx.util.docutils import SphinxDirective


def _format(value, unit: str = "") -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        return f"{value:.4g}"
    if isinstance(value, list):
        return "[" + ", ".join(_format(v) for v in value) + "]"
    return str(value)


def _abs(value):
    return abs(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else value


def _table(headers, rows, classes=()) -> nodes.table:
    table = nodes.table(classes=list(classes))
    group = nodes.tgroup(cols=len(headers))
    table += group
    for _ in headers:
        group += nodes.colspec(colwidth=1)
    head, body = nodes.thead(), nodes.tbody()
    for cells, parent in [(headers, head)] + [(r, body) for r in rows]:
        row = nodes.row()
        for cell in cells:
            entry = nodes.entry()
            entry += nodes.paragraph(
                "", "", cell if isinstance(cell, nodes.Node) else nodes.Text(cell)
            )
            row += entry
        parent += row
    group += head
    group += body
    return table


class MetricsTable(SphinxDirective):
    required_arguments = 1
    optional_arguments = 20
    option_spec = {"keys": directives.unchanged, "headers": directives.unchanged}

    def run(self):
        config = self.env.config
        schema = import_path(config.metrics_schema)
        case_label = import_path(config.metrics_case_label)
        fields = {f.name: f for f in dataclasses.fields(schema)}
        here = Path(self.env.doc2path(self.env.docname)).parent
        columns = []  # (header, metrics)
        for argument in self.arguments:
            path = (here / argument).resolve()
            if not path.is_file():
                raise self.error(f"metrics-table: {argument} does not exist (generate it: "
                                 "python docs/make_results.py)")  # fmt: skip
            self.env.note_dependency(str(path))
            data = json.loads(path.read_text())
            if "law" in data:  # a metrics.json
                columns.append((case_label(data["law"]), data))
            else:  # a comparison.json: {case: metrics}
                columns += [(case_label(case), metrics) for case, metrics in data.items()]
        if "headers" in self.options:
            headers = [h.strip() for h in self.options["headers"].split(",")]
            if len(headers) != len(columns):
                raise self.error(
                    f"metrics-table: {len(headers)} headers for {len(columns)} columns"
                )
            columns = [(h, m) for h, (_, m) in zip(headers, columns, strict=True)]
        if "keys" in self.options:
            keys = self.options["keys"].split()
            unknown = [k for k in keys if k not in fields]
            if unknown:
                raise self.error(
                    f"metrics-table: unknown metric(s) {unknown} of {config.metrics_schema}"
                )
        else:
            labelled = [f for f in fields.values() if f.metadata.get("label")]
            keys = [f.name for f in sorted(labelled, key=lambda f: f.metadata.get("row") or 0)]
        rows = []
        for key in keys:
            meta = fields[key].metadata
            unit = meta.get("unit", "")
            label = (meta.get("label") or key).replace("\\|", "|")
            if not meta.get("label") and unit:
                label += f" [{unit}]"
            # Table I's magnitudes: a label "|vn|" shows the absolute value.
            magnitude = meta.get("absolute", False)
            rows.append([label] + [_format(_abs(m.get(key)) if magnitude else m.get(key), unit)
                                   for _, m in columns])  # fmt: skip
        return [_table([""] + [h for h, _ in columns], rows, classes=["metrics-table"])]


class ResultsStatus(SphinxDirective):
    def run(self):
        import make_results

        rows = []
        for result in make_results.RESULTS:
            generated = make_results.is_generated(result)
            if generated and result.page not in make_results.missing_pages():
                ref = addnodes.pending_xref(
                    "", refdomain="std", reftype="doc", reftarget=f"/results/{result.page}",
                    refexplicit=True, refwarn=True,
                )  # fmt: skip
                ref += nodes.inline("", result.page)
                page = ref
            else:
                page = nodes.Text(
                    f"{result.page} (not generated yet)"
                    if not generated
                    else f"{result.page} (waits for the page's other results)"
                )
            command = "drake-contact " + " ".join(result.argv)
            rows.append(
                [nodes.literal(result.name, result.name), nodes.literal(command, command), page]
            )
        return [_table(["result", "command", "page"], rows, classes=["results-status"])]


def setup(app):
    app.add_config_value("metrics_schema", "drake_contact.metrics.records.RunMetrics", "env")
    app.add_config_value("metrics_case_label", "drake_contact.registry.case_label", "env")
    app.add_directive("metrics-table", MetricsTable)
    app.add_directive("results-status", ResultsStatus)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
