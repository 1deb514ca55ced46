"""Cartesian-space kinematics of an SWMR (paper section II), on plain floats.

Twists are ``twist_base_in_base`` = (x_dot [m/s], y_dot [m/s], theta_dot [rad/s]) of the base
expressed in the base frame. Rows are per wheel, in model order.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from .model import RobotModel

__all__ = [
    "bound_twist_correction", "constraint_matrix", "contact_slip", "contact_twist", "CREEP_SHARE",
    "damped_least_squares", "drive_rates", "drive_rates_from_rows", "f_row", "g_row", "no_skid_residual",
    "no_skid_steer_angles", "odometry", "odometry_from_rows", "project_to_null_space", "pull_to_band",
    "rolling_matrix", "stall_judged", "STALL_SPEED_MIN", "twist_init", "twist_speed", "Vec3", "wheel_rows",
]

Vec3 = tuple[float, float, float]


def f_row(hip: tuple[float, float], steer_offset: float, beta: float) -> Vec3:
    """f(beta_i) of eq. (1): v_t = f(beta) xi_dot + d beta_dot - r_w phi_dot.

    f(beta) = [cos beta, sin beta, d - h_y cos beta + h_x sin beta].
    """
    return _f_row(hip, steer_offset, math.cos(beta), math.sin(beta))


def g_row(hip: tuple[float, float], beta: float) -> Vec3:
    """g(beta_i) of eq. (2): lateral (no-skid) velocity v_n = g(beta) xi_dot.

    g(beta) = [-sin beta, cos beta, h_x cos beta + h_y sin beta].
    """
    return _g_row(hip, math.cos(beta), math.sin(beta))


def _f_row(hip: tuple[float, float], d: float, c: float, s: float) -> Vec3:
    """f(beta) of eq. (1) from c = cos beta and s = sin beta (shared with g by wheel_rows)."""
    return (c, s, d - hip[1] * c + hip[0] * s)


def _g_row(hip: tuple[float, float], c: float, s: float) -> Vec3:
    """g(beta) of eq. (2) from c = cos beta and s = sin beta."""
    return (-s, c, hip[0] * c + hip[1] * s)


def rolling_matrix(model: RobotModel, steer_angles: Sequence[float]) -> tuple[Vec3, ...]:
    """F(beta), the N x 3 stack of f(beta_i) rows (section II-B)."""
    d = model.steer_offset
    return tuple(f_row(h, d, b) for h, b in zip(model.hip_positions, steer_angles))


def constraint_matrix(model: RobotModel, steer_angles: Sequence[float]) -> tuple[Vec3, ...]:
    """G(beta), the N x 3 no-skid constraint matrix (eq. 3)."""
    return tuple(g_row(h, b) for h, b in zip(model.hip_positions, steer_angles))


def _dot3(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def damped_least_squares(
    rows: Sequence[Sequence[float]], rhs: Sequence[float], damping: float
) -> Vec3:
    """x = (A^T A + delta^2 I)^-1 A^T b for an N x 3 matrix A given by rows (damped pseudo-inverse).

    Solved by Cholesky of the symmetric 3x3 normal matrix, which is positive definite for
    delta > 0. This is the F_(d)^+ of eq. (6) (Nakamura-Hanafusa / Wampler damping).
    """
    a00 = a01 = a02 = a11 = a12 = a22 = 0.0
    b0 = b1 = b2 = 0.0
    for (r0, r1, r2), y in zip(rows, rhs):
        a00 += r0 * r0
        a01 += r0 * r1
        a02 += r0 * r2
        a11 += r1 * r1
        a12 += r1 * r2
        a22 += r2 * r2
        b0 += r0 * y
        b1 += r1 * y
        b2 += r2 * y
    return _solve_spd3((a00, a01, a02, a11, a12, a22), (b0, b1, b2), damping * damping)


def _solve_spd3(a: tuple[float, ...], b: Vec3, reg: float) -> Vec3:
    """Solve (A + reg I) x = b for symmetric positive semi-definite A, reg > 0 (Cholesky);
    ``a`` = (a00, a01, a02, a11, a12, a22), A's upper triangle row by row."""
    a00, a01, a02, a11, a12, a22 = a
    b0, b1, b2 = b
    l00 = math.sqrt(a00 + reg)
    l10 = a01 / l00
    l20 = a02 / l00
    l11 = math.sqrt(max(a11 + reg - l10 * l10, reg))
    l21 = (a12 - l20 * l10) / l11
    l22 = math.sqrt(max(a22 + reg - l20 * l20 - l21 * l21, reg))
    y0 = b0 / l00
    y1 = (b1 - l10 * y0) / l11
    y2 = (b2 - l20 * y0 - l21 * y1) / l22
    x2 = y2 / l22
    x1 = (y1 - l21 * x2) / l11
    x0 = (y0 - l10 * x1 - l20 * x2) / l00
    return (x0, x1, x2)


