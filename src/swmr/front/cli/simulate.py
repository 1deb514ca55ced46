"""`swmr simulate`: any robot on the benchmark or random commands."""

from __future__ import annotations

from ...simulation.sim import check_log_size
from ...simulation.trajectories import BenchmarkTrajectory, RandomCommands
from .common import model_of, params_of
from .options import add_robot_options, add_run_options, positive_float
from .runs import run_scenario

__all__ = ["add_parser", "cmd_simulate"]


def add_parser(sub) -> None:
    s = sub.add_parser("simulate", help="run any robot on the benchmark or random commands",
                       description="Simulate a robot (TOML file or preset) on a scenario.")
    add_robot_options(s)
    s.add_argument("--scenario", choices=("benchmark", "random", "stress"), default="benchmark",
                   help="benchmark trajectory; 'random': seeded random discontinuous commands the "
                   "robot can follow (wheel speeds within its drive limit); 'stress': the same with "
                   "tiny (1e-10) and huge (1e12) twists, as `swmr compare` runs (default: benchmark)")
    s.add_argument("--duration", type=positive_float, default=None, metavar="S",
                   help="simulated time [s] (default: 30 for benchmark, 250 for random/stress); "
                   "a run whose log would exceed 1 GiB is refused")
    s.add_argument("--seed", type=int, default=0, help="seed of --scenario random (default: 0)")
    add_run_options(s, "simulate_out")
    s.set_defaults(func=cmd_simulate)


def cmd_simulate(args) -> int:
    model = model_of(args)
    if args.scenario == "benchmark":
        traj = BenchmarkTrajectory(model)
        return run_scenario(args, model, traj, args.duration)
    duration = args.duration or 250.0
    params = params_of(args)
    check_log_size(model.num_wheels, params.dt, duration)  # before drawing the segments
    if args.scenario == "random":
        traj = RandomCommands.plausible(model, duration=duration, seed=args.seed)
    else:
        traj = RandomCommands(model, duration=duration, seed=args.seed)
    return run_scenario(args, model, traj, duration)

