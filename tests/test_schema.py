"""One parameter schema: every ControllerParams field declared once (swmr.core.params), and the C++
struct, its defaults, the generated header of ranges (tools/gen_param_ranges.py) and the
binding's field list checked against it (any drift fails here); swmr::validate's messages
compared with the Python's through the test bindings."""

import dataclasses
import importlib.util
import math
import os
import pathlib
import re
from types import SimpleNamespace

import pytest

import swmr
from swmr.core.params import CHOICES, PARAM_RANGES, SWITCHES, field_comment, schema, schema_markdown

ROOT = pathlib.Path(__file__).resolve().parents[1]
MODEL_HPP = ROOT / "cpp" / "include" / "swmr" / "model.hpp"
RANGES_HPP = ROOT / "cpp" / "include" / "swmr" / "param_ranges.hpp"
GENERATOR = ROOT / "tools" / "gen_param_ranges.py"
TEST_BINDINGS_INSTALL = 'pip install ".[test]" -C cmake.define.SWMR_TEST_BINDINGS=ON'


def generator():
    """tools/gen_param_ranges.py as a module."""
    spec = importlib.util.spec_from_file_location("gen_param_ranges", GENERATOR)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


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
        kind = ("limits" if r["name"] == "limits" else "range" if r["name"] in PARAM_RANGES
                else "choice" if r["name"] in CHOICES else "switch")
        assert (kind == "switch") == (r["name"] in SWITCHES)
        assert r["doc"] in field_comment(r["name"])
    assert schema_markdown().count("\n") == len(names) + 2


def test_the_cpp_struct_matches_the_schema():
    cpp = cpp_params_struct(MODEL_HPP.read_text())
    py = {f.name: f.default for f in dataclasses.fields(swmr.ControllerParams)}
    assert list(cpp) == list(py), set(cpp) ^ set(py)
    for name, default in py.items():
        if name == "limits":  # a list of limit objects: the default is the steer stops
            assert cpp[name] == "{std::make_shared<limits::SteerRange>()}", cpp[name]  # = {...}
            assert default == (swmr.core.limits.SteerRange(),)
            continue
        assert cpp_value(cpp[name]) == default, (name, cpp[name], default)


def macro_fields(text: str) -> list[str]:
    """The fields of SWMR_CONTROLLER_PARAMS_FIELDS in the generated header, in order."""
    block = re.search(r"#define SWMR_CONTROLLER_PARAMS_FIELDS\(FLOAT, SWITCH, CHOICE\)(.*)", text,
                      re.S).group(1)
    return re.findall(r"(?:FLOAT|SWITCH|CHOICE)\((\w+)", block)


def test_the_generated_header_is_what_the_schema_gives():
    """The committed cpp/include/swmr/param_ranges.hpp (the C++ ranges, choices and field
    list) is what tools/gen_param_ranges.py writes from the schema: after changing a field,
    run `python tools/gen_param_ranges.py`."""
    assert RANGES_HPP.read_text() == generator().render(), (
        "cpp/include/swmr/param_ranges.hpp is out of date: run python tools/gen_param_ranges.py")
    names = [f.name for f in dataclasses.fields(swmr.ControllerParams) if f.name != "limits"]
    assert macro_fields(RANGES_HPP.read_text()) == names  # the limits are converted on their own


def test_the_header_drift_check_catches_a_new_field(monkeypatch):
    gen = generator()
    params = importlib.import_module(swmr.ControllerParams.__module__)
    monkeypatch.setitem(params.PARAM_RANGES, "new_gain", (0.0, 1.0, "", False, False))
    assert RANGES_HPP.read_text() != gen.render()
    assert '{"new_gain", &ControllerParams::new_gain, 0.0, 1.0' in gen.render()
    monkeypatch.undo()
    assert RANGES_HPP.read_text() == gen.render()
    monkeypatch.setitem(params.PARAM_RANGES, "dt", (1e-3, 1.0, " s", False, False))
    assert RANGES_HPP.read_text() != gen.render()  # a changed range too


