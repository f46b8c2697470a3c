"""The ``drake-contact`` argument parser: its verbs, their flags and the handler each calls."""

from __future__ import annotations

import argparse

from drake_contact import __version__, registry
from drake_contact.cli.bench import bench_command
from drake_contact.cli.hardware import hardware_command
from drake_contact.cli.runs import assess_command, forces_command, run_command
from drake_contact.cli.studies import (
    design_command,
    map_command,
    reach_command,
    restitution_command,
    robustness_command,
)


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())}\n")


def _overwrite(parser) -> None:
    parser.add_argument(
        "--overwrite", action="store_true",
        help="replace the results of the same kind that --output-dir holds (without it a "
        "command writes only into an empty folder)",
    )  # fmt: skip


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
    run.set_defaults(handler=run_command)


def _add_forces_parser(sub) -> None:
    forces = sub.add_parser("forces", help="the held contact at several preloads")
    forces.add_argument("scenario", nargs="+", help="named scenarios (leave, stop, fender, ...)")
    forces.add_argument(
        "--forces", default="0.5,2,5", help="modulation.contact_force values, N (default 0.5,2,5)"
    )
    forces.add_argument("--set", action="append", metavar="KEY=VALUE")
    forces.add_argument("--output-dir", default=None, help="default out/forces")
    _overwrite(forces)
    forces.set_defaults(handler=forces_command)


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
    assess.set_defaults(handler=assess_command)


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
    design.set_defaults(handler=design_command)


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
    rob.set_defaults(handler=robustness_command)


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
    smap.set_defaults(handler=map_command)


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
    reach.set_defaults(handler=reach_command)


def _add_restitution_parser(sub) -> None:
    cor = sub.add_parser("restitution", help="free-drop COR of the contact presets")
    cor.add_argument("--preset", default=None, help="one preset (default: all)")
    cor.add_argument("--speed", type=float, default=0.5, help="impact speed, m/s (default 0.5)")
    cor.add_argument("--time-step", type=float, default=1e-3, help="plant step, s (default 1e-3)")
    cor.add_argument("--approximation", default="lagged", help="sap, lagged or similar")
    cor.set_defaults(handler=restitution_command)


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
    hardware.set_defaults(handler=hardware_command)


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
    bench.set_defaults(handler=bench_command)
