"""A robot's own position servo seen at the tool along the surface normal (``PositionServo``),
for a force row designed on a position-servoed robot closed on its reference
(``hardware.closes_on: commanded``): Drake's ``IiwaDriver``, an inverse-dynamics PD.

Drake's driver commands ``tau = M(q) (kp (q_d - q) + kd (v_d - v)) + bias + tau_ff``, so a force
``F`` at the tool not fed forward moves the joints by ``qdd = kp e + kd de + M^-1 J^T F``. Along
the normal ``n`` at a posture, its static compliance is ``n^T J diag(kp)^-1 M^-1 J^T n`` (the
servo's stiffness K its inverse), its damping's likewise with kd (B), and its mobility
``n^T J M^-1 J^T n`` (the tool's mass m its inverse): ``m z'' = K (z_d - z) + B (v_d - v) + F``
in one degree of freedom along n."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from drake_contact.law.force_models import PositionServo

#: Drake's ``IiwaDriver`` joint gains when its ``desired_kp_gains`` is unset
#: (``manipulation/kuka_iiwa/sim_iiwa_driver.cc``'s ``MakeInverseDynamicsGains``), kd = 2 sqrt(kp).
IIWA_DRIVER_KP = (2000.0, 1500.0, 1500.0, 1500.0, 1500.0, 500.0, 500.0)


def driver_gains(driver) -> tuple[np.ndarray, np.ndarray]:
    """``(kp, kd)`` (1/s^2, 1/s) of a Drake ``IiwaDriver`` config: its ``desired_kp_gains`` or
    Drake's defaults, critically damped as Drake's driver makes them."""
    kp = driver.desired_kp_gains
    kp = np.asarray(IIWA_DRIVER_KP if kp is None else kp, float)
    return kp, 2.0 * np.sqrt(kp)


def servo_at_tool(control_plant, tool_frame, q, normal, kp, kd) -> PositionServo:
    """The ``PositionServo`` along ``normal`` (world) at ``tool_frame``'s origin, the arm at
    ``q``, under joint gains ``kp``, ``kd`` scaled by the mass matrix (an inverse-dynamics PD)."""
    context = control_plant.CreateDefaultContext()
    control_plant.SetPositions(context, np.asarray(q, float))
    M = control_plant.CalcMassMatrix(context)
    world = control_plant.world_frame()
    J = control_plant.CalcJacobianTranslationalVelocity(
        context, JacobianWrtVariable.kV, tool_frame, np.zeros(3), world, world
    )
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    u = np.linalg.solve(M, J.T @ n)  # M^-1 J^T n
    Jn = J.T @ n
    return PositionServo(
        stiffness=float(1.0 / (Jn @ (u / np.asarray(kp, float)))),
        damping=float(1.0 / (Jn @ (u / np.asarray(kd, float)))),
        mass=float(1.0 / (Jn @ u)),
    )
