"""Baseline controllers: what steerable robots run today, behind the controller interface.

Each baseline has ``params`` (a :class:`~swmr.ControllerParams`, of which it uses ``dt``),
``reset(steer_angles)`` and ``step(twist_des, twist_acc_des, measured) -> StepOutput``, like
:class:`swmr.Controller`, so :func:`swmr.simulate` and ``swmr compare`` run them unchanged,
and ``backend``: the library that computed its module states (``"robotpy-wpimath 2026.2.2"``,
``"robotpy-pathplannerlib 2026.1.2"`` or ``"swmr (hand-written)"``), recorded by
``swmr compare``.

* :class:`PerWheelIK` (``wpilib``) — WPILib's ``SwerveDriveKinematics.toSwerveModuleStates``
  (module velocity v + omega x h_i at each hip; the previous heading kept at zero speed), the
  ratio-preserving ``desaturateWheelSpeeds``, ``SwerveModuleState.optimize`` (turn at most
  90 deg, reversing the drive); :class:`CosineScaled` (``cosine``) adds ``cosineScale``.
  With ``swmr[frc]`` installed and N in {2, 3, 4, 6} (the sizes wpimath ships), the real
  wpimath classes compute the module states (``backend="auto"`` or ``"wpimath"``); otherwise
  the hand-written functions below, which agree with them to round-off (tested).
* :class:`PathPlannerSetpoint` (``pathplanner``, N = 4, needs ``swmr[frc]``) — the real
  ``pathplannerlib.util.swerve.SwerveSetpointGenerator``, its ``RobotConfig`` built from the
  model by :func:`pathplanner_config`.
* :class:`SetpointGenerator` (``setpoint``) — the kinematic part of that generator written
  here (no extra needed): the setpoint twist moves from the previous one toward the desired
  one by the largest fraction s in [0, 1] that keeps every moving module's heading change
  within ``steer_rate_max * dt`` and its speed change within ``drive_accel_max * r_w * dt``;
  a stopped module that has to steer holds s = 0 while it turns; the robot stops to re-steer
  only when *all* modules would have to turn by more than 90 deg (PathPlannerLib's rule).

Every baseline's steer joints follow their target angles through :func:`servo_rate`, limited
to the joint's rate and acceleration (what a real robot's steer controller does when the
kinematics ignore the limits), and its drive rates are eq. (5) for the module's speed with
the steer offset d compensated as in our controller: r_w phi_dot = v_i + k_i d omega + d
beta_dot, with v_i the module speed [m/s] and k_i the speed scale the module's speed got.
The ``twist`` they report is the base twist their joint commands imply
(:func:`swmr.core.kinematics.contact_twist`: least squares over the rolling and no-skid
equations), i.e. what the rigid base does when the wheels disagree.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from ..core.errors import ConfigError, require
from ..core.guards import as_floats, as_vec3
from ..core.params import ControllerParams
from ..core.types import JointState, Status, StepOutput
from ..core.geometry import reduce_mod_pi, wrap_to_pi
from ..core.icr import current_icr, icr_of_twist
from ..core.kinematics import contact_twist
from ..core.limits import eq12_rate_interval
from ..core.model import RobotModel

__all__ = [
    "BACKENDS", "BASELINES", "CosineScaled", "desaturate", "drive_max_s", "HANDWRITTEN", "module_states",
    "optimize", "pathplanner_config", "PathPlannerSetpoint", "PerWheelIK", "servo_rate", "SetpointGenerator",
    "steer_max_s", "Vec3", "wpimath_available", "WPIMATH_WHEEL_COUNTS",
]

Vec3 = tuple[float, float, float]
_SPEED_EPS = 1e-6  # [m/s] below: a module is "not moving" (WPILib keeps its heading)
HANDWRITTEN = "swmr (hand-written)"
WPIMATH_WHEEL_COUNTS = (2, 3, 4, 6)  # SwerveDrive{N}Kinematics in wpimath
BACKENDS = ("auto", "wpimath", "swmr")


def module_states(
    model: RobotModel, twist: Sequence[float], previous_angles: Sequence[float]
) -> list[tuple[float, float]]:
    """(speed [m/s], angle [rad]) of each module, as WPILib's ``toSwerveModuleStates``:
    v_i = (v_x - omega h_yi, v_y + omega h_xi); a module at rest keeps its previous angle."""
    vx, vy, w = twist
    out = []
    for (hx, hy), prev in zip(model.hip_positions, previous_angles):
        mx, my = vx - w * hy, vy + w * hx
        speed = math.hypot(mx, my)
        out.append((speed, math.atan2(my, mx) if speed > _SPEED_EPS else prev))
    return out


def optimize(speed: float, angle: float, current_angle: float) -> tuple[float, float]:
    """WPILib's ``SwerveModuleState.optimize``: if the target is more than 90 deg from the
    current angle, turn to the opposite angle and reverse the speed. Returns (speed, angle),
    the angle continuous with ``current_angle`` (within +-pi/2 of it)."""
    delta = wrap_to_pi(angle - current_angle)
    if abs(delta) > 0.5 * math.pi:
        return -speed, current_angle + reduce_mod_pi(delta)
    return speed, current_angle + delta


def desaturate(speeds: Sequence[float], max_speed: float) -> list[float]:
    """WPILib's ``desaturateWheelSpeeds``: scale all speeds by the same factor so the
    largest magnitude is at most ``max_speed`` (ratios kept)."""
    top = max((abs(s) for s in speeds), default=0.0)
    if top <= max_speed or top == 0.0:
        return list(speeds)
    k = max_speed / top
    return [s * k for s in speeds]


def servo_rate(
    error: float, prev_rate: float, rate_max: float, accel_max: float, dt: float
) -> float:
    """Steer-rate command of a position servo limited in rate and acceleration: the fastest
    rate that can still stop at the target, sqrt(2 a_max |e|), capped by v_max and |e|/dt,
    then limited to the reachable range of eq. (12) from the previous command."""
    want = math.copysign(min(rate_max, math.sqrt(2.0 * accel_max * abs(error)), abs(error) / dt), error)
    lo, hi = eq12_rate_interval(prev_rate, rate_max, accel_max, dt)
    return min(max(want, lo), hi)


def _version(dist: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"{dist} {version(dist)}"
    except PackageNotFoundError:  # pragma: no cover - an unpackaged build
        return dist


def wpimath_available() -> bool:
    """True if robotpy-wpimath (``pip install "swmr[frc]"``) can be imported."""
    try:
        import wpimath.kinematics  # noqa: F401
    except ImportError:
        return False
    return True


# --- Per-wheel IK: the module-state pipeline, hand-written and wpimath ---------------------


class _HandwrittenIK:
    """toSwerveModuleStates -> desaturateWheelSpeeds -> optimize (-> cosineScale), in swmr."""

    backend = HANDWRITTEN

    def __init__(self, model: RobotModel):
        self.model = model
        self._headings = [0.0] * model.num_wheels

    def reset(self, angles: Sequence[float]) -> None:
        self._headings = list(angles)

    def states(self, twist: Vec3, current: Sequence[float], max_speed: float, cosine: bool):
        raw = module_states(self.model, twist, self._headings)
        self._headings = [a for _, a in raw]
        speeds = [s for s, _ in raw]
        if math.isfinite(max_speed):
            speeds = desaturate(speeds, max_speed)
        out = []
        for s, (_, a), b in zip(speeds, raw, current):
            s, a = optimize(s, a, b)
            if cosine:
                s *= math.cos(a - b)
            out.append((s, a))
        return out


class _WpimathIK:
    """The same pipeline with wpimath's SwerveDrive{N}Kinematics and SwerveModuleState."""

    def __init__(self, model: RobotModel):
        kin = require("wpimath.kinematics", "frc", "the wpimath backend of the wpilib/cosine baselines")
        geo = require("wpimath.geometry", "frc", "the wpimath backend of the wpilib/cosine baselines")
        n = model.num_wheels
        if n not in WPIMATH_WHEEL_COUNTS:
            raise ConfigError(
                f"backend='wpimath' with {n} wheels: wpimath has SwerveDrive{{N}}Kinematics only for "
                f"N in {WPIMATH_WHEEL_COUNTS}; use backend='swmr' or 'auto'"
            )
        self._cls = getattr(kin, f"SwerveDrive{n}Kinematics")
        self._kin = self._cls(*[geo.Translation2d(x, y) for x, y in model.hip_positions])
        self._speeds, self._rot = kin.ChassisSpeeds, geo.Rotation2d
        self.backend = _version("robotpy-wpimath")

    def reset(self, angles: Sequence[float]) -> None:
        self._kin.resetHeadings(tuple(self._rot(a) for a in angles))

    def states(self, twist: Vec3, current: Sequence[float], max_speed: float, cosine: bool):
        states = self._kin.toSwerveModuleStates(self._speeds(*twist))
        if math.isfinite(max_speed):
            states = self._cls.desaturateWheelSpeeds(states, max_speed)
        out = []
        for st, b in zip(states, current):
            rb = self._rot(b)
            st.optimize(rb)
            if cosine:
                st.cosineScale(rb)
            # WPILib wraps to (-pi, pi]; swmr's angles are multi-turn: the same direction near b.
            out.append((st.speed, b + wrap_to_pi(st.angle.radians() - b)))
        return out


