"""The built-in surface shapes of ``surface.shape``: the law's surface each one builds, and the
rigid body that the stations weld where the physical surface is (Drake types, imported by each
function itself: the law's side needs numpy only)."""

from __future__ import annotations

import numpy as np

from drake_contact import checks as _v
from drake_contact.law import CurvedSurface, PlaneSurface
from drake_contact.registry import SurfaceShapeEntry, register_surface_shape


def make_plane(config, offset: float = 0.0) -> PlaneSurface:
    plane = PlaneSurface(config.normal, config.point)
    return PlaneSurface(plane.normal, plane.point + offset * plane.normal)


def make_sphere(config, offset: float = 0.0) -> CurvedSurface:
    """A circle in 2-D, a sphere in 3-D, of ``surface.radius + offset`` about ``surface.point``."""
    return CurvedSurface(config.point, _v.positive("surface.radius", config.radius) + offset, None)


def make_cylinder(config, offset: float = 0.0) -> CurvedSurface:
    """A circle in 2-D; in 3-D an infinite cylinder along ``surface.axis``."""
    axis = None
    if len(config.normal) == 3:
        if config.axis is None:
            _v.fail("surface.axis", None, "a 3-D direction for a cylinder")
        axis = config.axis
    return CurvedSurface(config.point, _v.positive("surface.radius", config.radius) + offset, axis)


#: m: the length of a cylindrical surface body, centred at ``surface.point`` along its axis (the
#: scenario gives its axis and radius only). Long enough for a task across the axis, short enough to
#: stay clear of the arm's base when the cylinder lies in front of it.
CYLINDER_LENGTH = 0.6


#: m: the thickness of the planar station's disc (a circle of the x-y plane is a cylinder along z).
PLANAR_DISC_LENGTH = 0.2


def planar_disc_body(config, radius: float, mass: float):
    """A 2-D sphere or cylinder, a circle of the x-y plane: a cylinder along z of ``radius`` about
    ``surface.point``, ``PLANAR_DISC_LENGTH`` thick."""
    from pydrake.geometry import Cylinder
    from pydrake.math import RigidTransform
    from pydrake.multibody.tree import SpatialInertia

    inertia = SpatialInertia.SolidCylinderWithMass(
        mass, radius, PLANAR_DISC_LENGTH, [0.0, 0.0, 1.0]
    )
    X_WS = RigidTransform([*config.point, 0.0])
    return Cylinder(radius, PLANAR_DISC_LENGTH), inertia, X_WS


def sphere_body(config, radius: float, mass: float):
    """A sphere of ``radius`` centred at ``surface.point`` (a disc in 2-D, ``planar_disc_body``)."""
    if len(config.point) == 2:
        return planar_disc_body(config, radius, mass)
    from pydrake.geometry import Sphere
    from pydrake.math import RigidTransform
    from pydrake.multibody.tree import SpatialInertia

    X_WS = RigidTransform(np.asarray(config.point, float))
    return Sphere(radius), SpatialInertia.SolidSphereWithMass(mass, radius), X_WS


def cylinder_body(config, radius: float, mass: float):
    """A cylinder of ``radius``, ``CYLINDER_LENGTH`` long, centred at ``surface.point`` along
    ``surface.axis`` (the cylinder's own axis is its +z; a disc in 2-D, ``planar_disc_body``)."""
    if len(config.point) == 2:
        return planar_disc_body(config, radius, mass)
    from pydrake.geometry import Cylinder
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.tree import SpatialInertia

    inertia = SpatialInertia.SolidCylinderWithMass(mass, radius, CYLINDER_LENGTH, [0.0, 0.0, 1.0])
    X_WS = RigidTransform(
        RotationMatrix.MakeFromOneVector(np.asarray(config.axis, float), 2),
        np.asarray(config.point, float),
    )
    return Cylinder(radius, CYLINDER_LENGTH), inertia, X_WS


PLANE = register_surface_shape(
    SurfaceShapeEntry(name="plane", make_law_surface=make_plane, flat=True, description="a plane")
)
SPHERE = register_surface_shape(
    SurfaceShapeEntry(
        name="sphere",
        make_law_surface=make_sphere,
        flat=False,
        rigid_body=sphere_body,
        description="a sphere",
    )  # fmt: skip
)
CYLINDER = register_surface_shape(
    SurfaceShapeEntry(
        name="cylinder",
        make_law_surface=make_cylinder,
        flat=False,
        rigid_body=cylinder_body,
        description="a cylinder",
    )  # fmt: skip
)
