"""Checks drake_contact's own model files (models/*.sdf) against their reference data.

The iiwa 14 numbers come from ``tests/data/iiwa14_reference.json``: a copy of the
``reference_values`` block (verbatim) and the joint data of the shared reference file
``iiwa14.json``, kept in the repository so that these tests run from a clean clone.

Tolerances: every comparison with the reference values uses an ABSOLUTE tolerance of 1e-9
(the reference is rounded to 12 decimals; the observed error is about 5e-13), except the total
mass, which is compared with a RELATIVE tolerance of 1e-12.
"""

import json
import os
import re
from pathlib import Path

# Only a localhost Meshcat may use the network (tests/conftest.py sets the same).
os.environ.setdefault("DRAKE_ALLOW_NETWORK", "meshcat")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from pydrake.geometry import (  # noqa: E402
    Box,
    HydroelasticContactRepresentation,
    Role,
    Sphere,
)
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix  # noqa: E402
from pydrake.multibody.plant import (  # noqa: E402
    AddMultibodyPlantSceneGraph,
    CoulombFriction,
    MultibodyPlant,
)
from pydrake.multibody.tree import (  # noqa: E402
    PrismaticJoint,
    RevoluteJoint,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.framework import DiagramBuilder  # noqa: E402

from drake_contact.resources import MakeParser, model_url, models_dir  # noqa: E402

REFERENCE_FILE = Path(__file__).resolve().parent / "data" / "iiwa14_reference.json"
ATOL = 1e-9  # absolute, for all reference values except the total mass
MASS_RTOL = 1e-12  # relative, for the total mass
ARM_LINKS = [f"iiwa_link_{i}" for i in range(8)]
ARM_JOINTS = [f"iiwa_joint_{i}" for i in range(1, 8)]
MODEL_FILES = [
    "iiwa14.sdf",
    "contact_tool.sdf",
    "surface.sdf",
    "planar_tool.sdf",
    "planar_surface.sdf",
]

# Geometry of models/contact_tool.sdf (m), along +z of its model frame (= tool_mount).
ROD_LENGTH = 0.10
ROD_RADIUS = 0.015
TIP_RADIUS = 0.02
TOOL_TIP_OFFSET = ROD_LENGTH + TIP_RADIUS  # tool_tip in tool_mount / iiwa_flange: 0.12
FLANGE_OFFSET = 0.045  # iiwa_flange in iiwa_link_7, along +z

# Contact properties written in the tool tip / planar tool / surface files.
MU = 0.2
TIP_MODULUS = 1e7  # Pa
TIP_RESOLUTION = 0.005  # m


def make_parser(plant):
    return MakeParser(plant)


@pytest.fixture(scope="module")
def ref():
    with open(REFERENCE_FILE) as f:
        return json.load(f)


class Scene:
    """A plant + scene graph in a built diagram, with the models loaded by ``add``."""

    def __init__(self, add, time_step=0.0):
        builder = DiagramBuilder()
        self.plant, self.scene_graph = AddMultibodyPlantSceneGraph(builder, time_step)
        self.plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -9.81])
        parser = make_parser(self.plant)
        parser.SetAutoRenaming(True)
        self.models = add(self.plant, parser)
        self.plant.Finalize()
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        self.plant_context = self.plant.GetMyContextFromRoot(self.context)
        self.inspector = self.scene_graph.model_inspector()

    def query_object(self):
        sg_context = self.scene_graph.GetMyContextFromRoot(self.context)
        return self.scene_graph.get_query_output_port().Eval(sg_context)

    def proximity_geometries(self, body):
        frame_id = self.plant.GetBodyFrameIdOrThrow(body.index())
        return self.inspector.GetGeometries(frame_id, Role.kProximity)

    def visual_geometries(self, body):
        frame_id = self.plant.GetBodyFrameIdOrThrow(body.index())
        return self.inspector.GetGeometries(frame_id, Role.kIllustration)


