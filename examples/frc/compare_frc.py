"""swmr.frc against WPILib and PathPlannerLib on the scripts a driver produces.

    python examples/frc/compare_frc.py [--plants kinematic,mujoco] [--controllers swmr.frc,wpilib,pathplanner]
                                       [--robots example,mk4i] [--modules soft,stiff] [--scripts NAME,...]
                                       [--write-docs] [--benchmark]

Two robots: ``example``, drivetrain.py's (hips +-0.29 m, r_w = 0.0508 m, steer 12 rad/s and
150 rad/s^2, 3 m/s, 8 m/s^2), and ``mk4i``, MK4i-like (hips +-0.26 m, steer 20 rad/s and
400 rad/s^2, 4.4 m/s, 12 m/s^2); each driven at the TimedRobot period (20 ms) by each
controller as a team would use it, in wpimath's types. Every controller gets the same command,
desaturated as a team desaturates a stick: scaled uniformly (ICR kept) so that no module
exceeds the free speed (:func:`achievable`).

* ``swmr.frc``: ``SwerveController.calculate(speeds, measured)`` built exactly as the how-to's
  snippet and drivetrain.py build it (the default grip, mu = 1), its states given to the module
  loops as the others' are, without its steer-rate feed-forward (the headline column, ``HEADLINE``);
  ``swmr.frc+ff``: the same plus the feed-forward added to the steer loop (which makes the steer
  lead a drive loop that is not fed forward: more side slip, see the table);
* ``wpilib``: ``toSwerveModuleStates`` + ``desaturateWheelSpeeds`` + ``optimize`` (real
  wpimath); ``cosine``: the same with ``cosineScale``;
* ``pathplanner``: PathPlannerLib's ``SwerveSetpointGenerator.generateSetpoint`` (real
  robotpy-pathplannerlib, configured by ``swmr.simulation.baselines.pathplanner_config``), its previous
  setpoint fed back as PathPlannerLib documents (a period where it raises is counted and its
  previous setpoint held).

Each module (``ModuleModel``), at 1 ms substeps: a steer position loop on the returned angle
(the feed-forward plus min(K_p |e|, sqrt(2 a_max |e|)) toward the target, then the motor's rate
and acceleration limits) and a drive velocity loop, a first-order lag on the returned speed
(clamped at the free speed) whose change is clamped at the robot's drive_accel_max (the current
limit); two settings (``--modules``): ``soft`` (K_p = 20 /s, 40 ms) and ``stiff`` (50 /s, 20 ms).
The chassis is either ``kinematic`` (the base twist is the least-squares fit of the module
velocities, the misfit is the slip) or ``mujoco`` (swmr's MuJoCo plant, the loops' rates as its
joint velocity set-points; needs the ``sim`` extra). By default every plant that is installed
runs, and the ones skipped are named.

The scripts (robot-relative unless said): on the example robot at v = 2.5 m/s, six steps held
2 s each after 2 s of the first command (forward -> sideways, forward -> backward, spin ->
forward, forward -> forward + spin, a rotation sign flip at 3 m/s, zero -> full diagonal), a
10 s noisy stick (forward at v, rotation redrawn every 0.1 s in +-v/6 rad/s, the same draws for
every controller) and a field-relative heading-hold loop (field-relative v along the field's x,
rotation = 4 /s x heading error, from 5 deg); on both robots at full speed V (``full:``):
(V, 0, 0) -> (V/2, 0, 2 pi), spin 2 pi -> forward V, forward V -> spin 2 pi, sideways <->
forward, the noisy stick and the heading hold at V.

Printed per script and controller: side slip [m] (per module, the integral of |lateral contact
velocity|, averaged over the modules) and slip along the wheel [m] (the same of the hip
velocity along the wheel minus the wheel speed), the time to 10 % of the new command [s]
(after the step, from when on the base twist stays within 10 % of the command,
||(vx, vy, rho omega)||, rho the hip radius), wheel reversals (a module's wheel speed changing
sign, beyond +-0.05 m/s), stopped time [s] (commanded to move, base slower than 5 % of that),
peak steer rate [rad/s] and acceleration [rad/s^2] of the modules (as the plant reports them),
the RMS heading error [deg] of the heading hold after 4 s, backward travel [m] (after the
step, the most the base went against the new command's direction) and swmr.frc's share of
``DRIVE_CLAMPED`` periods. Then the targets for the headline column, per plant, robot and
module setting, met or not met: side slip <= PathPlannerLib's on every script (to 1 um), time
to the new command <= PathPlannerLib's on every step script (to the 1 ms substep),
heading-hold RMS <= 0.2 deg, no reversal where the command does not reverse (no module's exact
velocity turning by more than 90 deg), no backward motion on spin -> forward (beyond 1 mm),
``DRIVE_CLAMPED`` <= 1 % of the periods of all scripts.

``--benchmark`` also runs the paper's benchmark, a random stress run and 60 s of full-stick
steps in swmr's own harness (``swmr.front.compare``, steer-rate plants ideal / lag / mujoco).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import pathlib
import random
import sys
from collections.abc import Callable

sys.path.insert(0, str(pathlib.Path(__file__).parent))

import drivetrain  # noqa: E402

import swmr  # noqa: E402
from swmr.frc import SwerveController  # noqa: E402
from wpimath.geometry import Rotation2d, Translation2d  # noqa: E402
from wpimath.kinematics import ChassisSpeeds, SwerveDrive4Kinematics, SwerveModuleState  # noqa: E402

DT = 0.02  # [s] the TimedRobot period
SUBSTEP = 0.001  # [s] module loops and chassis
V = 2.5  # [m/s] the example robot's driver scripts' speed
REVERSAL_SPEED = 0.05  # [m/s] a wheel speed beyond +-this counts for reversals
STOPPED_SHARE = 0.05  # base slower than this share of the command: stopped
SETTLE_SHARE = 0.10  # "time to 10 % of the new command"
HEADING_KP = 4.0  # [1/s] heading-hold loop
HEADING_START = math.radians(5.0)  # [rad]
HEADING_RMS_FROM = 4.0  # [s]
SLIP_RESOLUTION = 1e-6  # [m] side slips closer than this are equal (round-off of the chassis fit)
BACKWARD_RESOLUTION = 1e-3  # [m] backward travel below this is none
CLAMPED_SHARE_MAX = 0.01  # DRIVE_CLAMPED on at most this share of swmr.frc's periods


@dataclasses.dataclass(frozen=True)
class Robot:
    """A swerve drivetrain: module locations and what its motors can do."""

    name: str
    hip: float  # [m] modules at (+-hip, +-hip)
    wheel_radius: float  # [m]
    steer_rate_max: float  # [rad/s]
    steer_accel_max: float  # [rad/s^2]
    speed_max: float  # [m/s] the drive's free speed at the wheel
    drive_accel_max: float  # [m/s^2] at the wheel (current limit)

    @property
    def hips(self) -> list[tuple[float, float]]:
        h = self.hip
        return [(h, h), (h, -h), (-h, h), (-h, -h)]

    @property
    def locations(self) -> list[Translation2d]:
        return [Translation2d(x, y) for x, y in self.hips]

    @property
    def rho(self) -> float:
        """[m] the weight of omega in the twist norm (the hip radius)."""
        return math.hypot(self.hip, self.hip)


EXAMPLE = Robot("example", drivetrain.LOCATIONS[0].x, drivetrain.WHEEL_RADIUS, drivetrain.STEER_RATE_MAX,
                drivetrain.STEER_ACCEL_MAX, drivetrain.MAX_SPEED, drivetrain.DRIVE_ACCEL_MAX)
MK4I = Robot("mk4i", 0.26, 0.0508, 20.0, 400.0, 4.4, 12.0)
ROBOTS = {r.name: r for r in (EXAMPLE, MK4I)}


@dataclasses.dataclass(frozen=True)
class ModuleSetting:
    """The module loops: a steer position loop of gain ``steer_kp`` and a first-order drive
    velocity loop of time constant ``drive_tau``, its acceleration clamped at the robot's
    ``drive_accel_max`` (the current limit)."""

    name: str
    steer_kp: float  # [1/s]
    drive_tau: float  # [s]


MODULES = {m.name: m for m in (ModuleSetting("soft", 20.0, 0.04), ModuleSetting("stiff", 50.0, 0.02))}


def frc_model(robot: Robot = EXAMPLE) -> swmr.RobotModel:
    r = robot.wheel_radius
    return swmr.RobotModel(
        name=f"frc_{robot.name}",
        hip_positions=robot.hips,
        steer_offset=0.0,
        wheel_radius=r,
        steer_rate_max=robot.steer_rate_max,
        steer_accel_max=robot.steer_accel_max,
        drive_rate_max=robot.speed_max / r,
        drive_accel_max=robot.drive_accel_max / r,
    )


# --- the scripts -----------------------------------------------------------------------------


Twist = tuple[float, float, float]


@dataclasses.dataclass
class Script:
    name: str
    duration: float  # [s]
    command: Callable[[float, float], Twist]  # (t [s], heading [rad]) -> robot-relative twist
    step_time: float | None = None  # [s] when the new command starts (step scripts)
    before: Twist = (0.0, 0.0, 0.0)
    after: Twist = (0.0, 0.0, 0.0)
    heading0: float = 0.0  # [rad]
    heading_hold: bool = False

    def reverses(self, robot: Robot) -> bool:
        """Some module's exact velocity turns by more than 90 deg between the commands (or a
        noisy stick / heading hold: never)."""
        if self.step_time is None:
            return False
        return any(dot(hip_velocity(self.before, h), hip_velocity(self.after, h)) < 0.0 for h in robot.hips)


def hip_velocity(twist: Twist, hip: tuple[float, float]) -> tuple[float, float]:
    vx, vy, w = twist
    return (vx - w * hip[1], vy + w * hip[0])


def dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1]


def achievable(twist: Twist, robot: Robot) -> Twist:
    """The command scaled uniformly (ICR kept) so no module exceeds the free speed, as a team
    desaturates a stick (``desaturateWheelSpeeds`` on the chassis): what every controller gets."""
    top = max(math.hypot(*hip_velocity(twist, h)) for h in robot.hips)
    k = robot.speed_max / top if top > robot.speed_max else 1.0
    return (k * twist[0], k * twist[1], k * twist[2])


def step_script(name: str, before: Twist, after: Twist, hold: float = 2.0) -> Script:
    return Script(name, 2 * hold, lambda t, _h: before if t < hold else after, hold, before, after)


def noisy_stick(v: float = V, duration: float = 10.0, seed: int = 0, name: str = "noisy-stick") -> Script:
    """Forward at v, rotation redrawn every 0.1 s within +-v/6 rad/s: the same draws (seed) for
    every controller."""
    rng = random.Random(seed)
    draws = [rng.uniform(-v / 6, v / 6) for _ in range(int(duration / 0.1) + 1)]
    return Script(name, duration, lambda t, _h: (v, 0.0, draws[int(t / 0.1 + 1e-9)]))


def heading_hold(v: float = V, duration: float = 8.0, name: str = "heading-hold") -> Script:
    def command(t: float, heading: float) -> Twist:
        omega = max(-math.pi, min(math.pi, HEADING_KP * math.remainder(0.0 - heading, 2 * math.pi)))
        c = ChassisSpeeds.fromFieldRelativeSpeeds(v, 0.0, omega, Rotation2d(heading))
        return (c.vx, c.vy, c.omega)

    return Script(name, duration, command, heading0=HEADING_START, heading_hold=True)


def scripts(robot: Robot = EXAMPLE) -> list[Script]:
    """The driver's scripts at V (the example robot) and at the robot's full speed (every robot)."""
    full, spin = robot.speed_max, 2 * math.pi
    out = []
    if robot is EXAMPLE:
        diag = robot.speed_max / math.sqrt(2.0)
        out += [
            step_script("forward>sideways", (V, 0.0, 0.0), (0.0, V, 0.0)),
            step_script("forward>backward", (V, 0.0, 0.0), (-V, 0.0, 0.0)),
            step_script("spin>forward", (0.0, 0.0, math.pi), (V, 0.0, 0.0)),
            step_script("forward>fwd+spin", (V, 0.0, 0.0), (V, 0.0, math.pi)),
            step_script("rotation-flip@3m/s", (3.0, 0.0, 3.0 / 6), (3.0, 0.0, -3.0 / 6)),
            step_script("zero>diagonal", (0.0, 0.0, 0.0), (diag, diag, 0.0)),
            noisy_stick(),
            heading_hold(),
        ]
    out += [
        step_script("full:fwd>half+spin", (full, 0.0, 0.0), (full / 2, 0.0, spin)),
        step_script("full:spin>forward", (0.0, 0.0, spin), (full, 0.0, 0.0)),
        step_script("full:forward>spin", (full, 0.0, 0.0), (0.0, 0.0, spin)),
        step_script("full:sideways>fwd", (0.0, full, 0.0), (full, 0.0, 0.0)),
        step_script("full:fwd>sideways", (full, 0.0, 0.0), (0.0, full, 0.0)),
        noisy_stick(full, name="full:noisy-stick"),
        heading_hold(full, name="full:heading-hold"),
    ]
    return out


# --- the controllers, as a drivetrain calls them ------------------------------------------------


class SwmrFrc:
    """swmr.frc.SwerveController: its module states (and, with ``feedforward``, its steer-rate
    feed-forward for the steer loop)."""

    def __init__(self, robot: Robot = EXAMPLE, feedforward: bool = False) -> None:
        self.feedforward = feedforward
        self.name = "swmr.frc+ff" if feedforward else "swmr.frc"
        self.t = 0.0
        # As the how-to's snippet and drivetrain.py build it: the default grip (mu = 1).
        self.ctrl = SwerveController(robot.locations, steer_rate_max=robot.steer_rate_max,
                                     steer_accel_max=robot.steer_accel_max, wheel_radius=robot.wheel_radius,
                                     dt=DT, drive_speed_max=robot.speed_max,
                                     drive_accel_max=robot.drive_accel_max, clock=lambda: self.t)
        self.backend = f"swmr {swmr.__version__} ({self.ctrl.backend})"
        self.clamped = 0  # periods with DRIVE_CLAMPED

    def __call__(self, speeds, measured, t):
        self.t = t
        states, rates = self.ctrl.calculate(speeds, measured)
        if self.ctrl.status & swmr.Status.DRIVE_CLAMPED:
            self.clamped += 1
        return states, (rates if self.feedforward else [0.0] * len(rates))


class Wpilib:
    """toSwerveModuleStates + desaturateWheelSpeeds + optimize (+ cosineScale), real wpimath."""

    def __init__(self, robot: Robot = EXAMPLE, cosine: bool = False) -> None:
        self.kin = SwerveDrive4Kinematics(*robot.locations)
        self.speed_max = robot.speed_max
        self.cosine = cosine
        self.name = "cosine" if cosine else "wpilib"
        self.backend = _version("robotpy-wpimath")

    def __call__(self, speeds, measured, t):
        states = SwerveDrive4Kinematics.desaturateWheelSpeeds(self.kin.toSwerveModuleStates(speeds), self.speed_max)
        for s, m in zip(states, measured):
            s.optimize(m.angle)
            if self.cosine:
                s.cosineScale(m.angle)
        return list(states), [0.0] * len(states)


class PathPlanner:
    """PathPlannerLib's SwerveSetpointGenerator, the previous setpoint fed back."""

    name = "pathplanner"

    def __init__(self, robot: Robot = EXAMPLE) -> None:
        from pathplannerlib.util import DriveFeedforwards
        from pathplannerlib.util.swerve import SwerveSetpoint, SwerveSetpointGenerator
        from swmr.simulation.baselines import pathplanner_config

        self.gen = SwerveSetpointGenerator(pathplanner_config(frc_model(robot)), robot.steer_rate_max)
        zeros = [0.0] * 4
        self.prev = SwerveSetpoint(ChassisSpeeds(), [SwerveModuleState(0.0, Rotation2d(0.0)) for _ in range(4)],
                                   DriveFeedforwards(zeros, zeros, zeros, zeros, zeros))
        self.backend = _version("robotpy-pathplannerlib")

    errors = 0  # periods where generateSetpoint raised (its previous setpoint is then held)

    def __call__(self, speeds, measured, t):
        try:
            self.prev = self.gen.generateSetpoint(self.prev, speeds, DT)
        except ValueError:  # "math domain error" in its _findDriveMaxS, seen at full speed
            self.errors += 1
        return list(self.prev.module_states), [0.0] * 4


