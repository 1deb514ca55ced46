"""swmr for FRC swerve drives, in wpimath's types (needs robotpy-wpimath: the ``frc`` extra).

:class:`SwerveController` is what a RobotPy drivetrain calls each loop instead of
``SwerveDrive4Kinematics.toSwerveModuleStates`` + ``desaturateWheelSpeeds`` + ``optimize``:
it takes the desired ``ChassisSpeeds`` (robot-relative) and the measured
``SwerveModuleState`` of each module, and returns the module states for the next period and
the steer-rate feed-forward of each module. Underneath is the ICR controller of Sorour et al.
(RA-L 2017, :func:`swmr.core.controller.step`, with :func:`default_params`), so every steer rate
and acceleration limit holds (eq. 12) and so do the module speed and acceleration limits given,
whatever the driver does with the sticks, and the module states form one rigid twist (no wheel
scrubs against the others, eqs. 2 and 16) on every period where a twist fits those drive
limits (the others, status ``DRIVE_CLAMPED``: each speed clamped to its limits).

What a drivetrain can rely on:

* **re-synchronisation**: the first :meth:`~SwerveController.calculate` after construction,
  and the first after a gap longer than ``params.command_timeout`` (0.5 s; a disabled robot,
  whose code stops calling it), starts from the measured module states (their angles, and
  the twist their speeds imply) instead of from the controller's last internal state;
  :meth:`~SwerveController.reset` does the same explicitly;
* **a zero command holds the module angles**: a robot in motion brakes keeping its wheels
  on the current ICR, a robot at rest keeps every module where it is (a steer motor still
  turning is braked within its acceleration limit); :meth:`~SwerveController.x_lock` is the
  explicit defensive X;
* **errors as wpimath raises them**: a value of the wrong type (``None``, a tuple or a string
  for ``ChassisSpeeds``, anything but ``SwerveModuleState`` in the measurements) raises
  :class:`InputTypeError` (a ``TypeError``), the wrong number of module states
  :class:`~swmr.ConfigError` (a ``ValueError``), at the call. Non-finite *values* (a NaN
  speed command, an encoder reading inf) are run-time faults: they do not raise, the
  controller brakes through the same limits and sets ``COMMAND_REJECTED`` or
  ``MEASUREMENT_FAULT`` in :attr:`~SwerveController.status`;
* encoder angles may be reported with any 2 pi wrap (``Rotation2d`` wrapped to (-pi, pi] or
  multi-turn): they are unwrapped onto the controller's angles without a status flag.

Crosswalk to wpimath's swerve API:

============================================  ==============================================
wpimath                                       swmr
============================================  ==============================================
``module_locations`` (``Translation2d``, m)   ``RobotModel.hip_positions`` (base frame, m)
``ChassisSpeeds(vx, vy, omega)``              ``twist_des`` (xi_dot*, base frame)
``SwerveModuleState.angle``                   ``steer_angles`` (beta; swmr's are multi-turn,
                                              WPILib's wrapped to (-pi, pi])
``SwerveModuleState.speed`` (m/s)             ``wheel_radius * drive_rates`` (r_w phi_dot)
steer motor max velocity / acceleration       ``steer_rate_max`` / ``steer_accel_max``
max module speed / acceleration               ``drive_rate_max`` / ``drive_accel_max`` x r_w
``toSwerveModuleStates`` + ``optimize``       :meth:`SwerveController.calculate`
``resetHeadings``                             :meth:`SwerveController.reset`
============================================  ==============================================

FRC swerve modules are coaxial (steer offset d = 0). The commanded twist derivative fed to
the controller is zero: joystick commands are steps, and the robust preset's twist loop and
drive limits shape them.

Speed: with the compiled core, :meth:`~SwerveController.calculate` is one C++ call that reads
the wpimath objects through their public interfaces (the ``ChassisSpeeds`` properties, the
measured states' WPILib struct serialisation ``wpiutil.wpistruct.packArray``), steps the
controller and makes the returned states with one ``wpistruct.unpackArray``
(``benchmarks/frc_speed.py`` prints its cost beside ``toSwerveModuleStates`` + ``optimize``);
:attr:`SwerveController.backend` says which is used. The Python backend, used when the core
does not implement the parameters, gives the same results bit for bit, more slowly.
"""

from __future__ import annotations

import dataclasses
import math
import time
import types
from collections.abc import Callable, Sequence
from typing import NamedTuple

from .core.braking import approach_rate
from .core.controller import step as controller_step
from .core.errors import ConfigError, SwmrError, require
from .core.geometry import TWO_PI, reduce_mod_pi, wrap_to_pi
from .core.icr import TRANSLATION_RADIUS_FRACTION, current_icr, least_squares_icr
from .core.kinematics import drive_rates_from_rows, f_row, odometry, wheel_rows
from .core.limits import DriveLimits, Grip, eq12_rate_interval
from .core.model import RobotModel
from .core.native import load as load_native, resolve_backend
from .core.params import ControllerParams
from .core.types import ControllerState, JointState, Status, StepOutput, initial_state

_geometry = require("wpimath.geometry", "frc", "swmr.frc")
_kinematics = require("wpimath.kinematics", "frc", "swmr.frc")
Rotation2d = _geometry.Rotation2d
Translation2d = _geometry.Translation2d
ChassisSpeeds = _kinematics.ChassisSpeeds
SwerveModuleState = _kinematics.SwerveModuleState
SwerveModulePosition = _kinematics.SwerveModulePosition

