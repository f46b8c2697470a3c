"""What the hardware commands write: the controller side's ``metrics.json`` (a
``HardwareRunRecord``), ``logs.npz`` and ``scenario.yaml``; the robot side's ``robot_logs.npz``
and ``scenario.yaml``, each written whole (``outputs.files``) into the folder the command
claimed."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from drake_contact.outputs.files import save_npz, write_json


def _dump_scenario(setup, drivers, output_dir: Path) -> None:
    from drake_contact.scenario import dump_scenario

    # Written beside the run: the drivers it used (the station's own when the scenario names none).
    scenario = dataclasses.replace(setup.scenario, model_drivers=dict(drivers))
    dump_scenario(scenario, output_dir / "scenario.yaml")


def write_controller_run(record, logs: dict, setup, drivers, output_dir: Path) -> None:
    """``metrics.json``, ``logs.npz`` and ``scenario.yaml`` of a controller side's run."""
    write_json(output_dir / "metrics.json", dataclasses.asdict(record))
    save_npz(output_dir / "logs.npz", **{k: np.asarray(v) for k, v in logs.items()})
    _dump_scenario(setup, drivers, output_dir)


def write_robot_run(logs: dict, setup, drivers, output_dir: Path) -> None:
    """``robot_logs.npz`` (the plant-step truth) and ``scenario.yaml`` of a robot side's run."""
    save_npz(output_dir / "robot_logs.npz", **logs)
    _dump_scenario(setup, drivers, output_dir)
