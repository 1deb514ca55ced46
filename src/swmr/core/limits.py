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

The steer limits are objects (:class:`SteerLimit`): each narrows a wheel's steer-rate interval
(``interval``) and says what it allows a wheel left without a viable command (``braking``).
:func:`enforced_limits` builds the tuple the step enforces from the model and the limit
components of ``ControllerParams.limits`` (:class:`Limit`), eq. (12) first;
:func:`steer_rate_bounds` intersects their intervals in that order. Adding a limit is one
:class:`Limit` subclass here (and its mirror in ``cpp/src/limits.cpp``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, ClassVar, NamedTuple

from ._validate import ValidRange, check_keys, declared, field_text, in_range
from .braking import approach_rate, largest_true
from .errors import ConfigError
from .geometry import reduce_mod_pi
from .icr import steer_angle_to_icr
from .types import SteerJoint

if TYPE_CHECKING:
    from .model import RobotModel

_INF = math.inf

__all__ = [
    "braking_rate", "braking_travel", "braking_twist", "cap_rolling_rates", "CLAMP_REPORT_TOL",
    "clamp_steer_rates", "ClampedRates", "ClampRule", "DRIVE_CLAMP_REPORT_TOL", "drive_scale",
    "DriveJoints", "DriveLimits", "enforced_limits", "EnforcedLimits", "eq12_rate_interval", "Grip",
    "jerk_rate_interval", "JerkLimit", "Limit", "limit_drive_rates", "limit_field_comment",
    "LimitedDrives", "range_rate_interval", "RangeLimit", "RateAccelLimit", "rolling_rates",
    "ROUNDOFF_EMPTY", "steer_limits_of", "steer_rate_bounds", "SteerContext", "SteerJerk",
    "SteerLimit", "SteerRange", "SteerRateBounds", "SteerRateCap", "STOP_DECEL_DEFAULT",
    "stop_deceleration", "STOP_MARGIN", "stop_rate_cap", "STOP_SPEED", "unwinding_from_angles",
    "unwinding_targets",
]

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
    plan_jerk: float | None = None,
) -> tuple[float, float]:
    """Steer-rate interval respecting a jerk limit, viable for the rate limit.

    The acceleration may change by at most J t_s per sample:
    a_k in [a_{k-1} - J t_s, a_{k-1} + J t_s] cap [-a_max, a_max]; and the rate must leave room
    to ramp a positive acceleration down to zero before reaching v_max:
    r_k + t_s sum_{j>=1} max(a_k - j J_p t_s, 0) <= v_max (and the mirror image at -v_max),
    with J_p = ``plan_jerk`` (default J; beyond the paper): a lower J_p eases off
    v_max earlier, leaving the wheels coupled to this one through the common ICR the jerk to
    follow (at J_p = J it ramps down at the last sample at full jerk, which a wheel with a
    longer lever arm on the same ICR motion cannot match). Viable: from a state meeting the J_p
    bound, ramping down at J_p <= J is admissible.
    Returns (lo, hi); lo > hi means no viable command (the caller falls back).
    """
    js = jerk_max * dt
    jp = js if plan_jerk is None else min(plan_jerk, jerk_max) * dt
    a_lo = max(prev_accel - js, -accel_max)
    a_hi = min(prev_accel + js, accel_max)
    lo = max(prev_rate + dt * a_lo, -rate_max)
    hi = min(prev_rate + dt * a_hi, rate_max)

    # The rate reached when braking from command r is r + t_s rise(r) (top) or, mirrored,
    # r - t_s rise(-r) (bottom); bisected only when a bound binds (rare).
    if hi >= lo and hi + dt * _rise_after((hi - prev_rate) / dt, jp) > rate_max:
        hi = _bisect_last(lambda r: r + dt * _rise_after((r - prev_rate) / dt, jp), rate_max, lo, hi)
    if hi >= lo and lo - dt * _rise_after((prev_rate - lo) / dt, jp) < -rate_max:
        # -bottom(-r) = r + t_s rise((r + prev_rate) / t_s)
        lo = -_bisect_last(
            lambda r: r + dt * _rise_after((r + prev_rate) / dt, jp), rate_max, -hi, -lo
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
    return largest_true(lambda x: fn(x) <= bound, lo, hi, _BISECT_ITERS)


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
    stops: tuple[float, float],
    joint: SteerJoint,
) -> tuple[float, float]:
    """Narrow the steer-rate interval [lo, hi] so the steer angle stays within
    ``stops`` = [angle_min, angle_max] now and while braking afterwards (at the joint's
    acceleration and jerk limits).

    ``angle`` is the anchor angle beta_hat; the command r moves it to beta_hat + t_s r, then
    :func:`braking_travel` more. Returns (lo, hi); lo > hi means none is viable.
    """
    angle_min, angle_max = stops
    accel_max, jerk_max, dt = joint.accel_max, joint.jerk_max, joint.dt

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
    brake: bool = False,
) -> float | None:
    """The s nearest to 1 with every drive command s*free_i + coupled_i within the drive-rate
    limit and within accel_max*t_s of the previous command; None if no s works.

    s is sought in [0, 1] (the largest that works), or with ``brake`` on the whole line: then
    s > 1 (or s < 0, against a reversed command) is a braking base whose wheels cannot
    decelerate to the command within ``accel_max``: it keeps the speed they can shed in one
    period, along the new ICR, its wheels still rolling without slip (only meaningful for
    concurrent wheels, whose twist is rigid: a scale beyond 1 amplifies any no-skid residual).

    ``free_i`` = f_i(beta_ref) xi_ref / r_w is the part of eq. (5) that scales with the base
    twist, ``coupled_i`` = d beta_dot_ref,i / r_w the part due to the wheel's own steering.
    Scaling the twist by s keeps its direction and ICR (the motion is slowed, not distorted).
    """
    s_lo, s_hi = (-math.inf, math.inf) if brake else (0.0, 1.0)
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
    return min(max(1.0, s_lo), s_hi)


