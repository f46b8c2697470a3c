"""The arm's normal limits against closed forms on planar arms, and Proposition 1's identities."""

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RevoluteJoint, SpatialInertia

from drake_contact.studies.arm_limits import ArmNormalLimits, box_normal_bound, directional_bound


def planar_arm(lengths, qdot_max, qddot_max):
    """Links of ``lengths`` in the world's xy plane, revolute joints about z; returns
    ``(plant, tip)``, the tip frame at the last link's end."""
    plant = MultibodyPlant(0.0)
    parent, offset = plant.world_frame(), 0.0
    for i, length in enumerate(lengths):
        body = plant.AddRigidBody(f"link{i}", SpatialInertia.SolidSphereWithMass(1.0, 0.01))
        frame = parent if offset == 0.0 else plant.AddFrame(_offset_frame(parent, offset))
        joint = plant.AddJoint(
            RevoluteJoint(f"joint{i}", frame, body.body_frame(), [0.0, 0.0, 1.0])
        )
        joint.set_velocity_limits([-qdot_max[i]], [qdot_max[i]])
        joint.set_acceleration_limits([-qddot_max[i]], [qddot_max[i]])
        parent, offset = body.body_frame(), length
    tip = plant.AddFrame(_offset_frame(parent, offset))
    plant.Finalize()
    return plant, tip


def _offset_frame(parent, x):
    from pydrake.multibody.tree import FixedOffsetFrame

    return FixedOffsetFrame(f"{parent.name()}_end", parent, RigidTransform([x, 0.0, 0.0]))


def planar_jacobian(lengths, q):
    """d(tip)/dq of a planar chain: column j is z x (tip - joint_j)."""
    angles = np.cumsum(q)
    joints = np.vstack([[0.0, 0.0], np.cumsum(np.outer(lengths, [1, 1]) * np.column_stack(
        [np.cos(angles), np.sin(angles)]), axis=0)])  # fmt: skip
    tip = joints[-1]
    return np.column_stack([[-(tip - p)[1], (tip - p)[0]] for p in joints[:-1]])


L = [0.4, 0.3]
QD = np.array([1.5, 2.0])
QDD = np.array([8.0, 12.0])


def test_box_bound_is_the_lp():
    rng = np.random.default_rng(3)
    for _ in range(5):
        a, bound = rng.normal(size=7), rng.uniform(0.5, 2.0, 7)
        assert directional_bound(a[None, :], [1.0], bound) == pytest.approx(
            box_normal_bound(a, bound), rel=1e-9
        )


def test_two_link_box_bound_closed_form():
    plant, tip = planar_arm(L, QD, QDD)
    q = np.array([0.3, 1.1])
    n = np.array([0.0, 1.0, 0.0])
    limits = ArmNormalLimits(plant, tip, [q], n, hold_orientation=False, include_bias=False)
    a = n[:2] @ planar_jacobian(L, q)
    assert limits.vn_max == pytest.approx(np.abs(a) @ QD, rel=1e-9)
    assert limits.an_max == pytest.approx(np.abs(a) @ QDD, rel=1e-9)
    # The point reported is the tip's forward kinematics.
    angles = np.cumsum(q)
    expected = [L[0] * np.cos(angles[0]) + L[1] * np.cos(angles[1]),
                L[0] * np.sin(angles[0]) + L[1] * np.sin(angles[1]), 0.0]  # fmt: skip
    np.testing.assert_allclose(limits.vn_point, expected, atol=1e-12)


