"""Headless RobotPy simulation of the swmr swerve robot: ``python -m robotpy test``.

pyfrc starts the robot (robot.py + physics.py) in-process on the simulated HAL; the test
moves simulated time in 20 ms steps, throws discontinuous stick commands at it (steps from
full forward to full reverse, to spins, to zero) and reads the module states back from
NetworkTables, where AdvantageScope's swerve view would read them.
"""

import math
import random

import ntcore
from wpilib.simulation import DriverStationSim, XboxControllerSim, stepTiming
from wpimath.kinematics import SwerveDrive4Kinematics, SwerveModuleState

import drivetrain

PERIOD = 0.02  # [s]
STICKS = [(1.0, 0.0, 0.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (0.0, 0.0, -1.0),
          (0.7, -0.7, 0.5), (0.0, 0.0, 0.0), (-0.5, 1.0, -1.0)]


def _twist_residual(states):
    """Largest distance [m/s] between the module velocities and those of the one rigid twist
    fitting them best (least squares, wpimath's toChassisSpeeds)."""
    kin = SwerveDrive4Kinematics(*drivetrain.LOCATIONS)
    c = kin.toChassisSpeeds(tuple(states))
    worst = 0.0
    for s, h in zip(states, drivetrain.LOCATIONS):
        ux, uy = c.vx - c.omega * h.y, c.vy + c.omega * h.x
        vx, vy = s.speed * s.angle.cos(), s.speed * s.angle.sin()
        worst = max(worst, math.hypot(ux - vx, uy - vy))
    return worst


def test_discontinuous_sticks_give_rigid_limited_module_states(control, robot):
    rng = random.Random(2026)
    nt = ntcore.NetworkTableInstance.getDefault()
    setpoints = nt.getStructArrayTopic("/swerve/setpoints", SwerveModuleState).subscribe([])
    measured = nt.getStructArrayTopic("/swerve/measured", SwerveModuleState).subscribe([])
    stick = XboxControllerSim(0)
    with control.run_robot():
        DriverStationSim.setDsAttached(True)
        DriverStationSim.setAutonomous(False)
        DriverStationSim.setEnabled(True)
        DriverStationSim.notifyNewData()
        stepTiming(0.2)
        previous, worst_rigid, worst_step, n = None, 0.0, 0.0, 0
        for k in range(400):  # 8 s
            if k % 10 == 0:  # a new stick position every 0.2 s, a step each time
                forward, left, ccw = rng.choice(STICKS)
                stick.setLeftY(-forward)  # stick up is negative Y
                stick.setLeftX(-left)
                stick.setRightX(-ccw)
                DriverStationSim.notifyNewData()
            stepTiming(PERIOD)
            states = setpoints.get()
            assert len(states) == 4
            worst_rigid = max(worst_rigid, _twist_residual(states))
            if previous is not None:
                for a, b in zip(states, previous):
                    worst_step = max(worst_step, abs(math.remainder(a.angle.radians() - b.angle.radians(), 2 * math.pi)))
            previous, n = states, n + 1
        pose = robot.drive.odometry.getPose()
        assert nt.getTopic("/swerve/setpoints").getTypeString() == "struct:SwerveModuleState[]"
        assert len(measured.get()) == 4
    assert n == 400
    # One rigid twist on every period, to within the controller's no-skid residual (steps
    # where the steer limits leave no exactly concurrent angles: < 1 mm/s at 3 m/s).
    assert worst_rigid < 1e-3
    assert worst_step <= drivetrain.STEER_RATE_MAX * PERIOD + 1e-9  # the steer-rate limit
    assert math.hypot(pose.x, pose.y) > 0.3  # it drove (0.46 m: stick steps every second, re-steering braked)
