"""swmr.frc's SwerveController.calculate against wpimath's toSwerveModuleStates + optimize, per
call, side by side in one run.

    python benchmarks/frc_speed.py [--periods 1000] [--repeat 15] [--json out.json]
    python benchmarks/frc_speed.py --callgrind [--periods 1000] [--json out.json]
    python benchmarks/frc_speed.py --write-docs               # docs/concepts/_measured/frc_speed.md
    python benchmarks/frc_speed.py --callgrind --write-docs   # docs/concepts/_measured/frc_callgrind.md

The inputs are what a TimedRobot drivetrain gives both each period: a ChassisSpeeds from a
driver-like 20 ms script (full-stick steps, a noisy stick, small heading corrections, sticks
released) and the list of measured SwerveModuleState (here the states the controller returned
the period before: modules that track). Both sides get the same objects:

* swmr: ``states, steer_rates = controller.calculate(speeds, measured)`` (the example robot's
  drivetrain: hips +-0.29 m, 12 rad/s, 150 rad/s^2, 3 m/s, 8 m/s^2; the default clock);
* wpimath: ``states = kinematics.toSwerveModuleStates(speeds)`` then
  ``state.optimize(measured[i].angle)`` for each module (and, shown beside it,
  ``desaturateWheelSpeeds`` too, which WPILib's swerve example also calls).

Each period's two calls are timed alternately (as in a robot loop, where other code runs
between two calls), ``--repeat`` times; per period the fastest time of each counts (the others
were disturbed by the machine), and the mean over the periods is the cost per call. Prints
both, the ratio (target: swmr <= 1.0 x wpimath); then the same with each side alone in its
own loop (its code stays in the CPU's caches: the more favourable case for the larger code
path, swmr's), and for reference the compiled control step alone and the Python backend.

``--callgrind`` counts instructions instead (valgrind's callgrind, independent of the
machine's load): the script runs itself under valgrind, each side alone over the periods
(collected only inside ``sys.call_tracing``, one profile per side), less the same loop without
the calls; the ratio is swmr / wpimath in instructions per call. Beside it, where swmr's
instructions go: the clock, the compiled control step alone (``time_steps``, with its timer),
and the public reads and constructions of wpimath's objects that calculate() makes (the
ChassisSpeeds properties, the wpistruct calls that read the measured states and make the
returned ones), each timed alone from Python.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import random
import statistics
import subprocess
import sys
import tempfile
import time

import swmr
import swmr.frc
from wpimath.geometry import Rotation2d, Translation2d
from wpimath.kinematics import ChassisSpeeds, SwerveDrive4Kinematics, SwerveModuleState

# examples/frc/drivetrain.py's robot (not imported: it needs ntcore)
LOCATIONS = [Translation2d(0.29, 0.29), Translation2d(0.29, -0.29), Translation2d(-0.29, 0.29), Translation2d(-0.29, -0.29)]
MAX_SPEED, MAX_OMEGA = 3.0, 2.0 * math.pi
DT = 0.02


def controller(**kw) -> swmr.frc.SwerveController:
    return swmr.frc.SwerveController(LOCATIONS, steer_rate_max=12.0, steer_accel_max=150.0, wheel_radius=0.0508,
                                     dt=DT, drive_speed_max=MAX_SPEED, drive_accel_max=8.0, **kw)


def driver_script(periods: int, seed: int = 0) -> list[ChassisSpeeds]:
    """Full-stick steps held 0.2-1 s, stretches of noisy stick and of small heading
    corrections, and releases (zero), at 20 ms."""
    rng = random.Random(seed)
    out: list[ChassisSpeeds] = []
    while len(out) < periods:
        kind = rng.random()
        hold = int(rng.uniform(10, 50))
        if kind < 0.4:  # a full-stick step
            x, y, r = rng.choice([(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, 0, 1), (0.7, 0.7, 0.5), (-0.7, 0.3, -1)])
            out += [ChassisSpeeds(0.8 * MAX_SPEED * x, 0.8 * MAX_SPEED * y, 0.5 * MAX_OMEGA * r)] * hold
        elif kind < 0.6:  # a noisy stick
            for _ in range(hold):
                out.append(ChassisSpeeds(2.0 + rng.gauss(0, 0.1), rng.gauss(0, 0.1), rng.gauss(0, 0.3)))
        elif kind < 0.8:  # driving straight with a heading loop's small corrections
            for _ in range(hold):
                out.append(ChassisSpeeds(2.5, 0.0, rng.uniform(-0.05, 0.05)))
        else:  # released
            out += [ChassisSpeeds()] * hold
    return out[:periods]


def recorded_inputs(script: list[ChassisSpeeds]) -> list[tuple[ChassisSpeeds, list]]:
    """(speeds, measured) per period: the measured states are the ones returned before."""
    ctrl = controller()
    measured = [SwerveModuleState(0.0, Rotation2d(0.0)) for _ in LOCATIONS]
    pairs = []
    for speeds in script:
        pairs.append((speeds, measured))
        measured, _ = ctrl.calculate(speeds, measured)
    return pairs


def time_interleaved(pairs, desaturate: bool) -> tuple[list[float], list[float]]:
    """One pass over pairs[1:] (the first call, the re-sync, is not timed): each period's
    calculate() and wpimath's calls timed alternately, so both see the same machine load.
    Seconds per call, per period, (swmr, wpimath)."""
    ctrl = controller()
    ctrl.calculate(*pairs[0])
    calc = ctrl.calculate
    kin = SwerveDrive4Kinematics(*LOCATIONS)
    to_states, desat = kin.toSwerveModuleStates, SwerveDrive4Kinematics.desaturateWheelSpeeds
    clock = time.perf_counter
    ours, theirs = [], []
    for speeds, measured in pairs[1:]:
        t0 = clock()
        calc(speeds, measured)
        t1 = clock()
        states = to_states(speeds)
        if desaturate:
            states = desat(states, MAX_SPEED)
        for s, m in zip(states, measured):
            s.optimize(m.angle)
        t2 = clock()
        ours.append(t1 - t0)
        theirs.append(t2 - t1)
    return ours, theirs


def time_alone(pairs, side: str) -> list[float]:
    """One pass of one side alone (its code stays in the CPU's caches from call to call):
    seconds per call, per period."""
    clock = time.perf_counter
    out = []
    if side == "swmr":
        ctrl = controller()
        ctrl.calculate(*pairs[0])
        calc = ctrl.calculate
        for speeds, measured in pairs[1:]:
            t0 = clock()
            calc(speeds, measured)
            out.append(clock() - t0)
        return out
    to_states = SwerveDrive4Kinematics(*LOCATIONS).toSwerveModuleStates
    for speeds, measured in pairs[1:]:
        t0 = clock()
        states = to_states(speeds)
        for s, m in zip(states, measured):
            s.optimize(m.angle)
        out.append(clock() - t0)
    return out


def time_python_backend(pairs) -> float:
    os.environ["SWMR_BACKEND"] = "python"
    try:
        ctrl = controller()
    finally:
        del os.environ["SWMR_BACKEND"]
    ctrl.calculate(*pairs[0])
    t0 = time.perf_counter()
    for speeds, measured in pairs[1:]:
        ctrl.calculate(speeds, measured)
    return (time.perf_counter() - t0) / (len(pairs) - 1)


def callgrind_child(pairs) -> None:
    """Under valgrind (see callgrind()): each measured loop in its own sys.call_tracing call,
    whose instructions callgrind collects and dumps as one profile; their names on stdout."""
    import wpiutil.wpistruct as ws

    ctrl = controller()
    ctrl.calculate(*pairs[0])
    calc = ctrl.calculate
    kin = SwerveDrive4Kinematics(*LOCATIONS)
    to_states, desat = kin.toSwerveModuleStates, SwerveDrive4Kinematics.desaturateWheelSpeeds
    clock, core = ctrl.clock, ctrl._core
    steps = [((s.vx, s.vy, s.omega), (0.0, 0.0, 0.0)) for s, _ in pairs[1:]]
    struct = type("SwerveModuleStateStruct", (), {"WPIStruct": SwerveModuleState.WPIStruct})
    packed = [ws.packArray(m) for _, m in pairs[1:]]
    pack_array, unpack_array = ws.packArray, ws.unpackArray
    rest = pairs[1:]

    def empty():
        for speeds, measured in rest:
            pass

    def ours():
        for speeds, measured in rest:
            calc(speeds, measured)

    def theirs(desaturate=False):
        for speeds, measured in rest:
            states = to_states(speeds)
            if desaturate:
                states = desat(states, MAX_SPEED)
            for s, m in zip(states, measured):
                s.optimize(m.angle)

    def clock_only():
        for speeds, measured in rest:
            clock()

    def properties_only():
        for speeds, measured in rest:
            speeds.vx, speeds.vy, speeds.omega

    def pack_only():
        for speeds, measured in rest:
            pack_array(measured)

    def unpack_only():
        for b in packed:
            unpack_array(struct, b)

    loops = {"empty": empty, "swmr": ours, "wpimath": theirs, "wpimath_desaturate": lambda: theirs(True),
             "clock": clock_only, "properties": properties_only, "packArray": pack_only, "unpackArray": unpack_only}
    if core is not None:
        loops["step"] = lambda: core.time_steps(steps)
    print("CALLGRIND", ",".join(loops), flush=True)
    for f in loops.values():
        sys.call_tracing(f, ())


def callgrind(periods: int) -> tuple[dict[str, float], str]:
    """Instructions per period of each of callgrind_child's loops (less the empty loop's, except
    for the step, timed in C++), and the backend."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "callgrind.out")
        cmd = ["valgrind", "--tool=callgrind", "--collect-atstart=no", "--toggle-collect=sys_call_tracing",
               "--dump-after=sys_call_tracing", f"--callgrind-out-file={out}", sys.executable, __file__,
               "--callgrind-child", "--periods", str(periods)]
        run = subprocess.run(cmd, capture_output=True, text=True, check=False)
        lines = [line for line in run.stdout.splitlines() if line.startswith(("CALLGRIND ", "BACKEND "))]
        if run.returncode != 0 or len(lines) != 2:
            raise SystemExit(f"valgrind failed ({run.returncode}): {run.stderr[-2000:]}")
        backend = lines[0].split()[1]
        names = lines[1].split()[1].split(",")
        totals = {}
        for k, name in enumerate(names, start=1):
            with open(f"{out}.{k}") as f:
                totals[name] = next(int(line.split()[1]) for line in f if line.startswith("totals:"))
    per = {name: t / (periods - 1) for name, t in totals.items()}
    return {name: v if name == "step" else v - per["empty"] for name, v in per.items() if name != "empty"}, backend


