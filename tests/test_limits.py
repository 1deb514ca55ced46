"""The limits beyond the paper (swmr.limits) and their use in the controller."""

import dataclasses
import math

import pytest
from hypothesis import given, strategies as st

import swmr
from swmr.limits import (
    braking_travel,
    drive_scale,
    eq12_rate_interval,
    jerk_rate_interval,
    range_rate_interval,
)
from swmr.metrics import compute_metrics
from swmr.trajectories import BenchmarkTrajectory, RandomCommands

DT = 0.025
TOL = 1e-9


def test_eq12_interval_canonical():
    assert eq12_rate_interval(0.0, 2.0, 25.0, DT) == pytest.approx((-0.625, 0.625))
    assert eq12_rate_interval(1.9, 2.0, 25.0, DT) == pytest.approx((1.275, 2.0))
    assert eq12_rate_interval(5.0, 2.0, 25.0, DT) == pytest.approx((1.375, 2.0))  # clamped previous


def test_jerk_interval_limits_change_of_acceleration():
    lo, hi = jerk_rate_interval(0.0, 0.0, 2.0, 25.0, 1000.0, DT)
    # From rest with zero acceleration the acceleration may become at most J*dt = 25.
    assert hi == pytest.approx(DT * 25.0) and lo == pytest.approx(-DT * 25.0)
    lo, hi = jerk_rate_interval(1.0, 25.0, 2.0, 25.0, 100.0, DT)
    assert lo == pytest.approx(1.0 + DT * (25.0 - 2.5))


