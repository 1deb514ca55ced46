"""The instantaneous centre of rotation (ICR) in the base frame (paper section III-A/B).

All points are ``icr_in_base`` = (X [m], Y [m]). A wheel at steer angle beta has its axle
line through its hip h along n(beta) = (-sin beta, cos beta); eq. (13) places the ICR on the
positive ray h + rho n(beta), rho > 0. Plain floats only: these run inside the control step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

from .geometry import reduce_mod_pi, sign

__all__ = [
    "axle_intersection", "current_icr", "desired_icr", "desired_icr_rate", "hips_by_distance",
    "ICR_AT_HIP_TOL", "icr_of_twist", "icr_reference", "icr_velocity_step", "is_exact_translation",
    "is_pure_translation", "least_squares_icr", "Point", "rates_toward_angles", "ReferenceRule",
    "SETTLE_ON_HIP_TOL", "settle_target", "side_of_axle", "singularity_push", "steer_angle_to_icr",
    "steer_rates_toward", "TRANSLATION_RADIUS_FRACTION", "zone_reference", "ZoneRule",
]

Point = tuple[float, float]

ICR_AT_HIP_TOL = 1e-9  # [m] an ICR this close to a hip (per coordinate) is on it (eq. 13)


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
    """Current ICR from steer angles (eq. 9, corrected: docs/concepts/pipeline.md).

    The pair (i, j) whose axle *lines* differ most, |wrap_pi(beta_i - beta_j)| in [0, pi/2],
    is intersected. If even that difference is below beta_th (``parallel_threshold``) the
    wheels are parallel and the ICR is far along the axle: R_inf (-sin beta_i, cos beta_i).
    Each coordinate is finally clipped to +-R_inf.
    """
    n = len(steer_angles)
    best, bi, bj = -1.0, 0, 1
    for i in range(n):
        bi_ = steer_angles[i]
        for j in range(i + 1, n):
            diff = abs(reduce_mod_pi(bi_ - steer_angles[j]))  # angle between the axle lines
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


def hips_by_distance(hips: Sequence[Point], icr: Point) -> list[tuple[float, int]]:
    """(distance [m], index) of every hip from ``icr``, nearest first (ties: lower index)."""
    return sorted([(math.hypot(icr[0] - h[0], icr[1] - h[1]), i) for i, h in enumerate(hips)])


def singularity_push(icr_current: Point, hip: Point, beta_s: float, zone_radius: float) -> Point:
    """ICR_ref when ICR_curr is inside a hip's singular zone (eq. 11, corrected).

    ICR_ref = ICR_curr + 2 R_zone sigma n(beta_s), with sigma = sign(n(beta_s) . (h_s - ICR_curr)):
    the ICR is pushed along the singular wheel's axle *through* the hip to the far side of the
    zone, so the singular steer joint barely moves.
    """
    nx, ny = -math.sin(beta_s), math.cos(beta_s)
    sgm = sign(nx * (hip[0] - icr_current[0]) + ny * (hip[1] - icr_current[1]))
    k = 2.0 * zone_radius * sgm
    return (icr_current[0] + k * nx, icr_current[1] + k * ny)


def steer_angle_to_icr(hip: Point, icr: Point, tol: float = ICR_AT_HIP_TOL) -> float | None:
    """Steer angle putting ``icr`` on the positive axle ray (eq. 13).

    beta = atan2(Y - h_y, X - h_x) - pi/2. Returns None when the ICR is on the hip itself
    (within ``tol`` per coordinate, 1e-9 m by default), where the angle is undefined.
    """
    dx, dy = icr[0] - hip[0], icr[1] - hip[1]
    if abs(dx) <= tol and abs(dy) <= tol:
        return None
    return math.atan2(dy, dx) - 0.5 * math.pi


def icr_of_twist(twist: Sequence[float]) -> Point | None:
    """Exact ICR (-y_dot/theta_dot, x_dot/theta_dot) of a twist; None for a pure translation."""
    vx, vy, w = twist
    if w == 0.0:
        return None
    return (-vy / w, vx / w)


SETTLE_ON_HIP_TOL = 1e-12  # [m] ICR_curr this close to a hip has no direction from it


def settle_target(
    icr_desired: Point,
    icr_current: Point,
    hips: Sequence[Point],
    anchor: Sequence[float],
    zone_radius: float,
) -> tuple[Point, int] | None:
    """The settling rule (beyond the paper): where ICR* moves when it lies in a singular zone.

    A desired ICR inside hip j's zone (radius R_zone) is moved to the zone's boundary on the
    side of ICR_curr (along wheel j's axle when ICR_curr is on the hip): (that point, j). None
    when ICR* is in no zone. Rotation about a hip then settles R_zone from it instead of being thrown across
    the zone by eq. (11) every few samples.
    """
    for j, h in enumerate(hips):
        dx, dy = icr_desired[0] - h[0], icr_desired[1] - h[1]
        if dx * dx + dy * dy < zone_radius * zone_radius:
            ux, uy = icr_current[0] - h[0], icr_current[1] - h[1]
            norm = math.hypot(ux, uy)
            if norm < SETTLE_ON_HIP_TOL:  # on the hip: leave along its axle
                ux, uy, norm = -math.sin(anchor[j]), math.cos(anchor[j]), 1.0
            return (h[0] + zone_radius * ux / norm, h[1] + zone_radius * uy / norm), j
    return None


def icr_velocity_step(
    icr_current: Point,
    icr_desired: Point,
    icr_rate_desired: Point,
    gain: float,
    dt: float,
    rate_max: float | None = None,
    radius_max: float | None = None,
) -> Point:
    """ICR_ref of the ICR velocity controller (eq. 10, integrated from ICR_curr).

    ICR_dot_ref = ICR_dot* + lambda (ICR* - ICR_curr); ICR_ref = ICR_curr + t_s ICR_dot_ref.
    With ``rate_max`` and ``radius_max`` (beyond the paper, ``icr_saturation="norm"``) the ICR
    velocity is bounded as a whole by V_dot_max and ICR_ref kept within R_inf of the base, so a
    high gain cannot throw the ICR through infinity (wheel lines crossing parallel) onto the
    opposite side.
    """
    vx = icr_rate_desired[0] + gain * (icr_desired[0] - icr_current[0])
    vy = icr_rate_desired[1] + gain * (icr_desired[1] - icr_current[1])
    if rate_max is None or radius_max is None:
        return (icr_current[0] + dt * vx, icr_current[1] + dt * vy)
    speed = math.hypot(vx, vy)
    if speed > rate_max:
        k = rate_max / speed
        vx, vy = vx * k, vy * k
    x, y = icr_current[0] + dt * vx, icr_current[1] + dt * vy
    r = math.hypot(x, y)
    if r > radius_max:
        k = radius_max / r
        x, y = x * k, y * k
    return (x, y)


class ZoneRule(NamedTuple):
    """Eq. (11)'s singular zones: their radius R_zone [m], and the settling rule beyond the
    paper (``settle``: a desired ICR inside a zone settles on its boundary; ``own_hip``: only
    for ICR*'s own hip)."""

    radius: float
    settle: bool = False
    own_hip: bool = False


class ReferenceRule(NamedTuple):
    """Eq. (10)'s gain lambda [1/s] and period t_s [s], the singular zones (eq. 11), and the
    bounds of :func:`icr_velocity_step` (``rate_max``, ``radius_max``; None: unbounded)."""

    gain: float
    dt: float
    zone: ZoneRule
    rate_max: float | None = None
    radius_max: float | None = None


def zone_reference(
    icr_current: Point,
    icr_desired: Point,
    hips: Sequence[Point],
    anchor: Sequence[float],
    nearest: tuple[float, int],
    zone: ZoneRule,
) -> tuple[Point | None, Point | None]:
    """What the singular zones decide of ICR_ref: (ICR_ref by eq. 11 or the settling rule,
    or None for eq. 10; the settled ICR* that eq. 10 then aims at with zero velocity, or None).

    ``nearest`` is (distance, index) of the hip nearest ICR_curr. With ``zone.settle`` (beyond
    the paper) a desired ICR inside a zone is first moved to its boundary (:func:`settle_target`)
    with zero velocity; if ICR_curr is in a zone too, that boundary point is ICR_ref. An ICR
    passing a hip still crosses it by eq. (11). With ``zone.own_hip`` the boundary point is
    ICR_ref only when ICR_curr is in the zone of that same hip; an ICR_curr in another hip's
    zone (the previous command's) leaves it by eq. (10) toward the boundary point, instead of
    jumping there (or being pushed across the old zone, back and forth).
    """
    s_dist, s_idx = nearest
    zone_radius, settle_own_hip = zone.radius, zone.own_hip
    leave = False
    target = None
    if zone.settle:
        settled = settle_target(icr_desired, icr_current, hips, anchor, zone_radius)
        if settled is not None:
            target, j = settled
            if s_dist < zone_radius:
                if s_idx == j or not settle_own_hip:
                    return target, None
                leave = True  # leave hip s_idx's zone by eq. (10)
    if s_dist < zone_radius and not leave:
        return singularity_push(icr_current, hips[s_idx], anchor[s_idx], zone_radius), None
    return None, target


def icr_reference(
    icr_current: Point,
    icr_desired: Point,
    icr_rate_desired: Point,
    hips: Sequence[Point],
    anchor: Sequence[float],
    nearest: tuple[float, int],
    rule: ReferenceRule,
) -> tuple[Point, bool]:
    """ICR_ref: eq. (10), or eq. (11) when ICR_curr is in a singular zone (or the settling
    rule, :func:`zone_reference`). Returns (ICR_ref, whether a singular zone decided it).
    ``rule.rate_max``/``rule.radius_max``: see :func:`icr_velocity_step`.
    """
    zoned, settled = zone_reference(icr_current, icr_desired, hips, anchor, nearest, rule.zone)
    if zoned is not None:
        return zoned, True
    if settled is not None:
        icr_desired, icr_rate_desired = settled, (0.0, 0.0)
    icr_ref = icr_velocity_step(
        icr_current, icr_desired, icr_rate_desired, rule.gain, rule.dt, rule.rate_max,
        rule.radius_max,
    )
    return icr_ref, False


def rates_toward_angles(
    angles: Sequence[float | None],
    anchor: Sequence[float],
    inv_dt: float,
    targets: dict[int, float] | None = None,
) -> list[float | None]:
    """Eq. (14) from eq. (13)'s angles: (reduce_mod_pi(beta_i - anchor_i)) / t_s per wheel
    (None where ``angles`` has None: the ICR on the hip). ``targets`` {wheel: angle} replaces
    the angle for those wheels, without the pi-flip (a wheel unwinding the long way)."""
    out: list[float | None] = []
    for i, beta in enumerate(angles):
        if beta is None:
            out.append(None)
        elif targets and i in targets:
            out.append((targets[i] - anchor[i]) * inv_dt)
        else:
            out.append(reduce_mod_pi(beta - anchor[i]) * inv_dt)
    return out


def steer_rates_toward(
    icr: Point,
    hips: Sequence[Point],
    anchor: Sequence[float],
    inv_dt: float,
    targets: dict[int, float] | None = None,
) -> list[float | None]:
    """Steer rates [rad/s] turning each wheel from ``anchor`` toward ``icr`` in one sample
    (eq. 13, then the pi-flip rule of eq. 14): (reduce_mod_pi(beta_i - anchor_i)) / t_s.

    None for a wheel whose hip is on ``icr`` (eq. 13 undefined). ``targets`` {wheel: angle}
    replaces eq. (13)'s angle for those wheels, without the pi-flip (a wheel unwinding the
    long way at a steer stop).
    """
    return rates_toward_angles([steer_angle_to_icr(h, icr) for h in hips], anchor, inv_dt, targets)


TRANSLATION_RADIUS_FRACTION = 0.999  # ICR_curr beyond this fraction of R_inf: wheels parallel


def is_pure_translation(twist_des: Sequence[float]) -> bool:
    """Whether the command is a pure translation: theta_dot* = 0 and v* != 0."""
    vx, vy, w = twist_des
    return w == 0.0 and (vx != 0.0 or vy != 0.0)


def is_exact_translation(twist_des: Sequence[float], icr_current: Point, icr_radius_max: float) -> bool:
    """Whether a pure translation is commanded while the wheels are (nearly) parallel: ICR_curr
    at the R_inf bound (beyond the paper: then steered with exactly parallel wheels)."""
    r = TRANSLATION_RADIUS_FRACTION * icr_radius_max
    return is_pure_translation(twist_des) and icr_current[0] ** 2 + icr_current[1] ** 2 >= r ** 2


def least_squares_icr(
    hips: Sequence[Point],
    steer_angles: Sequence[float],
    parallel_threshold: float,
    icr_radius_max: float,
) -> Point:
    """Current ICR as the point nearest to *all* axle lines (eq. 9 generalised).

    Eq. (9) intersects the one pair of axle lines that differ most. When the lines are not
    concurrent (joint lag, a wheel the QP had to drop, a relaxed step) that point follows
    whichever wheel is in the pair, and the ICR loop chases it. Here P minimises
    sum_i (t(beta_i) . (P - h_i))^2, the squared distances to every axle line
    t(beta_i) . (P - h_i) = 0: (sum t t^T) P = sum t (t . h). For concurrent lines it is their
    common point (eq. 9's answer up to round-off). When the lines are parallel within
    beta_th (the smaller eigenvalue of sum t t^T below N sin^2 beta_th / 2) it returns eq. (9)
    itself (the far branch); the result is clipped to +-R_inf like eq. (9).
    """
    sxx = sxy = syy = bx = by = 0.0
    for (hx, hy), b in zip(hips, steer_angles):
        c, s = math.cos(b), math.sin(b)
        d = c * hx + s * hy
        sxx += c * c
        sxy += c * s
        syy += s * s
        bx += c * d
        by += s * d
    tr = sxx + syy
    det = sxx * syy - sxy * sxy
    lam_min = 0.5 * tr - math.sqrt(max(0.25 * tr * tr - det, 0.0))
    if lam_min < 0.5 * len(hips) * math.sin(parallel_threshold) ** 2 or det == 0.0:
        return current_icr(hips, steer_angles, parallel_threshold, icr_radius_max)
    x = (syy * bx - sxy * by) / det
    y = (sxx * by - sxy * bx) / det
    r = icr_radius_max
    return (min(max(x, -r), r), min(max(y, -r), r))
