"""Data formats: the run log, TOML robots and parameters, the joint conventions, URDF, and
ROS 2 bags (MCAP).

The names below are the formats' public API; the modules they are defined in
(``swmr.formats.io``, ``swmr.formats.log``, ...) are its internals. The URDF reader (yourdfpy)
and the MCAP writer and reader (mcap, rosbags) load on first access, so importing this
package loads no optional extra.
"""

from __future__ import annotations

from .io import load_params, load_robot, params_to_toml, robot_to_toml, save_robot
from .joints import JointMap
from .log import LOG_SCHEMA, LogField, SimLog

# Name -> the module defining it, imported on first access (PEP 562).
_LAZY = {
    "load_urdf": "urdf", "load_urdf_joints": "urdf", "mpo700_urdf_path": "urdf",
    "read_twist_stream": "rosio", "ReplayTrajectory": "rosio", "write_mcap": "rosio",
}

__all__ = [
    "JointMap", "load_params", "load_robot", "load_urdf", "load_urdf_joints", "LOG_SCHEMA", "LogField",
    "mpo700_urdf_path", "params_to_toml", "read_twist_stream", "ReplayTrajectory", "robot_to_toml",
    "save_robot", "SimLog", "write_mcap",
]


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
