"""Baselines reproduce their sources' documented behaviour; the comparison shows slip."""

import dataclasses
import math

import numpy as np

import pytest

import swmr
from swmr.simulation.baselines import (
    CosineScaled,
    PerWheelIK,
    SetpointGenerator,
    desaturate,
    module_states,
    optimize,
    servo_rate,
)
from swmr.simulation.metrics import compute_metrics

DT = 0.025


def test_optimize_flips_a_module_commanded_170_degrees_away():
    # WPILib: a target 170 deg away becomes -10 deg with the speed reversed.
    speed, angle = optimize(2.0, math.radians(170.0), 0.0)
    assert speed == -2.0 and angle == pytest.approx(math.radians(-10.0))
    speed, angle = optimize(2.0, math.radians(80.0), 0.0)
    assert speed == 2.0 and angle == pytest.approx(math.radians(80.0))
    # Continuous angles: the result is within pi/2 of the current multi-turn angle.
    speed, angle = optimize(1.0, 0.1, 4 * math.pi + 3.0)
    assert abs(angle - (4 * math.pi + 3.0)) <= math.pi / 2 and speed == -1.0


def test_desaturate_preserves_the_ratio_of_wheel_speeds():
    out = desaturate([5.0, -2.5, 1.0, 10.0], 4.0)
    assert max(abs(x) for x in out) == pytest.approx(4.0)
    assert [x / out[3] for x in out] == pytest.approx([0.5, -0.25, 0.1, 1.0])
    assert desaturate([1.0, -2.0], 4.0) == [1.0, -2.0]


def test_module_states_canonical(mpo700):
    # Straight ahead: all modules at 0 rad with the same speed.
    assert module_states(mpo700, (1.0, 0.0, 0.0), [0.3] * 4) == [(1.0, 0.0)] * 4
    # Spin in place: each module tangent to its circle, speed omega * |h|.
    for (speed, angle), (hx, hy) in zip(module_states(mpo700, (0.0, 0.0, 1.0), [0.0] * 4), mpo700.hip_positions):
        assert speed == pytest.approx(math.hypot(hx, hy))
        assert math.cos(angle) * hx + math.sin(angle) * hy == pytest.approx(0.0, abs=1e-12)
    # At rest the previous angles are kept (WPILib's toSwerveModuleStates).
    assert [a for _, a in module_states(mpo700, (0.0, 0.0, 0.0), [0.1, 0.2, 0.3, 0.4])] == [0.1, 0.2, 0.3, 0.4]


def test_servo_respects_rate_and_acceleration():
    r = 0.0
    for _ in range(100):
        nr = servo_rate(1.0, r, 2.0, 25.0, DT)
        assert abs(nr) <= 2.0 and abs(nr - r) <= 25.0 * DT + 1e-12
        r = nr
    assert servo_rate(0.0, 0.0, 2.0, 25.0, DT) == 0.0


def test_cosine_scaling_scales_speed_by_cos_of_steer_error(mpo700):
    """From rest at 0 rad, a pure strafe (90 deg) gives zero drive speed under cosine scaling
    but full speed without it."""
    plain, cos_ = PerWheelIK(mpo700), CosineScaled(mpo700)
    js = swmr.JointState([0.0] * 4)
    a = plain.step((0.0, 0.3, 0.0), None, js)
    b = cos_.step((0.0, 0.3, 0.0), None, js)
    d, rw = mpo700.steer_offset, mpo700.wheel_radius

    def rolling_speed(out):  # r_w phi_dot - d beta_dot: the part eq. (5) gives the twist [m/s]
        return [rw * p - d * r for p, r in zip(out.drive_rates, out.steer_rates)]

    assert [abs(v) for v in rolling_speed(a)] == pytest.approx([0.3] * 4, rel=1e-9)
    assert [abs(v) for v in rolling_speed(b)] == pytest.approx([0.0] * 4, abs=1e-12)  # cos(90 deg)


