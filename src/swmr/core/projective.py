"""The ICR on the projective plane (beyond the paper, ``icr_space="projective"``).

The paper's planar ICR (X, Y) [m] has no point for a translation: eq. (7) saturates it at R_inf
(inflating a small rotation) and eq. (10) moves ICR_ref on the straight line from ICR_curr to
ICR*, so a rotation that changes sign while translating drags the ICR through the base. Here
the ICR is a point of the projective plane: the twist (x_dot, y_dot, theta_dot) has its ICR
at the homogeneous point (-y_dot, x_dot, L theta_dot) up to scale, on the unit sphere with
antipodes identified (a wheel drives either way) — the "changing coordinate system" of the
paper's related work (its ref. [7]; Connette et al., ICRA 2009, put the ICR on the sphere).

* A sphere point ``s`` = (s_x, s_y, s_w) is the planar ICR P = L (s_x, s_y) / s_w [m];
  s_w = 0 is a translation along (s_x, s_y) rotated by -pi/2 ... i.e. the axle direction.
  L [m] (:func:`sphere_length`, the largest hip distance from the base origin) makes the
  sphere's metric the robot's: an ICR moving 1 rad on the sphere moves L m at the base.
* An axle line of wheel i at steer angle beta is the great circle m(beta) . s = 0,
  m(beta) = (cos beta, sin beta, -t(beta) . h_i / L): for s_w > 0, m . s is proportional to
  t(beta) . (P - h_i), the normal form of eq. (9).
* Eq. (10) moves ICR_ref along the shorter great-circle arc toward ICR* (of ICR* and its
  antipode, the nearer), so a sign change of the rotation passes through s_w = 0.
* The QP of section III-C is solved in the gnomonic chart centred at ICR_curr: the central
  projection onto the tangent plane maps great circles to lines, so each wheel's wedge is
  still the intersection of two half-planes and :mod:`swmr.core.qp` applies unchanged.

Plain floats only: these run inside the control step. The compiled core mirrors every
function here name for name (``cpp/src/projective.cpp``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Sequence
from typing import NamedTuple

from .braking import approach_rate
from .geometry import sign
from .qp import HalfPlane
from .types import SteerJoint

__all__ = [
    "against", "ARC_FLIP_TOL", "ARC_PLAN", "arc_rate", "ARC_STEP_MAX", "arc_toward", "ArcPlan",
    "ArcSpeed", "AT_INFINITY_TOL", "axle_normal", "braking_arc_rate", "Chart", "chart_at",
    "chart_coords", "chart_point", "current_icr", "desired_icr", "desired_icr_rate",
    "drive_arc_rate", "drive_arc_share", "flips_toward", "from_planar", "grip_arc_rate",
    "ICR_AT_HIP_TOL", "icr_velocity_step", "normalized", "oriented", "ORIGIN", "Point", "RANK_TOL",
    "REPORT_RADIUS", "reported", "side_of_axle", "speed_sensitivity", "Sphere", "sphere_length",
    "steer_angle_to_icr", "steer_angles_to_icr", "steer_sensitivity", "stopping_rate", "to_planar",
    "wedge_halfplanes",
]

Sphere = tuple[float, float, float]  # a unit vector: one of the two antipodal representatives
Point = tuple[float, float]

ORIGIN: Sphere = (0.0, 0.0, 1.0)  # the ICR at the base origin (a pure rotation)
# ICR_ref moves at most this arc [rad] in one period, so it stays deep inside the chart
# hemisphere centred at ICR_curr (the chart's scale grows as 1/cos of the arc).
ARC_STEP_MAX = 0.5
# The planar ICR reported for a point at (or near) infinity: at this distance [m] along its
# direction (StepOutput's icr fields are planar points and stay finite).
REPORT_RADIUS = 1e9
# An ICR with |s_w| at most this is at infinity (a translation, the wheels parallel), as
# Status.TRANSLATION reports it.
AT_INFINITY_TOL = 1e-12
ICR_AT_HIP_TOL = 1e-9  # [m] an ICR this close to a hip (per coordinate) is on it (eq. 13)


def sphere_length(hips: Sequence[Point]) -> float:
    """L [m]: the largest hip distance from the base origin, the sphere's length scale."""
    return max([math.hypot(hx, hy) for hx, hy in hips])


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a: Sequence[float], b: Sequence[float]) -> Sphere:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def normalized(x: float, y: float, w: float) -> Sphere | None:
    """(x, y, w) scaled to unit length (scaled by its largest component first, so neither
    tiny nor huge finite values under- or overflow); None for the zero vector."""
    m = max(abs(x), abs(y), abs(w))
    if m == 0.0 or not math.isfinite(m):
        return None
    x, y, w = x / m, y / m, w / m
    n = math.sqrt(x * x + y * y + w * w)
    return (x / n, y / n, w / n)


