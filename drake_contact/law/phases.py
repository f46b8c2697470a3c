"""The law's decisions at one state, written once: its phase machine and the normal row each phase
takes (``docs/theory/law.md``, ``force-row.md``, ``departure.md``).

Each rule is a function of a few booleans and a phase. ``ContactTransitionLaw.tick`` calls them
for its one state; the batch path (``next_phase``, ``evaluate``) looks the same functions up in
tables built from them (``PhaseTables``), so the N-state law takes the very decisions of the
one-state law, with no rule written a second time.
"""

from __future__ import annotations

import enum

import numpy as np

from drake_contact.law.params import Phase

FREE, TRANSITION, CONTACT, DEPARTED, STOPPED = Phase


def phase_before_contact(phase: int, in_region: bool, touched: bool) -> int:
    """FREE and TRANSITION follow the region (``Gamma <= rho``) and a touch latches CONTACT;
    CONTACT, DEPARTED and STOPPED latch."""
    if phase > TRANSITION:
        return phase
    if touched:
        return CONTACT
    return TRANSITION if in_region else FREE


def phase_in_contact(reached_leave: bool, reached_stop: bool) -> int:
    """A tool in CONTACT latches DEPARTED once it reaches x^l (ahead by ``departure_lead``) and
    STOPPED once it rests at x^s (a task has one of the two)."""
    if reached_leave:
        return DEPARTED
    if reached_stop:
        return STOPPED
    return CONTACT


class Row(enum.IntEnum):
    """The normal row the law acts with at a state, and whether it acts at all."""

    #: Eqs 22-24 (or 17) at ``xn + approach_depth``, with the approach's omega.
    APPROACH = 0
    #: In contact without the force row: the paper's position law at ``xn + contact_depth``.
    POSITION = 1
    #: In contact with the force row on, loaded or not: the force row toward ``contact_force``
    #: (unloaded it approaches at ``force_gain contact_force / force_damping``, no faster).
    FORCE = 2
    #: DEPARTED while its reading is above ``release_force``: the tool is lifted off at
    #: ``lift_speed`` (without one, the force row toward ``-contact_force`` unloads it).
    UNLOAD = 3
    #: DEPARTED and unloaded: the law is off (``Lambda = I``, ``M f = f``).
    OFF = 4


APPROACH, POSITION, FORCE, UNLOAD, OFF = Row


def normal_row(phase: int, loaded: bool, force_row: bool) -> int:
    """The row of a state in ``phase``; ``loaded``: the measured force is above
    ``release_force`` with ``force_row`` (``contact_force > 0``) on."""
    if phase == DEPARTED:
        return UNLOAD if loaded else OFF
    if phase == CONTACT or phase == STOPPED:
        return FORCE if force_row else POSITION
    return APPROACH


def holds_force(row: int) -> bool:
    """The force row acts: the measured contact force is the law's to hold (a controller may feed
    it forward)."""
    return row == FORCE or row == UNLOAD


class PhaseTables:
    """The rules above over every combination of their arguments, as integer arrays: the batch
    path's ``np.take``-style look-ups (``before_contact[phase, in_region, touched]``,
    ``in_contact[reached_leave, reached_stop]``, ``row[phase, loaded]``)."""

    def __init__(self, force_row: bool):
        phases, flags = range(len(Phase)), (False, True)
        self.before_contact = np.array(
            [[[phase_before_contact(p, a, b) for b in flags] for a in flags] for p in phases]
        )
        self.in_contact = np.array([[phase_in_contact(a, b) for b in flags] for a in flags])
        self.row = np.array([[normal_row(p, a, force_row) for a in flags] for p in phases])
        self.holds = np.array([holds_force(r) for r in Row])
