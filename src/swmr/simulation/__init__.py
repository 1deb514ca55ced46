"""The simulation harness: plants (ideal, first-order lag, MuJoCo), sensors, trajectories, the
closed loop, its metrics, and the peer controllers compared with the ICR controller.

The names below are the harness's public API; the modules they are defined in
(``swmr.simulation.sim``, ``swmr.simulation.metrics``, ...) are its internals. The peer
controllers (wpimath, PathPlanner) and the MuJoCo plant load on first access, so importing
this package loads no optional extra.
"""

from __future__ import annotations

from .metrics import compute_metrics, settle_report, summary_rows
from .plants import PLANTS, IdealPlant, Plant, SteerLagPlant, make_plant
from .sensors import SENSOR_PRESETS, SensedPlant, SensorModel, load_sensors, resolve_sensors
from .sim import simulate
from .trajectories import BenchmarkTrajectory, RandomCommands

# Name -> the module defining it, imported on first access (PEP 562).
_LAZY = {
    "BASELINES": "baselines", "CosineScaled": "baselines", "PathPlannerSetpoint": "baselines",
    "PerWheelIK": "baselines", "SetpointGenerator": "baselines",
    "MujocoOptions": "mjsim", "MujocoPlant": "mjsim", "robot_to_mjcf": "mjsim",
}

__all__ = [
    "BASELINES", "BenchmarkTrajectory", "compute_metrics", "CosineScaled", "IdealPlant", "load_sensors",
    "make_plant", "MujocoOptions", "MujocoPlant", "PathPlannerSetpoint", "PerWheelIK", "Plant", "PLANTS",
    "RandomCommands", "resolve_sensors", "robot_to_mjcf", "SensedPlant", "SENSOR_PRESETS", "SensorModel",
    "SetpointGenerator", "settle_report", "simulate", "SteerLagPlant", "summary_rows",
]


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