def machine() -> str:
    from measured import cpu_model  # benchmarks/measured.py, beside this script

    return f"{cpu_model()}, {os.cpu_count()} cores, Python {platform.python_version()}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--periods", type=int, default=1000, help="calls per pass (20 ms periods)")
    ap.add_argument("--repeat", type=int, default=15, help="interleaved passes of each")
    ap.add_argument("--quick", action="store_true", help="200 periods, 3 passes (a smoke test)")
    ap.add_argument("--json", help="write the figures here")
    ap.add_argument("--callgrind", action="store_true", help="count instructions with valgrind instead of timing")
    ap.add_argument("--callgrind-child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--write-docs", action="store_true",
                    help="also write the figures to docs/concepts/_measured/ (frc_speed.md, or frc_callgrind.md "
                    "with --callgrind), under the machine line")
    args = ap.parse_args(argv)
    import measured  # benchmarks/measured.py, beside this script

    start = measured.Machine()  # before measuring: the load average at the start
    periods, repeat = (200, 3) if args.quick else (args.periods, args.repeat)
    if periods < 2 or repeat < 1:
        ap.error("--periods must be >= 2 and --repeat >= 1")
    if args.callgrind_child:
        pairs = recorded_inputs(driver_script(periods))
        print("BACKEND", controller().backend, flush=True)
        callgrind_child(pairs)
        return 0
    if args.callgrind:
        return report_callgrind(periods, args.json, start if args.write_docs else None)
    pairs = recorded_inputs(driver_script(periods))
    backend = controller().backend
    # Per period, the fastest of the passes (the others were preempted or disturbed), then the
    # mean over the periods: the cost per call of the whole script, without the machine's noise.
    figures = {}
    for desaturate in (False, True):
        passes = [time_interleaved(pairs, desaturate) for _ in range(repeat)]
        ours = [min(p[0][k] for p in passes) for k in range(periods - 1)]
        theirs = [min(p[1][k] for p in passes) for k in range(periods - 1)]
        med = statistics.median(statistics.median(a) / statistics.median(b) for a, b in passes)
        figures[desaturate] = (statistics.fmean(ours) * 1e6, statistics.fmean(theirs) * 1e6, med)
    alone = {}
    for side in ("swmr", "wpimath"):
        passes = [time_alone(pairs, side) for _ in range(repeat)]
        alone[side] = statistics.fmean(min(p[k] for p in passes) for k in range(periods - 1)) * 1e6
    swmr_us, wpimath_us, paired = figures[False]
    _, desat_us, _ = figures[True]
    ratio = swmr_us / wpimath_us
    python_us = time_python_backend(pairs) * 1e6
    step_us = None
    if backend == "native":
        core = controller()._core
        cmds = [((s.vx, s.vy, s.omega), (0.0, 0.0, 0.0)) for s, _ in pairs]
        step_us = statistics.fmean(core.time_steps(cmds))
    try:
        from importlib.metadata import version

        libs = f"swmr {swmr.__version__}, robotpy-wpimath {version('robotpy-wpimath')}"
    except Exception:  # noqa: BLE001
        libs = f"swmr {swmr.__version__}"
    print(f"machine: {machine()}; {libs}; {time.strftime('%Y-%m-%d')}")
    print(f"{periods - 1} periods, each call timed {repeat} times interleaved with the other side; "
          "mean over the periods of the fastest time [us per call]:")
    print(f"  swmr.frc calculate ({backend})                  {swmr_us:7.2f}")
    print(f"  wpimath toSwerveModuleStates + optimize          {wpimath_us:7.2f}")
    print(f"  wpimath ... + desaturateWheelSpeeds              {desat_us:7.2f}")
    print(f"ratio swmr / wpimath (toSwerveModuleStates + optimize): {ratio:.2f} "
          f"(ratio of the per-pass medians: {paired:.2f}); target <= 1.00: {'met' if ratio <= 1.0 else 'not met'}")
    alone_ratio = alone["swmr"] / alone["wpimath"]
    print(f"each side alone in its loop (its code kept in the caches): swmr {alone['swmr']:.2f} us, wpimath "
          f"{alone['wpimath']:.2f} us, ratio {alone_ratio:.2f}; target <= 1.00: {'met' if alone_ratio <= 1.0 else 'not met'}")
    if step_us is not None:
        print(f"for reference: the compiled control step alone {step_us:.2f} us (mean, C++ timer); "
              f"the Python backend {python_us:.1f} us per call")
    if args.write_docs:
        rows = [(f"swmr.frc `calculate` ({backend})", f"{swmr_us:.2f}"),
                ("wpimath `toSwerveModuleStates` + `optimize`", f"{wpimath_us:.2f}"),
                ("wpimath ... + `desaturateWheelSpeeds`", f"{desat_us:.2f}"),
                ("swmr.frc `calculate` (Python backend)", f"{python_us:.1f}")]
        if step_us is not None:
            rows.append(("the compiled control step alone (C++ timer)", f"{step_us:.2f}"))
        body = [f"{libs}; {periods - 1} periods of a 20 ms driver script, each call timed {repeat} times "
                "interleaved with the other side; mean over the periods of the fastest time:", "",
                "| call | µs per call |", "|---|---|", *(f"| {a} | {b} |" for a, b in rows), "",
                "| ratio swmr / wpimath (`toSwerveModuleStates` + `optimize`) | value |", "|---|---|",
                f"| the calls interleaved | {ratio:.2f} |", f"| each side alone in its loop | {alone_ratio:.2f} |"]
        path = measured.write(measured.MEASURED / "frc_speed.md", start, measured.command_line(__file__),
                              "\n".join(body))
        print(f"wrote {path}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"per_call_us": {"swmr": swmr_us, "wpimath": wpimath_us, "wpimath_desaturate": desat_us},
                       "ratio": ratio, "paired_ratio": paired, "alone_us": alone, "alone_ratio": alone_ratio,
                       "backend": backend,
                       "python_backend_us": python_us, "core_step_us": step_us, "periods": periods,
                       "repeat": repeat, "machine": machine()}, f, indent=2)
    return 0