ROUNDOFF_EMPTY = 1e-12  # relative: an interval empty by less is a bound reached exactly


class SteerLimit:
    """One enforced steer limit: what it allows a wheel's steer-rate command this step.

    ``interval`` narrows the wheel's interval [lo, hi] (the limits before it in
    :func:`enforced_limits`) to the commands this limit admits and keeps viable; lo > hi: none.
    ``braking`` is the limit's rule for a wheel left without a viable command (a dead end,
    :func:`braking_rate`): the interval it still allows within [lo, hi], and whether it left
    none (then lo = hi is the rate that steers the wheel back within it, and the others after
    it are not asked). Without a braking rule of its own a limit brakes within its interval,
    or, if that misses [lo, hi], at the rate of [lo, hi] nearest to it (the limits before it
    come first).

    ``anchor`` is the angle the interval starts from [rad], ``prev_rate`` the previous
    steer-rate command [rad/s] (each limit clamps it to its +-v_max where it needs to),
    ``prev_accel`` its acceleration [rad/s^2]. ``uses_anchor``: the interval depends on the
    anchor, so a synchronised anchor that leaves none may fall back to the un-synchronised one.
    """

    __slots__ = ()
    uses_anchor: ClassVar[bool] = False

    def interval(
        self, anchor: float, prev_rate: float, prev_accel: float, lo: float, hi: float
    ) -> tuple[float, float]:
        raise NotImplementedError

    def braking(
        self, anchor: float, prev_rate: float, prev_accel: float, lo: float, hi: float
    ) -> tuple[float, float, bool]:
        nlo, nhi = self.interval(anchor, prev_rate, prev_accel, lo, hi)
        if nlo <= nhi:
            return nlo, nhi, False
        r = hi if nlo > hi else lo
        return r, r, False


@dataclass(frozen=True, slots=True)
class RateAccelLimit(SteerLimit):
    """The steer-rate and steer-acceleration limits (the paper's eq. 12, always enforced)."""

    rate_max: float  # v_max [rad/s]
    accel_max: float  # a_max [rad/s^2]
    dt: float  # t_s [s]

    def interval(self, anchor, prev_rate, prev_accel, lo, hi):
        e_lo, e_hi = eq12_rate_interval(prev_rate, self.rate_max, self.accel_max, self.dt)
        return max(e_lo, lo), min(e_hi, hi)

    def braking(self, anchor, prev_rate, prev_accel, lo, hi):
        lo, hi = self.interval(anchor, prev_rate, prev_accel, lo, hi)  # never empty
        return lo, hi, False


@dataclass(frozen=True, slots=True)
class JerkLimit(SteerLimit):
    """The steer-jerk limit, viable for the rate limit (:func:`jerk_rate_interval`).

    Braking: within the jerk interval if it meets [lo, hi]; else (a viability bound missed by
    round-off, a state the controller did not leave) the jerk limit alone,
    |r - r_prev - t_s a_prev| <= J t_s^2; if even that misses [lo, hi], the rate of [lo, hi]
    nearest to it (the rate and acceleration limits come first), except a gap of round-off
    only, which keeps the jerk (the smaller relative break)."""

    rate_max: float  # v_max [rad/s]
    accel_max: float  # a_max [rad/s^2]
    jerk_max: float  # J [rad/s^3]
    dt: float  # t_s [s]
    plan_jerk: float | None = None  # the jerk the ramp-down before v_max is planned at

    def _rates(self, prev_rate, prev_accel):
        prev = _jerk_base_rate(prev_rate, self.rate_max)
        return jerk_rate_interval(prev, prev_accel, self.rate_max, self.accel_max,
                                  self.jerk_max, self.dt, self.plan_jerk)

    def interval(self, anchor, prev_rate, prev_accel, lo, hi):
        jlo, jhi = self._rates(prev_rate, prev_accel)
        return max(lo, jlo), min(hi, jhi)

    def braking(self, anchor, prev_rate, prev_accel, lo, hi):
        jlo, jhi = self._rates(prev_rate, prev_accel)
        if max(lo, jlo) <= min(hi, jhi):
            return max(lo, jlo), min(hi, jhi), False
        prev = _jerk_base_rate(prev_rate, self.rate_max)
        dt, jerk_max = self.dt, self.jerk_max
        step = dt * jerk_max * dt
        box_lo = prev + dt * prev_accel - step
        box_hi = prev + dt * prev_accel + step
        # A jerk box beyond eq. (12) by round-off only (a ramp to v_max riding its bound
        # at the shortest periods): the gap d breaks the rate limit by d / v_max at the box
        # and the jerk limit by d / (J t_s^2) at eq. (12)'s edge; the smaller one is taken
        # (the rate limit met to round-off, _SLACK, when J t_s^2 < v_max).
        keep_jerk = jerk_max * dt * dt < self.rate_max
        if box_lo > hi:
            near = keep_jerk and box_lo - hi <= _SLACK * (1.0 + abs(hi))
            lo = hi = box_lo if near else hi
        elif box_hi < lo:
            near = keep_jerk and lo - box_hi <= _SLACK * (1.0 + abs(lo))
            lo = hi = box_hi if near else lo
        else:
            lo, hi = max(lo, box_lo), min(hi, box_hi)
        return lo, hi, False


