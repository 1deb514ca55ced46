"""The data the control step exchanges: joint states, its output, its memory, its status.

These types import nothing of the controller, so plants, logs, metrics and IO use them
without depending on it. Tuples of plain floats (the step is plain-float arithmetic).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

from .errors import ConfigError

__all__ = [
    "ControllerState", "initial_state", "JointState", "NO_STATUS", "Point", "QP_LEVELS", "Status",
    "SteerJoint", "StepOutput", "Vec3",
]

Vec3 = tuple[float, float, float]
Point = tuple[float, float]


class SteerJoint(NamedTuple):
    """A steer joint's limits at the control period: v_max [rad/s], a_max [rad/s^2], the jerk
    J [rad/s^3] (inf: none) and t_s [s]."""

    rate_max: float
    accel_max: float
    jerk_max: float
    dt: float


class Status(enum.Flag):
    """What one control step did: the QP level used, and any fallback or special case.

    Exactly one of the QP levels ``UNCONSTRAINED``, ``PROJECTED``, ``DROPPED_WHEEL`` or
    ``RELAXED`` is set; the others are modifiers.
    """

    UNCONSTRAINED = enum.auto()  # ICR_ref was feasible: ICR_next = ICR_ref
    PROJECTED = enum.auto()  # ICR_next is the exact projection of ICR_ref on the feasible set
    DROPPED_WHEEL = enum.auto()  # empty set; solved without the wheel nearest ICR_curr
    RELAXED = enum.auto()  # still empty; minimal uniform relaxation of all half-planes
    SINGULAR_ZONE = enum.auto()  # ICR_curr inside a hip's R_zone: eq. (11) push used
    SIDE_SWITCHED = enum.auto()  # the ICR crossed a steer axis (a wheel changed wedge side)
    ICR_AT_HIP = enum.auto()  # ICR_next on a hip: that wheel got the admissible rate nearest 0
    STEER_CLAMPED = enum.auto()  # a steer increment was clamped to its eq. (12) range
    COMMAND_REJECTED = enum.auto()  # non-finite/malformed command: braking to a stop
    COMMAND_STALE = enum.auto()  # no command for longer than command_timeout: braking to a stop
    COMMAND_SATURATED = enum.auto()  # command scaled down to linear/angular_speed_max
    MEASUREMENT_FAULT = enum.auto()  # non-finite/malformed measurement: internal reference used
    NUMERIC_OVERFLOW = enum.auto()  # absurd finite inputs overflowed the twist: zero twist sent
    MEASUREMENT_INCONSISTENT = enum.auto()  # a steer angle far from beta_ref(k-1) (e.g. a pi jump)
    ENCODER_FROZEN = enum.auto()  # a steer reading unchanged while the joint was commanded to move
    MEASUREMENT_WRAPPED = enum.auto()  # a steer reading jumped by 2 pi k: unwrapped (harmless)
    MEASUREMENT_TIMEOUT = enum.auto()  # a measurement fault lasted > measurement_timeout: stopping
    DRIVE_SCALED = enum.auto()  # twist scaled down uniformly to respect the drive limits
    DRIVE_CLAMPED = enum.auto()  # no uniform scale sufficed: drive commands clamped per wheel
    STEER_LIMITED = enum.auto()  # a steer command was held back by the jerk or range limit
    TRANSLATION = enum.auto()  # pure translation, wheels parallel: steered as one (robust)
    STEER_UNWINDING = enum.auto()  # a wheel at its stop turns the long way (pi-flip); base stops
    TWIST_STALLED = enum.auto()  # the measured motion stayed far from the command (> stall_time)
    STEER_BEYOND_STOP = enum.auto()  # a wheel beyond a steer stop (measured there) or unable to
    # stop before one: steered back inside within the rate, acceleration and jerk limits
    COMMAND_HELD = enum.auto()  # no command this step: the last one held (until command_timeout)

    @property
    def qp_level(self) -> "Status":
        """The QP level alone."""
        return self & QP_LEVELS


QP_LEVELS = Status.UNCONSTRAINED | Status.PROJECTED | Status.DROPPED_WHEEL | Status.RELAXED
NO_STATUS = Status(0)


def _float_tuple(owner: str, field: str, values: object) -> tuple[float, ...]:
    """``values`` as a tuple of floats (a tuple of floats is returned as is: no copy).

    Raises :class:`ConfigError` naming ``owner.field`` for anything that is not a sequence
    of real numbers."""
    if type(values) is tuple:
        for x in values:
            if type(x) is not float:
                break
        else:
            return values  # type: ignore[return-value]
    if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
        raise ConfigError(
            f"{owner}.{field} = {values!r}: expected a sequence of real numbers, one per wheel"
        )
    out = []
    for i, x in enumerate(values):  # type: ignore[union-attr]
        if isinstance(x, (str, bytes, bool)) or x is None:
            raise ConfigError(f"{owner}.{field}[{i}] = {x!r}: expected a real number")
        try:
            out.append(float(x))
        except (TypeError, ValueError, OverflowError):
            raise ConfigError(f"{owner}.{field}[{i}] = {x!r}: expected a real number") from None
    return tuple(out)


@dataclass(frozen=True, slots=True)
class JointState:
    """Measured (or simulated) joint state, one entry per wheel in model order.

    Values are converted to floats; non-finite values and wrong lengths are kept (the control
    step reports them as a ``MEASUREMENT_FAULT``), but something that is not a number raises
    :class:`~swmr.ConfigError` naming the field. Steer or drive rates left out (``None``, the
    default, or empty) are not measured: position-only hardware is a supported input, and the
    control step uses its own commanded rates in their place.
    """

    steer_angles: tuple[float, ...]  # beta_hat [rad]
    steer_rates: tuple[float, ...]  # beta_dot_hat [rad/s]; () not measured
    drive_rates: tuple[float, ...]  # phi_dot_hat [rad/s]; () not measured

    def __init__(
        self,
        steer_angles: Sequence[float],
        steer_rates: Sequence[float] | None = None,
        drive_rates: Sequence[float] | None = None,
    ) -> None:
        set_ = object.__setattr__
        angles = _float_tuple("JointState", "steer_angles", steer_angles)
        n = len(angles)
        set_(self, "steer_angles", angles)
        # Lengths are not checked here: the control step reports a mismatch as a
        # MEASUREMENT_FAULT, as it does for non-finite values. Rates left out (None or empty)
        # are not measured: the step uses the commanded ones (position-only hardware).
        for name, values in (("steer_rates", steer_rates), ("drive_rates", drive_rates)):
            vals = _float_tuple("JointState", name, values) if values is not None else ()
            set_(self, name, vals)


@dataclass(frozen=True, slots=True, kw_only=True)
class ControllerState:
    """Everything the controller remembers between steps (explicit, no hidden attributes)."""

    steer_angles: tuple[float, ...]  # beta_ref(k-1) [rad]
    steer_rates: tuple[float, ...]  # beta_dot_ref(k-1) [rad/s], the last steer command
    twist: Vec3 = (0.0, 0.0, 0.0)  # xi_dot_ref(k-1) [m/s, m/s, rad/s], the last twist command
    drive_rates: tuple[float, ...] = ()  # phi_dot_ref(k-1) [rad/s], the last drive command
    last_command: Vec3 = (0.0, 0.0, 0.0)  # the last accepted xi_dot* (held when none is given)
    command_age: float = 0.0  # time since last_command was given [s]
    steer_accels: tuple[float, ...] = ()  # (beta_dot_ref(k-1) - beta_dot_ref(k-2)) / t_s [rad/s^2]
    raw_steer_angles: tuple[float, ...] = ()  # the last well-formed steer reading, as given [rad]
    unseen_travel: tuple[float, ...] = ()  # commanded |travel| since the reading last changed [rad]
    fault_age: float = 0.0  # how long the current measurement fault has lasted [s]
    stall_age: float = 0.0  # how long eq. (15)'s correction has been at its bound [s]
    sync_error: tuple[float, ...] = ()  # anchor sync: beta_hat - beta_ref, low-passed [rad]; () zeros


@dataclass(frozen=True, slots=True)
class StepOutput:
    """The commands of one step and the intermediate quantities of Fig. 2."""

    steer_rates: tuple[float, ...]  # beta_dot_ref, steer-rate commands [rad/s]
    drive_rates: tuple[float, ...]  # phi_dot_ref, drive-rate commands [rad/s]
    steer_angles: tuple[float, ...]  # beta_ref = beta_hat + t_s beta_dot_ref [rad]
    twist: Vec3  # xi_dot_ref, the projected base twist command in base frame
    icr_ref: Point  # ICR_ref in base frame [m] (eq. 10 or 11)
    icr_next: Point  # ICR_next, the QP solution in base frame [m]
    status: Status
    icr_desired: Point = (0.0, 0.0)  # ICR* (eq. 7) [m]
    icr_current: Point = (0.0, 0.0)  # ICR_curr (eq. 9) [m]
    twist_measured: Vec3 = (0.0, 0.0, 0.0)  # odometry twist (eq. 6)


def initial_state(model, steer_angles: Sequence[float] | None = None) -> ControllerState:
    """State at rest for ``model`` (a :class:`~swmr.RobotModel`) with the given steer angles
    [rad] (zeros by default)."""
    num_wheels, robot_name = model.num_wheels, model.name
    n = num_wheels
    if steer_angles is None:
        betas = (0.0,) * n
    else:
        betas = _float_tuple("reset", "steer_angles", steer_angles)
    if len(betas) != n:
        raise ConfigError(
            f"steer_angles has {len(betas)} entries: robot '{robot_name}' has {n} wheels"
        )
    for i, b in enumerate(betas):
        if not math.isfinite(b):
            raise ConfigError(f"steer_angles[{i}] = {b!r}: must be finite [rad]")
    return ControllerState(
        steer_angles=betas,
        steer_rates=(0.0,) * n,
        twist=(0.0, 0.0, 0.0),
        drive_rates=(0.0,) * n,
        steer_accels=(0.0,) * n,
    )
