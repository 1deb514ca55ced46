"""Sensor models: what a real robot's joint sensors make of the plant's joint state.

A :class:`SensorModel` describes the sensors (encoder quantization, Gaussian noise, rates
differenced from positions, a delay of whole periods, dropped samples, position-only
hardware); a :class:`SensedPlant` wraps any plant (ideal, lag, MuJoCo) so that the controller
is fed the measurement instead of the plant's exact joint state, deterministically per seed.
``simulate(..., sensors=)`` does the wrapping, and keeps the odometry pose on the true joints.

The measurement of period k, from the plant's joint state x(k) (in this order):

1. steer angle: beta(k) + n, n ~ N(0, ``steer_angle_noise``^2), then rounded to the absolute
   encoder's grid of 2 pi / ``steer_counts_per_rev`` (0: no quantization); multi-turn (the
   controller unwraps an encoder reporting modulo 2 pi anyway);
2. steer rate (``steer_rate_source``): ``"measured"``, the plant's rate + N(0,
   ``steer_rate_noise``^2); ``"differenced"``, (a(k) - a(k-1)) / t_s of the angles of step 1;
   ``"absent"``, no rates (an empty tuple: position-only hardware);
3. drive speed (``drive_rate_source``): ``"measured"``, the plant's speed; ``"differenced"``,
   from a drive position phi(k) = phi(k-1) + t_s phi_dot(k) (the plants report speeds only:
   exact for the ideal and lag plants, whose drives hold their command over the period)
   rounded to 2 pi / ``drive_counts_per_rev``; then, for both, phi_dot (1 + s n1) + a n2 with
   s = ``drive_rate_noise_share``, a = ``drive_rate_noise``, n1, n2 ~ N(0, 1); ``"zero"``,
   0 rad/s always (a dead or unplugged drive encoder, a hardware interface that publishes no
   velocities); ``"absent"``, no drive speeds (an empty tuple);
4. delay: the controller gets the measurement of period k - ``delay_periods`` (the state at
   reset before the first ``delay_periods`` periods);
5. dropout: with probability ``dropout_probability`` a sample is not delivered:
   ``dropout_form = "stale"`` repeats the last delivered measurement (what a driver's state
   buffer holds, e.g. ros2_control's state interfaces), ``"missing"`` gives ``None``, which
   ``Controller.step(..., measured=None)`` takes as "no measurement this period": it steps on
   its own reference, as for perfect tracking, and flags nothing.

With every field at its default (:meth:`SensorModel.ideal`) the measurement *is* the plant's
joint state, object for object: a run is bit-for-bit the run without sensors.
"""

from __future__ import annotations

import dataclasses
import math
import random
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any

from ..core._validate import check_keys
from ..core.errors import ConfigError, UnknownFieldError
from ..core.model import RobotModel
from ..core.types import JointState
from ..formats.io import read_toml
from .plants import Plant

__all__ = [
    "DRIVE_RATE_SOURCES", "DROPOUT_FORMS", "field_comment", "load_sensors", "resolve_sensors", "SensedPlant",
    "SENSOR_PRESETS", "SENSOR_RANGES", "SensorModel", "STEER_RATE_SOURCES", "TWO_PI",
]

_OWNER = "SensorModel"
TWO_PI = 2.0 * math.pi
# The named sensor models (SensorModel.<name>()), resolved by SensorModel.preset.
SENSOR_PRESETS = ("ideal", "realistic")
STEER_RATE_SOURCES = ("measured", "differenced", "absent")
DRIVE_RATE_SOURCES = ("measured", "differenced", "zero", "absent")
DROPOUT_FORMS = ("stale", "missing")


def _sensor(default: object, doc: str, *, unit: str = "", low: float | None = None,
            high: float | None = None, high_open: bool = False, integer: bool = False,
            choices: tuple[str, ...] = ()) -> Any:
    """A :class:`SensorModel` field declared once: default, one-line doc, unit, valid range
    (numbers; ``integer`` for counts) or choices; validation, ``SENSOR_RANGES`` and the TOML
    comments are derived from it."""
    meta = {"doc": doc, "unit": unit, "low": low, "high": high, "high_open": high_open,
            "integer": integer, "choices": choices}
    return field(default=default, metadata=MappingProxyType(meta))


