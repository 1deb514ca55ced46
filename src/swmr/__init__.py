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


from .core import robots
from .core.controller import Controller, step
from .core.errors import ConfigError, MissingDependencyError, SwmrError, UnknownFieldError
from .core.limits import DriveLimits, Grip, Limit, SteerJerk, SteerRange, SteerRateCap
from .core.model import RobotModel
from .core.params import ControllerParams
from .core.types import ControllerState, JointState, Status, StepOutput, initial_state
from .formats.io import load_robot, save_robot
from .formats.joints import JointMap
from .simulation.metrics import compute_metrics
from .simulation.sensors import SensedPlant, SensorModel
from .simulation.sim import IdealPlant, Plant, SimLog, SteerLagPlant, simulate
from .simulation.trajectories import BenchmarkTrajectory, RandomCommands

__version__ = "0.1.0"


def native_available() -> bool:
    """Whether the compiled core (C++17, bit-identical to the Python step) is built: then
    :class:`Controller` runs on it; without it (``pip install . -C
    cmake.define.SWMR_NATIVE=OFF``) everything runs in Python, with the same results."""
    from .core import native

    return native.available()


def __getattr__(name: str):
    # swmr.frc (the FRC adapter) imports wpimath: it loads on first access (PEP 562), so
    # `import swmr` loads no optional extra.
    if name == "frc":
        import importlib

        return importlib.import_module(f"{__name__}.frc")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "BenchmarkTrajectory",
    "ConfigError",
    "Controller",
    "ControllerParams",
    "ControllerState",
    "DriveLimits",
    "Grip",
    "IdealPlant",
    "JointMap",
    "JointState",
    "Limit",
    "MissingDependencyError",
    "UnknownFieldError",
    "Plant",
    "RandomCommands",
    "RobotModel",
    "SensedPlant",
    "SensorModel",
    "SimLog",
    "Status",
    "SteerJerk",
    "SteerLagPlant",
    "SteerRange",
    "SteerRateCap",
    "StepOutput",
    "SwmrError",
    "compute_metrics",
    "initial_state",
    "load_robot",
    "native_available",
    "robots",
    "save_robot",
    "simulate",
    "step",
    "__version__",
]
