"""A hardware run analysed like a simulated one, from what the controller side measured: its
rows at the status rate and the F/T channel's samples at theirs (``hardware.loop.LoopLog``)."""

from __future__ import annotations

import numpy as np

from drake_contact.metrics.analysis import (
    ImpactSpec,
    arm_metrics,
    impact_metrics,
    objective1_metrics,
)
from drake_contact.metrics.records import (
    HardwareRunRecord,
    LoopMetrics,
    RunMetrics,
    values,
)
from drake_contact.metrics.signals import RunLogs
from drake_contact.run.logs import add_surface_kinematics
from drake_contact.systems.frame_state import FrameKinematics
from drake_contact.systems.state_context import StateContext

#: The row fields of ``LoopLog.rows`` stacked into arrays of ``logs.npz``.
ROW_SIGNALS = (
    "t", "utime", "q", "v", "tau_external", "F_T_W_sensed", "phase", "gamma", "omega",
    "a_cmd", "x_cmd", "q_cmd", "q_sent", "tau_cmd", "tau_sent", "step_limited", "torque_limited",
    "received", "published",
)  # fmt: skip


def force_floor(scenario) -> float:
    """N: above it a measured normal force is contact (``hardware.contact_force_floor``, else the
    round-off floor of a noiseless sensor, or five standard deviations of the sensor's noise)."""
    floor = scenario.hardware.contact_force_floor
    if floor is not None:
        return float(floor)
    noise = scenario.sensing.force_noise
    return 1e-12 if noise == 0.0 else 5.0 * float(noise)


def hardware_logs(setup, log, side) -> dict:
    """The run's logs in ``logs.npz``'s names: the status rows (``t``, ``state``, the tool's
    ``p_WT``, ``v_WT`` from the measured joints, the DS's signals, the commands) and, in place of
    the plant's steps, the F/T samples (``t_plant`` their times on the status clock, the tool there
    held from the last status, ``F_T_W_plant`` the force in the world), both against the surface
    the law believes in."""
    rows = log.rows
    logs = {name: np.array([r[name] for r in rows]) for name in ROW_SIGNALS}
    logs["state"] = np.hstack([logs.pop("q"), logs.pop("v")])
    logs["F_T_W"] = logs["F_T_W_sensed"]
    controller = side.controller
    control, tip = controller.control_plant, controller.control_tool_frame
    kinematics = FrameKinematics(control, tip)
    x_WF = np.array([kinematics.kinematics(x) for x in logs["state"]])
    logs["p_WT"], logs["v_WT"] = x_WF[:, :3], x_WF[:, 3:]
    add_surface_kinematics(logs, setup.surface)
    logs.update(_force_samples(setup, log, logs, control, x_WF))
    return logs


def _force_samples(setup, log, logs, control, x_WF) -> dict:
    from drake_contact.hardware.wrist_force import SENSOR_FRAME

    utime0, utime1 = logs["utime"][0], logs["utime"][-1]
    samples = [(ts, F) for ts, F in log.forces if utime0 <= ts <= utime1]
    if setup.scenario.hardware.force != "channel" or not samples:
        # Without the channel, the measured force at each status is the one the law read.
        out = {
            "t_plant": logs["t"],
            "F_T_W": logs["F_T_W"],
            "p_WT": logs["p_WT"],
            "v_WT": logs["v_WT"],
        }
    else:
        t = np.array([(ts - utime0) * 1e-6 for ts, _ in samples])
        rows = np.clip(np.searchsorted(logs["t"], t + 1e-9, side="right") - 1, 0, None)
        frame = control.GetFrameByName(SENSOR_FRAME)
        context = StateContext(control)
        F = np.array([
            frame.CalcPoseInWorld(context.at(logs["state"][k])).rotation().matrix() @ F_S
            for k, (_, F_S) in zip(rows, samples, strict=True)
        ])  # fmt: skip
        out = {"t_plant": t, "F_T_W": F, "p_WT": x_WF[rows, :3], "v_WT": x_WF[rows, 3:]}
    add_surface_kinematics(out, setup.surface)
    plant_step = {"t_plant": out["t_plant"]}
    for name in ("F_T_W", "p_WT", "v_WT", "xn", "vn", "f_normal", "p_task"):
        plant_step[f"{name}_plant"] = out[name]
    return plant_step


def loop_metrics(log) -> LoopMetrics:
    """``LoopMetrics`` of a loop's log."""
    rows = log.rows
    latency = np.array([r["published"] - r["received"] for r in rows]) if rows else np.array([])
    return LoopMetrics(
        statuses=log.statuses, statuses_missed=log.missed, statuses_stale=log.stale,
        force_messages=len(log.forces),
        latency_median=float(np.median(latency)) if latency.size else None,
        latency_p95=float(np.percentile(latency, 95)) if latency.size else None,
        latency_max=float(latency.max()) if latency.size else None,
        step_limited=int(sum(r["step_limited"] for r in rows)),
        torque_limited=int(sum(r["torque_limited"] for r in rows)),
        approach_steps=log.approach_steps, end_reason=log.end_reason, message=log.message,
    )  # fmt: skip


def hardware_record(setup, log, side) -> tuple[HardwareRunRecord, dict]:
    """``(HardwareRunRecord, logs)`` of a hardware run: ``metrics.analysis``'s impact, arm and
    Objective 1 metrics of ``hardware_logs`` (contacts above ``force_floor``), and the loop's."""
    scenario = setup.scenario
    logs = hardware_logs(setup, log, side) if log.rows else {}
    floor = force_floor(scenario)
    metrics = RunMetrics(
        scenario=scenario.name, modulated=scenario.modulation.enabled, law=setup.case
    )
    if logs:
        spec = ImpactSpec(
            rho=scenario.modulation.rho, force_floor=floor,
            contact_point=_arr(scenario.contact_point), leave_point=_arr(scenario.leave_point),
            stop_point=_arr(scenario.stop_point),
            contact_force=scenario.modulation.contact_force,
        )  # fmt: skip
        control = side.controller.control_plant
        signals = RunLogs.of(logs)
        arm = arm_metrics(
            signals, scenario.modulation.delta, q_lower=control.GetPositionLowerLimits(),
            q_upper=control.GetPositionUpperLimits(), v_limit=control.GetVelocityUpperLimits(),
            force_floor=floor,
        )  # fmt: skip
        metrics = RunMetrics(
            scenario=scenario.name, modulated=scenario.modulation.enabled, law=setup.case,
            **values(impact_metrics(signals, spec)), **values(arm),
            **values(objective1_metrics(signals, setup.law.params, 0.0)),
            task_end_time=float(logs["t"][-1]), end_reason=log.end_reason,
            sim_time=float(logs["t"][-1]),
        )  # fmt: skip
    record = HardwareRunRecord(
        metrics=metrics, loop=loop_metrics(log), force_source=scenario.hardware.force,
        force_period=float(scenario.hardware.force_period) if scenario.hardware.force == "channel"
        else float(scenario.controller.period),
        force_floor=floor,
    )  # fmt: skip
    return record, logs


def _arr(x):
    return None if x is None else np.asarray(x, float)