@dataclass
class _Baseline:
    """Shared plumbing: state, measurement handling, outputs."""

    model: RobotModel
    params: ControllerParams = field(default_factory=ControllerParams)
    name = "baseline"
    backend = HANDWRITTEN

    def __post_init__(self) -> None:
        if not isinstance(self.model, RobotModel):
            raise ConfigError(f"{type(self).__name__}.model = {self.model!r}: expected a swmr.RobotModel")
        self.reset()

    def reset(self, steer_angles: Sequence[float] | None = None) -> None:
        n = self.model.num_wheels
        self._angles = [float(b) for b in steer_angles] if steer_angles is not None else [0.0] * n
        self._rates = [0.0] * n
        self._targets = list(self._angles)

    @property
    def _max_speed(self) -> float:
        """The modules' attainable speed [m/s]: the drive-rate limit at the rim (inf if none)."""
        return self.model.drive_rate_max * self.model.wheel_radius

    def _measure(self, measured: object) -> tuple[list[float], int]:
        n = self.model.num_wheels
        b = as_floats(getattr(measured, "steer_angles", None), n)
        if b is None:
            return [a + self.params.dt * r for a, r in zip(self._angles, self._rates)], Status.MEASUREMENT_FAULT.value
        return list(b), 0

    def _command(self, twist_des) -> tuple[Vec3, int]:
        cmd = as_vec3(twist_des)
        if cmd is None:
            return (0.0, 0.0, 0.0), Status.COMMAND_REJECTED.value
        return cmd, 0

    def _servo(self, targets, betas_hat) -> list[float]:
        model, dt = self.model, self.params.dt
        return [
            servo_rate(t - b, p, model.steer_rate_max, model.steer_accel_max, dt)
            for t, b, p in zip(targets, betas_hat, self._rates)
        ]

    def _drives(self, speeds, rates, omega, offset_scale) -> list[float]:
        """Eq. (5) for module speeds v_i [m/s] along the target angles: r_w phi_dot =
        v_i + k_i d omega + d beta_dot (the steer offset d compensated, k_i the module's
        speed scale)."""
        d, rw = self.model.steer_offset, self.model.wheel_radius
        return [(v + k * d * omega + d * r) / rw for v, r, k in zip(speeds, rates, offset_scale)]

    def _finish(self, betas_hat, rates, drives, cmd, status) -> StepOutput:
        model, dt = self.model, self.params.dt
        betas = tuple(b + dt * r for b, r in zip(betas_hat, rates))
        implied = contact_twist(model, betas, rates, drives)
        if not all(math.isfinite(x) for x in drives + [*implied]):
            drives = [0.0] * model.num_wheels
            implied = (0.0, 0.0, 0.0)
            status |= Status.NUMERIC_OVERFLOW.value
        self._angles, self._rates = list(betas), list(rates)
        r_inf = self.params.icr_radius_max
        icr_cmd = icr_of_twist(cmd) or (0.0, r_inf)
        icr_cmd = (min(max(icr_cmd[0], -r_inf), r_inf), min(max(icr_cmd[1], -r_inf), r_inf))
        icr_now = current_icr(model.hip_positions, betas_hat, self.params.parallel_threshold, r_inf)
        return StepOutput(
            steer_rates=tuple(rates),
            drive_rates=tuple(drives),
            steer_angles=betas,
            twist=implied,
            icr_ref=icr_cmd,
            icr_next=icr_cmd,
            status=Status(status),
            icr_desired=icr_cmd,
            icr_current=icr_now,
            twist_measured=implied,
        )