CONTROLLERS: dict[str, Callable[[Robot], object]] = {
    "swmr.frc": SwmrFrc,
    "swmr.frc+ff": lambda robot: SwmrFrc(robot, feedforward=True),
    "wpilib": Wpilib,
    "cosine": lambda robot: Wpilib(robot, cosine=True),
    "pathplanner": PathPlanner,
}
# The column the targets are for: swmr.frc wired as the how-to's snippet and drivetrain.py are.
HEADLINE = "swmr.frc"


def _version(dist: str) -> str:
    from importlib.metadata import version

    return f"{dist} {version(dist)}"


# --- modules and chassis -----------------------------------------------------------------------


class ModuleModel:
    """The steer position loop and the drive velocity loop of every module (1 ms substeps): the
    steer rate is the feed-forward plus min(K_p |e|, sqrt(2 a_max |e|)) toward the target, then
    the motor's rate and acceleration limits; the wheel speed a first-order lag on the target
    (clamped at the free speed), its change clamped at drive_accel_max (the current limit)."""

    def __init__(self, robot: Robot = EXAMPLE, setting: ModuleSetting = MODULES["soft"]) -> None:
        n = len(robot.hips)
        self.robot, self.setting = robot, setting
        self.steer_rates = [0.0] * n  # [rad/s] the steer motors' rates
        self.speeds = [0.0] * n  # [m/s] the drive loops' set-points after the lag

    def commands(self, angles, targets, ff) -> tuple[list[float], list[float]]:
        """Steer rates [rad/s] and wheel speed set-points [m/s] for the next substep."""
        rb, h = self.robot, SUBSTEP
        vmax, amax, kp = rb.steer_rate_max, rb.steer_accel_max, self.setting.steer_kp
        lag = 1.0 - math.exp(-h / self.setting.drive_tau)
        dv_max = rb.drive_accel_max * h
        rates = []
        for i, (a, (target_angle, target_speed), f) in enumerate(zip(angles, targets, ff)):
            e = math.remainder(target_angle - a, 2.0 * math.pi)
            want = f + math.copysign(min(kp * abs(e), math.sqrt(2.0 * amax * abs(e))), e)
            prev = self.steer_rates[i]
            rate = max(-vmax, min(vmax, max(prev - amax * h, min(prev + amax * h, want))))
            self.steer_rates[i] = rate
            rates.append(rate)
            goal = max(-rb.speed_max, min(rb.speed_max, target_speed))
            self.speeds[i] += max(-dv_max, min(dv_max, (goal - self.speeds[i]) * lag))
        return rates, list(self.speeds)


