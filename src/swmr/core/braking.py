"""Braking-aware steering and re-synchronisation for short control periods (beyond the
paper). Plain floats only: these run inside the control step.

Eq. (14) gives each wheel the one-step ("deadbeat") rate Delta beta / t_s toward its eq. (13)
angle, which the controller clamps to the wheel's admissible interval (eq. 12, narrowed by
:mod:`swmr.core.limits`). When the clamp binds, that is a bang-bang law with no notion of braking:
the joint accelerates as hard as it may until it reaches the target, cannot stop within one
sample, overshoots and cycles; the demand is 1/t_s times the error, so the shorter the period
the more often the clamp binds. :func:`approach_rate` picks instead the rate on the
time-optimal profile to the target under the acceleration and jerk limits
(:func:`stop_distance`: at rest *with zero acceleration*, which a jerk-limited joint needs).

At short periods the jerk limit makes each wheel's wedge 2 J t_s^3 wide, so the QP only stays
feasible while the wheel lines stay concurrent and the wheels' accelerations stay consistent
with one ICR motion. The other functions serve that: :func:`angles_toward` (re-converge on one
ICR after a relaxed QP, with eq. 16 on the target lines), and the translation helpers
(:func:`wheels_nearly_parallel`, :func:`translation_projection_angles`) for a clean hand-over
to exact parallel steering. (The planned jerk ramp-down is
:func:`swmr.core.limits.jerk_rate_interval`'s ``plan_jerk``.)
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from .geometry import reduce_mod_pi
from .icr import steer_angle_to_icr

__all__ = [
    "angles_toward", "approach_rate", "largest_true", "nearest_angles", "stop_distance",
    "translation_offsets", "translation_projection_angles", "wheels_nearly_parallel",
]


def stop_distance(rate: float, accel: float, accel_max: float, jerk_max: float) -> float:
    """Shortest travel [rad] of a joint moving at ``rate`` > 0 with acceleration ``accel``
    until it is at rest with zero acceleration, under |accel| <= a_max and |jerk| <= J
    (continuous time; 0 for ``rate`` <= 0).

    The time-optimal stop ramps the acceleration down at -J to -p, holds -p (only when
    p = a_max) and ramps it back to 0 at +J as the rate reaches 0. The rate balance
    v + a^2 / (2J) = p^2 / J + p T_hold gives p = sqrt(J v + a^2 / 2) when that is below a_max
    (no hold), else p = a_max and T_hold = (v + a^2 / (2J) - a_max^2 / J) / a_max. An infinite J
    gives the acceleration-limited v^2 / (2 a_max). If the joint already decelerates harder
    than the clean stop needs (p < -accel), the rate reaches 0 while the acceleration is
    still being ramped back: the travel is then at most v p / J.
    """
    v = rate
    if v <= 0.0:
        return 0.0
    if not math.isfinite(jerk_max):
        return v * v / (2.0 * accel_max)
    j = jerk_max
    a = min(max(accel, -accel_max), accel_max)
    e = v + a * a / (2.0 * j)  # v + a^2 / (2J)
    p = math.sqrt(j * e)
    hold = 0.0
    if p > accel_max:
        p = accel_max
        hold = (e - p * p / j) / p
    if p < -a:  # already braking harder than needed
        return v * (-a) / j
    t1 = (a + p) / j
    d = v * t1 + a * t1 * t1 / 2.0 - j * t1 ** 3 / 6.0
    v1 = v + a * t1 - j * t1 * t1 / 2.0
    d += v1 * hold - p * hold * hold / 2.0
    v2 = v1 - p * hold
    t3 = p / j
    d += v2 * t3 - p * t3 * t3 / 2.0 + j * t3 ** 3 / 6.0
    return max(d, 0.0)


_APPROACH_ITERS = 40


def approach_rate(
    delta: float,
    prev_rate: float,
    lo: float,
    hi: float,
    accel_max: float,
    jerk_max: float,
    dt: float,
) -> float:
    """Steer-rate command in [lo, hi] moving the joint by ``delta`` [rad] time-optimally.

    The fastest rate r toward the target (at most the one-step rate delta / t_s of eq. 14)
    after which the joint can still come to rest, acceleration included, before passing it:
    t_s r + :func:`stop_distance` (r, (r - prev_rate) / t_s) + t_s r <= |delta| (the last term
    covers the zero-order hold of the sampled command). If no rate in [lo, hi] can stop in
    time, the hardest braking one. ``prev_rate`` is the previous command. Mirrored for
    delta < 0.
    """
    if lo > hi:
        return 0.5 * (lo + hi)  # not an interval: leave the caller's clamp to decide
    sgn = 1.0 if delta >= 0.0 else -1.0
    d = sgn * delta
    # Work in the direction of the target: r -> sgn r.
    if sgn > 0.0:
        rlo, rhi, rp = lo, hi, prev_rate
    else:
        rlo, rhi, rp = -hi, -lo, -prev_rate

    def travel(r: float) -> float:
        return 2.0 * dt * r + stop_distance(r, (r - rp) / dt, accel_max, jerk_max)

    top = min(rhi, d / dt)
    if top < rlo:
        top = rlo
    if travel(top) <= d:
        r = top
    elif travel(rlo) > d:
        r = rlo  # overshoot whatever it does: brake as hard as allowed
    else:
        r = largest_true(lambda x: travel(x) <= d, rlo, top, _APPROACH_ITERS)
    return sgn * r


def largest_true(pred, lo: float, hi: float, iterations: int) -> float:
    """Bisection: the largest x in [lo, hi] found with ``pred(x)`` true, for ``pred`` true at
    ``lo``, false above some point (monotone), after ``iterations`` halvings."""
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if pred(mid):
            lo = mid
        else:
            hi = mid
    return lo


def angles_toward(
    aim_points: Sequence[tuple[float, float]], anchor: Sequence[float], icr: tuple[float, float]
) -> list[float]:
    """For each wheel, the angle nearest to ``anchor`` (eq. 14's reduction modulo pi) whose
    axle line through ``aim_points[i]`` passes through ``icr`` (eq. 13). With the hips as aim
    points these are the lines of the configuration about ``icr``; with every aim point at
    the origin and ``icr`` far along a direction, the parallel lines of a pure translation.
    A wheel whose aim point is on ``icr`` keeps its anchor angle."""
    return nearest_angles([steer_angle_to_icr(p, icr) for p in aim_points], anchor)


def nearest_angles(angles: Sequence[float | None], anchor: Sequence[float]) -> list[float]:
    """Each of eq. (13)'s ``angles`` reduced modulo pi to the one nearest its ``anchor``
    (eq. 14); None (the ICR on the aim point) keeps the anchor angle."""
    return [a if beta is None else a + reduce_mod_pi(beta - a) for beta, a in zip(angles, anchor)]


def translation_offsets(anchor: Sequence[float], icr_des: tuple[float, float]) -> list[float]:
    """Each wheel's turn [rad] (eq. 14's reduction, in (-pi/2, pi/2]) to the parallel heading
    of a pure translation toward ICR*'s direction (the axle lines through the origin and the
    far point ``icr_des``, eq. 13)."""
    return [t - b for t, b in zip(angles_toward([(0.0, 0.0)] * len(anchor), anchor, icr_des), anchor)]


def translation_projection_angles(
    anchor: Sequence[float], icr_des: tuple[float, float]
) -> list[float]:
    """Parallel lines at the wheels' mean heading (the target heading turned back by the mean
    of :func:`translation_offsets`): the constraints eq. (16) projects on while the wheels
    turn parallel, so the base translates along where they point (cos of the common offset of
    the command) without the twist collapsing onto the null space of non-parallel lines."""
    off = translation_offsets(anchor, icr_des)
    mean = sum(off) / len(off)
    return [b + o - mean for b, o in zip(anchor, off)]


def wheels_nearly_parallel(
    hips: Sequence[tuple[float, float]],
    anchor: Sequence[float],
    icr_desired: tuple[float, float],
    icr_radius_max: float,
) -> bool:
    """Whether the wheels' turns to the heading of a pure translation toward ICR*
    (:func:`translation_offsets`) all lie within 2 max|h| / R_inf of their mean: twice the
    spread of wheels concurrent at R_inf; the common part of the turn is left to the steering.

    With ``translation="handover"`` this, not ICR_curr at the R_inf bound
    (:func:`swmr.core.icr.is_exact_translation`), engages exact parallel steering: the R_inf test
    drops out half-way while the wheels turn parallel (their ICR leaves the bound; a relaxed QP
    on non-concurrent lines) and, with the ICR far away in another direction, engages only
    after a slow rotation of the far ICR (at 1 ms the nearest-point QP moved it radially).
    """
    spread = 2.0 * max(math.hypot(hx, hy) for hx, hy in hips) / icr_radius_max
    off = translation_offsets(anchor, icr_desired)
    mean = sum(off) / len(off)
    return all(abs(o - mean) <= spread for o in off)
