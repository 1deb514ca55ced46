"""swmr.frc against WPILib and PathPlannerLib on the scripts a driver produces.

    python examples/frc/compare_frc.py [--plants kinematic,mujoco] [--controllers swmr.frc,wpilib,pathplanner]
                                       [--scripts NAME,...] [--benchmark]

The robot is drivetrain.py's (hips +-0.29 m, r_w = 0.0508 m, steer 12 rad/s and 150 rad/s^2,
3 m/s, 8 m/s^2), driven at the TimedRobot period (20 ms) by each controller as a team would
use it, in wpimath's types:

* ``swmr.frc``: ``SwerveController.calculate(speeds, measured)`` with the wheels' grip
  (``contact_accel_max`` = 9.81 m/s^2, the friction PathPlannerLib is configured with), its
  states given to the module loops as the others' are; ``swmr.frc+ff``: the same, plus its steer-rate
  feed-forward added to the steer loop (which makes the steer lead a drive loop that is not
  fed forward: more side slip here, see the table);
* ``wpilib``: ``toSwerveModuleStates`` + ``desaturateWheelSpeeds`` + ``optimize`` (real
  wpimath); ``cosine``: the same with ``cosineScale``;
* ``pathplanner``: PathPlannerLib's ``SwerveSetpointGenerator.generateSetpoint`` (real
  robotpy-pathplannerlib, configured by ``swmr.baselines.pathplanner_config``), its previous
  setpoint fed back as PathPlannerLib documents.

Each module (``ModuleModel``), at 1 ms substeps: a steer position loop on the returned angle
(the feed-forward plus min(K_p |e|, sqrt(2 a_max |e|)) toward the target, K_p = 25 /s, then the
motor's rate and acceleration limits) and a drive velocity loop, a first-order lag of 50 ms on
the returned speed (clamped at the 3 m/s free speed). The chassis is either ``kinematic``
(the base twist is the least-squares fit of the module velocities, the misfit is the side slip)
or ``mujoco`` (swmr's MuJoCo plant, the loops' rates as its joint velocity set-points; needs the
``sim`` extra). By default every plant that is installed runs, and the ones skipped are named.

The scripts (robot-relative unless said; v = 2.5 m/s): six steps held 2 s each after 2 s of
the first command (forward -> sideways, forward -> backward, spin -> forward, forward ->
forward + spin, a rotation sign flip at 3 m/s, zero -> full diagonal), a 10 s noisy stick
(forward at v, rotation redrawn every 0.1 s in +-v/6 rad/s), and a field-relative heading-hold
loop (field-relative v along the field's x, rotation = 4 /s x heading error, from 5 deg).

Printed per script and controller: side slip [m] (per module, the integral of |lateral contact
velocity|, averaged over the modules), the time to 10 % of the new command [s] (after the
step, from when on the base twist stays within 10 % of the command as the drive limit scales
it, ||(vx, vy, rho omega)||, rho the hip radius), wheel reversals (a module's wheel speed
changing sign, beyond +-0.05 m/s), stopped time [s] (commanded to move, base slower than 5 %
of that), peak steer rate [rad/s] and acceleration [rad/s^2] of the modules (as the plant
reports them: on MuJoCo the joints' velocities, whose differences at 1 ms include the servo's
own overshoot of the commanded rate), and the RMS
heading error [deg] of the heading hold after 4 s. Then the targets, met or not met:
swmr.frc's side slip <= PathPlannerLib's on every script (to 1 um), its time to the new
command <= PathPlannerLib's on every step script (to the 1 ms substep), heading-hold RMS <= 0.2
deg, no reversal where the command does not reverse (no module's exact velocity turning by
more than 90 deg).

``--benchmark`` also runs the paper's benchmark, a random stress run and 60 s of full-stick
steps in swmr's own harness (``swmr.compare``, steer-rate plants ideal / lag / mujoco).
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
V = 2.5  # [m/s] the scripts' speed
STEER_KP = 25.0  # [1/s] steer position loop gain
DRIVE_TAU = 0.05  # [s] drive velocity loop time constant
REVERSAL_SPEED = 0.05  # [m/s] a wheel speed beyond +-this counts for reversals
STOPPED_SHARE = 0.05  # base slower than this share of the command: stopped
SETTLE_SHARE = 0.10  # "time to 10 % of the new command"
HEADING_KP = 4.0  # [1/s] heading-hold loop
HEADING_START = math.radians(5.0)  # [rad]
HEADING_RMS_FROM = 4.0  # [s]
SLIP_RESOLUTION = 1e-6  # [m] side slips closer than this are equal (round-off of the chassis fit)
GRIP = 9.81 * 1.0  # [m/s^2] mu g: the wheels' grip, PathPlannerLib's wheelCOF (1.0) x g, for swmr.frc too
HIPS = [(t.x, t.y) for t in drivetrain.LOCATIONS]
RHO = max(math.hypot(x, y) for x, y in HIPS)  # [m] weight of omega in the twist norm


def frc_model() -> swmr.RobotModel:
    r = drivetrain.WHEEL_RADIUS
    return swmr.RobotModel(
        name="frc_example",
        hip_positions=HIPS,
        steer_offset=0.0,
        wheel_radius=r,
        steer_rate_max=drivetrain.STEER_RATE_MAX,
        steer_accel_max=drivetrain.STEER_ACCEL_MAX,
        drive_rate_max=drivetrain.MAX_SPEED / r,
        drive_accel_max=drivetrain.DRIVE_ACCEL_MAX / r,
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

    @property
    def reverses(self) -> bool:
        """Some module's exact velocity turns by more than 90 deg between the commands (or a
        noisy stick / heading hold: never)."""
        if self.step_time is None:
            return False
        return any(dot(hip_velocity(self.before, h), hip_velocity(self.after, h)) < 0.0 for h in HIPS)


def hip_velocity(twist: Twist, hip: tuple[float, float]) -> tuple[float, float]:
    vx, vy, w = twist
    return (vx - w * hip[1], vy + w * hip[0])


def dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1]


def achievable(twist: Twist) -> Twist:
    """The command scaled uniformly (ICR kept) so no module exceeds the 3 m/s free speed: what
    every controller here aims for."""
    top = max(math.hypot(*hip_velocity(twist, h)) for h in HIPS)
    k = drivetrain.MAX_SPEED / top if top > drivetrain.MAX_SPEED else 1.0
    return (k * twist[0], k * twist[1], k * twist[2])


def step_script(name: str, before: Twist, after: Twist, hold: float = 2.0) -> Script:
    return Script(name, 2 * hold, lambda t, _h: before if t < hold else after, hold, before, after)


def noisy_stick(duration: float = 10.0, seed: int = 0) -> Script:
    rng = random.Random(seed)
    draws = [rng.uniform(-V / 6, V / 6) for _ in range(int(duration / 0.1) + 1)]
    return Script("noisy-stick", duration, lambda t, _h: (V, 0.0, draws[int(t / 0.1 + 1e-9)]))


def heading_hold(duration: float = 8.0) -> Script:
    def command(t: float, heading: float) -> Twist:
        omega = max(-math.pi, min(math.pi, HEADING_KP * math.remainder(0.0 - heading, 2 * math.pi)))
        c = ChassisSpeeds.fromFieldRelativeSpeeds(V, 0.0, omega, Rotation2d(heading))
        return (c.vx, c.vy, c.omega)

    return Script("heading-hold", duration, command, heading0=HEADING_START, heading_hold=True)


def scripts() -> list[Script]:
    full = drivetrain.MAX_SPEED / math.sqrt(2.0)
    return [
        step_script("forward>sideways", (V, 0.0, 0.0), (0.0, V, 0.0)),
        step_script("forward>backward", (V, 0.0, 0.0), (-V, 0.0, 0.0)),
        step_script("spin>forward", (0.0, 0.0, math.pi), (V, 0.0, 0.0)),
        step_script("forward>fwd+spin", (V, 0.0, 0.0), (V, 0.0, math.pi)),
        step_script("rotation-flip@3m/s", (3.0, 0.0, 3.0 / 6), (3.0, 0.0, -3.0 / 6)),
        step_script("zero>diagonal", (0.0, 0.0, 0.0), (full, full, 0.0)),
        noisy_stick(),
        heading_hold(),
    ]


# --- the controllers, as a drivetrain calls them ------------------------------------------------


class SwmrFrc:
    """swmr.frc.SwerveController: its module states (and, with ``feedforward``, its steer-rate
    feed-forward for the steer loop)."""

    def __init__(self, feedforward: bool = False) -> None:
        self.feedforward = feedforward
        self.name = "swmr.frc+ff" if feedforward else "swmr.frc"
        self.t = 0.0
        self.ctrl = SwerveController(drivetrain.LOCATIONS, steer_rate_max=drivetrain.STEER_RATE_MAX,
                                     steer_accel_max=drivetrain.STEER_ACCEL_MAX, wheel_radius=drivetrain.WHEEL_RADIUS,
                                     dt=DT, drive_speed_max=drivetrain.MAX_SPEED,
                                     drive_accel_max=drivetrain.DRIVE_ACCEL_MAX, clock=lambda: self.t,
                                     contact_accel_max=GRIP)
        self.backend = f"swmr {swmr.__version__} ({self.ctrl.backend})"

    def __call__(self, speeds, measured, t):
        self.t = t
        states, rates = self.ctrl.calculate(speeds, measured)
        return states, (rates if self.feedforward else [0.0] * len(rates))


class Wpilib:
    """toSwerveModuleStates + desaturateWheelSpeeds + optimize (+ cosineScale), real wpimath."""

    def __init__(self, cosine: bool = False) -> None:
        self.kin = SwerveDrive4Kinematics(*drivetrain.LOCATIONS)
        self.cosine = cosine
        self.name = "cosine" if cosine else "wpilib"
        self.backend = _version("robotpy-wpimath")

    def __call__(self, speeds, measured, t):
        states = SwerveDrive4Kinematics.desaturateWheelSpeeds(self.kin.toSwerveModuleStates(speeds),
                                                              drivetrain.MAX_SPEED)
        for s, m in zip(states, measured):
            s.optimize(m.angle)
            if self.cosine:
                s.cosineScale(m.angle)
        return list(states), [0.0] * len(states)


class PathPlanner:
    """PathPlannerLib's SwerveSetpointGenerator, the previous setpoint fed back."""

    name = "pathplanner"

    def __init__(self) -> None:
        from pathplannerlib.util import DriveFeedforwards
        from pathplannerlib.util.swerve import SwerveSetpoint, SwerveSetpointGenerator
        from swmr.baselines import pathplanner_config

        self.gen = SwerveSetpointGenerator(pathplanner_config(frc_model()), drivetrain.STEER_RATE_MAX)
        zeros = [0.0] * 4
        self.prev = SwerveSetpoint(ChassisSpeeds(), [SwerveModuleState(0.0, Rotation2d(0.0)) for _ in range(4)],
                                   DriveFeedforwards(zeros, zeros, zeros, zeros, zeros))
        self.backend = _version("robotpy-pathplannerlib")

    def __call__(self, speeds, measured, t):
        self.prev = self.gen.generateSetpoint(self.prev, speeds, DT)
        return list(self.prev.module_states), [0.0] * 4


