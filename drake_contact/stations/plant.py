"""The plant (Drake's ``MultibodyPlantConfig``, a scenario's ``plant``) and the tool-surface contact
model (a scenario's ``contact``)."""

import functools
import logging

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    CollisionFilterDeclaration,
    GeometrySet,
    HalfSpace,
    ProximityProperties,
    Role,
    RoleAssign,
)
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import BodyIndex

from drake_contact.scenario import ContactConfig

#: What Drake 1.51 logs (once a process) when a context is made for a SceneGraph holding any
#: proximity HalfSpace, whatever its properties: every proximity geometry is offered to deformable
#: contact, which cannot represent a half space. The stations have no deformable bodies, so no
#: contact is lost; only this exact message is dropped.
HALF_SPACE_DEFORMABLE_WARNING = (
    "Rigid (non-deformable) half spaces are not currently supported for deformable contact"
)


class _DropHalfSpaceDeformableWarning(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return not record.getMessage().startswith(HALF_SPACE_DEFORMABLE_WARNING)


logging.getLogger("drake").addFilter(_DropHalfSpaceDeformableWarning())


def AddStationPlant(builder, *, plant_config: MultibodyPlantConfig, gravity):
    """A MultibodyPlant + SceneGraph of Drake's ``plant_config`` (a scenario's ``plant``: the
    stations' is discrete, hydroelastic with point-contact fallback) under ``gravity`` (m/s^2,
    world frame)."""
    plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    plant.mutable_gravity_field().set_gravity_vector(np.asarray(gravity, float))
    return plant, scene_graph


def _replace(plant, scene_graph, body, properties):
    for geometry_id in plant.GetCollisionGeometriesForBody(body):
        scene_graph.AssignRole(plant.get_source_id(), geometry_id, properties, RoleAssign.kReplace)


def ApplyContactProperties(
    plant,
    scene_graph,
    tool_body,
    surface_body,
    *,
    contact: ContactConfig,
    collision_geometry: str = "box",
    surface_normal_B=(0.0, 0.0, 1.0),
):
    """Replaces the model files' proximity properties with the scenario's, on both bodies.

    ``contact`` has its preset applied (``scenario.resolve_contact``: a ``Setup``'s has).

    The tool tip is compliant (modulus E, resolution hint), the surface rigid. Dissipation and
    friction are set on both, so the combined values are the scenario's: for a compliant-rigid
    hydroelastic pair Drake takes the compliant body's Hunt-Crossley d, sums the relaxation times
    (the surface's is 0) and combines equal friction coefficients to themselves.

    ``collision_geometry="halfspace"`` (``surface.collision_geometry``, before ``Finalize``): the surface
    body's model geometry loses its proximity role and a rigid ``HalfSpace`` with the same
    properties takes its place, bounded by the plane through the body origin normal to
    ``surface_normal_B`` (the body frame's outward normal of the top face).
    """
    c = contact
    if c.hunt_crossley_dissipation is None or c.relaxation_time is None:
        raise ValueError(f"contact = {c!r} is invalid: allowed a block with its preset applied")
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
    if collision_geometry == "halfspace":
        for geometry_id in plant.GetCollisionGeometriesForBody(surface_body):
            scene_graph.RemoveRole(plant.get_source_id(), geometry_id, Role.kProximity)
        X_BG = HalfSpace.MakePose(np.asarray(surface_normal_B, float), np.zeros(3))
        half_space = plant.RegisterCollisionGeometry(
            surface_body, X_BG, HalfSpace(), "surface_halfspace", surface
        )
        # Unbounded, it would also hold the parts of the robot that sit below the table top (the
        # iiwa's base): it touches the tool alone.
        others = [
            geometry_id
            for i in range(plant.num_bodies())
            if plant.get_body(BodyIndex(i)) not in (tool_body, surface_body)
            for geometry_id in plant.GetCollisionGeometriesForBody(plant.get_body(BodyIndex(i)))
        ]
        if others:
            scene_graph.collision_filter_manager().Apply(
                CollisionFilterDeclaration().ExcludeBetween(
                    GeometrySet([half_space]), GeometrySet(others)
                )
            )
    elif collision_geometry != "box":
        raise ValueError(
            f"surface.collision_geometry = {collision_geometry!r} is invalid: allowed 'box', "
            "'halfspace'"
        )
    return c


#: m: the press test's penetration step (``ToolPressCurve``).
PRESS_STEP = 1e-5


def ToolPressCurve(tool_model: str, contact: ContactConfig, *, max_force: float = 40.0):
    """The tool's press curve (``law.PressCurve``): the normal force of its tip, the compliant
    sphere that ``tool_model`` (a file of ``models/``) gives its body ``tool``, pressed into a rigid
    half space with ``contact``'s properties (``ApplyContactProperties``), at penetrations every
    ``PRESS_STEP`` from 0 until the force exceeds ``max_force`` (N).

    A static geometry query (no dynamics), what a lab measures on a force plate: it is the
    stiffness the force row's gains are sized with (``scenario.derive``). Cached per tool and
    contact properties.
    """
    return SpherePressCurve(_tip_radius(tool_model), contact, max_force=max_force)


def SpherePressCurve(radius: float, contact: ContactConfig, *, max_force: float = 40.0):
    """The press curve (``law.PressCurve``) of a compliant hydroelastic sphere of ``radius`` (m)
    with ``contact``'s modulus, resolution and margin, pressed pole first into a rigid half
    space, at penetrations every ``PRESS_STEP`` from 0 until the force exceeds ``max_force`` (N):
    a tool tip of one's own, for ``law.force_design`` (``ContactRange``). Cached."""
    c = contact
    radius = float(radius)
    if not radius > 0.0:
        raise ValueError(f"radius = {radius!r} is invalid: allowed > 0 (m)")
    key = (radius, c.hydroelastic_modulus, c.resolution_hint, c.margin)
    return _press_curve(*key, max_force)


@functools.cache
def _press_curve(radius, modulus, hint, margin, max_force):
    from pydrake.geometry import Box, Sphere
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.tree import SpatialInertia
    from pydrake.systems.framework import DiagramBuilder

    from drake_contact.law import PressCurve

    builder = DiagramBuilder()
    # Continuous: the contact results are the pressure field's integral at the pose. A discrete
    # plant's would be one step's impulse on the free tip, which moves out during the step and
    # so reads a stiff contact softer than it holds a tool at rest.
    config = MultibodyPlantConfig(time_step=0.0, contact_model="hydroelastic_with_fallback")
    plant, scene_graph = AddMultibodyPlant(config, builder)
    tip = plant.AddRigidBody("tip", SpatialInertia.SolidSphereWithMass(0.1, radius))
    plant.RegisterCollisionGeometry(
        tip, RigidTransform(), Sphere(radius), "tip", ProximityProperties()
    )
    ground = plant.AddRigidBody("ground", SpatialInertia.SolidBoxWithMass(1.0, 1.0, 1.0, 0.1))
    plant.WeldFrames(plant.world_frame(), ground.body_frame(), RigidTransform())
    plant.RegisterCollisionGeometry(
        ground, RigidTransform([0.0, 0.0, -0.05]), Box(1.0, 1.0, 0.1), "top", ProximityProperties()
    )
    properties = ContactConfig(
        preset="custom", hydroelastic_modulus=modulus, resolution_hint=hint, margin=margin,
        friction=0.0, hunt_crossley_dissipation=0.0, relaxation_time=0.0,
    )  # fmt: skip
    ApplyContactProperties(
        plant, scene_graph, tip, ground, contact=properties, collision_geometry="halfspace"
    )
    plant.Finalize()
    diagram = builder.Build()
    context = plant.GetMyMutableContextFromRoot(diagram.CreateDefaultContext())
    # The tip's +z pole faces the plane, as the tool's does (it is held along the normal).
    R = RotationMatrix.MakeXRotation(np.pi)
    depths, forces = [0.0], [0.0]
    while forces[-1] <= max_force and depths[-1] < radius:
        depth = depths[-1] + PRESS_STEP
        plant.SetFreeBodyPose(context, tip, RigidTransform(R, [0.0, 0.0, radius - depth]))
        results = plant.get_contact_results_output_port().Eval(context)
        force = sum(
            results.hydroelastic_contact_info(i).F_Ac_W().translational()[2]
            for i in range(results.num_hydroelastic_contacts())
        )
        depths.append(depth)
        forces.append(max(forces[-1], abs(float(force))))
    return PressCurve(tuple(depths), tuple(forces))


@functools.cache
def _tip_radius(tool_model: str) -> float:
    """The radius of the sphere the body ``tool`` of ``tool_model`` collides with."""
    from pydrake.geometry import SceneGraph, Sphere
    from pydrake.multibody.plant import MultibodyPlant

    from drake_contact.resources import AddPackageModel, MakeParser

    plant = MultibodyPlant(0.0)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    (instance,) = AddPackageModel(MakeParser(plant), tool_model)
    body = plant.GetBodyByName("tool", instance)
    inspector = scene_graph.model_inspector()
    shapes = [inspector.GetShape(g) for g in plant.GetCollisionGeometriesForBody(body)]
    spheres = [s for s in shapes if isinstance(s, Sphere)]
    if len(spheres) != 1:
        raise ValueError(
            f"tool_model = {tool_model!r} is invalid: allowed a tool whose body 'tool' collides "
            "with one sphere (its tip)"
        )
    return spheres[0].radius()
