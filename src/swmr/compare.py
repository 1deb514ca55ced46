"""Side-by-side evaluation of controller configurations (``swmr compare``).

Every configuration runs the paper's benchmark and a seeded random-command stress run on each
plant; :func:`compare` returns one row of headline metrics per (configuration, scenario,
plant), JSON-ready.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

from .baselines import BASELINES
from .controller import Controller, ControllerParams
from .errors import ConfigError
from .metrics import compute_metrics
from .model import RobotModel
from .sim import make_plant, simulate
from .trajectories import BenchmarkTrajectory, RandomCommands

SCENARIOS = ("benchmark", "stress")

# (metric key, column title, number format) of the comparison table.
COLUMNS = (
    ("steer_rate_violations", "rate viol", "d"),
    ("steer_accel_violations", "accel viol", "d"),
    ("steer_jerk_violations", "jerk viol", "d"),
    ("steer_range_violations", "range viol", "d"),
    ("drive_rate_violations", "drive viol", "d"),
    ("drive_accel_violations", "drive acc viol", "d"),
    ("nan_count", "NaN", "d"),
    ("drive_rate_abs_max", "max drive [rad/s]", ".3g"),
    ("settle_time_sum", "settle sum [s]", ".3f"),
    ("unsettled_segments", "unsettled", "d"),
    ("translation_end_error", "transl. end err [m/s]", ".4f"),
    ("steer_chatter_windows", "chatter 6-8,10-28 s", ".1f"),
    ("frozen_fraction", "frozen", ".4f"),
    ("relaxed_fraction", "QP relaxed", ".4f"),
    ("no_skid_residual_max", "no-skid resid [m/s]", ".2g"),
    ("lateral_slip_rms", "wheel slip RMS [m/s]", ".4f"),
    ("lateral_slip_max", "wheel slip max [m/s]", ".4f"),
    ("true_linear_error_rms", "true lin. err RMS [m/s]", ".4f"),
    ("true_angular_error_rms", "true ang. err RMS [rad/s]", ".4f"),
    ("odometry_drift_max", "odometry drift max [m]", ".4f"),
)

CONFIG_NAMES = ("paper", "robust", *BASELINES)


def preset(name: str) -> ControllerParams:
    """A named configuration of our controller: ``"paper"`` or ``"robust"``."""
    if name == "paper":
        return ControllerParams.paper()
    if name == "robust":
        return ControllerParams.robust()
    raise ConfigError(f"configuration {name!r}: expected 'paper', 'robust' or a TOML file")


def resolve(name: str) -> ControllerParams | Callable[[RobotModel], object]:
    """A configuration by name: our controller's presets, or a baseline class
    (``wpilib``, ``cosine``, ``setpoint``; see :mod:`swmr.baselines`)."""
    if name in BASELINES:
        return BASELINES[name]
    if name in ("paper", "robust"):
        return preset(name)
    raise ConfigError(
        f"configuration {name!r}: expected one of {', '.join(CONFIG_NAMES)} or a TOML file"
    )


def backend_of(controller: object) -> str:
    """The library that computed a controller's commands: a baseline's ``backend``
    (e.g. ``"robotpy-wpimath 2026.2.2"``, ``"swmr (hand-written)"``), else ``"swmr <version>"``."""
    from . import __version__

    return getattr(controller, "backend", None) or f"swmr {__version__}"


def _row(config: str, scenario: str, plant: str, m: dict) -> dict:
    segs = m["segments"]
    # The benchmark's pure translation is the segment starting at 8 s.
    trans = [g for g in segs if abs(g["t_start"] - 8.0) < 1e-9] if scenario == "benchmark" else []
    row = {
        "config": config,
        "scenario": scenario,
        "plant": plant,
        **{k: m.get(k) for k, _, _ in COLUMNS if k in m},
        "translation_end_error": trans[0]["linear_error_end"] if trans else None,
        "relaxed_fraction": m["status_counts"]["RELAXED"] / max(1, m["steps"]),
        "settle_times": [g["settle_time"] for g in segs] if scenario == "benchmark" else None,
        "steer_rate_max": max(m["steer_rate_max"]),
        "steer_accel_max": max(m["steer_accel_max"]),
        "steer_jerk_max": m["steer_jerk_max"],
        "drive_accel_abs_max": m["drive_accel_abs_max"],
    }
    if scenario != "benchmark":
        for k in ("settle_time_sum", "unsettled_segments", "steer_chatter_windows"):
            row[k] = None
    return row


def compare(
    model: RobotModel,
    configs: Mapping[str, ControllerParams | Callable[[RobotModel], object]],
    *,
    plants: Sequence[str] = ("ideal", "lag"),
    stress_steps: int = 10_000,
    seed: int = 0,
    lag_time_constant: float = 0.05,
    scenarios: Sequence[str] = SCENARIOS,
    logs: dict | None = None,
    on_run: Callable[[str, str, str], None] | None = None,
) -> list[dict]:
    """Run every configuration on every scenario and plant; one metrics row per run.

    A configuration is a :class:`ControllerParams` (our controller) or a factory
    ``model -> controller`` (e.g. a class of :mod:`swmr.baselines`). The stress run is
    :class:`~swmr.trajectories.RandomCommands` of ``stress_steps`` control periods (seeded by
    ``seed``, the same for every configuration). If ``logs`` is a dict, the benchmark logs
    are stored in it by (config, plant). ``on_run(config, scenario, plant)`` is called after
    each run.
    """
    for s in scenarios:
        if s not in SCENARIOS:
            raise ConfigError(f"scenario {s!r}: expected one of {SCENARIOS}")
    if not isinstance(stress_steps, int) or stress_steps < 1:
        raise ConfigError(f"stress_steps = {stress_steps!r}: must be an integer >= 1")
    rows = []
    for name, config in configs.items():
        if isinstance(config, ControllerParams):
            config.check_against(model)
            make = lambda p=config: Controller(model, p)  # noqa: E731
        else:
            make = lambda f=config: f(model)  # noqa: E731
        first = make()
        dt, backend = first.params.dt, backend_of(first)
        for scenario in scenarios:
            if scenario == "benchmark":
                traj = BenchmarkTrajectory(model)
            else:
                traj = RandomCommands(model, duration=stress_steps * dt, seed=seed)
            for plant in plants:
                log = simulate(
                    model, traj, controller=make(), plant=make_plant(plant, lag_time_constant)
                )
                if logs is not None and scenario == "benchmark":
                    logs[(name, plant)] = log
                rows.append({**_row(name, scenario, plant, compute_metrics(log, model)), "backend": backend})
                if on_run is not None:
                    on_run(name, scenario, plant)
    return rows


def format_table(rows: Sequence[dict]) -> str:
    """Plain-text table: one column per run, one line per metric."""
    heads = [f"{r['config']}/{r['scenario']}/{r['plant']}" for r in rows]
    width = max([12] + [len(h) for h in heads])
    label_w = max(len(title) for _, title, _ in COLUMNS)
    lines = [" " * label_w + "  " + "  ".join(h.rjust(width) for h in heads)]
    for key, title, fmt in COLUMNS:
        cells = []
        for r in rows:
            v = r.get(key)
            cells.append(("-" if v is None else format(v, fmt)).rjust(width))
        lines.append(title.ljust(label_w) + "  " + "  ".join(cells))
    return "\n".join(lines)
