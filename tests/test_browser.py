"""``replay.html`` and ``report.html`` opened in a real browser: headless Chromium via Playwright.

Chromium comes from the system (``apt-get install chromium``), driven through its executable
path (Playwright's own download needs the network). Without it these tests skip with one line;
with ``DRAKE_CONTACT_REQUIRE_BROWSER=1`` (set by ``.ci/run``) a missing browser fails them.
"""

import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

from drake_contact.cli import main
from drake_contact.metrics.signals import RunLogs
from drake_contact.outputs.replay import arrow_length

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow

CHROMIUM = os.environ.get("DRAKE_CONTACT_CHROMIUM", "/usr/bin/chromium")
#: Without the background-networking flags Chromium's own connections are refused by the sandbox
#: of these machines many at a time; a fresh profile keeps runs independent.
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def _missing_browser() -> str | None:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed (pip install '.[test]')"
    if not (os.path.exists(CHROMIUM) or shutil.which(CHROMIUM)):
        return (
            f"no Chromium at {CHROMIUM} (apt-get install chromium, or set DRAKE_CONTACT_CHROMIUM)"
        )
    return None


@pytest.fixture(scope="module")
def browser():
    reason = _missing_browser()
    if reason is not None:
        if os.environ.get("DRAKE_CONTACT_REQUIRE_BROWSER") == "1":
            pytest.fail(f"{reason}; DRAKE_CONTACT_REQUIRE_BROWSER=1 requires it")
        pytest.skip(reason)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p, tempfile.TemporaryDirectory() as profile:
        context = p.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM,
            args=CHROMIUM_ARGS,
            headless=True,
            viewport={"width": 960, "height": 640},
        )
        yield context
        context.close()


def _open(browser, path: Path):
    """A page on ``path`` with its console errors, page errors and non-file requests collected."""
    page = browser.new_page()
    problems = []
    page.on("console", lambda m: m.type == "error" and problems.append(f"console: {m.text}"))
    page.on("pageerror", lambda e: problems.append(f"pageerror: {e}"))
    page.on(
        "request",
        lambda r: r.url.startswith(("data:", "file:")) or problems.append(f"request: {r.url}"),
    )
    page.goto(path.as_uri())
    return page, problems


#: Meshcat's page: the scene's objects by path, and tools in the y-up three.js frame.
SCENE_JS = """
() => {
  const find = (path) => viewer.scene_tree.find(path.split('/').filter(s => s)).object;
  const meshes = (path) => { let n = 0; find(path).traverse(o => {
      if (o.isMesh && o.geometry.attributes.position.count > 0) n += 1; }); return n; };
  return {
    arm: [0, 1, 2, 3, 4, 5, 6, 7].map(k => meshes(`/drake/visualizer/iiwa14/iiwa_link_${k}`)),
    tool: meshes('/drake/visualizer/contact_tool'),
    surface: meshes('/drake/visualizer/surface'),
    arrow: meshes('/drake/replay/force'),
    markers: ['contact_point', 'leave_point', 'transition_boundary'].map(
        m => meshes(`/drake/replay/${m}`)),
    duration: viewer.animator.duration,
    actions: viewer.animator.actions.length,
  };
}
"""

#: At time ``t``: the arrow's world position and z scale, its visibility, and the screen position
#: (normalised device coordinates) of Drake world points.
AT_JS = """
([t, points]) => {
  viewer.animator.pause();
  viewer.animator.seek(t);
  const find = (path) => viewer.scene_tree.find(path.split('/').filter(s => s)).object;
  const force = find('/drake/replay/force');
  force.updateMatrixWorld(true);
  const V = force.position.constructor;
  const p = new V(); force.getWorldPosition(p);
  const up = new V(0, 0, 1).applyQuaternion(force.getWorldQuaternion(force.quaternion.clone()));
  viewer.camera.updateMatrixWorld(true);
  const ndc = points.map(q => new V(q[0], q[2], -q[1]).project(viewer.camera).toArray());
  return {
    visible: force.visible,
    p_W: [p.x, -p.z, p.y],  // three.js (y up) back to Drake (z up)
    axis_W: [up.x, -up.z, up.y],
    length: find('/drake/replay/force/arrow').scale.z,
    ndc: ndc,
    tip_px: Math.abs(ndc[0][1] - ndc[1][1]) * viewer.renderer.domElement.height / 2,
  };
}
"""