def add_arm(plant, parser):
    (arm,) = parser.AddModels(url=model_url("iiwa14.sdf"))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("iiwa_link_0", arm))
    return {"arm": arm}


def add_arm_and_tool(plant, parser):
    models = add_arm(plant, parser)
    (tool,) = parser.AddModels(url=model_url("contact_tool.sdf"))
    plant.WeldFrames(
        plant.GetFrameByName("iiwa_flange", models["arm"]),
        plant.GetFrameByName("tool_mount", tool),
    )
    models["tool"] = tool
    return models


@pytest.fixture(scope="module")
def arm():
    return Scene(add_arm)


@pytest.fixture(scope="module")
def arm_tool():
    return Scene(add_arm_and_tool)


def rotation(rpy):
    return RotationMatrix(RollPitchYaw(rpy)).matrix()


def assert_pose(X, expected_xyz, expected_R, atol=ATOL):
    np.testing.assert_allclose(X.translation(), expected_xyz, rtol=0, atol=atol)
    np.testing.assert_allclose(X.rotation().matrix(), expected_R, rtol=0, atol=atol)


# ---------------------------------------------------------------------------------------------
# iiwa14.sdf: reference values
# ---------------------------------------------------------------------------------------------


def test_iiwa_structure(arm):
    plant, instance = arm.plant, arm.models["arm"]
    assert plant.GetModelInstanceName(instance) == "iiwa14"
    assert plant.num_positions() == 7
    assert plant.num_velocities() == 7
    assert sorted(plant.GetBodyByName(n, instance).name() for n in ARM_LINKS) == ARM_LINKS
    assert len(plant.GetBodyIndices(instance)) == 8


def test_iiwa_total_mass(arm, ref):
    plant, instance = arm.plant, arm.models["arm"]
    total = sum(plant.get_body(i).default_mass() for i in plant.GetBodyIndices(instance))
    expected = ref["reference_values"]["total_mass"]
    assert total == pytest.approx(expected, rel=MASS_RTOL, abs=0)
    assert plant.CalcTotalMass(arm.plant_context, [instance]) == pytest.approx(
        expected, rel=MASS_RTOL, abs=0
    )


def test_iiwa_link_origins_at_q0(arm, ref):
    plant, context = arm.plant, arm.plant_context
    plant.SetPositions(context, np.zeros(7))
    link_0 = plant.GetFrameByName("iiwa_link_0")
    origins = ref["reference_values"]["link_origins_in_link_0_at_q0"]
    assert sorted(origins) == ARM_LINKS
    for name, p in origins.items():
        X = plant.GetFrameByName(name).CalcPose(context, link_0)
        np.testing.assert_allclose(X.translation(), p, rtol=0, atol=ATOL, err_msg=name)


def test_iiwa_link_7_pose_at_q0(arm, ref):
    plant, context = arm.plant, arm.plant_context
    plant.SetPositions(context, np.zeros(7))
    expected = ref["reference_values"]["link_7_in_link_0_at_q0"]
    X = plant.GetFrameByName("iiwa_link_7").CalcPose(context, plant.GetFrameByName("iiwa_link_0"))
    assert_pose(X, expected["xyz"], expected["rotation_matrix"])


def test_iiwa_link_7_pose_at_q_test(arm, ref):
    plant, context = arm.plant, arm.plant_context
    rv = ref["reference_values"]
    plant.SetPositions(context, rv["q_test"])
    expected = rv["link_7_in_link_0_at_q_test"]
    X = plant.GetFrameByName("iiwa_link_7").CalcPose(context, plant.GetFrameByName("iiwa_link_0"))
    assert_pose(X, expected["xyz"], expected["rotation_matrix"])


def test_iiwa_mass_matrix_at_q_test(arm, ref):
    plant, context = arm.plant, arm.plant_context
    rv = ref["reference_values"]
    plant.SetPositions(context, rv["q_test"])
    M = plant.CalcMassMatrix(context)
    np.testing.assert_allclose(M, rv["mass_matrix_at_q_test"], rtol=0, atol=ATOL)


