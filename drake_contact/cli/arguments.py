"""The checks of the command line's arguments, each naming the flag the user wrote, and the
one-line user error they raise."""

from __future__ import annotations

from pathlib import Path


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


def claim(args, kind: str, out: Path, scenario=None, resume=False, create=True) -> Path:
    """``--output-dir`` for this command (``outputs.files.claim_folder``): checked before any
    simulation (``create=False``), claimed when the command writes."""
    from drake_contact.outputs.files import claim_folder

    return claim_folder(
        out, kind, resume=resume, overwrite=getattr(args, "overwrite", False),
        scenario=getattr(scenario, "name", None), create=create,
    )  # fmt: skip


def as_flags(message: str, flags: dict) -> str:
    """A message of the API's names given with the CLI flags the user wrote."""
    for name, flag in flags.items():
        if message.startswith(name + " "):
            return flag + message[len(name) :]
    return message


def whole_numbers(name, text, count=None):
    values = floats(name, text)
    if any(v != int(v) or v < 1 for v in values) or (count and len(values) != count):
        shown = f"{count} " if count else ""
        raise CliError(
            f"--{name} = {text!r} is invalid: allowed {shown}comma-separated whole numbers >= 1"
        )
    return [int(v) for v in values]


def floats(name, text):
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise CliError(f"--{name} = {text!r} is invalid: allowed comma-separated numbers") from None


def at_least(name: str, value, low, kind="a whole number"):
    """A CLI argument's range check, naming its flag."""
    if not value >= low:
        raise CliError(f"--{name} = {value!r} is invalid: allowed {kind} >= {low}")
    return value


def check_replays(n) -> None:
    if n < 0:
        raise CliError(f"--replays = {n} is invalid: allowed a whole number >= 0")
