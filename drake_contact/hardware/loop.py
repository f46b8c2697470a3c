"""The controller side's loop: one controller step per status received, never on its own clock,
with the safety rules (``hardware.safety``) around what it sends and a log of what it measured
and commanded.

``ControllerLoop`` subscribes to the status and F/T channels on a ``DrakeLcm``; whoever runs it
pumps that bus and calls ``poll(now)`` (``RunControllerLoop`` in real time, ``hardware.lockstep``
in one process with the robot side, ``now`` its simulated time). Its states: waiting for the
first status, the start guard (nothing sent), the approach (when asked), the task, done.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field

import numpy as np
from drake import lcmt_force_torque
from pydrake.systems.analysis import Simulator

from drake_contact.controllers import SetContactControllerState
from drake_contact.hardware.control import MakeControllerSide, StatusCodec
from drake_contact.hardware.drivers import COMMAND_CHANNEL, STATUS_CHANNEL
from drake_contact.hardware.safety import (
    CommandLimits,
    StartRefusedError,
    approach_step,
    start_offset,
)
from drake_contact.hardware.wrist_force import force_of_message
from drake_contact.stations.arm import start_normal
from drake_contact.systems.tool_pose_command import turned_to_normal

#: Why a loop ended (``metrics.json``'s ``end_reason`` for a hardware run).
END_REASONS = ("duration", "status_lost", "interrupted", "controller_error", "start_refused")

#: rad: an approach has arrived when every joint is this close to the start posture.
APPROACH_TOLERANCE = 1e-3


@dataclass
class LoopLog:
    """What the loop measured and commanded, one row per task step (``rows``) and one per F/T
    message received (``forces``), and its counters."""

    rows: list = field(default_factory=list)
    forces: list = field(default_factory=list)  # (receive time, F in the sensor frame)
    statuses: int = 0  # fresh statuses received
    missed: int = 0  # statuses the status times skip over
    stale: int = 0  # statuses whose time was not after the last one's
    approach_steps: int = 0
    end_reason: str | None = None
    message: str = ""


class ControllerLoop:
    """The controller side of ``setup`` on ``lcm``: subscribes to ``IIWA_STATUS`` and the F/T
    channel, steps the controller once per fresh status, sends ``IIWA_COMMAND``.

    ``fault`` (tests: fault injection): a callable ``fault(loop)`` called at each task step
    between the controller's commands and the bounds: it may raise (a dying controller, a
    Ctrl-C) or change the commands about to be bounded and sent (``loop.pending``, ``(q, tau)``).
    """

    def __init__(self, setup, lcm, *, side=None, fault=None):
        self.setup = setup
        scenario = setup.scenario
        self.h = float(scenario.controller.period)
        self._duration = float(scenario.duration)  # read once: each setup.scenario is a copy
        self.safety = scenario.hardware.safety
        self.side = side or MakeControllerSide(setup)
        self.status_codec, self.command_codec = self.side.MakeCodecs()
        self._reference_codec = StatusCodec()
        self.lcm = lcm
        self.fault = fault
        self.log = LoopLog()
        self.state = "waiting"
        self.pending = None  # (q, tau) about to be sent (a fault may change it)
        self._buffer, self._received, self._count, self._handled = None, None, 0, 0
        self._F_S = np.zeros(3)  # the last F/T message's force (zero before the first)
        self._last_utime = None
        self._last_fresh = None
        self._first = None
        self._k = 0
        self._q_sent = None
        self._k_sent = None  # the task step of the last command sent
        self._q_measured = None
        # hardware.closes_on "commanded": the state the controller is fed instead of the status's
        self._q_ref = self._v_ref = None
        self._closes_on_command = scenario.hardware.closes_on == "commanded"
        controller = self.side.controller
        control = controller.control_plant
        self._limits = CommandLimits(
            v_limit=control.GetVelocityUpperLimits(), period=self.h,
            joint_velocity_fraction=self.safety.joint_velocity_fraction,
            ext_torque_limit=self.safety.ext_torque_limit,
            torque_fraction=self.safety.torque_fraction,
        )  # fmt: skip
        self._start_pose(controller)
        self.simulator = Simulator(self.side.diagram)
        self.context = self.simulator.get_mutable_context()
        self._LookUpPortsAndContexts()
        lcm.Subscribe(STATUS_CHANNEL, self._on_status)
        lcm.Subscribe(scenario.hardware.force_channel, self._on_force)

    def _LookUpPortsAndContexts(self) -> None:
        """The ports a step fixes and reads, and their systems' contexts, looked up once (the
        simulator's context lives as long as the loop)."""
        side, ctx = self.side, self.context
        controller = side.controller
        tick = controller.tick
        self._status_port = side.status.get_input_port()
        self._status_context = side.status.GetMyMutableContextFromRoot(ctx)
        self._F_S_port = side.force.GetInputPort("F_S") if side.force_source == "channel" else None
        self._force_context = side.force.GetMyMutableContextFromRoot(ctx)
        self._diff_ik_context = controller.diff_ik.GetMyContextFromRoot(ctx)
        self._tick_context = tick.GetMyContextFromRoot(ctx)
        self._tick_ports = {
            name: tick.GetOutputPort(name)
            for name in ("phase", "gamma", "omega", "last_a_cmd", "last_x_cmd")
        }

    def _start_pose(self, controller) -> None:
        """The tool's start (``initial_position``, normal to the surface) and its posture."""
        from drake_contact.controllers import SolveToolIK

        scenario = self.setup.scenario
        R_start = turned_to_normal(controller.R_WE_nominal, start_normal(self.setup))
        self._p_start = np.asarray(scenario.initial_position, float)
        # matrix() copies: pydrake's col() is a view that does not keep its rotation alive.
        self._z_start = R_start.matrix()[:, 2]
        self._q_start = SolveToolIK(
            controller.control_plant, controller.control_tool_frame, self._p_start, R_start,
            controller.nominal_posture,
        )  # fmt: skip
        self._plant_context = controller.control_plant.CreateDefaultContext()

    # The LCM handlers only store (a handler must not throw).
    def _on_status(self, buffer: bytes) -> None:
        self._buffer, self._received = buffer, time.perf_counter()
        self._count += 1

    def _on_force(self, buffer: bytes) -> None:
        # Logged by its own time stamp (us), which the analysis puts on the status's clock.
        message = lcmt_force_torque.decode(buffer)
        self._F_S = force_of_message(message)
        self.log.forces.append((int(message.timestamp), self._F_S))

    @property
    def done(self) -> bool:
        return self.state == "done"

    def poll(self, now: float) -> None:
        """Steps on a fresh status (at most one per call: the one the bus gave last), or ends the
        task when statuses stopped for more than ``safety.status_timeout_periods``."""
        self._now = now
        if self.done:
            return
        if self._count > self._handled:
            self._handled = self._count
            self._on_fresh(now)
            return
        if self._last_fresh is not None:
            limit = self.safety.status_timeout_periods * self.h
            if now - self._last_fresh > limit:
                self.stop("status_lost", f"no fresh status for {now - self._last_fresh:.3f} s "
                          f"(> {limit:g} s): holding the last measured position")  # fmt: skip

    def _on_fresh(self, now: float) -> None:
        value, message = self.status_codec.decode(self._buffer)
        utime = int(message.utime)
        if self._last_utime is not None and utime <= self._last_utime:
            self.log.stale += 1
            return
        if self._last_utime is not None:
            self.log.missed += max(0, round((utime - self._last_utime) * 1e-6 / self.h) - 1)
        self._last_utime, self._last_fresh = utime, now
        self.log.statuses += 1
        self._value, self._message, self._utime = value, message, utime
        self._q_measured = np.array(message.joint_position_measured, float)
        if self._q_ref is not None:
            self._value = self._commanded_status()
        if self.state == "waiting":
            self.state, self._first = "guard", now
        if self.state == "guard":
            if now - self._first < self.safety.start_guard:
                return
            self._check_start()  # the task's first step, or the approach's
            return
        if self.state == "approach":
            self._approach()
        elif self.state == "task":
            self._step()

    def _check_start(self) -> None:
        """The first status after the guard: the task starts where the scenario starts, or the
        arm is approached there (``safety.approach``), or the start is refused."""
        axis, (distance, angle) = self._tool_axis_and_offset(self._q_measured)
        safety = self.safety
        if distance <= safety.start_tolerance and angle <= safety.start_angle_tolerance_deg:
            self._start_task()
            return
        what = (
            f"the measured tool tip is {distance * 1e3:.1f} mm and its axis {angle:.2f} deg from "
            f"the scenario's start (allowed {safety.start_tolerance * 1e3:g} mm, "
            f"{safety.start_angle_tolerance_deg:g} deg; axis {np.round(axis, 4).tolist()}, the "
            f"start's {np.round(self._z_start, 4).tolist()}, joints "
            f"{np.round(self._q_measured, 4).tolist()} rad)"
        )
        if not safety.approach or self._q_start is None:
            self.stop("start_refused", f"start refused: {what}; move the arm there, or set "
                      "hardware.safety.approach=true")  # fmt: skip
            raise StartRefusedError(self.log.message)
        self.state = "approach"
        self._q_sent = self._q_measured.copy()
        self._approach()

    def _tool_axis_and_offset(self, q):
        """The tool's axis at ``q`` and ``(distance m, angle deg)`` from the start's."""
        controller = self.side.controller
        controller.control_plant.SetPositions(self._plant_context, q)
        X = controller.control_tool_frame.CalcPoseInWorld(self._plant_context)
        axis = X.rotation().matrix()[:, 2]
        return axis, start_offset(X.translation(), axis, self._p_start, self._z_start)

    def _tool_offset(self, q) -> tuple[float, float]:
        return self._tool_axis_and_offset(q)[1]

    def _approach(self) -> None:
        """A joint-space step toward the start posture at ``safety.approach_speed``; the task
        starts once the arm is there and the start check passes."""
        if np.max(np.abs(self._q_measured - self._q_start)) <= APPROACH_TOLERANCE:
            distance, angle = self._tool_offset(self._q_measured)
            if (
                distance <= self.safety.start_tolerance
                and angle <= self.safety.start_angle_tolerance_deg
            ):
                self._start_task()
                return
        q = approach_step(self._q_sent, self._q_start, self.safety.approach_speed, self.h)
        # An approach faster than the joints' limits is still sent within them, as a task step is.
        q = self._limits.apply(q, np.zeros_like(q), self._q_sent).q
        self._send(q, np.zeros_like(q))
        self._q_sent = q
        self.log.approach_steps += 1

    def _start_task(self) -> None:
        controller = self.side.controller
        self._fix_inputs()
        SetContactControllerState(controller, self.context, q0=self._q_measured)
        self.simulator.Initialize()
        self.state = "task"
        self._utime0 = self._utime
        if self._q_sent is None:
            self._q_sent = self._q_measured.copy()
        self._step()

    def _commanded_status(self):
        """The status received with its measured joint positions and velocities replaced by the
        last command sent and its rate (``hardware.closes_on: commanded``): a position servo
        tracks its commands, so the DS integrates its own reference and the robot follows it.
        The log keeps the measured ones (the received message, copied before the change)."""
        reference = copy.copy(self._message)
        reference.joint_position_measured = self._q_ref.tolist()
        reference.joint_velocity_estimated = self._v_ref.tolist()
        return self._reference_codec.value_of(reference.encode())

    def _fix_inputs(self) -> None:
        self._status_port.FixValue(self._status_context, self._value)
        if self._F_S_port is not None:
            self._F_S_port.FixValue(self._force_context, self._F_S)

    def _step(self) -> None:
        """One controller period from this status: the controller's commands, bounded, sent."""
        self._fix_inputs()
        # The controller's clock is the statuses': its updates at k h read this status, k the
        # periods since the task's first status (a status missed is periods the next one skips,
        # its ticks evaluated on this one).
        self._k = max(self._k, round((self._utime - self._utime0) * 1e-6 / self.h))
        self.simulator.AdvanceTo((self._k + 1) * self.h)
        controller = self.side.controller
        q_cmd = controller.position_command.Eval(self._diff_ik_context).copy()
        tau = controller.torque_command.Eval(self._tick_context).copy()
        self.pending = (q_cmd, tau)
        if self.fault is not None:
            self.fault(self)
        q_cmd, tau = self.pending
        periods = 1 if self._k_sent is None else self._k - self._k_sent
        limited = self._limits.apply(q_cmd, tau, self._q_sent, periods)
        published = self._send(limited.q, limited.tau)
        if self._closes_on_command:
            # From the first command on, the next step is fed this one (bounds applied) and its
            # rate over the periods since the last one sent.
            q_before = self._q_measured if self._q_ref is None else self._q_ref
            self._v_ref = (limited.q - q_before) / (periods * self.h)
            self._q_ref = limited.q.copy()
        self._q_sent, self._k_sent = limited.q, self._k
        self._record(q_cmd, tau, limited, published)
        self._k += 1
        if self._k * self.h >= self._duration - 1e-9:
            self.stop("duration", "the task's duration has passed: holding")

    def _send(self, q, tau) -> float:
        """Publishes a command answering the current status; returns the wall time it left."""
        buffer = self.command_codec.encode(q, tau, self._utime * 1e-6)
        self.lcm.Publish(COMMAND_CHANNEL, buffer)
        return time.perf_counter()

    def _record(self, q_cmd, tau, limited, published) -> None:
        tick_context, ports = self._tick_context, self._tick_ports
        m = self._message
        F = self.side.force.get_output_port().Eval(self._force_context)
        self.log.rows.append(dict(
            t=self._k * self.h, utime=self._utime, now=self._now,
            received=self._received, published=published,
            q=np.array(m.joint_position_measured), v=np.array(m.joint_velocity_estimated),
            tau_external=np.array(m.joint_torque_external), F_T_W_sensed=np.array(F),
            phase=float(ports["phase"].Eval(tick_context)[0]),
            gamma=float(ports["gamma"].Eval(tick_context)[0]),
            omega=float(ports["omega"].Eval(tick_context)[0]),
            a_cmd=ports["last_a_cmd"].Eval(tick_context).copy(),
            x_cmd=ports["last_x_cmd"].Eval(tick_context).copy(),
            q_cmd=q_cmd, q_sent=limited.q, tau_cmd=tau, tau_sent=limited.tau,
            step_limited=limited.step_limited, torque_limited=limited.torque_limited,
        ))  # fmt: skip

    def stop(self, reason: str, message: str = "") -> None:
        """Ends the task: once a status came, holds the last measured position (zero torque);
        records why."""
        if self.done:
            return
        # Before the task (waiting, the guard, a refused start) nothing is sent: the driver holds.
        if self.state in ("approach", "task"):
            self._send(self._q_measured, np.zeros_like(self._q_measured))
        self.state = "done"
        self.log.end_reason = reason
        self.log.message = message


