import json
import subprocess
import sys

import pytest

import swmr
from swmr.cli import main


def test_benchmark_writes_metrics_log_and_figures(tmp_path, capsys):
    assert main(["benchmark", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "steer rate / accel violations" in printed and "0 / 0" in printed
    met = json.loads((tmp_path / "metrics.json").read_text())
    assert met["steer_rate_violations"] == 0 and met["steps"] == 1200
    for name in ("log.npz", "log.csv", "fig8.png", "icr_path.png"):
        assert (tmp_path / name).stat().st_size > 1000
    assert (tmp_path / "fig8.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert swmr.SimLog.load(tmp_path / "log.npz").num_steps == 1200


def test_benchmark_lag_dt_json(tmp_path, capsys):
    assert main(["benchmark", "--plant", "lag", "--dt", "0.01", "--out", str(tmp_path), "--no-plots", "--json"]) == 0
    met = json.loads(capsys.readouterr().out)
    assert met["plant"] == {"plant": "lag", "time_constant": 0.05}
    assert met["dt"] == 0.01 and met["steps"] == 3000
    assert not (tmp_path / "fig8.png").exists()


def test_simulate_any_robot_file(tmp_path, capsys):
    robot = swmr.RobotModel(name="tri", hip_positions=[(0.3, 0.0), (-0.2, 0.25), (-0.15, -0.3)],
                            steer_offset=0.02, wheel_radius=0.08, steer_rate_max=3.0, steer_accel_max=20.0)
    swmr.save_robot(robot, tmp_path / "tri.toml")
    rc = main(["simulate", "--robot", str(tmp_path / "tri.toml"), "--scenario", "random", "--duration", "5",
               "--seed", "2", "--out", str(tmp_path / "o"), "--no-plots", "--quiet"])
    assert rc == 0 and capsys.readouterr().out == ""
    met = json.loads((tmp_path / "o" / "metrics.json").read_text())
    assert met["robot"] == "tri" and met["num_wheels"] == 3 and met["steps"] == 200


def test_robot_export_and_check(tmp_path, capsys):
    assert main(["robot", "export", "mpo700", "-o", str(tmp_path / "m.toml")]) == 0
    assert swmr.load_robot(tmp_path / "m.toml") == swmr.robots.mpo700()
    assert main(["robot", "check", str(tmp_path / "m.toml")]) == 0
    assert '"min_hip_distance": 0.38' in capsys.readouterr().out


def test_errors_go_to_stderr_with_exit_code(tmp_path, capsys):
    (tmp_path / "bad.toml").write_text(
        swmr.io.robot_to_toml(swmr.robots.mpo700()).replace("wheel_radius = 0.09", "wheel_radius = -1.0")
    )
    assert main(["simulate", "--robot", str(tmp_path / "bad.toml"), "--out", str(tmp_path), "--no-plots"]) == 1
    err = capsys.readouterr().err
    assert "swmr: error:" in err and "wheel_radius = -1.0 m: out of range" in err


def test_usage_errors(capsys):
    with pytest.raises(SystemExit) as e:
        main(["benchmark", "--dt", "-1"])
    assert e.value.code == 2
    assert "must be a finite number > 0" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["benchmark", "--plant", "gazebo"])
    assert e.value.code == 2


def test_missing_matplotlib_says_what_to_install(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # makes `import matplotlib` fail
    assert main(["benchmark", "--out", str(tmp_path)]) == 3
    assert 'pip install "swmr[plot]"' in capsys.readouterr().err
    assert main(["benchmark", "--out", str(tmp_path), "--no-plots", "--quiet"]) == 0


def test_console_script_help_and_version():
    out = subprocess.run([sys.executable, "-m", "swmr", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "benchmark" in out.stdout and "simulate" in out.stdout
    out = subprocess.run([sys.executable, "-m", "swmr", "--version"], capture_output=True, text=True)
    assert out.stdout.strip() == f"swmr {swmr.__version__}"
    out = subprocess.run([sys.executable, "-m", "swmr", "benchmark", "--help"], capture_output=True, text=True)
    assert "--plant {ideal,lag,mujoco}" in out.stdout and "--out DIR" in out.stdout


def test_compare_prints_and_saves_table(tmp_path, capsys):
    assert main(["compare", "--stress-steps", "300", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "paper/benchmark/ideal" in printed and "robust/stress/lag" in printed
    data = json.loads((tmp_path / "compare.json").read_text())
    rows = {(r["config"], r["scenario"], r["plant"]): r for r in data["rows"]}
    assert len(rows) == 8
    for r in rows.values():
        assert r["steer_rate_violations"] == 0 and r["steer_accel_violations"] == 0 and r["nan_count"] == 0
    robust, paper = rows[("robust", "benchmark", "ideal")], rows[("paper", "benchmark", "ideal")]
    for k in ("steer_jerk_violations", "drive_rate_violations", "drive_accel_violations"):
        assert robust[k] == 0
    assert robust["settle_time_sum"] < 0.6 * paper["settle_time_sum"]
    assert robust["translation_end_error"] <= 0.005 < paper["translation_end_error"]
    assert (tmp_path / "compare.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_compare_config_file_and_bad_plant(tmp_path, capsys):
    cfg = tmp_path / "mine.toml"
    cfg.write_text('preset = "robust"\ntwist_gain = 5.0\n')
    assert main(["compare", str(cfg), "--plants", "ideal", "--stress-steps", "50",
                 "--out", str(tmp_path), "--no-plots", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {r["config"] for r in rows} == {"mine"} and {r["plant"] for r in rows} == {"ideal"}
    assert main(["compare", "--plants", "gazebo", "--out", str(tmp_path)]) == 1
    assert "unknown plant 'gazebo'" in capsys.readouterr().err


def test_config_dump_round_trips(tmp_path, capsys):
    assert main(["config", "--dump", "--preset", "robust"]) == 0
    text = capsys.readouterr().out
    assert "icr_gain = 20.0" in text and "[1/s]" in text
    path = tmp_path / "c.toml"
    path.write_text(text)
    assert swmr.io.load_params(path) == swmr.ControllerParams.robust()
    assert main(["benchmark", "--config", str(path), "--no-plots", "--json", "--out", str(tmp_path)]) == 0
    met = json.loads(capsys.readouterr().out)
    assert met["steer_jerk_violations"] == 0 and met["drive_accel_violations"] == 0
    assert main(["benchmark", "--config", "fast", "--out", str(tmp_path)]) == 1
    assert "--config 'fast'" in capsys.readouterr().err


def test_missing_extras_name_their_extra_before_running(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "mujoco", None)
    monkeypatch.setitem(sys.modules, "mcap_ros2.writer", None)
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    assert main(["benchmark", "--plant", "mujoco", "--no-plots", "--out", str(tmp_path)]) == 3
    err = capsys.readouterr().err
    assert 'pip install "swmr[sim]"' in err and "--no-plots" not in err
    assert main(["benchmark", "--no-plots", "--log", str(tmp_path / "r.mcap"), "--out", str(tmp_path)]) == 3
    assert 'pip install "swmr[log]"' in capsys.readouterr().err
    assert not (tmp_path / "metrics.json").exists()  # failed before the run
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\nconfigs = ["paper"]\nscenarios = ["stress"]\nstress_steps = 20\n')
    assert main(["sweep", str(spec), "-o", str(tmp_path / "r.parquet"), "--workers", "1", "-q"]) == 3
    assert 'pip install "swmr[sweep]"' in capsys.readouterr().err
