"""Direct tests of the control step's stages (one function per stage of Fig. 2): canonical
cases, finite differences, and seeded properties. The step itself is tested elsewhere; these
check that each stage does what its docstring and equation say, on its own."""

import math
import random

import pytest

import swmr
from swmr.core import guards, icr, kinematics, limits, wedges
from swmr.core.geometry import pi_turns, reduce_mod_pi
from swmr.core.types import Status

ZERO = (0.0, 0.0, 0.0)


# ----- guards ---------------------------------------------------------------------------
def _command(twist, acc=ZERO, last=ZERO, age=0.0, timeout=0.5, vmax=math.inf, wmax=math.inf):
    state = swmr.ControllerState(steer_angles=(0.0,) * 4, steer_rates=(0.0,) * 4, last_command=last,
                                 command_age=age)
    params = swmr.ControllerParams(dt=0.025, command_timeout=timeout, linear_speed_max=vmax,
                                   angular_speed_max=wmax)
    return guards.check_command(twist, acc, state, params)


def test_check_command_accepts_a_plain_command():
    c = _command((0.2, -0.1, 0.3), (1.0, 0.0, 0.0))
    assert c == guards.CommandCheck((0.2, -0.1, 0.3), (1.0, 0.0, 0.0), (0.2, -0.1, 0.3), 0.0,
                                    Status(0))


@pytest.mark.parametrize("bad", [(math.nan, 0, 0), (0, math.inf, 0), (1, 2), "abc", object(), (1, 2, "x")])
def test_check_command_rejects_malformed_commands(bad):
    c = _command(bad, last=(1.0, 0.0, 0.0))
    assert c.status == Status.COMMAND_REJECTED and c.twist == ZERO and c.accepted == ZERO


def test_check_command_holds_then_times_out():
    held = _command(None, last=(0.3, 0.0, 0.0), age=0.4)
    assert held.twist == (0.3, 0.0, 0.0) and held.twist_acc == ZERO and held.status == Status.COMMAND_HELD
    assert held.age == pytest.approx(0.425)
    stale = _command(None, last=(0.3, 0.0, 0.0), age=0.49)
    assert stale.status == Status.COMMAND_STALE and stale.twist == ZERO and stale.age > 0.5


def test_check_command_saturation_scales_uniformly():
    c = _command((3.0, 4.0, 1.0), (1.0, 1.0, 1.0), vmax=1.0)
    assert c.status == Status.COMMAND_SATURATED
    assert math.hypot(c.twist[0], c.twist[1]) == pytest.approx(1.0)
    assert icr.icr_of_twist(c.twist) == pytest.approx(icr.icr_of_twist((3.0, 4.0, 1.0)))
    assert c.twist_acc == pytest.approx((0.2, 0.2, 0.2)) and c.accepted == c.twist


def _meas(js, ref=(0.0,) * 4, rates=(0.0,) * 4, raw=(), unseen=(), tol=0.3, freeze=0.05):
    state = swmr.ControllerState(steer_angles=ref, steer_rates=rates, raw_steer_angles=raw,
                                 unseen_travel=unseen)
    params = swmr.ControllerParams(measurement_tolerance=tol, encoder_freeze_angle=freeze, dt=0.025)
    return guards.check_measurement(js, state, params)


def test_check_measurement_unwraps_two_pi_and_flags_pi_jumps():
    js = swmr.JointState([0.1 + 2 * math.pi, -0.1, 0.0, 0.05])
    m = _meas(js, ref=(0.1, -0.1, 0.0, 0.0))
    assert m.status == Status.MEASUREMENT_WRAPPED
    assert m.steer_angles == pytest.approx((0.1, -0.1, 0.0, 0.05))
    assert m.raw_steer_angles == js.steer_angles  # kept as given (for the frozen check)
    m = _meas(swmr.JointState([math.pi, 0.0, 0.0, 0.0]))
    assert Status.MEASUREMENT_INCONSISTENT in m.status and m.steer_angles is None


def test_check_measurement_detects_a_frozen_encoder():
    js = swmr.JointState([0.2, 0.0, 0.0, 0.0])
    m = _meas(js, ref=(0.2,) * 4, rates=(2.0, 0.0, 0.0, 0.0), raw=js.steer_angles, unseen=(0.04, 0, 0, 0))
    assert m.status == Status.ENCODER_FROZEN
    assert m.unseen_travel[0] == pytest.approx(0.09) and m.steer_angles is None


