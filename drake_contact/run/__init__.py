"""Running a ``Setup``: simulate its station (``simulate``), read its logs (``logs``), check its
convergence (``convergence``)."""

from drake_contact.run.convergence import (
    CONVERGENCE_METRICS,
    CheckConvergence,
    convergence_report,
    refined,
)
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
    "CONVERGENCE_METRICS",
    "CheckConvergence",
    "RunModes",
    "RunResult",
    "RunScenario",
    "add_surface_kinematics",
    "collect_logs",
    "convergence_report",
    "paper_law",
    "plant_step_logs",
    "refined",
    "without_modulation",
    "write_result",
]
