"""Controller parameters (the paper's Table I, and the fields beyond the paper).

:class:`ControllerParams` validates every field at construction: an error names the field,
the value and its valid range. ``ControllerParams()`` is the paper's configuration;
``ControllerParams.robust()`` turns on every improvement beyond it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ._validate import check_keys, in_range
from .errors import ConfigError
from .model import RobotModel

_OWNER = "ControllerParams"
_SATURATIONS = ("component", "norm")
_ANCHORS = ("measured", "reference")
_SINGULAR_MODES = ("push", "settle")
_ICR_SPACES = ("planar", "projective")
_INF = math.inf
MAX_BRAKING_PERIODS = 10_000  # with steer stops: braking from steer_rate_max takes at most this

# Validated range of every numeric field: (low, high, unit, low end open, inf allowed).
# Within them the step cannot overflow, divide by zero or loop without end: commands are
# bounded by guards.COMMAND_MAGNITUDE_MAX, so every ICR stays within a few R_inf (lambda t_s
# R_inf <= 1e10 m), the damping squared stays a normal float (> 1e-300), and so on. The
# bounds are generous: a real robot's values lie far inside (README, "Validated ranges").
PARAM_RANGES: dict[str, tuple[float, float, str, bool, bool]] = {
    "dt": (1e-4, 1.0, " s", False, False),
    "icr_gain": (0.0, 1e4, " 1/s", True, False),
    "twist_gain": (0.0, 1e4, " 1/s", True, False),
    "icr_radius_max": (1e-3, 1e6, " m", False, False),
    "icr_rate_max": (0.0, 1e9, " m/s", True, False),
    "icr_eps": (1e-15, 1.0, "", False, False),
    "parallel_threshold": (0.0, 0.5 * math.pi, " rad", True, False),
    "singular_zone_radius": (0.0, 1e3, " m", True, False),
    "odometry_damping": (1e-12, 1e3, "", False, False),
    "projection_damping": (1e-12, 1e3, "", False, False),
    "side_switch_radius": (0.0, 1e6, " m", False, False),
    "command_timeout": (0.0, _INF, " s", True, True),
    "linear_speed_max": (0.0, _INF, " m/s", True, True),
    "angular_speed_max": (0.0, _INF, " rad/s", True, True),
    "measurement_tolerance": (0.0, _INF, " rad", True, True),
    "encoder_freeze_angle": (0.0, _INF, " rad", True, True),
    "measurement_timeout": (0.0, _INF, " s", True, True),
    "reference_sync_time": (0.0, _INF, " s", True, True),
    "jerk_plan_share": (0.01, 1.0, "", False, False),
    "twist_correction_max": (0.0, _INF, "", True, True),
    "stall_time": (0.0, _INF, " s", True, True),
}


@dataclass(frozen=True, slots=True, kw_only=True)
class ControllerParams:
    """Controller parameters; the defaults are the paper's Table I.

    Paper symbol -> field: t_s -> ``dt``, lambda -> ``icr_gain``, K_p -> ``twist_gain``,
    R_inf -> ``icr_radius_max``, V_dot_max -> ``icr_rate_max``, delta_1 -> ``icr_eps``,
    beta_th -> ``parallel_threshold``, R_zone -> ``singular_zone_radius``,
    delta -> ``odometry_damping`` (and ``projection_damping`` for G^+ in eq. 16).
    """

    dt: float = 0.025  # t_s, control period [s]
    icr_gain: float = 3.7  # lambda, ICR velocity controller gain [1/s] (eq. 10)
    twist_gain: float = 2.0  # K_p, twist controller gain [1/s] (eq. 15)
    icr_radius_max: float = 10.0  # R_inf, bound on |X|, |Y| of the ICR [m] (eqs. 7, 9)
    icr_rate_max: float = 10.0  # V_dot_max, bound on the desired ICR velocity [m/s] (eq. 8)
    icr_eps: float = 1e-9  # delta_1, regulariser of 1/theta_dot (eqs. 7, 8)
    parallel_threshold: float = 0.005  # beta_th, axle lines closer than this are parallel [rad]
    singular_zone_radius: float = 0.015  # R_zone, singular zone around each hip [m] (eq. 11)
    odometry_damping: float = 1e-3  # delta of F_(d)^+ (eq. 6)
    projection_damping: float = 1e-3  # delta of G_(d)^+ (eq. 16)
    side_switch_radius: float = 0.1  # hips nearer than this to ICR_curr try both wedges [m]
    icr_saturation: str = "component"  # eq. (7)/(8) saturation: "component" (paper) or "norm"
    command_timeout: float = 0.5  # hold a command this long when step() gets none, then stop [s]
    linear_speed_max: float = math.inf  # commands above are scaled down, ICR kept [m/s]
    angular_speed_max: float = math.inf  # commands above are scaled down, ICR kept [rad/s]
    # Measurement checks (section "reliability" of the README); inf disables a check.
    measurement_tolerance: float = 0.3  # |beta_hat - beta_ref(k-1)| (mod 2 pi) above: fault [rad]
    encoder_freeze_angle: float = 0.05  # commanded travel with an unchanged reading: frozen [rad]
    measurement_timeout: float = 0.5  # a fault lasting longer stops the base [s]
    # Beyond the paper (all off in the paper's configuration; see ControllerParams.robust()).
    anchor: str = "measured"  # eqs. (9), (12), (13) anchored on "measured" (paper) or "reference"
    reference_sync_time: float = math.inf  # with anchor="reference": pull toward measured [s]
    twist_feedforward: bool = False  # add t_s xi_ddot* to eq. (15)
    exact_translation: bool = False  # steer parallel for a pure translation at R_inf
    project_without_dropped: bool = False  # eq. (16) without the wheel the QP dropped
    singular_mode: str = "push"  # eq. (11) "push" (paper) or "settle" on the zone boundary
    enforce_drive_limits: bool = False  # scale the twist to the model's drive rate/accel limits
    enforce_steer_jerk: bool = False  # narrow eq. (12) to the model's steer jerk limit
    enforce_steer_range: bool = True  # keep steer angles within the model's stops (if any)
    # Control at every period 1-25 ms (issue 14; README "Short control periods"), all off in
    # the paper's configuration, on in robust():
    # a clamped eq. (14) rate follows the time-optimal stop at its eq. (13) angle
    # (swmr.braking.approach_rate) instead of the edge of the eq. (12) interval, and an
    # interval narrowed to a single rate is not declared empty by round-off.
    steer_braking: bool = False
    # eq. (9) as the point nearest to all axle lines (swmr.icr.least_squares_icr) instead of
    # the intersection of the most different pair.
    icr_least_squares: bool = False
    # after a dropped or relaxed QP, and for a zero command (no QP then, UNCONSTRAINED), every
    # wheel aims at ICR_curr (the lines re-converge on one ICR) and eq. (16) projects on the
    # constraints of those concurrent target lines.
    steer_resync: bool = False
    # with exact_translation: engaged on the wheels' spread around the commanded heading
    # (swmr.braking.wheels_nearly_parallel), no QP meanwhile (UNCONSTRAINED, ICR_next = ICR*),
    # eq. (16) on the parallel lines at the wheels' mean heading.
    translation_handover: bool = False
    # with anchor="reference": eq. (6)'s d beta_dot term from the controller's own commanded
    # rates (a lagging joint's measured rate made the odometry twist dip after each burst).
    odometry_reference_rates: bool = False
    # with singular_mode="settle": the boundary point is ICR_ref only for ICR*'s own hip; an
    # ICR_curr in another hip's zone leaves it by eq. (10).
    settle_own_hip: bool = False
    # share of steer_jerk_max at which the jerk limit plans the ramp-down of the acceleration
    # before v_max (swmr.limits.jerk_rate_interval's plan_jerk), for wheels without steer stops;
    # 1 = full jerk, last sample.
    jerk_plan_share: float = 1.0
    # the ICR's space: "planar" (the paper: (X, Y) [m], saturated at R_inf) or "projective"
    # (the unit sphere, antipodes identified, swmr.projective): eqs. (7)-(14) with no R_inf,
    # no tanh and no parallel threshold; a translation is the ICR at infinity. With it,
    # icr_radius_max, icr_saturation, parallel_threshold, icr_least_squares, exact_translation
    # and translation_handover have no effect, and icr_rate_max bounds the ICR's speed on
    # the sphere of radius L (the largest hip distance) [m/s].
    icr_space: str = "planar"
    # eq. (15)'s feedback may drive the twist command beyond xi_dot* by at most this share of
    # the command's speed max(|v*|, L |theta_dot*|) (per linear component; / L for theta_dot):
    # a robot that cannot move (pinned, drives disabled) does not wind the command up. inf:
    # unbounded (the paper).
    twist_correction_max: float = math.inf
    # the correction held at that bound longer than this raises TWIST_STALLED [s].
    stall_time: float = math.inf

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name, (lo, hi, unit, lo_open, inf_ok) in PARAM_RANGES.items():
            value = in_range(_OWNER, name, getattr(self, name), lo, hi, unit,
                             lo_open=lo_open, inf_ok=inf_ok)
            set_(self, name, value)
        if self.parallel_threshold >= 0.5 * math.pi:
            raise ConfigError(
                f"{_OWNER}.parallel_threshold = {self.parallel_threshold!r}: must be < pi/2 rad "
                "(valid range: (0, 1.5708))"
            )
        for name, allowed in (
            ("icr_saturation", _SATURATIONS),
            ("anchor", _ANCHORS),
            ("singular_mode", _SINGULAR_MODES),
            ("icr_space", _ICR_SPACES),
        ):
            if getattr(self, name) not in allowed:
                raise ConfigError(
                    f"{_OWNER}.{name} = {getattr(self, name)!r}: expected one of {allowed}"
                )
        for name in (
            "twist_feedforward",
            "exact_translation",
            "project_without_dropped",
            "enforce_drive_limits",
            "enforce_steer_jerk",
            "enforce_steer_range",
            "steer_braking",
            "icr_least_squares",
            "steer_resync",
            "translation_handover",
            "odometry_reference_rates",
            "settle_own_hip",
        ):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(
                    f"{_OWNER}.{name} = {getattr(self, name)!r}: expected true or false"
                )

    @property
    def sync_gain(self) -> float:
        """Per-step weight of the measurement in the reference anchor: min(1, t_s / tau)."""
        return min(1.0, self.dt / self.reference_sync_time)

    @classmethod
    def paper(cls, **overrides: object) -> "ControllerParams":
        """The paper's configuration (Table I, eqs. 7-16 as printed, resolved per PAPER_NOTES).

        Same as ``ControllerParams()``; ``overrides`` replace fields by name.
        """
        return cls(**overrides)  # type: ignore[arg-type]

    @classmethod
    def robust(cls, **overrides: object) -> "ControllerParams":
        """The improvements beyond the paper, all on:

        * ``anchor="reference"``: eqs. (9), (12), (13) use the controller's own reference
          angles, so the wheel lines are always concurrent and the QP never becomes infeasible
          under joint lag; the reference is pulled toward the measured angles with time
          constant ``reference_sync_time`` = 2 s (so the position drift of velocity-controlled
          joints does not accumulate) and they detect divergence (``measurement_tolerance``);
        * ``twist_feedforward``: xi_ddot* is fed forward in eq. (15), with ``twist_gain`` =
          10/s (the drive limits, enforced, bound how fast the twist may then change);
        * ``icr_saturation="norm"``: eq. (7) saturates the ICR's distance, keeping its
          direction, so a pure translation keeps its heading; the ICR velocity of eq. (10) is
          bounded as a whole by ``icr_rate_max`` and ICR_ref kept within ``icr_radius_max``,
          which lets ``icr_gain`` be 20/s (paper 3.7/s) without the ICR jumping through
          infinity;
        * ``exact_translation``: a pure translation, once its ICR reaches R_inf, is driven
          with parallel wheels, so it is a straight line and not an arc of radius R_inf;
        * ``project_without_dropped``: when the QP had to drop the wheel nearest the ICR,
          eq. (16) projects on the other wheels' constraints, so the base keeps moving (that
          wheel, the slowest contact, slips slightly) instead of freezing;
        * ``singular_mode="settle"``: rotation about a hip settles on the singular zone's
          boundary instead of being thrown across it every few samples;
        * every limit of the model is enforced (drive rate and acceleration, steer jerk and
          range);
        * control at every period 1-25 ms (issue 14; README "Short control periods"):
          ``steer_braking`` (a clamped eq. 14 rate follows the time-optimal stop at its eq. 13
          angle, :func:`swmr.braking.approach_rate`), ``jerk_plan_share`` = 0.1 (the jerk
          limit's v_max ramp-down planned at 10 % of the jerk, so the wheels coupled through
          the ICR can follow), ``icr_least_squares`` (eq. 9 nearest to all axle lines),
          ``steer_resync`` (after a dropped or relaxed QP, and for a zero command, the wheels
          brake onto ICR_curr and eq. 16 projects on those lines), ``translation_handover``
          (exact translation engaged on the wheels' spread, eq. 16 along their mean heading
          meanwhile), ``settle_own_hip`` (the settling rule only for ICR*'s own hip) and
          ``odometry_reference_rates`` (eq. 6's d beta_dot term from the commands).

        ``overrides`` replace fields by name, e.g. ``ControllerParams.robust(dt=0.01)``.
        """
        values: dict[str, object] = dict(
            icr_space="projective",
            anchor="reference",
            reference_sync_time=5.0,
            twist_feedforward=True,
            project_without_dropped=True,
            twist_gain=10.0,
            icr_gain=20.0,
            icr_rate_max=30.0,
            singular_mode="settle",
            enforce_drive_limits=True,
            enforce_steer_jerk=True,
            enforce_steer_range=True,
            steer_braking=True,
            steer_resync=True,
            odometry_reference_rates=True,
            settle_own_hip=True,
            jerk_plan_share=0.1,
            twist_correction_max=0.2,
            stall_time=0.5,
        )
        values.update(overrides)
        return cls(**values)  # type: ignore[arg-type]

    @classmethod
    def from_dict(cls, data: dict, *, source: str = "params") -> "ControllerParams":
        """Build from plain data (e.g. a TOML table); unknown keys get a "did you mean".

        A key ``preset = "paper" | "robust"`` selects the base configuration.
        """
        data = dict(data)
        preset = data.pop("preset", "paper")
        check_keys(source, data.keys(), list(cls.__dataclass_fields__))
        if preset not in ("paper", "robust"):
            raise ConfigError(f"{source}: preset = {preset!r}: expected 'paper' or 'robust'")
        return cls.robust(**data) if preset == "robust" else cls.paper(**data)

    def check_against(self, model: RobotModel) -> None:
        """Raise :class:`ConfigError` if these parameters cannot control ``model``."""
        half = 0.5 * model.min_hip_distance
        if self.singular_zone_radius >= half:
            raise ConfigError(
                f"{_OWNER}.singular_zone_radius = {self.singular_zone_radius!r} m: must be smaller "
                f"than half the minimum hip distance of robot '{model.name}' "
                f"(valid range: (0, {half:.6g}) m)"
            )
        if self.enforce_steer_range and model.has_steer_range:
            # Viability at a stop simulates braking (limits.braking_travel): bound its length.
            steps = model.steer_rate_max / (model.steer_accel_max * self.dt)
            if self.enforce_steer_jerk and math.isfinite(model.steer_jerk_max):
                steps += model.steer_accel_max / (model.steer_jerk_max * self.dt)
            if steps > MAX_BRAKING_PERIODS:
                raise ConfigError(
                    f"{_OWNER}.dt = {self.dt!r} s: braking a steer joint of robot '{model.name}' "
                    f"from steer_rate_max would take {steps:.3g} control periods; with steer stops "
                    f"it must take at most {MAX_BRAKING_PERIODS:,} (raise steer_accel_max or "
                    "steer_jerk_max, or lengthen dt)"
                )
        width = 2.0 * model.steer_rate_max * self.dt
        if width >= math.pi:
            raise ConfigError(
                f"{_OWNER}.dt = {self.dt!r} s: with steer_rate_max = {model.steer_rate_max} rad/s "
                f"a wheel could turn {width:.3g} rad >= pi in one step, which the wedge "
                f"constraints cannot represent (valid range: (0, {math.pi / (2 * model.steer_rate_max):.6g}) s)"
            )
