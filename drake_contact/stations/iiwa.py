"""The iiwa 14 station: the contact tool on a KUKA LBR iiwa 14 above a table top (Section IV), or
above a rigid sphere or cylinder (``surface.shape``), the tool held along the local normal
(``arm.MakeArmStation``)."""

from __future__ import annotations

import functools

import numpy as np

from drake_contact.registry import StationEntry, register_station
from drake_contact.stations.arm import (
    TIP_FRAME,
    TOOL,
    ArmModel,
    MakeArmStation,
    MakeStationControlPlant,
    SetArmInitialState,
)
from drake_contact.stations.plant import ToolPressCurve

#: rad: elbow up, the tool pointing straight down (pitches q2 - q4 + q6 = pi) with its tip at about
#: (0.56, 0, 0.36) m. The DiffIK null-space target, the IK seed and the posture of the servo gains.
NOMINAL_POSTURE = np.array([0.0, 0.45, 0.0, -1.45, 0.0, np.pi - 1.9, 0.0])

IIWA = ArmModel(
    instance="iiwa14",
    model_file="iiwa14.sdf",
    base_frame="iiwa_link_0",
    flange_frame="iiwa_flange",
    joint_actuators=tuple(f"iiwa_joint_{i}" for i in range(1, 8)),
    nominal_posture=NOMINAL_POSTURE,
)


def MakeIiwaStation(setup, meshcat=None):
    """The iiwa 14 closed loop of ``setup`` (``arm.MakeArmStation``); returns the ``Station``."""
    return MakeArmStation(IIWA, setup, meshcat)


def IiwaRobotDrivers(scenario) -> dict:
    """The iiwa's robot-side driver (``drake-contact hardware sim``) when the scenario names none:
    the station's own servo behind the iiwa's LCM messages (``StationServoDriver``), its status
    every controller period, on the bus ``default``."""
    from drake_contact.scenario.schema import StationServoDriver

    return {IIWA.instance: StationServoDriver(lcm_status_period=scenario.controller.period)}


def IiwaPositionServo(scenario, point, normal):
    """The iiwa's own position servo at the tool along ``normal``, the tool at ``point``
    (``stations.servo.servo_at_tool``), when the scenario closes on its commands
    (``hardware.closes_on: commanded``) on Drake's ``IiwaDriver`` (its gains); None otherwise
    (the station's servo, or a controller closed on the measured state)."""
    from pydrake.manipulation import IiwaDriver

    from drake_contact import checks
    from drake_contact.stations.arm import SolveToolNormalIK
    from drake_contact.stations.servo import driver_gains, servo_at_tool

    driver = scenario.model_drivers.get(IIWA.instance)
    if scenario.hardware.closes_on != "commanded" or not isinstance(driver, IiwaDriver):
        return None
    gravity = scenario.gravity
    plant, tip = _servo_plant(None if gravity is None else tuple(gravity))
    q = SolveToolNormalIK(plant, IIWA, point, normal)
    if q is None:
        checks.fail(
            "contact_point", list(point), "a point the arm reaches with its tool normal to the "
            "surface (where its servo is modelled for the force row)",
        )  # fmt: skip
    kp, kd = driver_gains(driver)
    return servo_at_tool(plant, tip, q, normal, kp, kd)


@functools.lru_cache(maxsize=4)
def _servo_plant(gravity: tuple | None):
    """``(control plant, tool tip frame)`` the servo is modelled on, built once per gravity: every
    resolve of a scenario on Drake's driver asks for it (a campaign, ``Setup.varied``)."""
    plant = MakeIiwaControlPlant(gravity=gravity)
    return plant, plant.GetFrameByName(TIP_FRAME, plant.GetModelInstanceByName(TOOL))


def MakeIiwaControlPlant(*, gravity=None):
    """The iiwa and its tool alone, finalized: what DiffIK, the feed-forward and reach use."""
    return MakeStationControlPlant(IIWA, gravity=gravity)


STATION = register_station(
    StationEntry(
        name="iiwa",
        dim=3,
        make_station=MakeIiwaStation,
        set_initial_state=SetArmInitialState,
        tool_body="contact_tool",
        make_control_plant=MakeIiwaControlPlant,
        arm=IIWA,
        supports_fender=True,
        supports_reach=True,
        press_curve=functools.partial(ToolPressCurve, "contact_tool.sdf"),
        drivers=IiwaRobotDrivers,
        position_servo=IiwaPositionServo,
        description="a KUKA iiwa 14 with its contact tool, DiffIK and a joint velocity servo",
    )
)
