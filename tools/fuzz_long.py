"""Long fuzz of the control loop: >= 1,000,000 steps of arbitrary commands and faulty
measurements, driven by a seeded PRNG instead of Hypothesis so a million steps take minutes.

    python tools/fuzz_long.py [--steps 1000000] [--seconds S] [--seed 0] [--json report.json]
    python tools/fuzz_long.py --seed 0 --sequence 123      # replay one sequence, print it
    python tools/fuzz_long.py --profile classic            # the MPO-700, test and mild robots

The default "wide" profile (tests/fuzzkit.py: wide_sequence) draws random robots of 3-12
wheels and every RobotModel and ControllerParams field across the whole range validation
accepts (the edges, inf where allowed, steer stops down to a pi-wide range, every anchor,
choice and switch), commands and measurements from the whole double range, wheels reset or
measured beyond their stops, ideal and lagging plants, and runs the Python step and the
compiled core in lock step (every output and state compared bit for bit). After every step it
checks: no exception, every output finite, steer rate and acceleration within the model's
limits, and every limit the parameters enforce (jerk, range, drive). Sequence k of seed s
draws from random.Random(f"{s}-{k}"), so a reported sequence replays on its own. Prints a
report (exit 1 if anything was found). The "classic" profile is the one tools/regression.py
replays: the MPO-700, the test robots and mild random robots, paper and robust
configurations; it exits 1 on the first violation.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import random
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import swmr  # noqa: E402
from conftest import ROBOTS  # noqa: E402
from fuzzkit import corrupt, wide_sequence  # noqa: E402

TOL = 1e-9
SPECIAL = [0.0, 1e-300, 1e-10, 1.0, -1.0, 1e12, -1e12, 1e300, -1e300, math.nan, math.inf, -math.inf]
FAULTS = ["ok"] * 6 + ["nan", "frozen", "jump2pi", "jumppi", "random", "short", "huge"]


def random_robot(rng: random.Random) -> swmr.RobotModel:
    if rng.random() < 0.5:
        return ROBOTS[rng.choice(sorted(ROBOTS))]()
    while True:
        n = rng.randint(3, 8)
        hips = [(rng.uniform(-1, 1), rng.uniform(-1, 1)) for _ in range(n)]
        if min(math.dist(p, q) for i, p in enumerate(hips) for q in hips[i + 1:]) < 0.05:
            continue
        try:
            return swmr.RobotModel(
                hip_positions=hips, steer_offset=rng.uniform(0, 0.1), wheel_radius=rng.uniform(0.02, 0.3),
                steer_rate_max=rng.uniform(0.3, 6.0), steer_accel_max=rng.uniform(1.0, 60.0),
            )
        except swmr.ConfigError:
            continue


def component(rng):
    r = rng.random()
    if r < 0.6:
        return rng.uniform(-2, 2)
    if r < 0.9:
        return rng.choice(SPECIAL)
    return rng.uniform(-1e6, 1e6)


def command(rng):
    r = rng.random()
    if r < 0.5:
        return (component(rng), component(rng), component(rng))
    if r < 0.8:
        return (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))
    if r < 0.9:
        return None
    if r < 0.95:
        return [rng.uniform(-1, 1) for _ in range(rng.choice([0, 1, 2, 4, 5]))]
    return rng.choice(["abc", 3.0, b"xyz", (1, 2, "x")])


def one_sequence(rng: random.Random, counts: Counter) -> int:
    model = random_robot(rng)
    robust = rng.random() < 0.5
    timeout = rng.choice([0.05, 0.5, 5.0])
    if robust:
        params = swmr.ControllerParams.robust(command_timeout=timeout)
        model = dataclasses.replace(
            model, drive_rate_max=rng.uniform(1.0, 50.0), drive_accel_max=rng.uniform(5.0, 200.0),
            steer_jerk_max=rng.choice([math.inf, 40.0 * model.steer_accel_max]),
            steer_angle_min=-rng.choice([math.inf, math.pi, 1.5 * math.pi]),
            steer_angle_max=rng.choice([math.inf, math.pi, 1.5 * math.pi]),
        )
    else:
        params = swmr.ControllerParams(command_timeout=timeout)
    ctrl = swmr.Controller(model, params)
    ctrl.reset()
    plant = swmr.IdealPlant() if rng.random() < 0.5 else swmr.SteerLagPlant(0.05)
    n = model.num_wheels
    js = plant.reset(model, [0.0] * n)
    prev_js = js
    prev_r, prev_a, prev_d = [0.0] * n, [0.0] * n, [0.0] * n
    cmd = (0.1, 0.0, 0.0)
    steps = rng.randint(20, 400)
    fault_rate = rng.choice([0.0, 0.05, 0.3])
    for k in range(steps):
        if rng.random() < 0.2:
            cmd = command(rng)
        kind = rng.choice(FAULTS) if rng.random() < fault_rate else "ok"
        meas = corrupt(kind, js, prev_js, n, lambda: rng.uniform(-10, 10))
        out = ctrl.step(cmd, None, meas)
        for flag in swmr.Status:
            if flag in out.status:
                counts[flag.name] += 1
        vals = out.steer_rates + out.drive_rates + out.steer_angles + out.twist + out.icr_ref + out.icr_next
        if not all(math.isfinite(v) for v in vals):
            raise AssertionError(f"non-finite output at step {k}: {out}")
        accels = []
        for r, p, a0 in zip(out.steer_rates, prev_r, prev_a):
            a = (r - p) / params.dt
            if abs(r) > model.steer_rate_max + TOL or abs(a) > model.steer_accel_max + TOL:
                raise AssertionError(f"steer limit violated at step {k}: rate {r}, accel {a}, {model}")
            if robust and abs(a - a0) / params.dt > model.steer_jerk_max * (1 + 1e-9) + 1e-6:
                raise AssertionError(f"jerk limit violated at step {k}: {(a - a0) / params.dt}, {model}")
            accels.append(a)
        if robust:
            for b in out.steer_angles:
                if not model.steer_angle_min - TOL <= b <= model.steer_angle_max + TOL:
                    raise AssertionError(f"steer range violated at step {k}: {b}, {model}")
            for d, p in zip(out.drive_rates, prev_d):
                if abs(d) > model.drive_rate_max + TOL or abs(d - p) / params.dt > model.drive_accel_max * (1 + 1e-12) + TOL:
                    raise AssertionError(f"drive limit violated at step {k}: {d} (prev {p}), {model}")
        prev_r, prev_a, prev_d = out.steer_rates, accels, out.drive_rates
        prev_js = js
        js = plant.step(out.steer_rates, out.drive_rates, params.dt)
    counts["robust_steps" if robust else "paper_steps"] += steps
    return steps


def _classic(args) -> int:
    rng = random.Random(args.seed)
    counts: Counter = Counter()
    total = seqs = 0
    t0 = time.perf_counter()
    while total < args.steps and (args.seconds is None or time.perf_counter() - t0 < args.seconds):
        state = rng.getstate()
        try:
            total += one_sequence(rng, counts)
        except Exception as exc:  # report with a reproducer, then fail
            print(f"FAILED in sequence {seqs} (seed {args.seed}): {type(exc).__name__}: {exc}", file=sys.stderr)
            print(f"reproduce: random.Random().setstate({state!r})", file=sys.stderr)
            return 1
        seqs += 1
    elapsed = time.perf_counter() - t0
    report = {"profile": "classic", "steps": total, "sequences": seqs, "seed": args.seed,
              "seconds": round(elapsed, 1), "exceptions": 0, "non_finite_outputs": 0,
              "limit_violations": 0, "status_counts": dict(sorted(counts.items()))}
    print(json.dumps(report, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=2))
    return 0


FOUND = ("raises", "non_finite", "mismatches", "violations")


def _wide(args) -> int:
    native = swmr.core.native.available() and not args.python_only
    counts: Counter = Counter()
    found: list = []
    seqs = 0
    t0 = time.perf_counter()
    only = args.sequence is not None
    first = args.sequence if only else 0
    while counts["steps"] < args.steps and (args.seconds is None or time.perf_counter() - t0 < args.seconds):
        k = first + seqs
        before = {key: counts[key] for key in FOUND}
        details: list = []
        wide_sequence(random.Random(f"{args.seed}-{k}"), counts, violations=details,
                      backends=("python", "native") if native else ("python",))
        seqs += 1
        if any(counts[key] > before[key] for key in FOUND):
            found.append({"sequence": k, "first": [
                {"kind": d[0], "step": d[1], "what": repr(d[2])[:600]} for d in details[:3]],
                "model": repr(details[0][3]) if details else "", "params": repr(details[0][4]) if details else ""})
            if len(found) <= 5:
                print(f"sequence {k}: {found[-1]['first']}", file=sys.stderr)
        if only:
            break
    elapsed = time.perf_counter() - t0
    report = {"profile": "wide", "steps": counts["steps"], "sequences": seqs, "seed": args.seed,
              "native_lock_step": native, "seconds": round(elapsed, 1),
              "exceptions": counts["raises"], "non_finite_outputs": counts["non_finite"],
              "native_python_mismatches": counts["mismatches"],
              "steps_over_a_limit": counts["violations"],
              "sequences_with_findings": [f["sequence"] for f in found][:200],
              "findings": found[:20],
              "status_counts": {k: v for k, v in sorted(counts.items()) if k not in FOUND + ("steps",)}}
    print(json.dumps(report, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=2))
    return 1 if found else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--seconds", type=float, help="stop after this long (at a sequence's end)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--sequence", type=int, help="run only this sequence of the wide profile")
    ap.add_argument("--profile", choices=("wide", "classic"), default="wide")
    ap.add_argument("--python-only", action="store_true", help="wide: without the compiled core")
    ap.add_argument("--json", metavar="FILE", help="also write the report as JSON")
    args = ap.parse_args(argv)
    return _classic(args) if args.profile == "classic" else _wide(args)


if __name__ == "__main__":
    sys.exit(main())
