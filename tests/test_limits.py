"""The limits beyond the paper (swmr.core.limits) and their use in the controller."""

import dataclasses
import json
import math
from pathlib import Path

import pytest
from hypothesis import given, strategies as st

import swmr
from fuzzkit import decode
from swmr.core.braking import approach_rate
from swmr.core.limits import (
    JerkLimit,
    RangeLimit,
    RateAccelLimit,
    SteerLimit,
    braking_rate,
    braking_travel,
    drive_scale,
    eq12_rate_interval,
    jerk_rate_interval,
    range_rate_interval,
    DriveJoints,
    SteerJoint,
    limit_drive_rates,
    DriveLimits,
    Grip,
    SteerJerk,
    SteerRange,
    enforced_limits,
    steer_limits_of,
    steer_rate_bounds,
)
from swmr.simulation.metrics import compute_metrics
from swmr.simulation.trajectories import BenchmarkTrajectory, RandomCommands

DT = 0.025
TOL = 1e-9



def dead_end_rate(angle, prev_rate, prev_accel, *, rate_max, accel_max, dt, **limits):
    """The dead-end rate of the limits of these values: braking_rate(steer_limits_of(...))."""
    return braking_rate(steer_limits_of(rate_max, accel_max, dt, **limits), angle, prev_rate, prev_accel)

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
    lo2, hi2 = range_rate_interval(angle, r0, lo, hi, (amin, amax_angle),
                                   SteerJoint(2.0, 25.0, math.inf, DT))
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
    # ... braking: only a reversed twist (s = -10) keeps it
    assert drive_scale([1.0], [20.0], [0.0], 10.0, math.inf, DT, brake=True) == pytest.approx(-10.0)
    assert drive_scale([1.0, 1.0], [20.0, -20.0], [0.0, 0.0], 10.0, math.inf, DT, brake=True) is None


def test_drive_scale_brakes_at_the_acceleration_limit():
    # wheels at 50 rad/s, the command asks for 10 rad/s: they can shed 1 rad/s per period only
    free, coupled, prev = [10.0, 10.0], [0.0, 0.0], [50.0, 50.0]
    assert drive_scale(free, coupled, prev, 60.0, 40.0, DT) is None  # no s in [0, 1]
    assert drive_scale(free, coupled, prev, 60.0, 40.0, DT, brake=True) == pytest.approx(4.9)
    assert drive_scale([-10.0], [0.0], [50.0], 60.0, 40.0, DT, brake=True) == pytest.approx(-4.9)
    assert drive_scale(free, coupled, prev, 60.0, math.inf, DT, brake=True) == 1.0  # the command


def test_limit_drive_rates_brakes_with_a_consistent_twist():
    """Concurrent wheels that cannot decelerate to the command keep the twist they roll with
    (the ICR kept, nothing clamped): the base sheds accel_max t_s per period; without
    ``brake`` the drives are clamped and the twist no longer matches them."""
    args = ([10.0, 10.0], [0.0, 0.0], (0.5, 0.0, 0.0), [50.0, 50.0])
    kw = dict(drives=DriveJoints(steer_offset=0.0, wheel_radius=0.05, rate_max=60.0, accel_max=40.0, dt=DT))
    out = limit_drive_rates(*args, **kw, brake=True)
    assert not out.clamped and out.scaled
    assert out.drive_rates == pytest.approx([49.0, 49.0])
    assert out.twist == pytest.approx((49.0 * 0.05, 0.0, 0.0))  # the twist of those drives
    old = limit_drive_rates(*args, **kw)
    assert old.clamped and old.drive_rates == pytest.approx([49.0, 49.0]) and old.twist == (0.5, 0.0, 0.0)


def test_a_braking_scale_beyond_the_doubles_falls_back_to_clamping():
    """A twist so small that the braking scale overflows (free drives of 1e-320 against
    wheels at speed): the [0, 1] search and the per-wheel clamp instead, every output finite."""
    out = limit_drive_rates([1e-320, -1e-320], [0.0, 0.0], (1e-320, 0.0, 0.0), [5.0, -5.0],
                            DriveJoints(0.0, 0.05, 60.0, 40.0, DT), brake=True)
    assert all(math.isfinite(x) for x in (*out.twist, *out.drive_rates)) and out.clamped
    assert out.drive_rates == pytest.approx([4.0, -4.0])


