"""swmr.simulation.sensors: the sensor model, the sensed plant, simulate(sensors=), the --sensors option."""

import dataclasses
import importlib.util
import json
import math
import pathlib
import statistics

import numpy as np
import pytest

import swmr
from swmr.front.cli import main
from swmr.simulation.sensors import (
    SENSOR_PRESETS,
    SensedPlant,
    SensorModel,
    load_sensors,
    resolve_sensors,
)

DT = 0.025
N = 4
Q = 2 * math.pi / 4096


def _drive(sensors, steer_rates=(0.0,) * N, drive_rates=(0.0,) * N, steps=200, angles=(0.0,) * N,
           plant=None):
    """(measurements, true states) of ``steps`` periods of constant commands."""
    model = swmr.robots.mpo700()
    sp = SensedPlant(plant or swmr.IdealPlant(), sensors)
    meas, truth = [sp.reset(model, angles)], [sp.true_state]
    for _ in range(steps):
        meas.append(sp.step(steer_rates, drive_rates, DT))
        truth.append(sp.true_state)
    return meas, truth


# ----- the model: presets, validation ---------------------------------------------------------
def test_presets_are_what_the_docs_say():
    assert SensorModel.ideal() == SensorModel() and SensorModel.ideal().is_ideal
    r = SensorModel.realistic()
    assert (r.steer_counts_per_rev, r.steer_rate_source, r.drive_rate_source, r.delay_periods) == (
        4096, "differenced", "measured", 1)
    assert r.steer_angle_noise == pytest.approx(math.radians(0.1))
    assert (r.drive_rate_noise_share, r.drive_rate_noise) == (0.02, 0.05)
    assert not r.is_ideal
    assert SENSOR_PRESETS == ("ideal", "realistic")
    assert SensorModel.preset("realistic", seed=3) == dataclasses.replace(r, seed=3)
    # A dead drive encoder on the realistic preset: no drive noise left to refuse.
    assert SensorModel.realistic(drive_rate_source="zero").drive_rate_noise == 0.0


@pytest.mark.parametrize("field, value, match", [
    ("steer_counts_per_rev", -1, r"steer_counts_per_rev = -1: out of range \(valid range: \[0, 4294967296\] 1/rev\)"),
    ("steer_counts_per_rev", 4096.0, "steer_counts_per_rev = 4096.0: expected an integer"),
    ("delay_periods", True, "delay_periods = True: expected an integer"),
    ("steer_angle_noise", math.nan, r"steer_angle_noise = nan: out of range \(valid range: \[0, 1\] rad\)"),
    ("steer_angle_noise", "0.1", "steer_angle_noise = '0.1': expected a real number"),
    ("dropout_probability", 1.0, r"dropout_probability = 1.0: out of range \(valid range: \[0, 1\)\)"),
    ("steer_rate_source", "bogus", "steer_rate_source = 'bogus': expected one of 'measured', 'differenced', 'absent'"),
    ("drive_rate_source", "none", "drive_rate_source = 'none': expected one of"),
])
def test_every_field_is_validated_and_the_error_names_it(field, value, match):
    with pytest.raises(swmr.ConfigError, match=match):
        SensorModel(**{field: value})


def test_a_setting_that_needs_another_is_refused_without_it():
    with pytest.raises(swmr.ConfigError, match="steer_rate_noise = 0.1 rad/s applies to measured"):
        SensorModel(steer_rate_source="differenced", steer_rate_noise=0.1)
    with pytest.raises(swmr.ConfigError, match="drive_counts_per_rev = 1024 applies to differenced"):
        SensorModel(drive_counts_per_rev=1024)
    with pytest.raises(swmr.ConfigError, match="drive_rate_source = 'absent'"):
        SensorModel(drive_rate_source="absent", drive_rate_noise=0.1)
    with pytest.raises(swmr.ConfigError, match="dropout_form = 'missing' needs dropout_probability > 0"):
        SensorModel(dropout_form="missing")
    with pytest.raises(swmr.UnknownFieldError, match="did you mean 'delay_periods'"):
        SensorModel.realistic(delay_period=2)


# ----- what the sensors deliver ---------------------------------------------------------------
def test_steer_angles_are_quantized_to_the_encoder_grid():
    meas, truth = _drive(SensorModel(steer_counts_per_rev=4096), steer_rates=(0.3, -0.2, 0.01, 1.0), steps=50,
                         angles=(0.1234, -2.0, 3.3, 0.0))
    for m, t in zip(meas, truth):
        for a, b in zip(m.steer_angles, t.steer_angles):
            assert abs(a / Q - round(a / Q)) < 1e-9  # on the grid
            assert abs(a - b) <= Q / 2 + 1e-12  # the nearest count
        assert m.steer_rates == t.steer_rates and m.drive_rates == t.drive_rates


