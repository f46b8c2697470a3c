"""Scenario files and ``--set`` overrides: a named scenario (``base:`` chains), a YAML file's fields
over it, then dotted ``KEY=VALUE`` overrides, each checked against the schema and named when bad.
``load_setup`` is the edge: the one call that turns them into a ``Setup``."""

import dataclasses
import typing
from importlib import resources
from pathlib import Path

from pydrake.common.yaml import yaml_dump, yaml_dump_typed, yaml_load, yaml_load_typed

from drake_contact.declared import fields_of
from drake_contact.scenario import schema
from drake_contact.scenario.derive import underived_force_row
from drake_contact.scenario.schema import CONTACT_PRESETS, Scenario
from drake_contact.scenario.setup import Setup, derived, resolve, variant
from drake_contact.scenario.validate import check_declared
from drake_contact.scenario.yaml_text import load_yaml, read_text


def _preset_layer(data: dict, layer: dict) -> None:
    """A layer (a scenario file, the ``--set`` overrides) that names a contact preset resets the
    preset's fields it does not give itself, so they take the new preset's values."""
    contact = layer.get("contact") or {}
    if not isinstance(contact, dict) or not isinstance(contact.get("preset"), str):
        return
    target = data.get("contact") or {}
    if isinstance(target, dict):
        for key in CONTACT_PRESETS.get(contact["preset"], {}):
            if key not in contact:
                target.pop(key, None)


def scenario_names() -> list[str]:
    folder = resources.files("drake_contact") / "scenarios"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


def _named_yaml(name: str) -> str:
    if name not in scenario_names():
        raise ValueError(
            f"scenario = {name!r} is unknown: allowed one of {', '.join(scenario_names())}"
        )
    return (resources.files("drake_contact") / "scenarios" / f"{name}.yaml").read_text()


#: Keys of the layout before Drake's ``MultibodyPlantConfig`` was embedded, and where they are now.
MOVED_KEYS = {
    "plant.gravity": "gravity",
    "plant.contact": "contact",
    "plant.surface_geometry": "surface.collision_geometry",
}


#: Keys that are gone, and why.
REMOVED_KEYS = {
    "modulation.entry_velocity": (
        "Proposition 4 now takes each entry's own measured state (modulation.eta_bar alone)"
    ),
}


def _unknown_key(key: str, known) -> ValueError:
    if key in REMOVED_KEYS:
        return ValueError(f"key = {key!r} is unknown: {REMOVED_KEYS[key]}")
    for old, new in MOVED_KEYS.items():
        if key == old or key.startswith(old + "."):
            return ValueError(f"key = {key!r} is unknown: it moved to {new + key[len(old) :]!r}")
    return ValueError(f"key = {key!r} is unknown: allowed fields {', '.join(sorted(known))}")


def _check_keys(data, cls, prefix: str = "") -> None:
    """Names the first key of ``data`` that ``cls``'s schema does not have (dotted, from the top)."""
    if not isinstance(data, dict):
        return
    fields = _fields_of(cls)
    for key, value in data.items():
        dotted = f"{prefix}{key}"
        if key not in fields:
            raise _unknown_key(dotted, fields)
        entries = _mapping_of(fields[key])
        if entries is not None and isinstance(value, dict):
            # A mapping of blocks (Drake's ``lcm_buses``, ``model_drivers``): each value one, of
            # the type its YAML tag names (``!IiwaDriver``), the first one without a tag.
            for name, item in value.items():
                _check_keys(
                    _untagged(item), _tagged(item, entries, f"{dotted}.{name}"), f"{dotted}.{name}."
                )
            continue
        items = _list_block_of(fields[key])
        if items is not None and isinstance(value, list):  # a list of blocks: each one's keys
            for i, item in enumerate(value):
                _check_keys(item, items, f"{dotted}[{i}].")
            continue
        block = _block_of(fields[key])
        if block is not None:
            _check_keys(value, block, dotted + ".")


