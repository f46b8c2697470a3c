"""The contact controller of any arm (``drake_contact.controllers``): what it adds, what it reads
(the arm's measured joint state and wrist force, not the plant), and bad input."""

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from drake_contact import controllers
from drake_contact.law import ContactTransitionLaw, ModulationParams, PlaneSurface, Task
from drake_contact.law.nominal import LinearSecondOrderDS
from drake_contact.stations.arm import TIP_FRAME, AddArmWithTool
from drake_contact.stations.iiwa import IIWA, NOMINAL_POSTURE

JOINTS = IIWA.joint_actuators


def _add_iiwa(plant):
    _, arm, tool = AddArmWithTool(plant, IIWA)
    return arm, tool


def _add(nominal_posture):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), builder)
    arm, tool = _add_iiwa(plant)
    control = controllers.MakeControlPlant(_add_iiwa)
    M_jj = controllers.mass_matrix_diagonal(control, NOMINAL_POSTURE)
    controllers.SetVelocityServoGains(
        plant, arm=arm, joint_actuators=JOINTS, M_jj=M_jj, servo_bandwidth=100.0
    )
    plant.Finalize()
    surface = PlaneSurface([0.0, 0.0, 1.0], [0.8, 0.0, 0.3])
    law = ContactTransitionLaw(surface, ModulationParams(), Task([0.45, 0.0, 0.3]))
    loop = controllers.AddContactControlLoop(
        builder, plant=plant, arm=arm, tool_frame=plant.GetFrameByName(TIP_FRAME, tool),
        control_plant=control, law=law, nominal=LinearSecondOrderDS(np.eye(3), np.eye(3), [0.45, 0, 0.4]),
        period=0.005, servo_bandwidth=100.0, nominal_posture=nominal_posture, normal=surface.normal,
    )  # fmt: skip
    return builder, plant, loop


def test_adds_the_named_chain_and_closes_it_on_the_arm():
    builder, plant, loop = _add(NOMINAL_POSTURE)
    controller = loop.controller
    diagram = builder.Build()
    for name in ("measured_state", "tick", "tool_state", "diff_ik", "use_robot_state",
                 "servo_command", "feedforward", "actuation"):  # fmt: skip
        assert diagram.HasSubsystemNamed(name)
    # The tool's commanded orientation: +z along -normal (pointing down into the table).
    np.testing.assert_allclose(controller.tick.R_WE.col(2), [0.0, 0.0, -1.0], atol=1e-12)
    # The tick is the DS: its inputs are the measured joint state and the DS's optional ones
    # (X_WS, V_WS, the measured force F_T_W, left free without a tool body to sense).
    assert controller.ds is controller.tick
    ds_inputs = {controller.ds.get_input_port(i).get_name()
                 for i in range(controller.ds.num_input_ports())}  # fmt: skip
    assert ds_inputs == {"state", "X_WS", "V_WS", "F_T_W"}
    assert {"phase", "last_x_cmd", "X_WE_desired", "tau_contact"} <= {
        controller.tick.get_output_port(i).get_name()
        for i in range(controller.tick.num_output_ports())
    }


def test_the_controller_reads_the_arms_joint_state_not_the_plant():
    """What a robot gives is all the controller sees: its tick and DiffIK are on the control plant
    (the arm and its tool alone), fed by the arm's ``[q, v]`` (7 + 7 numbers for the iiwa), not by
    the station's plant state, and its commands are 7 joint positions and 7 torques."""
    builder, plant, loop = _add(NOMINAL_POSTURE)
    controller = loop.controller
    n = len(JOINTS)
    assert controller.measured_state.size() == 2 * n
    assert controller.tick.GetInputPort("state").size() == 2 * n
    assert controller.measured_force.size() == 3
    assert controller.position_command.size() == n
    assert controller.torque_command.size() == n


def test_rejects_a_posture_of_the_wrong_size():
    with pytest.raises(ValueError, match="nominal_posture"):
        _add(NOMINAL_POSTURE[:6])


@pytest.mark.parametrize("model", ["iiwa14.sdf", "ur5e.sdf", "contact_tool.sdf", "surface.sdf"])
def test_a_model_parsed_from_its_text_is_the_model_of_its_file(model):
    """``resources.AddPackageModel`` (the cached text, the fast path) and ``Parser.AddModels`` of
    the file's URL give the same plant: names, masses, inertias and geometry."""
    from pydrake.geometry import Role
    from pydrake.multibody.tree import BodyIndex

    from drake_contact.resources import AddPackageModel, MakeParser, model_url

    def build(add):
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3), builder)
        add(MakeParser(plant))
        plant.Finalize()
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, np.linspace(0.1, 0.7, plant.num_positions()))
        inspector = scene_graph.model_inspector()
        geometries = [
            (inspector.GetName(g), str(inspector.GetShape(g)), inspector.GetPoseInFrame(g).GetAsMatrix4().tolist())
            for g in inspector.GetAllGeometryIds(Role.kProximity)
        ] + [inspector.NumGeometriesWithRole(Role.kIllustration)]  # fmt: skip
        return (
            [
                plant.get_body(BodyIndex(i)).scoped_name().get_full()
                for i in range(plant.num_bodies())
            ],
            plant.CalcMassMatrix(context).tolist(),
            plant.CalcGravityGeneralizedForces(context).tolist(),
            geometries,
        )

    assert build(lambda parser: AddPackageModel(parser, model)) == build(
        lambda parser: parser.AddModels(url=model_url(model))
    )