def test_noise_has_the_configured_statistics():
    s = SensorModel(steer_angle_noise=0.01, drive_rate_noise_share=0.02, drive_rate_noise=0.05,
                    steer_rate_noise=0.2)
    meas, truth = _drive(s, drive_rates=(10.0,) * N, steps=1000)
    errs = [m.steer_angles[i] - t.steer_angles[i] for m, t in zip(meas[1:], truth[1:]) for i in range(N)]
    assert abs(statistics.fmean(errs)) < 4 * 0.01 / math.sqrt(len(errs))
    assert statistics.pstdev(errs) == pytest.approx(0.01, rel=0.05)
    rates = [m.steer_rates[i] for m in meas[1:] for i in range(N)]
    assert statistics.pstdev(rates) == pytest.approx(0.2, rel=0.05)
    drives = [m.drive_rates[i] for m in meas[1:] for i in range(N)]
    assert statistics.fmean(drives) == pytest.approx(10.0, abs=4 * 0.21 / math.sqrt(len(drives)))
    assert statistics.pstdev(drives) == pytest.approx(math.hypot(0.02 * 10.0, 0.05), rel=0.05)


def test_rates_differenced_from_positions():
    # No noise, no quantization: the differenced steer rate is the ideal plant's rate.
    meas, truth = _drive(SensorModel(steer_rate_source="differenced"), steer_rates=(0.5, -0.25, 0.0, 1.0),
                         steps=20)
    for m in meas[1:]:
        assert m.steer_rates == pytest.approx((0.5, -0.25, 0.0, 1.0), abs=1e-9)
    # Quantized drive positions: each speed is a whole number of counts per period, and the
    # counts add up to the travel.
    counts = 1024
    q = 2 * math.pi / counts
    meas, _ = _drive(SensorModel(drive_rate_source="differenced", drive_counts_per_rev=counts),
                     drive_rates=(3.0, -1.0, 0.01, 0.0), steps=200)
    for m in meas[1:]:
        for w in m.drive_rates:
            assert abs(w * DT / q - round(w * DT / q)) < 1e-6
    travel = [sum(m.drive_rates[i] for m in meas[1:]) * DT for i in range(N)]
    assert travel == pytest.approx([3.0 * 200 * DT, -1.0 * 200 * DT, 0.01 * 200 * DT, 0.0], abs=q)
    assert any(w != 0.01 for m in meas[1:] for w in m.drive_rates[2:3])  # quantization shows


def test_dead_drive_encoders_read_zero_and_absent_fields_are_empty():
    meas, _ = _drive(SensorModel(drive_rate_source="zero"), drive_rates=(5.0,) * N, steps=5)
    assert all(m.drive_rates == (0.0,) * N for m in meas)
    meas, _ = _drive(SensorModel(steer_rate_source="absent", drive_rate_source="absent"), steps=5)
    assert all(m.steer_rates == () and m.drive_rates == () and len(m.steer_angles) == N for m in meas)


def test_delay_of_whole_periods():
    meas, truth = _drive(SensorModel(delay_periods=2), steer_rates=(0.4, 0.3, 0.2, 0.1), steps=10)
    assert meas[0].steer_angles == truth[0].steer_angles
    assert meas[1].steer_angles == truth[0].steer_angles  # the state at reset, until 2 periods old
    for k in range(2, len(meas)):
        assert meas[k].steer_angles == truth[k - 2].steer_angles
        assert meas[k].steer_rates == truth[k - 2].steer_rates


def test_dropouts_stale_or_missing():
    meas, _ = _drive(SensorModel(dropout_probability=0.3, seed=5), steer_rates=(0.1,) * N, steps=2000)
    repeats = sum(meas[k] is meas[k - 1] for k in range(1, len(meas)))
    assert 0.25 * 2000 < repeats < 0.35 * 2000
    meas, _ = _drive(SensorModel(dropout_probability=0.3, dropout_form="missing", seed=5),
                     steer_rates=(0.1,) * N, steps=2000)
    missing = sum(m is None for m in meas)
    assert 0.25 * 2000 < missing < 0.35 * 2000
    # The controller takes a missing sample (None) as "no measurement": no fault, no exception.
    model = swmr.robots.mpo700()
    ctrl = swmr.Controller(model, swmr.ControllerParams.robust())
    ctrl.reset()
    out = ctrl.step((0.2, 0.0, 0.0), (0.0, 0.0, 0.0), None)
    assert not out.status & swmr.Status.MEASUREMENT_FAULT


