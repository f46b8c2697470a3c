"""The handler of ``drake-contact bench``: the benchmarks, where speed is measured."""

from __future__ import annotations

from pathlib import Path

from drake_contact.cli.arguments import CliError, at_least, claim


def bench_command(args) -> int:
    at_least("dim", args.dim, 2)
    at_least("repeats", args.repeats, 1)
    at_least("workers", args.workers, 1)
    if args.trials is not None:
        at_least("trials", args.trials, 1)
    out = claim(args, "bench", Path(args.output_dir)) if args.output_dir else None
    if args.what == "law":
        from drake_contact.bench.law import bench_law, print_law

        print_law(bench_law(dim=args.dim, output_dir=out))
    elif args.what == "campaign":
        from drake_contact.bench.campaign import (
            bench_assess,
            bench_campaign,
            print_assess,
            print_campaign,
        )

        if args.speedup:
            trials = 8 if args.trials is None else args.trials
            print_campaign(bench_campaign(args.scenario or "leave", trials, output_dir=out))
        else:
            trials = 30 if args.trials is None else args.trials
            result = bench_assess(args.scenario or "leave", trials, args.workers, output_dir=out)
            print_assess(result)
    elif args.what == "hardware":
        from drake_contact.bench.hardware import bench_hardware, print_hardware

        print_hardware(
            bench_hardware(
                args.scenario or "leave",
                duration=10.0 if args.duration is None else args.duration,
                output_dir=out,
            )
        )
    elif args.what == "scale":
        from drake_contact.bench.scale import bench_scale, print_scale

        duration = 0.2 if args.duration is None else args.duration
        if not duration > 0.0:
            raise CliError(f"--duration = {duration!r} is invalid: allowed a number > 0 (s)")
        trials = 1000 if args.trials is None else args.trials
        print_scale(
            bench_scale(args.scenario or "planar", trials, args.workers, duration, output_dir=out)
        )
    elif args.what == "station":
        from drake_contact.bench.station import bench_station, print_station

        result = bench_station(
            args.scenario or "leave", args.set or [], repeats=args.repeats, output_dir=out
        )
        print_station(result)
    return 0
