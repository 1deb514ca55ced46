"""swmr performance benchmarks (not part of the unit tests: this machine is shared and noisy).

    python benchmarks/run.py [--repeat 5] [--json results.json] [--write-docs [FILE]]

``--write-docs`` writes the tables as Markdown, under a line naming the machine and the
command, to docs/concepts/_measured/speed.md (included by docs/concepts/performance.md).

Measures, in one run, with ratios against baselines measured in the same run:

* the controller step (paper and robust configurations) on the benchmark trajectory for
  N = 3, 4, 6, 8, 12 wheels: median, p99, max [us];
* the QP alone (the exact projection of ``swmr.core.qp``) on every QP of the N = 4 benchmark,
  against ``quadprog`` and ``daqp`` on the same problems;
* the N = 4 step with the QP solved by quadprog / daqp instead of the exact projection;
* the whole 30 s benchmark at t_s = 25 ms (1,200 steps) and 2 ms (15,000 steps):
  controller time (sum of step times) and total simulate() time;
* a machine calibration, ``sum(range(1000))``, so figures can be compared across machines;
* with ``--instructions`` (valgrind installed), instructions per step counted by callgrind
  for every N: deterministic, so progress and the growth in N can be tracked on this shared
  machine.

* the compiled core (``swmr._core``): the step from Python and the C++ step alone for every
  N, with its ratios against the Python step and one quadprog solve, the whole benchmark and
  ``swmr benchmark --dt 0.002`` end to end, native against Python.
 Needs the ``bench`` extra for the baselines: ``pip install ".[bench]"``.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
import timeit
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import measured  # noqa: E402
import swmr  # noqa: E402
from swmr.core.qp import project_onto_polygon  # noqa: E402
from swmr.core import wedges  # noqa: E402


def polygon_robot(n: int) -> swmr.RobotModel:
    """n hips on a slightly irregular ellipse (no symmetry), MPO-700 wheels."""
    hips = []
    for i in range(n):
        a = 2 * math.pi * i / n + 0.05 * math.sin(3 * i)
        hips.append((0.45 * math.cos(a), 0.32 * math.sin(a)))
    return swmr.RobotModel(name=f"poly{n}", hip_positions=hips, steer_offset=0.045, wheel_radius=0.09,
                           steer_rate_max=2.0, steer_accel_max=25.0)


def robots() -> dict[int, swmr.RobotModel]:
    from conftest import six_wheel, three_wheel

    return {3: three_wheel(), 4: swmr.robots.mpo700(), 6: six_wheel(), 8: polygon_robot(8), 12: polygon_robot(12)}


# Where the robust configuration's cost goes (N = 4 only): robust() with the paper's planar ICR
# instead of the projective one, and robust() without the steer-jerk limit and braking-aware
# steering (the bisections).
VARIANTS = {
    "robust_planar": ("robust() with the planar ICR", {"icr_space": "planar"}),
    "robust_nojerk": ("robust() without steer jerk and braking",
                      {"limits": (swmr.SteerRange(), swmr.DriveLimits()), "steer_braking": False}),
}


def configurations(n: int) -> list[tuple[str, swmr.ControllerParams]]:
    """paper and robust for every N; the robust variants for N = 4."""
    import dataclasses

    robust = swmr.ControllerParams.robust()
    out = [("paper", swmr.ControllerParams()), ("robust", robust)]
    if n == 4:
        out += [(name, dataclasses.replace(robust, **change)) for name, (_, change) in VARIANTS.items()]
    return out


def step_times(model, params, dt=0.025, backend="python") -> list[float]:
    """Per-step wall time [us] of Controller.step over the benchmark, ideal tracking.
    ``backend="native"``: the compiled core called from Python (swmr.Controller's default
    when it is built); the other measurements are of the Python reference."""
    traj = swmr.BenchmarkTrajectory(model)
    k_max = int(round(30.0 / dt))
    cmds = [traj(k * dt) for k in range(k_max)]
    ctrl = swmr.Controller.on_backend(backend, model, params)
    ctrl.reset()
    clock = time.perf_counter_ns
    out = []
    for cmd, acc in cmds:
        t0 = clock()
        ctrl.step(cmd, acc)
        out.append((clock() - t0) / 1e3)
    return out


def step_cost_by_qp_calls(model, params, repeat) -> dict[int, dict]:
    """Per-step time grouped by how many QPs the step solved (0: the reachable-ICR_ref
    shortcut; 2+: side switching near a hip): where a step's time goes. Each step's time is
    the best over ``repeat`` runs."""
    calls = [0]
    real = wedges.project_onto_polygon

    def counting(*a, **k):
        calls[0] += 1
        return real(*a, **k)

    traj = swmr.BenchmarkTrajectory(model)
    cmds = [traj(k * params.dt) for k in range(int(round(30.0 / params.dt)))]
    best = [math.inf] * len(cmds)
    qps = [0] * len(cmds)
    wedges.project_onto_polygon = counting
    try:
        for _ in range(repeat):
            ctrl = swmr.Controller.on_backend("python", model, params)
            ctrl.reset()
            for k, (cmd, acc) in enumerate(cmds):
                calls[0] = 0
                t0 = time.perf_counter_ns()
                ctrl.step(cmd, acc)
                best[k] = min(best[k], (time.perf_counter_ns() - t0) / 1e3)
                qps[k] = calls[0]
    finally:
        wedges.project_onto_polygon = real
    groups: dict[int, list[float]] = {}
    for q, t in zip(qps, best):
        groups.setdefault(min(q, 3), []).append(t)
    return {q: {"steps": len(g), "median": statistics.median(g)} for q, g in sorted(groups.items())}


def summary(samples: list[float]) -> dict:
    s = sorted(samples)
    return {"median": statistics.median(s), "p99": s[int(0.99 * (len(s) - 1))], "max": s[-1],
            "mean": statistics.fmean(s)}


def best_of(fn, repeat):
    """Run fn() ``repeat`` times; keep the run with the smallest median (least disturbed)."""
    runs = [summary(fn()) for _ in range(repeat)]
    return min(runs, key=lambda r: r["median"])


def collect_qps(model, params, every_step=True):
    """Every (point, half-planes) the exact QP sees on the benchmark (at ``params.dt``). With
    ``every_step`` the step's shortcut for a reachable ICR_ref (``wedges.reachable_rates``) is off, so
    the QP of every step is collected, the ones the shortcut would answer included."""
    seen = []


    real, real_fast = wedges.project_onto_polygon, wedges.reachable_rates

    def spy(point, hps, *a, **k):
        seen.append((point, list(hps)))
        return real(point, hps, *a, **k)

    wedges.project_onto_polygon = spy
    if every_step:
        wedges.reachable_rates = lambda *a, **k: None
    try:
        step_times(model, params, params.dt)
    finally:
        wedges.project_onto_polygon, wedges.reachable_rates = real, real_fast
    return seen


def quadprog_project(point, hps):
    import numpy as np
    import quadprog

    # min 1/2 x'Gx - a'x  s.t.  C'x >= b ;  a.P <= b  <=>  -a.P >= -b
    C = -np.array([[h[0], h[1]] for h in hps]).T
    b = -np.array([h[2] for h in hps])
    try:
        x = quadprog.solve_qp(np.eye(2), np.asarray(point, float), C, b)[0]
    except ValueError:  # "constraints are inconsistent, no solution"
        return None
    return (float(x[0]), float(x[1]))


def daqp_project(point, hps):
    import daqp
    import numpy as np

    A = np.array([[h[0], h[1]] for h in hps])
    bu = np.array([h[2] for h in hps])
    bl = np.full(len(hps), -1e30)
    x, _, flag, _ = daqp.solve(np.eye(2), -np.asarray(point, float), A, bu, bl,
                               np.zeros(len(hps), dtype=np.int32))
    return (float(x[0]), float(x[1])) if flag == 1 else None


def time_qp(fn, problems, repeat) -> float:
    """Mean time per QP [us], best of ``repeat``."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for p, h in problems:
            fn(p, h)
        best = min(best, (time.perf_counter() - t0) / len(problems) * 1e6)
    return best