def test_a_drive_limited_robot_brakes_rigidly_to_a_reversed_command(mpo700):
    """Full speed forward, then full speed backward: the drive limit brakes the base at its
    acceleration limit with every wheel on the twist (no DRIVE_CLAMPED, drives = f(beta) xi)."""
    from swmr.core.kinematics import drive_rates_from_rows, wheel_rows

    params = swmr.ControllerParams.robust(dt=0.02)
    ctrl = swmr.Controller(mpo700, params)
    ctrl.reset([0.0] * mpo700.num_wheels)
    prev = [0.0] * mpo700.num_wheels
    step_max = mpo700.drive_accel_max * params.dt
    for k in range(200):
        out = ctrl.step((0.5, 0.0, 0.0) if k < 100 else (-0.5, 0.0, 0.0))
        assert not out.status & swmr.Status.DRIVE_CLAMPED
        assert max(abs(a - b) for a, b in zip(out.drive_rates, prev)) <= step_max * (1 + 1e-9)
        f_rows, _ = wheel_rows(mpo700, out.steer_angles)
        exact = drive_rates_from_rows(f_rows, out.steer_rates, out.twist, mpo700.steer_offset,
                                      mpo700.wheel_radius)
        assert out.drive_rates == pytest.approx(exact, abs=1e-9)
        prev = list(out.drive_rates)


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
    params = swmr.ControllerParams(limits=(SteerRange(), DriveLimits()))
    model = dataclasses.replace(mpo700, drive_accel_max=math.inf, drive_rate_max=1.0)
    ctrl = swmr.Controller(model, params)
    ctrl.reset()
    for _ in range(200):
        out = ctrl.step((0.6, 0.3, 0.4))
    assert max(abs(d) for d in out.drive_rates) <= 1.0 + TOL
    assert swmr.Status.DRIVE_SCALED in out.status
    icr = swmr.core.icr.icr_of_twist(out.twist)
    want = swmr.core.icr.icr_of_twist((0.6, 0.3, 0.4))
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


# --- a wheel without a viable command, a wheel beyond its stop -------------------------------

BEYOND = swmr.Status.STEER_BEYOND_STOP
BACKENDS = ["python", pytest.param("native", marks=pytest.mark.skipif(
    not swmr.core.native.available(), reason="swmr was installed with SWMR_NATIVE=OFF"))]


def test_a_bound_missed_by_round_off_brakes_within_the_jerk_limit():
    """At v_max = 1 mrad/s with J = 0.207 rad/s^3 (t_s = 10 ms; a recorded fuzz state) the
    jerk interval misses
    v_max by 2e-19: no viable command. The wheel keeps the rate nearest the jerk limit's
    (v_max), not 0, which would change the acceleration 49 times faster than J allows."""
    prev, acc, dt = 0.0009815044393604803, 0.003922249100912377, 0.01
    vmax, amax, jmax = 0.001, 2.2206143174550976, 0.20726930369603816
    lo, hi = jerk_rate_interval(prev, acc, vmax, amax, jmax, dt)
    assert lo > hi  # by round-off only
    bounds = steer_rate_bounds([1.79], [prev], [acc], steer_limits_of(vmax, amax, dt, jerk_max=jmax))
    assert bounds.dead_end and not bounds.beyond_stop
    r = bounds.lo[0]
    assert bounds.lo == bounds.hi and vmax <= r <= vmax * (1 + 1e-15)  # v_max, to round-off
    jerk = ((r - prev) / dt - acc) / dt
    assert abs(jerk) <= jmax * (1 + 1e-12)


def test_a_ramp_to_v_max_at_the_shortest_period_keeps_the_jerk():
    """dt = 1e-4: a ramp to v_max riding its viability bound ends with the jerk box above
    v_max by round-off (4.6e-14 rad/s, recorded by the wide fuzz); the rate limit is kept to
    round-off and the jerk limit exactly, not the other way round (which broke J by 3e-9)."""
    prev, acc, dt = 0.205242237697257, 0.30838314859865656, 1e-4
    vmax, amax, jmax = 0.2052556354310129, 17.365328863370994, 1744.0581057470185
    r, beyond = dead_end_rate(0.0, prev, acc, rate_max=vmax, accel_max=amax, dt=dt, jerk_max=jmax)
    assert not beyond and vmax <= r <= vmax * (1 + 1e-12)
    assert abs(((r - prev) / dt - acc) / dt) <= jmax * (1 + 1e-12)


