"""Robot model of a steerable wheeled mobile robot (SWMR).

Base frame: x forward, y left, z up, angles counter-clockwise. Wheel i has its steer axis
(its *hip*) at ``hip_positions[i]`` = (h_xi, h_yi) in the base frame, a lateral contact offset
d (``steer_offset``) and radius r_w (``wheel_radius``), as in the paper's eqs. (1)-(2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ._validate import ValidRange, in_range
from .errors import ConfigError

__all__ = [
    "HIP_MAX", "MODEL_RANGES", "RobotModel",
]

_OWNER = "RobotModel"
HIP_MAX = 1e3  # [m] |h_x|, |h_y| at most
# Validated range of each numeric field: (low, high, unit, low end open, inf allowed for
# "no limit"). Generous for any real robot; within them the control step provably stays
# finite (README, "Validated ranges").
MODEL_RANGES: dict[str, tuple[float, float, str, bool, bool]] = {
    "steer_offset": (0.0, 1e3, " m", False, False),
    "wheel_radius": (1e-4, 1e3, " m", False, False),
    "steer_rate_max": (1e-3, 1e3, " rad/s", False, False),
    "steer_accel_max": (1e-3, 1e6, " rad/s^2", False, False),
    "drive_rate_max": (0.0, 1e9, " rad/s", True, True),
    "drive_accel_max": (0.0, 1e12, " rad/s^2", True, True),
    "steer_jerk_max": (1e-3, 1e12, " rad/s^3", False, True),
}
_OPTIONAL_LIMITS = (
    "drive_rate_max",
    "drive_accel_max",
    "steer_jerk_max",
    "steer_angle_min",
    "steer_angle_max",
)


def _angle_bound(name: str, value: object) -> float:
    if isinstance(value, bool):
        raise ConfigError(f"{_OWNER}.{name} = {value!r}: expected a number [rad]")
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ConfigError(f"{_OWNER}.{name} = {value!r}: expected a number [rad]") from None
    if math.isnan(x):
        raise ConfigError(f"{_OWNER}.{name} = nan: expected a number or +-inf (no stop) [rad]")
    return x


@dataclass(frozen=True, slots=True, kw_only=True)
class RobotModel:
    """Geometry and steer-joint limits of an SWMR with N >= 3 fully steerable wheels.

    Construction validates every field and raises :class:`swmr.ConfigError` naming the field,
    the value and the valid range. Use :func:`dataclasses.replace` to derive variants.
    """

    hip_positions: tuple[tuple[float, float], ...]  # h_i = (h_xi, h_yi) in base frame [m]
    steer_offset: float  # d, lateral offset of the contact point from the steer axis [m]
    wheel_radius: float  # r_w [m]
    steer_rate_max: float  # beta_dot_max [rad/s]
    steer_accel_max: float  # beta_ddot_max [rad/s^2]
    # Limits beyond the paper (its "future work"); inf = none. Enforced when the controller's
    # parameters enable them (see ControllerParams.enforce_*).
    drive_rate_max: float = math.inf  # phi_dot_max [rad/s]
    drive_accel_max: float = math.inf  # phi_ddot_max [rad/s^2]
    steer_jerk_max: float = math.inf  # beta_dddot_max [rad/s^3]
    steer_angle_min: float = -math.inf  # lower mechanical steer stop [rad]
    steer_angle_max: float = math.inf  # upper mechanical steer stop [rad]
    name: str = "robot"
    steer_joint_names: tuple[str, ...] = field(default=())  # default: steer_1..steer_N
    drive_joint_names: tuple[str, ...] = field(default=())  # default: drive_1..drive_N

    def __post_init__(self) -> None:
        hips = self._validated_hips(self.hip_positions)
        n = len(hips)
        set_ = object.__setattr__
        set_(self, "hip_positions", hips)
        for attr, (lo_, hi_, unit, lo_open, inf_ok) in MODEL_RANGES.items():
            value = in_range(_OWNER, attr, getattr(self, attr),
                             ValidRange(lo_, hi_, lo_open, inf_ok), unit)
            set_(self, attr, value)
        lo = _angle_bound("steer_angle_min", self.steer_angle_min)
        hi = _angle_bound("steer_angle_max", self.steer_angle_max)
        if not hi - lo >= math.pi:
            raise ConfigError(
                f"{_OWNER}.steer_angle_min/max = ({lo!r}, {hi!r}) rad: the steer range must span at "
                "least pi rad so every axle direction is reachable (valid: steer_angle_max - "
                "steer_angle_min >= 3.14159)"
            )
        if not lo <= 0.0 <= hi:
            raise ConfigError(
                f"{_OWNER}.steer_angle_min/max = ({lo!r}, {hi!r}) rad: the range must contain the "
                "zero angle (valid: steer_angle_min <= 0 <= steer_angle_max)"
            )
        set_(self, "steer_angle_min", lo)
        set_(self, "steer_angle_max", hi)
        if not isinstance(self.name, str):
            raise ConfigError(f"{_OWNER}.name = {self.name!r}: expected a string")
        for attr, prefix in (("steer_joint_names", "steer"), ("drive_joint_names", "drive")):
            names = tuple(getattr(self, attr)) or tuple(f"{prefix}_{i + 1}" for i in range(n))
            if len(names) != n or not all(isinstance(s, str) and s for s in names):
                raise ConfigError(
                    f"{_OWNER}.{attr} = {names!r}: expected {n} non-empty strings, one per wheel"
                )
            if len(set(names)) != n:
                raise ConfigError(f"{_OWNER}.{attr} = {names!r}: joint names must be unique")
            set_(self, attr, names)

    @property
    def has_steer_range(self) -> bool:
        """True if the steer joints have mechanical stops."""
        return math.isfinite(self.steer_angle_min) or math.isfinite(self.steer_angle_max)

    @staticmethod
    def _validated_hips(value: object) -> tuple[tuple[float, float], ...]:
        try:
            rows = list(value)  # type: ignore[call-overload]
        except TypeError:
            raise ConfigError(
                f"{_OWNER}.hip_positions = {value!r}: expected a sequence of (x, y) pairs [m]"
            ) from None
        if len(rows) < 3:
            raise ConfigError(
                f"{_OWNER}.hip_positions has {len(rows)} wheel(s): an SWMR needs at least 3 "
                "steerable wheels (valid range: N >= 3)"
            )
        hips = []
        for i, row in enumerate(rows):
            try:
                x, y = row
            except (TypeError, ValueError):
                raise ConfigError(
                    f"{_OWNER}.hip_positions[{i}] = {row!r}: expected an (x, y) pair [m]"
                ) from None
            hips.append(
                (
                    in_range(_OWNER, f"hip_positions[{i}][0]", x, ValidRange(-HIP_MAX, HIP_MAX), " m"),
                    in_range(_OWNER, f"hip_positions[{i}][1]", y, ValidRange(-HIP_MAX, HIP_MAX), " m"),
                )
            )
        n = len(hips)
        span = max(math.dist(p, q) for p in hips for q in hips)
        for i in range(n):
            for j in range(i + 1, n):
                dij = math.dist(hips[i], hips[j])
                if dij <= 1e-6 * max(span, 1.0):
                    raise ConfigError(
                        f"{_OWNER}.hip_positions: hips {i} {hips[i]} and {j} {hips[j]} coincide "
                        f"(distance {dij:.3g} m; hips must be distinct, > 1e-6 m apart)"
                    )
        # Collinear hips: every ICR on their common line is singular for all wheels at once and
        # the base cannot rotate about any point off it with a consistent single ICR.
        i0, j0 = max(
            ((i, j) for i in range(n) for j in range(i + 1, n)),
            key=lambda ij: math.dist(hips[ij[0]], hips[ij[1]]),
        )
        (ax, ay), (bx, by) = hips[i0], hips[j0]
        ux, uy = (bx - ax) / span, (by - ay) / span
        off = max(abs((px - ax) * uy - (py - ay) * ux) for px, py in hips)
        if off <= 1e-6 * span:
            raise ConfigError(
                f"{_OWNER}.hip_positions = {tuple(hips)}: all hips are collinear "
                f"(max distance from their common line {off:.3g} m); the base is not "
                "steerable. Place at least one hip off the line (> 1e-6 of the footprint span)."
            )
        return tuple(hips)

    @property
    def num_wheels(self) -> int:
        """N, the number of steerable wheels."""
        return len(self.hip_positions)

    @property
    def min_hip_distance(self) -> float:
        """Smallest distance between two hips [m]."""
        h = self.hip_positions
        return min(
            math.dist(h[i], h[j]) for i in range(len(h)) for j in range(i + 1, len(h))
        )

    def to_dict(self) -> dict:
        """Plain-data form, as written to TOML by :func:`swmr.save_robot`."""
        return {
            "name": self.name,
            "hip_positions": [list(p) for p in self.hip_positions],
            "steer_offset": self.steer_offset,
            "wheel_radius": self.wheel_radius,
            "steer_rate_max": self.steer_rate_max,
            "steer_accel_max": self.steer_accel_max,
            **{
                k: getattr(self, k)
                for k in _OPTIONAL_LIMITS
                if math.isfinite(getattr(self, k))  # TOML has no inf: absent means none
            },
            "steer_joint_names": list(self.steer_joint_names),
            "drive_joint_names": list(self.drive_joint_names),
        }

    @classmethod
    def from_dict(cls, data: dict, *, source: str = "robot") -> "RobotModel":
        """Build a model from plain data, rejecting unknown keys with a 'did you mean'."""
        from ._validate import check_keys

        allowed = [f for f in cls.__dataclass_fields__]
        check_keys(source, data.keys(), allowed)
        missing = [
            k
            for k in ("hip_positions", "steer_offset", "wheel_radius", "steer_rate_max", "steer_accel_max")
            if k not in data
        ]
        if missing:
            raise ConfigError(f"{source}: missing required key(s): {', '.join(missing)}")
        kwargs = dict(data)
        for k in ("steer_joint_names", "drive_joint_names"):
            if k in kwargs:
                kwargs[k] = tuple(kwargs[k])
        return cls(**kwargs)