def from_planar(icr: Point, length: float) -> Sphere:
    """The sphere point of a planar ICR (X, Y) [m]: (X, Y, L) normalised."""
    s = normalized(icr[0], icr[1], length)
    return ORIGIN if s is None else s


def to_planar(s: Sphere, length: float) -> Point | None:
    """The planar ICR L (s_x, s_y) / s_w [m]; None at infinity (or beyond a double's range)."""
    if s[2] == 0.0:
        return None
    x, y = length * s[0] / s[2], length * s[1] / s[2]
    return (x, y) if math.isfinite(x) and math.isfinite(y) else None


def reported(s: Sphere, length: float) -> Point:
    """The planar ICR as :class:`~swmr.StepOutput` reports it: exact within
    :data:`REPORT_RADIUS`, else at that distance along its direction (finite)."""
    p = to_planar(s, length)
    if p is not None and math.hypot(p[0], p[1]) <= REPORT_RADIUS:
        return p
    k = sign(s[2]) * REPORT_RADIUS / math.hypot(s[0], s[1])
    return (k * s[0], k * s[1])


def desired_icr(twist: Sequence[float], length: float, hold: Sphere) -> Sphere:
    """ICR* of the desired twist (eq. 7 on the projective plane, no R_inf, no tanh):
    (-y_dot, x_dot, L theta_dot) normalised. A zero twist has no ICR: ``hold`` (ICR_curr)."""
    vx, vy, w = twist
    s = normalized(-vy, vx, length * w)
    return hold if s is None else s


def desired_icr_rate(
    twist: Sequence[float], twist_acc: Sequence[float], length: float, icr_desired: Sphere
) -> Sphere:
    """The velocity of ICR* on the sphere (eq. 8 on the projective plane) [rad/s]:
    (I - s s^T) p_dot / |p| for p = (-y_dot, x_dot, L theta_dot), p_dot its derivative from
    xi_ddot*. Zero for a zero twist."""
    vx, vy, w = twist
    ax, ay, aw = twist_acc
    m = max(abs(vx), abs(vy), abs(length * w))
    if m == 0.0 or not math.isfinite(m):
        return (0.0, 0.0, 0.0)
    px, py, pw = -vy / m, vx / m, length * w / m
    norm = m * math.sqrt(px * px + py * py + pw * pw)
    dx, dy, dw = -ay / norm, ax / norm, length * aw / norm
    s = icr_desired
    k = _dot(s, (dx, dy, dw))
    return (dx - k * s[0], dy - k * s[1], dw - k * s[2])


def axle_normal(hip: Point, beta: float, length: float) -> Sphere:
    """m(beta): the great circle m . s = 0 of wheel i's axle line at steer angle beta
    (eq. 9's normal form t(beta) . (P - h_i) = 0, homogeneous)."""
    c, s = math.cos(beta), math.sin(beta)
    return (c, s, -(c * hip[0] + s * hip[1]) / length)


# Eq. (9): the axle lines are one line (M of rank one) when every 2x2 minor of M - lambda I is
# below this share of trace(M)^2 (round-off of coinciding lines; a best point exists otherwise).
RANK_TOL = 1e-12


