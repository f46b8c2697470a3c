"""The controller side's rules for a real arm at the other end (``hardware.safety``), as plain
numbers: the start check, the approach move, and the bounds on what is sent."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The real driver's external-torque stop, per joint, as a multiple of ``--ext_trq_limit``
#: (``kuka_driver.cc``'s ``kJointTorqueSafetyMarginScale``).
EXT_TORQUE_SCALE = np.array([1.0, 1.0, 1.0, 0.5, 0.2, 0.2, 0.1])


class StartRefusedError(Exception):
    """The measured start is not the scenario's (and no approach was asked for, or it failed)."""


@dataclass(frozen=True)
class Limited:
    """A command after the bounds, and which bound acted."""

    q: np.ndarray
    tau: np.ndarray
    step_limited: bool
    torque_limited: bool


class CommandLimits:
    """The bounds on each command sent: the joint step from the last command sent within
    ``joint_velocity_fraction`` of the joint velocity limits ``v_limit`` (rad/s) times the
    ``period`` (times the periods since the last command sent); each torque within ``torque_fraction`` of the driver's external-torque stop
    ``ext_torque_limit * EXT_TORQUE_SCALE`` (N m)."""

    def __init__(
        self, *, v_limit, period, joint_velocity_fraction, ext_torque_limit, torque_fraction
    ):
        self.max_step = float(joint_velocity_fraction) * np.abs(np.asarray(v_limit, float)) * period
        scale = EXT_TORQUE_SCALE[: len(self.max_step)]
        self.max_torque = float(torque_fraction) * float(ext_torque_limit) * scale

    def apply(self, q_cmd, tau, q_last, periods: int = 1) -> Limited:
        """The command bounded from ``q_last``, the last one sent ``periods`` periods before (a
        status missed between them leaves the joints that much more room)."""
        q_cmd, tau, q_last = (
            np.asarray(q_cmd, float),
            np.asarray(tau, float),
            np.asarray(q_last, float),
        )
        step = max(1, int(periods)) * self.max_step
        # minimum/maximum: np.clip's checks cost more than the bound itself, every tick.
        q = np.minimum(np.maximum(q_cmd, q_last - step), q_last + step)
        t = np.minimum(np.maximum(tau, -self.max_torque), self.max_torque)
        return Limited(q, t, not np.array_equal(q, q_cmd), not np.array_equal(t, tau))


def start_offset(p_measured, z_measured, p_start, z_start) -> tuple[float, float]:
    """``(distance m, angle deg)`` of the measured tool tip and tool axis from the start's."""
    distance = float(np.linalg.norm(np.asarray(p_measured) - np.asarray(p_start)))
    cos = float(np.clip(np.dot(z_measured, z_start), -1.0, 1.0))
    return distance, float(np.degrees(np.arccos(cos)))


def approach_step(q_from, q_to, speed: float, period: float) -> np.ndarray:
    """The next position of a joint-space approach from ``q_from`` to ``q_to`` at no more than
    ``speed`` (rad/s) on any joint."""
    q_from, q_to = np.asarray(q_from, float), np.asarray(q_to, float)
    step = float(speed) * float(period)
    return q_from + np.clip(q_to - q_from, -step, step)
