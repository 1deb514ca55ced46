"""swmr.frc: the FRC front (wpimath types) and the RobotPy example robot."""

import math
import pathlib
import random
import subprocess
import sys

import pytest

import swmr

pytest.importorskip("wpimath")

from wpimath.geometry import Rotation2d, Translation2d  # noqa: E402
from wpimath.kinematics import ChassisSpeeds, SwerveDrive4Kinematics, SwerveModuleState  # noqa: E402

LOCATIONS = [Translation2d(0.29, 0.29), Translation2d(0.29, -0.29), Translation2d(-0.29, 0.29), Translation2d(-0.29, -0.29)]
RATE, ACCEL, DT = 12.0, 150.0, 0.02
EXAMPLE = pathlib.Path(__file__).parent.parent / "examples" / "frc"


def _controller(**kw):
    return swmr.frc.SwerveController(LOCATIONS, steer_rate_max=RATE, steer_accel_max=ACCEL, wheel_radius=0.0508,
                                     drive_speed_max=3.0, drive_accel_max=8.0, **kw)


def _rigid_residual(states):
    """Largest distance [m/s] between the module velocities and those of the best-fitting
    rigid twist (wpimath's toChassisSpeeds, then the hip velocities of that twist)."""
    c = SwerveDrive4Kinematics(*LOCATIONS).toChassisSpeeds(tuple(states))
    return max(
        math.hypot(c.vx - c.omega * h.y - s.speed * s.angle.cos(), c.vy + c.omega * h.x - s.speed * s.angle.sin())
        for s, h in zip(states, LOCATIONS)
    )


def _discontinuous_commands(seed, steps):
    rng = random.Random(seed)
    cmd = (0.0, 0.0, 0.0)
    for k in range(steps):
        if k % rng.choice([1, 3, 10, 25]) == 0:
            kind = rng.random()
            if kind < 0.15:
                cmd = (0.0, 0.0, 0.0)
            elif kind < 0.3:
                cmd = (-cmd[0], -cmd[1], -cmd[2])  # full reversal
            else:
                cmd = (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-2 * math.pi, 2 * math.pi))
        yield ChassisSpeeds(*cmd)