@dataclass(frozen=True, slots=True, kw_only=True)
class SensorModel:
    """Joint sensors of a robot: quantization, noise, differencing, delay, dropouts.

    The defaults are perfect sensors (:meth:`ideal`); :meth:`realistic` is an ordinary robot's.
    Every field is validated at construction (the error names the field, the value and the
    valid range); the pipeline is in the module docstring (:mod:`swmr.simulation.sensors`).
    """

    steer_counts_per_rev: int = _sensor(
        0, "absolute steer encoder: counts per revolution (0: no quantization)",
        unit="1/rev", low=0, high=1 << 32, integer=True)
    steer_angle_noise: float = _sensor(
        0.0, "Gaussian noise on the steer angles (standard deviation, before quantization)",
        unit="rad", low=0.0, high=1.0)
    steer_rate_source: str = _sensor(
        "measured", "steer rates: the plant's (+ steer_rate_noise), differenced from the "
        "measured angles, or absent (position-only hardware)", choices=STEER_RATE_SOURCES)
    steer_rate_noise: float = _sensor(
        0.0, "Gaussian noise on measured steer rates (standard deviation)", unit="rad/s",
        low=0.0, high=100.0)
    drive_rate_source: str = _sensor(
        "measured", "drive speeds: the plant's, differenced from drive positions, zero (a dead "
        "drive encoder) or absent", choices=DRIVE_RATE_SOURCES)
    drive_counts_per_rev: int = _sensor(
        0, "differenced drive speeds: drive encoder counts per revolution (0: no quantization)",
        unit="1/rev", low=0, high=1 << 32, integer=True)
    drive_rate_noise_share: float = _sensor(
        0.0, "Gaussian noise on drive speeds proportional to the speed (standard deviation, "
        "a share)", low=0.0, high=1.0)
    drive_rate_noise: float = _sensor(
        0.0, "Gaussian noise on drive speeds (standard deviation)", unit="rad/s", low=0.0,
        high=1000.0)
    delay_periods: int = _sensor(
        0, "the controller gets the measurement this many control periods old",
        unit="periods", low=0, high=1000, integer=True)
    dropout_probability: float = _sensor(
        0.0, "probability that a sample is not delivered", low=0.0, high=1.0, high_open=True)
    dropout_form: str = _sensor(
        "stale", "a dropped sample: the last delivered measurement again (stale), or None "
        "(missing: the controller steps on its own reference)", choices=DROPOUT_FORMS)
    seed: int = _sensor(0, "seed of the noise and the dropouts (deterministic per seed)",
                        low=0, high=(1 << 63) - 1, integer=True)

    def __post_init__(self) -> None:
        for f in fields(self):
            m = f.metadata
            value = getattr(self, f.name)
            if m["choices"]:
                if not isinstance(value, str) or value not in m["choices"]:
                    raise ConfigError(
                        f"{_OWNER}.{f.name} = {value!r}: expected one of "
                        f"{', '.join(repr(c) for c in m['choices'])}")
                continue
            if m["integer"]:
                if isinstance(value, bool) or not isinstance(value, int):
                    raise ConfigError(
                        f"{_OWNER}.{f.name} = {value!r}: expected an integer "
                        f"(valid range: {_range_text(m)}{_unit(m)})")
                ok = m["low"] <= value <= m["high"]
            else:
                if isinstance(value, (bool, str, bytes)) or not isinstance(value, (int, float)):
                    raise ConfigError(
                        f"{_OWNER}.{f.name} = {value!r}: expected a real number "
                        f"(valid range: {_range_text(m)}{_unit(m)})")
                value = float(value)
                object.__setattr__(self, f.name, value)
                ok = m["low"] <= value and (value < m["high"] if m["high_open"] else value <= m["high"])
            if not ok:  # NaN fails too
                raise ConfigError(
                    f"{_OWNER}.{f.name} = {value!r}: out of range (valid range: "
                    f"{_range_text(m)}{_unit(m)})")
        # A setting that only matters with another is refused without it.
        if self.steer_rate_noise and self.steer_rate_source != "measured":
            raise ConfigError(
                f"{_OWNER}.steer_rate_noise = {self.steer_rate_noise!r} rad/s applies to measured "
                f"steer rates only: steer_rate_source = {self.steer_rate_source!r} (set it to "
                "'measured', or the noise to 0)")
        if self.drive_counts_per_rev and self.drive_rate_source != "differenced":
            raise ConfigError(
                f"{_OWNER}.drive_counts_per_rev = {self.drive_counts_per_rev!r} applies to "
                f"differenced drive speeds only: drive_rate_source = {self.drive_rate_source!r} "
                "(set it to 'differenced', or the counts to 0)")
        if (self.drive_rate_noise_share or self.drive_rate_noise) and self.drive_rate_source in ("zero", "absent"):
            raise ConfigError(
                f"{_OWNER}.drive_rate_noise / drive_rate_noise_share apply to measured or "
                f"differenced drive speeds: drive_rate_source = {self.drive_rate_source!r} "
                "(set the noise to 0)")
        if self.dropout_form != "stale" and self.dropout_probability == 0.0:
            raise ConfigError(
                f"{_OWNER}.dropout_form = {self.dropout_form!r} needs dropout_probability > 0 "
                "(valid range: (0, 1))")

    @property
    def is_ideal(self) -> bool:
        """Perfect sensors: the measurement is the plant's joint state (the seed aside)."""
        return dataclasses.replace(self, seed=0) == SensorModel()

    @classmethod
    def ideal(cls) -> "SensorModel":
        """Perfect sensors: the measurement is the plant's joint state, bit for bit."""
        return cls()

    @classmethod
    def realistic(cls, **overrides: object) -> "SensorModel":
        """An ordinary robot's sensors: the steer angle from a 4096-count absolute encoder with
        0.1 deg Gaussian noise, the steer rate differenced from it, the drive speed with 2 %
        (std) + 0.05 rad/s Gaussian noise, every reading one control period old.

        ``overrides`` replace fields; a ``drive_rate_source`` of ``"zero"`` or ``"absent"``
        drops the drive noise too (unless given), as there is no drive speed to be noisy."""
        values: dict[str, object] = dict(
            steer_counts_per_rev=4096,
            steer_angle_noise=math.radians(0.1),
            steer_rate_source="differenced",
            drive_rate_source="measured",
            drive_rate_noise_share=0.02,
            drive_rate_noise=0.05,
            delay_periods=1,
        )
        check_keys("SensorModel.realistic()", overrides, cls.__dataclass_fields__, UnknownFieldError)
        if overrides.get("drive_rate_source") in ("zero", "absent"):
            values.update(drive_rate_noise_share=0.0, drive_rate_noise=0.0)
        values.update(overrides)
        return cls(**values)  # type: ignore[arg-type]

    @classmethod
    def preset(cls, name: str, **overrides: object) -> "SensorModel":
        """The named sensor model (``SENSOR_PRESETS``: ``"ideal"`` or ``"realistic"``)."""
        if name not in SENSOR_PRESETS:
            raise ConfigError(
                f"sensors = {name!r}: expected one of {', '.join(map(repr, SENSOR_PRESETS))} "
                "or a TOML file")
        if name == "ideal":
            check_keys("SensorModel.ideal()", overrides, cls.__dataclass_fields__, UnknownFieldError)
            return cls(**overrides)  # type: ignore[arg-type]
        return cls.realistic(**overrides)

    @classmethod
    def from_dict(cls, data: dict, *, source: str = "sensors") -> "SensorModel":
        """Build from plain data (e.g. a TOML table); unknown keys get a "did you mean".

        A key ``preset = "ideal" | "realistic"`` selects the base (default: ideal)."""
        if not isinstance(data, dict):
            raise ConfigError(f"{source}: expected a table of sensor fields, got {data!r}")
        data = dict(data)
        name = data.pop("preset", "ideal")
        check_keys(source, data.keys(), ["preset", *cls.__dataclass_fields__])
        if name not in SENSOR_PRESETS:
            raise ConfigError(
                f"{source}: preset = {name!r}: expected one of {', '.join(map(repr, SENSOR_PRESETS))}")
        return cls.preset(name, **data)

    def to_dict(self) -> dict:
        """Every field by name (``from_dict`` reads it back)."""
        return dataclasses.asdict(self)

    def to_toml(self, header: str = "") -> str:
        """TOML text of the sensor model, a ``[sensors]`` table with units as comments
        (:func:`load_sensors` reads it back)."""
        lines = ["# swmr sensor model" + (f" ({header})" if header else ""), "[sensors]"]
        for f in fields(self):
            v = getattr(self, f.name)
            text = f'"{v}"' if isinstance(v, str) else repr(v)
            lines.append(f"{f.name} = {text}  # {field_comment(f.name)}")
        return "\n".join(lines) + "\n"


