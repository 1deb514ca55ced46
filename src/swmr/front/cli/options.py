"""The options and argument types the commands share: numbers in a range, control periods,
plants, sensor models, the robot and its URDF joints, and the options of a run."""

from __future__ import annotations

import argparse

from ...core.robots import PRESETS
from ...simulation.sim import PLANTS
from ...simulation.sensors import SENSOR_PRESETS

__all__ = ["SENSORS_HELP", "add_robot_options", "add_run_options", "add_sensors_option", "add_urdf_options",
           "bounded", "period", "period_list", "plant_list", "positive_float", "sensor_list"]


def positive_float(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not x > 0 or x == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number > 0")
    return x


def bounded(lo: float, hi: float, unit: str):
    """An argparse type: a number in [lo, hi] (the error names the value and the range)."""

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not lo <= x <= hi:  # NaN fails too
            raise argparse.ArgumentTypeError(f"{text!r}: must be in [{lo:g}, {hi:g}] {unit}")
        return x

    return parse


def period(text: str) -> float:
    """One control period [s] in the validated range of ControllerParams.dt."""
    values = period_list(text)
    if len(values) != 1:
        raise argparse.ArgumentTypeError(f"{text!r}: give one control period [s]")
    return values[0]


def period_list(text: str) -> list[float]:
    """Comma-separated control periods [s], e.g. 0.001,0.002,0.005,0.01,0.025."""
    out = []
    for item in (p.strip() for p in text.split(",")):
        if not item:
            continue
        try:
            dt = float(item)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{item!r} is not a number of seconds (a control period in [0.0001, 1] s)"
            ) from None
        if not 1e-4 <= dt <= 1.0:
            raise argparse.ArgumentTypeError(f"{item!r}: a control period must be in [0.0001, 1] s")
        out.append(dt)
    if not out:
        raise argparse.ArgumentTypeError(f"{text!r}: give at least one period [s]")
    return out


def plant_list(text: str) -> list[str]:
    plants = [p.strip() for p in text.split(",") if p.strip()]
    if not plants:
        raise argparse.ArgumentTypeError(f"{text!r}: give at least one plant ({', '.join(PLANTS)})")
    return plants


def sensor_list(text: str) -> list[str]:
    items = [x.strip() for x in text.split(",")]
    if not all(items):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a comma-separated list of "
                                         f"{', '.join(SENSOR_PRESETS)} or TOML files")
    return items


def add_run_options(p: argparse.ArgumentParser, default_out: str, config: str = "robust") -> None:
    p.add_argument("--plant", choices=PLANTS, default="ideal",
                   help="plant: ideal joint tracking, first-order steer lag, or MuJoCo physics "
                   "(extra swmr[sim]) (default: ideal)")
    p.add_argument("--lag-tau", type=positive_float, default=0.05, metavar="S",
                   help="steer lag time constant of --plant lag [s] (default: 0.05)")
    p.add_argument("--dt", type=period, default=None, metavar="S",
                   help="control period t_s [s], in [0.0001, 1] (default: 0.025, Table I)")
    add_sensors_option(p)
    p.add_argument("--config", default=config, metavar="NAME|FILE.toml",
                   help=f"controller configuration: 'paper' (Table I), 'robust' (the improvements "
                   "beyond the paper: the stop, drive and steer limits, noise and direction "
                   f"guarantees) or a TOML file (see `swmr config --dump`) (default: {config})")
    p.add_argument("--out", default=default_out, metavar="DIR",
                   help=f"output directory (default: {default_out})")
    p.add_argument("--log", metavar="FILE.mcap",
                   help="also write the run as an MCAP file of ROS 2 messages (extra swmr[log]; "
                   "opens in Foxglove / PlotJuggler)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures (no matplotlib needed)")
    p.add_argument("--quiet", "-q", action="store_true", help="print nothing on success (no progress bar)")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON instead of the table")


SENSORS_HELP = ("joint sensors the controller is fed: 'ideal' (the plant's exact joints, default), "
                "'realistic' (4096-count steer encoder with 0.1 deg noise, steer rate differenced, "
                "drive speed +-2 %% + 0.05 rad/s, one period old) or a TOML file ([sensors] table; "
                "see docs/howto/sensors.md)")


def add_sensors_option(p: argparse.ArgumentParser, many: bool = False) -> None:
    if many:
        p.add_argument("--sensors", type=sensor_list, default=["ideal"], metavar="LIST",
                       help="comma-separated sensor models, each run with every configuration "
                       "and plant: " + SENSORS_HELP)
    else:
        p.add_argument("--sensors", default="ideal", metavar="ideal|realistic|FILE.toml",
                       help=SENSORS_HELP)


def add_robot_options(p: argparse.ArgumentParser, with_preset: bool = True) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--robot", metavar="ROBOT.toml|ROBOT.urdf|PRESET",
                   help="robot model file: TOML (see `swmr robot export`) or URDF (extra swmr[urdf]), "
                        f"or a preset name ({', '.join(sorted(PRESETS))})")
    if with_preset:
        g.add_argument("--preset", choices=sorted(PRESETS), help="built-in robot (default: mpo700)")
    add_urdf_options(p)


def add_urdf_options(p: argparse.ArgumentParser) -> None:
    u = p.add_argument_group("URDF robots")
    u.add_argument("--steer-joints", metavar="J1,J2,...", help="steer joint names, one per wheel")
    u.add_argument("--drive-joints", metavar="J1,J2,...", help="drive joint names, same order")
    u.add_argument("--steer-accel-max", type=positive_float, metavar="RAD/S2",
                   help="steer acceleration limit (URDF has none) [rad/s^2]")
    u.add_argument("--wheel-radius", type=positive_float, metavar="M",
                   help="wheel radius if the wheel links have no collision cylinder [m]")
    u.add_argument("--drive-accel-max", type=positive_float, metavar="RAD/S2",
                   help="drive acceleration limit (URDF has none; default: no limit) [rad/s^2]")
    u.add_argument("--steer-jerk-max", type=positive_float, metavar="RAD/S3",
                   help="steer jerk limit (URDF has none; default: no limit) [rad/s^3]")

