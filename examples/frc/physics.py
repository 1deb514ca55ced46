"""pyfrc physics for the simulated swerve modules (loaded by ``robotpy sim`` / ``robotpy test``).

Each module: a steer position loop with the controller's feed-forward (rate = ff + k_p
error, the motor's rate and acceleration limits), a first-order drive velocity loop; the
chassis heading integrates the twist the module states imply. While the robot is disabled
the motors are off (brake mode): the steer and drive rates decay to zero within the limits.
"""

from __future__ import annotations

import math

import wpilib
from pyfrc.physics.core import PhysicsInterface

import drivetrain

STEER_KP = 10.0  # [1/s] steer position loop gain
DRIVE_TAU = 0.05  # [s] drive velocity loop time constant


class PhysicsEngine:
    def __init__(self, physics_controller: PhysicsInterface, robot) -> None:
        self.physics_controller = physics_controller
        self.robot = robot
        self.steer_rates = [0.0] * 4

    def update_sim(self, now: float, tm_diff: float) -> None:
        drive = self.robot.drive
        enabled = wpilib.DriverStation.isEnabled()  # disabled: motor outputs off, brake mode
        for i, m in enumerate(drive.modules):
            error = math.remainder(m.target.angle.radians() - m.angle, 2.0 * math.pi)
            want = m.steer_rate_ff + STEER_KP * error if enabled else 0.0
            prev = self.steer_rates[i]
            step = drivetrain.STEER_ACCEL_MAX * tm_diff
            rate = max(-drivetrain.STEER_RATE_MAX, min(drivetrain.STEER_RATE_MAX, max(prev - step, min(prev + step, want))))
            self.steer_rates[i] = rate
            m.angle += rate * tm_diff
            target_speed = m.target.speed if enabled else 0.0
            m.speed += (target_speed - m.speed) * (1.0 - math.exp(-tm_diff / DRIVE_TAU))
            m.distance += m.speed * tm_diff
        speeds = drive.kinematics.toChassisSpeeds(tuple(m.get_state() for m in drive.modules))
        drive.heading += speeds.omega * tm_diff
