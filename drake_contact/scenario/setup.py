"""``Setup``: a scenario resolved once, what every builder, study and command takes. ``resolve`` is
the one step from a ``Scenario`` to it: derived (``derive_parameters``, handed what it needs of the
station), validated once (``validate_scenario``), its law, nominal DS, surfaces and station entry
made once. ``Setup.varied`` makes a variant (a changed scenario, resolved the same way)."""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass, field

from drake_contact import registry
from drake_contact.law import ContactTransitionLaw
from drake_contact.law.nominal import LinearSecondOrderDS
from drake_contact.scenario.derive import derive_parameters, underived_force_row
from drake_contact.scenario.schema import Scenario
from drake_contact.scenario.validate import check_declared, checked_parts


@dataclass(frozen=True, eq=False)
class Setup:
    """A scenario resolved once (``resolve``): what every builder, the run and its analysis read.

    ``scenario`` is the resolved scenario (presets applied, tilt, fender plane, the paper's nominal
    and Proposition 4 derived, validated): what is simulated and what is dumped. Each read of it
    is a copy, so nothing done to it can leave the parts built from it out of step;
    ``varied(...)`` is the Setup of a changed scenario. ``law`` (its ``surface`` is the one the
    law believes in), ``nominal``, ``true_surface`` (the physical one: moved by
    ``surface_offset``, or the fender's) and ``station`` (the registry entry) are built from it
    here, once."""

    _scenario: Scenario = field(repr=False)
    law: ContactTransitionLaw
    nominal: LinearSecondOrderDS
    true_surface: object
    station: registry.StationEntry

    @property
    def scenario(self) -> Scenario:
        """The resolved scenario (a copy: changing it changes nothing here)."""
        return copy.deepcopy(self._scenario)

    @property
    def surface(self):
        """The surface the law believes in (``law.surface``)."""
        return self.law.surface

    @property
    def case(self) -> str:
        """What runs: ``registry.LAW`` ("modulated"), or the registered baseline instead of it."""
        m = self._scenario.modulation
        return registry.LAW if m.enabled else m.baseline

    def varied(self, **changes) -> Setup:
        """This setup's scenario with ``changes`` (``Scenario`` fields; a block given as a dict
        changes those of its fields only), resolved: a variant is a Setup of its own, derived and
        validated like any other. ``setup.varied(duration=2.0, modulation={"omega": 5.0})``.
        What a ``force_design`` derived is derived again for the variant (``variant``)."""
        return resolve(variant(self._scenario, **changes))


def variant(scenario: Scenario, **changes) -> Scenario:
    """The resolved ``scenario`` with ``changes`` (``changed``), what its ``force_design`` derived
    set back first (``underived_force_row``), so the variant's own contact, sensor and preload
    derive it again; a derived field written in ``changes`` is still refused. With
    ``force_design=None`` among the changes the derived row is kept as written: the same
    controller on the changed scenario."""
    if "force_design" not in changes or changes["force_design"] is not None:
        scenario = underived_force_row(scenario)
    return changed(scenario, **changes)


def changed(scenario: Scenario, **changes) -> Scenario:
    """``scenario`` with ``changes``: a field's new value, or for a block a dict of its fields
    (a dataclass block replaced field by field, a Drake config struct copied and then set)."""
    values = {}
    for name, value in changes.items():
        if not hasattr(scenario, name):
            raise ValueError(f"{name} is not a field of Scenario")
        block = getattr(scenario, name)
        if isinstance(value, dict) and dataclasses.is_dataclass(block):
            value = dataclasses.replace(block, **value)
        elif isinstance(value, dict):
            struct = copy.copy(block)
            for key, item in value.items():
                setattr(struct, key, item)
            value = struct
        values[name] = value
    return dataclasses.replace(scenario, **values)


def derived(scenario: Scenario) -> Scenario:
    """``derive_parameters`` of ``scenario``, handed what it needs of the scenario's station (its
    tool's press curve, its robot's position servo), so the derivation itself never looks a
    station up."""
    station = registry.station(scenario.station)
    return derive_parameters(scenario, station.press_curve, station.position_servo)


def resolve(scenario: Scenario) -> Setup:
    """The ``Setup`` of ``scenario``: derived (``derived``), then validated once
    (``checked_parts``, which hands back the law, true surface and nominal DS it checked).
    Raises ValueError naming a bad field. A scenario is resolved at the edge (``load_setup``, a
    campaign's trial ``load.trial_setup``, ``Setup.varied``), never below it."""
    if not isinstance(scenario, Scenario):
        raise TypeError(
            f"scenario = a {type(scenario).__name__} is invalid: allowed a Scenario (a Setup is resolved)"
        )
    check_declared(scenario)  # every field, before any derivation
    resolved = copy.deepcopy(derived(scenario))
    law, true, nominal = checked_parts(resolved)
    return Setup(
        _scenario=resolved,
        law=law,
        nominal=nominal,
        true_surface=true,
        station=registry.station(resolved.station),
    )
