"""Planar geometry helpers on plain floats (no numpy: these run inside the control step).

Angles wrap in exactly one place (:func:`wrap_to_pi`) and the pi-flip rule lives in exactly
one place (:func:`reduce_mod_pi`).
"""

from __future__ import annotations

import math

__all__ = [
    "HALF_PI", "integrate_pose_se2", "pi_turns", "reduce_mod_pi", "sign", "TWO_PI", "wrap_to_pi",
]

TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi


def wrap_to_pi(angle: float) -> float:
    """Wrap an angle [rad] to the interval (-pi, pi]: angle - 2 pi k for the nearest k.

    Exact (IEEE remainder, no rounding); -pi is returned as pi."""
    a = math.remainder(angle, TWO_PI)
    return math.pi if a == -math.pi else a


def pi_turns(angle: float) -> int:
    """The number k of half turns that :func:`reduce_mod_pi` removes: round(angle / pi).

    An odd k means the reduced angle points the wheel the other way (drive reversed)."""
    if -HALF_PI < angle < HALF_PI:
        return 0  # what round() gives there (|angle / pi| <= 0.49999999999999994), cheaper
    return round(angle / math.pi)


def reduce_mod_pi(angle: float, turns: int | None = None) -> float:
    """Reduce an angle [rad] modulo pi to [-pi/2, pi/2] (the pi-flip rule, corrected eq. 14).

    A steerable wheel at beta and at beta + pi lies on the same axle line; driving it in
    reverse gives the same contact velocity. ``delta - pi*round(delta/pi)`` covers the cases
    l = 1 and l = 2 of the paper's eq. (14) and any multi-turn angle. ``turns`` is
    :func:`pi_turns` of ``angle`` when the caller has it already.
    """
    if turns is None:
        turns = pi_turns(angle)
    return angle - math.pi * turns if turns else angle  # angle - 0.0 is angle, bit for bit


def sign(x: float) -> float:
    """Sign with sign(0) = +1, as in the paper's eq. (7)."""
    return 1.0 if x >= 0.0 else -1.0


def integrate_pose_se2(
    pose_base_in_world: tuple[float, float, float],
    twist_base_in_base: tuple[float, float, float],
    dt: float,
) -> tuple[float, float, float]:
    """Exact SE(2) integration of a constant body twist over ``dt`` [s].

    ``pose_base_in_world`` is (x [m], y [m], theta [rad]); ``twist_base_in_base`` is
    (vx [m/s], vy [m/s], omega [rad/s]) expressed in the base frame. The base moves on a
    circular arc (or a straight line when omega = 0); this is the exponential map of se(2).
    """
    x, y, th = pose_base_in_world
    vx, vy, w = twist_base_in_base
    a = w * dt
    if abs(a) < 1e-9:
        # Series of sin(a)/a and (1 - cos a)/a around 0: exact to rounding for |a| < 1e-9.
        s_a = 1.0 - a * a / 6.0
        c_a = 0.5 * a
    else:
        s_a = math.sin(a) / a
        c_a = (1.0 - math.cos(a)) / a
    dx_b = (vx * s_a - vy * c_a) * dt
    dy_b = (vx * c_a + vy * s_a) * dt
    c, s = math.cos(th), math.sin(th)
    return (x + c * dx_b - s * dy_b, y + s * dx_b + c * dy_b, th + a)
