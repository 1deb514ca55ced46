"""Wheel slip of our controller against a WPILib-style per-wheel IK baseline, same harness.

Run: python examples/baselines_slip.py
"""

import swmr
from swmr import compute_metrics
from swmr.simulation import PerWheelIK

model = swmr.robots.mpo700()
runs = {"ICR controller (paper)": swmr.Controller(model), "per-wheel IK (WPILib-style)": PerWheelIK(model)}
for name, controller in runs.items():
    log = swmr.simulate(model, swmr.BenchmarkTrajectory(model), controller=controller, plant="lag")
    m = compute_metrics(log, model)
    print(f"{name:28s} slip RMS {m['lateral_slip_rms']:.4f} m/s, max {m['lateral_slip_max']:.3f} m/s, "
          f"settle sum {m['settle_time_sum']:.2f} s")
