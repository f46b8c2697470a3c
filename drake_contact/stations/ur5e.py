"""The UR5e station: the contact tool on a Universal Robots UR5e (``models/ur5e.sdf``, from UR's
published kinematic and inertial data) above the scenario's surface, closed by the same generic
controller as the iiwa (``arm.MakeArmStation``)."""

from __future__ import annotations

import functools

import numpy as np

from drake_contact.registry import StationEntry, register_station
from drake_contact.stations.arm import (
    ArmModel,
    MakeArmStation,
    MakeStationControlPlant,
    SetArmInitialState,
)
from drake_contact.stations.plant import ToolPressCurve

#: rad: the tool tip pointing straight down at about (0.45, 0, 0.4) m, the elbow bent away from
#: its stretch singularity (q3 = 0) and the wrist from its own (q5 = 0): the IK seed, the servo
#: gains' posture and DiffIK's nominal posture (no null space on a 6-joint arm holding a pose).
NOMINAL_POSTURE = np.array([2.84, -1.71, 1.62, -1.48, -1.57, -1.87])

UR5E = ArmModel(
    instance="ur5e",
    model_file="ur5e.sdf",
    base_frame="ur5e_link_0",
    flange_frame="ur5e_flange",
    joint_actuators=tuple(
        f"ur5e_{name}_joint"
        for name in ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
    ),
    nominal_posture=NOMINAL_POSTURE,
)


def MakeUR5eStation(setup, meshcat=None):
    """The UR5e closed loop of ``setup`` (``arm.MakeArmStation``); returns the ``Station``."""
    return MakeArmStation(UR5E, setup, meshcat)


def MakeUR5eControlPlant(*, gravity=None):
    """The UR5e and its tool alone, finalized."""
    return MakeStationControlPlant(UR5E, gravity=gravity)


STATION = register_station(
    StationEntry(
        name="ur5e",
        dim=3,
        make_station=MakeUR5eStation,
        set_initial_state=SetArmInitialState,
        tool_body="contact_tool",
        make_control_plant=MakeUR5eControlPlant,
        arm=UR5E,
        press_curve=functools.partial(ToolPressCurve, "contact_tool.sdf"),
        description="a UR5e with the iiwa station's contact tool and controller",
    )
)
