"""``drake-contact bench hardware``: the two sides in two processes over UDP multicast, as on a
robot: the robot side (``drake-contact hardware sim``, paced at real time) in a child process,
the controller side here; the loop's timing (statuses missed, status-to-command latency) over
the task."""

from __future__ import annotations

import contextlib
import dataclasses
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from drake_contact.bench.timing import write_bench

#: A multicast URL of the benchmark's own (hardware_sim's example, one port up), time to live 0:
#: the messages stay on this host.
BENCH_LCM_URL = "udpm://239.241.129.92:20186?ttl=0"


def multicast_works(url: str = BENCH_LCM_URL, timeout_ms: int = 200) -> bool:
    """Whether a message published on ``url`` comes back to this process (a multicast route):
    without one, ``DrakeLcm`` warns and receives nothing."""
    from pydrake.lcm import DrakeLcm

    with lcm_allowed():
        lcm = DrakeLcm(url)
    got = []
    lcm.Subscribe("DRAKE_CONTACT_PROBE", got.append)
    lcm.Publish("DRAKE_CONTACT_PROBE", b"probe")
    deadline = time.monotonic() + timeout_ms * 1e-3
    while not got and time.monotonic() < deadline:
        lcm.HandleSubscriptions(10)
    return bool(got)


@contextlib.contextmanager
def lcm_allowed():
    """``DRAKE_ALLOW_NETWORK`` with ``lcm`` while inside (a ``udpm://`` bus is refused without)."""
    old = os.environ.get("DRAKE_ALLOW_NETWORK")
    os.environ.update(lcm_environment())
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("DRAKE_ALLOW_NETWORK", None)
        else:
            os.environ["DRAKE_ALLOW_NETWORK"] = old


def lcm_environment() -> dict:
    """The environment of a process that speaks LCM over UDP: ``DRAKE_ALLOW_NETWORK`` with
    ``lcm`` added when it restricts the network."""
    env = dict(os.environ)
    allowed = env.get("DRAKE_ALLOW_NETWORK")
    if allowed and "lcm" not in allowed.split(":"):
        env["DRAKE_ALLOW_NETWORK"] = ":".join(
            [c for c in allowed.split(":") if c != "none"] + ["lcm"]
        )
    return env


def RunTwoProcesses(
    name: str, overrides=(), *, url: str = BENCH_LCM_URL, timeout: float = 60.0, robot_output=None
):
    """The robot side of ``name`` in a child process (its logs written to ``robot_output``, a
    folder, when given) and its controller side here, over ``url``; returns
    ``(HardwareRunRecord, logs, robot side's return code)``."""
    from drake_contact.hardware.run import RunControllerSide
    from drake_contact.scenario import load_setup

    overrides = [*overrides, f'lcm_buses={{default: {{lcm_url: "{url}"}}}}']
    setup = load_setup(name, overrides=overrides)
    with tempfile.TemporaryDirectory() as tmp, lcm_allowed():
        out = str(robot_output) if robot_output is not None else tmp
        command = [sys.executable, "-m", "drake_contact.cli", "hardware", "sim", name,
                   "--output-dir", out]  # fmt: skip
        for text in overrides:
            command += ["--set", text]
        robot = subprocess.Popen(
            command, env=lcm_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE
        )
        try:
            record, logs, _ = RunControllerSide(setup, timeout=timeout)
        finally:
            try:
                robot.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                robot.kill()
                robot.wait()
    return record, logs, robot.returncode


def bench_hardware(
    name: str = "leave",
    *,
    duration: float = 10.0,
    priority: int | None = None,
    output_dir: Path | None = None,
) -> dict:
    """The loop over a ``duration`` s task in two processes (the controller's statuses missed and
    its status-to-command latency); the status timeout is raised to 1 s (the robot side is a
    simulation that may fall behind real time on a busy machine, a real driver does not)."""
    from drake_contact.hardware.scheduling import usable_cpus

    overrides = [f"duration={duration}", "hardware.safety.status_timeout_periods=200"]
    # Each side on a CPU of its own, as a lab runs its controller beside the driver.
    cpus = usable_cpus()
    pinned = {"robot_cpu": cpus[0], "controller_cpu": cpus[-1]} if len(cpus) >= 2 else {}
    overrides += [f"hardware.{k}={v}" for k, v in pinned.items()]
    if priority is not None:
        overrides.append(f"hardware.controller_priority={priority}")
    start = time.perf_counter()
    record, _, code = RunTwoProcesses(name, overrides)
    loop = dataclasses.asdict(record.loop)
    result = {
        "scenario": name, "duration": duration, "wall_time": time.perf_counter() - start,
        "robot_side_exit": code, "load_average": os.getloadavg()[0],
        "robot_cpu": pinned.get("robot_cpu"), "controller_cpu": pinned.get("controller_cpu"),
        "controller_priority": priority, **loop,
        "impacts": record.metrics.impacts, "pre_contact_velocity": record.metrics.pre_contact_velocity,
        "liftoff_error": record.metrics.liftoff_error,
    }  # fmt: skip
    write_bench(result, output_dir)
    return result


def print_hardware(result: dict) -> None:
    ms = {
        k: None if result[k] is None else result[k] * 1e3
        for k in ("latency_median", "latency_p95", "latency_max")
    }
    print(
        f"hardware ({result['scenario']}, {result['duration']:g} s task, two processes over UDP "
        f"multicast, load {result['load_average']:.2f}; robot side on CPU "
        f"{result['robot_cpu']}, controller on CPU {result['controller_cpu']}, priority "
        f"{result['controller_priority'] or 'default'}): {result['statuses']} statuses, "
        f"{result['statuses_missed']} missed, {result['statuses_stale']} stale; status-to-command "
        f"median {ms['latency_median']:.3f} ms, p95 {ms['latency_p95']:.3f} ms, max "
        f"{ms['latency_max']:.3f} ms; ended: {result['end_reason']}"
    )