__all__ = ["FrcState", "GRIP_DEFAULT", "HOLD_SPEED", "HOLD_SYNC_ANGLE", "InputTypeError", "MEASURED_ANGLE_MAX", "MEASURED_SPEED_MAX",
           "REST_SPEED", "SwerveController", "default_params", "frc_step", "hold_twist", "robot_relative_acceleration"]

# [m/s] every module slower than this: the robot is at rest, and a zero command then holds
# each module where it is (no ICR is steered toward). Braking to it from the twist loop is
# exponential; dropping the last 1 mm/s is within any drive acceleration limit.
REST_SPEED = 1e-3
# [m/s, rad/s] the size of hold_twist: far below REST_SPEED (the braking ends at rest) and far
# above eq. (7)'s delta_1 (1e-9), so the held ICR is the current one.
HOLD_SPEED = 1e-4
_ZERO = (0.0, 0.0, 0.0)
# [rad] a steer reading beyond this magnitude is a fault (as a non-finite one): past it a double
# cannot tell angles 1e-7 rad apart, and unwrapping it by 2 pi k is meaningless.
MEASURED_ANGLE_MAX = 1e9
# [m/s] a module speed reading beyond this magnitude is a fault (as a non-finite one).
MEASURED_SPEED_MAX = 1e6
# [rad] at rest, a module measured this far from its held angle was turned (by hand): held there.
HOLD_SYNC_ANGLE = 0.05
# [m] default_params' singular zone: a rotation about a module settles this far from its hip.
SINGULAR_ZONE_RADIUS = 2e-4
# [m/s^2] the wheels' grip when none is given: mu = 1 on carpet (PathPlannerLib's default
# wheelCOF, 1.0) times g.
GRIP_DEFAULT = 9.81


class InputTypeError(SwmrError, TypeError):
    """A value of the wrong type given to :mod:`swmr.frc` (where wpimath raises ``TypeError``)."""


def default_params(dt: float = 0.02) -> ControllerParams:
    """``ControllerParams.robust()`` at period ``dt`` [s], with these changes for a module whose
    steer motor runs a position loop on the returned angle and whose drive motor runs its own
    velocity loop on the returned speed:

    * ``singular_zone_radius = 2e-4`` m: a rotation about a module (WPILib's centre of rotation
      at a module) settles 0.2 mm from its hip (0.06 in/s off at 2 pi rad/s; the robust 15 mm
      would be 3.7 in/s), and ``SINGULAR_ZONE`` says so (:func:`settled_in_zone`);
    * ``twist_gain = 1 / dt``: eq. (15) reaches the command in one period (the drive limits
      shape it), since :func:`frc_step` closes eq. (15) on the controller's own twist (the
      module velocity loops close on the wheel speeds; see :func:`frc_step`);

    * ``reference_sync_time=inf``: the reference angles move exactly by dt x the returned
      steer rate (eq. 12's limits hold on the angle sequence itself; the robust default
      pulls the reference toward the encoders, which a position loop makes unnecessary;
      :class:`SwerveController` re-synchronises on the measurements after a gap instead);
    * ``project_without_dropped=False``, ``steer_resync=False``: eq. (16) always projects on
      every wheel's no-skid constraint at the returned angles, so the module states form one
      rigid twist (those robust options project on the lines the wheels are converging to,
      which keeps the base moving at the price of a brief slip).
    """
    return ControllerParams.robust(dt=dt, project_without_dropped=False, reference_sync_time=math.inf,
                                   steer_resync=False, twist_gain=1.0 / dt,
                                   singular_zone_radius=SINGULAR_ZONE_RADIUS)


def robot_relative_acceleration(ax: float, ay: float, alpha: float, speeds: object, heading: object) -> object:
    """The ``accel`` of :meth:`SwerveController.calculate` from a field-relative acceleration.

    ``ax``, ``ay`` [m/s^2] and ``alpha`` [rad/s^2]: the trajectory's acceleration in the field
    frame (Choreo's sample ``ax, ay, alpha``; WPILib's ``Trajectory.State``: ``acceleration``
    along the path plus ``velocity**2 * curvature`` across it); ``speeds``: the robot-relative
    ``ChassisSpeeds`` being commanded; ``heading``: the robot's ``Rotation2d`` (or radians).
    The derivative of the robot-relative velocity v_r = R(theta)^T v_f is R(theta)^T a_f
    + omega (v_ry, -v_rx) [m/s^2] (the frame turns under the velocity); alpha is unchanged.
    Returns a ``ChassisSpeeds`` (ax, ay, alpha) in the robot frame."""
    theta = heading if isinstance(heading, (int, float)) else heading.radians()
    c, s = math.cos(theta), math.sin(theta)
    w = speeds.omega
    return ChassisSpeeds(c * ax + s * ay + w * speeds.vy, -s * ax + c * ay - w * speeds.vx, alpha)