@given(st.floats(-2.0, 2.0), st.floats(-25.0, 25.0), st.floats(1.0, 5000.0), st.floats(-2.0, 2.0))
def test_dead_end_rate_keeps_rate_acceleration_and_jerk(prev, acc, jmax, excess):
    """Whatever the state, the dead-end rate is within eq. (12); within the jerk limit whenever
    eq. (12) and the jerk limit leave a rate in common; and, for a wheel beyond a stop, it
    moves the wheel toward the inside unless the jerk limit still forbids turning back."""
    vmax, amax, dt, stop = 2.0, 25.0, DT, 1.6
    angle = stop + excess
    r, beyond = dead_end_rate(angle, prev, acc, rate_max=vmax, accel_max=amax, dt=dt,
                              jerk_max=jmax, angle_min=-stop, angle_max=stop)
    lo, hi = eq12_rate_interval(prev, vmax, amax, dt)
    assert lo <= r <= hi
    step = jmax * dt * dt
    box = (prev + dt * acc - step, prev + dt * acc + step)
    if box[0] <= hi and box[1] >= lo:
        assert box[0] - 1e-12 <= r <= box[1] + 1e-12
    if excess > 0.0 and beyond and box[0] <= hi and box[1] >= lo:
        # braking the outward motion as hard as allowed, or turning back
        assert r <= max(lo, box[0]) + 1e-12 or r < 0.0


def _run_beyond(model, params, angles, backend, steps=600, plant=None):
    """Closed loop from ``angles`` (some beyond a stop) with command (0, 0.5, 0): every limit
    checked at every step; returns the first step with every angle inside and the steps
    flagged STEER_BEYOND_STOP."""
    ctrl = swmr.Controller.on_backend(backend, model, params)
    ctrl.reset(angles)
    plant = plant or swmr.IdealPlant()
    js = plant.reset(model, angles)
    dt, vmax, amax = params.dt, model.steer_rate_max, model.steer_accel_max
    jmax = enforced_limits(model, dt, params.limits).steer_jerk_max
    r1 = r2 = None
    inside_at, flagged, outs = None, 0, []
    for k in range(steps):
        out = ctrl.step((0.0, 0.5, 0.0), None, js)
        outs.append(out)
        for i, r in enumerate(out.steer_rates):
            assert abs(r) <= vmax * (1 + 1e-9), (k, i, r)
            if r1 is not None:
                assert abs(r - r1[i]) / dt <= amax * (1 + 1e-9), (k, i)
            if r2 is not None and math.isfinite(jmax):
                assert abs(r - 2 * r1[i] + r2[i]) / dt**2 <= jmax * (1 + 1e-9), (k, i)
        inside = all(model.steer_angle_min <= b <= model.steer_angle_max for b in out.steer_angles)
        assert inside or BEYOND in out.status, (k, out)
        flagged += BEYOND in out.status
        if inside and inside_at is None:
            inside_at = k
        r2, r1 = r1, out.steer_rates
        js = plant.step(out.steer_rates, out.drive_rates, dt)
    assert all(model.steer_angle_min <= b <= model.steer_angle_max for b in out.steer_angles)
    return inside_at, flagged, outs


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("config", ["paper", "paper+jerk", "robust", "robust-measured"])
def test_a_wheel_measured_beyond_a_stop_is_steered_back_inside(mpo700, backend, config):
    """Stops at +-1.6 rad, wheel 1 measured at 1.75 rad, command (0, 0.5, 0): the wheel is
    steered back inside at the allowed rate, acceleration and jerk (it stayed at 1.75 with
    rate 0 before), the steps it is beyond are flagged STEER_BEYOND_STOP, and then the base
    follows the command (the paper's configuration on its arc of radius R_inf)."""
    model = dataclasses.replace(mpo700, steer_angle_min=-1.6, steer_angle_max=1.6)
    params = {"paper": swmr.ControllerParams(),
              "paper+jerk": swmr.ControllerParams(limits=(SteerJerk(), SteerRange())),
              "robust": swmr.ControllerParams.robust(),
              "robust-measured": swmr.ControllerParams.robust(
                  anchor="measured", odometry_reference_rates=False,
                  reference_sync_time=math.inf)}[config]
    inside_at, flagged, outs = _run_beyond(model, params, [1.75, 0.0, 0.0, 0.0], backend)
    assert inside_at is not None and 0 < inside_at <= 10 and flagged == inside_at
    assert outs[1].steer_rates[0] < 0.0  # turning back from the first steps on
    assert outs[-1].twist[1] == pytest.approx(0.5, rel=0.02)


