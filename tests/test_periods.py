"""Issue 14: control at every period a real robot uses (1-25 ms).

Unit tests of :mod:`swmr.core.braking` and :func:`swmr.core.icr.least_squares_icr`, the new
``ControllerParams`` fields, and closed-loop invariants at 2 ms and 10 ms (ideal plant).
``benchmarks/periods.py`` prints the full table (1-25 ms, ideal and lag plants).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import swmr
from swmr.core.braking import (
    angles_toward,
    approach_rate,
    stop_distance,
    translation_offsets,
    translation_projection_angles,
    wheels_nearly_parallel,
)
from swmr.core.icr import current_icr, is_exact_translation, is_pure_translation, least_squares_icr
from swmr.core.kinematics import project_to_null_space
from swmr.core.limits import DriveLimits, SteerJerk, SteerRange, eq12_rate_interval, jerk_rate_interval
from swmr.simulation.metrics import JUMP_MIN, steer_accelerations

PERIODS = (0.001, 0.002, 0.005, 0.01, 0.025)
HIPS = swmr.robots.mpo700().hip_positions


def _profile(delta, dt, vmax, amax, jmax, steps):
    """Drive one joint from rest toward ``delta`` with approach_rate inside the eq. (12) /
    jerk interval, as the controller does; returns the angles and rates."""
    angle, rate, accel = 0.0, 0.0, 0.0
    angles, rates = [], []
    for _ in range(steps):
        lo, hi = eq12_rate_interval(rate, vmax, amax, dt)
        if math.isfinite(jmax):
            jl, jh = jerk_rate_interval(rate, accel, vmax, amax, jmax, dt)
            lo, hi = max(lo, jl), min(hi, jh)
        r = approach_rate(delta - angle, rate, lo, hi, amax, jmax, dt)
        accel, rate = (r - rate) / dt, r
        angle += dt * r
        angles.append(angle)
        rates.append(r)
    return np.array(angles), np.array(rates)


@settings(max_examples=25)
@given(
    delta=st.floats(-3.0, 3.0).filter(lambda d: abs(d) > 1e-3),
    dt=st.sampled_from(PERIODS),
    jerk=st.sampled_from((math.inf, 1000.0, 300.0)),
)
def test_approach_rate_reaches_the_target_without_overshoot(delta, dt, jerk):
    vmax, amax = 2.0, 25.0
    angles, rates = _profile(delta, dt, vmax, amax, jerk, int(round(2.5 / dt)))
    # Never past the target, and at rest on it at the end (within round-off).
    assert np.all(np.sign(delta) * (angles - delta) <= 1e-9)
    assert abs(angles[-1] - delta) < 1e-9 and abs(rates[-1]) < 1e-9
    acc = steer_accelerations(rates[:, None], dt)
    assert np.all(np.abs(rates) <= vmax + 1e-9)
    assert np.all(np.abs(acc) <= amax + 1e-9)
    if math.isfinite(jerk):
        assert np.all(np.abs(steer_accelerations(acc, dt)) <= jerk * (1 + 1e-9) + 1e-6)


def test_approach_rate_time_does_not_depend_on_the_period():
    # 99.9 % of a 0.3 rad turn under 2 rad/s, 25 rad/s^2, 1000 rad/s^3: 0.25-0.40 s at every
    # period (the one-step rate clamped to the interval never stops: it overshoots and cycles).
    times = []
    for dt in PERIODS:
        angles, _ = _profile(0.3, dt, 2.0, 25.0, 1000.0, int(round(1.0 / dt)))
        times.append(dt * int(np.argmax(np.abs(angles - 0.3) < 3e-4)))
    assert max(times) - min(times) < 0.16 and max(times) < 0.41


def test_approach_rate_brakes_when_it_cannot_stop():
    dt, amax = 0.01, 25.0
    # Moving at 2 rad/s, 0.02 rad to go: no rate can stop in time -> the hardest braking.
    assert approach_rate(0.02, 2.0, 1.75, 2.0, amax, math.inf, dt) == 1.75
    assert approach_rate(-0.02, -2.0, -2.0, -1.75, amax, math.inf, dt) == -1.75
    # Far target at rest: accelerate fully (the interval's top), and the mirror image.
    assert approach_rate(1.0, 0.0, -0.25, 0.25, amax, math.inf, dt) == 0.25
    assert approach_rate(-1.0, 0.0, -0.25, 0.25, amax, math.inf, dt) == -0.25


def test_stop_distance_closed_forms():
    assert stop_distance(-1.0, 0.0, 25.0, 1000.0) == 0.0
    assert stop_distance(2.0, 0.0, 25.0, math.inf) == pytest.approx(4.0 / 50.0)
    # Symmetric jerk-limited stop from (v, 0) below a_max: v sqrt(v / J).
    v, j = 0.1, 1000.0
    assert stop_distance(v, 0.0, 25.0, j) == pytest.approx(v * math.sqrt(v / j), rel=1e-12)
    # With a hold at a_max it lies between the acceleration-limited stop and that plus the ramps.
    d = stop_distance(2.0, 0.0, 25.0, j)
    assert 4.0 / 50.0 < d < 4.0 / 50.0 + 2.0 * 25.0 / j
    # An acceleration toward the target lengthens the stop; one away from it shortens it.
    assert stop_distance(1.0, 10.0, 25.0, j) > stop_distance(1.0, 0.0, 25.0, j) > stop_distance(1.0, -10.0, 25.0, j)


def test_jerk_interval_planned_at_full_jerk_is_the_limits_one():
    for r, a in ((0.0, 0.0), (1.9, 10.0), (-1.95, -8.0), (1.996, 5.79)):
        assert jerk_rate_interval(r, a, 2.0, 25.0, 1000.0, 0.002, 1000.0) == jerk_rate_interval(
            r, a, 2.0, 25.0, 1000.0, 0.002
        )


def test_jerk_interval_planned_keeps_room_to_ease_off_at_the_planned_jerk():
    # Accelerating as hard as allowed toward v_max, then easing off at the planned jerk only:
    # the rate never exceeds v_max and each step stays in the interval.
    dt, vmax, amax, jmax, jp = 0.002, 2.0, 25.0, 1000.0, 100.0
    r = a = 0.0
    peak = 0.0
    for _ in range(2000):
        lo, hi = jerk_rate_interval(r, a, vmax, amax, jmax, dt, jp)
        assert lo <= hi + 1e-12
        a, r = (hi - r) / dt, hi
        peak = max(peak, r)
    assert peak <= vmax + 1e-12 and r == pytest.approx(vmax, abs=1e-6)
    lo_full, hi_full = jerk_rate_interval(1.5, 20.0, vmax, amax, jmax, dt)
    lo_p, hi_p = jerk_rate_interval(1.5, 20.0, vmax, amax, jmax, dt, jp)
    assert hi_p < hi_full  # eases off earlier than at the last sample at full jerk


def test_least_squares_icr_is_eq9_for_concurrent_lines_and_nearest_otherwise():
    p = (0.6, -0.9)
    angles = [math.atan2(p[1] - hy, p[0] - hx) - 0.5 * math.pi for hx, hy in HIPS]
    q = least_squares_icr(HIPS, angles, 0.005, 10.0)
    assert q == pytest.approx(p, abs=1e-12)
    assert q == pytest.approx(current_icr(HIPS, angles, 0.005, 10.0), abs=1e-12)
    # Parallel wheels: eq. (9)'s far branch.
    par = [0.3] * 4
    assert least_squares_icr(HIPS, par, 0.005, 10.0) == current_icr(HIPS, par, 0.005, 10.0)
    # Non-concurrent lines: the sum of squared distances is minimal at the point.
    bent = [b + e for b, e in zip(angles, (0.01, -0.02, 0.015, 0.0))]
    q = least_squares_icr(HIPS, bent, 0.005, 10.0)

    def cost(x, y):
        return sum((math.cos(b) * (x - hx) + math.sin(b) * (y - hy)) ** 2 for (hx, hy), b in zip(HIPS, bent))

    for dx, dy in ((1e-4, 0), (-1e-4, 0), (0, 1e-4), (0, -1e-4)):
        assert cost(*q) < cost(q[0] + dx, q[1] + dy)


def test_projection_on_the_lines_toward_an_icr_keeps_rotation_about_it():
    icr = (0.7, 1.3)
    anchor = [0.1, -0.2, 0.3, 3.5]
    angles = angles_toward(HIPS, anchor, icr)
    for a, b in zip(anchor, angles):
        assert abs(b - a) <= 0.5 * math.pi + 1e-12  # eq. (14): the nearest line
    w = 0.4
    twist = (w * icr[1], -w * icr[0], w)  # ICR = (-vy, vx)/w
    rows = swmr.core.kinematics.constraint_matrix(swmr.robots.mpo700(), angles)
    assert max(abs(sum(a * b for a, b in zip(r, twist))) for r in rows) < 1e-12
    assert project_to_null_space(rows, twist, 1e-3) == pytest.approx(twist, abs=1e-9)


def test_exact_translation_engages_on_the_wheels_spread():
    cmd = (0.2, 0.1, 0.0)
    des = swmr.core.icr.desired_icr(cmd, 10.0, 1e-9, "norm")
    heading = [b + o for b, o in zip([0.0] * 4, translation_offsets([0.0] * 4, des))]
    assert wheels_nearly_parallel(HIPS, heading, des, 10.0)
    # All wheels 0.2 rad off the heading together: still parallel, the common turn is steered.
    assert wheels_nearly_parallel(HIPS, [h + 0.2 for h in heading], des, 10.0)
    # Spread beyond twice that of wheels concurrent at R_inf: not yet.
    spread = [h + d for h, d in zip(heading, (0.0, 0.2, -0.1, 0.05))]
    assert not wheels_nearly_parallel(HIPS, spread, des, 10.0)
    assert is_pure_translation(cmd) and not is_pure_translation((0.2, 0.1, 0.1))
    # Without the wheels: the R_inf test of the exact_translation mode.
    assert is_exact_translation(cmd, (0.0, 9.995), 10.0) and not is_exact_translation(cmd, (0.0, 9.0), 10.0)
    par = translation_projection_angles([h + d for h, d in zip(heading, (0.02, -0.01, 0.0, 0.01))], des)
    assert max(par) - min(par) < 1e-12  # parallel lines at the mean heading


def test_new_fields_are_off_by_default_and_validated():
    p = swmr.ControllerParams()
    assert not (p.steer_braking or p.icr_least_squares or p.steer_resync)
    assert not (p.odometry_reference_rates or p.settle_own_hip) and p.translation == "saturated"
    r = swmr.ControllerParams.robust()
    assert r.steer_braking and r.steer_resync and r.limits[0] == SteerJerk(plan_share=0.1)
    # the projective ICR makes the translation choice obsolete: it stays saturated in robust()
    assert r.icr_space == "projective" and r.translation == "saturated"
    with pytest.raises(swmr.ConfigError, match=r"plan_share = 0.0: out of range \(valid range: \[0.01, 1\]\)"):
        SteerJerk(plan_share=0.0)
    with pytest.raises(swmr.ConfigError, match="plan_share = 1.5"):
        SteerJerk(plan_share=1.5)
    with pytest.raises(swmr.ConfigError, match="steer_resync"):
        swmr.ControllerParams(steer_resync="yes")


def test_a_rate_limit_reached_exactly_does_not_trigger_hard_braking():
    # At 5 ms, wheel 1 reaches v_max at t = 0.195 s with its jerk-limited interval
    # [2.000000000000001, 2.0]: round-off declared it empty, the fallback braked at -25 rad/s^2
    # (a jerk of -6159 rad/s^3).
    model = swmr.robots.mpo700()
    params = swmr.ControllerParams.robust(dt=0.005, limits=(SteerJerk(plan_share=1.0), SteerRange(), DriveLimits()))
    log = swmr.simulate(model, swmr.BenchmarkTrajectory(model), params=params, duration=0.4)
    m = swmr.compute_metrics(log, model)
    assert m["steer_jerk_violations"] == 0
    assert m["steer_jerk_max"] <= model.steer_jerk_max + 1e-9


@pytest.mark.parametrize("dt", [0.002, 0.01])
def test_robust_settles_without_excursion_or_freeze_at_short_periods(dt):
    model = swmr.robots.mpo700()
    log = swmr.simulate(
        model, swmr.BenchmarkTrajectory(model), params=swmr.ControllerParams.robust(dt=dt)
    )
    m = swmr.compute_metrics(log, model)
    for key in (
        "steer_rate_violations",
        "steer_accel_violations",
        "steer_jerk_violations",
        "drive_rate_violations",
        "drive_accel_violations",
        "nan_count",
    ):
        assert m[key] == 0, key
    jumps = [g for g in m["segments"] if (g["command_jump"] or 0.0) >= JUMP_MIN]
    assert len(jumps) == 13
    assert all(g["settle_time"] is not None for g in jumps)  # every jump below 10 %
    assert max(g["rebound"] for g in jumps) <= 0.25  # and never back above 25 %
    assert m["frozen_fraction"] == 0.0
    assert m["status_counts"]["RELAXED"] <= 0.001 * m["steps"]
    assert m["settle_time_sum"] <= 0.6 * 16.45 * 1.15  # the paper's 25 ms sum is 16.45 s


class _Held:
    """One command held from t = 0 (a jump from rest)."""

    def __init__(self, twist):
        self.twist = tuple(twist)
        self.duration = 2.5
        self.segment_starts = (0.0,)

    def __call__(self, t):
        return self.twist, (0.0, 0.0, 0.0)


@settings(max_examples=12)
@given(
    kind=st.sampled_from(("about_point", "translation", "about_hip")),
    a=st.floats(-math.pi, math.pi),
    r=st.floats(0.3, 3.0),
    w=st.floats(0.2, 0.6),
    dt=st.sampled_from((0.005, 0.01, 0.025)),
)
def test_error_of_a_held_command_never_grows_after_settling(kind, a, r, w, dt):
    model = swmr.robots.mpo700()
    if kind == "about_point":  # rotation about an ICR r from the centre, within the drives
        px, py = r * math.cos(a), r * math.sin(a)
        w = min(w, 0.5 / r)  # |v| <= 0.5 m/s (the drive limit scales faster commands down)
        twist = (w * py, -w * px, w)
    elif kind == "translation":
        twist = (0.3 * math.cos(a), 0.3 * math.sin(a), 0.0)
    else:
        hx, hy = model.hip_positions[int((a + math.pi) / (2 * math.pi) * 3.999)]
        twist = (w * hy, -w * hx, w)
    log = swmr.simulate(model, _Held(twist), params=swmr.ControllerParams.robust(dt=dt))
    err = np.linalg.norm(log["twist_des"] - log["twist_ref"], axis=1)
    jump = float(np.linalg.norm(twist))
    below = np.nonzero(err < 0.1 * jump)[0]
    assert below.size, "never settled"
    after = err[below[0]:]
    assert after.max() <= 0.25 * jump


def test_a_wheel_driven_at_its_stop_never_dead_ends_with_the_planned_jerk():
    """Full speed toward a steer stop with the jerk limit planned at 10 % (robust()): the stop's
    viability brakes at the full jerk, so the planned ramp-down must not apply to wheels with
    stops (with it this drive reached a state with no viable command after 18 steps, and the
    fallback braked beyond the jerk limit: a fuzz finding)."""
    from swmr.core.limits import JerkLimit, enforced_limits, steer_rate_bounds

    vmax, amax, jerk, dt, top = 4.3916, 58.383, 2335.33, 0.025, 1.5 * math.pi
    model = dataclasses.replace(swmr.robots.mpo700(), steer_rate_max=vmax, steer_accel_max=amax,
                                steer_jerk_max=jerk, steer_angle_min=-math.pi, steer_angle_max=top)
    params = swmr.ControllerParams.robust(dt=dt)
    assert params.limits[0] == SteerJerk(plan_share=0.1)
    limits = enforced_limits(model, dt, params.limits).steer
    jerk_limit = next(lim for lim in limits if isinstance(lim, JerkLimit))
    assert jerk_limit.plan_jerk is None  # not planned: the wheel has stops
    angle, rate, accel = 3.0, 0.0, 0.0
    for _ in range(400):
        b = steer_rate_bounds([angle], [rate], [accel], limits, accept_roundoff=True)
        assert not b.dead_end
        r = b.hi[0]  # as fast toward the stop as allowed
        assert abs((r - rate) / dt - accel) <= jerk * dt * (1 + 1e-9) + 1e-6
        accel, rate, angle = (r - rate) / dt, r, angle + dt * r
        assert angle <= top + 1e-9
    assert abs(rate) < 1e-6 and angle == pytest.approx(top, abs=1e-6)  # at rest, at the stop