def test_iiwa_gravity_forces_at_q_test(arm, ref):
    plant, context = arm.plant, arm.plant_context
    rv = ref["reference_values"]
    plant.SetPositions(context, rv["q_test"])
    tau_g = plant.CalcGravityGeneralizedForces(context)
    np.testing.assert_allclose(tau_g, rv["gravity_generalized_forces_at_q_test"], rtol=0, atol=ATOL)


def test_iiwa_flange_frame(arm, ref):
    """iiwa_flange is the flange face, i.e. the URDF's iiwa_link_ee_kuka frame."""
    plant, context = arm.plant, arm.plant_context
    rv = ref["reference_values"]
    flange = plant.GetFrameByName("iiwa_flange")
    link_7 = plant.GetFrameByName("iiwa_link_7")
    assert flange.body().name() == "iiwa_link_7"
    face = ref["flange_face_in_link_7"]
    assert_pose(flange.CalcPose(context, link_7), face["xyz"], rotation(face["rpy"]))
    ee_kuka = rv["end_effector_frames_in_link_7"]["iiwa_link_ee_kuka"]
    assert_pose(flange.CalcPose(context, link_7), ee_kuka["xyz"], ee_kuka["rotation_matrix"])
    # The URDF's iiwa_link_ee is the flange frame turned by Ry(-pi/2): at q_test it must match.
    plant.SetPositions(context, rv["q_test"])
    X_0F = flange.CalcPose(context, plant.GetFrameByName("iiwa_link_0"))
    X_FE = RigidTransform(RollPitchYaw(0.0, -np.pi / 2, 0.0), [0.0, 0.0, 0.0])
    expected = rv["iiwa_link_ee_in_link_0_at_q_test"]
    assert_pose(X_0F.multiply(X_FE), expected["xyz"], expected["rotation_matrix"])


# ---------------------------------------------------------------------------------------------
# iiwa14.sdf: joints, actuators, reflected inertia
# ---------------------------------------------------------------------------------------------


def test_iiwa_joints(arm, ref):
    plant = arm.plant
    for name in ARM_JOINTS:
        data = ref["joints"][name]
        joint = plant.GetJointByName(name)
        lim = data["limits"]
        assert isinstance(joint, RevoluteJoint), name
        assert joint.parent_body().name() == data["parent"]
        assert joint.child_body().name() == data["child"]
        # The joint frame is the child link frame, and the axis is +z of it.
        X_CJ = joint.frame_on_child().CalcPoseInBodyFrame(arm.plant_context)
        assert_pose(X_CJ, [0, 0, 0], np.eye(3), atol=1e-15)
        np.testing.assert_allclose(joint.revolute_axis(), data["axis"], rtol=0, atol=1e-15)
        assert joint.position_lower_limits()[0] == lim["lower"], name
        assert joint.position_upper_limits()[0] == lim["upper"], name
        assert joint.velocity_lower_limits()[0] == -lim["velocity"], name
        assert joint.velocity_upper_limits()[0] == lim["velocity"], name
        assert joint.acceleration_lower_limits()[0] == -lim["acceleration"], name
        assert joint.acceleration_upper_limits()[0] == lim["acceleration"], name
        assert joint.default_damping() == data["damping"] == 0.0, name


def test_iiwa_actuators(arm, ref):
    plant = arm.plant
    assert plant.num_actuators() == 7
    assert plant.num_actuated_dofs() == 7
    for index, name in zip(plant.GetJointActuatorIndices(), ARM_JOINTS, strict=True):
        data = ref["joints"][name]
        actuator = plant.get_joint_actuator(index)
        assert actuator.name() == name
        assert actuator.joint().name() == name
        assert actuator.effort_limit() == data["limits"]["effort"]
        assert actuator.default_gear_ratio() == data["gear_ratio"]
        assert actuator.default_rotor_inertia() == data["rotor_inertia"]
        expected = data["gear_ratio"] ** 2 * data["rotor_inertia"]
        assert actuator.default_reflected_inertia() == pytest.approx(expected, rel=1e-15)


