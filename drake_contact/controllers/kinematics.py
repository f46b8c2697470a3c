"""What the contact controller computes on its control plant (the arm and its tool alone): the
plant itself, its differential IK and a tool pose's IK, and the mass-matrix diagonal that sizes a
simulated arm's velocity servo."""

from __future__ import annotations

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.inverse_kinematics import (
    DifferentialInverseKinematicsIntegrator,
    DifferentialInverseKinematicsParameters,
    InverseKinematics,
)
from pydrake.multibody.plant import MultibodyPlant
from pydrake.solvers import Solve

#: 1/s: DiffIK's default null-space pull toward the nominal posture (a redundant arm only).
JOINT_CENTERING_GAIN = 2.0

#: m and rad: how far ``SolveToolIK`` may miss the requested tool pose (the solver's orientation
#: constraint is met to its own tolerance; the first DiffIK tick corrects what remains).
IK_POSITION_TOLERANCE = 1e-6
IK_ANGLE_TOLERANCE = 1e-3


def MakeControlPlant(add_models, *, gravity=None) -> MultibodyPlant:
    """The control plant: a continuous ``MultibodyPlant`` holding what ``add_models(plant)`` adds
    (the arm and its tool, welded to the world), finalized. ``gravity``: the world's (default
    Drake's -9.81 m/s^2 along z)."""
    plant = MultibodyPlant(0.0)
    add_models(plant)
    if gravity is not None:
        plant.mutable_gravity_field().set_gravity_vector(np.asarray(gravity, float))
    plant.Finalize()
    return plant


def mass_matrix_diagonal(control_plant, nominal_posture) -> np.ndarray:
    """``M_jj`` (kg m^2) of the control plant at ``nominal_posture``, reflected rotor inertia
    included: what sizes the velocity servo's damping."""
    context = control_plant.CreateDefaultContext()
    control_plant.SetPositions(context, np.asarray(nominal_posture, float))
    return np.diag(control_plant.CalcMassMatrix(context)).copy()


def MakeToolDiffIK(
    control_plant, tool_frame, *, period, nominal_posture, joint_centering_gain=JOINT_CENTERING_GAIN
) -> DifferentialInverseKinematicsIntegrator:
    """Differential IK of ``tool_frame`` on ``control_plant`` at ``period``: the plant's joint
    position and velocity limits, a null-space pull of ``joint_centering_gain`` (1/s) toward
    ``nominal_posture``."""
    n = control_plant.num_positions()
    params = DifferentialInverseKinematicsParameters(n, n)
    params.set_nominal_joint_position(np.asarray(nominal_posture, float))
    params.set_joint_centering_gain(float(joint_centering_gain) * np.eye(n))
    params.set_joint_position_limits(
        (control_plant.GetPositionLowerLimits(), control_plant.GetPositionUpperLimits())
    )
    params.set_joint_velocity_limits(
        (control_plant.GetVelocityLowerLimits(), control_plant.GetVelocityUpperLimits())
    )
    return DifferentialInverseKinematicsIntegrator(
        control_plant, tool_frame, period, params, log_only_when_result_state_changes=True
    )


def SolveToolIK(control_plant, tool_frame, p_WT, R_WE, q_seed) -> np.ndarray | None:
    """Joint positions of ``control_plant`` putting ``tool_frame`` at ``p_WT`` with orientation
    ``R_WE``.

    Deterministic: the IK is seeded with ``q_seed`` and prefers postures near it. Returns None when
    no such posture exists within the joint limits (checked on the solution itself, to
    ``IK_POSITION_TOLERANCE`` and ``IK_ANGLE_TOLERANCE``).
    """
    p_WT = np.asarray(p_WT, float)
    q_seed = np.asarray(q_seed, float)
    ik = InverseKinematics(control_plant)
    world = control_plant.world_frame()
    ik.AddPositionConstraint(tool_frame, np.zeros(3), world, p_WT, p_WT)
    ik.AddOrientationConstraint(tool_frame, RotationMatrix(), world, R_WE, 1e-6)
    q = ik.q()
    prog = ik.get_mutable_prog()
    prog.AddQuadraticErrorCost(np.eye(len(q_seed)), q_seed, q)
    prog.SetInitialGuess(q, q_seed)
    result = Solve(prog)
    if not result.is_success():
        return None
    q_sol = result.GetSolution(q)
    # Check the solution itself: a solver may report success within its own tolerances only.
    context = control_plant.CreateDefaultContext()
    control_plant.SetPositions(context, q_sol)
    X = tool_frame.CalcPoseInWorld(context)
    angle = RotationMatrix(X.rotation().inverse() @ R_WE).ToAngleAxis().angle()
    if np.linalg.norm(X.translation() - p_WT) > IK_POSITION_TOLERANCE or angle > IK_ANGLE_TOLERANCE:
        return None
    return q_sol