@given(st.floats(-2, 2), st.floats(-25, 25), st.floats(200.0, 5000.0))
def test_jerk_interval_is_viable(r0, a0, jerk):
    """From a viable state, repeatedly taking either end of the interval never gets stuck
    (the interval stays non-empty) and never exceeds rate, acceleration or jerk limits."""
    vmax, amax = 2.0, 25.0
    lo, hi = jerk_rate_interval(r0, a0, vmax, amax, jerk, DT)
    if lo > hi:
        return  # the start state itself was not viable; nothing to check from it
    for pick in (0, 1):
        r, a = r0, a0
        for k in range(200):
            lo, hi = jerk_rate_interval(r, a, vmax, amax, jerk, DT)
            assert lo <= hi + 1e-12, (k, r, a)
            nr = hi if (k // 7 + pick) % 2 else lo
            na = (nr - r) / DT
            assert abs(nr) <= vmax + TOL and abs(na) <= amax + TOL
            assert abs(na - a) / DT <= jerk * (1 + 1e-9) + TOL
            r, a = nr, na


def test_braking_travel_matches_simulation():
    # Without jerk: rates 2, 1.375, 0.75, 0.125 -> travel after the command = dt*(1.375+0.75+0.125)
    assert braking_travel(2.0, 0.0, 25.0, math.inf, DT) == pytest.approx(DT * (1.375 + 0.75 + 0.125))
    assert braking_travel(-1.0, 0.0, 25.0, math.inf, DT) == 0.0


@given(st.floats(-3.0, 3.0), st.floats(-2, 2))
def test_range_interval_keeps_angle_inside_while_braking(angle, r0):
    amin, amax_angle = -math.pi, math.pi
    lo, hi = eq12_rate_interval(r0, 2.0, 25.0, DT)
    lo2, hi2 = range_rate_interval(angle, r0, lo, hi, amin, amax_angle, 25.0, math.inf, DT)
    if lo2 > hi2:
        return
    for r in (lo2, hi2):
        b, rate = angle + DT * r, r
        assert amin - TOL <= b <= amax_angle + TOL
        # brake and check the angle stays inside
        while abs(rate) > 1e-12:
            rate = rate - math.copysign(min(abs(rate), 25.0 * DT), rate)
            b += DT * rate
            assert amin - 1e-9 <= b <= amax_angle + 1e-9


def test_drive_scale_keeps_ratio_and_limits():
    free, coupled, prev = [20.0, -10.0, 5.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    s = drive_scale(free, coupled, prev, 10.0, math.inf, DT)
    assert s == pytest.approx(0.5)
    s = drive_scale(free, coupled, prev, 10.0, 40.0, DT)  # accel: 1 rad/s per step
    assert s == pytest.approx(0.05)
    assert drive_scale([1.0], [20.0], [0.0], 10.0, math.inf, DT) is None  # steering alone too fast


def test_model_validates_new_limits(mpo700):
    with pytest.raises(swmr.ConfigError, match="drive_accel_max"):
        dataclasses.replace(mpo700, drive_accel_max=-1.0)
    with pytest.raises(swmr.ConfigError, match="span at least pi"):
        dataclasses.replace(mpo700, steer_angle_min=-1.0, steer_angle_max=1.0)
    m = dataclasses.replace(mpo700, steer_angle_min=-4.0, steer_angle_max=4.0)
    assert swmr.RobotModel.from_dict(m.to_dict()) == m
    assert "steer_angle_max" not in mpo700.to_dict()  # inf = none, not written


def _limited(model):
    return dataclasses.replace(
        model, drive_rate_max=8.0, drive_accel_max=25.0, steer_jerk_max=1000.0,
        steer_angle_min=-1.5 * math.pi, steer_angle_max=1.5 * math.pi,
    )


@pytest.mark.parametrize("plant", ["ideal", "lag"])
def test_robust_respects_every_limit_on_stress(robot, plant):
    model = _limited(robot)
    params = swmr.ControllerParams.robust()
    log = swmr.simulate(model, RandomCommands(model, duration=2000 * params.dt, seed=4), params=params, plant=plant)
    m = compute_metrics(log, model)
    for k in ("steer_rate_violations", "steer_accel_violations", "steer_jerk_violations",
              "steer_range_violations", "drive_rate_violations", "drive_accel_violations", "nan_count"):
        assert m[k] == 0, (k, m[k])
    assert m["drive_rate_abs_max"] <= 8.0 + TOL


def test_paper_mode_ignores_the_new_limits_and_is_unchanged(mpo700):
    """The preset's drive/jerk limits are not enforced in paper mode: the benchmark is the
    paper's (max drive ~4.6 rad/s, jerk up to 2 * 25 / dt)."""
    log = swmr.simulate(mpo700, BenchmarkTrajectory(mpo700))
    m = compute_metrics(log, mpo700)
    assert m["steer_jerk_max"] == pytest.approx(2 * 25.0 / DT)
    assert m["steer_jerk_violations"] > 0
    bare = dataclasses.replace(mpo700, drive_rate_max=math.inf, drive_accel_max=math.inf, steer_jerk_max=math.inf)
    log2 = swmr.simulate(bare, BenchmarkTrajectory(bare))
    assert (log2["steer_rates_ref"] == log["steer_rates_ref"]).all()
    assert (log2["drive_rates_ref"] == log["drive_rates_ref"]).all()


def test_drive_scaling_keeps_the_icr(mpo700):
    """A command far beyond the drive limit is slowed uniformly: same ICR as without limits."""
    params = swmr.ControllerParams(enforce_drive_limits=True)
    model = dataclasses.replace(mpo700, drive_accel_max=math.inf, drive_rate_max=1.0)
    ctrl = swmr.Controller(model, params)
    ctrl.reset()
    for _ in range(200):
        out = ctrl.step((0.6, 0.3, 0.4))
    assert max(abs(d) for d in out.drive_rates) <= 1.0 + TOL
    assert swmr.Status.DRIVE_SCALED in out.status
    icr = swmr.icr.icr_of_twist(out.twist)
    want = swmr.icr.icr_of_twist((0.6, 0.3, 0.4))
    assert math.dist(icr, want) < 0.02


def test_steer_range_uses_the_flip_to_stay_inside(mpo700):
    """Spinning the translation direction round and round winds continuous steering up; with
    stops at +-1.5 pi the angles stay inside and the base still moves."""
    model = dataclasses.replace(mpo700, steer_angle_min=-1.5 * math.pi, steer_angle_max=1.5 * math.pi)
    params = swmr.ControllerParams.robust()
    ctrl = swmr.Controller(model, params)
    ctrl.reset()
    angles, speeds = [], []
    for k in range(2400):  # 60 s, direction turning at 0.5 rad/s: 30 rad of heading
        a = 0.5 * k * params.dt
        out = ctrl.step((0.2 * math.cos(a), 0.2 * math.sin(a), 0.0))
        angles.extend(out.steer_angles)
        speeds.append(math.hypot(out.twist[0], out.twist[1]))
    assert max(angles) <= 1.5 * math.pi + TOL and min(angles) >= -1.5 * math.pi - TOL
    assert sum(speeds) / len(speeds) > 0.05


def test_a_wheel_at_its_stop_unwinds_by_the_pi_flip(mpo700):
    """Stops at +-1.67 rad; the commanded heading turns slowly to 170 deg. The wheels reach the
    stop, turn the long way to the flipped angle while the base stops, and then drive the
    170 deg heading with reversed drives: every angle stays inside, the twist is tracked."""
    model = dataclasses.replace(mpo700, steer_angle_min=-1.67, steer_angle_max=1.67)
    ctrl = swmr.Controller(model, swmr.ControllerParams.robust())
    ctrl.reset()
    unwinding = 0
    for k in range(600):
        a = min(2.97, 0.5 * k * DT)
        cmd = (0.2 * math.cos(a), 0.2 * math.sin(a), 0.0)
        out = ctrl.step(cmd)
        unwinding += swmr.Status.STEER_UNWINDING in out.status
        assert all(-1.67 - TOL <= b <= 1.67 + TOL for b in out.steer_angles)
    assert unwinding > 0
    assert out.twist == pytest.approx(cmd, abs=1e-4)
    assert all(abs(b - (2.97 - math.pi)) < 1e-3 for b in out.steer_angles)  # flipped, inside
