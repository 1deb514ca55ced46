"""swmr for FRC swerve drives, in wpimath's types (``pip install "swmr[frc]"``).

:class:`SwerveController` is what a RobotPy drivetrain calls each loop instead of
``SwerveDrive4Kinematics.toSwerveModuleStates`` + ``desaturateWheelSpeeds`` + ``optimize``:
it takes the desired ``ChassisSpeeds`` (robot-relative) and the measured
``SwerveModuleState`` of each module, and returns the module states for the next period and
the steer-rate feed-forward of each module. Underneath is :class:`swmr.Controller` (the ICR
controller of Sorour et al., RA-L 2017, with ``ControllerParams.robust()`` by default), so
the module states always form one rigid twist (no wheel scrubs against the others, eqs. 2
and 16) and every steer rate and acceleration limit holds (eq. 12), whatever the driver does
with the sticks.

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
============================================  ==============================================

FRC swerve modules are coaxial (steer offset d = 0). The commanded twist derivative fed to
the controller is zero: joystick commands are steps, and the robust preset's twist loop and
drive limits shape them.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

from .controller import Controller
from .params import ControllerParams
from .types import JointState
from .errors import ConfigError, require
from .geometry import wrap_to_pi
from .kinematics import f_row
from .model import RobotModel

_geometry = require("wpimath.geometry", "frc", "swmr.frc")
_kinematics = require("wpimath.kinematics", "frc", "swmr.frc")
Rotation2d = _geometry.Rotation2d
Translation2d = _geometry.Translation2d
ChassisSpeeds = _kinematics.ChassisSpeeds
SwerveModuleState = _kinematics.SwerveModuleState

__all__ = ["SwerveController", "default_params"]


def default_params(dt: float = 0.02) -> ControllerParams:
    """``ControllerParams.robust()`` at period ``dt`` [s], with these changes for a module whose
    steer motor runs a position loop on the returned angle:

    * ``reference_sync_time=inf``: the reference angles move exactly by dt x the returned
      steer rate (eq. 12's limits hold on the angle sequence itself; the robust default
      pulls the reference toward the encoders, which a position loop makes unnecessary);
    * ``project_without_dropped=False``, ``steer_resync=False``, ``translation_handover=False``:
      eq. (16) always projects on every wheel's no-skid constraint at the returned angles, so
      the module states form one rigid twist (those robust options project on the lines the
      wheels are converging to, which keeps the base moving at the price of a brief slip).
    """
    return ControllerParams.robust(dt=dt, project_without_dropped=False, reference_sync_time=math.inf,
                                   steer_resync=False, translation_handover=False)


class SwerveController:
    """Module states from ChassisSpeeds that respect the steer limits and never scrub.

    ``module_locations``: the modules' positions relative to the robot centre [m] (the
    list given to ``SwerveDrive4Kinematics``), N >= 3; ``steer_rate_max`` [rad/s] and
    ``steer_accel_max`` [rad/s^2]: what each steer motor can do; ``wheel_radius`` [m];
    ``dt``: the loop period [s] (TimedRobot: 0.02); ``params``: a
    :class:`swmr.ControllerParams` (default :func:`default_params`; its ``dt`` is replaced
    by ``dt``). ``drive_speed_max`` [m/s] and ``drive_accel_max`` [m/s^2] bound each
    module's wheel speed and its change (robust preset: the twist is scaled, ICR kept).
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
        for name, value in (("drive_speed_max", drive_speed_max), ("drive_accel_max", drive_accel_max)):
            if not (isinstance(value, (int, float)) and value > 0):
                raise ConfigError(f"SwerveController.{name} = {value!r}: must be > 0 (inf for no limit)")
        model = RobotModel(
            name="frc_swerve",
            hip_positions=tuple(hips),
            steer_offset=0.0,
            wheel_radius=wheel_radius,
            steer_rate_max=steer_rate_max,
            steer_accel_max=steer_accel_max,
        )
        # Module speed limits [m/s, m/s^2] as the model's drive limits [rad/s, rad/s^2].
        self.model = dataclasses.replace(
            model,
            drive_rate_max=drive_speed_max / model.wheel_radius,
            drive_accel_max=drive_accel_max / model.wheel_radius,
        )
        self.params = dataclasses.replace(params, dt=dt) if params is not None else default_params(dt)
        self.controller = Controller(self.model, self.params)
        self.last_output = None  # the swmr.StepOutput of the last calculate(), for telemetry
        self.reset([Rotation2d()] * self.model.num_wheels)

    @property
    def num_modules(self) -> int:
        return self.model.num_wheels

    def reset(self, angles: Sequence[object]) -> None:
        """Start from the modules' current angles (``Rotation2d``, one per module), at rest."""
        n = self.model.num_wheels
        if len(angles) != n or not all(isinstance(a, Rotation2d) for a in angles):
            raise ConfigError(f"SwerveController.reset(angles = {angles!r}): expected {n} Rotation2d")
        self.controller.reset(steer_angles=[a.radians() for a in angles])
        self.last_output = None

    def calculate(
        self, speeds: object, measured: Sequence[object]
    ) -> tuple[list[object], list[float]]:
        """The module states for the next period and the steer-rate feed-forward [rad/s].

        ``speeds``: the desired robot-relative ``ChassisSpeeds``; ``measured``: each module's
        ``SwerveModuleState`` (speed [m/s], angle from the steer encoder, any 2 pi wrap).
        Returns ``(states, steer_rates)``: ``states[i].angle`` is where module i points at
        the end of the period (wrapped to (-pi, pi]), ``states[i].speed`` its wheel speed
        [m/s] for the period (eq. 16's twist at those angles: one rigid twist for all
        modules), and ``steer_rates[i]`` the rate that gets it there, within the steer
        limits (feed it forward to the steer motor's controller).
        A malformed command or measurement does not raise: the controller brakes through
        the same limits and reports it in ``last_output.status``.
        """
        n = self.model.num_wheels
        if isinstance(speeds, ChassisSpeeds):
            twist = (speeds.vx, speeds.vy, speeds.omega)
        else:
            twist = (math.nan, math.nan, math.nan)  # rejected by the step (COMMAND_REJECTED): brake
        try:
            rw = self.model.wheel_radius
            if len(measured) != n:
                raise TypeError
            js = JointState(
                steer_angles=[m.angle.radians() for m in measured],
                drive_rates=[m.speed / rw for m in measured],
            )
        except (TypeError, AttributeError, ConfigError):
            js = JointState([math.nan] * n)  # MEASUREMENT_FAULT: the reference angles stand in
        out = self.controller.step(twist, (0.0, 0.0, 0.0), js)
        self.last_output = out
        states = []
        for h, beta in zip(self.model.hip_positions, out.steer_angles):
            f = f_row(h, 0.0, beta)
            speed = f[0] * out.twist[0] + f[1] * out.twist[1] + f[2] * out.twist[2]
            states.append(SwerveModuleState(speed, Rotation2d(wrap_to_pi(beta))))
        return states, list(out.steer_rates)
