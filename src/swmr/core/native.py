"""The compiled core (``swmr._core``, C++17): whether it is built, and loading it.

``pip install .`` compiles it (scikit-build-core + CMake + nanobind); ``pip install . -C
cmake.define.SWMR_NATIVE=OFF`` installs swmr without it, and then everything runs in pure
Python. It holds the compiled controller; its C++ functions mirror the Python modules one to one
(``swmr::qp::project_onto_polygon`` is :func:`swmr.core.qp.project_onto_polygon`) and are
bit-identical to them (tests/test_native.py compares them through ``swmr._core_testing``, built
only with ``-C cmake.define.SWMR_TEST_BINDINGS=ON``).
``import swmr`` does not import this module.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from types import ModuleType

from .errors import SwmrError

__all__ = [
    "available", "BACKEND_ENV", "BACKENDS", "compiled_controller", "disabled_at_install", "load",
    "resolve_backend", "unimplemented_fields",
]

_DISABLED_MARKER = Path(__file__).parents[1] / "_core_disabled"  # installed next to swmr._core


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


def unimplemented_fields(model, params) -> list[str]:
    """The fields of ``model`` and ``params`` the compiled core does not implement (a core
    built before a field was added to the Python) and the limits it has no class for (a limit
    written in Python only); empty when it implements them all."""
    core = load()
    out = []
    for obj, known in ((model, core.ROBOT_MODEL_FIELDS), (params, core.CONTROLLER_PARAMS_FIELDS)):
        owner = type(obj).__name__
        out += [f"{owner}.{f}" for f in type(obj).__dataclass_fields__ if f not in known]
    kinds = getattr(core, "LIMIT_KINDS", ())
    out += [f"{type(lim).__name__} (limit kind {lim.kind!r})" for lim in getattr(params, "limits", ())
            if lim.kind not in kinds]
    return out


def resolve_backend(backend: str, model=None, params=None) -> str:
    """The backend a :class:`swmr.Controller` uses: ``"native"`` or ``"python"``.

    ``"auto"`` takes the compiled core when it is built and implements every field of
    ``model`` and ``params``; ``"native"`` requires that (raises :class:`SwmrError` saying
    why); the environment variable ``SWMR_BACKEND=python`` forces the Python reference
    whatever is asked (``SWMR_BACKEND=native`` makes ``"auto"`` require the core)."""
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
        missing = unimplemented_fields(model, params) if model is not None else []
        if missing:
            raise SwmrError(
                f"the compiled core does not implement {', '.join(missing)} (a field added "
                "after it was built: rebuild it, `pip install .`; or a limit written in Python "
                "only: give it its compiled class) or use backend='python'"
            )
        return "native"
    if not available():
        return "python"
    return "python" if model is not None and unimplemented_fields(model, params) else "native"


def compiled_controller(model, params):
    """The C++ controller (``swmr._core.Controller``) for ``model`` with ``params``."""
    return load().Controller(model, params)