def current_icr(hips: Sequence[Point], steer_angles: Sequence[float], length: float) -> Sphere:
    """ICR_curr (eq. 9 on the projective plane): the point nearest to every axle line, the
    unit s minimising sum_i (m(beta_i) . s)^2 — the eigenvector of the smallest eigenvalue
    of M = sum_i m_i m_i^T. Concurrent lines give their common point, parallel lines their
    common point at infinity (s_w = 0): no threshold, no R_inf.

    The eigenvalue is Smith's closed form; the eigenvector the largest cross product of two
    rows of M - lambda I. When the lines are all one line it is the point of that line nearest
    the base origin; when M is isotropic (no best point), the base origin."""
    a00 = a01 = a02 = a11 = a12 = a22 = 0.0
    for hip, b in zip(hips, steer_angles):
        m0, m1, m2 = axle_normal(hip, b, length)
        a00 += m0 * m0
        a01 += m0 * m1
        a02 += m0 * m2
        a11 += m1 * m1
        a12 += m1 * m2
        a22 += m2 * m2
    q = (a00 + a11 + a22) / 3.0
    p1 = a01 * a01 + a02 * a02 + a12 * a12
    d0, d1, d2 = a00 - q, a11 - q, a22 - q
    p = math.sqrt((d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * p1) / 6.0)
    if p == 0.0:
        return ORIGIN
    b00, b11, b22, b01, b02, b12 = d0 / p, d1 / p, d2 / p, a01 / p, a02 / p, a12 / p
    det = (b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02)
           + b02 * (b01 * b12 - b11 * b02))
    r = min(max(0.5 * det, -1.0), 1.0)
    lam = q + 2.0 * p * math.cos(math.acos(r) / 3.0 + 2.0 * math.pi / 3.0)
    r0 = (a00 - lam, a01, a02)
    r1 = (a01, a11 - lam, a12)
    r2 = (a02, a12, a22 - lam)
    best, best_n = None, 0.0
    for v in (_cross(r0, r1), _cross(r0, r2), _cross(r1, r2)):
        n = _dot(v, v)
        if n > best_n:
            best, best_n = v, n
    scale = RANK_TOL * (3.0 * q) * (3.0 * q)  # a 2x2 minor of M - lambda I this small is round-off
    s = None if best is None or math.sqrt(best_n) <= scale else normalized(*best)
    if s is None:  # rank one: every axle line is the same line; its foot from the origin
        m0, m1, m2 = axle_normal(hips[0], steer_angles[0], length)
        s = normalized(-m2 * m0 * length, -m2 * m1 * length, length)
    return ORIGIN if s is None else s


def oriented(s: Sphere, twist: Sequence[float], length: float) -> Sphere:
    """The representative of ``s`` on the side of the twist's own ICR (-y_dot, x_dot,
    L theta_dot): the drive direction the wheels have. Eq. (10) then takes the nearer
    representative of ICR* from it, and on a tie (a 90 deg turn of a translation, both arcs
    equal) keeps the wheels' drive direction instead of reversing them."""
    vx, vy, w = twist
    if -vy * s[0] + vx * s[1] + length * w * s[2] < 0.0:
        return (-s[0], -s[1], -s[2])
    return s


# ICR*'s antipode is taken (the wheels keep their lines and the base reverses through zero
# speed) only when it is nearer than ICR* itself by more than this (cosine of the arc), and
# only when the reversal cannot drive against both commands (:func:`flips_toward`).
ARC_FLIP_TOL = 0.05


def flips_toward(c: Sphere, target: Sphere) -> bool:
    """Whether eq. (10) heads for ``target``'s antipode from the oriented ``c`` (beyond the
    paper's nearer-representative rule): only when it is nearer by more than
    :data:`ARC_FLIP_TOL` and the translations of the two (a point s = (-y_dot, x_dot,
    L theta_dot) translates by (s_1, -s_0)) are both there and opposed, or both below
    ARC_FLIP_TOL (a spin reversing). On the
    way to the antipode the base's translation is a blend of the old one and the reversed new
    one, which opposes both commands when one of them has no translation or they point the
    same way; toward ``target`` itself it is a positive blend of both, never against both."""
    k = _dot(c, target)
    if not k < -ARC_FLIP_TOL:
        return False
    tol = ARC_FLIP_TOL * ARC_FLIP_TOL
    moving_c = c[0] * c[0] + c[1] * c[1] > tol  # |t_c|^2: translating
    moving_t = target[0] * target[0] + target[1] * target[1] > tol
    if moving_c and moving_t:
        return c[1] * target[1] + c[0] * target[0] < 0.0  # t_c . t_target
    return not moving_c and not moving_t


def against(twist: Sequence[float], twist_prev: Sequence[float], twist_des: Sequence[float]) -> bool:
    """Whether the translation of ``twist`` opposes every non-zero translation among the
    previous twist's and the command's (each with a negative component along it): the motion
    running against both what the base was doing and what it is asked to do."""
    moving = False
    for t in (twist_prev, twist_des):
        if t[0] != 0.0 or t[1] != 0.0:
            moving = True
            if twist[0] * t[0] + twist[1] * t[1] >= 0.0:
                return False
    return moving


