"""YAML text read as the scenario files are: PyYAML's safe loader, as Drake's ``yaml_load`` uses,
with YAML 1.2's floats (``1e-3`` is a number, not a string), a key given twice in one mapping
refused with its line, and the root's private keys (``_anchor: ...``) dropped as Drake drops them.
Every failure is a one-line ``ValueError`` that names where the text came from."""

from __future__ import annotations

import re
from pathlib import Path

import yaml

#: YAML 1.2's floats that YAML 1.1 (PyYAML) reads as strings: an exponent without a dot.
_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$")


class _Loader(yaml.SafeLoader):
    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            try:
                first = seen.get(key)
            except TypeError:  # an unhashable key: PyYAML's own error says it
                break
            if first is not None:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {key!r} is given twice (lines {first} and {line})",
                    key_node.start_mark,
                )  # fmt: skip
            seen[key] = line
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT, list("-+0123456789"))


def _tagged_mapping(loader, suffix, node):
    """A ``!Tag``ged mapping (``model_drivers: {iiwa14: !IiwaDriver {...}}``) as pydrake's
    ``yaml_load_data`` reads it: the mapping with its tag under ``_tag``, which the scenario's
    loader turns into the block the tag names."""
    if not isinstance(node, yaml.MappingNode):
        raise yaml.constructor.ConstructorError(
            None, None, f"the tag !{suffix} is allowed on a mapping only", node.start_mark
        )
    return {**loader.construct_mapping(node, deep=True), "_tag": f"!{suffix}"}


_Loader.add_multi_constructor("!", _tagged_mapping)


def _one_line(error: Exception) -> str:
    if isinstance(error, yaml.MarkedYAMLError):
        mark = error.problem_mark or error.context_mark
        problem = error.problem or error.context or ""
        where = f"line {mark.line + 1}" if mark is not None else ""
        return f"{where}: {problem}".strip(": ")
    return " ".join(str(error).split())[:200]


def load_yaml(text: str, where: str):
    """The data of YAML ``text`` (None for an empty text); ``where`` names it in a failure."""
    try:
        data = yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader
    except yaml.YAMLError as error:
        raise ValueError(f"{where} is invalid: not YAML ({_one_line(error)})") from None
    if isinstance(data, dict):
        data = {k: v for k, v in data.items() if not (isinstance(k, str) and k.startswith("_"))}
    return data


def read_text(path: Path, where: str) -> str:
    """A file's text (UTF-8); a missing, unreadable or undecodable file is named."""
    if not path.is_file():
        raise ValueError(f"{where} is invalid: allowed an existing file")
    try:
        return path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as error:
        raise ValueError(
            f"{where} is invalid: allowed a UTF-8 text file (byte {error.start} is not UTF-8)"
        ) from None
    except OSError as error:
        raise ValueError(f"{where} is invalid: unreadable ({error.strerror})") from None