def test_replay_in_chromium(browser, tmp_path):
    out = tmp_path / "replay"
    # M = I from 3 cm above the table moving down at 0.2 m/s: it hits within the first 0.2 s (a
    # short span to simulate; leave's own nominal DS would take far longer to fall those 3 cm).
    argv = ["run", "leave", "--no-modulation", "--html", "--output-dir", str(out)]
    argv += ["--set", "duration=0.6", "--set", "initial_position=[0.45,-0.3,0.33]"]
    argv += ["--set", "initial_velocity=[0.0,0.0,-0.2]"]
    assert main(argv) == 0
    logs = RunLogs.load(out / "logs.npz")
    page, problems = _open(browser, out / "replay.html")
    page.wait_for_function("() => viewer.animator.duration > 0", timeout=30_000)
    scene = page.evaluate(SCENE_JS)
    assert all(n >= 1 for n in scene["arm"]), scene["arm"]  # every link of the iiwa has its mesh
    assert scene["tool"] == 2 and scene["surface"] >= 1 and scene["arrow"] == 2
    assert all(n == 1 for n in scene["markers"])
    # The animation spans the run (Meshcat's 64 frames per second) and plays.
    assert scene["duration"] == pytest.approx(logs.t[-1], abs=2 / 64)
    page.evaluate("() => { viewer.animator.reset(); viewer.animator.play(); }")
    page.wait_for_function("() => viewer.animator.time > 0.05", timeout=20_000)
    # At the frame of the peak contact force the arrow is as long as the logged force says,
    # points along it (up, off the table) and ends at the tool point.
    F = np.linalg.norm(logs.F_T_W, axis=1)
    frame = round(float(logs.t[np.argmax(F)]) * 64)
    k = min(int(np.searchsorted(logs.t, frame / 64)), len(F) - 1)
    assert F[k] > 1.0
    start = np.asarray(logs.p_WT[0], float)
    tip_top = start + [0.0, 0.0, 0.02]  # the tip's 20 mm radius above its lowest point
    at = page.evaluate(AT_JS, [frame / 64, [start.tolist(), tip_top.tolist()]])
    assert at["visible"]
    assert at["length"] == pytest.approx(float(arrow_length(F[k])), rel=1e-6)
    np.testing.assert_allclose(at["axis_W"], logs.F_T_W[k] / F[k], atol=1e-6)
    head = np.asarray(at["p_W"]) + at["length"] * np.asarray(at["axis_W"])
    np.testing.assert_allclose(head, logs.p_WT[k], atol=1e-6)
    # Framed on the contact: the tool's start is in view and its tip's 20 mm radius spans many pixels
    # (a regression guard: a limit a little below what a 640 px high page shows today; Meshcat's
    # default camera gives a few pixels).
    assert all(abs(c) < 0.9 for c in at["ndc"][0][:2])
    assert at["tip_px"] > 12
    page.wait_for_timeout(200)
    page.screenshot(path=str(tmp_path / "replay.png"))
    assert problems == []


def test_report_in_chromium(browser, tmp_path):
    out = tmp_path / "campaign"
    argv = ["assess", "leave", "--trials", "2", "--baseline", "identity", "--replays", "1"]
    argv += ["--set", "duration=1.0", "--output-dir", str(out)]
    assert main(argv) == 0
    page, problems = _open(browser, out / "report.html")
    page.wait_for_load_state("load")
    images = page.evaluate("() => Array.from(document.images).map(i => i.naturalWidth)")
    assert len(images) == len(list(out.glob("*.png"))) and all(w > 100 for w in images)
    links = page.evaluate("() => Array.from(document.links).map(a => a.getAttribute('href'))")
    assert links and all((out / link).is_file() for link in links)
    assert "Stable contacts" in page.inner_text("body")
    page.screenshot(path=str(tmp_path / "report.png"), full_page=True)
    assert problems == []
    # The linked replay opens too.
    replay, replay_problems = _open(browser, out / links[0])
    replay.wait_for_function("() => viewer.animator.duration > 0", timeout=30_000)
    assert replay_problems == []
