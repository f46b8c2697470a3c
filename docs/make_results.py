"""Regenerates the files the results pages show, each from the command that writes it.

    python docs/make_results.py                 # every result (hours: the 30-trial campaigns)
    python docs/make_results.py --only fig2     # one result (repeatable)
    python docs/make_results.py --list          # the results, their commands and their state
    python docs/make_results.py --check         # fails naming each result older than its code

Each result runs one ``drake-contact`` command into a temporary folder, then keeps under
``docs/results/<name>/`` exactly the files its page needs (``keep``: every one must have been
written, else the result fails and its folder is left as it was), the command's standard output
as ``output.txt`` where the page shows it, and ``command.txt`` (the command and the versions).
``RESULTS`` below is the one list of results: ``docs/conf.py`` builds a results page only once
every result it shows has its ``command.txt``, and the results index lists the rest as not
generated yet. No number on a results page is typed by hand.

A result is stale once what produced it changed after it was generated: its command, or the files
of ``Result.produced_by`` (the package's code and models, and ``pyproject.toml``'s pins).
``command.txt`` records the commit it was generated at and a digest of those files there;
``--check`` compares them with HEAD (the digest first, so a result generated before a rebase
still checks; else the commit's history) and exits 1 naming every stale result.
"""

from __future__ import annotations

import argparse
import glob
import hashlib
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

DOCS = Path(__file__).resolve().parent
RESULTS_DIR = DOCS / "results"

RUN_COMPARE = ("comparison.json", "compare_normal.png", "compare_trajectory.png")
CAMPAIGN = (
    "table.md", "assessment.json", "pre_contact_velocity.png", "normal_velocity_traces.png",
    "impacts_per_trial.png",
)  # fmt: skip
MAP = (
    "map.json", "map_stable_fraction.png", "map_touched_fraction.png",
    "map_peak_normal_force.png", "map_impacts.png",
)  # fmt: skip
#: The paper's law on a scenario that holds its contact by default (``run.paper_law``).
PAPER_LAW = ("--paper-law",)

#: What produces a result (git pathspecs, relative to the repository's root): the package and its
#: models, and the pins of its dependencies. The benchmarks' code produces only the benchmarks; the
#: robot's package (``drake-contact hardware``, ``bench hardware``) none of these results
#: (``tests/test_make_results.py`` checks that only those two verbs import it, when they run).
HARDWARE = (":(exclude)drake_contact/hardware",)
PRODUCER = ("drake_contact", "models", "pyproject.toml", ":(exclude)drake_contact/bench", *HARDWARE)
BENCH_PRODUCER = ("drake_contact", "models", "pyproject.toml", *HARDWARE)


@dataclass(frozen=True)
class Result:
    """One command and the files of its output folder that ``docs/results/<page>.md`` shows."""

    name: str  # the folder docs/results/<name>/
    page: str  # the page docs/results/<page>.md
    argv: tuple[str, ...]  # drake-contact's arguments; --output-dir is added when it keeps files
    keep: tuple[str, ...]  # files (or globs) of the output folder
    stdout: bool = False  # keep the printed output as output.txt
    cost: str = "seconds"  # "seconds", "minutes" or "hours" (on this 2-core machine)
    produced_by: tuple[str, ...] = PRODUCER  # git pathspecs of what produces it (``--check``)


def benchmark(name, argv, cost):
    """A ``drake-contact bench`` result: its ``bench.json`` and printed output."""
    return Result(
        name, "benchmarks", ("bench", *argv), ("bench.json",), stdout=True, cost=cost,
        produced_by=BENCH_PRODUCER,
    )  # fmt: skip


def campaign(name, page, scenario, trials=30, workers=2, extra=()):
    argv = ("assess", scenario, "--trials", str(trials), "--workers", str(workers),
            "--baseline", "identity")  # fmt: skip
    return Result(name, page, argv, CAMPAIGN + tuple(extra), cost="hours")


