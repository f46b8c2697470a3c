"""Section IV-2 on the iiwa: a moving, tilting surface and a pushed arm; the contact stays stable."""

import numpy as np
import pytest

from drake_contact.run import RunScenario, without_modulation
from drake_contact.scenario import load_setup

#: Every test here is slow (full runs, builds, browsers): the fast subset is ``-m "not slow"``.
pytestmark = pytest.mark.slow

#: m: Objectives 2 and 3 in the moving surface's frame, as for the static `leave` (near x^l the
#: surface also slides under the tool within each tick).
POSITION_ERROR = 0.005
#: m/s: the relative normal velocity at impact within |delta| = 0.01 plus the 1 mm/s of servo lag
#: allowed on the static table.
PRE_CONTACT_SPEED = 0.011


@pytest.fixture(scope="module")
def moving():
    return RunScenario(load_setup("moving"))


def test_moving_surface_is_touched_once_and_left_near_xl_in_its_frame(moving):
    m = moving.metrics
    assert m.impacts == 1 and m.stable
    assert -PRE_CONTACT_SPEED <= m.pre_contact_velocity <= 0.0
    assert m.contact_error <= POSITION_ERROR and m.leave_error <= POSITION_ERROR
    # The surface really moved: by the touch it had risen and tilted.
    pose = moving.logs.surface_pose
    assert np.ptp(pose[:, 2]) > 0.02
    R0, R1 = pose[0, 3:].reshape(3, 3), pose[-1, 3:].reshape(3, 3)
    assert np.degrees(np.arccos((np.trace(R0.T @ R1) - 1) / 2)) > 5.0


def test_moving_surface_bounces_without_the_law():
    # The unmodulated impact rebounds and the DS brings the tool back down within the 6.5 s run.
    m = RunScenario(without_modulation(load_setup("moving", overrides=["duration=6.5"]))).metrics
    assert m.impacts >= 2 and not m.stable


def test_a_late_tracker_still_meets_the_objectives():
    m = RunScenario(load_setup("moving", overrides=["sensing.delay=0.02"])).metrics
    # 20 ms late: the surface moves little in that time, well within the position objective.
    assert m.impacts == 1 and m.stable
    assert m.contact_error <= POSITION_ERROR and m.leave_error <= POSITION_ERROR


def test_a_noisy_tracker_still_touches_at_xc():
    # A tracked surface's height is noisy, so CONTACT latches on the sensed force (the position
    # latch of "either" fires on the noise up to 3 sigma / |vn| before the touch, and the slide
    # toward 2 x^l - x^c then starts in the air, beyond the position objective).
    m = RunScenario(
        load_setup(
            "moving",
            overrides=[
                "sensing.position_noise=0.0005",
                "modulation.contact_detection=force",
                # The row designed for this run's own tip and sensor: leave's range (a 1e9 Pa
                # tip read 10 ms late) would need a far slower approach for a force latch.
                "force_design.contacts=null",
                "force_design.force_noise=null",
                "force_design.force_delay=null",
            ],
        )
    ).metrics
    # Objective 1 holds for the touch: it is slow.
    assert m.impacts >= 1
    assert -PRE_CONTACT_SPEED <= m.pre_contact_velocity <= 0.0
    # And Objective 2: the force latch fires shortly after the touch, which is slow.
    assert m.contact_error <= POSITION_ERROR


def test_pushed_arm_recovers_and_touches_once():
    push = load_setup("push")
    result = RunScenario(push)
    m = result.metrics
    assert m.impacts == 1 and m.hops == 0
    assert -PRE_CONTACT_SPEED <= m.pre_contact_velocity <= 0.0
    assert m.contact_error <= POSITION_ERROR
    # The push was felt: right after it the tool is off the unpushed path by > 1 cm/s.
    calm = RunScenario(load_setup("leave", overrides=["duration=0.35"]))
    k = len(calm.logs.t) - 1
    dv = np.linalg.norm(result.logs.v_WT[k] - calm.logs.v_WT[k])
    assert dv > 0.01
    # And it holds the contact to x^l and lifts off there.
    assert m.stable and m.leave_error <= POSITION_ERROR