def test_iiwa_reflected_inertia_enters_mass_matrix(ref):
    """Zeroing the rotor inertias lowers the mass-matrix diagonal by gear_ratio^2 * rotor_inertia."""
    scene = Scene(add_arm)
    plant, context = scene.plant, scene.plant_context
    plant.SetPositions(context, ref["reference_values"]["q_test"])
    M = plant.CalcMassMatrix(context)
    reflected = []
    for index, name in zip(plant.GetJointActuatorIndices(), ARM_JOINTS, strict=True):
        data = ref["joints"][name]
        reflected.append(data["gear_ratio"] ** 2 * data["rotor_inertia"])
        plant.get_joint_actuator(index).SetRotorInertia(context, 0.0)
    M_links_only = plant.CalcMassMatrix(context)
    np.testing.assert_allclose(M - M_links_only, np.diag(reflected), rtol=0, atol=1e-12)
    # It is most of the diagonal (3.38176 kg*m^2 on joints 1-4).
    assert sum(reflected) > 2 * np.trace(M_links_only)


# ---------------------------------------------------------------------------------------------
# iiwa14.sdf: collision geometry
# ---------------------------------------------------------------------------------------------


def test_iiwa_collision_geometry_is_point_contact_with_friction(arm):
    plant, inspector = arm.plant, arm.inspector
    for name in ARM_LINKS:
        body = plant.GetBodyByName(name)
        (geometry,) = arm.proximity_geometries(body)
        assert len(arm.visual_geometries(body)) == 1, name
        props = inspector.GetProximityProperties(geometry)
        assert not props.HasGroup("hydroelastic"), name
        friction = props.GetProperty("material", "coulomb_friction")
        assert friction.static_friction() == MU, name
        assert friction.dynamic_friction() == MU, name


def test_iiwa_link_7_collision_ends_at_the_flange_face(arm):
    inspector = arm.inspector
    (geometry,) = arm.proximity_geometries(arm.plant.GetBodyByName("iiwa_link_7"))
    X = inspector.GetPoseInFrame(geometry)
    shape = inspector.GetShape(geometry)
    assert X.translation()[2] + shape.length() / 2 == pytest.approx(FLANGE_OFFSET, abs=1e-15)


def test_iiwa_wrist_collision_filter_group(arm, ref):
    plant, inspector = arm.plant, arm.inspector
    geometry = {n: arm.proximity_geometries(plant.GetBodyByName(n))[0] for n in ARM_LINKS}
    (group,) = ref["collision_filter_groups"]
    members = group["members"]
    assert group["ignores"] == [group["name"]]
    for a in members:
        for b in members:
            if a != b:
                assert inspector.CollisionFiltered(geometry[a], geometry[b]), (a, b)
    # Not a blanket filter: link 3 and link 7 may still collide.
    assert not inspector.CollisionFiltered(geometry["iiwa_link_3"], geometry["iiwa_link_7"])


# ---------------------------------------------------------------------------------------------
# contact_tool.sdf
# ---------------------------------------------------------------------------------------------