@pytest.mark.parametrize("backend", BACKENDS)
def test_wheels_far_beyond_both_stops_come_back_under_a_low_jerk_limit(mpo700, backend):
    """Two wheels 1.4 rad beyond opposite stops, a 50 rad/s^3 jerk limit and a lagging plant:
    back inside within the limits, every step beyond flagged."""
    model = dataclasses.replace(mpo700, steer_angle_min=-1.6, steer_angle_max=1.6, steer_jerk_max=50.0)
    params = swmr.ControllerParams(limits=(SteerJerk(), SteerRange()))
    inside_at, flagged, _ = _run_beyond(model, params, [3.0, -3.0, 0.0, 0.0], backend, steps=800,
                                        plant=swmr.SteerLagPlant(0.05))
    assert inside_at is not None and flagged >= inside_at > 10


RECORDS = sorted((Path(__file__).parent / "data").glob("fuzz_*.json"))


@pytest.mark.parametrize("record", RECORDS, ids=lambda p: p.stem)
def test_recorded_fuzz_sequences_stay_within_every_limit(record):
    """Sequences an independent fuzz recorded (a robot, parameters, a reset and every step's
    command, derivative and measurement) where the steer jerk limit was exceeded in
    fallbacks (a measurement timeout, a dropped wheel while unwinding) and a wheel measured
    beyond a stop stayed there: replayed on both backends, no step exceeds a rate,
    acceleration, jerk or drive limit, an angle beyond a stop is flagged, and the backends
    agree bit for bit."""
    rec = json.loads(record.read_text())
    fields = decode(rec["model"])
    fields["hip_positions"] = [tuple(h) for h in fields["hip_positions"]]
    model = swmr.RobotModel(**fields)
    params = swmr.ControllerParams.from_dict(decode(rec["params"]))
    inputs = decode(rec["inputs"])
    dt, vmax, amax = params.dt, model.steer_rate_max, model.steer_accel_max
    lim = enforced_limits(model, dt, params.limits)
    jmax = lim.steer_jerk_max
    runs = {}
    for backend in ("python", "native") if swmr.core.native.available() else ("python",):
        ctrl = swmr.Controller.on_backend(backend, model, params)
        ctrl.reset(decode(rec["reset"]) if rec.get("reset") is not None else None)
        r1 = r2 = d1 = None
        over, flags, lines = [], swmr.Status(0), []
        for k, (cmd, acc, meas) in enumerate(inputs):
            out = ctrl.step(cmd, acc, swmr.JointState(**meas) if isinstance(meas, dict) else meas)
            lines.append(repr((out, ctrl.state)))
            flags |= out.status
            for i, r in enumerate(out.steer_rates):
                if abs(r) > vmax * (1 + 1e-9):
                    over.append((k, i, "rate"))
                if r1 is not None and abs(r - r1[i]) / dt > amax * (1 + 1e-9):
                    over.append((k, i, "accel"))
                if r2 is not None and math.isfinite(jmax) and abs(r - 2 * r1[i] + r2[i]) / dt**2 > jmax * (1 + 1e-9):
                    over.append((k, i, "jerk"))
                b = out.steer_angles[i]
                if lim.stops is not None and not model.steer_angle_min <= b <= model.steer_angle_max:
                    if BEYOND not in out.status:
                        over.append((k, i, "angle"))
                if lim.drive_limited:
                    d = out.drive_rates[i]
                    if abs(d) > model.drive_rate_max * (1 + 1e-12) or (
                            d1 is not None and abs(d - d1[i]) / dt > model.drive_accel_max * (1 + 1e-9)):
                        over.append((k, i, "drive"))
            r2, r1, d1 = r1, out.steer_rates, out.drive_rates
        assert over == [], (backend, over[:5])
        assert swmr.Status.STEER_LIMITED in flags  # the sequence does reach a dead end
        runs[backend] = lines
    if "native" in runs:
        first = next((k for k, (a, b) in enumerate(zip(runs["python"], runs["native"])) if a != b), None)
        assert first is None
    if "range" in record.stem:
        assert BEYOND in flags


# ----- the steer limits as objects (SteerLimit.interval / .braking) ---------------------------
def test_rate_accel_limit_is_eq12_intersected():
    lim = RateAccelLimit(2.0, 25.0, DT)
    assert lim.interval(0.3, 1.9, 7.0, -math.inf, math.inf) == eq12_rate_interval(1.9, 2.0, 25.0, DT)
    assert lim.interval(0.3, 0.0, 0.0, -0.1, 0.2) == (-0.1, 0.2)  # within eq. (12)'s +-0.625
    assert lim.interval(0.3, 0.0, 0.0, 0.5, 3.0) == (0.5, 0.625)
    assert lim.braking(0.3, 5.0, 0.0, -math.inf, math.inf) == (1.375, 2.0, False)
    assert not RateAccelLimit.uses_anchor


