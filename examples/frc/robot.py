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

    def disabledInit(self) -> None:
        # The motors are off while disabled: no calculate() then. The first calculate() after
        # the robot is enabled again starts from the measured modules by itself (the gap is
        # longer than the command timeout); drive.resync() would do it explicitly.
        self.drive.stop()