def _from_data(data: dict, where: str) -> Scenario:
    try:
        _check_keys(data, Scenario)
    except ValueError as error:
        raise ValueError(f"{where} is invalid: {error}") from None
    check_declared(data)  # each value as written, named by its key, before Drake reads it
    try:
        return yaml_load_typed(schema=Scenario, data=yaml_dump_plain(data))
    except (RuntimeError, ValueError, TypeError, AssertionError) as error:
        raise ValueError(f"{where} is invalid: {' '.join(str(error).split())}") from None


def yaml_dump_plain(data) -> str:
    """Plain data (dicts, lists, scalars) as YAML text, with Drake's writer (no PyYAML)."""
    return yaml_dump(data)


def scenario_to_dict(scenario: Scenario) -> dict:
    return yaml_load(data=yaml_dump_typed(scenario)) or {}


def _set_dotted(data: dict, key: str, value) -> None:
    """Sets ``data[a][b]...[leaf] = value`` for ``key = "a.b...leaf"``, checked against the
    schema (a block that is ``None`` by default, like ``push``, is created)."""
    node, cls = data, Scenario
    parts = key.split(".")
    for part in parts[:-1]:
        block = _block_of(_fields_of(cls).get(part))
        if block is None:
            if any(key.startswith(old + ".") or key == old for old in MOVED_KEYS):
                raise _unknown_key(key, ())
            raise ValueError(f"key = {key!r} is unknown: no block {part!r}")
        if not isinstance(node.get(part), dict):
            node[part] = {}
        node, cls = node[part], block
    known = set(_fields_of(cls))
    if parts[-1] not in known:
        raise _unknown_key(key, known)
    node[parts[-1]] = value


def _is_block(cls) -> bool:
    """A dataclass of ours or a Drake config struct (``__fields__``, as ``yaml_load_typed``)."""
    return dataclasses.is_dataclass(cls) or hasattr(cls, "__fields__")


def _fields_of(cls) -> dict:
    """``{name: type}`` of a block's fields."""
    if dataclasses.is_dataclass(cls):
        return {f.name: f.type for f in dataclasses.fields(cls)}
    return {f.name: f.type for f in cls.__fields__}


def _mapping_of(field_type):
    """The blocks a value of a ``dict[str, X]`` (or ``dict[str, X | Y]``) field may be, in order,
    or None for any other field."""
    if typing.get_origin(field_type) is dict:
        _, value = typing.get_args(field_type)
        options = typing.get_args(value) or (value,)
        blocks = tuple(t for t in options if isinstance(t, type) and _is_block(t))
        if blocks:
            return blocks
    return None


def _tagged(item, blocks, where: str):
    """The block a mapping's value is: the one its ``!Tag`` names, or the first."""
    tag = item.get("_tag") if isinstance(item, dict) else None
    if tag is None:
        return blocks[0]
    for block in blocks:
        if tag == f"!{block.__name__}":
            return block
    names = ", ".join(f"!{b.__name__}" for b in blocks)
    raise ValueError(f"{where} = {tag} is unknown: allowed one of {names}")


def _untagged(item):
    return {k: v for k, v in item.items() if k != "_tag"} if isinstance(item, dict) else item


def _block_of(field_type):
    """The block a field holds (``X`` or ``X | None``), or None for a plain value (a mapping of
    blocks included: ``_mapping_of``)."""
    if _mapping_of(field_type) is not None:
        return None
    if isinstance(field_type, str):
        field_type = getattr(schema, field_type, None)
    if isinstance(field_type, type) and _is_block(field_type):
        return field_type
    for arg in typing.get_args(field_type):
        if isinstance(arg, type) and _is_block(arg):
            return arg
    return None


def _list_block_of(field_type):
    """The block of a ``list[X]`` (or ``list[X] | None``) field's items, or None."""
    for t in (field_type, *typing.get_args(field_type)):
        if typing.get_origin(t) is list:
            (item,) = typing.get_args(t)
            if isinstance(item, type) and _is_block(item):
                return item
    return None


def _schema_at(parts: list[str]):
    cls = Scenario
    for part in parts:
        cls = _block_of(_fields_of(cls)[part])
    return cls