def test_jerk_limit_is_the_jerk_interval_of_the_clamped_rate():
    lim = JerkLimit(2.0, 25.0, 100.0, DT)
    lo, hi = lim.interval(0.0, 0.0, 0.0, -math.inf, math.inf)
    assert (lo, hi) == jerk_rate_interval(0.0, 0.0, 2.0, 25.0, 100.0, DT)
    assert hi == pytest.approx(100.0 * DT * DT) and lo == pytest.approx(-hi)
    # the previous command is clamped to +-v_max first (as eq. 12 does)
    assert lim.interval(0.0, 3.0, 0.0, -9.0, 9.0) == jerk_rate_interval(2.0, 0.0, 2.0, 25.0, 100.0, DT)
    assert lim.interval(0.0, 0.0, 0.0, 0.01, 1.0) == (0.01, hi)
    assert lim.interval(0.0, 0.0, 0.0, 0.01, 0.02) == (0.01, 0.02)
    planned = JerkLimit(2.0, 25.0, 100.0, DT, plan_jerk=10.0)
    assert planned.interval(0.0, 1.9, 2.0, -9.0, 9.0) == jerk_rate_interval(1.9, 2.0, 2.0, 25.0, 100.0, DT, 10.0)
    assert not JerkLimit.uses_anchor


def test_jerk_limit_braking_keeps_the_jerk_box_or_the_nearest_rate():
    lim = JerkLimit(2.0, 25.0, 100.0, DT)
    step = 100.0 * DT * DT  # the jerk box's half-width around r_prev + t_s a_prev
    # where the jerk interval meets [lo, hi]: that intersection, as the interval
    assert lim.braking(0.0, 0.0, 0.0, -1.0, 1.0) == (*lim.interval(0.0, 0.0, 0.0, -1.0, 1.0), False)
    # no viable jerk command (too fast toward v_max to ramp down), [lo, hi] meets the box:
    # the box within [lo, hi]
    jlo, jhi = lim.interval(0.0, 1.9, 20.0, -1.0, 2.35)
    assert jlo > jhi
    lo, hi, stop = lim.braking(0.0, 1.9, 20.0, -1.0, 2.35)
    box = (1.9 + DT * 20.0 - step, 1.9 + DT * 20.0 + step)
    assert not stop and (lo, hi) == (box[0], 2.35)
    # [lo, hi] entirely below the box: its top (the rate and acceleration limits come first)
    assert lim.braking(0.0, 0.0, 20.0, -0.5, 0.1) == (0.1, 0.1, False)
    # ... by round-off only: the box's edge (the jerk kept, the rate limit met to round-off)
    edge = 0.0 + DT * 20.0 - step
    assert lim.braking(0.0, 0.0, 20.0, -0.5, edge * (1 - 1e-14)) == (edge, edge, False)


def test_range_limit_keeps_the_stops_while_braking():
    lim = RangeLimit(-1.0, 1.0, 2.0, 25.0, math.inf, DT)
    lo, hi = lim.interval(0.95, 1.0, 0.0, 0.375, 1.625)
    assert (lo, hi) == range_rate_interval(0.95, 1.0, 0.375, 1.625, (-1.0, 1.0),
                                           SteerJoint(2.0, 25.0, math.inf, DT))
    assert lo == 0.375 and hi < 1.625
    assert 0.95 + DT * hi + braking_travel(hi, (hi - 1.0) / DT, 25.0, math.inf, DT) <= 1.0 + TOL
    assert lim.interval(0.0, 0.0, 0.0, -0.1, 0.1) == (-0.1, 0.1)  # far from both stops
    assert lim.braking(0.0, 0.0, 0.0, -0.1, 0.1) == (-0.1, 0.1, False)
    assert RangeLimit.uses_anchor


def test_range_limit_braking_steers_a_wheel_beyond_a_stop_back():
    lim = RangeLimit(-1.0, 1.0, 2.0, 25.0, math.inf, DT)
    lo, hi = eq12_rate_interval(0.0, 2.0, 25.0, DT)
    assert lim.interval(1.5, 0.0, 0.0, lo, hi)[0] > lim.interval(1.5, 0.0, 0.0, lo, hi)[1]
    r, r2, stop = lim.braking(1.5, 0.0, 0.0, lo, hi)
    assert stop and r == r2 == approach_rate(1.0 - 1.5, 0.0, lo, hi, 25.0, math.inf, DT)
    assert lo <= r < 0.0  # back toward the inside, within eq. (12)
    r, _, stop = lim.braking(-1.5, 0.0, 0.0, lo, hi)  # beyond the lower stop: upward
    assert stop and 0.0 < r <= hi


