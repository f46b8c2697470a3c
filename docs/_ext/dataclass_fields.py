"""``dataclass-fields``: every field of a dataclass as a table row (key, type, default, unit,
meaning), generated from the class itself, so nothing is typed twice.

In a MyST page::

    ```{dataclass-fields} drake_contact.scenario.schema.Scenario
    :recursive:
    ```

The argument is the class's dotted path (the one line to change when a module moves). A field's
meaning is its ``#:`` comment lines above it or its ``#`` comment beside it, as in the source; a
leading unit (``m``, ``m/s``, ``N``, ...) goes to the unit column (or the field's ``unit``
metadata, where a class keeps it there). A field without a comment of its own, directly below a
field whose ``#:`` lines name it, refers to that comment; a nested block without one takes its
class's first sentence.
With ``:recursive:`` each nested block (a dataclass field, or one of Drake's config structs such
as ``MultibodyPlantConfig``, whose fields and their documentation come from pydrake) gets a
table of its own after the first one, headed by its dotted key; ``:prefix:`` starts the keys.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import importlib
import inspect
import io
import json
import re
import textwrap
import tokenize
import types
import typing

from docutils import nodes
from docutils.parsers.rst import directives
from sphinx.util.docutils import SphinxDirective

UNIT = r"(?:m/s\^2 per N|m/s\^2|m/s|rad/s|1/s|s/m|N/m|Pa|Hz|deg|rad|kg|N|m|s)"
UNIT_AT = re.compile(rf"^(?:[^:]*\): )?(?P<unit>{UNIT}(?: and {UNIT})?)(?=$|[,:;]|\s\()")
IGNORED = ("fmt:", "noqa", "type:")


def import_path(path: str):
    """The object at a dotted path ``package.module.Name``."""
    parts = path.split(".")
    for i in range(len(parts) - 1, 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for name in parts[i:]:
            obj = getattr(obj, name)
        return obj
    raise ImportError(f"cannot import {path!r}")


@dataclasses.dataclass
class Row:
    name: str
    type: str
    default: object
    unit: str
    meaning: str
    block: type | None = None  # a nested block's class
    block_default: object = None  # its default value (Drake structs: their field values)


def split_unit(comment: str) -> tuple[str, str]:
    match = UNIT_AT.match(comment)
    if not match:
        return "", comment
    start, end = match.span("unit")
    return match["unit"], (comment[:start] + comment[end:].lstrip(",:; ")).strip()


@functools.cache
def field_comments(cls) -> dict[str, str]:
    """``{field: comment}`` from the class's source (see the module docstring)."""
    source = textwrap.dedent(inspect.getsource(cls))
    lines = source.splitlines()
    beside = {}
    for token in tokenize.generate_tokens(io.StringIO(source).readline):
        if token.type == tokenize.COMMENT:
            text = token.string.lstrip("#").strip()
            if not token.string.startswith("#:") and not text.startswith(IGNORED):
                beside[token.start[0]] = text
    (classdef,) = ast.parse(source).body
    comments, previous = {}, None
    for node in classdef.body:
        if not (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name)):
            previous = None
            continue
        above, line = [], node.lineno - 1
        while line >= 1 and lines[line - 1].strip().startswith("#:"):
            above.insert(0, lines[line - 1].strip()[2:].strip())
            line -= 1
        own = [beside[n] for n in range(node.lineno, node.end_lineno + 1) if n in beside]
        text = " ".join(above + own)
        name = node.target.id
        if text:
            comments[name] = text
        elif previous and previous[1] and previous[2] == node.lineno - 1 and name in previous[3]:
            comments[name] = f"See ``{previous[0]}``."
        previous = (name, bool(above), node.end_lineno, text)
    return comments


def annotation_text(cls) -> dict[str, str]:
    source = textwrap.dedent(inspect.getsource(cls))
    (classdef,) = ast.parse(source).body
    return {
        node.target.id: ast.get_source_segment(source, node.annotation)
        for node in classdef.body
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name)
    }


def is_drake_struct(t) -> bool:
    return isinstance(t, type) and hasattr(t, "__fields__") and not dataclasses.is_dataclass(t)


def block_class(t):
    """The dataclass or Drake struct of a field's type (``X`` or ``X | None``; of each value of a
    ``dict[str, X]``, or of its first block ``X`` of ``dict[str, X | Y]``), else None."""
    if typing.get_origin(t) is dict:
        t = typing.get_args(t)[1]
    candidates = (
        typing.get_args(t)
        if isinstance(t, types.UnionType) or typing.get_origin(t) is typing.Union
        else (t,)
    )
    for c in candidates:
        if (isinstance(c, type) and dataclasses.is_dataclass(c)) or is_drake_struct(c):
            return c
    return None


def default_of(f: dataclasses.Field):
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


def dataclass_rows(cls) -> list[Row]:
    hints = typing.get_type_hints(cls)
    comments, annotations = field_comments(cls), annotation_text(cls)
    rows = []
    for f in dataclasses.fields(cls):
        unit, meaning = split_unit(comments.get(f.name, ""))
        # Field metadata, where the class keeps its units there (``metrics.records.metric``).
        unit = f.metadata.get("unit") or unit
        # A declared field (``drake_contact.declared``): its unit, meaning and range.
        declared = f.metadata.get("declared")
        if declared is not None:
            unit = declared.unit or unit
            meaning = declared.doc or meaning
            allowed = declared.range_text()
            if allowed:
                meaning = f"{meaning} (allowed: {allowed})" if meaning else f"allowed: {allowed}"
        if not meaning and f.metadata.get("label"):
            meaning = re.sub(r"\s*\[[^]]*\]$", "", f.metadata["label"])
            meaning = re.sub(r",\s*\\\|[^|]*\\\|$", "", meaning)  # Table I's magnitude
        default = default_of(f)
        block = block_class(hints.get(f.name, f.type))
        if not meaning and block is not None:
            meaning = _first_sentence(block.__doc__ if dataclasses.is_dataclass(block) else "")
        block_default = default
        if isinstance(default, dict):  # a mapping of blocks: its first entry's, if of the block
            first = next(iter(default.values()), None)
            block_default = first if isinstance(first, block or ()) else None
        rows.append(
            Row(f.name, annotations.get(f.name) or _type_name(hints.get(f.name, f.type)), default,
                unit, meaning, block, block_default)
        )  # fmt: skip
    return rows


