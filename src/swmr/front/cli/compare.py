"""`swmr compare`: configurations side by side on the benchmark and the stress run, or at
several control periods."""

from __future__ import annotations

import json
from pathlib import Path

from ...core.errors import ConfigError
from ...core.params import ControllerParams
from ...simulation.sim import PLANTS, check_log_size
from ..compare import compare, compare_periods, format_period_table, format_table
from .common import EXIT_OK, config_of, model_of, sensors_of
from .options import add_robot_options, add_sensors_option, period_list, plant_list, positive_float
from .outputs import OutDir, Progress, out_file, replacing
from .runs import short_period_hint

__all__ = ["add_parser", "cmd_compare"]


def add_parser(sub) -> None:
    c = sub.add_parser("compare", help="run configurations side by side (benchmark + stress)",
                       description="Run controller configurations on the paper's benchmark and on a "
                       "seeded random-command stress run, on each plant, and print and save "
                       "(compare.json, compare.png, slip.png) a table of the metrics.")
    c.add_argument("configs", nargs="*", default=["paper", "robust"], metavar="CONFIG",
                   help="'paper', 'robust', a TOML file, or a baseline: 'wpilib' (per-wheel IK + "
                   "optimize + desaturate; real wpimath with swmr[frc]), 'cosine' (+ cosine "
                   "scaling), 'pathplanner' (PathPlannerLib's SwerveSetpointGenerator, swmr[frc]), "
                   "'setpoint' (its rule, hand-written) (default: paper robust)")
    add_robot_options(c)
    c.add_argument("--plants", type=plant_list, default=["ideal", "lag"], metavar="LIST",
                   help="comma-separated plants: ideal, lag, mujoco (default: ideal,lag)")
    c.add_argument("--lag-tau", type=positive_float, default=0.05, metavar="S",
                   help="steer lag time constant [s] (default: 0.05)")
    add_sensors_option(c, many=True)
    c.add_argument("--stress-steps", type=int, default=10_000, metavar="N",
                   help="control periods of the random stress run (default: 10000)")
    c.add_argument("--seed", type=int, default=0, help="seed of the stress run (default: 0)")
    c.add_argument("--dt", type=period_list, default=None, metavar="LIST",
                   help="instead: the benchmark at each of these control periods [s] (e.g. "
                   "0.001,0.002,0.005,0.01,0.025), one line per config x plant x period: settle "
                   "sum, jumps never settled, rebound, frozen share, QP RELAXED steps, violations")
    c.add_argument("--out", default="compare_out", metavar="DIR", help="output directory (default: compare_out)")
    c.add_argument("--log", metavar="FILE.mcap",
                   help="also write the benchmark runs as one MCAP file, topics prefixed "
                   "/<config>/<plant> (extra swmr[log])")
    c.add_argument("--no-plots", action="store_true", help="skip compare.png (no matplotlib needed)")
    c.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    c.add_argument("--json", action="store_true", help="print the rows as JSON instead of the table")
    c.set_defaults(func=cmd_compare)


def cmd_compare(args) -> int:
    if not args.no_plots:
        from ..plots import ensure_available

        ensure_available()
    model = model_of(args)
    if args.log:
        from ...core.errors import require

        require("mcap_ros2.writer", "log", "Writing MCAP logs")
    plants = args.plants
    for p in plants:
        if p not in PLANTS:
            raise ConfigError(f"--plants: unknown plant {p!r} (valid: {', '.join(PLANTS)})")
    if len(set(plants)) != len(plants):
        twice = next(p for p in plants if plants.count(p) > 1)
        raise ConfigError(f"--plants: {twice!r} is given twice: each plant runs once")
    if args.stress_steps < 1:
        raise ConfigError(f"--stress-steps = {args.stress_steps}: must be >= 1")
    sensors = {}
    for spec in args.sensors:
        name = Path(spec).stem if spec.endswith(".toml") else spec
        if name in sensors:
            raise ConfigError(f"--sensors: {spec!r} is given twice: each sensor model runs once")
        sensors[name] = sensors_of(spec)
    configs = {}
    for spec in args.configs:
        name = Path(spec).stem if spec.endswith(".toml") else spec
        if name in configs:
            alias = f" (as {name!r}, a TOML file being named by its file name)" if name != spec else ""
            raise ConfigError(f"configuration {spec!r} is given twice{alias}: each configuration runs "
                              "once; give distinct configurations")
        configs[name] = config_of(spec, baselines=True)
    for name, config in configs.items():
        if isinstance(config, ControllerParams):
            check_log_size(model.num_wheels, config.dt, args.stress_steps * config.dt)
    mcap = out_file(args.log, "--log") if args.log else None
    out = OutDir(args.out)
    if args.dt is not None:
        return _compare_periods(args, model, configs, plants, out, sensors)
    names = ["compare.json"] + ([] if args.no_plots else ["compare.png", "slip.png"])
    logs: dict = {}
    bar, on_run = _progress(args, "compare", configs, len(configs) * len(plants) * len(sensors) * 2)
    try:
        out.check(names)
        rows = compare(model, configs, plants=plants, stress_steps=args.stress_steps,
                       seed=args.seed, lag_time_constant=args.lag_tau, logs=logs, on_run=on_run,
                       sensors=sensors)
    except BaseException:
        out.discard()
        raise
    finally:
        bar.close()
    with out.writing(args.command, names):
        (out.path / "compare.json").write_text(json.dumps({"robot": model.name, "rows": rows}, indent=2))
        if not args.no_plots:
            from ..plots import plot_compare, plot_slip

            plot_compare(rows, out.path / "compare.png", f"{model.name}: {', '.join(configs)}")
            plot_slip(logs, out.path / "slip.png", f"{model.name}, benchmark: wheel slip")
    if mcap is not None:
        from ...formats.rosio import write_mcap

        with replacing(mcap) as tmp:
            write_mcap({f"{c}/{p}": lg for (c, p), lg in logs.items()}, tmp)
    if args.json:
        print(json.dumps(rows, indent=2))
    elif not args.quiet:
        print(format_table(rows))
        print(f"wrote {', '.join(names)} to {out.path}/" + (f"; wrote {mcap}" if mcap else ""))
    return EXIT_OK


def _progress(args, label: str, configs: dict, runs: int, dt: float | None = None):
    """The progress bar of ``runs`` runs and the callback that advances it; the short-period
    hint of each configuration (at ``dt``, else its own period)."""
    done = [0]
    bar = Progress(args, label)

    def on_run(name, scenario, plant):
        done[0] += 1
        bar(done[0], runs)

    for config in configs.values():
        if isinstance(config, ControllerParams):
            short_period_hint(args, config, dt)
    return bar, on_run


def _compare_periods(args, model, configs, plants, out: OutDir, sensors) -> int:
    """``swmr compare --dt LIST``: the benchmark at every period; writes periods.json."""
    bar, on_run = _progress(args, "compare --dt", configs,
                            len(configs) * len(plants) * len(args.dt) * len(sensors), min(args.dt))
    try:
        out.check(["periods.json"])
        rows = compare_periods(model, configs, args.dt, plants=plants,
                               lag_time_constant=args.lag_tau, on_run=on_run, sensors=sensors)
    except BaseException:
        out.discard()
        raise
    finally:
        bar.close()
    with out.writing(args.command, ["periods.json"]):
        (out.path / "periods.json").write_text(json.dumps({"robot": model.name, "rows": rows}, indent=2))
    if args.json:
        print(json.dumps(rows, indent=2))
    elif not args.quiet:
        print(format_period_table(rows))
        print(f"wrote periods.json to {out.path}/")
    return EXIT_OK