def test_tool_frames_on_the_arm(arm_tool, ref):
    plant, context = arm_tool.plant, arm_tool.plant_context
    tool = arm_tool.models["tool"]
    flange = plant.GetFrameByName("iiwa_flange")
    tip = plant.GetFrameByName("tool_tip", tool)
    mount = plant.GetFrameByName("tool_mount", tool)
    plant.SetPositions(context, np.zeros(7))
    assert_pose(mount.CalcPose(context, flange), [0, 0, 0], np.eye(3), atol=1e-15)
    assert_pose(tip.CalcPose(context, flange), [0, 0, TOOL_TIP_OFFSET], np.eye(3), atol=1e-15)
    # At q = 0: link_7 origin z (1.261) + flange 0.045 + rod 0.10 + tip radius 0.02 = 1.426.
    z_link_7 = ref["reference_values"]["link_7_in_link_0_at_q0"]["xyz"][2]
    expected_z = z_link_7 + FLANGE_OFFSET + ROD_LENGTH + TIP_RADIUS
    assert expected_z == pytest.approx(1.426, abs=1e-12)
    assert_pose(tip.CalcPoseInWorld(context), [0, 0, expected_z], np.eye(3))
    # At q_test the tip is 0.165 m along link_7 +z from the link_7 origin.
    rv = ref["reference_values"]
    plant.SetPositions(context, rv["q_test"])
    X = rv["link_7_in_link_0_at_q_test"]
    R = np.array(X["rotation_matrix"])
    expected_p = np.array(X["xyz"]) + R @ [0, 0, FLANGE_OFFSET + TOOL_TIP_OFFSET]
    assert_pose(tip.CalcPoseInWorld(context), expected_p, R)
    center = plant.GetFrameByName("tool_tip_center", tool).CalcPose(context, tip)
    assert_pose(center, [0, 0, -TIP_RADIUS], np.eye(3), atol=1e-15)


def test_tool_mass_properties(arm_tool):
    body = arm_tool.plant.GetBodyByName("tool", arm_tool.models["tool"])
    # Rod 0.15 kg (solid cylinder on z in [0, 0.10]) + tip 0.15 kg (solid sphere at z = 0.10).
    rod = SpatialInertia.SolidCylinderWithMass(0.15, ROD_RADIUS, ROD_LENGTH, [0, 0, 1])
    rod = rod.Shift([0, 0, -ROD_LENGTH / 2])  # about the tool origin
    sphere = SpatialInertia.SolidSphereWithMass(0.15, TIP_RADIUS).Shift([0, 0, -ROD_LENGTH])
    expected = rod
    expected += sphere  # SpatialInertia has += but no + in pydrake
    actual = body.default_spatial_inertia()
    assert actual.get_mass() == pytest.approx(0.3, rel=1e-15)
    np.testing.assert_allclose(actual.get_com(), [0, 0, 0.075], rtol=0, atol=1e-15)
    np.testing.assert_allclose(
        actual.CalcRotationalInertia().CopyToFullMatrix3(),
        expected.CalcRotationalInertia().CopyToFullMatrix3(),
        rtol=0,
        atol=1e-15,
    )


def test_tool_geometry_and_contact_properties(arm_tool):
    inspector = arm_tool.inspector
    body = arm_tool.plant.GetBodyByName("tool", arm_tool.models["tool"])
    # Only the tip has collision geometry; the rod is visual only.
    (tip,) = arm_tool.proximity_geometries(body)
    assert len(arm_tool.visual_geometries(body)) == 2
    shape = inspector.GetShape(tip)
    assert isinstance(shape, Sphere) and shape.radius() == TIP_RADIUS
    assert inspector.GetPoseInFrame(tip).IsExactlyEqualTo(RigidTransform([0, 0, ROD_LENGTH]))
    assert_tip_properties(inspector.GetProximityProperties(tip))


def assert_tip_properties(props):
    """Compliant hydroelastic, with every property explicit (HydroelasticType is not bound
    in pydrake, so compliance itself is checked by the contact queries below)."""
    assert props.HasProperty("hydroelastic", "compliance_type")
    assert props.GetProperty("hydroelastic", "hydroelastic_modulus") == TIP_MODULUS
    assert props.GetProperty("hydroelastic", "resolution_hint") == TIP_RESOLUTION
    assert props.GetProperty("hydroelastic", "margin") == 0.0
    assert props.GetProperty("material", "hunt_crossley_dissipation") == 0.0
    assert props.GetProperty("material", "relaxation_time") == 0.0
    friction = props.GetProperty("material", "coulomb_friction")
    assert isinstance(friction, CoulombFriction)
    assert friction.static_friction() == MU and friction.dynamic_friction() == MU


