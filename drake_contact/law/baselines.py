"""The built-in baselines: what runs instead of the law, the rest of the station the same."""

from __future__ import annotations

import numpy as np

from drake_contact.registry import BaselineEntry, register_baseline


def speed_cap_acceleration(f, xdot, fade, v_cap: float, rate: float) -> np.ndarray:
    """The ``slowdown`` baseline: the nominal f, plus a brake on the speed above ``v_cap`` (m/s).

    ``a = f - fade * rate * max(0, |xdot| - v_cap) * xdot / |xdot|``: a uniform speed cap that
    fades in with Eq 3's factor near the surface, with no modulation of direction (it slows the
    tangential motion as much as the normal one). ``rate`` (1/s) is the braking gain.
    """
    f = np.asarray(f, float)
    xdot = np.asarray(xdot, float)
    speed = np.linalg.norm(xdot, axis=-1, keepdims=True)
    excess = np.maximum(0.0, speed - v_cap)
    direction = np.divide(xdot, speed, out=np.zeros_like(xdot), where=speed > 0.0)
    return f - np.asarray(fade, float)[..., None] * rate * excess * direction


def identity_acceleration(f, xdot, fade, params):
    """``M = I``: the nominal DS as it is, ``a = f``."""
    return f


def slowdown_acceleration(f, xdot, fade, params):
    """A uniform speed cap at ``|delta|`` near the surface, braking gain ``omega``, no modulation
    of direction (``speed_cap_acceleration``)."""
    return speed_cap_acceleration(f, xdot, fade, abs(params.delta), params.omega)


IDENTITY = register_baseline(
    BaselineEntry(
        name="identity",
        label="M = I",
        color="tab:red",
        acceleration=identity_acceleration,
        description="M = I: the nominal DS unmodulated",
        follows_nominal=True,
    )
)
SLOWDOWN = register_baseline(
    BaselineEntry(
        name="slowdown",
        label="speed cap",
        color="tab:green",
        acceleration=slowdown_acceleration,
        description="a uniform speed cap at |delta| near the surface",
    )
)
