"""swmr.frc: the FRC front (wpimath types) and the RobotPy example robot."""

import collections
import math
import pathlib
import random
import shutil
import subprocess
import sys

import pytest

import swmr

pytest.importorskip("wpimath")

from wpimath.geometry import Rotation2d, Translation2d  # noqa: E402
from wpimath.kinematics import (  # noqa: E402
    ChassisSpeeds,
    SwerveDrive4Kinematics,
    SwerveModulePosition,
    SwerveModuleState,
)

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


def test_module_states_are_one_rigid_twist_and_steer_and_drive_limits_hold():
    """4,000 periods of step commands (reversals, zero, random jumps every 1-25 periods),
    modules following their targets with a lag and reporting wrapped angles: every steer and
    drive limit holds on every period; the module states are one rigid twist on every period
    but those where no twist fits the drives' acceleration limits (DRIVE_CLAMPED)."""
    ctrl = _controller()
    measured = [SwerveModuleState(0.0, Rotation2d(0.0))] * 4
    actual = [0.0] * 4
    prev_angles, prev_rates, prev_speeds = [0.0] * 4, [0.0] * 4, [0.0] * 4
    residuals, clamped = [], 0
    for speeds in _discontinuous_commands(3, 4000):
        states, rates = ctrl.calculate(speeds, measured)
        assert len(states) == 4 and len(rates) == 4
        if ctrl.status & swmr.Status.DRIVE_CLAMPED:
            clamped += 1
        else:
            residuals.append(_rigid_residual(states))
        for i, (s, r) in enumerate(zip(states, rates)):
            assert abs(r) <= RATE + 1e-9 and abs(r - prev_rates[i]) <= ACCEL * DT + 1e-9
            step = math.remainder(s.angle.radians() - prev_angles[i], 2 * math.pi)
            assert step == pytest.approx(DT * r, abs=1e-9)  # the angle moves by the rate, no more
            assert -math.pi < s.angle.radians() <= math.pi
            assert abs(s.speed) <= 3.0 + 1e-9 and abs(s.speed - prev_speeds[i]) <= 8.0 * DT + 1e-9
            actual[i] += 0.7 * math.remainder(s.angle.radians() - actual[i], 2 * math.pi)  # a lagging module
        prev_angles, prev_rates = [s.angle.radians() for s in states], rates
        prev_speeds = [s.speed for s in states]
        measured = [SwerveModuleState(s.speed, Rotation2d(a)) for s, a in zip(states, actual)]
    # One rigid twist, to the controller's no-skid residual: ~1e-7 m/s on most periods; on the
    # few where the steer limits leave no exactly concurrent angles (measured here: 1 % above
    # 6e-5 m/s, the worst 1.4e-3 m/s at 3 m/s commands).
    residuals.sort()
    assert residuals[len(residuals) // 2] < 1e-6
    assert residuals[int(0.99 * len(residuals))] < 1e-4
    assert residuals[-1] < 5e-3
    # Clamped (speeds within the limits, not one rigid twist) on 354 of these 4,000 periods of
    # jumps at up to 3 m/s and 2 pi rad/s; on the FRC harness's driver scripts 4 of 1,900.
    assert 0 < clamped < 0.1 * 4000


class Clock:
    """A settable time source [s] for the re-synchronisation after a gap."""

    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t

    def tick(self, dt: float = DT) -> None:
        self.t += dt


def _run(ctrl, clock, commands, measured, follow=1.0):
    """Drive ``ctrl`` through ``commands`` (ChassisSpeeds), modules following the returned
    angles by ``follow`` of the way each period; the (states, rates, status) of every period."""
    out = []
    actual = [m.angle.radians() for m in measured]
    for speeds in commands:
        states, rates = ctrl.calculate(speeds, measured)
        out.append((states, rates, ctrl.status))
        actual = [a + follow * math.remainder(s.angle.radians() - a, 2 * math.pi) for s, a in zip(states, actual)]
        measured = [SwerveModuleState(s.speed, Rotation2d(a)) for s, a in zip(states, actual)]
        clock.tick()
    return out, measured


def test_wrapped_measurements_are_the_same_and_raise_no_flag():
    """Encoders reporting (-pi, pi] (the returned states fed back) or multi-turn angles: the
    same module states, and no MEASUREMENT_WRAPPED (angles equal mod 2 pi are no jump)."""
    ca, cb = Clock(), Clock()
    a, b = _controller(clock=ca), _controller(clock=cb)
    measured_a = measured_b = [SwerveModuleState()] * 4
    flags = swmr.Status(0)
    for speeds in _discontinuous_commands(5, 300):
        sa, ra = a.calculate(speeds, measured_a)
        flags |= a.status
        sb, rb = b.calculate(speeds, measured_b)
        flags |= b.status
        assert ra == rb and [s.speed for s in sa] == [s.speed for s in sb]
        measured_a = sa  # wrapped to (-pi, pi]
        measured_b = [SwerveModuleState(s.speed, Rotation2d(s.angle.radians() + 2 * math.pi * (i + 1))) for i, s in enumerate(sb)]
        ca.tick()
        cb.tick()
    assert not flags & swmr.Status.MEASUREMENT_WRAPPED
    assert not flags & swmr.Status.MEASUREMENT_INCONSISTENT


def test_programming_errors_raise_as_wpimath_does():
    """Wrong types raise TypeError and a wrong module count ValueError, at the call, where
    wpimath's own kinematics raises TypeError too."""
    ctrl = _controller()
    kin = SwerveDrive4Kinematics(*LOCATIONS)
    good = [SwerveModuleState()] * 4
    for bad in (None, (1.0, 0.0, 0.0), "1 0 0", 3.0, SwerveModuleState()):
        with pytest.raises(TypeError):
            kin.toSwerveModuleStates(bad)
        with pytest.raises(TypeError, match="ChassisSpeeds"):
            ctrl.calculate(bad, good)
    for bad in (None, "abcd", 4, [None] * 4, [Rotation2d()] * 4, [SwerveModuleState()] * 3 + [(0.0, 0.0)]):
        with pytest.raises(TypeError, match="SwerveModuleState"):
            ctrl.calculate(ChassisSpeeds(), bad)
    for count in (3, 5):
        with pytest.raises(ValueError, match=f"{count} entries: expected 4"):
            ctrl.calculate(ChassisSpeeds(), [SwerveModuleState()] * count)
    with pytest.raises(TypeError, match="Rotation2d"):
        ctrl.reset([0.0] * 4)
    with pytest.raises(ValueError, match="3 entries"):
        ctrl.reset([Rotation2d()] * 3)
    with pytest.raises(swmr.ConfigError, match="must be finite"):
        ctrl.reset([Rotation2d(math.nan)] * 4)
    # The type errors are swmr errors too, and type errors only (not ValueErrors).
    with pytest.raises(swmr.SwmrError) as raised:
        ctrl.calculate(None, good)
    assert type(raised.value) is swmr.frc.InputTypeError and not isinstance(raised.value, ValueError)
    with pytest.raises(swmr.ConfigError, match="module_locations"):
        swmr.frc.SwerveController([(0.3, 0.3)] * 4, steer_rate_max=1, steer_accel_max=1, wheel_radius=0.05)
    with pytest.raises(swmr.ConfigError, match="steer_rate_max"):
        swmr.frc.SwerveController(LOCATIONS, steer_rate_max=-1, steer_accel_max=1, wheel_radius=0.05)
    with pytest.raises(swmr.ConfigError, match="clock"):
        _controller(clock=0.0)
    # Other sequences of states are fine (wpimath takes them too).
    states, _ = ctrl.calculate(ChassisSpeeds(1.0, 0.0, 0.0), tuple(good))
    assert len(states) == 4


def test_non_finite_values_brake_within_the_limits_and_say_so():
    clock = Clock()
    ctrl = _controller(clock=clock)
    out, measured = _run(ctrl, clock, [ChassisSpeeds(2.0, 1.0, 1.0)] * 50, [SwerveModuleState()] * 4)
    speed_before = max(abs(s.speed) for s in out[-1][0])
    assert speed_before > 1.0
    prev = out[-1][1]
    for bad in (ChassisSpeeds(math.nan, 0.0, 0.0), ChassisSpeeds(0.0, math.inf, 0.0)):
        states, rates = ctrl.calculate(bad, measured)
        assert ctrl.status & swmr.Status.COMMAND_REJECTED
        assert all(abs(r) <= RATE and abs(r - p) <= ACCEL * DT + 1e-9 for r, p in zip(rates, prev))
        assert all(math.isfinite(s.speed) for s in states)
        assert max(abs(s.speed) for s in states) < speed_before  # braking
        prev = rates
        clock.tick()
    broken = [SwerveModuleState(math.nan, m.angle) for m in measured]
    states, rates = ctrl.calculate(ChassisSpeeds(2.0, 1.0, 1.0), broken)
    assert ctrl.status & swmr.Status.MEASUREMENT_FAULT
    assert all(math.isfinite(s.speed) for s in states) and all(math.isfinite(r) for r in rates)


def test_first_calculate_starts_from_the_measured_modules():
    """At power-on with the modules at 90 deg and no reset(): the first targets are where
    the modules are (a position loop would otherwise snap them to 0)."""
    for speeds in (ChassisSpeeds(), ChassisSpeeds(0.0, 2.0, 0.0), ChassisSpeeds(2.0, 0.0, 0.0)):
        ctrl = _controller(clock=Clock())
        measured = [SwerveModuleState(0.0, Rotation2d(math.pi / 2))] * 4
        states, rates = ctrl.calculate(speeds, measured)
        for s, r in zip(states, rates):
            assert abs(math.remainder(s.angle.radians() - math.pi / 2, 2 * math.pi)) <= RATE * DT + 1e-12
            assert abs(r) <= ACCEL * DT + 1e-12  # from rest
        if speeds.vx == 0.0:
            assert all(s.angle.radians() == pytest.approx(math.pi / 2, abs=1e-12) for s in states)


def test_a_gap_longer_than_the_command_timeout_resynchronises():
    """Driving, then disabled (no calls) while the modules are turned by hand, then enabled:
    the first period starts from the measured angles and speeds; a gap shorter than the
    timeout continues from the controller's own state."""
    for gap, resync in ((1.0, True), (0.2, False)):
        clock = Clock()
        ctrl = _controller(clock=clock)
        out, measured = _run(ctrl, clock, [ChassisSpeeds(2.0, 0.0, 0.0)] * 100, [SwerveModuleState()] * 4)
        before = [s.angle.radians() for s in out[-1][0]]
        clock.tick(gap)  # disabled
        moved = [SwerveModuleState(0.0, Rotation2d(a + 0.2)) for a in before]  # pushed, stopped
        states, rates = ctrl.calculate(ChassisSpeeds(2.0, 0.0, 0.0), moved)
        if resync:
            assert all(abs(s.angle.radians() - (a + 0.2)) <= RATE * DT + 1e-12 for s, a in zip(states, before))
            assert max(abs(s.speed) for s in states) <= 8.0 * DT + 1e-9  # from the measured rest
            assert not ctrl.status & swmr.Status.MEASUREMENT_INCONSISTENT
        else:
            assert all(abs(s.angle.radians() - a) <= RATE * DT + 1e-12 for s, a in zip(states, before))
            assert min(abs(s.speed) for s in states) > 1.5  # still driving
    # reset() with module states takes their speeds: no jump of the wheel speeds.
    clock = Clock()
    ctrl = _controller(clock=clock)
    ctrl.reset([SwerveModuleState(1.5, Rotation2d(0.3))] * 4)
    states, _ = ctrl.calculate(ChassisSpeeds(1.5 * math.cos(0.3), 1.5 * math.sin(0.3), 0.0), [SwerveModuleState(1.5, Rotation2d(0.3))] * 4)
    assert all(s.speed == pytest.approx(1.5, abs=1e-3) for s in states)
    assert all(s.angle.radians() == pytest.approx(0.3, abs=1e-9) for s in states)
    # SwerveModulePosition and Rotation2d: the angles, at rest.
    for modules in ([SwerveModulePosition(3.0, Rotation2d(-1.0))] * 4, [Rotation2d(-1.0)] * 4):
        ctrl.reset(modules)
        states, _ = ctrl.calculate(ChassisSpeeds(), [SwerveModuleState(0.0, Rotation2d(-1.0))] * 4)
        assert all(s.speed == 0.0 and s.angle.radians() == pytest.approx(-1.0, abs=1e-12) for s in states)


def test_a_zero_command_holds_the_module_angles():
    """Releasing the sticks: the robot brakes with every module where it was (no X), comes to
    an exact stop and stays; a module still turning at rest is braked within the limits."""
    for cmd in ((3.0, 0.0, 0.0), (0.0, -2.0, 0.0), (2.0, 1.0, 1.5), (0.0, 0.0, 4.0), (-1.0, 1.0, -2.0)):
        clock = Clock()
        ctrl = _controller(clock=clock)
        out, measured = _run(ctrl, clock, [ChassisSpeeds(*cmd)] * 100, [SwerveModuleState()] * 4)
        held = [s.angle.radians() for s in out[-1][0]]
        out, _ = _run(ctrl, clock, [ChassisSpeeds()] * 100, measured)
        for states, rates, _ in out:
            for s, a in zip(states, held):
                assert abs(math.remainder(s.angle.radians() - a, 2 * math.pi)) < 1e-9
        speeds = [max(abs(s.speed) for s in states) for states, _, _ in out]
        assert all(b <= a for a, b in zip(speeds, speeds[1:]))  # braking, never re-accelerating
        assert speeds[-1] == 0.0 and all(r == 0.0 for r in out[-1][1])
    # Modules turning (into an X-lock) when a zero command comes, the robot at rest.
    clock = Clock()
    ctrl = _controller(clock=clock)
    measured = [SwerveModuleState()] * 4
    for _ in range(3):
        states, prev = ctrl.x_lock(measured)
        measured = states
        clock.tick()
    assert max(abs(r) for r in prev) > 1.0
    out, _ = _run(ctrl, clock, [ChassisSpeeds()] * 20, measured)
    for states, rates, _ in out:
        assert all(abs(r) <= abs(p) and abs(r - p) <= ACCEL * DT + 1e-12 for r, p in zip(rates, prev))
        assert all(s.speed == 0.0 for s in states)
        prev = rates
    assert all(r == 0.0 for r in out[-1][1])


def test_x_lock_brakes_then_turns_the_modules_into_an_x():
    clock = Clock()
    ctrl = _controller(clock=clock)
    out, measured = _run(ctrl, clock, [ChassisSpeeds(2.5, 0.5, 0.0)] * 60, [SwerveModuleState()] * 4)
    prev_angles, prev_rates = [s.angle.radians() for s in out[-1][0]], out[-1][1]
    first_speed = None
    for k in range(150):
        states, rates = ctrl.x_lock(measured)
        if first_speed is None:
            first_speed = max(abs(s.speed) for s in states)
        for s, r, a, p in zip(states, rates, prev_angles, prev_rates):
            assert abs(r) <= RATE + 1e-9 and abs(r - p) <= ACCEL * DT + 1e-9
            assert math.remainder(s.angle.radians() - a, 2 * math.pi) == pytest.approx(DT * r, abs=1e-9)
        prev_angles, prev_rates = [s.angle.radians() for s in states], rates
        measured = states
        clock.tick()
    assert 1.0 < first_speed < 2.6  # it braked from speed first, it did not stop dead
    for s, h in zip(states, LOCATIONS):
        assert s.speed == 0.0
        assert abs(math.remainder(s.angle.radians() - math.atan2(h.y, h.x), math.pi)) < 1e-6  # rolling along the radius
    assert all(abs(r) < 1e-9 for r in rates)
    # And it drives away again.
    out, _ = _run(ctrl, clock, [ChassisSpeeds(2.0, 0.0, 0.0)] * 100, measured)
    assert min(abs(s.speed) for s in out[-1][0]) > 1.9


def _script(seed, steps):
    """Commands for the backend comparison: the discontinuous ones, with zeros held, NaNs, and
    gaps (a list of (ChassisSpeeds or 'lock', gap [s]))."""
    rng = random.Random(seed)
    out = []
    for k, speeds in enumerate(_discontinuous_commands(seed, steps)):
        r = rng.random()
        if r < 0.01:
            speeds = ChassisSpeeds(math.nan, 0.0, 0.0)
        elif r < 0.03:
            speeds = "lock"
        out.append((speeds, 1.0 if r > 0.995 else DT))
    return out


@pytest.mark.skipif(swmr.core.native.disabled_at_install(),
                    reason="swmr was installed with SWMR_NATIVE=OFF: no compiled core to compare")
def test_compiled_fast_path_is_frc_step_bit_for_bit(monkeypatch):
    """The C++ FrcController (conversions, unwrapping, hold, the step) and frc_step in Python
    give the same states, rates, status and state on a script with zero commands, NaNs,
    X-locks, gaps and lagging multi-turn encoders."""
    from swmr.core.native import unimplemented_fields

    assert unimplemented_fields(_controller().model, swmr.frc.default_params()) == []
    ca, cb = Clock(), Clock()
    native = _controller(clock=ca)
    monkeypatch.setenv("SWMR_BACKEND", "python")
    python = _controller(clock=cb)
    monkeypatch.delenv("SWMR_BACKEND")
    assert native.backend == "native" and python.backend == "python"
    actual = [0.3, 1.0, -2.0, 7.0]
    for speeds, gap in _script(11, 1500):
        measured = [SwerveModuleState(0.9 * s, Rotation2d(a)) for s, a in zip([0.1, 0.0, -0.2, 0.0], actual)]
        results = []
        for ctrl in (native, python):
            r = ctrl.x_lock(measured) if speeds == "lock" else ctrl.calculate(speeds, measured)
            results.append(([(s.speed, s.angle.radians()) for s in r[0]], r[1], ctrl.status, ctrl.state, ctrl.last_output))
        assert results[0] == results[1]
        actual = [a + 0.6 * math.remainder(b - a, 2 * math.pi) + 4 * math.pi * (k % 2)
                  for k, (a, (_, b)) in enumerate(zip(actual, results[0][0]))]
        ca.tick(gap)
        cb.tick(gap)


@pytest.mark.skipif(swmr.core.native.disabled_at_install(),
                    reason="swmr was installed with SWMR_NATIVE=OFF: no compiled core to compare")
def test_the_compiled_path_steps_every_period_after_the_first():
    """With the compiled core, calculate is the compiled method, and it steps every period
    itself: the Python path (the fallback) runs only for the first call (the re-sync), after a
    gap, and for what the compiled path does not read (here a deque of states)."""
    clock = Clock()
    ctrl = _controller(clock=clock)
    assert ctrl.backend == "native" and ctrl.calculate.__self__ is ctrl._core
    python_calls = []
    fallback = ctrl._core.fallback

    def counted(*args):
        python_calls.append(len(args))
        return fallback(*args)

    ctrl._core.fallback = counted
    measured = [SwerveModuleState(0.5, Rotation2d(a)) for a in (0.3, 1.0, -2.0, 7.0)]
    for k, speeds in enumerate(_discontinuous_commands(5, 200)):
        measured, rates = ctrl.calculate(speeds, measured, None if k % 2 else ChassisSpeeds())
        assert [type(m) for m in measured] == [SwerveModuleState] * 4 and len(rates) == 4
        clock.tick(DT)
    assert python_calls == [3]  # the first call only (with its accel)
    clock.tick(1.0)  # a gap: the next call re-synchronises in Python
    ctrl.calculate(ChassisSpeeds(1.0, 0.0, 0.0), measured)
    ctrl.calculate(ChassisSpeeds(1.0, 0.0, 0.0), collections.deque(measured))
    assert python_calls == [3, 2, 2]
    assert ctrl._core.steps == 202


def test_telemetry():
    clock = Clock()
    ctrl = _controller(clock=clock)
    assert ctrl.last_output is None and ctrl.status == swmr.Status(0)
    ctrl.calculate(ChassisSpeeds(1.0, 0.0, 0.0), [SwerveModuleState()] * 4)
    out = ctrl.last_output
    assert isinstance(out, swmr.StepOutput) and out.status == ctrl.status
    assert ctrl.state.steer_angles == out.steer_angles
    assert not hasattr(ctrl, "controller")
    wpilib = pytest.importorskip("wpilib")
    assert swmr.frc._default_clock() == wpilib.Timer.getFPGATimestamp  # simulated time under robotpy sim/test


def test_frc_is_lazy_and_says_what_to_install():
    code = "import sys, swmr; assert not [m for m in sys.modules if m.startswith('wpimath')]; swmr.frc; print('ok')"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr
    code = "import sys; sys.modules['wpimath'] = None\nimport swmr\ntry:\n    swmr.frc\nexcept swmr.MissingDependencyError as e:\n    print(e)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert 'pip install "swmr[frc]"' in out.stdout, out.stderr


def test_example_robot_runs_headless_in_robotpy_simulation():
    """``python -m robotpy test`` (pyfrc) runs examples/frc/tests on the simulated HAL: the
    discontinuous-sticks test and the enable / disable / re-enable test."""
    pytest.importorskip("pyfrc")
    out = subprocess.run([sys.executable, "-m", "robotpy", "test"], cwd=EXAMPLE, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert "3 passed" in out.stdout  # incl. the enable / disable / re-enable and the safety tests


def _harness(*args, hide_mujoco=False):
    code = ("import runpy, sys\n"
            + ("sys.modules['mujoco'] = None\n" if hide_mujoco else "")
            + f"sys.argv = ['compare_frc.py', *{list(args)!r}]\n"
            + f"runpy.run_path({str(EXAMPLE / 'compare_frc.py')!r}, run_name='__main__')\n")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)


def test_frc_comparison_harness_runs_the_driver_scripts():
    """examples/frc/compare_frc.py on the kinematic module model: every script for every
    controller, the figures, and the targets printed as met / not met. By default it runs what
    is installed and names what it skipped."""
    pytest.importorskip("pathplannerlib")
    out = _harness(hide_mujoco=True)
    assert out.returncode == 0, out.stderr
    assert 'skipped: mujoco (MuJoCo is not installed: pip install "swmr[sim]")' in out.stdout
    assert "plant: kinematic" in out.stdout and "plant: mujoco" not in out.stdout
    rows = {}
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 9 and parts[1] in ("swmr.frc", "wpilib", "pathplanner"):
            rows[(parts[0], parts[1])] = parts
    names = ["forward>sideways", "forward>backward", "spin>forward", "forward>fwd+spin", "zero>diagonal",
             "rotation-flip@3m/s", "noisy-stick", "heading-hold"]
    for name in names:
        for ctrl in ("swmr.frc", "wpilib", "pathplanner"):
            assert (name, ctrl) in rows, (name, ctrl)
    # Properties that do not depend on the tuning: WPILib's per-wheel kinematics scrubs when
    # the modules must turn differently; no controller turns a module for a pure reversal;
    # the PathPlannerLib heading hold is tight.
    assert float(rows[("spin>forward", "wpilib")][2]) > 0.01
    for ctrl in ("swmr.frc", "wpilib", "pathplanner"):
        assert rows[("forward>backward", ctrl)][6] == "0.0"  # peak steer rate
    assert float(rows[("heading-hold", "pathplanner")][9]) < 0.2  # heading RMS [deg]
    assert float(rows[("forward>sideways", "swmr.frc")][2]) < 1e-3  # rigid module states
    targets = [line for line in out.stdout.splitlines() if line.strip().startswith("target:")]
    # six targets per robot (example, mk4i) and module setting (soft, stiff)
    assert len(targets) == 6 * 4 and all(t.endswith("met") or "not met (" in t for t in targets)
    assert "plant: kinematic, robot: mk4i, modules: stiff" in out.stdout
    for name in ("full:spin>forward", "full:fwd>half+spin", "full:noisy-stick"):
        assert (name, "swmr.frc") in rows and (name, "pathplanner") in rows
    bad = _harness("--plants", "mujoco", hide_mujoco=True)
    assert bad.returncode == 2 and 'pip install "swmr[sim]"' in bad.stderr


def test_harness_writes_its_table_into_the_how_to(tmp_path):
    """``compare_frc.py --write-docs`` replaces the block between the how-to's markers with the
    measured table (the machine line, a row per script, the targets); the how-to has the block."""
    pytest.importorskip("pathplannerlib")
    import runpy

    ns = runpy.run_path(str(EXAMPLE / "compare_frc.py"), run_name="compare_frc_test")
    assert ns["DOC"].read_text().count(ns["DOC_START"]) == 1 and ns["DOC_END"] in ns["DOC"].read_text()
    script = next(s for s in ns["scripts"]() if s.name == "rotation-flip@3m/s")
    rows = [ns["run"](script, ns["CONTROLLERS"][n], "kinematic") for n in ("swmr.frc", "pathplanner")]
    page = tmp_path / "frc.md"
    page.write_text(f"intro\n{ns['DOC_START']}\nold table\n{ns['DOC_END']}\noutro\n")
    ns["write_docs"](ns["markdown"](rows, ["kinematic"], ["swmr.frc", "pathplanner"], "a test machine"), page)
    text = page.read_text()
    assert "old table" not in text and text.startswith("intro\n") and text.endswith("outro\n")
    assert "\na test machine\n" in text and "| rotation flip at 3 m/s | " in text
    line = ns["machine_line"]()
    assert line.startswith("*Measured ") and "robotpy-pathplannerlib" in line and line.endswith(".*")
    assert "kinematic, example, soft: swmr.frc side slip <= PathPlannerLib's" in text
    assert "DRIVE_CLAMPED <= 1 % of periods" in text and "no backward motion on spin -> forward" in text


def test_speed_benchmark_runs_and_prints_the_ratio(tmp_path):
    """benchmarks/frc_speed.py (figures not asserted: timing belongs to the benchmark)."""
    script = EXAMPLE.parent.parent / "benchmarks" / "frc_speed.py"
    out = subprocess.run([sys.executable, str(script), "--quick", "--json", str(tmp_path / "r.json")],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "ratio swmr / wpimath" in out.stdout and "target <= 1.00" in out.stdout
    import json

    res = json.loads((tmp_path / "r.json").read_text())
    assert res["ratio"] > 0 and res["per_call_us"]["wpimath"] > 0 and res["alone_ratio"] > 0


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")
@pytest.mark.skipif(swmr.core.native.disabled_at_install(), reason="swmr was installed with SWMR_NATIVE=OFF")
def test_speed_benchmark_counts_instructions_and_their_parts(tmp_path):
    """frc_speed.py --callgrind: instructions per call of each side, and of calculate's parts
    (each smaller than calculate; their sum with the reads and constructions is about it)."""
    script = EXAMPLE.parent.parent / "benchmarks" / "frc_speed.py"
    out = subprocess.run([sys.executable, str(script), "--callgrind", "--quick", "--json", str(tmp_path / "r.json")],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert "ratio swmr / wpimath" in out.stdout and "unpackArray" in out.stdout
    import json

    res = json.loads((tmp_path / "r.json").read_text())
    n = res["instructions_per_call"]
    assert res["backend"] == "native" and n["wpimath"] < n["wpimath_desaturate"]
    parts = n["step"] + n["clock"] + n["properties"] + n["packArray"] + n["unpackArray"]
    assert all(0 < n[k] < n["swmr"] for k in ("step", "clock", "properties", "packArray", "unpackArray"))
    assert 0.9 * n["swmr"] < parts < 1.15 * n["swmr"]  # each part alone from Python: its call's cost added


def test_the_controller_says_what_it_is():
    text = repr(_controller())
    assert text.startswith("SwerveController(4 modules, steer 12 rad/s, 150 rad/s^2, drive 3 m/s, 8 m/s^2")
    assert "dt = 0.02 s" in text and "backend" in text
