"""The paper benchmark's invariants (issue: core), measured on the full 30 s run."""

import math

import numpy as np
import pytest

import swmr
from conftest import ROBOTS


@pytest.fixture(scope="module")
def ideal():
    m = swmr.robots.mpo700()
    log = swmr.simulate(m, swmr.BenchmarkTrajectory(m), plant="ideal")
    return log, swmr.compute_metrics(log)


def test_benchmark_respects_and_reaches_the_limits(ideal):
    _, met = ideal
    assert met["steer_rate_violations"] == 0
    assert met["steer_accel_violations"] == 0
    assert max(met["steer_rate_max"]) >= 1.99
    assert max(met["steer_accel_max"]) >= 24.9
    assert met["nan_count"] == 0


def test_benchmark_no_skid(ideal):
    assert ideal[1]["no_skid_residual_max"] <= 1e-6


def test_singular_wheel_stays_slow(ideal):
    seg = next(s for s in ideal[1]["segments"] if s["t_start"] == 6.0)
    assert seg["steer_rate_max"][0] < 1.5  # wheel 1 has the ICR on its steer axis


def test_parabola_tracking(ideal):
    log, _ = ideal
    k = (log.t >= 2.0) & (log.t < 6.0)
    err = np.linalg.norm(log["twist_des"][k, :2] - log["twist_ref"][k, :2], axis=1)
    assert err.max() < 0.02
    # The ICR passes hip 2 (within 2 R_zone) during the parabola.
    hip2 = np.array(log.meta["model"]["hip_positions"][1])
    d = np.linalg.norm(log["icr_current"][k] - hip2, axis=1)
    assert d.min() < 0.03


def test_settling_after_each_jump(ideal):
    segs = [s for s in ideal[1]["segments"] if (s["jump"] or 0) > 0.1]
    # Pure translation (8-10 s): the paper's per-component tanh of eq. (7) puts ICR* at a corner,
    # so the motion is distorted (~0.07 m/s) and never settles within 10 % (PAPER_NOTES, known
    # weakness 3). Every other jump settles in 0.5-2 s (K_p = 2, no feed-forward).
    translation = next(s for s in segs if s["t_start"] == 8.0)
    assert translation["settle_time"] is None
    assert 0.05 < translation["linear_error_end"] < 0.09
    times = [s["settle_time"] for s in segs if s["t_start"] != 8.0]
    assert len(times) == 12
    assert all(t is not None and 0.5 <= t <= 2.0 for t in times)


def test_benchmark_lag_plant_respects_limits():
    m = swmr.robots.mpo700()
    met = swmr.compute_metrics(swmr.simulate(m, swmr.BenchmarkTrajectory(m), plant=swmr.SteerLagPlant(0.05)))
    assert met["steer_rate_violations"] == 0 and met["steer_accel_violations"] == 0
    assert met["nan_count"] == 0


@pytest.mark.parametrize("name", sorted(ROBOTS))
@pytest.mark.parametrize("plant", ["ideal", "lag"])
def test_random_stress_10000_steps(name, plant):
    model = ROBOTS[name]()
    traj = swmr.RandomCommands(model, duration=250.0, seed=7)
    log = swmr.simulate(model, traj, plant=plant)
    assert log.num_steps == 10000
    kinds = {k for _, _, k in traj.segments}
    assert kinds == set(swmr.RandomCommands.KINDS)
    met = swmr.compute_metrics(log)
    assert met["steer_rate_violations"] == 0
    assert met["steer_accel_violations"] == 0
    assert met["nan_count"] == 0


@pytest.mark.parametrize("name", ["tri", "hex"])
def test_benchmark_invariants_other_robots(name):
    model = ROBOTS[name]()
    met = swmr.compute_metrics(swmr.simulate(model, swmr.BenchmarkTrajectory(model)))
    assert met["steer_rate_violations"] == 0 and met["steer_accel_violations"] == 0
    assert met["nan_count"] == 0
    assert max(met["steer_rate_max"]) >= 0.99 * model.steer_rate_max
    assert math.isfinite(met["no_skid_residual_max"]) and met["no_skid_residual_max"] < 1e-3
