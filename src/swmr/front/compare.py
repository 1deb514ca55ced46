"""Side-by-side evaluation of controller configurations (``swmr compare``).

Every configuration runs the paper's benchmark and a seeded random-command stress run on each
plant; :func:`compare` returns one row of headline metrics per (configuration, scenario,
plant), JSON-ready.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence

from ..simulation.baselines import BASELINES
from ..core.controller import Controller
from ..core.params import PRESETS, ControllerParams
from ..core.errors import ConfigError
from ..formats.log import JUMP_MIN
from ..simulation.metrics import compute_metrics
from ..core.model import RobotModel
from ..simulation.sensors import SensorModel
from ..simulation.sim import make_plant, simulate
from ..simulation.trajectories import BenchmarkTrajectory, RandomCommands

__all__ = [
    "backend_of", "COLUMNS", "compare", "compare_periods", "CONFIG_NAMES", "format_period_table",
    "format_table", "period_row", "PERIOD_VIOLATIONS", "preset", "resolve", "SCENARIOS", "with_period",
]

SCENARIOS = ("benchmark", "stress")

# (metric key, column title, number format) of the comparison table.
COLUMNS = (
    ("steer_rate_violations", "rate viol", "d"),
    ("steer_accel_violations", "accel viol", "d"),
    ("steer_jerk_violations", "jerk viol", "d"),
    ("steer_range_violations", "range viol", "d"),
    ("drive_rate_violations", "drive viol", "d"),
    ("drive_accel_violations", "drive acc viol", "d"),
    ("nan_count_outputs", "NaN outputs", "d"),  # non-finite controller outputs (inputs: nan_count_inputs)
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

CONFIG_NAMES = (*PRESETS, *BASELINES)


def preset(name: str) -> ControllerParams:
    """A named configuration of our controller (``swmr.core.params.PRESETS``)."""
    if name not in PRESETS:
        raise ConfigError(f"configuration {name!r}: expected 'paper', 'robust' or a TOML file")
    return ControllerParams.preset(name)


def resolve(name: str) -> ControllerParams | Callable[[RobotModel], object]:
    """A configuration by name: our controller's presets, or a baseline class
    (``wpilib``, ``cosine``, ``setpoint``; see :mod:`swmr.simulation.baselines`)."""
    if name in BASELINES:
        return BASELINES[name]
    if name in PRESETS:
        return preset(name)
    raise ConfigError(
        f"configuration {name!r}: expected one of {', '.join(CONFIG_NAMES)} or a TOML file"
    )


def backend_of(controller: object) -> str:
    """The library that computed a controller's commands: a baseline's ``backend``
    (e.g. ``"robotpy-wpimath 2026.2.2"``, ``"swmr (hand-written)"``), else ``"swmr <version>"``.
    A :class:`Controller`'s ``backend`` ("auto", "native", "python") picks an implementation
    of the same step (bit-identical), not another library: it is ``"swmr <version>"`` too."""
    from .. import __version__

    if isinstance(controller, Controller):
        return f"swmr {__version__}"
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
        "nan_count": m["nan_count"],
        "nan_count_inputs": m["nan_count_inputs"],
        "settle_times": [g["settle_time"] for g in segs] if scenario == "benchmark" else None,
        "steer_rate_max": max(m["steer_rate_max"]),
        "steer_accel_max": max(m["steer_accel_max"]),
        "steer_jerk_max": m["steer_jerk_max"],
        "drive_accel_abs_max": m["drive_accel_abs_max"],
    }
    if scenario != "benchmark":
        # No jumps to settle or hips to chatter about; and the ground-truth twist error is
        # measured against the command, which the stress run drives up to 1e12 m/s: the same
        # ~1e11 for every controller, no information.
        for k in ("settle_time_sum", "unsettled_segments", "steer_chatter_windows",
                  "true_linear_error_rms", "true_angular_error_rms"):
            row[k] = None
    return row


def _factory(model: RobotModel, config: ControllerParams | Callable[[RobotModel], object]):
    """A function making a fresh controller of ``config`` for ``model``."""
    if isinstance(config, ControllerParams):
        config.check_against(model)
        return lambda: Controller(model, config)
    return lambda: config(model)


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
    sensors: Mapping[str, SensorModel] | None = None,
) -> list[dict]:
    """Run every configuration on every scenario, plant and sensor model; one metrics row
    per run.

    A configuration is a :class:`ControllerParams` (our controller) or a factory
    ``model -> controller`` (e.g. a class of :mod:`swmr.simulation.baselines`). The stress run is
    :class:`~swmr.simulation.trajectories.RandomCommands` of ``stress_steps`` control periods (seeded by
    ``seed``, the same for every configuration). If ``logs`` is a dict, the benchmark logs
    are stored in it by (config, plant) (by (config, "plant/sensors") for sensors other than
    ideal). ``on_run(config, scenario, plant)`` is called after each run. ``sensors`` maps a
    name to a :class:`~swmr.simulation.sensors.SensorModel` (default: ``{"ideal": SensorModel()}``, the
    plant's exact joints); each row names its ``sensors``.
    """
    for s in scenarios:
        if s not in SCENARIOS:
            raise ConfigError(f"scenario {s!r}: expected one of {SCENARIOS}")
    if not isinstance(stress_steps, int) or stress_steps < 1:
        raise ConfigError(f"stress_steps = {stress_steps!r}: must be an integer >= 1")
    sensors = _sensor_models(sensors)
    rows = []
    for name, config in configs.items():
        make = _factory(model, config)
        first = make()
        dt, backend = first.params.dt, backend_of(first)
        for scenario in scenarios:
            if scenario == "benchmark":
                traj = BenchmarkTrajectory(model)
            else:
                traj = RandomCommands(model, duration=stress_steps * dt, seed=seed)
            for plant in plants:
                for sname, smodel in sensors.items():
                    log = simulate(
                        model, traj, controller=make(), plant=make_plant(plant, lag_time_constant),
                        sensors=None if smodel.is_ideal else smodel,
                    )
                    if logs is not None and scenario == "benchmark":
                        logs[(name, plant) if sname == "ideal" else (name, f"{plant}/{sname}")] = log
                    rows.append({**_row(name, scenario, plant, compute_metrics(log, model)),
                                 "sensors": sname, "backend": backend})
                    if on_run is not None:
                        on_run(name, scenario, plant)
    return rows


def _sensor_models(sensors: Mapping[str, SensorModel] | None) -> dict[str, SensorModel]:
    if sensors is None:
        return {"ideal": SensorModel()}
    if not sensors:
        raise ConfigError("sensors: give at least one sensor model")
    for k, v in sensors.items():
        if not isinstance(v, SensorModel):
            raise ConfigError(f"sensors[{k!r}] = {v!r}: expected a SensorModel")
    return dict(sensors)


def _cell(row: dict, key: str, fmt: str) -> str:
    v = row.get(key)
    if v is None:
        return "-"
    text = format(v, ".3g" if fmt.endswith("f") and abs(v) >= 1e5 else fmt)  # 2.14e+08, not 214196823.3966
    if key == "settle_time_sum" and row.get("unsettled_segments"):
        text += f" ({row['unsettled_segments']} never)"  # a jump that never settles counts its segment
    return text


def format_table(rows: Sequence[dict], width: int | None = None) -> str:
    """Plain-text tables, readable for any number of configurations: one block per
    (scenario, plant), one line per configuration, one column per metric (columns empty in a
    block are left out), wrapped to ``width`` characters (default: the terminal's, else 100)
    by repeating the configuration column. A settling-time sum with jumps that never settle
    says so: ``16.45 (1 never)``."""
    if width is None:
        import shutil

        width = shutil.get_terminal_size((100, 24)).columns or 100
    width = max(width, 40)
    columns = [c for c in COLUMNS if c[0] != "unsettled_segments"]  # shown in the settle cell
    groups = list(dict.fromkeys((r["scenario"], r["plant"], r.get("sensors", "ideal")) for r in rows))
    blocks = []
    for scenario, plant, sensors in groups:
        sel = [r for r in rows if (r["scenario"], r["plant"], r.get("sensors", "ideal")) == (scenario, plant, sensors)]
        names = [str(r["config"]) for r in sel]
        name_w = max(len("config"), *(len(n) for n in names))
        cols = []
        for key, title, fmt in columns:
            cells = [_cell(r, key, fmt) for r in sel]
            if all(c == "-" for c in cells):
                continue
            w = max(len(title), *(len(c) for c in cells))
            cols.append((title.rjust(w), [c.rjust(w) for c in cells]))
        lines = [f"{scenario} / {plant}" + ("" if sensors == "ideal" else f" / sensors {sensors}")]
        chunk: list = []
        used = name_w
        for col in cols + [None]:
            if col is not None and (not chunk or used + 2 + len(col[0]) <= width):
                chunk.append(col)
                used += 2 + len(col[0])
                continue
            lines.append("  ".join(["config".ljust(name_w)] + [h for h, _ in chunk]))
            for i, n in enumerate(names):
                lines.append("  ".join([n.ljust(name_w)] + [c[i] for _, c in chunk]))
            if col is not None:
                lines.append("")
                chunk, used = [col], name_w + 2 + len(col[0])
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


# ----- control quality across control periods ---------------------------------------------------
PERIOD_VIOLATIONS = (
    ("steer_rate_violations", "rate"),
    ("steer_accel_violations", "acc"),
    ("steer_jerk_violations", "jerk"),
    ("steer_range_violations", "range"),
    ("drive_rate_violations", "drv rate"),
    ("drive_accel_violations", "drv acc"),
)


def with_period(config: ControllerParams | Callable[[RobotModel], object], dt: float):
    """The configuration at control period ``dt`` [s]: our controller's parameters with
    ``dt`` replaced, or a baseline class given ``ControllerParams(dt=dt)``."""
    if isinstance(config, ControllerParams):
        return dataclasses.replace(config, dt=dt)
    return lambda model, f=config: f(model, params=ControllerParams(dt=dt))


def period_row(config: str, plant: str, dt: float, m: dict, model: RobotModel,
               sensors: str = "ideal") -> dict:
    """One row of the period table from a benchmark run's metrics: the settling-time sum
    over the jumps (a jump never settled counts as its whole segment), the jumps never
    settled, each jump's settling time and rebound (the largest error once it first fell
    below 10 % of its jump, / the jump), the frozen share, the QP RELAXED steps and the
    violations of every limit."""
    jumps = [g for g in m["segments"] if (g["command_jump"] or 0.0) >= JUMP_MIN]
    rebounds = [g["rebound"] for g in jumps if g["rebound"] is not None]
    return {
        "config": config,
        "plant": plant,
        "sensors": sensors,
        "dt": dt,
        "steps": m["steps"],
        "settle_sum": m["settle_time_sum"],
        "never": m["unsettled_segments"],
        "jumps": len(jumps),
        "settle_times": [g["settle_time"] for g in jumps],
        "segment_starts": [g["t_start"] for g in jumps],
        "rebound_max": max(rebounds) if rebounds else None,
        "rebounds": [g["rebound"] for g in jumps],
        "frozen": m["frozen_fraction"],
        "relaxed": m["status_counts"]["RELAXED"],
        **{k: m[k] for k, _ in PERIOD_VIOLATIONS},
    }


def compare_periods(
    model: RobotModel,
    configs: Mapping[str, ControllerParams | Callable[[RobotModel], object]],
    dts: Sequence[float],
    *,
    plants: Sequence[str] = ("ideal", "lag"),
    lag_time_constant: float = 0.05,
    on_run: Callable[[str, str, str], None] | None = None,
    sensors: Mapping[str, SensorModel] | None = None,
) -> list[dict]:
    """The paper's benchmark for every configuration x plant x sensor model x control period
    ``dts`` [s]: one :func:`period_row` per run (``sensors`` as in :func:`compare`)."""
    sensors = _sensor_models(sensors)
    rows = []
    traj = BenchmarkTrajectory(model)
    for dt in dts:
        for name, config in configs.items():
            make = _factory(model, with_period(config, dt))
            for plant in plants:
                for sname, smodel in sensors.items():
                    log = simulate(model, traj, controller=make(),
                                   plant=make_plant(plant, lag_time_constant),
                                   sensors=None if smodel.is_ideal else smodel)
                    rows.append(period_row(name, plant, dt, compute_metrics(log, model), model, sname))
                    if on_run is not None:
                        on_run(name, f"benchmark at {dt * 1000:g} ms", plant)
    return rows


def format_period_table(rows: Sequence[dict]) -> str:
    """The period table as Markdown: one line per configuration x plant x period."""
    def s(x, fmt=".2f"):
        return "never" if x is None else format(x, fmt)

    # The sensors column only when some run is not on ideal sensors (the table is unchanged otherwise).
    with_sensors = any(r.get("sensors", "ideal") != "ideal" for r in rows)
    lines = [
        "| config | plant | " + ("sensors | " if with_sensors else "") + "dt [ms] | settle sum [s] | "
        "never | max rebound | frozen | RELAXED steps | violations rate/acc/jerk/range/drv rate/drv acc |",
        "|---|---|---|---|---|---|---|---|---|" + ("---|" if with_sensors else ""),
    ]
    for r in rows:
        viol = " / ".join(str(r[k]) for k, _ in PERIOD_VIOLATIONS)
        sensors = f" {r.get('sensors', 'ideal')} |" if with_sensors else ""
        lines.append(
            f"| {r['config']} | {r['plant']} |{sensors} {r['dt'] * 1000:g} | {r['settle_sum']:.2f} | "
            f"{r['never']} of {r['jumps']} | {s(r['rebound_max'])} | {100 * r['frozen']:.2f} % | "
            f"{r['relaxed']} of {r['steps']} | {viol} |"
        )
    return "\n".join(lines)
