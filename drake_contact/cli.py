"""The ``drake-contact`` command."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from drake_contact import __version__, registry


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


def _bench(args) -> int:
    _at_least("dim", args.dim, 2)
    _at_least("repeats", args.repeats, 1)
    _at_least("workers", args.workers, 1)
    if args.trials is not None:
        _at_least("trials", args.trials, 1)
    out = _claim(args, "bench", Path(args.output_dir)) if args.output_dir else None
    if args.what == "law":
        from drake_contact.bench.law import bench_law, print_law

        print_law(bench_law(dim=args.dim, output_dir=out))
    elif args.what == "campaign":
        from drake_contact.bench.campaign import (
            bench_assess,
            bench_campaign,
            print_assess,
            print_campaign,
        )

        if args.speedup:
            trials = 8 if args.trials is None else args.trials
            print_campaign(bench_campaign(args.scenario or "leave", trials, output_dir=out))
        else:
            trials = 30 if args.trials is None else args.trials
            result = bench_assess(args.scenario or "leave", trials, args.workers, output_dir=out)
            print_assess(result)
    elif args.what == "hardware":
        from drake_contact.bench.hardware import bench_hardware, print_hardware

        print_hardware(
            bench_hardware(
                args.scenario or "leave",
                duration=10.0 if args.duration is None else args.duration,
                output_dir=out,
            )
        )
    elif args.what == "scale":
        from drake_contact.bench.scale import bench_scale, print_scale

        duration = 0.2 if args.duration is None else args.duration
        if not duration > 0.0:
            raise CliError(f"--duration = {duration!r} is invalid: allowed a number > 0 (s)")
        trials = 1000 if args.trials is None else args.trials
        print_scale(
            bench_scale(args.scenario or "planar", trials, args.workers, duration, output_dir=out)
        )
    elif args.what == "station":
        from drake_contact.bench.station import bench_station, print_station

        result = bench_station(
            args.scenario or "leave", args.set or [], repeats=args.repeats, output_dir=out
        )
        print_station(result)
    return 0


def _hardware(args) -> int:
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
        _claim(args, "hardware_sim", out, setup.scenario, create=False)
        robot, context = RunRobotSide(setup, until=args.duration)
        _claim(args, "hardware_sim", out, setup.scenario)
        write_robot_run(robot_logs(robot, context, setup), setup, drivers, out)
        print(f"robot side of {name}: simulated {context.get_time():.3f} s")
    else:
        from drake_contact.hardware.safety import StartRefusedError

        out = Path(args.output_dir or Path("out") / f"hardware_{name}")
        _claim(args, "hardware", out, setup.scenario, create=False)
        try:
            record, logs, loop = RunControllerSide(setup, timeout=args.timeout)
        except StartRefusedError as error:
            raise CliError(str(error)) from None
        _claim(args, "hardware", out, setup.scenario)
        write_controller_run(record, logs, setup, drivers, out)
        if record.metrics.impacts is not None:
            print(_summary_line(record.metrics))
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


def _summary_line(metrics) -> str:
    """One run's ``RunMetrics`` in a line: its case's label, then the metrics whose field says
    how the line shows it (``records.line_formats``)."""
    from drake_contact.metrics.records import line_formats

    cells = [f"{registry.case_label(metrics.law):>9}:"]
    for key, form in line_formats().items():
        value = getattr(metrics, key)
        if value is None:
            cells.append(f"{key}=null")
        elif isinstance(value, bool):
            cells.append(f"{key}={str(value).lower()}")
        else:
            cells.append(f"{key}={form.format(value)}")
    return "  ".join(cells)


def _run(args) -> int:
    import dataclasses

    from drake_contact.outputs.files import write_json
    from drake_contact.outputs.run_plots import save_comparison_plots, save_run_plots
    from drake_contact.run import RunScenario, without_modulation, write_result
    from drake_contact.scenario import load_setup

    # Resolved once: the law's case runs this Setup; the baseline is the same scenario, law off.
    setup = load_setup(args.scenario, args.scenario_file, args.set or [])
    if args.paper_law:
        from drake_contact.run import paper_law

        setup = paper_law(setup)
    scenario = setup.scenario
    if args.no_modulation and args.compare:
        raise CliError("--no-modulation and --compare exclude each other: --compare runs both")
    out = Path(args.output_dir or Path("out") / scenario.name)
    _claim(args, "run", out, scenario, create=False)
    baseline = without_modulation(setup, args.baseline)
    cases = [setup, baseline] if args.compare else [baseline if args.no_modulation else setup]
    meshcat = _meshcat() if args.html else None
    results = []
    for i, case in enumerate(cases):
        result = RunScenario(case, meshcat=meshcat, recording=meshcat is not None)
        if i == 0:
            _claim(args, "run", out, scenario)
        where = out / result.setup.case if args.compare else out
        write_result(result, where)
        save_run_plots(result, where)
        if meshcat is not None:
            from drake_contact.outputs.replay import WriteReplay

            WriteReplay(meshcat, result, where / "replay.html")
        results.append(result)
        print(_summary_line(result.metrics))
    if args.check_convergence:
        from drake_contact.studies.convergence import convergence_report, refined, report_json

        for result in results:
            where = out / result.setup.case if args.compare else out
            fine = RunScenario(refined(result.setup))
            report = convergence_report(result.metrics, fine.metrics)
            write_json(where / "convergence.json", report_json(report))
            print(f"convergence ({result.setup.case}): time step / 2, resolution / 2")
            for key, row in report.items():
                change = row.relative_change
                text = "n/a" if change is None else f"{100 * change:.2f} %"
                print(f"  {key:>24}: {row.base} -> {row.refined}  ({text})")
    if args.compare:
        save_comparison_plots(results[0], results[1], out)
        both = {r.setup.case: dataclasses.asdict(r.metrics) for r in results}
        write_json(out / "comparison.json", both)
    print(f"wrote {out}/")
    return 0


def _forces(args) -> int:
    from drake_contact.studies.forces import forces_markdown, sweep_forces, write_forces

    values = _floats("forces", args.forces)
    if not values:
        raise CliError(f"--forces = {args.forces!r} is invalid: allowed one or more numbers")
    out = Path(args.output_dir or Path("out") / "forces")
    _claim(args, "forces", out, create=False)
    runs = sweep_forces(
        args.scenario, values, overrides=args.set or [], before=lambda: _claim(args, "forces", out)
    )
    write_forces(runs, out)
    print(forces_markdown(runs), end="")
    print(f"wrote {out}/")
    return 0


def _assess(args) -> int:
    from drake_contact.outputs.campaign_plots import save_campaign_plots
    from drake_contact.outputs.tables import write_assessment
    from drake_contact.scenario import load_setup
    from drake_contact.studies.campaign import RunCampaign

    setup = load_setup(args.scenario, args.scenario_file, args.set or [])
    scenario = setup.scenario
    _check_replays(args.replays)
    out = Path(args.output_dir or Path("out") / f"assess_{scenario.name}")
    _claim(args, "campaign", out, scenario, resume=args.resume, create=False)
    records = RunCampaign(
        setup,
        trials=args.trials,
        output_dir=out,
        seed=args.seed,
        workers=args.workers,
        baseline=args.baseline,
        resume=args.resume,
        dask_address=args.dask,
        overrides=args.set or [],
        overwrite=args.overwrite,
    )
    summary = write_assessment(records, scenario, out)
    save_campaign_plots(records, scenario, out)
    for case, s in summary.items():
        frac = "n/a" if s.stable_fraction is None else f"{s.stable_fraction:.2f}"
        print(f"{case:>9}: N={s.trials} failures={s.failures} stable fraction={frac}")
    print((out / "table.md").read_text())
    _write_report(args, out, records)
    print(f"wrote {out}/")
    return 0


def _check_replays(n) -> None:
    if n < 0:
        raise CliError(f"--replays = {n} is invalid: allowed a whole number >= 0")


def _write_report(args, out: Path, records) -> None:
    """``command.txt``, the replays of the ``--replays`` worst trials and ``report.html``."""
    import shlex

    from drake_contact.outputs.files import write_text
    from drake_contact.outputs.report import WriteTrialReplays, write_report

    argv = getattr(args, "argv", None)
    if argv is not None:
        write_text(out / "command.txt", "drake-contact " + shlex.join(argv) + "\n")
    WriteTrialReplays(out, records, args.replays)
    print(f"report: {write_report(out, records)}")


def _claim(args, kind: str, out: Path, scenario=None, resume=False, create=True) -> Path:
    """``--output-dir`` for this command (``outputs.files.claim_folder``): checked before any
    simulation (``create=False``), claimed when the command writes."""
    from drake_contact.outputs.files import claim_folder

    return claim_folder(
        out, kind, resume=resume, overwrite=getattr(args, "overwrite", False),
        scenario=getattr(scenario, "name", None), create=create,
    )  # fmt: skip


def _as_flags(message: str, flags: dict) -> str:
    """A message of the API's names given with the CLI flags the user wrote."""
    for name, flag in flags.items():
        if message.startswith(name + " "):
            return flag + message[len(name) :]
    return message


