"""Control quality at every control period a real robot uses (issue 14).

Runs the paper's 30 s benchmark on the MPO-700 for each configuration x plant x period and
prints, per run: the settling-time sum over the 13 jumps (a jump never settled counts as its
whole segment), how many jumps never settled, the settling time of each jump segment, the
largest error after an error first fell below 10 % of its jump ("rebound", as a fraction of
the jump), the frozen share, the QP ``RELAXED`` steps, and the violations of every limit
(steer rate / acceleration / jerk / range, drive rate / acceleration). Everything comes from
``swmr.compute_metrics`` (one implementation of settling: :mod:`swmr.simulation.metrics`).

For ``robust`` it also checks the issue's targets against the paper's 25 ms run on the same
plant, and ``--stress`` adds seeded 10,000-step random stress runs of the 3-, 4- and 6-wheel
test robots (``tests/conftest.py``'s ``ROBOTS``) on the lag plant at every period.

    python benchmarks/periods.py                       # paper + robust, ideal + lag, 5 periods
    python benchmarks/periods.py --configs robust --plants ideal --dts 0.002
    python benchmarks/periods.py --stress --configs robust
    python benchmarks/periods.py --plants mujoco --dts 0.002 --configs robust   # the sim extra
    python benchmarks/periods.py --sensors ideal,realistic --configs robust   # a sensors column
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
from pathlib import Path

import swmr
from swmr.front.compare import PERIOD_VIOLATIONS, period_row

DTS = (0.001, 0.002, 0.005, 0.01, 0.025)
LAG_TAU = 0.05  # [s] the 50 ms first-order steer lag
VIOLATIONS = PERIOD_VIOLATIONS
# Targets of issue 14 (robust only).
SETTLE_SPREAD = 0.15  # settle sum within 15 % of its own 25 ms value
SETTLE_VS_PAPER = 0.6  # and at most 0.6 x the paper's at 25 ms
REBOUND_MAX = 0.25  # error never back above 25 % of the jump once it fell below 10 %
RELAXED_MAX = 0.001  # QP RELAXED on at most 0.1 % of the steps


def params_for(config: str, dt: float) -> swmr.ControllerParams:
    if config == "paper":
        return swmr.ControllerParams.paper(dt=dt)
    if config == "robust":
        return swmr.ControllerParams.robust(dt=dt)
    raise SystemExit(f"config {config!r}: expected paper or robust")


def plant_for(name: str):
    if name == "lag":
        return swmr.SteerLagPlant(LAG_TAU)
    return name  # "ideal" or "mujoco" (physics at 1 ms)


def sensors_for(name: str) -> swmr.SensorModel:
    from swmr.simulation.sensors import resolve_sensors

    return resolve_sensors(name)


def benchmark_row(config: str, plant: str, dt: float, sensors: str = "ideal") -> dict:
    """The benchmark at ``dt``: :func:`swmr.front.compare.period_row` (the ``swmr compare --dt`` row)
    plus the largest jerk beyond the model's limit; the controller fed the plant's joints
    through ``sensors`` (``ideal``, ``realistic`` or a TOML file)."""
    model = swmr.robots.mpo700()
    s = sensors_for(sensors)
    log = swmr.simulate(
        model, swmr.BenchmarkTrajectory(model), params=params_for(config, dt), plant=plant_for(plant),
        sensors=None if s.is_ideal else s,
    )
    m = swmr.compute_metrics(log, model)
    return {**period_row(config, plant, dt, m, model, sensors),
            "jerk_excess": max(0.0, (m["steer_jerk_max"] or 0.0) - model.steer_jerk_max)}


def _load_test_robots() -> dict:
    path = Path(__file__).resolve().parent.parent / "tests" / "conftest.py"
    spec = importlib.util.spec_from_file_location("_swmr_test_robots", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)  # type: ignore[union-attr]
    return mod.ROBOTS


def stress_row(robot: str, factory, config: str, dt: float, steps: int, seed: int) -> dict:
    model = factory()
    traj = swmr.RandomCommands(model, duration=steps * dt, seed=seed)
    log = swmr.simulate(model, traj, params=params_for(config, dt), plant=swmr.SteerLagPlant(LAG_TAU))
    m = swmr.compute_metrics(log, model)
    return {
        "robot": robot,
        "wheels": model.num_wheels,
        "config": config,
        "dt": dt,
        "steps": m["steps"],
        "frozen": m["frozen_fraction"],
        "relaxed": m["status_counts"]["RELAXED"],
        "nan": m["nan_count"],
        **{k: m[k] for k, _ in VIOLATIONS},
    }


def _s(x, fmt=".2f") -> str:
    return "never" if x is None else format(x, fmt)


def _viol(r: dict) -> str:
    return " / ".join(str(r[k]) for k, _ in VIOLATIONS)


def targets(row: dict, own25: dict | None, paper25: dict | None) -> list[str]:
    """The issue's targets this robust run misses (empty: all met)."""
    miss = []
    if row["never"]:
        miss.append(f"{row['never']} never settled")
    if own25 is not None and row["settle_sum"] > (1 + SETTLE_SPREAD) * own25["settle_sum"]:
        miss.append(f"sum {row['settle_sum']:.2f} > 1.15 x own 25 ms ({own25['settle_sum']:.2f})")
    if paper25 is not None:
        if row["settle_sum"] > SETTLE_VS_PAPER * paper25["settle_sum"]:
            miss.append(f"sum > 0.6 x paper 25 ms ({SETTLE_VS_PAPER * paper25['settle_sum']:.2f})")
        late = [
            f"{t0:g} s"
            for t0, a, b in zip(row["segment_starts"], row["settle_times"], paper25["settle_times"])
            if b is not None and (a is None or a > b + 1e-9)
        ]
        if late:
            miss.append("later than paper 25 ms at " + ", ".join(late))
    if row["rebound_max"] is not None and row["rebound_max"] > REBOUND_MAX:
        miss.append(f"rebound {row['rebound_max']:.2f} > {REBOUND_MAX}")
    if row["relaxed"] > RELAXED_MAX * row["steps"]:
        miss.append(f"RELAXED {row['relaxed']} > 0.1 %")
    if row["frozen"] > 0:
        miss.append("frozen")
    if any(row[k] for k, _ in VIOLATIONS):
        miss.append("limit violated")
    return miss