class KinematicChassis:
    """Modules that do what their loops command; the base moves with the least-squares twist of
    the module velocities (wpimath's toChassisSpeeds), the rest is slip."""

    name = "kinematic"

    def __init__(self, heading: float, robot: Robot = EXAMPLE) -> None:
        self.hips = robot.hips
        n = len(self.hips)
        self.angles, self.speeds = [0.0] * n, [0.0] * n
        self.pose = [0.0, 0.0, heading]
        self.twist = (0.0, 0.0, 0.0)
        self.lateral = [0.0] * n
        self.longitudinal = [0.0] * n  # [m/s] hip velocity along the wheel minus the wheel speed
        self.steer_rates = [0.0] * n
        self._den = sum(x * x + y * y for x, y in self.hips)

    def step(self, steer_rates, speeds) -> None:
        h = SUBSTEP
        self.angles = [a + h * r for a, r in zip(self.angles, steer_rates)]
        self.speeds, self.steer_rates = list(speeds), list(steer_rates)
        u = [(s * math.cos(a), s * math.sin(a)) for s, a in zip(speeds, self.angles)]
        n = len(u)
        vx, vy = sum(x for x, _ in u) / n, sum(y for _, y in u) / n  # hips centred on the base
        w = sum(hx * uy - hy * ux for (hx, hy), (ux, uy) in zip(self.hips, u)) / self._den
        self.twist = (vx, vy, w)
        hv = [hip_velocity(self.twist, hp) for hp in self.hips]
        self.lateral = [dot(v, (-math.sin(a), math.cos(a))) for v, a in zip(hv, self.angles)]
        self.longitudinal = [dot(v, (math.cos(a), math.sin(a))) - s for v, a, s in zip(hv, self.angles, speeds)]
        x, y, th = self.pose
        c, s = math.cos(th + 0.5 * h * w), math.sin(th + 0.5 * h * w)
        self.pose = [x + h * (c * vx - s * vy), y + h * (s * vx + c * vy), th + h * w]


