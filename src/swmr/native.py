"""The compiled core (``swmr._core``, C++17): whether it is built, and loading it.

``pip install .`` compiles it (scikit-build-core + CMake + nanobind); ``pip install . -C
cmake.define.SWMR_NATIVE=OFF`` installs swmr without it, and then everything runs in pure
Python. Its functions mirror the Python modules one to one (``swmr._core.qp.project_onto_polygon``
is :func:`swmr.qp.project_onto_polygon`) and are bit-identical to them (tests/test_native.py).
``import swmr`` does not import this module.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from types import ModuleType

from .errors import SwmrError

_DISABLED_MARKER = Path(__file__).with_name("_core_disabled")


def disabled_at_install() -> bool:
    """True when swmr was deliberately installed without the compiled core (SWMR_NATIVE=OFF)."""
    return _DISABLED_MARKER.exists()


def load() -> ModuleType:
    """Import and return ``swmr._core``; raises :class:`SwmrError` saying how to get it."""
    try:
        return importlib.import_module("swmr._core")
    except ImportError as exc:
        if disabled_at_install():
            why = "swmr was installed with SWMR_NATIVE=OFF (pure Python)"
        else:
            why = f"importing swmr._core failed ({exc})"
        raise SwmrError(
            f"the compiled core is not available: {why}; reinstall with `pip install .` "
            "(a C++17 compiler and CMake >= 3.18 are needed)"
        ) from exc


def available() -> bool:
    """Whether ``swmr._core`` imports."""
    try:
        load()
    except SwmrError:
        return False
    return True


BACKENDS = ("auto", "native", "python")
BACKEND_ENV = "SWMR_BACKEND"  # SWMR_BACKEND=python forces the Python reference everywhere


def resolve_backend(backend: str) -> str:
    """The backend a :class:`swmr.Controller` uses: ``"native"`` or ``"python"``.

    ``"auto"`` takes the compiled core when it is built; ``"native"`` requires it (raises
    :class:`SwmrError` saying how to build it); the environment variable ``SWMR_BACKEND=python``
    forces the Python reference whatever is asked (``SWMR_BACKEND=native`` makes ``"auto"``
    require the core)."""
    import os

    from .errors import ConfigError

    if backend not in BACKENDS:
        raise ConfigError(f"Controller.backend = {backend!r}: expected one of {BACKENDS}")
    forced = os.environ.get(BACKEND_ENV, "")
    if forced not in ("", *BACKENDS):
        raise ConfigError(f"{BACKEND_ENV} = {forced!r}: expected one of {BACKENDS}")
    if forced == "python" or backend == "python":
        return "python"
    if backend == "native" or forced == "native":
        load()
        return "native"
    return "native" if available() else "python"


def compiled_controller(model, params):
    """The C++ controller (``swmr._core.Controller``) for ``model`` with ``params``."""
    return load().Controller(model, params)
