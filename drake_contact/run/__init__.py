"""Running a ``Setup``: simulate its station (``simulate``), read its logs (``logs``), end it when
its task has ended (``ending``). A run against its refinement is a study
(``studies.convergence``)."""

from drake_contact.run.logs import add_surface_kinematics, collect_logs, plant_step_logs
from drake_contact.run.simulate import (
    RunModes,
    RunResult,
    RunScenario,
    paper_law,
    without_modulation,
    write_result,
)

__all__ = [
    "RunModes",
    "RunResult",
    "RunScenario",
    "add_surface_kinematics",
    "collect_logs",
    "paper_law",
    "plant_step_logs",
    "without_modulation",
    "write_result",
]
