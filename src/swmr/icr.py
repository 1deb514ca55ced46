"""The instantaneous centre of rotation (ICR) in the base frame (paper section III-A/B).

All points are ``icr_in_base`` = (X [m], Y [m]). A wheel at steer angle beta has its axle
line through its hip h along n(beta) = (-sin beta, cos beta); eq. (13) places the ICR on the
positive ray h + rho n(beta), rho > 0. Plain floats only: these run inside the control step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from .geometry import sign

Point = tuple[float, float]


def _saturate(x: float, limit: float) -> float:
    return limit * math.tanh(x / limit)


def _saturate_norm(x: float, y: float, limit: float) -> Point:
    r = math.hypot(x, y)
    if r == 0.0 or not math.isfinite(r):
        if math.isinf(r):  # direction of an infinite vector: keep signs of the infinite parts
            ux = math.copysign(1.0, x) if math.isinf(x) else 0.0
            uy = math.copysign(1.0, y) if math.isinf(y) else 0.0
            n = math.hypot(ux, uy)
            return (limit * ux / n, limit * uy / n)
        return (0.0, 0.0)
    k = limit * math.tanh(r / limit) / r
    return (k * x, k * y)


def desired_icr(
    twist: Sequence[float], icr_radius_max: float, icr_eps: float, saturation: str = "component"
) -> Point:
    """Desired ICR* from the desired twist (eq. 7).

    X* = R_inf tanh((-y_dot / (theta_dot + sign(theta_dot) delta_1)) / R_inf),
    Y* = R_inf tanh(( x_dot / (theta_dot + sign(theta_dot) delta_1)) / R_inf).

    ``saturation="component"`` is the paper's literal per-component tanh; it sends a pure
    translation to a corner (+-R_inf, +-R_inf), distorting its direction. ``"norm"``
    saturates the length of (X*, Y*) with the same tanh and keeps the direction.
    """
    vx, vy, w = twist
    den = w + sign(w) * icr_eps
    x, y = -vy / den, vx / den
    if saturation == "component":
        return (_saturate(x, icr_radius_max), _saturate(y, icr_radius_max))
    return _saturate_norm(x, y, icr_radius_max)


def desired_icr_rate(
    twist: Sequence[float],
    twist_acc: Sequence[float],
    icr_rate_max: float,
    icr_eps: float,
    saturation: str = "component",
) -> Point:
    """Desired ICR velocity from the desired twist and its derivative (eq. 8) [m/s].

    X_dot* = V_max tanh(((-y_ddot theta_dot + y_dot theta_ddot) / (theta_dot^2 + delta_1)) / V_max),
    Y_dot* = V_max tanh((( x_ddot theta_dot - x_dot theta_ddot) / (theta_dot^2 + delta_1)) / V_max).
    """
    vx, vy, w = twist
    ax, ay, aw = twist_acc
    den = w * w + icr_eps
    x = (-ay * w + vy * aw) / den
    y = (ax * w - vx * aw) / den
    if saturation == "component":
        return (_saturate(x, icr_rate_max), _saturate(y, icr_rate_max))
    return _saturate_norm(x, y, icr_rate_max)


def axle_intersection(
    hip_i: Point, beta_i: float, hip_j: Point, beta_j: float
) -> Point | None:
    """Intersection of two axle lines in normal form t(beta) . (P - h) = 0 (corrected eq. 9).

    Returns None for parallel lines. The normal form has no tan(), so it is regular at
    beta = +-pi/2 where the paper's printed form blows up.
    """
    ci, si = math.cos(beta_i), math.sin(beta_i)
    cj, sj = math.cos(beta_j), math.sin(beta_j)
    det = ci * sj - si * cj
    if det == 0.0:
        return None
    bi = ci * hip_i[0] + si * hip_i[1]
    bj = cj * hip_j[0] + sj * hip_j[1]
    return ((bi * sj - si * bj) / det, (ci * bj - cj * bi) / det)


def current_icr(
    hips: Sequence[Point],
    steer_angles: Sequence[float],
    parallel_threshold: float,
    icr_radius_max: float,
) -> Point:
    """Current ICR from steer angles (eq. 9, corrected as in PAPER_NOTES).

    The pair (i, j) whose axle *lines* differ most, |wrap_pi(beta_i - beta_j)| in [0, pi/2],
    is intersected. If even that difference is below beta_th (``parallel_threshold``) the
    wheels are parallel and the ICR is far along the axle: R_inf (-sin beta_i, cos beta_i).
    Each coordinate is finally clipped to +-R_inf.
    """
    n = len(steer_angles)
    best, bi, bj = -1.0, 0, 1
    pi = math.pi
    half_pi = 0.5 * pi
    for i in range(n):
        bi_ = steer_angles[i]
        for j in range(i + 1, n):
            x = bi_ - steer_angles[j]
            # |reduce_mod_pi(x)|, inlined (N^2 loop); within +-pi/2 round(x / pi) is 0.
            if -half_pi < x < half_pi:
                diff = x if x >= 0.0 else -x
            else:
                diff = abs(x - pi * round(x / pi))
            if diff > best:
                best, bi, bj = diff, i, j
    r = icr_radius_max
    p = None
    if best >= parallel_threshold:
        p = axle_intersection(hips[bi], steer_angles[bi], hips[bj], steer_angles[bj])
    if p is None:
        b = steer_angles[bi]
        return (-r * math.sin(b), r * math.cos(b))
    return (min(max(p[0], -r), r), min(max(p[1], -r), r))


def side_of_axle(hip: Point, beta: float, icr: Point) -> float:
    """epsilon_i = sign(n(beta_i) . (ICR - h_i)): +1 if the ICR is on the positive axle ray."""
    return sign(-math.sin(beta) * (icr[0] - hip[0]) + math.cos(beta) * (icr[1] - hip[1]))


def nearest_hip(hips: Sequence[Point], icr: Point) -> tuple[int, float]:
    """Index of the hip nearest to ``icr`` and its distance [m]."""
    best_i, best_d = 0, math.inf
    for i, h in enumerate(hips):
        dd = math.hypot(icr[0] - h[0], icr[1] - h[1])
        if dd < best_d:
            best_i, best_d = i, dd
    return best_i, best_d


def singularity_push(icr_curr: Point, hip: Point, beta_s: float, zone_radius: float) -> Point:
    """ICR_ref when ICR_curr is inside a hip's singular zone (eq. 11, corrected).

    ICR_ref = ICR_curr + 2 R_zone sigma n(beta_s), with sigma = sign(n(beta_s) . (h_s - ICR_curr)):
    the ICR is pushed along the singular wheel's axle *through* the hip to the far side of the
    zone, so the singular steer joint barely moves.
    """
    nx, ny = -math.sin(beta_s), math.cos(beta_s)
    sgm = sign(nx * (hip[0] - icr_curr[0]) + ny * (hip[1] - icr_curr[1]))
    k = 2.0 * zone_radius * sgm
    return (icr_curr[0] + k * nx, icr_curr[1] + k * ny)


def steer_angle_to_icr(hip: Point, icr: Point) -> float | None:
    """Steer angle putting ``icr`` on the positive axle ray (eq. 13).

    beta = atan2(Y - h_y, X - h_x) - pi/2. Returns None when the ICR is on the hip itself
    (within 1e-9 m), where the angle is undefined.
    """
    dx, dy = icr[0] - hip[0], icr[1] - hip[1]
    if abs(dx) <= 1e-9 and abs(dy) <= 1e-9:
        return None
    return math.atan2(dy, dx) - 0.5 * math.pi


def icr_of_twist(twist: Sequence[float]) -> Point | None:
    """Exact ICR (-y_dot/theta_dot, x_dot/theta_dot) of a twist; None for a pure translation."""
    vx, vy, w = twist
    if w == 0.0:
        return None
    return (-vy / w, vx / w)
