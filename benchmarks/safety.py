"""Safe on a real robot: every figure of the safety promises against its target.

Measured with the public API only (``swmr.Controller``, ``ControllerParams.robust()``, the
plants, ``swmr.simulation.sensors``), on the ideal and 50 ms steer-lag plants (and MuJoCo with ``--mujoco``
where ``mujoco`` is importable), with perfect and realistic sensors
(``swmr.SensorModel.realistic()``), at each robot's period and at 2 ms. The figures:

* ``stop``: random commands (``--seeds`` of them, 40 by default) for 3 s then a zero command
  for 6 s: the commanded wheel speeds r |phi_dot| reach 0 (< 1 mm/s) within
  max |phi_dot| / drive_accel_max + one period of the zero command and stay 0; with perfect
  sensors, with the drive encoders reading 0 (``drive_rate_source="zero"``) and with realistic
  sensors; on the MPO-700 (25, 20 and 2 ms) and a 4-module swerve (20 and 2 ms). Value: the
  stops that stopped (of the runs) and the worst residual wheel speed at the end. Also the
  case (-0.34, -0.07, 1.16) for 3 s then 6 s of zero on the MPO-700 at 20 ms.
* ``band``: the output twist beyond the command by more than the ``twist_correction_max`` band
  (the speed max(|v|, L |theta_dot|) of the output above the command's + the band) must be
  shed within the drives' stop time after the command changes: the runs where it is not, and
  the worst excess left at the end [m/s]; on the ``stop`` runs and MPO-700 at 0.5 m/s / the
  swerve at 3 m/s with the drive encoders at 0, then a zero command.
* ``noise``: a zero command held 6 s with realistic sensors on the MPO-700 at 25 and 5 ms:
  periods flagged ``TWIST_STALLED`` (target 0) and the largest steer travel of a wheel in a
  3 s window (target <= 0.02 rad).
* ``settle``: the paper benchmark's settle sum (``swmr.compute_metrics``) with realistic
  sensors against perfect sensors at 2, 5, 10, 25 ms (target: within 10 %); and every figure of
  ``benchmarks/straight.py`` (near-straight driving) the same way (within 10 % of the
  perfect-sensor value, or of the figure's own target where the perfect value is smaller).
* ``against``: every ordered pair of (forward, sideways, diagonal, spin +, spin -, forward +
  spin, zero), each at full speed (scaled so the fastest wheel reaches drive_rate_max), 3 s of A
  then 3 s of B, on the MPO-700, a 3-wheel robot and an FRC-size swerve, at the robot's period
  and 2 ms: after the switch from A to B, the worst output-translation component opposing
  every non-zero translation among A and B, / the commanded speed (target <= 5 %), and the
  drive-direction reversals of the commanded wheels beyond those of the exact inverse
  kinematics of A -> B (target 0). The start from rest is the pairs zero -> A.
* ``rigid``: over those pairs (after the switch) and a noisy stick (a seeded random-walk
  joystick, 20 s at full speed): the share of periods flagged ``DRIVE_CLAMPED`` (target <= 1 %) and, on the other
  periods, the worst residual of one rigid twist fitted to the commanded module velocities
  (``swmr.core.kinematics.contact_twist`` / ``contact_slip`` of the commanded steer angles, steer
  rates and drive rates; target <= 1e-4 m/s).

    python benchmarks/safety.py --quick          # a subset, about a minute
    python benchmarks/safety.py                  # everything (several minutes)
    python benchmarks/safety.py --figures stop,noise --json safety.json

Exit status 1 when a target is not met. Many are not met on a step that does not yet give
these guarantees: the script measures, it is not tuned to pass.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import random
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import swmr
from swmr.core import kinematics
from swmr.simulation.sensors import SensedPlant, SensorModel

HERE = Path(__file__).resolve().parent
LAG_TAU = 0.05  # [s] the 50 ms first-order steer lag
STOP_SPEED = 1e-3  # [m/s] a wheel commanded below this is stopped
REVERSAL_SHARE = 0.05  # a drive reversal: its sign changes among |phi_dot| > this x drive_rate_max
TARGETS = {
    "stop": "all stop",
    "band": "0 late",
    "stalled": "0",
    "travel": "<= 0.02 rad",
    "settle": "within 10 %",
    "straight": "within 10 %",
    "against": "<= 5 %",
    "reversals": "0",
    "clamped": "<= 1 %",
    "rigid": "<= 1e-4 m/s",
}
OPPOSING_MAX = 0.05
CLAMPED_MAX = 0.01
RIGID_MAX = 1e-4
TRAVEL_MAX = 0.02  # [rad] in 3 s
SETTLE_SPREAD = 0.10


# ----- robots -----------------------------------------------------------------------------------
def swerve4() -> swmr.RobotModel:
    """The 4-module swerve of the stop figures (0.26 m hips, 12 rad/s, 150 rad/s^2)."""
    h = 0.26
    return swmr.RobotModel(name="swerve4", hip_positions=[(h, h), (h, -h), (-h, h), (-h, -h)],
                           steer_offset=0.0, wheel_radius=0.0508, steer_rate_max=12.0,
                           steer_accel_max=150.0, drive_rate_max=90.0, drive_accel_max=200.0)


def frc() -> swmr.RobotModel:
    """An FRC-size swerve: 0.26 m hips, 20 rad/s, 400 rad/s^2, 4.4 m/s, 12 m/s^2."""
    h = 0.26
    r = 0.0508
    return swmr.RobotModel(name="frc", hip_positions=[(h, h), (h, -h), (-h, h), (-h, -h)],
                           steer_offset=0.0, wheel_radius=r, steer_rate_max=20.0,
                           steer_accel_max=400.0, drive_rate_max=4.4 / r, drive_accel_max=12.0 / r)


def tri() -> swmr.RobotModel:
    """A 3-wheel robot: hips 0.3 m from the centre at 120 deg, d = 2 cm, 8 cm wheels,
    3 rad/s, 25 rad/s^2 steering, 1.2 m/s and 3 m/s^2 at the rim."""
    hips = [(0.3 * math.cos(a), 0.3 * math.sin(a)) for a in (0.0, 2.0 * math.pi / 3, -2.0 * math.pi / 3)]
    return swmr.RobotModel(name="tri", hip_positions=hips, steer_offset=0.02, wheel_radius=0.08,
                           steer_rate_max=3.0, steer_accel_max=25.0, drive_rate_max=15.0,
                           drive_accel_max=37.5, steer_jerk_max=1000.0)


ROBOTS = {"mpo700": swmr.robots.mpo700, "swerve4": swerve4, "tri": tri, "frc": frc}
USUAL_DT = {"mpo700": 0.025, "swerve4": 0.02, "tri": 0.025, "frc": 0.02}


# ----- sensors and plants -----------------------------------------------------------------------
SENSORS = {
    "perfect": SensorModel.ideal(),
    "drive 0": SensorModel(drive_rate_source="zero"),
    "realistic": SensorModel.realistic(),
}


def mujoco_available() -> bool:
    return importlib.util.find_spec("mujoco") is not None


def make_plant(name: str):
    if name == "ideal":
        return swmr.IdealPlant()
    if name == "lag":
        return swmr.SteerLagPlant(LAG_TAU)
    if name == "mujoco":
        from swmr.simulation.mjsim import MujocoPlant

        return MujocoPlant()
    raise SystemExit(f"plant {name!r}: expected ideal, lag or mujoco")


# ----- one closed-loop run ----------------------------------------------------------------------
@dataclass
class Trace:
    """One run: the command, the controller's output and the plant's true steer angles."""

    dt: float
    cmd: list = field(default_factory=list)  # xi_dot* per period
    twist: list = field(default_factory=list)  # output twist per period
    steer_angles: list = field(default_factory=list)  # commanded beta_ref
    steer_rates: list = field(default_factory=list)  # commanded beta_dot_ref
    drive_rates: list = field(default_factory=list)  # commanded phi_dot_ref
    status: list = field(default_factory=list)
    true_angles: list = field(default_factory=list)  # the plant's steer angles after the period


def run(model, params, plant: str, sensors: SensorModel, command, duration: float) -> Trace:
    """Closed loop of ``command(t) -> twist`` for ``duration`` s; the controller is fed the
    plant's joints through ``sensors`` (a fresh plant, deterministic per sensors.seed)."""
    dt = params.dt
    sp = SensedPlant(make_plant(plant), sensors)
    n = model.num_wheels
    meas = sp.reset(model, [0.0] * n)
    ctrl = swmr.Controller(model, params)
    ctrl.reset([0.0] * n)
    tr = Trace(dt)
    for k in range(int(round(duration / dt))):
        cmd = command(k * dt)
        out = ctrl.step(cmd, (0.0, 0.0, 0.0), meas)
        meas = sp.step(out.steer_rates, out.drive_rates, dt)
        tr.cmd.append(cmd)
        tr.twist.append(out.twist)
        tr.steer_angles.append(out.steer_angles)
        tr.steer_rates.append(out.steer_rates)
        tr.drive_rates.append(out.drive_rates)
        tr.status.append(out.status)
        tr.true_angles.append(sp.true_state.steer_angles)
    return tr


