"""swmr: kinematic control of steerable wheeled mobile robots.

The motion-discontinuity-robust ICR controller of Sorour, Cherubini, Fraisse and Passama
(IEEE RA-L 2017), with its kinematic model, the paper's benchmark, simulation and metrics.

>>> import swmr
>>> model = swmr.robots.mpo700()
>>> ctrl = swmr.Controller(model, swmr.ControllerParams())
>>> _ = ctrl.reset(steer_angles=[0.0] * model.num_wheels)
>>> out = ctrl.step((0.1, 0.0, 0.0), (0.0, 0.0, 0.0))
>>> out.status.qp_level.name in ("UNCONSTRAINED", "PROJECTED")
True
"""

from __future__ import annotations

from . import robots
from .controller import (
    Controller,
    ControllerParams,
    ControllerState,
    JointState,
    Status,
    StepOutput,
    initial_state,
    step,
)
from .errors import ConfigError, MissingDependencyError, SwmrError
from .io import load_robot, save_robot
from .metrics import compute_metrics
from .model import RobotModel
from .sim import IdealPlant, Plant, SimLog, SteerLagPlant, simulate
from .trajectories import BenchmarkTrajectory, RandomCommands

__version__ = "0.1.0"

# Submodules loaded on first attribute access (PEP 562), so `import swmr` stays light and
# loads no optional extra: swmr.baselines, swmr.compare, swmr.frc (wpimath), swmr.mjsim
# (MuJoCo), swmr.plots (matplotlib), swmr.rosio (mcap / rosbags), swmr.sweep (Dask),
# swmr.urdf (yourdfpy).
_LAZY = ("baselines", "compare", "frc", "mjsim", "plots", "rosio", "sweep", "urdf")


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module 'swmr' has no attribute {name!r}")

__all__ = [
    "BenchmarkTrajectory",
    "ConfigError",
    "Controller",
    "ControllerParams",
    "ControllerState",
    "IdealPlant",
    "JointState",
    "MissingDependencyError",
    "Plant",
    "RandomCommands",
    "RobotModel",
    "SimLog",
    "Status",
    "SteerLagPlant",
    "StepOutput",
    "SwmrError",
    "compute_metrics",
    "initial_state",
    "load_robot",
    "robots",
    "save_robot",
    "simulate",
    "step",
    "__version__",
]
