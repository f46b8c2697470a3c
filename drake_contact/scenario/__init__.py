"""Typed scenarios, from a YAML file to the ``Setup`` a run takes.

A scenario is everything one run needs: the law's parameters, the surface, the nominal DS, the task
points, the plant (Drake's ``MultibodyPlantConfig``), gravity and contact model, the simulator
(Drake's ``SimulatorConfig``), the controller and the duration. Named scenarios ship as YAML in
``drake_contact/scenarios/``. The pipeline, one module a step:

- ``schema``: the blocks (dataclasses embedding Drake's config structs); where a field is defined.
- ``load``: YAML files, ``base:`` chains and ``--set`` overrides; ``load_setup`` is the edge.
- ``derive``: the derived fields (contact preset, fender plane, tilt, Propositions 1 and 4, the
  paper's nominal DS), filled once.
- ``validate``: every check, one pass over the derived scenario.
- ``build``: the law, the nominal DS and the true surface made from the blocks.
- ``setup``: ``Setup`` and ``resolve``, the one step from a ``Scenario`` to it.
- ``shapes``, ``fender``: the registered surface shapes and set-up 2's panel.
- ``paper``: the paper's values of the tasks it reports (a scenario's ``paper`` names its row).

``load_setup("planar", overrides=["modulation.omega=5"])`` returns a ``Setup``.
"""

from drake_contact.scenario.build import (
    make_law,
    make_nominal,
    make_surface,
    surface_is_flat,
    surface_normal_at,
    true_surface,
)
from drake_contact.scenario.derive import (
    apply_fender_plane,
    apply_tilt,
    derive_parameters,
    measured_markers,
    resolve_contact,
)
from drake_contact.scenario.load import (
    apply_overrides,
    dump_scenario,
    load_setup,
    parse_override,
    scenario_names,
    scenario_to_dict,
)
from drake_contact.scenario.schema import (
    CONTACT_PRESETS,
    ContactConfig,
    ControllerConfig,
    EndingConfig,
    FenderConfig,
    ModulationConfig,
    NominalConfig,
    PushConfig,
    Scenario,
    SensingConfig,
    SurfaceConfig,
    SurfaceMotionConfig,
    default_plant_config,
)
from drake_contact.scenario.setup import Setup, resolve
from drake_contact.scenario.validate import (
    TASK_POINT_TOLERANCE,
    validate_contact,
    validate_plant,
    validate_scenario,
    validate_simulator,
)

__all__ = [
    "CONTACT_PRESETS",
    "TASK_POINT_TOLERANCE",
    "ContactConfig",
    "ControllerConfig",
    "EndingConfig",
    "FenderConfig",
    "ModulationConfig",
    "NominalConfig",
    "PushConfig",
    "Scenario",
    "SensingConfig",
    "Setup",
    "SurfaceConfig",
    "SurfaceMotionConfig",
    "apply_fender_plane",
    "apply_overrides",
    "apply_tilt",
    "default_plant_config",
    "derive_parameters",
    "dump_scenario",
    "load_setup",
    "make_law",
    "make_nominal",
    "make_surface",
    "measured_markers",
    "parse_override",
    "resolve",
    "resolve_contact",
    "scenario_names",
    "scenario_to_dict",
    "surface_is_flat",
    "surface_normal_at",
    "true_surface",
    "validate_contact",
    "validate_plant",
    "validate_scenario",
    "validate_simulator",
]
