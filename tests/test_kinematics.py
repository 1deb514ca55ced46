import math

import pytest
from hypothesis import assume, given, settings, strategies as st

import swmr
from swmr.core import icr as I
from swmr.core import kinematics as K
from conftest import ROBOTS

twists = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-2, 2))


def far_from_hips(model, twist, margin=1e-2):
    p = I.icr_of_twist(twist)
    return p is None or min(math.dist(p, h) for h in model.hip_positions) > margin


# Canonical cases on the MPO-700 (wpimath's: straight, strafe, spin, rotate about a corner).
def test_straight(mpo700):
    tw = (0.5, 0.0, 0.0)
    betas = K.no_skid_steer_angles(mpo700, tw)
    assert betas == (0.0,) * 4
    assert K.drive_rates(mpo700, betas, (0.0,) * 4, tw) == pytest.approx((0.5 / 0.09,) * 4)


def test_strafe(mpo700):
    tw = (0.0, 0.3, 0.0)
    betas = K.no_skid_steer_angles(mpo700, tw)
    assert betas == pytest.approx((math.pi / 2,) * 4)
    assert K.drive_rates(mpo700, betas, (0.0,) * 4, tw) == pytest.approx((0.3 / 0.09,) * 4)


def test_spin_in_place(mpo700):
    tw = (0.0, 0.0, 1.0)
    betas = K.no_skid_steer_angles(mpo700, tw)
    # Each wheel perpendicular to its hip vector; tangential speed |h| w, plus d w from the offset.
    r = math.hypot(0.24, 0.19)
    for (hx, hy), b in zip(mpo700.hip_positions, betas):
        assert math.cos(b) * hx + math.sin(b) * hy == pytest.approx(0.0, abs=1e-12)
    drives = K.drive_rates(mpo700, betas, (0.0,) * 4, tw)
    assert drives == pytest.approx(((r + 0.045) / 0.09,) * 4)


def test_rotation_about_front_left_hip(mpo700):
    hx, hy = mpo700.hip_positions[0]
    tw = (0.5 * hy, -0.5 * hx, 0.5)
    betas = K.no_skid_steer_angles(mpo700, tw)
    drives = K.drive_rates(mpo700, betas, (0.0,) * 4, tw)
    # Wheel 1 sits on the ICR: it only spins about its steer axis, with the offset d.
    assert drives[0] == pytest.approx(0.5 * 0.045 / 0.09)
    # Wheel 3, diagonally opposite, rolls at |h3 - h1| w plus the offset term.
    assert drives[2] == pytest.approx((0.5 * math.hypot(0.48, 0.38) + 0.5 * 0.045) / 0.09)
    assert K.no_skid_residual(mpo700, betas, tw) == pytest.approx(0.0, abs=1e-12)


def test_forward_kinematics_canonical(mpo700):
    for tw in [(0.5, 0, 0), (0, 0.3, 0), (0, 0, 1.0), (0.1, -0.2, 0.5)]:
        betas = K.no_skid_steer_angles(mpo700, tw)
        drives = K.drive_rates(mpo700, betas, (0.0,) * 4, tw)
        assert K.odometry(mpo700, betas, (0.0,) * 4, drives, damping=1e-9) == pytest.approx(tw, abs=1e-9)


def test_flip_reverses_drive(mpo700):
    tw = (0.3, 0.1, 0.2)
    betas = K.no_skid_steer_angles(mpo700, tw)
    flipped = tuple(b + math.pi for b in betas)
    a = K.drive_rates(mpo700, betas, (0.0,) * 4, tw)
    b = K.drive_rates(mpo700, flipped, (0.0,) * 4, tw)
    assert K.no_skid_residual(mpo700, flipped, tw) == pytest.approx(0.0, abs=1e-12)
    # f(beta + pi) = -f(beta) + [0, 0, 2d]
    for x, y in zip(a, b):
        assert y == pytest.approx(-x + 2 * 0.045 * tw[2] / 0.09)


@pytest.mark.parametrize("name", sorted(ROBOTS))
@settings(max_examples=300, deadline=None)
@given(tw=twists, steer_rates=st.lists(st.floats(-2, 2), min_size=6, max_size=6))
def test_inverse_forward_round_trip(name, tw, steer_rates):
    """Odometry (eq. 6) inverts the drive model (eq. 5), steer rates included."""
    model = ROBOTS[name]()
    assume(abs(tw[2]) > 0.1 and far_from_hips(model, tw))
    betas = K.no_skid_steer_angles(model, tw)
    steer_rates = steer_rates[: model.num_wheels]
    drives = K.drive_rates(model, betas, steer_rates, tw)
    back = K.odometry(model, betas, steer_rates, drives, damping=1e-9)
    assert back == pytest.approx(tw, abs=1e-7)


@pytest.mark.parametrize("name", sorted(ROBOTS))
@settings(max_examples=100, deadline=None)
@given(speed=st.floats(0.01, 2.0), direction=st.floats(-math.pi, math.pi))
def test_translation_round_trip_with_table1_damping(name, speed, direction):
    """In pure translation F loses rank; the damped pseudo-inverse (delta = 1e-3) still
    recovers the twist because the lost direction (lateral skid) is not excited."""
    model = ROBOTS[name]()
    tw = (speed * math.cos(direction), speed * math.sin(direction), 0.0)
    betas = K.no_skid_steer_angles(model, tw)
    zeros = (0.0,) * model.num_wheels
    back = K.odometry(model, betas, zeros, K.drive_rates(model, betas, zeros, tw))
    assert back == pytest.approx(tw, abs=1e-6)


