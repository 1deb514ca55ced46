"""The ICR on the projective plane (swmr.core.projective) and the driving it makes possible.

Stage properties first (eqs. 7-14 on the sphere, the gnomonic chart), then the near-straight
scenarios of benchmarks/straight.py as properties (each one's target, on the robots and
periods it names), then the bounded eq. (15) correction.
"""

import math
import pathlib
import random
import sys

import pytest
from conftest import six_wheel, three_wheel

import swmr
from swmr.core import projective as pj
from swmr.core.geometry import reduce_mod_pi
from swmr.core.types import Status

sys.path.insert(0, str(pathlib.Path(__file__).parent.parent / "benchmarks"))
import straight  # noqa: E402

HIPS = swmr.robots.mpo700().hip_positions
L = pj.sphere_length(HIPS)


def unit(v):
    return math.isclose(math.sqrt(sum(x * x for x in v)), 1.0, rel_tol=1e-14)


# --- stages -----------------------------------------------------------------------------


def test_sphere_length_is_the_largest_hip_distance():
    assert L == pytest.approx(math.hypot(0.24, 0.19))


def test_desired_icr_of_canonical_twists():
    assert pj.desired_icr((0.0, 0.0, 1.0), L, pj.ORIGIN) == (0.0, 0.0, 1.0)  # spin: the origin
    s = pj.desired_icr((0.3, 0.0, 0.0), L, pj.ORIGIN)  # straight ahead: at infinity along y
    assert s[2] == 0.0 and s[1] == 1.0
    s = pj.desired_icr((0.3, 0.0, 0.01), L, pj.ORIGIN)  # R = 30 m, no R_inf cap
    assert pj.to_planar(s, L) == pytest.approx((0.0, 30.0))
    hold = pj.from_planar((0.3, -2.0), L)
    assert pj.desired_icr((0.0, 0.0, 0.0), L, hold) == hold  # a zero twist holds ICR_curr
    for twist in [(1e-300, 0.0, 0.0), (1e100, -1e100, 1e100), (0.0, 5e-324, 0.0)]:
        assert unit(pj.desired_icr(twist, L, pj.ORIGIN))  # no under- or overflow


def test_desired_icr_rate_is_the_derivative_on_the_sphere():
    twist, acc, h = (0.3, -0.1, 0.2), (0.5, 0.2, -1.0), 1e-7
    s0 = pj.desired_icr(twist, L, pj.ORIGIN)
    s1 = pj.desired_icr([t + h * a for t, a in zip(twist, acc)], L, pj.ORIGIN)
    rate = pj.desired_icr_rate(twist, acc, L, s0)
    assert [(b - a) / h for a, b in zip(s0, s1)] == pytest.approx(rate, rel=1e-5, abs=1e-7)
    assert abs(sum(a * b for a, b in zip(rate, s0))) < 1e-12  # tangent
    assert pj.desired_icr_rate((0.0, 0.0, 0.0), acc, L, s0) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("seed", range(20))
def test_current_icr_of_concurrent_lines_is_their_point(seed):
    rng = random.Random(seed)
    icr = (rng.uniform(-5, 5), rng.uniform(-5, 5))
    angles = [math.atan2(icr[1] - hy, icr[0] - hx) - math.pi / 2 + rng.choice([0, math.pi])
              for hx, hy in HIPS]
    s = pj.current_icr(HIPS, angles, L)
    assert unit(s)
    assert pj.to_planar(s, L) == pytest.approx(icr, abs=1e-9)


@pytest.mark.parametrize("beta", [0.0, 0.3, -1.2, math.pi / 2, 2.5])
def test_current_icr_of_parallel_lines_is_at_infinity_along_the_axles(beta):
    s = pj.current_icr(HIPS, [beta + k * math.pi for k in (0, 1, 0, -1)], L)
    assert abs(s[2]) < 1e-12
    axle = (-math.sin(beta), math.cos(beta))
    assert abs(s[0] * axle[1] - s[1] * axle[0]) < 1e-12  # along n(beta)