# ----- commands ---------------------------------------------------------------------------------
def wheel_rates_of(model, twist) -> tuple[float, ...]:
    """The exact inverse kinematics' drive rates of ``twist`` [rad/s] (steer angles on the
    no-skid solution nearest 0, steer rates 0)."""
    betas = kinematics.no_skid_steer_angles(model, twist)
    return kinematics.drive_rates(model, betas, (0.0,) * model.num_wheels, twist)


def full_speed(model, direction) -> tuple[float, float, float]:
    """``direction`` scaled so that the fastest wheel reaches drive_rate_max (zero stays zero)."""
    fastest = max(abs(p) for p in wheel_rates_of(model, direction))
    if fastest == 0.0:
        return (0.0, 0.0, 0.0)
    s = model.drive_rate_max / fastest
    return (direction[0] * s, direction[1] * s, direction[2] * s)


def random_command(model, seed: int) -> tuple[float, float, float]:
    """A random twist (uniform direction in (vx, vy, L theta_dot)) whose fastest wheel runs at
    20-100 % of drive_rate_max."""
    rng = random.Random(seed)
    length = max(math.hypot(*h) for h in model.hip_positions)
    d = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1) / length)
    f = full_speed(model, d)
    u = rng.uniform(0.2, 1.0)
    return (f[0] * u, f[1] * u, f[2] * u)


