"""Bad values for every declared field of a scenario, generated from the declarations themselves
(``drake_contact.declared``): NaN, +-inf, just outside each bound, and each wrong type (a string, a
list, a bool, null where null is not allowed). Each is refused through ``load_setup`` and through
the CLI (``--set``): a ValueError whose message starts with the field's dotted key, one line on
stderr and exit status 2, before any simulation."""

import math

import pytest

from drake_contact import cli
from drake_contact.declared import _optional, block_type, fields_of, kind_of
from drake_contact.scenario import load_setup
from drake_contact.scenario.validate import _blocks

#: The scenario the values are set over: a 3-D arm scenario with a force row and Proposition 4.
BASE = "leave"


def _yaml(value) -> str:
    """A value as a ``--set`` writes it (YAML)."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    if isinstance(value, list):
        return "[" + ", ".join(_yaml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_yaml(v)}" for k, v in value.items()) + "}"
    return str(value)


def _outside(d, kind):
    """Values just outside each declared bound (for a vector: one entry outside)."""
    out = []
    step = 1 if kind == "int" else None
    if d.gt is not None:
        out.append(d.gt if step else float(d.gt))
    if d.ge is not None:
        out.append(d.ge - 1 if step else d.ge - max(1.0, abs(d.ge)))
    if d.lt is not None:
        out.append(d.lt if step else float(d.lt))
    if d.le is not None:
        out.append(d.le + 1 if step else d.le + max(1.0, abs(d.le)))
    return out


def bad_values(f) -> list:
    """What a field of declaration ``f.declaration`` and type ``f.type`` must refuse."""
    kind = kind_of(f.type)
    _, nullable = _optional(f.type)
    d = f.declaration
    null = [] if nullable else [None]
    if kind in ("float", "int"):
        values = [math.nan, math.inf, -math.inf, "abc", [1.0], True, *null, *_outside(d, kind)]
        return values + ([1.5] if kind == "int" else [])
    if kind == "bool":
        return ["maybe", 1, [True], *null]
    if kind == "str":
        return [5, [1.0], True, *null] + (["bogus"] if d.choices is not None else [])
    if kind == "vector":
        n = d.size or 3
        values = ["abc", 5, [math.nan] * n, [math.inf] * n, [[1.0] * n], [True] * n, *null]
        values += [[x] * n for x in _outside(d, "float")]
        return values + ([[1.0] * (n + 1)] if d.size else [])
    if kind == "matrix":
        return ["abc", [1.0, 2.0], [[math.nan, 0.0], [0.0, 1.0]], *null]
    if kind in ("block", "mapping"):
        return [5, "abc", [1.0]]
    if kind == "blocks":
        return [5, "abc", [1.0], {"modulus": [1e7, 1e8]}]
    return []


def cases():
    """``(the --set key, its bad value, the name the message must start with)``: every field of
    every block, and every field of a list of blocks' items (set as a list of one item)."""
    out = []
    for prefix, cls in _blocks():
        for f in fields_of(cls):
            if f.name == "description":  # any text is a description
                continue
            key = prefix + f.name
            for value in bad_values(f):
                out.append(pytest.param(key, value, key, id=f"{key}={_yaml(value)}"))
            if kind_of(f.type) == "blocks":
                for g in fields_of(block_type(f.type)):
                    for value in bad_values(g):
                        item = [{g.name: value}]
                        name = f"{key}[0].{g.name}"
                        out.append(pytest.param(key, item, name, id=f"{name}={_yaml(value)}"))
    return out


CASES = cases()


def test_every_declared_field_has_cases():
    names = {c.values[2] for c in CASES}
    for prefix, cls in _blocks():
        for f in fields_of(cls):
            assert f.name == "description" or prefix + f.name in names
            if kind_of(f.type) == "blocks":
                for g in fields_of(block_type(f.type)):
                    assert f"{prefix}{f.name}[0].{g.name}" in names


@pytest.mark.parametrize("key, value, name", CASES)
def test_load_setup_refuses_naming_the_field(key, value, name):
    with pytest.raises(ValueError) as info:
        load_setup(BASE, overrides=[f"{key}={_yaml(value)}"])
    message = str(info.value)
    assert message.startswith(f"--set {name} = "), message
    assert "\n" not in message


@pytest.mark.parametrize("key, value, name", CASES)
def test_cli_refuses_in_one_line_naming_the_field(key, value, name, tmp_path, capsys):
    out = tmp_path / "out"
    code = cli.main(["run", BASE, "--set", f"{key}={_yaml(value)}", "--output-dir", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"drake-contact: error: --set {name} = "), lines[0]
    assert not out.exists()  # refused before anything was written
