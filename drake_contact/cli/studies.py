"""The handlers of the study commands: ``design``, ``robustness``, ``map``, ``reach`` and
``restitution``."""

from __future__ import annotations

from pathlib import Path

from drake_contact import registry
from drake_contact.cli.arguments import (
    CliError,
    as_flags,
    at_least,
    check_replays,
    claim,
    floats,
    whole_numbers,
)
from drake_contact.cli.runs import write_command_report


def design_command(args) -> int:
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

    station = registry.station(scenario.station)
    req = force_design_request(
        underived_force_row(scenario), station.press_curve, station.position_servo
    )
    border = None
    if args.border:
        from drake_contact.law.force_design import border_markdown, design_border

        axes = {}
        for flag, text in (
            ("border-delays", args.border_delays),
            ("border-noises", args.border_noises),
        ):
            axes[flag] = floats(flag, text)
            if not axes[flag]:
                raise CliError(f"--{flag} = {text!r} is invalid: allowed one or more numbers")
        try:
            border = design_border(req, axes["border-delays"], axes["border-noises"])
        except ValueError as error:
            flags = {"border.delays": "--border-delays", "border.noises": "--border-noises"}
            raise CliError(as_flags(str(error), flags)) from None
    for line in design_force_row(req).lines(req):
        print(line)
    if border is not None:
        print()
        print(border_markdown(border, req), end="")
    return 0


def robustness_command(args) -> int:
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
            pair = floats("sensor", text.replace(":", ","))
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
    claim(args, "robustness", out, setup.scenario, resume=args.resume, create=False)
    try:
        grid = RobustnessGrid(
            modulus=floats("modulus", args.modulus),
            dissipation=floats("dissipation", args.dissipation),
            solver=[s for s in args.solver.split(",") if s],
            force_noise=floats("noise", args.noise),
            force_delay=floats("delay", args.delay),
            sensors=sensors,
            forces=floats("forces", args.forces),
        )
        result = RunRobustness(
            setup, grid, out, seed=args.seed, workers=args.workers, resume=args.resume,
            dask_address=args.dask, overwrite=args.overwrite,
        )  # fmt: skip
    except ValueError as error:
        raise CliError(as_flags(str(error), flags)) from None
    write_json(out / "robustness.json", result)
    write_text(out / "table.md", robustness_markdown(result))
    save_robustness_plots(result, out)
    print(
        f"{result['scenario']}: {result['held']} of {result['total']} cells held, "
        f"{result['refused']} refused before simulating"
    )
    print(f"wrote {out}/")
    return 0


def map_command(args) -> int:
    from drake_contact.outputs.campaign_plots import save_map_plots
    from drake_contact.scenario import load_setup
    from drake_contact.studies.maps import MapGrid, RunStabilityMap

    setup = load_setup(args.scenario, args.scenario_file, args.set or [])
    scenario = setup.scenario
    try:
        grid = MapGrid(
            dissipation=floats("dissipation", args.dissipation),
            delta=floats("delta", args.delta),
            time_scale=floats("time-scale", args.time_scale),
        )
    except ValueError as error:
        flags = {
            f"map.{k}": f"--{k.replace('_', '-')}" for k in ("dissipation", "delta", "time_scale")
        }
        raise CliError(as_flags(str(error), flags)) from None
    at_least("trials-per-cell", args.trials_per_cell, 1)
    check_replays(args.replays)
    out = Path(args.output_dir or Path("out") / f"map_{scenario.name}")
    claim(args, "map", out, scenario, resume=args.resume, create=False)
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

    write_command_report(args, out, read_records(out / "trials.jsonl"))
    print(f"wrote {out}/")
    return 0


def reach_command(args) -> int:

    from drake_contact.outputs.files import write_json
    from drake_contact.outputs.reach_plot import save_reach_plot
    from drake_contact.scenario import load_setup
    from drake_contact.studies.reach import DeriveLimits, ReachabilityMap, TaskChecker

    setup = load_setup(args.scenario, args.scenario_file, args.set or [])
    scenario = setup.scenario
    grid = whole_numbers("grid", args.grid, count=3)
    out = Path(args.output_dir or Path("out") / f"reach_{scenario.name}")
    claim(args, "reach", out, scenario, create=False)
    checker = TaskChecker(setup, joint_margin=args.joint_margin)
    result = ReachabilityMap(setup, grid, checker=checker, keep_postures=True)
    if result.postures:
        result.limits = DeriveLimits(checker, result.postures)
    claim(args, "reach", out, scenario)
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


def restitution_command(args) -> int:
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
            raise CliError(as_flags(str(error), flag)) from None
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
