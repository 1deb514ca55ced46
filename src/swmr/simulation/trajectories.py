"""Desired-twist trajectories: the paper's benchmark (section IV-A) and random stress commands.

A trajectory is a callable ``traj(t) -> (twist_des, twist_acc_des)`` (base frame, SI units)
with a ``duration`` [s] and ``segment_starts`` (the times of its commanded discontinuities),
which the metrics use to measure settling after each jump.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, field

from ..core.errors import ConfigError
from ..core.model import RobotModel

__all__ = [
    "BenchmarkTrajectory", "PLAUSIBLE_KINDS", "RandomCommands", "STRESS_KINDS", "tc4b", "Vec3", "ZERO",
]

Vec3 = tuple[float, float, float]
ZERO: Vec3 = (0.0, 0.0, 0.0)


def tc4b(v_i: float, v_f: float, t_i: float, t_f: float, t: float) -> tuple[float, float]:
    """T_c4b velocity blend of eq. (17) and its time derivative, as a C^2 profile.

    Corrected (docs/concepts/pipeline.md): zero first and second derivative at t_i and t_f, quartic
    blends of length T_b = 0.1 (t_f - t_i) at both ends, linear in between. With
    m = (v_f - v_i) / (T - T_b) the quartic v_i + (m/T_b^2) tau^3 - (m/(2 T_b^3)) tau^4 joins
    the line with matching slope and zero curvature. Returns (value, d value / dt).
    """
    if t <= t_i:
        return v_i, 0.0
    if t >= t_f:
        return v_f, 0.0
    T = t_f - t_i
    tb = 0.1 * T
    m = (v_f - v_i) / (T - tb)
    tau = t - t_i
    if tau < tb:
        return (
            v_i + m / tb**2 * tau**3 - m / (2 * tb**3) * tau**4,
            3 * m / tb**2 * tau**2 - 2 * m / tb**3 * tau**3,
        )
    tau_e = t_f - t
    if tau_e < tb:
        return (
            v_f - (m / tb**2 * tau_e**3 - m / (2 * tb**3) * tau_e**4),
            3 * m / tb**2 * tau_e**2 - 2 * m / tb**3 * tau_e**3,
        )
    return v_i + m * tb / 2 + m * (tau - tb), m


@dataclass(frozen=True)
class BenchmarkTrajectory:
    """The paper's 5-part benchmark (section IV-A, Fig. 7), 0-30 s, for any robot.

    Hip k of the paper (1-based) is ``model.hip_positions[(k - 1) % N]``; on the MPO-700 these
    are front-left, front-right, rear-right, rear-left.

    * 0-2 s:  xi* = 0.5 [h_x2^2 + h_y2, 0, 1]  (lead-in to the parabola)
    * 2-6 s:  parabolic ICR Y = (X - h_x2)^2 + h_y2 with vertex at hip 2 (eq. 17, corrected)
    * 6-8 s:  rotation about hip 1 (ICR exactly at a kinematic singularity)
    * 8-10 s: pure translation v_ar = (0.2, 0.1) m/s
    * 10-28 s: rotation about hips 1, 2, 3, 4, 2, 1, 4, 3, 1 for 2 s each
    * 28-30 s: zero twist

    xi_ddot* is the derivative inside each segment and 0 at the jumps.
    """

    model: RobotModel
    duration: float = 30.0
    v_ar: tuple[float, float] = (0.2, 0.1)  # [m/s]
    segment_starts: tuple[float, ...] = field(
        default=(0.0, 2.0, 6.0, 8.0) + tuple(float(t) for t in range(10, 30, 2)), init=False
    )
    # The rotations about a hip, where eq. (11) makes the steering chatter [s].
    chatter_windows: tuple[tuple[float, float], ...] = field(
        default=((6.0, 8.0), (10.0, 28.0)), init=False
    )

    def _hip(self, k: int) -> tuple[float, float]:
        h = self.model.hip_positions
        return h[(k - 1) % len(h)]

    def _about_hip(self, k: int) -> Vec3:
        hx, hy = self._hip(k)
        return (0.5 * hy, -0.5 * hx, 0.5)

    def __call__(self, t: float) -> tuple[Vec3, Vec3]:
        hx2, hy2 = self._hip(2)
        if t < 2.0:
            return (0.5 * (hx2 * hx2 + hy2), 0.0, 0.5), ZERO
        if t < 6.0:
            yd, ydd = tc4b(0.0, -hx2, 2.0, 6.0, t)
            u = 2.0 * yd + hx2
            return (0.5 * (u * u + hy2), yd, 0.5), (2.0 * u * ydd, ydd, 0.0)
        if t < 8.0:
            return self._about_hip(1), ZERO
        if t < 10.0:
            return (self.v_ar[0], self.v_ar[1], 0.0), ZERO
        if t < 28.0:
            order = (1, 2, 3, 4, 2, 1, 4, 3, 1)
            return self._about_hip(order[min(int((t - 10.0) // 2.0), 8)]), ZERO
        return ZERO, ZERO


STRESS_KINDS = ("hip", "translation", "zero", "general", "tiny", "huge")
PLAUSIBLE_KINDS = ("hip", "translation", "zero", "general")


@dataclass(frozen=True)
class RandomCommands:
    """Seeded random piecewise-constant (discontinuous) twist commands.

    Each segment lasts ``segment_min``..``segment_max`` seconds and is one of ``kinds``: pure
    rotation about a hip (either sense, |omega| in [0.2, 1] ``angular_speed``), pure
    translation (|v| in [0.05, 1] ``speed``), zero, a general twist (|v_x|, |v_y| <= ``speed``,
    |omega| <= ``angular_speed``), a tiny twist (|.| ~ 1e-10) or a huge twist (|.| ~ 1e12).
    The desired acceleration is zero.

    The defaults are the **stress** profile (every kind, tiny and huge included: what
    ``swmr compare`` and the sweeps' "stress" scenario run); :meth:`plausible` gives commands
    a real robot could follow.
    """

    model: RobotModel
    duration: float
    seed: int = 0
    segment_min: float = 0.1  # [s]
    segment_max: float = 1.5  # [s]
    speed: float = 0.5  # typical linear speed [m/s]
    angular_speed: float = 1.0  # typical angular speed [rad/s]
    kinds: tuple[str, ...] = STRESS_KINDS
    segments: tuple[tuple[float, Vec3, str], ...] = field(init=False)
    segment_starts: tuple[float, ...] = field(init=False)

    KINDS = STRESS_KINDS

    @classmethod
    def plausible(cls, model: RobotModel, duration: float, seed: int = 0, **kw) -> "RandomCommands":
        """Random commands physically plausible for ``model``: no tiny or huge twists, each
        held 1-4 s, and speeds such that no wheel is asked to roll faster than 0.9 x its drive
        limit.

        With w = r_w phi_dot_max (1 m/s if the model has no drive limit) and R the largest
        hip distance from the base origin: ``speed`` = 0.3 w, ``angular_speed`` = 0.3 w / R.
        A contact point is at most 2R from a hip and R + d from the origin, so a rotation about
        a hip rolls a wheel at <= 0.6 w (+ d omega) and a general twist at <= (0.3 sqrt 2 + 0.3) w.
        """
        wheel_speed = model.wheel_radius * model.drive_rate_max if math.isfinite(model.drive_rate_max) else 1.0
        reach = max(math.hypot(*h) for h in model.hip_positions)
        kw.setdefault("speed", 0.3 * wheel_speed)
        kw.setdefault("angular_speed", 0.3 * wheel_speed / reach)
        kw.setdefault("kinds", PLAUSIBLE_KINDS)
        kw.setdefault("segment_min", 1.0)  # commands held long enough to be reached (~1-2 s)
        kw.setdefault("segment_max", 4.0)
        return cls(model=model, duration=duration, seed=seed, **kw)

    def __post_init__(self) -> None:
        unknown = [k for k in self.kinds if k not in STRESS_KINDS]
        if not self.kinds or unknown:
            raise ConfigError(
                f"RandomCommands.kinds = {self.kinds!r}: expected a non-empty subset of {STRESS_KINDS}"
            )
        rng = random.Random(self.seed)
        segs = []
        t = 0.0
        while t < self.duration:
            kind = rng.choice(self.kinds)
            segs.append((t, self._draw(rng, kind), kind))
            t += rng.uniform(self.segment_min, self.segment_max)
        object.__setattr__(self, "segments", tuple(segs))
        object.__setattr__(self, "segment_starts", tuple(s[0] for s in segs))

    def _draw(self, rng: random.Random, kind: str) -> Vec3:
        v = self.speed
        if kind == "hip":
            hx, hy = rng.choice(self.model.hip_positions)
            w = rng.choice((-1.0, 1.0)) * rng.uniform(0.2, 1.0) * self.angular_speed
            return (w * hy, -w * hx, w)
        if kind == "translation":
            a = rng.uniform(-math.pi, math.pi)
            s = rng.uniform(0.05, 1.0) * v
            return (s * math.cos(a), s * math.sin(a), 0.0)
        if kind == "zero":
            return ZERO
        if kind == "general":
            return (rng.uniform(-v, v), rng.uniform(-v, v), rng.uniform(-1.0, 1.0) * self.angular_speed)
        scale = 1e-10 if kind == "tiny" else 1e12
        return tuple(scale * rng.uniform(-1.0, 1.0) for _ in range(3))  # type: ignore[return-value]

    def __call__(self, t: float) -> tuple[Vec3, Vec3]:
        segs = self.segments
        lo, hi = 0, len(segs) - 1
        while lo < hi:  # last segment starting at or before t
            mid = (lo + hi + 1) // 2
            if segs[mid][0] <= t:
                lo = mid
            else:
                hi = mid - 1
        return segs[lo][1], ZERO