def arc_toward(c: Sphere, target: Sphere) -> tuple[Sphere, float]:
    """(unit tangent at ``c`` toward the representative of ``target`` that eq. (10) heads for
    (:func:`flips_toward`), the arc [rad] in [0, pi]); the tangent is zero when they coincide
    (and undefined, zero, when they are antipodal)."""
    k = _dot(c, target)
    if flips_toward(c, target):
        target, k = (-target[0], -target[1], -target[2]), -k
    t = (target[0] - k * c[0], target[1] - k * c[1], target[2] - k * c[2])
    n = math.sqrt(_dot(t, t))
    if n == 0.0:
        return (0.0, 0.0, 0.0), 0.0
    return (t[0] / n, t[1] / n, t[2] / n), math.atan2(n, k)


def _hip_from_icr(hip: Point, s: Sphere, tangent: Sphere, length: float) -> tuple[float, ...]:
    """(d0x, d0y, d1x, d1y): the hip's offset from the homogeneous ICR ``s`` (x L, d0) and its
    derivative as the ICR moves along the unit ``tangent`` (d1)."""
    return (length * s[0] - hip[0] * s[2], length * s[1] - hip[1] * s[2],
            length * tangent[0] - hip[0] * tangent[2], length * tangent[1] - hip[1] * tangent[2])


def steer_sensitivity(hip: Point, s: Sphere, tangent: Sphere, length: float) -> float:
    """d beta_i / d arc [rad/rad]: how fast wheel i's eq. (13) angle turns as the ICR moves
    along the great circle from ``s`` in the unit ``tangent`` direction; inf on the hip."""
    d0x, d0y, d1x, d1y = _hip_from_icr(hip, s, tangent, length)
    n = d0x * d0x + d0y * d0y
    if n == 0.0:
        return math.inf
    return (d0x * d1y - d0y * d1x) / n


def stopping_rate(distance: float, accel_max: float, jerk_max: float) -> float:
    """The largest rate [/s] from which a joint at zero acceleration can stop within
    ``distance`` under |accel| <= a and |jerk| <= J (the inverse of
    :func:`swmr.core.braking.stop_distance` at zero acceleration): (J d^2)^(1/3) while
    d <= a^3 / J^2, else the root of v^2 / (2a) + v a / (2J) = d; sqrt(2 a d) for J = inf."""
    a, j, d = accel_max, jerk_max, distance
    if math.isfinite(j):
        if d * j * j <= a * a * a:
            return (j * d * d) ** (1.0 / 3.0)
        c = a * a / j
        return 0.5 * (-c + math.sqrt(c * c + 8.0 * a * d))
    return math.sqrt(2.0 * a * d)


def braking_arc_rate(
    hips: Sequence[Point],
    s: Sphere,
    tangent: Sphere,
    arc: float,
    accel_max: float,
    jerk_max: float,
    length: float,
) -> float:
    """The fastest arc rate [rad/s] from which every wheel can still stop its eq. (13) motion
    within the remaining ``arc`` toward ICR* (beyond the paper): :func:`stopping_rate` of
    the arc under the ICR's arc deceleration and jerk that the most sensitive wheel allows
    (beta_ddot_max and the jerk limit / max_i |d beta_i / d arc|, :func:`steer_sensitivity`;
    a wheel with the ICR on its hip stops the ICR)."""
    k = max([abs(steer_sensitivity(h, s, tangent, length)) for h in hips])
    if k == 0.0:
        return math.inf
    return stopping_rate(arc, accel_max / k, jerk_max / k)


def grip_arc_rate(
    hips: Sequence[Point],
    s: Sphere,
    tangent: Sphere,
    drive_rates: Sequence[float],
    wheel_radius: float,
    accel_max: float,
    length: float,
) -> float:
    """The fastest arc rate [rad/s] at which the ICR turns no moving wheel faster than its
    ground contact's grip allows (beyond the paper): a wheel rolling at v_i = r_w phi_dot_i
    [m/s] whose angle turns at beta_dot_i accelerates its contact sideways by
    |v_i beta_dot_i|, so with beta_dot_i = k_i x arc rate (:func:`steer_sensitivity`) the
    bound is ``accel_max`` / max_i |v_i k_i| (inf for wheels at rest; 0 with a moving wheel's
    hip on the ICR)."""
    return _moving_wheels_bound(hips, (s, tangent, length), drive_rates, wheel_radius, accel_max,
                                steer_sensitivity)


