#!/usr/bin/env python3
"""Replay a recorded control sequence (``model``, ``params``, ``reset``, ``inputs``: the JSON
records of ../shared/repro and tests/data/fuzz_*.json) on both backends and print each step
where an enforced limit of the model is exceeded (:func:`fuzzkit.limit_violations`: steer rate,
acceleration and jerk, drive rate and acceleration, an angle beyond a stop the step does not
report as ``STEER_BEYOND_STOP``), the steps with a wheel beyond a stop that is being steered
back, and whether the two backends agree bit for bit. Records with the former settings are
converted first (tools/convert_record.py).

    python tools/replay_record.py ../shared/repro/repro_jerk_measured.json
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import fuzzkit  # noqa: E402
import swmr  # noqa: E402


def _convert():
    spec = importlib.util.spec_from_file_location("convert_record", ROOT / "tools" / "convert_record.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def replay(record: dict, backend: str) -> tuple[list[str], int, list[str]]:
    """(the limit excesses, the steps steering a wheel back from beyond a stop, each step's
    output) on ``backend``."""
    fields = fuzzkit.decode(record["model"])
    fields["hip_positions"] = [tuple(h) for h in fields["hip_positions"]]
    model = swmr.RobotModel(**fields)
    params = swmr.ControllerParams.from_dict(fuzzkit.decode(record["params"]))
    ctrl = swmr.Controller.on_backend(backend, model, params)
    ctrl.reset(fuzzkit.decode(record["reset"]) if record.get("reset") is not None else None)
    n = model.num_wheels
    prev_rates, prev_accels, prev_drives = [0.0] * n, [None] * n, [0.0] * n
    over, beyond, lines = [], 0, []
    for k, (cmd, acc, meas) in enumerate(fuzzkit.decode(record["inputs"])):
        out = ctrl.step(cmd, acc, swmr.JointState(**meas) if isinstance(meas, dict) else meas)
        why, accels = fuzzkit.limit_violations(model, params, out, prev_rates, prev_accels, prev_drives)
        if k == 0:  # the first step has no previous command to compare with
            why = [w for w in why if "accel" not in w]
        over += [f"step {k} ({out.status!r}): {w}" for w in why]
        beyond += swmr.Status.STEER_BEYOND_STOP in out.status
        prev_rates, prev_accels, prev_drives = out.steer_rates, accels, out.drive_rates
        lines.append(repr((out, ctrl.state)))
    return over, beyond, lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("record", type=Path)
    args = ap.parse_args(argv)
    record = _convert().convert(json.loads(args.record.read_text()))
    backends = ["python"] + (["native"] if swmr.native_available() else [])
    runs = {}
    for backend in backends:
        over, beyond, runs[backend] = replay(record, backend)
        for line in over[:3]:
            print(f"{backend} {line}")
        print(f"{backend}: {len(over)} steps with a limit exceeded; {beyond} steps steering a "
              f"wheel back from beyond a stop ({len(runs[backend])} steps)")
    if len(runs) == 2:
        first = next((k for k, (a, b) in enumerate(zip(*runs.values())) if a != b), None)
        print("backends: identical" if first is None else f"backends: differ from step {first}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
