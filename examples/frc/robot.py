"""A RobotPy robot driving a swerve drivetrain with swmr (``python -m robotpy sim``, or
``python -m robotpy test`` for the headless tests in tests/)."""

from __future__ import annotations

import wpilib
from wpimath import applyDeadband

import drivetrain


class MyRobot(wpilib.TimedRobot):
    def robotInit(self) -> None:
        self.controller = wpilib.XboxController(0)
        self.drive = drivetrain.Drivetrain()

    def robotPeriodic(self) -> None:
        self.drive.periodic()

    def teleopPeriodic(self) -> None:
        if self.controller.getXButton():  # hold X: defensive X-lock
            self.drive.x_lock()
            return
        # Raw stick values, no slew-rate limiter: swmr takes the steps.
        vx = -applyDeadband(self.controller.getLeftY(), 0.05) * drivetrain.MAX_SPEED
        vy = -applyDeadband(self.controller.getLeftX(), 0.05) * drivetrain.MAX_SPEED
        omega = -applyDeadband(self.controller.getRightX(), 0.05) * drivetrain.MAX_ANGULAR_SPEED
        self.drive.drive(vx, vy, omega)

    def teleopInit(self) -> None:
        # Enabled: start from the measured modules (a module turned by hand since the last
        # disabled period is not steered back; cheap, and calculate() would re-sync by itself
        # after a gap).
        self.drive.resync()

    def autonomousInit(self) -> None:
        self.drive.resync()

    def disabledInit(self) -> None:
        # The motors are off while disabled (brake mode).
        self.drive.stop()

    def disabledPeriodic(self) -> None:
        # Either pattern is safe: calling drive(0, 0, 0) while disabled (as here: the
        # controller brakes its own twist within the drive deceleration limit and, once the
        # modules are at rest, holds them where they are, even if turned by hand), or not
        # calling it at all (the first calculate() after the gap starts from the measured
        # modules by itself; drive.resync() would do it explicitly).
        self.drive.drive(0.0, 0.0, 0.0)