def _moving_wheels_bound(
    hips: Sequence[Point],
    along: tuple[Sphere, Sphere, float],
    drive_rates: Sequence[float],
    scale: float,
    accel_max: float,
    sensitivity: Callable[[Point, Sphere, Sphere, float], float],
) -> float:
    """``accel_max`` / max_i |v_i k_i| over the moving wheels, v_i = ``scale`` phi_dot_i and
    k_i = ``sensitivity`` (inf for wheels at rest) as the ICR moves ``along`` = (s, tangent,
    L): the arc-rate bounds of the grip and the drives."""
    s, tangent, length = along
    m = 0.0
    for h, p in zip(hips, drive_rates):
        v = scale * p
        if v != 0.0:
            q = abs(v * sensitivity(h, s, tangent, length))
            if q > m:
                m = q
    if m == 0.0:
        return math.inf
    return accel_max / m


def speed_sensitivity(hip: Point, s: Sphere, tangent: Sphere, length: float) -> float:
    """d ln|v_i| / d arc [1/rad]: how fast wheel i's speed changes, relative to itself, as the
    ICR moves along the great circle from ``s`` in the unit ``tangent`` direction with the
    base's speed along the ICR held (|v_i| is proportional to the hip's distance from the ICR,
    the d0 of :func:`steer_sensitivity`); inf on the hip."""
    d0x, d0y, d1x, d1y = _hip_from_icr(hip, s, tangent, length)
    n = d0x * d0x + d0y * d0y
    if n == 0.0:
        return math.inf
    return (d0x * d1x + d0y * d1y) / n


def drive_arc_share(drive_rates: Sequence[float], rate_max: float) -> float:
    """The share of the drive acceleration limit the ICR's motion may use
    (:func:`drive_arc_rate`): 1 - u / 2 for the wheels' use u = max |phi_dot_i| / phi_dot_max
    of their rate limit (in [0, 1]). Near the rate limit the base must also slow down while
    the ICR moves (the wheels farther from the new ICR speed up), and that takes the rest of
    the acceleration box; far from it the ICR may use most of it. Measured on the transition
    pairs at full speed and the paper benchmark: a fixed 1/2 slows the benchmark's settling by
    0.25 s, a fixed 1 leaves 2.8 % of the periods drive-clamped."""
    peak = 0.0
    for p in drive_rates:
        a = abs(p)
        if a > peak:
            peak = a
    use = min(1.0, peak / rate_max) if rate_max != math.inf else 0.0
    return 1.0 - 0.5 * use


def drive_arc_rate(
    hips: Sequence[Point],
    s: Sphere,
    tangent: Sphere,
    drive_rates: Sequence[float],
    accel_max: float,
    length: float,
) -> float:
    """The fastest arc rate [rad/s] at which the ICR changes no moving wheel's drive rate
    faster than ``accel_max`` [rad/s^2] (beyond the paper: the ICR planner within the drives'
    acceleration box): with the base's speed along the ICR held, wheel i's drive rate changes
    by phi_dot_i k_i x arc rate (:func:`speed_sensitivity`), so the bound is ``accel_max`` /
    max_i |phi_dot_i k_i| (inf for wheels at rest; 0 with a moving wheel's hip on the ICR).
    The speed change (eq. 15) comes on top: the drive limits scale it uniformly."""
    return _moving_wheels_bound(hips, (s, tangent, length), drive_rates, 1.0, accel_max,
                                speed_sensitivity)


# Within this arc [rad] of ICR* the approach is planned from the wheels' motion
# (:func:`arc_rate`); farther away eq. (10)'s lambda x arc, bounded for braking, drives it.
ARC_PLAN = 0.15


class ArcPlan(NamedTuple):
    """How :func:`arc_rate` plans the ICR's approach: eq. (10)'s gain lambda [1/s], the sphere
    radius L [m], and the wheels left out (near ICR_curr, they may switch side)."""

    gain: float
    length: float
    exclude: Collection[int] = ()


class ArcSpeed(NamedTuple):
    """The ICR's speed along the great circle [rad/s] (:func:`arc_rate`) and its bound for
    braking (:func:`braking_arc_rate`, the grip and the drives; inf: none)."""

    planned: float
    braking: float = math.inf