ROBUSTNESS = (
    "robustness.json", "table.md", "robustness_held.png", "robustness_hops.png",
    "robustness_held_force_error.png", "robustness_position_error.png",
)  # fmt: skip


def robustness(scenario, sap=False):
    """Issue 26's grid on ``scenario``: moduli 1e7-1e9 x elastic and damped x three sensors at
    three preloads; or its SAP case (1e8 Pa, damped, 0.05 N, 5 ms)."""
    if sap:
        axes = ("--modulus", "1e8", "--dissipation", "50", "--solver", "sap",
                "--sensor", "0.05:0.005")  # fmt: skip
        name = f"robustness_{scenario}_sap"
    else:
        axes = ("--sensor", "0:0,0.1:0.005,0.1:0.01")
        name = f"robustness_{scenario}"
    argv = ("robustness", scenario, *axes, "--forces", "0.5,2,5", "--workers", "2")
    return Result(name, "robustness", argv, ROBUSTNESS, stdout=True, cost="hours")


RESULTS: list[Result] = [
    # Table I: set-up 1 at leave's placement and at the paper's scale, set-up 2 (the fender).
    campaign("leave", "table1", "leave"),
    campaign("stop", "table1", "stop"),
    campaign("table1_leave", "table1", "table1_leave"),
    campaign("table1_stop", "table1", "table1_stop"),
    campaign("fender", "table1", "fender"),
    campaign("fender_stop", "table1", "fender_stop"),
    Result(
        "reach_table1_leave",
        "table1",
        ("reach", "table1_leave"),
        ("reach.json", "reach.png"),
        stdout=True,
        cost="minutes",
    ),
    # Table II: the uncertain surface, both signs of eta.
    campaign("uncertain", "table2", "uncertain", extra=("versus_surface_offset.png",)),
    # Table II at the paper's start spread (its feasible part for each trial's eta).
    campaign("table2", "table2", "table2", extra=("versus_surface_offset.png",)),
    # Fig. 2: the paper's 2-D example.
    Result("fig2", "fig2", ("run", "planar", "--compare"), RUN_COMPARE),
    Result("fig2_paper_law", "fig2", ("run", "planar", *PAPER_LAW), ("metrics.json",)),
    # A contact that is held: the defaults against M = I and against the paper's law.
    Result("held_leave", "held", ("run", "leave", "--compare"), RUN_COMPARE),
    Result("held_stop", "held", ("run", "stop", "--compare"), RUN_COMPARE),
    Result(
        "held_leave_paper_law", "held", ("run", "leave", *PAPER_LAW), ("metrics.json", "normal.png")
    ),
    # The held contact at newtons: four set-ups at three preloads.
    Result(
        "held_forces",
        "held",
        ("forces", "leave", "stop", "fender", "ur5e_leave", "--forces", "0.5,2,5"),
        ("forces.json", "table.md"),
        cost="minutes",
    ),
    # A changing world.
    # The held contact over tool tips, dissipation, solvers and F/T sensors (issue 26's grid).
    *(robustness(s) for s in ("leave", "stop", "fender", "ur5e_leave")),
    *(robustness(s, sap=True) for s in ("leave", "stop", "fender", "ur5e_leave")),
    Result(
        "design_leave",
        "robustness",
        ("design", "leave", "--border"),
        (),
        stdout=True,
        cost="minutes",
    ),  # fmt: skip
    Result(
        "design_fender",
        "robustness",
        ("design", "fender", "--border"),
        (),
        stdout=True,
        cost="minutes",
    ),  # fmt: skip
    Result("moving", "changing-world", ("run", "moving", "--compare"), RUN_COMPARE),
    Result("push", "changing-world", ("run", "push", "--compare"), RUN_COMPARE),
    # Curved surfaces.
    Result("sphere", "curved", ("run", "sphere", "--compare"), RUN_COMPARE),
    Result("cylinder", "curved", ("run", "cylinder", "--compare"), RUN_COMPARE),
    Result("planar_circle", "curved", ("run", "planar_circle", "--compare"), RUN_COMPARE),
    # Stability map.
    Result(
        "stability_map", "stability-map", ("map", "planar", "--workers", "2"), MAP, cost="minutes"
    ),
    # Convergence: the plant step halved and the contact mesh refined.
    Result(
        "convergence",
        "convergence",
        ("run", "leave", "--check-convergence"),
        ("convergence.json", "metrics.json"),
        stdout=True,
        cost="minutes",
    ),
    # Benchmarks (speed on this machine; the load average is in bench.json).
    benchmark("bench_law", ("law",), "minutes"),
    benchmark("bench_station", ("station", "--repeats", "5"), "minutes"),
    benchmark("bench_campaign", ("campaign",), "hours"),
]


