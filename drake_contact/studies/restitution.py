"""The coefficient of restitution a contact model gives, measured by a free-drop run.

The tool (its compliant tip down) is released just above the rigid surface at the impact speed, with
nothing else attached; COR = (normal speed when it leaves) / (normal speed when it arrives). This
names what a contact preset means physically (Hunt-Crossley d, SAP relaxation time and the discrete
solver's own dissipation all enter), so maps and tables can read in COR, not in solver parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig

from drake_contact import checks as _v
from drake_contact.scenario import (
    ContactConfig,
    default_plant_config,
    resolve_contact,
    validate_plant,
)
from drake_contact.stations.drop import DROP_TOOLS, MakeDropStation, SetDropState


@dataclass
class DropResult:
    impact_speed: float  # m/s, normal speed at arrival (> 0)
    rebound_speed: float  # m/s, normal speed when contact ended (> 0 means it left)
    cor: float  # rebound / impact
    contact_duration: float  # s
    peak_force: float  # N
    separated: bool  # False if the tool never left the surface within the run


def MeasureRestitution(
    contact: ContactConfig,
    plant: MultibodyPlantConfig | None = None,
    impact_speed: float = 0.5,
    tool: str = "contact_tool",
    duration: float = 0.5,
    simulator_config: SimulatorConfig | None = None,
) -> DropResult:
    """Drops the tool onto the surface at ``impact_speed`` (m/s) and measures the restitution, on
    Drake's ``plant`` config (default: the stations', ``scenario.default_plant_config``), without
    gravity, under Drake's ``simulator_config`` (default: Drake's). ``contact`` may name a preset:
    a drop has no scenario, so its preset is applied here (``resolve_contact``)."""
    speed = _v.positive("impact_speed", impact_speed)
    _v.choice("tool", tool, tuple(DROP_TOOLS))
    plant_config = default_plant_config() if plant is None else plant
    gravity = [0.0, 0.0, 0.0]
    contact = resolve_contact(contact)
    validate_plant(plant_config, contact=contact, gravity=gravity)
    drop = MakeDropStation(contact, plant_config, tool)
    simulator = Simulator(drop.diagram)
    ApplySimulatorConfig(simulator_config or SimulatorConfig(), simulator)
    context = simulator.get_mutable_context()
    normal_velocity_index = SetDropState(drop, context, speed)
    simulator.AdvanceTo(duration)

    f = drop.force_logger.FindLog(context).data()[1 if drop.planar else 2]
    t = drop.force_logger.FindLog(context).sample_times()
    states = drop.state_logger.FindLog(context).data()
    vz = states[normal_velocity_index]
    touching = np.flatnonzero(f > 1e-4)
    if touching.size == 0:
        raise RuntimeError("the tool never touched the surface in the drop")
    start = touching[0]
    gaps = np.flatnonzero(f[start:] <= 1e-4)
    separated = gaps.size > 0
    end = start + (gaps[0] if separated else len(f) - 1 - start)
    v_in = -vz[max(start - 1, 0)]
    v_out = vz[end] if separated else 0.0
    return DropResult(
        impact_speed=float(v_in),
        rebound_speed=float(v_out),
        cor=float(max(v_out, 0.0) / v_in),
        contact_duration=float(t[end] - t[start]),
        peak_force=float(f.max()),
        separated=bool(separated),
    )
