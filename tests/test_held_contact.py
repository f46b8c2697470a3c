"""A contact that is held on every set-up: the force row designed for the tool holds a preload of
newtons on the table and on the fender that falls away under the tool, the held force enters the
arm's feed-forward (so the arm holds its line whatever the preload), STOPPED latches, and a
preloaded tool lifts off at x^l. The issue's targets, on short runs (full campaigns: docs results).
"""

import numpy as np
import pytest

from drake_contact.metrics.analysis import held_force
from drake_contact.run import RunScenario
from drake_contact.scenario import load_setup

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow

#: m: lift-off and stop within 5 mm of x^l and x^s (the task's target).
POSITION_ERROR = 5e-3
#: The held force within 20 % of contact_force at every plant step of the slide (the target).
FORCE_BAND = 0.2

CASES = {
    # (scenario, contact_force, overrides): the runs end after the lift-off, or the stop's latch.
    "leave-5N": ("leave", 5.0, ["duration=8.6"]),
    "stop-5N": ("stop", 5.0, ["duration=10.5"]),
    "fender-0.5N": ("fender", 0.5, ["duration=25"]),
    "fender-5N": ("fender", 5.0, ["duration=25"]),
    "ur5e-5N": ("ur5e_leave", 5.0, ["duration=10.2"]),
}


@pytest.fixture(scope="module", params=list(CASES))
def held(request):
    name, force, overrides = CASES[request.param]
    setup = load_setup(name, overrides=[f"modulation.contact_force={force}", *overrides])
    return RunScenario(setup)


def test_the_preload_is_held_at_every_plant_step_of_the_slide(held):
    m, p = held.metrics, held.scenario.modulation
    assert m.impacts == 1 and m.hops == 0 and m.stable
    # The touch is a tap at a normal speed within [0.5, 1] |delta| (1 mm/s of servo lag allowed).
    assert 0.5 * abs(p.delta) <= -m.pre_contact_velocity <= abs(p.delta) + 1e-3
    h = held_force(held.logs, contact_force=p.contact_force)
    F = p.contact_force
    # On the fender the panel rises and falls under the wipe, unknown to the law: the row follows it.
    assert (1 - FORCE_BAND) * F <= h.min <= h.max <= (1 + FORCE_BAND) * F
    assert m.peak_normal_force <= held.scenario.force_design.peak_ratio * F


def test_a_preloaded_tool_lifts_off_or_stops_where_the_task_says(held):
    m, s = held.metrics, held.scenario
    if s.leave_point is not None:
        assert m.liftoff_error is not None and m.liftoff_error <= POSITION_ERROR
    else:
        assert m.stopped and m.stop_error <= s.modulation.stop_tolerance
        F = s.modulation.contact_force
        assert (1 - FORCE_BAND) * F <= m.stop_force_min <= m.stop_force_max <= (1 + FORCE_BAND) * F


def test_the_force_row_holds_the_press_curves_depth(held):
    p = held.scenario.modulation
    # The held tool sits at the penetration the press curve gives for contact_force (the same
    # contact model, pressed statically): within 5 % on a flat table.
    if held.scenario.fender is None:
        press = held.setup.station.press_curve(held.scenario.contact)
        on = held.logs.f_normal_plant > 0.0
        settled = on & (held.logs.t_plant > held.logs.t_plant[np.argmax(on)] + 0.5)
        depth = -held.logs.xn_plant[settled]
        assert np.median(depth) == pytest.approx(press.depth(p.contact_force), rel=0.05)


def test_the_held_force_enters_the_feed_forward_so_the_arm_holds_its_line():
    """Across the slide (x^c -> x^l along +y) the tool keeps x = x^c's within the same small
    error at 0.5 N and at 5 N: the arm does not give way in proportion to the preload."""
    drift = {}
    for force in (0.5, 5.0):
        setup = load_setup("leave", overrides=[f"modulation.contact_force={force}", "duration=5.5"])
        result = RunScenario(setup)
        on = result.logs.f_normal_plant > 0.0
        p = result.logs.p_WT_plant[on]
        drift[force] = np.abs(p[:, 0] - setup.scenario.contact_point[0]).max()
    assert drift[5.0] <= drift[0.5] + 0.5e-3
    assert drift[5.0] < 2e-3


def test_the_forces_command_writes_one_record_a_preload(tmp_path):
    import json

    from drake_contact.cli import main

    out = tmp_path / "forces"
    argv = [
        "forces",
        "leave",
        "--forces",
        "0.5,2",
        "--set",
        "duration=5.5",
        "--output-dir",
        str(out),
    ]
    assert main(argv) == 0
    runs = json.loads((out / "forces.json").read_text())
    assert [(r["scenario"], r["contact_force"]) for r in runs] == [("leave", 0.5), ("leave", 2.0)]
    for r in runs:
        F = r["contact_force"]
        assert 0.8 * F <= r["held_force_min"] <= r["held_force_max"] <= 1.2 * F
    # The row is designed at each preload: a stiffer contact at 2 N, so a smaller gain.
    assert runs[1]["force_gain"] < runs[0]["force_gain"]
    table = (out / "table.md").read_text().splitlines()
    assert len(table) == 2 + len(runs) and "| leave | 2 |" in table[-1]
