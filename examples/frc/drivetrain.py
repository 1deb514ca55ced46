"""A swerve drivetrain whose kinematics is swmr's SwerveController (``swmr.frc``).

Compared with the WPILib swerve example, the lines that change are marked ``# swmr``: one
controller built from the module locations and the steer motors' limits, and in ``drive()``
one call, ``calculate(speeds, measured states)``, in place of ``toSwerveModuleStates`` +
``desaturateWheelSpeeds`` + ``optimize``. Each module then gets its target angle and wheel
speed (the steer-rate feed-forward it also returns is left out: see ``_apply``). ``x_lock()`` is the defensive X; a disabled robot
simply stops calling the controller (``robot.py``).

The module "hardware" here is the simulated module of ``physics.py`` (a steer position loop
with the feed-forward, a drive velocity loop with a time constant); on a real robot
``SwerveModule.set`` would command the motor controllers the same way.
"""

from __future__ import annotations

import math

import ntcore
from wpimath.geometry import Pose2d, Rotation2d, Translation2d
from wpimath.kinematics import (
    ChassisSpeeds,
    SwerveDrive4Kinematics,
    SwerveDrive4Odometry,
    SwerveModulePosition,
    SwerveModuleState,
)

from swmr.frc import SwerveController  # swmr

MAX_SPEED = 3.0  # [m/s] at the wheel
MAX_ANGULAR_SPEED = 2.0 * math.pi  # [rad/s]
WHEEL_RADIUS = 0.0508  # [m] (4 in wheels)
STEER_RATE_MAX = 12.0  # [rad/s] what the steer motor can do
STEER_ACCEL_MAX = 150.0  # [rad/s^2]
DRIVE_ACCEL_MAX = 8.0  # [m/s^2] at the wheel
LOCATIONS = [  # FL, FR, BL, BR [m]
    Translation2d(0.29, 0.29),
    Translation2d(0.29, -0.29),
    Translation2d(-0.29, 0.29),
    Translation2d(-0.29, -0.29),
]


class SwerveModule:
    """One module's interface: its measured state and position, and the command it gets."""

    def __init__(self) -> None:
        self.angle = 0.0  # [rad] steer encoder, continuous (the simulation integrates it)
        self.speed = 0.0  # [m/s] wheel speed
        self.distance = 0.0  # [m] wheel travel
        self.target = SwerveModuleState()
        self.steer_rate_ff = 0.0  # [rad/s]

    def get_state(self) -> SwerveModuleState:
        return SwerveModuleState(self.speed, Rotation2d(self.angle))

    def get_position(self) -> SwerveModulePosition:
        return SwerveModulePosition(self.distance, Rotation2d(self.angle))

    def set(self, state: SwerveModuleState, steer_rate_ff: float) -> None:
        """Target angle and speed for the next period, steer-rate feed-forward [rad/s]."""
        self.target = state
        self.steer_rate_ff = steer_rate_ff


class Drivetrain:
    def __init__(self) -> None:
        self.modules = [SwerveModule() for _ in LOCATIONS]
        self.kinematics = SwerveDrive4Kinematics(*LOCATIONS)  # odometry only
        self.controller = SwerveController(  # swmr
            LOCATIONS,  # swmr
            steer_rate_max=STEER_RATE_MAX,  # swmr
            steer_accel_max=STEER_ACCEL_MAX,  # swmr
            wheel_radius=WHEEL_RADIUS,  # swmr
            dt=0.02,  # swmr
            drive_speed_max=MAX_SPEED,  # swmr
            drive_accel_max=DRIVE_ACCEL_MAX,  # swmr
        )  # swmr
        self.heading = 0.0  # [rad] the gyro (simulated)
        self.odometry = SwerveDrive4Odometry(
            self.kinematics, Rotation2d(), tuple(m.get_position() for m in self.modules)
        )
        nt = ntcore.NetworkTableInstance.getDefault()
        # AdvantageScope's swerve view reads struct arrays of SwerveModuleState (FL, FR, BL, BR).
        self.pub_measured = nt.getStructArrayTopic("/swerve/measured", SwerveModuleState).publish()
        self.pub_setpoints = nt.getStructArrayTopic("/swerve/setpoints", SwerveModuleState).publish()
        self.pub_pose = nt.getStructTopic("/swerve/pose", Pose2d).publish()
        self.pub_status = nt.getStringTopic("/swerve/status").publish()

    def drive(self, vx: float, vy: float, omega: float) -> None:
        """Robot-relative speeds [m/s, m/s, rad/s], however discontinuous."""
        measured = [m.get_state() for m in self.modules]
        states, steer_rates = self.controller.calculate(ChassisSpeeds(vx, vy, omega), measured)  # swmr
        self._apply(states, steer_rates)

    def x_lock(self) -> None:
        """Brake, then turn the modules into an X (defense)."""
        states, steer_rates = self.controller.x_lock([m.get_state() for m in self.modules])  # swmr
        self._apply(states, steer_rates)

    def stop(self) -> None:
        """Disabled: hold each module where it is, no feed-forward."""
        for m in self.modules:
            m.set(SwerveModuleState(0.0, Rotation2d(m.angle)), 0.0)

    def resync(self) -> None:
        """Re-synchronise the controller on the measured modules (calculate does it by itself
        on its first call and after a pause longer than the command timeout)."""
        self.controller.reset([m.get_state() for m in self.modules])  # swmr

    def _apply(self, states: list[SwerveModuleState], steer_rates: list[float]) -> None:
        # The steer-rate feed-forward is not given to the steer loops: with a drive loop that is
        # not fed forward it makes the steer lead the wheel speed, and the wheels scrub
        # (measured by compare_frc.py: 2-10 x the side slip on the noisy stick).
        for module, state in zip(self.modules, states):
            module.set(state, 0.0)
        self.pub_setpoints.set(states)
        self.pub_status.set(str(self.controller.status))

    def periodic(self) -> None:
        """Odometry and telemetry (robotPeriodic)."""
        self.odometry.update(Rotation2d(self.heading), tuple(m.get_position() for m in self.modules))
        self.pub_measured.set([m.get_state() for m in self.modules])
        self.pub_pose.set(self.odometry.getPose())
