"""Result folders are safe (``outputs.files``): a command writes only into an empty folder or one
holding its own kind of results that it resumes or is told to overwrite, refused before any
simulation with nothing touched; a file is written whole or not at all."""

import hashlib
import os

import pytest

from drake_contact import cli
from drake_contact.outputs import files


def _snapshot(folder):
    return {
        str(p): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _refused(argv, capsys, *words):
    code = cli.main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    for word in words:
        assert word in err[0], err[0]


def test_a_foreign_folder_is_refused_untouched(tmp_path, capsys):
    foreign = tmp_path / "thesis"
    foreign.mkdir()
    (foreign / "chapter.tex").write_text("precious\n")
    before = _snapshot(foreign)
    for argv in (
        ["run", "planar", "--output-dir", str(foreign)],
        ["run", "planar", "--output-dir", str(foreign), "--overwrite"],
        ["assess", "planar", "--trials", "1", "--output-dir", str(foreign), "--resume"],
        ["map", "planar", "--output-dir", str(foreign)],
        ["robustness", "planar", "--forces", "1", "--output-dir", str(foreign)],
        ["robustness", "planar", "--output-dir", str(foreign), "--resume"],
        ["hardware", "sim", "leave", "--output-dir", str(foreign)],
        ["hardware", "control", "leave", "--output-dir", str(foreign), "--overwrite"],
    ):
        _refused(argv, capsys, "--output-dir", "not drake-contact results")
        assert _snapshot(foreign) == before


def test_a_file_or_a_folder_under_a_file_is_refused(tmp_path, capsys):
    a_file = tmp_path / "notes.txt"
    a_file.write_text("precious\n")
    _refused(["run", "planar", "--output-dir", str(a_file)], capsys, "it is a file")
    _refused(["run", "planar", "--output-dir", str(a_file / "sub")], capsys, "is a file")
    assert a_file.read_text() == "precious\n"


def test_resume_needs_a_campaign(tmp_path, capsys):
    _refused(
        ["assess", "planar", "--output-dir", str(tmp_path / "none"), "--resume"],
        capsys, "a campaign to resume",
    )  # fmt: skip
    assert not (tmp_path / "none").exists()
    _refused(
        ["robustness", "planar", "--output-dir", str(tmp_path / "none"), "--resume"],
        capsys, "a robustness to resume",
    )  # fmt: skip


def test_a_campaign_is_not_a_robustness_grid(tmp_path, capsys):
    out = tmp_path / "campaign"
    files.claim_folder(out, "campaign", scenario="planar")
    files.write_json(out / "campaign.json", {"scenario": "planar"})
    before = _snapshot(out)
    for extra in ([], ["--overwrite"], ["--resume"]):
        argv = ["robustness", "planar", "--output-dir", str(out), *extra]
        _refused(argv, capsys, "--output-dir", "a campaign's results")
        assert _snapshot(out) == before


def test_a_finished_run_is_replaced_only_when_told(tmp_path):
    out = tmp_path / "run"
    files.claim_folder(out, "run")
    files.write_json(out / "metrics.json", {"impacts": 1})
    with pytest.raises(ValueError, match=r"^--output-dir = .*--overwrite replaces it"):
        files.claim_folder(out, "run")
    with pytest.raises(ValueError, match=r"holding a campaign \(it holds a run's results\)"):
        files.claim_folder(out, "campaign")
    files.claim_folder(out, "run", overwrite=True)
    assert not (out / "metrics.json").exists()
    assert files.folder_kind(out) == "run"


def test_a_write_is_whole_or_nothing(tmp_path, monkeypatch):
    path = tmp_path / "metrics.json"
    files.write_text(path, "old\n")
    assert oct(path.stat().st_mode & 0o777) == oct(0o666 & ~files._UMASK)

    def broken(fd):
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", broken)
    with pytest.raises(OSError):
        files.write_text(path, "new, cut short\n")
    assert path.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["metrics.json"]  # no temporary left