def _whole_numbers(name, text, count=None):
    values = _floats(name, text)
    if any(v != int(v) or v < 1 for v in values) or (count and len(values) != count):
        shown = f"{count} " if count else ""
        raise CliError(
            f"--{name} = {text!r} is invalid: allowed {shown}comma-separated whole numbers >= 1"
        )
    return [int(v) for v in values]


def _floats(name, text):
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise CliError(f"--{name} = {text!r} is invalid: allowed comma-separated numbers") from None


def _design(args) -> int:
    from drake_contact.law.force_design import design_force_row
    from drake_contact.scenario import load_setup
    from drake_contact.scenario.derive import force_design_request, underived_force_row

    setup = load_setup(args.scenario, args.scenario_file, args.set or [])
    scenario = setup.scenario
    if scenario.modulation.contact_force <= 0.0:
        raise CliError(f"scenario {scenario.name!r} holds no force (modulation.contact_force = 0)")
    if scenario.force_design is None:
        raise CliError(
            f"scenario {scenario.name!r} has no force_design block: its gains are as written"
        )
    from drake_contact import registry

    press_curve = registry.station(scenario.station).press_curve
    req = force_design_request(underived_force_row(scenario), press_curve)
    border = None
    if args.border:
        from drake_contact.law.force_design import border_markdown, design_border

        axes = {}
        for flag, text in (
            ("border-delays", args.border_delays),
            ("border-noises", args.border_noises),
        ):
            axes[flag] = _floats(flag, text)
            if not axes[flag]:
                raise CliError(f"--{flag} = {text!r} is invalid: allowed one or more numbers")
        try:
            border = design_border(req, axes["border-delays"], axes["border-noises"])
        except ValueError as error:
            flags = {"border.delays": "--border-delays", "border.noises": "--border-noises"}
            raise CliError(_as_flags(str(error), flags)) from None
    for line in design_force_row(req).lines(req):
        print(line)
    if border is not None:
        print()
        print(border_markdown(border, req), end="")
    return 0