CONTROLLERS: dict[str, Callable[[], object]] = {
    "swmr.frc": SwmrFrc,
    "swmr.frc+ff": lambda: SwmrFrc(feedforward=True),
    "wpilib": Wpilib,
    "cosine": lambda: Wpilib(cosine=True),
    "pathplanner": PathPlanner,
}


def _version(dist: str) -> str:
    from importlib.metadata import version

    return f"{dist} {version(dist)}"


# --- modules and chassis -----------------------------------------------------------------------


class ModuleModel:
    """The steer position loop and the drive velocity loop of every module (1 ms substeps)."""

    def __init__(self, n: int) -> None:
        self.steer_rates = [0.0] * n  # [rad/s] the steer motors' rates
        self.speeds = [0.0] * n  # [m/s] the drive loops' set-points after the lag

    def commands(self, angles, targets, ff) -> tuple[list[float], list[float]]:
        """Steer rates [rad/s] and wheel speed set-points [m/s] for the next substep."""
        vmax, amax, h = drivetrain.STEER_RATE_MAX, drivetrain.STEER_ACCEL_MAX, SUBSTEP
        lag = 1.0 - math.exp(-h / DRIVE_TAU)
        rates = []
        for i, (a, (target_angle, target_speed), f) in enumerate(zip(angles, targets, ff)):
            e = math.remainder(target_angle - a, 2.0 * math.pi)
            want = f + math.copysign(min(STEER_KP * abs(e), math.sqrt(2.0 * amax * abs(e))), e)
            prev = self.steer_rates[i]
            rate = max(-vmax, min(vmax, max(prev - amax * h, min(prev + amax * h, want))))
            self.steer_rates[i] = rate
            rates.append(rate)
            goal = max(-drivetrain.MAX_SPEED, min(drivetrain.MAX_SPEED, target_speed))
            self.speeds[i] += (goal - self.speeds[i]) * lag
        return rates, list(self.speeds)


