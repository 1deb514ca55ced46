"""Write the documentation's simulated figures: the tables the pages include rather than copy.

    python tools/docs_measured.py --write-docs     # ~3 min: rewrite the files below
    python tools/docs_measured.py --check          # ~20 s: exit 1 if a committed file is stale

Simulated figures are deterministic (the same on every machine), so tests/test_docs_measured.py
runs ``--check`` in CI: a change of the controller that moves a figure fails it until this script
is run again. Each file starts with the machine line of benchmarks/measured.py, as the timing
files do; ``--check`` compares what follows the ``<!-- written by ... -->`` line.

* docs/concepts/_measured/compare.md (docs/howto/compare.md, docs/concepts/promises.md): paper
  and robust side by side, ``swmr compare`` with its defaults (MPO-700, t_s = 25 ms, the ideal
  and lag plants, the benchmark and a 10,000-step stress run, seed 0).
* first_run.md (docs/tutorial/first-run.md), periods.md, baselines.md, mujoco.md: see their functions.
* periods_mujoco.md, periods_stress.md (docs/howto/short-periods.md): ``robust()`` on the MuJoCo
  plant and the 10,000-step lag stress runs of the test robots at every period (the runs of
  benchmarks/periods.py ``--plants mujoco`` and ``--stress``); ``--check`` reruns the 25 ms column.
* sensors.md (docs/howto/sensors.md): the benchmark fed perfect and realistic sensors at every
  period; ``--check`` reruns the 25 ms column.
* straight.md (docs/howto/near-straight.md): benchmarks/straight.py's runs, the worst of each
  figure and every run; ``--check`` reruns the runs at each robot's own period.

A file checked by a part of it is regenerated whole by ``--write-docs`` only (~4 min in all).
"""

from __future__ import annotations

import argparse
import functools
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

import measured  # noqa: E402  (benchmarks/measured.py: the machine line)

from swmr.core.robots import mpo700  # noqa: E402
from swmr.front.compare import PERIOD_VIOLATIONS, compare, compare_periods, preset, resolve  # noqa: E402
from swmr.simulation.metrics import JUMP_MIN, compute_metrics  # noqa: E402
from swmr.simulation.sim import make_plant, simulate  # noqa: E402
from swmr.simulation.trajectories import BenchmarkTrajectory  # noqa: E402

COMPARE_MD = measured.MEASURED / "compare.md"
PLANTS = ("ideal", "lag")
CONFIGS = ("paper", "robust")
STRESS_STEPS = 10_000  # `swmr compare --stress-steps` default


def _g(x: float) -> str:
    """Two significant digits, exponent without '+' and leading zeros (1.1e13, 2.6e-7)."""
    if x == 0:
        return "0"
    text = f"{x:.2g}"
    if "e" in text:
        mantissa, exp = text.split("e")
        return f"{mantissa}e{int(exp)}"
    return text