def _type_name(t) -> str:
    """A type as its annotation reads (``float | None``, ``list[float]``)."""
    if isinstance(t, type) and not typing.get_args(t):
        return t.__name__
    return str(t).replace("typing.", "").replace("NoneType", "None")


def _first_sentences(doc: str | None) -> str:
    """The first paragraph of a docstring, on one line."""
    if not doc:
        return ""
    return " ".join(doc.strip().split("\n\n")[0].split())


def _first_sentence(doc: str | None) -> str:
    paragraph = _first_sentences(doc)
    if paragraph.startswith("(") or "(" in paragraph.split(" ")[0]:  # a generated signature
        return ""
    match = re.match(r"(.+?\.)(\s|$)", paragraph)
    return match.group(1) if match else paragraph


def drake_rows(cls, value) -> list[Row]:
    rows = []
    for f in cls.__fields__:
        t = getattr(f.type, "__name__", str(f.type))
        doc = _first_sentences(getattr(getattr(cls, f.name, None), "__doc__", None))
        current = getattr(value, f.name) if value is not None else dataclasses.MISSING
        rows.append(Row(f.name, t, current, "", doc))
    return rows


def yaml_text(value) -> str:
    if value is dataclasses.MISSING:
        return "(required)"
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return value if value else '""'
    if isinstance(value, (int, float, list, tuple, dict)):
        return json.dumps(value, default=lambda o: f"{type(o).__name__}(...)")
    return f"{type(value).__name__}(...)"


class DataclassFields(SphinxDirective):
    required_arguments = 1
    option_spec = {
        "recursive": directives.flag,
        "prefix": directives.unchanged,
        "no-defaults": directives.flag,
    }

    def run(self):
        try:
            cls = import_path(self.arguments[0])
        except (ImportError, AttributeError) as error:
            raise self.error(f"dataclass-fields: {error}") from None
        if not dataclasses.is_dataclass(cls):
            raise self.error(f"dataclass-fields: {self.arguments[0]} is not a dataclass")
        self.env.note_dependency(inspect.getsourcefile(cls))
        prefix = self.options.get("prefix", "")
        out, pending = [], [(prefix, cls, None)]
        while pending:
            key, block, value = pending.pop(0)
            rows = (
                dataclass_rows(block)
                if dataclasses.is_dataclass(block)
                else drake_rows(block, value)
            )
            if key != prefix or out:
                out += self.heading(key, block)
            out.append(self.table(key, rows))
            if "recursive" in self.options:
                for row in rows:
                    if row.block is not None:
                        pending.append((self.key(key, row.name), row.block, row.block_default))
        return out

    @staticmethod
    def key(prefix: str, name: str) -> str:
        return f"{prefix}.{name}" if prefix else name

    def anchor(self, key: str) -> str:
        return nodes.make_id(f"field-{key}")

    def heading(self, key: str, block) -> list[nodes.Node]:
        rubric = nodes.rubric("", "", ids=[self.anchor(key)])
        rubric += nodes.literal(key, key)
        rubric += nodes.Text(f" ({block.__name__})")
        out = [rubric]
        doc = block.__doc__ if dataclasses.is_dataclass(block) else _first_sentences(block.__doc__)
        if doc and not doc.startswith(f"{block.__name__}("):  # a dataclass's generated doc
            out += self.parse_text_to_nodes(inspect.cleandoc(doc))
        return out

    def cell(self, content) -> nodes.entry:
        entry = nodes.entry()
        if isinstance(content, nodes.Node):
            entry += nodes.paragraph("", "", content)
        elif content:
            inline, messages = self.state.inline_text(content, self.lineno)
            entry += nodes.paragraph("", "", *inline)
            entry += messages
        return entry

    def table(self, key: str, rows: list[Row]) -> nodes.table:
        defaults = "no-defaults" not in self.options
        headers = (
            ("Field", "Type", "Default", "Unit", "Meaning")
            if defaults
            else ("Field", "Type", "Unit", "Meaning")
        )
        table = nodes.table(classes=["dataclass-fields"])
        group = nodes.tgroup(cols=len(headers))
        table += group
        for width in (18, 14, 14, 8, 46) if defaults else (18, 14, 8, 60):
            group += nodes.colspec(colwidth=width)
        head = nodes.thead()
        row = nodes.row()
        for h in headers:
            row += self.cell(h)
        head += row
        group += head
        body = nodes.tbody()
        for r in rows:
            full = self.key(key, r.name)
            row = nodes.row()
            row += self.cell(nodes.literal(full, full))
            row += self.cell(nodes.literal(r.type, r.type))
            if not defaults:
                pass
            elif r.block is not None and "recursive" in self.options:
                link = nodes.reference("", "", refid=self.anchor(full))
                link += nodes.Text("null: see below" if r.default is None else "see below")
                row += self.cell(link)
            else:
                text = yaml_text(r.default)
                row += self.cell(nodes.literal(text, text))
            row += self.cell(r.unit)
            row += self.cell(r.meaning)
            body += row
        group += body
        return table


def setup(app):
    app.add_directive("dataclass-fields", DataclassFields)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
