"""What swmr reads from files, at most: every reader checks its input against these before
it allocates or loops in proportion to what the file declares, and refuses more with a
one-line :class:`~swmr.ConfigError` naming the file, the value and the limit."""

from __future__ import annotations

from ..core.errors import ConfigError

__all__ = [
    "check_wheel_count", "LOG_BYTES_MAX", "LOG_MEMBERS_MAX", "nesting_depth", "TOML_BYTES_MAX",
    "TOML_DEPTH_MAX", "WHEELS_MAX",
]

WHEELS_MAX = 64  # wheels of a robot read from a file (TOML, URDF, a log's model)
# A robot or configuration file (one of WHEELS_MAX wheels is some 20 KB; nothing in one nests
# deeper than 3).
TOML_BYTES_MAX = 4 * 1024 * 1024  # [bytes]
TOML_DEPTH_MAX = 16  # arrays and tables within one another
# A log (.npz): its members, as their uncompressed sizes declare them.
LOG_BYTES_MAX = 1024**3  # [bytes] all members together
LOG_MEMBERS_MAX = 256


def nesting_depth(value, stop: int) -> int:
    """How deeply lists and dicts nest in ``value``, counted up to ``stop + 1`` (iterative:
    no recursion limit, no walk past the limit)."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, dict):
            v = list(v.values())
        if isinstance(v, list):
            d += 1
            deepest = max(deepest, d)
            if d > stop:
                break
            stack.extend((x, d) for x in v)
    return deepest


def check_wheel_count(n: int, source: str) -> None:
    """A robot read from a file has at most :data:`WHEELS_MAX` wheels (its checks compare
    every pair of wheels: the cap bounds the time they take)."""
    if n > WHEELS_MAX:
        raise ConfigError(f"{source}: {n} wheels: a robot read from a file has at most {WHEELS_MAX}")