def test_the_choices_are_the_cpp_enumerations_in_order():
    text = MODEL_HPP.read_text()
    enums = {m.group(1): [v.strip() for v in m.group(2).split(",")]
             for m in re.finditer(r"enum class (\w+) \{([^}]*)\}", text)}
    types = {name: re.search(rf"\n\s*([\w:]+)\s+{name}\s*=", MODEL_HPP.read_text()).group(1)
             for name in CHOICES}
    for name, values in CHOICES.items():
        assert enums[types[name].rsplit("::", 1)[-1]] == list(values), name


@pytest.mark.skipif(swmr.core.native.disabled_at_install(),
                    reason="swmr was installed with SWMR_NATIVE=OFF: no compiled core")
def test_the_binding_lists_every_field():
    from swmr import _core  # a core that fails to import fails here (test_native names why)

    assert list(_core.CONTROLLER_PARAMS_FIELDS) == [f.name for f in dataclasses.fields(swmr.ControllerParams)]


def test_the_drift_check_catches_a_missing_field():
    text = MODEL_HPP.read_text()
    dropped = re.sub(r"\n\s*double stall_time = [^;]+;", "", text)
    assert "stall_time" not in cpp_params_struct(dropped)
    with pytest.raises(AssertionError):
        assert list(cpp_params_struct(dropped)) == [f.name for f in dataclasses.fields(swmr.ControllerParams)]
    changed = text.replace("double dt = 0.025;", "double dt = 0.02;")
    assert cpp_value(cpp_params_struct(changed)["dt"]) != swmr.ControllerParams().dt


@pytest.mark.parametrize("kwargs,needs", [
    (dict(odometry_reference_rates=True), "anchor"),
    (dict(reference_sync_time=2.0), "anchor"),
    (dict(settle_own_hip=True), "singular_mode"),
    (dict(stall_time=0.5), "a finite twist_correction_max"),
    (dict(icr_space="projective", translation="exact"), "icr_space"),
    (dict(icr_space="projective", icr_saturation="norm"), "icr_space"),
    (dict(limits=(swmr.core.limits.Grip(),)), "icr_space"),
])
def test_a_setting_without_effect_is_refused_naming_what_it_needs(kwargs, needs):
    name = next(iter(kwargs)) if "icr_space" not in kwargs else [k for k in kwargs if k != "icr_space"][0]
    with pytest.raises(swmr.ConfigError, match=rf"{name}( = .*|: a Grip limit) has no effect without {needs}"):
        swmr.ControllerParams(**kwargs)


def test_a_former_setting_names_what_replaced_it():
    with pytest.raises(swmr.UnknownFieldError, match=r"'enforce_drive_limits' is no longer a setting: use the DriveLimits\(\) limit"):
        swmr.ControllerParams.robust(enforce_drive_limits=True)
    with pytest.raises(swmr.ConfigError, match="'jerk_plan_share' is no longer a setting: use SteerJerk"):
        swmr.ControllerParams.from_dict({"jerk_plan_share": 0.5})
    with pytest.raises(swmr.ConfigError, match="use translation = \"exact\""):
        swmr.ControllerParams.from_dict({"exact_translation": True})


def test_the_presets_are_consistent(recwarn):
    swmr.ControllerParams()
    swmr.ControllerParams.robust()
    swmr.ControllerParams.robust(dt=0.002)
    assert not recwarn.list


def test_the_markdown_table_has_one_cell_per_column():
    for row in schema_markdown().splitlines():
        assert row.replace("\\|", "").count("|") == 7, row


# --- swmr::validate: the Python's checks and messages ---------------------------------------

try:
    from swmr import _core_testing
except ImportError:  # pragma: no cover - built only with SWMR_TEST_BINDINGS=ON
    _core_testing = None

needs_test_bindings = pytest.mark.skipif(
    _core_testing is None and os.environ.get("CI") != "true",
    reason=f"swmr._core_testing (the compiled core's test bindings) is not installed: {TEST_BINDINGS_INSTALL}")

_MODEL = dict(hip_positions=((0.24, 0.19), (0.24, -0.19), (-0.24, -0.19), (-0.24, 0.19)),
              steer_offset=0.045, wheel_radius=0.09, steer_rate_max=2.0, steer_accel_max=25.0)
