"""Boundary validation helpers: each error names the field, the value and the valid range."""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable

from .errors import ConfigError


def finite_float(owner: str, field: str, value: object) -> float:
    """Convert ``value`` to a finite float or raise :class:`ConfigError`."""
    if isinstance(value, bool):
        raise ConfigError(f"{owner}.{field} = {value!r}: expected a finite real number, got a bool")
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


def positive_or_inf(owner: str, field: str, value: object, unit: str = "") -> float:
    """A number > 0, where +inf means "no limit"."""
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value == math.inf:
        return math.inf
    x = finite_float(owner, field, value)
    if x <= 0.0:
        raise ConfigError(
            f"{owner}.{field} = {x!r}{unit}: must be > 0, or inf for no limit (valid range: (0, inf])"
        )
    return x


def non_negative(owner: str, field: str, value: object, unit: str = "") -> float:
    x = finite_float(owner, field, value)
    if x < 0.0:
        raise ConfigError(f"{owner}.{field} = {x!r}{unit}: must be >= 0 (valid range: [0, inf))")
    return x


def check_keys(owner: str, given: Iterable[str], allowed: Iterable[str]) -> None:
    """Reject unknown keys of a configuration table, suggesting the nearest valid key."""
    allowed = list(allowed)
    for key in given:
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise ConfigError(
                f"{owner}: unknown key '{key}'{hint} (valid keys: {', '.join(sorted(allowed))})"
            )