@dataclass
class PerWheelIK(_Baseline):
    """WPILib per-wheel inverse kinematics + desaturate + optimize, servo-limited steer.

    ``cosine_scale=True`` multiplies each module's speed by cos(target - measured angle)
    (WPILib's ``SwerveModuleState.cosineScale``). ``backend``: ``"wpimath"`` (the real
    library; needs ``swmr[frc]`` and N in {2, 3, 4, 6}), ``"swmr"`` (hand-written) or
    ``"auto"`` (wpimath where it can run, else hand-written; ``self.backend`` says which ran).
    """

    cosine_scale: bool = False
    backend: str = "auto"
    name = "wpilib"

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise ConfigError(f"{type(self).__name__}.backend = {self.backend!r}: expected one of {BACKENDS}")
        if not isinstance(self.model, RobotModel):
            raise ConfigError(f"{type(self).__name__}.model = {self.model!r}: expected a swmr.RobotModel")
        use_wpimath = self.backend == "wpimath" or (
            self.backend == "auto"
            and self.model.num_wheels in WPIMATH_WHEEL_COUNTS
            and wpimath_available()
        )
        self._ik = _WpimathIK(self.model) if use_wpimath else _HandwrittenIK(self.model)
        self.backend = self._ik.backend
        super().__post_init__()

    def reset(self, steer_angles: Sequence[float] | None = None) -> None:
        super().reset(steer_angles)
        self._ik.reset(self._angles)

    def step(self, twist_des, twist_acc_des=None, measured: JointState | None = None) -> StepOutput:
        model = self.model
        cmd, status = self._command(twist_des)
        betas_hat, bits = self._measure(measured)
        status |= bits
        states = self._ik.states(cmd, betas_hat, self._max_speed, self.cosine_scale)
        speeds = [s for s, _ in states]
        targets = [a for _, a in states]
        self._targets = targets
        # k_i of the offset term: the uniform desaturation factor (times the cosine factor).
        top = max(math.hypot(vx, vy) for vx, vy in _hip_velocities(model, cmd))
        k = self._max_speed / top if top > self._max_speed else 1.0
        scale = [k * (math.cos(t - b) if self.cosine_scale else 1.0) for t, b in zip(targets, betas_hat)]
        rates = self._servo(targets, betas_hat)
        drives = self._drives(speeds, rates, cmd[2], scale)
        return self._finish(betas_hat, rates, drives, cmd, status | Status.UNCONSTRAINED.value)


