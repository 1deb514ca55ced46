import csv
import json
import math

import numpy as np
import pytest

import swmr
from swmr.simulation.metrics import compute_metrics


def test_lag_plant_is_the_exact_first_order_response():
    plant = swmr.SteerLagPlant(0.05)
    plant.reset(swmr.robots.mpo700(), [0.0] * 4)
    for _ in range(4):
        js = plant.step([1.0, -1.0, 0.0, 2.0], [3.0] * 4, 0.025)
    t = 0.1
    rate = 1 - math.exp(-t / 0.05)
    angle = t - 0.05 * rate
    assert js.steer_rates == pytest.approx((rate, -rate, 0.0, 2 * rate))
    assert js.steer_angles == pytest.approx((angle, -angle, 0.0, 2 * angle))
    assert js.drive_rates == (3.0,) * 4
    with pytest.raises(swmr.ConfigError, match="time_constant = 0"):
        swmr.SteerLagPlant(0)


def test_log_round_trip_npz_and_csv(tmp_path, mpo700):
    log = swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), duration=1.0)
    assert log.num_steps == 40
    assert log["steer_rates_ref"].shape == (40, 4) and log["twist_ref"].shape == (40, 3)
    back = swmr.SimLog.load(log.save(tmp_path / "run.npz"))
    np.testing.assert_array_equal(back.t, log.t)
    for k, v in log.data.items():
        np.testing.assert_array_equal(back[k], v)
    assert back.meta == log.meta
    log.save(tmp_path / "run.csv")
    with open(tmp_path / "run.csv") as fh:
        rows = list(csv.reader(fh))
    assert len(rows) == 41
    header = rows[0]
    assert header[0] == "t" and "steer_rates_ref_4" in header and "twist_ref_theta" in header
    col = header.index("steer_rates_ref_2")
    assert [float(r[col]) for r in rows[1:]] == log["steer_rates_ref"][:, 1].tolist()
    assert (tmp_path / "run.meta.json").exists()
    with pytest.raises(swmr.ConfigError, match="suffix"):
        log.save(tmp_path / "run.txt")


def test_metrics_count_violations_including_first_step(mpo700):
    log = swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), duration=1.0)
    rates = log["steer_rates_ref"].copy()
    rates[:] = 0.0
    rates[0, 0] = 0.7  # from rest: 0.7 / 0.025 = 28 rad/s^2 > 25
    rates[10, 1] = 2.0 + 2e-9  # over the rate limit by more than 1e-9 (and two accel jumps)
    log.data["steer_rates_ref"] = rates
    met = compute_metrics(log)
    assert met["steer_rate_violations"] == 1
    assert met["steer_accel_violations"] == 4  # k=0 (from rest), k=1 (back to 0), k=10, k=11
    assert met["steer_accel_max"][0] == pytest.approx(28.0)
    log.data["twist_ref"][3, 1] = np.nan
    assert compute_metrics(log)["nan_count"] == 1


def test_pose_integration_straight_line(mpo700):
    class Straight:
        duration = 10.0

        def __call__(self, t):
            return (0.2, 0.0, 0.0), (0.0, 0.0, 0.0)

    log = swmr.simulate(mpo700, Straight())
    x, y, th = log["pose_odom"][-1]
    # Paper behaviour: eq. (7) bounds ICR* by R_inf = 10 m, so a pure translation is driven as a
    # rotation about (0, R_inf): the path is an arc of curvature 1/R_inf, not a straight line.
    assert 1.6 < x < 2.0  # 10 s at 0.2 m/s minus the first-order start-up lag of 0.5 s
    assert th / x == pytest.approx(1 / 10.0, rel=0.05)
    assert y == pytest.approx(10.0 * (1 - math.cos(th)), rel=0.05)
    assert log["twist_ref"][-1] == pytest.approx((0.2, 0.0, 0.02), abs=3e-3)


# The npz keys and CSV columns other tools (rosio, the tests, users' scripts) read.
LOG_KEYS = [
    "twist_des", "twist_acc_des", "twist_ref", "twist_measured", "icr_desired", "icr_current", "icr_ref",
    "icr_next", "pose_odom", "steer_angles_ref", "steer_rates_ref", "drive_rates_ref", "steer_angles_meas",
    "steer_rates_meas", "drive_rates_meas", "status",
]


