"""A hand-written page's reference to the package that does not resolve is a warning.

The site is built without ``nitpicky`` (pydrake's and numpy's types have no inventory here: no
network), so Sphinx would drop an unresolved ``{func}`drake_contact.x.y``` silently. When a module
moves, the pages' references must follow: this handler warns for every unresolved Python
reference to ``conf.stale_refs_package`` outside the generated API pages.
"""

from sphinx.util import logging

logger = logging.getLogger(__name__)


def missing_reference(app, env, node, contnode):
    package = app.config.stale_refs_package
    target = node.get("reftarget", "")
    if node.get("refdomain") != "py" or env.docname.startswith(app.config.stale_refs_skip):
        return None
    module = node.get("py:module") or ""
    if target.lstrip("~.").startswith(package) or module.startswith(package):
        logger.warning("unresolved reference to %s (moved or renamed?)", target, location=node)
    return None


def setup(app):
    app.add_config_value("stale_refs_package", "drake_contact", "env")
    app.add_config_value("stale_refs_skip", ("api/",), "env")
    app.connect("missing-reference", missing_reference)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
