"""The parts of a run made from a scenario's blocks: the law (its surface, parameters and task), the
nominal DS and the true surface. ``resolve`` makes each once, into the ``Setup``."""

import dataclasses

import numpy as np

from drake_contact import checks as _v
from drake_contact import registry
from drake_contact.law import ContactTransitionLaw, ModulationParams, Task
from drake_contact.law.nominal import LinearSecondOrderDS
from drake_contact.scenario.schema import Scenario, SurfaceConfig


def surface_is_flat(config: SurfaceConfig) -> bool:
    """Whether ``config.shape`` is a plane (``registry.SurfaceShapeEntry.flat``)."""
    return registry.surface_shape(config.shape).flat


def make_surface(config: SurfaceConfig, offset: float = 0.0):
    """The law's surface; ``offset`` (m) moves it outward along its normal (a plane's point, a
    curved surface's radius)."""
    _v.choice("surface.shape", config.shape, registry.surface_shape_names())
    return registry.surface_shape(config.shape).make_law_surface(config, offset)


def surface_normal_at(config: SurfaceConfig, x, surface=None, *, unit: bool = True) -> np.ndarray:
    """The outward normal at ``x`` of the surface ``config`` describes: a plane's ``normal``
    (scaled to unit length, or as written when ``unit`` is False), or a curved surface's local unit
    normal there (of ``surface``, the law's, made from ``config`` when None)."""
    if surface_is_flat(config):
        n = np.asarray(config.normal, float)
        return n / np.linalg.norm(n) if unit else n
    if surface is None:
        surface = make_surface(config)
    return surface.normal_at(np.asarray(x, float))


def make_params(m) -> ModulationParams:
    """The law's parameters of a ``modulation`` block: every field of ``ModulationParams`` is one
    of the block's (``ModulationConfig`` is made from its declarations)."""
    return ModulationParams(
        **{f.name: getattr(m, f.name) for f in dataclasses.fields(ModulationParams)}
    )


def make_law(scenario: Scenario) -> ContactTransitionLaw:
    """The law the scenario describes (raises ValueError naming any bad field)."""
    m = scenario.modulation
    surface = make_surface(scenario.surface)
    params = make_params(m)
    task = Task(scenario.contact_point, scenario.leave_point, scenario.stop_point)
    return ContactTransitionLaw(surface, params, task)


def make_nominal(scenario: Scenario) -> LinearSecondOrderDS:
    n = scenario.nominal
    return LinearSecondOrderDS(n.D, n.K, n.target, n.time_scale)


def true_surface(scenario: Scenario, law_surface=None):
    """The physical surface: the fender's (``law.surfaces.FenderSurface``), or the law's moved by
    ``surface_offset`` along its normal (``law_surface`` itself, when given, for no offset)."""
    if scenario.fender is not None:
        from drake_contact.law.surfaces import FenderSurface

        return FenderSurface(tuple(_v.vector("fender.point", scenario.fender.point, 3)))
    if law_surface is not None and scenario.surface_offset == 0.0:
        return law_surface
    return make_surface(scenario.surface, scenario.surface_offset)
