"""`swmr replay`: the controller on a recorded cmd_vel stream (bag or CSV)."""

from __future__ import annotations

from pathlib import Path

from ...core.errors import ConfigError
from .common import model_of
from .options import add_robot_options, add_run_options
from .runs import run_scenario

__all__ = ["add_parser", "cmd_replay"]


def add_parser(sub) -> None:
    rp = sub.add_parser("replay", help="run the controller on a recorded cmd_vel stream (bag or CSV)",
                        description="Run the controller on the geometry_msgs/Twist stream of a "
                        "recorded ROS 2 bag (MCAP file, or rosbag2 folder with sqlite3 or mcap "
                        "storage) or a CSV (columns t, vx, vy, wz), at the controller rate "
                        "(zero-order hold between messages), and write the same outputs as "
                        "`simulate`. Needs the extra swmr[log] for bags.")
    rp.add_argument("bag", metavar="BAG|FILE.csv")
    rp.add_argument("--topic", default="/cmd_vel", help="Twist topic (default: /cmd_vel)")
    rp.add_argument("--acceleration", choices=("zero", "fd"), default="zero",
                    help="desired acceleration: zero, or finite difference of the messages (default: zero)")
    add_robot_options(rp)
    add_run_options(rp, "replay_out")
    rp.set_defaults(func=cmd_replay)


def _check_bag(path: str) -> None:
    """A recording to replay exists and is something replay reads, else a message saying what is."""
    p = Path(path)
    if not p.exists():
        raise ConfigError(f"replay: {path!r} does not exist (give a rosbag2 folder, an MCAP file or a CSV)")
    if p.is_dir() and not (p / "metadata.yaml").exists():
        inside = sorted(q.name for q in p.iterdir())
        mcaps = [n for n in inside if n.endswith(".mcap")]
        what = ("it is empty" if not inside else
                f"it holds {', '.join(inside[:8])}{', ...' if len(inside) > 8 else ''}")
        hint = f"; replay one of its MCAP files, e.g. {str(p / mcaps[0])!r}" if mcaps else ""
        raise ConfigError(f"replay: {path!r} is a directory but not a rosbag2 folder (no "
                          f"metadata.yaml; {what}){hint}")


def cmd_replay(args) -> int:
    from ...formats.rosio import ReplayTrajectory, read_twist_stream

    model = model_of(args)
    _check_bag(args.bag)
    try:
        times, twists = read_twist_stream(args.bag, args.topic)
    except UnicodeDecodeError as exc:
        raise ConfigError(f"replay: {args.bag}: not a text CSV (not UTF-8 at byte offset {exc.start}); "
                          "give a CSV with columns t, vx, vy, wz, a rosbag2 folder or an MCAP file") from None
    traj = ReplayTrajectory(times, twists, acceleration=args.acceleration)
    return run_scenario(args, model, traj, traj.duration)