class KinematicChassis:
    """Modules that do what their loops command; the base moves with the least-squares twist of
    the module velocities (wpimath's toChassisSpeeds), the rest is slip."""

    name = "kinematic"

    def __init__(self, heading: float) -> None:
        n = len(HIPS)
        self.angles, self.speeds = [0.0] * n, [0.0] * n
        self.pose = [0.0, 0.0, heading]
        self.twist = (0.0, 0.0, 0.0)
        self.lateral = [0.0] * n
        self.steer_rates = [0.0] * n
        self._den = sum(x * x + y * y for x, y in HIPS)

    def step(self, steer_rates, speeds) -> None:
        h = SUBSTEP
        self.angles = [a + h * r for a, r in zip(self.angles, steer_rates)]
        self.speeds, self.steer_rates = list(speeds), list(steer_rates)
        u = [(s * math.cos(a), s * math.sin(a)) for s, a in zip(speeds, self.angles)]
        n = len(u)
        vx, vy = sum(x for x, _ in u) / n, sum(y for _, y in u) / n  # hips centred on the base
        w = sum(hx * uy - hy * ux for (hx, hy), (ux, uy) in zip(HIPS, u)) / self._den
        self.twist = (vx, vy, w)
        self.lateral = [dot(hip_velocity(self.twist, hp), (-math.sin(a), math.cos(a))) for hp, a in zip(HIPS, self.angles)]
        x, y, th = self.pose
        c, s = math.cos(th + 0.5 * h * w), math.sin(th + 0.5 * h * w)
        self.pose = [x + h * (c * vx - s * vy), y + h * (s * vx + c * vy), th + h * w]


