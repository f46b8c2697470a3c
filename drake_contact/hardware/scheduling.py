"""Where and how a hardware command's process runs (``hardware.controller_cpu``,
``controller_priority``, ``robot_cpu``): pinned to a CPU and, for the controller, at a real-time
priority, so a step that answers a status is neither moved between CPUs nor made to wait behind
the robot side; and what exists when the run starts kept out of the garbage collector's passes
(a full pass over the plants and diagrams takes longer than a period). Applied around a run and
undone after it (``Scheduled``)."""

from __future__ import annotations

import contextlib
import gc
import os

from drake_contact import checks as _v


def usable_cpus() -> list[int]:
    """The CPUs this process may run on."""
    return sorted(os.sched_getaffinity(0))


def check_cpu(name: str, cpu) -> None:
    """ValueError naming ``name`` when ``cpu`` is set and not a CPU this process may use."""
    if cpu is None:
        return
    cpus = usable_cpus()
    if cpu not in cpus:
        _v.fail(name, cpu, f"one of this machine's usable CPUs {cpus}, or null")


@contextlib.contextmanager
def Scheduled(*, cpu=None, cpu_name="hardware.controller_cpu", priority=None,
              priority_name="hardware.controller_priority"):  # fmt: skip
    """This process pinned to ``cpu`` and at SCHED_FIFO ``priority`` (either None: left as it
    is), what exists frozen out of the collector's passes (``gc.freeze``), for the block, then
    all put back. Raises ValueError naming the field for a CPU it may not
    use, or a priority it has not the right to set, before the block runs."""
    check_cpu(cpu_name, cpu)
    affinity = os.sched_getaffinity(0)
    policy, param = os.sched_getscheduler(0), os.sched_getparam(0)
    if cpu is not None:
        os.sched_setaffinity(0, {cpu})
    try:
        if priority is not None:
            try:
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
            except PermissionError:
                _v.fail(
                    priority_name, priority,
                    "null here: this process has not the right to set a real-time priority "
                    "(run it as root or with CAP_SYS_NICE)",
                )  # fmt: skip
        gc.collect()
        gc.freeze()
        try:
            yield
        finally:
            gc.unfreeze()
    finally:
        if priority is not None:
            with contextlib.suppress(PermissionError):
                os.sched_setscheduler(0, policy, param)
        os.sched_setaffinity(0, affinity)