@dataclass
class CosineScaled(PerWheelIK):
    """:class:`PerWheelIK` with WPILib's cosine scaling of each module's speed."""

    cosine_scale: bool = True
    name = "cosine"


def _hip_velocities(model: RobotModel, twist: Sequence[float]) -> list[tuple[float, float]]:
    vx, vy, w = twist
    return [(vx - w * hy, vy + w * hx) for hx, hy in model.hip_positions]


# --- Setpoint generators --------------------------------------------------------------------


def _is_zero(twist: Sequence[float], eps: float = 1e-6) -> bool:
    return all(abs(x) <= eps for x in twist)


def steer_max_s(v0, v1, max_step: float) -> float:
    """Largest s in [0, 1] for which the direction of v0 + s (v1 - v0) [m/s, module velocity
    vectors] stays within ``max_step`` [rad] of the direction of v0: the heading of v(s) is
    monotonic in s, so s solves n . v(s) = 0 for the normal n of the limit direction."""
    h0, h1 = math.atan2(v0[1], v0[0]), math.atan2(v1[1], v1[0])
    diff = wrap_to_pi(h1 - h0)
    if abs(diff) <= max_step:
        return 1.0
    limit = h0 + math.copysign(max_step, diff)
    n = (-math.sin(limit), math.cos(limit))
    a0 = n[0] * v0[0] + n[1] * v0[1]
    a1 = n[0] * v1[0] + n[1] * v1[1]
    return min(max(a0 / (a0 - a1), 0.0), 1.0) if a0 != a1 else 0.0


