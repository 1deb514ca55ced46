"""Baselines reproduce their sources' documented behaviour; the comparison shows slip."""

import math

import pytest

import swmr
from swmr.baselines import (
    CosineScaled,
    PerWheelIK,
    SetpointGenerator,
    desaturate,
    module_states,
    optimize,
    servo_rate,
)
from swmr.metrics import compute_metrics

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