def hold_twist(model: RobotModel, params: ControllerParams, steer_angles: Sequence[float]) -> tuple[float, float, float]:
    """The command that brakes a moving robot while holding its wheels: a twist of the tiny
    size HOLD_SPEED whose eq. (7) ICR* is the wheels' current ICR (eq. 9 at ``steer_angles``,
    as the step computes it), so eq. (10) keeps ICR_ref there and the wheels keep their
    angles while the twist loop (eq. 15) and the drive limits bring the base to rest. (A zero
    twist would steer toward eq. 7's ICR* of a zero twist, the base origin: every module
    turned across its radius.)

    With the ICR at the R_inf bound (parallel wheels) it is a pure translation along the
    wheels (steered as one, ``exact_translation``); otherwise a rotation about the ICR,
    pre-distorted by the inverse of eq. (7)'s saturation (``icr_saturation``: R_inf tanh(r /
    R_inf) of the distance or of each coordinate) and with theta_dot + delta_1 in place of
    theta_dot, so that eq. (7) returns the ICR itself."""
    eq9 = least_squares_icr if params.icr_least_squares else current_icr
    x, y = eq9(model.hip_positions, steer_angles, params.parallel_threshold, params.icr_radius_max)
    r = params.icr_radius_max
    d = math.hypot(x, y)
    if d >= TRANSLATION_RADIUS_FRACTION * r:
        k = HOLD_SPEED / d
        return (k * y, -k * x, 0.0)
    if params.icr_saturation == "norm":
        if d > 0.0:
            g = r * math.atanh(d / r) / d
            x, y = g * x, g * y
    else:
        x, y = r * math.atanh(x / r), r * math.atanh(y / r)
    w = HOLD_SPEED / (1.0 + math.hypot(x, y))
    k = w + params.icr_eps
    return (k * y, -k * x, w)


@dataclasses.dataclass(frozen=True, slots=True, kw_only=True)
class FrcState:
    """What :func:`frc_step` carries between periods."""

    core: ControllerState  # the ICR controller's state
    turns: tuple[float, ...]  # 2 pi k_i added to each raw encoder angle to unwrap it [rad]
    at_rest: bool  # every module speed of the last step was within REST_SPEED


def module_speeds(model: RobotModel, steer_angles: Sequence[float], twist: Sequence[float]) -> list[float]:
    """Each module's wheel speed [m/s] for ``twist`` at ``steer_angles``: f(beta_i) xi_dot (eq.
    1 with d = 0 and no slip), the speed along the module's heading."""
    out = []
    for h, b in zip(model.hip_positions, steer_angles):
        f = f_row(h, 0.0, b)
        out.append(f[0] * twist[0] + f[1] * twist[1] + f[2] * twist[2])
    return out


def unwrap(raw: Sequence[float], reference: Sequence[float], turns: Sequence[float]) -> tuple[list[float], tuple[float, ...]]:
    """Encoder angles onto the controller's angles, and the updated turn offsets.

    Each raw angle gets its offset 2 pi k_i, re-chosen (nearest k) only when it leaves the
    half-turn around the reference: an unchanged reading stays bit-identical (the frozen-
    encoder check compares readings) and a reading equal to the reference mod 2 pi is not a
    jump (no ``MEASUREMENT_WRAPPED``). A reading that is not finite or beyond
    ``MEASURED_ANGLE_MAX`` is a fault: NaN (the step reports ``MEASUREMENT_FAULT``)."""
    out, new_turns = [], []
    for a, ref, k in zip(raw, reference, turns):
        if abs(a) <= MEASURED_ANGLE_MAX:
            u = a + k
            if not abs(u - ref) <= math.pi:
                k = round((ref - a) / TWO_PI) * TWO_PI
                u = a + k
            a = u
        else:
            a = math.nan
        out.append(a)
        new_turns.append(k)
    return out, tuple(new_turns)


def _held(state: ControllerState, model: RobotModel, params: ControllerParams, angles: Sequence[float],
          speeds: Sequence[float]) -> ControllerState:
    """A robot at rest with a zero command: every module keeps its angle; a steer rate still
    non-zero is braked toward 0 within the acceleration limit (eq. 12). Once every steer rate
    is 0 and every measured module is at rest (``speeds`` within REST_SPEED, ``angles`` the
    unwrapped readings, all finite), a module measured more than ``HOLD_SYNC_ANGLE`` from its
    held angle makes the held angles the measured ones: a module turned while the robot stood
    (by hand, disabled, with calls every period) is held where it is, not steered back. (A
    position loop's lag at rest stays far below that: the targets then move by the rates.)"""
    dt, step_max = params.dt, model.steer_accel_max * params.dt
    inv_dt = 1.0 / dt
    rates = [min(max(0.0, r - step_max), r + step_max) for r in state.steer_rates]
    n = len(rates)
    held = [b + dt * r for b, r in zip(state.steer_angles, rates)]
    if all(r == 0.0 for r in rates) and all(abs(s) <= REST_SPEED for s in speeds) \
            and all(math.isfinite(a) for a in angles) \
            and any(abs(a - b) > HOLD_SYNC_ANGLE for a, b in zip(angles, held)):
        held = list(angles)
    return dataclasses.replace(
        state,
        steer_angles=tuple(held),
        steer_rates=tuple(rates),
        twist=_ZERO,
        drive_rates=(0.0,) * n,
        last_command=_ZERO,
        command_age=0.0,
        steer_accels=tuple([(r - p) * inv_dt for r, p in zip(rates, state.steer_rates)]),
    )


def _held_output(state: ControllerState, status: Status) -> StepOutput:
    n = len(state.steer_angles)
    origin = (0.0, 0.0)
    return StepOutput(steer_rates=state.steer_rates, drive_rates=(0.0,) * n, steer_angles=state.steer_angles,
                      twist=_ZERO, icr_ref=origin, icr_next=origin, status=status, icr_desired=origin,
                      icr_current=origin, twist_measured=_ZERO)