def project_to_null_space(
    constraint_rows: Sequence[Sequence[float]], twist: Sequence[float], damping: float
) -> Vec3:
    """Eq. (16): xi_ref = (I - G_(d)^+ G) xi_init, with the damped pseudo-inverse of G.

    Removes the part of ``twist`` that would make any wheel skid sideways at the steer
    angles that produced ``constraint_rows``.
    """
    gx = [_dot3(r, twist) for r in constraint_rows]
    c = damped_least_squares(constraint_rows, gx, damping)
    return (twist[0] - c[0], twist[1] - c[1], twist[2] - c[2])


def wheel_rows(
    model: RobotModel, steer_angles: Sequence[float]
) -> tuple[list[Vec3], list[Vec3]]:
    """(F rows, G rows): f(beta_i) of eq. (1) and g(beta_i) of eq. (2) for every wheel, sharing
    each wheel's cos and sin (the values of :func:`f_row` and :func:`g_row`)."""
    d = model.steer_offset
    f_rows, g_rows = [], []
    for h, b in zip(model.hip_positions, steer_angles):
        c, s = math.cos(b), math.sin(b)
        f_rows.append(_f_row(h, d, c, s))
        g_rows.append(_g_row(h, c, s))
    return f_rows, g_rows


def drive_rates_from_rows(
    rolling_rows: Sequence[Sequence[float]],
    steer_rates: Sequence[float],
    twist: Sequence[float],
    steer_offset: float,
    wheel_radius: float,
) -> list[float]:
    """Drive rates phi_dot [rad/s] of eq. (5), phi_dot_i = (f_i xi_dot + d beta_dot_i) / r_w,
    given the rows f_i of F (:func:`wheel_rows`)."""
    d, rw = steer_offset, wheel_radius
    return [(_dot3(f, twist) + d * bd) / rw for f, bd in zip(rolling_rows, steer_rates)]


def drive_rates(
    model: RobotModel,
    steer_angles: Sequence[float],
    steer_rates: Sequence[float],
    twist: Sequence[float],
) -> tuple[float, ...]:
    """Drive rates phi_dot [rad/s] of eq. (5): phi_dot_i = (f(beta_i) xi_dot + d beta_dot_i) / r_w."""
    rows = rolling_matrix(model, steer_angles)
    return tuple(
        drive_rates_from_rows(rows, steer_rates, twist, model.steer_offset, model.wheel_radius)
    )


def twist_init(
    twist_prev: Vec3,
    twist_des: Vec3,
    twist_measured: Vec3,
    gain: float,
    dt: float,
    twist_acc_des: Vec3 | None = None,
) -> Vec3:
    """The twist controller before projection (eq. 15, integrated from the last projected
    command): xi_ref,init(k) = xi_ref(k-1) + t_s K_p (xi_dot* - xi_dot).

    With ``twist_acc_des`` (beyond the paper, feed-forward) xi_ddot* is added:
    xi_ref,init(k) = xi_ref(k-1) + t_s (xi_ddot* + K_p (xi_dot* - xi_dot)).
    """
    p, c, m = twist_prev, twist_des, twist_measured
    if twist_acc_des is None:
        return (
            p[0] + dt * gain * (c[0] - m[0]),
            p[1] + dt * gain * (c[1] - m[1]),
            p[2] + dt * gain * (c[2] - m[2]),
        )
    a = twist_acc_des
    return (
        p[0] + dt * (a[0] + gain * (c[0] - m[0])),
        p[1] + dt * (a[1] + gain * (c[1] - m[1])),
        p[2] + dt * (a[2] + gain * (c[2] - m[2])),
    )


