"""Near-straight driving: what robots do most of the time, each figure against its target.

Scenarios (``ControllerParams.robust()`` unless ``--config``), on the MPO-700, the 3-wheel and
the asymmetric 6-wheel test robots and a 4-module FRC-size swerve (0.52 m square, 20 rad/s,
400 rad/s^2), at the robot's usual period (25 ms; 20 ms for the swerve) and at 2 ms, on the
ideal plant and a 50 ms first-order steer lag. v = 0.3 m/s (3 m/s for the swerve).

* ``steady``: translating at v with a steady small rotation v/30 (R = 30 m): the output
  rotation over the last 3 s within 5 % of the command;
* ``flip``: translating at v, the rotation flipped +v/6 -> -v/6 -> +v/6 every 3 s (after 3 s
  at +v/6): forward speed >= 0.8 v throughout, steer travel <= 1.5 x the travel of the exact
  unlimited inverse kinematics of the command, peak |theta_dot| <= 1.3 x the command;
* ``heading``: a proportional heading-hold loop (theta_dot* = -3/s x heading) on the heading
  integrated from the measured joints (eq. 6), from 5 deg, while translating at v: RMS heading
  error after 4 s <= 0.2 deg, forward speed >= 0.9 v;
* ``stick``: a noisy stick, the rotation redrawn uniformly in [-v/6, v/6] every 0.1 s for 10 s
  (seeded): mean forward speed >= 0.9 v, steer travel <= 1.5 x exact IK;
* ``stop``: translating at v for 3 s, then a zero command for 2 s: the wheels hold their
  angles (<= 0.05 rad from where they were at the stop command).

Forward speed and rotation are the measured base twist (eq. 6 of the plant's joints, the
damped pseudo-inverse of Table I). Steer travel is sum |delta beta| over every wheel.

    python benchmarks/straight.py                     # everything, exit 1 if a target is missed
    python benchmarks/straight.py --robots mpo700 --dts usual --scenarios flip
    python benchmarks/straight.py --config paper      # the paper's planar ICR, for comparison
    python benchmarks/straight.py --sensors realistic # the controller fed swmr.SensorModel.realistic()
"""

from __future__ import annotations

import argparse
import math
import random
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import swmr
from swmr.core.kinematics import no_skid_steer_angles, odometry

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from conftest import six_wheel, three_wheel  # noqa: E402

LAG_TAU = 0.05  # [s]
HEADING_GAIN = 3.0  # [1/s] the heading-hold loop
HEADING_START = math.radians(5.0)  # [rad]


def frc_swerve() -> swmr.RobotModel:
    """A 4-module FRC-size swerve: 0.52 m square, 20 rad/s, 400 rad/s^2, 2 in wheels."""
    h = 0.26
    return swmr.RobotModel(
        name="frc_swerve",
        hip_positions=((h, h), (h, -h), (-h, -h), (-h, h)),
        steer_offset=0.0,
        wheel_radius=0.0508,
        steer_rate_max=20.0,
        steer_accel_max=400.0,
        drive_rate_max=4.5 / 0.0508,
        drive_accel_max=12.0 / 0.0508,
    )


ROBOTS = {"mpo700": swmr.robots.mpo700, "tri": three_wheel, "hex": six_wheel, "frc": frc_swerve}
USUAL_DT = {"mpo700": 0.025, "tri": 0.025, "hex": 0.025, "frc": 0.02}
SPEED = {"mpo700": 0.3, "tri": 0.3, "hex": 0.3, "frc": 3.0}


@dataclass
class Run:
    t: list[float]
    vx: list[float]  # measured forward speed [m/s]
    w: list[float]  # measured rotation [rad/s]
    w_out: list[float]  # commanded (output) rotation [rad/s]
    w_cmd: list[float]  # xi_dot* rotation [rad/s]
    heading: list[float]  # integrated measured heading [rad]
    angles: list[tuple[float, ...]]  # measured steer angles [rad]
    ik_angles: list[tuple[float, ...]]  # exact IK of the command [rad]
    cmd: list[tuple[float, float, float]]


