"""Parameter sweeps: controller parameters x robots x scenarios x plants, one row per run.

A sweep is described by a TOML file (``swmr sweep SPEC.toml``)::

    [sweep]
    robots = ["mpo700", "my_robot.toml"]     # presets or robot files
    configs = ["paper", "robust"]            # base configurations
    scenarios = ["benchmark", "stress"]
    plants = ["ideal", "lag"]
    stress_steps = 2000
    seeds = [0, 1]                           # stress-run seeds (the benchmark has none)
    mode = "random"                          # `samples` draws; "grid": every combination
                                             # of the lists (no ranges)
    samples = 16
    seed = 0                                 # of the random draws
    sensors = ["ideal", "realistic"]         # optional: sensor models (names or TOML files);
                                             # rows then name theirs (column `sensors`)

    [sweep.params]                           # ControllerParams fields to vary
    icr_gain = [3.7, 10.0, 20.0]             # a list: one drawn per sample (grid: each)
    twist_gain = {min = 1.0, max = 10.0, log = true}   # a range (random mode only)

:func:`expand` turns the spec into plain-data tasks; :func:`run_task` runs one (pure, picklable:
the same on any worker); :func:`run_sweep` maps them over a local process pool (all cores by
default) or over an existing Dask cluster (``scheduler="tcp://host:port"``, the ``sweep``
extra), in task order either way. :func:`write_rows` writes CSV or Parquet.
"""

from __future__ import annotations

import csv
import itertools
import math
import multiprocessing
import os
import random
import signal
from collections.abc import Callable, Sequence
from pathlib import Path

from ..core._validate import check_keys
from ..core.params import PRESETS as PARAM_PRESETS, ControllerParams
from ..core.errors import ConfigError, require
from ..formats.io import load_robot, read_toml
from ..simulation.metrics import compute_metrics
from ..core.model import RobotModel
from ..core.robots import PRESETS
from ..simulation.sensors import SensorModel, resolve_sensors
from ..simulation.sim import PLANTS, check_log_size, make_plant, simulate
from ..simulation.trajectories import BenchmarkTrajectory, RandomCommands

__all__ = [
    "available_cores", "check_task", "expand", "load_spec", "ROW_METRICS", "run_sweep", "run_task",
    "sensor_models", "SweepInterrupted", "validate_spec", "worker_count", "write_rows",
]

_SPEC_KEYS = ("robots", "configs", "scenarios", "plants", "stress_steps", "seeds", "mode",
              "samples", "seed", "params", "sensors")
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


