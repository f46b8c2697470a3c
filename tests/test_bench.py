"""``bench campaign``'s figures from the numbers given (a fake timing: speed is measured in the
benchmarks, never here)."""

import json

import pytest

from drake_contact.bench import campaign as bench_campaign
from drake_contact.metrics.records import TrialRecord
from drake_contact.scenario import load_setup


def record(trial, case, sim_time=None, wall_time=None):
    base = {"trial": trial, "case": case, "overrides": [], "seed": [0, trial]}
    if sim_time is None:
        return TrialRecord.from_json(base | {"status": "failed", "error": "WorkerDied: x"})
    ok = {"status": "ok", "sim_time": sim_time, "wall_time": wall_time, "trace": {}}
    return TrialRecord.from_json(base | ok)


def test_the_ratio_is_wall_times_workers_times_rtf_c_over_the_runs_durations():
    # Issue 22's own example (a paired 30-trial leave campaign on 2 workers): the figures below
    # are the issue's.
    assert bench_campaign.campaign_ratio(215.0, 2, 1.66, [8.5] * 60) == pytest.approx(
        1.40, abs=5e-3
    )
    assert bench_campaign.campaign_ratio(3.0, 4, 2.0, [1.0, 2.0, 3.0]) == 4.0


def test_the_figures_count_every_run_and_the_simulated_seconds_of_the_ok_ones():
    # One run ended early (a later change), one failed.
    records = [record(0, "modulated", 8.5), record(0, "identity", 6.0), record(1, "modulated")]
    f = bench_campaign.campaign_figures(records, 8.5, wall_s=10.0, workers=2, rtf_c=3.0)
    assert f["runs"] == 3 and f["runs_duration_s"] == 25.5
    assert f["ratio"] == pytest.approx(10.0 * 2 * 3.0 / 25.5)
    assert f["simulated_s"] == 14.5 and f["ok_runs_duration_s"] == 17.0
    assert f["saved_by_early_ending_s"] == 2.5


def test_the_workers_time_outside_simulation_is_what_their_runs_did_not_simulate():
    # Two ok runs simulated 3 s and 5 s of wall time; a failed run simulated nothing.
    records = [record(0, "modulated", 8.5, 3.0), record(0, "identity", 6.0, 5.0), record(1, "x")]
    f = bench_campaign.outside_simulation(
        records, workers_cpu_s=10.0, workers=2, campaign_wall_s=8.0
    )
    assert f["simulation_wall_s"] == 8.0
    assert f["outside_simulation_of_cpu"] == pytest.approx(1.0 - 8.0 / 10.0)
    assert f["outside_simulation_of_given"] == pytest.approx(1.0 - 8.0 / 16.0)
    assert (
        bench_campaign.outside_simulation(records, 0.0, 2, 8.0)["outside_simulation_of_cpu"] is None
    )


def test_bench_stations_ratio_is_the_median_of_each_rounds_own_ratio():
    from drake_contact.bench.station import pair_ratios

    # The machine twice as slow in round 2 for both (b) and (c): that round's ratio is unmoved,
    # while the ratio of the bests pairs (b) of round 1 with (c) of round 3.
    r = pair_ratios([1.2, 2.4, 1.5], [1.0, 2.0, 0.9])
    assert r["b_over_c_pairs"] == pytest.approx([1.2, 1.2, 1.5 / 0.9])
    assert r["b_over_c_median"] == pytest.approx(1.2)
    assert r["b_over_c_pair_spread"] == pytest.approx((1.5 / 0.9) / 1.2 - 1.0)
    with pytest.raises(ValueError, match="2 \\(b\\) and 1 \\(c\\)"):
        pair_ratios([1.0, 1.0], [1.0])


@pytest.fixture()
def fake_timing(monkeypatch):
    """``bench_assess`` with a fake yardstick (RTF(c) 4 before, 5 after) and a fake campaign
    (two runs of the scenario's duration), no table or plots."""
    from drake_contact.bench import station
    from drake_contact.outputs import campaign_plots, tables
    from drake_contact.studies import campaign

    rtfs = iter([4.0, 5.0])
    calls = []

    def yardstick(setup, sim_time=3.0, repeats=3):
        calls.append(setup.scenario.name)
        return {"realtime_factor": next(rtfs), "walls_s": [0.75] * repeats}

    def run_campaign(setup, trials, output_dir, workers, baseline, progress):
        d = setup.scenario.duration
        return [record(i, c, d) for i in range(trials) for c in ("modulated", baseline)]

    monkeypatch.setattr(station, "time_yardstick", yardstick)
    monkeypatch.setattr(campaign, "RunCampaign", run_campaign)
    monkeypatch.setattr(tables, "write_assessment", lambda *a: None)
    monkeypatch.setattr(campaign_plots, "save_campaign_plots", lambda *a: None)
    return calls


@pytest.mark.parametrize("scenario, target", [("leave", 0.9), ("table1_leave", 1.0)])
def test_bench_campaign_writes_and_prints_the_ratio_beside_the_wall_time(
    fake_timing, scenario, target, tmp_path, capsys
):
    from drake_contact.cli import main

    args = ["bench", "campaign", "--trials", "2", "--output-dir", str(tmp_path)]
    assert main([*args, *(["--scenario", scenario] if scenario != "leave" else [])]) == 0
    result = json.loads((tmp_path / "bench.json").read_text())
    duration = load_setup(scenario).scenario.duration  # each run's, the whole of it
    assert fake_timing == [scenario, scenario]  # the yardstick before and after the campaign
    assert result["scenario"] == scenario and result["workers"] == 2 and result["runs"] == 4
    assert result["rtf_c"] == 4.0 and result["rtf_c_after"] == 5.0  # the ratio's is the first
    assert result["rtf_c_change"] == pytest.approx(0.25) and result["rtf_c_moved"]
    assert result["ratio"] == pytest.approx(result["wall_s"] * 2 * 4.0 / (4 * duration))
    assert result["simulated_s"] == result["runs_duration_s"] == 4 * duration
    assert result["saved_by_early_ending_s"] == 0.0 and result["target_ratio"] == target
    out = capsys.readouterr().out.splitlines()
    assert out[1].startswith(f"  wall {result['wall_s']:.1f} s, ratio {result['ratio']:.2f} ")
    assert "moved by more than 10 % during the campaign: the ratio is uncertain by 25 %" in out[3]


def test_bench_campaign_refuses_a_scenario_without_an_arm_before_timing_anything(
    fake_timing, capsys
):
    from drake_contact.cli import main

    assert main(["bench", "campaign", "--scenario", "planar", "--trials", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("drake-contact: error: --scenario = 'planar'")
    assert fake_timing == []
