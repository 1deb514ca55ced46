"""The ``swmr`` command line. The only module that parses arguments."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import os
import sys
import tempfile
from pathlib import Path

from .. import __version__
from ..core.params import PRESETS as PARAM_PRESETS, ControllerParams
from ..simulation.baselines import BASELINES
from .compare import CONFIG_NAMES, compare, compare_periods, format_period_table, format_table, preset
from ..core.errors import ConfigError, MissingDependencyError, SwmrError
from ..formats.io import load_params, load_robot, params_to_toml, robot_to_toml
from ..simulation.metrics import compute_metrics, summary_rows
from ..core.robots import PRESETS
from ..simulation.sensors import SENSOR_PRESETS, SensorModel, resolve_sensors
from ..simulation.sim import PLANTS, SimLog, check_log_size, make_plant, simulate
from ..simulation.trajectories import BenchmarkTrajectory, RandomCommands

__all__ = [
    "ANIMATE_BYTES_MAX", "ANIMATE_DPI", "ANIMATE_FPS", "ANIMATE_FRAMES_MAX", "ANIMATE_SPEED", "build_parser",
    "cmd_animate", "cmd_benchmark", "cmd_compare", "cmd_config", "cmd_export_mjcf", "cmd_replay",
    "cmd_robot_check", "cmd_robot_export", "cmd_ros2", "cmd_simulate", "cmd_sweep", "EXIT_ERROR",
    "EXIT_INTERRUPTED", "EXIT_MISSING_EXTRA", "EXIT_OK", "EXIT_USAGE", "main", "PAPER_DT_MIN", "run_command",
    "RUN_FIGURES", "RUN_FILES", "SENSORS_FILE", "SENSORS_HELP",
]

EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_MISSING_EXTRA, EXIT_INTERRUPTED = 0, 1, 2, 3, 130

# Bounds of `swmr animate`'s options: a GIF's frame delay is counted in 1/100 s (browsers show
# delays below 2/100 s as 10/100 s), and the figure is 7 in x dpi square.
ANIMATE_FPS = (0.1, 50.0)  # [frames/s]
ANIMATE_DPI = (20.0, 300.0)  # [dots per inch] -> 140-2100 px
ANIMATE_SPEED = (0.01, 1000.0)  # [x real time]
ANIMATE_FRAMES_MAX = 20_000
ANIMATE_BYTES_MAX = 2 << 30  # frames x pixels [B] held by Pillow until the GIF is written


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors: the message, then where the usage is."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see `{self.prog} --help`)\n")


def _positive_float(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not x > 0 or x == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number > 0")
    return x


def _bounded(lo: float, hi: float, unit: str):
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


def _period(text: str) -> float:
    """One control period [s] in the validated range of ControllerParams.dt."""
    values = _period_list(text)
    if len(values) != 1:
        raise argparse.ArgumentTypeError(f"{text!r}: give one control period [s]")
    return values[0]


def _add_run_options(p: argparse.ArgumentParser, default_out: str, config: str = "robust") -> None:
    p.add_argument("--plant", choices=PLANTS, default="ideal",
                   help="plant: ideal joint tracking, first-order steer lag, or MuJoCo physics "
                   "(extra swmr[sim]) (default: ideal)")
    p.add_argument("--lag-tau", type=_positive_float, default=0.05, metavar="S",
                   help="steer lag time constant of --plant lag [s] (default: 0.05)")
    p.add_argument("--dt", type=_period, default=None, metavar="S",
                   help="control period t_s [s], in [0.0001, 1] (default: 0.025, Table I)")
    _add_sensors_option(p)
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


def _add_sensors_option(p: argparse.ArgumentParser, many: bool = False) -> None:
    if many:
        p.add_argument("--sensors", type=_sensor_list, default=["ideal"], metavar="LIST",
                       help="comma-separated sensor models, each run with every configuration "
                       "and plant: " + SENSORS_HELP)
    else:
        p.add_argument("--sensors", default="ideal", metavar="ideal|realistic|FILE.toml",
                       help=SENSORS_HELP)


def _sensor_list(text: str) -> list[str]:
    items = [x.strip() for x in text.split(",")]
    if not all(items):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a comma-separated list of "
                                         f"{', '.join(SENSOR_PRESETS)} or TOML files")
    return items


def _sensors(spec: str) -> SensorModel:
    """The sensor model named on the command line (``--sensors``)."""
    try:
        return resolve_sensors(spec)
    except ConfigError as exc:
        if spec in SENSOR_PRESETS or spec.endswith(".toml") or Path(spec).exists():
            raise
        raise ConfigError(f"--sensors {spec!r}: expected one of "
                          f"{', '.join(repr(p) for p in SENSOR_PRESETS)} or a TOML file "
                          "(no such file)") from exc


def _add_robot_options(p: argparse.ArgumentParser, with_preset: bool = True) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--robot", metavar="ROBOT.toml|ROBOT.urdf|PRESET",
                   help="robot model file: TOML (see `swmr robot export`) or URDF (extra swmr[urdf]), "
                        f"or a preset name ({', '.join(sorted(PRESETS))})")
    if with_preset:
        g.add_argument("--preset", choices=sorted(PRESETS), help="built-in robot (default: mpo700)")
    _add_urdf_options(p)


def _add_urdf_options(p: argparse.ArgumentParser) -> None:
    u = p.add_argument_group("URDF robots")
    u.add_argument("--steer-joints", metavar="J1,J2,...", help="steer joint names, one per wheel")
    u.add_argument("--drive-joints", metavar="J1,J2,...", help="drive joint names, same order")
    u.add_argument("--steer-accel-max", type=_positive_float, metavar="RAD/S2",
                   help="steer acceleration limit (URDF has none) [rad/s^2]")
    u.add_argument("--wheel-radius", type=_positive_float, metavar="M",
                   help="wheel radius if the wheel links have no collision cylinder [m]")
    u.add_argument("--drive-accel-max", type=_positive_float, metavar="RAD/S2",
                   help="drive acceleration limit (URDF has none; default: no limit) [rad/s^2]")
    u.add_argument("--steer-jerk-max", type=_positive_float, metavar="RAD/S3",
                   help="steer jerk limit (URDF has none; default: no limit) [rad/s^3]")


def _split(text):
    return [x.strip() for x in text.split(",") if x.strip()] if text else None


def _model_from(path: str, args, *, with_joint_map: bool = False):
    limits = {k: getattr(args, k) for k in ("drive_accel_max", "steer_jerk_max")
              if getattr(args, k, None) is not None}
    return load_robot(
        path,
        steer_joints=_split(getattr(args, "steer_joints", None)),
        drive_joints=_split(getattr(args, "drive_joints", None)),
        steer_accel_max=getattr(args, "steer_accel_max", None),
        wheel_radius=getattr(args, "wheel_radius", None),
        with_joint_map=with_joint_map,
        **limits,
    )


def _plant_list(text: str) -> list[str]:
    plants = [p.strip() for p in text.split(",") if p.strip()]
    if not plants:
        raise argparse.ArgumentTypeError(f"{text!r}: give at least one plant ({', '.join(PLANTS)})")
    return plants


def _period_list(text: str) -> list[float]:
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


def _make_dir(path: Path, what: str) -> bool:
    """Create directory ``path`` with its parents; True if it did not exist. ``what`` names
    it in the error (an existing file in the way, no permission, ...)."""
    if path.exists() and not path.is_dir():
        raise ConfigError(f"{what} {str(path)!r} is an existing file, not a directory (give a directory; "
                          "it is created if missing)")
    existed = path.is_dir()
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"{what} {str(path)!r}: cannot create the directory: {exc.strerror or exc}") from None
    return not existed


def _out_file(path: str, option: str) -> Path:
    """An output file, checked before any run: its missing parent directories are created
    (as --out does) and the file must be writable there. Nothing is left behind by the check."""
    out = Path(path)
    if out.is_dir():
        raise ConfigError(f"{option} {path!r} is a directory: give a file name")
    _make_dir(out.parent, f"{option} {path!r}: its directory")
    existed = out.exists()
    try:
        with out.open("ab"):  # appends nothing: an existing file is left as it is
            pass
    except OSError as exc:
        raise ConfigError(f"{option} {path!r}: cannot write this file: {exc.strerror or exc}") from None
    if not existed:
        out.unlink(missing_ok=True)
    return out


@contextlib.contextmanager
def _replacing(target: Path):
    """Write to a temporary file beside ``target`` (same suffix), renamed onto it only when
    the block succeeds: an interrupted or failed write leaves the old file, or none."""
    tmp = target.with_name(f".{target.stem}.swmr-partial{target.suffix}")
    try:
        yield tmp
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)


class _Interrupted(Exception):
    """Ctrl-C, with a note on what was left (``main`` prints it and exits 130)."""


class _OutDir:
    """The output directory of a run (``--out``), checked before the run.

    While a run writes its files, a marker file ``INCOMPLETE`` says so; it is removed once
    every file is written, so an interrupted or failed run leaves a directory clearly marked
    incomplete. A hidden manifest lists the files the last run wrote there with their SHA-256:
    a new run removes those it does not write again (e.g. the figures of a previous run, with
    ``--no-plots``) if they still have the content swmr wrote, and never any other file (one
    edited since, or listed by a manifest swmr did not write, is kept).
    """

    MARKER = "INCOMPLETE"
    MANIFEST = ".swmr-outputs.json"

    def __init__(self, path: str, option: str = "--out") -> None:
        self.path = Path(path)
        self.option = option
        self.created = _make_dir(self.path, option)
        try:
            fd, probe = tempfile.mkstemp(dir=self.path, prefix=".swmr-write-test-")
            os.close(fd)
            os.unlink(probe)
        except OSError as exc:
            self.discard()
            raise ConfigError(f"{option} {path!r}: cannot write in this directory: {exc.strerror or exc}") from None

    def check(self, names) -> None:
        """Before the run: none of the files to write is a directory or unwritable."""
        for name in names:
            p = self.path / name
            if p.is_dir() or (p.exists() and not os.access(p, os.W_OK)):
                raise ConfigError(f"{self.option} {str(self.path)!r}: cannot write {name} there "
                                  f"({'a directory' if p.is_dir() else 'read-only'} of that name)")

    def discard(self) -> None:
        """Remove the directory if this run created it and left it empty."""
        if self.created:
            with contextlib.suppress(OSError):
                self.path.rmdir()

    @staticmethod
    def _sha256(path: Path) -> str | None:
        import hashlib

        if path.is_symlink() or not path.is_file():
            return None
        digest = hashlib.sha256()
        with path.open("rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                digest.update(block)
        return digest.hexdigest()

    def _previous(self) -> dict[str, str]:
        """The files of the last run's manifest -> the SHA-256 swmr wrote them with."""
        try:
            files = json.loads((self.path / self.MANIFEST).read_text(encoding="utf-8"))["files"]
        except (OSError, ValueError, KeyError, TypeError):
            return {}
        if not isinstance(files, dict):
            return {}  # an older manifest without hashes: nothing is known to be swmr's
        # Plain names only: the manifest never reaches outside the directory.
        return {f: h for f, h in files.items() if isinstance(f, str) and isinstance(h, str)
                and f == Path(f).name and f not in ("", ".", "..")}

    def _write_manifest(self, command: str, names) -> None:
        files = {}
        for name in names:
            digest = self._sha256(self.path / name)
            if digest is not None:
                files[name] = digest
        (self.path / self.MANIFEST).write_text(
            json.dumps({"command": f"swmr {command}", "files": files}, indent=2), encoding="utf-8")

    @contextlib.contextmanager
    def writing(self, command: str, names):
        """Mark the directory incomplete, remove the previous run's files not in ``names``,
        run the block that writes ``names``, then remove the mark."""
        names = list(names)
        marker = self.path / self.MARKER
        marker.write_text(
            f"swmr {command} was writing this directory and did not finish (interrupted or "
            f"failed): its files ({', '.join(names)}) may be missing, partial or from an earlier "
            "run. Run the command again to replace them.\n", encoding="utf-8")
        try:
            previous = self._previous()
            for name in set(previous) - set(names):
                stale = self.path / name
                if self._sha256(stale) == previous[name]:  # as swmr wrote it: swmr's to remove
                    stale.unlink()
            # Until this run has written its files, none is listed (an interrupted run's are
            # partial: a later run replaces those it writes and removes none of them).
            self._write_manifest(command, ())
            yield self.path
            self._write_manifest(command, names)
        except KeyboardInterrupt:
            raise _Interrupted(f"{self.path}/ is incomplete (see {marker})") from None
        marker.unlink()


