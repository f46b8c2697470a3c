"""The law's own path from a start (``ideal_path``): the nominal DS modulated by the scenario's law,
integrated kinematically at the controller's period from rest (the tool tracks the DS one period
ahead, so this is what the arm is asked to do), through the approach, the touch, the slide to x^l
(Scenario 1) or x^s (Scenario 2) and, for Scenario 1, the departure until the tool is rho above the
surface again or settled. An inelastic ideal contact: the tool is kept on the believed plane."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_contact import checks as _v
from drake_contact import registry
from drake_contact.law import Phase
from drake_contact.scenario import Setup

#: m: path length between the checked points.
PATH_STEP = 0.02
#: s: how long ``ideal_path`` integrates at most (the scenario's ``duration`` is a run's length;
#: here the question is whether the arm can do the task at all).
HORIZON = 60.0


@dataclass
class IdealPath:
    """The law's kinematic trajectory from a start, sampled ``step`` of path length apart."""

    t: np.ndarray  # s
    x: np.ndarray  # m, K x 3
    v: np.ndarray  # m/s, K x 3
    phase: np.ndarray  # Phase per sample
    complete: bool  # False when HORIZON ended before the task did
    time_to_contact: float | None  # s, the first sample on the surface


def unit_normal(setup: Setup) -> np.ndarray:
    scenario = setup.scenario
    if not setup.station.supports_reach or not registry.surface_shape(scenario.surface.shape).flat:
        reach = [n for n in registry.station_names() if registry.station(n).supports_reach]
        _v.fail(
            "scenario",
            f"{scenario.name} (station {scenario.station}, {scenario.surface.shape})",
            "a scenario of station " + " or ".join(map(repr, reach)) + " on a plane",
        )
    n = np.asarray(scenario.surface.normal, float)
    return n / np.linalg.norm(n)


def ideal_path(setup: Setup, start, step: float = PATH_STEP, horizon: float = HORIZON) -> IdealPath:
    """The nominal DS modulated by the law, from rest at ``start``, Euler-integrated (velocity
    first) at ``controller.period`` for at most ``horizon``; the tool kept on the believed plane
    once it reaches it. Ends after departure once rho above the surface or settled (speed <=
    ``stop_speed``), or when STOPPED."""
    return ideal_paths(setup, [start], step, horizon)[0]


def ideal_paths(
    setup: Setup, starts, step: float = PATH_STEP, horizon: float = HORIZON
) -> list[IdealPath]:
    """``ideal_path`` of each of ``starts`` (K x 3), integrated together (the law and the nominal
    DS are vectorised)."""
    n = unit_normal(setup)
    scenario = setup.scenario
    if scenario.contact_point is None:
        _v.fail("contact_point", None, "a point on the surface (x^c)")
    law, nominal = setup.law, setup.nominal
    rho, h = scenario.modulation.rho, scenario.controller.period
    stop_speed = scenario.modulation.stop_speed
    p0 = np.asarray(scenario.surface.point, float)
    X = np.array([_v.vector("initial_position", s, 3) for s in starts], float)
    V = np.zeros_like(X)
    K = X.shape[0]
    phase = np.full(K, int(Phase.FREE), dtype=np.int64)
    samples = [[(0.0, X[i].copy(), V[i].copy(), int(phase[i]))] for i in range(K)]
    travelled, touch = np.zeros(K), [None] * K
    active = np.ones(K, bool)
    complete = np.zeros(K, bool)
    for k in range(1, int(round(horizon / h)) + 1):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        x, v = X[idx], V[idx]
        F = nominal(x, v)
        # On the ideal plane a held contact tracks its force exactly: F_m = F_d (contact_force);
        # before contact the ideal sensor reads 0 off the plane and, on it, at least the force
        # latch's level (contact_detection = force or either latches at the ideal touch).
        m = scenario.modulation
        on_plane = (x - p0) @ n <= 0.0
        touch_force = max(m.contact_force, m.contact_detection_force)
        f_m = np.where(
            phase[idx] >= Phase.CONTACT, m.contact_force, np.where(on_plane, touch_force, 0.0)
        )
        phase[idx], ev = law.step(phase[idx], x, v, F, f_measured=f_m)
        v = v + h * np.atleast_2d(ev.acceleration)
        x = x + h * v
        xn = (x - p0) @ n
        below = xn < 0.0
        # An ideal inelastic touch on the plane the law believes in.
        x[below] -= xn[below, None] * n
        v[below] -= np.minimum(v[below] @ n, 0.0)[:, None] * n
        xn[below] = 0.0
        X[idx], V[idx] = x, v
        travelled[idx] += h * np.linalg.norm(v, axis=1)
        # After departure the nominal DS takes over: done once out of the transition region or
        # settled (its target may lie inside the region).
        settled = np.linalg.norm(v, axis=1) <= stop_speed
        p = phase[idx]
        done = ((p == Phase.DEPARTED) & ((xn >= rho) | settled)) | (p == Phase.STOPPED)
        for j, i in enumerate(idx):
            if below[j] and touch[i] is None:
                touch[i] = k * h
            if travelled[i] >= step or done[j]:
                samples[i].append((k * h, X[i].copy(), V[i].copy(), int(phase[i])))
                travelled[i] = 0.0
            if done[j]:
                complete[i], active[i] = True, False
    paths = []
    for i in range(K):
        t, Xi, Vi, P = (np.array(a) for a in zip(*samples[i], strict=True))
        paths.append(IdealPath(t, Xi, Vi, P, bool(complete[i]), touch[i]))
    return paths
