"""What the commands share: the exit codes, and the robot, controller configuration and sensor
model named on the command line."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ...core.errors import ConfigError
from ...core.params import PRESETS as PARAM_PRESETS, ControllerParams
from ...core.robots import PRESETS
from ...formats.io import load_params, load_robot
from ...simulation.baselines import BASELINES
from ...simulation.sensors import SENSOR_PRESETS, SensorModel, resolve_sensors
from ..compare import CONFIG_NAMES, preset

__all__ = ["EXIT_ERROR", "EXIT_INTERRUPTED", "EXIT_MISSING_EXTRA", "EXIT_OK", "EXIT_USAGE", "config_of",
           "model_from", "model_of", "params_of", "sensors_of"]

EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_MISSING_EXTRA, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


def _split(text):
    return [x.strip() for x in text.split(",") if x.strip()] if text else None


def model_from(path: str, args, *, with_joint_map: bool = False):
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


def model_of(args):
    robot = getattr(args, "robot", None)
    if robot:
        if robot in PRESETS and not Path(robot).exists():  # --robot mpo700: the preset, as in `swmr ros2`
            return PRESETS[robot]()
        if not Path(robot).exists():
            raise ConfigError(f"--robot {robot!r}: neither an existing robot file (.toml or .urdf) "
                              f"nor a preset ({', '.join(sorted(PRESETS))})")
        return model_from(robot, args)
    return PRESETS[getattr(args, "preset", None) or "mpo700"]()


def config_of(spec: str, baselines: bool = False):
    """A configuration named on the command line (``--config`` of benchmark/simulate/replay,
    or a positional CONFIG of compare when ``baselines``)."""
    if spec in PARAM_PRESETS:
        return preset(spec)
    if baselines and spec in BASELINES:
        return BASELINES[spec]
    if spec.endswith(".toml") or Path(spec).exists():
        return load_params(spec)
    import difflib

    known = list(CONFIG_NAMES if baselines else PARAM_PRESETS)
    names = "', '".join(known)
    what = "configuration" if baselines else "--config"
    close = difflib.get_close_matches(spec, known, n=1)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    raise ConfigError(f"{what} {spec!r}: expected '{names}' or a TOML file (no such file){hint}")


def params_of(args) -> ControllerParams:
    params = config_of(args.config)
    return dataclasses.replace(params, dt=args.dt) if args.dt is not None else params


def sensors_of(spec: str) -> SensorModel:
    """The sensor model named on the command line (``--sensors``)."""
    try:
        return resolve_sensors(spec)
    except ConfigError as exc:
        if spec in SENSOR_PRESETS or spec.endswith(".toml") or Path(spec).exists():
            raise
        raise ConfigError(f"--sensors {spec!r}: expected one of "
                          f"{', '.join(repr(p) for p in SENSOR_PRESETS)} or a TOML file "
                          "(no such file)") from exc

