"""swmr.frc: the traps a team would fall into, each as a test, on both backends.

Disable / enable with zero commands, the default clock, drive limits given next to params,
inputs over the whole double range, a brownout, position-only hardware."""

import math
import random

import pytest

import swmr

pytest.importorskip("wpimath")

from wpimath.geometry import Rotation2d, Translation2d  # noqa: E402
from wpimath.kinematics import ChassisSpeeds, SwerveModulePosition, SwerveModuleState  # noqa: E402

LOCATIONS = [Translation2d(0.29, 0.29), Translation2d(0.29, -0.29), Translation2d(-0.29, 0.29), Translation2d(-0.29, -0.29)]
RATE, ACCEL, DT = 12.0, 150.0, 0.02
SPEED_MAX, DRIVE_ACCEL = 3.0, 8.0
BACKENDS = ["python"] if swmr.core.native.disabled_at_install() else ["native", "python"]


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture(params=BACKENDS)
def backend(request, monkeypatch):
    if request.param == "python":
        monkeypatch.setenv("SWMR_BACKEND", "python")
    else:
        monkeypatch.delenv("SWMR_BACKEND", raising=False)
    return request.param


def _controller(backend_name, **kw):
    kw.setdefault("clock", Clock())
    ctrl = swmr.frc.SwerveController(LOCATIONS, steer_rate_max=RATE, steer_accel_max=ACCEL, wheel_radius=0.0508,
                                     drive_speed_max=kw.pop("drive_speed_max", SPEED_MAX),
                                     drive_accel_max=kw.pop("drive_accel_max", DRIVE_ACCEL), **kw)
    assert ctrl.backend == backend_name
    return ctrl


class Modules:
    """Module hardware: a first-order drive velocity loop (tau 50 ms) on the returned speed, or
    its output cut (disabled in brake mode: the wheels stop with tau_brake; a brownout: the
    same); the steer follows the returned angle exactly."""

    def __init__(self) -> None:
        self.speeds = [0.0] * 4
        self.angles = [0.0] * 4
        self.distances = [0.0] * 4

    def states(self):
        return [SwerveModuleState(s, Rotation2d(a)) for s, a in zip(self.speeds, self.angles)]

    def positions(self):
        return [SwerveModulePosition(d, Rotation2d(a)) for d, a in zip(self.distances, self.angles)]

    def apply(self, states, powered=True, tau=0.05, brake_tau=0.1):
        for i, s in enumerate(states):
            goal, t = (s.speed, tau) if powered else (0.0, brake_tau)
            self.speeds[i] += (goal - self.speeds[i]) * (1.0 - math.exp(-DT / t))
            self.distances[i] += self.speeds[i] * DT
            if powered:
                self.angles[i] = s.angle.radians()


def _period(ctrl, modules, cmd, powered=True, positions=False):
    states, rates = ctrl.calculate(ChassisSpeeds(*cmd), modules.positions() if positions else modules.states())
    modules.apply(states, powered)
    ctrl.clock.t += DT
    return states, rates


def test_disabled_with_zero_commands_then_enabled_commands_zero(backend):
    """Drive at 2 m/s, disable for 2 s calling drive(0, 0, 0) every disabledPeriodic while brake
    mode stops the wheels, enable with the sticks centred: the first enabled period commands 0
    (it commanded 0.39-1.28 m/s when eq. 15 closed on the measured speeds). The internal twist
    stops within the drive deceleration limit whatever the wheels report."""
    ctrl, modules = _controller(backend), Modules()
    for _ in range(100):
        _period(ctrl, modules, (2.0, 0.0, 0.0))
    assert min(modules.speeds) > 1.99
    prev = 2.0
    for k in range(100):  # disabled: drive(0, 0, 0), outputs cut, brake mode
        states, _ = _period(ctrl, modules, (0.0, 0.0, 0.0), powered=False)
        top = max(abs(s.speed) for s in states)
        assert top <= prev + 1e-12 and prev - top <= DRIVE_ACCEL * DT + 1e-9  # braking at the limit
        prev = top
    assert max(modules.speeds) < 1e-3
    # Someone turns the modules while the robot stands disabled.
    modules.angles = [a + 0.5 for a in modules.angles]
    _period(ctrl, modules, (0.0, 0.0, 0.0), powered=False)
    states, rates = _period(ctrl, modules, (0.0, 0.0, 0.0))  # enabled, sticks centred
    assert all(s.speed == 0.0 for s in states) and all(r == 0.0 for r in rates)
    # held where they are, not steered back to where they were
    assert all(abs(math.remainder(s.angle.radians() - 0.5, 2 * math.pi)) < 1e-12 for s in states)
    assert not ctrl.status & (swmr.Status.MEASUREMENT_INCONSISTENT | swmr.Status.MEASUREMENT_FAULT)


