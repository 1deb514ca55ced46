import math

import pytest
from hypothesis import given, strategies as st

import swmr
from swmr.simulation.trajectories import tc4b


def test_tc4b_endpoints_and_c2_joins():
    assert tc4b(1.0, 3.0, 2.0, 6.0, 1.0) == (1.0, 0.0)
    assert tc4b(1.0, 3.0, 2.0, 6.0, 7.0) == (3.0, 0.0)
    h = 1e-6
    for tj in (2.0, 2.4, 5.6, 6.0):  # both blend joins and both ends
        (v0, d0), (v1, d1) = tc4b(1.0, 3.0, 2.0, 6.0, tj - h), tc4b(1.0, 3.0, 2.0, 6.0, tj + h)
        assert v0 == pytest.approx(v1, abs=1e-5)
        assert d0 == pytest.approx(d1, abs=1e-4)
    # Zero derivative at both ends, constant slope in the middle.
    assert tc4b(1.0, 3.0, 2.0, 6.0, 2.0 + 1e-9)[1] == pytest.approx(0.0, abs=1e-6)
    assert tc4b(1.0, 3.0, 2.0, 6.0, 4.0)[1] == pytest.approx(2.0 / 3.6)
    assert tc4b(1.0, 3.0, 2.0, 6.0, 4.0)[0] == pytest.approx(2.0)  # symmetric profile


@given(st.floats(2.0, 6.0))
def test_tc4b_derivative_is_consistent(t):
    h = 1e-6
    num = (tc4b(0.0, -0.24, 2.0, 6.0, t + h)[0] - tc4b(0.0, -0.24, 2.0, 6.0, t - h)[0]) / (2 * h)
    assert tc4b(0.0, -0.24, 2.0, 6.0, t)[1] == pytest.approx(num, abs=1e-6)


def test_benchmark_segments(mpo700):
    traj = swmr.BenchmarkTrajectory(mpo700)
    hx2, hy2 = mpo700.hip_positions[1]
    assert traj(0.0)[0] == pytest.approx((0.5 * (hx2**2 + hy2), 0.0, 0.5))
    assert traj(7.0)[0] == pytest.approx((0.5 * 0.19, -0.5 * 0.24, 0.5))  # about hip 1
    assert traj(9.0)[0] == (0.2, 0.1, 0.0)
    for t, k in ((11, 0), (13, 1), (15, 2), (17, 3), (19, 1), (21, 0), (23, 3), (25, 2), (27, 0)):
        icr = swmr.core.icr.icr_of_twist(traj(float(t))[0])
        assert icr == pytest.approx(mpo700.hip_positions[k])
    assert traj(29.0) == ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    # Parabola: ICR on Y = (X - hx2)^2 + hy2, vertex at hip 2 at the end, continuous at t = 2.
    for t in (2.0, 3.0, 4.5, 5.99):
        x, y = swmr.core.icr.icr_of_twist(traj(t)[0])
        assert y == pytest.approx((x - hx2) ** 2 + hy2)
    assert traj(2.0)[0] == pytest.approx(traj(1.999)[0])


@given(st.floats(2.01, 5.99))
def test_benchmark_acceleration_is_the_derivative(t):
    traj = swmr.BenchmarkTrajectory(swmr.robots.mpo700())
    h = 1e-6
    (a, _), (b, _) = traj(t + h), traj(t - h)
    num = [(x - y) / (2 * h) for x, y in zip(a, b)]
    assert traj(t)[1] == pytest.approx(num, abs=1e-5)


def test_random_commands_seeded_and_complete(mpo700):
    a = swmr.RandomCommands(mpo700, duration=100.0, seed=3)
    b = swmr.RandomCommands(mpo700, duration=100.0, seed=3)
    c = swmr.RandomCommands(mpo700, duration=100.0, seed=4)
    assert a.segments == b.segments != c.segments
    assert {k for _, _, k in a.segments} == set(swmr.RandomCommands.KINDS)
    for t0, tw, kind in a.segments:
        assert a(t0) == (tw, (0.0, 0.0, 0.0))
        if kind == "huge":
            assert max(map(abs, tw)) > 1e10
        if kind == "tiny":
            assert 0 < max(map(abs, tw)) < 1e-9
        if kind == "hip":
            assert swmr.core.icr.icr_of_twist(tw) in [pytest.approx(h) for h in mpo700.hip_positions]
        if kind == "translation":
            assert tw[2] == 0.0 and math.hypot(*tw[:2]) > 0


def test_plausible_random_commands_stay_within_the_wheels_drive_limit(robot):
    """No tiny or huge twists, and no wheel contact asked to move faster than 0.9 r_w phi_max
    (1 m/s without a drive limit): the rim speed |v + omega x (h - d n)| bounded over any beta
    by |v + omega x h| + |omega| d."""
    traj = swmr.RandomCommands.plausible(robot, duration=300.0, seed=5)
    assert {k for _, _, k in traj.segments} == {"hip", "translation", "zero", "general"}
    limit = 0.9 * (robot.wheel_radius * robot.drive_rate_max if math.isfinite(robot.drive_rate_max) else 1.0)
    for _, (vx, vy, w), _ in traj.segments:
        for hx, hy in robot.hip_positions:
            assert math.hypot(vx - w * hy, vy + w * hx) + abs(w) * robot.steer_offset <= limit
    # The stress profile is the unchanged default: same segments as before the profiles existed.
    stress = swmr.RandomCommands(robot, duration=300.0, seed=5)
    assert stress.kinds == swmr.RandomCommands.KINDS and {k for _, _, k in stress.segments} == set(stress.kinds)
    with pytest.raises(swmr.ConfigError, match="RandomCommands.kinds"):
        swmr.RandomCommands(robot, duration=1.0, kinds=("huge", "warp"))

