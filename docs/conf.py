"""Sphinx configuration of the swmr documentation.

    pip install ".[docs]"
    sphinx-build -W --keep-going -b html docs docs/_build/html

The pages are Markdown (MyST); the API reference is generated from the docstrings of the
installed package by autodoc (one hand-written page per public namespace under reference/api/,
the modules on reference/internals.md, so nothing is generated into docs/).
"""

from __future__ import annotations

import importlib
import importlib.util
import re
import types

import swmr

project = "swmr"
author = "swmr developers"
copyright = "swmr developers"
release = version = swmr.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
# concepts/_measured/: figures written by the benchmark scripts, included by the pages.
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "concepts/_measured"]

# MyST: heading anchors so that [text](page.md#a-heading) works here and on GitHub alike.
myst_enable_extensions = ["colon_fence", "dollarmath", "deflist"]
myst_heading_anchors = 3

autosummary_generate = False
autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "signature"
autodoc_preserve_defaults = True
# swmr.frc builds on wpimath (the frc extra): without it installed, the reference is built
# against a mock of it.
autodoc_mock_imports = [m for m in ("wpimath", "pathplannerlib") if importlib.util.find_spec(m) is None]

# Every reference to a swmr name must resolve: a renamed or removed function fails the build.
# References to other libraries, builtins and private base classes are not checked.
nitpicky = True
nitpick_ignore_regex = [(r"py:.*", r"(?!swmr\.).*"), (r"py:.*", r"swmr\.(.*\.)?_\w+")]

html_theme = "furo"
html_title = f"swmr {release}"


# The docstrings write math in plain text, where |x| is an absolute value or a norm; in
# reStructuredText it would be a substitution. Escape every bar outside ``literals``
# (grid-table lines are left alone).
_LITERAL = re.compile(r"(``.*?``)")


def _escape_bars(app, what, name, obj, options, lines: list[str]) -> None:
    for k, line in enumerate(lines):
        text = line.strip()
        if "|" not in line or text.startswith(("+-", "+=")) or (text.startswith("|") and text.endswith("|")):
            continue
        parts = _LITERAL.split(line)
        lines[k] = "".join(p if p.startswith("``") else p.replace("|", r"\|") for p in parts)


def _canonical(target: str) -> str | None:
    """``swmr.simulation.sim.SimLog`` -> ``swmr.formats.log.SimLog``: the name a re-exported
    object is documented under (where it is defined); None if ``target`` is not a swmr object."""
    parts = target.split(".")
    if parts[0] != "swmr":
        return None
    obj, canonical = swmr, ["swmr"]
    for k, part in enumerate(parts[1:], 1):
        if not hasattr(obj, part):
            return None
        obj = getattr(obj, part)
        if isinstance(obj, types.ModuleType):
            canonical = [obj.__name__]
        elif getattr(obj, "__module__", None) and hasattr(obj, "__qualname__"):
            rest = parts[k + 1:]
            return ".".join([obj.__module__, obj.__qualname__, *rest])
        else:
            canonical.append(part)
    return ".".join(canonical)


def _resolve_reexports(app, env, node, contnode):
    """Resolve a reference to a name swmr re-exports (``swmr.Controller``, as the docstrings
    write it) to where that name is documented."""
    if node.get("refdomain") != "py":
        return None
    target = _canonical(node.get("reftarget", ""))
    if target is None or target == node["reftarget"]:
        return None
    domain = env.get_domain("py")
    return domain.resolve_xref(env, node.get("refdoc"), app.builder, node["reftype"], target,
                               node, contnode)


PARAMETER_TABLE = "<!-- swmr-parameter-table: replaced by the table when the site is built (docs/conf.py) -->"


def _cell(value: object) -> str:
    return str(value).replace("|", r"\|").replace("*", r"\*")


def parameter_table() -> str:
    """The table of every ControllerParams field, from the parameter schema (swmr.core.params)."""
    from swmr.core.params import ControllerParams, schema

    robust = ControllerParams.robust()
    rows = ["| field | default (paper) | `robust()` | unit | paper | valid | meaning |",
            "|---|---|---|---|---|---|---|"]
    for r in schema():
        value = getattr(robust, r["name"])
        rows.append("| " + " | ".join([
            f"`{r['name']}`", f"`{r['default']!r}`",
            "" if value == r["default"] else f"`{value!r}`",
            _cell(r["unit"]), _cell(r["symbol"]), _cell(r["valid"]), _cell(r["doc"]),
        ]) + " |")
    return "\n".join(rows) + "\n"


def _insert_parameter_table(app, docname: str, source: list[str]) -> None:
    if PARAMETER_TABLE in source[0]:
        source[0] = source[0].replace(PARAMETER_TABLE, parameter_table())


def setup(app):
    app.connect("autodoc-process-docstring", _escape_bars)
    app.connect("missing-reference", _resolve_reexports)
    app.connect("source-read", _insert_parameter_table)