def run(model, params, plant_name, command, duration, sensors=None) -> Run:
    """Closed loop: ``command(t, heading) -> twist``; the plant's joints give the measured
    twist (eq. 6) and the heading. With ``sensors`` (a ``swmr.SensorModel``) the controller
    is fed the sensed joints; the figures stay on the plant's true joints."""
    dt = params.dt
    plant = swmr.IdealPlant() if plant_name == "ideal" else swmr.SteerLagPlant(LAG_TAU)
    sensed = None
    if sensors is not None and not sensors.is_ideal:
        plant = sensed = swmr.SensedPlant(plant, sensors)
    ctrl = swmr.Controller(model, params)
    fed = plant.reset(model, [0.0] * model.num_wheels)
    meas = fed if sensed is None else sensed.true_state
    ctrl.reset(meas.steer_angles)
    r = Run([], [], [], [], [], [], [], [], [])
    heading = 0.0
    ik = tuple(meas.steer_angles)
    steps = int(round(duration / dt))
    for k in range(steps):
        t = k * dt
        cmd = command(t, heading)
        out = ctrl.step(cmd, (0.0, 0.0, 0.0), fed)
        fed = plant.step(out.steer_rates, out.drive_rates, dt)
        meas = fed if sensed is None else sensed.true_state
        tw = odometry(model, meas.steer_angles, meas.steer_rates, meas.drive_rates,
                      params.odometry_damping)
        heading += dt * tw[2]
        ik = no_skid_steer_angles(model, cmd, reference=ik)  # the unlimited IK, pi-flip nearest
        r.t.append(t + dt)
        r.vx.append(tw[0])
        r.w.append(tw[2])
        r.w_out.append(out.twist[2])
        r.w_cmd.append(cmd[2])
        r.heading.append(heading)
        r.angles.append(tuple(meas.steer_angles))
        r.ik_angles.append(ik)
        r.cmd.append(cmd)
    return r


def travel(angles: list[tuple[float, ...]], start: int) -> float:
    return sum(sum(abs(a - b) for a, b in zip(angles[k], angles[k - 1]))
               for k in range(max(start, 1), len(angles)))


def index_at(r: Run, t: float) -> int:
    return next((k for k, tk in enumerate(r.t) if tk >= t - 1e-9), len(r.t))


# Each scenario: (duration [s], command(v) -> command(t, heading), checks(r, v) -> [(name, value, target, met)]).
def steady(v):
    return 6.0, lambda t, h: (v, 0.0, v / 30.0)


def check_steady(r: Run, v: float):
    k = index_at(r, 3.0)
    mean = sum(r.w[k:]) / len(r.w[k:])
    ratio = mean / (v / 30.0)
    return [("rotation / command", ratio, "within 5 %", abs(ratio - 1.0) <= 0.05)]