def _jerk_base_rate(prev_rate: float, rate_max: float) -> float:
    """The rate the jerk box starts from: the previous rate, clamped into the rate limit
    unless it is beyond it by round-off only (_SLACK, the dead end's own allowance when it
    keeps the jerk): clamping that would shift the box and break the jerk limit by the same
    round-off divided by t_s^2 at the next sample."""
    if abs(prev_rate) - rate_max <= _SLACK * (1.0 + rate_max):
        return prev_rate
    return min(max(prev_rate, -rate_max), rate_max)


@dataclass(frozen=True, slots=True)
class RangeLimit(SteerLimit):
    """The steer stops [angle_min, angle_max], kept now and while braking afterwards
    (:func:`range_rate_interval`, braking as hard as ``accel_max`` and ``jerk_max`` allow).

    Braking: a wheel the stops leave no rate (beyond a stop, e.g. measured there, or unable to
    stop before one) takes the rate of the time-optimal approach to that stop under the
    acceleration and jerk limits (:func:`swmr.core.braking.approach_rate`): it is steered back
    inside and comes to rest at the stop, braking as hard as allowed while it still moves
    outward."""

    angle_min: float  # [rad], -inf: none
    angle_max: float  # [rad], inf: none
    rate_max: float  # v_max [rad/s]
    accel_max: float  # a_max [rad/s^2]
    jerk_max: float  # J [rad/s^3], inf: no jerk limit
    dt: float  # t_s [s]

    uses_anchor: ClassVar[bool] = True

    def interval(self, anchor, prev_rate, prev_accel, lo, hi):
        prev = min(max(prev_rate, -self.rate_max), self.rate_max)
        return range_rate_interval(anchor, prev, lo, hi, (self.angle_min, self.angle_max),
                                   SteerJoint(self.rate_max, self.accel_max, self.jerk_max, self.dt))

    def braking(self, anchor, prev_rate, prev_accel, lo, hi):
        nlo, nhi = self.interval(anchor, prev_rate, prev_accel, lo, hi)
        if nlo > nhi:
            stop = self.angle_max if nhi < lo else self.angle_min  # the upper stop left none
            prev = min(max(prev_rate, -self.rate_max), self.rate_max)
            r = approach_rate(stop - anchor, prev, lo, hi, self.accel_max, self.jerk_max,
                              self.dt)
            return r, r, True
        return nlo, nhi, False


def steer_limits_of(
    rate_max: float,
    accel_max: float,
    dt: float,
    *,
    jerk_max: float = math.inf,
    angle_min: float = -math.inf,
    angle_max: float = math.inf,
    plan_jerk: float | None = None,
) -> tuple[SteerLimit, ...]:
    """The steer limits of these values, in intersection order: eq. (12)
    (:class:`RateAccelLimit`), a finite ``jerk_max`` (:class:`JerkLimit`, its ramp-down planned
    at ``plan_jerk``), finite stops (:class:`RangeLimit`, braking within the jerk limit)."""
    out: list[SteerLimit] = [RateAccelLimit(rate_max, accel_max, dt)]
    if math.isfinite(jerk_max):
        out.append(JerkLimit(rate_max, accel_max, jerk_max, dt, plan_jerk))
    if math.isfinite(angle_min) or math.isfinite(angle_max):
        out.append(RangeLimit(angle_min, angle_max, rate_max, accel_max, jerk_max, dt))
    return tuple(out)


def braking_rate(
    limits: Sequence[SteerLimit], anchor: float, prev_rate: float, prev_accel: float
) -> tuple[float, bool]:
    """The steer-rate command of a wheel left without a viable command (a dead end), and
    whether a limit left it none at all (a steer stop: the wheel is steered back inside).

    Each limit's ``braking`` rule narrows the interval in turn; the rate is the one a limit
    left as its only one, else the allowed rate nearest 0 (the hardest braking allowed)."""
    lo, hi = -math.inf, math.inf
    for lim in limits:
        lo, hi, stop = lim.braking(anchor, prev_rate, prev_accel, lo, hi)
        if stop:
            return lo, True
    return min(max(0.0, lo), hi), False


class SteerRateBounds(NamedTuple):
    """Each wheel's admissible steer-rate interval for this step (:func:`steer_rate_bounds`)."""

    lo: list[float]  # [rad/s]
    hi: list[float]  # [rad/s]
    anchor: list[float]  # the angle each interval starts from [rad]
    dead_end: bool  # some wheel had no viable command: it brakes instead (braking_rate)
    beyond_stop: bool = False  # ... because of a steer stop: it is steered back inside