def test_braking_rate_is_the_rate_nearest_zero_unless_a_limit_leaves_none():
    limits = steer_limits_of(2.0, 25.0, DT, angle_min=-1.0, angle_max=1.0)
    assert braking_rate(limits, 0.0, 1.0, 0.0) == (0.375, False)  # eq. (12)'s hardest braking
    assert braking_rate(limits, 0.0, -0.2, 0.0) == (0.0, False)
    r, stop = braking_rate(limits, 1.5, 0.0, 0.0)
    assert stop and r == limits[1].braking(1.5, 0.0, 0.0, -0.625, 0.625)[0]


def _with_limits(model, **fields):
    return dataclasses.replace(model, **fields)


@pytest.mark.parametrize("params, model_fields, want", [
    (swmr.ControllerParams(), {}, [RateAccelLimit]),  # the paper: eq. (12) only
    (swmr.ControllerParams(), dict(steer_angle_min=-3.0, steer_angle_max=3.0),
     [RateAccelLimit, RangeLimit]),  # SteerRange() is in the default limits
    (swmr.ControllerParams(limits=()), dict(steer_angle_max=3.0), [RateAccelLimit]),
    (swmr.ControllerParams.robust(), {}, [RateAccelLimit, JerkLimit]),
    (swmr.ControllerParams.robust(), dict(steer_angle_min=-3.0),
     [RateAccelLimit, JerkLimit, RangeLimit]),
    (swmr.ControllerParams.robust(), dict(steer_jerk_max=math.inf), [RateAccelLimit]),
    (swmr.ControllerParams.robust(limits=(SteerRange(), DriveLimits())),
     dict(steer_angle_max=3.0), [RateAccelLimit, RangeLimit]),
])
def test_the_active_steer_limits_follow_model_and_params(mpo700, params, model_fields, want):
    model = _with_limits(mpo700, **model_fields)
    lim = enforced_limits(model, params.dt, params.limits)
    limits = lim.steer
    assert [type(piece) for piece in limits] == want
    vmax, amax, dt = model.steer_rate_max, model.steer_accel_max, params.dt
    assert limits[0] == RateAccelLimit(vmax, amax, dt)
    jerk = model.steer_jerk_max if JerkLimit in want else math.inf
    ranged = RangeLimit in want
    share = next((c.plan_share for c in params.limits if isinstance(c, SteerJerk)), 1.0)
    for piece in limits[1:]:
        if isinstance(piece, JerkLimit):
            plan = None if ranged else share * jerk  # planned only without stops
            assert piece == JerkLimit(vmax, amax, jerk, dt, plan)
        else:
            assert piece == RangeLimit(model.steer_angle_min, model.steer_angle_max, vmax, amax, jerk, dt)
    assert lim.steer_jerk_max == jerk
    assert lim.steer_narrowed == (len(want) > 1) and (lim.stops is not None) == ranged
    drive = any(isinstance(c, DriveLimits) for c in params.limits)
    assert lim.drive_limited == (drive and math.isfinite(model.drive_rate_max))
    assert lim.stop_decel == (swmr.core.limits.stop_deceleration(model) if drive else 0.0)


def test_limits_are_components_with_their_own_parameters():
    """Each limit validates its own parameters (the error names the class, the field and its
    range), reads back from plain data by its kind, and is given once; a grip limit without the
    projective ICR (where it has an effect) is refused."""
    with pytest.raises(swmr.ConfigError, match=r"SteerJerk.plan_share = 0.0: out of range \(valid range: \[0.01, 1\]\)"):
        SteerJerk(plan_share=0.0)
    with pytest.raises(swmr.ConfigError, match=r"Grip.accel_max = -1.0 m/s\^2: out of range"):
        Grip(accel_max=-1.0)
    assert swmr.core.limits.Limit.from_dict({"kind": "steer_jerk", "plan_share": 0.5}) == SteerJerk(0.5)
    with pytest.raises(swmr.ConfigError, match="did you mean 'steer_jerk'"):
        swmr.core.limits.Limit.from_dict({"kind": "steer_jerks"})
    with pytest.raises(swmr.ConfigError, match="did you mean 'plan_share'"):
        swmr.core.limits.Limit.from_dict({"kind": "steer_jerk", "plan_shares": 0.5})
    with pytest.raises(swmr.ConfigError, match="given twice"):
        swmr.ControllerParams(limits=(SteerRange(), SteerRange()))
    with pytest.raises(swmr.ConfigError, match="is not a limit"):
        swmr.ControllerParams(limits=("steer_range",))
    with pytest.raises(swmr.ConfigError, match='Grip limit has no effect without icr_space = "projective"'):
        swmr.ControllerParams(limits=(Grip(),))
    robust = swmr.ControllerParams.robust()
    assert robust.limits == (SteerJerk(plan_share=0.1), SteerRange(), DriveLimits())
    assert swmr.ControllerParams.from_dict(robust.to_dict()) == robust