PAIR_DIRECTIONS = {
    "forward": (1.0, 0.0, 0.0),
    "sideways": (0.0, 1.0, 0.0),
    "diagonal": (1.0, 1.0, 0.0),
    "spin+": (0.0, 0.0, 2.0 * math.pi),
    "spin-": (0.0, 0.0, -2.0 * math.pi),
    "forward+spin": (1.0, 0.0, 2.0 * math.pi),
    "zero": (0.0, 0.0, 0.0),
}


def stick(model, seed: int = 7, duration: float = 20.0):
    """A noisy stick: each axis a random walk redrawn every 50 ms (steps N(0, 0.25^2),
    clipped to [-1, 1]) plus 1 % jitter every call, mixed onto the full-speed forward,
    sideways and spin commands and scaled down to full speed when above it."""
    rng = random.Random(seed)
    vmax = full_speed(model, (1.0, 0.0, 0.0))[0]
    wmax = full_speed(model, (0.0, 0.0, 1.0))[2]
    axes, walk = [0.0, 0.0, 0.0], []
    for _ in range(int(duration / 0.05) + 2):
        axes = [min(1.0, max(-1.0, a + rng.gauss(0.0, 0.25))) for a in axes]
        walk.append(tuple(axes))
    jitter = random.Random(seed + 1)

    def command(t):
        a = walk[int(t / 0.05 + 1e-9)]
        c = [(a[0] + 0.01 * jitter.gauss(0, 1)) * vmax, (a[1] + 0.01 * jitter.gauss(0, 1)) * vmax,
             (a[2] + 0.01 * jitter.gauss(0, 1)) * wmax]
        fastest = max(abs(p) for p in wheel_rates_of(model, c))
        s = min(1.0, model.drive_rate_max / fastest) if fastest > 0 else 1.0
        return (c[0] * s, c[1] * s, c[2] * s)

    return command