def _integer(source: str, key: str, v) -> int:
    """An integer setting of the spec (an integral float such as ``1e4`` is accepted)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v != int(v):
        raise ConfigError(f"{source}: {key} = {v!r}: expected an integer")
    return int(v)


def _list(source: str, key: str, v) -> list:
    if not isinstance(v, list) or not v:
        raise ConfigError(f"{source}: {key} = {v!r}: expected a non-empty list")
    return list(v)


def validate_spec(spec: dict, *, source: str = "sweep", base: Path | None = None) -> dict:
    check_keys(source, spec.keys(), _SPEC_KEYS)
    out = {
        "robots": ["mpo700"],
        "configs": ["paper"],
        "scenarios": ["benchmark"],
        "plants": ["ideal"],
        "stress_steps": _integer(source, "stress_steps", spec.get("stress_steps", 2000)),
        "seeds": [_integer(source, "seeds", s) for s in _list(source, "seeds", spec.get("seeds", [0]))],
        "mode": spec.get("mode", "grid"),
        "samples": _integer(source, "samples", spec.get("samples", 8)),
        "seed": _integer(source, "seed", spec.get("seed", 0)),
        "params": spec.get("params", {}),
    }
    for key in ("robots", "configs", "scenarios", "plants"):
        out[key] = _list(source, key, spec.get(key, out[key]))
    if not isinstance(out["params"], dict):
        raise ConfigError(f"{source}: params = {out['params']!r}: expected a [sweep.params] table")
    out["params"] = dict(out["params"])
    for s in out["scenarios"]:
        if s not in ("benchmark", "stress"):
            raise ConfigError(f"{source}: scenario {s!r}: expected 'benchmark' or 'stress'")
    for p in out["plants"]:
        if p not in PLANTS:
            raise ConfigError(f"{source}: plant {p!r}: expected one of {PLANTS}")
    for c in out["configs"]:
        if c not in PARAM_PRESETS:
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
    out["sensor_models"] = None
    if "sensors" in spec:
        out["sensor_models"] = sensor_models(_list(source, "sensors", spec["sensors"]), base, source)
    out["source"] = source
    return out


def sensor_models(names: Sequence[str], base: Path | None = None, source: str = "sweep") -> list:
    """(name, fields) of each sensor model named (a preset or a TOML file, relative to
    ``base``), as plain data for the tasks."""
    out = []
    for name in names:
        if not isinstance(name, str):
            raise ConfigError(f"{source}: sensors entry {name!r}: expected 'ideal', 'realistic' or a TOML file")
        spec = name
        if name.endswith(".toml") and base is not None and not Path(name).is_absolute():
            spec = str(base / name)
        try:
            model = resolve_sensors(spec)
        except ConfigError as exc:
            raise ConfigError(f"{source}: sensors entry {name!r}: {exc}") from None
        out.append((Path(name).stem if name.endswith(".toml") else name, model.to_dict()))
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


def _task_params(task: dict) -> ControllerParams:
    """The controller parameters of a task: its base configuration with the swept fields."""
    base = ControllerParams.preset(task["config"])
    fields = {f: getattr(base, f) for f in ControllerParams.__dataclass_fields__}
    return ControllerParams(**{**fields, **task["params"]})


def _task_duration(model: RobotModel, task: dict, params: ControllerParams) -> float:
    """Simulated time of a task [s]: the benchmark's, or ``stress_steps`` control periods."""
    if task["scenario"] == "benchmark":
        return BenchmarkTrajectory(model).duration
    return task["stress_steps"] * params.dt


def check_task(task: dict, source: str = "sweep") -> None:
    """Everything :func:`run_task` would refuse, refused now: the parameters (valid ranges,
    and against the robot), and the size of the run's log (:func:`swmr.simulation.sim.check_log_size`);
    the error names the task."""
    model = RobotModel.from_dict(task["robot"])
    what = (f"{source}: task {task['task']} (robot {model.name}, config {task['config']}"
            + "".join(f", {k} = {v!r}" for k, v in sorted(task["params"].items()))
            + (f", scenario stress, stress_steps = {task['stress_steps']}" if task["scenario"] == "stress" else "")
            + ")")
    try:
        params = _task_params(task)
        params.check_against(model)
        check_log_size(model.num_wheels, params.dt, _task_duration(model, task, params),
                       truth=task["plant"] == "mujoco")
    except ConfigError as exc:
        raise ConfigError(f"{what}: {exc}") from None
    except TypeError as exc:  # a value of the wrong type reaching a comparison
        raise ConfigError(f"{what}: {exc}") from None


def expand(spec: dict) -> list[dict]:
    """All tasks of a validated spec, as plain data (picklable, JSON-able). Every task is
    checked (:func:`check_task`) before any runs: a sweep fails in no time, not after hours."""
    tasks = []
    checked = set()
    source = spec.get("source", "sweep")
    sensors = spec.get("sensor_models") or [None]
    for r, (robot, config, params, scenario, plant, sensed) in enumerate(itertools.product(
        spec["robot_models"], spec["configs"], _param_sets(spec), spec["scenarios"], spec["plants"],
        sensors,
    )):
        seeds = spec["seeds"] if scenario == "stress" else [None]
        for seed in seeds:
            task = {
                "task": len(tasks), "robot": robot, "config": config, "params": params,
                "scenario": scenario, "plant": plant, "seed": seed,
                "stress_steps": spec["stress_steps"],
            }
            if sensed is not None:
                task["sensors"], task["sensor_model"] = sensed
            # The checks depend on the robot, the parameters, the scenario and whether the
            # plant has a ground truth, not on the seed: once per combination.
            key = (robot["name"], id(robot), config, repr(sorted(params.items())), scenario, plant == "mujoco")
            if key not in checked:
                check_task(task, source)
                checked.add(key)
            tasks.append(task)
    return tasks


