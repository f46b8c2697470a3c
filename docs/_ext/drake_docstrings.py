"""Drake-ish docstrings through autodoc without warnings, their text unchanged.

The package's docstrings are RST with ``double backticks`` for code and plain-text math such as
``|delta|`` and ``(a) ...`` at the start of a line. Before autodoc parses one
(``autodoc-process-docstring``), outside literals and literal blocks (``::``, directives):

- ``|`` is escaped (``|delta|`` is an absolute value, not an RST substitution);
- a line starting ``(a) `` is escaped (a label in prose, not an enumerated list);
- a literal glued to a word (``RunResult``s) gets the escaped space RST needs.

Autosummary's one-line summaries get the same, and a sentence end inside a literal
(``Q = [q1 ... qd]``) no longer cuts the summary there.
"""

from __future__ import annotations

import re

LITERAL = re.compile(r"``.+?``")
ENUMERATOR = re.compile(r"^(\s*)\((\w{1,3})\) ")


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip())


def _text(part: str) -> str:
    return part.replace("\\|", "|").replace("|", "\\|")


def normalize_line(line: str) -> str:
    stripped = line.lstrip()
    if stripped.startswith(("|", "+-", "+=")):  # a line block or a table: as written
        return line
    line = ENUMERATOR.sub(r"\1\\(\2) ", line)
    out, end = [], 0
    for match in LITERAL.finditer(line):
        start = match.start()
        before = line[end:start]
        out.append(_text(before))
        if start > 0 and (line[start - 1].isalnum()):
            out.append("\\ ")
        out.append(match.group())
        end = match.end()
        if end < len(line) and line[end].isalnum():
            out.append("\\ ")
    out.append(_text(line[end:]))
    return "".join(out)


def normalize(lines: list[str]) -> list[str]:
    """The docstring's lines, normalized outside literal blocks (see the module docstring)."""
    out, block = [], None  # block: the indent of the line that opened a literal block
    for line in lines:
        if block is not None:
            if not line.strip() or _indent(line) > block:
                out.append(line)
                continue
            block = None
        out.append(normalize_line(line))
        if line.rstrip().endswith("::"):
            block = _indent(line)
    return out


def process_docstring(app, what, name, obj, options, lines):
    lines[:] = normalize(lines)


HELD_PERIOD = ".\ue000"  # a private-use character: no whitespace to the sentence split


def _summary(extract):
    def extract_summary(doc, settings):
        lines = [
            LITERAL.sub(lambda m: m.group().replace(". ", HELD_PERIOD), line)
            for line in normalize(list(doc))
        ]
        return extract(lines, settings).replace(HELD_PERIOD, ". ")

    return extract_summary


def setup(app):
    from sphinx.ext import autosummary

    app.connect("autodoc-process-docstring", process_docstring)
    # Autosummary looks its summary function up by name at each call.
    if not getattr(autosummary.extract_summary, "drake_docstrings", False):
        autosummary.extract_summary = _summary(autosummary.extract_summary)
        autosummary.extract_summary.drake_docstrings = True
    return {"parallel_read_safe": True, "parallel_write_safe": True}