def test_a_new_steer_limit_plugs_in_through_the_interface():
    """A limit written outside the module (a symmetric cap |r| <= c) narrows the intervals
    and is braked within by the same steer_rate_bounds, through interval() alone."""

    @dataclasses.dataclass(frozen=True)
    class Cap(SteerLimit):
        cap: float

        def interval(self, anchor, prev_rate, prev_accel, lo, hi):
            return max(lo, -self.cap), min(hi, self.cap)

    limits = (RateAccelLimit(2.0, 25.0, DT), Cap(0.3))
    b = steer_rate_bounds([0.0, 0.0], [0.0, 0.4], [], limits)
    assert b.lo == [-0.3, eq12_rate_interval(0.4, 2.0, 25.0, DT)[0]] and b.hi == [0.3, 0.3]
    assert not b.dead_end
    # eq. (12) leaves [1.375, 2], the cap none of it: braking keeps eq. (12) (it comes first)
    b = steer_rate_bounds([0.0], [2.0], [], limits)
    assert b.dead_end and b.lo == b.hi == [1.375] and not b.beyond_stop


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_nan_previous_rate_set_from_outside_brakes(mpo700, backend):
    """A state corrupted from outside (a previous steer rate of NaN) leaves eq. (12) no rate:
    a dead end, braked at the rate nearest 0, on both backends."""
    c = swmr.Controller.on_backend(backend, mpo700, swmr.ControllerParams())
    c.reset()
    c.state = dataclasses.replace(c.state, steer_rates=(math.nan, 0.0, 0.0, 0.0))
    out = c.step((0.3, 0.0, 0.2), None, swmr.JointState([0.0] * 4))
    assert out.steer_rates[0] == 0.0 and all(map(math.isfinite, out.steer_rates))
    assert swmr.Status.STEER_LIMITED in out.status
    assert all(abs(r) <= mpo700.steer_accel_max * 0.025 + TOL for r in out.steer_rates[1:])


def test_the_jerk_box_starts_from_a_rate_beyond_its_limit_by_round_off():
    """Recorded by the wide fuzz (seed 707, sequence 3272; dt = 1e-4, J = 1.07e7 rad/s^3): a
    dead end kept the jerk and met v_max = 1000 rad/s to round-off (1000.0000000001648); the
    next jerk box must start from that rate, not from v_max, or the jerk limit breaks by that
    round-off / t_s^2 (1.5e-9 relative)."""
    lim = JerkLimit(rate_max=1000.0, accel_max=352563.29234942247, jerk_max=10711968.855108887, dt=1e-4)
    prev_rate, prev_accel = 1000.0000000001648, 257.8824961437931
    lo, hi = lim.interval(0.0, prev_rate, prev_accel, -math.inf, math.inf)
    step = lim.jerk_max * lim.dt
    assert (lo - prev_rate) / lim.dt - prev_accel >= -step * (1 + 1e-12)
    assert hi <= 1000.0 * (1 + 1e-12)
    # a rate beyond the limit by more than round-off (not ours) is still brought back to it
    lo, hi = lim.interval(0.0, 1000.5, 0.0, -math.inf, math.inf)
    assert hi <= 1000.0 * (1 + 1e-12)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_limit_added_as_one_class_holds_on_both_backends(mpo700, backend):
    """SteerRateCap (the example limit: one class in swmr.core.limits, one in the compiled
    core) caps every steer rate below the model's, through the generic steer-interval piece;
    a wheel already turning faster brakes to the cap within eq. (12); the backends agree."""
    from swmr.core.limits import SteerRateCap

    cap = 0.5
    params = swmr.ControllerParams.robust(limits=(*swmr.ControllerParams.robust().limits,
                                                  SteerRateCap(rate_max=cap)))
    free = swmr.Controller.on_backend(backend, mpo700, swmr.ControllerParams.robust())
    ctrl = swmr.Controller.on_backend(backend, mpo700, params)
    fastest, fastest_free = 0.0, 0.0
    for c in (free, ctrl):
        c.reset([0.0] * 4)
    for k in range(240):
        cmd = (0.0, 0.5, 0.0) if k < 120 else (0.4, 0.0, 0.8)
        fastest = max(fastest, max(abs(r) for r in ctrl.step(cmd).steer_rates))
        fastest_free = max(fastest_free, max(abs(r) for r in free.step(cmd).steer_rates))
    assert fastest <= cap * (1 + 1e-12) and fastest_free > 2 * cap  # the cap made the difference
    # a wheel turning at 2 rad/s brakes down to the cap at the acceleration limit
    ctrl.reset([0.0] * 4)
    ctrl.state = dataclasses.replace(ctrl.state, steer_rates=(2.0, 0.0, 0.0, 0.0))
    out = ctrl.step((0.1, 0.0, 0.0))
    assert out.steer_rates[0] == pytest.approx(2.0 - mpo700.steer_accel_max * params.dt)
    assert SteerRateCap(0.5).to_dict() == {"kind": "steer_rate_cap", "rate_max": 0.5}
    with pytest.raises(swmr.ConfigError, match=r"SteerRateCap.rate_max = 0.0 rad/s: out of range"):
        SteerRateCap(rate_max=0.0)