def test_deterministic_per_seed():
    s = SensorModel.realistic(dropout_probability=0.1, seed=11)
    a, _ = _drive(s, drive_rates=(2.0,) * N, steer_rates=(0.2,) * N, steps=100)
    b, _ = _drive(s, drive_rates=(2.0,) * N, steer_rates=(0.2,) * N, steps=100)
    c, _ = _drive(dataclasses.replace(s, seed=12), drive_rates=(2.0,) * N, steer_rates=(0.2,) * N, steps=100)
    assert a == b
    assert a != c
    # A SensedPlant restarts its noise at every reset.
    model = swmr.robots.mpo700()
    sp = SensedPlant(swmr.IdealPlant(), s)
    first = [sp.reset(model, (0.0,) * N)] + [sp.step((0.2,) * N, (2.0,) * N, DT) for _ in range(100)]
    again = [sp.reset(model, (0.0,) * N)] + [sp.step((0.2,) * N, (2.0,) * N, DT) for _ in range(100)]
    assert first == again == a


def test_ideal_sensors_are_the_run_without_sensors_bit_for_bit():
    model = swmr.robots.mpo700()
    sp = SensedPlant(swmr.SteerLagPlant(0.05), SensorModel.ideal())
    assert sp.reset(model, (0.0,) * N) is sp.true_state
    assert sp.step((0.5,) * N, (1.0,) * N, DT) is sp.true_state
    traj = swmr.RandomCommands(model, duration=5.0, seed=3)
    params = swmr.ControllerParams.robust()
    plain = swmr.simulate(model, traj, params=params, plant="lag")
    ideal = swmr.simulate(model, traj, params=params, plant="lag", sensors=SensorModel.ideal())
    assert plain.meta == ideal.meta
    for k in plain.data:
        assert np.array_equal(plain.data[k], ideal.data[k]), k


def test_simulate_with_sensors_logs_what_the_controller_was_fed():
    model = swmr.robots.mpo700()
    traj = swmr.RandomCommands(model, duration=3.0, seed=1)
    s = SensorModel.realistic(steer_rate_source="absent", dropout_probability=0.2, dropout_form="missing")
    log = swmr.simulate(model, traj, params=swmr.ControllerParams.robust(), plant="ideal", sensors=s)
    angles = log["steer_angles_meas"]
    assert np.isnan(log["steer_rates_meas"]).all()  # absent
    missing = np.isnan(angles).all(axis=1)
    assert 0.1 < missing.mean() < 0.3  # the missing samples
    on_grid = angles[~missing] / Q
    assert np.allclose(on_grid, np.round(on_grid), atol=1e-9)
    assert log.meta["plant"]["sensors"] == s.to_dict()
    # The pose integrates the true joints: the same command path without sensors is close to it.
    plain = swmr.simulate(model, traj, params=swmr.ControllerParams.robust(), plant="ideal")
    assert np.abs(log["pose_odom"][-1] - plain["pose_odom"][-1]).max() < 0.2
    with pytest.raises(swmr.ConfigError, match="sensors = 'realistic': expected a SensorModel"):
        swmr.simulate(model, traj, sensors="realistic")


def _stops_on_position_only(sensors):
    model = swmr.robots.mpo700()
    params = swmr.ControllerParams.robust()
    ctrl = swmr.Controller(model, params)
    sp = SensedPlant(swmr.IdealPlant(), sensors)
    meas = sp.reset(model, (0.0,) * N)
    ctrl.reset()
    faults = 0
    for k in range(240):
        out = ctrl.step((0.3, 0.0, 0.0) if k < 120 else (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), meas)
        faults += bool(out.status & (swmr.Status.MEASUREMENT_FAULT | swmr.Status.MEASUREMENT_TIMEOUT))
        meas = sp.step(out.steer_rates, out.drive_rates, params.dt)
        if k == 119:
            moving = max(abs(p) for p in out.drive_rates)
    return faults, moving, max(abs(p) for p in out.drive_rates)


# Position-only hardware (a JointState with empty steer_rates / drive_rates) is a supported
# input: the step uses its own commanded rates there.
@pytest.mark.parametrize("sensors", [
    SensorModel(steer_rate_source="absent"),
    SensorModel(drive_rate_source="absent"),
    SensorModel(steer_rate_source="absent", drive_rate_source="absent"),
], ids=["no steer rates", "no drive speeds", "positions only"])
def test_position_only_measurements_drive_and_stop(sensors):
    faults, moving, final = _stops_on_position_only(sensors)
    assert faults == 0
    assert moving * swmr.robots.mpo700().wheel_radius > 0.25  # it drove
    assert final == 0.0  # and stopped


