"""Fuzzing of the control loop's boundary: whatever step() is fed, it does not raise, its
outputs are finite, and every steer command respects the rate and acceleration limits.

CI runs the short profile below; SWMR_FUZZ_EXAMPLES=N raises the number of sequences.
"""

import dataclasses
import sys
import math
import os
import re

import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st

import swmr
from conftest import ROBOTS
from fuzzkit import FAULTS, corrupt, wide_sequence

EXAMPLES = int(os.environ.get("SWMR_FUZZ_EXAMPLES", "150"))
TOL = 1e-9

weird = st.floats(allow_nan=True, allow_infinity=True)
big = st.sampled_from([0.0, 1e-300, 1e-10, 1.0, -1.0, 1e12, -1e12, 1e300, -1e300, math.nan, math.inf])
component = st.one_of(st.floats(-2, 2), big, weird)
commands = st.one_of(
    st.tuples(component, component, component),
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)),
    st.none(),
    st.lists(st.floats(-1, 1), min_size=0, max_size=5),
    st.sampled_from(["abc", 3.0, b"xyz", (1, 2, "x")]),
)
faults = st.sampled_from(FAULTS + ["wild"])
# Any double at all, subnormals to the largest finite, +-0, +-inf and nan.
any_double = st.one_of(st.floats(allow_subnormal=True), st.sampled_from(
    [5e-324, -5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, -1.7976931348623157e308,
     1e100, -1e100, 1.0000000000000002e100, 1e155, -0.0]))
derivatives = st.one_of(st.none(), st.tuples(any_double, any_double, any_double), commands)


def wild(data, js, n):
    """A measurement whose entries are replaced, each with some probability, by any double."""
    def field(values):
        return [data.draw(any_double) if data.draw(st.integers(0, 3)) == 0 else v for v in values]
    return swmr.JointState(field(js.steer_angles), field(js.steer_rates), field(js.drive_rates))


def with_every_limit(data, model: swmr.RobotModel) -> swmr.RobotModel:
    """``model`` with drawn drive-rate/acceleration limits, steer jerk limit and steer stops
    (inf among them: none), for the robust configuration to enforce."""
    return dataclasses.replace(
        model,
        drive_rate_max=data.draw(st.floats(1.0, 50.0)),
        drive_accel_max=data.draw(st.floats(5.0, 200.0)),
        steer_jerk_max=data.draw(st.sampled_from([math.inf, 40.0 * model.steer_accel_max])),
        steer_angle_min=-data.draw(st.sampled_from([math.inf, math.pi, 1.5 * math.pi])),
        steer_angle_max=data.draw(st.sampled_from([math.inf, math.pi, 1.5 * math.pi])),
    )


@st.composite
def robots(draw):
    if draw(st.booleans()):
        return ROBOTS[draw(st.sampled_from(sorted(ROBOTS)))]()
    n = draw(st.integers(3, 7))
    hips = [(draw(st.floats(-1, 1)), draw(st.floats(-1, 1))) for _ in range(n)]
    assume(min(math.dist(p, q) for i, p in enumerate(hips) for q in hips[i + 1:]) > 0.05)
    try:
        return swmr.RobotModel(
            hip_positions=hips, steer_offset=draw(st.floats(0, 0.1)), wheel_radius=draw(st.floats(0.02, 0.3)),
            steer_rate_max=draw(st.floats(0.3, 6.0)), steer_accel_max=draw(st.floats(1.0, 60.0)),
        )
    except swmr.ConfigError:
        assume(False)


