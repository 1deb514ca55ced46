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

import sys as _sys

from .core import robots
from .core.controller import (
    Controller,
    ControllerParams,
    ControllerState,
    JointState,
    Status,
    StepOutput,
    initial_state,
    step,
)
from .core.errors import ConfigError, MissingDependencyError, SwmrError, UnknownFieldError
from .formats.io import load_robot, save_robot
from .formats.joints import JointMap
from .simulation.metrics import compute_metrics
from .core.model import RobotModel
from .simulation.sensors import SensedPlant, SensorModel
from .simulation.sim import IdealPlant, Plant, SimLog, SteerLagPlant, simulate
from .simulation.trajectories import BenchmarkTrajectory, RandomCommands

__version__ = "0.1.0"

# The modules, grouped by layer: the control core (what the step is made of, mirrored by the
# compiled core), the simulation harness, the data formats, and the front ends. Each is also
# importable by its short name, as `swmr.<name>` (`import swmr.frc`, `from swmr import sim`):
# the same module object under both names.
_LAYERS = {
    "core": ("errors", "_validate", "geometry", "model", "types", "params", "robots", "kinematics",
             "icr", "qp", "braking", "projective", "limits", "guards", "wedges", "native",
             "controller"),
    "simulation": ("plants", "sensors", "mjsim", "trajectories", "sim", "metrics", "baselines"),
    "formats": ("bounds", "cdr", "log", "joints", "io", "urdf", "rosio", "ros2msgs"),
    "front": ("cli", "compare", "sweep", "plots", "ros2node"),
}
_HOME = {name: f"{__name__}.{layer}.{name}" for layer, names in _LAYERS.items() for name in names}


class _ShortNames:
    """Import finder and loader of `swmr.<name>`: imports `swmr.<layer>.<name>` and registers
    that module object under the short name too."""

    def find_spec(self, fullname, path=None, target=None):
        package, _, name = fullname.rpartition(".")
        if package != __name__ or name not in _HOME:
            return None
        import importlib.util

        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        import importlib

        module = importlib.import_module(_HOME[spec.name.rpartition(".")[2]])
        spec.loader_state = module.__spec__
        return module

    def exec_module(self, module):
        # The import system has set the module's __spec__ to the short name's: give it back its own.
        module.__spec__ = module.__spec__.loader_state


if not any(type(f).__name__ == "_ShortNames" for f in _sys.meta_path):
    _sys.meta_path.insert(0, _ShortNames())
# The modules loaded so far are under their short names at once (as attributes too); the
# others, e.g. swmr.baselines, swmr.compare, swmr.frc (wpimath), swmr.mjsim (MuJoCo),
# swmr.plots (matplotlib), swmr.rosio (mcap / rosbags), swmr.sweep (Dask), load on first
# attribute access (PEP 562) or import, so `import swmr` stays light and loads no optional extra.
for _name, _home in _HOME.items():
    if _home in _sys.modules:
        _sys.modules.setdefault(f"{__name__}.{_name}", _sys.modules[_home])
        globals()[_name] = _sys.modules[_home]
del _name, _home


def __getattr__(name: str):
    if name == "frc":  # swmr.frc loads wpimath: on first use
        import importlib

        return importlib.import_module(f"{__name__}.frc")
    if name in _HOME:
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
    "JointMap",
    "JointState",
    "MissingDependencyError",
    "UnknownFieldError",
    "Plant",
    "RandomCommands",
    "RobotModel",
    "SensedPlant",
    "SensorModel",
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
