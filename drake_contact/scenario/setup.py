"""``Setup``: a scenario resolved once, what every builder, study and command takes. ``resolve`` is
the one step from a ``Scenario`` to it: derived (``derive_parameters``), validated once
(``validate_scenario``), its law, nominal DS, surfaces and station entry made once."""

import copy
from dataclasses import dataclass

from drake_contact import registry
from drake_contact.law import ContactTransitionLaw
from drake_contact.law.nominal import LinearSecondOrderDS
from drake_contact.scenario.derive import derive_parameters
from drake_contact.scenario.schema import Scenario
from drake_contact.scenario.validate import checked_parts


@dataclass(frozen=True, eq=False)
class Setup:
    """A scenario resolved once (``resolve``): what every builder, the run and its analysis read.

    ``scenario`` is the resolved scenario (presets applied, tilt, fender plane, the paper's nominal
    and Proposition 4 derived, validated; a copy of its own): what is simulated and what is dumped.
    ``law`` (its ``surface`` is the one the law believes in), ``nominal``, ``true_surface`` (the
    physical one: moved by ``surface_offset``, or the fender's) and ``station`` (the registry entry)
    are built from it here, once."""

    scenario: Scenario
    law: ContactTransitionLaw
    nominal: LinearSecondOrderDS
    true_surface: object
    station: registry.StationEntry

    @property
    def surface(self):
        """The surface the law believes in (``law.surface``)."""
        return self.law.surface


def resolve(scenario: Scenario) -> Setup:
    """The ``Setup`` of ``scenario``: derived (``derive_parameters``), then validated once
    (``checked_parts``, which hands back the law, true surface and nominal DS it checked).
    Raises ValueError naming a bad field; a scenario is resolved at the edge (``load_setup``, a
    campaign's trial), never below it."""
    if not isinstance(scenario, Scenario):
        raise TypeError(
            f"scenario = a {type(scenario).__name__} is invalid: allowed a Scenario (a Setup is resolved)"
        )
    resolved = copy.deepcopy(derive_parameters(scenario))
    law, true, nominal = checked_parts(resolved)
    return Setup(
        scenario=resolved,
        law=law,
        nominal=nominal,
        true_surface=true,
        station=registry.station(resolved.station),
    )