# ----- TOML -----------------------------------------------------------------------------------
def test_toml_round_trip(tmp_path):
    s = SensorModel.realistic(dropout_probability=0.05, dropout_form="missing", seed=9)
    path = tmp_path / "s.toml"
    path.write_text(s.to_toml(header="test"))
    assert load_sensors(path) == s
    assert "[rad] Gaussian noise on the steer angles" in path.read_text()
    # A [sensors] table next to others, top-level fields, a preset as the base.
    (tmp_path / "t.toml").write_text('[robot]\nname = "x"\n[sensors]\npreset = "realistic"\ndelay_periods = 2\n')
    assert load_sensors(tmp_path / "t.toml") == SensorModel.realistic(delay_periods=2)
    (tmp_path / "u.toml").write_text("steer_counts_per_rev = 1024\n")
    assert load_sensors(tmp_path / "u.toml") == SensorModel(steer_counts_per_rev=1024)
    assert resolve_sensors(str(tmp_path / "u.toml")) == SensorModel(steer_counts_per_rev=1024)
    assert resolve_sensors("realistic") == SensorModel.realistic() and resolve_sensors(None).is_ideal


def test_toml_errors_name_the_key_and_the_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[sensors]\nsteer_count_per_rev = 4096\n")
    with pytest.raises(swmr.ConfigError, match=r"bad.toml: unknown key 'steer_count_per_rev'; did you mean 'steer_counts_per_rev'\?"):
        load_sensors(bad)
    bad.write_text('[sensors]\npreset = "perfect"\n')
    with pytest.raises(swmr.ConfigError, match="preset = 'perfect': expected one of 'ideal', 'realistic'"):
        load_sensors(bad)
    bad.write_text("[sensors]\ndelay_periods = 1.5\n")
    with pytest.raises(swmr.ConfigError, match="delay_periods = 1.5: expected an integer"):
        load_sensors(bad)
    bad.write_text("sensors = 3\n")
    with pytest.raises(swmr.ConfigError, match="'sensors' must be a table"):
        load_sensors(bad)
    with pytest.raises(swmr.ConfigError, match="cannot read sensor file"):
        load_sensors(tmp_path / "nosuch.toml")
    with pytest.raises(swmr.ConfigError, match="expected 'ideal' or 'realistic' or a TOML file"):
        resolve_sensors("noisy")


# ----- the command line, compare, sweep -------------------------------------------------------
def test_cli_sensors_good_and_bad_values(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["simulate", "--sensors", "realistic", "--duration", "1", "--no-plots", "-q", "--out", str(out)]) == 0
    assert load_sensors(out / "sensors.toml") == SensorModel.realistic()
    meta = json.loads((out / "log.meta.json").read_text())
    assert meta["plant"]["sensors"]["steer_counts_per_rev"] == 4096
    plain = tmp_path / "p"
    assert main(["simulate", "--duration", "1", "--no-plots", "-q", "--out", str(plain)]) == 0
    assert not (plain / "sensors.toml").exists()  # ideal: the run of before, the same files
    capsys.readouterr()
    assert main(["benchmark", "--sensors", "noisy", "--no-plots", "--out", str(tmp_path / "b")]) == 1
    err = capsys.readouterr().err
    assert "--sensors 'noisy': expected one of 'ideal', 'realistic' or a TOML file" in err
    (tmp_path / "s.toml").write_text("[sensors]\ndelay_period = 1\n")
    assert main(["compare", "--sensors", f"ideal,{tmp_path / 's.toml'}", "--no-plots", "--out", str(tmp_path / "c")]) == 1
    assert "did you mean 'delay_periods'" in capsys.readouterr().err
    assert main(["sweep", str(tmp_path / "s.toml"), "--sensors", "noisy"]) == 1
    assert "--sensors 'noisy'" in capsys.readouterr().err