class MujocoChassis:
    """swmr's MuJoCo plant: the loops' steer rates and wheel speeds as joint velocity set-points."""

    name = "mujoco"

    def __init__(self, heading: float, robot: Robot = EXAMPLE) -> None:
        from swmr.simulation.mjsim import MujocoPlant

        self.model = frc_model(robot)
        self.plant = MujocoPlant()
        js = self.plant.reset(self.model, [0.0] * len(robot.hips))
        self.heading0 = heading
        self._read(js)

    def _read(self, js) -> None:
        rw = self.model.wheel_radius
        self.angles = list(js.steer_angles)
        self.speeds = [p * rw for p in js.drive_rates]
        self.steer_rates = list(js.steer_rates)
        gt = self.plant.ground_truth()
        self.twist = gt["twist"]
        x, y, yaw = gt["pose"]
        self.pose = [x, y, yaw + self.heading0]
        self.lateral = gt["slip_lateral"]
        self.longitudinal = gt.get("slip_longitudinal", [0.0] * len(self.lateral))

    def step(self, steer_rates, speeds) -> None:
        rw = self.model.wheel_radius
        self._read(self.plant.step(steer_rates, [s / rw for s in speeds], SUBSTEP))


PLANTS = {"kinematic": KinematicChassis, "mujoco": MujocoChassis}