def _robustness(args) -> int:
    from drake_contact.outputs.files import write_json, write_text
    from drake_contact.outputs.robustness_plots import save_robustness_plots
    from drake_contact.scenario import load_setup
    from drake_contact.studies.robustness import (
        RobustnessGrid,
        RunRobustness,
        robustness_markdown,
    )

    setup = load_setup(args.scenario, args.scenario_file, args.set or [])
    sensors = None
    if args.sensor:
        sensors = []
        for text in args.sensor.split(","):
            pair = _floats("sensor", text.replace(":", ","))
            if len(pair) != 2:
                raise CliError(f"--sensor = {args.sensor!r} is invalid: allowed NOISE:DELAY pairs")
            sensors.append(pair)
    sensor = "--sensor" if sensors is not None else None
    flags = {
        "robustness.modulus": "--modulus", "robustness.dissipation": "--dissipation",
        "robustness.solver": "--solver", "robustness.force_noise": sensor or "--noise",
        "robustness.force_delay": sensor or "--delay", "robustness.sensors": "--sensor",
        "robustness.forces": "--forces", "seed": "--seed", "workers": "--workers",
        "dask_address": "--dask",
    }  # fmt: skip
    out = Path(args.output_dir or Path("out") / f"robustness_{setup.scenario.name}")
    _claim(args, "robustness", out, setup.scenario, resume=args.resume, create=False)
    try:
        grid = RobustnessGrid(
            modulus=_floats("modulus", args.modulus),
            dissipation=_floats("dissipation", args.dissipation),
            solver=[s for s in args.solver.split(",") if s],
            force_noise=_floats("noise", args.noise),
            force_delay=_floats("delay", args.delay),
            sensors=sensors,
            forces=_floats("forces", args.forces),
        )
        result = RunRobustness(
            setup, grid, out, seed=args.seed, workers=args.workers, resume=args.resume,
            dask_address=args.dask, overwrite=args.overwrite,
        )  # fmt: skip
    except ValueError as error:
        raise CliError(_as_flags(str(error), flags)) from None
    write_json(out / "robustness.json", result)
    write_text(out / "table.md", robustness_markdown(result))
    save_robustness_plots(result, out)
    print(
        f"{result['scenario']}: {result['held']} of {result['total']} cells held, "
        f"{result['refused']} refused before simulating"
    )
    print(f"wrote {out}/")
    return 0