def test_a_brownout_does_not_make_the_commanded_speed_exceed_the_command(backend):
    """Drive output 0 for 0.5 s (brownout) under a 2.0 m/s command: the commanded speed stays at
    2.0 (it wound up to 2.4, eq. 15's correction bound, when eq. 15 closed on the wheels)."""
    ctrl, modules = _controller(backend), Modules()
    top = 0.0
    for k in range(200):
        states, _ = _period(ctrl, modules, (2.0, 0.0, 0.0), powered=not 50 <= k < 75)
        top = max(top, max(abs(s.speed) for s in states))
    assert top <= 2.0 * (1 + 1e-6)  # 2.0000005 in steady state too: eq. (6)'s damping (delta = 1e-3)
    assert min(modules.speeds) > 1.99  # and it drives on


def test_drive_limits_given_to_the_controller_hold_whatever_params_says(backend):
    """params that do not enforce drive limits (the paper's, or robust with them off) with
    drive_speed_max / drive_accel_max given: the limits hold."""
    no_drive = (swmr.core.limits.SteerJerk(plan_share=0.1), swmr.core.limits.SteerRange())
    for params in (swmr.ControllerParams.robust(limits=no_drive), swmr.ControllerParams(twist_gain=50.0)):
        if backend == "native" and swmr.core.native.unimplemented_fields(
                swmr.frc.SwerveController(LOCATIONS, steer_rate_max=RATE, steer_accel_max=ACCEL, wheel_radius=0.0508,
                                          params=params, clock=Clock()).model, params):
            continue
        ctrl = swmr.frc.SwerveController(LOCATIONS, steer_rate_max=RATE, steer_accel_max=ACCEL, wheel_radius=0.0508,
                                         params=params, drive_speed_max=0.81, drive_accel_max=4.0, clock=Clock())
        assert swmr.core.limits.DriveLimits() in ctrl.params.limits
        modules, prev = Modules(), [0.0] * 4
        for cmd in [(3.0, 0.0, 0.0)] * 50 + [(0.0, 2.0, 1.0)] * 50 + [(-3.0, 0.0, 4.0)] * 50:
            states, _ = _period(ctrl, modules, cmd)
            for s, p in zip(states, prev):
                assert abs(s.speed) <= 0.81 + 1e-9 and abs(s.speed - p) <= 4.0 * DT + 1e-9
            prev = [s.speed for s in states]
    # The grip needs the projective ICR: named, not ignored.
    with pytest.raises(swmr.ConfigError, match="contact_accel_max = 9.81 needs params.icr_space"):
        swmr.frc.SwerveController(LOCATIONS, steer_rate_max=RATE, steer_accel_max=ACCEL, wheel_radius=0.0508,
                                  params=swmr.ControllerParams(), contact_accel_max=9.81)
    # A limit that overflows in rad/s is refused, not turned into "no limit".
    with pytest.raises(swmr.ConfigError, match="drive_speed_max = 1e\\+308: over wheel_radius"):
        swmr.frc.SwerveController(LOCATIONS, steer_rate_max=RATE, steer_accel_max=ACCEL, wheel_radius=0.0508,
                                  drive_speed_max=1e308)
    with pytest.raises(swmr.ConfigError, match="drive_accel_max = True"):
        swmr.frc.SwerveController(LOCATIONS, steer_rate_max=RATE, steer_accel_max=ACCEL, wheel_radius=0.0508,
                                  drive_accel_max=True)