def with_solver(fn, thunk):
    real = wedges.project_onto_polygon
    wedges.project_onto_polygon = lambda p, h, *a, **k: fn(p, h)
    try:
        return thunk()
    finally:
        wedges.project_onto_polygon = real


def with_dt(params, dt):
    return swmr.ControllerParams(**{**{f: getattr(params, f) for f in params.__dataclass_fields__}, "dt": dt})


def whole_run(model, params, dt, backend="python") -> dict:
    p = with_dt(params, dt)
    t0 = time.perf_counter()
    ctrl_us = sum(step_times(model, p, dt, backend))
    t_steps = time.perf_counter() - t0
    t0 = time.perf_counter()
    log = swmr.simulate(model, swmr.BenchmarkTrajectory(model), params=p,
                        controller=swmr.Controller.on_backend(backend, model, p))
    t_sim = time.perf_counter() - t0
    return {"dt": dt, "steps": log.num_steps, "controller_s": ctrl_us / 1e6, "loop_s": t_steps,
            "simulate_s": t_sim}


_CG_STEPS = """
import sys
sys.path.insert(0, sys.argv[4])
import run, swmr
m = run.robots()[int(sys.argv[3])]
tr = swmr.BenchmarkTrajectory(m)
cmds = [tr(k * 0.025) for k in range(1200)]
p = swmr.ControllerParams.robust() if sys.argv[2] == "robust" else swmr.ControllerParams()
ctrl = swmr.Controller.on_backend("python", m, p); ctrl.reset()
for c, a in (cmds * 3)[: int(sys.argv[1])]:
    ctrl.step(c, a)
"""
_CG_CALIB = "import sys\nfor _ in range(int(sys.argv[1])): sum(range(1000))\n"


