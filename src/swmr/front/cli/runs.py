"""The run `swmr benchmark`, `simulate` and `replay` share: checks before it, the simulation,
then the files of --out (metrics, log, robot and configuration, figures) and the summary."""

from __future__ import annotations

import dataclasses
import json
import sys

from ...core.params import ControllerParams
from ...formats.io import params_to_toml, robot_to_toml
from ...simulation.metrics import compute_metrics, summary_rows
from ...simulation.sim import check_log_size, make_plant, simulate
from .common import EXIT_OK, params_of, sensors_of
from .outputs import OutDir, Progress, out_file, replacing

__all__ = ["PAPER_DT_MIN", "RUN_FIGURES", "RUN_FILES", "SENSORS_FILE", "run_scenario", "short_period_hint"]

# The files a benchmark / simulate / replay run writes in --out (figures unless --no-plots).
RUN_FILES = ("metrics.json", "log.npz", "log.csv", "log.meta.json", "robot.toml", "config.toml")
# Written too when --sensors is not ideal: `swmr simulate --sensors sensors.toml` reproduces it.
SENSORS_FILE = "sensors.toml"
RUN_FIGURES = ("fig8.png", "icr_path.png")
# Below this control period [s] the paper's configuration limit-cycles on the benchmark
# (jumps that never settle: 1 of 13 at 10 ms, 7 of 13 at 2 ms); robust() is made for them.
PAPER_DT_MIN = 0.01


def _is_paper(params) -> bool:
    return isinstance(params, ControllerParams) and dataclasses.replace(params, dt=0.025) == ControllerParams()


def short_period_hint(args, params, dt: float | None = None) -> None:
    """A note on stderr when the paper's configuration runs below 10 ms."""
    dt = params.dt if dt is None else dt
    if _is_paper(params) and dt < PAPER_DT_MIN and not getattr(args, "quiet", False):
        print(f"swmr: note: the paper's configuration limit-cycles at control periods below "
              f"{PAPER_DT_MIN:g} s (here t_s = {dt:g} s: jumps that never settle); `--config robust` "
              "is the configuration for short periods (1-25 ms)", file=sys.stderr)


def run_scenario(args, model, trajectory, duration=None) -> int:
    if not args.no_plots:
        from ..plots import ensure_available

        ensure_available()  # fail before the run, not after it
    if args.log:
        from ...core.errors import require

        require("mcap_ros2.writer", "log", "Writing MCAP logs")  # fail before the run
    params = params_of(args)
    sensors = sensors_of(args.sensors)
    plant = make_plant(args.plant, args.lag_tau)
    check_log_size(model.num_wheels, params.dt, duration or trajectory.duration,
                   truth=hasattr(plant, "ground_truth"))
    # Every output location is checked before the run: a bad one fails in no time.
    mcap = out_file(args.log, "--log") if args.log else None
    names = (list(RUN_FILES) + ([] if sensors.is_ideal else [SENSORS_FILE])
             + ([] if args.no_plots else list(RUN_FIGURES)))
    out = OutDir(args.out)
    short_period_hint(args, params)
    bar = Progress(args, f"{args.command} ({args.plant})")
    try:
        out.check(names)
        log = simulate(model, trajectory, params=params, plant=plant, duration=duration, progress=bar,
                       sensors=None if sensors.is_ideal else sensors)
        metrics = compute_metrics(log, model)
    except BaseException:
        out.discard()  # nothing written yet: leave nothing behind
        raise
    finally:
        bar.close()
    with out.writing(args.command, names):
        (out.path / "metrics.json").write_text(json.dumps(metrics, indent=2, allow_nan=False))
        log.save(out.path / "log.npz")
        log.save(out.path / "log.csv")
        # The two files that reproduce the run: `swmr simulate --robot robot.toml --config config.toml`.
        (out.path / "robot.toml").write_text(robot_to_toml(model))
        (out.path / "config.toml").write_text(params_to_toml(params, header=f"--config {args.config}"))
        if not sensors.is_ideal:
            (out.path / SENSORS_FILE).write_text(sensors.to_toml(header=f"--sensors {args.sensors}"))
        if not args.no_plots:
            from ..plots import plot_fig8, plot_icr_path

            title = (f"{model.name}, {type(trajectory).__name__}, {args.plant} plant, "
                     f"config {args.config}, t_s = {params.dt} s"
                     + ("" if sensors.is_ideal else f", sensors {args.sensors}"))
            plot_fig8(log, out.path / "fig8.png", title)
            plot_icr_path(log, out.path / "icr_path.png", title)
    elsewhere = []
    if mcap is not None:
        from ...formats.rosio import write_mcap

        with replacing(mcap) as tmp:
            write_mcap(log, tmp)
        elsewhere.append(str(mcap))
    if args.json:
        print(json.dumps(metrics, indent=2))
    elif not args.quiet:
        rows = summary_rows(metrics)
        w = max(len(k) for k, _ in rows)
        for k, v in rows:
            print(f"{k:<{w}}  {v}")
        print(f"wrote {', '.join(names)} to {out.path}/" + "".join(f"; wrote {p}" for p in elsewhere))
    return EXIT_OK