@pytest.mark.parametrize("js", [None, object(), swmr.JointState([0.0] * 3), swmr.JointState([math.nan] * 4)])
def test_check_measurement_reports_malformed_input_without_raising(js):
    m = _meas(js, raw=(1.0,) * 4, unseen=(0.5,) * 4)
    assert m.status == Status.MEASUREMENT_FAULT and m.steer_angles is None
    assert m.raw_steer_angles == (1.0,) * 4 and m.unseen_travel == (0.5,) * 4


def test_overflowed():
    assert not guards.overflowed((1.0, 2.0, 3.0), [1e300, -1e300])
    assert guards.overflowed((1e308, 1e308, 0.0), [])


# ----- eqs. (10), (11): ICR_ref ---------------------------------------------------------
HIPS = swmr.robots.mpo700().hip_positions


def test_icr_velocity_step_is_eq10():
    p = icr.icr_velocity_step((1.0, 2.0), (3.0, -2.0), (0.5, 0.0), 3.7, 0.025)
    assert p == pytest.approx((1.0 + 0.025 * (0.5 + 3.7 * 2.0), 2.0 + 0.025 * 3.7 * -4.0))


def test_icr_velocity_step_bounds_rate_and_radius():
    p = icr.icr_velocity_step((0.0, 0.0), (100.0, 0.0), (0.0, 0.0), 20.0, 0.025, 30.0, 10.0)
    assert p == pytest.approx((30.0 * 0.025, 0.0))  # |ICR_dot| capped at V_dot_max
    p = icr.icr_velocity_step((9.9, 0.0), (100.0, 0.0), (0.0, 0.0), 20.0, 0.025, 1e3, 10.0)
    assert math.hypot(*p) == pytest.approx(10.0)  # kept within R_inf


def test_icr_reference_pushes_inside_a_zone_and_integrates_outside():
    h = HIPS[0]
    inside = (h[0] + 0.005, h[1])
    p, singular = icr.icr_reference(inside, (5.0, 5.0), (0.0, 0.0), HIPS, [0.0] * 4,
                                    (0.005, 0), icr.ReferenceRule(3.7, 0.025, icr.ZoneRule(0.015)))
    assert singular and p == icr.singularity_push(inside, h, 0.0, 0.015)
    p, singular = icr.icr_reference((1.0, 1.0), (2.0, 1.0), (0.0, 0.0), HIPS, [0.0] * 4,
                                    (0.9, 0), icr.ReferenceRule(4.0, 0.025, icr.ZoneRule(0.015)))
    assert not singular and p == pytest.approx((1.1, 1.0))


def test_settle_target_lands_on_the_zone_boundary_toward_icr_curr():
    h = HIPS[1]
    t, j = icr.settle_target((h[0] + 0.001, h[1]), (h[0], h[1] + 0.5), HIPS, [0.0] * 4, 0.015)
    assert j == 1 and math.dist(t, h) == pytest.approx(0.015) and t[1] > h[1]
    assert icr.settle_target((3.0, 3.0), (0.0, 0.0), HIPS, [0.0] * 4, 0.015) is None
    on_hip, _ = icr.settle_target(h, h, HIPS, [0.3] * 4, 0.015)  # leaves along the axle n(beta)
    assert on_hip == pytest.approx((h[0] - 0.015 * math.sin(0.3), h[1] + 0.015 * math.cos(0.3)))


def test_icr_reference_settles_when_both_are_in_the_zone():
    h = HIPS[2]
    p, singular = icr.icr_reference((h[0], h[1] + 0.01), h, (0.0, 0.0), HIPS, [0.0] * 4,
                                    (0.01, 2), icr.ReferenceRule(20.0, 0.025, icr.ZoneRule(0.015, settle=True)))
    assert singular and math.dist(p, h) == pytest.approx(0.015)


def test_hips_by_distance():
    order = icr.hips_by_distance(HIPS, (0.3, 0.2))
    assert [i for _, i in order][0] == 0 and order == sorted(order)


# ----- eqs. (13), (14) ------------------------------------------------------------------
def test_steer_rates_toward_turn_each_axle_onto_the_icr():
    rng = random.Random(1)
    for _ in range(200):
        target = (rng.uniform(-3, 3), rng.uniform(-3, 3))
        anchor = [rng.uniform(-7, 7) for _ in HIPS]
        rates = icr.steer_rates_toward(target, HIPS, anchor, 40.0)
        for h, a, r in zip(HIPS, anchor, rates):
            b = a + r / 40.0
            assert abs(r / 40.0) <= math.pi / 2 + 1e-12  # the pi-flip rule: never more than a quarter turn
            # the ICR lies on wheel i's axle line at the new angle
            assert abs(math.cos(b) * (target[0] - h[0]) + math.sin(b) * (target[1] - h[1])) < 1e-9