def compare_table() -> str:
    """`swmr compare`'s defaults as the Markdown table of docs/howto/compare.md."""
    model = mpo700()
    rows = compare(model, {c: preset(c) for c in CONFIGS}, plants=list(PLANTS), stress_steps=STRESS_STEPS, seed=0)
    cell = {(r["config"], r["scenario"], r["plant"]): r for r in rows}
    columns = [(c, p) for c in CONFIGS for p in PLANTS]

    def both(c, p, key):
        return cell[c, "benchmark", p][key] + cell[c, "stress", p][key]

    def settle(c, p):
        r = cell[c, "benchmark", p]
        text = f"{r['settle_time_sum']:.2f}" + (f" ({r['unsettled_segments']} never)" if r["unsettled_segments"] else "")
        if c != "paper":
            change = r["settle_time_sum"] / cell["paper", "benchmark", p]["settle_time_sum"] - 1
            text = f"**{text}** ({change * 100:+.0f} %)".replace("-", "−")
        return text

    def chatter(c, p):
        x = cell[c, "benchmark", p]["steer_chatter_windows"]
        ratio = x / cell["paper", "benchmark", p]["steer_chatter_windows"]
        return f"{x:.1f}" + ("" if c == "paper" else f" ({ratio:.2f}×)")

    metrics = [
        ("steer rate / accel violations, benchmark + stress",
         lambda c, p: f"{both(c, p, 'steer_rate_violations')} / {both(c, p, 'steer_accel_violations')}"),
        (f"steer jerk violations (limit {model.steer_jerk_max:g} rad/s³, not enforced by paper), bench / stress",
         lambda c, p: f"{cell[c, 'benchmark', p]['steer_jerk_violations']} / "
                      f"{cell[c, 'stress', p]['steer_jerk_violations']}"),
        ("drive rate / accel violations, stress (not enforced by paper)",
         lambda c, p: f"{cell[c, 'stress', p]['drive_rate_violations']} / {cell[c, 'stress', p]['drive_accel_violations']}"),
        ("NaN/inf outputs, benchmark + stress", lambda c, p: f"{both(c, p, 'nan_count')}"),
        (f"max drive command, stress [rad/s] (limit {model.drive_rate_max:g})",
         lambda c, p: _g(cell[c, "stress", p]["drive_rate_abs_max"])),
        ("settling-time sum over the 13 jump segments [s] (never = segment length)", settle),
        ("pure translation end error [m/s]",
         lambda c, p: f"{cell[c, 'benchmark', p]['translation_end_error']:.4f}"),
        ("steer chatter Σ\\|Δβ̇\\| in 6–8 s and 10–28 s [rad/s]", chatter),
        ("stress: share of steps frozen / QP relaxed",
         lambda c, p: f"{_g(cell[c, 'stress', p]['frozen_fraction'])} / {_g(cell[c, 'stress', p]['relaxed_fraction'])}"),
        ("max no-skid residual, benchmark [m/s]", lambda c, p: _g(cell[c, "benchmark", p]["no_skid_residual_max"])),
        ("max no-skid residual, stress [m/s]", lambda c, p: _g(cell[c, "stress", p]["no_skid_residual_max"])),
    ]
    lines = [f"MPO-700, t_s = 25 ms, `swmr compare` (the benchmark and a {STRESS_STEPS:,}-step stress run, "
             "seed 0):", "",
             "| metric | " + " | ".join(f"{c} {p}" for c, p in columns) + " |",
             "|---|" + "---|" * len(columns)]
    lines += [f"| {name} | " + " | ".join(f(c, p) for c, p in columns) + " |" for name, f in metrics]
    return "\n".join(lines) + "\n"


def _range(xs) -> str:
    return f"{min(xs):.2f}–{max(xs):.2f}" if xs else "—"


def first_run_table() -> str:
    """`swmr benchmark` on the ideal and the 50 ms steer-lag plant: docs/tutorial/first-run.md."""
    model = mpo700()
    params = preset("paper")
    traj = BenchmarkTrajectory(model)
    runs = {plant: compute_metrics(simulate(model, traj, params=params, plant=make_plant(plant, 0.05)), model)
            for plant in PLANTS}

    def segment(m, t_start):
        (g,) = [g for g in m["segments"] if abs(g["t_start"] - t_start) < 1e-9]
        return g

    def settle(m):
        jumps = [g for g in m["segments"] if g["command_jump"] > JUMP_MIN]
        done = [g["settle_time"] for g in jumps if g["settle_time"] is not None]
        never = len(jumps) - len(done)
        return _range(done) + (f", {never} never" if never else "")

    ideal_only = {"lag"}
    metrics = [
        (f"max \\|β̇_ref\\| per wheel [rad/s] (limit {model.steer_rate_max:g})",
         lambda m: " ".join(f"{x:.3f}" for x in m["steer_rate_max"])),
        (f"max \\|β̈_ref\\| per wheel [rad/s²] (limit {model.steer_accel_max:g})",
         lambda m: f"{max(m['steer_accel_max']):.3f} × {model.num_wheels}" if len(set(m["steer_accel_max"])) == 1
         else " ".join(f"{x:.3f}" for x in m["steer_accel_max"])),
        ("steer-rate / -acceleration violations (tol 1e-9)",
         lambda m: f"{m['steer_rate_violations']} / {m['steer_accel_violations']}"),
        ("max no-skid residual ‖G(β_ref) ξ̇_ref‖ [m/s]", lambda m: _g(m["no_skid_residual_max"])),
        ("NaN/inf in the controller's outputs", lambda m: f"{m['nan_count_outputs']}"),
        ("singular wheel 1 during 6–8 s, max \\|β̇\\| [rad/s]",
         lambda m: f"{segment(m, 6.0)['steer_rate_max'][0]:.2f}", ideal_only),
        ("max linear twist error on the parabola (2–6 s) [m/s]",
         lambda m: f"{segment(m, 2.0)['linear_error_max']:.3f}", ideal_only),
        ("time to settle below 10 % of each jump [s]", settle),
        ("pure translation (8–10 s), end linear error [m/s]", lambda m: f"{segment(m, 8.0)['linear_error_end']:.3f}"),
    ]
    lines = ["| metric (MPO-700, t_s = 25 ms) | ideal plant | 50 ms steer-lag plant |", "|---|---|---|"]
    for name, f, *skip in metrics:
        cells = ["—" if skip and plant in skip[0] else f(runs[plant]) for plant in PLANTS]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


