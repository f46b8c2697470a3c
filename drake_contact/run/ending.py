"""When a run's task has ended, so that it stops simulating seconds that change no metric.

Checked every ``ending.check_ticks`` controller ticks between ``AdvanceTo`` calls (no Python per
plant step), from the plant's state and the plant-step logs, against the TRUE surface. A task has
ended when one of these holds:

* ``departed_clear``: the tool is out of contact after a touch, the law in DEPARTED (or a
  baseline that ``follows_nominal``), so nothing but the nominal DS moves it, and that DS's exact
  free path from the measured state (``LinearSecondOrderDS.free_path``, the anchor's shift
  included) stays ``ending.clearance`` above the true surface until it has converged: it will not
  touch again.
* ``at_rest``: the law in STOPPED or DEPARTED, or a baseline, and over the last
  ``ending.rest_time`` the tool slower than ``ending.rest_speed`` at every plant step, with the
  same contact (touching or not) at every step and the same phase at every tick: a static world
  holds it there. Out of contact under the nominal DS, also that DS's free path keeps it within
  ``rest_speed * rest_time`` (an arm held short of the DS's target is not at rest).

Never while a scheduled input is still to come (a push not yet over, a moving surface). The
metrics measure the task up to the instant found (``RunMetrics.task_end_time``), whether the run
stops there (``ending.enabled``) or simulates on to ``duration``.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from drake_contact import registry
from drake_contact.law import Phase
from drake_contact.law.nominal import LinearSecondOrderDS


class EndReason(enum.StrEnum):
    """Why a task ended (``RunMetrics.end_reason``)."""

    DURATION = "duration"  # the run reached its duration first
    DEPARTED_CLEAR = "departed_clear"
    AT_REST = "at_rest"


@dataclass(frozen=True)
class TaskEnd:
    """The instant a task ended (s) and why."""

    time: float
    reason: EndReason


#: The free path is predicted until the nominal DS's error has shrunk by this factor (e^-12).
CONVERGED_DECAYS = 12.0


class TaskEndMonitor:
    """Decides, between two ``AdvanceTo`` calls, whether ``station``'s task in ``setup`` has
    ended (module docstring). ``check(context)`` returns a ``TaskEnd`` or None."""

    def __init__(self, station, setup):
        scenario = setup.scenario
        self._station = station
        self._ending = scenario.ending
        self._surface = setup.true_surface
        self._period = float(scenario.controller.period)
        self._dt = float(station.plant.time_step())
        self._modulated = bool(scenario.modulation.enabled)
        baseline = registry.baseline(scenario.modulation.baseline)
        self._follows_nominal = (not self._modulated) and baseline.follows_nominal
        self._nominal = setup.nominal if isinstance(setup.nominal, LinearSecondOrderDS) else None
        self._quiet_after = 0.0
        if scenario.surface_motion is not None:
            self._quiet_after = math.inf
        if scenario.push is not None:
            self._quiet_after = scenario.push.start + scenario.push.duration
        self._plant_context_of = station.plant.GetMyContextFromRoot
        self._horizon = None
        if self._nominal is not None:
            self._horizon = CONVERGED_DECAYS / self._nominal.slowest_rate()

    def _phase_log(self, context) -> tuple[np.ndarray, np.ndarray]:
        log = self._station.loggers["phase"].FindLog(context)
        return log.sample_times(), log.data()[0]

    def _contact_log(self, context) -> tuple[np.ndarray, np.ndarray]:
        """Plant-step times and whether any moving body had a contact force at each."""
        touching = None
        for _, logger in self._station.contact_loggers:
            log = logger.FindLog(context)
            flags = np.any(log.data() != 0.0, axis=0)
            touching = flags if touching is None else touching | flags
            times = log.sample_times()
        return times, touching

    def _tool_state(self, x) -> tuple[np.ndarray, np.ndarray]:
        x_WF = self._station.tool_kinematics.kinematics(x)
        d = len(x_WF) // 2
        return x_WF[:d], x_WF[d:]

    def check(self, context) -> TaskEnd | None:
        t = context.get_time()
        if t < self._quiet_after or t < self._ending.rest_time:
            return None
        phase_t, phases = self._phase_log(context)
        if not len(phases):
            return None
        phase = int(phases[-1])
        law_done = self._modulated and phase in (Phase.DEPARTED, Phase.STOPPED)
        if not (law_done or not self._modulated):
            return None
        contact_t, touching = self._contact_log(context)
        plant_context = self._plant_context_of(context)
        x = self._station.plant.GetPositionsAndVelocities(plant_context)
        p, v = self._tool_state(x)
        if (
            not touching[-1]
            and touching.any()
            and (phase == Phase.DEPARTED or self._follows_nominal)
            and self._clear_ahead(context, p, v)
        ):
            return TaskEnd(t, EndReason.DEPARTED_CLEAR)
        # Out of contact under the nominal DS, a slow tool is at rest only where that DS would
        # keep it: one the arm holds short of the DS's target (a joint or reach limit) creeps on.
        followed = not touching[-1] and (phase == Phase.DEPARTED or self._follows_nominal)
        if (
            np.linalg.norm(v) < self._ending.rest_speed
            and not (followed and self._moves_ahead(context, p, v))
            and self._rested(context, t, phase_t, phases, contact_t, touching)
        ):
            return TaskEnd(t, EndReason.AT_REST)
        return None

    def _moves_ahead(self, context, p, v) -> bool:
        """Whether the nominal DS's free path from ``(p, v)`` leaves ``p`` by more than a tool at
        rest travels in ``rest_time`` (``rest_speed * rest_time``)."""
        if self._nominal is None:
            return False
        shift = self._anchor_shift(context)
        path = self._nominal.free_path(p, v, step=self._period, horizon=self._horizon, shift=shift)
        reach = np.max(np.linalg.norm(path - p, axis=1))
        return bool(reach > self._ending.rest_speed * self._ending.rest_time)

    def _clear_ahead(self, context, p, v) -> bool:
        """Whether the nominal DS's free path from ``(p, v)`` stays ``clearance`` above the true
        surface until it has converged."""
        if self._nominal is None:
            return False
        shift = self._anchor_shift(context)
        path = self._nominal.free_path(p, v, step=self._period, horizon=self._horizon, shift=shift)
        return bool(np.min(self._surface.distance(path)) >= self._ending.clearance)

    def _anchor_shift(self, context):
        ds = self._station.ds
        return None if ds is None else ds.anchor_offset(ds.GetMyContextFromRoot(context))

    def _rested(self, context, t, phase_t, phases, contact_t, touching) -> bool:
        """At the plant step over the last ``rest_time``: the tool slower than ``rest_speed``, the
        same contact throughout; at the ticks, the same phase."""
        start = t - self._ending.rest_time - 0.25 * self._dt
        window = contact_t >= start
        if touching[window].min() != touching[window].max():
            return False
        ticks = phase_t >= start
        if phases[ticks].min() != phases[ticks].max():
            return False
        log = self._station.plant_logger.FindLog(context)
        states = log.data()[:, log.sample_times() >= start].T
        speeds = [np.linalg.norm(self._tool_state(x)[1]) for x in states]
        return bool(max(speeds) < self._ending.rest_speed)