def test_steer_rates_toward_on_a_hip_and_toward_targets():
    rates = icr.steer_rates_toward(HIPS[0], HIPS, [0.0] * 4, 40.0, {1: 1.0})
    assert rates[0] is None and rates[1] == pytest.approx(40.0)


def test_is_exact_translation():
    assert icr.is_exact_translation((0.2, 0.1, 0.0), (9.995, 0.0), 10.0)
    assert not icr.is_exact_translation((0.2, 0.1, 0.01), (9.995, 0.0), 10.0)
    assert not icr.is_exact_translation((0.2, 0.1, 0.0), (5.0, 0.0), 10.0)
    assert not icr.is_exact_translation(ZERO, (10.0, 0.0), 10.0)


# ----- eq. (12) and the limits ------------------------------------------------------------
def test_steer_rate_bounds_is_eq12_without_other_limits():
    b = limits.steer_rate_bounds([0.0, 1.0, 2.0], [0.0, 1.9, -3.0], [],
                                 limits.steer_limits_of(2.0, 25.0, 0.025))
    assert b.lo == [-0.625, 1.275, -2.0] and b.hi == [0.625, 2.0, -1.375]
    assert b.anchor == [0.0, 1.0, 2.0] and not b.dead_end


def test_steer_rate_bounds_jerk_narrows_and_range_stays_viable():
    b = limits.steer_rate_bounds([0.0], [0.0], [0.0],
                                 limits.steer_limits_of(2.0, 25.0, 0.025, jerk_max=100.0))
    assert b.hi[0] == pytest.approx(100.0 * 0.025 ** 2) and b.lo[0] == pytest.approx(-b.hi[0])
    b = limits.steer_rate_bounds([0.95], [1.0], [0.0],
                                 limits.steer_limits_of(2.0, 25.0, 0.025, angle_max=1.0))
    assert not b.dead_end and b.hi[0] < 1.625  # narrowed below eq. (12)'s 1 + 25 * 0.025
    travel = 0.025 * b.hi[0] + limits.braking_travel(b.hi[0], (b.hi[0] - 1.0) / 0.025, 25.0, math.inf, 0.025)
    assert 0.95 + travel <= 1.0 + 1e-9


def test_steer_rate_bounds_uses_the_fallback_anchor_or_brakes():
    stop = limits.steer_limits_of(2.0, 25.0, 0.025, angle_max=1.0)
    b = limits.steer_rate_bounds([1.5], [2.0], [0.0], stop, fallback_anchor=[0.0])
    assert b.anchor == [0.0] and not b.dead_end
    b = limits.steer_rate_bounds([1.5], [2.0], [0.0], stop)
    # Beyond the stop and moving outward: eq. (12)'s hardest braking, toward the inside.
    assert b.dead_end and b.beyond_stop and b.lo == b.hi == [1.375]
    b = limits.steer_rate_bounds([1.5], [0.0], [0.0], stop)  # at rest beyond it: back inside
    assert b.dead_end and b.beyond_stop and -0.625 <= b.lo[0] == b.hi[0] < 0.0
    b = limits.steer_rate_bounds([1.5], [0.0], [0.0], stop, fallback_anchor=[1.2])
    assert b.anchor == [1.5] and b.beyond_stop  # the fallback beyond the stop too: no help


def test_clamp_steer_rates_reports_what_it_clamped():
    joint = limits.SteerJoint(2.0, 25.0, math.inf, 0.025)
    c = limits.clamp_steer_rates([3.0, 0.5, None], [-1.0] * 3, [1.0, 1.0, 1.0], [0.0] * 3, joint,
                                 limits.ClampRule(narrowed=False))
    assert c.rates == [1.0, 0.5, 0.0] and c.clamped and not c.limited
    c = limits.clamp_steer_rates([0.6], [-0.5], [0.5], [0.0], joint,
                                 limits.ClampRule(narrowed=True))  # eq. (12) allows 0.625: a narrower limit
    assert c.rates == [0.5] and c.clamped and c.limited
    c = limits.clamp_steer_rates([1.0 + 1e-12], [-1.0], [1.0], [0.0], joint,
                                 limits.ClampRule(narrowed=True))
    assert c.rates == [1.0] and not c.clamped  # round-off is clamped silently


def test_unwinding_targets_turn_the_long_way_inside_the_stops():
    hips = [(0.0, 0.0)]
    # ICR* on the axle ray of beta = 3.3 rad; the wheel is at 3.0: the short turn passes pi.
    target = (-math.sin(3.3) * 5, math.cos(3.3) * 5)
    out = limits.unwinding_targets(hips, [3.0], target, -math.pi, math.pi)
    assert set(out) == {0} and out[0] == pytest.approx(3.3 - math.pi)
    assert limits.unwinding_targets(hips, [0.0], target, -math.pi, math.pi) == {}