def test_current_icr_nearest_to_non_concurrent_lines():
    rng = random.Random(1)
    angles = [rng.uniform(-math.pi, math.pi) for _ in HIPS]
    s = pj.current_icr(HIPS, angles, L)
    rows = [pj.axle_normal(h, b, L) for h, b in zip(HIPS, angles)]

    def cost(u):
        return sum(sum(a * b for a, b in zip(r, u)) ** 2 for r in rows)

    for _ in range(200):  # no nearby unit vector does better
        u = [x + rng.gauss(0, 1e-3) for x in s]
        n = math.sqrt(sum(x * x for x in u))
        assert cost(s) <= cost([x / n for x in u]) + 1e-15


def test_steer_angle_is_continuous_through_infinity():
    hip = HIPS[0]
    ahead = pj.steer_angle_to_icr(hip, pj.normalized(0.0, 1.0, 0.0), L)
    for w in (1e-3, -1e-3):
        b = pj.steer_angle_to_icr(hip, pj.normalized(0.0, 1.0, w), L)
        assert abs(reduce_mod_pi(b - ahead)) < 2e-3
    assert pj.steer_angle_to_icr(hip, pj.from_planar(hip, L), L) is None  # on the hip


def test_arc_toward_takes_the_nearer_representative():
    a, b = pj.normalized(0.0, 1.0, 0.1), pj.normalized(0.0, -1.0, 0.1)  # same side of the base
    _, arc = pj.arc_toward(a, b)
    assert arc == pytest.approx(2 * math.atan2(0.1, 1.0))  # through infinity, not the base


@pytest.mark.parametrize("centre", [(0.0, 0.0, 1.0), (0.6, 0.8, 0.0), (0.3, -0.2, 0.93)])
def test_the_chart_maps_great_circles_to_lines(centre):
    c = pj.normalized(*centre)
    chart = pj.chart_at(c)
    m = pj.axle_normal(HIPS[1], 0.4, L)
    rng = random.Random(0)
    pts = []
    while len(pts) < 5:  # points of the great circle m . s = 0 in the chart's hemisphere
        v = [rng.gauss(0, 1) for _ in range(3)]
        k = sum(a * b for a, b in zip(v, m)) / sum(a * a for a in m)
        u = pj.normalized(*[a - k * b for a, b in zip(v, m)])
        if sum(a * b for a, b in zip(u, c)) > 0.2:
            pts.append(pj.chart_coords(chart, u))
    (x0, y0), (x1, y1) = pts[0], pts[1]
    for x, y in pts[2:]:
        assert abs((x1 - x0) * (y - y0) - (y1 - y0) * (x - x0)) < 1e-9
    for p in pts:
        assert pj.chart_coords(chart, pj.chart_point(chart, p)) == pytest.approx(p, abs=1e-12)


def test_the_chart_wedge_holds_exactly_the_reachable_icrs():
    rng = random.Random(5)
    for _ in range(300):
        hip = HIPS[rng.randrange(4)]
        c = pj.normalized(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))
        beta = pj.steer_angle_to_icr(hip, c, L)
        if beta is None:
            continue
        lo, hi = beta - 0.05, beta + 0.05
        side = pj.side_of_axle(hip, beta, c, L)
        hps = pj.wedge_halfplanes(pj.chart_at(c), hip, lo, hi, side, L)
        chart = pj.chart_at(c)
        for _ in range(10):
            p = (rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3))
            inside = all(a * p[0] + b * p[1] <= k + 1e-12 for a, b, k in hps)
            s = pj.chart_point(chart, p)
            b = pj.steer_angle_to_icr(hip, s, L)
            reach = b is not None and abs(reduce_mod_pi(b - beta)) <= 0.05 - 1e-9
            if reach and pj.side_of_axle(hip, beta + reduce_mod_pi(b - beta), s, L) == side:
                assert inside
            elif b is not None and abs(reduce_mod_pi(b - beta)) > 0.05 + 1e-9:
                assert not inside


