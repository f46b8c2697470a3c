"""Declared fields: a field of a typed block (the law's ``ModulationParams``, a scenario's blocks)
carries its unit, its range, its allowed values, the combinations it allows with other fields and
its meaning beside it, in one ``declared(...)`` call; its type is its annotation. One function,
``check_block``, checks a block (a dataclass instance, or the plain mapping a YAML file gave for
it) against those declarations, so every range is written once, where the field is.

A failure is a ``ValueError`` (``checks.fail``) naming the field with the caller's prefix
(``modulation.rho``), the value as given and what is allowed. ``config_fields`` copies a block's
declared fields into another dataclass (a scenario's block made from the law's parameters),
mapping numpy types to the YAML types ``pydrake.common.yaml`` loads.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import operator
import types
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from drake_contact import checks as _v

#: Key of a field's ``metadata`` that holds its ``Declaration``.
KEY = "declared"


@dataclass(frozen=True)
class Rule:
    """An allowed combination, declared beside the field it names when broken.

    ``test(block, root)`` is True when the combination holds (``root``: the whole object being
    checked, e.g. the scenario, for rules across blocks); ``allowed`` is what the message says
    is allowed, formatted with the block's fields (``{rho}``), ``{root}`` and ``{prefix}`` (the
    block's, e.g. ``modulation.``), or a function of ``(block, root, prefix)`` that says it. ``reads``: the other
    fields it depends on (a rule that reads a field derived later is checked after the
    derivation, by the block built from the derived values)."""

    test: Callable[[object, object], bool]
    allowed: str | Callable[[object, object, str], str]
    reads: tuple[str, ...] = ()


@dataclass(frozen=True)
class Declaration:
    """A field's unit, range and meaning (``declared``)."""

    unit: str = ""
    doc: str = ""
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    choices: tuple | Callable[[], tuple] | None = None
    size: int | None = None  # a vector's length, a square matrix's order, when fixed
    spd: bool = False  # a matrix: symmetric positive definite
    rules: tuple[Rule, ...] = ()
    #: the fields this one derives at load when it is set (``scenario.derive``)
    derives: tuple[str, ...] = ()

    def allowed_choices(self) -> tuple | None:
        return self.choices() if callable(self.choices) else self.choices

    def range_text(self) -> str:
        """The range as the messages and the docs say it, e.g. ``> 0`` or ``>= 0, < 1``."""
        parts = [
            f"{op} {bound}" if isinstance(bound, int) else f"{op} {bound:g}"
            for op, bound in ((">", self.gt), (">=", self.ge), ("<", self.lt), ("<=", self.le))
            if bound is not None
        ]
        return ", ".join(parts)


def declared(default=dataclasses.MISSING, *, factory=None, **declaration) -> dataclasses.Field:
    """A dataclass field with its ``Declaration`` (keyword arguments of it) in its metadata;
    ``factory`` makes a mutable default (a list)."""
    if factory is not None:
        return dataclasses.field(
            default_factory=factory, metadata={KEY: Declaration(**declaration)}
        )
    return dataclasses.field(default=default, metadata={KEY: Declaration(**declaration)})


def declaration(field: dataclasses.Field) -> Declaration:
    return field.metadata.get(KEY) or Declaration()


# --- types ------------------------------------------------------------------------------------


def _optional(annotation) -> tuple[object, bool]:
    """``(the type without None, whether None is allowed)``."""
    if isinstance(annotation, types.UnionType) or typing.get_origin(annotation) is typing.Union:
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        nullable = len(args) < len(typing.get_args(annotation))
        return (args[0] if len(args) == 1 else functools.reduce(operator.or_, args)), nullable
    return annotation, False


