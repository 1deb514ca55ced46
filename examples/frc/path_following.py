"""Path following with swmr.frc against WPILib: a feasible S-curve, HolonomicDriveController.

    python examples/frc/path_following.py [--json FILE] [--write-docs]

The trajectory: WPILib's TrajectoryGenerator through (0, 0) -> (2, 1) -> (4, -1) -> (6, 0) m,
3.5 m/s, 3 m/s^2 and 3 m/s^2 centripetal; the heading held at 0, or turned from 0 to 90 deg
along it (linear in time: the robot rotates while it translates). The robot: MK4i-like (hips
+-0.26 m, r_w = 0.0508 m, steer 20 rad/s and 400 rad/s^2, 4.4 m/s, 12 m/s^2). Every period
(20 ms) HolonomicDriveController (x, y: P = 2 /s; theta: profiled P = 4 /s) turns the sample
and the pose into robot-relative ChassisSpeeds, and a drivetrain turns those into module states:

* ``wpilib``: toSwerveModuleStates + desaturateWheelSpeeds + optimize;
* ``swmr.frc``: ``SwerveController.calculate(speeds, measured)`` (the how-to's wiring);
* ``swmr.frc+accel``: the same with the sample's acceleration fed forward,
  ``calculate(speeds, measured, accel)``, ``accel`` from :func:`swmr.frc.robot_relative_acceleration`
  of the sample's field acceleration (``acceleration`` along the path, ``velocity**2 *
  curvature`` across it);
* ``+discretize``: the ChassisSpeeds passed through ``ChassisSpeeds.discretize(speeds, dt)``
  first (wpilib+discretize, swmr.frc+accel+discretize).

The modules (1 ms substeps): a steer position loop (K_p per module model, the motor's rate and
acceleration limits) and a first-order drive velocity loop (tau per module model) whose
acceleration is clamped at 12 m/s^2; a kinematic chassis (the least-squares twist of the module
velocities). Printed: the path error (distance from the sample's pose) RMS and max [m] per module
model and controller.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys

from wpimath.controller import HolonomicDriveController, PIDController, ProfiledPIDControllerRadians
from wpimath.geometry import Pose2d, Rotation2d, Translation2d
from wpimath.kinematics import ChassisSpeeds, SwerveDrive4Kinematics, SwerveModuleState
from wpimath.trajectory import TrajectoryConfig, TrajectoryGenerator, TrapezoidProfileRadians
from wpimath.trajectory.constraint import CentripetalAccelerationConstraint

from swmr.frc import SwerveController, robot_relative_acceleration

DT, SUBSTEP = 0.02, 0.001  # [s]
HIP = 0.26  # [m]
LOCATIONS = [Translation2d(HIP, HIP), Translation2d(HIP, -HIP), Translation2d(-HIP, HIP), Translation2d(-HIP, -HIP)]
WHEEL_RADIUS, STEER_RATE, STEER_ACCEL, SPEED_MAX, DRIVE_ACCEL = 0.0508, 20.0, 400.0, 4.4, 12.0
MODULE_MODELS = {"steer 20/s, drive 40 ms": (20.0, 0.04), "steer 50/s, drive 20 ms": (50.0, 0.02)}


def trajectory():
    config = TrajectoryConfig(3.5, 3.0)
    config.addConstraint(CentripetalAccelerationConstraint(3.0))
    return TrajectoryGenerator.generateTrajectory(Pose2d(0.0, 0.0, Rotation2d()),
                                                  [Translation2d(2.0, 1.0), Translation2d(4.0, -1.0)],
                                                  Pose2d(6.0, 0.0, Rotation2d()), config)


class Wpilib:
    def __init__(self, discretize: bool = False) -> None:
        self.kin = SwerveDrive4Kinematics(*LOCATIONS)
        self.discretize = discretize

    def __call__(self, speeds, accel, measured, t):
        if self.discretize:
            speeds = ChassisSpeeds.discretize(speeds, DT)
        states = SwerveDrive4Kinematics.desaturateWheelSpeeds(self.kin.toSwerveModuleStates(speeds), SPEED_MAX)
        for s, m in zip(states, measured):
            s.optimize(m.angle)
        return list(states)


class Swmr:
    def __init__(self, feed_accel: bool, discretize: bool = False) -> None:
        self.t = 0.0
        self.feed_accel, self.discretize = feed_accel, discretize
        self.ctrl = SwerveController(LOCATIONS, steer_rate_max=STEER_RATE, steer_accel_max=STEER_ACCEL,
                                     wheel_radius=WHEEL_RADIUS, dt=DT, drive_speed_max=SPEED_MAX,
                                     drive_accel_max=DRIVE_ACCEL, clock=lambda: self.t)

    def __call__(self, speeds, accel, measured, t):
        self.t = t
        if self.discretize:
            speeds = ChassisSpeeds.discretize(speeds, DT)
        states, _ = self.ctrl.calculate(speeds, measured, accel if self.feed_accel else None)
        return states


CONTROLLERS = {"wpilib": Wpilib, "wpilib+discretize": lambda: Wpilib(True), "swmr.frc": lambda: Swmr(False),
               "swmr.frc+accel": lambda: Swmr(True), "swmr.frc+accel+discretize": lambda: Swmr(True, True)}
HEADINGS = {"heading held": 0.0, "turning 90 deg": math.pi / 2}  # [rad] the heading at the end


def run(make, steer_kp: float, drive_tau: float, heading_end: float = 0.0) -> dict:
    traj = trajectory()
    ctrl = make()
    hdc = HolonomicDriveController(PIDController(2.0, 0.0, 0.0), PIDController(2.0, 0.0, 0.0),
                                   ProfiledPIDControllerRadians(4.0, 0.0, 0.0, TrapezoidProfileRadians.Constraints(6.0, 12.0)))
    n = len(LOCATIONS)
    angles, speeds, rates = [0.0] * n, [0.0] * n, [0.0] * n
    pose = [0.0, 0.0, 0.0]
    hips = [(h.x, h.y) for h in LOCATIONS]
    den = sum(x * x + y * y for x, y in hips)
    t, sq, worst, k = 0.0, 0.0, 0.0, 0
    end = traj.totalTime() + 0.5
    while t < end - 1e-9:
        sample = traj.sample(t)
        current = Pose2d(pose[0], pose[1], Rotation2d(pose[2]))
        cmd = hdc.calculate(current, sample, Rotation2d(heading_end * min(1.0, t / traj.totalTime())))
        heading = sample.pose.rotation()  # the path's tangent
        a_t, a_n = sample.acceleration, sample.velocity ** 2 * sample.curvature
        ax = a_t * heading.cos() - a_n * heading.sin()
        ay = a_t * heading.sin() + a_n * heading.cos()
        accel = robot_relative_acceleration(ax, ay, 0.0, cmd, current.rotation())
        measured = [SwerveModuleState(s, Rotation2d(a)) for s, a in zip(speeds, angles)]
        states = ctrl(cmd, accel, measured, t)
        err = math.hypot(pose[0] - sample.pose.x, pose[1] - sample.pose.y)
        sq, worst, k = sq + err * err, max(worst, err), k + 1
        for _ in range(int(round(DT / SUBSTEP))):
            for i, s in enumerate(states):
                e = math.remainder(s.angle.radians() - angles[i], 2 * math.pi)
                want = math.copysign(min(steer_kp * abs(e), math.sqrt(2 * STEER_ACCEL * abs(e))), e)
                r = max(-STEER_RATE, min(STEER_RATE, max(rates[i] - STEER_ACCEL * SUBSTEP,
                                                            min(rates[i] + STEER_ACCEL * SUBSTEP, want))))
                rates[i] = r
                angles[i] += r * SUBSTEP
                goal = max(-SPEED_MAX, min(SPEED_MAX, s.speed))
                dv = (goal - speeds[i]) * (1 - math.exp(-SUBSTEP / drive_tau))
                speeds[i] += max(-DRIVE_ACCEL * SUBSTEP, min(DRIVE_ACCEL * SUBSTEP, dv))
            u = [(s * math.cos(a), s * math.sin(a)) for s, a in zip(speeds, angles)]
            vx, vy = sum(x for x, _ in u) / n, sum(y for _, y in u) / n
            w = sum(hx * uy - hy * ux for (hx, hy), (ux, uy) in zip(hips, u)) / den
            c, s_ = math.cos(pose[2] + 0.5 * SUBSTEP * w), math.sin(pose[2] + 0.5 * SUBSTEP * w)
            pose = [pose[0] + SUBSTEP * (c * vx - s_ * vy), pose[1] + SUBSTEP * (s_ * vx + c * vy), pose[2] + SUBSTEP * w]
            t += SUBSTEP
    return {"rms": math.sqrt(sq / k), "max": worst, "final": math.hypot(pose[0] - 6.0, pose[1])}


DOC = pathlib.Path(__file__).resolve().parents[2] / "docs" / "howto" / "frc.md"
DOC_START, DOC_END = "<!-- path_following: start -->", "<!-- path_following: end -->"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="also write the figures to this file")
    ap.add_argument("--write-docs", action="store_true", help="also write the table into docs/howto/frc.md")
    args = ap.parse_args(argv)
    results, lines = {}, []
    print(f"S-curve: {trajectory().totalTime():.2f} s; path error [m]")
    print(f"{'heading':15} {'module model':26} {'controller':26} {'RMS':>8} {'max':>8} {'final':>8}")
    doc = ["| heading | module model | " + " | ".join(CONTROLLERS) + " |", "|" + "---|" * (len(CONTROLLERS) + 2)]
    for heading, end in HEADINGS.items():
        for model, (kp, tau) in MODULE_MODELS.items():
            cells = []
            for name, make in CONTROLLERS.items():
                r = run(make, kp, tau, end)
                results[f"{heading} | {model} | {name}"] = r
                cells.append(f"{r['rms']:.4f}")
                print(f"{heading:15} {model:26} {name:26} {r['rms']:8.4f} {r['max']:8.4f} {r['final']:8.4f}")
            doc.append(f"| {heading} | {model} | " + " | ".join(cells) + " |")
            ours, theirs = (results[f"{heading} | {model} | {n}"]["rms"] for n in ("swmr.frc+accel", "wpilib"))
            line = (f"swmr.frc+accel path error RMS <= WPILib's ({heading}, {model}): "
                    f"{'met' if ours <= theirs else 'not met'} ({ours:.4f} vs {theirs:.4f} m)")
            lines.append(line)
            print(f"  target: {line}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)
    if args.write_docs:
        sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "benchmarks"))
        from measured import Machine

        machine = Machine().line("python examples/frc/path_following.py --write-docs")
        text = "\n".join([machine, "", "Path error RMS [m]:", "", *doc, "", *(f"* {x}" for x in lines)])
        page = DOC.read_text()
        a, b = page.find(DOC_START), page.find(DOC_END)
        if a < 0 or b < a:
            raise SystemExit(f"path_following.py: {DOC} has no {DOC_START} ... {DOC_END} block")
        DOC.write_text(page[: a + len(DOC_START)] + "\n" + text + "\n" + page[b:])
        print(f"wrote the table into {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