def by_name(name: str) -> Result:
    for result in RESULTS:
        if result.name == name:
            return result
    raise SystemExit(
        f"make_results: no result {name!r}: one of {', '.join(r.name for r in RESULTS)}"
    )


def is_generated(result: Result, root: Path = RESULTS_DIR) -> bool:
    return (root / result.name / "command.txt").is_file()


def pages() -> list[str]:
    return list(dict.fromkeys(r.page for r in RESULTS))


def missing_pages(root: Path = RESULTS_DIR) -> list[str]:
    """The results pages with a result not yet generated (conf.py leaves them out)."""
    return [p for p in pages() if not all(is_generated(r, root) for r in RESULTS if r.page == p)]


def command_line(result: Result) -> str:
    return "drake-contact " + " ".join(result.argv)


def _git(*args, cwd: Path = DOCS) -> str:
    return subprocess.run(
        ["git", *args], cwd=cwd, capture_output=True, text=True, check=True
    ).stdout


def _dirty(cwd: Path = DOCS) -> bool:
    """A change to the code, not to the results this script writes."""
    changed = _git(
        "status", "--porcelain", "--untracked-files=no", "--", "..", ":(exclude)results", cwd=cwd
    )
    return bool(changed.strip())


def producer_digest(result: Result, commit: str = "HEAD", cwd: Path = DOCS) -> str:
    """A digest of the files that produce ``result`` at ``commit`` (their paths and blobs)."""
    top = Path(_git("rev-parse", "--show-toplevel", cwd=cwd).strip())
    paths = [p for p in result.produced_by if not p.startswith(":(exclude)")]
    excluded = tuple(
        p.removeprefix(":(exclude)") + "/" for p in result.produced_by if p not in paths
    )
    listing = _git("ls-tree", "-r", commit, "--", *paths, cwd=top).splitlines()
    kept = [line for line in listing if not line.split("\t", 1)[1].startswith(excluded)]
    return hashlib.sha1("\n".join(kept).encode()).hexdigest()[:16]


def _versions(result: Result) -> str:
    from importlib.metadata import version

    import drake_contact

    try:
        dirty = _dirty()
        commit = _git("rev-parse", "--short", "HEAD").strip() + ("-dirty" if dirty else "")
        digest = "dirty" if dirty else producer_digest(result)
    except (OSError, subprocess.CalledProcessError):
        commit = digest = "unknown"
    return (f"drake_contact {drake_contact.__version__} (git {commit}), "
            f"drake {version('drake')}, python {platform.python_version()}\n"
            f"produced by {digest}")  # fmt: skip