def arc_rate(
    hips: Sequence[Point],
    s: Sphere,
    tangent: Sphere,
    arc: float,
    steer_rates: Sequence[float],
    joint: SteerJoint,
    plan: ArcPlan,
) -> float:
    """The ICR's speed along the great circle toward ICR* [rad/s]: eq. (10)'s lambda x arc,
    made braking-aware (beyond the paper).

    The ICR is seen as one joint whose position is the arc: with k_i = d beta_i / d arc
    (:func:`steer_sensitivity`; the wheels in ``exclude``, whose hip is near ICR_curr and
    which may switch side, left out), the most sensitive wheel bounds its rate,
    deceleration and jerk (beta_dot_max, beta_ddot_max and the jerk limit / max |k_i|).
    Farther than :data:`ARC_PLAN` the speed is lambda x arc (bounded by
    :func:`braking_arc_rate` in :func:`icr_velocity_step`). Within it, the wheels' last rates give the ICR's arc rate (least squares,
    sum k_i beta_dot_i / sum k_i^2) and the speed is the time-optimal approach of
    :func:`swmr.core.braking.approach_rate` from it, at most lambda x arc: the wheels brake as one
    ICR motion instead of overshooting and chattering around ICR* (the one-step QP of
    section III-C cannot brake ahead; with a jerk limit its wedges are 2 J t_s^3 wide)."""
    rate_max, accel_max, jerk_max, dt = joint
    gain, length, exclude = plan
    ks = [0.0 if i in exclude else steer_sensitivity(h, s, tangent, length)
          for i, h in enumerate(hips)]
    kmax = max([abs(k) for k in ks])
    speed = gain * arc
    if kmax == 0.0 or not math.isfinite(kmax):
        return speed
    if arc > ARC_PLAN:
        return speed
    vmax, amax, jmax = rate_max / kmax, accel_max / kmax, jerk_max / kmax
    kk = sum([k * k for k in ks])
    if kk == 0.0:  # every |k_i| below ~1e-162: no wheel to plan with
        return speed
    rate = sum([k * r for k, r in zip(ks, steer_rates)]) / kk
    return approach_rate(arc, rate, -vmax, max(-vmax, min(vmax, speed)), amax, jmax, dt)


def icr_velocity_step(
    icr_current: Sphere,
    icr_desired: Sphere,
    icr_rate_desired: Sphere,
    speed: ArcSpeed,
    dt: float,
    rate_max: float,
    length: float,
) -> Sphere:
    """ICR_ref of the ICR velocity controller on the sphere (eq. 10, integrated from ICR_curr).

    The tangent velocity at ICR_curr is ICR_dot* (transported by projection, with the sign of
    the representative of ICR* used) + ``speed.planned`` (:func:`arc_rate`: lambda x the arc,
    braking-aware) toward ICR*'s nearer representative; its length is bounded by
    V_dot_max / L (``rate_max`` [m/s] on the sphere of radius L), by ``speed.braking``
    (:func:`braking_arc_rate`) and by :data:`ARC_STEP_MAX` per period; ICR_ref is the point that far along the great circle."""
    arc_rate, braking_rate = speed
    c = icr_current
    tangent, _ = arc_toward(c, icr_desired)
    fs = -1.0 if flips_toward(c, icr_desired) else 1.0
    r = icr_rate_desired
    k = _dot(c, r)
    vx = fs * (r[0] - k * c[0]) + arc_rate * tangent[0]
    vy = fs * (r[1] - k * c[1]) + arc_rate * tangent[1]
    vw = fs * (r[2] - k * c[2]) + arc_rate * tangent[2]
    speed = math.sqrt(vx * vx + vy * vy + vw * vw)
    if speed == 0.0 or not math.isfinite(speed):
        return c
    step = min(dt * speed, dt * rate_max / length, dt * braking_rate, ARC_STEP_MAX)
    co, si = math.cos(step), math.sin(step) / speed
    s = normalized(co * c[0] + si * vx, co * c[1] + si * vy, co * c[2] + si * vw)
    return c if s is None else s


