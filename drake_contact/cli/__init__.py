"""The ``drake-contact`` command: ``main`` calls the handler of the verb parsed, a user error
printed as one line with exit status 2."""

from __future__ import annotations

import sys

from drake_contact.cli.arguments import CliError
from drake_contact.cli.parser import build_parser

__all__ = ["CliError", "build_parser", "main"]


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)  # for the report's command line
    try:
        return args.handler(args)
    except (CliError, ValueError, KeyError, FileNotFoundError) as error:
        message = error.args[0] if isinstance(error, KeyError) and error.args else str(error)
        print(f"drake-contact: error: {' '.join(message.split())}", file=sys.stderr)
        return 2
    except RuntimeError as error:
        # A campaign's workers that cannot run (not the user's input). Its module is looked up,
        # not imported: the CLI starts without Drake.
        pool = sys.modules.get("drake_contact.studies.pool")
        if pool is None or not isinstance(error, pool.WorkerError):
            raise
        print(f"drake-contact: error: {error}", file=sys.stderr)
        return 1
