"""The documentation site (docs/), built with warnings as errors and opened in headless Chromium.

One build per test session (``DRAKE_CONTACT_DOCS_HTML`` names an already built site to open
instead). The pages open with no console error, no page error, nothing fetched from the network
and every image loaded; the ``.. pydrake_system::`` blocks of the systems' docstrings render as
block diagrams; the equations render as MathML. Needs the ``docs`` extra (part of ``test``) and
the system's Chromium (see tests/test_browser.py).
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest
from test_browser import _open, browser  # noqa: F401  (the fixture, shared)

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"


@pytest.fixture(scope="session")
def site(tmp_path_factory) -> Path:
    given = os.environ.get("DRAKE_CONTACT_DOCS_HTML")
    if given:
        return Path(given).resolve()
    pytest.importorskip("sphinx", reason="the docs extra is not installed (pip install '.[docs]')")
    out = tmp_path_factory.mktemp("docs_html")
    build = [
        sys.executable,
        "-m",
        "sphinx",
        "-W",
        "--keep-going",
        "-q",
        "-b",
        "html",
        str(DOCS),
        str(out),
    ]
    done = subprocess.run(build, capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, f"sphinx-build failed:\n{done.stdout}\n{done.stderr}"
    return out


def _images(page) -> list[dict]:
    return page.evaluate(
        "() => [...document.images].map(i => ({src: i.src, ok: i.complete && i.naturalWidth > 0}))"
    )


def _check(browser, path: Path):  # noqa: F811
    assert path.is_file(), path
    page, problems = _open(browser, path)
    page.wait_for_load_state("load")
    images = _images(page)
    assert not problems, problems
    assert all(i["ok"] for i in images), [i["src"] for i in images if not i["ok"]]
    return page, images


def test_docs_site_in_chromium(browser, site, make_results):  # noqa: F811
    # The front page, a tutorial, a notebook, the theory (MathML) and the API (a system's ports).
    page, _ = _check(browser, site / "index.html")
    assert "drake_contact" in page.title()
    assert page.locator("a[href$='guide/compose.html']").count() >= 1
    page, _ = _check(browser, site / "getting-started" / "first-run.html")
    assert "drake-contact run leave --compare" in page.inner_text("article")
    page, _ = _check(browser, site / "guide" / "compose.html")
    assert "AddContactControlLoop" in page.inner_text("article")  # the example, included
    page, _ = _check(browser, site / "tutorials" / "notebooks" / "01_planar_example.html")
    assert page.locator("div.cell").count() >= 3  # the notebook's cells, not executed
    page, _ = _check(browser, site / "theory" / "law.html")
    assert page.locator("math").count() >= 10
    page, _ = _check(browser, site / "guide" / "scenario-fields.html")
    fields = page.inner_text("article")
    for key in ("modulation.delta", "contact.preset", "plant.time_step", "sensing.force_noise"):
        assert key in fields, key
    page, _ = _check(
        browser, site / "api" / "generated" / "drake_contact.systems.modulated_ds.html"
    )
    block = page.locator("table.pydrake-system").first
    assert block.locator("td.pydrake-system-box").inner_text() == "ModulatedDS"
    inputs = block.locator("td.pydrake-system-inputs").inner_text()
    outputs = block.locator("td.pydrake-system-outputs").inner_text()
    assert "p_WT" in inputs and "F_T_W" in inputs and "a_cmd" in outputs and "last_x_cmd" in outputs
    assert block.locator("td.pydrake-system-inputs .optional").count() == 3  # X_WS, V_WS, F_T_W
    # Every package's modules have their pages, the namespace packages' (no __init__.py) included.
    generated = site / "api" / "generated"
    for module in ("law.theory", "scenario.schema", "metrics.records", "studies.campaign",
                   "outputs.report", "bench.law", "stations.ur5e"):  # fmt: skip
        assert (generated / f"drake_contact.{module}.html").is_file(), module

    # A results page: its images (the plots a command wrote) load, its table is there.
    built = [p for p in make_results.pages() if p not in make_results.missing_pages()]
    assert built, "no results page is generated (python docs/make_results.py --only fig2)"
    page, images = _check(browser, site / "results" / f"{built[0]}.html")
    assert images and page.locator("table").count() >= 1
    page, _ = _check(browser, site / "results" / "index.html")
    listed = page.inner_text("article")
    assert all(r.name in listed for r in make_results.RESULTS)


def test_pydrake_system_directive_parses_and_rejects():
    sys.path.insert(0, str(DOCS / "_ext"))
    try:
        import pydrake_system
    finally:
        sys.path.remove(str(DOCS / "_ext"))
    system = pydrake_system.parse(
        "name: S\ninput_ports:\n- u\n- w (optional)\noutput_ports:\n- y\n"
    )
    html = pydrake_system.render_html(system)
    assert "u →" in html and "→ y" in html and 'class="pydrake-port optional"' in html
    assert "(optional)" not in html
    for bad in ("- a list", "input_ports: [u]", "name: S\noutputs: [y]", "name: S\ninput_ports: u"):
        with pytest.raises(ValueError):
            pydrake_system.parse(bad)