def print_benchmark(rows: list[dict]) -> None:
    key = {(r["config"], r["plant"], r["sensors"], r["dt"]): r for r in rows}
    print(
        "| config | plant | sensors | dt [ms] | settle sum [s] | never (of 13) | max rebound | frozen | "
        "RELAXED steps | violations rate/acc/jerk/range/drv rate/drv acc | max jerk excess "
        "[rad/s^3] | targets |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        tgt = ""
        if r["config"] == "robust":
            # Against the runs on the same sensors.
            miss = targets(r, key.get(("robust", r["plant"], r["sensors"], 0.025)),
                           key.get(("paper", r["plant"], r["sensors"], 0.025)))
            tgt = "met" if not miss else "; ".join(miss)
        print(
            f"| {r['config']} | {r['plant']} | {r['sensors']} | {r['dt'] * 1000:g} | {r['settle_sum']:.2f} | "
            f"{r['never']} | {_s(r['rebound_max'])} | {100 * r['frozen']:.2f} % | "
            f"{r['relaxed']} of {r['steps']} | {_viol(r)} | {r['jerk_excess']:.2g} | {tgt} |"
        )
    print()
    starts = rows[0]["segment_starts"]
    _per_segment(rows, starts, "settle_times", "Settling time per jump segment [s] (segment start in s):")
    print()
    _per_segment(rows, starts, "rebounds",
                 "Rebound per jump segment (max error after first falling below 10 %, / jump):")


def _per_segment(rows: list[dict], starts: list[float], key: str, title: str) -> None:
    print(title)
    print("| config | plant | sensors | dt [ms] | " + " | ".join(f"{t:g}" for t in starts) + " |")
    print("|---|---|---|---|" + "---|" * len(starts))
    for r in rows:
        print(f"| {r['config']} | {r['plant']} | {r['sensors']} | {r['dt'] * 1000:g} | "
              + " | ".join(_s(x) for x in r[key]) + " |")


def print_stress(rows: list[dict]) -> None:
    print("| robot (wheels) | config | dt [ms] | steps | frozen | RELAXED | NaN | violations rate/acc/jerk/range/drv rate/drv acc |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['robot']} ({r['wheels']}) | {r['config']} | {r['dt'] * 1000:g} | {r['steps']} | "
            f"{100 * r['frozen']:.3f} % | {r['relaxed']} | {r['nan']} | {_viol(r)} |"
        )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--configs", default="paper,robust")
    ap.add_argument("--plants", default="ideal,lag", help="ideal, lag (50 ms), mujoco")
    ap.add_argument("--dts", default=",".join(str(d) for d in DTS), help="control periods [s]")
    ap.add_argument("--sensors", default="ideal",
                    help="comma-separated sensor models the controller is fed: ideal, realistic "
                    "(swmr.SensorModel.realistic()) or TOML files (default: ideal)")
    ap.add_argument("--stress", action="store_true", help="also the 10,000-step lag stress runs")
    ap.add_argument("--no-benchmark", action="store_true", help="only the stress runs")
    ap.add_argument("--stress-steps", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path, help="write every row to this JSON file")
    a = ap.parse_args(argv)
    configs = a.configs.split(",")
    plants = a.plants.split(",")
    dts = [float(x) for x in a.dts.split(",")]
    out: dict = {"benchmark": [], "stress": []}
    t0 = time.perf_counter()
    if not a.no_benchmark:
        for plant in plants:
            for sensors in a.sensors.split(","):
                for config in configs:
                    for dt in dts:
                        out["benchmark"].append(benchmark_row(config, plant, dt, sensors))
        print_benchmark(out["benchmark"])
    if a.stress:
        print()
        for name, factory in _load_test_robots().items():
            for config in configs:
                for dt in dts:
                    out["stress"].append(stress_row(name, factory, config, dt, a.stress_steps, a.seed))
        print_stress(out["stress"])
    print(f"\n({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    if a.json:
        a.json.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