def two_phase(a, b, t_switch: float = 3.0):
    return lambda t: a if t < t_switch - 1e-9 else b


# ----- the measurements (reusable: tests call these) --------------------------------------------
def stop_figure(tr: Trace, model, t_stop: float) -> dict:
    """Whether the commanded wheels' rolling speeds r |phi_dot - d beta_dot / r| (their motion
    over the ground; with a steer offset d the drive also turns to steer the wheel) fell below
    1 mm/s within their peak just before the zero command at ``t_stop`` / drive_accel_max + dt
    and stayed there; the time it took, the bound, and the largest rolling speed at the end
    [m/s]."""
    dt, r, d = tr.dt, model.wheel_radius, model.steer_offset
    rolling = [[abs(p - d * b / r) for p, b in zip(pr, br)]
               for pr, br in zip(tr.drive_rates, tr.steer_rates)]
    k0 = int(round(t_stop / dt))
    phi0 = max(rolling[k0 - 1]) if k0 > 0 else 0.0
    acc = model.drive_accel_max
    bound = (phi0 / acc if math.isfinite(acc) else 0.0) + dt
    speeds = [r * max(rates) for rates in rolling]
    last_moving = max((k for k in range(k0, len(speeds)) if speeds[k] >= STOP_SPEED), default=None)
    took = 0.0 if last_moving is None else (last_moving + 1 - k0) * dt
    settled = last_moving is None or last_moving < len(speeds) - 1  # at rest by the end
    stopped = settled and took <= bound + 1e-9
    return {"stopped": stopped, "settled": settled, "time": took if settled else None,
            "bound": bound, "residual": speeds[-1]}


def twist_speed(twist, length: float) -> float:
    """The band's speed measure max(|v|, L |theta_dot|) [m/s]."""
    return max(math.hypot(twist[0], twist[1]), length * abs(twist[2]))


def band_figure(tr: Trace, model, share: float) -> dict:
    """The output twist's excess over the command: max(0, s(out) - s(cmd) - share s(cmd)) with
    s = :func:`twist_speed` (L = the largest hip distance). After each command change the
    excess must be 0 within the drives' stop time (max |phi_dot| / drive_accel_max + dt);
    ``late`` says it was not, ``residual`` is the excess at the end [m/s]."""
    length = max(math.hypot(*h) for h in model.hip_positions)
    dt = tr.dt
    share = 0.0 if not math.isfinite(share) else share
    excess = []
    for c, o in zip(tr.cmd, tr.twist):
        sc = twist_speed(c, length)
        excess.append(max(0.0, twist_speed(o, length) - sc * (1.0 + share)))
    changes = [k for k in range(1, len(tr.cmd)) if tr.cmd[k] != tr.cmd[k - 1]] + [len(tr.cmd)]
    late, acc = False, model.drive_accel_max
    for a, b in zip(changes[:-1], changes[1:]):
        phi0 = max(abs(p) for p in tr.drive_rates[a - 1])
        allowed = int(math.ceil(((phi0 / acc) if math.isfinite(acc) else 0.0) / dt + 1e-9)) + 1
        if any(e > STOP_SPEED for e in excess[a + allowed:b]):
            late = True
    return {"late": late, "residual": excess[-1], "max": max(excess)}