def flip(v):
    def cmd(t, h):
        return (v, 0.0, v / 6.0 if int(t // 3.0) % 2 == 0 else -v / 6.0)

    return 12.0, cmd


def check_flip(r: Run, v: float):
    k = index_at(r, 3.0)
    vmin = min(r.vx[k:]) / v
    ratio = travel(r.angles, k) / max(travel(r.ik_angles, k), 1e-12)
    peak = max(abs(w) for w in r.w[k:]) / (v / 6.0)
    return [("min speed / v", vmin, ">= 0.8", vmin >= 0.8),
            ("travel / IK", ratio, "<= 1.5", ratio <= 1.5),
            ("peak |w| / cmd", peak, "<= 1.3", peak <= 1.3)]


def heading(v):
    def cmd(t, h):
        return (v, 0.0, -HEADING_GAIN * (h + HEADING_START))

    return 10.0, cmd


def check_heading(r: Run, v: float):
    k = index_at(r, 4.0)
    errs = [h + HEADING_START for h in r.heading[k:]]
    rms = math.degrees(math.sqrt(sum(e * e for e in errs) / len(errs)))
    vmin = min(r.vx[k:]) / v
    return [("RMS heading [deg]", rms, "<= 0.2", rms <= 0.2),
            ("min speed / v", vmin, ">= 0.9", vmin >= 0.9)]


def stick(v):
    rng = random.Random(7)
    draws = [rng.uniform(-v / 6.0, v / 6.0) for _ in range(101)]

    def cmd(t, h):
        return (v, 0.0, draws[min(int(t / 0.1 + 1e-9), 100)])

    return 10.0, cmd


def check_stick(r: Run, v: float):
    k = index_at(r, 1.0)  # after the start from rest
    mean = sum(r.vx[k:]) / len(r.vx[k:]) / v
    ratio = travel(r.angles, k) / max(travel(r.ik_angles, k), 1e-12)
    return [("mean speed / v", mean, ">= 0.9", mean >= 0.9),
            ("travel / IK", ratio, "<= 1.5", ratio <= 1.5)]


def stop(v):
    return 5.0, lambda t, h: (v, 0.0, 0.0) if t < 3.0 else (0.0, 0.0, 0.0)


def check_stop(r: Run, v: float):
    k = index_at(r, 3.0)
    ref = r.angles[k - 1]
    moved = max(max(abs(a - b) for a, b in zip(ang, ref)) for ang in r.angles[k:])
    return [("steer motion [rad]", moved, "<= 0.05", moved <= 0.05)]


SCENARIOS = {"steady": (steady, check_steady), "flip": (flip, check_flip),
             "heading": (heading, check_heading), "stick": (stick, check_stick),
             "stop": (stop, check_stop)}


PLANAR_ROBUST = dict(icr_space="planar", icr_saturation="norm", translation="handover",
                     icr_least_squares=True, reference_sync_time=2.0,
                     twist_correction_max=float("inf"), stall_time=float("inf"))


def flip_figure(path: str, dt: float = 0.025) -> str:
    """The rotation sign flip at speed on the MPO-700 (benchmark scenario ``flip``) with
    ``robust()`` on the projective plane and with the planar ICR of the same stages
    (``robust(**PLANAR_ROBUST)``): ICR_curr on the base plane, on the projective plane, and
    the forward speed."""
    from swmr.front import plots
    from swmr.core.projective import sphere_length

    model = swmr.robots.mpo700()
    v = SPEED["mpo700"]
    duration, cmd = flip(v)
    runs = {}
    for label, params in (("projective ICR (robust)", swmr.ControllerParams.robust(dt=dt)),
                          ("planar ICR", swmr.ControllerParams.robust(dt=dt, **PLANAR_ROBUST))):
        ctrl = swmr.Controller(model, params)
        plant = swmr.IdealPlant()
        meas = plant.reset(model, [0.0] * 4)
        ctrl.reset(meas.steer_angles)
        t, icr, speed = [], [], []
        for k in range(int(round(duration / dt))):
            out = ctrl.step(cmd(k * dt, 0.0), (0.0, 0.0, 0.0), meas)
            meas = plant.step(out.steer_rates, out.drive_rates, dt)
            tw = odometry(model, meas.steer_angles, meas.steer_rates, meas.drive_rates,
                          params.odometry_damping)
            t.append((k + 1) * dt)
            icr.append(out.icr_current)
            speed.append(tw[0])
        runs[label] = (t, icr, speed)
    title = (f"MPO-700, {v} m/s, rotation flipped +-v/6 every 3 s, t_s = {dt * 1e3:g} ms, "
             "ideal plant")
    return str(plots.plot_icr_paths(runs, model.hip_positions, sphere_length(model.hip_positions),
                                    path, title))


def _badness(figure: str, value: float) -> float:
    """How far a figure is toward failing its target (larger is worse)."""
    if figure.startswith("rotation"):
        return abs(value - 1.0)
    if "speed" in figure:
        return -value
    return value


def params_for(config: str, dt: float) -> swmr.ControllerParams:
    if config == "paper":
        return swmr.ControllerParams.paper(dt=dt)
    return swmr.ControllerParams.robust(dt=dt)


def measure(robots=tuple(ROBOTS), dts=("usual", "0.002"), plants=("ideal", "lag"),
            scenarios=tuple(SCENARIOS), config="robust", sensors=None):
    """Every figure of every run: dicts of robot, dt [s], plant, scenario, figure, value, target, met."""
    rows = []
    for name in robots:
        model = ROBOTS[name]()
        v = SPEED[name]
        for dts_ in dts:
            dt = USUAL_DT[name] if dts_ == "usual" else float(dts_)
            params = params_for(config, dt)
            for plant in plants:
                for sc in scenarios:
                    make, check = SCENARIOS[sc]
                    duration, cmd = make(v)
                    r = run(model, params, plant, cmd, duration, sensors=sensors)
                    rows += [dict(robot=name, dt=dt, plant=plant, scenario=sc, figure=fig, value=value,
                                  target=target, met=met) for fig, value, target, met in check(r, v)]
    return rows


def worst_of(rows) -> dict:
    """(scenario, figure) -> the row of the worst value over the runs."""
    worst: dict[tuple[str, str], dict] = {}
    for r in rows:
        key = (r["scenario"], r["figure"])
        if key not in worst or _badness(r["figure"], r["value"]) > _badness(r["figure"], worst[key]["value"]):
            worst[key] = r
    return worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", default=",".join(ROBOTS), help="comma-separated: " + ", ".join(ROBOTS))
    ap.add_argument("--dts", default="usual,0.002", help="comma-separated periods [s]; 'usual' = the robot's own")
    ap.add_argument("--plants", default="ideal,lag", help="comma-separated: ideal, lag")
    ap.add_argument("--scenarios", default=",".join(SCENARIOS),
                    help="comma-separated: " + ", ".join(SCENARIOS))
    ap.add_argument("--config", default="robust", choices=("robust", "paper"))
    ap.add_argument("--sensors", default="ideal", metavar="ideal|realistic|FILE.toml",
                    help="the joint sensors the controller is fed (default: ideal; the figures "
                    "are measured on the plant's true joints either way)")
    ap.add_argument("--figure", metavar="PNG",
                    help="also draw the ICR paths of the flip on the MPO-700, planar vs projective")
    args = ap.parse_args(argv)
    from swmr.simulation.sensors import resolve_sensors

    if args.figure:
        print(f"figure: {flip_figure(args.figure)}")
    start = time.perf_counter()
    rows = measure(args.robots.split(","), args.dts.split(","), args.plants.split(","),
                   args.scenarios.split(","), args.config, resolve_sensors(args.sensors))
    print("| robot | dt [ms] | plant | scenario | figure | value | target | |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['robot']} | {r['dt'] * 1e3:g} | {r['plant']} | {r['scenario']} | {r['figure']} | "
              f"{r['value']:.3f} | {r['target']} | {'met' if r['met'] else 'NOT MET'} |")
    print("\n| scenario | figure | worst |\n|---|---|---|")
    for (sc, fig), r in worst_of(rows).items():
        print(f"| {sc} | {fig} | {r['value']:.3f} ({r['robot']}, {r['dt'] * 1e3:g} ms, {r['plant']}) |")
    missed = sum(not r["met"] for r in rows)
    print(f"\n{missed} figure(s) not met ({time.perf_counter() - start:.0f} s; backend: "
          f"{'native' if swmr.Controller(swmr.robots.mpo700()).native else 'python'})")
    return 1 if missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