def test_default_grip_is_mu_one():
    ctrl = swmr.frc.SwerveController(LOCATIONS, steer_rate_max=RATE, steer_accel_max=ACCEL, wheel_radius=0.0508)
    Grip = swmr.core.limits.Grip
    assert Grip(accel_max=swmr.frc.GRIP_DEFAULT) in ctrl.params.limits and swmr.frc.GRIP_DEFAULT == 9.81
    free = swmr.frc.SwerveController(LOCATIONS, steer_rate_max=RATE, steer_accel_max=ACCEL, wheel_radius=0.0508,
                                     contact_accel_max=math.inf)
    assert not any(isinstance(lim, Grip) for lim in free.params.limits)
    robust = swmr.ControllerParams.robust()
    given = swmr.frc.SwerveController(LOCATIONS, steer_rate_max=RATE, steer_accel_max=ACCEL, wheel_radius=0.0508,
                                      params=swmr.ControllerParams.robust(limits=(*robust.limits, Grip(accel_max=5.0))))
    assert Grip(accel_max=5.0) in given.params.limits  # params given: their grip


EXTREMES = [0.0, -0.0, 5e-324, 1e-300, 0.3, -2.5, 4.0, 1e9, -1e9, 1.000001e9, 1e100, -1e100, 1e300, -1.7976931348623157e308,
            1.7976931348623157e308, math.inf, -math.inf, math.nan]


@pytest.mark.skipif(swmr.core.native.disabled_at_install(), reason="swmr was installed with SWMR_NATIVE=OFF: one path only")
def test_inputs_over_the_whole_double_range_are_finite_safe_and_both_paths_equal(monkeypatch):
    """Commands, accelerations, module speeds and angles drawn from the extremes of the double
    range (1.8e308, 1e300, denormals, inf, NaN) and ordinary values, with re-syncs after gaps:
    nothing raises (no OverflowError from unwrap), every output is finite, and the compiled
    and Python paths return the same, bit for bit."""
    rng = random.Random(17)
    for wheel_radius in (0.0508, 0.01):
        ctrls = []
        for be in ("native", "python"):
            if be == "python":
                monkeypatch.setenv("SWMR_BACKEND", "python")
            ctrls.append(swmr.frc.SwerveController(LOCATIONS, steer_rate_max=RATE, steer_accel_max=ACCEL,
                                                   wheel_radius=wheel_radius, drive_speed_max=SPEED_MAX,
                                                   drive_accel_max=DRIVE_ACCEL, clock=Clock()))
            monkeypatch.delenv("SWMR_BACKEND", raising=False)
        assert [c.backend for c in ctrls] == ["native", "python"]

        def draw(ordinary):
            return rng.choice(EXTREMES) if rng.random() < 0.3 else rng.uniform(-ordinary, ordinary)

        for k in range(1500):
            cmd = ChassisSpeeds(draw(3.0), draw(3.0), draw(6.0))
            measured = [SwerveModuleState(draw(3.0), Rotation2d(draw(10.0))) for _ in range(4)]
            accel = ChassisSpeeds(draw(5.0), draw(5.0), draw(10.0)) if k % 3 == 0 else None
            gap = 1.0 if rng.random() < 0.05 else DT
            results = []
            for c in ctrls:
                states, rates = c.calculate(cmd, measured, accel)
                results.append(([(s.speed, s.angle.radians()) for s in states], rates, c.status, c.state))
                c.clock.t += gap
            assert results[0] == results[1], k
            (speeds_angles, rates, _, state) = results[0]
            assert all(math.isfinite(x) for pair in speeds_angles for x in pair) and all(math.isfinite(r) for r in rates)
            assert all(abs(s) <= SPEED_MAX + 1e-9 for s, _ in speeds_angles)
            assert all(math.isfinite(x) for x in (*state.twist, *state.drive_rates, *state.steer_angles))
        # The re-syncs happened on absurd readings too (a gap with a 1.8e308 speed).
        for c in ctrls:
            c.clock.t += 1.0
        absurd = [SwerveModuleState(1.7976931348623157e308, Rotation2d(0.0))] * 4
        outs = [c.calculate(ChassisSpeeds(), absurd) for c in ctrls]
        assert [(s.speed, s.angle.radians()) for s in outs[0][0]] == [(s.speed, s.angle.radians()) for s in outs[1][0]]
        assert all(math.isfinite(s.speed) for s in outs[0][0])
    # unwrap itself: no OverflowError at the ends of the range, a fault instead
    angles, turns = swmr.frc.unwrap([1.7976931348623157e308, -1.7976931348623157e308, 1e9, 2.0], [1.7e308, 0.0, 0.0, 0.0],
                                    [0.0] * 4)
    assert math.isnan(angles[0]) and math.isnan(angles[1]) and math.isfinite(angles[2]) and angles[3] == 2.0