def steer_rate_bounds(
    anchor: Sequence[float],
    prev_rates: Sequence[float],
    prev_accels: Sequence[float],
    limits: Sequence[SteerLimit],
    *,
    fallback_anchor: Sequence[float] | None = None,
    accept_roundoff: bool = False,
) -> SteerRateBounds:
    """Each wheel's steer-rate interval: the intervals of ``limits`` (:func:`enforced_limits`:
    eq. 12, then the enforced jerk and range limits) intersected in order; a limit is asked
    only while the interval is not empty.

    If a limit that depends on the anchor leaves no viable command from ``anchor[i]`` but
    does from ``fallback_anchor[i]`` (the un-synchronised reference), that wheel keeps the
    fallback anchor this step: the synchronisation never breaks a limit. ``accept_roundoff``:
    an interval empty by round-off only (``lo <= hi + ROUNDOFF_EMPTY (1 + |hi|)``, a viability
    bound reached exactly) is the single rate ``lo`` rather than a dead end, if that rate is
    within the limits not asked. ``prev_accels`` may be empty (zeros).

    A wheel left without a viable command (``dead_end``: a wheel measured beyond a stop, a
    bound missed by round-off, a state corrupted from outside) gets the single rate of
    :func:`braking_rate`: it brakes within every limit, and a wheel beyond a stop
    (``beyond_stop``) is steered back inside within them; from the fallback anchor, if the
    synchronisation put it beyond the stop.
    """
    n = len(anchor)
    accels = prev_accels if len(prev_accels) == n else (0.0,) * n
    dead_end = beyond_stop = False
    rate_lo, rate_hi = [], []
    used = list(anchor)
    for i in range(n):
        prev, acc = prev_rates[i], accels[i]
        lo, hi = -math.inf, math.inf
        asked = 0
        for lim in limits:
            if not lo <= hi:
                break
            nlo, nhi = lim.interval(used[i], prev, acc, lo, hi)
            if nlo > nhi and lim.uses_anchor and fallback_anchor is not None:
                flo, fhi = lim.interval(fallback_anchor[i], prev, acc, lo, hi)
                if flo <= fhi:
                    nlo, nhi = flo, fhi
                    used[i] = fallback_anchor[i]
            lo, hi = nlo, nhi
            asked += 1
        if lo <= hi:
            pass
        elif accept_roundoff and lo <= hi + ROUNDOFF_EMPTY * (1.0 + abs(hi)) and all(
            _admits(lim, anchor[i], prev, acc, lo) for lim in limits[asked:]
        ):
            hi = lo
        else:
            dead_end = True
            lo, stop = braking_rate(limits, anchor[i], prev, acc)
            if stop and fallback_anchor is not None:  # the synchronisation broke a stop
                r, stop = braking_rate(limits, fallback_anchor[i], prev, acc)
                if not stop:
                    lo = r
                    used[i] = fallback_anchor[i]
            hi = lo
            beyond_stop = beyond_stop or stop
        rate_lo.append(lo)
        rate_hi.append(hi)
    return SteerRateBounds(rate_lo, rate_hi, used, dead_end, beyond_stop)


def _admits(lim: SteerLimit, anchor: float, prev_rate: float, prev_accel: float,
            rate: float) -> bool:
    """Whether ``lim`` admits the single command ``rate`` (its interval on [rate, rate])."""
    lo, hi = lim.interval(anchor, prev_rate, prev_accel, rate, rate)
    return lo <= hi


CLAMP_REPORT_TOL = 1e-9  # [rad/s] a steer rate beyond its interval by more is reported clamped


class ClampedRates(NamedTuple):
    """Steer rates clamped to their intervals (:func:`clamp_steer_rates`)."""

    rates: list[float]  # [rad/s]
    clamped: bool  # some rate was beyond its interval by more than round-off
    limited: bool  # ... and within eq. (12): a jerk or range limit made the difference


class ClampRule(NamedTuple):
    """How :func:`clamp_steer_rates` clamps: ``narrowed``, the intervals include jerk or range
    limits (a clamp inside eq. 12 is reported ``limited``); ``braking``, a rate beyond its
    interval follows the time-optimal stop; ``fixed_aim``, every rate does."""

    narrowed: bool
    braking: bool = False
    fixed_aim: bool = False


def clamp_steer_rates(
    rates: Sequence[float | None],
    rate_lo: Sequence[float],
    rate_hi: Sequence[float],
    prev_rates: Sequence[float],
    joint: SteerJoint,
    rule: ClampRule,
) -> ClampedRates:
    """Clamp each steer rate to its interval, last, so every limit holds by construction.

    A rate of None (the ICR on that wheel's hip, eq. 13 undefined) becomes the admissible
    rate nearest 0, silently. ``rule.narrowed``: the intervals include jerk or range limits,
    so a clamp inside eq. (12) is reported as ``limited``.

    With ``rule.braking`` a rate beyond its interval by more than round-off is not
    clamped to the edge (a bang-bang law that overshoots and cycles) but replaced by the rate
    of the time-optimal stop at the same target angle under the joint's acceleration and jerk
    limits (:func:`swmr.core.braking.approach_rate`); with ``rule.fixed_aim`` too (the target
    does not move with the ICR loop: parallel steering, re-synchronisation) every rate is,
    never the one-step rate, which would land with a rate it cannot brake.
    """
    rate_max, accel_max, jerk_max, dt = joint
    narrowed, braking, fixed_aim = rule
    clamped = limited = False
    out = []
    for r, lo, hi, prev in zip(rates, rate_lo, rate_hi, prev_rates):
        if r is None:
            out.append(min(max(0.0, lo), hi))
            continue
        if braking and fixed_aim:
            r = approach_rate(r * dt, min(max(prev, -rate_max), rate_max), lo, hi, accel_max,
                              jerk_max, dt)
        elif r < lo or r > hi:
            beyond = r < lo - CLAMP_REPORT_TOL or r > hi + CLAMP_REPORT_TOL
            if beyond:
                clamped = True
                lo12, hi12 = eq12_rate_interval(prev, rate_max, accel_max, dt)
                if narrowed and lo12 - CLAMP_REPORT_TOL <= r <= hi12 + CLAMP_REPORT_TOL:
                    limited = True  # eq. (12) alone would have allowed it
            if braking and beyond:
                r = approach_rate(r * dt, min(max(prev, -rate_max), rate_max), lo, hi,
                                  accel_max, jerk_max, dt)
            else:
                r = min(max(r, lo), hi)
        out.append(r)
    return ClampedRates(out, clamped, limited)


