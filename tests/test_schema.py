"""One parameter schema: every ControllerParams field declared once (swmr.params), and the C++
struct, its defaults and the binding's field list checked against it (any drift fails here)."""

import dataclasses
import math
import pathlib
import re

import pytest

import swmr
from swmr.core.params import CHOICES, PARAM_RANGES, SWITCHES, field_comment, schema, schema_markdown

ROOT = pathlib.Path(__file__).resolve().parents[1]
MODEL_HPP = ROOT / "cpp" / "include" / "swmr" / "model.hpp"
BINDINGS = ROOT / "cpp" / "python" / "controller_bindings.cpp"


def cpp_params_struct(text: str) -> dict[str, str]:
    """{field: default as written} of ``struct ControllerParams`` in model.hpp."""
    body = re.search(r"struct ControllerParams \{(.*?)\n\};", text, re.S).group(1)
    out = {}
    for line in body.splitlines():
        m = re.match(r"\s*[\w:<>]+\s+(\w+)\s*=\s*([^;]+);", line)
        if m:
            out[m.group(1)] = m.group(2).strip()
    return out


def cpp_value(text: str) -> object:
    if text == "std::numeric_limits<double>::infinity()":
        return math.inf
    if text in ("true", "false"):
        return text == "true"
    if "::" in text:  # an enumeration: Anchor::measured -> "measured"
        return text.rsplit("::", 1)[1]
    return float(text)


def test_every_field_is_declared_once_with_its_schema():
    names = [f.name for f in dataclasses.fields(swmr.ControllerParams)]
    rows = schema()
    assert [r["name"] for r in rows] == names
    for r in rows:
        assert r["doc"] and r["valid"], r
        kind = "range" if r["name"] in PARAM_RANGES else "choice" if r["name"] in CHOICES else "switch"
        assert (kind == "switch") == (r["name"] in SWITCHES)
        assert r["doc"] in field_comment(r["name"])
    assert schema_markdown().count("\n") == len(names) + 2


def test_the_cpp_struct_matches_the_schema():
    cpp = cpp_params_struct(MODEL_HPP.read_text())
    py = {f.name: f.default for f in dataclasses.fields(swmr.ControllerParams)}
    assert list(cpp) == list(py), set(cpp) ^ set(py)
    for name, default in py.items():
        assert cpp_value(cpp[name]) == default, (name, cpp[name], default)


def test_the_binding_lists_every_field():
    text = BINDINGS.read_text()
    block = re.search(r"CONTROLLER_PARAMS_FIELDS\[\] = \{(.*?)\};", text, re.S).group(1)
    listed = re.findall(r'"(\w+)"', block)
    assert listed == [f.name for f in dataclasses.fields(swmr.ControllerParams)]


def test_the_drift_check_catches_a_missing_field():
    text = MODEL_HPP.read_text()
    dropped = re.sub(r"\n\s*double stall_time = [^;]+;", "", text)
    assert "stall_time" not in cpp_params_struct(dropped)
    with pytest.raises(AssertionError):
        assert list(cpp_params_struct(dropped)) == [f.name for f in dataclasses.fields(swmr.ControllerParams)]
    changed = text.replace("double dt = 0.025;", "double dt = 0.02;")
    assert cpp_value(cpp_params_struct(changed)["dt"]) != swmr.ControllerParams().dt


@pytest.mark.parametrize("kwargs,needs", [
    (dict(translation_handover=True), "exact_translation"),
    (dict(odometry_reference_rates=True), "anchor"),
    (dict(reference_sync_time=2.0), "anchor"),
    (dict(settle_own_hip=True), "singular_mode"),
    (dict(jerk_plan_share=0.5), "enforce_steer_jerk"),
    (dict(stall_time=0.5), "a finite twist_correction_max"),
    (dict(icr_space="projective", exact_translation=True), "icr_space"),
    (dict(icr_space="projective", icr_saturation="norm"), "icr_space"),
])
def test_a_setting_without_effect_is_warned_about_naming_what_it_needs(kwargs, needs):
    name = next(iter(kwargs)) if "icr_space" not in kwargs else [k for k in kwargs if k != "icr_space"][0]
    with pytest.warns(FutureWarning, match=rf"{name} = .* has no effect without {needs}"):
        swmr.ControllerParams(**kwargs)


def test_the_presets_are_consistent(recwarn):
    swmr.ControllerParams()
    swmr.ControllerParams.robust()
    swmr.ControllerParams.robust(dt=0.002)
    assert not [w for w in recwarn if issubclass(w.category, FutureWarning)]


def test_the_markdown_table_has_one_cell_per_column():
    for row in schema_markdown().splitlines():
        assert row.replace("\\|", "").count("|") == 7, row