def staleness(result: Result, root: Path = RESULTS_DIR, cwd: Path = DOCS) -> str | None:
    """Why ``result`` is stale (None when it is not, or not generated): its command changed, or
    what produced it changed after the commit it was generated at."""
    path = root / result.name / "command.txt"
    if not path.is_file():
        return None
    lines = path.read_text().splitlines()
    if not lines or lines[0] != command_line(result):
        return f"its command changed (now: {command_line(result)})"
    recorded = next((ln.split()[-1] for ln in lines if ln.startswith("produced by ")), None)
    if recorded not in (None, "dirty", "unknown"):
        if recorded == producer_digest(result, cwd=cwd):
            return None
    found = re.search(r"\(git ([0-9a-f]+)(-dirty)?\)", "\n".join(lines[1:]))
    if found is None or found.group(2) or recorded == "dirty":
        return "generated from uncommitted code"
    commit = found.group(1)
    top = _git("rev-parse", "--show-toplevel", cwd=cwd).strip()
    try:
        _git("cat-file", "-e", f"{commit}^{{commit}}", cwd=cwd)
    except subprocess.CalledProcessError:
        return f"generated at {commit}, a commit not in this history"
    changes = _git("log", "--format=%h", f"{commit}..HEAD", "--", *result.produced_by, cwd=top)
    if not changes.split():
        return None
    newest = changes.split()[0]
    return f"generated at {commit}; what produced it changed since (last in {newest})"


def check(root: Path = RESULTS_DIR, cwd: Path = DOCS) -> list[str]:
    """A line for each stale result (``staleness``)."""
    lines = []
    for result in RESULTS:
        why = staleness(result, root, cwd)
        if why is not None:
            lines.append(f"docs/results/{result.name}: stale: {why}")
    return lines


def generate(result: Result, root: Path = RESULTS_DIR) -> float:
    """Runs the result's command and keeps its files; returns the wall time (s)."""
    with tempfile.TemporaryDirectory(prefix=f"make_results_{result.name}_") as tmp:
        out = Path(tmp) / "out"
        argv = [sys.executable, "-m", "drake_contact.cli", *result.argv]
        if result.keep:  # a printed-only result (``design``) writes no folder
            argv += ["--output-dir", str(out)]
        print(f"[{result.name}] {command_line(result)}", flush=True)
        start = time.perf_counter()
        done = subprocess.run(argv, capture_output=True, text=True)
        wall = time.perf_counter() - start
        if done.returncode != 0:
            sys.stderr.write(done.stdout + done.stderr)
            raise SystemExit(f"[{result.name}] failed with exit status {done.returncode}")
        kept = []
        for pattern in result.keep:
            matches = sorted(glob.glob(str(out / pattern)))
            if not matches:
                raise SystemExit(f"[{result.name}] the command wrote no {pattern} (in {out})")
            kept += [Path(m) for m in matches]
        target = root / result.name
        shutil.rmtree(target, ignore_errors=True)
        target.mkdir(parents=True)
        for path in kept:
            destination = target / path.relative_to(out)
            destination.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, destination)
        if result.stdout:
            (target / "output.txt").write_text(done.stdout.replace(str(out), "OUT"))
        (target / "command.txt").write_text(f"{command_line(result)}\n{_versions(result)}\n")
    print(f"[{result.name}] {wall:.0f} s: kept {', '.join(p.name for p in kept)}", flush=True)
    return wall


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", action="append", metavar="NAME", help="one result (repeatable)")
    parser.add_argument("--list", action="store_true", help="list the results and their state")
    parser.add_argument(
        "--check", action="store_true", help="fail naming each result older than what produced it"
    )
    parser.add_argument("--results-dir", default=str(RESULTS_DIR), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    root = Path(args.results_dir)
    if args.check:
        stale = check(root)
        for line in stale:
            print(line)
        generated = sum(is_generated(r, root) for r in RESULTS)
        print(f"{len(stale)} of {generated} generated results are stale")
        return 1 if stale else 0
    if args.list:
        for r in RESULTS:
            state = "generated" if is_generated(r, root) else "not generated"
            print(f"{r.name:>22}  {r.page:<15} {r.cost:<8} {state:<14} {command_line(r)}")
        return 0
    for result in [by_name(n) for n in args.only] if args.only else RESULTS:
        generate(result, root)
    return 0


if __name__ == "__main__":
    sys.exit(main())
