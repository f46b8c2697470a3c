"""The UR5e station: the contact tool on a Universal Robots UR5e (``models/ur5e.sdf``, from UR's
published kinematic and inertial data) above the scenario's surface, closed by the same generic
controller as the iiwa (``arm_controller.AddContactController``)."""

from __future__ import annotations

import functools

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from drake_contact.registry import StationEntry, register_station
from drake_contact.scenario import Scenario, Setup, resolve
from drake_contact.stations import arm_controller
from drake_contact.stations.contact import AddStationPlant, ApplyContactProperties
from drake_contact.stations.iiwa import (
    SURFACE,
    AddArmContactLoop,
    AddSurfaceModel,
    SetArmInitialState,
)

ARM = "ur5e"
JOINTS = [
    f"ur5e_{name}_joint"
    for name in ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
]

#: rad: the tool tip pointing straight down at about (0.45, 0, 0.4) m, the elbow bent away from
#: its stretch singularity (q3 = 0) and the wrist from its own (q5 = 0): the IK seed, the servo
#: gains' posture and DiffIK's nominal posture (no null space on a 6-joint arm holding a pose).
NOMINAL_POSTURE = np.array([2.84, -1.71, 1.62, -1.48, -1.57, -1.87])


def _add_models(plant):
    return arm_controller.AddArmAndTool(
        plant, arm_model="ur5e.sdf", base_frame="ur5e_link_0", flange_frame="ur5e_flange"
    )


@functools.cache
def _nominal_mass_matrix_diagonal() -> np.ndarray:
    control = arm_controller.MakeArmControlPlant(_add_models)
    return arm_controller.mass_matrix_diagonal(control, NOMINAL_POSTURE)


def MakeUR5eStation(setup: Setup | Scenario, meshcat=None):
    """Builds the UR5e closed loop of ``setup`` (a Scenario is resolved first); returns the
    Diagram.

    Plant (``plant``, discrete at ``plant.time_step``): the UR5e welded to the world at identity
    (its base frame, z up), ``contact_tool`` welded at ``ur5e_flange``, and the surface as on the
    iiwa station (``iiwa.AddSurfaceModel``), contact properties from ``contact``. Control:
    ``iiwa.AddArmContactLoop`` (the generic ``arm_controller.AddContactController``, the joint
    velocity servo ``Kd = 2 M_jj omega_s`` at ``NOMINAL_POSTURE``). Exported ports and loggers:
    those of ``iiwa.MakeContactStation`` (``plant.state`` holds the 6 joints).
    """
    setup = resolve(setup)
    scenario = setup.scenario
    if scenario.station != ARM:
        raise ValueError(f"station = {scenario.station!r} is invalid: allowed 'ur5e' here")
    builder = DiagramBuilder()
    plant, scene_graph = AddStationPlant(
        builder, plant_config=scenario.plant, gravity=scenario.gravity
    )
    parser, arm, tool = _add_models(plant)
    surface = AddSurfaceModel(
        plant, parser, surface=scenario.surface, true_surface=setup.true_surface,
        surface_motion=scenario.surface_motion, fender=scenario.fender,
    )  # fmt: skip
    tool_body = plant.GetBodyByName("tool", tool)
    ApplyContactProperties(
        plant, scene_graph, tool_body, plant.GetBodyByName(SURFACE, surface),
        contact=scenario.contact, collision_geometry=scenario.surface.collision_geometry,
    )  # fmt: skip
    control = arm_controller.MakeArmControlPlant(lambda p: _add_models(p), gravity=scenario.gravity)
    arm_controller.SetVelocityServoGains(
        plant, arm=arm, joint_actuators=JOINTS, M_jj=_nominal_mass_matrix_diagonal(),
        servo_bandwidth=scenario.controller.servo_bandwidth,
    )  # fmt: skip
    plant.Finalize()
    plant.set_name("plant")
    return AddArmContactLoop(
        builder, setup, plant=plant, scene_graph=scene_graph, arm=arm, tool_body=tool_body,
        control_plant=control, nominal_posture=NOMINAL_POSTURE, meshcat=meshcat, kind="ur5e",
    )  # fmt: skip


#: The UR5e station's initial state: the generic arm station's.
SetUR5eInitialState = SetArmInitialState

STATION = register_station(
    StationEntry(
        name=ARM,
        dim=3,
        make_station=MakeUR5eStation,
        set_initial_state=SetUR5eInitialState,
        tool_body="contact_tool",
        description="a UR5e with the iiwa station's contact tool and controller",
    )
)
