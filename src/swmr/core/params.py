"""Controller parameters (the paper's Table I, and the fields beyond the paper).

:class:`ControllerParams` validates every field at construction: an error names the field,
the value and its valid range. ``ControllerParams()`` is the paper's configuration;
``ControllerParams.robust()`` turns on every improvement beyond it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from ._validate import ValidRange, check_keys, declared, did_you_mean, field_text, in_range
from .errors import ConfigError, UnknownFieldError
from .limits import DriveLimits, Limit, SteerJerk, SteerRange, enforced_limits
from .model import RobotModel

__all__ = [
    "CHOICES", "ControllerParams", "field_comment", "MAX_BRAKING_PERIODS", "PARAM_RANGES",
    "PRESETS", "schema", "schema_markdown", "SWITCHES", "TRANSLATIONS",
]

_OWNER = "ControllerParams"
_INF = math.inf
MAX_BRAKING_PERIODS = 10_000  # with steer stops: braking from steer_rate_max takes at most this


_param = declared  # a ControllerParams field: default, doc, unit, paper symbol, range or choices


# The named configurations (ControllerParams.<name>()), resolved by ControllerParams.preset.
PRESETS = ("paper", "robust")
# ControllerParams.translation's choices.
TRANSLATIONS = ("saturated", "exact", "handover")


@dataclass(frozen=True, slots=True, kw_only=True)
class ControllerParams:
    """Controller parameters; the defaults are the paper's Table I.

    Paper symbol -> field: t_s -> ``dt``, lambda -> ``icr_gain``, K_p -> ``twist_gain``,
    R_inf -> ``icr_radius_max``, V_dot_max -> ``icr_rate_max``, delta_1 -> ``icr_eps``,
    beta_th -> ``parallel_threshold``, R_zone -> ``singular_zone_radius``,
    delta -> ``odometry_damping`` (and ``projection_damping`` for G^+ in eq. 16). Each field's
    unit, range and meaning: :func:`schema` (and ``swmr config --dump``).

    The validated ranges are generous: within them the step cannot overflow, divide by zero
    or loop without end (commands are bounded by ``guards.COMMAND_MAGNITUDE_MAX``, so every
    ICR stays within a few R_inf: lambda t_s R_inf <= 1e10 m; the damping squared stays a
    normal float, > 1e-300). A switch, choice or limit that has no effect with the other fields
    is a :class:`ConfigError` naming the field it needs.

    ``limits``: the limits beyond eq. (12) as objects (:class:`swmr.core.limits.Limit`:
    ``SteerJerk``, ``SteerRange``, ``DriveLimits``, ``Grip``, ``SteerRateCap``), their steer
    intervals intersected in the given order; the paper's configuration keeps the steer stops
    (``(SteerRange(),)``), ``robust()`` enforces every limit of the model.
    """

    # The paper's Table I.
    dt: float = _param(0.025, "control period", unit="s", symbol="t_s", valid=ValidRange(1e-4, 1.0))
    icr_gain: float = _param(3.7, "ICR velocity controller gain (eq. 10)", unit="1/s",
                             symbol="lambda", valid=ValidRange(0.0, 1e4, True))
    twist_gain: float = _param(2.0, "twist controller gain (eq. 15)", unit="1/s", symbol="K_p",
                               valid=ValidRange(0.0, 1e4, True))
    icr_radius_max: float = _param(10.0, "bound on |X|, |Y| of the planar ICR (eqs. 7, 9)",
                                   unit="m", symbol="R_inf", valid=ValidRange(1e-3, 1e6))
    icr_rate_max: float = _param(
        10.0, "bound on the desired ICR velocity (eq. 8; projective: its speed on the sphere of "
        "radius L)", unit="m/s", symbol="V_dot_max", valid=ValidRange(0.0, 1e9, True))
    icr_eps: float = _param(1e-9, "regulariser of 1/theta_dot (eqs. 7, 8)", symbol="delta_1",
                            valid=ValidRange(1e-15, 1.0))
    parallel_threshold: float = _param(
        0.005, "axle lines closer than this are parallel (eq. 9, planar)", unit="rad",
        symbol="beta_th", valid=ValidRange(0.0, 0.5 * math.pi, True))
    singular_zone_radius: float = _param(0.015, "singular zone around each hip (eq. 11)",
                                         unit="m", symbol="R_zone", valid=ValidRange(0.0, 1e3, True))
    odometry_damping: float = _param(1e-3, "damping of F_(d)^+ (eq. 6)", symbol="delta",
                                     valid=ValidRange(1e-12, 1e3))
    projection_damping: float = _param(1e-3, "damping of G_(d)^+ (eq. 16)", symbol="delta",
                                       valid=ValidRange(1e-12, 1e3))
    side_switch_radius: float = _param(0.1, "hips nearer than this to ICR_curr try both wedges",
                                       unit="m", valid=ValidRange(0.0, 1e6))
    icr_saturation: str = _param("component", "eq. (7)/(8) saturation (planar ICR only)",
                                 choices=("component", "norm"))
    # Commands and measurements (inf disables a check).
    command_timeout: float = _param(0.5, "hold a command this long when step() gets none, then stop",
                                    unit="s", valid=ValidRange(0.0, _INF, True, True))
    linear_speed_max: float = _param(_INF, "commands above are scaled down, ICR kept", unit="m/s",
                                     valid=ValidRange(0.0, _INF, True, True))
    angular_speed_max: float = _param(_INF, "commands above are scaled down, ICR kept",
                                      unit="rad/s", valid=ValidRange(0.0, _INF, True, True))
    measurement_tolerance: float = _param(
        0.3, "|beta_hat - beta_ref(k-1)| (mod 2 pi) above: measurement fault", unit="rad",
        valid=ValidRange(0.0, _INF, True, True))
    encoder_freeze_angle: float = _param(
        0.05, "commanded travel with an unchanged reading: frozen encoder", unit="rad",
        valid=ValidRange(0.0, _INF, True, True))
    measurement_timeout: float = _param(0.5, "a measurement fault lasting longer stops the base",
                                        unit="s", valid=ValidRange(0.0, _INF, True, True))
    # Beyond the paper: all off in ControllerParams(), on in robust().
    anchor: str = _param("measured", "angles eqs. (9), (12), (13) start from: the measurement "
                         "(paper) or the controller's own reference", choices=("measured", "reference"))
    reference_sync_time: float = _param(
        _INF, "anchor reference: time constant pulling it toward the measurement", unit="s",
        valid=ValidRange(0.0, _INF, True, True))
    twist_feedforward: bool = _param(False, "add t_s xi_ddot* to eq. (15)")
    translation: str = _param(
        "saturated", "planar ICR, a pure translation: 'saturated' (paper: the ICR at R_inf, an "
        "arc), 'exact' (the wheels steered parallel at R_inf: a straight line) or 'handover' "
        "(exact, engaged on the wheels' spread, eq. 16 along their mean heading meanwhile)",
        choices=TRANSLATIONS)
    project_without_dropped: bool = _param(False, "eq. (16) without the wheel the QP dropped")
    singular_mode: str = _param("push", "in a singular zone: eq. (11) (paper) or settle on its "
                                "boundary", choices=("push", "settle"))
    steer_braking: bool = _param(
        False, "a clamped eq. (14) rate follows the time-optimal stop at its eq. (13) angle")
    icr_least_squares: bool = _param(
        False, "planar ICR: eq. (9) as the point nearest every axle line")
    steer_resync: bool = _param(
        False, "after a dropped or relaxed QP and for a zero command the wheels re-converge on "
        "ICR_curr")
    odometry_reference_rates: bool = _param(
        False, "anchor reference: eq. (6)'s d beta_dot from the commanded rates")
    settle_own_hip: bool = _param(
        False, "singular_mode settle: the boundary point only for ICR*'s own hip")
    icr_space: str = _param(
        "planar", "the ICR on the plane (paper, saturated at R_inf) or the projective plane "
        "(swmr.core.projective: no R_inf, a translation at infinity)", choices=("planar", "projective"))
    twist_correction_max: float = _param(
        _INF, "eq. (15) may drive the twist beyond xi_dot* by at most this share of the "
        "command's speed max(|v*|, L |theta_dot*|)", valid=ValidRange(0.0, _INF, True, True))
    stall_time: float = _param(
        _INF, "the correction held at that bound this long raises TWIST_STALLED", unit="s",
        valid=ValidRange(0.0, _INF, True, True))
    # The limits beyond eq. (12), as components (swmr.core.limits.Limit), in the order their
    # steer intervals are intersected.
    limits: tuple[Limit, ...] = _param(
        (SteerRange(),), "the limits beyond eq. (12) the step enforces (Limit objects: "
        + ", ".join(sorted(Limit.KINDS)) + ")")

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name, (lo, hi, unit, lo_open, inf_ok) in PARAM_RANGES.items():
            value = in_range(_OWNER, name, getattr(self, name),
                             ValidRange(lo, hi, lo_open, inf_ok), unit)
            set_(self, name, value)
        if self.parallel_threshold >= 0.5 * math.pi:
            raise ConfigError(
                f"{_OWNER}.parallel_threshold = {self.parallel_threshold!r}: must be < pi/2 rad "
                "(valid range: (0, 1.5708))"
            )
        for name, allowed in CHOICES.items():
            if getattr(self, name) not in allowed:
                value = getattr(self, name)
                raise ConfigError(
                    f"{_OWNER}.{name} = {value!r}: expected one of {allowed}"
                    f"{did_you_mean(value, allowed)}"
                )
        for name in SWITCHES:
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(
                    f"{_OWNER}.{name} = {getattr(self, name)!r}: expected true or false"
                )
        set_(self, "limits", _checked_limits(self.limits))
        self._check_combinations()

    def _check_combinations(self) -> None:
        """A switch, choice or limit that has no effect with the other fields: ConfigError."""
        projective = self.icr_space == "projective"
        grip = any(lim.contact_accel_max() != _INF for lim in self.limits)
        needs = [
            ("odometry_reference_rates", self.odometry_reference_rates, 'anchor = "reference"',
             self.anchor == "reference"),
            ("reference_sync_time", self.reference_sync_time != _INF, 'anchor = "reference"',
             self.anchor == "reference"),
            ("settle_own_hip", self.settle_own_hip, 'singular_mode = "settle"',
             self.singular_mode == "settle"),
            ("stall_time", self.stall_time != _INF, "a finite twist_correction_max",
             self.twist_correction_max != _INF),
            ("limits", grip, 'icr_space = "projective"', projective),
        ]
        for name, on in (("translation", self.translation != "saturated"),
                         ("icr_least_squares", self.icr_least_squares),
                         ("icr_saturation", self.icr_saturation != "component")):
            needs.append((name, on, 'icr_space = "planar"', not projective))
        for name, on, need, met in needs:
            if on and not met:
                if name == "limits":
                    raise ConfigError(f"{_OWNER}.limits: a Grip limit has no effect without "
                                      f"{need}: set that too, or remove the Grip limit")
                raise ConfigError(
                    f"{_OWNER}.{name} = {getattr(self, name)!r} has no effect without {need}: "
                    f"set that too, or leave {name} at its default ({_DEFAULTS[name]!r})")

    @property
    def sync_gain(self) -> float:
        """Per-step weight of the measurement in the reference anchor: min(1, t_s / tau)."""
        return min(1.0, self.dt / self.reference_sync_time)

    @classmethod
    def paper(cls, **overrides: object) -> "ControllerParams":
        """The paper's configuration (Table I, eqs. 7-16 as printed, resolved as in docs/concepts/pipeline.md).

        Same as ``ControllerParams()``; ``overrides`` replace fields by name.
        """
        cls._check_overrides("paper", overrides)
        return cls(**overrides)  # type: ignore[arg-type]

    @classmethod
    def robust(cls, **overrides: object) -> "ControllerParams":
        """The improvements beyond the paper, all on:

        * ``icr_space="projective"``: the ICR on the projective plane (eqs. 7-14 on the unit
          sphere, :mod:`swmr.core.projective`): no R_inf, a translation is the ICR at infinity, a
          rotation that changes sign while translating passes through infinity instead of
          through the base; ``icr_gain`` = 20/s and ``icr_rate_max`` = 30 (its speed on the
          sphere of radius L), the approach to ICR* planned from the wheels' motion;
        * ``anchor="reference"``: eqs. (9), (12), (13) use the controller's own reference
          angles, so the wheel lines are always concurrent and the QP never becomes infeasible
          under joint lag; the reference is pulled toward the measured angles with time
          constant ``reference_sync_time`` = 2 s (so the position drift of velocity-controlled
          joints does not accumulate) and they detect divergence (``measurement_tolerance``);
        * ``twist_feedforward``: xi_ddot* is fed forward in eq. (15), with ``twist_gain`` =
          10/s (the drive limits, enforced, bound how fast the twist may then change); the
          correction beyond xi_dot* bounded (``twist_correction_max`` = 0.2, ``TWIST_STALLED``
          after ``stall_time`` = 0.5 s);
        * ``project_without_dropped``: when the QP had to drop the wheel nearest the ICR,
          eq. (16) projects on the other wheels' constraints, so the base keeps moving (that
          wheel, the slowest contact, slips slightly) instead of freezing;
        * ``singular_mode="settle"`` with ``settle_own_hip``: rotation about a hip settles on
          the singular zone's boundary (only for ICR*'s own hip) instead of being thrown across
          it every few samples;
        * every limit of the model is enforced (drive rate and acceleration, steer jerk and
          range);
        * control at every period 1-25 ms (docs/howto/short-periods.md):
          ``steer_braking`` (a clamped eq. 14 rate follows the time-optimal stop at its eq. 13
          angle, :func:`swmr.core.braking.approach_rate`), the jerk limit's ``plan_share`` = 0.1 (the jerk
          limit's v_max ramp-down planned at 10 % of the jerk, so the wheels coupled through
          the ICR can follow), ``steer_resync`` (after a dropped or relaxed QP, and for a zero
          command, the wheels brake onto ICR_curr and eq. 16 projects on those lines) and
          ``odometry_reference_rates`` (eq. 6's d beta_dot term from the commands).

        The planar ICR's own options (``icr_saturation``, ``translation``,
        ``icr_least_squares``) stay at the paper's values: the
        projective ICR has no R_inf to saturate at.

        ``overrides`` replace fields by name, e.g. ``ControllerParams.robust(dt=0.01)``.
        """
        values: dict[str, object] = dict(
            icr_space="projective",
            anchor="reference",
            reference_sync_time=2.0,
            twist_feedforward=True,
            project_without_dropped=True,
            twist_gain=10.0,
            icr_gain=20.0,
            icr_rate_max=30.0,
            singular_mode="settle",
            limits=(SteerJerk(plan_share=0.1), SteerRange(), DriveLimits()),
            steer_braking=True,
            steer_resync=True,
            odometry_reference_rates=True,
            settle_own_hip=True,
            twist_correction_max=0.2,
            stall_time=0.5,
        )
        cls._check_overrides("robust", overrides)
        values.update(overrides)
        return cls(**values)  # type: ignore[arg-type]

    @classmethod
    def _check_overrides(cls, method: str, overrides: dict) -> None:
        """Unknown override names: :class:`UnknownFieldError` with the nearest field (a former
        setting: what replaced it)."""
        _refuse_replaced(f"ControllerParams.{method}()", overrides, UnknownFieldError)
        check_keys(f"ControllerParams.{method}()", overrides, cls.__dataclass_fields__, UnknownFieldError)

    @classmethod
    def preset(cls, name: str, **overrides: object) -> "ControllerParams":
        """The named configuration (``PRESETS``: ``"paper"`` or ``"robust"``) with
        ``overrides``; the one place presets are resolved by name."""
        if name not in PRESETS:
            raise ConfigError(f"preset = {name!r}: expected one of {', '.join(map(repr, PRESETS))}"
                              f"{did_you_mean(name, PRESETS)}")
        return getattr(cls, name)(**overrides)

    @classmethod
    def from_dict(cls, data: dict, *, source: str = "params") -> "ControllerParams":
        """Build from plain data (e.g. a TOML table); unknown keys get a "did you mean".

        A key ``preset = "paper" | "robust"`` selects the base configuration.
        """
        data = dict(data)
        preset = data.pop("preset", "paper")
        _refuse_replaced(source, data, ConfigError)
        check_keys(source, data.keys(), ["preset", *cls.__dataclass_fields__])
        if preset not in PRESETS:
            raise ConfigError(f"{source}: preset = {preset!r}: expected 'paper' or 'robust'"
                              f"{did_you_mean(preset, PRESETS)}")
        if "limits" in data:
            given = data["limits"]
            if not isinstance(given, (list, tuple)):
                raise ConfigError(f"{source}: limits = {given!r}: expected a list of tables "
                                  "([[limits]] with a kind)")
            data["limits"] = tuple(Limit.from_dict(d, source=f"{source}: limits[{k}]")
                                   for k, d in enumerate(given))
        return cls.preset(preset, **data)

    def to_dict(self) -> dict:
        """Plain data, every field by name, the limits as ``{"kind": ..., ...}`` tables
        (:meth:`from_dict` reads it back)."""
        out = {name: getattr(self, name) for name in _FIELDS}
        out["limits"] = [lim.to_dict() for lim in self.limits]
        return out

    def check_against(self, model: RobotModel) -> None:
        """Raise :class:`ConfigError` if these parameters cannot control ``model``."""
        half = 0.5 * model.min_hip_distance
        if self.singular_zone_radius >= half:
            raise ConfigError(
                f"{_OWNER}.singular_zone_radius = {self.singular_zone_radius!r} m: must be smaller "
                f"than half the minimum hip distance of robot '{model.name}' "
                f"(valid range: (0, {half:.6g}) m)"
            )
        enforced = enforced_limits(model, self.dt, self.limits)
        if enforced.stops is not None:
            # Viability at a stop simulates braking (limits.braking_travel): bound its length.
            steps = model.steer_rate_max / (model.steer_accel_max * self.dt)
            if math.isfinite(enforced.steer_jerk_max):
                steps += model.steer_accel_max / (enforced.steer_jerk_max * self.dt)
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


# Settings that became limit components or a choice, and what to write instead (named in the
# error, not accepted).
REPLACED = {
    "enforce_drive_limits": "the DriveLimits() limit: limits=[..., DriveLimits()] "
                            "(TOML: [[limits]] kind = \"drive\")",
    "enforce_steer_jerk": "the SteerJerk() limit: limits=[SteerJerk(), ...] "
                          "(TOML: [[limits]] kind = \"steer_jerk\")",
    "enforce_steer_range": "the SteerRange() limit: limits=[..., SteerRange()] "
                           "(TOML: [[limits]] kind = \"steer_range\"; limits = [] for none)",
    "jerk_plan_share": "SteerJerk(plan_share=...) (TOML: plan_share in the [[limits]] table "
                       "kind = \"steer_jerk\")",
    "contact_accel_max": "Grip(accel_max=...) (TOML: [[limits]] kind = \"grip\", accel_max = ...)",
    "exact_translation": "translation = \"exact\"",
    "translation_handover": "translation = \"handover\"",
}


def _refuse_replaced(owner: str, given: dict, error: type[ConfigError]) -> None:
    for key in given:
        if key in REPLACED:
            raise error(f"{owner}: {key!r} is no longer a setting: use {REPLACED[key]}")


def _checked_limits(limits: object) -> tuple[Limit, ...]:
    """``limits`` as a tuple of :class:`Limit` objects, each kind at most once."""
    if isinstance(limits, (str, bytes, dict)) or not hasattr(limits, "__iter__"):
        raise ConfigError(f"{_OWNER}.limits = {limits!r}: expected a sequence of limits "
                          f"(swmr.core.limits.Limit: {', '.join(sorted(Limit.KINDS))})")
    out = tuple(limits)  # type: ignore[arg-type]
    kinds: list[str] = []
    for lim in out:
        if not isinstance(lim, Limit):
            raise ConfigError(f"{_OWNER}.limits: {lim!r} is not a limit (expected a "
                              f"swmr.core.limits.Limit: {', '.join(sorted(Limit.KINDS))})")
        if lim.kind in kinds:
            raise ConfigError(f"{_OWNER}.limits: {type(lim).__name__} ({lim.kind!r}) is given "
                              "twice: give each limit once")
        kinds.append(lim.kind)
    return out


_FIELDS = {f.name: f for f in fields(ControllerParams)}
_DEFAULTS = {name: f.default for name, f in _FIELDS.items()}
# Validated range of every numeric field: (low, high, " unit", low end open, inf allowed).
PARAM_RANGES: dict[str, tuple[float, float, str, bool, bool]] = {
    name: (m["low"], m["high"], f" {m['unit']}" if m["unit"] else "", m["low_open"], m["inf_ok"])
    for name, f in _FIELDS.items() if (m := f.metadata)["low"] is not None
}
CHOICES: dict[str, tuple[str, ...]] = {
    name: f.metadata["choices"] for name, f in _FIELDS.items() if f.metadata["choices"]
}
SWITCHES: tuple[str, ...] = tuple(name for name, d in _DEFAULTS.items() if isinstance(d, bool))


def _range_text(m) -> str:
    lo, hi = m["low"], m["high"]
    left = "(" if m["low_open"] else "["
    right = "]" if (hi != _INF or m["inf_ok"]) else ")"
    return f"{left}{lo:g}, {hi:g}{right}"


def schema() -> list[dict]:
    """Every field once: name, default, unit, paper symbol, valid range or choices, doc."""
    out = []
    for name, f in _FIELDS.items():
        m = f.metadata
        if name == "limits":
            valid = "a list of limits: " + " | ".join(sorted(Limit.KINDS))
        elif m["low"] is not None:
            valid = _range_text(m)
        elif m["choices"]:
            valid = " | ".join(repr(c) for c in m["choices"])
        else:
            valid = "true | false"
        default = [lim.to_dict() for lim in f.default] if name == "limits" else f.default
        out.append({"name": name, "default": default, "unit": m["unit"], "symbol": m["symbol"],
                    "valid": valid, "doc": m["doc"]})
    return out


def field_comment(name: str) -> str:
    """The one-line comment of a field in TOML files: [unit] symbol, doc."""
    return field_text(_FIELDS[name].metadata)


def schema_markdown() -> str:
    """The parameter table of the documentation, from :func:`schema`."""
    rows = ["| field | default | unit | symbol | valid | meaning |", "|---|---|---|---|---|---|"]
    for r in schema():
        doc, valid = (r[k].replace("|", "\\|") for k in ("doc", "valid"))
        rows.append(f"| `{r['name']}` | `{r['default']!r}` | {r['unit']} | {r['symbol']} | "
                    f"{valid} | {doc} |")
    return "\n".join(rows) + "\n"