_FIELDS = {f.name: f for f in fields(SensorModel)}
# Valid range of every numeric field: (low, high, " unit", high end open, integer).
SENSOR_RANGES: dict[str, tuple[float, float, str, bool, bool]] = {
    name: (m["low"], m["high"], f" {m['unit']}" if m["unit"] else "", m["high_open"], m["integer"])
    for name, f in _FIELDS.items() if (m := f.metadata)["low"] is not None
}


def _range_text(m) -> str:
    hi = m["high"]
    high = f"{hi}" if m["integer"] else f"{hi:g}"
    return f"[{m['low']:g}, {high}{')' if m['high_open'] else ']'}"


def _unit(m) -> str:
    return f" {m['unit']}" if m["unit"] else ""


def field_comment(name: str) -> str:
    """The one-line comment of a sensor field in TOML files: [unit] doc, valid range."""
    m = _FIELDS[name].metadata
    valid = " | ".join(repr(c) for c in m["choices"]) if m["choices"] else _range_text(m)
    return (f"[{m['unit']}] " if m["unit"] else "") + f"{m['doc']}; valid: {valid}"


def load_sensors(path: str | Path) -> SensorModel:
    """Read a sensor model from TOML: a ``[sensors]`` table (in a file of its own or next to
    other tables) or the fields at the top level; optional ``preset = "ideal" | "realistic"``
    as the base. Unknown keys are rejected with a "did you mean" suggestion."""
    path = Path(path)
    data = read_toml(path, "sensor file")
    if "sensors" in data:
        if not isinstance(data["sensors"], dict):
            raise ConfigError(f"{path}: 'sensors' must be a table ([sensors])")
        data = data["sensors"]
    return SensorModel.from_dict(data, source=str(path))


