"""The numbers of every shipped scenario, as a fingerprint to compare before and after a change
that must not change them (a refactor, a move of code).

    python tests/fingerprint.py write before.json     # at the commit before the change
    python tests/fingerprint.py compare before.json   # after it: lists every number that moved

For each scenario in ``drake_contact/scenarios/`` (the law's case, and with ``--baseline`` the
M = I case too) it records every metric of ``RunScenario`` (but the wall-clock ones) as its exact
``repr`` and a SHA-256 of each log array's bytes. Nothing here is a stored expected output: the
file is written by the command at one commit and compared by it at another.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import sys
from pathlib import Path

#: Metrics of the wall clock: they differ between any two runs.
WALL_CLOCK = {"wall_time", "realtime_factor"}


def fingerprint(name: str, baseline: bool, overrides=()) -> dict:
    import numpy as np

    from drake_contact.run import RunScenario, without_modulation
    from drake_contact.scenario import load_setup

    setup = load_setup(name, overrides=list(overrides))
    cases = {"law": setup}
    if baseline:
        cases["identity"] = without_modulation(setup)
    out = {}
    for case, s in cases.items():
        result = RunScenario(s)
        metrics = {
            k: repr(v) for k, v in dataclasses.asdict(result.metrics).items() if k not in WALL_CLOCK
        }
        logs = result.logs.arrays() if hasattr(result.logs, "arrays") else dict(result.logs)
        digests = {
            k: hashlib.sha256(np.ascontiguousarray(v).tobytes()).hexdigest()
            for k, v in sorted(logs.items())
        }
        out[case] = {"metrics": metrics, "logs": digests}
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("action", choices=["write", "compare"])
    parser.add_argument("file")
    parser.add_argument("--only", nargs="*", help="these scenarios only")
    parser.add_argument("--baseline", action="store_true", help="the M = I case too")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a field of every scenario (e.g. duration=0.5)",
    )
    args = parser.parse_args(argv)
    from drake_contact.scenario import scenario_names

    names = args.only or list(scenario_names())
    if args.action == "write":
        result = {}
        for name in names:
            print(f"{name} ...", flush=True)
            result[name] = fingerprint(name, args.baseline, args.set)
        Path(args.file).write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
        return 0
    before = json.loads(Path(args.file).read_text())
    moved = 0
    for name in names:
        if name not in before:
            print(f"{name}: not in {args.file}")
            moved += 1
            continue
        now = fingerprint(name, "identity" in before[name], args.set)
        for case, parts in before[name].items():
            for part, values in parts.items():
                for key, value in values.items():
                    new = now[case][part].get(key)
                    if new != value:
                        moved += 1
                        print(f"{name} {case} {part}.{key}: {value} -> {new}")
                for key in set(now[case][part]) - set(values):
                    moved += 1
                    print(f"{name} {case} {part}.{key}: new")
        print(f"{name}: compared", flush=True)
    print("identical" if not moved else f"{moved} numbers differ")
    return 1 if moved else 0


if __name__ == "__main__":
    sys.exit(main())