# --- a run and its figures -----------------------------------------------------------------------


def run(script: Script, make_controller, plant: str, robot: Robot = EXAMPLE,
        setting: ModuleSetting = MODULES["soft"]) -> dict:
    ctrl = make_controller(robot)
    chassis = PLANTS[plant](script.heading0, robot)
    modules = ModuleModel(robot, setting)
    n = len(robot.hips)
    steps = int(round(script.duration / DT))
    sub = int(round(DT / SUBSTEP))
    slip, slip_along = [0.0] * n, [0.0] * n
    signs = [0] * n
    # travel along the new command's direction after the step [m] (its minimum: backward motion)
    along = (0.0, 0.0)
    if script.step_time is not None and math.hypot(script.after[0], script.after[1]) > 0.0:
        k = math.hypot(script.after[0], script.after[1])
        along = (script.after[0] / k, script.after[1] / k)
    travel, backward = 0.0, 0.0
    reversals = 0
    stopped = 0.0
    peak_rate = peak_accel = 0.0
    prev_rates = list(chassis.steer_rates)
    settle_at = None  # the last substep time the twist was outside the band (after the step)
    heading_sq, heading_n = 0.0, 0
    t = 0.0
    rho = robot.rho
    for _ in range(steps):
        goal = achievable(script.command(t, chassis.pose[2]), robot)  # the same command for every controller
        measured = [SwerveModuleState(s, Rotation2d(a)) for s, a in zip(chassis.speeds, chassis.angles)]
        states, ff = ctrl(ChassisSpeeds(*goal), measured, t)
        targets = [(s.angle.radians(), s.speed) for s in states]
        goal_norm = math.hypot(goal[0], goal[1], rho * goal[2])
        for _ in range(sub):
            rates, speeds = modules.commands(chassis.angles, targets, ff)
            chassis.step(rates, speeds)
            t += SUBSTEP
            slip = [s + SUBSTEP * abs(lat) for s, lat in zip(slip, chassis.lateral)]
            slip_along = [s + SUBSTEP * abs(lon) for s, lon in zip(slip_along, chassis.longitudinal)]
            for i, v in enumerate(chassis.speeds):
                sign = 1 if v > REVERSAL_SPEED else -1 if v < -REVERSAL_SPEED else 0
                if sign and signs[i] and sign != signs[i]:
                    reversals += 1
                if sign:
                    signs[i] = sign
            r = chassis.steer_rates
            peak_rate = max(peak_rate, max(abs(x) for x in r))
            peak_accel = max(peak_accel, max(abs(a - b) / SUBSTEP for a, b in zip(r, prev_rates)))
            prev_rates = list(r)
            tw = chassis.twist
            if script.step_time is not None and t > script.step_time + 1e-9:  # robot frame (small turn)
                travel += SUBSTEP * (tw[0] * along[0] + tw[1] * along[1])
                backward = min(backward, travel)
            norm = math.hypot(tw[0], tw[1], rho * tw[2])
            if goal_norm > 0.0 and norm < STOPPED_SHARE * goal_norm:
                stopped += SUBSTEP
            if script.step_time is not None and t > script.step_time + 1e-9:
                err = math.hypot(tw[0] - goal[0], tw[1] - goal[1], rho * (tw[2] - goal[2]))
                if err > SETTLE_SHARE * goal_norm:
                    settle_at = t
            if script.heading_hold and t >= HEADING_RMS_FROM - 1e-9:
                heading_sq += math.remainder(chassis.pose[2], 2 * math.pi) ** 2
                heading_n += 1
    out = {
        "script": script.name, "controller": ctrl.name, "plant": plant, "backend": ctrl.backend,
        "robot": robot.name, "modules": setting.name,
        "side_slip": sum(slip) / n, "along_slip": sum(slip_along) / n, "reversals": reversals, "stopped": stopped,
        "peak_steer_rate": peak_rate, "peak_steer_accel": peak_accel, "reverses": script.reverses(robot),
        "time_to_command": None, "heading_rms_deg": None, "step": script.step_time is not None,
        "backward": -backward, "errors": getattr(ctrl, "errors", 0), "clamped_share": getattr(ctrl, "clamped", 0) / steps if hasattr(ctrl, "clamped") else None,
    }
    if script.step_time is not None:
        end = script.duration
        # from when on the twist stays in the band; inf if it is still outside at the end
        out["time_to_command"] = (0.0 if settle_at is None else settle_at - script.step_time) \
            if settle_at is None or settle_at < end - 0.5 * SUBSTEP else math.inf
    if heading_n:
        out["heading_rms_deg"] = math.degrees(math.sqrt(heading_sq / heading_n))
    return out


