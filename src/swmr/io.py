"""File formats: robot models as TOML (stdlib ``tomllib`` to read)."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

from .errors import ConfigError
from .model import RobotModel


def load_robot(path: str | Path) -> RobotModel:
    """Read a robot model from a TOML file (keys as in :meth:`RobotModel.to_dict`).

    A top-level ``[robot]`` table is also accepted. Unknown keys are rejected with a
    "did you mean" suggestion.
    """
    path = Path(path)
    if path.suffix.lower() in (".urdf", ".xacro"):
        raise ConfigError(f"{path}: URDF robots are not supported yet; write a TOML robot file")
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"cannot read robot file {str(path)!r}: {exc.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: {exc}") from None
    if set(data) == {"robot"} and isinstance(data["robot"], dict):
        data = data["robot"]
    return RobotModel.from_dict(data, source=str(path))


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
}


def robot_to_toml(model: RobotModel) -> str:
    """TOML text of a robot model, with units as comments."""
    lines = [f"# swmr robot model '{model.name}'"]
    for k, v in model.to_dict().items():
        unit = _UNITS.get(k)
        lines.append(f"{k} = {_toml_value(v)}" + (f"  # {unit}" if unit else ""))
    return "\n".join(lines) + "\n"


def save_robot(model: RobotModel, path: str | Path) -> Path:
    """Write ``model`` as TOML readable by :func:`load_robot`."""
    path = Path(path)
    path.write_text(robot_to_toml(model))
    return path