def unwinding_targets(
    hips: Sequence[tuple[float, float]],
    anchor: Sequence[float],
    icr_desired: tuple[float, float],
    angle_min: float,
    angle_max: float,
) -> dict[int, float]:
    """Wheels that must unwind to follow ICR*: {wheel: flipped target angle [rad]}.

    The shortest turn toward ICR* (eqs. 13, 14) would end beyond a steer stop, while the same
    axle line reached the other way (the angle -/+ pi) is inside the stops.
    """
    return unwinding_from_angles(
        [steer_angle_to_icr(h, icr_desired) for h in hips], anchor, angle_min, angle_max
    )


def unwinding_from_angles(
    angles: Sequence[float | None], anchor: Sequence[float], angle_min: float, angle_max: float
) -> dict[int, float]:
    """:func:`unwinding_targets` from eq. (13)'s angle toward ICR* of each wheel (None: the
    ICR on its hip)."""
    out = {}
    for i, (beta, b) in enumerate(zip(angles, anchor)):
        if beta is None:
            continue
        delta = reduce_mod_pi(beta - b)
        target = b + delta
        if angle_min <= target <= angle_max:
            continue
        alt = target - math.copysign(math.pi, delta)
        if angle_min <= alt <= angle_max:
            out[i] = alt
    return out


DRIVE_CLAMP_REPORT_TOL = 1e-12  # relative: a drive clamped by more is reported DRIVE_CLAMPED


class LimitedDrives(NamedTuple):
    """The twist and drive commands within the drive limits (:func:`limit_drive_rates`)."""

    twist: tuple[float, float, float]
    drive_rates: list[float]  # [rad/s]
    scaled: bool  # the twist was scaled down uniformly
    clamped: bool  # no uniform scale sufficed: some drive was clamped (no-skid broken)


STOP_DECEL_DEFAULT = 9.81  # [m/s^2] a zero command's braking at the contact (1 g) without drive_accel_max
STOP_SPEED = 1e-3  # [m/s] eq. (15)'s decay stops a wheel slower than this (no drive limits)
# A stop brakes at this share of the drive deceleration: the new steer angles' rounding then
# stays within the drives' acceleration box (no DRIVE_CLAMPED for 1e-9 rad/s).
STOP_MARGIN = 1.0 - 1e-6


def stop_deceleration(model) -> float:
    """The drive deceleration [rad/s^2] a zero command brakes at with the drive limits
    enforced: the model's ``drive_accel_max``, or :data:`STOP_DECEL_DEFAULT` at the contact
    (/ r_w) where it has none."""
    if model.drive_accel_max != math.inf:
        return model.drive_accel_max
    return STOP_DECEL_DEFAULT / model.wheel_radius


def rolling_rates(
    drive_rates: Sequence[float], steer_rates: Sequence[float], steer_offset: float,
    wheel_radius: float,
) -> list[float]:
    """phi_dot_i - d beta_dot_i / r_w [rad/s]: the part of eq. (5) that scales with the base
    twist (the rest turns the wheel with its own steering, the steer offset's coupling)."""
    return [p - steer_offset * b / wheel_radius for p, b in zip(drive_rates, steer_rates)]


def cap_rolling_rates(
    drive_rates: Sequence[float], steer_rates: Sequence[float], twist: tuple[float, float, float],
    cap: float, *, steer_offset: float, wheel_radius: float,
) -> tuple[tuple[float, float, float], list[float], bool]:
    """(twist, drive rates, scaled): the twist scaled down uniformly, ICR kept, so that no
    wheel's rolling rate (:func:`rolling_rates`) exceeds ``cap`` [rad/s]."""
    free = rolling_rates(drive_rates, steer_rates, steer_offset, wheel_radius)
    peak = 0.0
    for f in free:
        a = abs(f)
        if a > peak:
            peak = a
    if peak <= cap:
        return twist, list(drive_rates), False
    k = cap / peak
    drives = [k * f + steer_offset * b / wheel_radius for f, b in zip(free, steer_rates)]
    return (k * twist[0], k * twist[1], k * twist[2]), drives, True