def drive_max_s(v0, v1, max_step: float) -> float:
    """Largest s in [0, 1] for which the speed |v0 + s (v1 - v0)| [m/s] differs from |v0| by
    at most ``max_step``: the root in [0, 1] of |v(s)|^2 = (|v0| +- max_step)^2."""
    l0, l1 = math.hypot(*v0), math.hypot(*v1)
    if abs(l1 - l0) <= max_step:
        return 1.0
    target = l0 + math.copysign(max_step, l1 - l0)
    dx, dy = v1[0] - v0[0], v1[1] - v0[1]
    a = dx * dx + dy * dy
    b = 2.0 * (v0[0] * dx + v0[1] * dy)
    c = l0 * l0 - target * target
    disc = b * b - 4.0 * a * c
    if a == 0.0 or disc < 0.0:
        return 1.0
    root = math.sqrt(disc)
    for s in ((-b + root) / (2.0 * a), (-b - root) / (2.0 * a)):
        if 0.0 <= s <= 1.0:
            return s
    return 1.0


def _flips(rotation: float) -> bool:
    """PathPlannerLib's flipHeading: reaching the goal is shorter with the drive reversed."""
    return abs(wrap_to_pi(rotation)) > 0.5 * math.pi


@dataclass
class _SetpointBaseline(_Baseline):
    """A setpoint (twist + module states) carried from step to step; the steer targets are
    the setpoint's module angles (made continuous with the previous targets)."""

    def reset(self, steer_angles: Sequence[float] | None = None) -> None:
        super().reset(steer_angles)
        self._sp_twist: Vec3 = (0.0, 0.0, 0.0)
        self._sp_states = [(0.0, a) for a in self._angles]  # (speed [m/s], angle [rad])

    def _apply(self, cmd, betas_hat, status, twist, states) -> StepOutput:
        self._sp_twist = twist
        targets = [t + wrap_to_pi(a - t) for (_, a), t in zip(states, self._targets)]
        self._targets = targets
        self._sp_states = [(s, a) for (s, _), a in zip(states, targets)]
        if _is_zero(twist) and not _is_zero(cmd):
            status |= Status.COMMAND_SATURATED.value  # stopped (to re-steer)
        level = Status.UNCONSTRAINED if all(abs(a - b) <= 1e-9 for a, b in zip(twist, cmd)) else Status.PROJECTED
        rates = self._servo(targets, betas_hat)
        drives = self._drives([s for s, _ in states], rates, twist[2], [1.0] * self.model.num_wheels)
        return self._finish(betas_hat, rates, drives, twist, status | level.value)