def report_callgrind(periods: int, json_path: str | None, write_docs=None) -> int:
    """Print (and with ``write_docs``, the measured.Machine of the start, write) the counts."""
    counts, backend = callgrind(periods)
    ratio = counts["swmr"] / counts["wpimath"]
    print(f"machine: {machine()}; swmr {swmr.__version__}; {time.strftime('%Y-%m-%d')}")
    print(f"{periods - 1} periods, each side alone under callgrind; instructions per call (the loop's own "
          "instructions subtracted):")
    rows = [(f"swmr.frc calculate ({backend})", "swmr"), ("wpimath toSwerveModuleStates + optimize", "wpimath"),
            ("wpimath ... + desaturateWheelSpeeds", "wpimath_desaturate")]
    for label, key in rows:
        print(f"  {label:46s} {counts[key]:9.0f}")
    print(f"ratio swmr / wpimath (toSwerveModuleStates + optimize): {ratio:.2f}; "
          f"target <= 1.00: {'met' if ratio <= 1.0 else 'not met'}")
    parts = [("the clock (the controller's time source)", "clock"), ("speeds.vx, .vy, .omega", "properties"),
             ("wpistruct.packArray(measured)", "packArray"),
             ("wpistruct.unpackArray(4 states)", "unpackArray"), ("the compiled control step alone", "step")]
    print("where swmr's go, each part alone (a call from Python: its call's own cost included):")
    for label, key in parts:
        if key in counts:
            print(f"  {label:46s} {counts[key]:9.0f}")
    if write_docs is not None:
        import measured
        from importlib.metadata import version

        body = [f"swmr {swmr.__version__}, robotpy-wpimath {version('robotpy-wpimath')}; {periods - 1} periods of "
                "a 20 ms driver script, each side alone under callgrind; instructions per call (the loop's own "
                "subtracted):", "", "| call | instructions |", "|---|---|",
                *(f"| {label} | {counts[key]:,.0f} |" for label, key in rows),
                f"| ratio swmr / wpimath (`toSwerveModuleStates` + `optimize`) | {ratio:.2f} |",
                f"| ratio swmr / wpimath with `desaturateWheelSpeeds` | {counts['swmr'] / counts['wpimath_desaturate']:.2f} |",
                "", "Where swmr's go, each part alone (a call from Python: its call's own cost included):", "",
                "| part | instructions |", "|---|---|",
                *(f"| {label} | {counts[key]:,.0f} |" for label, key in parts if key in counts)]
        path = measured.write(measured.MEASURED / "frc_callgrind.md", write_docs, measured.command_line(__file__),
                              "\n".join(body))
        print(f"wrote {path}")
    if json_path:
        with open(json_path, "w") as f:
            json.dump({"instructions_per_call": counts, "ratio": ratio, "backend": backend, "periods": periods,
                       "machine": machine()}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