def kind_of(annotation) -> str:
    """``"float"``, ``"int"``, ``"bool"``, ``"str"``, ``"vector"``, ``"matrix"``, ``"strings"``,
    ``"block"`` (a nested dataclass or Drake config struct) or ``"blocks"`` (a list of
    dataclasses) of a field's type."""
    t, _ = _optional(annotation)
    if t is np.ndarray:
        return "matrix"
    if t in (float, int, bool, str):
        return t.__name__
    if typing.get_origin(t) is dict:
        return "mapping"
    if typing.get_origin(t) is list:
        (inner,) = typing.get_args(t)
        if inner is str:
            return "strings"
        if inner is float:
            return "vector"
        if typing.get_origin(inner) is list:
            return "matrix"
        if isinstance(inner, type) and dataclasses.is_dataclass(inner):
            return "blocks"
    if isinstance(t, type) and (dataclasses.is_dataclass(t) or hasattr(t, "__fields__")):
        return "block"
    raise TypeError(f"declared: no kind for the type {annotation!r}")


def block_type(annotation):
    """The block class of a ``"block"`` or ``"blocks"`` field's type."""
    t, _ = _optional(annotation)
    if typing.get_origin(t) is list:
        (t,) = typing.get_args(t)
    return t


def type_text(annotation) -> str:
    """The type as a user writes it, for the messages (``a finite real number``, ...)."""
    kind = kind_of(annotation)
    _, nullable = _optional(annotation)
    text = {
        "float": "a finite real number",
        "int": "a whole number",
        "bool": "true or false",
        "str": "a string",
        "vector": "a list of finite numbers",
        "matrix": "a square matrix (a list of rows of finite numbers)",
        "strings": "a list of strings",
        "block": "a mapping of fields",
        "blocks": "a list of mappings of fields",
        "mapping": "a mapping of names to blocks",
    }[kind]
    return text + (", or null" if nullable else "")


@typing.no_type_check
def hints(cls) -> dict:
    """``{field: type}`` of a dataclass, its string annotations resolved."""
    return typing.get_type_hints(cls)


# --- checks -----------------------------------------------------------------------------------


def _is_real(value) -> bool:
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool | np.bool_
    )


def _bounds(name: str, value: float, d: Declaration, shown) -> None:
    for ok, op, bound in (
        (d.gt is None or value > d.gt, ">", d.gt),
        (d.ge is None or value >= d.ge, ">=", d.ge),
        (d.lt is None or value < d.lt, "<", d.lt),
        (d.le is None or value <= d.le, "<=", d.le),
    ):
        if not ok:
            what = d.range_text()
            _v.fail(
                name,
                shown,
                what + (f" ({d.unit})" if d.unit else "") if what else f"{op} {bound:g}",
            )


def check_value(name: str, value, annotation, d: Declaration) -> None:
    """One field's value against its type and declaration (its rules excepted: ``check_block``)."""
    kind = kind_of(annotation)
    _, nullable = _optional(annotation)
    if value is None:
        if not nullable:
            _v.fail(name, value, type_text(annotation))
        return
    if kind == "block":
        block, _ = _optional(annotation)
        if not isinstance(value, Mapping | block):
            _v.fail(name, value, f"a {block.__name__} (a mapping of its fields)")
        return
    if kind == "blocks":
        block = block_type(annotation)
        if not isinstance(value, list | tuple) or not all(
            isinstance(item, Mapping | block) for item in value
        ):
            _v.fail(name, value, f"a list of {block.__name__} (mappings of its fields)")
        return
    if kind == "mapping":  # Drake's named blocks (lcm_buses, model_drivers): Drake reads them
        if not isinstance(value, Mapping):
            _v.fail(name, value, "a mapping of names to blocks")
        return
    if kind == "bool":
        if not isinstance(value, bool | np.bool_):
            _v.fail(name, value, "true or false")
        return
    if kind == "str":
        if not isinstance(value, str):
            _v.fail(name, value, _choices_text(d) or "a string")
        choices = d.allowed_choices()
        if choices is not None and value not in choices:
            _v.fail(name, value, _choices_text(d))
        return
    if kind == "strings":
        if not isinstance(value, list | tuple) or not all(isinstance(s, str) for s in value):
            _v.fail(name, value, "a list of strings")
        return
    if kind in ("float", "int"):
        if not _is_real(value) or (kind == "int" and not isinstance(value, int | np.integer)):
            _v.fail(name, value, _number_text(kind, d))
        if not math.isfinite(float(value)):
            _v.fail(name, value, _number_text(kind, d))
        _bounds(name, float(value), d, value)
        return
    if kind == "vector":
        array = _numbers(name, value, 1, annotation, d)
        if d.size is not None and array.shape[0] != d.size:
            _v.fail(name, value, f"a list of {d.size} finite numbers")
        for x in array:
            _bounds(name, float(x), d, value)
        return
    if kind == "matrix":
        array = _numbers(name, value, 2, annotation, d)
        n = array.shape[0]
        if array.shape != (n, n) or n < 1 or (d.size is not None and n != d.size):
            _v.fail(name, value, f"a square matrix of {d.size or 'd'} rows of finite numbers")
        if d.spd:
            _v.spd_matrix(name, array, n)
        return


