import dataclasses
import math

import pytest

import swmr
from swmr.core.types import Status


def test_public_api_contract(mpo700):
    params = swmr.ControllerParams()
    assert (params.dt, params.icr_gain, params.twist_gain) == (0.025, 3.7, 2.0)
    assert (params.icr_radius_max, params.icr_rate_max, params.icr_eps) == (10.0, 10.0, 1e-9)
    assert (params.parallel_threshold, params.singular_zone_radius, params.odometry_damping) == (0.005, 0.015, 1e-3)
    ctrl = swmr.Controller(mpo700, params)
    ctrl.reset(steer_angles=[0.0] * mpo700.num_wheels)
    js = swmr.JointState(steer_angles=[0.0] * 4, steer_rates=[0.0] * 4, drive_rates=[0.0] * 4)
    out = ctrl.step([0.1, 0.0, 0.2], [0.0, 0.0, 0.0], js)
    for name in ("steer_rates", "drive_rates", "steer_angles"):
        v = getattr(out, name)
        assert isinstance(v, tuple) and len(v) == 4 and all(type(x) is float for x in v)
    assert isinstance(out.twist, tuple) and len(out.twist) == 3
    assert len(out.icr_ref) == 2 and len(out.icr_next) == 2
    assert isinstance(out.status, swmr.Status)
    assert out.status.qp_level in (Status.UNCONSTRAINED, Status.PROJECTED)


def test_step_is_pure(mpo700):
    params = swmr.ControllerParams()
    state = swmr.initial_state(mpo700, [0.1, -0.2, 0.3, 0.0])
    meas = swmr.JointState([0.1, -0.2, 0.3, 0.0])
    a = swmr.step(mpo700, params, state, (0.2, 0.1, 0.3), (0, 0, 0), meas)
    b = swmr.step(mpo700, params, state, (0.2, 0.1, 0.3), (0, 0, 0), meas)
    assert a == b
    assert state == swmr.initial_state(mpo700, [0.1, -0.2, 0.3, 0.0])


def test_first_step_from_rest_respects_acceleration(mpo700):
    ctrl = swmr.Controller(mpo700, swmr.ControllerParams.paper())
    ctrl.reset()
    out = ctrl.step((0.0, 0.0, 1.0))  # spin in place: every wheel wants to turn ~pi/4
    amax_dt = mpo700.steer_accel_max * 0.025
    assert max(abs(r) for r in out.steer_rates) == pytest.approx(amax_dt)
    assert out.status & Status.PROJECTED


def test_converges_to_a_constant_twist(robot):
    ctrl = swmr.Controller(robot)
    ctrl.reset()
    target = (0.1, -0.05, 0.3)
    for _ in range(400):
        out = ctrl.step(target)
    assert out.twist == pytest.approx(target, abs=1e-3)
    assert swmr.core.kinematics.no_skid_residual(robot, out.steer_angles, out.twist) < 1e-6


def test_icr_on_a_hip_gives_that_wheel_zero_rate(mpo700):
    hx, hy = mpo700.hip_positions[0]
    ctrl = swmr.Controller(mpo700)
    ctrl.reset(swmr.core.kinematics.no_skid_steer_angles(mpo700, (0.5 * hy, -0.5 * hx, 0.5)))
    seen_singular = False
    for _ in range(200):
        out = ctrl.step((0.5 * hy, -0.5 * hx, 0.5))
        seen_singular |= bool(out.status & Status.SINGULAR_ZONE)
        assert all(math.isfinite(x) for x in out.steer_rates + out.drive_rates)
    assert seen_singular


@pytest.mark.parametrize("bad", [(math.nan, 0, 0), (0, math.inf, 0), (1, 2), "abc", 5.0, (1, 2, "x"), object()])
def test_malformed_command_is_rejected_and_brakes(mpo700, bad):
    ctrl = swmr.Controller(mpo700)
    ctrl.reset()
    for _ in range(100):
        ctrl.step((0.3, 0.0, 0.0))
    before = ctrl.state.twist
    outs = [ctrl.step(bad) for _ in range(200)]
    assert all(o.status & Status.COMMAND_REJECTED for o in outs)
    assert all(math.isfinite(x) for o in outs for x in o.steer_rates + o.drive_rates + o.twist)
    assert math.hypot(*outs[-1].twist[:2]) < 0.01 * math.hypot(*before[:2])


