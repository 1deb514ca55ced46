"""Joint limits beyond the paper: steer jerk, steer range, drive rate and acceleration.

The paper enforces the steer-rate and steer-acceleration limits through the reachable range
of eq. (12) and names drive limits and steer-jerk limits as future work. Each limit here is a
pure function of explicit inputs that either *narrows a wheel's steer-rate interval* (the
interval of eq. (12), which the QP turns into wedge half-planes, so the ICR the QP picks is
reachable within every limit) or *scales the base twist uniformly* (so the ICR and the
direction of motion are kept).

Discrete time, period t_s: a steer-rate command r_k has acceleration a_k = (r_k - r_{k-1})/t_s
and jerk (a_k - a_{k-1})/t_s. "Viable" below means: after this command, braking as hard as the
limits allow still keeps the joint inside its bounds, so the next step always has an
admissible command (no dead end one sample later).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

_BISECT_ITERS = 48  # interval / 2^48: far below the 1e-9 tolerances used in the tests
_SLACK = 1e-12  # relative round-off accepted on a viability bound (tests use 1e-9)
_MAX_BRAKE_STEPS = 100_000  # a guard only; braking ends in vmax/(amax t_s) + amax/(J t_s) steps


def eq12_rate_interval(
    prev_rate: float, rate_max: float, accel_max: float, dt: float
) -> tuple[float, float]:
    """Reachable steer-rate interval of one wheel (eq. 12) [rad/s].

    [max(r_prev - a_max t_s, -v_max), min(r_prev + a_max t_s, v_max)], with r_prev the
    previous steer-rate *command* clamped to +-v_max.
    """
    bp = min(max(prev_rate, -rate_max), rate_max)
    return max(bp - accel_max * dt, -rate_max), min(bp + accel_max * dt, rate_max)


def _rise_after(accel: float, jerk_step: float) -> float:
    """Sum over k >= 1 of max(a - k j, 0): the rate still gained (per t_s) while a positive
    acceleration ``accel`` is ramped down by ``jerk_step`` = J t_s per sample."""
    if accel <= jerk_step:
        return 0.0
    m = math.ceil(accel / jerk_step) - 1  # samples with a - k j > 0
    return m * accel - jerk_step * m * (m + 1) * 0.5


def jerk_rate_interval(
    prev_rate: float,
    prev_accel: float,
    rate_max: float,
    accel_max: float,
    jerk_max: float,
    dt: float,
) -> tuple[float, float]:
    """Steer-rate interval respecting a jerk limit, viable for the rate limit.

    The acceleration may change by at most J t_s per sample:
    a_k in [a_{k-1} - J t_s, a_{k-1} + J t_s] cap [-a_max, a_max]; and the rate must leave room
    to ramp a positive acceleration down to zero before reaching v_max:
    r_k + t_s sum_{j>=1} max(a_k - j J t_s, 0) <= v_max (and the mirror image at -v_max).
    Returns (lo, hi); lo > hi means no viable command (the caller falls back).
    """
    js = jerk_max * dt
    a_lo = max(prev_accel - js, -accel_max)
    a_hi = min(prev_accel + js, accel_max)
    lo = max(prev_rate + dt * a_lo, -rate_max)
    hi = min(prev_rate + dt * a_hi, rate_max)

    # The rate reached when braking from command r is r + t_s rise(r) (top) or, mirrored,
    # r - t_s rise(-r) (bottom); bisected only when a bound binds (rare).
    if hi >= lo and hi + dt * _rise_after((hi - prev_rate) / dt, js) > rate_max:
        hi = _bisect_last(lambda r: r + dt * _rise_after((r - prev_rate) / dt, js), rate_max, lo, hi)
    if hi >= lo and lo - dt * _rise_after((prev_rate - lo) / dt, js) < -rate_max:
        # -bottom(-r) = r + t_s rise((r + prev_rate) / t_s)
        lo = -_bisect_last(
            lambda r: r + dt * _rise_after((r + prev_rate) / dt, js), rate_max, -hi, -lo
        )
    return lo, hi


def _bisect_last(fn, bound: float, lo: float, hi: float) -> float:
    """Largest x in [lo, hi] with fn(x) <= bound, for fn non-decreasing.

    A state left exactly on a bound by the previous step is re-evaluated with different
    round-off; ``_SLACK`` accepts it rather than declaring a dead end. Returns a value below
    ``lo`` if even ``lo`` is infeasible.
    """
    f_lo = fn(lo)
    if f_lo > bound:
        return lo if f_lo <= bound + _SLACK * (1.0 + abs(bound)) else lo - 1.0
    for _ in range(_BISECT_ITERS):
        mid = 0.5 * (lo + hi)
        if fn(mid) <= bound:
            lo = mid
        else:
            hi = mid
    return lo


def braking_travel(
    rate: float, accel: float, accel_max: float, jerk_max: float, dt: float
) -> float:
    """Angle still travelled [rad] after a command ``rate`` > 0 (with acceleration ``accel``)
    when braking as hard as the acceleration (and jerk, if finite) limits allow, until the
    rate is <= 0. Zero for ``rate`` <= 0."""
    if rate <= 0.0:
        return 0.0
    travel = 0.0
    a = accel
    r = rate
    js = jerk_max * dt
    for _ in range(_MAX_BRAKE_STEPS):
        a = max(a - js, -accel_max) if math.isfinite(jerk_max) else -accel_max
        r = r + dt * a
        if r <= 0.0:
            break
        travel += dt * r
    return travel


def range_rate_interval(
    angle: float,
    prev_rate: float,
    lo: float,
    hi: float,
    angle_min: float,
    angle_max: float,
    accel_max: float,
    jerk_max: float,
    dt: float,
) -> tuple[float, float]:
    """Narrow the steer-rate interval [lo, hi] so the steer angle stays within
    [angle_min, angle_max] now and while braking afterwards.

    ``angle`` is the anchor angle beta_hat; the command r moves it to beta_hat + t_s r, then
    :func:`braking_travel` more. Returns (lo, hi); lo > hi means none is viable.
    """

    def upper(r: float) -> float:
        return angle + dt * r + braking_travel(r, (r - prev_rate) / dt, accel_max, jerk_max, dt)

    def lower_neg(r: float) -> float:  # -(lowest angle reached) for the command -r
        return -angle + dt * r + braking_travel(r, (r + prev_rate) / dt, accel_max, jerk_max, dt)

    if math.isfinite(angle_max) and hi >= lo and upper(hi) > angle_max:
        hi = _bisect_last(upper, angle_max, lo, hi)
    if math.isfinite(angle_min) and hi >= lo and -lower_neg(-lo) < angle_min:
        lo = -_bisect_last(lower_neg, -angle_min, -hi, -lo)
    return lo, hi


def drive_scale(
    free: Sequence[float],
    coupled: Sequence[float],
    prev: Sequence[float],
    rate_max: float,
    accel_max: float,
    dt: float,
) -> float | None:
    """Largest s in [0, 1] with every drive command s*free_i + coupled_i within the drive-rate
    limit and within accel_max*t_s of the previous command; None if no s in [0, 1] works.

    ``free_i`` = f_i(beta_ref) xi_ref / r_w is the part of eq. (5) that scales with the base
    twist, ``coupled_i`` = d beta_dot_ref,i / r_w the part due to the wheel's own steering.
    Scaling the twist by s keeps its direction and ICR (the motion is slowed, not distorted).
    """
    s_lo, s_hi = 0.0, 1.0
    step = accel_max * dt
    for a, b, p in zip(free, coupled, prev):
        # lo <= a s + b <= hi on the intersection of the rate and the acceleration intervals
        # (the same s-bounds as each interval on its own: (x - b) / a is monotone in x).
        lo = p - step
        if lo < -rate_max:
            lo = -rate_max
        hi = p + step
        if hi > rate_max:
            hi = rate_max
        if a > 0.0:
            t = (lo - b) / a
            if t > s_lo:
                s_lo = t
            t = (hi - b) / a
            if t < s_hi:
                s_hi = t
        elif a < 0.0:
            t = (hi - b) / a
            if t > s_lo:
                s_lo = t
            t = (lo - b) / a
            if t < s_hi:
                s_hi = t
        elif not lo <= b <= hi:
            return None
    if s_hi < s_lo:
        return None
    return s_hi
