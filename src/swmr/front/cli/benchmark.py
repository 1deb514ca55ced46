"""`swmr benchmark`: the paper's benchmark on the MPO-700."""

from __future__ import annotations

from ...core.robots import PRESETS
from ...simulation.trajectories import BenchmarkTrajectory
from .options import add_run_options
from .runs import run_scenario

__all__ = ["add_parser", "cmd_benchmark"]


def add_parser(sub) -> None:
    b = sub.add_parser("benchmark", help="run the paper's 30 s benchmark on the MPO-700",
                       description="Run the paper's 5-part benchmark (section IV-A) on the built-in "
                       "MPO-700 and write metrics.json, the log (npz + csv) and Fig. 8-style PNGs.")
    add_run_options(b, "benchmark_out", config="paper")  # Fig. 8 as the paper has it
    b.set_defaults(func=cmd_benchmark)


def cmd_benchmark(args) -> int:
    model = PRESETS["mpo700"]()
    return run_scenario(args, model, BenchmarkTrajectory(model))