def test_malformed_measurement_uses_internal_reference(mpo700):
    ctrl = swmr.Controller(mpo700)
    ctrl.reset()
    out = ctrl.step((0.1, 0, 0), (0, 0, 0), swmr.JointState([math.nan] * 4))
    assert out.status & Status.MEASUREMENT_FAULT
    assert all(math.isfinite(x) for x in out.steer_rates + out.drive_rates)
    out = ctrl.step((0.1, 0, 0), (0, 0, 0), swmr.JointState([0.0] * 3))
    assert out.status & Status.MEASUREMENT_FAULT


@pytest.mark.parametrize(
    "field, value, match",
    [
        ("dt", 0.0, r"ControllerParams.dt = 0.0 s: out of range \(valid range: \[0.0001, 1\] s\)"),
        ("dt", 1e-9, r"ControllerParams.dt = 1e-09 s: out of range \(valid range: \[0.0001, 1\] s\)"),
        ("icr_gain", -1.0, r"icr_gain = -1.0 1/s: out of range \(valid range: \(0, 10000\] 1/s\)"),
        ("icr_gain", "3.7", r"icr_gain = '3.7': expected a finite real number, got a string"),
        ("twist_gain", math.nan, r"twist_gain = nan: expected a finite"),
        ("singular_zone_radius", 0.0, r"singular_zone_radius = 0.0 m: out of range \(valid range: \(0, 1000\] m\)"),
        ("parallel_threshold", 2.0, r"parallel_threshold = 2.0 rad: out of range"),
        ("icr_saturation", "tanh", r"icr_saturation = 'tanh': expected one of"),
        ("side_switch_radius", -0.1, r"side_switch_radius = -0.1 m: out of range \(valid range: \[0, 1e\+06\] m\)"),
        ("odometry_damping", 1e-320, r"odometry_damping = 1e-320: out of range \(valid range: \[1e-12, 1000\]\)"),
        ("projection_damping", 1e-200, r"projection_damping = 1e-200: out of range"),
        ("icr_radius_max", 1e155, r"icr_radius_max = 1e\+155 m: out of range \(valid range: \[0.001, 1e\+06\] m\)"),
    ],
)
def test_invalid_params(field, value, match):
    with pytest.raises(swmr.ConfigError, match=match):
        swmr.ControllerParams(**{field: value})


def test_params_checked_against_the_robot(mpo700):
    with pytest.raises(swmr.ConfigError, match=r"singular_zone_radius = 0.2 m: .*valid range: \(0, 0.19\)"):
        swmr.Controller(mpo700, swmr.ControllerParams(singular_zone_radius=0.2))
    with pytest.raises(swmr.ConfigError, match=r"dt = 1.0 s: .* turn 4 rad >= pi"):
        swmr.Controller(mpo700, swmr.ControllerParams(dt=1.0))
    with pytest.raises(swmr.ConfigError, match=r"steer_angles has 3 entries: robot 'mpo700' has 4"):
        swmr.Controller(mpo700).reset([0.0] * 3)
    with pytest.raises(swmr.ConfigError, match=r"expected a swmr.RobotModel"):
        swmr.Controller("mpo700")  # type: ignore[arg-type]


def test_params_replace_revalidates():
    p = swmr.ControllerParams()
    assert dataclasses.replace(p, dt=0.002).dt == 0.002
    with pytest.raises(swmr.ConfigError):
        dataclasses.replace(p, dt=-1.0)


def _limits_ok(model, outs, dt=0.025, tol=1e-9):
    prev = [0.0] * model.num_wheels
    for o in outs:
        for r, p in zip(o.steer_rates, prev):
            assert abs(r) <= model.steer_rate_max + tol
            assert abs(r - p) / dt <= model.steer_accel_max + tol
        prev = o.steer_rates


def test_missing_command_is_held_then_times_out(mpo700):
    params = swmr.ControllerParams(command_timeout=0.5)
    ctrl = swmr.Controller(mpo700, params)
    ctrl.reset()
    outs = [ctrl.step((0.3, 0.0, 0.0)) for _ in range(120)]
    held = [ctrl.step(None) for _ in range(20)]  # 0.5 s: the command is held
    assert not any(o.status & Status.COMMAND_STALE for o in held)
    assert held[-1].twist[0] == pytest.approx(0.3, abs=0.01)
    stale = [ctrl.step(None) for _ in range(120)]
    assert all(o.status & Status.COMMAND_STALE for o in stale)
    assert math.hypot(*stale[-1].twist[:2]) < 0.003
    resumed = [ctrl.step((0.0, 0.2, 0.0)) for _ in range(200)]
    assert not resumed[-1].status & Status.COMMAND_STALE
    assert resumed[-1].twist[1] == pytest.approx(0.2, abs=0.01)
    _limits_ok(mpo700, outs + held + stale + resumed)