DTS = (0.001, 0.002, 0.005, 0.01, 0.025)  # [s] the periods of docs/howto/short-periods.md
# The per-segment table's runs: (config, plant, dt).
SEGMENT_RUNS = (("paper", "ideal", 0.025), ("robust", "ideal", 0.001), ("robust", "ideal", 0.002),
                ("robust", "ideal", 0.025), ("robust", "lag", 0.002))


def periods_tables(dts=DTS) -> str:
    """`swmr compare --dt ...` of paper and robust on the ideal and lag plants (the benchmark at
    every period): docs/howto/short-periods.md. ``dts`` a subset: those columns only."""
    model = mpo700()
    rows = compare_periods(model, {c: preset(c) for c in CONFIGS}, list(dts), plants=list(PLANTS),
                           lag_time_constant=0.05)
    cell = {(r["config"], r["plant"], r["dt"]): r for r in rows}
    robust_violations = sum(r[k] for r in rows if r["config"] == "robust" for k, _ in PERIOD_VIOLATIONS)

    def summary(r):
        settle = f"{r['settle_sum']:.2f}"
        frozen = "0 %" if r["frozen"] == 0 else f"{r['frozen'] * 100:.1f} %"
        rebound = "—" if r["rebound_max"] is None else f"{r['rebound_max']:.2f}"
        return (f"**{settle}**" if r["config"] == "robust" else settle) + f", {r['never']}, {rebound}, {frozen}, {r['relaxed']:,}"

    lines = [f"Settle-time sum [s], jumps never settled (of {rows[0]['jumps']}), max rebound, frozen share, "
             f"QP `RELAXED` steps; lag = 50 ms first-order steer lag; limit violations in the robust runs "
             f"(steer rate, acceleration, jerk, range, drive rate and acceleration): {robust_violations}.", "",
             "| config | plant | " + " | ".join(f"{dt * 1000:g} ms" for dt in dts) + " |",
             "|---|---|" + "---|" * len(dts)]
    for plant in PLANTS:
        for config in CONFIGS:
            lines.append(f"| {config} | {plant} | " + " | ".join(summary(cell[config, plant, dt]) for dt in dts) + " |")
    starts = rows[0]["segment_starts"]
    lines += ["", "Per-segment settling times [s] (columns: segment start [s]):", "",
              "| config | plant | dt | " + " | ".join(f"{s:g}" for s in starts) + " |",
              "|---|---|---|" + "---|" * len(starts)]
    for config, plant, dt in SEGMENT_RUNS:
        if (config, plant, dt) in cell:
            times = cell[config, plant, dt]["settle_times"]
            lines.append(f"| {config} | {plant} | {dt * 1000:g} ms | "
                         + " | ".join("never" if x is None else f"{x:.2f}" for x in times) + " |")
    return "\n".join(lines) + "\n"


def periods_quick() -> str:
    """The 25 ms column of periods_tables: what --check regenerates (the 1 ms runs take a minute)."""
    return periods_tables((0.025,))