def parse_override(text: str) -> tuple[str, object]:
    """``"modulation.omega=5"`` -> ``("modulation.omega", 5)``; the value is read as YAML."""
    if "=" not in text:
        raise ValueError(f"--set {text!r} is invalid: allowed KEY=VALUE, e.g. modulation.omega=5")
    key, raw = text.split("=", 1)
    if not key.strip() or any(not part for part in key.strip().split(".")):
        raise ValueError(f"--set {text!r} is invalid: allowed KEY=VALUE, e.g. modulation.omega=5")
    value = load_yaml(f"value: {raw}", f"--set {key} = {raw!r}")["value"]
    return key.strip(), value


def load_setup(
    name: str | None = None,
    scenario_file: str | Path | None = None,
    overrides: list[str] = (),
) -> Setup:
    """A named scenario, then a YAML file's fields over it (the file may start from another with
    ``base:``, a named scenario or a file beside it), then ``KEY=VALUE`` overrides, as a ``Setup``
    (``resolve``: checked, derived and validated once): what every command, notebook and study
    starts from. An empty file is no overrides."""
    if name is not None and not isinstance(name, str):
        raise TypeError(f"name = {name!r} is invalid: allowed a scenario's name (a string)")
    if scenario_file is not None and not isinstance(scenario_file, str | Path):
        raise TypeError(f"scenario_file = {scenario_file!r} is invalid: allowed a path")
    data = _resolve_base({"base": name}, "scenario") if name is not None else {}
    if scenario_file is not None:
        path = Path(scenario_file)
        where = f"--scenario-file = {str(path)!r}"
        text = read_text(path, where)
        extra = _resolve_base(_read_yaml(text, where), where, path.parent, (str(path.resolve()),))
        _preset_layer(data, extra)
        _merge(data, extra)
    _set_overrides(data, overrides, check_each=True)
    return resolve(_from_data(data, f"scenario {name or scenario_file}"))


def _set_overrides(data: dict, overrides, check_each: bool = False) -> None:
    """Sets the dotted ``KEY=VALUE`` ``overrides`` in ``data``, a layer naming a contact preset
    resetting that preset's fields first (``_preset_layer``). ``check_each``: each value is
    checked alone against its field's declaration, so a bad one is named by its ``--set``."""
    if isinstance(overrides, str) or not all(isinstance(t, str) for t in overrides):
        raise TypeError(
            f"overrides = {overrides!r} is invalid: allowed a list of 'KEY=VALUE' strings"
        )
    layer = {}
    for text in overrides:
        _set_dotted(layer, *parse_override(text))
    _preset_layer(data, layer)
    for text in overrides:
        key, value = parse_override(text)
        _set_dotted(data, key, value)
        if check_each:
            alone = {}
            _set_dotted(alone, key, value)
            try:
                check_declared(alone)
            except ValueError as error:
                raise ValueError(f"--set {error}") from None


def apply_overrides(scenario: Scenario, overrides) -> Scenario:
    """``scenario`` with dotted ``KEY=VALUE`` overrides applied, derived fields refreshed: what
    its ``force_design`` derived is derived again from the changed scenario (a different value
    written by an override is still refused)."""
    data = scenario_to_dict(underived_force_row(scenario))
    _set_overrides(data, overrides)
    return derived(_from_data(data, f"scenario {scenario.name}"))


def checked_overrides(scenario: Scenario, overrides) -> Scenario:
    """``scenario`` with dotted ``KEY=VALUE`` overrides applied and every field checked against
    its declaration (``check_declared``: ranges and rules), not derived: a study checks the
    values it will set before it runs anything, so a bad one is named as the field it sets."""
    data = scenario_to_dict(underived_force_row(scenario))
    _set_overrides(data, overrides)
    changed_scenario = _from_data(data, f"scenario {scenario.name}")
    check_declared(changed_scenario)
    return changed_scenario


def trial_setup(scenario_yaml: str, overrides=(), **changes) -> Setup:
    """A campaign trial's ``Setup`` (an edge: a worker has the campaign's scenario as text): the
    campaign's resolved scenario, the trial's dotted ``overrides`` over it (derived there, at the
    campaign's start, so a ``nominal.form: paper`` is fitted once for the campaign and kept),
    then ``changes`` (its case and draws, as ``Setup.varied`` takes them), resolved."""
    scenario = yaml_load_typed(schema=Scenario, data=scenario_yaml)
    if overrides:
        scenario = apply_overrides(scenario, overrides)
    # The nominal DS as the campaign derived it (``nominal.form: paper`` is fitted from the
    # scenario's own start): kept, so that resolving the trial does not fit it to its start.
    kept = dataclasses.replace(scenario.nominal, form="matrices")
    return resolve(variant(scenario, nominal=kept, **changes))