def cpp_step_times(model, params, dt=0.025) -> list[float]:
    """Per-step wall time [us] of the C++ Controller::step alone over the benchmark (ideal
    tracking), timed in C++ (swmr._core.Controller.time_steps)."""
    traj = swmr.BenchmarkTrajectory(model)
    cmds = [traj(k * dt) for k in range(int(round(30.0 / dt)))]
    ctrl = swmr.Controller.on_backend("native", model, params)
    ctrl.reset()
    return ctrl._native.time_steps(cmds)


def cli_benchmark_seconds(backend: str, dt: float, out_dir: Path) -> float:
    """Wall time [s] of ``swmr benchmark --dt DT`` end to end (process start, simulate, metrics,
    log and figures), with SWMR_BACKEND forcing the backend."""
    import os
    import subprocess

    env = dict(os.environ, SWMR_BACKEND=backend)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "swmr", "benchmark", "--dt", str(dt), "--quiet",
                    "--out", str(out_dir / backend)], check=True, env=env, capture_output=True)
    return time.perf_counter() - t0


def native_figures(fleet, res, rep, calib, quick) -> dict:
    """The compiled core, ratios measured in this run: the N = 4 step from Python against the
    Python step and one quadprog solve; p99/median; growth in N; the whole benchmark at 2 ms
    and the CLI end to end."""
    if not swmr.core.native.available():
        print("\ncompiled core: not built (pip install . without SWMR_NATIVE=OFF)")
        return {}
    out: dict = {"steps": {}, "cpp": {}}
    print("\ncompiled core (swmr._core), best of", rep, "runs, same steps as above:")
    print(f"{'N':>3} {'config':>13} {'from Python median us':>22} {'p99 us':>8} {'p99/median':>10} "
          f"{'C++ alone median us':>20} {'python/native':>13}")
    for n, model in fleet.items():
        for name, params in configurations(n):
            if name != "paper" and n != 4:
                continue
            s = best_of(lambda: step_times(model, params, backend="native"), rep)
            c = best_of(lambda: cpp_step_times(model, params), rep)
            key = f"{name}_{n}"
            out["steps"][key], out["cpp"][key] = s, c
            py = res["steps"][key]["median"]
            print(f"{n:>3} {name:>13} {s['median']:>22.2f} {s['p99']:>8.2f} {s['p99'] / s['median']:>10.2f} "
                  f"{c['median']:>20.3f} {py / s['median']:>12.1f}x")
    s4, c4 = out["steps"]["paper_4"], out["cpp"]["paper_4"]
    ratios = {
        "native_over_python_step": s4["median"] / res["steps"]["paper_4"]["median"],
        "p99_over_median": s4["p99"] / s4["median"],
    }
    if "quadprog_us" in res["qp"]["all"]:
        ratios["native_over_one_quadprog_solve"] = s4["median"] / res["qp"]["all"]["quadprog_us"]
    out["ratios"] = ratios
    out["growth_vs_N4"] = {n: out["steps"][f"paper_{n}"]["median"] / s4["median"] for n in fleet}
    out["cpp_growth_vs_N4"] = {n: out["cpp"][f"paper_{n}"]["median"] / c4["median"] for n in fleet}
    print(f"  N = 4 paper: step from Python {ratios['native_over_python_step']:.3f} x the Python step "
          f"(target <= 0.1)" + (f"; {ratios['native_over_one_quadprog_solve']:.2f} x one quadprog solve "
                                "(target <= 0.5)" if "native_over_one_quadprog_solve" in ratios else "")
          + f"; p99/median {ratios['p99_over_median']:.2f} (target <= 3)")
    print("  growth relative to N = 4, from Python:", "  ".join(
        f"N={n}: {g:.2f}x" for n, g in out["growth_vs_N4"].items()), "; C++ alone:", "  ".join(
        f"N={n}: {g:.2f}x" for n, g in out["cpp_growth_vs_N4"].items()), " (linear: N/4)")
    mpo = swmr.robots.mpo700()
    runs = []
    for dt in ((0.025,) if quick else (0.025, 0.002)):
        py = next(r for r in res["whole_benchmark"] if r["dt"] == dt)
        nat = whole_run(mpo, swmr.ControllerParams(), dt, backend="native")
        nat["simulate_speedup"] = py["simulate_s"] / nat["simulate_s"]
        nat["controller_speedup"] = py["controller_s"] / nat["controller_s"]
        runs.append(nat)
        print(f"  30 s benchmark at t_s = {dt * 1e3:g} ms: controller {nat['controller_s']:.3f} s "
              f"({nat['controller_speedup']:.1f}x faster than Python), simulate() {nat['simulate_s']:.3f} s "
              f"({nat['simulate_speedup']:.2f}x faster)")
    out["whole_benchmark"] = runs
    if not quick:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            cli = {b: cli_benchmark_seconds(b, 0.002, Path(tmp)) for b in ("python", "native")}
        cli["speedup"] = cli["python"] / cli["native"]
        out["cli_benchmark_2ms_s"] = cli
        print(f"  `swmr benchmark --dt 0.002` end to end: Python {cli['python']:.2f} s, native "
              f"{cli['native']:.2f} s ({cli['speedup']:.2f}x; target >= 5x)")
    return out


