"""Run the paper's benchmark on MuJoCo physics with the paper and the robust configuration,
and compare tracking, slip and limits against the ground truth.

Run: pip install "swmr[sim]" && python examples/mujoco_robust.py
"""

import swmr
from swmr import compute_metrics
from swmr.simulation import MujocoPlant

model = swmr.robots.mpo700()
for name, params in (("paper", swmr.ControllerParams()), ("robust", swmr.ControllerParams.robust())):
    log = swmr.simulate(model, swmr.BenchmarkTrajectory(model), params=params, plant=MujocoPlant())
    m = compute_metrics(log, model)
    print(
        f"{name:6s}: true twist error RMS {m['true_linear_error_rms']:.3f} m/s "
        f"{m['true_angular_error_rms']:.3f} rad/s | wheel slip RMS {m['lateral_slip_rms']:.4f} m/s | "
        f"odometry drift {m['odometry_drift_max']:.3f} m | settle sum {m['settle_time_sum']:.2f} s | "
        f"violations rate/accel/jerk/drive-accel {m['steer_rate_violations']}/{m['steer_accel_violations']}/"
        f"{m['steer_jerk_violations']}/{m['drive_accel_violations']}"
    )