def frc_step(
    model: RobotModel,
    params: ControllerParams,
    state: FrcState,
    twist_des: tuple[float, float, float],
    raw_angles: Sequence[float],
    speeds: Sequence[float],
    twist_acc_des: tuple[float, float, float] = _ZERO,
) -> tuple[StepOutput, list[float], FrcState]:
    """One period of :meth:`SwerveController.calculate` on plain floats; never raises.

    ``twist_des``: the ChassisSpeeds (vx, vy, omega); ``raw_angles`` [rad] and ``speeds``
    [m/s]: the measured module states; ``twist_acc_des``: its derivative (ax, ay, alpha) [m/s^2,
    rad/s^2], fed forward in eq. (15) (a trajectory sample's acceleration; zero for a stick). Returns the step's output, each module's speed [m/s]
    (its drive rate times r_w: f(beta_i) xi_dot at the returned angles, within the drive
    limits; where no twist fits them, ``DRIVE_CLAMPED``, the clamped drives), and the new state. The compiled core's
    ``FrcController.calculate`` is this function, bit for bit.

    * the raw angles are unwrapped onto the controller's (:func:`unwrap`);
    * eq. (15)'s measured twist xi_dot (eq. 6) is that of the controller's own drive rates at
      the measured angles, not of the measured speeds: each module's velocity loop closes on
      its wheel speed, and a second loop on the same speeds would integrate their lag (a
      brownout: the command wound up to 1.2 x, the bound of ``twist_correction_max``; a
      disabled robot whose wheels were braked: the internal twist kept while the command was
      zero). A zero command thus stops within the drive deceleration limit whatever the
      measured speeds say; a speed reading that is not finite or beyond
      ``MEASURED_SPEED_MAX`` is still a ``MEASUREMENT_FAULT``;
    * a zero command with the robot at rest holds every module (:func:`_held`, no ICR
      stage: status ``UNCONSTRAINED``, plus ``MEASUREMENT_FAULT`` if a reading is not
      finite);
    * a zero command with the robot moving: :func:`swmr.core.controller.step` brakes the base with
      its wheels on their current ICR — by itself with the projective ICR (``icr_space=
      "projective"``, the default: a zero twist holds ICR_curr), on :func:`hold_twist` with the
      planar one;
    * otherwise :func:`swmr.core.controller.step` on the command (a non-finite one is rejected
      there: ``COMMAND_REJECTED``, braking toward a zero twist).
    """
    angles, turns = unwrap(raw_angles, state.core.steer_angles, state.turns)
    rw = model.wheel_radius
    drives = [d if abs(s) <= MEASURED_SPEED_MAX else math.nan for d, s in zip(state.core.drive_rates, speeds)]
    zero = twist_des[0] == 0.0 and twist_des[1] == 0.0 and twist_des[2] == 0.0 \
        and twist_acc_des[0] == 0.0 and twist_acc_des[1] == 0.0 and twist_acc_des[2] == 0.0
    if zero and state.at_rest:
        core = _held(state.core, model, params, angles, speeds)
        finite = all(math.isfinite(x) for x in angles) and all(math.isfinite(x) for x in drives)
        status = Status.UNCONSTRAINED if finite else Status.UNCONSTRAINED | Status.MEASUREMENT_FAULT
        out = _held_output(core, status)
        return out, module_speeds(model, out.steer_angles, out.twist), FrcState(core=core, turns=turns, at_rest=True)
    twist = hold_twist(model, params, state.core.steer_angles) if zero and params.icr_space == "planar" else twist_des
    js = JointState(angles, None, drives)
    out, core = controller_step(model, params, state.core, twist, twist_acc_des, js)
    if settled_in_zone(model, params, out):
        out = dataclasses.replace(out, status=out.status | Status.SINGULAR_ZONE)
    v = [d * rw for d in out.drive_rates]  # eq. (5) within the drive limits (rigid unless DRIVE_CLAMPED)
    at_rest = all(abs(s) <= REST_SPEED for s in v)
    return out, v, FrcState(core=core, turns=turns, at_rest=at_rest)


def settled_in_zone(model: RobotModel, params: ControllerParams, out: StepOutput) -> bool:
    """ICR* lies inside a hip's singular zone (within ``singular_zone_radius`` of it) and
    ICR_next is not ICR*: with ``singular_mode="settle"`` the ICR is held on the zone's
    boundary, so the module states are off the command by up to R_zone |omega| (at most that
    on every module's speed and on the base's velocity). :func:`frc_step` reports it as
    ``SINGULAR_ZONE`` (the core sets it only while ICR_curr is inside a zone)."""
    if params.singular_mode != "settle":
        return False
    x, y = out.icr_desired
    if out.icr_next == out.icr_desired or not (math.isfinite(x) and math.isfinite(y)):
        return False
    r = params.singular_zone_radius
    return any(math.hypot(x - hx, y - hy) < r for hx, hy in model.hip_positions)