def test_three_link_held_orientation_closed_form():
    """Orientation held and no tangential motion: J (omega_z, v_x, v_y) is square, so
    ``qdot = s J^-1 [0; n]`` and ``s_max = min_i qdot_max_i / |(J^-1 [0; n])_i|``."""
    lengths, qd, qdd = [0.4, 0.3, 0.2], np.array([1.5, 2.0, 2.5]), np.array([8.0, 12.0, 15.0])
    plant, tip = planar_arm(lengths, qd, qdd)
    q = np.array([0.2, 0.9, -0.6])
    n = np.array([0.6, 0.8, 0.0])
    J = np.vstack([np.ones(3), planar_jacobian(lengths, q)])
    u = np.linalg.solve(J, np.array([0.0, n[0], n[1]]))
    limits = ArmNormalLimits(plant, tip, [q], n, hold_orientation=True, include_bias=False)
    assert limits.vn_max == pytest.approx(np.min(qd / np.abs(u)), rel=1e-7)
    assert limits.an_max == pytest.approx(np.min(qdd / np.abs(u)), rel=1e-7)
    # Holding the orientation can only lower the bound.
    free = ArmNormalLimits(plant, tip, [q], n, hold_orientation=False, include_bias=False)
    assert limits.vn_max <= free.vn_max + 1e-12


def test_single_joint_bias_closed_form():
    """A pendulum of length l with n at angle a from the tangent: ``vn_max = l qdot_max cos a``;
    braking along +n at qdot_max, the centripetal ``-l qdot^2`` (radial) costs
    ``l qdot_max^2 sin a``."""
    length, qd, qdd, q, a = 0.5, 1.2, 6.0, 0.7, 0.4
    plant, tip = planar_arm([length], [qd], [qdd])
    t = np.array([-np.sin(q), np.cos(q), 0.0])
    r = np.array([np.cos(q), np.sin(q), 0.0])
    n = np.cos(a) * t + np.sin(a) * r
    with_bias = ArmNormalLimits(plant, tip, [[q]], n, hold_orientation=False)
    without = ArmNormalLimits(plant, tip, [[q]], n, hold_orientation=False, include_bias=False)
    assert with_bias.vn_max == pytest.approx(length * qd * np.cos(a), rel=1e-9)
    assert without.an_max == pytest.approx(length * qdd * np.cos(a), rel=1e-9)
    assert with_bias.an_max == pytest.approx(
        length * qdd * np.cos(a) - length * qd**2 * np.sin(a), rel=1e-9
    )


def test_worst_case_posture_and_proposition1():
    plant, tip = planar_arm(L, QD, QDD)
    n = np.array([0.0, 1.0, 0.0])
    postures = [[0.3, 1.1], [0.0, 0.2], [1.2, 0.5]]
    limits = ArmNormalLimits(plant, tip, postures, n, hold_orientation=False, include_bias=False)
    each = [np.abs(n[:2] @ planar_jacobian(L, np.array(q))) @ QD for q in postures]
    assert limits.vn_max == pytest.approx(min(each), rel=1e-9)
    assert limits.vn_posture == postures[int(np.argmin(each))]
    # Proposition 1: rho omega = vn_max and rho omega^2 = an_max / 3.
    assert limits.rho * limits.omega == pytest.approx(limits.vn_max, rel=1e-12)
    assert limits.rho * limits.omega**2 == pytest.approx(limits.an_max / 3.0, rel=1e-12)


def test_scaling_with_the_joint_limits():
    """Joint velocity limits times k: vn_max times k, rho times k^2, omega over k (no bias)."""
    q, n, k = [[0.3, 1.1]], np.array([0.0, 1.0, 0.0]), 2.0
    base = ArmNormalLimits(*planar_arm(L, QD, QDD), q, n, hold_orientation=False,
                           include_bias=False)  # fmt: skip
    fast = ArmNormalLimits(*planar_arm(L, k * QD, QDD), q, n, hold_orientation=False,
                           include_bias=False)  # fmt: skip
    assert fast.vn_max == pytest.approx(k * base.vn_max, rel=1e-9)
    assert fast.an_max == pytest.approx(base.an_max, rel=1e-9)
    assert fast.rho == pytest.approx(k**2 * base.rho, rel=1e-9)
    assert fast.omega == pytest.approx(base.omega / k, rel=1e-9)


def test_bad_input_is_named():
    plant, tip = planar_arm(L, QD, QDD)
    with pytest.raises(ValueError, match="normal"):
        ArmNormalLimits(plant, tip, [[0.3, 1.1]], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="postures"):
        ArmNormalLimits(plant, tip, [[0.3, 1.1, 0.0]], [0.0, 1.0, 0.0])