def test_a_record_with_the_former_switches_converts_to_limits():
    """tools/convert_record.py: a recorded configuration with the settings that are now
    limits (and the removed translation pair, and a setting without effect) loads as the
    same controller."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "convert_record", Path(__file__).resolve().parents[1] / "tools" / "convert_record.py")
    conv = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(conv)
    old = {"dt": 0.01, "enforce_drive_limits": True, "enforce_steer_jerk": True,
           "enforce_steer_range": True, "jerk_plan_share": 0.3, "contact_accel_max": "inf",
           "exact_translation": True, "translation_handover": True, "settle_own_hip": True}
    new = conv.convert({"params": old})["params"]
    params = swmr.ControllerParams.from_dict(decode(new))
    assert params.limits == (SteerJerk(plan_share=0.3), SteerRange(), DriveLimits())
    assert params.translation == "handover" and not params.settle_own_hip and params.dt == 0.01


def test_a_limit_written_in_python_only_runs_on_the_python_step(mpo700):
    """A Limit subclass without a compiled class: the controller runs the Python step (never
    the core without the limit), the limit holds, and the native backend refuses it, naming it."""
    import dataclasses as dc
    from typing import ClassVar

    from swmr.core.limits import Limit, SteerLimit

    @dc.dataclass(frozen=True)
    class HalfRate(Limit, SteerLimit):
        kind: ClassVar[str] = "test_half_rate"

        def steer(self, model, dt, context):
            return self

        def interval(self, anchor, prev_rate, prev_accel, lo, hi):
            return max(lo, -1.0), min(hi, 1.0)

    try:
        params = swmr.ControllerParams(limits=(SteerRange(), HalfRate()))
        ctrl = swmr.Controller(mpo700, params)
        assert ctrl.backend == "python"
        ctrl.reset([0.0] * 4)
        rates = [r for k in range(80) for r in ctrl.step((0.0, 0.5, 0.0) if k < 40 else (0.4, 0.0, 0.6)).steer_rates]
        assert max(abs(r) for r in rates) <= 1.0 and max(abs(r) for r in rates) > 0.9
        if swmr.native_available():
            with pytest.raises(swmr.SwmrError, match="HalfRate .limit kind 'test_half_rate'."):
                swmr.Controller.on_backend("native", mpo700, params)
    finally:
        Limit.KINDS.pop("test_half_rate", None)


def test_the_replay_tool_replays_a_recorded_sequence_within_every_limit():
    """tools/replay_record.py (the former-settings records converted, both backends): the
    recorded jerk sequence stays within every limit and the backends agree."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "replay_record", Path(__file__).resolve().parents[1] / "tools" / "replay_record.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    record = json.loads(RECORDS[0].read_text())
    over, _, lines = tool.replay(record, "python")
    assert over == [] and len(lines) == len(record["inputs"])
    if swmr.native_available():
        assert tool.replay(record, "native")[2] == lines