def assert_rigid_surface_properties(props):
    assert props.HasProperty("hydroelastic", "compliance_type")
    # A compliant geometry must have a modulus; a rigid one has none.
    assert not props.HasProperty("hydroelastic", "hydroelastic_modulus")
    assert props.GetProperty("hydroelastic", "margin") == 0.0
    assert props.GetProperty("material", "hunt_crossley_dissipation") == 0.0
    assert props.GetProperty("material", "relaxation_time") == 0.0
    friction = props.GetProperty("material", "coulomb_friction")
    assert friction.static_friction() == MU and friction.dynamic_friction() == MU


# ---------------------------------------------------------------------------------------------
# surface.sdf and the hydroelastic pair tool tip / surface
# ---------------------------------------------------------------------------------------------


def fixed_and_free(fixed, fixed_link, free=None):
    """Welds ``fixed`` (its link ``fixed_link``) to the world; ``free`` is a floating model."""

    def add(plant, parser):
        (a,) = parser.AddModels(url=model_url(fixed))
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(fixed_link, a))
        models = {"fixed": a}
        if free is not None:
            (models["free"],) = parser.AddModels(url=model_url(free))
        return models

    return add


def test_surface_geometry():
    scene = Scene(fixed_and_free("surface.sdf", "surface"))
    plant, inspector = scene.plant, scene.inspector
    instance = scene.models["fixed"]
    assert plant.GetModelInstanceName(instance) == "surface"
    body = plant.GetBodyByName("surface", instance)
    assert body.default_mass() == 10.0
    np.testing.assert_allclose(body.default_com(), [0, 0, -0.025], rtol=0, atol=1e-15)
    (geometry,) = scene.proximity_geometries(body)
    assert len(scene.visual_geometries(body)) == 1
    shape = inspector.GetShape(geometry)
    assert isinstance(shape, Box)
    np.testing.assert_array_equal(shape.size(), [1.2, 1.2, 0.05])
    assert inspector.GetPoseInFrame(geometry).IsExactlyEqualTo(RigidTransform([0, 0, -0.025]))
    assert_rigid_surface_properties(inspector.GetProximityProperties(geometry))
    # The top face is the plane z = 0 of the link frame (here the world frame).
    query = scene.query_object()
    for point, distance in [([0.1, 0.2, 0.3], 0.3), ([-0.5, 0.4, 0.0], 0.0)]:
        (d,) = query.ComputeSignedDistanceToPoint(point)
        assert d.distance == pytest.approx(distance, abs=1e-12)


def test_tip_makes_hydroelastic_contact_with_surface():
    """Tip pressed 1 mm into the surface: a compliant-rigid hydroelastic contact surface whose
    peak pressure is E * depth / R = 1e7 * 0.001 / 0.02 = 5e5 Pa."""
    scene = Scene(fixed_and_free("surface.sdf", "surface", "contact_tool.sdf"))
    plant, inspector = scene.plant, scene.inspector
    tool = plant.GetBodyByName("tool", scene.models["free"])
    depth = 0.001
    # The tool points down (-z of the world) with tool_tip 1 mm below the surface.
    X_WT = RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0, 0, TOOL_TIP_OFFSET - depth])
    plant.SetFreeBodyPose(scene.plant_context, tool, X_WT)
    tip_frame = plant.GetFrameByName("tool_tip", scene.models["free"])
    np.testing.assert_allclose(
        tip_frame.CalcPoseInWorld(scene.plant_context).translation(), [0, 0, -depth], atol=1e-15
    )
    (surface,) = scene.query_object().ComputeContactSurfaces(
        HydroelasticContactRepresentation.kTriangle
    )
    names = {inspector.GetName(surface.id_M()), inspector.GetName(surface.id_N())}
    assert names == {"surface::surface_collision", "contact_tool::tip_collision"}
    assert surface.total_area() > 0.0
    field, mesh = surface.tri_e_MN(), surface.tri_mesh_W()
    peak = np.max([field.EvaluateAtVertex(v) for v in range(mesh.num_vertices())])
    assert peak == pytest.approx(TIP_MODULUS * depth / TIP_RADIUS, rel=1e-3)


