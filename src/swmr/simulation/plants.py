"""Joint-level plants: what turns the controller's joint commands into measured joint states.

A plant implements :class:`Plant`: ``reset(model, steer_angles) -> JointState`` and
``step(steer_rates, drive_rates, dt) -> JointState`` (the measured state after applying the
commands for ``dt`` seconds). Plants know nothing of the controller.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

from ..core.errors import ConfigError
from ..core.model import RobotModel
from ..core.types import JointState

__all__ = [
    "IdealPlant", "make_plant", "Plant", "PLANTS", "SteerLagPlant",
]


class Plant(Protocol):
    """Joint-level robot: takes steer/drive rate commands, returns measured joints."""

    def reset(self, model: RobotModel, steer_angles: Sequence[float]) -> JointState: ...

    def step(
        self, steer_rates: Sequence[float], drive_rates: Sequence[float], dt: float
    ) -> JointState: ...


class IdealPlant:
    """Joints follow the commands exactly: beta += dt beta_dot_cmd, rates = commands."""

    name = "ideal"

    def reset(self, model: RobotModel, steer_angles: Sequence[float]) -> JointState:
        self._angles = [float(b) for b in steer_angles]
        n = len(self._angles)
        return JointState(tuple(self._angles), (0.0,) * n, (0.0,) * n)

    def step(self, steer_rates, drive_rates, dt):
        self._angles = [b + dt * r for b, r in zip(self._angles, steer_rates)]
        return JointState(tuple(self._angles), tuple(steer_rates), tuple(drive_rates))

    def describe(self) -> dict:
        return {"plant": "ideal"}


class SteerLagPlant:
    """Steer joints follow their rate commands through a first-order lag of time constant tau.

    beta_ddot = (beta_dot_cmd - beta_dot) / tau, integrated exactly over each period with the
    command held; drive joints follow their commands exactly.
    """

    name = "lag"

    def __init__(self, time_constant: float = 0.05) -> None:
        if not (isinstance(time_constant, (int, float)) and math.isfinite(time_constant)) or time_constant <= 0:
            raise ConfigError(
                f"SteerLagPlant.time_constant = {time_constant!r}: must be > 0 s (valid range: (0, inf))"
            )
        self.time_constant = float(time_constant)

    def reset(self, model: RobotModel, steer_angles: Sequence[float]) -> JointState:
        self._angles = [float(b) for b in steer_angles]
        self._rates = [0.0] * len(self._angles)
        n = len(self._angles)
        return JointState(tuple(self._angles), (0.0,) * n, (0.0,) * n)

    def step(self, steer_rates, drive_rates, dt):
        tau = self.time_constant
        e = math.exp(-dt / tau)
        new_a, new_r = [], []
        for b, r0, u in zip(self._angles, self._rates, steer_rates):
            new_a.append(b + u * dt + (r0 - u) * tau * (1.0 - e))
            new_r.append(u + (r0 - u) * e)
        self._angles, self._rates = new_a, new_r
        return JointState(tuple(new_a), tuple(new_r), tuple(drive_rates))

    def describe(self) -> dict:
        return {"plant": "lag", "time_constant": self.time_constant}


PLANTS = ("ideal", "lag", "mujoco")


def make_plant(name: str, lag_time_constant: float = 0.05) -> Plant:
    """Plant by name: ``"ideal"``, ``"lag"`` or ``"mujoco"`` (the ``sim`` extra)."""
    if name == "ideal":
        return IdealPlant()
    if name == "lag":
        return SteerLagPlant(lag_time_constant)
    if name == "mujoco":
        from .mjsim import MujocoPlant

        return MujocoPlant()
    raise ConfigError(f"plant = {name!r}: expected one of {', '.join(repr(p) for p in PLANTS)}")
