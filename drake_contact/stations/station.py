"""``Station``: a built station, its Diagram and the subsystems a run reads after simulating it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Station:
    """What a station's builder (its registry entry's ``make_station``) returns: the Diagram and
    handles on the subsystems the run needs, so nothing is looked up by name after the build.

    ``tool_kinematics`` is the ``FrameKinematics`` that measures the tool point for the DS (the
    run derives ``p_WT``, ``v_WT`` from logged plant states through it); ``loggers`` are the
    controller-rate ``VectorLogSink``s by logged signal (``metrics.signals``); ``plant_logger``
    logs the plant's state at every step and ``contact_loggers`` the generalized contact forces
    of each model instance that moves, ``(instance, logger)``. A driven surface has its
    ``BodyState`` (``surface_state``); a welded one its constant pose ``[p_WS, R_WS row by row]``
    (``surface_pose``). ``ds`` is the system with the DS's ports in the loop (a ``ModulatedDS``, or
    an arm's ``ArmTick``); an arm station has its ``controllers.ContactControlLoop``."""

    diagram: object  # Diagram
    plant: object  # MultibodyPlant, finalized
    tool_body: object  # RigidBody whose contact force is measured
    tool_kinematics: object  # FrameKinematics
    loggers: dict
    plant_logger: object  # VectorLogSink
    contact_loggers: tuple
    surface_state: object | None = None  # BodyState
    surface_pose: np.ndarray | None = None
    control_loop: object | None = None  # ContactControlLoop
    ds: object | None = None  # ModulatedDS


def MakeStation(setup, meshcat=None) -> Station:
    """The station of ``setup`` (a ``scenario.Setup``): its registry entry's ``make_station``."""
    return setup.station.make_station(setup, meshcat=meshcat)


def SetInitialState(station: Station, context, setup) -> None:
    """Puts ``station`` in ``setup``'s initial state in the root ``context`` (its entry's)."""
    setup.station.set_initial_state(station, context, setup)


#: Name prefix of the loggers sampled every controller tick (``ExportAndLog``) and at every plant
#: step (``LogPlantSteps``): the Diagram's names, for a reader of its graph.
LOGGER = "logger"
PLANT_LOGGER = "logger_plant"


def ExportAndLog(builder, ports: dict, period: float) -> dict:
    """Exports every ``"<instance>.<port>"`` of ``ports`` and logs the signals of
    ``metrics.signals.logged()`` into VectorLogSinks named ``"logger.<name>"``, sampled every
    ``period`` seconds; returns them by signal."""
    from pydrake.systems.primitives import LogVectorOutput

    from drake_contact.metrics import signals

    for name, port in ports.items():
        builder.ExportOutput(port, name)
    loggers = {}
    for name, port_name in signals.logged().items():
        if port_name not in ports:
            continue
        logger = LogVectorOutput(ports[port_name], builder, publish_period=period)
        logger.set_name(f"{LOGGER}.{name}")
        loggers[name] = logger
    return loggers


def LogPlantSteps(builder, plant) -> tuple:
    """VectorLogSinks at the plant's time step of its state (``"logger_plant.state"``) and of the
    generalized contact forces of every model instance that moves
    (``"logger_plant.tau_contact.<instance>"``): C++ loggers, so the contact is known at every plant
    step without a Python call per step; ``run.logs.plant_step_logs`` reconstructs the tool's
    force and height from them after the run. Returns ``(state logger, ((instance, logger), ...))``."""
    from pydrake.multibody.tree import ModelInstanceIndex
    from pydrake.systems.primitives import LogVectorOutput

    period = plant.time_step()
    state = LogVectorOutput(plant.get_state_output_port(), builder, publish_period=period)
    state.set_name(f"{PLANT_LOGGER}.state")
    contact = []
    for i in range(plant.num_model_instances()):
        instance = ModelInstanceIndex(i)
        if plant.num_velocities(instance) == 0:
            continue
        port = plant.get_generalized_contact_forces_output_port(instance)
        logger = LogVectorOutput(port, builder, publish_period=period)
        logger.set_name(f"{PLANT_LOGGER}.tau_contact.{plant.GetModelInstanceName(instance)}")
        contact.append((instance, logger))
    return state, tuple(contact)


def AddMeshcat(builder, plant, scene_graph, meshcat) -> None:
    """Geometry and contact forces in Meshcat. Not ``AddDefaultVisualization``: it also opens an
    LCM UDP bus, which ``DRAKE_ALLOW_NETWORK=meshcat`` forbids."""
    from pydrake.geometry import MeshcatVisualizer
    from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams

    MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    # The contact patch only: a linear force arrow cannot show both an unmodulated impact and the
    # law's hold; ``outputs.replay.AddForceArrow`` draws the force on a log scale.
    params = ContactVisualizerParams(force_threshold=1e12, moment_threshold=1e12)
    ContactVisualizer.AddToBuilder(builder, plant, meshcat, params)


def FinishStation(
    builder,
    *,
    plant,
    scene_graph,
    wiring,
    tool_body,
    tool_kinematics,
    period: float,
    setup,
    meshcat=None,
    control_loop=None,
    ds=None,
) -> Station:
    """Exports and logs ``wiring.ports`` (every ``period`` s) and the plant's steps, adds Meshcat
    when given one, builds the Diagram (named ``"<station>_station[<scenario>]"``) and returns the
    ``Station`` with its handles."""
    loggers = ExportAndLog(builder, wiring.ports, period)
    plant_logger, contact_loggers = LogPlantSteps(builder, plant)
    if meshcat is not None:
        AddMeshcat(builder, plant, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"{setup.station.name}_station[{setup.scenario.name}]")
    return Station(
        diagram=diagram,
        plant=plant,
        tool_body=tool_body,
        tool_kinematics=tool_kinematics,
        loggers=loggers,
        plant_logger=plant_logger,
        contact_loggers=contact_loggers,
        surface_state=wiring.surface_state,
        surface_pose=wiring.surface_pose,
        control_loop=control_loop,
        ds=ds if ds is not None or control_loop is None else control_loop.controller.ds,
    )
