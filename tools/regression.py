"""Bit-for-bit regression of the control step: record every step's output and state, compare.

    python tools/regression.py capture DIR [--quick]   # write DIR/<run>.txt.gz
    python tools/regression.py compare DIR [--quick]   # exit 1 at the first differing step
    python tools/regression.py compare DIR --backend native   # the compiled core against DIR

Runs: the paper benchmark and a seeded 10,000-step random stress run on the MPO-700 and the
3- and 6-wheel test robots, paper and robust configurations, ideal and 50 ms lag plants (24
runs), the benchmark at t_s = 2 ms (paper, robust), and seeded fuzz sequences (the fault model
of tools/fuzz_long.py's classic profile: arbitrary commands, faulty measurements, random robots;
and groups of 10 sequences of its wide profile: every model and parameter field across its
validated range, whole-double-range inputs, wheels beyond their stops). Each step is
recorded as ``repr`` of (StepOutput, ControllerState): float reprs round-trip exactly, so equal
text means equal bits (and -0.0 is told from 0.0). ``--quick`` keeps 2,000 stress steps.
``--backend native`` runs every swmr.Controller on the compiled core (swmr._core) and records
what its step returns and the state it then holds; the default, ``python``, records the Python
reference's pure step function.
"""

from __future__ import annotations

import argparse
import gzip
import os
import random
import sys
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import swmr  # noqa: E402
import swmr.core.controller as ctl  # noqa: E402
from conftest import ROBOTS  # noqa: E402


def _recording(lines: list[str]):
    inner = ctl.step

    def step(*args):
        out, state = inner(*args)
        lines.append(repr((out, state)))
        return out, state

    return inner, step


def _recording_native(lines: list[str]):
    inner = swmr.Controller.step

    def step(self, *args, **kwargs):
        if not self.native:
            raise RuntimeError("--backend native: a Controller runs the Python step")
        out = inner(self, *args, **kwargs)
        lines.append(repr((out, self.state)))
        return out

    return inner, step


def runs(quick: bool):
    """(name, callable running it) for every regression run."""
    stress = 2000 if quick else 10_000
    for robot in sorted(ROBOTS):
        for config in ("paper", "robust"):
            for plant in ("ideal", "lag"):
                for scenario in ("benchmark", "stress"):

                    def run(robot=robot, config=config, plant=plant, scenario=scenario):
                        model = ROBOTS[robot]()
                        params = swmr.ControllerParams.robust() if config == "robust" else swmr.ControllerParams()
                        traj = (swmr.BenchmarkTrajectory(model) if scenario == "benchmark"
                                else swmr.RandomCommands(model, duration=stress * params.dt, seed=0))
                        swmr.simulate(model, traj, params=params, plant=plant)

                    yield f"{robot}-{config}-{plant}-{scenario}", run
    for config in ("paper", "robust"):

        def run2(config=config):
            model = swmr.robots.mpo700()
            base = swmr.ControllerParams.robust if config == "robust" else swmr.ControllerParams
            swmr.simulate(model, swmr.BenchmarkTrajectory(model), params=base(dt=0.002))

        yield f"mpo700-{config}-ideal-benchmark-2ms", run2

    def fuzz():
        import fuzz_long

        rng = random.Random(12345)
        total = 0
        while total < (5000 if quick else 40_000):
            total += fuzz_long.one_sequence(rng, Counter())

    yield "fuzz", fuzz

    def fuzz_wide(first: int):
        from fuzzkit import wide_sequence

        for k in range(first, first + 10):
            wide_sequence(random.Random(f"regression-{k}"), Counter(), backends=("auto",))

    for first in range(0, 40 if quick else 200, 10):
        yield f"fuzz-wide-{first // 10:02d}", lambda first=first: fuzz_wide(first)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("mode", choices=("capture", "compare"))
    ap.add_argument("dir", type=Path)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--only", help="run only names containing this text")
    ap.add_argument("--backend", choices=("python", "native"), default="python",
                    help="the step to record: the Python reference (default) or the compiled core")
    args = ap.parse_args(argv)
    os.environ["SWMR_BACKEND"] = args.backend
    args.dir.mkdir(parents=True, exist_ok=True)
    failed = 0
    for name, run in runs(args.quick):
        if args.only and args.only not in name:
            continue
        lines: list[str] = []
        if args.backend == "native":
            inner, rec = _recording_native(lines)
            swmr.Controller.step = rec
            try:
                run()
            finally:
                swmr.Controller.step = inner
        else:
            inner, rec = _recording(lines)
            ctl.step = rec
            try:
                run()
            finally:
                ctl.step = inner
        path = args.dir / f"{name}.txt.gz"
        if args.mode == "capture":
            with gzip.open(path, "wt") as f:
                f.write("\n".join(lines))
            print(f"{name}: {len(lines)} steps")
            continue
        with gzip.open(path, "rt") as f:
            ref = f.read().split("\n")
        if args.quick:
            ref = ref[: len(lines)]  # a quick run is a prefix of the full one
        first = next((k for k, (a, b) in enumerate(zip(ref, lines)) if a != b), None)
        if first is None and len(ref) == len(lines):
            print(f"{name}: {len(lines)} steps identical")
            continue
        failed += 1
        if first is None:
            print(f"{name}: {len(lines)} steps, reference has {len(ref)}")
        else:
            print(f"{name}: differs at step {first} of {len(lines)}\n  ref: {ref[first][:2000]}\n  now: {lines[first][:2000]}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