ROW_KEYS = ("controller", "backend", "robot", "config", "plant", "sensors", "dt")


def table_cells(text: str) -> dict:
    """The cells of the Markdown tables of ``text``: (table number, row key, column title) -> cell;
    the row key is the row's cells of ``ROW_KEYS`` (those it has)."""
    cells, table, header = {}, -1, None
    for line in text.splitlines():
        if not line.startswith("|"):
            header = None
            continue
        parts = [c.strip() for c in line.strip().strip("|").split("|")]
        if header is None:
            header, table = parts, table + 1
        elif not set(line) <= set("|-"):
            keys = [k for k in ROW_KEYS if k in header]
            key = tuple(parts[header.index(k)] for k in keys)
            for title, value in zip(header, parts):
                if title not in keys:
                    cells[table, key, title] = value
    return cells


BASELINES = ("paper", "robust", "wpilib", "cosine", "pathplanner", "setpoint")
MUJOCO_STRESS_STEPS = 2000
PLANT_NAMES = {"ideal": "ideal", "lag": "lag 50 ms", "mujoco": "MuJoCo"}


def _sig(x: float) -> str:
    """Two significant digits, trailing zeros kept (0.20), one decimal from 10 up (14.8)."""
    return f"{x:.1f}" if abs(x) >= 10 else f"{x:#.2g}".rstrip(".")


def _backend(backend: str) -> str:
    if backend.startswith("robotpy-"):
        return "**real** " + backend.removeprefix("robotpy-")
    return "hand-written" if "hand-written" in backend else backend


@functools.lru_cache(maxsize=None)
def _baseline_rows(configs: tuple, plants: tuple) -> dict:
    """(config, scenario, plant) -> `swmr compare` row; MuJoCo's stress run is shorter."""
    model = mpo700()
    resolved = {c: resolve(c) for c in configs}
    rows = []
    for plant in plants:
        steps = MUJOCO_STRESS_STEPS if plant == "mujoco" else STRESS_STEPS
        rows += compare(model, resolved, plants=[plant], stress_steps=steps, seed=0)
    return {(r["config"], r["scenario"], r["plant"]): r for r in rows}


def mujoco_table() -> str:
    """The benchmark on the MuJoCo plant, with its ground truth: docs/howto/mujoco.md (the
    runs of baselines_tables)."""
    cell = _baseline_rows(BASELINES, ("ideal", "lag", "mujoco"))
    lines = ["| controller | wheel slip RMS / max [m/s] | ground-truth twist error RMS, linear / angular | "
             "odometry drift max [m] | settle sum [s] | stopped to re-steer |", "|---|---|---|---|---|---|"]
    for c in BASELINES:
        r = cell[c, "benchmark", "mujoco"]
        name = f"{c} (real)" if r["backend"].startswith("robotpy-") else c
        frozen = "0" if r["frozen_fraction"] == 0 else f"{r['frozen_fraction'] * 100:.1f} %"
        lines.append(f"| {name} | {r['lateral_slip_rms']:.4f} / {r['lateral_slip_max']:.4f} | "
                     f"{r['true_linear_error_rms']:.3f} m/s / {r['true_angular_error_rms']:.3f} rad/s | "
                     f"{r['odometry_drift_max']:.3f} | {r['settle_time_sum']:.2f} | {frozen} |")
    return "\n".join(lines) + "\n"