def _callgrind(code: str, *args: str) -> int:
    """Instructions executed by ``python -c code args`` under valgrind's callgrind.

    PYTHONHASHSEED is fixed: with random string hashing the import and set-up alone vary by
    millions of instructions between two runs, which would show as noise per step."""
    import os
    import re
    import subprocess

    out = subprocess.run(
        ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", sys.executable, "-c", code, *args],
        capture_output=True, text=True, check=True, env={**os.environ, "PYTHONHASHSEED": "0"},
    ).stderr
    return int(re.search(r"Collected : (\d+)", out).group(1))


_CG_NATIVE = """
import sys, swmr
m = swmr.robots.mpo700()
tr = swmr.BenchmarkTrajectory(m)
p = swmr.ControllerParams.robust() if sys.argv[2] == "robust" else swmr.ControllerParams()
ctrl = swmr.Controller.on_backend("native", m, p); ctrl.reset()
ctrl._native.time_steps([tr(k * 0.025) for k in range(1200)] * (int(sys.argv[1]) // 1200))
"""


def native_instruction_counts(steps: int = 3600) -> dict:
    """Instructions per C++ step (N = 4, paper and robust), counted by callgrind inside
    ``swmr::Controller::step`` only, and the share of them spent in libm (sin, cos, atan2,
    tanh, pow, ...)."""
    import os
    import re
    import subprocess
    import tempfile

    res = {}
    for cfg in ("paper", "robust"):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "cg.out")
            subprocess.run(["valgrind", "--tool=callgrind", "--toggle-collect=swmr::Controller::step*",
                            f"--callgrind-out-file={out}", sys.executable, "-c", _CG_NATIVE, str(steps), cfg],
                           capture_output=True, text=True, check=True)
            text = subprocess.run(["callgrind_annotate", "--inclusive=no", "--threshold=100", out],
                                  capture_output=True, text=True, check=True).stdout
        total = libm = 0
        for line in text.splitlines():
            m = re.match(r"\s*([\d,]+) \(\s*[\d.]+%\)\s+(.*)", line)
            if not m:
                continue
            n, name = int(m.group(1).replace(",", "")), m.group(2)
            if "PROGRAM TOTALS" in name:
                total = n
            elif "libm.so" in name or "/math/" in name or "ieee754" in name or "/fpu/" in name:
                libm += n
        res[cfg] = {"per_step": total / steps, "libm_share": libm / total if total else math.nan}
    return res