def twist_speed(twist: Sequence[float], length: float) -> float:
    """The speed measure of a twist [m/s]: max(|v|, L |theta_dot|) (the fastest a point at
    distance L from the base origin moves, within a factor 2)."""
    return max(math.hypot(twist[0], twist[1]), length * abs(twist[2]))


def bound_twist_correction(
    twist_init: Vec3, twist_prev: Vec3, twist_des: Vec3, share: float, length: float
) -> tuple[Vec3, bool]:
    """Anti-windup of eq. (15) (beyond the paper): (the twist, whether it was held).

    Each component may lie beyond xi_dot* by at most D = ``share`` max(|v*|, L |theta_dot*|)
    (linear components [m/s]; D / L for theta_dot): beyond that band it may still move
    toward xi_dot*, never further out than the band's edge or the last command. A robot that
    cannot move then holds its twist command instead of integrating it up to the limits."""
    vx, vy, w = twist_des
    band = share * max(math.hypot(vx, vy), length * abs(w))
    out = []
    held = False
    for x, p, c, d in zip(twist_init, twist_prev, twist_des, (band, band, band / length)):
        hi, lo = c + d, c - d
        y = max(hi, min(p, x)) if x > hi else min(lo, max(p, x)) if x < lo else x
        held = held or y != x
        out.append(y)
    return (out[0], out[1], out[2]), held


def pull_to_band(
    twist: Vec3, twist_prev: Vec3, twist_des: Vec3, share: float, length: float, pull: float
) -> Vec3:
    """A twist faster than the command by more than the correction band (beyond the paper):
    scaled down uniformly (ICR kept) toward (1 + ``share``) |xi_dot*| (the speed measure
    :func:`twist_speed`) by at least ``pull`` [m/s] a period below the previous twist's speed
    (the drive deceleration), so a measurement that under-reads cannot hold the command there
    (:func:`bound_twist_correction` holds it at the band's edge, not beyond)."""
    allowed = (1.0 + share) * twist_speed(twist_des, length)
    speed = twist_speed(twist, length)
    if not speed > allowed:
        return twist
    target = max(allowed, twist_speed(twist_prev, length) - pull)
    if not target < speed:
        return twist
    k = target / speed
    return (k * twist[0], k * twist[1], k * twist[2])


# A base braking while its wheels turn (the step's direction rule) keeps at least this share of
# the command's speed along its ICR: its drive direction stays defined until the wheels have
# turned (1e-6 of 1 m/s is 1 um/s).
CREEP_SHARE = 1e-6

# [m/s] a command slower than this (max(|v*|, L |theta_dot*|)) is not judged for a stall: its
# miss is within ordinary sensor noise.
STALL_SPEED_MIN = 0.05


def stall_judged(twist_des: Vec3, length: float) -> bool:
    """Whether a bounded eq. (15) correction counts toward ``TWIST_STALLED``: only for a
    command of at least :data:`STALL_SPEED_MIN` (never at a zero command, never on noise)."""
    return twist_speed(twist_des, length) >= STALL_SPEED_MIN


def no_skid_steer_angles(
    model: RobotModel, twist: Sequence[float], reference: Sequence[float] | None = None
) -> tuple[float, ...]:
    """Steer angles [rad] that satisfy the no-skid constraint G(beta) xi_dot = 0 for ``twist``.

    Each wheel heads along its hip velocity (x_dot - theta_dot h_y, y_dot + theta_dot h_x).
    The solution is defined modulo pi; with ``reference`` given, the representative nearest
    each reference angle is returned (the pi-flip rule), else the one in (-pi, pi]. A hip with
    zero velocity (the ICR on its steer axis) keeps its reference angle (0 without one).
    """
    from .geometry import reduce_mod_pi

    vx, vy, w = twist
    out = []
    for i, (hx, hy) in enumerate(model.hip_positions):
        ux, uy = vx - w * hy, vy + w * hx
        ref = 0.0 if reference is None else reference[i]
        if ux == 0.0 and uy == 0.0:
            out.append(ref)
            continue
        b = math.atan2(uy, ux)
        out.append(ref + reduce_mod_pi(b - ref) if reference is not None else b)
    return tuple(out)


