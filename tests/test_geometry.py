import math

from hypothesis import given, settings, strategies as st

from swmr.core.geometry import integrate_pose_se2, reduce_mod_pi, wrap_to_pi

angles = st.floats(-50.0, 50.0, allow_nan=False)


@given(angles)
def test_wrap_to_pi_range_and_congruence(a):
    w = wrap_to_pi(a)
    assert -math.pi < w <= math.pi
    k = (a - w) / (2 * math.pi)
    assert abs(k - round(k)) < 1e-9


@given(angles)
def test_reduce_mod_pi_range_and_congruence(a):
    r = reduce_mod_pi(a)
    assert -math.pi / 2 - 1e-12 <= r <= math.pi / 2 + 1e-12
    k = (a - r) / math.pi
    assert abs(k - round(k)) < 1e-9


def test_wrap_edges():
    assert wrap_to_pi(math.pi) == math.pi
    assert wrap_to_pi(-math.pi) == math.pi
    assert wrap_to_pi(3 * math.pi) == math.pi


@settings(max_examples=50, deadline=None)
@given(
    st.floats(-1, 1), st.floats(-1, 1), st.floats(-3, 3), st.floats(-math.pi, math.pi), st.floats(0.001, 2.0)
)
def test_se2_integration_matches_fine_euler(vx, vy, w, th0, dt):
    exact = integrate_pose_se2((0.3, -0.2, th0), (vx, vy, w), dt)
    # Simpson quadrature of the world velocity R(theta0 + w t) v, which is exact in theta.
    n = 2000
    h = dt / n
    x, y = 0.3, -0.2
    for k in range(n + 1):
        wk = 1 if k in (0, n) else (4 if k % 2 else 2)
        th = th0 + w * k * h
        x += wk * h / 3 * (vx * math.cos(th) - vy * math.sin(th))
        y += wk * h / 3 * (vx * math.sin(th) + vy * math.cos(th))
    th = th0 + w * dt
    assert math.isclose(exact[0], x, abs_tol=1e-8)
    assert math.isclose(exact[1], y, abs_tol=1e-8)
    assert math.isclose(exact[2], th, abs_tol=1e-12)


def test_se2_straight_and_circle():
    assert integrate_pose_se2((0, 0, 0), (1.0, 0.0, 0.0), 2.0) == (2.0, 0.0, 0.0)
    # Quarter circle of radius 1 about (0, 1): from origin heading +x to (1, 1).
    x, y, th = integrate_pose_se2((0, 0, 0), (1.0, 0.0, 1.0), math.pi / 2)
    assert math.isclose(x, 1.0) and math.isclose(y, 1.0) and math.isclose(th, math.pi / 2)