def test_module_states_are_one_rigid_twist_and_steer_limits_hold():
    """4,000 periods of step commands (reversals, zero, random jumps every 1-25 periods),
    modules following their targets with a lag and reporting wrapped angles."""
    ctrl = _controller()
    measured = [SwerveModuleState(0.0, Rotation2d(0.0))] * 4
    actual = [0.0] * 4
    prev_angles, prev_rates = [0.0] * 4, [0.0] * 4
    residuals = []
    for speeds in _discontinuous_commands(3, 4000):
        states, rates = ctrl.calculate(speeds, measured)
        assert len(states) == 4 and len(rates) == 4
        residuals.append(_rigid_residual(states))
        for i, (s, r) in enumerate(zip(states, rates)):
            assert abs(r) <= RATE + 1e-9 and abs(r - prev_rates[i]) <= ACCEL * DT + 1e-9
            step = math.remainder(s.angle.radians() - prev_angles[i], 2 * math.pi)
            assert step == pytest.approx(DT * r, abs=1e-9)  # the angle moves by the rate, no more
            assert -math.pi < s.angle.radians() <= math.pi
            actual[i] += 0.7 * math.remainder(s.angle.radians() - actual[i], 2 * math.pi)  # a lagging module
        prev_angles, prev_rates = [s.angle.radians() for s in states], rates
        measured = [SwerveModuleState(s.speed, Rotation2d(a)) for s, a in zip(states, actual)]
    # One rigid twist, to the controller's no-skid residual: ~1e-7 m/s on most periods; on the
    # few where the steer limits leave no exactly concurrent angles (measured here: 1 % above
    # 6e-5 m/s, the worst 1.4e-3 m/s at 3 m/s commands).
    residuals.sort()
    assert residuals[len(residuals) // 2] < 1e-6
    assert residuals[int(0.99 * len(residuals))] < 1e-4
    assert residuals[-1] < 5e-3


def test_reset_wrapped_measurements_and_bad_input():
    ctrl = _controller()
    # Encoders reporting (-pi, pi] or multi-turn angles: the same module states.
    a, b = _controller(), _controller()
    for k, speeds in enumerate(_discontinuous_commands(5, 200)):
        sa, ra = a.calculate(speeds, measured_a if k else [SwerveModuleState()] * 4)
        sb, rb = b.calculate(speeds, measured_b if k else [SwerveModuleState()] * 4)
        assert ra == pytest.approx(rb, abs=1e-12) and [s.speed for s in sa] == pytest.approx([s.speed for s in sb], abs=1e-12)
        measured_a = sa  # wrapped to (-pi, pi]
        measured_b = [SwerveModuleState(s.speed, Rotation2d(s.angle.radians() + 2 * math.pi * (i + 1))) for i, s in enumerate(sb)]
    ctrl.reset([Rotation2d(0.0)] * 4)
    states, rates = ctrl.calculate(ChassisSpeeds(0.0, 0.0, 0.0), [SwerveModuleState()] * 4)
    assert all(s.speed == 0.0 for s in states)  # no command: the modules do not drive
    assert all(abs(r) <= RATE for r in rates)
    # Malformed input never raises: brake through the limits, report it.
    ctrl.calculate(None, None)
    st = ctrl.last_output.status
    assert st & swmr.Status.COMMAND_REJECTED and st & swmr.Status.MEASUREMENT_FAULT
    with pytest.raises(swmr.ConfigError, match="module_locations"):
        swmr.frc.SwerveController([(0.3, 0.3)] * 4, steer_rate_max=1, steer_accel_max=1, wheel_radius=0.05)
    with pytest.raises(swmr.ConfigError, match="steer_rate_max"):
        swmr.frc.SwerveController(LOCATIONS, steer_rate_max=-1, steer_accel_max=1, wheel_radius=0.05)
    with pytest.raises(swmr.ConfigError, match="Rotation2d"):
        ctrl.reset([0.0] * 4)


def test_frc_is_lazy_and_says_what_to_install():
    code = "import sys, swmr; assert not [m for m in sys.modules if m.startswith('wpimath')]; swmr.frc; print('ok')"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr
    code = "import sys; sys.modules['wpimath'] = None\nimport swmr\ntry:\n    swmr.frc\nexcept swmr.MissingDependencyError as e:\n    print(e)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert 'pip install "swmr[frc]"' in out.stdout, out.stderr


def test_example_robot_runs_headless_in_robotpy_simulation():
    """``python -m robotpy test`` (pyfrc) runs examples/frc/tests on the simulated HAL."""
    pytest.importorskip("pyfrc")
    out = subprocess.run([sys.executable, "-m", "robotpy", "test"], cwd=EXAMPLE, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert "1 passed" in out.stdout


def test_frc_comparison_script_measures_what_the_readme_says():
    """examples/frc/compare_frc.py on the ideal plant: on driver-like full-stick steps the
    modules driven by swmr.frc do not slip; WPILib's per-wheel kinematics does."""
    pytest.importorskip("pathplannerlib")
    out = subprocess.run([sys.executable, str(EXAMPLE / "compare_frc.py"), "--plants", "ideal", "--stress-steps", "200"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    rows = {tuple(line.split()[:3]): line.split() for line in out.stdout.splitlines()[1:]}
    assert len(rows) == 4 * 3  # 4 controllers x (benchmark, stress, sticks)
    assert float(rows[("swmr.frc", "sticks", "ideal")][3]) < 1e-3
    assert float(rows[("wpilib", "sticks", "ideal")][3]) > 0.05
    assert "robotpy-pathplannerlib" in " ".join(rows[("pathplanner", "sticks", "ideal")])
