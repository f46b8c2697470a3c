"""The modulated DS and what surrounds it, wired the same way on every station: the surface body's
state (driven or welded), a push, and the force sensor that feeds the DS."""

from dataclasses import dataclass

import numpy as np
from pydrake.systems.primitives import ConstantVectorSource

#: The force sensor's noise is drawn from ``default_rng((scenario.seed, FORCE_SENSOR_STREAM))``:
#: reproducible from the scenario's seed, and a stream apart from the pose sensor's
#: ``default_rng(scenario.seed)``.
FORCE_SENSOR_STREAM = 1


@dataclass(frozen=True)
class DsWiring:
    """What ``ConnectModulatedDS`` added: the exported ports every station has (``tool.*``,
    ``ds.*``, ``plant.*``, ``surface.*``; see ``metrics.signals``), and the surface's handle: a
    driven surface's ``BodyState`` or a welded surface's constant pose ``[p_WS, R_WS row by row]``."""

    ports: dict
    surface_state: object | None = None
    surface_pose: np.ndarray | None = None


def AddModulatedDS(
    builder,
    *,
    plant,
    law,
    nominal,
    modulation,
    period: float,
    tool_state,
    tool_body,
    surface_body,
    sensing,
    seed: int,
    surface_motion=None,
    push=None,
    dim: int,
):
    """What every station wires the same way around its own robot and servo: the ``ModulatedDS``
    of ``law`` and ``nominal`` (``modulation.enabled``, ``modulation.baseline``, ticking every
    ``period`` s) closed on ``tool_state`` (a ``FrameState``), and around it
    ``ConnectModulatedDS``'s surface state, driven surface, push, contact force and force sensor.

    Returns ``(ds, wiring)``: the DS and ``ConnectModulatedDS``'s ``DsWiring``.
    """
    from drake_contact.systems import ModulatedDS

    ds = builder.AddNamedSystem(
        "ds",
        ModulatedDS(
            law,
            nominal,
            period=period,
            modulated=modulation.enabled,
            baseline=modulation.baseline,
            X_WS0=surface_body.EvalPoseInWorld(plant.CreateDefaultContext()),
        ),
    )
    builder.Connect(tool_state.GetOutputPort("p_WF"), ds.GetInputPort("p_WT"))
    builder.Connect(tool_state.GetOutputPort("v_WF"), ds.GetInputPort("v_WT"))
    wiring = ConnectModulatedDS(
        builder, plant=plant, ds=ds, tool_state=tool_state, tool_body=tool_body,
        surface_body=surface_body, period=period, sensing=sensing, seed=seed,
        surface_motion=surface_motion, push=push, dim=dim,
    )  # fmt: skip
    return ds, wiring


def ConnectModulatedDS(
    builder,
    *,
    plant,
    ds,
    tool_state,
    tool_body,
    surface_body,
    period: float,
    sensing,
    seed: int,
    surface_motion=None,
    push=None,
    dim: int,
    sensed_force=None,
):
    """Wires what surrounds a station's ``ds`` (a ``ModulatedDS`` already closed on
    ``tool_state``): the surface body's state, a driven surface (``surface_motion``, a
    ``SurfaceMotionConfig``: its sensed pose into the DS's ``X_WS`` and ``V_WS``) and a ``push``
    (a ``PushConfig``) when given, and the tool's contact force, which reaches the DS's ``F_T_W``
    through a ``ForceSensor`` sampling every ``period`` s (``sensing.force_noise``,
    ``force_delay``; noise from ``seed``). ``sensed_force``, when given, is ``(F_T_W_sampled,
    F_T_W_sensed)``: the output ports of the force sensor already feeding ``ds`` (an arm's
    control loop has its own), and no ``ForceSensor`` is added.

    Returns the ``DsWiring``: the exported ports every station has and the surface's handle.
    """
    from drake_contact.stations.moving_surface import ConnectPush, ConnectSurfaceDrive

    surface_state, surface_pose, surface_ports = _AddSurfaceState(
        builder, plant=plant, surface_body=surface_body, driven=surface_motion is not None
    )
    if surface_motion is not None:
        ConnectSurfaceDrive(
            builder, plant=plant, drive=surface_body.model_instance(),
            surface_state=surface_state, ds=ds, motion=surface_motion, sensing=sensing,
            period=period, seed=seed, dim=dim,
        )  # fmt: skip
    if push is not None:
        ConnectPush(builder, plant=plant, body=tool_body, push=push)
    # The law's contact row tracks modulation.contact_force from what a wrist F/T sensor reads.
    # The sensor sums the tool's contact force itself, from the plant's contact results: one
    # Python system a tick (a ToolContactForce feeding it would be a second), or none beside the
    # DS when the DS samples the force itself.
    if sensed_force is None:
        sensed_force = _AddForceSensor(
            builder, plant=plant, ds=ds, tool_body=tool_body, period=period, sensing=sensing,
            seed=seed,
        )  # fmt: skip
    ports = {
        "tool.p_WT": tool_state.GetOutputPort("p_WF"),
        "tool.v_WT": tool_state.GetOutputPort("v_WF"),
        # The true force at the last tick (latched by the sensor; no Python to read it).
        "tool.F_T_W": sensed_force[0],
        "tool.F_T_W_sensed": sensed_force[1],
        # The command in force, latched at the last tick: reading it runs no Python.
        "ds.a_cmd": ds.GetOutputPort("last_a_cmd"),
        "ds.x_cmd": ds.GetOutputPort("last_x_cmd"),
        "ds.phase": ds.GetOutputPort("phase"),
        "ds.gamma": ds.GetOutputPort("gamma"),
        "ds.omega": ds.GetOutputPort("omega"),
        "plant.state": plant.get_state_output_port(),
        "plant.contact_results": plant.get_contact_results_output_port(),
        "surface.X_WS": surface_ports[0],
        "surface.V_WS": surface_ports[1],
    }
    return DsWiring(ports, surface_state, surface_pose)


