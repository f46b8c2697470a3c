"""A run's logs (``logs.npz``, ``metrics.signals.RunLogs``): read from the station's loggers after
the simulation, with the signals derived from the logged plant states (the tool point, its
contact force at every plant step, its height and normal velocity against the surfaces)."""

from __future__ import annotations

import numpy as np

from drake_contact.metrics import signals


def logged(logger, context, until=None) -> tuple[np.ndarray, np.ndarray]:
    """``(t, rows)`` of a ``VectorLogSink``'s log in ``context``: its samples up to ``until`` (s;
    all of them when None), one row each."""
    log = logger.FindLog(context)
    t, data = log.sample_times(), log.data().T
    if until is not None:
        keep = t <= until + 1e-9
        t, data = t[keep], data[keep]
    return t.copy(), data.copy()


def collect_logs(station, context, setup, until=None) -> signals.RunLogs:
    """Every logged signal of ``station`` (a ``stations.Station``) as an array with one row per
    controller tick, the signals derived from them, and the plant-step signals (the
    ``metrics.signals.RunLogs``), after a run of ``setup`` simulated in ``context``; only the
    samples up to ``until`` (s) when given (the task's end, ``run.ending``)."""
    logs = {"t": None}
    for name, logger in station.loggers.items():
        t, logs[name] = logged(logger, context, until)
        if logs["t"] is None:
            logs["t"] = t
    # Row k is tick k: the DS's latched signals sampled at t_(k+1) are what tick k computed (from
    # the state it measured, x(t_k + time_step) with sampled output ports); the last tick's command
    # is not logged, so the last row goes.
    latched = signals.latched()
    for name in logs:
        logs[name] = logs[name][1:] if name in latched else logs[name][:-1]
    logs.update(_derived_logs(station, logs["state"], signals.derived()))
    logs["phase"] = logs["phase"][:, 0]
    logs["gamma"] = logs["gamma"][:, 0]
    if "omega" in logs:
        logs["omega"] = logs["omega"][:, 0]
    add_surface_kinematics(logs, setup.surface)
    logs.update(plant_step_logs(station, context, setup, until))
    return signals.RunLogs(**logs)


def _derived_logs(station, states, derived: dict) -> dict:
    """``derived``'s ``"<name>": "tool.<port>"`` signals, evaluated on each logged plant state by the
    station's tool kinematics."""
    x_WF = _frame_kinematics(station, states)
    d = x_WF.shape[1] // 2
    columns = {"tool.p_WT": slice(0, d), "tool.v_WT": slice(d, 2 * d)}
    return {name: x_WF[:, columns[port]].copy() for name, port in derived.items()}


def _frame_kinematics(station, states) -> np.ndarray:
    """``x_WF = [p_WF, v_WF]`` of the station's tool point on each plant state: the computation of
    its ``tool_kinematics`` (a ``FrameKinematics``) called directly (the numbers its ports give,
    without fixing the input and evaluating the ports for every state)."""
    kinematics = station.tool_kinematics
    return np.array([kinematics.kinematics(x) for x in states])


def plant_step_logs(station, context, setup, until=None) -> dict:
    """The tool's contact at every plant step, from the plant-step loggers (``LogPlantSteps``).

    ``t_plant``; ``F_T_W_plant`` (N, world): the net contact force on the tool, the force part of
    the wrench W at the tool body's origin solving ``tau_c = J^T W`` in least squares (``tau_c``
    the logged generalized contact forces, J the tool body's spatial-velocity Jacobian: exact when
    only the tool touches; on the planar station its two prismatic joints give the force itself,
    on the iiwa 7 joints determine the 6 components); ``p_WT_plant``, ``v_WT_plant``: the tool
    point as ``tool_state`` measures it; and, against the TRUE surface (the scenario's moved by
    ``surface_offset``, following the surface body when it moves), ``xn_plant`` (m,
    a fender's: the distance to its smooth surface),
    ``vn_plant`` (m/s), ``f_normal_plant`` (N) and ``p_task_plant`` (see
    ``add_surface_kinematics``). Python runs here after the simulation, never during it.
    """
    from pydrake.multibody.tree import JacobianWrtVariable

    plant = station.plant
    t, x = logged(station.plant_logger, context, until)
    nv = plant.num_velocities()
    tau = np.zeros((len(t), nv))
    for instance, logger in station.contact_loggers:
        rows = plant.GetVelocitiesFromArray(instance, np.arange(nv, dtype=float)).astype(int)
        tau[:, rows] = logged(logger, context, until)[1]
    tool_body = station.tool_body
    # With sampled output ports the forces logged at t_k are those of the step from t_(k-1), whose
    # Jacobian is the one at q(t_(k-1)) (at q(t_k) the reconstruction differs from the contact
    # results on a moving arm; at q(t_(k-1)) it matches them to round-off).
    lag = 1 if setup.scenario.plant.use_sampled_output_ports else 0
    plant_context = plant.CreateDefaultContext()
    x_WF = _frame_kinematics(station, x)
    d = x_WF.shape[1] // 2
    p, v = x_WF[:, :d], x_WF[:, d:]
    if station.surface_state is not None:  # a driven surface
        pose_twist = [station.surface_state.flat_pose_and_velocity(x_k) for x_k in x]
        pose = np.array([pose_k for pose_k, _ in pose_twist])
        twist = np.array([twist_k for _, twist_k in pose_twist])
    else:
        # A welded surface: its pose is the constant the station logs (X_WB of a body welded to
        # the world does not depend on q), its velocity zero.
        pose = np.tile(station.surface_pose, (len(t), 1))
        twist = np.zeros((len(t), 6))
    F = np.zeros((len(t), 3))
    # Only the steps with a contact force need the Jacobian: W = 0 exactly where tau_c = 0.
    steps = np.flatnonzero(tau.any(axis=1))
    J = np.empty((len(steps), 6, nv))
    for i, k in enumerate(steps):
        plant.SetPositionsAndVelocities(plant_context, x[max(k - lag, 0)])
        J[i] = plant.CalcJacobianSpatialVelocity(
            plant_context, JacobianWrtVariable.kV, tool_body.body_frame(), np.zeros(3),
            plant.world_frame(), plant.world_frame(),
        )  # fmt: skip
    if len(steps):
        F[steps] = _least_squares_wrenches(J, tau[steps])[:, 3:]
    plant_logs = {
        "p_WT": p, "v_WT": v, "F_T_W": F, "surface_pose": pose, "surface_velocity": twist,
    }  # fmt: skip
    add_surface_kinematics(plant_logs, setup.true_surface)
    out = {"t_plant": t}
    for name in signals.plant_step():
        out[f"{name}_plant"] = plant_logs[name]
    return out