def side_of_axle(hip: Point, beta: float, s: Sphere, length: float) -> float:
    """sigma_i = sign(k(beta_i) . s), k(beta) = (n(beta), -n(beta) . h_i / L): the wedge side
    of wheel i for the representative ``s`` (for s_w > 0 the planar epsilon_i)."""
    sn, cs = math.sin(beta), math.cos(beta)
    return sign(-sn * s[0] + cs * s[1] - (-sn * hip[0] + cs * hip[1]) / length * s[2])


def steer_angle_to_icr(hip: Point, s: Sphere, length: float, tol: float = ICR_AT_HIP_TOL) -> float | None:
    """Steer angle whose axle line through ``hip`` passes through ``s`` (eq. 13, homogeneous):
    atan2(L s_y - h_y s_w, L s_x - h_x s_w) - pi/2, the positive ray for s_w > 0 (eq. 14's
    reduction modulo pi makes the representative irrelevant); continuous through s_w = 0.
    None when the ICR is on the hip (within ``tol`` [m] per coordinate)."""
    dx, dy = length * s[0] - hip[0] * s[2], length * s[1] - hip[1] * s[2]
    lim = tol * abs(s[2])
    if abs(dx) <= lim and abs(dy) <= lim:
        return None
    return math.atan2(dy, dx) - 0.5 * math.pi


def steer_angles_to_icr(hips: Sequence[Point], s: Sphere, length: float) -> list[float | None]:
    """:func:`steer_angle_to_icr` for every wheel."""
    return [steer_angle_to_icr(h, s, length) for h in hips]


class Chart(NamedTuple):
    """The gnomonic chart centred at ``centre``: s ~ centre + x e1 + y e2 (s . centre > 0)."""

    centre: Sphere
    e1: Sphere
    e2: Sphere


def chart_at(centre: Sphere) -> Chart:
    """The gnomonic chart centred at ``centre`` with an orthonormal tangent basis."""
    cx, cy, cw = centre
    if abs(cw) < 0.9:  # e1 = z x c / |z x c|
        n = math.sqrt(cx * cx + cy * cy)
        e1 = (-cy / n, cx / n, 0.0)
    else:  # e1 = x x c / |x x c|
        n = math.sqrt(cy * cy + cw * cw)
        e1 = (0.0, -cw / n, cy / n)
    return Chart(centre, e1, _cross(centre, e1))


def chart_coords(chart: Chart, s: Sphere) -> Point:
    """(x, y) of ``s`` in the chart (s . centre > 0 required)."""
    k = _dot(s, chart.centre)
    return (_dot(s, chart.e1) / k, _dot(s, chart.e2) / k)


def chart_point(chart: Chart, p: Point) -> Sphere:
    """The sphere point of chart coordinates ``p``."""
    c, e1, e2 = chart
    x, y = p
    s = normalized(c[0] + x * e1[0] + y * e2[0], c[1] + x * e1[1] + y * e2[1],
                   c[2] + x * e1[2] + y * e2[2])
    return c if s is None else s


_EMPTY: tuple[HalfPlane, HalfPlane] = ((1.0, 0.0, -1.0), (-1.0, 0.0, -1.0))  # x <= -1, x >= 1


def _chart_halfplane(chart: Chart, m: Sphere, sgn: float) -> tuple[HalfPlane, ...]:
    """sgn m . s >= 0 in chart coordinates as a . p <= b with a unit normal (qp's form)."""
    a = -sgn * _dot(m, chart.e1)
    b = -sgn * _dot(m, chart.e2)
    k = sgn * _dot(m, chart.centre)
    n = math.hypot(a, b)
    if n == 0.0:  # the great circle is the chart's line at infinity
        return () if k >= 0.0 else _EMPTY
    return ((a / n, b / n, k / n),)


def wedge_halfplanes(
    chart: Chart, hip: Point, beta_lo: float, beta_hi: float, side: float, length: float
) -> tuple[HalfPlane, ...]:
    """The wedge of ICRs reachable by wheel i with beta in [beta_lo, beta_hi] on side sigma
    (section III-C's constraint on the sphere): sigma m(beta_hi) . s >= 0 and
    sigma m(beta_lo) . s <= 0, in the chart. For s_w > 0 these are the planar wedge's two
    half-planes (:func:`swmr.core.wedges.wedge_halfplanes`); in the chart they stay half-planes
    wherever the hip is, at infinity included (then a strip)."""
    return (_chart_halfplane(chart, axle_normal(hip, beta_hi, length), side)
            + _chart_halfplane(chart, axle_normal(hip, beta_lo, length), -side))
