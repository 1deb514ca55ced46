"""Parameter sweeps: controller parameters x robots x scenarios x plants, one row per run.

A sweep is described by a TOML file (``swmr sweep SPEC.toml``)::

    [sweep]
    robots = ["mpo700", "my_robot.toml"]     # presets or robot files
    configs = ["paper", "robust"]            # base configurations
    scenarios = ["benchmark", "stress"]
    plants = ["ideal", "lag"]
    stress_steps = 2000
    seeds = [0, 1]                           # stress-run seeds (the benchmark has none)
    mode = "grid"                            # or "random": `samples` draws from the ranges
    samples = 16
    seed = 0                                 # of the random draws

    [sweep.params]                           # ControllerParams fields to vary
    icr_gain = [3.7, 10.0, 20.0]             # grid values
    twist_gain = {min = 1.0, max = 10.0, log = true}   # a range (random mode)

:func:`expand` turns the spec into plain-data tasks; :func:`run_task` runs one (pure, picklable:
the same on any worker); :func:`run_sweep` maps them over a local process pool (all cores by
default) or over an existing Dask cluster (``scheduler="tcp://host:port"``, the ``sweep``
extra), in task order either way. :func:`write_rows` writes CSV or Parquet.
"""

from __future__ import annotations

import csv
import itertools
import math
import os
import random
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ._validate import check_keys
from .params import ControllerParams
from .errors import ConfigError, require
from .io import load_robot, read_toml
from .metrics import compute_metrics
from .model import RobotModel
from .robots import PRESETS
from .sim import PLANTS, make_plant, simulate
from .trajectories import BenchmarkTrajectory, RandomCommands

_SPEC_KEYS = ("robots", "configs", "scenarios", "plants", "stress_steps", "seeds", "mode",
              "samples", "seed", "params")
# Metrics copied into each row (scalars only).
ROW_METRICS = (
    "steer_rate_violations", "steer_accel_violations", "steer_jerk_violations",
    "steer_range_violations", "drive_rate_violations", "drive_accel_violations", "nan_count",
    "no_skid_residual_max", "lateral_slip_rms", "lateral_slip_max", "drive_rate_abs_max",
    "settle_time_sum", "unsettled_segments", "steer_chatter_windows", "frozen_fraction",
)


def load_spec(path: str | Path) -> dict:
    """Read and validate a sweep spec (TOML, a ``[sweep]`` table)."""
    path = Path(path)
    data = read_toml(path, "sweep spec")
    spec = data.get("sweep")
    if not isinstance(spec, dict):
        raise ConfigError(f"{path}: expected a [sweep] table")
    return validate_spec(spec, source=str(path), base=path.parent)


def validate_spec(spec: dict, *, source: str = "sweep", base: Path | None = None) -> dict:
    check_keys(source, spec.keys(), _SPEC_KEYS)
    out = {
        "robots": list(spec.get("robots", ["mpo700"])),
        "configs": list(spec.get("configs", ["paper"])),
        "scenarios": list(spec.get("scenarios", ["benchmark"])),
        "plants": list(spec.get("plants", ["ideal"])),
        "stress_steps": int(spec.get("stress_steps", 2000)),
        "seeds": [int(s) for s in spec.get("seeds", [0])],
        "mode": spec.get("mode", "grid"),
        "samples": int(spec.get("samples", 8)),
        "seed": int(spec.get("seed", 0)),
        "params": dict(spec.get("params", {})),
    }
    for s in out["scenarios"]:
        if s not in ("benchmark", "stress"):
            raise ConfigError(f"{source}: scenario {s!r}: expected 'benchmark' or 'stress'")
    for p in out["plants"]:
        if p not in PLANTS:
            raise ConfigError(f"{source}: plant {p!r}: expected one of {PLANTS}")
    for c in out["configs"]:
        if c not in ("paper", "robust"):
            raise ConfigError(f"{source}: config {c!r}: expected 'paper' or 'robust'")
    if out["mode"] not in ("grid", "random"):
        raise ConfigError(f"{source}: mode = {out['mode']!r}: expected 'grid' or 'random'")
    if out["stress_steps"] < 1 or out["samples"] < 1:
        raise ConfigError(f"{source}: stress_steps and samples must be >= 1")
    check_keys(f"{source} [sweep.params]", out["params"].keys(), list(ControllerParams.__dataclass_fields__))
    for k, v in out["params"].items():
        if isinstance(v, dict):
            check_keys(f"{source} [sweep.params.{k}]", v.keys(), ("min", "max", "log"))
            if out["mode"] == "grid":
                raise ConfigError(f"{source}: params.{k} is a range: use mode = \"random\" or a list")
            if not (isinstance(v.get("min"), (int, float)) and isinstance(v.get("max"), (int, float))
                    and v["min"] <= v["max"]):
                raise ConfigError(f"{source}: params.{k} = {v}: need numbers min <= max")
            if v.get("log") and v["min"] <= 0:
                raise ConfigError(f"{source}: params.{k}: log ranges need min > 0")
        elif not isinstance(v, list) or not v:
            raise ConfigError(f"{source}: params.{k} = {v!r}: expected a non-empty list or a range table")
    robots = []
    for r in out["robots"]:
        if r in PRESETS:
            robots.append(PRESETS[r]().to_dict())
        else:
            p = Path(r) if base is None or Path(r).is_absolute() else base / r
            robots.append(load_robot(p).to_dict())
    out["robot_models"] = robots
    return out