def test_setpoint_generator_limits_module_steering_and_stops_to_resteer(mpo700):
    gen = SetpointGenerator(mpo700)
    plant = swmr.IdealPlant()
    js = plant.reset(mpo700, [0.0] * 4)
    twists = []
    for k in range(200):
        cmd = (0.3, 0.0, 0.0) if k < 100 else (-0.3, 0.0, 0.0)  # reverse at k = 100
        out = gen.step(cmd, None, js)
        twists.append(out.twist[0])
        js = plant.step(out.steer_rates, out.drive_rates, DT)
    assert twists[99] == pytest.approx(0.3, abs=0.01)
    assert twists[-1] == pytest.approx(-0.3, abs=0.01)
    # Reversal passes through zero speed (drives reversed), never a jump from +0.3 to -0.3.
    assert max(abs(a - b) for a, b in zip(twists, twists[1:])) < 0.1


@pytest.mark.parametrize("cls", [PerWheelIK, CosineScaled, SetpointGenerator])
def test_baselines_run_in_the_harness(mpo700, cls):
    log = swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), controller=cls(mpo700), plant="lag")
    m = compute_metrics(log, mpo700)
    assert m["nan_count"] == 0
    assert m["steer_rate_violations"] == 0 and m["steer_accel_violations"] == 0  # the servos' limits


def test_our_controller_slips_least(mpo700):
    """The main claim: one ICR, no slip. Ideal plant, the benchmark."""
    slip = {}
    for name, ctrl in [("paper", swmr.Controller(mpo700)), ("wpilib", PerWheelIK(mpo700)),
                       ("cosine", CosineScaled(mpo700))]:
        log = swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), controller=ctrl)
        slip[name] = compute_metrics(log, mpo700)["lateral_slip_rms"]
    assert slip["paper"] < 1e-6
    assert slip["wpilib"] > 0.01 and slip["cosine"] > 0.01


# --- The real libraries (swmr[frc]) -------------------------------------------------------

import random  # noqa: E402
import sys  # noqa: E402

from conftest import six_wheel, three_wheel  # noqa: E402

from swmr.simulation.baselines import HANDWRITTEN, PathPlannerSetpoint, _HandwrittenIK, _WpimathIK  # noqa: E402


def _same_direction(a, b):
    """Angles a, b [rad] as the same direction, to round-off (swmr: multi-turn, WPILib wrapped)."""
    return abs(math.remainder(a - b, 2 * math.pi))


@pytest.mark.parametrize("make", [three_wheel, swmr.robots.mpo700, six_wheel], ids=["N3", "N4", "N6"])
@pytest.mark.parametrize("cosine", [False, True], ids=["wpilib", "cosine"])
def test_wpimath_and_handwritten_module_states_agree(make, cosine):
    """toSwerveModuleStates -> desaturateWheelSpeeds -> optimize (-> cosineScale): wpimath's
    classes and swmr's functions agree to 1e-12 on 2,000 random sequential cases (random
    twists including zero ones, multi-turn measured angles, a finite and an infinite speed limit)."""
    pytest.importorskip("wpimath")
    model = make()
    rng = random.Random(17)
    real, ours = _WpimathIK(model), _HandwrittenIK(model)
    start = [rng.uniform(-10, 10) for _ in range(model.num_wheels)]
    real.reset(start)
    ours.reset(start)
    worst = 0.0
    for k in range(2000):
        twist = (0.0, 0.0, 0.0) if k % 7 == 0 else tuple(rng.uniform(-2, 2) for _ in range(3))
        current = [rng.uniform(-20, 20) for _ in range(model.num_wheels)]
        vmax = rng.choice([math.inf, 0.8])
        for (sr, ar), (so, ao), b in zip(real.states(twist, current, vmax, cosine),
                                         ours.states(twist, current, vmax, cosine), current):
            assert abs(ar - b) <= math.pi / 2 + 1e-12  # optimize: at most 90 deg from the current angle
            worst = max(worst, abs(sr - so), _same_direction(ar, ao), abs(ar - ao))
    assert worst < 1e-12