def test_log_keys_and_columns_come_from_the_one_schema(tmp_path, mpo700):
    from swmr.simulation.sim import LOG_SCHEMA, log_bytes_per_step

    log = swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), duration=0.5)
    assert list(log.data) == LOG_KEYS == [f.key for f in LOG_SCHEMA if not f.truth]
    assert log["status"].dtype == np.int64 and log["status"].shape == (20,)
    assert log["icr_next"].shape == (20, 2) and log["drive_rates_meas"].shape == (20, 4)
    names = [c for c, _ in log.columns()]
    assert names[:4] == ["t", "twist_des_x", "twist_des_y", "twist_des_theta"]
    assert "icr_next_y" in names and "drive_rates_meas_4" in names and "status" in names
    assert len(names) == 1 + sum(f.width(4) for f in LOG_SCHEMA if not f.truth)
    # The memory estimate is exact: 8 bytes per logged value.
    assert sum(a.nbytes for a in log.data.values()) == 20 * log_bytes_per_step(4)
    # Each schema entry records what it names.
    ctrl = swmr.Controller(mpo700, swmr.ControllerParams.paper())  # simulate()'s default
    ctrl.reset([0.0] * 4)
    js = swmr.JointState(steer_angles=(0.0,) * 4, steer_rates=(0.0,) * 4, drive_rates=(0.0,) * 4)
    first = ctrl.step(*swmr.BenchmarkTrajectory(mpo700)(0.0), js)
    assert tuple(log["steer_rates_ref"][0]) == first.steer_rates and tuple(log["icr_ref"][0]) == first.icr_ref
    assert int(log["status"][0]) == first.status.value


def test_run_too_large_for_memory_is_refused_up_front(mpo700):
    from swmr.simulation.sim import LOG_BYTES_MAX, check_log_size

    with pytest.raises(swmr.ConfigError, match=r"is 4e\+10 steps x 384 B per step = 15.4 TB of log"):
        swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), duration=1e9)
    with pytest.raises(swmr.ConfigError, match="above the limit of 1 kB"):
        swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), duration=1.0, max_log_bytes=1000)
    with pytest.raises(swmr.ConfigError, match="shorter than one control period"):
        swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), duration=0.001)
    with pytest.raises(swmr.ConfigError, match="inf steps"):  # duration / dt overflows
        check_log_size(4, 1e-300, 1e10)
    assert check_log_size(4, 0.025, 30.0) == 1200
    assert check_log_size(4, 0.025, LOG_BYTES_MAX // 384 * 0.025) == LOG_BYTES_MAX // 384


def test_log_metadata_is_strict_json_and_round_trips_inf(tmp_path, mpo700):
    params = swmr.ControllerParams(measurement_tolerance=math.inf)  # also inf: linear_speed_max, ...
    log = swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), duration=0.5, params=params)
    log.save(tmp_path / "run.csv")

    def reject(name):
        raise ValueError(name)

    meta = json.loads((tmp_path / "run.meta.json").read_text(), parse_constant=reject)
    assert meta["params"]["measurement_tolerance"] is None and meta["params"]["dt"] == 0.025
    back = swmr.SimLog.load(log.save(tmp_path / "run.npz"))
    assert back.meta == log.meta and back.meta["params"]["linear_speed_max"] == math.inf
    with np.load(tmp_path / "run.npz") as z:
        json.loads(str(z["meta"]), parse_constant=reject)


def test_nan_counts_separate_rejected_inputs_from_outputs(mpo700):
    def traj(t):
        return ((math.nan, 0.0, 0.0) if 0.2 <= t < 0.4 else (0.1, 0.0, 0.0)), (0.0, 0.0, 0.0)

    log = swmr.simulate(mpo700, traj, duration=1.0)
    met = compute_metrics(log)
    assert met["nan_count_inputs"] == 8 and met["nan_count_outputs"] == 0 and met["nan_count"] == 8
    assert met["status_counts"]["COMMAND_REJECTED"] == 8
    rows = dict(swmr.simulation.metrics.summary_rows(met))
    assert rows["NaN/inf: controller outputs / rejected inputs"] == "0 / 8"


def test_summary_names_non_finite_and_never_settling_values(mpo700):
    log = swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), duration=9.0)
    met = compute_metrics(log)
    met["no_skid_residual_max"] = None  # what an overflowing run stores
    rows = dict(swmr.simulation.metrics.summary_rows(met))
    assert rows["max no-skid residual [m/s]"] == "non-finite"
    times, never = swmr.simulation.metrics.settle_report(met["segments"])
    assert never == 1 and None in times  # the pure translation at 8 s: cut at 9 s, not settled
    assert rows["settling time to 10% per jump [s]"].split()[times.index(None)] == "never"
    assert rows["settling time to 10% per jump [s]"].endswith(f"(1 of {len(times)} jumps never settle)")