def test_compare_has_a_sensors_column(tmp_path):
    from swmr.front.compare import compare, compare_periods, format_period_table, format_table

    model = swmr.robots.mpo700()
    sensors = {"ideal": SensorModel(), "realistic": SensorModel.realistic()}
    rows = compare(model, {"robust": swmr.ControllerParams.robust()}, plants=["ideal"], scenarios=["stress"],
                   stress_steps=40, sensors=sensors)
    assert [r["sensors"] for r in rows] == ["ideal", "realistic"]
    table = format_table(rows)
    assert "stress / ideal\n" in table and "stress / ideal / sensors realistic" in table
    rows = compare_periods(model, {"robust": swmr.ControllerParams.robust()}, [0.025], plants=["ideal"],
                           sensors=sensors)
    assert [r["sensors"] for r in rows] == ["ideal", "realistic"]
    assert "| robust | ideal | realistic | 25 |" in format_period_table(rows)
    assert "sensors" not in format_period_table(rows[:1])  # all ideal: the table of before


def test_sweep_runs_sensor_models(tmp_path):
    from swmr.front.sweep import expand, run_task, validate_spec

    (tmp_path / "noisy.toml").write_text('preset = "realistic"\nseed = 4\n')
    spec = validate_spec({"scenarios": ["stress"], "stress_steps": 40, "configs": ["robust"],
                          "sensors": ["ideal", "noisy.toml"]}, base=tmp_path)
    tasks = expand(spec)
    assert [t["sensors"] for t in tasks] == ["ideal", "noisy"]
    rows = [run_task(t) for t in tasks]
    assert [r["sensors"] for r in rows] == ["ideal", "noisy"]
    assert "sensors" not in run_task(expand(validate_spec({"scenarios": ["stress"], "stress_steps": 40}))[0])
    with pytest.raises(swmr.ConfigError, match="sensors entry 'noisy'"):
        validate_spec({"sensors": ["noisy"]})


# ----- the safety benchmark's measurements ----------------------------------------------------
def _safety():
    path = pathlib.Path(__file__).parent.parent / "benchmarks" / "safety.py"
    spec = importlib.util.spec_from_file_location("_swmr_safety", path)
    mod = importlib.util.module_from_spec(spec)
    import sys

    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def test_safety_measurements_tell_a_stop_from_a_slow_one():
    s = _safety()
    model = swmr.robots.mpo700()  # drive_accel_max 30 rad/s^2
    dt = 0.02
    fast, slow = s.Trace(dt), s.Trace(dt)
    for k in range(300):
        t = k * dt
        # 9 rad/s, then braking at the drive limit (0.6 rad/s per period): 15 periods
        w = 9.0 if t < 3.0 - 1e-9 else max(0.0, 9.0 - 30.0 * (t - 3.0 + dt))
        fast.drive_rates.append((w,) * N)
        slow.drive_rates.append((9.0 if t < 3.0 - 1e-9 else 9.0 * math.exp(-4.0 * (t - 3.0)),) * N)
        for tr in (fast, slow):  # the wheels not steering: their rolling rates are the drives'
            tr.steer_rates.append((0.0,) * N)
    f = s.stop_figure(fast, model, 3.0)
    assert f["stopped"] and f["time"] == pytest.approx(0.28) and f["bound"] == pytest.approx(0.32)
    g = s.stop_figure(slow, model, 3.0)
    assert not g["stopped"] and g["settled"] and g["time"] > g["bound"]
    # Opposing translation: forward, then an output going backward at 0.3 m/s.
    tr = s.Trace(dt)
    tr.twist = [(0.5, 0.0, 0.0), (-0.3, 0.0, 1.0), (0.0, 0.2, 0.0)]
    assert s.opposing_figure(tr, (0.0, 0.0, 6.0), (1.0, 0.0, 0.0)) == pytest.approx(0.3)
    assert s.opposing_figure(tr, (0.0, 0.0, 6.0), (0.0, 0.0, 0.0)) is None
    assert s.reversals([1.0, 0.01, -0.01, 2.0, -3.0, 0.0, 3.0], 0.5) == 2
    # Full speed: the fastest wheel at drive_rate_max.
    fwd = s.full_speed(model, (1.0, 0.0, 0.0))
    assert max(abs(p) for p in s.wheel_rates_of(model, fwd)) == pytest.approx(model.drive_rate_max)
    # Noise at rest on realistic sensors: a real, short run of the benchmark's own loop.
    tr = s.run(model, swmr.ControllerParams.robust(), "ideal", SensorModel.realistic(),
               lambda t: (0.0, 0.0, 0.0), 1.0)
    n = s.noise_figure(tr, window=0.5)
    assert n["travel"] >= 0.0 and 0 <= n["stalled"] <= len(tr.status)
    r = s.rigid_figure(tr, model)
    assert r["periods"] == 40 and r["rigid"] < 1e-6  # at rest the commands are rigid