def test_limit_drive_rates_scales_uniformly_or_clamps():
    lim = limits.limit_drive_rates([20.0, 10.0], [0.0, 0.0], (1.0, 0.0, 0.5), [0.0, 0.0], limits.DriveJoints(0.0, 0.1, 10.0, 1e9, 0.025))
    assert lim.scaled and not lim.clamped and lim.twist == (0.5, 0.0, 0.25)
    assert lim.drive_rates == [10.0, 5.0]
    ok = limits.limit_drive_rates([1.0], [0.0], (1.0, 0.0, 0.0), [1.0], limits.DriveJoints(0.0, 0.1, 10.0, 1.0, 0.025))
    assert ok == (( 1.0, 0.0, 0.0), [1.0], False, False)
    # the steering term alone (d beta_dot / r_w = 5 rad/s) needs more than the accel step
    clamped = limits.limit_drive_rates([5.0], [10.0], (0.0, 0.0, 0.0), [0.0], limits.DriveJoints(0.05, 0.1, 10.0, 40.0, 0.025))
    assert clamped.clamped and clamped.drive_rates == [1.0]


# ----- eqs. (5), (15), (16) ---------------------------------------------------------------
def test_wheel_rows_are_f_and_g():
    model = swmr.robots.mpo700()
    betas = [0.3, -1.2, 2.0, 4.0]
    f, g = kinematics.wheel_rows(model, betas)
    assert f == [kinematics.f_row(h, model.steer_offset, b) for h, b in zip(model.hip_positions, betas)]
    assert g == [kinematics.g_row(h, b) for h, b in zip(model.hip_positions, betas)]


def test_project_to_null_space_removes_the_skid_and_keeps_a_consistent_twist():
    model = swmr.robots.mpo700()
    rng = random.Random(2)
    for _ in range(100):
        tw = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))
        betas = kinematics.no_skid_steer_angles(model, tw)
        g = kinematics.constraint_matrix(model, betas)
        # a twist consistent with the wheels is (nearly) kept: delta^2 damping only
        assert kinematics.project_to_null_space(g, tw, 1e-3) == pytest.approx(tw, abs=1e-6)
        # any other twist loses its skidding part: G xi_ref ~ 0 up to the damping
        other = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))
        xi = kinematics.project_to_null_space(g, other, 1e-3)
        assert kinematics.no_skid_residual(model, betas, xi) < 1e-5
        # the projection is idempotent (I - G+G)^2 = I - G+G
        assert kinematics.project_to_null_space(g, xi, 1e-3) == pytest.approx(xi, abs=1e-4)


def test_twist_init_is_eq15_with_optional_feedforward():
    p, c, m = (0.1, 0.0, 0.2), (0.5, 0.1, 0.0), (0.2, 0.0, 0.1)
    assert kinematics.twist_init(p, c, m, 2.0, 0.025) == pytest.approx((0.115, 0.005, 0.195))
    ff = kinematics.twist_init(p, c, m, 2.0, 0.025, (1.0, 0.0, -1.0))
    assert ff == pytest.approx((0.14, 0.005, 0.17))


def test_drive_rates_from_rows_is_eq5_and_matches_drive_rates():
    model = swmr.robots.mpo700()
    betas, rates, tw = [0.1, 0.2, -0.3, 1.0], [0.5, -0.5, 0.0, 1.0], (0.3, -0.2, 0.4)
    f, _ = kinematics.wheel_rows(model, betas)
    d, rw = model.steer_offset, model.wheel_radius
    want = [(sum(a * b for a, b in zip(fi, tw)) + d * r) / rw for fi, r in zip(f, rates)]
    assert kinematics.drive_rates_from_rows(f, rates, tw, d, rw) == pytest.approx(want, rel=1e-14)
    assert kinematics.drive_rates(model, betas, rates, tw) == tuple(
        kinematics.drive_rates_from_rows(f, rates, tw, d, rw))


# ----- section III-C: the QP ladder -----------------------------------------------------------
def _ladder(icr_ref, anchor, width, sides=None, switchable=(), drop=0):
    n = len(HIPS)
    return wedges.next_icr(icr_ref, wedges.Wedges(HIPS, anchor, [-width] * n, [width] * n,
                                                  sides or [1.0] * n, list(switchable), drop),
                           0.025)


