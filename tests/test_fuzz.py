"""Fuzzing of the control loop's boundary: whatever step() is fed, it does not raise, its
outputs are finite, and every steer command respects the rate and acceleration limits.

CI runs the short profile below; SWMR_FUZZ_EXAMPLES=N raises the number of sequences.
"""

import dataclasses
import math
import os

from hypothesis import HealthCheck, assume, given, settings, strategies as st

import swmr
from conftest import ROBOTS
from fuzzkit import FAULTS, corrupt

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
faults = st.sampled_from(FAULTS)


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
        model = dataclasses.replace(
            model,
            drive_rate_max=data.draw(st.floats(1.0, 50.0)),
            drive_accel_max=data.draw(st.floats(5.0, 200.0)),
            steer_jerk_max=data.draw(st.sampled_from([math.inf, 40.0 * model.steer_accel_max])),
            steer_angle_min=-data.draw(st.sampled_from([math.inf, math.pi, 1.5 * math.pi])),
            steer_angle_max=data.draw(st.sampled_from([math.inf, math.pi, 1.5 * math.pi])),
        )
    ctrl = swmr.Controller(model, params)
    ctrl.reset()
    plant = swmr.IdealPlant() if plant_kind == "ideal" else swmr.SteerLagPlant(0.05)
    n = model.num_wheels
    js = plant.reset(model, [0.0] * n)
    prev_js = js
    prev_rates = [0.0] * n
    prev_accels = [0.0] * n
    prev_drives = [0.0] * n
    robust = params.enforce_drive_limits
    steps = data.draw(st.integers(1, 80))
    cmd = (0.1, 0.0, 0.0)
    for _ in range(steps):
        if data.draw(st.integers(0, 4)) == 0:  # piecewise constant, with jumps
            cmd = data.draw(commands)
        meas = corrupt(data.draw(faults), js, prev_js, n, lambda: data.draw(st.floats(-10, 10)))
        out = ctrl.step(cmd, None, meas)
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