def instruction_counts(wheels=(3, 4, 6, 8, 12), steps: int = 3600) -> dict:
    """Instructions per benchmark step (paper for every N in ``wheels``, robust for N = 4) and
    per sum(range(1000)): independent of the machine's load, so comparable across runs and
    sessions on this noisy machine. ``steps`` (the benchmark three times over) spread the
    interpreter's start-up, which varies by a few million instructions between runs, to
    ~1 % of a step."""
    here = str(Path(__file__).resolve().parent)

    def per_step(cfg: str, n: int) -> float:
        run_ = _callgrind(_CG_STEPS, str(steps), cfg, str(n), here)
        setup = _callgrind(_CG_STEPS, "0", cfg, str(n), here)
        return (run_ - setup) / steps

    res: dict = {"paper": {n: per_step("paper", n) for n in wheels}, "robust": {4: per_step("robust", 4)}}
    res["calibration"] = (_callgrind(_CG_CALIB, "1000") - _callgrind(_CG_CALIB, "0")) / 1000
    return res


def _us(x: float) -> str:
    """A time in microseconds with three significant figures."""
    return f"{x:.2f}" if x < 10 else f"{x:.1f}" if x < 100 else f"{x:.0f}"


def _s(x: float) -> str:
    return f"{x:.3f}" if x < 1 else f"{x:.2f}"