class MujocoChassis:
    """swmr's MuJoCo plant: the loops' steer rates and wheel speeds as joint velocity set-points."""

    name = "mujoco"

    def __init__(self, heading: float) -> None:
        from swmr.mjsim import MujocoPlant

        self.model = frc_model()
        self.plant = MujocoPlant()
        js = self.plant.reset(self.model, [0.0] * len(HIPS))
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

    def step(self, steer_rates, speeds) -> None:
        rw = self.model.wheel_radius
        self._read(self.plant.step(steer_rates, [s / rw for s in speeds], SUBSTEP))


PLANTS = {"kinematic": KinematicChassis, "mujoco": MujocoChassis}


# --- a run and its figures -----------------------------------------------------------------------


def run(script: Script, make_controller, plant: str) -> dict:
    ctrl = make_controller()
    chassis = PLANTS[plant](script.heading0)
    modules = ModuleModel(len(HIPS))
    steps = int(round(script.duration / DT))
    sub = int(round(DT / SUBSTEP))
    slip = [0.0] * len(HIPS)
    signs = [0] * len(HIPS)
    reversals = 0
    stopped = 0.0
    peak_rate = peak_accel = 0.0
    prev_rates = list(chassis.steer_rates)
    settle_at = None  # the last substep time the twist was outside the band (after the step)
    heading_sq, heading_n = 0.0, 0
    t = 0.0
    for _ in range(steps):
        cmd = script.command(t, chassis.pose[2])
        measured = [SwerveModuleState(s, Rotation2d(a)) for s, a in zip(chassis.speeds, chassis.angles)]
        states, ff = ctrl(ChassisSpeeds(*cmd), measured, t)
        targets = [(s.angle.radians(), s.speed) for s in states]
        goal = achievable(cmd)
        goal_norm = math.hypot(goal[0], goal[1], RHO * goal[2])
        for _ in range(sub):
            rates, speeds = modules.commands(chassis.angles, targets, ff)
            chassis.step(rates, speeds)
            t += SUBSTEP
            slip = [s + SUBSTEP * abs(lat) for s, lat in zip(slip, chassis.lateral)]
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
            norm = math.hypot(tw[0], tw[1], RHO * tw[2])
            if goal_norm > 0.0 and norm < STOPPED_SHARE * goal_norm:
                stopped += SUBSTEP
            if script.step_time is not None and t > script.step_time + 1e-9:
                err = math.hypot(tw[0] - goal[0], tw[1] - goal[1], RHO * (tw[2] - goal[2]))
                if err > SETTLE_SHARE * goal_norm:
                    settle_at = t
            if script.heading_hold and t >= HEADING_RMS_FROM - 1e-9:
                heading_sq += math.remainder(chassis.pose[2], 2 * math.pi) ** 2
                heading_n += 1
    out = {
        "script": script.name, "controller": ctrl.name, "plant": plant, "backend": ctrl.backend,
        "side_slip": sum(slip) / len(slip), "reversals": reversals, "stopped": stopped,
        "peak_steer_rate": peak_rate, "peak_steer_accel": peak_accel, "reverses": script.reverses,
        "time_to_command": None, "heading_rms_deg": None, "step": script.step_time is not None,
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
            f"{'stopped [s]':>11} {'peak steer [rad/s, rad/s2]':>26} {'heading RMS [deg]':>17}")
    lines = [head]
    for r in rows:
        peak = f"{r['peak_steer_rate']:.1f} / {r['peak_steer_accel']:.0f}"
        lines.append(
            f"{r['script']:19} {r['controller']:12} {r['side_slip']:13.4f} {_num(r['time_to_command'], '9.2f'):>9} "
            f"{r['reversals']:9d} {r['stopped']:11.2f} {peak:>26} {_num(r['heading_rms_deg'], '.3f'):>17}"
        )
    return "\n".join(lines)