def resync_state(model: RobotModel, params: ControllerParams, angles: Sequence[float],
                 speeds: Sequence[float] | None) -> FrcState:
    """The state that starts from measured module angles [rad] and speeds [m/s] (None: at
    rest): the steer angles as measured, not turning; the twist eq. (6) fits to the
    measured wheel speeds, and the drive rates of that twist at those angles."""
    core = initial_state(model, angles)
    if speeds is not None and not all(abs(s) <= MEASURED_SPEED_MAX for s in speeds):
        speeds = None  # a faulty reading: nothing to start from but rest
    if speeds is not None and any(s != 0.0 for s in speeds):
        rw, n = model.wheel_radius, model.num_wheels
        twist = odometry(model, core.steer_angles, (0.0,) * n, [s / rw for s in speeds], params.odometry_damping)
        f_rows, _ = wheel_rows(model, core.steer_angles)
        drives = drive_rates_from_rows(f_rows, (0.0,) * n, twist, 0.0, rw)
        if all(math.isfinite(x) for x in (*twist, *drives)):  # else (absurd radii): from rest
            core = dataclasses.replace(core, twist=twist, drive_rates=tuple(drives))
    v = module_speeds(model, core.steer_angles, core.twist)
    return FrcState(core=core, turns=(0.0,) * model.num_wheels, at_rest=all(abs(s) <= REST_SPEED for s in v))


def _default_clock() -> Callable[[], float]:
    """WPILib's FPGA timestamp when wpilib is installed (the roboRIO's clock on a robot, the
    simulated time under ``robotpy sim`` / ``robotpy test``), else ``time.monotonic``."""
    try:
        import wpilib
    except ImportError:
        return time.monotonic
    return wpilib.Timer.getFPGATimestamp


def _struct_bindings() -> types.SimpleNamespace | None:
    """What the compiled fast path needs from wpimath: the struct serialisers of the module
    states and the types, or None if their layout is not the one it reads (speed; angle in
    radians).

    ``unpack_type`` is a plain class carrying SwerveModuleState's ``WPIStruct`` (the protocol by
    which wpistruct finds a type's serialiser): unpackArray makes SwerveModuleState objects from
    it, looking the serialiser up in a class dictionary rather than through pybind11."""
    try:
        ws = require("wpiutil.wpistruct", "frc", "swmr.frc")
        layout = (ws.getSchema(SwerveModuleState), ws.getSchema(Rotation2d))
        unpack_type = type("SwerveModuleStateStruct", (), {"WPIStruct": SwerveModuleState.WPIStruct})
        probe = ws.unpackArray(unpack_type, ws.packArray([SwerveModuleState(1.5, Rotation2d(-0.5))]))
    except Exception:  # noqa: BLE001 - any failure: no fast path, same results
        return None
    if layout != ("double speed;Rotation2d angle", "double value") or not (
        len(probe) == 1 and type(probe[0]) is SwerveModuleState and probe[0].speed == 1.5
        and probe[0].angle.radians() == -0.5
    ):
        return None
    return types.SimpleNamespace(packArray=ws.packArray, unpackArray=ws.unpackArray, unpack_type=unpack_type,
                                 ChassisSpeeds=ChassisSpeeds, SwerveModuleState=SwerveModuleState)


class _Inputs(NamedTuple):
    twist: tuple[float, float, float]
    angles: list[float]  # [rad], as read
    speeds: list[float]  # [m/s]
    states: list  # the SwerveModuleState list