def _map(args) -> int:
    from drake_contact.outputs.campaign_plots import save_map_plots
    from drake_contact.scenario import load_setup
    from drake_contact.studies.maps import MapGrid, RunStabilityMap

    setup = load_setup(args.scenario, args.scenario_file, args.set or [])
    scenario = setup.scenario
    try:
        grid = MapGrid(
            dissipation=_floats("dissipation", args.dissipation),
            delta=_floats("delta", args.delta),
            time_scale=_floats("time-scale", args.time_scale),
        )
    except ValueError as error:
        flags = {
            f"map.{k}": f"--{k.replace('_', '-')}" for k in ("dissipation", "delta", "time_scale")
        }
        raise CliError(_as_flags(str(error), flags)) from None
    _at_least("trials-per-cell", args.trials_per_cell, 1)
    _check_replays(args.replays)
    out = Path(args.output_dir or Path("out") / f"map_{scenario.name}")
    _claim(args, "map", out, scenario, resume=args.resume, create=False)
    result = RunStabilityMap(
        setup, grid, out, baseline=args.baseline, trials_per_cell=args.trials_per_cell,
        seed=args.seed, workers=args.workers, resume=args.resume, dask_address=args.dask,
        overwrite=args.overwrite,
    )  # fmt: skip
    save_map_plots(result, out)
    for cell in result.cells:
        m, b = cell.cases[registry.LAW], cell.cases[result.baseline]
        print(
            f"d={cell.dissipation:<6g} delta={cell.delta:<7g} c={cell.time_scale:<5g} "
            f"COR={cell.cor if cell.cor is None else round(cell.cor, 3)} "
            f"(at |delta|: {cell.cor_at_delta:.3f})  "
            f"stable: law {m['stable_fraction']} (touched {m['touched_fraction']}) / "
            f"{result.baseline} {b['stable_fraction']}"
        )
    from drake_contact.metrics.records import read_records

    _write_report(args, out, read_records(out / "trials.jsonl"))
    print(f"wrote {out}/")
    return 0