def _numbers(name, value, ndim: int, annotation, d: Declaration) -> np.ndarray:
    try:
        shaped = np.ndim(value) == ndim
    except ValueError:  # a ragged list
        shaped = False
    if isinstance(value, str | bool | Mapping) or not shaped:
        _v.fail(name, value, type_text(annotation))
    flat = np.asarray(value, dtype=object).ravel()
    if not all(_is_real(x) for x in flat):
        _v.fail(name, value, type_text(annotation))
    array = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(array)):
        _v.fail(name, value, "finite entries (no NaN or inf)")
    return array


def _choices_text(d: Declaration) -> str:
    choices = d.allowed_choices()
    return "one of " + ", ".join(repr(c) for c in choices) if choices is not None else ""


def _number_text(kind: str, d: Declaration) -> str:
    base = "a finite real number" if kind == "float" else "a whole number"
    r = d.range_text()
    return f"{base} {r}" + (f" ({d.unit})" if d.unit else "") if r else base


#: Declarations of the fields of classes that are not ours (Drake's config structs), by class.
_STRUCTS: dict[type, dict[str, Declaration]] = {}


def declare_struct(cls, **declarations: Declaration) -> dict[str, Declaration]:
    """Declares the fields of a class that is not ours (one of Drake's config structs, whose
    fields are its ``__fields__``), so ``check_block`` checks it as it checks ours."""
    _STRUCTS[cls] = declarations
    return declarations


@dataclass(frozen=True)
class Field:
    """A declared field: its name, type, declaration and default."""

    name: str
    type: object
    declaration: Declaration
    default: object


def fields_of(cls) -> list[Field]:
    """The declared fields of a dataclass, or of a struct ``declare_struct`` declared."""
    if dataclasses.is_dataclass(cls):
        types_ = hints(cls)
        out = []
        for f in dataclasses.fields(cls):
            default = f.default
            if f.default_factory is not dataclasses.MISSING:
                default = f.default_factory
            out.append(Field(f.name, types_[f.name], declaration(f), default))
        return out
    declarations = _STRUCTS.get(cls)
    if declarations is None:
        raise TypeError(f"declared: {cls.__name__}'s fields are not declared (declare_struct)")
    instance = cls()
    return [
        Field(f.name, f.type, declarations.get(f.name, Declaration()), getattr(instance, f.name))
        for f in cls.__fields__
    ]


class _Fields:
    """A block's fields as attributes, from an instance or a plain mapping (missing keys take the
    declared defaults), for the rules' tests and messages."""

    def __init__(self, cls, values):
        self.__dict__.update(_cls=cls, _values=values)

    def __getattr__(self, name):
        values = self.__dict__["_values"]
        if isinstance(values, Mapping):
            if name in values:
                return values[name]
            for f in fields_of(self.__dict__["_cls"]):
                if f.name == name:
                    return f.default() if callable(f.default) else f.default
            raise AttributeError(name)
        return getattr(values, name)


