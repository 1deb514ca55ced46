"""Controller parameters (the paper's Table I, and the fields beyond the paper).

:class:`ControllerParams` validates every field at construction: an error names the field,
the value and its valid range. ``ControllerParams()`` is the paper's configuration;
``ControllerParams.robust()`` turns on every improvement beyond it.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass, field, fields
from types import MappingProxyType
from typing import Any

from ._validate import check_keys, in_range
from .errors import ConfigError, UnknownFieldError
from .model import RobotModel

__all__ = [
    "CHOICES", "ControllerParams", "DEPRECATED_SWITCHES", "field_comment", "MAX_BRAKING_PERIODS",
    "PARAM_RANGES", "PRESETS", "schema", "schema_markdown", "SWITCHES", "TRANSLATIONS",
]

_OWNER = "ControllerParams"
_INF = math.inf
MAX_BRAKING_PERIODS = 10_000  # with steer stops: braking from steer_rate_max takes at most this


def _param(
    default: object,
    doc: str,
    *,
    unit: str = "",
    symbol: str = "",
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    inf_ok: bool = False,
    choices: tuple[str, ...] = (),
) -> Any:
    """A :class:`ControllerParams` field declared once: its default, one-line doc, unit,
    paper symbol and valid range (numbers) or choices (strings); booleans are switches.
    Validation, ``PARAM_RANGES``, the TOML comments and the documented table are derived from
    it; ``tests/test_schema.py`` checks the C++ struct against it."""
    meta = {"doc": doc, "unit": unit, "symbol": symbol, "low": low, "high": high,
            "low_open": low_open, "inf_ok": inf_ok, "choices": choices}
    return field(default=default, metadata=MappingProxyType(meta))


# The named configurations (ControllerParams.<name>()), resolved by ControllerParams.preset.
PRESETS = ("paper", "robust")
# ControllerParams.translation's choices; the boolean pair it replaces (deprecated names):
# exact_translation = translation != "saturated", translation_handover = translation == "handover".
TRANSLATIONS = ("saturated", "exact", "handover")
DEPRECATED_SWITCHES = ("exact_translation", "translation_handover")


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
    normal float, > 1e-300). A switch or choice that has no effect with the other fields gets a
    ``FutureWarning`` naming the field it needs (an error in a later release).
    """

    # The paper's Table I.
    dt: float = _param(0.025, "control period", unit="s", symbol="t_s", low=1e-4, high=1.0)
    icr_gain: float = _param(3.7, "ICR velocity controller gain (eq. 10)", unit="1/s",
                             symbol="lambda", low=0.0, high=1e4, low_open=True)
    twist_gain: float = _param(2.0, "twist controller gain (eq. 15)", unit="1/s", symbol="K_p",
                               low=0.0, high=1e4, low_open=True)
    icr_radius_max: float = _param(10.0, "bound on |X|, |Y| of the planar ICR (eqs. 7, 9)",
                                   unit="m", symbol="R_inf", low=1e-3, high=1e6)
    icr_rate_max: float = _param(
        10.0, "bound on the desired ICR velocity (eq. 8; projective: its speed on the sphere of "
        "radius L)", unit="m/s", symbol="V_dot_max", low=0.0, high=1e9, low_open=True)
    icr_eps: float = _param(1e-9, "regulariser of 1/theta_dot (eqs. 7, 8)", symbol="delta_1",
                            low=1e-15, high=1.0)
    parallel_threshold: float = _param(
        0.005, "axle lines closer than this are parallel (eq. 9, planar)", unit="rad",
        symbol="beta_th", low=0.0, high=0.5 * math.pi, low_open=True)
    singular_zone_radius: float = _param(0.015, "singular zone around each hip (eq. 11)",
                                         unit="m", symbol="R_zone", low=0.0, high=1e3,
                                         low_open=True)
    odometry_damping: float = _param(1e-3, "damping of F_(d)^+ (eq. 6)", symbol="delta",
                                     low=1e-12, high=1e3)
    projection_damping: float = _param(1e-3, "damping of G_(d)^+ (eq. 16)", symbol="delta",
                                       low=1e-12, high=1e3)
    side_switch_radius: float = _param(0.1, "hips nearer than this to ICR_curr try both wedges",
                                       unit="m", low=0.0, high=1e6)
    icr_saturation: str = _param("component", "eq. (7)/(8) saturation (planar ICR only)",
                                 choices=("component", "norm"))
    # Commands and measurements (inf disables a check).
    command_timeout: float = _param(0.5, "hold a command this long when step() gets none, then stop",
                                    unit="s", low=0.0, high=_INF, low_open=True, inf_ok=True)
    linear_speed_max: float = _param(_INF, "commands above are scaled down, ICR kept", unit="m/s",
                                     low=0.0, high=_INF, low_open=True, inf_ok=True)
    angular_speed_max: float = _param(_INF, "commands above are scaled down, ICR kept",
                                      unit="rad/s", low=0.0, high=_INF, low_open=True,
                                      inf_ok=True)
    measurement_tolerance: float = _param(
        0.3, "|beta_hat - beta_ref(k-1)| (mod 2 pi) above: measurement fault", unit="rad",
        low=0.0, high=_INF, low_open=True, inf_ok=True)
    encoder_freeze_angle: float = _param(
        0.05, "commanded travel with an unchanged reading: frozen encoder", unit="rad", low=0.0,
        high=_INF, low_open=True, inf_ok=True)
    measurement_timeout: float = _param(0.5, "a measurement fault lasting longer stops the base",
                                        unit="s", low=0.0, high=_INF, low_open=True, inf_ok=True)
    # Beyond the paper: all off in ControllerParams(), on in robust().
    anchor: str = _param("measured", "angles eqs. (9), (12), (13) start from: the measurement "
                         "(paper) or the controller's own reference", choices=("measured", "reference"))
    reference_sync_time: float = _param(
        _INF, "anchor reference: time constant pulling it toward the measurement", unit="s",
        low=0.0, high=_INF, low_open=True, inf_ok=True)
    twist_feedforward: bool = _param(False, "add t_s xi_ddot* to eq. (15)")
    translation: str = _param(
        "saturated", "planar ICR, a pure translation: 'saturated' (paper: the ICR at R_inf, an "
        "arc), 'exact' (the wheels steered parallel at R_inf: a straight line) or 'handover' "
        "(exact, engaged on the wheels' spread, eq. 16 along their mean heading meanwhile)",
        choices=TRANSLATIONS)
    project_without_dropped: bool = _param(False, "eq. (16) without the wheel the QP dropped")
    singular_mode: str = _param("push", "in a singular zone: eq. (11) (paper) or settle on its "
                                "boundary", choices=("push", "settle"))
    enforce_drive_limits: bool = _param(False, "scale the twist to the robot's drive limits")
    enforce_steer_jerk: bool = _param(False, "narrow eq. (12) to the robot's steer jerk limit")
    enforce_steer_range: bool = _param(True, "keep the steer angles within the robot's stops")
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
    jerk_plan_share: float = _param(
        1.0, "share of the steer jerk limit planning the ramp-down before beta_dot_max",
        low=0.01, high=1.0)
    icr_space: str = _param(
        "planar", "the ICR on the plane (paper, saturated at R_inf) or the projective plane "
        "(swmr.projective: no R_inf, a translation at infinity)", choices=("planar", "projective"))
    twist_correction_max: float = _param(
        _INF, "eq. (15) may drive the twist beyond xi_dot* by at most this share of the "
        "command's speed max(|v*|, L |theta_dot*|)", low=0.0, high=_INF, low_open=True,
        inf_ok=True)
    stall_time: float = _param(
        _INF, "the correction held at that bound this long raises TWIST_STALLED", unit="s",
        low=0.0, high=_INF, low_open=True, inf_ok=True)
    contact_accel_max: float = _param(
        _INF, "projective ICR: the sideways acceleration a moving wheel's ground contact takes "
        "(friction, mu g): the ICR turns a wheel at speed v by at most this / v rad/s",
        unit="m/s^2", low=0.0, high=_INF, low_open=True, inf_ok=True)

    @property
    def exact_translation(self) -> bool:
        """Deprecated (``translation != "saturated"``): a pure translation is steered with
        parallel wheels."""
        return self.translation != "saturated"

    @property
    def translation_handover(self) -> bool:
        """Deprecated (``translation == "handover"``): the exact translation engaged on the
        wheels' spread."""
        return self.translation == "handover"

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
        for name, allowed in CHOICES.items():
            if getattr(self, name) not in allowed:
                raise ConfigError(
                    f"{_OWNER}.{name} = {getattr(self, name)!r}: expected one of {allowed}"
                )
        for name in SWITCHES:
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(
                    f"{_OWNER}.{name} = {getattr(self, name)!r}: expected true or false"
                )
        self._check_combinations()

    def _check_combinations(self) -> None:
        """Warn about a switch or choice that has no effect with the other fields."""
        projective = self.icr_space == "projective"
        needs = [
            ("odometry_reference_rates", self.odometry_reference_rates, 'anchor = "reference"',
             self.anchor == "reference"),
            ("reference_sync_time", self.reference_sync_time != _INF, 'anchor = "reference"',
             self.anchor == "reference"),
            ("settle_own_hip", self.settle_own_hip, 'singular_mode = "settle"',
             self.singular_mode == "settle"),
            ("jerk_plan_share", self.jerk_plan_share != 1.0, "enforce_steer_jerk = true",
             self.enforce_steer_jerk),
            ("stall_time", self.stall_time != _INF, "a finite twist_correction_max",
             self.twist_correction_max != _INF),
        ]
        for name, on in (("translation", self.translation != "saturated"),
                         ("icr_least_squares", self.icr_least_squares),
                         ("icr_saturation", self.icr_saturation != "component")):
            needs.append((name, on, 'icr_space = "planar"', not projective))
        needs.append(("contact_accel_max", self.contact_accel_max != _INF, 'icr_space = "projective"',
                      projective))
        for name, on, need, met in needs:
            if on and not met:
                # Accepted until now: a warning first (saved configurations keep loading),
                # an error in a later release.
                warnings.warn(
                    f"{_OWNER}.{name} = {getattr(self, name)!r} has no effect without {need}: "
                    f"set that too, or leave {name} at its default ({_DEFAULTS[name]!r}); this "
                    "will be an error in a later release", FutureWarning, stacklevel=4)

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
          sphere, :mod:`swmr.projective`): no R_inf, a translation is the ICR at infinity, a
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
          angle, :func:`swmr.braking.approach_rate`), ``jerk_plan_share`` = 0.1 (the jerk
          limit's v_max ramp-down planned at 10 % of the jerk, so the wheels coupled through
          the ICR can follow), ``steer_resync`` (after a dropped or relaxed QP, and for a zero
          command, the wheels brake onto ICR_curr and eq. 16 projects on those lines) and
          ``odometry_reference_rates`` (eq. 6's d beta_dot term from the commands).

        The planar ICR's own options (``icr_saturation``, ``exact_translation``,
        ``translation_handover``, ``icr_least_squares``) stay at the paper's values: the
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
        cls._check_overrides("robust", overrides)
        values.update(overrides)
        return cls(**values)  # type: ignore[arg-type]

    @classmethod
    def _check_overrides(cls, method: str, overrides: dict) -> None:
        """Unknown override names: :class:`UnknownFieldError` with the nearest field."""
        check_keys(f"ControllerParams.{method}()", overrides, [*cls.__dataclass_fields__, *DEPRECATED_SWITCHES],
                   UnknownFieldError)

    @classmethod
    def preset(cls, name: str, **overrides: object) -> "ControllerParams":
        """The named configuration (``PRESETS``: ``"paper"`` or ``"robust"``) with
        ``overrides``; the one place presets are resolved by name."""
        if name not in PRESETS:
            raise ConfigError(f"preset = {name!r}: expected one of {', '.join(map(repr, PRESETS))}")
        return getattr(cls, name)(**overrides)

    @classmethod
    def from_dict(cls, data: dict, *, source: str = "params") -> "ControllerParams":
        """Build from plain data (e.g. a TOML table); unknown keys get a "did you mean".

        A key ``preset = "paper" | "robust"`` selects the base configuration.
        """
        data = dict(data)
        preset = data.pop("preset", "paper")
        check_keys(source, data.keys(), ["preset", *cls.__dataclass_fields__, *DEPRECATED_SWITCHES])
        if preset not in PRESETS:
            raise ConfigError(f"{source}: preset = {preset!r}: expected 'paper' or 'robust'")
        return cls.preset(preset, **data)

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
        if m["low"] is not None:
            valid = _range_text(m)
        elif m["choices"]:
            valid = " | ".join(repr(c) for c in m["choices"])
        else:
            valid = "true | false"
        out.append({"name": name, "default": f.default, "unit": m["unit"], "symbol": m["symbol"],
                    "valid": valid, "doc": m["doc"]})
    return out