def _reach(args) -> int:

    from drake_contact.outputs.files import write_json
    from drake_contact.outputs.reach_plot import save_reach_plot
    from drake_contact.scenario import load_setup
    from drake_contact.studies.reach import DeriveLimits, ReachabilityMap, TaskChecker

    setup = load_setup(args.scenario, args.scenario_file, args.set or [])
    scenario = setup.scenario
    grid = _whole_numbers("grid", args.grid, count=3)
    out = Path(args.output_dir or Path("out") / f"reach_{scenario.name}")
    _claim(args, "reach", out, scenario, create=False)
    checker = TaskChecker(setup, joint_margin=args.joint_margin)
    result = ReachabilityMap(setup, grid, checker=checker, keep_postures=True)
    if result.postures:
        result.limits = DeriveLimits(checker, result.postures)
    _claim(args, "reach", out, scenario)
    write_json(out / "reach.json", result.as_json())
    save_reach_plot(result, out / "reach.png")
    print(
        f"{scenario.name}: the whole task from {result.share:.3f} of the start box "
        f"{result.centre} +- {result.half_widths} ({len(result.points)} starts); "
        f"failures {result.failures or 'none'}"
    )
    for key, lim in (result.limits or {}).items():
        print(
            f"  {key:>12}: vn_max={lim['vn_max']:.4g} m/s an_max={lim['an_max']:.4g} m/s^2 "
            f"-> rho={lim['rho']:.4g} m omega={lim['omega']:.4g} 1/s"
        )
    print(f"wrote {out}/")
    return 0


def _restitution(args) -> int:
    import math

    from drake_contact.scenario import (
        CONTACT_PRESETS,
        ContactConfig,
        default_plant_config,
        resolve_contact,
        validate_plant,
    )
    from drake_contact.studies.restitution import MeasureRestitution

    if not (math.isfinite(args.speed) and args.speed > 0.0):
        raise CliError(f"--speed = {args.speed!r} is invalid: allowed a finite number > 0 (m/s)")
    if args.preset is not None and args.preset not in CONTACT_PRESETS:
        raise CliError(
            f"--preset = {args.preset!r} is invalid: allowed one of {', '.join(CONTACT_PRESETS)}"
        )
    presets = [args.preset] if args.preset else list(CONTACT_PRESETS)
    plant = default_plant_config()
    plant.time_step = args.time_step
    plant.discrete_contact_approximation = args.approximation
    for preset in presets:
        try:
            validate_plant(plant, contact=resolve_contact(ContactConfig(preset=preset)))
        except ValueError as error:
            flag = {"plant.time_step": "--time-step",
                    "plant.discrete_contact_approximation": "--approximation"}  # fmt: skip
            raise CliError(_as_flags(str(error), flag)) from None
    print(
        f"free drop of contact_tool at {args.speed} m/s, time step {args.time_step} s, "
        f"{args.approximation}"
    )
    for preset in presets:
        r = MeasureRestitution(ContactConfig(preset=preset), plant, args.speed)
        print(
            f"  {preset:>8}: COR = {r.cor:.3f}  contact {r.contact_duration * 1e3:.1f} ms  "
            f"peak force {r.peak_force:.1f} N"
        )
    return 0


def _meshcat():
    from pydrake.geometry import StartMeshcat

    return StartMeshcat()


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())}\n")


