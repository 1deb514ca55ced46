#!/usr/bin/env python3
"""Convert a recorded control sequence (``model``, ``params``, ``reset``, ``inputs``; the JSON
records of ../shared/repro and tests/data/fuzz_*.json) whose ``params`` use the settings that
are now limit components (``enforce_drive_limits``, ``enforce_steer_jerk``,
``enforce_steer_range``, ``jerk_plan_share``, ``contact_accel_max``) or the removed boolean pair
``exact_translation`` / ``translation_handover``, into the current form: a ``limits`` list of
``{"kind": ...}`` tables and ``translation``; a setting that had no effect with the others (now
a ConfigError) is set to its default, which changes no step.

    python tools/convert_record.py OLD.json -o NEW.json
    python tools/convert_record.py OLD.json --check   # the converted parameters load
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import fuzzkit  # noqa: E402  (the fuzz's own mapping of drawn settings onto the components)
import swmr  # noqa: E402


def _enc(x):
    return str(x) if isinstance(x, float) and not math.isfinite(x) else x


def convert(record: dict) -> dict:
    """The record with its ``params`` in the current form."""
    fields = fuzzkit.params_fields({k: fuzzkit.decode(v) for k, v in record["params"].items()})
    params = swmr.ControllerParams.from_dict(fields)  # it loads (or raises, naming the field)
    data = params.to_dict()
    data["limits"] = [{k: _enc(v) for k, v in lim.items()} for lim in data["limits"]]
    return {**record, "params": {k: (v if k == "limits" else _enc(v)) for k, v in data.items()}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("record", type=Path)
    ap.add_argument("-o", "--output", type=Path, help="the converted record (default: stdout)")
    ap.add_argument("--check", action="store_true", help="only check that it converts and loads")
    args = ap.parse_args(argv)
    new = convert(json.loads(args.record.read_text()))
    if args.check:
        print(f"{args.record}: limits {[lim['kind'] for lim in new['params']['limits']]}")
    elif args.output:
        args.output.write_text(json.dumps(new))
    else:
        sys.stdout.write(json.dumps(new))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
