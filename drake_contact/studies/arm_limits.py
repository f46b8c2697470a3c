"""The arm's own limits along the surface normal, and rho and omega from them (Proposition 1).

At a posture q the tool's normal speed is ``n^T J_v(q) qdot``. Two bounds over the joint-velocity
box ``|qdot_i| <= qdot_max_i``:

- ``box``: the largest normal speed with the other task directions free,
  ``sum_i |(n^T J_v)_i| qdot_max_i`` (the LP's closed form);
- ``held``: the largest normal speed with the tool's orientation held and no tangential motion
  (``J(q) qdot = s [0; n]``, ``J`` the 6 x N spatial Jacobian): what the law asks of the arm. An LP.

The acceleration bounds are the same LPs over ``|qddot_i| <= qddot_max_i``, less the bias
``Jdot qdot`` at the joint velocity that moves the tool toward the surface at ``vn_max`` (braking
from the largest speed is the worst case; ``include_bias=False`` neglects it). The worst case over
a set of workspace postures gives ``vn_max`` and ``an_max``, then
``rho = 3 vn_max^2 / an_max`` and ``omega = an_max / (3 vn_max)`` (``law.proposition1``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.solvers import MathematicalProgram, Solve

from drake_contact import checks as _v
from drake_contact.law import proposition1


def box_normal_bound(a, bound) -> float:
    """``max a^T x`` over ``|x_i| <= bound_i``: ``sum_i |a_i| bound_i`` (a box LP's closed form)."""
    return float(np.abs(np.asarray(a, float)) @ np.asarray(bound, float))


def directional_bound(A, e, bound, bias=None, *, return_x=False):
    """``max s`` such that ``A x + bias = s e`` for some ``|x_i| <= bound_i`` (an LP).

    ``A`` is m x N, ``e`` and ``bias`` have m entries. With m = 1 and ``bias = 0`` this is
    ``box_normal_bound``. Returns ``-inf`` when no ``x`` in the box cancels the bias off ``e``;
    with ``return_x``, ``(s, x)`` (``x`` a maximizer, None when infeasible).
    """
    A = np.atleast_2d(np.asarray(A, float))
    e = np.asarray(e, float).reshape(-1)
    bound = np.asarray(bound, float).reshape(-1)
    b = np.zeros(A.shape[0]) if bias is None else np.asarray(bias, float).reshape(-1)
    prog = MathematicalProgram()
    x = prog.NewContinuousVariables(A.shape[1], "x")
    s = prog.NewContinuousVariables(1, "s")
    prog.AddLinearEqualityConstraint(np.hstack([A, -e[:, None]]), -b, np.concatenate([x, s]))
    prog.AddBoundingBoxConstraint(-bound, bound, x)
    prog.AddLinearCost([-1.0], 0.0, s)
    result = Solve(prog)
    if not result.is_success():
        return (-np.inf, None) if return_x else -np.inf
    value = float(result.GetSolution(s)[0])
    return (value, result.GetSolution(x)) if return_x else value


@dataclass
class NormalLimits:
    """The worst case over the workspace postures of the arm's normal speed and acceleration."""

    hold_orientation: bool
    include_bias: bool
    vn_max: float  # m/s
    an_max: float  # m/s^2
    rho: float  # m, Proposition 1
    omega: float  # 1/s, Proposition 1
    #: the tool-tip points (m, world) and postures (rad) where vn_max and an_max are met
    vn_point: list[float]
    an_point: list[float]
    vn_posture: list[float]
    an_posture: list[float]
    samples: int

    def to_dict(self) -> dict:
        return asdict(self)


def _jacobians(plant, context, frame):
    J = plant.CalcJacobianSpatialVelocity(
        context,
        JacobianWrtVariable.kV,
        frame,
        np.zeros(3),
        plant.world_frame(),
        plant.world_frame(),
    )
    return J[:3], J[3:]


def _bias(plant, context, frame) -> np.ndarray:
    """``Jdot v`` of ``frame``'s origin (6: angular, translational; world) at the context's v."""
    return plant.CalcBiasSpatialAcceleration(
        context,
        JacobianWrtVariable.kV,
        frame,
        np.zeros(3),
        plant.world_frame(),
        plant.world_frame(),
    ).get_coeffs()


def ArmNormalLimits(
    plant, frame, postures, normal, *, hold_orientation=True, include_bias=True
) -> NormalLimits:
    """``vn_max``, ``an_max`` and Proposition 1's ``rho`` and ``omega`` for ``frame`` of ``plant``
    (finalized; its positions are the arm's joints) along ``normal``, the worst case over
    ``postures`` (K x N, rad), with the plant's joint velocity and acceleration limits.

    ``hold_orientation``: the tool keeps its orientation and moves along the normal only (else only
    the normal row counts: the ``box`` bound). ``include_bias``: the acceleration bound subtracts
    ``Jdot qdot`` at the joint velocity that moves the tool toward the surface at ``vn_max``.
    """
    n = _v.vector("normal", normal, 3)
    if np.linalg.norm(n) == 0.0:
        _v.fail("normal", normal, "a non-zero vector")
    n = n / np.linalg.norm(n)
    postures = np.atleast_2d(np.asarray(postures, float))
    if postures.shape[0] == 0 or postures.shape[1] != plant.num_positions():
        _v.fail("postures", postures.shape, f"K x {plant.num_positions()} joint positions, K >= 1")
    qdot_max = np.minimum(-plant.GetVelocityLowerLimits(), plant.GetVelocityUpperLimits())
    qddot_max = np.minimum(-plant.GetAccelerationLowerLimits(), plant.GetAccelerationUpperLimits())
    for name, limit in (("velocity", qdot_max), ("acceleration", qddot_max)):
        if not np.all(np.isfinite(limit)) or np.any(limit <= 0.0):
            _v.fail(f"joint {name} limits", limit, "finite and > 0 for every joint")
    e = np.concatenate([np.zeros(3), n]) if hold_orientation else np.ones(1)
    context = plant.CreateDefaultContext()

    def rows(q):
        plant.SetPositions(context, q)
        plant.SetVelocities(context, np.zeros(plant.num_velocities()))
        J_w, J_v = _jacobians(plant, context, frame)
        return np.vstack([J_w, J_v]) if hold_orientation else (n @ J_v)[None, :]

    fastest = [directional_bound(rows(q), e, qdot_max, return_x=True) for q in postures]
    speeds = np.array([s for s, _ in fastest])
    k_v = int(np.argmin(speeds))
    vn_max = float(speeds[k_v])
    accels = []
    for q, (speed, x) in zip(postures, fastest, strict=True):
        A = rows(q)
        bias = None
        if include_bias:
            # A joint velocity moving the tool toward the surface at vn_max: the fastest one
            # scaled down (held: exactly along -n; box: the normal component is -vn_max).
            plant.SetVelocities(context, -(vn_max / speed) * x)
            b = _bias(plant, context, frame)
            bias = b if hold_orientation else np.array([n @ b[3:]])
        # Braking: the acceleration along +n while moving toward -n.
        accels.append(directional_bound(A, e, qddot_max, bias))
    accels = np.array(accels)
    k_a = int(np.argmin(accels))
    an_max = float(accels[k_a])
    rho, omega = proposition1(vn_max, an_max)

    def point(q):
        plant.SetPositions(context, q)
        return frame.CalcPoseInWorld(context).translation().tolist()

    return NormalLimits(
        hold_orientation=hold_orientation,
        include_bias=include_bias,
        vn_max=vn_max,
        an_max=an_max,
        rho=float(rho),
        omega=float(omega),
        vn_point=point(postures[k_v]),
        an_point=point(postures[k_a]),
        vn_posture=postures[k_v].tolist(),
        an_posture=postures[k_a].tolist(),
        samples=int(postures.shape[0]),
    )
