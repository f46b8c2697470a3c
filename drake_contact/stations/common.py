"""What every station shares: its logged signals, their export and its Meshcat visualisation."""

import functools
from pathlib import Path

import numpy as np
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

#: Logged signals, each sampled once per controller tick: name -> exported output port.
#: ``ds.*`` are the DS's latched state: the sample at t_(k+1) holds what tick k computed
#: (``run.collect_logs`` puts it back on row k, see ``LATCHED``).
LOGGED = {
    "a_cmd": "ds.a_cmd",
    "x_cmd": "ds.x_cmd",
    "phase": "ds.phase",
    "gamma": "ds.gamma",
    "F_T_W": "tool.F_T_W",
    "F_T_W_sensed": "tool.F_T_W_sensed",  # what the DS reads (ForceSensor)
    "state": "plant.state",
    # The body carrying the surface: [p_WS, R_WS row by row] and [w, v]. Logged where a station
    # exports it, so the analysis can follow a moving surface.
    "surface_pose": "surface.X_WS",
    "surface_velocity": "surface.V_WS",
}


#: The force sensor's noise is drawn from ``default_rng((scenario.seed, FORCE_SENSOR_STREAM))``:
#: reproducible from the scenario's seed, and a stream apart from the pose sensor's
#: ``default_rng(scenario.seed)``.
FORCE_SENSOR_STREAM = 1

#: Signals of every tick computed after the run from the logged ``state`` through the station's
#: ``tool_state`` (``run.collect_logs``): the numbers a logger of the exported port would record,
#: without a Python call a tick during the simulation.
DERIVED = {"p_WT": "tool.p_WT", "v_WT": "tool.v_WT"}


#: The logged signals latched by a controller tick (``ModulatedDS``, ``ForceSensor``): logged one
#: period late. ``F_T_W`` is the sensor's true sample, taken at the tick from the state the tick
#: logger sees: its row k is the number a logger of the live force would log at t_k.
LATCHED = ("a_cmd", "x_cmd", "phase", "gamma", "F_T_W", "F_T_W_sensed")


#: Name prefix of the loggers sampled at every plant step (``LogPlantSteps``).
PLANT_LOGGER = "logger_plant"


def AddPackageModel(parser, filename: str):
    """``parser.AddModels(url=model_url(filename))`` for a model of ``drake_contact``'s package
    that refers to no other file (no mesh): parsed from its text, which SDFormat does in ~0.3 ms
    where the file costs ~40 ms (a campaign worker builds two plants a run). Returns the model
    instances."""
    return parser.AddModelsFromString(_model_text(filename), Path(filename).suffix[1:])


@functools.cache
def _model_text(filename: str) -> str:
    from drake_contact.resources import models_dir

    return (models_dir() / filename).read_text()


def LogPlantSteps(builder, plant) -> None:
    """VectorLogSinks at the plant's time step of its state (``"logger_plant.state"``) and of the
    generalized contact forces of every model instance that moves
    (``"logger_plant.tau_contact.<instance>"``): C++ loggers, so the contact is known at every plant
    step without a Python call per step; ``run.plant_step_logs`` reconstructs the tool's force and
    height from them after the run."""
    from pydrake.multibody.tree import ModelInstanceIndex

    period = plant.time_step()
    logger = LogVectorOutput(plant.get_state_output_port(), builder, publish_period=period)
    logger.set_name(f"{PLANT_LOGGER}.state")
    for i in range(plant.num_model_instances()):
        instance = ModelInstanceIndex(i)
        if plant.num_velocities(instance) == 0:
            continue
        port = plant.get_generalized_contact_forces_output_port(instance)
        logger = LogVectorOutput(port, builder, publish_period=period)
        logger.set_name(f"{PLANT_LOGGER}.tau_contact.{plant.GetModelInstanceName(instance)}")


def ExportAndLog(builder, ports: dict, period: float) -> None:
    """Exports every ``"<instance>.<port>"`` of ``ports`` and logs those in ``LOGGED`` into
    VectorLogSinks named ``"logger.<name>"``, sampled every ``period`` seconds."""
    for name, port in ports.items():
        builder.ExportOutput(port, name)
    for name, port_name in LOGGED.items():
        if port_name not in ports:
            continue
        logger = LogVectorOutput(ports[port_name], builder, publish_period=period)
        logger.set_name(f"logger.{name}")