def test_eq10_moves_a_sign_flip_through_infinity_not_the_base():
    c = pj.desired_icr((0.3, 0.0, 0.05), L, pj.ORIGIN)
    target = pj.desired_icr((0.3, 0.0, -0.05), L, pj.ORIGIN)
    ws = []
    for _ in range(200):
        tangent, arc = pj.arc_toward(c, target)
        c = pj.icr_velocity_step(c, target, (0.0, 0.0, 0.0), pj.ArcSpeed(20.0 * arc), 0.01, 30.0, L)
        ws.append(c[2] / math.copysign(math.hypot(c[0], c[1]), c[1]))
        assert math.hypot(c[0], c[1]) > 0.98  # never near the base: |s_w| stays small
    assert ws[0] > 0 > ws[-1]
    assert pj.to_planar(c, L) == pytest.approx((0.0, -6.0), rel=1e-6)


# --- scenarios --------------------------------------------------------------------------

CASES = [("mpo700", "usual", "ideal"), ("mpo700", 0.002, "lag"), ("frc", "usual", "ideal"),
         ("frc", 0.002, "lag"), ("hex", "usual", "lag"), ("tri", "usual", "ideal")]


def run_scenario(robot, dts, plant, name):
    model = straight.ROBOTS[robot]()
    dt = straight.USUAL_DT[robot] if dts == "usual" else dts
    v = straight.SPEED[robot]
    make, check = straight.SCENARIOS[name]
    duration, cmd = make(v)
    r = straight.run(model, swmr.ControllerParams.robust(dt=dt), plant, cmd, duration)
    return {fig: (value, met) for fig, value, _, met in check(r, v)}, r


@pytest.mark.parametrize("robot,dts,plant", CASES)
def test_a_rotation_sign_flip_at_speed_keeps_driving(robot, dts, plant):
    figs, r = run_scenario(robot, dts, plant, "flip")
    assert figs["min speed / v"][1] and figs["travel / IK"][1] and figs["peak |w| / cmd"][1], figs


@pytest.mark.parametrize("robot,dts,plant", CASES)
def test_a_small_steady_rotation_is_not_inflated(robot, dts, plant):
    figs, _ = run_scenario(robot, dts, plant, "steady")
    assert figs["rotation / command"][1], figs


@pytest.mark.parametrize("robot,dts,plant", CASES)
def test_heading_hold_converges_while_driving(robot, dts, plant):
    figs, _ = run_scenario(robot, dts, plant, "heading")
    assert figs["RMS heading [deg]"][1] and figs["min speed / v"][1], figs


@pytest.mark.parametrize("robot,dts,plant", CASES)
def test_a_noisy_stick_keeps_the_speed(robot, dts, plant):
    figs, _ = run_scenario(robot, dts, plant, "stick")
    assert figs["mean speed / v"][1] and figs["travel / IK"][1], figs


@pytest.mark.parametrize("robot,dts,plant", CASES[:3])
def test_stopping_after_a_translation_holds_the_wheels(robot, dts, plant):
    figs, _ = run_scenario(robot, dts, plant, "stop")
    assert figs["steer motion [rad]"][1], figs


def test_the_paper_configuration_is_still_planar_and_inflates_small_rotations():
    model = swmr.robots.mpo700()
    r = straight.run(model, swmr.ControllerParams(), "ideal", lambda t, h: (0.3, 0.0, 0.01), 6.0)
    assert r.w[-1] > 2.0 * 0.01  # R capped at R_inf = 10 m: the rotation is three times too big


# --- bounded eq. (15) correction ----------------------------------------------------------


def pinned(params, steps, command=(0.5, 0.0, 0.0)):
    """A robot that cannot move: the drives read 0 whatever is commanded."""
    model = swmr.robots.mpo700()
    ctrl = swmr.Controller(model, params)
    ctrl.reset([0.0] * 4)
    zero = swmr.JointState([0.0] * 4, [0.0] * 4, [0.0] * 4)
    outs = []
    for _ in range(steps):
        out = ctrl.step(command, (0.0, 0.0, 0.0), zero)
        zero = swmr.JointState(out.steer_angles, out.steer_rates, [0.0] * 4)
        outs.append(out)
    return outs