def targets(rows: list[dict], plant: str) -> list[tuple[str, bool, str]]:
    """(target, met, the scripts that miss it) for swmr.frc against PathPlannerLib."""
    ours = {r["script"]: r for r in rows if r["controller"] == "swmr.frc" and r["plant"] == plant}
    pp = {r["script"]: r for r in rows if r["controller"] == "pathplanner" and r["plant"] == plant}
    out = []
    if ours and pp:
        miss = [f"{s} {ours[s]['side_slip']:.2g} > {pp[s]['side_slip']:.2g} m" for s in ours
                if s in pp and ours[s]["side_slip"] > pp[s]["side_slip"] + SLIP_RESOLUTION]
        out.append(("swmr.frc side slip <= PathPlannerLib's on every script", not miss, "; ".join(miss)))
        miss = [f"{s} {_num(ours[s]['time_to_command'], '.3f')} > {_num(pp[s]['time_to_command'], '.3f')} s"
                for s in ours if ours[s]["step"] and s in pp
                and ours[s]["time_to_command"] > pp[s]["time_to_command"] + SUBSTEP + 1e-9]
        out.append(("swmr.frc time to 10 % of the new command <= PathPlannerLib's on every step script",
                    not miss, "; ".join(miss)))
    if ours:
        hold = [r for r in ours.values() if r["heading_rms_deg"] is not None]
        miss = [f"{r['heading_rms_deg']:.3f} deg" for r in hold if r["heading_rms_deg"] > 0.2]
        out.append(("swmr.frc heading-hold RMS error <= 0.2 deg", bool(hold) and not miss, "; ".join(miss)))
        miss = [f"{s} {r['reversals']}" for s, r in ours.items() if not r["reverses"] and r["reversals"]]
        out.append(("swmr.frc: no wheel reversal where the command does not reverse", not miss, "; ".join(miss)))
    return out


