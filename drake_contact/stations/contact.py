"""The plant and the tool-surface contact model, configured from a scenario's ``plant`` block."""

from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    ProximityProperties,
    RoleAssign,
)
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig

from drake_contact.scenario import CONTACT_PRESETS, ContactConfig, PlantConfig


def contact_properties(contact: ContactConfig) -> ContactConfig:
    """The contact block with its preset's values applied (``preset: custom`` keeps every field)."""
    if contact.preset == "custom":
        return contact
    values = dict(vars(contact))
    values.update(CONTACT_PRESETS[contact.preset])
    return ContactConfig(**values)


def AddStationPlant(builder, plant_config: PlantConfig):
    """A discrete MultibodyPlant + SceneGraph with hydroelastic contact (point contact fallback)."""
    config = MultibodyPlantConfig(
        time_step=plant_config.time_step,
        discrete_contact_approximation=plant_config.discrete_contact_approximation,
        contact_model="hydroelastic_with_fallback",
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)
    plant.mutable_gravity_field().set_gravity_vector(plant_config.gravity)
    return plant, scene_graph


def _replace(plant, scene_graph, body, properties):
    for geometry_id in plant.GetCollisionGeometriesForBody(body):
        scene_graph.AssignRole(plant.get_source_id(), geometry_id, properties, RoleAssign.kReplace)


def ApplyContactProperties(plant, scene_graph, tool_body, surface_body, contact: ContactConfig):
    """Replaces the model files' proximity properties with the scenario's, on both bodies.

    The tool tip is compliant (modulus E, resolution hint), the surface rigid. Dissipation and
    friction are set on both, so the combined values are the scenario's: for a compliant-rigid
    hydroelastic pair Drake takes the compliant body's Hunt-Crossley d, sums the relaxation times
    (the surface's is 0) and combines equal friction coefficients to themselves.
    """
    c = contact_properties(contact)
    friction = CoulombFriction(c.friction, c.friction)

    tip = ProximityProperties()
    AddCompliantHydroelasticProperties(c.resolution_hint, c.hydroelastic_modulus, tip)
    AddContactMaterial(c.hunt_crossley_dissipation, None, friction, tip)
    tip.AddProperty("material", "relaxation_time", c.relaxation_time)
    tip.AddProperty("hydroelastic", "margin", c.margin)
    _replace(plant, scene_graph, tool_body, tip)

    surface = ProximityProperties()
    # The hint sizes a curved rigid surface's mesh (a box ignores it).
    AddRigidHydroelasticProperties(c.resolution_hint, surface)
    AddContactMaterial(c.hunt_crossley_dissipation, None, friction, surface)
    surface.AddProperty("material", "relaxation_time", 0.0)
    surface.AddProperty("hydroelastic", "margin", c.margin)
    _replace(plant, scene_graph, surface_body, surface)
    return c