def test_saturation_scales_uniformly_and_keeps_the_icr(mpo700):
    params = swmr.ControllerParams(linear_speed_max=1.0, angular_speed_max=2.0)
    ctrl = swmr.Controller(mpo700, params)
    ctrl.reset()
    huge = (3e11, -1e11, 5e11)
    outs = [ctrl.step(huge) for _ in range(300)]
    assert all(o.status & Status.COMMAND_SATURATED for o in outs)
    v, w = math.hypot(*outs[-1].twist[:2]), abs(outs[-1].twist[2])
    assert v <= 1.0 + 1e-6 and w <= 2.0 + 1e-6
    assert outs[-1].icr_desired == pytest.approx(swmr.core.icr.desired_icr(huge, 10.0, 1e-9), abs=1e-9)
    assert max(abs(x) for x in outs[-1].drive_rates) < 50.0
    _limits_ok(mpo700, outs)


@pytest.mark.parametrize("field", ["command_timeout", "linear_speed_max", "angular_speed_max"])
def test_invalid_boundary_params(field):
    with pytest.raises(swmr.ConfigError, match=rf"{field} = 0.0 .*: out of range \(valid range: \(0, inf\]"):
        swmr.ControllerParams(**{field: 0})


def test_reachable_fast_path_is_the_qp_answer(mpo700):
    """The step skips the QP when ICR_ref lies in every wedge (``wedges.reachable_rates``): wherever it
    answers, the exact QP over the same wedges returns ICR_ref itself with the same sides, and
    the rates are eqs. (13)-(14) toward it. Where it declines but the QP finds ICR_ref
    feasible, ICR_ref is within the QP's 1e-9 m tolerance of a wedge edge."""
    import random

    from swmr.core.geometry import reduce_mod_pi
    from swmr.core.icr import side_of_axle, steer_angle_to_icr
    from swmr.core.limits import eq12_rate_interval
    from swmr.core.wedges import Wedges, best_over_sides, reachable_rates, wedge_halfplanes

    rng = random.Random(3)
    hips = mpo700.hip_positions
    dt = 0.025
    answered = declined = 0
    for _ in range(3000):
        icr = (rng.uniform(-3, 3), rng.uniform(-3, 3))
        anchor, ranges = [], []
        for h in hips:
            need = rng.uniform(-0.05, 0.05)  # the turn to ICR_ref, ~ what one sample allows
            b = (steer_angle_to_icr(h, icr) or 0.0) + rng.choice([0.0, math.pi, -math.pi])
            anchor.append(b - need)
            ranges.append(eq12_rate_interval(need / dt + rng.uniform(-0.8, 0.8), 2.0, 25.0, dt))
        curr = (icr[0] + rng.uniform(-0.2, 0.2), icr[1] + rng.uniform(-0.2, 0.2))
        sides = [side_of_axle(h, b, curr) for h, b in zip(hips, anchor)]
        lo_r, hi_r = [r[0] for r in ranges], [r[1] for r in ranges]
        lo = [a + dt * r for a, r in zip(anchor, lo_r)]
        hi = [a + dt * r for a, r in zip(anchor, hi_r)]
        switchable = rng.sample(range(4), rng.randint(0, 2))
        fast = reachable_rates(icr, Wedges(hips, anchor, lo_r, hi_r, sides, switchable, 0), 1.0 / dt)
        qp, qp_sides = best_over_sides(
            icr, len(hips), lambda i, side: wedge_halfplanes(hips[i], lo[i], hi[i], side),
            sides, switchable, ())
        if fast is not None:
            answered += 1
            assert qp == icr and tuple(qp_sides) == fast[1]
            for h, a, r in zip(hips, anchor, fast[0]):
                assert r == pytest.approx(reduce_mod_pi(steer_angle_to_icr(h, icr) - a) / dt, rel=1e-12)
        elif qp == icr:
            declined += 1
            # Within tolerance of some wedge edge (the half-planes admit 1e-9 m more).
            slack = min(
                max(ax * icr[0] + ay * icr[1] - b for ax, ay, b in wedge_halfplanes(h, l_, u_, e))
                for h, l_, u_, e in zip(hips, lo, hi, sides)
            )
            assert slack > -1e-8
    assert answered > 1000


@pytest.mark.parametrize("icr", [(math.inf, 0.0), (0.0, math.nan), (1e308, 1e308)])
def test_reachable_fast_path_declines_non_finite_icrs(mpo700, icr):
    from swmr.core.wedges import Wedges, reachable_rates

    n = mpo700.num_wheels
    assert reachable_rates(icr, Wedges(mpo700.hip_positions, [0.0] * n, [-2.0] * n, [2.0] * n,
                                       [1.0] * n, [], 0), 40.0) is None