def _resolve_base(data: dict, where: str, folder: Path | None = None, chain=()) -> dict:
    """A scenario may start from another: ``base: leave`` (a named scenario) or, in a file,
    ``base: other.yaml`` (a file beside it) is loaded, then this layer's fields are merged over
    it (nested blocks field by field). A chain that comes back to a scenario is named."""
    base = data.pop("base", None)
    if base is None:
        return data
    if not isinstance(base, str):
        raise ValueError(f"{where}: base = {base!r} is invalid: allowed a scenario's name or file")
    if folder is not None and base.endswith((".yaml", ".yml")):
        path = (folder / base).resolve()
        key, text, below, named = str(path), None, path.parent, f"base = {str(path)!r}"
        text = read_text(path, f"{where}: {named}")
    else:
        key, text, below, named = base, _named_yaml(base), None, f"scenario = {base!r}"
    if key in chain:
        loop = " -> ".join([*chain, key])
        raise ValueError(f"{where}: base = {base!r} is invalid: the base: chain loops ({loop})")
    merged = _resolve_base(_read_yaml(text, named), named, below, (*chain, key))
    _preset_layer(merged, data)
    _merge(merged, data)
    return merged


def _read_yaml(text: str, where: str) -> dict:
    """A scenario layer's mapping (an empty text is no fields), its values checked against their
    declarations: a one-line ValueError naming the file and the key."""
    data = load_yaml(text, where)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError(f"{where} is invalid: allowed a YAML mapping of fields, not {data!r}")
    try:
        _check_keys({k: v for k, v in data.items() if k != "base"}, Scenario)
        check_declared({k: v for k, v in data.items() if k != "base"})
    except ValueError as error:
        raise ValueError(f"{where}: {error}") from None
    return data


def _type_name(field_type) -> str:
    return getattr(field_type, "__name__", None) or str(field_type).replace("typing.", "")


def _merge(base: dict, extra: dict) -> None:
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            _merge(base[key], value)
        else:
            base[key] = value


def scenario_yaml(scenario: Scenario) -> str:
    """The scenario as YAML, complete: every field of every block in schema order, a field that
    is null written ``null`` (Drake's ``yaml_dump_typed`` leaves them out, so a dump read over
    a named scenario would take that scenario's value instead). Loading it gives the scenario."""
    import yaml

    class Dumper(yaml.SafeDumper):
        pass

    def lists(dumper, data):  # a vector, or a matrix's row, on one line (as Drake writes them)
        flow = all(not isinstance(x, list | dict) for x in data)
        return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)

    def mappings(dumper, data):  # a block a tag chose (``model_drivers``) keeps its ``!Tag``
        if "_tag" in data:
            rest = {k: v for k, v in data.items() if k != "_tag"}
            return dumper.represent_mapping(data["_tag"], rest)
        return dumper.represent_dict(data)

    Dumper.add_representer(list, lists)
    Dumper.add_representer(dict, mappings)
    return yaml.dump(
        _with_nulls(scenario_to_dict(scenario), Scenario), Dumper=Dumper,
        sort_keys=False, default_flow_style=False, width=100, allow_unicode=True,
    )  # fmt: skip


def _with_nulls(data: dict, cls) -> dict:
    out = {}
    for f in fields_of(cls):
        value = data.get(f.name)
        block, items = _block_of(f.type), _list_block_of(f.type)
        if isinstance(value, dict) and block is not None and (dataclasses.is_dataclass(block)):
            value = _with_nulls(value, block)
        elif isinstance(value, list) and items is not None:
            value = [_with_nulls(item, items) for item in value]
        out[f.name] = value
    return out


def dump_scenario(scenario: Scenario, path: Path) -> None:
    """``scenario.yaml`` beside a result: ``scenario_yaml``, written whole."""
    from drake_contact.outputs.files import write_text

    write_text(path, scenario_yaml(scenario))