def _num(x, fmt: str) -> str:
    if x is None:
        return "-"
    if x == math.inf:
        return "never"
    return format(x, fmt)


def table(rows: list[dict]) -> str:
    head = (f"{'script':19} {'controller':12} {'side slip [m]':>13} {'t 10% [s]':>9} {'reversals':>9} "
            f"{'stopped [s]':>11} {'peak steer [rad/s, rad/s2]':>26} {'heading RMS [deg]':>17} "
            f"{'along slip [m]':>14} {'backward [m]':>12} {'clamped':>7}")
    lines = [head]
    for r in rows:
        peak = f"{r['peak_steer_rate']:.1f} / {r['peak_steer_accel']:.0f}"
        clamped = "-" if r["clamped_share"] is None else f"{100 * r['clamped_share']:.1f}%"
        lines.append(
            f"{r['script']:19} {r['controller']:12} {r['side_slip']:13.4f} {_num(r['time_to_command'], '9.2f'):>9} "
            f"{r['reversals']:9d} {r['stopped']:11.2f} {peak:>26} {_num(r['heading_rms_deg'], '.3f'):>17} "
            f"{r['along_slip']:14.4f} {r['backward']:12.4f} {clamped:>7}"
        )
    return "\n".join(lines)


def targets(rows: list[dict], plant: str, robot: str = "example", modules: str = "soft",
            headline: str | None = None) -> list[tuple[str, bool, str]]:
    """(target, met, the scripts that miss it) for the headline swmr.frc column against
    PathPlannerLib, on one plant, robot and module setting."""
    name = headline or HEADLINE
    mine = [r for r in rows if r["plant"] == plant and r.get("robot", "example") == robot
            and r.get("modules", "soft") == modules]
    ours = {r["script"]: r for r in mine if r["controller"] == name}
    pp = {r["script"]: r for r in mine if r["controller"] == "pathplanner"}
    out = []
    if ours and pp:
        miss = [f"{s} {ours[s]['side_slip']:.2g} > {pp[s]['side_slip']:.2g} m" for s in ours
                if s in pp and ours[s]["side_slip"] > pp[s]["side_slip"] + SLIP_RESOLUTION]
        out.append((f"{name} side slip <= PathPlannerLib's on every script", not miss, "; ".join(miss)))
        miss = [f"{s} {_num(ours[s]['time_to_command'], '.3f')} > {_num(pp[s]['time_to_command'], '.3f')} s"
                for s in ours if ours[s]["step"] and s in pp
                and ours[s]["time_to_command"] > pp[s]["time_to_command"] + SUBSTEP + 1e-9]
        out.append((f"{name} time to 10 % of the new command <= PathPlannerLib's on every step script",
                    not miss, "; ".join(miss)))
    if ours:
        hold = [r for r in ours.values() if r["heading_rms_deg"] is not None]
        miss = [f"{r['heading_rms_deg']:.3f} deg" for r in hold if r["heading_rms_deg"] > 0.2]
        out.append((f"{name} heading-hold RMS error <= 0.2 deg", bool(hold) and not miss, "; ".join(miss)))
        miss = [f"{s} {r['reversals']}" for s, r in ours.items() if not r["reverses"] and r["reversals"]]
        out.append((f"{name}: no wheel reversal where the command does not reverse", not miss, "; ".join(miss)))
        miss = [f"{s} {r['backward']:.3f} m" for s, r in ours.items()
                if "spin>forward" in s and r["backward"] > BACKWARD_RESOLUTION]
        out.append((f"{name}: no backward motion on spin -> forward", not miss, "; ".join(miss)))
        total = [r["clamped_share"] for r in ours.values() if r["clamped_share"] is not None]
        share = sum(total) / len(total) if total else 0.0
        worst = [f"{s} {100 * r['clamped_share']:.1f} %" for s, r in ours.items()
                 if r["clamped_share"] is not None and r["clamped_share"] > CLAMPED_SHARE_MAX]
        out.append((f"{name}: DRIVE_CLAMPED <= 1 % of periods (all scripts: {100 * share:.2f} %)",
                    share <= CLAMPED_SHARE_MAX, "; ".join(worst)))
    return out