def stop_rate_cap(
    prev_rolling_rates: Sequence[float], *, decel: float, decay: float, dt: float,
    wheel_radius: float,
) -> float:
    """The largest rolling rate (:func:`rolling_rates`) [rad/s] a zero command allows this
    period (beyond the paper): whatever the measurements, the wheels' rolling peak falls every
    period, so they stop and stay stopped (a steering wheel with a steer offset still turns
    with its steering, without scrubbing, until the steering is at rest too).

    With ``decel`` > 0 (the drive limits enforced) the previous peak less ``decel`` t_s:
    every drive reaches 0 within peak / decel + one period, braking at that limit. With
    ``decel`` = 0 (the paper's configuration) the previous peak times 1 - ``decay`` t_s (eq.
    15 with K_p = 2 ``decay`` stops the base faster than that, so the guard leaves it alone),
    and 0 below :data:`STOP_SPEED`."""
    peak = 0.0
    for p in prev_rolling_rates:
        a = abs(p)
        if a > peak:
            peak = a
    if not peak < math.inf:  # a state that is not ours: stop now
        return 0.0
    if decel > 0.0:
        return max(0.0, peak - STOP_MARGIN * decel * dt)
    cap = peak * max(0.0, 1.0 - decay * dt)
    return cap if cap * wheel_radius >= STOP_SPEED else 0.0


def braking_twist(
    twist_prev: tuple[float, float, float], prev_rolling_rates: Sequence[float], decel: float,
    dt: float, *, creep: float = 0.0, length: float = 1.0,
) -> tuple[float, float, float]:
    """A zero command's twist with the drive limits enforced (beyond the paper, in place of
    eq. 15): the previous twist scaled down so that the fastest rolling wheel slows by
    ``decel`` t_s (:func:`stop_rate_cap`) and every other by less: the base brakes along its
    ICR at the drive deceleration limit, whatever the measurements say. ``decel`` = 0: at
    once. With ``creep`` > 0 [m/s] it keeps at least that speed (the speed measure
    max(|v|, L |theta_dot|), L = ``length``) along the previous twist."""
    peak = 0.0
    for p in prev_rolling_rates:
        a = abs(p)
        if a > peak:
            peak = a
    k = 1.0 - STOP_MARGIN * decel * dt / peak if decel > 0.0 and 0.0 < peak < math.inf else 0.0
    if creep > 0.0:
        speed = max(math.hypot(twist_prev[0], twist_prev[1]), length * abs(twist_prev[2]))
        if speed > 0.0 and k * speed < creep:
            k = creep / speed
    if k <= 0.0:
        return (0.0, 0.0, 0.0)
    return (k * twist_prev[0], k * twist_prev[1], k * twist_prev[2])


class DriveJoints(NamedTuple):
    """The wheels' drive joints at the control period: the steer offset d [m] and wheel radius
    r_w [m] (the steer rates' share of the drive rate), phi_dot_max [rad/s], phi_ddot_max
    [rad/s^2] and t_s [s]."""

    steer_offset: float
    wheel_radius: float
    rate_max: float
    accel_max: float
    dt: float


def limit_drive_rates(
    drive_rates: Sequence[float],
    steer_rates: Sequence[float],
    twist: tuple[float, float, float],
    prev_drive_rates: Sequence[float],
    drives: DriveJoints,
    brake: bool = False,
) -> LimitedDrives:
    """A uniform twist scale for the drive limits, given eq. (5)'s drive commands.

    The s nearest to 1 keeping every drive within ``rate_max`` and within ``accel_max`` t_s of
    its previous command (:func:`drive_scale`) scales the twist: the ICR is kept, and the
    twist stays the one the wheels roll with — slowed (s < 1), or with ``brake`` (concurrent
    wheels), when they cannot decelerate to the command within ``accel_max``, braking at that
    limit (s > 1, or s < 0 toward a reversed command). If no s works (the steering alone
    needs more), the rate limit is kept by the largest s in [0, 1] and each drive is clamped
    to its acceleration limit (``clamped``; this breaks no-skid slightly), and the scaled
    twist is returned so eq. (15) does not wind up.
    """
    steer_offset, wheel_radius, rate_max, accel_max, dt = drives
    n = len(drive_rates)
    prev = prev_drive_rates if len(prev_drive_rates) == n else (0.0,) * n
    coupled = [steer_offset * r / wheel_radius for r in steer_rates]
    free = [dv - c for dv, c in zip(drive_rates, coupled)]
    s = drive_scale(free, coupled, prev, rate_max, accel_max, dt, brake)
    if brake and s is not None and not math.isfinite(s):  # a near-zero twist: no braking scale
        s = drive_scale(free, coupled, prev, rate_max, accel_max, dt)
    if s == 1.0:
        return LimitedDrives(twist, list(drive_rates), False, False)
    scaled, clamped = s is not None, False
    if s is None:
        s = drive_scale(free, coupled, prev, rate_max, math.inf, dt) or 0.0
    twist = (twist[0] * s, twist[1] * s, twist[2] * s)
    drives = [s * a + b for a, b in zip(free, coupled)]
    step = accel_max * dt
    out = []
    for dv, p in zip(drives, prev):
        lo, hi = max(-rate_max, p - step), min(rate_max, p + step)
        if lo > hi:  # previous command beyond the rate limit (not ours): go toward the limit
            lo = hi = min(max(p, -rate_max), rate_max)
        c = min(max(dv, lo), hi)
        if c != dv and abs(c - dv) > DRIVE_CLAMP_REPORT_TOL * max(1.0, abs(dv)):
            clamped = True
        out.append(c)
    return LimitedDrives(twist, out, scaled, clamped)


