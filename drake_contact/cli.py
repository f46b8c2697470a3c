"""The ``drake-contact`` command."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from drake_contact import __version__


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


def _bench(args) -> int:
    from drake_contact import benchmarks

    out = Path(args.output_dir) if args.output_dir else None
    if args.what == "law":
        benchmarks.print_law(benchmarks.bench_law(dim=args.dim, output_dir=out))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-contact",
        description="Stable non-contact/contact transitions with modulated dynamical systems.",
    )
    parser.add_argument("--version", action="version", version=f"drake-contact {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    bench = sub.add_parser("bench", help="benchmarks (speed is measured here, not in tests)")
    bench.add_argument("what", choices=["law"])
    bench.add_argument("--dim", type=int, default=3, help="state dimension for 'law' (default 3)")
    bench.add_argument("--output-dir", default=None, help="write bench.json here")
    bench.set_defaults(handler=_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.handler(args)
    except (CliError, ValueError, KeyError, FileNotFoundError) as error:
        message = str(error).strip().strip("'\"")
        print(f"drake-contact: error: {' '.join(message.split())}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