@pytest.mark.parametrize("cls", [PerWheelIK, CosineScaled])
def test_wpimath_and_handwritten_baselines_agree_in_closed_loop(mpo700, cls):
    """The whole baseline (servo, eq. 5 drives with the offset) on the benchmark with the lag
    plant: the same joint commands from either backend. (On the ideal plant the benchmark
    puts a module exactly 90 deg from its target at 24 s, a tie of optimize's rule that
    round-off decides differently in C++ and here: the two may then flip opposite ways.)"""
    pytest.importorskip("wpimath")
    logs = [swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), controller=cls(mpo700, backend=b), plant="lag")
            for b in ("wpimath", "swmr")]
    a, b = (np.concatenate([g["steer_rates_ref"], g["drive_rates_ref"]], axis=1) for g in logs)
    assert np.max(np.abs(a - b)) < 1e-9


def test_backend_is_recorded_and_chosen_as_documented(mpo700, monkeypatch):
    pytest.importorskip("wpimath")
    from importlib.metadata import version

    assert PerWheelIK(mpo700).backend == f"robotpy-wpimath {version('robotpy-wpimath')}"
    assert CosineScaled(mpo700, backend="swmr").backend == HANDWRITTEN
    assert SetpointGenerator(mpo700).backend == HANDWRITTEN
    eight = swmr.RobotModel(
        hip_positions=[(math.cos(k * math.pi / 4), math.sin(k * math.pi / 4)) for k in range(8)],
        steer_offset=0.0, wheel_radius=0.1, steer_rate_max=2.0, steer_accel_max=20.0,
    )
    assert PerWheelIK(eight).backend == HANDWRITTEN  # wpimath has no SwerveDrive8Kinematics
    with pytest.raises(swmr.ConfigError, match="SwerveDrive"):
        PerWheelIK(eight, backend="wpimath")
    with pytest.raises(swmr.ConfigError, match="backend"):
        PerWheelIK(mpo700, backend="wpimat")
    # Without the extra: auto runs the hand-written version and says so; asking for wpimath fails.
    monkeypatch.setitem(sys.modules, "wpimath.kinematics", None)
    assert PerWheelIK(mpo700).backend == HANDWRITTEN
    with pytest.raises(swmr.MissingDependencyError, match=r'pip install "swmr\[frc\]"'):
        PerWheelIK(mpo700, backend="wpimath")


def _drive(ctrl, model, commands, plant=None):
    plant = plant or swmr.IdealPlant()
    js = plant.reset(model, [0.0] * model.num_wheels)
    twists = []
    for cmd in commands:
        out = ctrl.step(cmd, None, js)
        twists.append(out.twist)
        js = plant.step(out.steer_rates, out.drive_rates, DT)
    return twists


def _stopped(twists, k0):
    return sum(1 for t in twists[k0:] if max(abs(x) for x in t) < 1e-6)


@pytest.mark.parametrize("cls", [SetpointGenerator, PathPlannerSetpoint], ids=["setpoint", "pathplanner"])
def test_setpoint_generators_stop_only_when_every_module_must_turn_more_than_90_deg(mpo700, cls):
    """PathPlannerLib's rule: a reversal (all modules 180 deg) stops the robot to re-steer; a
    turn to a rotation (two modules turn 128 deg, two 52 deg) does not stop it."""
    if cls is PathPlannerSetpoint:
        pytest.importorskip("pathplannerlib")
    reverse = _drive(cls(mpo700), mpo700, [(0.3, 0.0, 0.0)] * 80 + [(-0.3, 0.0, 0.0)] * 120)
    assert reverse[79][0] == pytest.approx(0.3, abs=0.01) and reverse[-1][0] == pytest.approx(-0.3, abs=0.01)
    assert _stopped(reverse, 80) >= 1
    turn = _drive(cls(mpo700), mpo700, [(0.3, 0.0, 0.0)] * 80 + [(0.0, 0.0, 1.0)] * 120)
    assert _stopped(turn, 80) == 0
    assert turn[-1][2] == pytest.approx(1.0, abs=0.02)


