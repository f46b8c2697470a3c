"""The one writer of result files. Every file a command writes goes through here:

- ``claim_folder``: a command writes only into an empty folder, or into one of its own kind
  (its marker file ``.drake-contact.json`` says which) that it resumes or is told to overwrite;
  checked before anything runs, so a refused folder costs no simulation and loses nothing.
- ``write_text``, ``write_json``, ``write_bytes``, ``save_figure``, ``save_npz``: a file is written
  whole or not at all: into a temporary file beside it, flushed to disk, then renamed over the
  target (``os.replace`` is atomic), so a killed run leaves the old file or the new one, never
  half of one.
- ``append_line``: a line appended whole and synced (``trials.jsonl``: a record a line).
"""

from __future__ import annotations

import io
import json
import os
import shutil
import tempfile
from pathlib import Path

from drake_contact import checks as _v

#: The marker file a command leaves in each folder it writes: its kind (``run``, ``campaign``,
#: ``map``, ``robustness``, ``forces``, ``reach``, ``bench``, ``hardware_sim``, ``hardware``) and
#: the scenario it ran.
MARKER = ".drake-contact.json"

#: Each kind and the file its results always hold: a folder written before the marker existed
#: is known by it.
KINDS = {
    "run": "metrics.json",
    "map": "map.json",  # before "campaign": a map's trials are a campaign's
    "robustness": "robustness.json",  # so is a robustness grid's
    "campaign": "campaign.json",
    "forces": "forces.json",
    "reach": "reach.json",
    "bench": "bench.json",
    "hardware_sim": "robot_logs.npz",  # a robot side's (``hardware sim``)
    "hardware": "metrics.json",  # a controller side's (``hardware control``): its marker tells it
}

#: The kinds a command can resume (their trials are a campaign's).
RESUMABLE = ("campaign", "map", "robustness")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _umask()


def write_bytes(path: Path, data: bytes) -> Path:
    """``data`` into ``path``, whole or not at all (a temporary file beside it, then a rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.chmod(temporary, 0o666 & ~_UMASK)  # mkstemp's file is private; results are not
        with os.fdopen(handle, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path


def write_text(path: Path, text: str) -> Path:
    return write_bytes(path, text.encode("utf-8"))


def write_json(path: Path, data) -> Path:
    return write_text(path, json.dumps(data, indent=2) + "\n")


def save_figure(fig, path: Path, **kwargs) -> Path:
    """A matplotlib figure, rendered in memory and written whole (its format from the suffix)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format=Path(path).suffix.lstrip(".") or "png", **kwargs)
    return write_bytes(path, buffer.getvalue())


def save_npz(path: Path, **arrays) -> Path:
    """``numpy.savez_compressed`` of ``arrays``, written whole."""
    import numpy as np

    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    return write_bytes(path, buffer.getvalue())


def append_line(path: Path, line: str) -> None:
    """One line appended whole (a single write) and synced, so a record is on disk once done."""
    assert "\n" not in line
    with open(path, "a") as f:
        f.write(line + "\n")
        f.flush()
        os.fsync(f.fileno())


def folder_kind(path: Path) -> str | None:
    """The kind of the results in ``path`` (its marker's), or None without a readable marker."""
    try:
        kind = json.loads((Path(path) / MARKER).read_text()).get("kind")
    except (OSError, ValueError, AttributeError):
        kind = None
    if kind in KINDS:
        return kind
    # a folder of results written before the marker: known by its kind's own file
    # (``--compare`` writes each case's run one folder down)
    for kind, signature in KINDS.items():
        if (Path(path) / signature).is_file():
            return kind
    return "run" if any(Path(path).glob("*/metrics.json")) else None


def claim_folder(
    path: Path,
    kind: str,
    *,
    name: str = "--output-dir",
    resume: bool = False,
    overwrite: bool = False,
    scenario: str | None = None,
    create: bool = True,
) -> Path:
    """Makes ``path`` this command's folder, or refuses (a ValueError naming ``name``, before
    anything runs): it must be a folder (or not exist yet, under folders), and be empty, or hold
    results of this ``kind`` that the command ``resume``\\ s (a campaign) or is told to
    ``overwrite`` (their files are removed first). ``resume`` of a folder without results of
    this kind is refused. Leaves the marker (``MARKER``) in it; with ``create`` false it only
    checks (nothing is removed or made: a command checks first, claims when it writes)."""
    assert kind in KINDS
    path = Path(path)
    shown = str(path)
    for parent in [path, *path.parents]:
        if parent.exists() and not parent.is_dir():
            where = "it is a file" if parent == path else f"{str(parent)!r} is a file"
            _v.fail(name, shown, f"a folder ({where})")
    if resume and overwrite:
        _v.fail(name, shown, "--resume or --overwrite, not both")
    entries = [p for p in path.iterdir() if p.name != MARKER] if path.is_dir() else []
    found = folder_kind(path) if path.is_dir() else None
    if resume:
        if found != kind or not entries:
            what = "is empty" if not entries else f"holds {_what(found)}"
            _v.fail(name, shown, f"a folder holding a {kind} to resume (it {what})")
    elif entries:
        if found != kind:
            _v.fail(
                name, shown, f"an empty folder or one holding a {kind} (it holds {_what(found)})"
            )
        if not overwrite:
            again = " (--resume continues it)" if kind in RESUMABLE else ""
            _v.fail(
                name,
                shown,
                f"an empty folder: it holds a finished {kind}; --overwrite replaces it{again}",
            )
    if not create:
        return path
    if entries and not resume:
        for entry in entries:
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry)
            else:
                entry.unlink()
    path.mkdir(parents=True, exist_ok=True)
    write_json(path / MARKER, {"kind": kind, "scenario": scenario})
    return path


def _what(kind: str | None) -> str:
    return f"a {kind}'s results" if kind else "files that are not drake-contact results"