def field_comment(name: str) -> str:
    """The one-line comment of a field in TOML files: [unit] symbol, doc."""
    m = _FIELDS[name].metadata
    text = f"{m['symbol']}, {m['doc']}" if m["symbol"] else m["doc"]
    return f"[{m['unit']}] {text}" if m["unit"] else text


def schema_markdown() -> str:
    """The parameter table of the documentation, from :func:`schema`."""
    rows = ["| field | default | unit | symbol | valid | meaning |", "|---|---|---|---|---|---|"]
    for r in schema():
        doc, valid = (r[k].replace("|", "\\|") for k in ("doc", "valid"))
        rows.append(f"| `{r['name']}` | `{r['default']!r}` | {r['unit']} | {r['symbol']} | "
                    f"{valid} | {doc} |")
    return "\n".join(rows) + "\n"


def _accept_deprecated_switches(init):
    """ControllerParams(exact_translation=..., translation_handover=...): the boolean pair
    ``translation`` replaces, mapped onto it with a FutureWarning (saved configurations and
    ``dataclasses.replace`` with the old names keep working)."""

    @functools.wraps(init)
    def __init__(self, **kwargs):
        given = {k: kwargs.pop(k) for k in DEPRECATED_SWITCHES if k in kwargs}
        if given:
            current = kwargs.get("translation", "saturated")
            exact = bool(given.get("exact_translation", current != "saturated"))
            handover = bool(given.get("translation_handover", current == "handover"))
            kwargs["translation"] = "handover" if exact and handover else "exact" if exact else "saturated"
            names = ", ".join(f"{k} = {v!r}" for k, v in given.items())
            warnings.warn(f"{_OWNER}: {names} is deprecated: use translation = {kwargs['translation']!r} "
                          f"(one of {TRANSLATIONS})", FutureWarning, stacklevel=2)
            if handover and not exact:
                warnings.warn(f"{_OWNER}.translation_handover = True has no effect without "
                              "exact_translation = true: use translation = 'handover'", FutureWarning,
                              stacklevel=2)
        init(self, **kwargs)

    return __init__


ControllerParams.__init__ = _accept_deprecated_switches(ControllerParams.__init__)