@settings(max_examples=EXAMPLES, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(data=st.data())
def test_step_never_raises_never_nan_never_exceeds_limits(data):
    model = data.draw(robots())
    plant_kind = data.draw(st.sampled_from(["ideal", "lag"]))
    timeout = data.draw(st.sampled_from([0.05, 0.5, 5.0]))
    if data.draw(st.booleans()):
        params = swmr.ControllerParams(command_timeout=timeout)
    else:  # the robust preset, with every limit of the model enforced
        params = swmr.ControllerParams.robust(command_timeout=timeout)
        model = with_every_limit(data, model)
    ctrl = swmr.Controller(model, params)
    ctrl.reset()
    plant = swmr.IdealPlant() if plant_kind == "ideal" else swmr.SteerLagPlant(0.05)
    n = model.num_wheels
    js = plant.reset(model, [0.0] * n)
    prev_js = js
    prev_rates = [0.0] * n
    prev_accels = [0.0] * n
    prev_drives = [0.0] * n
    robust = swmr.core.limits.DriveLimits() in params.limits
    steps = data.draw(st.integers(1, 80))
    cmd, acc = (0.1, 0.0, 0.0), None
    for _ in range(steps):
        if data.draw(st.integers(0, 4)) == 0:  # piecewise constant, with jumps
            cmd = data.draw(st.one_of(commands, st.tuples(any_double, any_double, any_double)))
            acc = data.draw(derivatives)
        kind = data.draw(faults)
        if kind == "wild":
            meas = wild(data, js, n)
        else:
            meas = corrupt(kind, js, prev_js, n, lambda: data.draw(st.floats(-10, 10)))
        out = ctrl.step(cmd, acc, meas)
        values = out.steer_rates + out.drive_rates + out.steer_angles + out.twist + out.icr_ref + out.icr_next
        assert all(math.isfinite(v) for v in values), out
        assert len(out.steer_rates) == n and len(out.drive_rates) == n
        accels = []
        for r, p, a0 in zip(out.steer_rates, prev_rates, prev_accels):
            assert abs(r) <= model.steer_rate_max + TOL
            a = (r - p) / params.dt
            assert abs(a) <= model.steer_accel_max + TOL
            if robust:
                assert abs(a - a0) / params.dt <= model.steer_jerk_max * (1 + 1e-9) + 1e-6
            accels.append(a)
        if robust:
            for b in out.steer_angles:
                assert model.steer_angle_min - TOL <= b <= model.steer_angle_max + TOL
            for d, p in zip(out.drive_rates, prev_drives):
                assert abs(d) <= model.drive_rate_max + TOL
                assert abs(d - p) / params.dt <= model.drive_accel_max * (1 + 1e-12) + TOL
        prev_rates, prev_accels, prev_drives = out.steer_rates, accels, out.drive_rates
        prev_js = js
        js = plant.step(out.steer_rates, out.drive_rates, params.dt)


def _edges(lo, hi, lo_open, inf_ok):
    low = math.nextafter(lo, math.inf) if lo_open else lo
    return [low, math.inf if inf_ok else hi] + ([hi] if inf_ok and hi != math.inf else [])


def _param_edges(name, spec):
    if name == "parallel_threshold":  # (0, pi/2): open at both ends
        return [math.nextafter(0.0, 1.0), math.nextafter(0.5 * math.pi, 0.0)]
    return _edges(*spec[:2], *spec[3:])


def _edge_cases():
    from swmr.core.model import MODEL_RANGES
    from swmr.core.params import PARAM_RANGES

    for name, spec in sorted(PARAM_RANGES.items()):
        for value in _param_edges(name, spec):
            yield "params", name, value
    for name, spec in sorted(MODEL_RANGES.items()):
        for value in _edges(*spec[:2], *spec[3:]):
            yield "model", name, value
    for value in (-1e3, 1e3):
        yield "model", "hip_positions", value
    from swmr.core.limits import Limit

    for kind, cls in sorted(Limit.KINDS.items()):  # each limit's own parameters
        for f in dataclasses.fields(cls):
            m = f.metadata
            high = m["high"] if m["inf_ok"] or m["high"] != math.inf else sys.float_info.max
            for value in _edges(m["low"], high, m["low_open"], m["inf_ok"]):
                yield "limit", f"{kind}.{f.name}", value


def _fuzzed_run(model, params, seed, steps):
    """``steps`` steps of commands, derivatives and measurements drawn from the whole double
    range (and plausible values), checking the step's promises."""
    import random
    import struct

    rng = random.Random(seed)

    def anything():
        r = rng.random()
        if r < 0.15:
            while True:  # uniform over the bit patterns of finite doubles
                x = struct.unpack("<d", struct.pack("<Q", rng.getrandbits(64)))[0]
                if math.isfinite(x):
                    return x
        if r < 0.25:
            return rng.choice([5e-324, 1.7976931348623157e308, -1.7976931348623157e308, 1e100,
                               math.nan, math.inf, -0.0])
        return rng.uniform(-2.0, 2.0)

    ctrl = swmr.Controller(model, params)
    ctrl.reset()
    n = model.num_wheels
    cmd, acc = (0.2, 0.0, 0.3), (0.0, 0.0, 0.0)
    prev = [0.0] * n
    for k in range(steps):
        if rng.random() < 0.1:
            cmd = tuple(anything() for _ in range(3))
            acc = tuple(anything() for _ in range(3)) if rng.random() < 0.5 else None
        s = ctrl.state
        meas = None
        if rng.random() < 0.3:
            meas = swmr.JointState(
                [b + (anything() if rng.random() < 0.1 else 0.0) for b in s.steer_angles],
                [anything() if rng.random() < 0.1 else r for r in s.steer_rates],
                [anything() if rng.random() < 0.1 else d for d in s.drive_rates])
        out = ctrl.step(cmd, acc, meas)
        values = out.steer_rates + out.drive_rates + out.steer_angles + out.twist + out.icr_ref + out.icr_next
        assert all(math.isfinite(v) for v in values), (k, out)
        for r, p in zip(out.steer_rates, prev):
            assert abs(r) <= model.steer_rate_max * (1 + 1e-12) + TOL
            assert abs(r - p) <= (model.steer_accel_max * params.dt) * (1 + 1e-9) + TOL
        prev = out.steer_rates


def _companions(name, value, base):
    """The fields a setting needs to have an effect (validation refuses it alone)."""
    if base == "robust":
        return {"stall_time": math.inf} if name == "twist_correction_max" and value == math.inf else {}
    return {"reference_sync_time": {"anchor": "reference"},
            "stall_time": {"twist_correction_max": 0.2},
            "grip.accel_max": {"icr_space": "projective"}}.get(name, {})


def test_a_setting_alone_is_refused_where_it_needs_a_companion():
    for name, value, base in (("stall_time", 1.0, "paper"), ("twist_correction_max", math.inf, "robust"),
                              ("reference_sync_time", 1.0, "paper")):
        make = swmr.ControllerParams.robust if base == "robust" else swmr.ControllerParams
        with pytest.raises(swmr.ConfigError, match="has no effect without"):
            make(**{name: value})
        make(**{name: value}, **_companions(name, value, base))


@pytest.mark.parametrize("owner, name, value", list(_edge_cases()))
def test_every_validated_edge_runs_1000_fuzzed_steps(owner, name, value):
    """Each numeric field of ControllerParams and RobotModel at either end of its validated
    range (the others at their defaults; the robust configuration, every limit of the model
    enforced): 1,000 steps of whole-range inputs without an exception, a non-finite output or
    a steer limit exceeded. A combination that validation rejects (a cross-field check such as
    ``check_against``) is not run: validation must then say why."""
    stops = dict(steer_angle_min=-math.pi, steer_angle_max=math.pi)
    ran = 0
    for base in (dataclasses.replace(swmr.robots.mpo700(), **stops), swmr.robots.mpo700()):
        params_kw, model = {}, base
        if owner == "params":
            params_kw[name] = value
        elif owner == "limit":  # robust()'s limits with this one at the edge, added or replaced
            from swmr.core.limits import Limit

            kind, field = name.split(".")
            edge = Limit.KINDS[kind](**{field: value})
            robust = swmr.ControllerParams.robust().limits
            params_kw["limits"] = tuple(edge if lim.kind == kind else lim for lim in robust) + (
                () if any(lim.kind == kind for lim in robust) else (edge,))
        elif name == "hip_positions":
            model = dataclasses.replace(base, hip_positions=[(value, 0.5), (0.0, value), (-0.5, -0.5), (0.5, -0.5)])
        else:
            model = dataclasses.replace(base, **{name: value})
        params = swmr.ControllerParams.robust(**params_kw, **_companions(name, value, "robust"))
        try:
            params.check_against(model)
        except swmr.ConfigError as exc:  # a cross-field check: it must say which and why
            assert re.search(r"(dt|singular_zone_radius) = .*(valid range|at most)", str(exc)), exc
            continue
        _fuzzed_run(model, params, 7, 1000)
        _fuzzed_run(model, swmr.ControllerParams(**params_kw, **_companions(name, value, "paper")),
                    1, 300)
        ran += 1
    if name in ("dt", "singular_zone_radius", "steer_rate_max") and value > 0.5:
        return  # the large end of these is only valid for other robots (check_against)
    assert ran, "the edge is rejected for both robots"


WIDE_SEQUENCES = int(os.environ.get("SWMR_FUZZ_WIDE", "30"))


def test_wide_profile_every_field_every_limit_both_backends():
    """tools/fuzz_long.py's wide profile, short: random robots of 3-12 wheels, every model and
    parameter field drawn across its validated range (edges, inf where allowed, stops down to
    a pi-wide range, every anchor, choice and switch), whole-double-range commands and
    measurements, wheels reset or measured beyond their stops, ideal and lagging plants; the
    Python step and the compiled core in lock step. No raise, no non-finite output, no
    native/Python difference, no step over a limit the parameters enforce."""
    import random
    from collections import Counter

    backends = ("python", "native") if swmr.core.native.available() else ("python",)
    counts: Counter = Counter()
    found: list = []
    for k in range(WIDE_SEQUENCES):
        wide_sequence(random.Random(f"test-{k}"), counts, backends=backends, steps=(20, 200),
                      violations=found)
    assert counts["steps"] > 50 * WIDE_SEQUENCES
    assert counts["STEER_BEYOND_STOP"] > 0 and counts["STEER_UNWINDING"] > 0  # the rare paths ran
    assert found == [], found[:3]
    assert counts["raises"] == counts["non_finite"] == counts["mismatches"] == counts["violations"] == 0
