import json
import subprocess
import sys

import pytest

import swmr
from swmr.front.cli import main
from swmr.formats.urdf import mpo700_urdf_path


def test_benchmark_writes_metrics_log_and_figures(tmp_path, capsys):
    assert main(["benchmark", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "steer rate / accel violations" in printed and "0 / 0" in printed
    assert "wrote metrics.json, log.npz, log.csv, log.meta.json," in printed
    met = json.loads((tmp_path / "metrics.json").read_text())
    assert met["steer_rate_violations"] == 0 and met["steps"] == 1200
    for name in ("log.npz", "log.csv", "log.meta.json", "fig8.png", "icr_path.png"):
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


def test_robot_option_takes_a_preset_name_or_names_both_kinds(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "--robot", "mpo700", "--duration", "0.5", "--no-plots", "--out", "o"]) == 0
    capsys.readouterr()
    assert main(["simulate", "--robot", "nosuch", "--duration", "0.5", "--no-plots", "--out", "p"]) == 1
    err = capsys.readouterr().err
    assert "--robot 'nosuch'" in err and "preset (mpo700)" in err and err.count("\n") == 1


def test_an_unknown_option_is_reported_by_its_command_with_the_nearest_one(capsys):
    with pytest.raises(SystemExit) as e:
        main(["simulate", "--durration", "3"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("swmr simulate: error: unrecognized arguments: --durration 3 (did you mean --duration?)")
    assert "see `swmr simulate --help`" in err and err.count("\n") == 1
    with pytest.raises(SystemExit) as e:
        main(["benchmark", "--nosuch"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "swmr benchmark: error:" in err and "did you mean" not in err


def test_robot_export_and_check(tmp_path, capsys):
    assert main(["robot", "export", "mpo700", "-o", str(tmp_path / "m.toml")]) == 0
    assert swmr.load_robot(tmp_path / "m.toml") == swmr.robots.mpo700()
    assert main(["robot", "check", str(tmp_path / "m.toml")]) == 0
    assert '"min_hip_distance": 0.38' in capsys.readouterr().out


def test_errors_go_to_stderr_with_exit_code(tmp_path, capsys):
    (tmp_path / "bad.toml").write_text(
        swmr.formats.io.robot_to_toml(swmr.robots.mpo700()).replace("wheel_radius = 0.09", "wheel_radius = -1.0")
    )
    assert main(["simulate", "--robot", str(tmp_path / "bad.toml"), "--out", str(tmp_path), "--no-plots"]) == 1
    err = capsys.readouterr().err
    assert "swmr: error:" in err and "wheel_radius = -1.0 m: out of range" in err


def test_usage_errors(capsys):
    with pytest.raises(SystemExit) as e:
        main(["benchmark", "--dt", "-1"])
    assert e.value.code == 2
    assert "--dt: '-1': a control period must be in [0.0001, 1] s" in capsys.readouterr().err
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
    assert "benchmark / ideal" in printed and "stress / lag" in printed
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
    assert swmr.formats.io.load_params(path) == swmr.ControllerParams.robust()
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


# --- Bad input: exit 1 (invalid input) or 2 (usage), a message naming the input, no traceback ---


def _fails(capsys, argv, *expected, code=1):
    """Run the CLI; it must exit with `code` and print each `expected` text on stderr, as a
    one-line 'swmr: error:' (code 1) or an argparse usage error (code 2), never a traceback."""
    if code == 2:
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == 2
    else:
        assert main(argv) == code
    err = capsys.readouterr().err
    assert "Traceback" not in err
    for text in expected:
        assert text in err, (text, err)
    return err


def _csv(tmp_path, name, rows):
    p = tmp_path / name
    p.write_text("t,vx,vy,wz\n" + "".join(",".join(map(str, r)) + "\n" for r in rows))
    return p


def test_replay_csv_bad_inputs_are_named(tmp_path, capsys):
    out = ["--out", str(tmp_path / "o"), "--no-plots"]
    one = _csv(tmp_path, "one.csv", [(0, 0.1, 0, 0)])
    _fails(capsys, ["replay", str(one), *out], "one.csv: 1 message(s)", "at least two messages")
    same = _csv(tmp_path, "same.csv", [(0, 0.1, 0, 0), (0, 0.2, 0, 0)])
    _fails(capsys, ["replay", str(same), *out], "same.csv:3: t = 0.0 s is not after", "increase strictly")
    back = _csv(tmp_path, "back.csv", [(0, 0.1, 0, 0), (2, 0, 0, 0), (1, 0.3, 0, 0)])
    _fails(capsys, ["replay", str(back), *out], "back.csv:4: t = 1.0 s is not after the previous row's t = 2.0 s",
           "not reordered")
    huge = _csv(tmp_path, "huge.csv", [(0, 0.1, 0, 0), (1, 1e300, 0, 0), (2, 0, 0, 0)])
    _fails(capsys, ["replay", str(huge), *out], "huge.csv: line 3: vx = 1e+300", "|value| <= 1000")
    nan = _csv(tmp_path, "nan.csv", [(0, 0.1, 0, 0), (1, 0, "nan", 0)])
    _fails(capsys, ["replay", str(nan), *out], "vy = nan")
    assert not (tmp_path / "o").exists()


def test_replay_of_absurd_values_prints_no_warning_or_traceback(tmp_path):
    huge = _csv(tmp_path, "huge.csv", [(0, 0.1, 0, 0), (1, 1e300, 0, 0), (2, 0, 0, 0)])
    r = subprocess.run([sys.executable, "-m", "swmr", "replay", str(huge), "--out", str(tmp_path / "o"),
                        "--no-plots"], capture_output=True, text=True)
    assert r.returncode == 1 and r.stderr.startswith("swmr: error:") and r.stderr.count("\n") == 1, r.stderr


def test_out_naming_an_existing_file(tmp_path, capsys):
    f = tmp_path / "taken"
    f.write_text("x")
    _fails(capsys, ["benchmark", "--out", str(f), "--no-plots"], f"--out '{f}' is an existing file")
    _fails(capsys, ["compare", "--out", str(f), "--no-plots", "--stress-steps", "10"], "is an existing file")
    assert f.read_text() == "x"


def test_output_files_get_their_parent_directories(tmp_path, capsys):
    target = tmp_path / "a" / "b" / "m.toml"
    assert main(["robot", "export", "mpo700", "-o", str(target)]) == 0
    assert swmr.load_robot(target) == swmr.robots.mpo700()
    _fails(capsys, ["robot", "export", "mpo700", "-o", str(tmp_path)], "is a directory")


def test_animate_creates_parents_refuses_csv_and_is_quiet(tmp_path, capsys):
    assert main(["simulate", "--duration", "1", "--out", str(tmp_path), "--no-plots", "--quiet"]) == 0
    gif = tmp_path / "missing" / "dir" / "a.gif"
    assert main(["animate", str(tmp_path / "log.npz"), "-o", str(gif), "--fps", "5", "--quiet"]) == 0
    assert gif.read_bytes()[:6] == b"GIF89a"
    assert capsys.readouterr() == ("", "")  # --quiet; and no progress bar: stderr is not a terminal
    _fails(capsys, ["animate", str(tmp_path / "log.csv")], "log.csv", "must be the .npz written by")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    _fails(capsys, ["animate", str(junk)], "junk.npz: not a swmr log")
    _fails(capsys, ["animate", str(tmp_path / "log.npz"), "-o", str(tmp_path / "a.mp4")], "give a .gif file name")


def test_sweep_on_an_unreachable_scheduler_fails_fast(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\nconfigs = ["paper"]\nscenarios = ["stress"]\nstress_steps = 20\n')
    _fails(capsys, ["sweep", str(spec), "--scheduler", "tcp://127.0.0.1:1", "-o", str(tmp_path / "r.csv")],
           "--scheduler 'tcp://127.0.0.1:1': no Dask scheduler reachable there", "drop --scheduler")
    _fails(capsys, ["sweep", str(spec), "--scheduler", "tcp://nohost", "-o", str(tmp_path / "r.csv")],
           "expected tcp://HOST:PORT")
    assert not (tmp_path / "r.csv").exists()


def test_garbage_urdf_is_named(tmp_path, capsys):
    bad = tmp_path / "bad.urdf"
    bad.write_text("garbage <<<")
    joints = ["--steer-joints", "a", "--drive-joints", "b", "--steer-accel-max", "25"]
    _fails(capsys, ["robot", "check", str(bad), *joints], "bad.urdf: not a URDF (invalid XML")
    bad.write_text("<model/>")
    _fails(capsys, ["robot", "check", str(bad), *joints], "root element is <model>, expected <robot>")


def test_runs_too_long_for_memory_are_refused_with_the_figure(tmp_path, capsys):
    out = ["--out", str(tmp_path / "o"), "--no-plots"]
    err = _fails(capsys, ["simulate", "--scenario", "random", "--duration", "1e9", *out],
                 "duration = 1000000000.0 s at dt = 0.025 s is 4e+10 steps x 384 B per step = 15.4 TB of log",
                 "above the limit of 1.07 GB")
    assert "valid: duration / dt <= 2796202 steps" in err
    _fails(capsys, ["benchmark", "--dt", "1e-300", *out], "--dt", "1e-300", "[0.0001, 1] s", code=2)
    _fails(capsys, ["compare", "--stress-steps", "100000000", *out], "steps x", "of log, above the limit")
    assert not (tmp_path / "o").exists()


def test_empty_plant_list_is_a_usage_error(tmp_path, capsys):
    _fails(capsys, ["compare", "--plants", "", "--out", str(tmp_path)], "--plants", "give at least one plant", code=2)
    _fails(capsys, ["compare", "--plants", " , ", "--out", str(tmp_path)], "give at least one plant", code=2)


def test_robot_check_json_is_strict_and_round_trips(capsys):
    assert main(["robot", "check", str(mpo700_urdf_path()),
                 "--steer-joints", "fl_steer,fr_steer,rr_steer,rl_steer",
                 "--drive-joints", "fl_drive,fr_drive,rr_drive,rl_drive",
                 "--steer-accel-max", "25", "--drive-accel-max", "30", "--steer-jerk-max", "1000"]) == 0

    def reject(name):
        raise ValueError(f"non-standard JSON constant {name}")

    d = json.loads(capsys.readouterr().out, parse_constant=reject)
    assert "steer_angle_min" not in d  # no stops: omitted, as in the TOML file
    assert d.pop("min_hip_distance") == 0.38
    assert swmr.RobotModel.from_dict(d) == swmr.robots.mpo700()  # the URDF + the three limits


def test_summaries_print_unsettled_jumps(tmp_path, capsys):
    assert main(["benchmark", "--out", str(tmp_path), "--no-plots"]) == 0
    printed = capsys.readouterr().out
    settle = next(line for line in printed.splitlines() if line.startswith("settling time"))
    assert " never " in settle and "1 of 13 jumps never settle" in settle
    assert "NaN/inf: controller outputs / rejected inputs  0 / 0" in printed
    assert "log.meta.json" in printed.splitlines()[-1]


def test_simulate_random_is_plausible_and_stress_is_not(tmp_path, capsys):
    for scenario in ("random", "stress"):
        assert main(["simulate", "--scenario", scenario, "--duration", "60", "--seed", "1", "--no-plots",
                     "--config", "paper", "--quiet", "--out", str(tmp_path / scenario)]) == 0
    plausible = json.loads((tmp_path / "random" / "metrics.json").read_text())
    stress = json.loads((tmp_path / "stress" / "metrics.json").read_text())
    limit = swmr.robots.mpo700().drive_rate_max
    assert max(plausible["drive_rate_max"]) <= limit  # paper config: the drives are not limited,
    assert plausible["no_skid_residual_max"] < 1e-3   # the commands are what keeps them in range
    assert max(stress["drive_rate_max"]) > 1e9 * limit


def test_compare_of_five_configurations_is_readable(tmp_path, capsys):
    argv = ["compare", "paper", "robust", "wpilib", "cosine", "setpoint", "--stress-steps", "100",
            "--out", str(tmp_path), "--no-plots"]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert max(len(line) for line in printed.splitlines()) <= 100  # not a 550-column table
    assert "benchmark / ideal" in printed and "stress / lag" in printed
    paper_rows = [line for line in printed.splitlines() if line.startswith("paper ")]
    assert any("(1 never)" in line for line in paper_rows)  # the benchmark's unsettled jump


def test_animate_shows_a_progress_bar_on_a_terminal_only(tmp_path):
    import os
    import pty

    assert main(["simulate", "--duration", "2", "--out", str(tmp_path), "--no-plots", "--quiet"]) == 0

    def stderr_on_a_tty(*extra):
        master, slave = pty.openpty()
        try:
            r = subprocess.run([sys.executable, "-m", "swmr", "animate", str(tmp_path / "log.npz"), "-o",
                                str(tmp_path / "a.gif"), "--fps", "5", "--dpi", "30", *extra],
                               stdout=subprocess.DEVNULL, stderr=slave, timeout=120)
            os.close(slave)
            chunks = []
            while True:
                try:
                    data = os.read(master, 4096)
                except OSError:  # EIO once the pty is closed and drained
                    break
                if not data:
                    break
                chunks.append(data)
            assert r.returncode == 0
            return b"".join(chunks).decode(errors="replace")
        finally:
            os.close(master)

    err = stderr_on_a_tty()
    assert "animate" in err and "frame" in err
    assert stderr_on_a_tty("--quiet") == ""


def test_compare_over_control_periods(tmp_path, capsys):
    rc = main(["compare", "paper", "robust", "--dt", "0.01,0.025", "--plants", "ideal",
               "--out", str(tmp_path), "--no-plots", "--quiet"])
    assert rc == 0 and capsys.readouterr().out == ""
    rows = json.loads((tmp_path / "periods.json").read_text())["rows"]
    assert [(r["config"], r["dt"]) for r in rows] == [("paper", 0.01), ("robust", 0.01),
                                                       ("paper", 0.025), ("robust", 0.025)]
    paper25 = rows[2]
    assert paper25["settle_sum"] == pytest.approx(16.45, abs=0.01) and paper25["never"] == 1
    assert paper25["steps"] == 1200 and rows[0]["steps"] == 3000
    for r in rows:
        assert r["steer_rate_violations"] == 0 and r["steer_accel_violations"] == 0
    assert rows[1]["never"] == 0 and rows[1]["relaxed"] == 0 and rows[1]["rebound_max"] <= 0.25
    assert main(["compare", "paper", "--dt", "0.025", "--plants", "ideal", "--out",
                 str(tmp_path / "t"), "--no-plots"]) == 0
    table = capsys.readouterr().out
    assert "| paper | ideal | 25 | 16.45 | 1 of 13 |" in table


@pytest.mark.parametrize("bad", ["0.00001", "abc", ",", "2"])
def test_compare_rejects_bad_periods(bad, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["compare", "--dt", bad])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--dt" in err and "Traceback" not in err


def test_config_takes_config_like_every_other_command(capsys):
    assert main(["config", "--dump", "--config", "robust"]) == 0
    assert 'icr_space = "projective"' in capsys.readouterr().out
