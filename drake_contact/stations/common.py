"""What every station shares: its logged signals, their export and its Meshcat visualisation."""

from pydrake.systems.primitives import LogVectorOutput

#: Logged signals, each sampled once per controller tick: name -> exported output port.
LOGGED = {
    "p_WT": "tool.p_WT",
    "v_WT": "tool.v_WT",
    "a_cmd": "ds.a_cmd",
    "x_cmd": "ds.x_cmd",
    "phase": "ds.phase",
    "gamma": "ds.gamma",
    "F_T_W": "tool.F_T_W",
    "state": "plant.state",
    # The body carrying the surface: [p_WS, R_WS row by row] and [w, v]. Logged where a station
    # exports it, so the analysis can follow a moving surface.
    "surface_pose": "surface.X_WS",
    "surface_velocity": "surface.V_WS",
}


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
    from pydrake.multibody.meshcat import ContactVisualizer

    MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    ContactVisualizer.AddToBuilder(builder, plant, meshcat)
