"""Scenario 1 (ur5e_leave) on the UR5e, through the same generic controller as the iiwa: the law
touches the table once, slowly, at x^c; with M = I the tool hits it and bounces.

The runs simulate the law's task to its end and a short M = I run (marked ``slow``).
"""

import numpy as np
import pytest

from drake_contact.metrics import signals
from drake_contact.run import RunScenario, without_modulation
from drake_contact.scenario import load_setup
from drake_contact.stations.ur5e import UR5E, MakeUR5eStation

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow

LOGGED = signals.logged()
JOINTS = UR5E.joint_actuators

#: m/s: |vn| at the first touch may exceed |delta| = 0.01 m/s by 1 mm/s (the servo's lag; the
#: iiwa's bound).
PRE_CONTACT_SPEED = 0.011
#: m: Objectives 2 and 3, as on the iiwa (the issue's target; Table I reports errors of a few mm).
POSITION_ERROR = 0.005


@pytest.fixture(scope="module")
def leave():
    return RunScenario(load_setup("ur5e_leave"))


@pytest.fixture(scope="module")
def leave_identity():
    return RunScenario(without_modulation(load_setup("ur5e_leave", overrides=["duration=3.0"])))


def test_station_builds_with_the_iiwa_stations_ports():
    station = MakeUR5eStation(load_setup("ur5e_leave", overrides=["duration=0.1"]))
    diagram = station.diagram
    names = {diagram.get_output_port(i).get_name() for i in range(diagram.num_output_ports())}
    assert set(LOGGED.values()) | {"plant.contact_results", "diff_ik.joint_positions"} <= names
    plant = station.plant
    assert plant.num_positions() == len(JOINTS) == 6  # everything else is welded


def test_starts_at_the_requested_tool_point_at_rest(leave):
    logs = leave.logs
    np.testing.assert_allclose(logs.p_WT[0], leave.scenario.initial_position, atol=1e-6)
    np.testing.assert_array_equal(logs.v_WT[0], np.zeros(3))


def test_law_touches_once_slowly_at_xc(leave):
    m = leave.metrics
    assert m.impacts == 1 and m.hops == 0
    assert -PRE_CONTACT_SPEED <= m.pre_contact_velocity <= 0.0
    assert m.pre_transition_velocity < -0.2  # it entered the region fast (as on the iiwa)
    assert m.contact_error <= POSITION_ERROR


def test_law_keeps_one_contact_through_the_departure(leave):
    m = leave.metrics
    assert m.stable  # one contact interval lasting until the switch to DEPARTED
    assert m.slide_contact_fraction == 1.0
    assert m.liftoff_point is not None  # and the tool does leave the table


def test_law_lifts_off_at_xl(leave):
    # The held force enters the feed-forward (controllers.AddJointServo's actuation): the light
    # wrist no longer gives way across the slide under it.
    assert leave.metrics.leave_error <= POSITION_ERROR


def test_identity_hits_and_bounces(leave, leave_identity):
    law, identity = leave.metrics, leave_identity.metrics
    # M = I arrives at the nominal DS's speed and leaves the table again after the hit.
    assert identity.pre_contact_velocity < -0.1
    assert identity.impacts >= 2 and identity.hops >= 1
    assert identity.peak_normal_force > 100 * law.peak_normal_force