class SwerveController:
    """Module states from ChassisSpeeds that respect the steer limits and never scrub.

    ``module_locations``: the modules' positions relative to the robot centre [m] (the
    list given to ``SwerveDrive4Kinematics``), N >= 3; ``steer_rate_max`` [rad/s] and
    ``steer_accel_max`` [rad/s^2]: what each steer motor can do; ``wheel_radius`` [m];
    ``dt``: the loop period [s] (TimedRobot: 0.02); ``params``: a
    :class:`swmr.ControllerParams` (default :func:`default_params`; its ``dt`` is replaced
    by ``dt``). ``drive_speed_max`` [m/s] and ``drive_accel_max`` [m/s^2] bound each
    module's wheel speed and its change (robust preset: the twist is scaled, ICR kept).
    They are enforced whatever ``params`` says (a :class:`swmr.core.limits.DriveLimits` is
    added to its limits when one is finite). ``contact_accel_max`` [m/s^2]: the sideways acceleration the wheels' grip
    takes, mu g (PathPlannerLib's ``wheelCOF`` x 9.81): at speed the ICR then turns the
    modules no faster than the carpet lets the robot turn its velocity
    (a :class:`swmr.core.limits.Grip` limit in the params); None (default): ``GRIP_DEFAULT`` = 9.81 (mu = 1)
    with the default params, the value in ``params`` when they are given; ``math.inf``: the
    steer limits only. ``clock``: a function returning the time [s], for the
    re-synchronisation after a gap (default: ``wpilib.Timer.getFPGATimestamp`` when wpilib
    is installed: the simulated time wherever wpilib's HAL is simulated, i.e. ``robotpy
    sim`` / ``robotpy test`` and any script that pauses and steps it with
    ``wpilib.simulation.pauseTiming`` / ``stepTiming``, the wall time in a script that does
    not; else ``time.monotonic``; a script that simulates time itself passes its own).
    """

    def __init__(
        self,
        module_locations: Sequence[object],
        *,
        steer_rate_max: float,
        steer_accel_max: float,
        wheel_radius: float,
        dt: float = 0.02,
        params: ControllerParams | None = None,
        drive_speed_max: float = math.inf,
        drive_accel_max: float = math.inf,
        clock: Callable[[], float] | None = None,
        contact_accel_max: float | None = None,
    ) -> None:
        hips = []
        for i, t in enumerate(module_locations):
            if not isinstance(t, Translation2d):
                raise ConfigError(
                    f"SwerveController.module_locations[{i}] = {t!r}: expected a wpimath.geometry.Translation2d"
                )
            hips.append((t.x, t.y))
        if params is not None and not isinstance(params, ControllerParams):
            raise ConfigError(f"SwerveController.params = {params!r}: expected a swmr.ControllerParams or None")
        for name, value in (("drive_speed_max", drive_speed_max), ("drive_accel_max", drive_accel_max),
                            ("contact_accel_max", GRIP_DEFAULT if contact_accel_max is None else contact_accel_max)):
            if isinstance(value, bool) or not (isinstance(value, (int, float)) and value > 0):
                raise ConfigError(f"SwerveController.{name} = {value!r}: must be > 0 (inf for no limit)")
        if clock is not None and not callable(clock):
            raise ConfigError(f"SwerveController.clock = {clock!r}: expected a function returning seconds, or None")
        model = RobotModel(
            name="frc_swerve",
            hip_positions=tuple(hips),
            steer_offset=0.0,
            wheel_radius=wheel_radius,
            steer_rate_max=steer_rate_max,
            steer_accel_max=steer_accel_max,
        )
        # Module speed limits [m/s, m/s^2] as the model's drive limits [rad/s, rad/s^2].
        rw = model.wheel_radius
        for name, value in (("drive_speed_max", drive_speed_max), ("drive_accel_max", drive_accel_max)):
            if value != math.inf and not math.isfinite(value / rw):
                raise ConfigError(f"SwerveController.{name} = {value!r}: over wheel_radius = {rw!r} m it overflows; "
                                  f"valid range: (0, {rw * 1.7e308:.3g}] or inf for no limit")
        self.model = dataclasses.replace(model, drive_rate_max=drive_speed_max / rw, drive_accel_max=drive_accel_max / rw)
        if params is None:
            self.params = default_params(dt)
            grip = GRIP_DEFAULT if contact_accel_max is None else contact_accel_max
        else:
            self.params = dataclasses.replace(params, dt=dt)
            grip = contact_accel_max
        if grip is not None and grip != math.inf and self.params.icr_space != "projective":
            raise ConfigError(f"SwerveController.contact_accel_max = {grip!r} needs params.icr_space = "
                              f"'projective' (params has {self.params.icr_space!r}); pass contact_accel_max=math.inf "
                              "or projective params")
        limits = list(self.params.limits)
        if grip is not None:
            limits = [lim for lim in limits if not isinstance(lim, Grip)]
            if grip != math.inf:
                limits.append(Grip(accel_max=grip))
        if (drive_speed_max != math.inf or drive_accel_max != math.inf) and not any(
                isinstance(lim, DriveLimits) for lim in limits):
            # drive_speed_max / drive_accel_max are limits the caller asked for: enforced.
            limits.append(DriveLimits())
        if tuple(limits) != self.params.limits:
            self.params = dataclasses.replace(self.params, limits=tuple(limits))
        self.params.check_against(self.model)
        self._clock = clock if clock is not None else _default_clock()
        self._core = None  # the compiled FrcController, or None: frc_step in Python
        wpi = _struct_bindings()
        if wpi is not None and resolve_backend("auto", self.model, self.params) == "native":
            self._core = load_native().FrcController(self.model, self.params, wpi, self._clock,
                                                     self.params.command_timeout)
            # calculate() is then the compiled method itself (one call per period); it calls
            # self._calculate for what it does not do (the first call, after a gap, errors).
            self._core.fallback = self._calculate
            self._core.accel_ok = self.params.twist_feedforward  # else calculate(accel=) raises, in Python
            self.calculate = self._core.calculate
        self._state = resync_state(self.model, self.params, (0.0,) * self.model.num_wheels, None)
        self._python_last_call = math.nan  # the Python backend's clock time of the last call
        self._python_steps = 0  # the Python backend's number of periods
        self._output: StepOutput | None = None  # a step's output made in Python (Python backend, x_lock)
        self._output_step = -1  # ... and the period it belongs to
        self._positions: tuple[float, list[float]] | None = None  # (clock, distances) of the last position-only call
        self._push()

    def __repr__(self) -> str:
        m = self.model
        return (f"SwerveController({m.num_wheels} modules, steer {m.steer_rate_max:g} rad/s, "
                f"{m.steer_accel_max:g} rad/s^2, drive {m.drive_rate_max * m.wheel_radius:g} m/s, "
                f"{m.drive_accel_max * m.wheel_radius:g} m/s^2, dt = {self.params.dt:g} s, "
                f"backend {self.backend!r})")

    @property
    def num_modules(self) -> int:
        return self.model.num_wheels

    @property
    def clock(self) -> Callable[[], float]:
        """The time source [s] of the re-synchronisation after a gap (set at construction)."""
        return self._clock

    @property
    def backend(self) -> str:
        """``"native"`` (the compiled core converts and steps) or ``"python"``."""
        return "native" if self._core is not None else "python"

    # --- state -----------------------------------------------------------------------

    @property
    def state(self) -> ControllerState:
        """The ICR controller's state (:class:`swmr.ControllerState`) after the last period."""
        return self._core.state if self._core is not None else self._state.core

    def _frc_state(self) -> FrcState:
        core = self._core
        if core is None:
            return self._state
        return FrcState(core=core.state, turns=tuple(core.turns), at_rest=core.at_rest)

    def _push(self) -> None:
        """Write ``self._state`` into the compiled core (after a re-sync or x_lock)."""
        core = self._core
        if core is not None:
            s = self._state
            core.state, core.turns, core.at_rest = s.core, list(s.turns), s.at_rest

    def _get_last_call(self) -> float:
        return self._core.last_call if self._core is not None else self._python_last_call

    def _set_last_call(self, now: float) -> None:
        if self._core is not None:
            self._core.last_call = now
        else:
            self._python_last_call = now

    def _steps(self) -> int:
        return self._core.steps if self._core is not None else self._python_steps

    @property
    def last_output(self) -> StepOutput | None:
        """The :class:`swmr.StepOutput` of the last period (status flags, ICRs, twist), for
        telemetry; None before the first. (With the compiled core it is built when read.)"""
        steps = self._steps()
        if steps == 0:
            return None
        if self._output_step == steps:
            return self._output
        return self._core.last_output()

    @property
    def status(self) -> Status:
        """The status flags of the last period (``Status(0)`` before the first)."""
        steps = self._steps()
        if steps == 0:
            return Status(0)
        if self._output_step == steps:
            return self._output.status
        return self._core.last_status()

    # --- inputs ----------------------------------------------------------------------

    def _check_measured(self, measured: object, what: str, kinds: tuple[type, ...]) -> list:
        n = self.model.num_wheels
        names = " / ".join(f"wpimath.{k.__module__.split('.')[1]}.{k.__name__}" for k in kinds)
        if isinstance(measured, (str, bytes)) or not isinstance(measured, Sequence):
            raise InputTypeError(f"SwerveController.{what} = {measured!r}: expected a list of {n} {names}")
        if len(measured) != n:
            raise ConfigError(
                f"SwerveController.{what} has {len(measured)} entries: expected {n}, one per module"
            )
        for i, m in enumerate(measured):
            if not isinstance(m, kinds):
                raise InputTypeError(f"SwerveController.{what}[{i}] = {m!r}: expected a {names}")
        return list(measured)

    def _inputs(self, speeds: object, measured: object, now: float = math.nan) -> _Inputs:
        if not isinstance(speeds, ChassisSpeeds):
            raise InputTypeError(
                f"SwerveController.calculate(speeds = {speeds!r}): expected a wpimath.kinematics.ChassisSpeeds"
            )
        items = self._check_measured(measured, "calculate(measured)", (SwerveModuleState, SwerveModulePosition))
        if any(isinstance(m, SwerveModulePosition) for m in items):
            if not all(isinstance(m, SwerveModulePosition) for m in items):
                raise InputTypeError("SwerveController.calculate(measured): mixes SwerveModuleState and "
                                     "SwerveModulePosition; give one kind for every module")
            rates = self._position_rates(items, now)
            states = [SwerveModuleState(v, m.angle) for v, m in zip(rates, items)]
        else:
            self._positions = None
            states = items
        return _Inputs((speeds.vx, speeds.vy, speeds.omega), [m.angle.radians() for m in states],
                       [m.speed for m in states], states)

    def _position_rates(self, positions: Sequence[object], now: float) -> list[float]:
        """Module speeds [m/s] from positions differenced over the clock: (d - d_prev) / (t - t_prev)
        since the last call; 0 (at rest) for the first call, after a gap longer than
        ``params.command_timeout``, or a clock that did not advance."""
        distances = [m.distance for m in positions]
        last, self._positions = self._positions, (now, distances)
        if last is None:
            return [0.0] * len(distances)
        elapsed = now - last[0]
        if not 0.0 < elapsed <= self.params.command_timeout:
            return [0.0] * len(distances)
        return [(d - p) / elapsed for d, p in zip(distances, last[1])]

    def _resync_if_stale(self, now: float, inp: _Inputs) -> None:
        """The first call, or the first after a gap > command_timeout: start from ``inp``."""
        if not now - self._get_last_call() <= self.params.command_timeout:
            self._resync(inp.angles, inp.speeds)
        self._set_last_call(now)

    def _resync(self, angles: Sequence[float], speeds: Sequence[float] | None) -> None:
        if all(abs(a) <= MEASURED_ANGLE_MAX for a in angles):
            if speeds is not None and not all(abs(s) <= MEASURED_SPEED_MAX for s in speeds):
                speeds = None
            self._state = resync_state(self.model, self.params, angles, speeds)
            self._push()
        # Non-finite readings: nothing to start from; the step reports MEASUREMENT_FAULT.

    # --- the API ---------------------------------------------------------------------

    def reset(self, modules: Sequence[object]) -> None:
        """Start from the modules' measured state: one ``Rotation2d``, ``SwerveModulePosition``
        (their angles, at rest) or ``SwerveModuleState`` (angles and speeds) per module.
        :meth:`calculate` does this by itself on its first call and after a gap longer than
        ``params.command_timeout``; call it to re-synchronise at any other time."""
        items = self._check_measured(modules, "reset(modules)", (Rotation2d, SwerveModuleState, SwerveModulePosition))
        angles = [(m if isinstance(m, Rotation2d) else m.angle).radians() for m in items]
        for i, a in enumerate(angles):
            if not abs(a) <= MEASURED_ANGLE_MAX:
                raise ConfigError(f"SwerveController.reset(modules[{i}]): angle {a!r} rad must be finite, "
                                  f"within +-{MEASURED_ANGLE_MAX:g} rad")
        speeds = None
        if all(isinstance(m, SwerveModuleState) for m in items):
            speeds = [m.speed for m in items]
        self._resync(angles, speeds)
        self._positions = None
        self._set_last_call(self._clock())

    def calculate(self, speeds: object, measured: Sequence[object],
                  accel: object = None) -> tuple[list[object], list[float]]:
        """The module states for the next period and the steer-rate feed-forward [rad/s].

        ``speeds``: the desired robot-relative ``ChassisSpeeds``; ``measured``: each module's
        ``SwerveModuleState`` (speed [m/s], angle from the steer encoder, any 2 pi wrap), or
        each module's ``SwerveModulePosition`` for hardware that reports positions only (the
        speeds are then the distances differenced over the clock; see :meth:`_position_rates`);
        ``accel``: optional, the derivative of ``speeds`` as a ``ChassisSpeeds`` (ax, ay, alpha
        [m/s^2, rad/s^2], robot-relative, :func:`robot_relative_acceleration`), fed forward in
        eq. (15): a trajectory sample's acceleration (None: zero, as for a stick).
        Returns ``(states, steer_rates)``: ``states[i].angle`` is where module i points at
        the end of the period (wrapped to (-pi, pi]), ``states[i].speed`` its wheel speed
        [m/s] for the period (eq. 16's twist at those angles, within the drive limits: one
        rigid twist for all modules unless ``DRIVE_CLAMPED``), and ``steer_rates[i]`` the
        rate that gets it there, within the steer limits (a feed-forward for a steer loop
        whose drive loop tracks as fast; see the how-to).

        The first call, and the first after a gap longer than ``params.command_timeout``,
        starts from ``measured`` (:meth:`reset`). A zero command holds the modules (see the
        module docstring). Raises :class:`InputTypeError` for a value of the wrong type and
        :class:`~swmr.ConfigError` for the wrong number of states; non-finite values brake
        and set ``COMMAND_REJECTED`` / ``MEASUREMENT_FAULT`` in :attr:`status`.
        """
        return self._calculate(speeds, measured, accel)

    def _calculate(self, speeds: object, measured: Sequence[object],
                   accel: object = None) -> tuple[list[object], list[float]]:
        """calculate() in Python: all of it for the Python backend; for the compiled one, what
        its calculate() hands back (the first call, after a gap, positions, any other Sequence,
        errors)."""
        now = self._clock()
        inp = self._inputs(speeds, measured, now)
        acc = _ZERO
        if accel is not None:
            if not isinstance(accel, ChassisSpeeds):
                raise InputTypeError(f"SwerveController.calculate(accel = {accel!r}): expected a "
                                     "wpimath.kinematics.ChassisSpeeds (ax, ay, alpha) or None")
            if not self.params.twist_feedforward:
                raise ConfigError("SwerveController.calculate(accel=...) needs params.twist_feedforward = True "
                                  "(the given params do not feed an acceleration forward)")
            acc = (accel.vx, accel.vy, accel.omega)
        self._resync_if_stale(now, inp)
        core = self._core
        if core is not None:
            return core.calculate_now(speeds, inp.states, accel)
        out, v, self._state = frc_step(self.model, self.params, self._state, inp.twist, inp.angles, inp.speeds, acc)
        self._python_steps += 1
        self._output, self._output_step = out, self._python_steps
        return [SwerveModuleState(s, Rotation2d(wrap_to_pi(b))) for s, b in zip(v, out.steer_angles)], list(out.steer_rates)

    def x_lock(self, measured: Sequence[object]) -> tuple[list[object], list[float]]:
        """Defensive X-lock: brake to rest (as a zero command does), then turn every module
        so that it rolls along its radius (the wheels form an X, each axle across the line to
        the robot centre) and the robot resists being pushed in any direction. Each module
        takes the shorter way (a half-turn is the same lock), time-optimally within the steer
        rate and acceleration limits. Returns what :meth:`calculate` returns (speeds 0 once
        at rest); call it every period while the lock is wanted, :meth:`calculate` to drive."""
        now = self._clock()
        inp = self._inputs(ChassisSpeeds(), measured, now)
        fs = self._frc_state()
        if not (fs.at_rest and now - self._get_last_call() <= self.params.command_timeout):
            return self.calculate(ChassisSpeeds(), inp.states)  # re-sync / brake first
        self._set_last_call(now)
        model, dt = self.model, self.params.dt
        s = fs.core
        rates = []
        for (hx, hy), b, r in zip(model.hip_positions, s.steer_angles, s.steer_rates):
            delta = reduce_mod_pi(math.atan2(hy, hx) - b)  # to the X angle, mod pi
            lo, hi = eq12_rate_interval(r, model.steer_rate_max, model.steer_accel_max, dt)
            rates.append(approach_rate(delta, r, lo, hi, model.steer_accel_max, math.inf, dt))
        inv_dt, n = 1.0 / dt, model.num_wheels
        core = dataclasses.replace(
            s, steer_angles=tuple([b + dt * r for b, r in zip(s.steer_angles, rates)]), steer_rates=tuple(rates),
            steer_accels=tuple([(r - p) * inv_dt for r, p in zip(rates, s.steer_rates)]), twist=_ZERO,
            drive_rates=(0.0,) * n, last_command=_ZERO, command_age=0.0,
        )
        _, turns = unwrap(inp.angles, s.steer_angles, fs.turns)
        self._state = FrcState(core=core, turns=turns, at_rest=True)
        self._push()
        if self._core is not None:
            self._core.steps += 1
        else:
            self._python_steps += 1
        self._output, self._output_step = _held_output(core, Status.UNCONSTRAINED), self._steps()
        return [SwerveModuleState(0.0, Rotation2d(wrap_to_pi(b))) for b in core.steer_angles], rates