def noise_figure(tr: Trace, window: float = 3.0) -> dict:
    """Periods flagged TWIST_STALLED, and the largest travel of a wheel's true steer angle in a
    ``window`` [s] (consecutive windows from the start) [rad]."""
    stalled = sum(1 for s in tr.status if s & swmr.Status.TWIST_STALLED)
    per = max(1, int(round(window / tr.dt)))
    worst = 0.0
    angles = tr.true_angles
    for start in range(0, len(angles) - 1, per):
        seg = angles[start:start + per + 1]
        for i in range(len(seg[0])):
            worst = max(worst, sum(abs(seg[k][i] - seg[k - 1][i]) for k in range(1, len(seg))))
    return {"stalled": stalled, "travel": worst}


def opposing_figure(tr: Trace, a, b, since: int = 0) -> float | None:
    """The worst output-translation component opposing every non-zero translation among
    commands ``a`` and ``b`` from period ``since`` on (the switch from ``a`` to ``b``), / the
    larger commanded speed; None when neither translates."""
    dirs = [(c[0] / math.hypot(c[0], c[1]), c[1] / math.hypot(c[0], c[1]))
            for c in (a, b) if math.hypot(c[0], c[1]) > 1e-12]
    if not dirs:
        return None
    speed = max(math.hypot(c[0], c[1]) for c in (a, b))
    worst = 0.0
    for o in tr.twist[since:]:
        worst = max(worst, min(max(0.0, -(o[0] * u + o[1] * v)) for u, v in dirs))
    return worst / speed


def reversals(seq, threshold: float) -> int:
    """Sign changes of ``seq`` among its values beyond +-``threshold``."""
    count, sign = 0, 0
    for x in seq:
        if abs(x) > threshold:
            s = 1 if x > 0 else -1
            if sign and s != sign:
                count += 1
            sign = s
    return count


def extra_reversals(tr: Trace, model, a, b, since: int = 0) -> int:
    """Drive-direction reversals of the commanded wheels from period ``since`` on (the switch
    from ``a`` to ``b``; the period before it included) beyond those of the exact inverse
    kinematics of ``a`` -> ``b`` (steer angles on the pi-flip nearest the last). A wheel's
    direction is that of its rolling over the ground, phi_dot - d beta_dot / r_w
    (``swmr.core.limits.rolling_rates``): with a steer offset d the drive also turns to steer the
    wheel, which is no reversal of its motion."""
    n = model.num_wheels
    thr = REVERSAL_SHARE * model.drive_rate_max
    beta_a = kinematics.no_skid_steer_angles(model, a, reference=(0.0,) * n)
    beta_b = kinematics.no_skid_steer_angles(model, b, reference=beta_a)
    ik_a = kinematics.drive_rates(model, beta_a, (0.0,) * n, a)
    ik_b = kinematics.drive_rates(model, beta_b, (0.0,) * n, b)
    extra = 0
    for i in range(n):
        ik = reversals((ik_a[i], ik_b[i]), thr)
        rolling = [p[i] - model.steer_offset * bd[i] / model.wheel_radius
                   for p, bd in zip(tr.drive_rates, tr.steer_rates)]
        extra += max(0, reversals(rolling[max(0, since - 1):], thr) - ik)
    return extra


def rigid_figure(tr: Trace, model, since: int = 0) -> dict:
    """Periods flagged DRIVE_CLAMPED, and the worst residual [m/s] of one rigid twist fitted to
    the commanded module velocities on the other periods (the largest wheel slip of
    ``kinematics.contact_twist`` of the commanded steer angles, steer and drive rates)."""
    clamped, worst = 0, 0.0
    for st, b, bd, p in list(zip(tr.status, tr.steer_angles, tr.steer_rates, tr.drive_rates))[since:]:
        if st & swmr.Status.DRIVE_CLAMPED:
            clamped += 1
            continue
        tw = kinematics.contact_twist(model, b, bd, p, 1e-9)
        lat, lon = kinematics.contact_slip(model, b, bd, p, tw)
        worst = max(worst, max(math.hypot(x, y) for x, y in zip(lat, lon)))
    return {"clamped": clamped, "periods": len(tr.status) - since, "rigid": worst}