_MODEL_DEFAULTS = dict(drive_rate_max=math.inf, drive_accel_max=math.inf, steer_jerk_max=math.inf,
                       steer_angle_min=-math.inf, steer_angle_max=math.inf, name="robot")


def _python_error(model_kw: dict, params_kw: dict) -> str:
    """What the Python says about these fields ("" when it accepts them)."""
    try:
        model = swmr.RobotModel(**{**_MODEL, **model_kw})
        params = swmr.ControllerParams(**params_kw)
        params.check_against(model)
    except swmr.ConfigError as exc:
        return str(exc)
    return ""


def _cpp_error(model_kw: dict, params_kw: dict) -> str:
    """swmr::validation_error on the same values (plain objects: no Python check first)."""
    model = SimpleNamespace(**{**_MODEL_DEFAULTS, **_MODEL, **model_kw})
    defaults = {f.name: f.default for f in dataclasses.fields(swmr.ControllerParams)}
    return _core_testing.validation_error(model, SimpleNamespace(**{**defaults, **params_kw}))


VALIDATION_CASES = [
    ({}, {}),
    ({}, dict(preset="robust")),
    (dict(hip_positions=((0, 0), (1, 0))), {}),
    (dict(hip_positions=((0.0, 0.0), (0.0, 0.0), (1.0, 1.0))), {}),
    (dict(hip_positions=((0.0, 0.0), (1.0, 0.0), (2.0, 0.0))), {}),
    (dict(hip_positions=((0.0, 0.0), (0.3, 1e-9), (0.6, 0.0))), {}),
    (dict(hip_positions=((0.0, 0.0), (1.0, 0.0), (2000.0, 1.0))), {}),
    (dict(hip_positions=((0.0, 0.0), (1.0, math.nan), (0.0, 1.0))), {}),
    (dict(steer_rate_max=math.nan), {}),
    (dict(steer_rate_max=-2.0), {}),
    (dict(steer_accel_max=0.0), {}),
    (dict(wheel_radius=math.inf), {}),
    (dict(drive_rate_max=-1.0), {}),
    (dict(drive_accel_max=0.0), {}),
    (dict(steer_jerk_max=1e-4), {}),
    (dict(steer_angle_min=-1.0, steer_angle_max=1.0), {}),
    (dict(steer_angle_min=0.5, steer_angle_max=4.0), {}),
    (dict(steer_angle_max=math.nan), {}),
    ({}, dict(dt=0.0)),
    ({}, dict(dt=-0.025)),
    ({}, dict(dt=math.nan)),
    ({}, dict(dt=0.8)),
    (dict(steer_rate_max=7.0), dict(dt=0.5)),
    ({}, dict(icr_gain=0.0)),
    ({}, dict(icr_eps=1e-16)),
    ({}, dict(parallel_threshold=math.pi / 2)),
    ({}, dict(singular_zone_radius=0.2)),
    ({}, dict(command_timeout=-math.inf)),
    ({}, dict(measurement_timeout=0.0)),
    ({}, dict(twist_correction_max=-0.5)),
    (dict(steer_angle_min=-3.0, steer_angle_max=3.0, steer_accel_max=0.001), dict(dt=0.0001)),
]


@needs_test_bindings
@pytest.mark.parametrize("model_kw,params_kw", VALIDATION_CASES)
def test_cpp_validate_says_what_the_python_says(model_kw, params_kw):
    params_kw_given, params_kw = params_kw, dict(params_kw)
    if params_kw.pop("preset", None) == "robust":
        params_kw = {f.name: getattr(swmr.ControllerParams.robust(), f.name)
                     for f in dataclasses.fields(swmr.ControllerParams)}
    want = _python_error(model_kw, params_kw)
    assert _cpp_error(model_kw, params_kw) == want
    accepted = VALIDATION_CASES.index((model_kw, params_kw_given)) < 2
    assert (want == "") == accepted, want


