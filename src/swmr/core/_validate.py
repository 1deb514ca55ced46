"""Boundary validation helpers: each error names the field, the value and the valid range."""

from __future__ import annotations

import difflib
import math
import dataclasses
from collections.abc import Iterable, Mapping
from types import MappingProxyType
from typing import Any, NamedTuple

from .errors import ConfigError

__all__ = [
    "check_keys", "declared", "did_you_mean", "field_text", "finite_float", "in_range", "positive",
    "ValidRange",
]


def finite_float(owner: str, field: str, value: object) -> float:
    """Convert ``value`` to a finite float or raise :class:`ConfigError`."""
    if isinstance(value, bool):
        raise ConfigError(f"{owner}.{field} = {value!r}: expected a finite real number, got a bool")
    if isinstance(value, (str, bytes)):
        raise ConfigError(
            f"{owner}.{field} = {value!r}: expected a finite real number, got a string "
            "(write the number without quotes)"
        )
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ConfigError(f"{owner}.{field} = {value!r}: expected a finite real number") from None
    if not math.isfinite(x):
        raise ConfigError(f"{owner}.{field} = {value!r}: expected a finite real number")
    return x


def positive(owner: str, field: str, value: object, unit: str = "") -> float:
    x = finite_float(owner, field, value)
    if x <= 0.0:
        raise ConfigError(f"{owner}.{field} = {x!r}{unit}: must be > 0 (valid range: (0, inf))")
    return x


def _fmt(x: float) -> str:
    return "inf" if x == math.inf else f"{x:g}"


class ValidRange(NamedTuple):
    """A number's valid range: [low, high], (low, high] with ``low_open``; +inf accepted too
    with ``inf_ok`` ("no limit")."""

    low: float
    high: float
    low_open: bool = False
    inf_ok: bool = False


def declared(
    default: object,
    doc: str,
    *,
    unit: str = "",
    symbol: str = "",
    valid: ValidRange | None = None,
    choices: tuple[str, ...] = (),
) -> Any:
    """A dataclass field declared once (a ``ControllerParams`` field, a limit's parameter): its
    default, one-line doc, unit, paper symbol and valid range (numbers) or choices (strings);
    validation, the ranges, the TOML comments and the documented tables are derived from it."""
    lo, hi, lo_open, inf_ok = valid if valid is not None else (None, None, False, False)
    meta = {"doc": doc, "unit": unit, "symbol": symbol, "low": lo, "high": hi,
            "low_open": lo_open, "inf_ok": inf_ok, "choices": choices}
    return dataclasses.field(default=default, metadata=MappingProxyType(meta))


def field_text(metadata: Mapping[str, Any]) -> str:
    """A declared field's one-line comment in TOML files: [unit] symbol, doc."""
    text = f"{metadata['symbol']}, {metadata['doc']}" if metadata["symbol"] else metadata["doc"]
    return f"[{metadata['unit']}] {text}" if metadata["unit"] else text


def in_range(owner: str, field: str, value: object, valid: ValidRange, unit: str = "") -> float:
    """A finite number in ``valid`` ([lo, hi], or (lo, hi] with ``low_open``; +inf too with
    ``inf_ok``), else :class:`ConfigError` naming the field, the value and the range.

    The ranges are where the control step is proven not to overflow, divide by zero or loop
    without end (README, "Validated ranges")."""
    lo, hi, lo_open, inf_ok = valid
    if inf_ok and isinstance(value, (int, float)) and not isinstance(value, bool) and value == math.inf:
        return math.inf
    x = finite_float(owner, field, value)
    above = x > lo if lo_open else x >= lo
    if not (above and x <= hi):
        left = "(" if lo_open else "["
        right = "inf]" if inf_ok and hi == math.inf else f"{_fmt(hi)}]"
        extra = ", or inf for none" if inf_ok and hi != math.inf else ""
        raise ConfigError(
            f"{owner}.{field} = {x!r}{unit}: out of range (valid range: {left}{_fmt(lo)}, "
            f"{right}{unit}{extra})"
        )
    return x


def did_you_mean(value: object, allowed: Iterable[str]) -> str:
    """"; did you mean 'x'?" for the allowed value nearest a misspelt string, else ""."""
    if not isinstance(value, str):
        return ""
    close = difflib.get_close_matches(value, list(allowed), n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


def check_keys(owner: str, given: Iterable[str], allowed: Iterable[str],
               error: type[ConfigError] = ConfigError) -> None:
    """Reject unknown keys of a configuration table, suggesting the nearest valid key
    (``error``: the ConfigError subclass to raise)."""
    allowed = list(allowed)
    for key in given:
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise error(
                f"{owner}: unknown key '{key}'{hint} (valid keys: {', '.join(sorted(allowed))})"
            )
