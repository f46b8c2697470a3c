"""The robustness study (``drake-contact robustness``) and the design command: every cell checked
before any run, a refused cell recorded with its reason, the verdict from the numbers; the grid's
physics on a short run of its hardest cell (the full grids: docs results)."""

import json

import pytest

from drake_contact.cli import main
from drake_contact.studies.robustness import (
    SAP_RELAXATION_PER_DISSIPATION,
    RobustnessGrid,
    cell_overrides,
)


def test_a_cell_sets_the_simulated_contact_sensor_solver_and_preload():
    grid = RobustnessGrid(
        modulus=[1e8], dissipation=[50.0], solver=["sap"], sensors=[[0.1, 0.01]], forces=[2.0]
    )
    (cell,) = grid.cells()
    overrides = dict(o.split("=", 1) for o in cell_overrides(cell))
    assert overrides["contact.preset"] == "custom"
    assert float(overrides["contact.hydroelastic_modulus"]) == 1e8
    assert float(overrides["contact.relaxation_time"]) == 50.0 * SAP_RELAXATION_PER_DISSIPATION
    # The damped preset's pair is one point of the axis.
    assert 50.0 * SAP_RELAXATION_PER_DISSIPATION == pytest.approx(0.1)
    assert overrides["plant.discrete_contact_approximation"] == "sap"
    assert float(overrides["sensing.force_delay"]) == 0.01
    assert float(overrides["modulation.contact_force"]) == 2.0


def test_the_grid_is_the_product_of_its_axes_or_of_its_sensor_pairs():
    product = RobustnessGrid(force_noise=[0.0, 0.1], force_delay=[0.0, 0.005])
    assert len(product.cells()) == 3 * 3 * 2 * 4
    paired = RobustnessGrid(sensors=[[0.0, 0.0], [0.1, 0.01]], forces=[0.5])
    assert [(c["noise"], c["delay"]) for c in paired.cells()][:2] == [(0.0, 0.0), (0.1, 0.01)]
    with pytest.raises(ValueError, match="robustness.solver = 'pgs' is invalid"):
        RobustnessGrid(solver=["pgs"])


def test_cells_the_design_refuses_are_recorded_with_the_reason_and_not_run(tmp_path):
    # `uncertain` designs its row for its own tip and sensor and finds the table by force: on a
    # 1e9 Pa tip read 10 ms late its 10 mm/s approach is too fast, and the design says so for
    # that cell before any simulation.
    out = tmp_path / "rob"
    argv = ["robustness", "uncertain", "--modulus", "1e9", "--dissipation", "0",
            "--sensor", "0.1:0.01", "--forces", "0.5", "--output-dir", str(out)]  # fmt: skip
    assert main(argv) == 0
    result = json.loads((out / "robustness.json").read_text())
    assert result["total"] == 1 and result["refused"] == 1 and result["held"] == 0
    (cell,) = result["cells"]
    assert cell["refused"].startswith("modulation.delta = -0.01 is invalid: allowed >= -0.00")
    trials = out / "trials.jsonl"
    assert not trials.exists() or not trials.read_text().strip()
    assert "refused: modulation.delta" in (out / "table.md").read_text()
    assert (out / "robustness_held.png").stat().st_size > 0


@pytest.mark.slow
def test_the_stiffest_latest_cell_is_held(tmp_path):
    """The grid's hardest corner on ``stop`` (a tip of 1e9 Pa, 50 s/m, 0.1 N of noise read 10 ms
    late, 0.5 N): one impact, no hop, the peak within 1.5 F_d, the held force within 20 %, the
    stop within 2 mm of x^s."""
    out = tmp_path / "rob"
    argv = ["robustness", "stop", "--modulus", "1e9", "--dissipation", "50",
            "--sensor", "0.1:0.01", "--forces", "0.5", "--set", "duration=9",
            "--output-dir", str(out)]  # fmt: skip
    assert main(argv) == 0
    (cell,) = json.loads((out / "robustness.json").read_text())["cells"]
    assert cell["impacts"] == 1 and cell["hops"] == 0
    assert cell["peak_ratio"] <= 1.5
    assert cell["held_force_error"] <= 0.2
    assert cell["position_error"] <= 2e-3
    assert cell["held"]


def test_design_prints_the_row_and_its_margins(capsys):
    assert main(["design", "leave"]) == 0
    text = capsys.readouterr().out
    assert "designed for: contact_force 0.5 N" in text
    assert "at the margins (2 x the stiffest slope, 1 more tick(s) of delay)" in text
    # A scenario without a design says so in one line.
    assert main(["design", "leave", "--set", "force_design=null"]) == 2


@pytest.mark.parametrize(
    "flag, value, words",
    [
        ("--delay", "0.003", "sensing.force_delay = 0.003 is invalid: allowed a whole multiple"),
        ("--delay", "0.5", "MAX_DELAY_TICKS"),
        ("--modulus", "1e3", "contact.hydroelastic_modulus = 1000.0 is invalid"),
        ("--seed", "-1", "allowed a whole number >= 0"),
    ],
)
def test_an_axis_value_its_field_refuses_is_named_by_its_flag_before_anything(
    flag, value, words, tmp_path, capsys
):
    out = tmp_path / "rob"
    argv = ["robustness", "planar", "--modulus", "1e7", "--dissipation", "0", "--forces", "1",
            f"{flag}={value}", "--output-dir", str(out)]  # fmt: skip
    assert main(argv) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith(f"drake-contact: error: {flag} = ") and words in line, line
    assert not out.exists()
