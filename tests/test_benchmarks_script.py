"""benchmarks/run.py keeps working (its figures are not asserted: timing belongs to benchmarks)."""

import json
import pathlib
import subprocess
import sys

import pytest
from conftest import six_wheel

import swmr

SCRIPT = pathlib.Path(__file__).parent.parent / "benchmarks" / "run.py"


def test_benchmark_script_runs_and_reports_every_measurement(tmp_path):
    out = tmp_path / "r.json"
    proc = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--json", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    res = json.loads(out.read_text())
    assert {"paper_3", "paper_4", "robust_4", "paper_4_quadprog", "paper_4_daqp"} <= set(res["steps"])
    for key in ("all", "hard"):
        assert res["qp"][key]["exact_us"] > 0 and res["qp"][key]["quadprog_us"] > 0
    assert res["qp"]["all"]["problems"] > res["qp"]["hard"]["problems"] > 0
    assert res["whole_benchmark"][0]["steps"] == 1200
    by_qp = res["paper_4_by_qp_calls"]
    assert "0" in by_qp and sum(g["steps"] for g in by_qp.values()) == 1200
    assert "x slower" in proc.stdout and "calibration" in proc.stdout
    floor = res["floor"]["25ms"]
    assert 0 < floor["covered"] < floor["steps"] == 1200
    assert floor["floor_median"] > 0 and floor["numpy_median"] > 0 and floor["step_median"] > 0


def test_floor_kernel_equals_the_step_where_it_answers():
    """The floor kernel of benchmarks/floor.py is only a lower bound if it computes the same
    step: bit for bit on every step it answers (covered_steps raises otherwise), and it must
    answer a good share of the benchmark and also decline (the QP steps)."""
    sys.path.insert(0, str(SCRIPT.parent))
    try:
        import floor
    finally:
        sys.path.remove(str(SCRIPT.parent))
    model = swmr.robots.mpo700()
    for dt in (0.025, 0.01):
        params = swmr.ControllerParams(dt=dt)
        traj = swmr.BenchmarkTrajectory(model)
        cmds = [traj(k * dt) for k in range(int(round(30.0 / dt)))]
        covered = floor.covered_steps(model, params, cmds)
        assert 0.1 * len(cmds) < len(covered) < len(cmds)
        assert floor.covered_steps_numpy(model, params, cmds) == covered
    hexa = six_wheel()
    traj = swmr.BenchmarkTrajectory(hexa)
    covered = floor.covered_steps_numpy(hexa, swmr.ControllerParams(), [traj(k * 0.025) for k in range(1200)])
    assert 100 < len(covered) < 1200
    with pytest.raises(ValueError, match="paper's configuration"):
        floor.make_floor_step(model, swmr.ControllerParams.robust())
    with pytest.raises(ValueError, match="4 wheels"):
        floor.make_floor_step(six_wheel(), swmr.ControllerParams())


def test_memory_benchmark_runs_with_tiny_counts():
    script = pathlib.Path(__file__).parent.parent / "benchmarks" / "memory.py"
    proc = subprocess.run([sys.executable, str(script), "--steps", "100,400", "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)
    assert [r["steps"] for r in rows] == [100, 400]
    per_step = swmr.log.log_bytes_per_step(4)
    for r in rows:
        assert r["peak"] > r["base"] > 0 and r["arrays"] == per_step * r["steps"] and r["csv"] > 0
    proc = subprocess.run([sys.executable, str(script), "--steps", "100,400"], capture_output=True, text=True,
                          timeout=120)
    assert "| 400 |" in proc.stdout and "growth / arrays' growth" in proc.stdout