def _least_squares_wrenches(J: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """``W_k`` solving ``tau_k = J_k^T W_k`` in least squares for every k at once (what
    ``np.linalg.lstsq`` solves one step at a time in a Python loop): a stacked QR of
    ``J_k^T`` where it has full column rank (as many joints as wrench components, or more, away
    from a singular posture), ``lstsq`` for the other steps (its minimum-norm solution)."""
    A = J.transpose(0, 2, 1)  # (n, nv, 6)
    W = np.empty((len(A), 6))
    full = np.zeros(len(A), dtype=bool)
    if A.shape[1] >= 6:
        Q, R = np.linalg.qr(A)
        d = np.abs(np.diagonal(R, axis1=1, axis2=2))
        full = d.min(axis=1) > 1e-9 * d.max(axis=1)
        Qt_tau = np.einsum("nji,nj->ni", Q[full], tau[full])
        W[full] = np.linalg.solve(R[full], Qt_tau[..., None])[..., 0]
    for k in np.flatnonzero(~full):
        W[k] = np.linalg.lstsq(A[k], tau[k], rcond=None)[0]
    return W


def add_surface_kinematics(logs: dict, surface) -> None:
    """``xn``, ``vn``, ``n_W``, ``f_normal`` and ``p_task``: the tool's distance to the (believed)
    surface, its normal velocity relative to the surface, the local normal, the contact force along
    it, and the tool's position in the task's frame, at every tick.

    A moving surface (logged ``surface_pose`` not constant) is followed tick by tick: the law's
    surface moves with ``X_WS(t) X_WS(0)^-1`` and the tool's position is mapped back by its inverse,
    so contact and leave points are measured in the moving surface's frame.
    """
    p, v = logs["p_WT"], logs["v_WT"]
    d = p.shape[1]
    pose = logs.get("surface_pose")
    moving = pose is not None and np.ptp(pose, axis=0).max() > 1e-12
    if not moving:
        xn, Q = surface.local_frame(p)
        n = Q[:, :, 0]
        v_rel = v
        p_task = p
    else:
        # All ticks at once: the surface moved by x -> R x + shift, seen from the tool mapped back
        # by the inverse motion (a rigid motion keeps distances; the normal turns with R).
        t0, R0 = pose[0, :3], pose[0, 3:].reshape(3, 3)
        tk, Rk = pose[:, :3], pose[:, 3:].reshape(-1, 3, 3)
        R = Rk @ R0.T  # the motion since t = 0: x -> R x + (tk - R t0)
        shift = tk - R @ t0
        Rd = R[:, :d, :d]
        p_task = np.einsum("nji,nj->ni", Rd, p - shift[:, :d])
        xn, Q = surface.local_frame(p_task)
        n = np.einsum("nij,nj->ni", Rd, Q[:, :, 0])
        w, vs = logs["surface_velocity"][:, :3], logs["surface_velocity"][:, 3:]
        r = np.zeros((len(p), 3))
        r[:, :d] = p - tk[:, :d]
        v_rel = v - (vs + np.cross(w, r))[:, :d]
    logs["xn"] = xn
    logs["n_W"] = np.ascontiguousarray(n)
    logs["vn"] = np.einsum("ni,ni->n", v_rel, n)
    logs["p_task"] = p_task
    n3 = np.zeros((n.shape[0], 3))
    n3[:, :d] = n
    logs["f_normal"] = np.einsum("ni,ni->n", logs["F_T_W"], n3)