DOC = pathlib.Path(__file__).resolve().parents[2] / "docs" / "howto" / "frc.md"
DOC_START, DOC_END = "<!-- compare_frc: start -->", "<!-- compare_frc: end -->"
DOC_SCRIPTS = {"forward>sideways": "forward → sideways", "forward>backward": "forward → backward",
               "spin>forward": "spin → forward", "forward>fwd+spin": "forward → forward + spin",
               "rotation-flip@3m/s": "rotation flip at 3 m/s", "zero>diagonal": "zero → full diagonal",
               "noisy-stick": "noisy stick (10 s)", "heading-hold": "heading hold: RMS after 4 s, side slip"}


def machine_line() -> str:
    """The machine, the software and the date the figures were measured on
    (benchmarks/measured.py's machine line, with the peer libraries' versions)."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "benchmarks"))
    from measured import Machine

    return Machine().line("python examples/frc/compare_frc.py --write-docs").rstrip("*").rstrip(".") + \
        f"; {_version('robotpy-wpimath')}, {_version('robotpy-pathplannerlib')}.*"


def markdown(rows: list[dict], plants: list[str], names: list[str], machine: str) -> str:
    """The per-script table (side slip [m], time to the new command, reversals) of every
    controller on every plant, and the targets, as the how-to shows them."""
    def cell(r):
        slip = f"{r['side_slip']:.2g}" if r["side_slip"] >= 1e-4 else f"{r['side_slip']:.4f}"
        if r["heading_rms_deg"] is not None:
            return f"{r['heading_rms_deg']:.3f}°, {slip}"
        t = "" if r["time_to_command"] is None else f", {_num(r['time_to_command'], '.2f')} s"
        return f"{slip}{t}, {r['reversals']}"

    by = {(r["plant"], r["script"], r["controller"]): r for r in rows}
    cols = [(p, n) for p in plants for n in names]
    head = "| script | " + " | ".join(f"{p}: {n}" for p, n in cols) + " |"
    lines = [machine, "", "Cells: side slip [m], time to 10 % of the new command [s], wheel reversals "
             "(heading hold: RMS heading error after 4 s, side slip).", "", head,
             "|" + "---|" * (len(cols) + 1)]
    for script, label in DOC_SCRIPTS.items():
        if any((p, script, n) in by for p, n in cols):
            lines.append(f"| {label} | " + " | ".join(cell(by[(p, script, n)]) if (p, script, n) in by else "—"
                                                     for p, n in cols) + " |")
    lines.append("")
    for p in plants:
        for name, met, why in targets(rows, p):
            lines.append(f"* {p}: {name}: **{'met' if met else 'not met'}**" + (f" ({why})" if why else ""))
    return "\n".join(lines)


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
    from swmr.baselines import CosineScaled, PathPlannerSetpoint, PerWheelIK
    from swmr.compare import compare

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
    ap.add_argument("--benchmark", action="store_true", help="also the paper benchmark and a stress run (swmr.compare)")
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
    chosen = scripts()
    if args.scripts:
        wanted = args.scripts.split(",")
        unknown = [w for w in wanted if w not in {s.name for s in chosen}]
        if unknown:
            ap.error(f"--scripts: unknown {', '.join(unknown)} (known: {', '.join(s.name for s in chosen)})")
        chosen = [s for s in chosen if s.name in wanted]
    rows = [run(s, CONTROLLERS[n], p) for p in plants for s in chosen for n in names]
    backends = {r["controller"]: r["backend"] for r in rows}
    print("controllers: " + "; ".join(f"{k}: {v}" for k, v in backends.items()))
    if skipped:
        print("skipped: " + "; ".join(skipped))
    for p in plants:
        print(f"\nplant: {p}")
        print(table([r for r in rows if r["plant"] == p]))
        for name, met, why in targets(rows, p):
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