DOC = pathlib.Path(__file__).resolve().parents[2] / "docs" / "howto" / "frc.md"
DOC_START, DOC_END = "<!-- compare_frc: start -->", "<!-- compare_frc: end -->"
DOC_SCRIPTS = {"forward>sideways": "forward → sideways", "forward>backward": "forward → backward",
               "spin>forward": "spin → forward", "forward>fwd+spin": "forward → forward + spin",
               "rotation-flip@3m/s": "rotation flip at 3 m/s", "zero>diagonal": "zero → full diagonal",
               "noisy-stick": "noisy stick (10 s)", "heading-hold": "heading hold: RMS after 4 s, side slip",
               "full:fwd>half+spin": "full: forward → half + spin 2π", "full:spin>forward": "full: spin 2π → forward",
               "full:forward>spin": "full: forward → spin 2π", "full:sideways>fwd": "full: sideways → forward",
               "full:fwd>sideways": "full: forward → sideways", "full:noisy-stick": "full: noisy stick (10 s)",
               "full:heading-hold": "full: heading hold, RMS after 4 s, side slip"}


def machine_line() -> str:
    """The machine, the software and the date the figures were measured on
    (benchmarks/measured.py's machine line, with the peer libraries' versions)."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "benchmarks"))
    from measured import Machine

    return Machine().line("python examples/frc/compare_frc.py --write-docs").rstrip("*").rstrip(".") + \
        f"; {_version('robotpy-wpimath')}, {_version('robotpy-pathplannerlib')}.*"


def markdown(rows: list[dict], plants: list[str], names: list[str], machine: str) -> str:
    """The per-script table (side slip [m], time to the new command, reversals) of every
    controller on every plant, a block per robot and module setting, and the targets, as the
    how-to shows them."""
    def cell(r):
        slip = f"{r['side_slip']:.2g}" if r["side_slip"] >= 1e-4 else f"{r['side_slip']:.4f}"
        if r["heading_rms_deg"] is not None:
            return f"{r['heading_rms_deg']:.3f}°, {slip}"
        t = "" if r["time_to_command"] is None else f", {_num(r['time_to_command'], '.2f')} s"
        return f"{slip}{t}, {r['reversals']}"

    groups = list(dict.fromkeys((r.get("robot", "example"), r.get("modules", "soft")) for r in rows))
    by = {(r["plant"], r.get("robot", "example"), r.get("modules", "soft"), r["script"], r["controller"]): r for r in rows}
    cols = [(p, n) for p in plants for n in names]
    head = "| script | " + " | ".join(f"{p}: {n}" for p, n in cols) + " |"
    lines = [machine, "", "Cells: side slip [m], time to 10 % of the new command [s], wheel reversals "
             "(heading hold: RMS heading error after 4 s, side slip).", ""]
    for robot, modules in groups:
        setting = MODULES[modules]
        lines += [f"**{robot} robot, {modules} modules** (steer loop {setting.steer_kp:g} /s, drive "
                  f"{1000 * setting.drive_tau:g} ms):", "", head, "|" + "---|" * (len(cols) + 1)]
        for script, label in DOC_SCRIPTS.items():
            if any((p, robot, modules, script, n) in by for p, n in cols):
                lines.append(f"| {label} | " + " | ".join(
                    cell(by[(p, robot, modules, script, n)]) if (p, robot, modules, script, n) in by else "—"
                    for p, n in cols) + " |")
        lines.append("")
        for p in plants:
            for name, met, why in targets(rows, p, robot, modules):
                lines.append(f"* {p}, {robot}, {modules}: {name}: **{'met' if met else 'not met'}**"
                             + (f" ({why})" if why else ""))
        lines.append("")
    return "\n".join(lines).rstrip("\n")


def write_docs(text: str, doc: pathlib.Path = DOC) -> None:
    """Replace the measured block of the FRC how-to (between its two markers) with ``text``."""
    page = doc.read_text()
    a, b = page.find(DOC_START), page.find(DOC_END)
    if a < 0 or b < a:
        raise SystemExit(f"compare_frc.py: {doc} has no {DOC_START} ... {DOC_END} block")
    doc.write_text(page[: a + len(DOC_START)] + "\n" + text + "\n" + page[b:])


def installed_plants() -> tuple[list[str], list[str]]:
    """The plants that can run here, and the skipped ones with the reason."""
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return ["kinematic"], ['mujoco (MuJoCo is not installed: pip install "swmr[sim]")']
    return ["kinematic", "mujoco"], []


def benchmark_rows(plants: list[str], stress_steps: int) -> str:
    """The paper's benchmark and a random stress run in swmr's harness (steer-rate plants)."""
    from swmr.simulation.baselines import CosineScaled, PathPlannerSetpoint, PerWheelIK
    from swmr.front.compare import compare

    base = swmr.ControllerParams(dt=DT)

    class FrcInHarness:
        """SwerveController behind swmr's controller interface: the steer-rate feed-forward as
        the steer command and the module states' speeds as the drive command."""

        backend = f"swmr {swmr.__version__} (swmr.frc)"

        def __init__(self, model):
            self.model, self.t = model, 0.0
            self.frc = SwerveController([Translation2d(x, y) for x, y in model.hip_positions],
                                        steer_rate_max=model.steer_rate_max, steer_accel_max=model.steer_accel_max,
                                        wheel_radius=model.wheel_radius, dt=DT,
                                        drive_speed_max=model.drive_rate_max * model.wheel_radius,
                                        drive_accel_max=model.drive_accel_max * model.wheel_radius,
                                        clock=lambda: self.t)
            self.params = self.frc.params

        def reset(self, steer_angles=None):
            self.frc.reset([Rotation2d(a) for a in (steer_angles or [0.0] * self.model.num_wheels)])

        def step(self, twist_des, twist_acc_des=None, measured=None):
            rw = self.model.wheel_radius
            meas = [SwerveModuleState(p * rw, Rotation2d(b)) for b, p in zip(measured.steer_angles, measured.drive_rates)]
            self.t += DT
            states, _ = self.frc.calculate(ChassisSpeeds(*twist_des), meas)
            return dataclasses.replace(self.frc.last_output, drive_rates=tuple(s.speed / rw for s in states))

    configs = {"swmr.frc": FrcInHarness, "wpilib": lambda m: PerWheelIK(m, base),
               "cosine": lambda m: CosineScaled(m, base), "pathplanner": lambda m: PathPlannerSetpoint(m, base)}
    rows = compare(frc_model(), configs, plants=plants, stress_steps=stress_steps)
    lines = [f"{'controller':12} {'scenario':9} {'plant':7} {'slip RMS':>9} {'slip max':>9} {'stopped':>8} {'settle':>7}"]
    for r in rows:
        settle = "-" if r.get("settle_time_sum") is None else f"{r['settle_time_sum']:.2f}"
        lines.append(f"{r['config']:12} {r['scenario']:9} {r['plant']:7} {r['lateral_slip_rms']:9.4f} "
                     f"{r['lateral_slip_max']:9.3f} {r['frozen_fraction']:8.3f} {settle:>7}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plants", help="kinematic,mujoco (default: every installed one)")
    ap.add_argument("--controllers", default="swmr.frc,swmr.frc+ff,wpilib,pathplanner",
                    help=f"a subset of {','.join(CONTROLLERS)}")
    ap.add_argument("--scripts", help="a subset of the script names (default: all)")
    ap.add_argument("--robots", default=",".join(ROBOTS), help=f"a subset of {','.join(ROBOTS)}")
    ap.add_argument("--modules", default=",".join(MODULES), help=f"module settings, a subset of {','.join(MODULES)}")
    ap.add_argument("--benchmark", action="store_true", help="also the paper benchmark and a stress run (swmr.front.compare)")
    ap.add_argument("--stress-steps", type=int, default=2000)
    ap.add_argument("--write-docs", action="store_true",
                    help="also write the table into docs/howto/frc.md (between its markers)")
    args = ap.parse_args(argv)
    available, skipped = installed_plants()
    if args.plants:
        plants = args.plants.split(",")
        for p in plants:
            if p not in PLANTS:
                ap.error(f"--plants: {p!r} is not one of {', '.join(PLANTS)}")
            if p not in available:
                ap.error(f"--plants {p}: {skipped[0]}")
        skipped = []
    else:
        plants = available
    names = args.controllers.split(",")
    for n in names:
        if n not in CONTROLLERS:
            ap.error(f"--controllers: {n!r} is not one of {', '.join(CONTROLLERS)}")
    robots = args.robots.split(",")
    for r in robots:
        if r not in ROBOTS:
            ap.error(f"--robots: {r!r} is not one of {', '.join(ROBOTS)}")
    settings = args.modules.split(",")
    for m in settings:
        if m not in MODULES:
            ap.error(f"--modules: {m!r} is not one of {', '.join(MODULES)}")
    known = {s.name for r in robots for s in scripts(ROBOTS[r])}
    wanted = args.scripts.split(",") if args.scripts else None
    if wanted:
        unknown = [w for w in wanted if w not in known]
        if unknown:
            ap.error(f"--scripts: unknown {', '.join(unknown)} (known: {', '.join(sorted(known))})")
    rows = [run(s, CONTROLLERS[n], p, ROBOTS[r], MODULES[m]) for p in plants for r in robots for m in settings
            for s in scripts(ROBOTS[r]) if not wanted or s.name in wanted for n in names]
    backends = {r["controller"]: r["backend"] for r in rows}
    print("controllers: " + "; ".join(f"{k}: {v}" for k, v in backends.items()))
    for r in rows:
        if r["errors"]:
            print(f"note: {r['controller']} raised ValueError on {r['errors']} periods of {r['script']} "
                  f"({r['plant']}, {r['robot']}, {r['modules']}); its previous setpoint was held")
    if skipped:
        print("skipped: " + "; ".join(skipped))
    for p in plants:
        for r in robots:
            for m in settings:
                print(f"\nplant: {p}, robot: {r}, modules: {m}")
                print(table([x for x in rows if x["plant"] == p and x["robot"] == r and x["modules"] == m]))
                for name, met, why in targets(rows, p, r, m):
                    print(f"  target: {name}: {'met' if met else 'not met'}" + (f" ({why})" if why else ""))
    if args.write_docs:
        write_docs(markdown(rows, plants, names, machine_line()))
        print(f"\nwrote the table into {DOC}")
    if args.benchmark:
        swmr_plants = ["ideal", "lag"] + (["mujoco"] if "mujoco" in available else [])
        print("\nswmr's harness (steer-rate plants): paper benchmark and random stress")
        print(benchmark_rows(swmr_plants, args.stress_steps))
    return 0


if __name__ == "__main__":
    sys.exit(main())