def test_every_field_is_documented_in_the_toml_files():
    """Each ControllerParams and RobotModel field written by `swmr config --dump` and
    `swmr robot export` carries its unit or meaning as a comment."""
    import dataclasses

    from swmr.formats.io import params_to_toml, robot_to_toml

    text = params_to_toml(swmr.ControllerParams.robust())
    for f in dataclasses.fields(swmr.ControllerParams):
        start = f.name + (":" if f.name == "limits" else " =")
        line = next(ln for ln in text.splitlines() if ln.lstrip("# ").startswith(start))
        assert "  # " in line or f.name == "limits", line
    # every limit's kind and parameters, commented, in [[limits]] tables
    assert text.count("[[limits]]") == 3
    assert "plan_share = 0.1  # share of the steer jerk limit" in text
    model = dataclasses.replace(swmr.robots.mpo700(), steer_angle_min=-3.2, steer_angle_max=3.2)
    text = robot_to_toml(model)
    for name in ("steer_offset", "wheel_radius", "steer_rate_max", "steer_accel_max", "drive_rate_max",
                 "drive_accel_max", "steer_jerk_max", "steer_angle_min", "steer_angle_max"):
        line = next(ln for ln in text.splitlines() if ln.startswith(name + " ="))
        assert "  # [" in line, line


def _stress_log(model, steps, plant="lag"):
    params = swmr.ControllerParams()
    return swmr.simulate(model, swmr.RandomCommands(model, duration=steps * params.dt, seed=3), plant=plant)


def test_csv_is_written_in_blocks_byte_for_byte_as_one_block(tmp_path, mpo700, monkeypatch):
    import csv
    import swmr.formats.log

    log = _stress_log(mpo700, 1000)
    log.save(tmp_path / "one.csv")
    monkeypatch.setattr(swmr.formats.log, "CSV_BLOCK_ROWS", 7)  # 143 blocks, the last one partial
    log.save(tmp_path / "blocks.csv")
    assert (tmp_path / "one.csv").read_bytes() == (tmp_path / "blocks.csv").read_bytes()
    # ... and what csv.writer writes from the same columns.
    cols = log.columns()
    with open(tmp_path / "writer.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([c for c, _ in cols])
        w.writerows(zip(*[a.tolist() for _, a in cols]))
    assert (tmp_path / "writer.csv").read_bytes() == (tmp_path / "one.csv").read_bytes()


def test_csv_writing_memory_does_not_grow_with_the_log(tmp_path, mpo700, monkeypatch):
    import tracemalloc

    import swmr.formats.log

    monkeypatch.setattr(swmr.formats.log, "CSV_BLOCK_ROWS", 500)
    peaks = []
    for steps in (2000, 8000):
        log = _stress_log(mpo700, steps, plant="ideal")
        tracemalloc.start()
        log.save(tmp_path / f"{steps}.csv")
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    # All at once, 4x the rows took ~4x the memory (~6.5 kB per row); in blocks it is flat.
    assert peaks[1] < 1.3 * peaks[0], peaks
    assert peaks[1] < 8000 * 1000, peaks  # far below the ~52 MB of the text of all rows


def test_metrics_in_blocks_equal_metrics_at_once(mpo700, monkeypatch):
    import swmr.simulation.metrics

    for log in (_stress_log(mpo700, 3000), swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700),
                                                         params=swmr.ControllerParams.robust())):
        whole = swmr.compute_metrics(log, mpo700)
        monkeypatch.setattr(swmr.simulation.metrics, "METRICS_BLOCK_ROWS", 97)
        blocks = swmr.compute_metrics(log, mpo700)
        monkeypatch.undo()
        for k, v in whole.items():
            if isinstance(v, float) and k in ("lateral_slip_rms", "steer_chatter", "steer_chatter_windows"):
                assert blocks[k] == pytest.approx(v, rel=1e-12), k  # sums: another order
            else:
                assert blocks[k] == v, k


def test_simulate_refuses_params_at_another_period_than_its_controller(mpo700):
    ctrl = swmr.Controller(mpo700, swmr.ControllerParams.robust(dt=0.002))
    with pytest.raises(swmr.ConfigError, match=r"params.dt = 0.025 s but the controller runs at 0.002 s"):
        swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), params=swmr.ControllerParams.robust(),
                      controller=ctrl, duration=0.1)
    log = swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), controller=ctrl, duration=0.01)
    assert len(log["t"]) == 5  # the controller's period