def baselines_tables(configs=BASELINES, plants=("ideal", "lag", "mujoco")) -> str:
    """`swmr compare` of swmr's configurations and the baselines on each plant (the baselines'
    real libraries with swmr[frc], MuJoCo with swmr[sim]): docs/howto/compare.md."""
    cell = _baseline_rows(tuple(configs), tuple(plants))
    lines = ["| controller | backend | plant | wheel slip RMS / max [m/s] | settle sum [s] | "
             "frozen (stopped to re-steer) | steer jerk viol. | drive accel viol. |", "|---|---|---|---|---|---|---|---|"]
    for plant in plants:
        for c in configs:
            r = cell[c, "benchmark", plant]
            settle = f"{r['settle_time_sum']:.2f}" + (f" ({r['unsettled_segments']} never)" if r["unsettled_segments"] else "")
            lines.append(f"| {c} | {_backend(r['backend'])} | {PLANT_NAMES[plant]} | {r['lateral_slip_rms']:.4f} / "
                         f"{r['lateral_slip_max']:.4f} | {settle} | {_g(r['frozen_fraction'])} | "
                         f"{r['steer_jerk_violations']} | {r['drive_accel_violations']} |")
    lines += ["", f"On the random stress run ({STRESS_STEPS:,} steps on ideal and lag, {MUJOCO_STRESS_STEPS:,} on "
              "MuJoCo; the same commands for all): wheel slip RMS / max [m/s] and share of time stopped while a "
              "motion is commanded:", "",
              "| controller | " + " | ".join(PLANT_NAMES[p] for p in plants) + " |", "|---|" + "---|" * len(plants)]
    for c in configs:
        if c == "paper":
            continue  # no drive limits: it saturates on the 1e12 commands
        real = " (real)" if cell[c, "stress", plants[0]]["backend"].startswith("robotpy-") else ""
        cells = []
        for plant in plants:
            r = cell[c, "stress", plant]
            frozen = "0" if r["frozen_fraction"] == 0 else f"{r['frozen_fraction'] * 100:.1f} %"
            cells.append(f"{_sig(r['lateral_slip_rms'])} / {_sig(r['lateral_slip_max'])}, {frozen}")
        lines.append(f"| {c}{real} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def baselines_quick() -> str:
    """The rows of baselines_tables without optional extras on the ideal plant (what --check runs)."""
    return baselines_tables(("paper", "robust", "setpoint"), ("ideal",))


def _periods_summary(r: dict) -> str:
    frozen = "0 %" if r["frozen"] == 0 else f"{r['frozen'] * 100:.1f} %"
    rebound = "—" if r["rebound_max"] is None else f"{r['rebound_max']:.2f}"
    return f"{r['settle_sum']:.2f}, {r['never']}, {rebound}, {frozen}, {r['relaxed']:,}"


def periods_mujoco_table(dts=DTS) -> str:
    """`robust()` on the MuJoCo plant (physics at 1 ms) at every period: docs/howto/short-periods.md
    (needs swmr[sim]; the runs of ``python benchmarks/periods.py --plants mujoco --configs robust``)."""
    model = mpo700()
    rows = compare_periods(model, {"robust": preset("robust")}, list(dts), plants=["mujoco"])
    violations = sum(r[k] for r in rows for k, _ in PERIOD_VIOLATIONS)
    lines = ["MuJoCo plant (physics at 1 ms), `robust()`: settle-time sum [s], jumps never settled "
             f"(of {rows[0]['jumps']}), max rebound, frozen share, QP `RELAXED` steps; limit violations "
             f"(every limit, every period): {violations}.", "",
             "| config | plant | " + " | ".join(f"{dt * 1000:g} ms" for dt in dts) + " |",
             "|---|---|" + "---|" * len(dts),
             "| robust | mujoco | " + " | ".join(_periods_summary(r) for r in rows) + " |"]
    return "\n".join(lines) + "\n"


def periods_mujoco_quick() -> str:
    """The 25 ms column of periods_mujoco_table."""
    return periods_mujoco_table((0.025,))


def periods_stress_table(dts=DTS) -> str:
    """`benchmarks/periods.py --stress --configs robust`: the 10,000-step seeded random stress
    runs of the 3-, 4- and 6-wheel test robots on the 50 ms lag plant at every period:
    docs/howto/short-periods.md. ``dts`` a subset: those columns only."""
    import periods  # benchmarks/periods.py

    robots = periods._load_test_robots()
    lines = [f"Lag plant (50 ms), `robust()`, {STRESS_STEPS:,} steps of seeded random commands (seed 0): "
             "share of the steps frozen (stopped while a motion is commanded), QP `RELAXED` steps, "
             "limit violations (steer rate, acceleration, jerk, range, drive rate and acceleration) "
             "and NaN outputs:", "",
             "| robot | config | " + " | ".join(f"{dt * 1000:g} ms" for dt in dts) + " |",
             "|---|---|" + "---|" * len(dts)]
    for name, factory in robots.items():
        cells = []
        for dt in dts:
            r = periods.stress_row(name, factory, "robust", dt, STRESS_STEPS, 0)
            violations = sum(r[k] for k, _ in PERIOD_VIOLATIONS)
            cells.append(f"{r['frozen'] * 100:.1f} %, {r['relaxed']:,}, {violations}, {r['nan']}")
        lines.append(f"| {name} ({r['wheels']} wheels) | robust | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def periods_stress_quick() -> str:
    """The 25 ms column of periods_stress_table (the 1 ms runs take the time)."""
    return periods_stress_table((0.025,))


def sensors_table(dts=DTS) -> str:
    """`robust()` on the benchmark fed perfect and realistic joint sensors
    (``swmr.SensorModel.realistic()``) at every period, ideal and lag plants: docs/howto/sensors.md
    (the runs of ``python benchmarks/periods.py --sensors ideal,realistic --configs robust``)."""
    from swmr.simulation.sensors import resolve_sensors

    model = mpo700()
    names = ("ideal", "realistic")
    rows = compare_periods(model, {"robust": preset("robust")}, list(dts), plants=list(PLANTS),
                           lag_time_constant=0.05, sensors={n: resolve_sensors(n) for n in names})
    cell = {(r["plant"], r["sensors"], r["dt"]): r for r in rows}
    lines = [f"MPO-700, `robust()`, the benchmark: settle-time sum [s], jumps never settled (of {rows[0]['jumps']}), "
             "QP `RELAXED` steps of the run's steps; lag = 50 ms first-order steer lag:", "",
             "| config | plant | sensors | " + " | ".join(f"{dt * 1000:g} ms" for dt in dts) + " |",
             "|---|---|---|" + "---|" * len(dts)]
    for plant in PLANTS:
        for s in names:
            lines.append(f"| robust | {plant} | {s} | " + " | ".join(
                f"{cell[plant, s, dt]['settle_sum']:.2f}, {cell[plant, s, dt]['never']}, "
                f"{cell[plant, s, dt]['relaxed']:,} of {cell[plant, s, dt]['steps']:,}" for dt in dts) + " |")
    return "\n".join(lines) + "\n"


def sensors_quick() -> str:
    """The 25 ms column of sensors_table."""
    return sensors_table((0.025,))


STRAIGHT_ROBOTS = {"mpo700": "MPO-700", "tri": "3-wheel", "hex": "6-wheel", "frc": "swerve"}
STRAIGHT_SCENARIOS = {
    "steady": "steady rotation v/30 while translating (R = 30 m)",
    "flip": "rotation flipped ±v/6 every 3 s",
    "heading": "heading hold (θ̇* = −3/s × heading, from 5°)",
    "stick": "noisy stick (θ̇* uniform in ±v/6, redrawn every 0.1 s, 10 s)",
    "stop": "stop after translating",
}
STRAIGHT_FIGURES = {
    "rotation / command": "output rotation / command",
    "min speed / v": "min forward speed / v",
    "travel / IK": "steer travel / exact unlimited IK",
    "peak |w| / cmd": "peak \\|θ̇\\| / command",
    "RMS heading [deg]": "RMS heading error after 4 s [°]",
    "mean speed / v": "mean forward speed / v",
    "steer motion [rad]": "steer motion after the stop [rad]",
}


def straight_tables(dts=("usual", "0.002")) -> str:
    """`python benchmarks/straight.py`: the near-straight scenarios of ``robust()`` on the four
    robots at their own period and at 2 ms, ideal and lag plants: the worst value of each figure,
    then every run: docs/howto/near-straight.md. ``dts`` a subset: the runs table of those only,
    under an empty worst table (a worst over fewer runs is not the committed one)."""
    import straight  # benchmarks/straight.py

    rows = straight.measure(dts=dts)
    runs = list(dict.fromkeys((r["robot"], r["dt"], r["plant"]) for r in rows))
    figures = list(dict.fromkeys((r["scenario"], r["figure"]) for r in rows))
    full = dts == ("usual", "0.002")
    worst = straight.worst_of(rows) if full else {}
    lines = [f"{sum(r['met'] for r in rows)} of the {len(rows)} figures ({len(figures)} per run) met; the worst "
             f"value of each over the {len(runs)} runs (v = {straight.SPEED['mpo700']:g} m/s; swerve "
             f"{straight.SPEED['frc']:g} m/s):", "",
             "| scenario | figure | target | worst measured |", "|---|---|---|---|"]
    shown = set()
    for (sc, fig), r in worst.items():
        where = f"{STRAIGHT_ROBOTS[r['robot']]}, {r['dt'] * 1e3:g} ms, {r['plant']}"
        unit = "°" if "deg" in fig else " rad" if "rad" in fig else ""
        lines.append(f"| {'' if sc in shown else STRAIGHT_SCENARIOS[sc]} | {STRAIGHT_FIGURES[fig]} | "
                     f"{r['target'].replace('<=', '≤').replace('>=', '≥')} | {r['value']:.3f}{unit} ({where}) |")
        shown.add(sc)
    cell = {(r["robot"], r["dt"], r["plant"], r["scenario"], r["figure"]): r["value"] for r in rows}
    lines += ["", "Every run:", "",
              "| robot | dt | plant | " + " | ".join(f"{sc}: {STRAIGHT_FIGURES[f]}" for sc, f in figures) + " |",
              "|---|---|---|" + "---|" * len(figures)]
    for robot, dt, plant in runs:
        lines.append(f"| {STRAIGHT_ROBOTS[robot]} | {dt * 1e3:g} ms | {plant} | "
                     + " | ".join(f"{cell[robot, dt, plant, sc, f]:.3f}" for sc, f in figures) + " |")
    return "\n".join(lines) + "\n"


def straight_quick() -> str:
    """The runs at each robot's own period (the 2 ms runs take the time)."""
    return straight_tables(("usual",))


# file -> (function writing its body, function of what --check compares: a part of it; None:
# all of it; False: nothing)
FILES = {
    COMPARE_MD: (compare_table, None),
    measured.MEASURED / "first_run.md": (first_run_table, None),
    measured.MEASURED / "periods.md": (periods_tables, periods_quick),
    measured.MEASURED / "baselines.md": (baselines_tables, baselines_quick),
    measured.MEASURED / "mujoco.md": (mujoco_table, False),
    measured.MEASURED / "periods_mujoco.md": (periods_mujoco_table, periods_mujoco_quick),
    measured.MEASURED / "periods_stress.md": (periods_stress_table, periods_stress_quick),
    measured.MEASURED / "sensors.md": (sensors_table, sensors_quick),
    measured.MEASURED / "straight.md": (straight_tables, straight_quick),
}


def body_of(text: str) -> str:
    """What follows the ``<!-- written by ... -->`` line of a measured file."""
    return text.split("-->\n", 1)[1].strip("\n") if "-->\n" in text else text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write-docs", action="store_true", help="rewrite the files")
    mode.add_argument("--check", action="store_true", help="exit 1 if a committed file differs from this run")
    args = ap.parse_args(argv)
    stale = []
    for path, (make, quick) in FILES.items():
        machine = measured.Machine()
        if args.write_docs:
            measured.write(path, machine, "python tools/docs_measured.py --write-docs", make())
            print(f"wrote {path.relative_to(ROOT)}")
            continue
        committed = body_of(path.read_text()) if path.exists() else ""
        if quick is False:  # needs an extra and minutes: --write-docs only
            continue
        if quick is None:
            fresh = committed == make().strip("\n")
        else:  # every cell of the part regenerated is the committed one
            old, part = table_cells(committed), table_cells(quick())
            fresh = bool(part) and all(old.get(k) == v for k, v in part.items())
        if not fresh:
            stale.append(str(path.relative_to(ROOT)))
    if stale:
        print(f"stale: {', '.join(stale)}: run `python tools/docs_measured.py --write-docs`", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
