"""The handler of ``drake-contact hardware``: the controller's robot side or controller side over
LCM."""

from __future__ import annotations

from pathlib import Path

from drake_contact.cli.arguments import CliError, claim
from drake_contact.cli.runs import summary_line


def hardware_command(args) -> int:
    from drake_contact.hardware.run import (
        RunControllerSide,
        RunRobotSide,
        check_hardware,
        robot_logs,
    )
    from drake_contact.outputs.hardware_results import write_controller_run, write_robot_run
    from drake_contact.scenario import load_setup

    overrides = list(args.set or [])
    if getattr(args, "force", None):
        overrides.append(f"hardware.force={args.force}")
    if getattr(args, "approach", False):
        overrides.append("hardware.safety.approach=true")
    setup = load_setup(args.scenario, args.scenario_file, overrides)
    drivers = check_hardware(setup)
    name = setup.scenario.name
    if args.side == "sim":
        out = Path(args.output_dir or Path("out") / f"hardware_sim_{name}")
        claim(args, "hardware_sim", out, setup.scenario, create=False)
        robot, context = RunRobotSide(setup, until=args.duration)
        claim(args, "hardware_sim", out, setup.scenario)
        write_robot_run(robot_logs(robot, context, setup), setup, drivers, out)
        print(f"robot side of {name}: simulated {context.get_time():.3f} s")
    else:
        from drake_contact.hardware.safety import StartRefusedError

        out = Path(args.output_dir or Path("out") / f"hardware_{name}")
        claim(args, "hardware", out, setup.scenario, create=False)
        try:
            record, logs, loop = RunControllerSide(setup, timeout=args.timeout)
        except StartRefusedError as error:
            raise CliError(str(error)) from None
        claim(args, "hardware", out, setup.scenario)
        write_controller_run(record, logs, setup, drivers, out)
        if record.metrics.impacts is not None:
            print(summary_line(record.metrics))
        lp = record.loop
        latency = (
            "n/a"
            if lp.latency_p95 is None
            else f"{lp.latency_median * 1e3:.3g}/{lp.latency_p95 * 1e3:.3g}/{lp.latency_max * 1e3:.3g} ms"
        )
        print(
            f"loop: {lp.statuses} statuses ({lp.statuses_missed} missed, {lp.statuses_stale} stale), "
            f"status-to-command median/p95/max {latency}, step bound {lp.step_limited}, "
            f"torque bound {lp.torque_limited}; ended: {lp.end_reason}"
            + (f" ({lp.message})" if lp.message else "")
        )
    print(f"wrote {out}/")
    return 0