# --- Limits as components --------------------------------------------------------------------
# What ControllerParams.limits holds: one object per limit beyond eq. (12), in the order the
# step intersects their steer intervals. Each owns and validates its parameters and yields its
# pieces for a model and a control period (a steer-rate interval with its braking rule, the
# jerk the steer braking is planned with, the steer stops, the drive limits' twist scale, the
# contact's sideways acceleration); the step knows no concrete limit. A new limit is a
# subclass here (a ``kind`` and the hooks it needs) and its mirror in cpp/src/limits.cpp.


class SteerContext(NamedTuple):
    """What every steer limit's piece may depend on: the other enforced limits' jerk and stops."""

    jerk_max: float  # the enforced steer-jerk limit [rad/s^3] (inf: none)
    stops: tuple[float, float] | None  # the enforced finite steer stops [rad], if any


def limit_field_comment(limit: "Limit", name: str) -> str:
    """The one-line comment of a limit's parameter in TOML files: [unit] doc."""
    return field_text(next(f for f in fields(limit) if f.name == name).metadata)  # type: ignore[arg-type]


class Limit:
    """A limit the controller enforces beyond the paper's eq. (12) (the steer rate and
    acceleration limits, always enforced), given in ``ControllerParams(limits=[...])``.

    A limit is a frozen object: its fields are its own parameters (validated at construction,
    an error naming the field and its range); the model supplies the joint values. It yields
    the pieces it limits, each hook returning "nothing" by default:

    * :meth:`steer`: a :class:`SteerLimit` narrowing every wheel's steer-rate interval, with
      its rule for a wheel left without a viable command;
    * :meth:`steer_jerk_max`: the jerk every steer braking is planned with;
    * :meth:`steer_stops`: the steer stops the wheels unwind from;
    * :meth:`drive_limited`: the twist is scaled to the model's drive rate and acceleration
      limits, and a zero command brakes at their deceleration;
    * :meth:`contact_accel_max`: the sideways acceleration of a moving wheel's contact.

    ``kind`` names the limit in files (``[[limits]] kind = "steer_jerk"``) and the compiled
    core's class of the same name.
    """

    __slots__ = ()
    kind: ClassVar[str] = ""
    KINDS: ClassVar[dict[str, type["Limit"]]] = {}

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        if cls.__dict__.get("kind"):
            Limit.KINDS[cls.kind] = cls  # the last class of a kind (dataclass slots re-creates it)

    def __post_init__(self) -> None:
        owner = type(self).__name__
        for f in fields(self):  # type: ignore[arg-type]
            m = f.metadata
            valid = ValidRange(m["low"], m["high"], m["low_open"], m["inf_ok"])
            value = in_range(owner, f.name, getattr(self, f.name), valid,
                             f" {m['unit']}" if m["unit"] else "")
            object.__setattr__(self, f.name, value)

    def steer(self, model: "RobotModel", dt: float, context: SteerContext) -> SteerLimit | None:
        """This limit's steer-rate interval piece for ``model`` at period ``dt``; None: none."""
        return None

    def steer_jerk_max(self, model: "RobotModel") -> float:
        """The steer jerk [rad/s^3] this limit bounds (inf: none)."""
        return math.inf

    def steer_stops(self, model: "RobotModel") -> tuple[float, float] | None:
        """The finite steer stops [rad] this limit keeps, if any."""
        return None

    def drive_limited(self, model: "RobotModel") -> bool:
        """Whether this limit scales the twist to the model's drive limits."""
        return False

    def contact_accel_max(self) -> float:
        """The sideways contact acceleration [m/s^2] this limit bounds (inf: none)."""
        return math.inf

    def to_dict(self) -> dict:
        """Plain data: ``kind`` and every parameter (:meth:`from_dict` reads it back)."""
        return {"kind": self.kind, **{f.name: getattr(self, f.name) for f in fields(self)}}  # type: ignore[arg-type]

    @staticmethod
    def from_dict(data: object, *, source: str = "limits") -> "Limit":
        """The limit of plain data ``{"kind": ..., <parameter>: ...}``; unknown kinds and keys
        get a "did you mean"."""
        if isinstance(data, Limit):
            return data
        if not isinstance(data, dict) or "kind" not in data:
            raise ConfigError(f"{source} = {data!r}: expected a table with a 'kind' "
                              f"(one of {', '.join(sorted(Limit.KINDS))})")
        values = dict(data)
        kind = values.pop("kind")
        if kind not in Limit.KINDS:
            check_keys(f"{source}: kind", [str(kind)], Limit.KINDS)
        cls = Limit.KINDS[kind]
        check_keys(f"{source} ({kind})", values, ["kind", *(f.name for f in fields(cls))])  # type: ignore[arg-type]
        try:
            return cls(**values)
        except ConfigError as exc:  # a parameter out of range: say where it was read
            raise ConfigError(f"{source}: {exc}") from None


@dataclass(frozen=True, slots=True)
class SteerJerk(Limit):
    """The model's steer-jerk limit ``steer_jerk_max`` (:class:`JerkLimit`, viable for the rate
    limit). ``plan_share``: the share of the jerk the ramp-down before steer_rate_max is
    planned at (below 1 the wheels coupled through the ICR can follow it; without steer stops
    only: their viability brakes at the full jerk)."""

    kind: ClassVar[str] = "steer_jerk"
    plan_share: float = declared(
        1.0, "share of the steer jerk limit planning the ramp-down before beta_dot_max",
        valid=ValidRange(0.01, 1.0))

    def steer(self, model, dt, context):
        if not math.isfinite(model.steer_jerk_max):
            return None
        jerk = model.steer_jerk_max
        plan = None if context.stops is not None or self.plan_share >= 1.0 else self.plan_share * jerk
        return JerkLimit(model.steer_rate_max, model.steer_accel_max, jerk, dt, plan)

    def steer_jerk_max(self, model):
        return model.steer_jerk_max