def _add_hardware_parser(sub) -> None:
    """``drake-contact hardware sim|control NAME``."""
    hardware = sub.add_parser(
        "hardware", help="the controller on a robot over LCM: its robot side or its controller side"
    )
    hardware.add_argument(
        "side", choices=["sim", "control"],
        help="sim: the simulated robot and its driver; control: the controller side",
    )  # fmt: skip
    hardware.add_argument("scenario", help="a named scenario on the iiwa (leave, stop, ...)")
    hardware.add_argument(
        "--force", choices=["channel", "torque_external"], default=None,
        help="control: the wrist force from the F/T channel (default) or the status's external torques",
    )  # fmt: skip
    hardware.add_argument(
        "--approach", action="store_true",
        help="control: approach a start off the scenario's at hardware.safety.approach_speed",
    )  # fmt: skip
    hardware.add_argument(
        "--duration", type=float, default=None,
        help="sim: seconds to simulate (default: the start guard, the task and 1 s)",
    )  # fmt: skip
    hardware.add_argument(
        "--timeout", type=float, default=10.0, help="control: seconds to wait for a first status"
    )
    hardware.add_argument("--output-dir", default=None)
    _overwrite(hardware)
    hardware.add_argument("--scenario-file", default=None)
    hardware.add_argument("--set", action="append", metavar="KEY=VALUE")
    hardware.set_defaults(handler=_hardware)


def _overwrite(parser) -> None:
    parser.add_argument(
        "--overwrite", action="store_true",
        help="replace the results of the same kind that --output-dir holds (without it a "
        "command writes only into an empty folder)",
    )  # fmt: skip


def _at_least(name: str, value, low, kind="a whole number"):
    """A CLI argument's range check, naming its flag."""
    if not value >= low:
        raise CliError(f"--{name} = {value!r} is invalid: allowed {kind} >= {low}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="drake-contact",
        description="Stable non-contact/contact transitions with modulated dynamical systems.",
    )
    parser.add_argument("--version", action="version", version=f"drake-contact {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _add_run_parser(sub)
    _add_forces_parser(sub)
    _add_assess_parser(sub)
    _add_design_parser(sub)
    _add_robustness_parser(sub)
    _add_map_parser(sub)
    _add_reach_parser(sub)
    _add_restitution_parser(sub)
    _add_hardware_parser(sub)
    _add_bench_parser(sub)
    return parser


def _add_run_parser(sub) -> None:
    run = sub.add_parser("run", help="simulate one scenario and analyse its impacts")
    run.add_argument("scenario", help="a named scenario (planar, leave, stop, ...)")
    run.add_argument("--no-modulation", action="store_true", help="run the baseline (M = I) only")
    run.add_argument("--compare", action="store_true", help="the law and its baseline side by side")
    run.add_argument(
        "--baseline", choices=registry.baseline_names(), default="identity",
        help="what runs without the law: M = I, or a uniform speed cap near the surface",
    )  # fmt: skip
    run.add_argument("--scenario-file", default=None, help="a YAML file whose fields override")
    run.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a field, e.g. modulation.omega=5, contact.preset=damped, "
        "plant.time_step=0.0005 (Drake's MultibodyPlantConfig), gravity=[0,0,-9.8]",
    )
    run.add_argument("--output-dir", default=None, help="where to write (default out/<scenario>)")
    _overwrite(run)
    run.add_argument("--html", action="store_true", help="also write replay.html (Meshcat)")
    run.add_argument(
        "--paper-law", action="store_true",
        help="the paper's law exactly: every extension beyond it off (run.paper_law)",
    )  # fmt: skip
    run.add_argument(
        "--check-convergence", action="store_true",
        help="rerun with the plant step halved and the contact mesh refined; report the changes",
    )  # fmt: skip
    run.set_defaults(handler=_run)


def _add_forces_parser(sub) -> None:
    forces = sub.add_parser("forces", help="the held contact at several preloads")
    forces.add_argument("scenario", nargs="+", help="named scenarios (leave, stop, fender, ...)")
    forces.add_argument(
        "--forces", default="0.5,2,5", help="modulation.contact_force values, N (default 0.5,2,5)"
    )
    forces.add_argument("--set", action="append", metavar="KEY=VALUE")
    forces.add_argument("--output-dir", default=None, help="default out/forces")
    _overwrite(forces)
    forces.set_defaults(handler=_forces)