def _param_sets(spec: dict) -> list[dict]:
    params = spec["params"]
    if not params:
        return [{}]
    names = sorted(params)
    if spec["mode"] == "grid":
        return [dict(zip(names, combo)) for combo in itertools.product(*(params[n] for n in names))]
    rng = random.Random(spec["seed"])
    sets = []
    for _ in range(spec["samples"]):
        d = {}
        for n in names:
            v = params[n]
            if isinstance(v, dict):
                lo, hi = float(v["min"]), float(v["max"])
                d[n] = math.exp(rng.uniform(math.log(lo), math.log(hi))) if v.get("log") else rng.uniform(lo, hi)
            else:
                d[n] = rng.choice(v)
        sets.append(d)
    return sets


def expand(spec: dict) -> list[dict]:
    """All tasks of a validated spec, as plain data (picklable, JSON-able)."""
    tasks = []
    for robot, config, params, scenario, plant in itertools.product(
        spec["robot_models"], spec["configs"], _param_sets(spec), spec["scenarios"], spec["plants"]
    ):
        seeds = spec["seeds"] if scenario == "stress" else [None]
        for seed in seeds:
            tasks.append({
                "task": len(tasks), "robot": robot, "config": config, "params": params,
                "scenario": scenario, "plant": plant, "seed": seed,
                "stress_steps": spec["stress_steps"],
            })
    return tasks


def run_task(task: dict) -> dict:
    """Run one task; returns its row (inputs + the scalar metrics of :data:`ROW_METRICS`)."""
    model = RobotModel.from_dict(task["robot"])
    base = ControllerParams.robust() if task["config"] == "robust" else ControllerParams()
    fields = {f: getattr(base, f) for f in ControllerParams.__dataclass_fields__}
    params = ControllerParams(**{**fields, **task["params"]})
    if task["scenario"] == "benchmark":
        traj = BenchmarkTrajectory(model)
    else:
        traj = RandomCommands(model, duration=task["stress_steps"] * params.dt, seed=task["seed"])
    log = simulate(model, traj, params=params, plant=make_plant(task["plant"]))
    m = compute_metrics(log, model)
    row = {
        "task": task["task"], "robot": model.name, "config": task["config"],
        "scenario": task["scenario"], "plant": task["plant"], "seed": task["seed"],
        **{f"param.{k}": v for k, v in sorted(task["params"].items())},
    }
    row.update({k: m.get(k) for k in ROW_METRICS})
    return row


def run_sweep(
    tasks: Sequence[dict],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[dict]:
    """Run ``tasks``; rows in task order. ``workers=1`` runs in this process (sequential);
    default: a process pool of ``os.cpu_count()`` workers; ``scheduler``: the address of a
    running Dask distributed scheduler (``tcp://host:port``) or a ``dask.distributed.Client``."""
    total = len(tasks)
    rows: list[dict | None] = [None] * total
    done = 0
    if scheduler is not None:
        distributed = require("dask.distributed", "sweep", "Sweeps on a Dask cluster")
        client = scheduler if isinstance(scheduler, distributed.Client) else distributed.Client(scheduler)
        try:
            futures = client.map(run_task, list(tasks), pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            for fut in distributed.as_completed(futures):
                rows[index[fut.key]] = fut.result()
                done += 1
                if progress:
                    progress(done, total)
        finally:
            if not isinstance(scheduler, distributed.Client):
                client.close()
        return rows  # type: ignore[return-value]
    workers = workers or os.cpu_count() or 1
    if workers == 1:
        for i, t in enumerate(tasks):
            rows[i] = run_task(t)
            if progress:
                progress(i + 1, total)
        return rows  # type: ignore[return-value]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futs = {pool.submit(run_task, t): i for i, t in enumerate(tasks)}
        from concurrent.futures import as_completed

        for fut in as_completed(futs):
            rows[futs[fut]] = fut.result()
            done += 1
            if progress:
                progress(done, total)
    return rows  # type: ignore[return-value]


def write_rows(rows: Sequence[dict], path: str | Path) -> Path:
    """Write rows as ``.csv`` (stdlib) or ``.parquet`` (pyarrow, the ``sweep`` extra)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    columns = list(dict.fromkeys(k for r in rows for k in r))
    if path.suffix == ".csv":
        with path.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=columns)
            w.writeheader()
            for r in rows:
                w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in columns})
        return path
    if path.suffix == ".parquet":
        pa = require("pyarrow", "sweep", "Writing Parquet")
        pq = require("pyarrow.parquet", "sweep", "Writing Parquet")
        table = pa.table({k: [r.get(k) for r in rows] for k in columns})
        pq.write_table(table, path)
        return path
    raise ConfigError(f"output {str(path)!r}: suffix must be .csv or .parquet")
