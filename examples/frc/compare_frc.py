"""swmr.frc against WPILib and PathPlannerLib on this example's drivetrain, in swmr's harness.

    python examples/frc/compare_frc.py [--plants ideal,lag,mujoco] [--stress-steps 2000]

The robot is drivetrain.py's (module locations, wheel radius, steer and drive limits) as a
swmr.RobotModel; the controllers run at the TimedRobot period (20 ms) on the paper's
benchmark (jumps between translations, rotations about hips and the centre) and on a seeded
random stress run: swmr.frc's default parameters, WPILib's per-wheel kinematics (real
wpimath), with cosine scaling, and PathPlannerLib's SwerveSetpointGenerator (real). Prints
one line per (controller, scenario, plant): wheel slip, share of time stopped to re-steer,
settling, steer-jerk and drive-acceleration violations, and the backend that ran.
"""

from __future__ import annotations

import argparse
import dataclasses
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).parent))

import drivetrain  # noqa: E402

import swmr  # noqa: E402
from swmr.baselines import CosineScaled, PathPlannerSetpoint, PerWheelIK  # noqa: E402
from swmr.compare import compare  # noqa: E402
from swmr.frc import SwerveController  # noqa: E402
from wpimath.geometry import Rotation2d, Translation2d  # noqa: E402
from wpimath.kinematics import ChassisSpeeds, SwerveModuleState  # noqa: E402

DT = 0.02


class Sticks:
    """Driver-like commands: full-stick steps (forward, reverse, strafe, spin, combinations,
    release) held 0.2-1 s each, seeded; a trajectory for swmr.simulate (zero derivative)."""

    def __init__(self, duration: float = 60.0, seed: int = 0) -> None:
        import random

        rng = random.Random(seed)
        v, w = drivetrain.MAX_SPEED, drivetrain.MAX_ANGULAR_SPEED
        choices = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1), (0.7, 0.7, 0.5),
                   (-0.7, 0.3, -1), (0.5, -0.5, 0), (0, 0, 0)]
        self.duration, self.steps, t = duration, [], 0.0
        while t < duration:
            x, y, r = rng.choice(choices)
            self.steps.append((t, (0.8 * v * x, 0.8 * v * y, 0.5 * w * r)))
            t += rng.uniform(0.2, 1.0)

    def __call__(self, t: float):
        cmd = self.steps[0][1]
        for t0, c in self.steps:
            if t0 > t:
                break
            cmd = c
        return cmd, (0.0, 0.0, 0.0)


def frc_model() -> swmr.RobotModel:
    r = drivetrain.WHEEL_RADIUS
    return swmr.RobotModel(
        name="frc_example",
        hip_positions=[(t.x, t.y) for t in drivetrain.LOCATIONS],
        steer_offset=0.0,
        wheel_radius=r,
        steer_rate_max=drivetrain.STEER_RATE_MAX,
        steer_accel_max=drivetrain.STEER_ACCEL_MAX,
        drive_rate_max=drivetrain.MAX_SPEED / r,
        drive_accel_max=drivetrain.DRIVE_ACCEL_MAX / r,
    )


class FrcInHarness:
    """swmr.frc.SwerveController behind swmr's controller interface, so the harness runs
    exactly what the drivetrain gets: the steer-rate feed-forward as the steer command and
    the module states' speeds as the drive command (speed / r_w)."""

    backend = f"swmr {swmr.__version__} (swmr.frc)"

    def __init__(self, model: swmr.RobotModel) -> None:
        self.model = model
        self.frc = SwerveController(
            [Translation2d(x, y) for x, y in model.hip_positions],
            steer_rate_max=model.steer_rate_max,
            steer_accel_max=model.steer_accel_max,
            wheel_radius=model.wheel_radius,
            dt=DT,
            drive_speed_max=model.drive_rate_max * model.wheel_radius,
            drive_accel_max=model.drive_accel_max * model.wheel_radius,
        )
        self.params = self.frc.params

    def reset(self, steer_angles=None) -> None:
        self.frc.reset([Rotation2d(a) for a in (steer_angles or [0.0] * self.model.num_wheels)])

    def step(self, twist_des, twist_acc_des=None, measured=None):
        rw = self.model.wheel_radius
        meas = [SwerveModuleState(p * rw, Rotation2d(b)) for b, p in zip(measured.steer_angles, measured.drive_rates)]
        states, _ = self.frc.calculate(ChassisSpeeds(*twist_des), meas)
        out = self.frc.last_output
        return dataclasses.replace(out, drive_rates=tuple(s.speed / rw for s in states))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plants", default="ideal,lag,mujoco")
    ap.add_argument("--stress-steps", type=int, default=2000)
    args = ap.parse_args(argv)
    base = swmr.ControllerParams(dt=DT)
    configs = {
        "swmr.frc": FrcInHarness,
        "wpilib": lambda m: PerWheelIK(m, base),
        "cosine": lambda m: CosineScaled(m, base),
        "pathplanner": lambda m: PathPlannerSetpoint(m, base),
    }
    model, plants = frc_model(), args.plants.split(",")
    rows = compare(model, configs, plants=plants, stress_steps=args.stress_steps)
    for name, config in configs.items():  # the driver-like scenario, same metrics
        for plant in plants:
            ctrl = swmr.Controller(model, config) if isinstance(config, swmr.ControllerParams) else config(model)
            log = swmr.simulate(model, Sticks(), controller=ctrl, plant=plant)
            m = swmr.compute_metrics(log, model)
            backend = getattr(ctrl, "backend", f"swmr {swmr.__version__}")
            rows.append({**m, "config": name, "scenario": "sticks", "plant": plant, "settle_time_sum": None,
                         "backend": backend})
    print(f"{'controller':12} {'scenario':9} {'plant':7} {'slip RMS':>9} {'slip max':>9} {'stopped':>8} "
          f"{'settle':>7} {'jerk v.':>7} {'dacc v.':>7}  backend")
    for r in rows:
        settle = "-" if r.get("settle_time_sum") is None else f"{r['settle_time_sum']:.2f}"
        print(f"{r['config']:12} {r['scenario']:9} {r['plant']:7} {r['lateral_slip_rms']:9.4f} "
              f"{r['lateral_slip_max']:9.3f} {r['frozen_fraction']:8.3f} {settle:>7} "
              f"{r['steer_jerk_violations']:7d} {r['drive_accel_violations']:7d}  {r['backend']}")


if __name__ == "__main__":
    main()
