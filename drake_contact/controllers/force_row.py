"""The force row designed for one's own tool, contact and sensor in one call: the tip's press
curves measured in Drake, the design done by ``law.force_design``."""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_contact import checks as _v
from drake_contact.law import ModulationParams
from drake_contact.law.force_design import (
    ArmAdmittance,
    ContactRange,
    DesignRequest,
    ForceRowDesign,
    SensorModel,
    design_force_row,
)

#: How many press curves a modulus range is sampled with (geometrically, its ends included).
PRESS_CURVES = 3


def DesignForceRow(
    params: ModulationParams,
    *,
    period: float,
    tip_radius: float,
    modulus,
    dissipation=(0.0, 0.0),
    relaxation_time=(0.0, 0.0),
    force_noise: float = 0.0,
    force_delay: float = 0.0,
    arm: ArmAdmittance | None = None,
    peak_ratio: float = 1.5,
) -> tuple[ModulationParams, ForceRowDesign]:
    """``params`` (its ``contact_force`` set) with the force row designed for a compliant
    hydroelastic sphere tip of ``tip_radius`` (m) whose modulus lies in ``modulus`` (``[low,
    high]`` Pa, or one value), its Hunt-Crossley ``dissipation`` (s/m) and SAP
    ``relaxation_time`` (s) in their ranges, read by a sensor ``force_delay`` s late with
    ``force_noise`` N per axis, at the controller's ``period`` (s); and the design (what it
    guarantees: ``ForceRowDesign.lines``). ``params.delta`` and ``params.contact_detection``
    are the approach it designs the touch for. Raises ValueError naming what it cannot hold."""
    from drake_contact.scenario import ContactConfig
    from drake_contact.stations.plant import SpherePressCurve

    if not isinstance(params, ModulationParams):
        raise TypeError(f"params = {params!r} is invalid: allowed a ModulationParams")
    _v.positive("period", period)
    _v.positive("tip_radius", tip_radius)
    lo, hi = _range("modulus", modulus, "Pa", positive=True)
    dissipation = _range("dissipation", dissipation, "s/m")
    relaxation_time = _range("relaxation_time", relaxation_time, "s")
    if arm is not None and not isinstance(arm, ArmAdmittance):
        raise TypeError(f"arm = {arm!r} is invalid: allowed an ArmAdmittance or None")
    moduli = np.geomspace(lo, hi, PRESS_CURVES) if hi > lo else [lo]
    curves = tuple(
        SpherePressCurve(tip_radius, ContactConfig(preset="custom", hydroelastic_modulus=float(E)))
        for E in moduli
    )
    request = DesignRequest(
        contact_force=params.contact_force,
        period=period,
        contact=ContactRange(curves, dissipation, relaxation_time),
        sensor=SensorModel(force_noise, force_delay, "force_noise", "force_delay"),
        arm=arm,
        delta=params.delta,
        latch="force" if params.contact_detection == "force" else "position",
        peak_ratio=peak_ratio,
    )
    design = design_force_row(request)
    return design.apply(dataclasses.replace(params)), design


def _range(name: str, value, unit: str, positive: bool = False) -> tuple[float, float]:
    """``value`` as ``(low, high)``: one finite number (low = high) or ``[low, high]``, low <= high,
    low > 0 (``positive``) or >= 0; else a ValueError naming ``name``."""
    if isinstance(value, str | bytes | dict | bool | np.bool_):
        _v.fail(name, value, f"one value or [low, high] ({unit})")
    try:
        given = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        _v.fail(name, value, f"one value or [low, high] ({unit})")
    if given.ndim != 1 or given.shape[0] not in (1, 2):
        _v.fail(name, value, f"one value or [low, high] ({unit})")
    if not np.all(np.isfinite(given)):
        _v.fail(name, value, "finite entries (no NaN or inf)")
    lo, hi = np.broadcast_to(given, (2,))
    if not (lo > 0.0 if positive else lo >= 0.0) or not lo <= hi:
        bound = "0 < low" if positive else "0 <= low"
        _v.fail(name, value, f"[low, high] {unit}, {bound} <= high (or one value)")
    return float(lo), float(hi)