def check_block(
    cls,
    block,
    prefix: str = "",
    *,
    root=None,
    derived: frozenset[str] = frozenset(),
    rules: bool = True,
) -> None:
    """Checks every declared field of ``block`` (an instance of ``cls``, or the mapping of its
    fields a YAML file gave), then every rule (unless ``rules`` is false), in field order;
    ``prefix`` starts each name (``"modulation."``), ``root`` is what the rules see as the whole
    (the scenario). Rules reading a field in ``derived`` are left to the check after the
    derivation. Nested blocks are not entered (``scenario.validate`` walks them)."""
    fields = fields_of(cls)
    view = _Fields(cls, block)
    for f in fields:
        if isinstance(block, Mapping) and f.name not in block:
            continue
        check_value(prefix + f.name, getattr(view, f.name), f.type, f.declaration)
    if not rules:
        return
    for f in fields:
        for rule in f.declaration.rules:
            if derived & {f.name, *rule.reads}:
                continue
            whole = root if root is not None else view
            if not rule.test(view, whole):
                allowed = rule.allowed
                if callable(allowed):
                    allowed = allowed(view, whole, prefix)
                else:
                    allowed = allowed.format_map(_Format(view, whole, prefix))
                _v.fail(prefix + f.name, getattr(view, f.name), allowed)


class _Format(dict):
    def __init__(self, view, root, prefix):
        super().__init__(root=root, prefix=prefix)
        self.view = view

    def __missing__(self, key):
        return getattr(self.view, key)


# --- blocks made from another block's declarations ---------------------------------------------


def yaml_type(annotation):
    """The type a YAML block holds for a declared field (numpy matrices as lists of rows)."""
    t, nullable = _optional(annotation)
    if t is np.ndarray:
        t = list[list[float]]
    return t | None if nullable else t


def config_fields(cls) -> list[tuple[str, object, dataclasses.Field]]:
    """``cls``'s declared fields as ``dataclasses.make_dataclass`` field specs of the YAML
    types (``yaml_type``), with the same defaults and declarations."""
    specs = []
    types_ = hints(cls)
    for f in dataclasses.fields(cls):
        copy = dataclasses.field(default=f.default, metadata=f.metadata)
        if f.default_factory is not dataclasses.MISSING:
            copy = dataclasses.field(default_factory=f.default_factory, metadata=f.metadata)
        specs.append((f.name, yaml_type(types_[f.name]), copy))
    return specs


def own_fields(cls) -> list[tuple[str, object, dataclasses.Field]]:
    """The fields a class declares in its own body, as ``make_dataclass`` specs."""
    types_ = hints(cls)
    specs = []
    for name in cls.__dict__.get("__annotations__", {}):
        value = cls.__dict__.get(name, dataclasses.MISSING)
        if not isinstance(value, dataclasses.Field):
            value = dataclasses.field(default=value)
        specs.append((name, types_[name], value))
    return specs


def block_with(params_cls, *, before=()):
    """A class decorator (on a plain class, not a dataclass): the dataclass of ``params_cls``'s declared fields (``config_fields``)
    between the decorated class's own fields named in ``before`` and the rest, with the class's
    name, module, docstring and methods. So a field added to ``params_cls`` is in the block."""

    def make(cls):
        own = {s[0]: s for s in own_fields(cls)}
        first = [own[n] for n in before]
        rest = [s for n, s in own.items() if n not in before]
        namespace = {
            k: v
            for k, v in cls.__dict__.items()
            if k not in own
            and k not in ("__dict__", "__weakref__", "__annotations__", "__init__", "__repr__")
            and not k.startswith("__dataclass")
        }
        made = dataclasses.make_dataclass(
            cls.__name__, [*first, *config_fields(params_cls), *rest], namespace=namespace
        )
        made.__module__ = cls.__module__
        made.__qualname__ = cls.__qualname__
        made.__doc__ = cls.__doc__
        return made

    return make
