"""The motion-discontinuity-robust ICR controller (paper section III, Fig. 2).

The pipeline of one step, in the paper's equation numbers:

1. desired ICR* and ICR_dot* from the desired twist and its derivative (eqs. 7, 8);
2. current ICR from the anchor steer angles (eq. 9);
3. ICR_ref from the ICR velocity controller (eq. 10), or the singularity push (eq. 11) when
   the current ICR is inside a hip's singular zone;
4. each wheel's reachable steer range over one sample (eq. 12);
5. the exact QP (section III-C): ICR_next, the point nearest ICR_ref inside all wheels' wedges,
   with both wedges tried for wheels whose hip is near the ICR, and a fallback when empty
   (when ICR_ref is inside every wedge, ICR_next = ICR_ref without building the QP);
6. steer angles and rates from ICR_next (eqs. 13, 14), clamped to the eq. (12) range so the
   limits hold by construction;
7. the twist controller (eq. 15) projected on the null space of G(beta_ref) (eq. 16), then the
   drive rates (eq. 5).

Around it (beyond the paper, each a :class:`ControllerParams` field, all off in the paper's
configuration except the steer stops): command checks, timeout and saturation; measurement
checks (2 pi unwrap, inconsistency, frozen encoder, fault timeout); anchoring on the internal
reference; the jerk and range limits that narrow step 4 (:mod:`swmr.limits`), with a pi-flip
unwind at a steer stop; the settling singular rule in step 3; parallel steering for exact
translations in step 6; eq. (16) without a dropped wheel; a uniform twist scale for the drive
limits after step 7.

:func:`step` is pure: ``step(model, params, state, twist_des, twist_acc_des, measured) ->
(StepOutput, ControllerState)``. :class:`Controller` only holds the state between calls.
All arithmetic is on plain floats (a numpy version is ~5x slower on 4-element vectors).
"""

from __future__ import annotations

import enum
import itertools
import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass, field

from ._validate import finite_float, positive
from .errors import ConfigError
from .geometry import reduce_mod_pi
from .icr import (
    current_icr,
    desired_icr,
    desired_icr_rate,
    singularity_push,
)
from .kinematics import damped_least_squares, odometry
from .limits import drive_scale, eq12_rate_interval, jerk_rate_interval, range_rate_interval
from .model import RobotModel
from .qp import least_violation_point, project_onto_polygon, wedge_halfplanes

Vec3 = tuple[float, float, float]
Point = tuple[float, float]