def test_position_only_hardware(backend):
    """Modules that report SwerveModulePosition only: the speeds are the distances differenced
    over the clock; the same states as with SwerveModuleState while driving; a gap starts
    from rest; mixing the two kinds raises."""
    a, b = _controller(backend), _controller(backend)
    ma, mb = Modules(), Modules()
    cmds = [(2.0, 0.0, 0.0)] * 60 + [(0.0, 2.0, 1.0)] * 60 + [(0.0, 0.0, 0.0)] * 60 + [(1.0, -1.0, -2.0)] * 60
    worst = 0.0
    for cmd in cmds:
        sa, _ = _period(a, ma, cmd)
        sb, _ = _period(b, mb, cmd, positions=True)
        worst = max(worst, max(abs(x.speed - y.speed) + abs(x.angle.radians() - y.angle.radians()) for x, y in zip(sa, sb)))
    assert worst < 1e-9
    assert min(abs(s) for s in mb.speeds) > 0.5  # driving
    # The differenced speeds (what a re-sync would start from): the wheel speeds of the period.
    assert b._position_rates(mb.positions(), b.clock.t) == pytest.approx(mb.speeds, rel=1e-9)
    assert b._position_rates(mb.positions(), b.clock.t) == [0.0] * 4  # the clock did not advance: unknown, rest
    with pytest.raises(TypeError, match="mixes SwerveModuleState and SwerveModulePosition"):
        b.calculate(ChassisSpeeds(), mb.positions()[:2] + mb.states()[:2])


def test_the_default_clock_is_the_simulated_time():
    """With wpilib installed the default clock is the HAL's FPGA time, simulated on a desktop:
    paused and stepped by wpilib.simulation (as robotpy test does), a 1 s step is a gap and the
    controller re-synchronises on the measured modules."""
    wpilib = pytest.importorskip("wpilib")
    from wpilib.simulation import pauseTiming, resumeTiming, stepTiming

    pauseTiming()
    try:
        ctrl = swmr.frc.SwerveController(LOCATIONS, steer_rate_max=RATE, steer_accel_max=ACCEL, wheel_radius=0.0508,
                                         drive_speed_max=SPEED_MAX, drive_accel_max=DRIVE_ACCEL)
        assert ctrl.clock == wpilib.Timer.getFPGATimestamp
        modules = Modules()
        for _ in range(50):
            states, _ = ctrl.calculate(ChassisSpeeds(2.0, 0.0, 0.0), modules.states())
            modules.apply(states)
            stepTiming(DT)
        stepTiming(1.0)  # disabled, no calls
        turned = [SwerveModuleState(0.0, Rotation2d(1.0))] * 4
        states, _ = ctrl.calculate(ChassisSpeeds(2.0, 0.0, 0.0), turned)
        assert all(abs(s.angle.radians() - 1.0) <= RATE * DT + 1e-12 for s in states)  # from the measured angles
        assert max(abs(s.speed) for s in states) <= DRIVE_ACCEL * DT + 1e-9  # from the measured rest
    finally:
        resumeTiming()
