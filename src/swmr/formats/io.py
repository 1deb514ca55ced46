"""File formats: robot models as TOML (stdlib ``tomllib`` to read)."""

from __future__ import annotations

import math
import tomllib
from collections.abc import Sequence
from pathlib import Path


from ..core.limits import limit_field_comment
from ..core.params import ControllerParams, field_comment
from ..core.errors import ConfigError
from ..core.model import RobotModel
from .joints import JointMap
from .bounds import TOML_BYTES_MAX, TOML_DEPTH_MAX, check_wheel_count, nesting_depth

__all__ = [
    "load_params", "load_robot", "params_to_toml", "read_toml", "robot_to_toml", "save_robot",
]


def read_toml(path: str | Path, what: str) -> dict:
    """Parse a TOML file; unreadable or invalid files raise :class:`ConfigError` naming it, as
    do files larger than :data:`TOML_BYTES_MAX` or nesting deeper than :data:`TOML_DEPTH_MAX`."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > TOML_BYTES_MAX:
            raise ConfigError(f"{path}: {size} bytes: a TOML {what} has at most {TOML_BYTES_MAX} bytes")
        with path.open("rb") as fh:
            raw = fh.read(TOML_BYTES_MAX + 1)
        if len(raw) > TOML_BYTES_MAX:
            raise ConfigError(f"{path}: more than {TOML_BYTES_MAX} bytes: a TOML {what} has at most that")
        text = raw.decode("utf-8")
        try:
            data = tomllib.loads(text)
        except RecursionError:
            raise ConfigError(f"{path}: arrays or tables nested deeper than {TOML_DEPTH_MAX} levels "
                              f"(a TOML {what} nests 3 at most)") from None
        if nesting_depth(data, TOML_DEPTH_MAX) > TOML_DEPTH_MAX:
            raise ConfigError(f"{path}: arrays or tables nested deeper than {TOML_DEPTH_MAX} levels "
                              f"(a TOML {what} nests 3 at most)")
        return data
    except IsADirectoryError:
        raise ConfigError(f"cannot read {what} {str(path)!r}: it is a directory, expected a TOML file") from None
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {str(path)!r}: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"{path}: not a TOML {what} (not UTF-8 text: byte 0x{exc.object[exc.start]:02x} at "
            f"offset {exc.start}; TOML files are UTF-8 text)"
        ) from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: {exc}") from None


def load_robot(
    path: str | Path,
    *,
    steer_joints: Sequence[str] | None = None,
    drive_joints: Sequence[str] | None = None,
    steer_accel_max: float | None = None,
    wheel_radius: float | None = None,
    drive_accel_max: float = math.inf,
    steer_jerk_max: float = math.inf,
    with_joint_map: bool = False,
) -> RobotModel | tuple[RobotModel, JointMap]:
    """Read a robot model from a TOML file (keys as in :meth:`RobotModel.to_dict`) or a URDF.

    TOML: a top-level ``[robot]`` table is also accepted; unknown keys are rejected with a
    "did you mean" suggestion; a ``[joints]`` table (``steer_signs``, ``steer_offsets`` [rad],
    ``drive_signs``, one per wheel) gives the joints' convention. URDF (``.urdf``, parsed
    without the mesh stack): name the steer and drive joints, one per wheel in order, and give
    ``steer_accel_max`` (URDF has no acceleration limits); the joints' signs and zero offsets
    are derived from its geometry; see :mod:`swmr.formats.urdf`.

    With ``with_joint_map=True`` the result is ``(model, joint_map)``, the
    :class:`~swmr.formats.joints.JointMap` relating the robot's joint values to the model's
    (identity where the file gives none); a ROS 2 node or driver maps joint values through it.
    """
    path = Path(path)
    if path.suffix.lower() == ".xacro":
        raise ConfigError(f"{path}: expand xacro first (`xacro {path.name} > robot.urdf`)")
    if path.suffix.lower() == ".urdf":
        from .urdf import load_urdf_joints

        model, jmap = load_urdf_joints(
            path,
            steer_joints=steer_joints or (),
            drive_joints=drive_joints or (),
            steer_accel_max=steer_accel_max,
            wheel_radius=wheel_radius,
            drive_accel_max=drive_accel_max,
            steer_jerk_max=steer_jerk_max,
        )
        return (model, jmap) if with_joint_map else model
    data = read_toml(path, "robot file")
    joints = data.pop("joints", None)
    if set(data) == {"robot"} and isinstance(data["robot"], dict):
        data = dict(data["robot"])
        if "joints" in data:
            if joints is not None:
                raise ConfigError(f"{path}: both [joints] and [robot.joints]: give one")
            joints = data.pop("joints")
    hips = data.get("hip_positions")
    if isinstance(hips, list):
        check_wheel_count(len(hips), str(path))
    model = RobotModel.from_dict(data, source=str(path))
    jmap = (JointMap.identity(model.num_wheels) if joints is None
            else JointMap.from_dict(joints, model.num_wheels, source=str(path)))
    return (model, jmap) if with_joint_map else model


def _toml_value(v) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ConfigError(f"cannot write non-finite value {v!r} to TOML")
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise ConfigError(f"cannot write {v!r} to TOML")


_UNITS = {
    "hip_positions": "[m] (x, y) of each steer axis in the base frame",
    "steer_offset": "[m] d",
    "wheel_radius": "[m] r_w",
    "steer_rate_max": "[rad/s]",
    "steer_accel_max": "[rad/s^2]",
    "drive_rate_max": "[rad/s] phi_dot_max (robust() enforces it)",
    "drive_accel_max": "[rad/s^2] phi_ddot_max (robust() enforces it)",
    "steer_jerk_max": "[rad/s^3] (robust() enforces it)",
    "steer_angle_min": "[rad] lower steer stop",
    "steer_angle_max": "[rad] upper steer stop",
}


def robot_to_toml(model: RobotModel, joints: JointMap | None = None) -> str:
    """TOML text of a robot model, with units as comments; ``joints`` (unless None or the
    identity) as a ``[joints]`` table."""
    lines = [f"# swmr robot model '{model.name}'"]
    for k, v in model.to_dict().items():
        unit = _UNITS.get(k)
        lines.append(f"{k} = {_toml_value(v)}" + (f"  # {unit}" if unit else ""))
    if joints is not None and not joints.is_identity:
        lines += ["", "# joint = sign * model value (+ offset for steer positions), per wheel",
                  "[joints]"]
        lines += [f"{k} = {_toml_value(v)}" for k, v in joints.to_dict().items()]
    return "\n".join(lines) + "\n"


def save_robot(model: RobotModel, path: str | Path) -> Path:
    """Write ``model`` as TOML readable by :func:`load_robot`."""
    path = Path(path)
    path.write_text(robot_to_toml(model))
    return path




def params_to_toml(params: ControllerParams, header: str = "", preset: str | None = None) -> str:
    """TOML text of controller parameters with units; ``inf`` fields are commented out
    (TOML writes them as ``inf`` too, but absent means the default). With ``preset`` the
    first key is ``preset = "..."``, so a line deleted from the file keeps that preset's value."""
    lines = ["# swmr controller configuration" + (f" ({header})" if header else "")]
    if preset is not None:
        lines.append(f"preset = {_toml_value(preset)}  # the base; every key below overrides it")
    data = params.to_dict()
    limits = data.pop("limits")
    for k, v in data.items():
        unit = field_comment(k)
        if isinstance(v, float) and math.isinf(v):
            lines.append(f"# {k} = inf  # {unit}")
        else:
            lines.append(f"{k} = {_toml_value(v)}  # {unit}")
    # The limits, one [[limits]] table each (after every top-level key, as TOML requires).
    lines += ["", f"# limits: {field_comment('limits')}; none: limits = []"]
    if not limits:
        lines.append("limits = []")
    for lim, obj in zip(limits, params.limits):
        lines += ["[[limits]]", f"kind = {_toml_value(lim.pop('kind'))}  # {type(obj).__name__}"]
        lines += [f"{k} = {_toml_value(v)}  # {limit_field_comment(obj, k)}" for k, v in lim.items()]
    return "\n".join(lines) + "\n"


def load_params(path: str | Path) -> ControllerParams:
    """Read controller parameters from TOML (keys as in :func:`params_to_toml`, optional
    ``preset = "paper" | "robust"`` as the base; a top-level ``[controller]`` table is also
    accepted). Unknown keys are rejected with a "did you mean" suggestion."""
    path = Path(path)
    data = read_toml(path, "configuration file")
    if set(data) == {"controller"} and isinstance(data["controller"], dict):
        data = data["controller"]
    try:
        return ControllerParams.from_dict(data, source=str(path))
    except ConfigError as exc:  # a value out of range: say which file (keys already do)
        if str(exc).startswith(str(path)):
            raise
        raise ConfigError(f"{path}: {exc}") from None
