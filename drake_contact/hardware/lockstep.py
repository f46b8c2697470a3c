"""Both sides in one process, in lockstep and deterministic (the tests'): the robot side advanced
one status period at a time, the controller side polled after each, over two ``memq://`` buses
joined by a ``Link`` that carries each side's messages to the other (and can drop them: a fault)."""

from __future__ import annotations

from dataclasses import dataclass

from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from drake_contact.hardware.drivers import COMMAND_CHANNEL, STATUS_CHANNEL
from drake_contact.hardware.loop import ControllerLoop, GuardedPoll
from drake_contact.hardware.robot import MakeRobotSide, SetRobotSideState


class Link:
    """Carries the robot's status and F/T channels to the controller's bus and the controller's
    commands to the robot's; ``drop_statuses_after`` (s of robot time, or None) stops carrying
    statuses from then on (statuses lost)."""

    def __init__(self, robot_lcm, controller_lcm, force_channel: str):
        self.robot, self.controller = robot_lcm, controller_lcm
        self.drop_statuses_after = None
        self.now = 0.0
        self.commands = []  # (robot time, buffer) of every command carried
        up = {STATUS_CHANNEL, force_channel}
        robot_lcm.SubscribeAllChannels(lambda channel, buffer: self._up(channel, buffer, up))
        controller_lcm.SubscribeAllChannels(self._down)

    def _up(self, channel, buffer, up) -> None:
        if channel not in up:
            return
        if channel == STATUS_CHANNEL and self.drop_statuses_after is not None:
            if self.now >= self.drop_statuses_after:
                return
        self.controller.Publish(channel, buffer)

    def _down(self, channel, buffer) -> None:
        if channel == COMMAND_CHANNEL:
            self.commands.append((self.now, buffer))
            self.robot.Publish(channel, buffer)

    def pump(self) -> None:
        """Delivers what is queued on both buses (the robot's own steps pump its bus too)."""
        self.robot.HandleSubscriptions(0)
        self.controller.HandleSubscriptions(0)
        self.controller.HandleSubscriptions(0)


@dataclass
class LockstepRun:
    """A lockstep run: the robot side and its context (its plant-step logs), the controller
    loop (its log), and the link (the commands carried)."""

    robot: object
    context: object
    loop: ControllerLoop
    link: Link


def RunLockstep(
    setup, *, fault=None, drop_statuses_after=None, hold_time: float = 0.0
) -> LockstepRun:
    """Runs ``setup``'s robot side and controller side in one process until the loop is done
    (the task's ``duration`` after its start guard, or a fault), then ``hold_time`` s more of the
    robot alone (what it does once the controller has stopped). ``fault``: the loop's fault hook;
    ``drop_statuses_after``: the link stops carrying statuses then (s)."""
    robot_lcm, controller_lcm = DrakeLcm("memq://robot"), DrakeLcm("memq://controller")
    robot = MakeRobotSide(setup, lcm=robot_lcm)
    simulator = Simulator(robot.diagram)
    context = simulator.get_mutable_context()
    SetRobotSideState(robot, context, setup)
    simulator.Initialize()
    loop = ControllerLoop(setup, controller_lcm, fault=fault)
    link = Link(robot_lcm, controller_lcm, setup.scenario.hardware.force_channel)
    link.drop_statuses_after = drop_statuses_after
    h = loop.h
    scenario = setup.scenario
    # Bounded: the guard, the task, and a little more for a loop waiting on a lost status.
    last = round((scenario.hardware.safety.start_guard + scenario.duration + 1.0) / h)
    k = 0
    try:
        while not loop.done and k < last:
            k += 1
            simulator.AdvanceTo(k * h)
            link.now = context.get_time()
            link.pump()
            GuardedPoll(loop, context.get_time())
            link.pump()
    finally:
        if hold_time > 0.0:
            end = round((context.get_time() + hold_time) / h)
            while k < end:
                k += 1
                simulator.AdvanceTo(k * h)
                link.now = context.get_time()
                link.pump()
    return LockstepRun(robot, context, loop, link)


def lockstep_truth(run: LockstepRun, setup):
    """``metrics.analysis.ImpactMetrics`` of a lockstep run from the truth: the robot side's
    contact at every plant step against the true surface, with the controller's phase and
    Gamma at its ticks, on the robot's clock (each row at its status's time)."""
    import numpy as np

    from drake_contact.hardware.analysis import hardware_logs
    from drake_contact.metrics.analysis import impact_metrics
    from drake_contact.metrics.signals import RunLogs
    from drake_contact.run.logs import plant_step_logs
    from drake_contact.run.simulate import impact_spec

    logs = hardware_logs(setup, run.loop.log, run.loop.side)
    logs["t"] = np.asarray(logs["utime"], float) * 1e-6
    for name in [k for k in logs if k.endswith("_plant")]:
        del logs[name]
    logs.update(plant_step_logs(run.robot, run.context, setup))
    return impact_metrics(RunLogs.of(logs), impact_spec(setup))
