"""How a robot's joints are signed and zeroed relative to swmr's model.

swmr's model (:class:`swmr.RobotModel`) measures steer angles counter-clockwise about base +z
from base +x (0 = the wheel heads forward) and drive rates positive when the wheel rolls
forward along its heading. A robot's joints need not: a steer axis written ``0 0 -1`` turns
clockwise, a module frame rotated about z puts the joint's zero elsewhere, a mirrored axle
(``0 -1 0``) rolls backward for a positive rate. For wheel i::

    steer joint position = steer_signs[i] * model angle + steer_offsets[i]   [rad]
    steer joint velocity = steer_signs[i] * model rate                       [rad/s]
    drive joint position/velocity = drive_signs[i] * model drive angle/rate

:class:`JointMap` holds these and maps values both ways; :func:`swmr.load_robot` derives it
from a URDF's geometry or reads it from a TOML ``[joints]`` table (``steer_signs``,
``steer_offsets`` [rad], ``drive_signs``); absent, every sign is +1 and every offset 0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from ..core.errors import ConfigError

__all__ = [
    "JointMap",
]

_KEYS = ("steer_signs", "steer_offsets", "drive_signs")


@dataclass(frozen=True, slots=True)
class JointMap:
    """Per-wheel direction signs (+1 or -1) and steer zero offsets [rad], in model wheel order."""

    steer_signs: tuple[int, ...]
    steer_offsets: tuple[float, ...]
    drive_signs: tuple[int, ...]

    def __post_init__(self) -> None:
        n = len(self.steer_signs)
        if len(self.steer_offsets) != n or len(self.drive_signs) != n:
            raise ConfigError(
                f"JointMap: steer_signs, steer_offsets and drive_signs have {n}, "
                f"{len(self.steer_offsets)} and {len(self.drive_signs)} entries: one per wheel each")
        for key in ("steer_signs", "drive_signs"):
            for i, s in enumerate(getattr(self, key)):
                if isinstance(s, bool) or s not in (1, -1):
                    raise ConfigError(f"JointMap.{key}[{i}] = {s!r}: expected 1 or -1")
        for i, o in enumerate(self.steer_offsets):
            if isinstance(o, bool) or not isinstance(o, (int, float)) or not math.isfinite(o):
                raise ConfigError(f"JointMap.steer_offsets[{i}] = {o!r}: expected a finite number [rad]")
        object.__setattr__(self, "steer_signs", tuple(int(s) for s in self.steer_signs))
        object.__setattr__(self, "drive_signs", tuple(int(s) for s in self.drive_signs))
        object.__setattr__(self, "steer_offsets", tuple(float(o) for o in self.steer_offsets))

    @classmethod
    def identity(cls, n: int) -> JointMap:
        """Joints as the model: every sign +1, every offset 0."""
        return cls((1,) * n, (0.0,) * n, (1,) * n)

    @property
    def num_wheels(self) -> int:
        return len(self.steer_signs)

    @property
    def is_identity(self) -> bool:
        return (all(s == 1 for s in self.steer_signs + self.drive_signs)
                and all(o == 0.0 for o in self.steer_offsets))

    @classmethod
    def from_dict(cls, data: object, n: int, source: str = "[joints]") -> JointMap:
        """A ``[joints]`` table: any of ``steer_signs``, ``steer_offsets`` [rad], ``drive_signs``,
        each a list of one value per wheel (``n``); missing keys default to +1 / 0."""
        if not isinstance(data, dict):
            raise ConfigError(f"{source}: [joints] must be a table with {', '.join(_KEYS)}")
        unknown = sorted(set(data) - set(_KEYS))
        if unknown:
            import difflib

            hints = [f"{k!r}" + (f" (did you mean {m[0]!r}?)" if (m := difflib.get_close_matches(k, _KEYS, 1)) else "")
                     for k in unknown]
            raise ConfigError(f"{source}: unknown key(s) in [joints]: {', '.join(hints)}; "
                              f"expected {', '.join(_KEYS)}")
        values = {}
        for key, default in zip(_KEYS, (1, 0.0, 1)):
            v = data.get(key, [default] * n)
            if not isinstance(v, list) or len(v) != n:
                raise ConfigError(f"{source}: joints.{key} = {v!r}: expected a list of {n} values, "
                                  "one per wheel in hip_positions order")
            for i, x in enumerate(v):
                if key.endswith("signs") and (isinstance(x, bool) or x not in (1, -1)):
                    raise ConfigError(f"{source}: joints.{key}[{i}] = {x!r}: expected 1 or -1")
                if key == "steer_offsets" and (isinstance(x, bool) or not isinstance(x, (int, float))
                                               or not math.isfinite(x) or abs(x) > 2 * math.pi):
                    raise ConfigError(f"{source}: joints.steer_offsets[{i}] = {x!r}: expected a "
                                      "finite angle within [-2 pi, 2 pi] [rad]")
            values[key] = tuple(v)
        return cls(values["steer_signs"], values["steer_offsets"], values["drive_signs"])

    def to_dict(self) -> dict:
        return {"steer_signs": list(self.steer_signs), "steer_offsets": list(self.steer_offsets),
                "drive_signs": list(self.drive_signs)}

    # -- joint values in (measurements) ----------------------------------------------------
    def steer_angle_to_model(self, i: int, q: float) -> float:
        return self.steer_signs[i] * (q - self.steer_offsets[i])

    def steer_rate_to_model(self, i: int, v: float) -> float:
        return self.steer_signs[i] * v

    def drive_to_model(self, i: int, v: float) -> float:
        """A drive joint's position or velocity in the model's convention (and back: the same)."""
        return self.drive_signs[i] * v

    def measured_to_model(self, steer_angles: Sequence[float], steer_rates: Sequence[float],
                          drive_rates: Sequence[float]) -> tuple[tuple[float, ...], ...]:
        """(steer angles, steer rates, drive rates) of the joints in the model's convention."""
        n = range(self.num_wheels)
        return (tuple(self.steer_angle_to_model(i, steer_angles[i]) for i in n),
                tuple(self.steer_rate_to_model(i, steer_rates[i]) for i in n),
                tuple(self.drive_to_model(i, drive_rates[i]) for i in n))

    # -- commands out ----------------------------------------------------------------------
    def steer_angle_to_joint(self, i: int, angle: float) -> float:
        return self.steer_signs[i] * angle + self.steer_offsets[i]

    def command_to_joint(self, steer_angles: Sequence[float], steer_rates: Sequence[float],
                         drive_rates: Sequence[float], drive_angles: Sequence[float]
                         ) -> tuple[tuple[float, ...], ...]:
        """A model-convention command (steer angles, steer rates, drive rates, drive angles) in
        the joints' convention."""
        n = range(self.num_wheels)
        return (tuple(self.steer_angle_to_joint(i, steer_angles[i]) for i in n),
                tuple(self.steer_signs[i] * steer_rates[i] for i in n),
                tuple(self.drive_signs[i] * drive_rates[i] for i in n),
                tuple(self.drive_signs[i] * drive_angles[i] for i in n))

    def steer_range_to_model(self, i: int, lower: float, upper: float) -> tuple[float, float]:
        """A steer joint's [lower, upper] position limits as model angles."""
        a, b = self.steer_angle_to_model(i, lower), self.steer_angle_to_model(i, upper)
        return (min(a, b), max(a, b))