def markdown(res: dict, rep: int) -> str:
    """The run's figures as Markdown tables (docs/concepts/_measured/speed.md)."""
    nat = res.get("native") or {}
    steps, nsteps, cpp = res["steps"], nat.get("steps", {}), nat.get("cpp", {})
    dash = "—"
    lines = [f"Best of {rep} runs; machine calibration `sum(range(1000))` = "
             f"{res['calibration_sum_range_1000_us']:.2f} µs.", "",
             "| measurement | Python step | compiled core, from Python | C++ step alone |",
             "|---|---|---|---|"]
    labels = {"paper": "paper", "robust": "robust", **{k: v[0] for k, v in VARIANTS.items()}}
    for cfg, label in labels.items():
        key = f"{cfg}_4"
        if key not in steps:
            continue
        py = steps[key]
        row = [f"N = 4 step, {label}: median / p99", f"{_us(py['median'])} / {_us(py['p99'])} µs"]
        if key in nsteps:
            s = nsteps[key]
            row += [f"{_us(s['median'])} / {_us(s['p99'])} µs ({s['median'] / py['median']:.3f}×)",
                    f"{_us(cpp[key]['median'])} µs"]
        else:
            row += [dash, dash]
        lines.append("| " + " | ".join(row) + " |")
    row = ["median, robust / paper (N = 4)", f"{steps['robust_4']['median'] / steps['paper_4']['median']:.1f}×"]
    for table in (nsteps, cpp):
        row.append(f"{table['robust_4']['median'] / table['paper_4']['median']:.1f}×"
                   if {"robust_4", "paper_4"} <= set(table) else dash)
    lines.append("| " + " | ".join(row) + " |")
    others = [n for n in res["growth_vs_N4"] if int(n) != 4]
    if others:
        row = ["median relative to N = 4 (paper), N = " + ", ".join(str(n) for n in others),
               ", ".join(f"{res['growth_vs_N4'][n]:.2f}" for n in others)]
        for g in ("growth_vs_N4", "cpp_growth_vs_N4"):
            row.append(", ".join(f"{nat[g][n]:.2f}" for n in others) if g in nat else dash)
        lines.append("| " + " | ".join(row) + " |")
    native_runs = {r["dt"]: r for r in nat.get("whole_benchmark", [])}
    for r in res["whole_benchmark"]:
        row = [f"30 s benchmark at {r['dt'] * 1e3:g} ms ({r['steps']:,} steps): controller time / "
               "`simulate()`", f"{_s(r['controller_s'])} s / {_s(r['simulate_s'])} s"]
        n = native_runs.get(r["dt"])
        row += [f"{_s(n['controller_s'])} s / {_s(n['simulate_s'])} s" if n else dash, dash]
        lines.append("| " + " | ".join(row) + " |")
    if "cli_benchmark_2ms_s" in nat:
        cli = nat["cli_benchmark_2ms_s"]
        lines.append(f"| `swmr benchmark --dt 0.002` end to end | {cli['python']:.2f} s | "
                     f"{cli['native']:.2f} s | {dash} |")

    qp = res["qp"]
    lines += ["", "The QP alone (Python, mean per problem) on the QPs of the N = 4 paper benchmark, and the "
              "N = 4 paper step (Python) with each solver in place of the exact projection:", "",
              "| | problems | exact projection (`swmr.core.qp`) | quadprog | daqp |", "|---|---|---|---|---|"]
    for key, label in (("all", "every step's QP"), ("hard", "the QPs the reachable-ICR shortcut leaves")):
        q = qp[key]
        row = [label, f"{q['problems']:,}", f"{q['exact_us']:.2f} µs"]
        for name in ("quadprog", "daqp"):
            t = q.get(f"{name}_us")
            row.append(f"{t:.2f} µs ({t / q['exact_us']:.1f}×)" if t else "not installed")
        lines.append("| " + " | ".join(row) + " |")
    base = steps["paper_4_exact_swap_baseline"]["mean"]
    row = ["N = 4 step, mean (runs interleaved)", dash, f"{_us(base)} µs"]
    for name in ("quadprog", "daqp"):
        s = steps.get(f"paper_4_{name}")
        row.append(f"{_us(s['mean'])} µs ({s['mean'] / base:.2f}×)" if s else "not installed")
    lines.append("| " + " | ".join(row) + " |")
    by_qp = res["paper_4_by_qp_calls"]
    lines += ["", "N = 4 paper step (Python) by the number of QPs it solved: " + "; ".join(
        f"{q}{'+' if int(q) == 3 else ''} QP{'s' if int(q) != 1 else ''}: {g['steps']:,} steps, median "
        f"{_us(g['median'])} µs" for q, g in by_qp.items()) + "."]
    ic = res.get("instructions_per_step")
    if ic:
        p4 = ic["paper"][4]
        lines += ["", f"Instructions per Python step (callgrind; `sum(range(1000))` = {ic['calibration']:,.0f}): "
                  f"N = 4 paper {p4:,.0f}, robust {ic['robust'][4]:,.0f}; paper relative to N = 4: "
                  + ", ".join(f"N = {n}: {c / p4:.2f}" for n, c in ic["paper"].items()) + "."]
        if "native" in ic:
            lines += ["", "Instructions per C++ step alone, N = 4 (callgrind, inside `swmr::Controller::step`): "
                      + "; ".join(f"{cfg} {c['per_step']:,.0f}, {c['libm_share']:.0%} of them in libm"
                                  for cfg, c in ic["native"].items()) + "."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--instructions", action="store_true",
                    help="also count instructions per step with valgrind's callgrind (deterministic; slow)")
    ap.add_argument("--quick", action="store_true",
                    help="one repeat, N = 3 and 4 only, no 2 ms run: checks the script, not the speed")
    ap.add_argument("--write-docs", nargs="?", const=str(measured.MEASURED / "speed.md"), metavar="FILE",
                    help="write the tables as Markdown, headed by the machine and the command "
                         "(default FILE: docs/concepts/_measured/speed.md)")
    args = ap.parse_args(argv)
    machine = measured.Machine()
    if args.quick:
        args.repeat = 1
    rep = args.repeat
    calib = min(timeit.repeat("sum(range(1000))", number=2000, repeat=7)) / 2000 * 1e6
    res: dict = {"python": sys.version.split()[0], "calibration_sum_range_1000_us": calib, "steps": {}}
    print(f"calibration: sum(range(1000)) = {calib:.2f} us   (Python {res['python']})\n")

    print("controller step on the benchmark trajectory (ideal tracking), best of", rep,
          "(runs interleaved across N and configurations, so load changes hit all alike)")
    print(f"{'N':>3} {'config':>13} {'median us':>10} {'p99 us':>8} {'max us':>8} {'median/calib':>13} {'median/N us':>12}")
    fleet = {n: m for n, m in robots().items() if not args.quick or n <= 4}
    cases = [(n, name, model, params) for n, model in fleet.items()
             for name, params in configurations(n)]
    best: dict = {}
    for _ in range(rep):
        for n, name, model, params in cases:
            s = summary(step_times(model, params))
            key = f"{name}_{n}"
            if key not in best or s["median"] < best[key]["median"]:
                best[key] = s
    for n, name, _, _ in cases:
        s = res["steps"][f"{name}_{n}"] = best[f"{name}_{n}"]
        print(f"{n:>3} {name:>13} {s['median']:>10.1f} {s['p99']:>8.1f} {s['max']:>8.1f} "
              f"{s['median'] / calib:>13.2f} {s['median'] / n:>12.2f}")
    base = res["steps"]["paper_4"]["median"]
    growth = {n: res["steps"][f"paper_{n}"]["median"] / base for n in fleet}
    res["growth_vs_N4"] = growth
    print("step cost relative to N = 4 (paper):", "  ".join(f"N={n}: {g:.2f}x" for n, g in growth.items()),
          "  (linear would be N/4:", "  ".join(f"{n / 4:.2f}" for n in growth), ")")
    by_qp = step_cost_by_qp_calls(swmr.robots.mpo700(), swmr.ControllerParams(), rep)
    res["paper_4_by_qp_calls"] = by_qp
    print("N = 4 paper step by QPs solved:", "  ".join(
        f"{q}{'+' if q == 3 else ''} QP: {g['steps']} steps, median {g['median']:.1f} us"
        for q, g in by_qp.items()), "\n")

    mpo = swmr.robots.mpo700()
    qp_res = {}
    for label, every in (("every step's QP", True), ("QPs the shortcut leaves", False)):
        problems = collect_qps(mpo, swmr.ControllerParams(), every_step=every)
        key = "all" if every else "hard"
        qp_res[key] = {"problems": len(problems)}
        if args.quick:
            problems = problems[:200]
        ours = qp_res[key]["exact_us"] = time_qp(lambda p, h: project_onto_polygon(p, h), problems, rep)
        line = f"QP alone, {label} ({len(problems)} benchmark QPs, 8 half-planes): exact {ours:.2f} us"
        for name, fn in (("quadprog", quadprog_project), ("daqp", daqp_project)):
            try:
                t = time_qp(fn, problems, rep)
            except ImportError:
                line += f"; {name} not installed"
                continue
            qp_res[key][f"{name}_us"] = t
            line += f"; {name} {t:.2f} us ({t / ours:.1f}x slower)"
        print(line)
    res["qp"] = qp_res
    # The exact-QP step again, interleaved with the swapped-solver runs so that the ratio's
    # baseline is measured under the same load, compared by the mean over the steps of each
    # step's best time over the runs: more than half the steps solve no QP, so the median hardly
    # depends on the solver, and the best of each step drops the load's spikes.
    swaps = {"exact": None, "quadprog": quadprog_project, "daqp": daqp_project}
    per_step: dict = {}
    for _ in range(rep):
        for name, fn in list(swaps.items()):
            try:
                t = (step_times(mpo, swmr.ControllerParams()) if fn is None else
                     with_solver(fn, lambda: step_times(mpo, swmr.ControllerParams())))
            except ImportError:
                del swaps[name]
                continue
            per_step[name] = [min(a, b) for a, b in zip(per_step[name], t)] if name in per_step else t
    swapped = {name: summary(t) for name, t in per_step.items()}
    res["steps"]["paper_4_exact_swap_baseline"] = swapped["exact"]
    for name in ("quadprog", "daqp"):
        if name in swapped:
            s = res["steps"][f"paper_4_{name}"] = swapped[name]
            print(f"N = 4 step with the QP by {name}: mean {s['mean']:.1f} us "
                  f"({s['mean'] / swapped['exact']['mean']:.2f}x the exact-QP step measured alongside, "
                  f"{swapped['exact']['mean']:.1f} us), median {s['median']:.1f} us")
    print()
    runs = [whole_run(mpo, swmr.ControllerParams(), dt) for dt in ((0.025,) if args.quick else (0.025, 0.002))]
    res["whole_benchmark"] = runs
    for r in runs:
        print(f"30 s benchmark at t_s = {r['dt'] * 1e3:g} ms: {r['steps']} steps, controller "
              f"{r['controller_s']:.3f} s, simulate() {r['simulate_s']:.3f} s")
    res["native"] = native_figures(fleet, res, rep, calib, args.quick)
    if args.instructions:
        ic = instruction_counts(wheels=tuple(fleet))
        res["instructions_per_step"] = ic
        cal = ic["calibration"]
        p4 = ic["paper"][4]
        print(f"\ninstructions per step (callgrind; sum(range(1000)) = {cal:,.0f}):")
        print(f"  N = 4: paper {p4:,.0f} ({p4 / cal:.2f} calib), robust {ic['robust'][4]:,.0f} "
              f"({ic['robust'][4] / cal:.2f} calib)")
        print("  paper, relative to N = 4:", "  ".join(
            f"N={n}: {c / p4:.2f}x" for n, c in ic["paper"].items()), "  (linear: N/4)")
        if swmr.core.native.available():
            ic["native"] = native_instruction_counts()
            print("  C++ step alone, N = 4:", "; ".join(
                f"{cfg} {c['per_step']:,.0f} ({c['libm_share']:.0%} in libm)" for cfg, c in ic["native"].items()))
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2))
    if args.write_docs:
        path = measured.write(args.write_docs, machine, measured.command_line(__file__), markdown(res, rep))
        print(f"\nwrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