@dataclass
class SetpointGenerator(_SetpointBaseline):
    """A steer-velocity-limited setpoint generator: the kinematic rule of PathPlannerLib's
    (and FRC 254's) ``SwerveSetpointGenerator``, written here.

    From the previous setpoint toward the desired twist (desaturated to the drive-rate
    limit), the largest fraction s such that every moving module's heading turns by at most
    ``steer_rate_max * dt`` (:func:`steer_max_s`) and its speed changes by at most
    ``drive_accel_max * r_w * dt`` (:func:`drive_max_s`, on [0, s]); a stopped module that
    must turn by more than one step's worth holds s = 0 while it steers at the rate limit; if
    all modules would have to turn by 90 deg or more while the robot moves, the setpoint goes
    to zero first (stop, re-steer, go). Unlike PathPlannerLib it has no mass, motor or
    friction model (its drive limit is the model's drive acceleration limit).
    """

    name = "setpoint"

    def step(self, twist_des, twist_acc_des=None, measured: JointState | None = None) -> StepOutput:
        cmd, status = self._command(twist_des)
        betas_hat, bits = self._measure(measured)
        twist, states = self._generate(cmd)
        return self._apply(cmd, betas_hat, status | bits, twist, states)

    def _generate(self, cmd: Vec3):
        model, dt = self.model, self.params.dt
        prev_twist, prev = self._sp_twist, self._sp_states
        prev_angles = [a for _, a in prev]
        top = max(math.hypot(*u) for u in _hip_velocities(model, cmd))
        k = self._max_speed / top if top > self._max_speed else 1.0
        goal = (k * cmd[0], k * cmd[1], k * cmd[2])
        need_to_steer = not _is_zero(goal)
        want = module_states(model, goal, prev_angles) if need_to_steer else [(0.0, a) for a in prev_angles]
        v_prev = [(s * math.cos(a), s * math.sin(a)) for s, a in prev]
        v_want = [(s * math.cos(a), s * math.sin(a)) for s, a in want]
        # Headings of motion (a module driving backwards moves along angle + pi).
        h_prev = [a + (math.pi if s < 0.0 else 0.0) for s, a in prev]
        all_flip = all(abs(wrap_to_pi(hw - hp)) >= 0.5 * math.pi for (_, hw), hp in zip(want, h_prev))
        if all_flip and not _is_zero(prev_twist) and need_to_steer:
            return self._generate((0.0, 0.0, 0.0))  # stop, re-steer at rest, then go
        step_max = model.steer_rate_max * dt
        s_max = 1.0
        override: list[float | None] = [None] * model.num_wheels
        for i, ((sp, ap), (sw, aw)) in enumerate(zip(prev, want)):
            if not need_to_steer:
                override[i] = ap
                continue
            if abs(sp) <= _SPEED_EPS:
                if abs(sw) <= _SPEED_EPS:
                    override[i] = ap
                    continue
                turn = wrap_to_pi(aw - ap)
                if _flips(turn):
                    turn = wrap_to_pi(turn + math.pi)
                if abs(turn) <= step_max:
                    override[i] = aw
                else:
                    override[i] = ap + math.copysign(step_max, turn)
                    s_max = 0.0  # hold the base while this module steers
                continue
            if s_max > 0.0:
                s_max = min(s_max, steer_max_s(v_prev[i], v_want[i], step_max))
        vel_step = model.drive_accel_max * model.wheel_radius * dt
        for vp, vw in zip(v_prev, v_want):
            if s_max == 0.0 or not math.isfinite(vel_step):
                break
            v_s = (vp[0] + s_max * (vw[0] - vp[0]), vp[1] + s_max * (vw[1] - vp[1]))
            s_max *= drive_max_s(vp, v_s, vel_step)
        twist = tuple(p + s_max * (g - p) for p, g in zip(prev_twist, goal))
        states = []
        for (s, a), ap, o in zip(module_states(model, twist, prev_angles), prev_angles, override):
            if o is not None:
                if _flips(o - a):
                    s = -s
                a = o
            states.append(optimize(s, a, ap))
        return twist, states


def pathplanner_config(
    model: RobotModel,
    *,
    chassis_mass: float = 60.0,
    module_mass: float = 3.0,
    chassis_half_size: tuple[float, float] = (0.24, 0.19),
    wheel_cof: float = 1.0,
    drive_current_limit: float = 40.0,
):
    """PathPlannerLib's ``RobotConfig`` for ``model`` (N = 4; needs ``swmr[frc]``).

    The defaults are the MuJoCo plant's body (:class:`swmr.simulation.mjsim.MujocoOptions`: a 60 kg
    chassis box of half-extents 0.24 x 0.19 m, 2 kg wheel + 1 kg steer housing per module,
    friction 1.0; a test checks they agree). The mapping:

    * massKG = chassis_mass + N module_mass [kg];
    * MOI = chassis_mass (a^2 + b^2) / 3 + sum_i module_mass |h_i|^2 [kg m^2] (a, b the
      chassis half-extents, the modules as point masses at the hips);
    * wheelCOF = wheel_cof; wheelRadiusMeters = r_w;
    * maxDriveVelocityMPS = drive_rate_max r_w (the motor's free speed at the wheel is
      drive_rate_max);
    * the drive motor (one per module) is a DCMotor whose torque at the wheel at
      ``drive_current_limit`` [A] is (massKG / N) drive_accel_max r_w^2, so that at the
      current limit the modules together accelerate the robot at drive_accel_max r_w
      [m/s^2]; its stall current is 10 x the limit (the current limit binds up to 90 % of
      free speed) and its free current negligible (PathPlannerLib's torque loss ~ 0).
    """
    require("pathplannerlib", "frc", "the pathplanner baseline")
    from pathplannerlib.config import ModuleConfig, RobotConfig
    from wpimath.geometry import Translation2d
    from wpimath.system.plant import DCMotor

    if model.num_wheels != 4:
        raise ConfigError(
            f"pathplanner baseline on {model.num_wheels} wheels: PathPlannerLib's RobotConfig "
            "supports exactly 4 swerve modules"
        )
    for name in ("drive_rate_max", "drive_accel_max"):
        if not math.isfinite(getattr(model, name)):
            raise ConfigError(
                f"pathplanner baseline: RobotModel.{name} = inf; PathPlannerLib's motor model "
                "needs finite drive limits (set drive_rate_max and drive_accel_max)"
            )
    n, rw = model.num_wheels, model.wheel_radius
    mass = chassis_mass + n * module_mass
    a, b = chassis_half_size
    moi = chassis_mass * (a * a + b * b) / 3.0 + sum(module_mass * (x * x + y * y) for x, y in model.hip_positions)
    torque = (mass / n) * model.drive_accel_max * rw * rw  # [N m] at the wheel
    kt = torque / drive_current_limit  # [N m / A]
    stall_current = 10.0 * drive_current_limit
    motor = DCMotor(12.0, kt * stall_current, stall_current, 1e-6 * drive_current_limit, model.drive_rate_max, 1)
    module = ModuleConfig(rw, model.drive_rate_max * rw, wheel_cof, motor, drive_current_limit, 1)
    return RobotConfig(mass, moi, module, [Translation2d(x, y) for x, y in model.hip_positions])