def _check_scheduler(address: str) -> None:
    """Fail in seconds, not after Dask's 30 s connect timeout, when nothing listens there."""
    import socket
    from urllib.parse import urlsplit

    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    if parts.scheme != "tcp":
        return  # tls://, inproc://, ...: Dask's own checks
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host = port = None
    if not host or port is None:
        raise ConfigError(f"--scheduler {address!r}: expected tcp://HOST:PORT")
    try:
        socket.create_connection((host, port), timeout=5.0).close()
    except OSError as exc:
        raise ConfigError(
            f"--scheduler {address!r}: no Dask scheduler reachable there ({exc.strerror or exc}); "
            "start one with `dask scheduler` or drop --scheduler to use the local cores"
        ) from None


def _model(args):
    robot = getattr(args, "robot", None)
    if robot:
        if robot in PRESETS and not Path(robot).exists():  # --robot mpo700: the preset, as in `swmr ros2`
            return PRESETS[robot]()
        if not Path(robot).exists():
            raise ConfigError(f"--robot {robot!r}: neither an existing robot file (.toml or .urdf) "
                              f"nor a preset ({', '.join(sorted(PRESETS))})")
        return _model_from(robot, args)
    return PRESETS[getattr(args, "preset", None) or "mpo700"]()


class _Progress:
    """A tqdm bar on stderr when it is a terminal and not --quiet; silent otherwise."""

    def __init__(self, args, desc: str, unit: str = "step") -> None:
        self.bar = None
        self.enabled = not getattr(args, "quiet", False) and sys.stderr.isatty()
        self.desc = desc
        self.unit = unit

    def __call__(self, k: int, total: int) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm

            import shutil

            size = shutil.get_terminal_size((80, 24))  # a pty may report 0 x 0: tqdm then
            cols, rows = size.columns or 80, size.lines or 24  # prints nothing, so pass both
            self.bar = tqdm(total=total, desc=self.desc, unit=self.unit, file=sys.stderr,
                            leave=False, ncols=min(cols, 100), nrows=max(rows, 2))
        self.bar.update(k - self.bar.n)
        if k >= total:
            self.close()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _add_benchmark_command(sub) -> None:
    b = sub.add_parser("benchmark", help="run the paper's 30 s benchmark on the MPO-700",
                       description="Run the paper's 5-part benchmark (section IV-A) on the built-in "
                       "MPO-700 and write metrics.json, the log (npz + csv) and Fig. 8-style PNGs.")
    _add_run_options(b, "benchmark_out", config="paper")  # Fig. 8 as the paper has it
    b.set_defaults(func=cmd_benchmark)