def run_task(task: dict) -> dict:
    """Run one task; returns its row (inputs + the scalar metrics of :data:`ROW_METRICS`)."""
    model = RobotModel.from_dict(task["robot"])
    params = _task_params(task)
    if task["scenario"] == "benchmark":
        traj = BenchmarkTrajectory(model)
    else:
        traj = RandomCommands(model, duration=task["stress_steps"] * params.dt, seed=task["seed"])
    sensors = SensorModel(**task["sensor_model"]) if "sensor_model" in task else None
    log = simulate(model, traj, params=params, plant=make_plant(task["plant"]),
                   sensors=None if sensors is None or sensors.is_ideal else sensors)
    m = compute_metrics(log, model)
    row = {
        "task": task["task"], "robot": model.name, "config": task["config"],
        "scenario": task["scenario"], "plant": task["plant"],
        **({"sensors": task["sensors"]} if "sensors" in task else {}),
        "seed": task["seed"],
        **{f"param.{k}": v for k, v in sorted(task["params"].items())},
    }
    row.update({k: m.get(k) for k in ROW_METRICS})
    return row


def available_cores() -> int:
    """CPU cores this process may run on (its affinity mask where the OS has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - macOS, Windows
        return os.cpu_count() or 1


def worker_count(workers: int | None, tasks: int) -> int:
    """Local worker processes for ``tasks`` tasks: ``workers`` (default: every core), at most
    one per task and one per core (more only compete for the same cores and memory)."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ConfigError(f"workers = {workers!r}: must be an integer >= 1")
    return max(1, min(workers or available_cores(), available_cores(), tasks))


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`run_sweep`: ``rows`` holds the rows of the runs that finished,
    in task order (``None`` for the others)."""

    def __init__(self, rows: list[dict | None]) -> None:
        done = sum(r is not None for r in rows)
        super().__init__(f"{done} of {len(rows)} runs done")
        self.rows = rows


def _ignore_sigint() -> None:
    """In a worker: Ctrl-C is the parent's to handle (it stops the pool), so the workers do
    not each print a KeyboardInterrupt traceback."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_indexed(item: tuple[int, dict]) -> tuple[int, dict]:
    return item[0], run_task(item[1])


def run_sweep(
    tasks: Sequence[dict],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[dict]:
    """Run ``tasks``; rows in task order. ``workers=1`` runs in this process (sequential);
    default: a process pool of one worker per core (:func:`worker_count`: never more than the
    cores or the tasks); ``scheduler``: the address of a running Dask distributed scheduler
    (``tcp://host:port``) or a ``dask.distributed.Client``. Ctrl-C stops every worker and
    raises :class:`SweepInterrupted` with the rows done so far."""
    total = len(tasks)
    rows: list[dict | None] = [None] * total
    done = 0

    def finished(i: int, row: dict) -> None:
        nonlocal done
        rows[i] = row
        done += 1
        if progress:
            progress(done, total)

    try:
        if scheduler is not None:
            distributed = require("dask.distributed", "sweep", "Sweeps on a Dask cluster")
            client = scheduler if isinstance(scheduler, distributed.Client) else distributed.Client(scheduler)
            try:
                futures = client.map(run_task, list(tasks), pure=False)
                index = {f.key: i for i, f in enumerate(futures)}
                for fut in distributed.as_completed(futures):
                    finished(index[fut.key], fut.result())
            finally:
                if not isinstance(scheduler, distributed.Client):
                    client.close()
            return rows  # type: ignore[return-value]
        workers = worker_count(workers, total)
        if workers == 1:
            for i, t in enumerate(tasks):
                finished(i, run_task(t))
            return rows  # type: ignore[return-value]
        # multiprocessing's pool, not concurrent.futures': on Ctrl-C (or an error) leaving the
        # block terminates the workers at once instead of waiting for their runs to end.
        with multiprocessing.get_context().Pool(workers, initializer=_ignore_sigint) as pool:
            for i, row in pool.imap_unordered(_run_indexed, enumerate(tasks)):
                finished(i, row)
        return rows  # type: ignore[return-value]
    except KeyboardInterrupt:
        raise SweepInterrupted(rows) from None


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