@dataclass(frozen=True, slots=True)
class SteerRange(Limit):
    """The model's steer stops [steer_angle_min, steer_angle_max], kept now and while braking
    afterwards (:class:`RangeLimit`); a wheel that must pass a stop to follow ICR* unwinds."""

    kind: ClassVar[str] = "steer_range"

    def steer(self, model, dt, context):
        if context.stops is None:
            return None
        return RangeLimit(*context.stops, model.steer_rate_max, model.steer_accel_max,
                          context.jerk_max, dt)

    def steer_stops(self, model):
        if math.isfinite(model.steer_angle_min) or math.isfinite(model.steer_angle_max):
            return (model.steer_angle_min, model.steer_angle_max)
        return None


@dataclass(frozen=True, slots=True)
class DriveLimits(Limit):
    """The model's drive rate and acceleration limits: the twist is scaled uniformly so every
    drive command stays within them (:func:`limit_drive_rates`), the ICR moves no faster than
    the drives can follow (projective ICR), and a zero command brakes the drives at
    :func:`stop_deceleration`."""

    kind: ClassVar[str] = "drive"

    def drive_limited(self, model):
        return True


@dataclass(frozen=True, slots=True)
class Grip(Limit):
    """The contact's grip (projective ICR): the ICR turns a wheel rolling at speed v by at most
    ``accel_max`` / v rad/s, so its sideways acceleration stays within the friction mu g."""

    kind: ClassVar[str] = "grip"
    accel_max: float = declared(
        9.81, "the sideways acceleration a moving wheel's ground contact takes (friction, mu g)",
        unit="m/s^2", valid=ValidRange(0.0, _INF, low_open=True))

    def contact_accel_max(self):
        return self.accel_max


@dataclass(frozen=True, slots=True)
class SteerRateCap(Limit, SteerLimit):
    """A steer-rate bound below the model's, |beta_dot| <= ``rate_max`` (a quiet mode, a cable
    that must not be wound fast): its own steer piece narrows every wheel's interval to
    [-rate_max, rate_max], and a wheel turning faster brakes toward it at the model's
    acceleration limit (the default braking rule). The example of a limit added as one class:
    nothing else in the step knows it (its mirror: ``SteerRateCap`` in cpp/src/limits.cpp)."""

    kind: ClassVar[str] = "steer_rate_cap"
    rate_max: float = declared(1.0, "the steer rate bound", unit="rad/s",
                                       valid=ValidRange(0.0, 1e6, low_open=True))

    def steer(self, model, dt, context):
        return self

    def interval(self, anchor, prev_rate, prev_accel, lo, hi):
        return max(lo, -self.rate_max), min(hi, self.rate_max)


class EnforcedLimits(NamedTuple):
    """The limits the step enforces (:func:`enforced_limits`): the steer pieces (eq. 12 first)
    and what the components say of jerk, stops, drives and grip."""

    steer: tuple[SteerLimit, ...]
    steer_jerk_max: float  # the enforced steer-jerk limit J (inf: none): braking plans with it
    stops: tuple[float, float] | None  # the enforced finite steer stops [rad]
    drive_limited: bool  # drive rate/acceleration limits enforced and finite
    drive_accel_max: float  # the enforced drive acceleration limit [rad/s^2] (inf: none)
    stop_decel: float  # a zero command's drive deceleration [rad/s^2]; 0: eq. (15)'s decay
    contact_accel_max: float  # the enforced sideways contact acceleration [m/s^2] (inf: none)

    @property
    def steer_narrowed(self) -> bool:
        """Eq. (12) is narrowed by another limit."""
        return len(self.steer) > 1


def enforced_limits(model: "RobotModel", dt: float, limits: Sequence[Limit]) -> EnforcedLimits:
    """What ``limits`` (ControllerParams.limits) enforce on ``model`` at period ``dt``: eq. (12)
    (:class:`RateAccelLimit`) then each limit's steer piece in the given order; the smallest
    jerk and the first stops any limit gives; with the drive limits enforced a zero command
    brakes the drives at :func:`stop_deceleration`, without (the paper's configuration) eq.
    (15) stops the base, guarded (:func:`stop_rate_cap`)."""
    jerk = min((lim.steer_jerk_max(model) for lim in limits), default=math.inf)
    stops = next((s for lim in limits if (s := lim.steer_stops(model)) is not None), None)
    context = SteerContext(jerk, stops)
    steer: list[SteerLimit] = [RateAccelLimit(model.steer_rate_max, model.steer_accel_max, dt)]
    steer += [p for lim in limits if (p := lim.steer(model, dt, context)) is not None]
    drive = any(lim.drive_limited(model) for lim in limits)
    grip = min((lim.contact_accel_max() for lim in limits), default=math.inf)
    return EnforcedLimits(
        tuple(steer), jerk, stops,
        drive and (model.drive_rate_max != math.inf or model.drive_accel_max != math.inf),
        model.drive_accel_max if drive else math.inf,
        stop_deceleration(model) if drive else 0.0,
        grip,
    )