@dataclass
class PathPlannerSetpoint(_SetpointBaseline):
    """PathPlannerLib's ``SwerveSetpointGenerator`` (robotpy-pathplannerlib), N = 4.

    Each step calls ``generateSetpoint(previous setpoint, desired speeds, dt, 12 V)`` on a
    generator built from :func:`pathplanner_config` and ``steer_rate_max``; the returned
    module states are the steer targets (through the limited servo) and module speeds. The
    numbers describe the Python port as shipped: it calls ``ChassisSpeeds.discretize`` as a
    static method and drops the result, so unlike the Java version no discretization is
    applied to the setpoint.
    """

    name = "pathplanner"

    def __post_init__(self) -> None:
        if not isinstance(self.model, RobotModel):
            raise ConfigError(f"{type(self).__name__}.model = {self.model!r}: expected a swmr.RobotModel")
        config = pathplanner_config(self.model)
        from pathplannerlib.util.swerve import SwerveSetpointGenerator

        self._generator = SwerveSetpointGenerator(config, self.model.steer_rate_max)
        self.backend = _version("robotpy-pathplannerlib")
        super().__post_init__()

    def reset(self, steer_angles: Sequence[float] | None = None) -> None:
        super().reset(steer_angles)
        from pathplannerlib.util import DriveFeedforwards
        from pathplannerlib.util.swerve import SwerveSetpoint
        from wpimath.geometry import Rotation2d
        from wpimath.kinematics import ChassisSpeeds, SwerveModuleState

        self._speeds_cls = ChassisSpeeds
        zeros = [0.0] * 4
        self._setpoint = SwerveSetpoint(
            ChassisSpeeds(),
            [SwerveModuleState(0.0, Rotation2d(a)) for a in self._angles],
            DriveFeedforwards(zeros, zeros, zeros, zeros, zeros),
        )

    def step(self, twist_des, twist_acc_des=None, measured: JointState | None = None) -> StepOutput:
        cmd, status = self._command(twist_des)
        betas_hat, bits = self._measure(measured)
        sp = self._generator.generateSetpoint(self._setpoint, self._speeds_cls(*cmd), self.params.dt, 12.0)
        self._setpoint = sp
        c = sp.robot_relative_speeds
        twist = (c.vx, c.vy, c.omega)
        states = [(m.speed, m.angle.radians()) for m in sp.module_states]
        return self._apply(cmd, betas_hat, status | bits, twist, states)


BASELINES = {
    "wpilib": PerWheelIK,
    "cosine": CosineScaled,
    "setpoint": SetpointGenerator,
    "pathplanner": PathPlannerSetpoint,
}