def AddMeshcat(builder, plant, scene_graph, meshcat) -> None:
    """Geometry and contact forces in Meshcat. Not ``AddDefaultVisualization``: it also opens an
    LCM UDP bus, which ``DRAKE_ALLOW_NETWORK=meshcat`` forbids."""
    from pydrake.geometry import MeshcatVisualizer
    from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams

    MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    # The contact patch only: its linear force arrow is 30 m long at an unmodulated impact and
    # invisible at the law's hold; ``replay.AddForceArrow`` draws the force on a log scale.
    params = ContactVisualizerParams(force_threshold=1e12, moment_threshold=1e12)
    ContactVisualizer.AddToBuilder(builder, plant, meshcat, params)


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

    Returns ``(ds, ports)``: the DS, and the exported ports every station has (``tool.*``,
    ``ds.*``, ``plant.*``, ``surface.*``; see ``LOGGED``).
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
    ports = ConnectModulatedDS(
        builder, plant=plant, ds=ds, tool_state=tool_state, tool_body=tool_body,
        surface_body=surface_body, period=period, sensing=sensing, seed=seed,
        surface_motion=surface_motion, push=push, dim=dim,
    )  # fmt: skip
    return ds, ports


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
):
    """Wires what surrounds a station's ``ds`` (a ``ModulatedDS`` already closed on
    ``tool_state``): the surface body's state, a driven surface (``surface_motion``, a
    ``SurfaceMotionConfig``: its sensed pose into the DS's ``X_WS`` and ``V_WS``) and a ``push``
    (a ``PushConfig``) when given, and the tool's contact force, which reaches the DS's ``F_T_W``
    through a ``ForceSensor`` sampling every ``period`` s (``sensing.force_noise``,
    ``force_delay``; noise from ``seed``).

    Returns the exported ports every station has (``tool.*``, ``ds.*``, ``plant.*``,
    ``surface.*``; see ``LOGGED``).
    """
    from drake_contact.stations.moving_surface import ConnectPush, ConnectSurfaceDrive
    from drake_contact.systems import BodyState, ForceSensor

    # The surface body's state, for a driven surface only: a welded surface's logged pose and
    # velocity are constants, and every Python system in the Diagram costs a pybind11 call per
    # plant step even when nothing evaluates it (the Simulator's witness-function query).
    surface_state = None
    if surface_motion is not None:
        surface_state = builder.AddNamedSystem("surface_state", BodyState(plant, surface_body))
        builder.Connect(plant.get_state_output_port(), surface_state.get_input_port())
    if surface_motion is None:
        X_WS = surface_body.EvalPoseInWorld(plant.CreateDefaultContext())
        flat = np.concatenate([X_WS.translation(), X_WS.rotation().matrix().ravel()])
        pose = builder.AddNamedSystem("surface_pose", ConstantVectorSource(flat))
        velocity = builder.AddNamedSystem("surface_velocity", ConstantVectorSource(np.zeros(6)))
        surface_ports = (pose.get_output_port(), velocity.get_output_port())
    else:
        surface_ports = (
            surface_state.GetOutputPort("X_WB_flat"),
            surface_state.GetOutputPort("V_WB"),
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
    # Python system a tick (a ToolContactForce feeding it would be a second).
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
    ports = {
        "tool.p_WT": tool_state.GetOutputPort("p_WF"),
        "tool.v_WT": tool_state.GetOutputPort("v_WF"),
        # The true force at the last tick (latched by the sensor; no Python to read it).
        "tool.F_T_W": force_sensor.GetOutputPort("F_W_sampled"),
        "tool.F_T_W_sensed": force_sensor.GetOutputPort("F_W_sensed"),
        # The command in force, latched at the last tick: reading it runs no Python.
        "ds.a_cmd": ds.GetOutputPort("last_a_cmd"),
        "ds.x_cmd": ds.GetOutputPort("last_x_cmd"),
        "ds.phase": ds.GetOutputPort("phase"),
        "ds.gamma": ds.GetOutputPort("gamma"),
        "plant.state": plant.get_state_output_port(),
        "plant.contact_results": plant.get_contact_results_output_port(),
        "surface.X_WS": surface_ports[0],
        "surface.V_WS": surface_ports[1],
    }
    return ports


def true_surface_point(scenario):
    """Where the physical surface is: the believed plane's point moved by ``surface_offset`` along
    its normal (the law keeps the believed one); a curved surface's centre (its radius grows)."""
    from drake_contact.scenario import make_surface

    return make_surface(scenario.surface, scenario.surface_offset).point


def FinishStation(
    builder, *, plant, scene_graph, ports: dict, period: float, name: str, meshcat=None, kind: str
):
    """Exports and logs ``ports`` (every ``period`` s), adds Meshcat when given one, and builds the
    Diagram, named ``"<kind>_station[<name>]"``."""
    ExportAndLog(builder, ports, period)
    LogPlantSteps(builder, plant)
    if meshcat is not None:
        AddMeshcat(builder, plant, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"{kind}_station[{name}]")
    return diagram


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