def _add_simulate_command(sub) -> None:
    s = sub.add_parser("simulate", help="run any robot on the benchmark or random commands",
                       description="Simulate a robot (TOML file or preset) on a scenario.")
    _add_robot_options(s)
    s.add_argument("--scenario", choices=("benchmark", "random", "stress"), default="benchmark",
                   help="benchmark trajectory; 'random': seeded random discontinuous commands the "
                   "robot can follow (wheel speeds within its drive limit); 'stress': the same with "
                   "tiny (1e-10) and huge (1e12) twists, as `swmr compare` runs (default: benchmark)")
    s.add_argument("--duration", type=_positive_float, default=None, metavar="S",
                   help="simulated time [s] (default: 30 for benchmark, 250 for random/stress); "
                   "a run whose log would exceed 1 GiB is refused")
    s.add_argument("--seed", type=int, default=0, help="seed of --scenario random (default: 0)")
    _add_run_options(s, "simulate_out")
    s.set_defaults(func=cmd_simulate)


def _add_compare_command(sub) -> None:
    c = sub.add_parser("compare", help="run configurations side by side (benchmark + stress)",
                       description="Run controller configurations on the paper's benchmark and on a "
                       "seeded random-command stress run, on each plant, and print and save "
                       "(compare.json, compare.png, slip.png) a table of the metrics.")
    c.add_argument("configs", nargs="*", default=["paper", "robust"], metavar="CONFIG",
                   help="'paper', 'robust', a TOML file, or a baseline: 'wpilib' (per-wheel IK + "
                   "optimize + desaturate; real wpimath with swmr[frc]), 'cosine' (+ cosine "
                   "scaling), 'pathplanner' (PathPlannerLib's SwerveSetpointGenerator, swmr[frc]), "
                   "'setpoint' (its rule, hand-written) (default: paper robust)")
    _add_robot_options(c)
    c.add_argument("--plants", type=_plant_list, default=["ideal", "lag"], metavar="LIST",
                   help="comma-separated plants: ideal, lag, mujoco (default: ideal,lag)")
    c.add_argument("--lag-tau", type=_positive_float, default=0.05, metavar="S",
                   help="steer lag time constant [s] (default: 0.05)")
    _add_sensors_option(c, many=True)
    c.add_argument("--stress-steps", type=int, default=10_000, metavar="N",
                   help="control periods of the random stress run (default: 10000)")
    c.add_argument("--seed", type=int, default=0, help="seed of the stress run (default: 0)")
    c.add_argument("--dt", type=_period_list, default=None, metavar="LIST",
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


def _add_config_command(sub) -> None:
    k = sub.add_parser("config", help="print the controller configuration as TOML",
                       description="Print a controller configuration (defaults: the paper's Table I) "
                       "as TOML with units, to edit and pass with --config.")
    k.add_argument("--dump", action="store_true", help="print the configuration (the default action)")
    k.add_argument("--preset", "--config", dest="preset", choices=PARAM_PRESETS,
                   default="paper", help="configuration to print (default: paper)")
    k.set_defaults(func=cmd_config)


def _add_replay_command(sub) -> None:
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
    _add_robot_options(rp)
    _add_run_options(rp, "replay_out")
    rp.set_defaults(func=cmd_replay)


def _add_sweep_command(sub) -> None:
    w = sub.add_parser("sweep", help="evaluate a grid / random sample of parameters x robots x scenarios",
                       description="Run the tasks of a sweep spec (TOML, see swmr.front.sweep) and write "
                       "one row of metrics per run to CSV or Parquet. Uses all local cores by "
                       "default, or an existing Dask cluster with --scheduler (extra swmr[sweep]).")
    w.add_argument("spec", metavar="SPEC.toml")
    w.add_argument("-o", "--output", default="sweep.csv", metavar="ROWS.csv|ROWS.parquet",
                   help="rows file (default: sweep.csv)")
    w.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes (default: all cores; 1 = sequential)")
    w.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask distributed scheduler")
    w.add_argument("--sensors", default=None, metavar="ideal|realistic|FILE.toml",
                   help="run every task with this sensor model instead of the spec's `sensors` "
                   "(default: the spec's, else ideal): " + SENSORS_HELP.split(": ", 1)[1])
    w.add_argument("--dry-run", action="store_true", help="print the number of tasks and exit")
    w.add_argument("--quiet", "-q", action="store_true", help="print nothing on success (no progress bar)")
    w.set_defaults(func=cmd_sweep)


def _add_export_mjcf_command(sub) -> None:
    x = sub.add_parser("export-mjcf", help="write the MuJoCo model (MJCF) of a robot",
                       description="Write the MJCF model swmr's MuJoCo plant uses for a robot "
                       "(chassis, steer and drive hinges, velocity servos), for your own scenes.")
    x.add_argument("robot", metavar="ROBOT.toml|PRESET", help="robot TOML file or preset name")
    x.add_argument("-o", "--output", metavar="FILE", help="file to write (default: stdout)")
    _add_urdf_options(x)
    x.set_defaults(func=cmd_export_mjcf)


def _add_animate_command(sub) -> None:
    a = sub.add_parser("animate", help="top-view GIF of a log (robot, wheels, ICRs, singular zones)",
                       description="Render a log written by benchmark/simulate (log.npz) as a "
                       "top-view GIF: the robot and its wheels, ICR* and ICR_curr, the hips' "
                       "singular zones. Needs matplotlib and Pillow (extra swmr[sim] or [plot] + pillow).")
    a.add_argument("log", metavar="LOG.npz")
    a.add_argument("-o", "--output", default="animation.gif", metavar="FILE.gif",
                   help="GIF to write (default: animation.gif)")
    a.add_argument("--fps", type=_bounded(*ANIMATE_FPS, "frames per second"), default=20.0,
                   help=f"frames per second, in [{ANIMATE_FPS[0]:g}, {ANIMATE_FPS[1]:g}] (default: 20)")
    a.add_argument("--speed", type=_bounded(*ANIMATE_SPEED, "x real time"), default=1.0,
                   help=f"playback speed, x real time, in [{ANIMATE_SPEED[0]:g}, {ANIMATE_SPEED[1]:g}] "
                   "(default: 1)")
    a.add_argument("--start", type=_bounded(0.0, 1e9, "s"), default=0.0, metavar="S",
                   help="first time [s] (default: 0)")
    a.add_argument("--end", type=_bounded(0.0, 1e9, "s"), default=None, metavar="S",
                   help="last time [s] (default: end)")
    a.add_argument("--dpi", type=_bounded(*ANIMATE_DPI, "dots per inch"), default=100.0,
                   help=f"resolution: the GIF is 7 in x DPI pixels square, DPI in [{ANIMATE_DPI[0]:g}, "
                   f"{ANIMATE_DPI[1]:g}] (default: 100, 700 px)")
    a.add_argument("--quiet", "-q", action="store_true", help="print nothing on success (no progress bar)")
    a.set_defaults(func=cmd_animate)


def _add_robot_command(sub) -> None:
    r = sub.add_parser("robot", help="export or check robot model files")
    rs = r.add_subparsers(dest="robot_command", metavar="ACTION")
    rs.required = True
    e = rs.add_parser("export", help="write a preset as TOML")
    e.add_argument("preset", choices=sorted(PRESETS))
    e.add_argument("-o", "--output", metavar="FILE", help="file to write (default: stdout)")
    e.set_defaults(func=cmd_robot_export)
    c = rs.add_parser("check", help="validate a robot file (TOML or URDF) and print its summary")
    c.add_argument("file", metavar="ROBOT.toml|ROBOT.urdf")
    c.add_argument("--toml", action="store_true", help="print the model as TOML instead of JSON")
    _add_urdf_options(c)
    c.set_defaults(func=cmd_robot_check)


def _add_ros2_command(sub) -> None:
    r = sub.add_parser("ros2", help="run the controller as a live ROS 2 node (DDS, no ROS install)",
                       description="Run the controller as a ROS 2 node over plain DDS (Eclipse "
                       "Cyclone DDS, extra swmr[ros2]): subscribes cmd_vel and joint_states, "
                       "publishes swmr/steer_commands, swmr/drive_commands (Float64MultiArray, for "
                       "forward_command_controller), swmr/joint_commands (JointState), odom and "
                       "/diagnostics. Ctrl-C or SIGTERM brakes, publishes a zero command and exits.")
    r.add_argument("--robot", "--preset", dest="robot", default="mpo700", metavar="PRESET|ROBOT.toml|ROBOT.urdf",
                   help=f"robot: a preset ({', '.join(sorted(PRESETS))}) or a model file (default: mpo700)")
    _add_urdf_options(r)
    r.add_argument("--config", default="robust", metavar="NAME|FILE.toml",
                   help="controller configuration: 'robust' (default: the stop, limit, noise and "
                   "direction guarantees), 'paper' or a TOML file")
    r.add_argument("--dt", type=_period, default=None, metavar="S",
                   help="control period t_s [s], in [0.0001, 1] (default: the configuration's)")
    g = r.add_argument_group("ROS 2")
    g.add_argument("-r", "--remap", action="append", default=[], metavar="FROM:=TO",
                   help="rename a topic, as ROS 2's -r (e.g. cmd_vel:=/robot/cmd_vel; __ns:=/NS)")
    g.add_argument("--namespace", default="/", metavar="NS", help="namespace of the relative topic names (default: /)")
    g.add_argument("--domain-id", type=int, default=None, metavar="ID",
                   help="DDS domain id in [0, 232] (default: $ROS_DOMAIN_ID, else 0)")
    g.add_argument("--qos-depth", type=int, default=10, metavar="N",
                   help="keep-last depth of every topic (default: 10; readers best effort, odom and "
                   "/diagnostics transient local)")
    g.add_argument("--stamped", action="store_true", help="cmd_vel is geometry_msgs/TwistStamped")
    g.add_argument("--cmd-vel-timeout", type=float, default=0.5, metavar="S",
                   help="with --stamped: a cmd_vel stamped further than this from now is ignored; inf: no check (default: 0.5)")
    g.add_argument("--max-sample-size", type=int, default=16 * 1024, metavar="BYTES",
                   help="a larger cmd_vel or joint_states sample is dropped unread (default: 16384)")
    g.add_argument("--steer-velocity", action="store_true",
                   help="swmr/steer_commands carries steer velocities [rad/s] instead of positions [rad]")
    g.add_argument("--odom-frame", default="odom", metavar="FRAME", help="odometry frame id (default: odom)")
    g.add_argument("--base-frame", default="base_link", metavar="FRAME", help="base frame id (default: base_link)")
    g.add_argument("--no-odom-tf", dest="enable_odom_tf", action="store_false",
                   help="publish no odom -> base frame transform on /tf (parameter enable_odom_tf)")
    g.add_argument("--publish-rate", type=float, default=50.0, metavar="HZ",
                   help="odom and /tf at most this often, as diff_drive_controller (default: 50; inf: every step)")
    g.add_argument("--tf-frame-prefix", default="~", metavar="PREFIX",
                   help="prefix of both frame ids, as diff_drive_controller: '~' the namespace (default), '' none")
    g.add_argument("--joint-state-timeout", type=_positive_float, default=0.1, metavar="S",
                   help="a joint value older than this is stale: measurement-fault path (default: 0.1)")
    g.add_argument("--brake-time", type=float, default=2.0, metavar="S",
                   help="longest braking when stopping, before the zero command [s] (default: 2)")
    g.add_argument("--ros-distro", default=None, metavar="NAME",
                   help="the ROS 2 distribution met, for ros_discovery_info's GID size (humble: 24 bytes, "
                   "iron and later: 16; default: $ROS_DISTRO, else jazzy)")
    g.add_argument("--no-watchdog", dest="watchdog", action="store_false",
                   help="no watchdog process (it publishes zero velocity commands when the node dies or stalls)")
    g.add_argument("--watchdog-timeout", type=_positive_float, default=0.25, metavar="S",
                   help="no period for this long: the watchdog takes the node as stalled (default: 0.25)")
    g.add_argument("--use-sim-time", action="store_true",
                   help="stamp messages with /clock (rosgraph_msgs/Clock), as ROS 2's use_sim_time; the "
                   "loop still runs every dt on the monotonic clock")
    g.add_argument("--localhost", action="store_true",
                   help="Cyclone DDS on 127.0.0.1 only, no multicast (peers on this machine)")
    r.add_argument("--duration", type=_positive_float, default=None, metavar="S",
                   help="stop after this long [s] (default: run until Ctrl-C or SIGTERM)")
    r.add_argument("--log", metavar="FILE.mcap",
                   help="record the messages received and sent (extra swmr[log]; `swmr replay` reads it)")
    r.add_argument("--quiet", "-q", action="store_true", help="print nothing")
    r.set_defaults(func=cmd_ros2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="swmr",
        description="Motion-discontinuity-robust ICR control of steerable wheeled mobile robots "
        "(Sorour et al., RA-L 2017).",
    )
    parser.add_argument("--version", action="version", version=f"swmr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    _add_benchmark_command(sub)
    _add_simulate_command(sub)
    _add_compare_command(sub)
    _add_config_command(sub)
    _add_replay_command(sub)
    _add_sweep_command(sub)
    _add_export_mjcf_command(sub)
    _add_animate_command(sub)
    _add_robot_command(sub)
    _add_ros2_command(sub)
    return parser


def _config(spec: str, baselines: bool = False):
    """A configuration named on the command line (``--config`` of benchmark/simulate/replay,
    or a positional CONFIG of compare when ``baselines``)."""
    if spec in PARAM_PRESETS:
        return preset(spec)
    if baselines and spec in BASELINES:
        return BASELINES[spec]
    if spec.endswith(".toml") or Path(spec).exists():
        return load_params(spec)
    names = "', '".join(CONFIG_NAMES if baselines else PARAM_PRESETS)
    what = "configuration" if baselines else "--config"
    raise ConfigError(f"{what} {spec!r}: expected '{names}' or a TOML file (no such file)")


def _params(args) -> ControllerParams:
    params = _config(args.config)
    return dataclasses.replace(params, dt=args.dt) if args.dt is not None else params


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


def _short_period_hint(args, params, dt: float | None = None) -> None:
    """A note on stderr when the paper's configuration runs below 10 ms."""
    dt = params.dt if dt is None else dt
    if _is_paper(params) and dt < PAPER_DT_MIN and not getattr(args, "quiet", False):
        print(f"swmr: note: the paper's configuration limit-cycles at control periods below "
              f"{PAPER_DT_MIN:g} s (here t_s = {dt:g} s: jumps that never settle); `--config robust` "
              "is the configuration for short periods (1-25 ms)", file=sys.stderr)


def _run(args, model, trajectory, duration=None) -> int:
    if not args.no_plots:
        from .plots import ensure_available

        ensure_available()  # fail before the run, not after it
    if args.log:
        from ..core.errors import require

        require("mcap_ros2.writer", "log", "Writing MCAP logs")  # fail before the run
    params = _params(args)
    sensors = _sensors(args.sensors)
    plant = make_plant(args.plant, args.lag_tau)
    check_log_size(model.num_wheels, params.dt, duration or trajectory.duration,
                   truth=hasattr(plant, "ground_truth"))
    # Every output location is checked before the run: a bad one fails in no time.
    mcap = _out_file(args.log, "--log") if args.log else None
    names = (list(RUN_FILES) + ([] if sensors.is_ideal else [SENSORS_FILE])
             + ([] if args.no_plots else list(RUN_FIGURES)))
    out = _OutDir(args.out)
    _short_period_hint(args, params)
    bar = _Progress(args, f"{args.command} ({args.plant})")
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
            from .plots import plot_fig8, plot_icr_path

            title = (f"{model.name}, {type(trajectory).__name__}, {args.plant} plant, "
                     f"config {args.config}, t_s = {params.dt} s"
                     + ("" if sensors.is_ideal else f", sensors {args.sensors}"))
            plot_fig8(log, out.path / "fig8.png", title)
            plot_icr_path(log, out.path / "icr_path.png", title)
    elsewhere = []
    if mcap is not None:
        from ..formats.rosio import write_mcap

        with _replacing(mcap) as tmp:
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


def cmd_benchmark(args) -> int:
    model = PRESETS["mpo700"]()
    return _run(args, model, BenchmarkTrajectory(model))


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
    from ..formats.rosio import ReplayTrajectory, read_twist_stream

    model = _model(args)
    _check_bag(args.bag)
    try:
        times, twists = read_twist_stream(args.bag, args.topic)
    except UnicodeDecodeError as exc:
        raise ConfigError(f"replay: {args.bag}: not a text CSV (not UTF-8 at byte offset {exc.start}); "
                          "give a CSV with columns t, vx, vy, wz, a rosbag2 folder or an MCAP file") from None
    traj = ReplayTrajectory(times, twists, acceleration=args.acceleration)
    return _run(args, model, traj, traj.duration)


def cmd_simulate(args) -> int:
    model = _model(args)
    if args.scenario == "benchmark":
        traj = BenchmarkTrajectory(model)
        return _run(args, model, traj, args.duration)
    duration = args.duration or 250.0
    params = _params(args)
    check_log_size(model.num_wheels, params.dt, duration)  # before drawing the segments
    if args.scenario == "random":
        traj = RandomCommands.plausible(model, duration=duration, seed=args.seed)
    else:
        traj = RandomCommands(model, duration=duration, seed=args.seed)
    return _run(args, model, traj, duration)


def cmd_compare(args) -> int:
    if not args.no_plots:
        from .plots import ensure_available

        ensure_available()
    model = _model(args)
    if args.log:
        from ..core.errors import require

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
        sensors[name] = _sensors(spec)
    configs = {}
    for spec in args.configs:
        name = Path(spec).stem if spec.endswith(".toml") else spec
        if name in configs:
            alias = f" (as {name!r}, a TOML file being named by its file name)" if name != spec else ""
            raise ConfigError(f"configuration {spec!r} is given twice{alias}: each configuration runs "
                              "once; give distinct configurations")
        configs[name] = _config(spec, baselines=True)
    for name, config in configs.items():
        if isinstance(config, ControllerParams):
            check_log_size(model.num_wheels, config.dt, args.stress_steps * config.dt)
    mcap = _out_file(args.log, "--log") if args.log else None
    out = _OutDir(args.out)
    if args.dt is not None:
        return _compare_periods(args, model, configs, plants, out, sensors)
    names = ["compare.json"] + ([] if args.no_plots else ["compare.png", "slip.png"])
    logs: dict = {}
    runs = len(configs) * len(plants) * len(sensors) * 2
    done = [0]
    bar = _Progress(args, "compare")

    def on_run(name, scenario, plant):
        done[0] += 1
        bar(done[0], runs)

    for config in configs.values():
        if isinstance(config, ControllerParams):
            _short_period_hint(args, config)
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
            from .plots import plot_compare, plot_slip

            plot_compare(rows, out.path / "compare.png", f"{model.name}: {', '.join(configs)}")
            plot_slip(logs, out.path / "slip.png", f"{model.name}, benchmark: wheel slip")
    if mcap is not None:
        from ..formats.rosio import write_mcap

        with _replacing(mcap) as tmp:
            write_mcap({f"{c}/{p}": lg for (c, p), lg in logs.items()}, tmp)
    if args.json:
        print(json.dumps(rows, indent=2))
    elif not args.quiet:
        print(format_table(rows))
        print(f"wrote {', '.join(names)} to {out.path}/" + (f"; wrote {mcap}" if mcap else ""))
    return EXIT_OK


def _compare_periods(args, model, configs, plants, out: _OutDir, sensors) -> int:
    """``swmr compare --dt LIST``: the benchmark at every period; writes periods.json."""
    runs, done = len(configs) * len(plants) * len(args.dt) * len(sensors), [0]
    bar = _Progress(args, "compare --dt")

    def on_run(name, scenario, plant):
        done[0] += 1
        bar(done[0], runs)

    for config in configs.values():
        if isinstance(config, ControllerParams):
            _short_period_hint(args, config, min(args.dt))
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


def cmd_config(args) -> int:
    sys.stdout.write(params_to_toml(preset(args.preset), header=f"preset: {args.preset}"))
    return EXIT_OK



def cmd_sweep(args) -> int:
    from .sweep import SweepInterrupted, expand, load_spec, run_sweep, worker_count, write_rows

    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers = {args.workers}: must be >= 1")
    from .sweep import sensor_models

    if args.sensors is not None:
        _sensors(args.sensors)  # a bad value fails first, with the --sensors message
    spec = load_spec(args.spec)
    if args.sensors is not None:
        spec["sensor_models"] = sensor_models([args.sensors], source="--sensors")
    tasks = expand(spec)  # every task checked: parameters and run size
    if args.dry_run:
        print(f"{len(tasks)} tasks")  # each checked by expand(): parameters and log size
        return EXIT_OK
    output = Path(args.output)
    if output.suffix not in (".csv", ".parquet"):
        raise ConfigError(f"--output {args.output!r}: suffix must be .csv or .parquet")
    from ..core.errors import require

    # Fail before hours of runs, not after them.
    if output.suffix == ".parquet":
        require("pyarrow.parquet", "sweep", "Writing Parquet")
    if args.scheduler:
        require("dask.distributed", "sweep", "Sweeps on a Dask cluster")
        _check_scheduler(args.scheduler)
    _out_file(args.output, "--output")
    workers = None if args.scheduler else worker_count(args.workers, len(tasks))
    if args.workers is not None and workers is not None and workers < args.workers and not args.quiet:
        print(f"swmr: note: --workers {args.workers}: using {workers} ({len(tasks)} tasks, "
              f"{worker_count(None, 1 << 30)} cores)", file=sys.stderr)
    bar = _Progress(args, "sweep")
    try:
        rows = run_sweep(tasks, workers=workers, scheduler=args.scheduler, progress=bar)
    except SweepInterrupted as exc:
        bar.close()
        done = [r for r in exc.rows if r is not None]
        if not done:
            raise _Interrupted("no run had finished: nothing written") from None
        partial = output.with_name(f"{output.stem}.partial{output.suffix}")
        write_rows(done, partial)
        raise _Interrupted(f"wrote the {len(done)} of {len(tasks)} runs done to {partial} "
                           "(column task: which ones)") from None
    finally:
        bar.close()
    try:
        with _replacing(output) as tmp:
            write_rows(rows, tmp)
    except OSError as exc:  # the rows are not lost: saved where they can be
        fd, rescue = tempfile.mkstemp(prefix="swmr-sweep-", suffix=output.suffix)
        os.close(fd)
        write_rows(rows, rescue)
        raise ConfigError(f"--output {args.output!r}: cannot write it ({exc.strerror or exc}); "
                          f"the {len(rows)} rows are saved in {rescue}") from None
    if not args.quiet:
        print(f"{len(rows)} runs -> {args.output}")
    return EXIT_OK


def _write_text_output(args, text: str) -> None:
    """``-o FILE`` (checked before anything is computed by the caller) or stdout."""
    if args.output:
        with _replacing(Path(args.output)) as tmp:
            tmp.write_text(text)
    else:
        sys.stdout.write(text)


def cmd_ros2(args) -> int:
    from .ros2node import NodeConfig, serve

    if args.robot not in PRESETS and not Path(args.robot).exists():
        raise ConfigError(f"--robot {args.robot!r}: neither a preset ({', '.join(sorted(PRESETS))}) "
                          "nor an existing robot file (.toml or .urdf)")
    model, joints = ((PRESETS[args.robot](), None) if args.robot in PRESETS
                     else _model_from(args.robot, args, with_joint_map=True))
    params = _params(args)
    config = NodeConfig(
        namespace=args.namespace, remap=tuple(args.remap) + tuple(getattr(args, "ros_remap", ())),
        domain_id=args.domain_id,
        qos_depth=args.qos_depth, stamped=args.stamped,
        steer_command="velocity" if args.steer_velocity else "position",
        odom_frame=args.odom_frame, base_frame=args.base_frame, enable_odom_tf=args.enable_odom_tf,
        tf_frame_prefix=args.tf_frame_prefix, ros_distro=args.ros_distro, use_sim_time=args.use_sim_time,
        watchdog=args.watchdog, watchdog_timeout=args.watchdog_timeout, publish_rate=args.publish_rate,
        joint_state_timeout=args.joint_state_timeout, brake_time=args.brake_time,
        localhost=args.localhost, cmd_vel_timeout=args.cmd_vel_timeout, max_sample_size=args.max_sample_size,
    )
    if not args.quiet:  # the node's warnings (a dropped sample, a mismatched peer) on stderr
        import logging

        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("swmr ros2: %(message)s"))
        logging.getLogger("swmr.ros2").addHandler(handler)
    if args.log:
        from ..core.errors import require

        require("mcap", "log", "Writing MCAP logs")
        _out_file(args.log, "--log")

    def ready(node) -> None:
        if not args.quiet:
            topics = ", ".join(f"{k} {v}" for k, v in config.topics.items())
            print(f"swmr ros2: {model.name}, config {args.config}, dt {params.dt} s, domain "
                  f"{config.domain_id}; topics: {topics}; Ctrl-C to stop", file=sys.stderr)

    return serve(model, params, config, duration=args.duration, log=args.log, on_ready=ready, joints=joints)


def cmd_export_mjcf(args) -> int:
    from ..simulation.mjsim import robot_to_mjcf

    if args.output:
        _out_file(args.output, "--output")
    if args.robot in PRESETS:
        model = PRESETS[args.robot]()
    elif not Path(args.robot).exists():
        raise ConfigError(f"export-mjcf: {args.robot!r} is neither a preset ({', '.join(sorted(PRESETS))}) "
                          "nor an existing robot file (TOML or URDF)")
    else:
        model = _model_from(args.robot, args)
    _write_text_output(args, robot_to_mjcf(model))
    return EXIT_OK


def cmd_animate(args) -> int:
    from .plots import animate, ensure_available, frame_indices

    path = Path(args.log)
    if not path.exists():
        raise ConfigError(f"log file {str(path)!r} does not exist (write one with `swmr benchmark`)")
    if Path(args.output).suffix.lower() != ".gif":
        raise ConfigError(f"-o {args.output!r}: the animation is a GIF: give a .gif file name")
    target = _out_file(args.output, "-o")
    ensure_available()
    log = SimLog.load(path)  # ConfigError naming the file if it is not a swmr .npz log
    dt = float(log.meta["params"]["dt"])
    t_end = float(log.t[-1]) if log.num_steps else 0.0
    end = t_end if args.end is None else min(args.end, t_end)
    if not (math.isfinite(args.start) and 0.0 <= args.start < end):
        raise ConfigError(f"--start {args.start:g} / --end {end:g}: need 0 <= start < end "
                          f"(the log runs from 0 to {t_end:.3f} s)")
    frames = len(frame_indices(log.num_steps, dt, fps=args.fps, speed=args.speed, start=args.start, end=end))
    pixels = round(7 * args.dpi) ** 2
    if frames > ANIMATE_FRAMES_MAX or frames * pixels > ANIMATE_BYTES_MAX:
        raise ConfigError(
            f"animate: {end - args.start:g} s at --fps {args.fps:g} x --speed {args.speed:g} is {frames} "
            f"frames of {round(7 * args.dpi)} px square ({frames * pixels / 1e9:.3g} GB held until the GIF is "
            f"written); the limit is {ANIMATE_FRAMES_MAX} frames and {ANIMATE_BYTES_MAX / 1e9:.3g} GB: lower "
            "--fps or --dpi, raise --speed, or animate a part with --start/--end")
    bar = _Progress(args, "animate", unit="frame")
    try:
        with _replacing(target) as tmp:
            animate(log, tmp, fps=args.fps, speed=args.speed, start=args.start, end=args.end,
                    dpi=args.dpi, progress=bar)
    finally:
        bar.close()
    if not args.quiet:
        print(f"wrote {target} ({frames} frames)")
    return EXIT_OK


def cmd_robot_export(args) -> int:
    if args.output:
        _out_file(args.output, "--output")
    _write_text_output(args, robot_to_toml(PRESETS[args.preset]()))
    return EXIT_OK


def cmd_robot_check(args) -> int:
    model, joints = _model_from(args.file, args, with_joint_map=True)
    if args.toml:  # with the [joints] table when the joints are not as the model's
        sys.stdout.write(robot_to_toml(model, joints))
        return EXIT_OK
    # Strict JSON: a limit the robot does not have (inf) is omitted, as in the TOML file, so
    # RobotModel.from_dict(d without "min_hip_distance") gives the model back.
    d = {**model.to_dict(), "min_hip_distance": model.min_hip_distance}
    print(json.dumps(d, indent=2, allow_nan=False))
    return EXIT_OK


def _describe_os_error(exc: OSError) -> str:
    where = " -> ".join(repr(str(f)) for f in (exc.filename, exc.filename2) if f is not None)
    return f"{where}: {exc.strerror or exc}" if where else str(exc.strerror or exc)


def run_command(args) -> int:
    """Run a parsed command; every failure becomes one line on stderr and an exit code:
    1 invalid input (or an operating-system error on a file), 3 a missing extra, 130 Ctrl-C."""
    try:
        return int(args.func(args))
    except MissingDependencyError as exc:
        hint = " (or pass --no-plots)" if exc.extra == "plot" and hasattr(args, "no_plots") else ""
        print(f"swmr: error: {exc}{hint}", file=sys.stderr)
        return EXIT_MISSING_EXTRA
    except SwmrError as exc:
        print(f"swmr: error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except BrokenPipeError:  # e.g. `swmr robot export mpo700 | head`
        with contextlib.suppress(OSError):  # no second error when Python flushes stdout at exit
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except (KeyboardInterrupt, _Interrupted) as exc:
        note = f": {exc}" if isinstance(exc, _Interrupted) else ""
        print(f"swmr: interrupted{note}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:  # a file that became unwritable mid-run, a full disk, ...
        print(f"swmr: error: {_describe_os_error(exc)}", file=sys.stderr)
        return EXIT_ERROR


# `swmr ros2` options that are not ROS parameters (the namespace and remapping are ROS
# arguments: -r __ns:=/NS, -r FROM:=TO).
_NOT_PARAMETERS = ("help", "func", "quiet", "remap", "namespace")


def _ros2_parameters(sub: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    """The ROS parameters of `swmr ros2`: every option, by its long name in snake case."""
    return {a.dest: a for a in sub._actions if a.option_strings and a.dest not in _NOT_PARAMETERS}


def _ros2_defaults(sub: argparse.ArgumentParser, values) -> dict:
    """ROS parameters (name, value as YAML read it) -> defaults of `swmr ros2`'s options (an
    option given on the command line still wins)."""
    import difflib

    actions = _ros2_parameters(sub)
    out = {}
    for name, value in values:
        action = actions.get(name)
        if action is None:
            close = difflib.get_close_matches(name, actions, n=1, cutoff=0.7)
            hint = f" (did you mean {close[0]}?)" if close else f" (parameters: {', '.join(sorted(actions))})"
            raise ConfigError(f"parameter {name!r} is not a parameter of swmr ros2{hint}")
        if isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction)):
            if not isinstance(value, bool):
                raise ConfigError(f"parameter {name} = {value!r}: expected true or false")
            out[name] = value
            continue
        if isinstance(value, list) and name in ("steer_joints", "drive_joints"):
            value = ",".join(str(v) for v in value)
        if isinstance(value, (list, dict)) or value is None or isinstance(value, bool):
            raise ConfigError(f"parameter {name} = {value!r}: expected a {'number' if action.type else 'string'}")
        text = str(value)
        if action.type is not None:
            try:
                out[name] = action.type(text)
            except (argparse.ArgumentTypeError, ValueError, TypeError) as exc:
                raise ConfigError(f"parameter {name} = {value!r}: {exc}") from None
        else:
            out[name] = text
    return out


def _apply_ros_args(parser: argparse.ArgumentParser, argv: list[str]) -> list[str]:
    """``swmr ros2 ... --ros-args -r ... -p NAME:=VALUE --params-file FILE``, as a launch file's
    Node() starts an executable: the remapping rules join -r's, the parameters (files in
    order, then -p) become the options' defaults. Returns the command line without them."""
    from .ros2node import load_params_file, node_name_from_remap, parse_ros_args, split_ros_args

    rest, ros = split_ros_args(argv)
    if not rest or rest[0] != "ros2":
        parser.error("--ros-args: only `swmr ros2` takes ROS arguments")
    (sub_action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    sub = sub_action.choices["ros2"]
    try:
        r = parse_ros_args(ros)
        namespace = "/"
        for rule in r.remap:
            if rule.startswith("__ns:="):
                namespace = rule.partition(":=")[2]
        fqn = namespace.rstrip("/") + "/" + node_name_from_remap(r.remap)
        values = [v for f in r.params_files for v in load_params_file(f, fqn)] + list(r.params)
        defaults = _ros2_defaults(sub, values)
    except ConfigError as exc:
        sub.error(str(exc))
    sub.set_defaults(**defaults, ros_remap=list(r.remap))
    return rest


def _parse(argv: list[str] | None) -> argparse.Namespace:
    """parse_args, with an unrecognised option reported by the command it was given to (its
    usage pointer, and the nearest option it has)."""
    import difflib

    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--ros-args" in argv:
        argv = _apply_ros_args(parser, argv)
    args, extra = parser.parse_known_args(argv)
    if not extra:
        return args
    sub = parser
    for name in ("command", "robot_command"):
        chosen = getattr(args, name, None)
        actions = [a for a in sub._actions if isinstance(a, argparse._SubParsersAction)]
        if chosen is None or not actions or chosen not in actions[0].choices:
            break
        sub = actions[0].choices[chosen]
    message = f"unrecognized arguments: {' '.join(extra)}"
    options = [o for a in sub._actions for o in a.option_strings if o.startswith("--")]
    close = (difflib.get_close_matches(extra[0].split("=", 1)[0], options, n=1, cutoff=0.75)
             if extra[0].startswith("-") else [])
    if close:
        message += f" (did you mean {close[0]}?)"
    sub.error(message)
    raise AssertionError("unreachable")  # pragma: no cover - error() exits


def main(argv: list[str] | None = None) -> int:
    try:
        args = _parse(argv)
    except KeyboardInterrupt:
        print("swmr: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return run_command(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
