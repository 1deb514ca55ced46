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
        previous, worst_rigid, worst_step, worst_accel, n = None, 0.0, 0.0, 0.0, 0
        status = nt.getStringTopic("/swerve/status").subscribe("")
        path, last = 0.0, robot.drive.odometry.getPose()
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
            if "DRIVE_CLAMPED" not in status.get():  # no twist fits the drive limits: speeds within them
                worst_rigid = max(worst_rigid, _twist_residual(states))
            if previous is not None:
                for a, b in zip(states, previous):
                    worst_step = max(worst_step, abs(math.remainder(a.angle.radians() - b.angle.radians(), 2 * math.pi)))
                    worst_accel = max(worst_accel, abs(a.speed - b.speed) / PERIOD)
            previous, n = states, n + 1
            pose = robot.drive.odometry.getPose()
            path, last = path + math.hypot(pose.x - last.x, pose.y - last.y), pose
        print(f"path {path:.3f} m")
        assert nt.getTopic("/swerve/setpoints").getTypeString() == "struct:SwerveModuleState[]"
        assert len(measured.get()) == 4
    assert n == 400
    # One rigid twist on every period where a twist fits the drive limits, to within the
    # controller's no-skid residual (steps where the steer limits leave no exactly concurrent
    # angles: < 1 mm/s at 3 m/s).
    assert worst_rigid < 1e-3
    assert worst_step <= drivetrain.STEER_RATE_MAX * PERIOD + 1e-9  # the steer-rate limit
    assert worst_accel <= drivetrain.DRIVE_ACCEL_MAX * (1 + 1e-9)  # the drive-acceleration limit
    assert path > 3.0  # it drove: path length (stick steps every 0.2 s, re-steering braked)


def _enable(enabled: bool) -> None:
    DriverStationSim.setDsAttached(True)
    DriverStationSim.setAutonomous(False)
    DriverStationSim.setEnabled(enabled)
    DriverStationSim.notifyNewData()


def test_enable_disable_reenable_starts_from_the_modules(control, robot):
    """Drive, disable (the modules stop; someone turns them by hand), enable again: the first
    setpoints start from where the modules are — no snap back to the old targets, no X — and
    the robot drives on, rigid and within the steer limits; the X button locks."""
    nt = ntcore.NetworkTableInstance.getDefault()
    setpoints = nt.getStructArrayTopic("/swerve/setpoints", SwerveModuleState).subscribe([])
    stick = XboxControllerSim(0)
    with control.run_robot():
        _enable(True)
        stick.setLeftY(-1.0)  # full forward with a turn
        stick.setRightX(-0.5)
        DriverStationSim.notifyNewData()
        stepTiming(2.0)
        _enable(False)
        stepTiming(1.5)  # disabled: the drive coasts to rest, no calculate() is called
        modules = robot.drive.modules
        assert max(abs(m.speed) for m in modules) < 0.01
        for k, m in enumerate(modules):  # turned by hand while disabled
            m.angle += 0.8 + 0.3 * k
        by_hand = [m.angle for m in modules]
        stick.setLeftY(0.0)
        stick.setRightX(0.0)
        stick.setLeftX(-1.0)  # full sideways on re-enable
        _enable(True)
        stepTiming(PERIOD)
        first = setpoints.get()
        for s, a in zip(first, by_hand):
            assert abs(math.remainder(s.angle.radians() - a, 2 * math.pi)) <= drivetrain.STEER_RATE_MAX * PERIOD + 1e-9
        assert "MEASUREMENT" not in str(robot.drive.controller.status)  # no fault, no wrap
        previous, worst_rigid, worst_step = first, 0.0, 0.0
        for _ in range(100):
            stepTiming(PERIOD)
            states = setpoints.get()
            worst_rigid = max(worst_rigid, _twist_residual(states))
            for a, b in zip(states, previous):
                worst_step = max(worst_step, abs(math.remainder(a.angle.radians() - b.angle.radians(), 2 * math.pi)))
            previous = states
        assert worst_rigid < 1e-3
        assert worst_step <= drivetrain.STEER_RATE_MAX * PERIOD + 1e-9
        assert min(abs(s.speed) for s in states) > 2.0  # driving sideways at speed
        # Sticks released, X held: the robot brakes, then the modules form an X.
        stick.setLeftX(0.0)
        stick.setXButton(True)
        DriverStationSim.notifyNewData()
        stepTiming(3.0)
        for s, h in zip(setpoints.get(), drivetrain.LOCATIONS):
            assert s.speed == 0.0
            assert abs(math.remainder(s.angle.radians() - math.atan2(h.y, h.x), math.pi)) < 1e-3


def test_stop_enable_and_spin_to_forward_are_safe(control, robot):
    """The harness's safety properties on the simulated HAL: releasing the sticks at full speed
    brakes within the drive deceleration limit with the modules held; after 2 s disabled
    (drive(0, 0, 0) every disabledPeriodic, the wheels braked) the first enabled period with the
    sticks centred commands 0; a full spin followed by full forward never drives backward."""
    nt = ntcore.NetworkTableInstance.getDefault()
    setpoints = nt.getStructArrayTopic("/swerve/setpoints", SwerveModuleState).subscribe([])
    stick = XboxControllerSim(0)
    kin = SwerveDrive4Kinematics(*drivetrain.LOCATIONS)
    with control.run_robot():
        _enable(True)
        stick.setLeftY(-1.0)  # full forward
        DriverStationSim.notifyNewData()
        stepTiming(2.0)
        held = [s.angle.radians() for s in setpoints.get()]
        assert min(s.speed for s in setpoints.get()) > 2.9
        stick.setLeftY(0.0)  # released
        DriverStationSim.notifyNewData()
        previous = max(abs(s.speed) for s in setpoints.get())
        for _ in range(50):
            stepTiming(PERIOD)
            states = setpoints.get()
            top = max(abs(s.speed) for s in states)
            assert top <= previous + 1e-9 and previous - top <= drivetrain.DRIVE_ACCEL_MAX * PERIOD * (1 + 1e-6) + 1e-9
            assert all(abs(math.remainder(s.angle.radians() - a, 2 * math.pi)) < 1e-6 for s, a in zip(states, held))
            previous = top
        assert previous == 0.0
        # Drive, disable for 2 s (disabledPeriodic calls drive(0, 0, 0)), enable, sticks centred.
        stick.setLeftY(-1.0)
        DriverStationSim.notifyNewData()
        stepTiming(1.0)
        _enable(False)
        stick.setLeftY(0.0)
        DriverStationSim.notifyNewData()
        stepTiming(2.0)
        assert max(abs(m.speed) for m in robot.drive.modules) < 1e-3  # braked
        _enable(True)
        stepTiming(PERIOD)
        assert all(s.speed == 0.0 for s in setpoints.get())  # no lurch at enable
        # Full spin, then full forward: the base never moves backward (robot frame).
        stick.setRightX(-1.0)
        DriverStationSim.notifyNewData()
        stepTiming(2.0)
        stick.setRightX(0.0)
        stick.setLeftY(-1.0)
        DriverStationSim.notifyNewData()
        travel = backward = 0.0
        for _ in range(100):
            stepTiming(PERIOD)
            c = kin.toChassisSpeeds(tuple(m.get_state() for m in robot.drive.modules))
            travel += c.vx * PERIOD
            backward = min(backward, travel)
        print(f"spin -> forward: backward {-backward:.4f} m, forward {travel:.3f} m")
        assert backward > -1e-3 and travel > 2.0
