"""benchmarks/run.py keeps working (its figures are not asserted: timing belongs to benchmarks)."""

import json
import pathlib
import subprocess
import sys

import swmr

SCRIPT = pathlib.Path(__file__).parent.parent / "benchmarks" / "run.py"


def test_benchmark_script_runs_and_reports_every_measurement(tmp_path):
    out, md = tmp_path / "r.json", tmp_path / "speed.md"
    proc = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--json", str(out), "--write-docs", str(md)],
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
    # --write-docs: the machine line with the command, then the tables with this run's figures.
    lines = md.read_text().splitlines()
    assert lines[0].startswith("*Measured ") and " cores, " in lines[0] and "load average" in lines[0]
    assert f"--write-docs {md}`" in lines[0] and f"swmr {swmr.__version__}" in lines[0]
    text = md.read_text()
    assert f"| {res['qp']['all']['problems']:,} | {res['qp']['all']['exact_us']:.2f} µs |" in text
    assert "| N = 4 step, robust: median / p99 |" in text and "30 s benchmark at 25 ms (1,200 steps)" in text


def test_memory_benchmark_runs_with_tiny_counts(tmp_path):
    script = pathlib.Path(__file__).parent.parent / "benchmarks" / "memory.py"
    proc = subprocess.run([sys.executable, str(script), "--steps", "100,400", "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)
    assert [r["steps"] for r in rows] == [100, 400]
    per_step = swmr.formats.log.log_bytes_per_step(4)
    for r in rows:
        assert r["peak"] > r["base"] > 0 and r["arrays"] == per_step * r["steps"] and r["csv"] > 0
    md = tmp_path / "memory.md"
    proc = subprocess.run([sys.executable, str(script), "--steps", "100,400", "--write-docs", str(md)],
                          capture_output=True, text=True, timeout=120)
    assert "| 400 |" in proc.stdout and "growth / arrays' growth" in proc.stdout
    lines = md.read_text().splitlines()
    assert lines[0].startswith("*Measured ") and "memory.py --steps 100,400 --write-docs" in lines[0]
    assert "| 400 |" in md.read_text() and "| 10,000 |" not in md.read_text()
