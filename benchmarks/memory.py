"""Peak memory of a logged run against its length: `swmr simulate` writing its log.

Each run is `swmr simulate --scenario random --duration K*dt --no-plots --quiet --out DIR`
(metrics, log.npz, log.csv), in a fresh subprocess, which reports its peak resident set size
(``ru_maxrss``) and its resident size once swmr and numpy are imported. The log's arrays stay
in memory for the metrics (``swmr.simulation.sim.log_bytes_per_step`` bytes per step, 384 B for four
wheels); everything else — the CSV text written in blocks, the metrics' temporaries — should
not grow with the run. The table prints, per run, the peak, the arrays, the rest, and the
ratio of the peak's growth to the arrays' growth from the shortest run (1.0 would mean the
arrays are all that grows; the CSV used to add ~6.5 kB per step, a ratio of ~18).

    python benchmarks/memory.py                       # 10k, 100k and 1M steps (minutes: see the time column)
    python benchmarks/memory.py --steps 1000,20000    # quicker
    python benchmarks/memory.py --write-docs          # the table into docs/concepts/_measured/memory.md
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import measured

CHILD = r"""
import json, resource, sys
def rss_now():
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
import numpy, swmr, swmr.front.cli
base = rss_now()
steps, dt, out = int(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
rc = swmr.front.cli.main(["simulate", "--scenario", "random", "--duration", repr(steps * dt), "--dt", repr(dt),
                    "--seed", "1", "--no-plots", "--quiet", "--out", out])
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux: kB
print(json.dumps({"rc": rc, "base": base, "peak": peak}))
"""


def measure(steps: int, dt: float) -> dict:
    """One run in a fresh interpreter: its peak RSS, import baseline, log size and time."""
    from swmr.formats.log import log_bytes_per_step

    with tempfile.TemporaryDirectory(prefix="swmr-memory-") as tmp:
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", CHILD, str(steps), repr(dt), tmp],
                              capture_output=True, text=True, check=False)
        elapsed = time.perf_counter() - t0
        if proc.returncode != 0:
            raise SystemExit(f"run of {steps} steps failed (exit {proc.returncode}): {proc.stderr.strip()}")
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        if r["rc"] != 0:
            raise SystemExit(f"swmr simulate of {steps} steps exited {r['rc']}: {proc.stderr.strip()}")
        csv_bytes = (Path(tmp) / "log.csv").stat().st_size
    arrays = log_bytes_per_step(4) * steps  # the MPO-700
    return {"steps": steps, "peak": r["peak"], "base": r["base"], "arrays": arrays,
            "rest": r["peak"] - r["base"] - arrays, "csv": csv_bytes, "seconds": elapsed}


def table(rows: list[dict]) -> str:
    mb = 1e6
    first = rows[0]
    lines = [
        "| steps | peak RSS [MB] | after import [MB] | log arrays [MB] | rest [MB] | rest per step [B] "
        "| growth / arrays' growth | log.csv [MB] | time [s] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        grow = r["arrays"] - first["arrays"]
        ratio = f"{(r['peak'] - first['peak']) / grow:.2f}" if grow > 0 else "—"
        lines.append(
            f"| {r['steps']:,} | {r['peak'] / mb:.0f} | {r['base'] / mb:.0f} | {r['arrays'] / mb:.1f} | "
            f"{r['rest'] / mb:.0f} | {r['rest'] / r['steps']:.0f} | {ratio} | {r['csv'] / mb:.0f} | "
            f"{r['seconds']:.1f} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", default="10000,100000,1000000",
                    help="comma-separated run lengths in control periods (default: 10000,100000,1000000)")
    ap.add_argument("--dt", type=float, default=0.025, help="control period [s] (default: 0.025)")
    ap.add_argument("--json", action="store_true", help="print the rows as JSON")
    ap.add_argument("--write-docs", nargs="?", const=str(measured.MEASURED / "memory.md"), metavar="FILE",
                    help="also write the table as Markdown, headed by the machine and the command "
                         "(default FILE: docs/concepts/_measured/memory.md)")
    a = ap.parse_args(argv)
    machine = measured.Machine()
    steps = sorted(int(float(s)) for s in a.steps.split(",") if s.strip())
    if not steps or steps[0] < 1:
        ap.error(f"--steps {a.steps!r}: give positive step counts")
    rows = []
    for k in steps:
        rows.append(measure(k, a.dt))
        print(f"{k:,} steps: peak {rows[-1]['peak'] / 1e6:.0f} MB ({rows[-1]['seconds']:.1f} s)",
              file=sys.stderr, flush=True)
    print(json.dumps(rows, indent=2) if a.json else table(rows))
    if a.write_docs:
        body = (f"One run per row: `swmr simulate --scenario random --no-plots` of the MPO-700 at "
                f"t_s = {a.dt * 1e3:g} ms (metrics, log.npz and log.csv written) in a fresh process; time is "
                "the whole process, start to exit.\n\n" + table(rows))
        path = measured.write(a.write_docs, machine, measured.command_line(__file__), body)
        print(f"wrote {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