@needs_test_bindings
def test_every_range_is_refused_alike_at_both_ends():
    """Each numeric field just outside its range (and nan, -inf): the same message."""
    compared = 0
    for name, (lo, hi, _unit, lo_open, inf_ok) in PARAM_RANGES.items():
        below = lo if lo_open else math.nextafter(lo, -math.inf)
        bad = [below, math.nan, -math.inf] + ([] if inf_ok else [math.nextafter(hi, math.inf)])
        for x in bad:
            want = _python_error({}, {name: x})
            assert want and name in want
            assert _cpp_error({}, {name: x}) == want, (name, x)
            compared += 1
    assert compared > 3 * len(PARAM_RANGES)


@needs_test_bindings
def test_py_repr_is_pythons_repr():
    import random

    rng = random.Random(3)
    values = [0.0, -0.0, 1e16, 1e15, 1e-4, 1e-5, 123456789012345680.0, 5e-324, 1.7976931348623157e308,
              math.inf, -math.inf, math.nan, 0.1 + 0.2, 2.0 / 3.0]
    values += [rng.uniform(-1, 1) * 10.0 ** rng.randint(-30, 30) for _ in range(3000)]
    for x in values:
        assert _core_testing.py_repr(x) == repr(x), x


@pytest.mark.skipif(swmr.core.native.disabled_at_install(),
                    reason="swmr was installed with SWMR_NATIVE=OFF: no compiled core")
def test_the_compiled_controller_refuses_what_validate_refuses():
    """swmr._core.Controller's constructor throws swmr::InvalidArgument: a ValueError here,
    with the Python's message."""
    from swmr import _core

    model = SimpleNamespace(**{**_MODEL_DEFAULTS, **_MODEL, "hip_positions": ((0.0, 0.0), (1.0, 0.0))})
    with pytest.raises(ValueError) as err:
        _core.Controller(model, swmr.ControllerParams())
    assert str(err.value) == _python_error(dict(hip_positions=((0.0, 0.0), (1.0, 0.0))), {})
    params = SimpleNamespace(**{f.name: getattr(swmr.ControllerParams(), f.name)
                                for f in dataclasses.fields(swmr.ControllerParams)})
    params.dt = 0.0
    with pytest.raises(ValueError, match=r"ControllerParams\.dt = 0\.0 s: out of range"):
        _core.Controller(swmr.robots.mpo700(), params)


def test_a_misspelt_preset_override_names_the_nearest_field():
    for make in (swmr.ControllerParams.robust, swmr.ControllerParams.paper):
        with pytest.raises(swmr.UnknownFieldError, match="did you mean 'dt'") as e:
            make(dtt=0.01)
        assert isinstance(e.value, TypeError) and isinstance(e.value, swmr.ConfigError)


def test_the_translation_choice_is_one_field():
    """translation = saturated | exact | handover; the boolean pair it replaced is unknown."""
    for old in ("exact_translation", "translation_handover"):
        with pytest.raises(swmr.UnknownFieldError, match=f"'{old}' is no longer a setting"):
            swmr.ControllerParams.robust(**{old: True})
        with pytest.raises(swmr.ConfigError, match=f"'{old}' is no longer a setting"):
            swmr.ControllerParams.from_dict({old: True})
    with pytest.raises(swmr.ConfigError, match="translation"):
        swmr.ControllerParams(translation="straight")


def test_a_misspelt_choice_or_preset_gets_the_nearest_value(tmp_path):
    with pytest.raises(swmr.ConfigError, match="did you mean 'projective'"):
        swmr.ControllerParams(icr_space="projectiv")
    with pytest.raises(swmr.ConfigError, match="did you mean 'robust'"):
        swmr.ControllerParams.from_dict({"preset": "robst"})
    bad = tmp_path / "bad.toml"
    bad.write_text('preset = "robust"\n[[limits]]\nkind = "steer_rate_cap"\nrate_max = -0.5\n')
    from swmr.formats.io import load_params

    with pytest.raises(swmr.ConfigError, match=r"bad.toml: limits\[0\]: SteerRateCap.rate_max = -0.5 rad/s"):
        load_params(bad)