_OWNER = "ControllerParams"
_SATURATIONS = ("component", "norm")
_ANCHORS = ("measured", "reference")
_SINGULAR_MODES = ("push", "settle")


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

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name in (
            "dt",
            "icr_gain",
            "twist_gain",
            "icr_radius_max",
            "icr_rate_max",
            "icr_eps",
            "parallel_threshold",
            "singular_zone_radius",
            "odometry_damping",
            "projection_damping",
        ):
            set_(self, name, positive(_OWNER, name, getattr(self, name)))
        for name in (
            "command_timeout",
            "linear_speed_max",
            "angular_speed_max",
            "measurement_tolerance",
            "encoder_freeze_angle",
            "measurement_timeout",
            "reference_sync_time",
        ):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
                raise ConfigError(
                    f"{_OWNER}.{name} = {v!r}: must be a number > 0 (valid range: (0, inf])"
                )
            set_(self, name, float(v))
        set_(
            self,
            "side_switch_radius",
            finite_float(_OWNER, "side_switch_radius", self.side_switch_radius),
        )
        if self.side_switch_radius < 0.0:
            raise ConfigError(
                f"{_OWNER}.side_switch_radius = {self.side_switch_radius!r}: must be >= 0 m"
            )
        if self.parallel_threshold >= 0.5 * math.pi:
            raise ConfigError(
                f"{_OWNER}.parallel_threshold = {self.parallel_threshold!r}: must be < pi/2 rad "
                "(valid range: (0, 1.5708))"
            )
        for name, allowed in (
            ("icr_saturation", _SATURATIONS),
            ("anchor", _ANCHORS),
            ("singular_mode", _SINGULAR_MODES),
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
          range).

        ``overrides`` replace fields by name, e.g. ``ControllerParams.robust(dt=0.01)``.
        """
        values: dict[str, object] = dict(
            anchor="reference",
            reference_sync_time=2.0,
            twist_feedforward=True,
            exact_translation=True,
            project_without_dropped=True,
            twist_gain=10.0,
            icr_gain=20.0,
            icr_rate_max=30.0,
            icr_saturation="norm",
            singular_mode="settle",
            enforce_drive_limits=True,
            enforce_steer_jerk=True,
            enforce_steer_range=True,
        )
        values.update(overrides)
        return cls(**values)  # type: ignore[arg-type]

    @classmethod
    def from_dict(cls, data: dict, *, source: str = "params") -> "ControllerParams":
        """Build from plain data (e.g. a TOML table); unknown keys get a "did you mean".

        A key ``preset = "paper" | "robust"`` selects the base configuration.
        """
        from ._validate import check_keys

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
        width = 2.0 * model.steer_rate_max * self.dt
        if width >= math.pi:
            raise ConfigError(
                f"{_OWNER}.dt = {self.dt!r} s: with steer_rate_max = {model.steer_rate_max} rad/s "
                f"a wheel could turn {width:.3g} rad >= pi in one step, which the wedge "
                f"constraints cannot represent (valid range: (0, {math.pi / (2 * model.steer_rate_max):.6g}) s)"
            )


class Status(enum.Flag):
    """What one control step did: the QP level used, and any fallback or special case.

    Exactly one of the QP levels ``UNCONSTRAINED``, ``PROJECTED``, ``DROPPED_WHEEL`` or
    ``RELAXED`` is set; the others are modifiers.
    """

    UNCONSTRAINED = enum.auto()  # ICR_ref was feasible: ICR_next = ICR_ref
    PROJECTED = enum.auto()  # ICR_next is the exact projection of ICR_ref on the feasible set
    DROPPED_WHEEL = enum.auto()  # empty set; solved without the wheel nearest ICR_curr
    RELAXED = enum.auto()  # still empty; minimal uniform relaxation of all half-planes
    SINGULAR_ZONE = enum.auto()  # ICR_curr inside a hip's R_zone: eq. (11) push used
    SIDE_SWITCHED = enum.auto()  # the ICR crossed a steer axis (a wheel changed wedge side)
    ICR_AT_HIP = enum.auto()  # ICR_next on a hip: that wheel got the admissible rate nearest 0
    STEER_CLAMPED = enum.auto()  # a steer increment was clamped to its eq. (12) range
    COMMAND_REJECTED = enum.auto()  # non-finite/malformed command: braking to a stop
    COMMAND_STALE = enum.auto()  # no command for longer than command_timeout: braking to a stop
    COMMAND_SATURATED = enum.auto()  # command scaled down to linear/angular_speed_max
    MEASUREMENT_FAULT = enum.auto()  # non-finite/malformed measurement: internal reference used
    NUMERIC_OVERFLOW = enum.auto()  # absurd finite inputs overflowed the twist: zero twist sent
    MEASUREMENT_INCONSISTENT = enum.auto()  # a steer angle far from beta_ref(k-1) (e.g. a pi jump)
    ENCODER_FROZEN = enum.auto()  # a steer reading unchanged while the joint was commanded to move
    MEASUREMENT_WRAPPED = enum.auto()  # a steer reading jumped by 2 pi k: unwrapped (harmless)
    MEASUREMENT_TIMEOUT = enum.auto()  # a measurement fault lasted > measurement_timeout: stopping
    DRIVE_SCALED = enum.auto()  # twist scaled down uniformly to respect the drive limits
    DRIVE_CLAMPED = enum.auto()  # no uniform scale sufficed: drive commands clamped per wheel
    STEER_LIMITED = enum.auto()  # a steer command was held back by the jerk or range limit
    TRANSLATION = enum.auto()  # pure translation, wheels parallel: steered as one (robust)
    STEER_UNWINDING = enum.auto()  # a wheel at its stop turns the long way (pi-flip); base stops

    @property
    def qp_level(self) -> "Status":
        """The QP level alone."""
        return self & (
            Status.UNCONSTRAINED | Status.PROJECTED | Status.DROPPED_WHEEL | Status.RELAXED
        )


_UNCONSTRAINED = Status.UNCONSTRAINED.value
_PROJECTED = Status.PROJECTED.value
_DROPPED_WHEEL = Status.DROPPED_WHEEL.value
_RELAXED = Status.RELAXED.value
_SINGULAR_ZONE = Status.SINGULAR_ZONE.value
_SIDE_SWITCHED = Status.SIDE_SWITCHED.value
_ICR_AT_HIP = Status.ICR_AT_HIP.value
_STEER_CLAMPED = Status.STEER_CLAMPED.value
_COMMAND_REJECTED = Status.COMMAND_REJECTED.value
_MEASUREMENT_FAULT = Status.MEASUREMENT_FAULT.value
_COMMAND_STALE = Status.COMMAND_STALE.value
_COMMAND_SATURATED = Status.COMMAND_SATURATED.value
_NUMERIC_OVERFLOW = Status.NUMERIC_OVERFLOW.value
_MEASUREMENT_INCONSISTENT = Status.MEASUREMENT_INCONSISTENT.value
_ENCODER_FROZEN = Status.ENCODER_FROZEN.value
_MEASUREMENT_WRAPPED = Status.MEASUREMENT_WRAPPED.value
_MEASUREMENT_TIMEOUT = Status.MEASUREMENT_TIMEOUT.value
_DRIVE_SCALED = Status.DRIVE_SCALED.value
_DRIVE_CLAMPED = Status.DRIVE_CLAMPED.value
_STEER_LIMITED = Status.STEER_LIMITED.value
_TRANSLATION = Status.TRANSLATION.value
_STEER_UNWINDING = Status.STEER_UNWINDING.value
_STATUS_CACHE: dict[int, Status] = {}  # Status(bits) is slow to build; a few dozen occur


def _status(bits: int) -> Status:
    st = _STATUS_CACHE.get(bits)
    if st is None:
        st = _STATUS_CACHE[bits] = Status(bits)
    return st


@dataclass(frozen=True, slots=True)
class JointState:
    """Measured (or simulated) joint state, one entry per wheel in model order."""

    steer_angles: tuple[float, ...]  # beta_hat [rad]
    steer_rates: tuple[float, ...]  # beta_dot_hat [rad/s]
    drive_rates: tuple[float, ...]  # phi_dot_hat [rad/s]

    def __init__(
        self,
        steer_angles: Sequence[float],
        steer_rates: Sequence[float] | None = None,
        drive_rates: Sequence[float] | None = None,
    ) -> None:
        n = len(steer_angles)
        set_ = object.__setattr__
        set_(self, "steer_angles", _float_tuple(steer_angles))
        set_(self, "steer_rates", _float_tuple(steer_rates) if steer_rates is not None else (0.0,) * n)
        set_(self, "drive_rates", _float_tuple(drive_rates) if drive_rates is not None else (0.0,) * n)


def _float_tuple(values: Sequence[float]) -> tuple[float, ...]:
    """``values`` as a tuple of floats (a tuple of floats is returned as is: no copy)."""
    if type(values) is tuple:
        for x in values:
            if type(x) is not float:
                break
        else:
            return values  # type: ignore[return-value]
    return tuple(float(x) for x in values)


@dataclass(frozen=True, slots=True, kw_only=True)
class ControllerState:
    """Everything the controller remembers between steps (explicit, no hidden attributes)."""

    steer_angles: tuple[float, ...]  # beta_ref(k-1) [rad]
    steer_rates: tuple[float, ...]  # beta_dot_ref(k-1) [rad/s], the last steer command
    twist: Vec3 = (0.0, 0.0, 0.0)  # xi_dot_ref(k-1) [m/s, m/s, rad/s], the last twist command
    drive_rates: tuple[float, ...] = ()  # phi_dot_ref(k-1) [rad/s], the last drive command
    last_command: Vec3 = (0.0, 0.0, 0.0)  # the last accepted xi_dot* (held when none is given)
    command_age: float = 0.0  # time since last_command was given [s]
    steer_accels: tuple[float, ...] = ()  # (beta_dot_ref(k-1) - beta_dot_ref(k-2)) / t_s [rad/s^2]
    raw_steer_angles: tuple[float, ...] = ()  # the last well-formed steer reading, as given [rad]
    unseen_travel: tuple[float, ...] = ()  # commanded |travel| since the reading last changed [rad]
    fault_age: float = 0.0  # how long the current measurement fault has lasted [s]


@dataclass(frozen=True, slots=True)
class StepOutput:
    """The commands of one step and the intermediate quantities of Fig. 2."""

    steer_rates: tuple[float, ...]  # beta_dot_ref, steer-rate commands [rad/s]
    drive_rates: tuple[float, ...]  # phi_dot_ref, drive-rate commands [rad/s]
    steer_angles: tuple[float, ...]  # beta_ref = beta_hat + t_s beta_dot_ref [rad]
    twist: Vec3  # xi_dot_ref, the projected base twist command in base frame
    icr_ref: Point  # ICR_ref in base frame [m] (eq. 10 or 11)
    icr_next: Point  # ICR_next, the QP solution in base frame [m]
    status: Status
    icr_desired: Point = (0.0, 0.0)  # ICR* (eq. 7) [m]
    icr_current: Point = (0.0, 0.0)  # ICR_curr (eq. 9) [m]
    twist_measured: Vec3 = (0.0, 0.0, 0.0)  # odometry twist (eq. 6)


def initial_state(model: RobotModel, steer_angles: Sequence[float] | None = None) -> ControllerState:
    """State at rest with the given steer angles (zeros by default)."""
    n = model.num_wheels
    betas = tuple(float(b) for b in steer_angles) if steer_angles is not None else (0.0,) * n
    if len(betas) != n:
        raise ConfigError(
            f"steer_angles has {len(betas)} entries: robot '{model.name}' has {n} wheels"
        )
    for i, b in enumerate(betas):
        if not math.isfinite(b):
            raise ConfigError(f"steer_angles[{i}] = {b!r}: must be finite [rad]")
    return ControllerState(
        steer_angles=betas,
        steer_rates=(0.0,) * n,
        twist=(0.0, 0.0, 0.0),
        drive_rates=(0.0,) * n,
        steer_accels=(0.0,) * n,
    )


def _as_vec3(v: object) -> Vec3 | None:
    """Three finite floats, or None for anything else (never raises)."""
    try:
        x, y, z = v  # type: ignore[misc]
        out = (float(x), float(y), float(z))
    except (TypeError, ValueError, OverflowError):
        return None
    if math.isfinite(out[0]) and math.isfinite(out[1]) and math.isfinite(out[2]):
        return out
    return None


def _as_floats(v: object, n: int) -> tuple[float, ...] | None:
    """``n`` finite floats, or None for anything else (never raises)."""
    if type(v) is tuple and len(v) == n:  # the common case: a tuple of finite floats
        for x in v:
            if type(x) is not float or x - x != 0.0:  # x - x is nan for nan and +-inf
                break
        else:
            return v  # type: ignore[return-value]
    try:
        out = v if type(v) is tuple else tuple(v)  # type: ignore[arg-type]
        if len(out) != n:
            return None
        total = math.fsum(out)  # raises TypeError for non-numbers; nan/inf propagate
    except (TypeError, ValueError, OverflowError):
        return None
    if not math.isfinite(total) or any(type(x) is not float for x in out):
        # Slow path: ints and numpy scalars are fine, but each must be finite.
        try:
            out = tuple(float(x) for x in out)
        except (TypeError, ValueError, OverflowError):
            return None
        for x in out:
            if not math.isfinite(x):
                return None
    return out


def _command(
    params: ControllerParams, state: ControllerState, twist_des: object, twist_acc_des: object
) -> tuple[Vec3 | None, Vec3, float]:
    """(command or None if malformed, its derivative, its age [s]); never raises.

    ``twist_des=None`` means "no fresh command": the last one is held with zero derivative and
    ages by dt. ``twist_acc_des=None`` means zero.
    """
    if twist_des is None:
        return state.last_command, (0.0, 0.0, 0.0), state.command_age + params.dt
    cmd = _as_vec3(twist_des)
    acc = (0.0, 0.0, 0.0) if twist_acc_des is None else _as_vec3(twist_acc_des)
    if cmd is None or acc is None:
        return None, (0.0, 0.0, 0.0), 0.0
    return cmd, acc, 0.0


def _saturation(params: ControllerParams, cmd: Vec3) -> float:
    """Uniform scale <= 1 bringing |v| and |omega| within their maxima (keeps the ICR)."""
    v = math.hypot(cmd[0], cmd[1])
    w = abs(cmd[2])
    scale = 1.0
    if v > params.linear_speed_max:
        scale = params.linear_speed_max / v
    if w * scale > params.angular_speed_max:
        scale = params.angular_speed_max / w
    return scale


def _solve_icr(
    icr_ref: Point,
    hips: Sequence[Point],
    lo: Sequence[float],
    hi: Sequence[float],
    sides: Sequence[float],
    switchable: Sequence[int],
    skip: Collection[int],
) -> tuple[Point | None, tuple[float, ...]]:
    """Best ICR over the wedge combinations; wheels in ``switchable`` try both sides.

    Returns (solution or None, sides used). The wheels in ``skip`` are left out.
    """
    base = []
    cos, sin = math.cos, math.sin
    for i in range(len(hips)):
        if i not in skip and i not in switchable:
            # qp.wedge_halfplanes, inlined (the hot loop of the step).
            hx, hy = hips[i]
            e = sides[i]
            chi, shi = cos(hi[i]), sin(hi[i])
            clo, slo = cos(lo[i]), sin(lo[i])
            base.append((-e * chi, -e * shi, -e * (chi * hx + shi * hy)))
            base.append((e * clo, e * slo, e * (clo * hx + slo * hy)))
    if not switchable:
        return project_onto_polygon(icr_ref, base), tuple(sides)
    # Each switchable wheel's two wedges, built once (not once per combination). The flipped
    # wedge W_i(-eps) has every half-plane coefficient negated (they are all linear in eps),
    # exactly, as negation rounds nothing.
    wedges = {}
    for i in switchable:
        w = wedge_halfplanes(hips[i], lo[i], hi[i], sides[i])
        wedges[i, 1.0] = w
        wedges[i, -1.0] = tuple([(-a, -b, -c) for a, b, c in w])
    best, best_d, best_sides = None, math.inf, tuple(sides)
    for combo in itertools.product((1.0, -1.0), repeat=len(switchable)):
        hps = list(base)
        trial = list(sides)
        for i, sgn in zip(switchable, combo):
            trial[i] = sides[i] * sgn
            hps.extend(wedges[i, sgn])
        p = project_onto_polygon(icr_ref, hps)
        if p is not None:
            d = (p[0] - icr_ref[0]) ** 2 + (p[1] - icr_ref[1]) ** 2
            if d < best_d:
                best, best_d, best_sides = p, d, tuple(trial)
                if d == 0.0:
                    break  # ICR_ref itself is feasible: no combination can do better
    return best, best_sides


def _rates_toward(
    icr: Point,
    hips: Sequence[Point],
    anchor: Sequence[float],
    rate_lo: Sequence[float],
    rate_hi: Sequence[float],
    sides: Sequence[float],
    switchable: Collection[int],
    inv_dt: float,
) -> tuple[list[float], tuple[float, ...]] | None:
    """The steer rates of eqs. (13), (14) toward ``icr`` if it lies in every wheel's wedge
    (section III-C), with the sides used; None otherwise.

    ``icr`` is in W_i(eps) exactly when the rate toward it, reduced modulo pi (eq. 14), is in
    [rate_lo_i, rate_hi_i] and the reduction keeps it on side eps (an even multiple of pi);
    a switchable wheel may take either side. The half-planes of :func:`swmr.qp.wedge_halfplanes`
    admit points up to 1e-9 m outside as well: those, and ICRs within 1 um of a hip, are left
    to the QP, so the answer is the QP's (ICR_next = ``icr``).
    """
    px, py = icr
    if not math.isfinite(px + py):
        return None  # never raise on round(); the QP path handles the rest
    half_pi, pi = 0.5 * math.pi, math.pi
    rates = []
    used = None
    for i in range(len(hips)):
        hx, hy = hips[i]
        dx, dy = px - hx, py - hy
        if abs(dx) <= 1e-6 and abs(dy) <= 1e-6:
            return None
        # As in step(): eq. (13) as icr.steer_angle_to_icr, eq. (14) as geometry.reduce_mod_pi.
        delta = math.atan2(dy, dx) - half_pi - anchor[i]
        k = round(delta / pi)
        r = (delta - pi * k) * inv_dt
        if not rate_lo[i] <= r <= rate_hi[i]:
            return None
        if (k & 1) == (sides[i] > 0.0):  # odd k: the negative ray (eps = -1)
            if i not in switchable:
                return None
            if used is None:
                used = list(sides)
            used[i] = -sides[i]
        rates.append(r)
    return rates, tuple(sides) if used is None else tuple(used)


def _drives_from_rows(f_rows, rates, twist, d, rw) -> list[float]:
    """Eq. (5): phi_dot_i = (f_i . xi + d beta_dot_i) / r_w, from precomputed f rows."""
    t0, t1, t2 = twist
    return [(f0 * t0 + f1 * t1 + f2 * t2 + d * r) / rw for (f0, f1, f2), r in zip(f_rows, rates)]


def _check_measurement(
    model: RobotModel, params: ControllerParams, state: ControllerState, measured: object, n: int
) -> tuple[int, tuple[float, ...] | None, Vec3 | None, tuple[float, ...], tuple[float, ...]]:
    """Validate one measurement against the controller's own reference; never raises.

    Returns (status bits, steer angles unwrapped onto beta_ref(k-1) or None on a fault,
    odometry twist (eq. 6) or None, raw reading to remember, unseen travel per wheel).

    * malformed or non-finite values -> ``MEASUREMENT_FAULT``;
    * a reading differing from beta_ref(k-1) by 2 pi k is unwrapped (``MEASUREMENT_WRAPPED``),
      so encoders reporting angles modulo 2 pi are fine;
    * a reading farther than ``measurement_tolerance`` from beta_ref(k-1) after unwrapping
      (a pi jump, a stuck or runaway joint) -> ``MEASUREMENT_INCONSISTENT``;
    * a reading bit-identical while the joint was commanded to travel more than
      ``encoder_freeze_angle`` -> ``ENCODER_FROZEN``.
    """
    meas_b = _as_floats(getattr(measured, "steer_angles", None), n)
    meas_bd = _as_floats(getattr(measured, "steer_rates", None), n)
    meas_pd = _as_floats(getattr(measured, "drive_rates", None), n)
    if meas_b is None or meas_bd is None or meas_pd is None:
        return _MEASUREMENT_FAULT, None, None, state.raw_steer_angles, state.unseen_travel
    bits = 0
    expected = state.steer_angles
    tol = params.measurement_tolerance
    pi, two_pi = math.pi, 2.0 * math.pi
    prev_raw = state.raw_steer_angles
    travel = state.unseen_travel
    tracked = len(prev_raw) == n and len(travel) == n  # False on the first step
    freeze = params.encoder_freeze_angle
    angles = []
    unseen = []
    for i in range(n):
        b = meas_b[i]
        d = b - expected[i]
        if abs(d) > pi:
            d = math.remainder(d, two_pi)
            bits |= _MEASUREMENT_WRAPPED
        if not abs(d) <= tol:
            bits |= _MEASUREMENT_INCONSISTENT
        angles.append(expected[i] + d)
        u = 0.0
        if tracked and b == prev_raw[i]:
            u = travel[i] + abs(state.steer_rates[i]) * params.dt
            if u > freeze:
                bits |= _ENCODER_FROZEN
        unseen.append(u)
    if bits & (_MEASUREMENT_INCONSISTENT | _ENCODER_FROZEN):
        return bits, None, None, meas_b, tuple(unseen)
    # With anchor="reference" the angles in eq. (6) are the controller's own (concurrent)
    # ones: lagging measured angles are not concurrent and the damped pseudo-inverse amplifies
    # their inconsistency (PAPER_NOTES weakness 4). Measured rates are used either way.
    odo_angles = expected if params.anchor == "reference" else meas_b
    twist = odometry(model, odo_angles, meas_bd, meas_pd, params.odometry_damping)  # eq. (6)
    if not math.isfinite(twist[0] + twist[1] + twist[2]):
        return bits | _MEASUREMENT_FAULT, None, None, meas_b, tuple(unseen)  # eq. (6) overflowed
    return bits, tuple(angles), twist, meas_b, tuple(unseen)


def _steer_rate_ranges(
    model: RobotModel,
    params: ControllerParams,
    state: ControllerState,
    anchor: Sequence[float],
    fallback_anchor: Sequence[float] | None = None,
) -> tuple[list[float], list[float], int, list[float]]:
    """Each wheel's admissible steer-rate interval: eq. (12), narrowed by the enabled jerk and
    range limits (:mod:`swmr.limits`). Returns (lo, hi, status bits, anchors used).

    If the range leaves no viable command from ``anchor[i]`` but does from
    ``fallback_anchor[i]`` (the un-synchronised reference), that wheel keeps the fallback
    anchor this step: the synchronisation never breaks a limit."""
    dt = params.dt
    vmax, amax = model.steer_rate_max, model.steer_accel_max
    jerk = params.enforce_steer_jerk and math.isfinite(model.steer_jerk_max)
    ranged = params.enforce_steer_range and model.has_steer_range
    jmax = model.steer_jerk_max if jerk else math.inf
    accels = state.steer_accels if len(state.steer_accels) == len(anchor) else (0.0,) * len(anchor)
    bits = 0
    rate_lo, rate_hi = [], []
    used = list(anchor)
    adt = amax * dt
    for i in range(len(anchor)):
        # Eq. (12), as limits.eq12_rate_interval (inlined: hot loop).
        bp = state.steer_rates[i]
        bp = -vmax if bp < -vmax else (vmax if bp > vmax else bp)
        rl = bp - adt
        rh = bp + adt
        if rl < -vmax:
            rl = -vmax
        if rh > vmax:
            rh = vmax
        if jerk or ranged:
            bp = min(max(state.steer_rates[i], -vmax), vmax)
            el, eh = rl, rh
            if jerk:
                jl, jh = jerk_rate_interval(bp, accels[i], vmax, amax, jmax, dt)
                el, eh = max(el, jl), min(eh, jh)
            if ranged and el <= eh:
                ja, jb = el, eh
                el, eh = range_rate_interval(
                    anchor[i], bp, ja, jb, model.steer_angle_min, model.steer_angle_max,
                    amax, jmax, dt,
                )
                if el > eh and fallback_anchor is not None:
                    fl, fh = range_rate_interval(
                        fallback_anchor[i], bp, ja, jb, model.steer_angle_min,
                        model.steer_angle_max, amax, jmax, dt,
                    )
                    if fl <= fh:
                        el, eh = fl, fh
                        used[i] = fallback_anchor[i]
            if el <= eh:
                rl, rh = el, eh
            else:
                # No command is viable for every limit (e.g. the state was corrupted from
                # outside): brake as hard as the rate and acceleration limits allow.
                bits |= _STEER_LIMITED | _STEER_CLAMPED
                r = min(max(0.0, rl), rh)
                rl = rh = r
        rate_lo.append(rl)
        rate_hi.append(rh)
    return rate_lo, rate_hi, bits, used


def _unwinding_targets(
    model: RobotModel, params: ControllerParams, anchor: Sequence[float], icr_des: Point
) -> dict[int, float]:
    """Wheels that must unwind to follow ICR*: {wheel: flipped target angle [rad]}.

    The shortest turn toward ICR* (eq. 14's reduction) would end beyond a steer stop, while
    the same axle line reached the other way (the angle -/+ pi) is inside the stops.
    """
    lo_b, hi_b = model.steer_angle_min, model.steer_angle_max
    out = {}
    for i, ((hx, hy), b) in enumerate(zip(model.hip_positions, anchor)):
        dx, dy = icr_des[0] - hx, icr_des[1] - hy
        if abs(dx) <= 1e-9 and abs(dy) <= 1e-9:
            continue
        delta = reduce_mod_pi(math.atan2(dy, dx) - 0.5 * math.pi - b)
        target = b + delta
        if lo_b <= target <= hi_b:
            continue
        alt = target - math.copysign(math.pi, delta)
        if lo_b <= alt <= hi_b:
            out[i] = alt
    return out


def _icr_reference(
    params: ControllerParams,
    hips: Sequence[Point],
    anchor: Sequence[float],
    icr_curr: Point,
    icr_des: Point,
    icr_rate_des: Point,
    near: Sequence[tuple[float, int]],
) -> tuple[Point, int]:
    """ICR_ref: eq. (10), or eq. (11) in a singular zone ("push"), or the settling rule.

    ``singular_mode="settle"`` (beyond the paper): a desired ICR inside hip j's zone is moved
    to the zone's boundary on the side of ICR_curr, and an ICR_curr inside a zone is moved
    radially to the boundary. Rotation about a hip then settles 15 mm from it instead of being
    thrown across the zone every few samples; an ICR passing a hip still crosses it by eq. (11).
    """
    dt = params.dt
    rz = params.singular_zone_radius
    lam = params.icr_gain
    s_dist, s_idx = near[0]
    if params.singular_mode == "settle":
        for j, h in enumerate(hips):
            dx, dy = icr_des[0] - h[0], icr_des[1] - h[1]
            if dx * dx + dy * dy < rz * rz:
                ux, uy = icr_curr[0] - h[0], icr_curr[1] - h[1]
                norm = math.hypot(ux, uy)
                if norm < 1e-12:  # on the hip: leave along its axle
                    ux, uy, norm = -math.sin(anchor[j]), math.cos(anchor[j]), 1.0
                icr_des = (h[0] + rz * ux / norm, h[1] + rz * uy / norm)
                icr_rate_des = (0.0, 0.0)
                if s_dist < rz:
                    return icr_des, _SINGULAR_ZONE
                break
    if s_dist < rz:
        return (
            singularity_push(icr_curr, hips[s_idx], anchor[s_idx], rz),
            _SINGULAR_ZONE,
        )
    vx = icr_rate_des[0] + lam * (icr_des[0] - icr_curr[0])
    vy = icr_rate_des[1] + lam * (icr_des[1] - icr_curr[1])
    if params.icr_saturation == "norm":
        # Beyond the paper: the ICR velocity as a whole is bounded by V_dot_max and ICR_ref
        # stays within R_inf of the base, so a high gain cannot throw the ICR through
        # infinity (wheel lines crossing parallel) onto the opposite side.
        speed = math.hypot(vx, vy)
        if speed > params.icr_rate_max:
            k = params.icr_rate_max / speed
            vx, vy = vx * k, vy * k
        x, y = icr_curr[0] + dt * vx, icr_curr[1] + dt * vy
        r = math.hypot(x, y)
        if r > params.icr_radius_max:
            k = params.icr_radius_max / r
            x, y = x * k, y * k
        return (x, y), 0
    return (icr_curr[0] + dt * vx, icr_curr[1] + dt * vy), 0


def _limit_drives(
    model: RobotModel,
    params: ControllerParams,
    state: ControllerState,
    drives: list[float],
    rates: Sequence[float],
    twist_ref: Vec3,
) -> tuple[Vec3, list[float], int]:
    """Beyond the paper: a uniform twist scale for the drive limits, given eq. (5)'s drives.

    The largest s in [0, 1] keeping every drive within drive_rate_max and within
    drive_accel_max t_s of its previous command (:func:`swmr.limits.drive_scale`) scales the
    twist: the ICR and direction are kept. If no s works (the steering alone needs more),
    each drive is clamped to its limits (``DRIVE_CLAMPED``; this breaks no-skid slightly).
    """
    vd, ad = model.drive_rate_max, model.drive_accel_max
    if not params.enforce_drive_limits or (vd == math.inf and ad == math.inf):
        return twist_ref, drives, 0
    n = len(drives)
    prev = state.drive_rates if len(state.drive_rates) == n else (0.0,) * n
    coupled = [model.steer_offset * r / model.wheel_radius for r in rates]
    free = [dv - c for dv, c in zip(drives, coupled)]
    s = drive_scale(free, coupled, prev, vd, ad, params.dt)
    if s is not None and s >= 1.0:
        return twist_ref, drives, 0
    if s is not None:
        bits = _DRIVE_SCALED
    else:
        # The acceleration limit cannot be met by any uniform scale (e.g. the steering term
        # alone needs more): keep the rate limit by scaling, clamp each drive's acceleration
        # below, and remember the scaled twist so eq. (15) does not wind up.
        s = drive_scale(free, coupled, prev, vd, math.inf, params.dt) or 0.0
        bits = _DRIVE_CLAMPED
    twist_ref = (twist_ref[0] * s, twist_ref[1] * s, twist_ref[2] * s)
    drives = [s * a + b for a, b in zip(free, coupled)]
    step_ = ad * params.dt
    out = []
    for dv, p in zip(drives, prev):
        lo, hi = max(-vd, p - step_), min(vd, p + step_)
        if lo > hi:  # previous command beyond the rate limit (not ours): go toward the limit
            lo = hi = min(max(p, -vd), vd)
        c = min(max(dv, lo), hi)
        if c != dv and abs(c - dv) > 1e-12 * max(1.0, abs(dv)):
            bits |= _DRIVE_CLAMPED
        out.append(c)
    return twist_ref, out, bits


def step(
    model: RobotModel,
    params: ControllerParams,
    state: ControllerState,
    twist_des: Sequence[float] | None,
    twist_acc_des: Sequence[float] | None,
    measured: JointState,
) -> tuple[StepOutput, ControllerState]:
    """One control period of the ICR controller (Fig. 2; eqs. 5-16). Never raises.

    ``twist_des``/``twist_acc_des`` are xi_dot*, xi_ddot* in the base frame. Guarantees:

    * a non-finite or malformed command is replaced by zero twist (``COMMAND_REJECTED``): the
      robot brakes to rest through the same limited pipeline;
    * ``twist_des=None`` holds the last command for ``params.command_timeout`` seconds, then
      commands zero twist (``COMMAND_STALE``) until a fresh command arrives;
    * a command faster than ``linear_speed_max``/``angular_speed_max`` is scaled down
      uniformly, keeping its ICR (``COMMAND_SATURATED``);
    * a malformed, non-finite, inconsistent or frozen measurement is replaced by the
      controller's own reference (``MEASUREMENT_FAULT`` / ``_INCONSISTENT`` /
      ``ENCODER_FROZEN``); a fault lasting longer than ``measurement_timeout`` also commands
      zero twist (``MEASUREMENT_TIMEOUT``) until the measurements are sane again.

    Whatever the inputs, the steer commands stay within the eq. (12) range (rate and
    acceleration limits) because each increment is clamped to it last; the enabled jerk,
    range and drive limits hold too.
    """
    hips = model.hip_positions
    n = len(hips)
    dt = params.dt
    status = 0  # bits of Status; converted once at the end (Flag arithmetic is slow)

    cmd, acc, age = _command(params, state, twist_des, twist_acc_des)
    if cmd is None:
        status |= _COMMAND_REJECTED
        cmd, acc = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    elif age > params.command_timeout + 1e-9:  # round-off of k * dt
        status |= _COMMAND_STALE
        cmd, acc = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    else:
        scale = _saturation(params, cmd)
        if scale < 1.0:
            status |= _COMMAND_SATURATED
            cmd = (cmd[0] * scale, cmd[1] * scale, cmd[2] * scale)
            acc = (acc[0] * scale, acc[1] * scale, acc[2] * scale)
    accepted = cmd if not status & (_COMMAND_REJECTED | _COMMAND_STALE) else (0.0, 0.0, 0.0)

    bits, meas_angles, twist_meas, raw, unseen = _check_measurement(
        model, params, state, measured, n
    )
    status |= bits
    fault_age = 0.0
    if meas_angles is None:
        anchor = state.steer_angles
        twist_meas = state.twist
        fault_age = state.fault_age + dt
        if fault_age > params.measurement_timeout + 1e-9:
            status |= _MEASUREMENT_TIMEOUT
            cmd, acc = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    elif params.anchor == "reference":
        # Internal reference, pulled toward the measurement with time constant
        # reference_sync_time: joint lag (short) is filtered out, drift of a velocity-controlled
        # joint (which accumulates) is removed.
        alpha = params.sync_gain
        if alpha > 0.0:
            anchor = tuple([r + alpha * (m - r) for r, m in zip(state.steer_angles, meas_angles)])
        else:
            anchor = state.steer_angles
    else:
        anchor = meas_angles

    # Eqs. (7), (8): desired ICR and its velocity.
    sat = params.icr_saturation
    r_inf = params.icr_radius_max
    icr_des = desired_icr(cmd, r_inf, params.icr_eps, sat)
    icr_rate_des = desired_icr_rate(cmd, acc, params.icr_rate_max, params.icr_eps, sat)

    # Eq. (9): current ICR from the anchor angles.
    icr_curr = current_icr(hips, anchor, params.parallel_threshold, r_inf)

    # Hips by distance to ICR_curr: the nearest decides eq. (11); the two nearest may switch side.
    near = sorted(
        [(math.hypot(icr_curr[0] - h[0], icr_curr[1] - h[1]), i) for i, h in enumerate(hips)]
    )

    # Eq. (10), or eq. (11) / the settling rule near a hip.
    icr_ref, bits = _icr_reference(params, hips, anchor, icr_curr, icr_des, icr_rate_des, near)
    status |= bits

    # Eq. (12), narrowed by the enabled jerk and range limits.
    synced = params.anchor == "reference" and anchor is not state.steer_angles
    rate_lo, rate_hi, bits, used = _steer_rate_ranges(
        model, params, state, anchor, state.steer_angles if synced else None
    )
    status |= bits
    anchor = used

    # Section III-C: the exact QP over the wedges, both sides for wheels near the ICR.
    # epsilon_i = sign(n(beta_i) . (ICR_curr - h_i)), as icr.side_of_axle (inlined: hot loop).
    icx, icy = icr_curr
    sides = [
        1.0 if -math.sin(b) * (icx - h[0]) + math.cos(b) * (icy - h[1]) >= 0.0 else -1.0
        for h, b in zip(hips, anchor)
    ]
    # Steer stops (beyond the paper): a wheel whose angle for ICR* lies beyond its stop while
    # the pi-flipped angle is inside must unwind the long way round. It leaves the QP, turns
    # toward the flipped angle, and the base is brought to rest meanwhile (no wheel can turn
    # by ~pi under a moving base without skidding); then it rejoins with its drive reversed.
    unwind = _unwinding_targets(model, params, anchor, icr_des) if params.enforce_steer_range and model.has_steer_range else {}
    if unwind:
        status |= _STEER_UNWINDING
    skip = unwind.keys()
    switchable = [i for d_, i in near[:2] if d_ < params.side_switch_radius and i not in unwind]
    inv_dt = 1.0 / dt
    # The QP's common case without building it: ICR_ref inside every wedge (then ICR_next =
    # ICR_ref, and eqs. 13-14 toward it are already computed).
    reach = None
    if not unwind:
        reach = _rates_toward(icr_ref, hips, anchor, rate_lo, rate_hi, sides, switchable, inv_dt)
    if reach is not None:
        icr_next, used_sides = icr_ref, reach[1]
        status |= _UNCONSTRAINED
    else:
        lo = [a + dt * r for a, r in zip(anchor, rate_lo)]
        hi = [a + dt * r for a, r in zip(anchor, rate_hi)]
        icr_next, used_sides = _solve_icr(icr_ref, hips, lo, hi, sides, switchable, skip)
        if icr_next is not None:
            unconstrained = icr_next[0] == icr_ref[0] and icr_next[1] == icr_ref[1]
            status |= _UNCONSTRAINED if unconstrained else _PROJECTED
        else:
            drop = near[0][1]
            icr_next, used_sides = _solve_icr(
                icr_ref, hips, lo, hi, sides, [i for i in switchable if i != drop], {drop, *skip}
            )
            if icr_next is not None:
                status |= _DROPPED_WHEEL
            else:
                hps = []
                for i in range(n):
                    hps.extend(wedge_halfplanes(hips[i], lo[i], hi[i], sides[i]))
                icr_next, _ = least_violation_point(icr_ref, hps)
                used_sides = tuple(sides)
                status |= _RELAXED
    if tuple(used_sides) != tuple(sides):
        status |= _SIDE_SWITCHED

    # Eqs. (13), (14): steer angles from ICR_next, pi-flip rule, clamp to the admissible range.
    vmax, amax = model.steer_rate_max, model.steer_accel_max
    nx, ny = icr_next
    half_pi = 0.5 * math.pi
    pi = math.pi
    # Beyond the paper: a pure translation, once the wheels are (nearly) parallel (ICR_curr
    # at the R_inf bound), is driven with parallel wheels turning toward the commanded
    # heading (the ICR "at infinity" in the direction of ICR*), so it is a straight line and
    # not an arc of radius R_inf. Eq. (13) then aims every axle along ICR*'s direction.
    parallel = (
        params.exact_translation
        and cmd[2] == 0.0
        and (cmd[0] != 0.0 or cmd[1] != 0.0)
        and icr_curr[0] ** 2 + icr_curr[1] ** 2 >= (0.999 * params.icr_radius_max) ** 2
    )
    if parallel:
        status |= _TRANSLATION
        nx, ny = icr_des
    if reach is not None and not parallel:
        rates = reach[0]  # eqs. (13), (14) toward ICR_next = ICR_ref, inside the range
    else:
        rates = []
        for i in range(n):
            # Eq. (13) as icr.steer_angle_to_icr, eq. (14) as geometry.reduce_mod_pi (inlined).
            hx, hy = (0.0, 0.0) if parallel else hips[i]
            dx, dy = nx - hx, ny - hy
            if abs(dx) <= 1e-9 and abs(dy) <= 1e-9:
                b_next = None
                status |= _ICR_AT_HIP
                r = 0.0
            elif i in unwind:
                b_next = unwind[i]  # the flipped angle, inside the stops: turn the long way
                r = (b_next - anchor[i]) * inv_dt
            else:
                b_next = math.atan2(dy, dx) - half_pi
                delta = b_next - anchor[i]
                r = (delta - pi * round(delta / pi)) * inv_dt
            if r < rate_lo[i] or r > rate_hi[i]:
                # Exceeds the range by more than round-off: report it (tolerance 1e-9 rad/s).
                if b_next is not None and (r < rate_lo[i] - 1e-9 or r > rate_hi[i] + 1e-9):
                    status |= _STEER_CLAMPED
                    lo12, hi12 = eq12_rate_interval(state.steer_rates[i], vmax, amax, dt)
                    if not lo12 - 1e-9 <= r <= hi12 + 1e-9:
                        pass  # eq. (12) itself binds: the paper's own saturation
                    elif (params.enforce_steer_jerk and math.isfinite(model.steer_jerk_max)) or (
                        params.enforce_steer_range and model.has_steer_range
                    ):
                        status |= _STEER_LIMITED  # a jerk or range limit made the difference
                r = min(max(r, rate_lo[i]), rate_hi[i])
            rates.append(r)
    betas = [a + dt * r for a, r in zip(anchor, rates)]

    # Eq. (15), integrated from the last projected command (plus xi_ddot* if fed forward),
    # and the projection of eq. (16).
    kp = params.twist_gain
    prev = state.twist
    if unwind:
        cmd, acc = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)  # bring the base to rest while unwinding
    if params.twist_feedforward:
        xi_init = (
            prev[0] + dt * (acc[0] + kp * (cmd[0] - twist_meas[0])),
            prev[1] + dt * (acc[1] + kp * (cmd[1] - twist_meas[1])),
            prev[2] + dt * (acc[2] + kp * (cmd[2] - twist_meas[2])),
        )
    else:
        xi_init = (
            prev[0] + dt * kp * (cmd[0] - twist_meas[0]),
            prev[1] + dt * kp * (cmd[1] - twist_meas[1]),
            prev[2] + dt * kp * (cmd[2] - twist_meas[2]),
        )
    # G(beta_ref) (eq. 2) and F(beta_ref) (eq. 1) rows share the trigonometry. Eq. (16),
    # xi_ref = xi_init - G_(d)^+ G xi_init, as kinematics.project_to_null_space (inlined: the
    # rows are built here anyway).
    d_off = model.steer_offset
    x0, x1, x2 = xi_init
    # Beyond the paper: the dropped wheel (the one nearest the ICR, so the slowest contact)
    # is still turning toward ICR_next; the other wheels agree on an ICR, so project on their
    # constraints only instead of freezing the base (the null space of all N non-concurrent
    # lines is {0}). That wheel slips ~ omega * its line's distance to ICR_next meanwhile.
    dropped = near[0][1] if params.project_without_dropped and status & _DROPPED_WHEEL else -1
    f_rows, g_rows, gx = [], [], []
    for i, ((hx, hy), b) in enumerate(zip(hips, betas)):
        cb, sb = math.cos(b), math.sin(b)
        f_rows.append((cb, sb, d_off - hy * cb + hx * sb))
        if i != dropped:
            r0, r1, r2 = -sb, cb, hx * cb + hy * sb
            g_rows.append((r0, r1, r2))
            gx.append(r0 * x0 + r1 * x1 + r2 * x2)
    c = damped_least_squares(g_rows, gx, params.projection_damping)
    twist_ref = (x0 - c[0], x1 - c[1], x2 - c[2])

    # Eq. (5) at beta_ref: f(beta + pi) = -f(beta) + [0, 0, 2d] reverses the drive by itself.
    drives = _drives_from_rows(f_rows, rates, twist_ref, d_off, model.wheel_radius)
    if not math.isfinite(twist_ref[0] + twist_ref[1] + twist_ref[2] + sum(drives)):
        # Absurd finite commands or measurements (~1e300) overflowed: stop the drives.
        status |= _NUMERIC_OVERFLOW
        twist_ref = (0.0, 0.0, 0.0)
        drives = _drives_from_rows(f_rows, rates, twist_ref, d_off, model.wheel_radius)
    # The drive limits when enabled.
    twist_ref, drives, bits = _limit_drives(model, params, state, drives, rates, twist_ref)
    status |= bits

    rates_t = tuple(rates)
    betas_t = tuple(betas)
    bps = state.steer_rates
    out = StepOutput(
        steer_rates=rates_t,
        drive_rates=tuple(drives),
        steer_angles=betas_t,
        twist=twist_ref,
        icr_ref=icr_ref,
        icr_next=icr_next,
        status=_status(status),
        icr_desired=icr_des,
        icr_current=icr_curr,
        twist_measured=twist_meas,
    )
    return out, ControllerState(
        steer_angles=betas_t,
        steer_rates=rates_t,
        twist=twist_ref,
        drive_rates=out.drive_rates,
        last_command=accepted,
        command_age=age,
        steer_accels=tuple([(r - p) * inv_dt for r, p in zip(rates, bps)]),
        raw_steer_angles=raw,
        unseen_travel=unseen,
        fault_age=fault_age,
    )


@dataclass
class Controller:
    """Stateful holder around :func:`step` (like ruckig's online object).

    >>> import swmr
    >>> ctrl = swmr.Controller(swmr.robots.mpo700())
    >>> ctrl.reset(steer_angles=[0.0] * 4)
    >>> out = ctrl.step((0.1, 0.0, 0.0), (0.0, 0.0, 0.0))
    >>> max(abs(r) for r in out.steer_rates) <= 2.0
    True
    """

    model: RobotModel
    params: ControllerParams = field(default_factory=ControllerParams)
    state: ControllerState | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.model, RobotModel):
            raise ConfigError(f"Controller.model = {self.model!r}: expected a swmr.RobotModel")
        if not isinstance(self.params, ControllerParams):
            raise ConfigError(
                f"Controller.params = {self.params!r}: expected a swmr.ControllerParams"
            )
        self.params.check_against(self.model)

    def reset(self, steer_angles: Sequence[float] | None = None) -> ControllerState:
        """Start at rest with the given measured steer angles [rad] (zeros by default)."""
        self.state = initial_state(self.model, steer_angles)
        return self.state

    def step(
        self,
        twist_des: Sequence[float] | None,
        twist_acc_des: Sequence[float] = (0.0, 0.0, 0.0),
        measured: JointState | None = None,
    ) -> StepOutput:
        """One control period. ``measured=None`` assumes perfect joint tracking.

        Call :meth:`reset` first; without it the controller starts from the measured angles
        (or zeros).
        """
        if self.state is None:
            angles = getattr(measured, "steer_angles", None)
            try:
                self.reset(angles)
            except (ConfigError, TypeError, ValueError):
                self.reset()
        state = self.state
        if measured is None:
            measured = state  # perfect tracking: the state has the JointState fields
        out, self.state = step(self.model, self.params, state, twist_des, twist_acc_des, measured)
        return out
