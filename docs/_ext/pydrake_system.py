"""``.. pydrake_system::``: a system's ports as a block diagram, as in Drake's documentation.

The directive's content is YAML::

    .. pydrake_system::

        name: ModulatedDS
        input_ports:
        - p_WT
        - X_WS (optional)
        output_ports:
        - a_cmd

and renders as an HTML table: the input ports on the left, the system's name in the box, the
output ports on the right (``(optional)`` ports are drawn dimmed). Other builders get the YAML as
a literal block.
"""

from html import escape

import yaml
from docutils import nodes
from sphinx import addnodes
from sphinx.util.docutils import SphinxDirective

OPTIONAL = "(optional)"


def parse(text: str) -> dict:
    """``{"name": str, "input_ports": [str], "output_ports": [str]}``; ValueError names a bad key."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise ValueError(f"not YAML: {error}") from None
    if not isinstance(data, dict):
        raise ValueError("expected a mapping with name, input_ports and output_ports")
    unknown = set(data) - {"name", "input_ports", "output_ports"}
    if unknown:
        raise ValueError(
            f"unknown key(s) {sorted(unknown)}: allowed name, input_ports, output_ports"
        )
    if not isinstance(data.get("name"), str) or not data["name"]:
        raise ValueError("name: a system name is required")
    for key in ("input_ports", "output_ports"):
        ports = data.get(key) or []
        if not isinstance(ports, list) or not all(isinstance(p, str) for p in ports):
            raise ValueError(f"{key}: expected a list of port names")
        data[key] = ports
    return data


def _port(name: str, side: str) -> str:
    optional = name.endswith(OPTIONAL)
    label = name[: -len(OPTIONAL)].strip() if optional else name
    css = "pydrake-port optional" if optional else "pydrake-port"
    arrow = "→"
    text = f"{escape(label)} {arrow}" if side == "in" else f"{arrow} {escape(label)}"
    title = ' title="optional"' if optional else ""
    return f'<div class="{css}"{title}>{text}</div>'


def render_html(system: dict) -> str:
    inputs = "".join(_port(p, "in") for p in system["input_ports"])
    outputs = "".join(_port(p, "out") for p in system["output_ports"])
    return (
        '<table class="pydrake-system"><tbody><tr>'
        f'<td class="pydrake-system-inputs">{inputs}</td>'
        f'<td class="pydrake-system-box">{escape(system["name"])}</td>'
        f'<td class="pydrake-system-outputs">{outputs}</td>'
        "</tr></tbody></table>"
    )


class PydrakeSystem(SphinxDirective):
    has_content = True

    def run(self):
        text = "\n".join(self.content)
        try:
            system = parse(text)
        except ValueError as error:
            raise self.error(f"pydrake_system: {error}") from None
        html = nodes.raw("", render_html(system), format="html")
        fallback = nodes.literal_block(text, text)
        container = nodes.container(classes=["pydrake-system-block"])
        container += html
        only = addnodes.only(expr="not html")
        only += fallback
        container += only
        return [container]


def setup(app):
    app.add_directive("pydrake_system", PydrakeSystem)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