def test_next_icr_unconstrained_when_icr_ref_is_reachable():
    target = (1.0, 2.0)
    anchor = [icr.steer_angle_to_icr(h, target) for h in HIPS]
    res = _ladder(target, anchor, 2.0)
    assert res.level == Status.UNCONSTRAINED and res.icr == target and res.rates is not None


def test_next_icr_projects_onto_the_wedges():
    target = (1.0, 2.0)
    anchor = [icr.steer_angle_to_icr(h, target) for h in HIPS]
    res = _ladder((1.5, 2.5), anchor, 0.1)
    assert res.level == Status.PROJECTED and res.rates is None
    for h, a in zip(HIPS, anchor):  # ICR_next reachable by every wheel
        (ax, ay, b), (cx, cy, e) = wedges.wedge_halfplanes(h, a - 0.0025, a + 0.0025, 1.0)
        assert ax * res.icr[0] + ay * res.icr[1] - b <= 1e-9
        assert cx * res.icr[0] + cy * res.icr[1] - e <= 1e-9


def test_next_icr_drops_then_relaxes_non_concurrent_wheels():
    # Wheel 0 points at a far ICR, the others at (1, 2): no common ICR within +-0.0025 rad.
    anchor = [icr.steer_angle_to_icr(h, (1.0, 2.0)) for h in HIPS]
    anchor[0] += 0.5
    res = _ladder((1.0, 2.0), anchor, 0.1, drop=0)
    assert res.level == Status.DROPPED_WHEEL and res.icr == pytest.approx((1.0, 2.0))
    res = _ladder((1.0, 2.0), anchor, 0.1, drop=1)  # dropping another wheel does not help
    assert res.level == Status.RELAXED and all(map(math.isfinite, res.icr))


def test_pi_turns_parity_matches_reduce_mod_pi():
    for a in (0.0, 1.0, 2.0, -2.0, 3.5, -3.5, 10.0):
        k = pi_turns(a)
        assert reduce_mod_pi(a) == reduce_mod_pi(a, k) == a - math.pi * k


@pytest.mark.parametrize("kwargs, match", [
    (dict(steer_angles=["abc"] * 4), r"JointState.steer_angles\[0\] = 'abc': expected a real number"),
    (dict(steer_angles=None), r"JointState.steer_angles = None: expected a sequence of real numbers"),
    (dict(steer_angles=[0.0] * 4, steer_rates="fast"), r"JointState.steer_rates = 'fast': expected a sequence"),
    (dict(steer_angles=[0.0] * 4, drive_rates=[0, 0, None, 0]), r"JointState.drive_rates\[2\] = None"),
])
def test_joint_state_names_the_bad_field(kwargs, match):
    with pytest.raises(swmr.ConfigError, match=match):
        swmr.JointState(**kwargs)


def test_commands_beyond_the_magnitude_bound_brake_with_numeric_overflow():
    c = _command((1e101, 0.0, 0.0))
    assert c.status == Status.NUMERIC_OVERFLOW and c.twist == ZERO and c.accepted == ZERO
    c = _command((0.1, 0.0, 0.0), (0.0, 0.0, -1.7976931348623157e308))
    assert c.status == Status.NUMERIC_OVERFLOW
    assert _command((1e100, 0.0, 0.0)).status == Status(0)


def test_steer_rate_bounds_accepts_a_round_off_interval_only_within_the_stops():
    """A jerk interval empty by round-off (a recorded fuzz state at v_max) is the single rate
    lo with ``accept_roundoff``, but only if that rate keeps the stops: from beyond the
    upper stop it is a dead end, steered back (STEER_BEYOND_STOP)."""
    prev, acc = -12.367036645675357, -343.72556994288317
    lim = dict(rate_max=12.37562978492392, accel_max=86343.0598328873, dt=1e-4,
               jerk_max=2577941.774571571)
    lo, hi = limits.jerk_rate_interval(prev, acc, lim["rate_max"], lim["accel_max"],
                                       lim["jerk_max"], lim["dt"])
    assert hi < lo <= hi + 1e-12 * abs(hi)
    stop = limits.steer_limits_of(lim["rate_max"], lim["accel_max"], lim["dt"],
                                  jerk_max=lim["jerk_max"], angle_max=1.2015670767103985)
    b = limits.steer_rate_bounds([0.5], [prev], [acc], stop, accept_roundoff=True)
    assert not b.dead_end and b.lo == b.hi == [lo]  # inside: the round-off is accepted
    b = limits.steer_rate_bounds([3.211777694868393], [prev], [acc], stop, accept_roundoff=True)
    assert b.dead_end and b.beyond_stop and b.lo == b.hi and b.lo[0] <= lo