def test_a_pinned_robot_does_not_wind_up_and_is_flagged():
    p = swmr.ControllerParams.robust()
    outs = pinned(p, 200)
    speed = max(math.hypot(o.twist[0], o.twist[1]) for o in outs)
    assert speed <= 0.5 * (1.0 + p.twist_correction_max) + 1e-9
    first = next(k for k, o in enumerate(outs) if Status.TWIST_STALLED in o.status)
    assert first * p.dt >= p.stall_time  # only once the correction was held that long
    assert all(Status.TWIST_STALLED in o.status for o in outs[first:])


def test_the_paper_twist_controller_still_winds_up():
    outs = pinned(swmr.ControllerParams(), 200)
    assert outs[-1].twist[0] > 2.0  # eq. (15) as printed: unbounded
    assert not any(Status.TWIST_STALLED in o.status for o in outs)


def test_the_correction_bound_moves_back_toward_the_command():
    from swmr.core.kinematics import bound_twist_correction

    # beyond the band and moving further out: held at the band's edge or the last command
    out, held = bound_twist_correction((0.7, 0.0, 0.0), (0.6, 0.0, 0.0), (0.5, 0.0, 0.0), 0.2, L)
    assert held and out == (0.6, 0.0, 0.0)
    # beyond the band but moving toward the command: free
    out, held = bound_twist_correction((0.65, 0.0, 0.0), (0.7, 0.0, 0.0), (0.5, 0.0, 0.0), 0.2, L)
    assert not held and out == (0.65, 0.0, 0.0)
    # far below a new command (a jump): free
    out, held = bound_twist_correction((0.1, 0.0, 0.0), (0.0, 0.0, 0.0), (0.5, 0.0, 0.0), 0.2, L)
    assert not held


def test_new_fields_are_validated():
    with pytest.raises(swmr.ConfigError, match="icr_space"):
        swmr.ControllerParams(icr_space="sphere")
    with pytest.raises(swmr.ConfigError, match="twist_correction_max = -1.0"):
        swmr.ControllerParams(twist_correction_max=-1.0)
    with pytest.raises(swmr.ConfigError, match="stall_time"):
        swmr.ControllerParams(stall_time=float("nan"))
    p = swmr.ControllerParams()
    assert (p.icr_space, p.twist_correction_max, p.stall_time) == ("planar", math.inf, math.inf)


@pytest.mark.parametrize("make", [six_wheel, three_wheel])
def test_projective_step_is_finite_for_odd_robots_and_inputs(make):
    model = make()
    ctrl = swmr.Controller(model, swmr.ControllerParams.robust())
    ctrl.reset([0.0] * model.num_wheels)
    rng = random.Random(2)
    for k in range(400):
        cmd = [rng.choice([0.0, 1e-300, -1e-9, 0.3, -2.0, 1e6]) for _ in range(3)]
        out = ctrl.step(cmd)
        assert all(math.isfinite(x) for x in out.steer_rates + out.drive_rates + out.twist)
        assert all(math.isfinite(x) for x in out.icr_ref + out.icr_next + out.icr_current)


def test_current_icr_of_one_line_lies_on_it():
    """Every axle line the same line (collinear hips steered along it), up to round-off: the
    point is on that line (the rank-one fallback), not an arbitrary point of noise."""
    n = (-math.sin(0.4), math.cos(0.4))
    hips = [(0.3 + k * n[0], 0.1 + k * n[1]) for k in (-0.5, 0.0, 0.5)]
    length = pj.sphere_length(hips)
    s = pj.current_icr(hips, [0.4] * 3, length)
    m = pj.axle_normal(hips[1], 0.4, length)
    assert abs(sum(a * b for a, b in zip(m, s))) < 1e-12


