"""Exception hierarchy: every error swmr raises derives from :class:`SwmrError`."""

from __future__ import annotations

__all__ = [
    "ConfigError", "MissingDependencyError", "require", "SwmrError", "UnknownFieldError",
]


class SwmrError(Exception):
    """Root of all swmr errors."""


class ConfigError(SwmrError, ValueError):
    """An invalid robot model, controller parameter or configuration file.

    The message names the field, the offending value and the valid range.
    """


class UnknownFieldError(ConfigError, TypeError):
    """A keyword that names no field (``ControllerParams.robust(dtt=...)``): a
    :class:`ConfigError` with the nearest field's name, and the ``TypeError`` Python raises
    for an unexpected keyword argument."""


class MissingDependencyError(SwmrError, ImportError):
    """An optional extra is not installed; the message says what to install.

    ``extra`` is the name of the swmr extra that provides the package (e.g. ``"plot"``).
    """

    extra: str = ""


def require(module: str, extra: str, purpose: str):
    """Import an optional module or raise :class:`MissingDependencyError`.

    ``extra`` is the name of the swmr extra that provides it, e.g. ``"plot"``.
    """
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:  # pragma: no cover - exercised by monkeypatching in tests
        err = MissingDependencyError(
            f"{purpose} needs the optional package '{module.split('.')[0]}'. "
            f'Install it with: pip install "swmr[{extra}]"'
        )
        err.extra = extra
        raise err from exc