def test_setpoint_generator_steers_a_stopped_module_before_moving(mpo700):
    """From rest, a strafe: s = 0 (the base holds still) while the modules turn 90 deg at
    the steer-rate limit, then it moves."""
    twists = _drive(SetpointGenerator(mpo700), mpo700, [(0.0, 0.3, 0.0)] * 60)
    held = next(k for k, t in enumerate(twists) if max(abs(x) for x in t) > 1e-6)
    assert held >= math.ceil((math.pi / 2) / (mpo700.steer_rate_max * DT)) - 1
    assert twists[-1][1] == pytest.approx(0.3, abs=0.01)


def test_pathplanner_baseline_runs_the_real_generator(mpo700):
    pytest.importorskip("pathplannerlib")
    from importlib.metadata import version

    ctrl = PathPlannerSetpoint(mpo700)
    assert ctrl.backend == f"robotpy-pathplannerlib {version('robotpy-pathplannerlib')}"
    log = swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), controller=ctrl, plant="lag")
    m = compute_metrics(log, mpo700)
    assert m["nan_count"] == 0 and m["steer_rate_violations"] == 0 and m["steer_accel_violations"] == 0
    assert m["lateral_slip_rms"] < 0.02  # it limits steering, unlike the per-wheel IK
    with pytest.raises(swmr.ConfigError, match="exactly 4"):
        PathPlannerSetpoint(three_wheel())
    with pytest.raises(swmr.ConfigError, match="drive_rate_max"):
        PathPlannerSetpoint(dataclasses.replace(mpo700, drive_rate_max=math.inf))


def test_pathplanner_config_maps_the_model(mpo700):
    pytest.importorskip("pathplannerlib")
    from swmr.simulation.baselines import pathplanner_config

    from swmr.simulation.mjsim import MujocoOptions

    cfg = pathplanner_config(mpo700)
    o = MujocoOptions()  # the defaults are the MuJoCo plant's body
    assert cfg.massKG == pytest.approx(o.chassis_mass + 4 * (o.wheel_mass + 1.0))
    a, b, _ = o.chassis_half_size
    moi = o.chassis_mass * (a * a + b * b) / 3 + sum((o.wheel_mass + 1.0) * (x * x + y * y) for x, y in mpo700.hip_positions)
    assert cfg.MOI == pytest.approx(moi) and cfg.moduleConfig.wheelCOF == o.friction
    assert cfg.moduleConfig.maxDriveVelocityMPS == pytest.approx(mpo700.drive_rate_max * mpo700.wheel_radius)
    # At the current limit the four modules accelerate the robot at drive_accel_max * r_w.
    torque = cfg.moduleConfig.driveMotor.torque(cfg.moduleConfig.driveCurrentLimit)
    assert 4 * torque / mpo700.wheel_radius / cfg.massKG == pytest.approx(mpo700.drive_accel_max * mpo700.wheel_radius)
    assert cfg.moduleConfig.torqueLoss < 1e-4 * torque


def test_compare_records_each_controllers_backend(mpo700):
    from swmr.front.compare import compare

    rows = compare(mpo700, {"wpilib": PerWheelIK, "setpoint": SetpointGenerator, "paper": swmr.ControllerParams()},
                   plants=("ideal",), scenarios=("benchmark",))
    backends = {r["config"]: r["backend"] for r in rows}
    assert backends["setpoint"] == HANDWRITTEN
    assert backends["paper"] == f"swmr {swmr.__version__}"
    assert backends["wpilib"] == PerWheelIK(mpo700).backend


def test_cli_pathplanner_without_the_extra_says_what_to_install(monkeypatch, tmp_path, capsys):
    from swmr.front.cli import main

    monkeypatch.setitem(sys.modules, "pathplannerlib", None)
    code = main(["compare", "pathplanner", "--plants", "ideal", "--stress-steps", "10", "--no-plots",
                 "--quiet", "--out", str(tmp_path)])
    assert code == 3
    assert 'pip install "swmr[frc]"' in capsys.readouterr().err