def settle_sum(model, params, plant: str, sensors: SensorModel) -> float:
    log = swmr.simulate(model, swmr.BenchmarkTrajectory(model), params=params, plant=make_plant(plant),
                        sensors=None if sensors.is_ideal else sensors)
    return swmr.compute_metrics(log, model)["settle_time_sum"]


def _load_straight():
    spec = importlib.util.spec_from_file_location("_swmr_straight", HERE / "straight.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)  # type: ignore[union-attr]
    return mod


def _target_scale(target: str) -> float:
    """The number in a straight.py target ("<= 0.05", ">= 0.8", "within 5 %" -> 1)."""
    if target.startswith("within"):
        return 1.0
    return abs(float(target.split()[-1]))


# ----- the figures ------------------------------------------------------------------------------
@dataclass
class Row:
    figure: str
    robot: str
    dt: float
    plant: str
    sensors: str
    value: float
    text: str
    met: bool
    detail: str = ""


def robust(dt: float) -> swmr.ControllerParams:
    return swmr.ControllerParams.robust(dt=dt)


def fig_stop(rows, plants, seeds, quick):
    cases = [("mpo700", 0.025), ("mpo700", 0.02), ("mpo700", 0.002), ("swerve4", 0.02), ("swerve4", 0.002)]
    for name, dt in cases:
        model = ROBOTS[name]()
        params = robust(dt)
        band = params.twist_correction_max
        for plant in plants:
            for sname, sensors in SENSORS.items():
                good, settled, ratio, worst, late_band, band_res = 0, 0, 0.0, 0.0, 0, 0.0
                for seed in range(seeds):
                    cmd = random_command(model, seed)
                    tr = run(model, params, plant, dataclass_replace_seed(sensors, seed),
                             two_phase(cmd, (0.0, 0.0, 0.0)), 9.0)
                    f = stop_figure(tr, model, 3.0)
                    good += f["stopped"]
                    settled += f["settled"]
                    ratio = max(ratio, math.inf if f["time"] is None else f["time"] / f["bound"])
                    worst = max(worst, f["residual"])
                    b = band_figure(tr, model, band)
                    late_band += b["late"]
                    band_res = max(band_res, b["residual"])
                rows.append(Row("stop", name, dt, plant, sname, good / seeds,
                                f"{good}/{seeds} in time ({settled}/{seeds} by 6 s; worst time "
                                f"{ratio:.2f} x bound), worst end {worst:.2g} m/s", good == seeds))
                rows.append(Row("band", name, dt, plant, sname, late_band,
                                f"{late_band}/{seeds} late, worst end excess {band_res:.3g} m/s",
                                late_band == 0))
    # The specific cases.
    model = swmr.robots.mpo700()
    for plant in plants:
        for sname, sensors in SENSORS.items():
            tr = run(model, robust(0.02), plant, sensors,
                     two_phase((-0.34, -0.07, 1.16), (0.0, 0.0, 0.0)), 9.0)
            f = stop_figure(tr, model, 3.0)
            rows.append(Row("stop", "mpo700 (-0.34,-0.07,1.16)", 0.02, plant, sname, float(f["stopped"]),
                            f"{'stopped in time' if f['stopped'] else 'stopped late' if f['settled'] else 'NOT stopped'}, "
                            f"end {f['residual']:.3g} m/s, "
                            f"output twist {tuple(round(x, 3) for x in tr.twist[-1])}", f["stopped"]))
    for name, speed in (("mpo700", 0.5), ("swerve4", 3.0)):
        model = ROBOTS[name]()
        dt = USUAL_DT[name]
        params = robust(dt)
        for plant in plants:
            tr = run(model, params, plant, SENSORS["drive 0"], two_phase((speed, 0.0, 0.0), (0.0, 0.0, 0.0)), 9.0)
            b = band_figure(tr, model, params.twist_correction_max)
            f = stop_figure(tr, model, 3.0)
            rows.append(Row("band", f"{name} {speed} m/s then 0", dt, plant, "drive 0", float(b["late"]),
                            f"{'late' if b['late'] else 'pulled back'}, end excess {b['residual']:.3g} m/s, "
                            f"wheels end {f['residual']:.3g} m/s", not b["late"] and f["stopped"]))


def dataclass_replace_seed(sensors: SensorModel, seed: int) -> SensorModel:
    import dataclasses

    return sensors if sensors.is_ideal else dataclasses.replace(sensors, seed=seed)


def fig_noise(rows, plants, quick):
    model = swmr.robots.mpo700()
    for dt in (0.025, 0.005):
        for plant in plants:
            tr = run(model, robust(dt), plant, SENSORS["realistic"], lambda t: (0.0, 0.0, 0.0), 6.0)
            f = noise_figure(tr)
            rows.append(Row("stalled", "mpo700", dt, plant, "realistic", f["stalled"],
                            f"{f['stalled']} of {len(tr.status)} periods", f["stalled"] == 0))
            rows.append(Row("travel", "mpo700", dt, plant, "realistic", f["travel"],
                            f"{f['travel']:.4f} rad", f["travel"] <= TRAVEL_MAX))


def fig_settle(rows, plants, quick):
    model = swmr.robots.mpo700()
    dts = (0.025, 0.002) if quick else (0.025, 0.01, 0.005, 0.002)
    for dt in dts:
        for plant in plants:
            perf = settle_sum(model, robust(dt), plant, SENSORS["perfect"])
            real = settle_sum(model, robust(dt), plant, SENSORS["realistic"])
            ratio = real / perf - 1.0
            rows.append(Row("settle", "mpo700", dt, plant, "realistic", ratio,
                            f"{real:.2f} s vs {perf:.2f} s perfect ({100 * ratio:+.1f} %)",
                            abs(ratio) <= SETTLE_SPREAD))
    straight = _load_straight()
    robots = ("mpo700", "frc") if quick else tuple(straight.ROBOTS)
    for name in robots:
        model = straight.ROBOTS[name]()
        v = straight.SPEED[name]
        for dt in (straight.USUAL_DT[name], 0.002):
            for plant in [p for p in plants if p in ("ideal", "lag")]:
                worst, what, bad = 0.0, "", []
                for sc, (make, check) in straight.SCENARIOS.items():
                    duration, cmd = make(v)
                    res = {}
                    for sname in ("perfect", "realistic"):
                        r = straight.run(model, straight.params_for("robust", dt), plant, cmd, duration,
                                         sensors=SENSORS[sname])
                        res[sname] = check(r, v)
                    for (fig, pv, target, _), (_, rv, _, _) in zip(res["perfect"], res["realistic"]):
                        dev = abs(rv - pv) / max(abs(pv), _target_scale(target))
                        if dev > worst:
                            worst, what = dev, f"{sc} {fig}: {rv:.3g} vs {pv:.3g}"
                        if dev > SETTLE_SPREAD:
                            bad.append(f"{sc} {fig}")
                rows.append(Row("straight", name, dt, plant, "realistic", worst,
                                f"worst {100 * worst:.1f} % ({what})", not bad,
                                detail=", ".join(bad)))


def fig_pairs(rows, plants, quick, sensors_names):
    names = ("mpo700", "tri", "frc")
    for name in names:
        model = ROBOTS[name]()
        cmds = {k: full_speed(model, d) for k, d in PAIR_DIRECTIONS.items()}
        for dt in (USUAL_DT[name], 0.002):
            params = robust(dt)
            for plant in plants:
                for sname in sensors_names:
                    opp, opp_at, extra, extra_at = 0.0, "", 0, []
                    clamped = periods = 0
                    rigid, rigid_at = 0.0, ""
                    pairs = [(a, b) for a in cmds for b in cmds if a != b]
                    for a, b in pairs:
                        tr = run(model, params, plant, SENSORS[sname], two_phase(cmds[a], cmds[b]), 6.0)
                        since = int(round(3.0 / dt))  # the switch (two_phase's default)
                        o = opposing_figure(tr, cmds[a], cmds[b], since)
                        if o is not None and o > opp:
                            opp, opp_at = o, f"{a} -> {b}"
                        e = extra_reversals(tr, model, cmds[a], cmds[b], since)
                        if e:
                            extra += e
                            extra_at.append(f"{a}->{b}")
                        g = rigid_figure(tr, model, since)
                        clamped += g["clamped"]
                        periods += g["periods"]
                        if g["rigid"] > rigid:
                            rigid, rigid_at = g["rigid"], f"{a} -> {b}"
                    tr = run(model, params, plant, SENSORS[sname], stick(model), 20.0)
                    g = rigid_figure(tr, model)
                    clamped += g["clamped"]
                    periods += g["periods"]
                    if g["rigid"] > rigid:
                        rigid, rigid_at = g["rigid"], "stick"
                    rows.append(Row("against", name, dt, plant, sname, opp,
                                    f"{100 * opp:.1f} % ({opp_at or '-'})", opp <= OPPOSING_MAX))
                    rows.append(Row("reversals", name, dt, plant, sname, extra,
                                    f"{extra} in {len(extra_at)} of {len(pairs)} pairs", extra == 0,
                                    detail=", ".join(extra_at)))
                    share = clamped / max(1, periods)
                    rows.append(Row("clamped", name, dt, plant, sname, share,
                                    f"{100 * share:.2f} % of {periods}", share <= CLAMPED_MAX))
                    rows.append(Row("rigid", name, dt, plant, sname, rigid,
                                    f"{rigid:.2g} m/s ({rigid_at or '-'})", rigid <= RIGID_MAX))


FIGURES = ("stop", "noise", "settle", "pairs")


def print_table(rows: list[Row]) -> None:
    print("| figure | robot | dt [ms] | plant | sensors | value | target | |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        text = r.text.replace("|", "\\|")  # a cell of a Markdown table
        print(f"| {r.figure} | {r.robot} | {r.dt * 1e3:g} | {r.plant} | {r.sensors} | {text} | "
              f"{TARGETS[r.figure]} | {'met' if r.met else 'NOT met'} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="a subset: 8 seeds, ideal + lag, pairs with perfect sensors only, "
                    "settle at 25 and 2 ms, straight on the MPO-700 and the FRC swerve")
    ap.add_argument("--figures", default=",".join(FIGURES), help="comma-separated: " + ", ".join(FIGURES))
    ap.add_argument("--plants", default=None, help="comma-separated: ideal, lag, mujoco "
                    "(default: ideal,lag, and mujoco where importable unless --quick)")
    ap.add_argument("--seeds", type=int, default=None, help="random stops per case (default 40; 8 with --quick)")
    ap.add_argument("--json", type=Path, metavar="FILE", help="write every row to this JSON file")
    a = ap.parse_args(argv)
    plants = (a.plants.split(",") if a.plants else
              ["ideal", "lag"] + (["mujoco"] if mujoco_available() and not a.quick else []))
    seeds = a.seeds or (8 if a.quick else 40)
    figures = a.figures.split(",")
    for f in figures:
        if f not in FIGURES:
            raise SystemExit(f"--figures: {f!r}: expected one of {', '.join(FIGURES)}")
    rows: list[Row] = []
    t0 = time.perf_counter()
    if "stop" in figures:
        fig_stop(rows, plants, seeds, a.quick)
    if "noise" in figures:
        fig_noise(rows, plants, a.quick)
    if "settle" in figures:
        fig_settle(rows, [p for p in plants if p != "mujoco"] if a.quick else plants, a.quick)
    if "pairs" in figures:
        fig_pairs(rows, plants, a.quick, ("perfect",) if a.quick else ("perfect", "realistic"))
    print_table(rows)
    missed = sum(not r.met for r in rows)
    backend = "native" if swmr.Controller(swmr.robots.mpo700()).native else "python"
    print(f"\n{missed} of {len(rows)} figures NOT met ({time.perf_counter() - t0:.0f} s; backend: "
          f"{backend}; plants: {', '.join(plants)})")
    if a.json:
        a.json.write_text(json.dumps([r.__dict__ for r in rows], indent=1))
    return 1 if missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
