"""Sweeps: spec validation, local pool and Dask cluster give the sequential rows."""

import csv
import math

import pytest

import swmr
from swmr.front.cli import main
from swmr.front.sweep import expand, run_sweep, validate_spec, write_rows

SPEC = {
    "robots": ["mpo700"],
    "configs": ["paper", "robust"],
    "scenarios": ["benchmark", "stress"],
    "plants": ["ideal", "lag"],
    "stress_steps": 120,
    "seeds": [0, 1],
    "params": {"icr_gain": [3.7, 12.0]},
}


def _same(a, b):
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], float):
            assert a[k] == b[k] or (math.isnan(a[k]) and math.isnan(b[k])), k
        else:
            assert a[k] == b[k], k


def test_expand_grid_counts_and_random_mode():
    tasks = expand(validate_spec(SPEC))
    # 2 configs x 2 gains x (benchmark: 1 + stress: 2 seeds) x 2 plants
    assert len(tasks) == 2 * 2 * 3 * 2
    assert [t["task"] for t in tasks] == list(range(len(tasks)))
    spec = validate_spec({**SPEC, "mode": "random", "samples": 5,
                          "params": {"twist_gain": {"min": 1.0, "max": 8.0, "log": True}}})
    gains = {t["params"]["twist_gain"] for t in expand(spec)}
    assert len(gains) == 5 and all(1.0 <= g <= 8.0 for g in gains)


@pytest.mark.parametrize("bad,match", [
    ({"plants": ["gazebo"]}, "plant 'gazebo'"),
    ({"params": {"icr_gian": [1.0]}}, "did you mean 'icr_gain'"),
    ({"params": {"icr_gain": {"min": 1, "max": 2}}}, "use mode"),
    ({"robotz": ["mpo700"]}, "did you mean 'robots'"),
    ({"configs": ["fast"]}, "config 'fast'"),
])
def test_spec_errors(bad, match):
    with pytest.raises(swmr.ConfigError, match=match):
        validate_spec({**SPEC, **bad})


def test_local_pool_and_dask_cluster_equal_sequential(tmp_path):
    from dask.distributed import Client, LocalCluster

    tasks = expand(validate_spec({**SPEC, "configs": ["robust"], "plants": ["lag"]}))
    seq = run_sweep(tasks, workers=1)
    pool = run_sweep(tasks, workers=2)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        dask_rows = run_sweep(tasks, scheduler=cluster.scheduler_address)
        with Client(cluster) as client:
            dask_rows2 = run_sweep(tasks, scheduler=client)
    for rows in (pool, dask_rows, dask_rows2):
        assert len(rows) == len(seq)
        for a, b in zip(seq, rows):
            _same(a, b)
    assert all(r["steer_rate_violations"] == 0 and r["steer_jerk_violations"] == 0 for r in seq)


def test_rows_to_csv_and_parquet(tmp_path):
    import pyarrow.parquet as pq

    rows = run_sweep(expand(validate_spec({**SPEC, "scenarios": ["stress"], "configs": ["paper"],
                                           "plants": ["ideal"]})), workers=1)
    write_rows(rows, tmp_path / "r.csv")
    back = list(csv.DictReader((tmp_path / "r.csv").open()))
    assert len(back) == len(rows) and float(back[0]["param.icr_gain"]) == rows[0]["param.icr_gain"]
    write_rows(rows, tmp_path / "r.parquet")
    table = pq.read_table(tmp_path / "r.parquet")
    assert table.num_rows == len(rows) and table.column("task").to_pylist() == [r["task"] for r in rows]
    with pytest.raises(swmr.ConfigError, match="suffix"):
        write_rows(rows, tmp_path / "r.xlsx")


def test_sweep_cli(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\nconfigs = ["paper"]\nscenarios = ["stress"]\nstress_steps = 50\nseeds = [3]\n'
                    '[sweep.params]\ntwist_gain = [1.0, 2.0]\n')
    assert main(["sweep", str(spec), "--dry-run"]) == 0
    assert capsys.readouterr().out.strip() == "2 tasks"
    out = tmp_path / "rows.csv"
    assert main(["sweep", str(spec), "-o", str(out), "--workers", "1"]) == 0
    assert len(list(csv.DictReader(out.open()))) == 2
    assert main(["sweep", str(spec), "-o", str(tmp_path / "x.json")]) == 1
    assert "suffix" in capsys.readouterr().err