def _add_assess_parser(sub) -> None:
    assess = sub.add_parser("assess", help="a randomised campaign (Tables I and II)")
    assess.add_argument("scenario")
    assess.add_argument("--trials", type=int, default=30, help="number of trials (default 30)")
    assess.add_argument("--seed", type=int, default=0, help="campaign seed (default 0)")
    assess.add_argument("--workers", type=int, default=1, help="local worker processes")
    assess.add_argument(
        "--baseline", choices=registry.baseline_names(), default=None, help="paired baseline"
    )
    assess.add_argument("--output-dir", default=None, help="default out/assess_<scenario>")
    assess.add_argument("--resume", action="store_true", help="run only the missing trials")
    _overwrite(assess)
    assess.add_argument("--dask", default=None, metavar="ADDRESS", help="a Dask scheduler")
    assess.add_argument(
        "--replays", type=int, default=0, metavar="N",
        help="write replays of the N worst trials of the law (linked from report.html)",
    )  # fmt: skip
    assess.add_argument("--scenario-file", default=None)
    assess.add_argument("--set", action="append", metavar="KEY=VALUE")
    assess.set_defaults(handler=_assess)


def _add_design_parser(sub) -> None:
    design = sub.add_parser(
        "design", help="the force row a scenario's force_design derives, and its margins"
    )
    design.add_argument("scenario")
    design.add_argument(
        "--border", action="store_true", help="where the design stops: a table over delay and noise"
    )
    design.add_argument("--border-delays", default="0,0.005,0.01,0.015,0.02,0.03,0.04")
    design.add_argument("--border-noises", default="0,0.05,0.1,0.2,0.5")
    design.add_argument("--scenario-file", default=None)
    design.add_argument("--set", action="append", metavar="KEY=VALUE")
    design.set_defaults(handler=_design)


def _add_robustness_parser(sub) -> None:
    rob = sub.add_parser(
        "robustness", help="the held contact over tool tips, dissipation, solvers and sensors"
    )
    rob.add_argument("scenario")
    rob.add_argument("--modulus", default="1e7,1e8,1e9", help="hydroelastic moduli, Pa")
    rob.add_argument("--dissipation", default="0,50", help="Hunt-Crossley dissipations, s/m")
    rob.add_argument("--solver", default="lagged", help="discrete contact approximations")
    rob.add_argument("--noise", default="0", help="F/T noise values, N (with --delay: a product)")
    rob.add_argument("--delay", default="0", help="F/T delays, s")
    rob.add_argument("--sensor", default=None, help="NOISE:DELAY pairs instead of the product")
    rob.add_argument("--forces", default="0.5,2,5", help="modulation.contact_force values, N")
    rob.add_argument("--seed", type=int, default=0)
    rob.add_argument("--workers", type=int, default=1)
    rob.add_argument("--output-dir", default=None, help="default out/robustness_<scenario>")
    rob.add_argument("--resume", action="store_true")
    _overwrite(rob)
    rob.add_argument("--dask", default=None, metavar="ADDRESS")
    rob.add_argument("--scenario-file", default=None)
    rob.add_argument("--set", action="append", metavar="KEY=VALUE")
    rob.set_defaults(handler=_robustness)


def _add_map_parser(sub) -> None:
    smap = sub.add_parser("map", help="a stability map over restitution, delta and entry speed")
    smap.add_argument("scenario")
    smap.add_argument("--dissipation", default="0,5,20", help="contact dissipation values")
    smap.add_argument(
        "--delta", default="-0.01,-0.02,-0.05", help="delta values, m/s (write --delta=-0.01,...)"
    )
    smap.add_argument("--time-scale", default="0.5,1,1.5", help="nominal DS time scales c")
    smap.add_argument("--trials-per-cell", type=int, default=1)
    smap.add_argument("--baseline", choices=registry.baseline_names(), default="identity")
    smap.add_argument("--seed", type=int, default=0)
    smap.add_argument("--workers", type=int, default=1)
    smap.add_argument("--output-dir", default=None, help="default out/map_<scenario>")
    smap.add_argument("--resume", action="store_true")
    _overwrite(smap)
    smap.add_argument("--dask", default=None, metavar="ADDRESS")
    smap.add_argument(
        "--replays", type=int, default=0, metavar="N", help="replays of the N worst trials"
    )
    smap.add_argument("--scenario-file", default=None)
    smap.add_argument("--set", action="append", metavar="KEY=VALUE")
    smap.set_defaults(handler=_map)


