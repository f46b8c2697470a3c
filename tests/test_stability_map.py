"""A small stability map: the law holds where M = I bounces, and the axes read in COR."""

import json

import pytest

from drake_contact.scenario import load_setup
from drake_contact.studies.maps import MapGrid, RunStabilityMap, StabilityMap

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def small_map(tmp_path_factory):
    out = tmp_path_factory.mktemp("map")
    setup = load_setup("planar", overrides=["duration=4.3"])
    grid = MapGrid(dissipation=[0.0, 20.0], delta=[-0.02], time_scale=[1.0])
    return RunStabilityMap(setup, grid, out, workers=2, progress=False), out


def test_map_json_has_every_cell_and_both_laws(small_map):
    result, out = small_map
    written = json.loads((out / "map.json").read_text())
    assert written == result.as_json() and StabilityMap.from_json(written) == result
    assert len(result.cells) == 2
    for cell in result.cells:
        for law in ("modulated", "identity"):
            assert cell.cases[law]["trials"] == 1 and cell.cases[law]["failures"] == 0


def test_elastic_cell_separates_the_laws(small_map):
    result, _ = small_map
    elastic = result.cell(0.0, -0.02, 1.0).cases
    assert elastic["modulated"]["stable_fraction"] == 1.0
    assert elastic["modulated"]["touched_fraction"] == 1.0
    assert elastic["identity"]["stable_fraction"] == 0.0
    assert elastic["identity"]["peak_normal_force"] > 50 * elastic["modulated"]["peak_normal_force"]


def test_restitution_labels_fall_with_dissipation_and_rise_at_low_speed(small_map):
    result, _ = small_map
    elastic, damped = sorted(result.cells, key=lambda c: c.dissipation)
    assert 0.0 < damped.cor < elastic.cor <= 1.0
    # Hunt-Crossley dissipation scales with speed: at |delta| the damped contact is far more
    # elastic than at the unmodulated impact speed.
    assert damped.cor_at_delta > 3 * damped.cor


def test_bad_grid_is_named():
    with pytest.raises(ValueError, match=r"^map.delta = 0.01"):
        MapGrid(delta=[0.01])
    with pytest.raises(ValueError, match=r"^map.time_scale = 0"):
        MapGrid(time_scale=[0.0])
