"""Baseline controllers: what steerable robots run today, behind the controller interface.

Each baseline has ``params`` (a :class:`~swmr.ControllerParams`, of which it uses ``dt``),
``reset(steer_angles)`` and ``step(twist_des, twist_acc_des, measured) -> StepOutput``, like
:class:`swmr.Controller`, so :func:`swmr.simulate` and ``swmr compare`` run them unchanged.

* :class:`PerWheelIK` — WPILib's ``SwerveDriveKinematics.toSwerveModuleStates`` (module
  velocity v + omega x h_i at each hip; the previous angle kept at zero speed),
  ``SwerveModuleState.optimize`` (turn at most 90 deg, reversing the drive) and the
  ratio-preserving ``desaturateWheelSpeeds``; optionally WPILib's ``cosineScale``
  (:class:`CosineScaled`). Each steer joint follows its target through a servo limited to the
  joint's rate and acceleration: what a real robot does when the kinematics ignore the limits.
* :class:`SetpointGenerator` — in the spirit of FRC 254 / PathPlanner's
  ``SwerveSetpointGenerator``: a line search in twist space from the previous setpoint toward
  the desired twist so that no module must steer faster than its rate limit, and a stop to
  re-steer when the modules would have to turn by more than ``flip_threshold``.

All three compute drive rates from eq. (5) at the commanded steer angle (so the steer offset d
is compensated as in our controller). The ``twist`` they report is the base twist their joint
commands imply (:func:`swmr.kinematics.contact_twist`: least squares over the rolling and
no-skid equations), i.e. what the rigid base does when the wheels disagree.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from .guards import as_floats, as_vec3
from .params import ControllerParams
from .types import JointState, Status, StepOutput
from .errors import ConfigError
from .geometry import reduce_mod_pi, wrap_to_pi
from .icr import current_icr, icr_of_twist
from .kinematics import contact_twist, f_row
from .model import RobotModel

Vec3 = tuple[float, float, float]
_SPEED_EPS = 1e-6  # [m/s] below: a module is "not moving" (WPILib keeps its angle)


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
    lo = max(prev_rate - accel_max * dt, -rate_max)
    hi = min(prev_rate + accel_max * dt, rate_max)
    return min(max(want, lo), hi)


@dataclass
class _Baseline:
    """Shared plumbing: state, measurement handling, outputs."""

    model: RobotModel
    params: ControllerParams = field(default_factory=ControllerParams)
    name = "baseline"

    def __post_init__(self) -> None:
        if not isinstance(self.model, RobotModel):
            raise ConfigError(f"{type(self).__name__}.model = {self.model!r}: expected a swmr.RobotModel")
        self.reset()

    def reset(self, steer_angles: Sequence[float] | None = None) -> None:
        n = self.model.num_wheels
        self._angles = [float(b) for b in steer_angles] if steer_angles is not None else [0.0] * n
        self._rates = [0.0] * n
        self._twist: Vec3 = (0.0, 0.0, 0.0)
        self._targets = list(self._angles)

    def _measure(self, measured: object) -> tuple[list[float], int]:
        n = self.model.num_wheels
        b = as_floats(getattr(measured, "steer_angles", None), n)
        if b is None:
            return [a + self.params.dt * r for a, r in zip(self._angles, self._rates)], Status.MEASUREMENT_FAULT.value
        return list(b), 0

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

    def _drives(self, targets, rates, twist, scale=None) -> list[float]:
        """Eq. (5) at each target angle (the flip reverses the drive by itself), times the
        per-module scale (cosine scaling / desaturation)."""
        model = self.model
        d, rw = model.steer_offset, model.wheel_radius
        out = []
        for i, (h, b, r) in enumerate(zip(model.hip_positions, targets, rates)):
            f = f_row(h, d, b)
            v = f[0] * twist[0] + f[1] * twist[1] + f[2] * twist[2]
            k = 1.0 if scale is None else scale[i]
            out.append((k * v + d * r) / rw)
        return out

    def _command(self, twist_des) -> tuple[Vec3, int]:
        cmd = as_vec3(twist_des)
        if cmd is None:
            return (0.0, 0.0, 0.0), Status.COMMAND_REJECTED.value
        return cmd, 0


@dataclass
class PerWheelIK(_Baseline):
    """WPILib-style per-wheel inverse kinematics + optimize + desaturate, servo-limited steer.

    ``cosine_scale=True`` multiplies each module's speed by cos(target - measured angle)
    (WPILib's ``SwerveModuleState.cosineScale``).
    """

    cosine_scale: bool = False
    name = "wpilib"

    def step(self, twist_des, twist_acc_des=None, measured: JointState | None = None) -> StepOutput:
        model, dt = self.model, self.params.dt
        cmd, status = self._command(twist_des)
        betas_hat, bits = self._measure(measured)
        status |= bits
        states = module_states(model, cmd, self._targets)
        targets, signs = [], []
        for (speed, angle), b in zip(states, betas_hat):
            s, a = optimize(speed, angle, b)
            targets.append(a)
            signs.append(s)
        self._targets = targets
        # Desaturate on the drive-rate limit (ratio-preserving, as desaturateWheelSpeeds).
        scale = [1.0] * model.num_wheels
        if math.isfinite(model.drive_rate_max):
            speeds = [abs(s) for s in signs]
            scaled = desaturate(speeds, model.drive_rate_max * model.wheel_radius)
            scale = [(b / a) if a > 0 else 1.0 for a, b in zip(speeds, scaled)]
        if self.cosine_scale:
            scale = [k * math.cos(t - b) for k, t, b in zip(scale, targets, betas_hat)]
        rates = [
            servo_rate(t - b, p, model.steer_rate_max, model.steer_accel_max, dt)
            for t, b, p in zip(targets, betas_hat, self._rates)
        ]
        drives = self._drives(targets, rates, cmd, scale)
        return self._finish(betas_hat, rates, drives, cmd, status | Status.UNCONSTRAINED.value)


@dataclass
class CosineScaled(PerWheelIK):
    """:class:`PerWheelIK` with WPILib's cosine scaling of each module's speed."""

    cosine_scale: bool = True
    name = "cosine"


@dataclass
class SetpointGenerator(_Baseline):
    """A steer-velocity-limited setpoint generator (FRC 254 / PathPlanner style).

    Each step moves the setpoint twist from the previous one toward the desired one by the
    largest fraction s in [0, 1] (bisection) for which every module's optimized target angle
    is within ``steer_rate_max * dt`` of its measured angle; the drive acceleration limit, if
    the model has one, bounds s too. If a moving module would have to reverse its drive or
    turn by more than ``flip_threshold``, the setpoint first goes to zero (stop, re-steer, go).
    """

    flip_threshold: float = 0.25 * math.pi  # [rad] a moving module's turn that forces a stop
    name = "setpoint"

    def _targets_for(self, twist, betas_hat):
        states = module_states(self.model, twist, self._targets)
        return [optimize(s, a, b) for (s, a), b in zip(states, betas_hat)]

    def _feasible(self, twist, betas_hat, prev_speeds) -> bool:
        model, dt = self.model, self.params.dt
        reach = model.steer_rate_max * dt + 1e-12
        amax = model.drive_accel_max * model.wheel_radius * dt
        for (s, a), b, p in zip(self._targets_for(twist, betas_hat), betas_hat, prev_speeds):
            if abs(s) > _SPEED_EPS and abs(a - b) > reach:
                return False
            if abs(s - p) > amax:
                return False
        return True

    def step(self, twist_des, twist_acc_des=None, measured: JointState | None = None) -> StepOutput:
        model, dt = self.model, self.params.dt
        cmd, status = self._command(twist_des)
        betas_hat, bits = self._measure(measured)
        status |= bits
        prev = self._twist
        prev_speeds = [s for s, _ in self._targets_for(prev, betas_hat)]
        moving = math.hypot(prev[0], prev[1]) + abs(prev[2]) > 1e-6
        goal = cmd
        if moving:
            # A moving module whose drive would have to reverse (its optimized speed changes
            # sign), or turn by more than flip_threshold, cannot do so while the base moves.
            new = self._targets_for(cmd, betas_hat)
            must_stop = False
            for (sp, a), p, b in zip(new, prev_speeds, betas_hat):
                if abs(sp) > _SPEED_EPS and abs(p) > _SPEED_EPS:
                    if sp * p < 0.0 or abs(a - b) > self.flip_threshold:
                        must_stop = True
            if must_stop:
                goal = (0.0, 0.0, 0.0)  # stop, re-steer, then go
                status |= Status.COMMAND_SATURATED.value

        def at(s):
            return (prev[0] + s * (goal[0] - prev[0]), prev[1] + s * (goal[1] - prev[1]), prev[2] + s * (goal[2] - prev[2]))

        if self._feasible(goal, betas_hat, prev_speeds):
            s = 1.0
        else:
            lo, hi = 0.0, 1.0
            for _ in range(30):
                mid = 0.5 * (lo + hi)
                if self._feasible(at(mid), betas_hat, prev_speeds):
                    lo = mid
                else:
                    hi = mid
            s = lo
            status |= Status.PROJECTED.value
        setpoint = at(s)
        if math.hypot(setpoint[0], setpoint[1]) + abs(setpoint[2]) < 1e-6:
            setpoint = (0.0, 0.0, 0.0)  # a residue of the line search is a stop
        self._twist = setpoint
        targets_speeds = self._targets_for(setpoint, betas_hat)
        # A module the setpoint does not move yet steers toward the goal's direction (from
        # rest, or while stopped to re-steer), as the FRC generators do.
        goal_states = self._targets_for(goal if any(abs(x) > 0 for x in goal) else cmd, betas_hat)
        targets = [
            a if abs(sp) > _SPEED_EPS else ga
            for (sp, a), (_, ga) in zip(targets_speeds, goal_states)
        ]
        self._targets = targets
        scale = [1.0] * model.num_wheels
        if math.isfinite(model.drive_rate_max):
            speeds = [abs(sp) for sp, _ in targets_speeds]
            scaled = desaturate(speeds, model.drive_rate_max * model.wheel_radius)
            scale = [(b / a) if a > 0 else 1.0 for a, b in zip(speeds, scaled)]
        rates = [
            servo_rate(t - b, p, model.steer_rate_max, model.steer_accel_max, dt)
            for t, b, p in zip(targets, betas_hat, self._rates)
        ]
        drives = self._drives(targets, rates, setpoint, scale)
        return self._finish(betas_hat, rates, drives, setpoint, status | Status.UNCONSTRAINED.value)


BASELINES = {"wpilib": PerWheelIK, "cosine": CosineScaled, "setpoint": SetpointGenerator}