def GuardedPoll(loop: ControllerLoop, now: float) -> None:
    """``loop.poll(now)``, ending the task safely on a failure: Ctrl-C holds and ends it
    (``interrupted``); an error in the controller holds, then propagates (``controller_error``);
    a refused start propagates (nothing was sent)."""
    try:
        loop.poll(now)
    except KeyboardInterrupt:
        loop.stop("interrupted", "interrupted: holding the last measured position")
    except StartRefusedError:
        raise
    except Exception:
        loop.stop("controller_error", "the controller failed: holding the last measured position")
        raise


def RunControllerLoop(
    loop: ControllerLoop, *, timeout: float | None = None, clock=time.monotonic, spin: bool = False
):
    """Runs ``loop`` in real time: pumps its bus (blocking up to one period per call, or with
    ``spin`` without ever sleeping) and polls it (``GuardedPoll``) until it is done, or
    ``timeout`` s pass without a first status (``status_lost``); Ctrl-C while waiting ends it too.

    ``spin`` is for a loop on a CPU of its own (``hardware.controller_cpu``): a CPU that sleeps
    between statuses wakes to each one with cold caches, and its step takes longer."""
    start = clock()
    wait_ms = 0 if spin else max(1, int(round(loop.h * 1e3)))
    while not loop.done:
        try:
            loop.lcm.HandleSubscriptions(wait_ms)
        except KeyboardInterrupt:
            loop.stop("interrupted", "interrupted: holding the last measured position")
            break
        now = clock()
        GuardedPoll(loop, now)
        if timeout is not None and loop.log.statuses == 0 and now - start > timeout:
            loop.stop("status_lost", f"no status within {timeout:g} s")
    return loop.log