def odometry(
    model: RobotModel,
    steer_angles: Sequence[float],
    steer_rates: Sequence[float],
    drive_rates_: Sequence[float],
    damping: float = 1e-3,
) -> Vec3:
    """Base twist from measured joints (eq. 6): xi_dot = F_(d)^+(beta) (r_w phi_dot - d beta_dot).

    ``damping`` is delta of Table I (0.001); it regularises the rank loss of F in pure
    translation.
    """
    return odometry_from_rows(rolling_matrix(model, steer_angles), steer_rates, drive_rates_,
                              model.steer_offset, model.wheel_radius, damping)


def odometry_from_rows(
    rolling_rows: Sequence[Sequence[float]],
    steer_rates: Sequence[float],
    drive_rates_: Sequence[float],
    steer_offset: float,
    wheel_radius: float,
    damping: float,
) -> Vec3:
    """Eq. (6) given the rows f_i of F (:func:`wheel_rows`): the twist that best fits the
    joints, F_(d)^+ (r_w phi_dot - d beta_dot)."""
    d, rw = steer_offset, wheel_radius
    rhs = [rw * p - d * bd for p, bd in zip(drive_rates_, steer_rates)]
    return damped_least_squares(rolling_rows, rhs, damping)


def no_skid_residual(
    model: RobotModel, steer_angles: Sequence[float], twist: Sequence[float]
) -> float:
    """||G(beta) xi_dot||_2 [m/s]: lateral contact velocity norm, zero for a consistent command."""
    return math.sqrt(sum(_dot3(r, twist) ** 2 for r in constraint_matrix(model, steer_angles)))


def contact_twist(
    model: RobotModel,
    steer_angles: Sequence[float],
    steer_rates: Sequence[float],
    drive_rates_: Sequence[float],
    damping: float = 1e-6,
) -> Vec3:
    """The rigid base twist that best explains the wheel motions when they may slip [m/s, rad/s].

    Least squares over both the rolling equations (eq. 1, F xi = r_w phi_dot - d beta_dot)
    and the no-skid equations (eq. 2, G xi = 0): 2N equations, rank 3 for any steer angles,
    so unlike eq. (6) (F alone, rank-deficient in pure translation) it does not amplify
    inconsistent wheel data. Equal to eq. (6) when the wheels are consistent.
    """
    d, rw = model.steer_offset, model.wheel_radius
    rows = list(rolling_matrix(model, steer_angles)) + list(constraint_matrix(model, steer_angles))
    rhs = [rw * p - d * bd for p, bd in zip(drive_rates_, steer_rates)] + [0.0] * model.num_wheels
    return damped_least_squares(rows, rhs, damping)


def contact_slip(
    model: RobotModel,
    steer_angles: Sequence[float],
    steer_rates: Sequence[float],
    drive_rates_: Sequence[float],
    twist: Sequence[float],
) -> tuple[list[float], list[float]]:
    """(lateral, longitudinal) slip velocity of each wheel contact [m/s] for a base ``twist``:
    lateral = g_i(beta) xi (eq. 2 residual), longitudinal = f_i(beta) xi - (r_w phi_dot - d
    beta_dot) (eq. 1 residual)."""
    d, rw = model.steer_offset, model.wheel_radius
    lat, lon = [], []
    for h, b, bd, p in zip(model.hip_positions, steer_angles, steer_rates, drive_rates_):
        lat.append(_dot3(g_row(h, b), twist))
        lon.append(_dot3(f_row(h, d, b), twist) - (rw * p - d * bd))
    return lat, lon
