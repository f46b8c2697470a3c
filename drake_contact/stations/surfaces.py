"""The physical surface in a station's plant: a table top (welded, or driven along a surface
motion), the fender of set-up 2, or a curved body of a registered surface shape."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import ProximityProperties
from pydrake.math import RigidTransform, RotationMatrix

from drake_contact import registry
from drake_contact.resources import FENDER_MODEL, AddPackageModel, model_url
from drake_contact.scenario import (
    FenderConfig,
    SurfaceConfig,
    SurfaceMotionConfig,
)
from drake_contact.stations.moving_surface import AddDrivenSurface

#: The surface body's name in every station's model (what contact and replays refer to).
SURFACE = "surface"

#: kg: the mass given to a curved surface body (welded: it only fills the mass properties).
CURVED_SURFACE_MASS = 10.0


def X_WSurface(normal, point) -> RigidTransform:
    """The surface frame: its +z along ``normal``, its origin (the top face's centre) at ``point``."""
    return RigidTransform(RotationMatrix.MakeFromOneVector(np.asarray(normal, float), 2), point)


def AddSurfaceModel(
    plant,
    parser,
    *,
    surface: SurfaceConfig,
    true_surface,
    surface_motion: SurfaceMotionConfig | None = None,
    fender: FenderConfig | None = None,
):
    """The physical surface in ``plant`` (any arm station's): the ``fender`` of set-up 2
    (``AddFenderModel``), or the shape of ``surface`` where ``true_surface`` (its law surface moved
    by ``surface_offset``, ``Setup.true_surface``) is: the table top ``surface.sdf`` welded at
    ``X_WSurface`` of the plane (or driven along ``surface_motion``), or a curved body
    (``AddCurvedSurfaceBody``) of its radius. Returns its model instance."""
    if fender is not None:
        return AddFenderModel(parser, plant, fender=fender)
    if registry.surface_shape(surface.shape).flat:
        (instance,) = AddPackageModel(parser, "surface.sdf")
        surface_body = plant.GetBodyByName(SURFACE, instance)
        X_WS0 = X_WSurface(surface.normal, true_surface.point)
        if surface_motion is None:
            plant.WeldFrames(plant.world_frame(), surface_body.body_frame(), X_WS0)
        else:
            AddDrivenSurface(plant, surface_body, X_WS0, surface_motion, dim=3)
        return instance
    return AddCurvedSurfaceBody(plant, surface=surface, radius=true_surface.radius).model_instance()


def AddFenderModel(parser, plant, *, fender: FenderConfig):
    """The fender of set-up 2 (``models/fender.sdf``: its body ``surface`` carries the rigid
    mesh ``models/fender.obj``), welded with its frame at ``fender.point``; returns its model
    instance. ``ApplyContactProperties`` then sets its proximity properties like the table's (a
    rigid mesh is used as written: the resolution hint has no effect on it)."""
    (instance,) = parser.AddModels(url=model_url(FENDER_MODEL))
    X_WF = RigidTransform(np.asarray(fender.point, float))
    plant.WeldFrames(plant.world_frame(), plant.GetBodyByName(SURFACE, instance).body_frame(), X_WF)
    return instance


def AddCurvedSurfaceBody(
    plant,
    *,
    surface: SurfaceConfig,
    radius: float,
    instance_name: str = "curved_surface",
    color=(0.76, 0.65, 0.5, 1.0),
):
    """A welded rigid body named ``surface`` of the shape ``surface.shape`` and of ``radius`` (the
    physical one: ``surface.radius + surface_offset``), in a model instance ``instance_name``:
    the shape's registry entry gives its geometry, inertia and pose (``scenario.shapes``: in 3-D
    a sphere, or a cylinder along ``surface.axis``; in 2-D a disc in the x-y plane).

    Its collision geometry gets empty proximity properties here: ``ApplyContactProperties`` makes
    it rigid hydroelastic with the scenario's resolution hint (which sizes its surface mesh), like
    the table top.
    """
    instance = plant.AddModelInstance(instance_name)
    shape, inertia, X_WS = registry.surface_shape(surface.shape).rigid_body(
        surface, radius, CURVED_SURFACE_MASS
    )
    body = plant.AddRigidBody(SURFACE, instance, inertia)
    plant.WeldFrames(plant.world_frame(), body.body_frame(), X_WS)
    plant.RegisterCollisionGeometry(
        body, RigidTransform(), shape, "surface_collision", ProximityProperties()
    )
    plant.RegisterVisualGeometry(body, RigidTransform(), shape, "surface_visual", list(color))
    return body