@pytest.mark.parametrize(
    "model, link, offset",
    [("surface.sdf", "surface", [0, 0, -0.01]), ("planar_surface.sdf", "surface", [0, -0.01, 0])],
)
def test_surfaces_are_rigid_hydroelastic(model, link, offset):
    """Two overlapping copies: Drake refuses hydroelastic contact between two rigid geometries."""
    scene = Scene(fixed_and_free(model, link, model))
    body = scene.plant.GetBodyByName(link, scene.models["free"])
    scene.plant.SetFreeBodyPose(scene.plant_context, body, RigidTransform(offset))
    with pytest.raises(RuntimeError, match="two rigid objects"):
        scene.query_object().ComputeContactSurfaces(HydroelasticContactRepresentation.kTriangle)


@pytest.mark.parametrize("model, link", [("contact_tool.sdf", "tool"), ("planar_tool.sdf", "tool")])
def test_tool_spheres_are_compliant_hydroelastic(model, link):
    """Two overlapping copies of a rigid geometry would raise; compliant ones give a surface."""

    def add(plant, parser):
        (a,) = parser.AddModels(url=model_url(model))
        (b,) = parser.AddModels(url=model_url(model))
        if model == "contact_tool.sdf":
            plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("tool_mount", a))
        return {"fixed": a, "free": b}

    scene = Scene(add)
    plant = scene.plant
    body = plant.GetBodyByName(link, scene.models["free"])
    if model == "contact_tool.sdf":
        plant.SetFreeBodyPose(scene.plant_context, body, RigidTransform([0, 0, 0.03]))
    else:  # the second planar tool: move its sphere 0.03 m along x via its joint
        plant.GetJointByName("tool_x", scene.models["free"]).set_translation(
            scene.plant_context, 0.03
        )
    surfaces = scene.query_object().ComputeContactSurfaces(
        HydroelasticContactRepresentation.kTriangle
    )
    assert len(surfaces) == 1


# ---------------------------------------------------------------------------------------------
# planar_tool.sdf and planar_surface.sdf
# ---------------------------------------------------------------------------------------------


def add_planar(plant, parser):
    (tool,) = parser.AddModels(url=model_url("planar_tool.sdf"))
    (surface,) = parser.AddModels(url=model_url("planar_surface.sdf"))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("surface", surface))
    plant.mutable_gravity_field().set_gravity_vector([0.0, -9.81, 0.0])
    return {"tool": tool, "surface": surface}


def test_planar_tool_joints_and_actuators():
    scene = Scene(add_planar)
    plant, tool = scene.plant, scene.models["tool"]
    assert plant.GetModelInstanceName(tool) == "planar_tool"
    assert plant.num_positions() == 2
    joints = [plant.get_joint(i) for i in plant.GetJointIndices(tool)]
    prismatic = [j for j in joints if isinstance(j, PrismaticJoint)]
    assert [j.name() for j in prismatic] == ["tool_x", "tool_y"]
    x, y = prismatic
    assert x.parent_body().index() == plant.world_body().index()
    assert x.child_body().name() == "carriage_x"
    assert y.parent_body().name() == "carriage_x"
    assert y.child_body().name() == "tool"
    np.testing.assert_array_equal(x.translation_axis(), [1, 0, 0])
    np.testing.assert_array_equal(y.translation_axis(), [0, 1, 0])
    for joint in prismatic:
        assert joint.position_lower_limits()[0] == -np.inf
        assert joint.position_upper_limits()[0] == np.inf
        assert joint.default_damping() == 0.0
    assert plant.num_actuators() == 2
    for name in ["tool_x", "tool_y"]:
        actuator = plant.GetJointActuatorByName(name, tool)
        assert actuator.joint().name() == name
        assert actuator.effort_limit() == 1000.0
    # The joints move the tool centre to (tool_x, tool_y, 0) in the world.
    plant.SetPositions(scene.plant_context, tool, [0.3, 0.5])
    X = plant.GetBodyByName("tool", tool).EvalPoseInWorld(scene.plant_context)
    assert_pose(X, [0.3, 0.5, 0.0], np.eye(3), atol=1e-15)


