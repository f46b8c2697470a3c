"""Regenerates the files the results pages show, each from the command that writes it.

    python docs/make_results.py                 # every result (hours: the 30-trial campaigns)
    python docs/make_results.py --only fig2     # one result (repeatable)
    python docs/make_results.py --list          # the results, their commands and their state

Each result runs one ``drake-contact`` command into a temporary folder, then keeps under
``docs/results/<name>/`` exactly the files its page needs (``keep``: every one must have been
written, else the result fails and its folder is left as it was), the command's standard output
as ``output.txt`` where the page shows it, and ``command.txt`` (the command and the versions).
``RESULTS`` below is the one list of results: ``docs/conf.py`` builds a results page only once
every result it shows has its ``command.txt``, and the results index lists the rest as not
generated yet. No number on a results page is typed by hand.
"""

from __future__ import annotations

import argparse
import glob
import platform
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


@dataclass(frozen=True)
class Result:
    """One command and the files of its output folder that ``docs/results/<page>.md`` shows."""

    name: str  # the folder docs/results/<name>/
    page: str  # the page docs/results/<page>.md
    argv: tuple[str, ...]  # drake-contact's arguments; --output-dir is added
    keep: tuple[str, ...]  # files (or globs) of the output folder
    stdout: bool = False  # keep the printed output as output.txt
    cost: str = "seconds"  # "seconds", "minutes" or "hours" (on this 2-core machine)


def campaign(name, page, scenario, trials=30, workers=2, extra=()):
    argv = ("assess", scenario, "--trials", str(trials), "--workers", str(workers),
            "--baseline", "identity")  # fmt: skip
    return Result(name, page, argv, CAMPAIGN + tuple(extra), cost="hours")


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
    Result(
        "bench_law", "benchmarks", ("bench", "law"), ("bench.json",), stdout=True, cost="minutes"
    ),
    Result(
        "bench_station",
        "benchmarks",
        ("bench", "station", "--repeats", "3"),
        ("bench.json",),
        stdout=True,
        cost="minutes",
    ),
    Result(
        "bench_campaign",
        "benchmarks",
        ("bench", "campaign"),
        ("bench.json",),
        stdout=True,
        cost="hours",
    ),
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


def _versions() -> str:
    from importlib.metadata import version

    import drake_contact

    def git(*args):
        return subprocess.run(
            ["git", *args], cwd=DOCS, capture_output=True, text=True, check=True
        ).stdout

    try:
        # Dirty: a change to the code, not to the results this script writes.
        changed = git(
            "status", "--porcelain", "--untracked-files=no", "--", "..", ":(exclude)results"
        )
        commit = git("rev-parse", "--short", "HEAD").strip() + ("-dirty" if changed.strip() else "")
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    return (f"drake_contact {drake_contact.__version__} (git {commit}), "
            f"drake {version('drake')}, python {platform.python_version()}")  # fmt: skip


def generate(result: Result, root: Path = RESULTS_DIR) -> float:
    """Runs the result's command and keeps its files; returns the wall time (s)."""
    with tempfile.TemporaryDirectory(prefix=f"make_results_{result.name}_") as tmp:
        out = Path(tmp) / "out"
        argv = [sys.executable, "-m", "drake_contact.cli", *result.argv, "--output-dir", str(out)]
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
        (target / "command.txt").write_text(f"{command_line(result)}\n{_versions()}\n")
    print(f"[{result.name}] {wall:.0f} s: kept {', '.join(p.name for p in kept)}", flush=True)
    return wall


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", action="append", metavar="NAME", help="one result (repeatable)")
    parser.add_argument("--list", action="store_true", help="list the results and their state")
    parser.add_argument("--results-dir", default=str(RESULTS_DIR), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    root = Path(args.results_dir)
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
