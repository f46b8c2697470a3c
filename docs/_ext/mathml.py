"""Math as MathML, converted at build time (``latex2mathml``): no MathJax, nothing fetched.

Registered as the HTML math renderer ``mathml`` (``html_math_renderer = "mathml"`` in conf.py).
"""

from docutils import nodes
from latex2mathml.converter import convert
from sphinx.util import logging

logger = logging.getLogger(__name__)


def _mathml(self, node, latex: str, display: str) -> str:
    try:
        return convert(latex, display=display)
    except Exception as error:  # latex2mathml raises its own exception types
        logger.warning("cannot convert math %r to MathML: %s", latex, error, location=node)
        return f"<code>{self.encode(latex)}</code>"


def visit_math(self, node):
    self.body.append(_mathml(self, node, node.astext(), "inline"))
    raise nodes.SkipNode


def visit_displaymath(self, node):
    latex = node.astext()
    if node.get("number"):
        self.body.append(
            f'<div class="math-wrapper" id="{node["ids"][0]}">' if node["ids"] else "<div>"
        )
        self.body.append(f'<span class="eqno">({node["number"]})</span>')
    else:
        self.body.append('<div class="math-wrapper">')
    self.body.append(_mathml(self, node, latex, "block"))
    self.body.append("</div>")
    raise nodes.SkipNode


def setup(app):
    app.add_html_math_renderer("mathml", (visit_math, None), (visit_displaymath, None))
    return {"parallel_read_safe": True, "parallel_write_safe": True}