def resolve_sensors(spec: "str | SensorModel | None") -> SensorModel:
    """A sensor model from a preset name (``"ideal"``, ``"realistic"``), a TOML file, or a
    :class:`SensorModel` (returned as is); ``None`` is ideal."""
    if spec is None:
        return SensorModel()
    if isinstance(spec, SensorModel):
        return spec
    if isinstance(spec, str) and spec in SENSOR_PRESETS:
        return SensorModel.preset(spec)
    if isinstance(spec, (str, Path)) and (str(spec).endswith(".toml") or Path(spec).exists()):
        return load_sensors(spec)
    raise ConfigError(
        f"sensors {spec!r}: expected {' or '.join(repr(p) for p in SENSOR_PRESETS)} or a TOML "
        "file (no such file)")


class SensedPlant:
    """Any plant measured through a :class:`SensorModel`.

    ``reset`` and ``step`` return what the sensors deliver: a :class:`~swmr.JointState`
    (with empty ``steer_rates`` / ``drive_rates`` for an ``"absent"`` source), or ``None`` for
    a ``"missing"`` dropout. ``true_state`` is the plant's own joint state of the last call.
    Deterministic: every ``reset`` restarts the noise from ``sensors.seed``.
    """

    def __init__(self, plant: Plant, sensors: SensorModel | None = None) -> None:
        if sensors is None:
            sensors = SensorModel()
        if not isinstance(sensors, SensorModel):
            raise ConfigError(f"SensedPlant.sensors = {sensors!r}: expected a SensorModel")
        self.plant = plant
        self.sensors = sensors
        self._ideal = sensors.is_ideal
        self.name = getattr(plant, "name", type(plant).__name__)
        self.true_state: JointState | None = None
        truth = getattr(plant, "ground_truth", None)
        if truth is not None:
            self.ground_truth = truth  # the simulator logs it (MuJoCo)

    def describe(self) -> dict:
        inner = self.plant.describe() if hasattr(self.plant, "describe") else {"plant": self.name}
        return {**inner, "sensors": self.sensors.to_dict()}

    def reset(self, model: RobotModel, steer_angles: Sequence[float]) -> JointState:
        truth = self.plant.reset(model, steer_angles)
        self.true_state = truth
        s = self.sensors
        if self._ideal:
            return truth
        self._rng = random.Random(s.seed)
        n = len(truth.steer_angles)
        self._angles = self._measure_angles(truth.steer_angles)
        self._drive_angles = [0.0] * n
        self._drive_counted = [0.0] * n
        first = self._compose(self._angles, (0.0,) * n, (0.0,) * n)
        self._queue: deque = deque([first] * (s.delay_periods + 1), maxlen=s.delay_periods + 1)
        self._last = first
        return first

    def step(self, steer_rates: Sequence[float], drive_rates: Sequence[float], dt: float) -> JointState | None:
        truth = self.plant.step(steer_rates, drive_rates, dt)
        self.true_state = truth
        s = self.sensors
        if self._ideal:
            return truth
        prev = self._angles
        angles = self._measure_angles(truth.steer_angles)
        self._angles = angles
        if s.steer_rate_source == "differenced":
            rates = tuple([(a - b) / dt for a, b in zip(angles, prev)])
        else:
            rates = truth.steer_rates
        drives = truth.drive_rates
        if s.drive_rate_source == "differenced":
            q = TWO_PI / s.drive_counts_per_rev if s.drive_counts_per_rev else 0.0
            out = []
            for i, w in enumerate(drives):
                self._drive_angles[i] += dt * w
                counted = math.floor(self._drive_angles[i] / q + 0.5) * q if q else self._drive_angles[i]
                out.append((counted - self._drive_counted[i]) / dt)
                self._drive_counted[i] = counted
            drives = tuple(out)
        sample = self._compose(angles, rates, drives)
        self._queue.append(sample)
        delivered = self._queue[0]
        if s.dropout_probability and self._rng.random() < s.dropout_probability:
            return self._last if s.dropout_form == "stale" else None
        self._last = delivered
        return delivered

    def _measure_angles(self, true_angles: Sequence[float]) -> tuple[float, ...]:
        s = self.sensors
        gauss = self._rng.gauss
        sigma = s.steer_angle_noise
        q = TWO_PI / s.steer_counts_per_rev if s.steer_counts_per_rev else 0.0
        out = []
        for b in true_angles:
            if sigma:
                b = b + sigma * gauss(0.0, 1.0)
            if q:
                b = math.floor(b / q + 0.5) * q
            out.append(b)
        return tuple(out)

    def _compose(self, angles, steer_rates, drive_rates) -> JointState:
        """The sample of one period from the measured angles and the rates before noise."""
        s = self.sensors
        gauss = self._rng.gauss
        if s.steer_rate_source == "absent":
            rates: tuple[float, ...] = ()
        elif s.steer_rate_noise:
            rates = tuple([r + s.steer_rate_noise * gauss(0.0, 1.0) for r in steer_rates])
        else:
            rates = tuple(steer_rates)
        if s.drive_rate_source == "absent":
            drives: tuple[float, ...] = ()
        elif s.drive_rate_source == "zero":
            drives = (0.0,) * len(angles)
        else:
            share, a = s.drive_rate_noise_share, s.drive_rate_noise
            if share or a:
                drives = tuple([w * (1.0 + share * gauss(0.0, 1.0)) + a * gauss(0.0, 1.0)
                                for w in drive_rates])
            else:
                drives = tuple(drive_rates)
        return JointState(angles, rates, drives)
