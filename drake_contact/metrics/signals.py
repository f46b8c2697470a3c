"""The schema of a run's logs (``logs.npz``), declared once (plain Python).

``RunLogs`` names every signal a run logs, in the order ``run.logs.collect_logs`` writes them; its
fields' ``metadata`` say the unit, the rate (a row per controller ``tick`` or per ``plant`` step),
and where a signal comes from: ``port``, the station's exported port a logger samples every tick
(``latched``: a state the tick wrote, logged one period late and put back on its tick's row);
``derived``, the port whose numbers are computed after the run from the logged plant state;
``surface``, the tool against the (believed or true) surface (``run.logs.add_surface_kinematics``).
``trace`` names the signal in a campaign trial's trace. A run's logs travel as a ``RunLogs`` (a
signal a station does not log is None). Everything that lists signals
(``logged``, ``latched``, ``derived``, ``plant_step``, ``trace_names``) is derived from here.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass


def signal(
    *,
    unit: str = "",
    rate: str = "tick",
    port: str | None = None,
    latched: bool = False,
    derived: str | None = None,
    trace: str | None = None,
):
    """A logged signal (an array with one row per tick or plant step)."""
    assert rate in ("tick", "plant")
    return dataclasses.field(
        default=None,
        metadata={
            "unit": unit,
            "rate": rate,
            "port": port,
            "latched": latched,
            "derived": derived,
            "trace": trace,
        },
    )


@dataclass(frozen=True)
class RunLogs:
    """The signals of ``logs.npz``, in order (SI units, world frame unless said)."""

    t: object = signal(unit="s", trace="t")  # the controller ticks
    a_cmd: object = signal(unit="m/s^2", port="ds.a_cmd", latched=True)
    x_cmd: object = signal(unit="[m, m/s]", port="ds.x_cmd", latched=True)
    phase: object = signal(port="ds.phase", latched=True)
    gamma: object = signal(unit="m", port="ds.gamma", latched=True)
    #: the approach's omega in force (Proposition 4's of the last entry with eta_bar)
    omega: object = signal(unit="1/s", port="ds.omega", latched=True)
    #: the sensor's true sample of the tool's contact force
    F_T_W: object = signal(unit="N", port="tool.F_T_W", latched=True)
    F_T_W_sensed: object = signal(
        unit="N", port="tool.F_T_W_sensed", latched=True
    )  # what the DS reads
    state: object = signal(port="plant.state")  # the plant's [q, v]
    #: The body carrying the surface: [p_WS, R_WS row by row] and [w, v]. Logged where a station
    #: exports it, so the analysis can follow a moving surface.
    surface_pose: object = signal(port="surface.X_WS")
    surface_velocity: object = signal(port="surface.V_WS")
    #: The tool point as the DS measures it, from the logged ``state``: the numbers a logger of the
    #: exported port would record, without a Python call a tick during the simulation.
    p_WT: object = signal(unit="m", derived="tool.p_WT")
    v_WT: object = signal(unit="m/s", derived="tool.v_WT")
    #: Against the surface the law believes in (followed when it moves).
    xn: object = signal(unit="m", trace="height")
    n_W: object = signal()
    vn: object = signal(unit="m/s", trace="vn")
    p_task: object = signal(unit="m")  # the tool in the task's frame
    f_normal: object = signal(unit="N", trace="f_normal")
    #: At every plant step, against the TRUE surface.
    t_plant: object = signal(unit="s", rate="plant")
    F_T_W_plant: object = signal(unit="N", rate="plant")
    p_WT_plant: object = signal(unit="m", rate="plant")
    v_WT_plant: object = signal(unit="m/s", rate="plant")
    xn_plant: object = signal(unit="m", rate="plant")
    vn_plant: object = signal(unit="m/s", rate="plant")
    f_normal_plant: object = signal(unit="N", rate="plant")
    p_task_plant: object = signal(unit="m", rate="plant")

    def arrays(self) -> dict:
        """The signals logged (those not None), by name, in order: what ``logs.npz`` holds."""
        return {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if getattr(self, f.name) is not None
        }

    @classmethod
    def of(cls, arrays) -> RunLogs:
        """The signals among ``arrays`` (a mapping of names to arrays; names of no signal, such as
        a hardware log's own, are left out)."""
        names = {f.name for f in dataclasses.fields(cls)}
        return cls(**{name: value for name, value in arrays.items() if name in names})

    @classmethod
    def load(cls, path) -> RunLogs:
        """The logs of a ``logs.npz`` (``run.write_result``)."""
        import numpy as np

        with np.load(path) as data:
            return cls(**{name: data[name] for name in data.files})


def _fields():
    return dataclasses.fields(RunLogs)


def logged() -> dict[str, str]:
    """``{signal: exported port}`` of the signals a logger samples every controller tick."""
    return {f.name: f.metadata["port"] for f in _fields() if f.metadata["port"]}


def latched() -> tuple[str, ...]:
    """The logged signals a tick latched: their sample at t_(k+1) is what tick k computed."""
    return tuple(f.name for f in _fields() if f.metadata["latched"])


def derived() -> dict[str, str]:
    """``{signal: port}`` of the signals computed after the run from the logged plant states."""
    return {f.name: f.metadata["derived"] for f in _fields() if f.metadata["derived"]}


def plant_step() -> tuple[str, ...]:
    """The plant-step signals but ``t_plant``, without their ``_plant`` suffix."""
    return tuple(
        f.name.removesuffix("_plant")
        for f in _fields()
        if f.metadata["rate"] == "plant" and f.name != "t_plant"
    )


def trace_names() -> dict[str, str]:
    """``{signal: trace name}`` of a campaign trial's trace (``TrialRecord.trace``)."""
    return {f.name: f.metadata["trace"] for f in _fields() if f.metadata["trace"]}