@pytest.mark.parametrize("name", sorted(ROBOTS))
@settings(max_examples=300, deadline=None)
@given(tw=twists, flips=st.lists(st.integers(-2, 2), min_size=6, max_size=6))
def test_inverse_model_has_no_skid(name, tw, flips):
    model = ROBOTS[name]()
    betas = K.no_skid_steer_angles(model, tw)
    betas = tuple(b + k * math.pi for b, k in zip(betas, flips))
    assert K.no_skid_residual(model, betas, tw) <= 1e-12 * (1 + max(map(abs, tw)))


@settings(max_examples=300, deadline=None)
@given(
    x=st.floats(-2, 2), y=st.floats(-2, 2), flips=st.lists(st.integers(-3, 3), min_size=6, max_size=6),
    name=st.sampled_from(sorted(ROBOTS)),
)
def test_icr_to_angles_to_icr(x, y, flips, name):
    model = ROBOTS[name]()
    assume(min(math.dist((x, y), h) for h in model.hip_positions) > 1e-2)
    betas = [I.steer_angle_to_icr(h, (x, y)) + k * math.pi for h, k in zip(model.hip_positions, flips)]
    p = I.current_icr(model.hip_positions, betas, 0.005, 10.0)
    assert p == pytest.approx((x, y), abs=1e-8)
    for h, b in zip(model.hip_positions, betas):
        # Side: +1 exactly when the angle is the eq. (13) one modulo 2 pi.
        assert I.side_of_axle(h, b, (x, y)) * I.side_of_axle(h, b + math.pi, (x, y)) == -1


def test_current_icr_parallel_wheels_far_branch():
    hips = swmr.robots.mpo700().hip_positions
    assert I.current_icr(hips, [0.0] * 4, 0.005, 10.0) == pytest.approx((0.0, 10.0))
    assert I.current_icr(hips, [math.pi / 2] * 4, 0.005, 10.0) == pytest.approx((-10.0, 0.0))
    # Flipped wheels are parallel lines too.
    assert I.current_icr(hips, [0.0, math.pi, 0.0, -math.pi], 0.005, 10.0) == pytest.approx((0.0, 10.0))
    # Nearly parallel (intersection 40 m away) is clipped to R_inf.
    p = I.current_icr(hips, [0.0, 0.0, 0.006, 0.006], 0.005, 10.0)
    assert max(abs(p[0]), abs(p[1])) == pytest.approx(10.0)


def test_desired_icr_eq7():
    assert I.desired_icr((0.0, 0.0, 1.0), 10.0, 1e-9) == pytest.approx((0.0, 0.0))
    assert I.desired_icr((0.1, -0.2, 0.5), 1e6, 1e-9) == pytest.approx((0.4, 0.2), rel=1e-6)
    assert I.desired_icr((0.1, -0.2, 0.5), 10.0, 1e-9) == pytest.approx(
        (10 * math.tanh(0.04), 10 * math.tanh(0.02)), rel=1e-6
    )
    # Pure translation: component saturation goes to a corner, norm saturation keeps the direction.
    cx, cy = I.desired_icr((0.2, 0.1, 0.0), 10.0, 1e-9, "component")
    assert (cx, cy) == pytest.approx((-10.0, 10.0))
    nx, ny = I.desired_icr((0.2, 0.1, 0.0), 10.0, 1e-9, "norm")
    assert math.hypot(nx, ny) == pytest.approx(10.0)
    assert math.atan2(ny, nx) == pytest.approx(math.atan2(0.2, -0.1))


@settings(max_examples=200, deadline=None)
@given(tw=twists, acc=twists)
def test_eq8_is_the_derivative_of_eq7(tw, acc):
    assume(abs(tw[2]) > 0.2)
    big = 1e9  # no saturation: eq. (8) must be the exact time derivative of eq. (7)
    h = 1e-6
    p1 = I.desired_icr(tuple(v + h * a for v, a in zip(tw, acc)), big, 1e-12)
    p0 = I.desired_icr(tuple(v - h * a for v, a in zip(tw, acc)), big, 1e-12)
    num = ((p1[0] - p0[0]) / (2 * h), (p1[1] - p0[1]) / (2 * h))
    assert I.desired_icr_rate(tw, acc, big, 1e-12) == pytest.approx(num, rel=1e-4, abs=1e-5)


def test_singularity_push_crosses_the_hip():
    hip = (0.24, 0.19)
    beta = 0.3
    n = (-math.sin(beta), math.cos(beta))
    curr = (hip[0] - 0.01 * n[0], hip[1] - 0.01 * n[1])
    ref = I.singularity_push(curr, hip, beta, 0.015)
    assert math.dist(ref, hip) == pytest.approx(0.02)
    assert (ref[0] - hip[0]) * n[0] + (ref[1] - hip[1]) * n[1] == pytest.approx(0.02)


def test_steer_angle_at_hip_is_undefined():
    assert I.steer_angle_to_icr((0.1, 0.2), (0.1, 0.2)) is None
    assert I.steer_angle_to_icr((0.0, 0.0), (0.0, 1.0)) == pytest.approx(0.0)
