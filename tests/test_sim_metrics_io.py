import csv
import math

import numpy as np
import pytest

import swmr
from swmr.metrics import compute_metrics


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
