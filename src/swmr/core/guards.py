"""The guards at the control step's boundary: commands and measurements (beyond the paper).

Every function here takes anything at all and never raises: a malformed or non-finite input
is reported, and the step replaces it by a safe value (zero twist, the internal reference).
The baselines use the same guards.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

from .geometry import wrap_to_pi
from .types import NO_STATUS, Status, Vec3

if TYPE_CHECKING:
    from .params import ControllerParams
    from .types import ControllerState

__all__ = [
    "as_floats", "as_vec3", "check_command", "check_measurement", "COMMAND_MAGNITUDE_MAX", "CommandCheck",
    "MeasurementCheck", "not_measured", "overflowed", "saturation_scale", "TIME_ROUNDOFF", "ZERO_TWIST",
]

ZERO_TWIST: Vec3 = (0.0, 0.0, 0.0)
TIME_ROUNDOFF = 1e-9  # [s] round-off of k * dt accepted when comparing an age with a timeout
# A command (or derivative) component beyond this [m/s, rad/s, m/s^2, rad/s^2] is absurd: it
# is replaced by zero twist (NUMERIC_OVERFLOW). Below it, eqs. (7)-(8) stay finite for every
# validated parameter (|xi_dot|^2 / delta_1 <= 1e200 / 1e-15), so the step cannot overflow.
COMMAND_MAGNITUDE_MAX = 1e100


def as_vec3(v: object) -> Vec3 | None:
    """Three finite floats, or None for anything else (never raises)."""
    try:
        x, y, z = v  # type: ignore[misc]
        out = (float(x), float(y), float(z))
    except (TypeError, ValueError, OverflowError):
        return None
    if math.isfinite(out[0]) and math.isfinite(out[1]) and math.isfinite(out[2]):
        return out
    return None


def not_measured(v: object) -> bool:
    """Whether a measurement field is absent: an empty sequence (never raises)."""
    if type(v) is tuple:
        return not v
    try:
        return v is not None and not isinstance(v, (str, bytes)) and len(v) == 0  # type: ignore[arg-type]
    except Exception:  # noqa: BLE001 - anything without a length is not "absent"
        return False


def as_floats(v: object, n: int) -> tuple[float, ...] | None:
    """``n`` finite floats, or None for anything else (never raises)."""
    if type(v) is tuple and len(v) == n:  # the common case: a tuple of finite floats
        for x in v:
            if type(x) is not float or x - x != 0.0:  # x - x is nan for nan and +-inf
                break
        else:
            return v  # type: ignore[return-value]
    try:
        out = v if type(v) is tuple else tuple(v)  # type: ignore[arg-type]
        if len(out) != n:
            return None
        total = math.fsum(out)  # raises TypeError for non-numbers; nan/inf propagate
    except (TypeError, ValueError, OverflowError):
        return None
    if not math.isfinite(total) or any(type(x) is not float for x in out):
        # Slow path: ints and numpy scalars are fine, but each must be finite.
        try:
            out = tuple(float(x) for x in out)
        except (TypeError, ValueError, OverflowError):
            return None
        for x in out:
            if not math.isfinite(x):
                return None
    return out


def saturation_scale(twist: Vec3, linear_speed_max: float, angular_speed_max: float) -> float:
    """Uniform scale <= 1 bringing |v| and |omega| within their maxima (keeps the ICR)."""
    v = math.hypot(twist[0], twist[1])
    w = abs(twist[2])
    scale = 1.0
    if v > linear_speed_max:
        scale = linear_speed_max / v
    if w * scale > angular_speed_max:
        scale = angular_speed_max / w
    return scale


class CommandCheck(NamedTuple):
    """What :func:`check_command` made of a command."""

    twist: Vec3  # xi_dot* to follow [m/s, m/s, rad/s]
    twist_acc: Vec3  # xi_ddot* to follow
    accepted: Vec3  # the command to remember (held when none is given)
    age: float  # time since ``accepted`` was given [s]
    status: Status  # COMMAND_REJECTED, COMMAND_STALE or COMMAND_SATURATED, or none


def check_command(
    twist_des: object,
    twist_acc_des: object,
    state: "ControllerState",
    params: "ControllerParams",
) -> CommandCheck:
    """The command to follow this step, from the state's last command and its age and the
    parameters' ``dt``, ``command_timeout``, ``linear_speed_max`` and ``angular_speed_max``;
    never raises.

    * malformed or non-finite -> zero twist (``COMMAND_REJECTED``): the robot brakes;
    * a component beyond :data:`COMMAND_MAGNITUDE_MAX` -> zero twist (``NUMERIC_OVERFLOW``);
    * ``twist_des=None`` holds ``last_command`` (zero derivative) for ``command_timeout``
      (``COMMAND_HELD``), then zero twist (``COMMAND_STALE``); ``twist_acc_des=None`` means
      zero;
    * above ``linear_speed_max``/``angular_speed_max`` -> scaled uniformly, ICR kept
      (``COMMAND_SATURATED``).
    """
    dt, command_timeout = params.dt, params.command_timeout
    if twist_des is None:
        cmd, acc, age = state.last_command, ZERO_TWIST, state.command_age + dt
    else:
        cmd = as_vec3(twist_des)
        acc = ZERO_TWIST if twist_acc_des is None else as_vec3(twist_acc_des)
        age = 0.0
        if cmd is None or acc is None:
            return CommandCheck(ZERO_TWIST, ZERO_TWIST, ZERO_TWIST, 0.0, Status.COMMAND_REJECTED)
        big = COMMAND_MAGNITUDE_MAX
        if not all(-big <= x <= big for x in cmd + acc):
            return CommandCheck(ZERO_TWIST, ZERO_TWIST, ZERO_TWIST, 0.0, Status.NUMERIC_OVERFLOW)
    if age > command_timeout + TIME_ROUNDOFF:
        return CommandCheck(ZERO_TWIST, ZERO_TWIST, ZERO_TWIST, age, Status.COMMAND_STALE)
    held = Status.COMMAND_HELD if twist_des is None else NO_STATUS
    scale = saturation_scale(cmd, params.linear_speed_max, params.angular_speed_max)
    if scale < 1.0:
        cmd = (cmd[0] * scale, cmd[1] * scale, cmd[2] * scale)
        acc = (acc[0] * scale, acc[1] * scale, acc[2] * scale)
        return CommandCheck(cmd, acc, cmd, age, Status.COMMAND_SATURATED | held)
    return CommandCheck(cmd, acc, cmd, age, held)


class MeasurementCheck(NamedTuple):
    """What :func:`check_measurement` made of a measurement."""

    steer_angles: tuple[float, ...] | None  # unwrapped onto beta_ref(k-1); None on a fault [rad]
    raw: "tuple[float, ...] | None"  # the well-formed reading (angles, rates, drives), or None
    raw_steer_angles: tuple[float, ...]  # the last well-formed steer reading, as given [rad]
    unseen_travel: tuple[float, ...]  # commanded |travel| since the reading last changed [rad]
    status: Status


def check_measurement(
    measured: object, state: "ControllerState", params: "ControllerParams"
) -> MeasurementCheck:
    """Validate one measurement against the controller's own reference; never raises.

    From ``state``: beta_ref(k-1) and the last steer commands (``steer_angles``,
    ``steer_rates``), the previous step's ``raw_steer_angles`` and ``unseen_travel``, and the
    last drive commands; from ``params``: ``measurement_tolerance`` (tolerance below),
    ``encoder_freeze_angle`` (freeze_angle) and ``dt``.

    * malformed or non-finite values -> ``MEASUREMENT_FAULT``;
    * a reading differing from beta_ref(k-1) by 2 pi k is unwrapped (``MEASUREMENT_WRAPPED``),
      so encoders reporting angles modulo 2 pi are fine;
    * a reading farther than ``tolerance`` from beta_ref(k-1) after unwrapping (a pi jump, a
      stuck or runaway joint) -> ``MEASUREMENT_INCONSISTENT``;
    * a reading bit-identical while the joint was commanded to travel more than
      ``freeze_angle`` -> ``ENCODER_FROZEN``.

    Steer or drive rates given as an empty sequence are not measured (position-only
    hardware): the commanded ones stand in (the state's steer and drive rates), so eq. (6)
    reads the controller's own motion there.

    ``raw`` is (steer angles, steer rates, drive rates) as read, for odometry (eq. 6).
    """
    reference_angles, reference_rates = state.steer_angles, state.steer_rates
    raw_steer_angles, unseen_travel = state.raw_steer_angles, state.unseen_travel
    own_drive_rates, dt = state.drive_rates, params.dt
    tolerance, freeze_angle = params.measurement_tolerance, params.encoder_freeze_angle
    n = len(reference_angles)
    meas_b = as_floats(getattr(measured, "steer_angles", None), n)
    bd = getattr(measured, "steer_rates", None)
    pd = getattr(measured, "drive_rates", None)
    # Position-only hardware: rates not measured (an empty sequence) are the commanded ones.
    meas_bd = tuple(reference_rates) if not_measured(bd) else as_floats(bd, n)
    if not_measured(pd):
        pd = own_drive_rates if len(own_drive_rates) == n else (0.0,) * n
    meas_pd = as_floats(pd, n)
    if meas_b is None or meas_bd is None or meas_pd is None:
        return MeasurementCheck(
            None, None, tuple(raw_steer_angles), tuple(unseen_travel), Status.MEASUREMENT_FAULT
        )
    wrapped = inconsistent = frozen = False
    pi = math.pi
    tracked = len(raw_steer_angles) == n and len(unseen_travel) == n  # False on the first step
    angles = []
    unseen = []
    for i in range(n):
        b = meas_b[i]
        d = b - reference_angles[i]
        if abs(d) > pi:
            d = wrap_to_pi(d)
            wrapped = True
        if not abs(d) <= tolerance:
            inconsistent = True
        angles.append(reference_angles[i] + d)
        u = 0.0
        if tracked and b == raw_steer_angles[i]:
            u = unseen_travel[i] + abs(reference_rates[i]) * dt
            if u > freeze_angle:
                frozen = True
        unseen.append(u)
    status = NO_STATUS
    if wrapped:
        status |= Status.MEASUREMENT_WRAPPED
    if inconsistent:
        status |= Status.MEASUREMENT_INCONSISTENT
    if frozen:
        status |= Status.ENCODER_FROZEN
    good = None if inconsistent or frozen else tuple(angles)
    return MeasurementCheck(good, (meas_b, meas_bd, meas_pd), meas_b, tuple(unseen), status)


def overflowed(twist: Vec3, drive_rates: Sequence[float]) -> bool:
    """Whether absurd finite inputs (~1e300) overflowed the twist or the drive commands."""
    return not math.isfinite(twist[0] + twist[1] + twist[2] + sum(drive_rates))