def _add_reach_parser(sub) -> None:
    reach = sub.add_parser(
        "reach", help="which starts of the box can do the whole task; rho, omega from the arm"
    )
    reach.add_argument("scenario", help="an iiwa scenario on a plane (leave, stop, ...)")
    reach.add_argument("--grid", default="5,9,3", help="starts per axis x,y,z (default 5,9,3)")
    reach.add_argument("--joint-margin", type=float, default=0.0, help="rad inside the limits")
    reach.add_argument("--output-dir", default=None, help="default out/reach_<scenario>")
    _overwrite(reach)
    reach.add_argument("--scenario-file", default=None)
    reach.add_argument("--set", action="append", metavar="KEY=VALUE")
    reach.set_defaults(handler=_reach)


def _add_restitution_parser(sub) -> None:
    cor = sub.add_parser("restitution", help="free-drop COR of the contact presets")
    cor.add_argument("--preset", default=None, help="one preset (default: all)")
    cor.add_argument("--speed", type=float, default=0.5, help="impact speed, m/s (default 0.5)")
    cor.add_argument("--time-step", type=float, default=1e-3, help="plant step, s (default 1e-3)")
    cor.add_argument("--approximation", default="lagged", help="sap, lagged or similar")
    cor.set_defaults(handler=_restitution)


def _add_bench_parser(sub) -> None:
    bench = sub.add_parser("bench", help="benchmarks (speed is measured here, not in tests)")
    bench.add_argument("what", choices=["law", "campaign", "station", "hardware", "scale"])
    bench.add_argument(
        "--scenario", default=None, help="scenario for 'campaign' and 'station' (default leave)"
    )
    bench.add_argument(
        "--set", action="append", metavar="KEY=VALUE",
        help="'station': override a field, e.g. surface.collision_geometry=halfspace",
    )  # fmt: skip
    bench.add_argument("--repeats", type=int, default=3, help="'station': best of (default 3)")
    bench.add_argument(
        "--trials", type=int, default=None,
        help="'campaign': trials (default 30, the paired Table I campaign; 8 with --speedup)",
    )  # fmt: skip
    bench.add_argument("--workers", type=int, default=2, help="'campaign': workers (default 2)")
    bench.add_argument(
        "--speedup", action="store_true",
        help="'campaign': the same unpaired campaign on 1 and on 2 workers instead",
    )  # fmt: skip
    bench.add_argument("--dim", type=int, default=3, help="state dimension for 'law' (default 3)")
    bench.add_argument(
        "--duration", type=float, default=None,
        help="'hardware': the task's seconds over two processes (default 10); 'scale': each "
        "trial's simulated span, s (default 0.2; default trials 1000)",
    )  # fmt: skip
    bench.add_argument("--output-dir", default=None, help="write bench.json here")
    _overwrite(bench)
    bench.set_defaults(handler=_bench)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)  # for the report's command line
    try:
        return args.handler(args)
    except (CliError, ValueError, KeyError, FileNotFoundError) as error:
        message = error.args[0] if isinstance(error, KeyError) and error.args else str(error)
        print(f"drake-contact: error: {' '.join(message.split())}", file=sys.stderr)
        return 2
    except RuntimeError as error:
        # A campaign's workers that cannot run (not the user's input). Its module is looked up,
        # not imported: the CLI starts without Drake.
        pool = sys.modules.get("drake_contact.studies.pool")
        if pool is None or not isinstance(error, pool.WorkerError):
            raise
        print(f"drake-contact: error: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
