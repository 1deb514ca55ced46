"""The ``swmr`` command line. The only module that parses arguments."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

from . import __version__
from .controller import ControllerParams
from .errors import MissingDependencyError, SwmrError
from .io import load_robot, robot_to_toml
from .metrics import compute_metrics, summary_rows
from .robots import PRESETS
from .sim import make_plant, simulate
from .trajectories import BenchmarkTrajectory, RandomCommands

EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_MISSING_EXTRA = 0, 1, 2, 3


def _positive_float(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not x > 0 or x == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number > 0")
    return x


def _add_run_options(p: argparse.ArgumentParser, default_out: str) -> None:
    p.add_argument("--plant", choices=("ideal", "lag"), default="ideal",
                   help="joint plant: ideal tracking, or first-order steer lag (default: ideal)")
    p.add_argument("--lag-tau", type=_positive_float, default=0.05, metavar="S",
                   help="steer lag time constant of --plant lag [s] (default: 0.05)")
    p.add_argument("--dt", type=_positive_float, default=None, metavar="S",
                   help="control period t_s [s] (default: 0.025, Table I)")
    p.add_argument("--out", default=default_out, metavar="DIR",
                   help=f"output directory (default: {default_out})")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures (no matplotlib needed)")
    p.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON instead of the table")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="swmr",
        description="Motion-discontinuity-robust ICR control of steerable wheeled mobile robots "
        "(Sorour et al., RA-L 2017).",
    )
    parser.add_argument("--version", action="version", version=f"swmr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    b = sub.add_parser("benchmark", help="run the paper's 30 s benchmark on the MPO-700",
                       description="Run the paper's 5-part benchmark (section IV-A) on the built-in "
                       "MPO-700 and write metrics.json, the log (npz + csv) and Fig. 8-style PNGs.")
    _add_run_options(b, "benchmark_out")
    b.set_defaults(func=cmd_benchmark)

    s = sub.add_parser("simulate", help="run any robot on the benchmark or random commands",
                       description="Simulate a robot (TOML file or preset) on a scenario.")
    g = s.add_mutually_exclusive_group()
    g.add_argument("--robot", metavar="ROBOT.toml", help="robot model file (see `swmr robot export`)")
    g.add_argument("--preset", choices=sorted(PRESETS), help="built-in robot (default: mpo700)")
    s.add_argument("--scenario", choices=("benchmark", "random"), default="benchmark",
                   help="benchmark trajectory, or seeded random discontinuous commands (default: benchmark)")
    s.add_argument("--duration", type=_positive_float, default=None, metavar="S",
                   help="simulated time [s] (default: 30 for benchmark, 250 for random)")
    s.add_argument("--seed", type=int, default=0, help="seed of --scenario random (default: 0)")
    _add_run_options(s, "simulate_out")
    s.set_defaults(func=cmd_simulate)

    r = sub.add_parser("robot", help="export or check robot model files")
    rs = r.add_subparsers(dest="robot_command", metavar="ACTION")
    rs.required = True
    e = rs.add_parser("export", help="write a preset as TOML")
    e.add_argument("preset", choices=sorted(PRESETS))
    e.add_argument("-o", "--output", metavar="FILE", help="file to write (default: stdout)")
    e.set_defaults(func=cmd_robot_export)
    c = rs.add_parser("check", help="validate a robot TOML file and print its summary")
    c.add_argument("file", metavar="ROBOT.toml")
    c.set_defaults(func=cmd_robot_check)
    return parser


def _params(args) -> ControllerParams:
    return ControllerParams(dt=args.dt) if args.dt is not None else ControllerParams()


def _run(args, model, trajectory, duration=None) -> int:
    if not args.no_plots:
        from .plots import ensure_available

        ensure_available()  # fail before the run, not after it
    params = _params(args)
    plant = make_plant(args.plant, args.lag_tau)
    log = simulate(model, trajectory, params=params, plant=plant, duration=duration)
    metrics = compute_metrics(log, model)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2))
    log.save(out / "log.npz")
    log.save(out / "log.csv")
    written = ["metrics.json", "log.npz", "log.csv"]
    if not args.no_plots:
        from .plots import plot_fig8, plot_icr_path

        title = f"{model.name}, {type(trajectory).__name__}, {args.plant} plant, t_s = {params.dt} s"
        plot_fig8(log, out / "fig8.png", title)
        plot_icr_path(log, out / "icr_path.png", title)
        written += ["fig8.png", "icr_path.png"]
    if args.json:
        print(json.dumps(metrics, indent=2))
    elif not args.quiet:
        rows = summary_rows(metrics)
        w = max(len(k) for k, _ in rows)
        for k, v in rows:
            print(f"{k:<{w}}  {v}")
        print(f"wrote {', '.join(written)} to {out}/")
    return EXIT_OK


def cmd_benchmark(args) -> int:
    model = PRESETS["mpo700"]()
    return _run(args, model, BenchmarkTrajectory(model))


def cmd_simulate(args) -> int:
    model = load_robot(args.robot) if args.robot else PRESETS[args.preset or "mpo700"]()
    if args.scenario == "benchmark":
        traj = BenchmarkTrajectory(model)
        return _run(args, model, traj, args.duration)
    duration = args.duration or 250.0
    traj = RandomCommands(model, duration=duration, seed=args.seed)
    return _run(args, model, traj, duration)


def cmd_robot_export(args) -> int:
    text = robot_to_toml(PRESETS[args.preset]())
    if args.output:
        Path(args.output).write_text(text)
    else:
        sys.stdout.write(text)
    return EXIT_OK


def cmd_robot_check(args) -> int:
    model = load_robot(args.file)
    d = dataclasses.asdict(model)
    d["min_hip_distance"] = model.min_hip_distance
    print(json.dumps(d, indent=2))
    return EXIT_OK


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except MissingDependencyError as exc:
        print(f"swmr: error: {exc} (or pass --no-plots)", file=sys.stderr)
        return EXIT_MISSING_EXTRA
    except SwmrError as exc:
        print(f"swmr: error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except BrokenPipeError:  # e.g. `swmr robot export mpo700 | head`
        return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
