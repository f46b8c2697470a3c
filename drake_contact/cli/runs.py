"""The handlers of the commands that simulate a scenario: ``run``, ``forces`` and ``assess`` (with
its report)."""

from __future__ import annotations

from pathlib import Path

from drake_contact import registry
from drake_contact.cli.arguments import CliError, check_replays, claim, floats


def summary_line(metrics) -> str:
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


def run_command(args) -> int:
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
    claim(args, "run", out, scenario, create=False)
    baseline = without_modulation(setup, args.baseline)
    cases = [setup, baseline] if args.compare else [baseline if args.no_modulation else setup]
    meshcat = _meshcat() if args.html else None
    results = []
    for i, case in enumerate(cases):
        result = RunScenario(case, meshcat=meshcat, recording=meshcat is not None)
        if i == 0:
            claim(args, "run", out, scenario)
        where = out / result.setup.case if args.compare else out
        write_result(result, where)
        save_run_plots(result, where)
        if meshcat is not None:
            from drake_contact.outputs.replay import WriteReplay

            WriteReplay(meshcat, result, where / "replay.html")
        results.append(result)
        print(summary_line(result.metrics))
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


def _meshcat():
    from pydrake.geometry import StartMeshcat

    return StartMeshcat()


def forces_command(args) -> int:
    from drake_contact.studies.forces import forces_markdown, sweep_forces, write_forces

    values = floats("forces", args.forces)
    if not values:
        raise CliError(f"--forces = {args.forces!r} is invalid: allowed one or more numbers")
    out = Path(args.output_dir or Path("out") / "forces")
    claim(args, "forces", out, create=False)
    runs = sweep_forces(
        args.scenario, values, overrides=args.set or [], before=lambda: claim(args, "forces", out)
    )
    write_forces(runs, out)
    print(forces_markdown(runs), end="")
    print(f"wrote {out}/")
    return 0


def assess_command(args) -> int:
    from drake_contact.outputs.campaign_plots import save_campaign_plots
    from drake_contact.outputs.tables import write_assessment
    from drake_contact.scenario import load_setup
    from drake_contact.studies.campaign import RunCampaign

    setup = load_setup(args.scenario, args.scenario_file, args.set or [])
    scenario = setup.scenario
    check_replays(args.replays)
    out = Path(args.output_dir or Path("out") / f"assess_{scenario.name}")
    claim(args, "campaign", out, scenario, resume=args.resume, create=False)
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
    write_command_report(args, out, records)
    print(f"wrote {out}/")
    return 0


def write_command_report(args, out: Path, records) -> None:
    """``command.txt``, the replays of the ``--replays`` worst trials and ``report.html``."""
    import shlex

    from drake_contact.outputs.files import write_text
    from drake_contact.outputs.report import WriteTrialReplays, write_report

    argv = getattr(args, "argv", None)
    if argv is not None:
        write_text(out / "command.txt", "drake-contact " + shlex.join(argv) + "\n")
    WriteTrialReplays(out, records, args.replays)
    print(f"report: {write_report(out, records)}")