def test_arc_rate_with_vanishing_sensitivities_does_not_raise():
    hips = HIPS
    s = pj.normalized(1.0, 0.0, 1e-170)
    rate = pj.arc_rate(hips, s, (0.0, 0.0, 1.0), 0.1, [0.0] * 4,
                       swmr.core.types.SteerJoint(2.0, 25.0, 1000.0, 0.01), pj.ArcPlan(20.0, L))
    assert math.isfinite(rate)


def test_oriented_takes_the_twists_side():
    s = pj.normalized(0.0, 1.0, 0.0)
    assert pj.oriented(s, (1.0, 0.0, 0.0), L) == s  # driving forward: ICR (0, 1, 0) up to scale
    assert pj.oriented(s, (-1.0, 0.0, 0.0), L) == (-0.0, -1.0, -0.0)


def test_a_right_angle_turn_of_a_translation_keeps_the_drive_direction():
    """Forward -> sideways: both great-circle arcs of the ICR at infinity are equally long; the
    wheels turn a quarter turn and keep driving the same way (no drive reversal)."""
    model = straight.frc_swerve()
    ctrl = swmr.Controller(model, swmr.ControllerParams.robust(dt=0.02))
    ctrl.reset([0.0] * 4)
    signs = []
    for k in range(150):
        out = ctrl.step((3.0, 0.0, 0.0) if k < 50 else (0.0, 3.0, 0.0))
        if k >= 10:
            signs.append([math.copysign(1.0, d) for d in out.drive_rates if abs(d) > 1e-6])
    flips = sum(a != b for prev, cur in zip(signs, signs[1:]) for a, b in zip(prev, cur))
    assert flips == 0
    assert out.twist == pytest.approx((0.0, 3.0, 0.0), abs=1e-6)


def test_grip_arc_rate_bounds_each_moving_wheels_contact_acceleration(mpo700):
    """|v_i beta_dot_i| <= a for every wheel at that arc rate, one wheel at the bound; wheels
    at rest do not bound it."""
    hips, length = mpo700.hip_positions, pj.sphere_length(mpo700.hip_positions)
    s = pj.normalized(0.0, 1.0, 0.2)  # near a translation along x
    tangent, _ = pj.arc_toward(s, pj.normalized(1.0, 0.0, 0.0))
    drives = [10.0, -5.0, 0.0, 2.0]
    rate = pj.grip_arc_rate(hips, s, tangent, drives, 0.09, 3.0, length)
    lateral = [abs(0.09 * p * pj.steer_sensitivity(h, s, tangent, length) * rate) for h, p in zip(hips, drives)]
    assert max(lateral) == pytest.approx(3.0) and all(x <= 3.0 * (1 + 1e-12) for x in lateral)
    assert pj.grip_arc_rate(hips, s, tangent, [0.0] * 4, 0.09, 3.0, length) == math.inf


def test_contact_accel_max_slows_the_turn_of_a_fast_translation(mpo700):
    """Forward at full speed, then sideways: with contact_accel_max the steer rates stay below
    a / v of the wheels' speed (the ICR turns the velocity no faster than the grip allows)."""
    import dataclasses

    import swmr

    grip = 1.0  # [m/s^2]
    robust = swmr.ControllerParams.robust(dt=0.01)
    fast = dataclasses.replace(robust, limits=(*robust.limits, swmr.core.limits.Grip(accel_max=grip)))
    peak = {}
    for name, params in (("free", swmr.ControllerParams.robust(dt=0.01)), ("grip", fast)):
        ctrl = swmr.Controller(mpo700, params)
        ctrl.reset([0.0] * 4)
        worst = 0.0
        for k in range(300):
            prev = ctrl.state.drive_rates
            out = ctrl.step((0.8, 0.0, 0.0) if k < 150 else (0.0, 0.8, 0.0))
            if k >= 150 and len(prev) == 4:
                worst = max(worst, max(abs(mpo700.wheel_radius * p * b) for p, b in zip(prev, out.steer_rates)))
        peak[name] = worst
    assert peak["grip"] <= grip * 1.05 < peak["free"]