def _AddSurfaceState(builder, *, plant, surface_body, driven: bool):
    """The surface body's pose and velocity ports for the DS and the loggers: a driven surface's
    ``BodyState``, or a welded surface's constants. Returns ``(surface_state, surface_pose,
    (pose port, velocity port))``."""
    from drake_contact.systems import BodyState

    # A BodyState for a driven surface only: a welded surface's logged pose and velocity are
    # constants, and every Python system in the Diagram costs a pybind11 call per plant step even
    # when nothing evaluates it (the Simulator's witness-function query).
    if driven:
        surface_state = builder.AddNamedSystem("surface_state", BodyState(plant, surface_body))
        builder.Connect(plant.get_state_output_port(), surface_state.get_input_port())
        ports = (surface_state.GetOutputPort("X_WB_flat"), surface_state.GetOutputPort("V_WB"))
        return surface_state, None, ports
    X_WS = surface_body.EvalPoseInWorld(plant.CreateDefaultContext())
    surface_pose = np.concatenate([X_WS.translation(), X_WS.rotation().matrix().ravel()])
    pose = builder.AddNamedSystem("surface_pose", ConstantVectorSource(surface_pose))
    velocity = builder.AddNamedSystem("surface_velocity", ConstantVectorSource(np.zeros(6)))
    return None, surface_pose, (pose.get_output_port(), velocity.get_output_port())


def _AddForceSensor(builder, *, plant, ds, tool_body, period, sensing, seed) -> tuple:
    """A ``ForceSensor`` of ``tool_body``'s net contact force into ``ds``'s ``F_T_W``; returns its
    ``(F_W_sampled, F_W_sensed)`` output ports."""
    from drake_contact.systems import ForceSensor

    force_sensor = builder.AddNamedSystem(
        "force_sensor",
        ForceSensor(
            period=period,
            delay=sensing.force_delay,
            noise=sensing.force_noise,
            seed=(seed, FORCE_SENSOR_STREAM),
            plant=plant,
            tool_body=tool_body,
        ),
    )
    builder.Connect(plant.get_contact_results_output_port(), force_sensor.get_input_port())
    builder.Connect(force_sensor.GetOutputPort("F_W_sensed"), ds.GetInputPort("F_T_W"))
    return force_sensor.GetOutputPort("F_W_sampled"), force_sensor.GetOutputPort("F_W_sensed")


def DsBlocks(setup) -> dict:
    """The scenario's blocks ``AddModulatedDS`` / ``ConnectModulatedDS`` take, from a ``Setup``
    (each station's ``Make...Station`` dispatches them)."""
    s = setup.scenario
    return dict(
        period=s.controller.period,
        sensing=s.sensing,
        seed=s.seed,
        surface_motion=s.surface_motion,
        push=s.push,
    )
