"""``report.html``: a pure function of a campaign folder's files, self-contained, listing failures."""

import base64
import dataclasses
import json
import re
import shutil

import pytest

from drake_contact.cli import main
from drake_contact.outputs.campaign_plots import save_campaign_plots
from drake_contact.outputs.report import WriteTrialReplays, report_html, worst_trials, write_report
from drake_contact.outputs.tables import write_assessment
from drake_contact.scenario import load_setup
from drake_contact.studies.campaign import RunCampaign

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    # Starts drawn up to 0.6 m below y = 0.3 put some inside the surface (seed 1: trial 3): those
    # trials fail when they start, the others run 0.3 s.
    out = tmp_path_factory.mktemp("campaign")
    bad = load_setup("planar", overrides=["duration=0.3", "initial_position_range=[0.0, 0.6]"])
    records = RunCampaign(bad, 6, out, seed=1, workers=1, baseline="identity", progress=False)
    write_assessment(records, bad.scenario, out)
    save_campaign_plots(records, bad.scenario, out)
    return out, records


def test_report_is_a_function_of_the_folder(campaign, tmp_path):
    out, records = campaign
    page = write_report(out).read_text()
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    (copy / "report.html").unlink()
    assert report_html(copy) == page == report_html(out)
    # Self-contained: no script, no stylesheet link, nothing fetched; every plot inlined as is.
    assert "<script" not in page and "<link" not in page
    assert not re.search(r'(src|href)="(https?:)?//', page)
    inlined = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)
    assert sorted(base64.b64decode(b) for b in inlined) == sorted(
        p.read_bytes() for p in out.glob("*.png")
    )


def test_failed_trials_are_listed_with_their_errors(campaign):
    out, records = campaign
    page = report_html(out)
    failed = [r for r in records if not r.ok]
    assert failed and f"Failed trials ({len(failed)})" in page
    for r in failed:
        assert f"trial {r.trial} ({r.case}): " in page
        assert r.error.split(":")[0] in page


def test_worst_trials_come_first_and_their_replays_are_the_recorded_trials(campaign, tmp_path):
    out, records = campaign
    worst = worst_trials(records, 3)
    ok = [r for r in records if r.case == "modulated" and r.ok]
    assert len(worst) == min(3, len(ok))
    assert [r.metrics.stable for r in worst] == sorted(r.metrics.stable for r in worst)
    folder = tmp_path / "replayed"
    shutil.copytree(out, folder)
    # The rerun must reproduce the record's metrics, else WriteTrialReplays raises.
    (path,) = WriteTrialReplays(folder, records, 1)
    assert path.name == f"trial_{worst[0].trial:03d}_modulated.html"
    assert f'href="replays/{path.name}"' in report_html(folder)
    # A record that is not this scenario's trial is refused.
    wrong = dataclasses.replace(worst[0].metrics, peak_normal_force=123.0)
    tampered = [dataclasses.replace(r, metrics=wrong) if r is worst[0] else r for r in records]
    with pytest.raises(RuntimeError, match="reran with different"):
        WriteTrialReplays(folder, tampered, 1)
    assert json.loads((folder / "campaign.json").read_text())["trials"] == 6


def test_a_map_writes_its_report_with_a_replay(tmp_path):
    out = tmp_path / "map"
    argv = ["map", "planar", "--dissipation", "0", "--delta=-0.02", "--time-scale", "1"]
    argv += ["--set", "duration=4.3", "--replays", "1", "--output-dir", str(out)]
    assert main(argv) == 0
    page = (out / "report.html").read_text()
    cell = json.loads((out / "map.json").read_text())["cells"][0]
    assert "COR at |delta|" in page and f"<td>{cell['cor']:.3g}</td>" in page
    assert 'href="replays/trial_000_modulated.html"' in page
    assert (out / "command.txt").read_text().startswith("drake-contact map planar ")