def test_planar_tool_body_and_tip():
    scene = Scene(add_planar)
    plant, inspector, tool = scene.plant, scene.inspector, scene.models["tool"]
    body = plant.GetBodyByName("tool", tool)
    assert body.default_mass() == 1.0
    expected = UnitInertia.SolidSphere(TIP_RADIUS).CopyToFullMatrix3()  # mass 1 kg
    np.testing.assert_allclose(
        body.default_rotational_inertia().CopyToFullMatrix3(), expected, rtol=0, atol=1e-18
    )
    assert plant.GetBodyByName("carriage_x", tool).default_mass() == 0.5
    (geometry,) = scene.proximity_geometries(body)
    shape = inspector.GetShape(geometry)
    assert isinstance(shape, Sphere) and shape.radius() == TIP_RADIUS
    assert inspector.GetPoseInFrame(geometry).IsExactlyIdentity()
    assert_tip_properties(inspector.GetProximityProperties(geometry))
    tip = plant.GetFrameByName("tool_tip", tool)
    assert tip.body().index() == body.index()
    assert_pose(tip.CalcPose(scene.plant_context, body.body_frame()), [0, -0.02, 0], np.eye(3))


def test_planar_surface_geometry_and_touching_height():
    scene = Scene(add_planar)
    plant, inspector = scene.plant, scene.inspector
    surface, tool = scene.models["surface"], scene.models["tool"]
    assert plant.GetModelInstanceName(surface) == "planar_surface"
    body = plant.GetBodyByName("surface", surface)
    (geometry,) = scene.proximity_geometries(body)
    shape = inspector.GetShape(geometry)
    assert isinstance(shape, Box)
    np.testing.assert_array_equal(shape.size(), [2.0, 0.1, 0.2])
    assert inspector.GetPoseInFrame(geometry).IsExactlyEqualTo(RigidTransform([0, -0.05, 0]))
    assert_rigid_surface_properties(inspector.GetProximityProperties(geometry))
    query = scene.query_object()
    (d,) = [d for d in query.ComputeSignedDistanceToPoint([0.3, 0.25, 0.05]) if d.id_G == geometry]
    assert d.distance == pytest.approx(0.25, abs=1e-12)
    # With tool_y = 0.02 the sphere just touches the plane y = 0, at tool_tip.
    plant.SetPositions(scene.plant_context, tool, [0.1, 0.02])
    tip = plant.GetFrameByName("tool_tip", tool).CalcPoseInWorld(scene.plant_context)
    np.testing.assert_allclose(tip.translation(), [0.1, 0.0, 0.0], rtol=0, atol=1e-15)
    (pair,) = scene.query_object().ComputeSignedDistancePairwiseClosestPoints(0.1)
    assert pair.distance == pytest.approx(0.0, abs=1e-12)


def test_scene_graph_is_not_needed_to_parse():
    """All model files also parse into a plant without a SceneGraph (geometry ignored)."""
    plant = MultibodyPlant(0.0)
    parser = make_parser(plant)
    for name in MODEL_FILES:
        assert len(parser.AddModels(url=model_url(name))) == 1, name


def test_models_use_no_other_package():
    """Only primitives: no mesh <uri>, and no URL of another package (Drake's drake_models
    would download)."""
    for name in MODEL_FILES:
        text = (models_dir() / name).read_text()
        assert "<uri>" not in text, name
        for url in re.findall(r"[a-z]+://[^\s<\"']*", text):
            assert url.startswith(("package://drake_contact/", "http://", "https://")), (name, url)
