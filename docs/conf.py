"""Sphinx configuration of the drake_contact documentation site.

Build (no network; warnings are errors, as in CI):

    .venv/bin/sphinx-build -W --keep-going -b html docs docs/_build/html
"""

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))
sys.path.insert(0, str(DOCS))

import make_results  # noqa: E402  (docs/make_results.py: the one list of results)

import drake_contact  # noqa: E402

project = "drake_contact"
author = "drake_contact developers"
copyright = "the drake_contact developers"
version = release = drake_contact.__version__

extensions = [
    "myst_nb",  # MyST Markdown pages and the notebooks (not executed: the tests run them)
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "pydrake_system",  # docs/_ext: ``.. pydrake_system::`` blocks as block diagrams
    "dataclass_fields",  # docs/_ext: a dataclass's fields, units and defaults as tables
    "results",  # docs/_ext: metrics tables from the files a command wrote; results' status
    "cli_docs",  # docs/_ext: ``drake-contact VERB --help`` and the named scenarios, generated
    "mathml",  # docs/_ext: equations as MathML at build time (no MathJax, no network)
    "drake_docstrings",  # docs/_ext: the package's Drake-ish RST docstrings, without warnings
    "stale_refs",  # docs/_ext: a page's unresolved reference to the package is a warning
]
html_math_renderer = "mathml"

# --- Sources -------------------------------------------------------------------------------
exclude_patterns = [
    "_build",
    "**/.ipynb_checkpoints",
    "results/*/**",  # the files the commands wrote (included by the results pages)
]
# A results page is built only once every result it shows has been generated
# (``python docs/make_results.py``); the results index lists the others as not generated yet.
# A built page that includes a missing file fails the build (-W).
exclude_patterns += [f"results/{page}.*" for page in make_results.missing_pages()]
# ... and results/index.md's toctree skips it: a reference to an excluded page is not a warning
# (a page that does not exist still is).
suppress_warnings = ["toc.excluded"]
for _page in make_results.pages():
    if not (DOCS / "results" / f"{_page}.md").is_file():
        raise FileNotFoundError(f"docs/results/{_page}.md: make_results.RESULTS names this page")

myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
nb_execution_mode = "off"  # render the committed notebooks as they are
nb_merge_streams = True

# --- API reference -------------------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = False
# A package's page documents what its own modules define, not what it re-exports (its __all__):
# ``drake_contact.law.ModulationParams`` is documented once, as ``drake_contact.law.params``'s, so
# an annotation naming it has one target (autosummary's tables ignore __all__ alike).
autodoc_default_options = {"members": True, "show-inheritance": True, "ignore-module-all": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
# Drake-ish docstrings: ``double backticks`` are literals, not cross references.
default_role = "literal"
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_rtype = False
# pydrake's pybind11 types and numpy aliases in the annotations resolve to nothing here (no
# intersphinx: the build uses no network).
nitpicky = False

# --- Extensions' settings (dotted paths, so a module that moves changes one line) ----------
metrics_schema = "drake_contact.metrics.records.RunMetrics"
metrics_case_label = "drake_contact.registry.case_label"
cli_parser = "drake_contact.cli.build_parser"
scenario_names = "drake_contact.scenario.scenario_names"
scenario_loader = "drake_contact.scenario.load_setup"

# --- HTML ----------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"drake_contact {release}"
html_static_path = ["_static"]
html_css_files = ["drake_contact.css"]
html_theme_options = {"navigation_with_keys": True}
html_show_sourcelink = False
