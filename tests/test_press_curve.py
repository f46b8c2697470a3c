"""The press curve the force row is designed on (``stations.plant.SpherePressCurve``) is the
force a tip at rest on the surface feels in the simulated plant: a tip whose weight is W settles
at the depth the curve gives for W, on the softest and the stiffest tool of the robustness grid."""

import pytest
from pydrake.geometry import Box, ProximityProperties, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_contact.scenario import ContactConfig
from drake_contact.stations.plant import ApplyContactProperties, SpherePressCurve

RADIUS = 0.02  # m
GRAVITY = 9.81  # m/s^2


def settled_depth(contact: ContactConfig, weight: float) -> float:
    """The penetration (m) of a free compliant sphere of ``weight`` (N) resting on a rigid half
    space in a discrete plant (1 ms steps, the stations' solver), after it has settled."""
    builder = DiagramBuilder()
    config = MultibodyPlantConfig(
        time_step=1e-3,
        contact_model="hydroelastic_with_fallback",
        discrete_contact_approximation="lagged",
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -GRAVITY])
    mass = weight / GRAVITY
    tip = plant.AddRigidBody("tip", SpatialInertia.SolidSphereWithMass(mass, RADIUS))
    plant.RegisterCollisionGeometry(
        tip, RigidTransform(), Sphere(RADIUS), "tip", ProximityProperties()
    )
    ground = plant.AddRigidBody("ground", SpatialInertia.SolidBoxWithMass(1.0, 1.0, 1.0, 0.1))
    plant.WeldFrames(plant.world_frame(), ground.body_frame(), RigidTransform())
    plant.RegisterCollisionGeometry(
        ground, RigidTransform([0.0, 0.0, -0.05]), Box(1.0, 1.0, 0.1), "top", ProximityProperties()
    )
    ApplyContactProperties(
        plant, scene_graph, tip, ground, contact=contact, collision_geometry="halfspace"
    )
    plant.Finalize()
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetFreeBodyPose(context, tip, RigidTransform([0.0, 0.0, RADIUS]))
    simulator.AdvanceTo(1.5)
    z = plant.EvalBodyPoseInWorld(context, tip).translation()[2]
    return RADIUS - float(z)


@pytest.mark.parametrize("modulus", [1e7, 1e9])
@pytest.mark.parametrize("weight", [0.5, 5.0])
def test_a_tip_at_rest_settles_at_the_press_curves_depth(modulus, weight):
    # Dissipation settles the drop; it adds no force at rest.
    contact = ContactConfig(
        preset="custom", hydroelastic_modulus=modulus, hunt_crossley_dissipation=50.0,
        relaxation_time=0.0, friction=0.2,
    )  # fmt: skip
    depth = settled_depth(contact, weight)
    press = SpherePressCurve(RADIUS, contact)
    # The press curve is sampled every 10 um and interpolated between: within 2 % of its depth.
    assert depth == pytest.approx(press.depth(weight), rel=0.02)
