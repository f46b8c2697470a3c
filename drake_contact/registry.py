"""The package's extension points: stations, baselines and surface shapes, one registry each.

An entry is a frozen dataclass registered once (``register_station``, ``register_baseline``,
``register_surface_shape``) by the module that defines it; the scenario's validation, the CLI's
choices, the plots' and tables' labels and the run's dispatch look names up here, so adding one is
one module plus its registered entry (for a built-in, its module is listed in ``BUILTIN_MODULES``).
This module imports nothing of the package at import time: the built-in entries' modules are
imported on the first look-up, which keeps it free of import cycles.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

#: The name of the law's own case, beside the baselines' (records, plots, tables).
LAW = "modulated"
LAW_LABEL = "modulated"
LAW_COLOR = "tab:blue"

#: The modules that register the built-in entries of each kind, imported on its first look-up
#: (baselines and surface shapes need numpy only; stations import Drake).
BUILTIN_MODULES = {
    "baseline": ("drake_contact.law.baselines",),
    "surface shape": ("drake_contact.scenario.shapes",),
    "station": (
        "drake_contact.stations.planar",
        "drake_contact.stations.iiwa",
        "drake_contact.stations.ur5e",
    ),
}


@dataclass(frozen=True)
class BaselineEntry:
    """What runs instead of the law (``modulation.enabled: false``), every other part the same.

    ``acceleration(f, xdot, fade, params) -> a``: the commanded acceleration from the nominal DS's
    ``f``, the tool velocity ``xdot``, the law's fade-in ``fade`` near the surface (0 far, 1 at
    it) and the law's ``ModulationParams``. ``label`` and ``color`` are its plots' and tables'.
    ``follows_nominal``: its acceleration is ``f`` itself everywhere, so the free tool's path is
    the nominal DS's (what ``run.ending`` predicts to end a run once its task is over)."""

    name: str
    label: str
    color: str
    acceleration: Callable[..., Any]
    description: str = ""
    follows_nominal: bool = False


@dataclass(frozen=True)
class StationEntry:
    """A station and what it can do, read by the scenario's validation, the run and the studies.

    ``make_station(setup, meshcat=None) -> stations.Station`` builds it from a ``scenario.Setup``
    and ``set_initial_state(station, context, setup)`` starts it; ``dim`` is the dimension of its
    task space (2 or 3), ``tool_body`` the model instance of its tool, and
    ``make_control_plant(gravity=...)`` its robot alone (an arm and its tool, or the planar tool:
    what its controller's DiffIK and feed-forward see). ``arm`` is the ``stations.arm.ArmModel``
    of an arm station (None for the planar tool): its IK and joints, for ``bench station``.
    ``supports_fender``: it can hold the fender of set-up 2; ``supports_reach``: ``drake-contact
    reach`` and feasible start draws can check its tasks. ``press_curve(contact) ->
    law.PressCurve`` is its tool's normal force against penetration with a scenario's ``contact``
    block (``stations.plant.ToolPressCurve``): what the force row's gains are sized with.
    ``drivers(scenario) -> {model instance: driver config}``: the robot-side drivers of a station
    that runs on a robot over LCM (``drake-contact hardware``) when its scenario's
    ``model_drivers`` is empty; None: no hardware path. ``position_servo(scenario, point, normal)
    -> law.PositionServo | None``: the robot's own position servo at the tool along ``normal``
    with the tool at ``point``, for a scenario closed on its commands on a position-servoed
    driver (what the force row is then designed on); None for any other."""

    name: str
    dim: int
    make_station: Callable[..., Any]
    set_initial_state: Callable[..., None]
    tool_body: str
    make_control_plant: Callable[..., Any]
    arm: Any = None
    supports_fender: bool = False
    supports_reach: bool = False
    press_curve: Callable[..., Any] | None = None
    drivers: Callable[..., Any] | None = None
    position_servo: Callable[..., Any] | None = None
    description: str = ""


@dataclass(frozen=True)
class SurfaceShapeEntry:
    """A surface shape of ``surface.shape``: ``make_law_surface(config, offset) -> surface`` builds
    the law's surface from a ``SurfaceConfig`` (moved ``offset`` m outward along its normal),
    raising ValueError naming a bad field. ``flat`` is true for a plane: the stations then build a
    table top (a half space is allowed); otherwise ``rigid_body(config, radius, mass) -> (shape,
    SpatialInertia, X_WS)`` gives the arm stations' welded rigid body of that radius (Drake types,
    imported by the function itself)."""

    name: str
    make_law_surface: Callable[..., Any]
    flat: bool
    rigid_body: Callable[..., Any] | None = None
    description: str = ""


_BASELINES: dict[str, BaselineEntry] = {}
_STATIONS: dict[str, StationEntry] = {}
_SURFACE_SHAPES: dict[str, SurfaceShapeEntry] = {}
_TABLES = {"baseline": _BASELINES, "station": _STATIONS, "surface shape": _SURFACE_SHAPES}
_loaded: set[str] = set()


def _load_builtins(kind: str) -> None:
    if kind in _loaded:
        return
    _loaded.add(kind)  # before importing: a built-in module may look names up while it loads
    for module in BUILTIN_MODULES[kind]:
        importlib.import_module(module)


def _register(table: dict, entry, kind: str, replace: bool):
    if entry.name == LAW or (entry.name in table and not replace):
        raise ValueError(f"{kind} {entry.name!r} is already registered")
    table[entry.name] = entry
    return entry


def _lookup(kind: str, name: str, field: str):
    _load_builtins(kind)
    table = _TABLES[kind]
    try:
        return table[name]
    except (KeyError, TypeError):
        allowed = ", ".join(repr(n) for n in table)
        raise ValueError(f"{field} = {name!r} is invalid: allowed one of {allowed}") from None


def register_baseline(entry: BaselineEntry, *, replace: bool = False) -> BaselineEntry:
    return _register(_BASELINES, entry, "baseline", replace)


def register_station(entry: StationEntry, *, replace: bool = False) -> StationEntry:
    return _register(_STATIONS, entry, "station", replace)


def register_surface_shape(entry: SurfaceShapeEntry, *, replace: bool = False) -> SurfaceShapeEntry:
    return _register(_SURFACE_SHAPES, entry, "surface shape", replace)


def baseline(name: str) -> BaselineEntry:
    return _lookup("baseline", name, "modulation.baseline")


def station(name: str) -> StationEntry:
    return _lookup("station", name, "station")


def surface_shape(name: str) -> SurfaceShapeEntry:
    return _lookup("surface shape", name, "surface.shape")


def baseline_names() -> tuple[str, ...]:
    _load_builtins("baseline")
    return tuple(_BASELINES)


def station_names() -> tuple[str, ...]:
    _load_builtins("station")
    return tuple(_STATIONS)


def surface_shape_names() -> tuple[str, ...]:
    _load_builtins("surface shape")
    return tuple(_SURFACE_SHAPES)


def case_names() -> tuple[str, ...]:
    """Every case a record can hold: the law's, then the baselines'."""
    return (LAW, *baseline_names())


def case_label(case: str) -> str:
    """The plots' and tables' title of a case ("modulated", "M = I", "speed cap", ...)."""
    return LAW_LABEL if case == LAW else baseline(case).label


def case_color(case: str) -> str:
    return LAW_COLOR if case == LAW else baseline(case).color


def unregister(kind: str, name: str) -> None:
    """Removes a registered entry (tests that register a toy one clean up with it)."""
    _TABLES[kind].pop(name, None)
