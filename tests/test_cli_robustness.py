"""The CLI as a new user meets it: bad files, unwritable outputs, Ctrl-C, stale and partial
output directories, oversized requests. Every case: the exit code, one line on stderr naming
the input, no traceback."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

import swmr
from swmr.front import sweep
from swmr.front.cli import common, outputs, runs
from swmr.front.cli import compare as compare_command
from swmr.front.cli import main
from swmr.formats.urdf import mpo700_urdf_path

PNG = b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x01\x00" + bytes(range(256)) * 4


def _one_line_error(capsys, argv, code, *expected) -> str:
    """Run the CLI in-process: exit ``code``, exactly one line on stderr holding every
    ``expected`` text, no traceback."""
    if code == 2:
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == 2
    else:
        assert main(argv) == code
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.count("\n") == 1 and err.endswith("\n"), err
    for text in expected:
        assert text in err, (text, err)
    return err


# --- inputs that are not what they claim to be --------------------------------------------


@pytest.fixture
def png(tmp_path):
    p = tmp_path / "pic.png"
    p.write_bytes(PNG)
    return p


@pytest.mark.parametrize("argv", [
    ["simulate", "--robot", "{png}", "--no-plots", "--out", "{tmp}/o"],
    ["robot", "check", "{png}"],
    ["export-mjcf", "{png}"],
    ["benchmark", "--config", "{png}", "--no-plots", "--out", "{tmp}/o"],
    ["sweep", "{png}"],
])
def test_a_binary_file_given_as_toml_is_named(argv, png, tmp_path, capsys):
    argv = [a.format(png=png, tmp=tmp_path) for a in argv]
    _one_line_error(capsys, argv, 1, "pic.png", "not UTF-8", "byte 0x89 at offset 0")
    assert not (tmp_path / "o").exists()


def test_a_truncated_or_foreign_npz_is_named(tmp_path, capsys):
    model = swmr.robots.mpo700()
    log = swmr.simulate(model, swmr.BenchmarkTrajectory(model), duration=1.0)
    whole = log.save(tmp_path / "log.npz").read_bytes()
    (tmp_path / "cut.npz").write_bytes(whole[: len(whole) // 2])
    _one_line_error(capsys, ["animate", str(tmp_path / "cut.npz"), "-o", str(tmp_path / "a.gif")], 1,
                    "cut.npz: not a swmr log", "BadZipFile")
    assert not (tmp_path / "a.gif").exists()
    _one_line_error(capsys, ["animate", str(tmp_path), "-o", str(tmp_path / "a.gif")], 1, "is a directory")


def test_urdf_without_joint_flags_lists_its_joints_and_the_flags(capsys):
    err = _one_line_error(capsys, ["robot", "check", str(mpo700_urdf_path())], 1,
                          "--steer-joints", "--drive-joints", "fl_steer (continuous)", "--steer-accel-max",
                          "--steer-joints fl_steer,fr_steer,rr_steer,rl_steer "
                          "--drive-joints fl_drive,fr_drive,rr_drive,rl_drive")
    # The suggestion is right: with it (and the acceleration limit) the file loads.
    flags = err.split("suggests ")[1].split(";")[0].split()
    assert main(["robot", "check", str(mpo700_urdf_path()), *flags, "--steer-accel-max", "25"]) == 0


def test_export_mjcf_of_an_unknown_name_lists_the_presets(capsys):
    _one_line_error(capsys, ["export-mjcf", "nosuchrobot"], 1, "'nosuchrobot'", "preset", "mpo700")


def test_replay_of_a_directory_that_is_no_bag_says_so(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    _one_line_error(capsys, ["replay", str(empty), "--no-plots", "--out", str(tmp_path / "o")], 1,
                    "empty", "not a rosbag2 folder", "metadata.yaml", "it is empty")
    (empty / "run_0.mcap").write_bytes(b"")
    _one_line_error(capsys, ["replay", str(empty), "--no-plots", "--out", str(tmp_path / "o")], 1,
                    "run_0.mcap")
    assert not (tmp_path / "o").exists()


def test_replay_of_a_binary_csv_is_named(tmp_path, capsys):
    (tmp_path / "cmd.csv").write_bytes(PNG)
    _one_line_error(capsys, ["replay", str(tmp_path / "cmd.csv"), "--no-plots", "--out", str(tmp_path / "o")],
                    1, "cmd.csv", "not UTF-8")


# --- outputs: checked before any run ------------------------------------------------------


@pytest.fixture
def blocker(tmp_path):
    """A regular file: any output path under it can be neither created nor written."""
    f = tmp_path / "file"
    f.write_text("not a directory\n")
    return f


@pytest.fixture
def no_runs(monkeypatch):
    """Fail the test if anything is simulated: the checks must come before the runs."""

    def boom(*a, **k):
        raise AssertionError("a run started before the outputs were checked")

    for mod in (runs, sweep):
        monkeypatch.setattr(mod, "simulate", boom)
    monkeypatch.setattr(compare_command, "compare", boom)
    monkeypatch.setattr(compare_command, "compare_periods", boom)
    monkeypatch.setattr(sweep, "run_task", boom)


@pytest.mark.parametrize("argv, option", [
    (["benchmark", "--no-plots", "--out", "{b}/out"], "--out"),
    (["benchmark", "--no-plots", "--out", "{tmp}/o", "--log", "{b}/run.mcap"], "--log"),
    (["simulate", "--no-plots", "--out", "{b}"], "--out"),
    (["replay", "{csv}", "--no-plots", "--out", "{b}/o"], "--out"),
    (["replay", "{csv}", "--no-plots", "--out", "{tmp}/o", "--log", "{b}/x.mcap"], "--log"),
    (["compare", "--no-plots", "--out", "{b}/o"], "--out"),
    (["compare", "--no-plots", "--out", "{tmp}/o", "--log", "{b}/x.mcap"], "--log"),
    (["compare", "--dt", "0.01", "--no-plots", "--out", "{b}/o"], "--out"),
    (["sweep", "{spec}", "-o", "{b}/rows.csv"], "--output"),
    (["sweep", "{spec}", "-o", "{tmp}"], "--output"),
    (["animate", "{npz}", "-o", "{b}/a.gif"], "-o"),
    (["export-mjcf", "mpo700", "-o", "{b}/m.xml"], "--output"),
    (["robot", "export", "mpo700", "-o", "{b}/m.toml"], "--output"),
])
def test_unwritable_outputs_fail_before_any_run(argv, option, tmp_path, blocker, no_runs, capsys):
    if "--log" in argv:
        pytest.importorskip("mcap_ros2")
    csv = tmp_path / "cmd.csv"
    csv.write_text("t,vx,vy,wz\n0,0.1,0,0\n1,0.2,0,0\n")
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\nscenarios = ["benchmark"]\n')
    npz = tmp_path / "log.npz"
    model = swmr.robots.mpo700()
    swmr.simulate(model, swmr.BenchmarkTrajectory(model), duration=1.0).save(npz)
    argv = [a.format(b=blocker, tmp=tmp_path, csv=csv, spec=spec, npz=npz) for a in argv]
    _one_line_error(capsys, argv, 1, option)
    assert not (tmp_path / "o").exists()  # and no --out directory was left behind


def test_an_unwritable_output_directory_is_refused_before_the_run(tmp_path, no_runs, capsys, monkeypatch):
    """--out exists but cannot be written in (as a read-only mount; root ignores chmod, so the
    refusal of the probe file is simulated)."""
    out = tmp_path / "ro"
    out.mkdir()
    real = outputs.tempfile.mkstemp

    def read_only(*a, dir=None, **k):
        if dir is not None and os.path.samefile(dir, out):
            raise PermissionError(13, "Permission denied")
        return real(*a, dir=dir, **k)

    monkeypatch.setattr(outputs.tempfile, "mkstemp", read_only)
    _one_line_error(capsys, ["benchmark", "--no-plots", "--out", str(out)], 1,
                    "--out", "cannot write in this directory", "Permission denied")
    assert out.is_dir()  # an existing directory is never removed


def test_sweep_rows_are_kept_when_the_output_fails_at_the_end(tmp_path, capsys, monkeypatch):
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\nscenarios = ["stress"]\nstress_steps = 20\nseeds = [1, 2]\n')
    real = sweep.write_rows
    calls = []

    def full_disk(rows, path):
        calls.append(path)
        if len(calls) == 1:
            raise OSError(28, "No space left on device")
        return real(rows, path)

    monkeypatch.setattr(sweep, "write_rows", full_disk)
    err = _one_line_error(capsys, ["sweep", str(spec), "-o", str(tmp_path / "rows.csv"), "--workers", "1"], 1,
                          "No space left on device", "the 2 rows are saved in")
    rescue = err.split("saved in ")[1].strip()
    try:
        assert open(rescue).read().count("\n") == 3  # header + 2 rows
    finally:
        os.unlink(rescue)


def test_a_write_failing_mid_run_is_one_line_and_leaves_the_directory_marked(tmp_path, capsys, monkeypatch):
    def full_disk(self, path):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(swmr.SimLog, "save", full_disk)
    out = tmp_path / "o"
    _one_line_error(capsys, ["benchmark", "--no-plots", "--out", str(out)], 1, "No space left on device", "log.npz")
    assert (out / "INCOMPLETE").exists()


# --- Ctrl-C --------------------------------------------------------------------------------


@pytest.mark.parametrize("target, argv", [
    ("simulate", ["simulate", "--no-plots", "--out", "{tmp}/o"]),
    ("compare", ["compare", "--no-plots", "--out", "{tmp}/o"]),
    ("compare_periods", ["compare", "--dt", "0.01", "--no-plots", "--out", "{tmp}/o"]),
    ("run_sweep", ["sweep", "{spec}", "-o", "{tmp}/rows.csv"]),
    ("animate", ["animate", "{npz}", "-o", "{tmp}/a.gif"]),
    ("read_twist_stream", ["replay", "{csv}", "--no-plots", "--out", "{tmp}/o"]),
    ("load_robot", ["robot", "check", "{spec}"]),
])
def test_ctrl_c_in_any_command_is_exit_130_and_one_line(target, argv, tmp_path, capsys, monkeypatch):
    def interrupt(*a, **k):
        raise KeyboardInterrupt

    import swmr.front.plots
    import swmr.formats.rosio

    for mod in (runs, compare_command, common, sweep, swmr.front.plots, swmr.formats.rosio):
        if hasattr(mod, target):
            monkeypatch.setattr(mod, target, interrupt)
    (tmp_path / "cmd.csv").write_text("t,vx,vy,wz\n0,0.1,0,0\n1,0.2,0,0\n")
    (tmp_path / "s.toml").write_text('[sweep]\nscenarios = ["benchmark"]\n')
    model = swmr.robots.mpo700()
    swmr.simulate(model, swmr.BenchmarkTrajectory(model), duration=1.0).save(tmp_path / "log.npz")
    argv = [a.format(tmp=tmp_path, spec=tmp_path / "s.toml", npz=tmp_path / "log.npz",
                     csv=tmp_path / "cmd.csv") for a in argv]
    err = _one_line_error(capsys, argv, 130, "swmr: interrupted")
    assert "KeyboardInterrupt" not in err
    # Interrupted before writing: nothing left (the --out directory it created is gone).
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cmd.csv", "log.npz", "s.toml"]


def _interrupt_when(argv, ready, tmp_path, timeout=60.0):
    """Start `swmr ARGV` in its own process group, wait until ``ready()`` (the command is in its
    run), then send SIGINT to the whole group, as a terminal's Ctrl-C does."""
    proc = subprocess.Popen([sys.executable, "-m", "swmr", *argv], cwd=tmp_path, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while not ready() and proc.poll() is None and time.monotonic() - t0 < timeout:
        time.sleep(0.05)
    time.sleep(0.5)
    assert proc.poll() is None, f"finished before Ctrl-C: {proc.communicate()}"
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    return proc.returncode, out, err


def _assert_interrupted(rc, err):
    assert rc == 130, err
    assert err.startswith("swmr: interrupted") and err.count("\n") == 1, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err


def test_ctrl_c_during_simulate_leaves_nothing(tmp_path):
    out = tmp_path / "o"
    rc, _, err = _interrupt_when(["simulate", "--scenario", "random", "--duration", "20000", "--no-plots",
                                  "--out", str(out)], out.exists, tmp_path)
    _assert_interrupted(rc, err)
    assert not out.exists()


def test_ctrl_c_during_a_parallel_sweep_stops_every_worker_and_keeps_the_rows_done(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\nconfigs = ["paper", "robust"]\nscenarios = ["benchmark", "stress"]\n'
                    'stress_steps = 400000\nseeds = [0, 1]\n')
    rows = tmp_path / "r" / "rows.csv"
    t0 = time.monotonic()
    rc, _, err = _interrupt_when(["sweep", str(spec), "-o", str(rows), "--workers", "2"],
                                 lambda: rows.parent.exists() and time.monotonic() - t0 > 4.0, tmp_path)
    _assert_interrupted(rc, err)
    assert not rows.exists()
    if "rows.partial.csv" in err:  # the benchmark runs take ~0.1 s: done before the stress ones
        assert (tmp_path / "r" / "rows.partial.csv").read_text().startswith("task,")
    else:
        assert "no run had finished" in err


def test_ctrl_c_during_compare_and_animate(tmp_path):
    out = tmp_path / "c"
    rc, _, err = _interrupt_when(["compare", "--stress-steps", "500000", "--no-plots", "--out", str(out)],
                                 out.exists, tmp_path)
    _assert_interrupted(rc, err)
    assert not out.exists()
    model = swmr.robots.mpo700()
    params = swmr.ControllerParams(dt=0.005)
    swmr.simulate(model, swmr.BenchmarkTrajectory(model), params=params).save(tmp_path / "log.npz")
    gif = tmp_path / "g" / "a.gif"
    rc, _, err = _interrupt_when(["animate", str(tmp_path / "log.npz"), "-o", str(gif), "--fps", "50", "--dpi", "40"],
                                 gif.parent.exists, tmp_path)
    _assert_interrupted(rc, err)
    assert list(gif.parent.iterdir()) == []  # no partial GIF


# --- partial and stale output directories -----------------------------------------------


def test_interrupted_while_writing_leaves_the_directory_marked_incomplete(tmp_path, capsys, monkeypatch):
    real = swmr.SimLog.save

    def interrupted(self, path):
        if str(path).endswith(".csv"):
            raise KeyboardInterrupt
        return real(self, path)

    monkeypatch.setattr(swmr.SimLog, "save", interrupted)
    out = tmp_path / "o"
    _one_line_error(capsys, ["benchmark", "--no-plots", "--out", str(out)], 130,
                    "swmr: interrupted", "is incomplete", "INCOMPLETE")
    assert "did not finish" in (out / "INCOMPLETE").read_text()
    monkeypatch.setattr(swmr.SimLog, "save", real)
    assert main(["benchmark", "--no-plots", "--quiet", "--out", str(out)]) == 0
    assert not (out / "INCOMPLETE").exists()  # a complete run clears the mark


def test_a_rerun_removes_the_previous_runs_files_it_does_not_rewrite_and_nothing_else(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    out = tmp_path / "o"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    assert main(["benchmark", "--quiet", "--out", str(out)]) == 0
    assert (out / "fig8.png").exists() and (out / "icr_path.png").exists()
    assert main(["benchmark", "--no-plots", "--quiet", "--out", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    assert names == sorted([*runs.RUN_FILES, "notes.txt"])  # the figures of the first run are gone
    # A file with a swmr name that no swmr run wrote there is the user's: kept.
    other = tmp_path / "p"
    other.mkdir()
    (other / "fig8.png").write_bytes(b"the user's")
    assert main(["benchmark", "--no-plots", "--quiet", "--out", str(other)]) == 0
    assert (other / "fig8.png").read_bytes() == b"the user's"
    # compare into the same kind of directory: --dt writes periods.json and drops compare.json.
    c = tmp_path / "c"
    assert main(["compare", "--no-plots", "--quiet", "--stress-steps", "20", "--plants", "ideal", "--out", str(c)]) == 0
    assert (c / "compare.json").exists()
    assert main(["compare", "--dt", "0.025", "--no-plots", "--quiet", "--plants", "ideal", "--out", str(c)]) == 0
    assert sorted(p.name for p in c.iterdir() if not p.name.startswith(".")) == ["periods.json"]


def test_a_manifest_never_reaches_outside_the_directory(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (tmp_path / "precious").write_text("keep\n")
    (out / ".swmr-outputs.json").write_text(json.dumps({"files": ["../precious", str(tmp_path / "precious")]}))
    assert main(["benchmark", "--no-plots", "--quiet", "--out", str(out)]) == 0
    assert (tmp_path / "precious").read_text() == "keep\n"


# --- unclear or silent ---------------------------------------------------------------------


def _spec(tmp_path, text):
    p = tmp_path / "s.toml"
    p.write_text(text)
    return p


def test_sweep_dry_run_checks_every_task(tmp_path, capsys):
    spec = _spec(tmp_path, '[sweep]\nconfigs = ["paper"]\n[sweep.params]\nicr_gain = [3.7, -1.0]\n')
    _one_line_error(capsys, ["sweep", str(spec), "--dry-run"], 1,
                    "task 1", "icr_gain = -1.0", "out of range", "(0, 10000]")
    spec = _spec(tmp_path, '[sweep]\nconfigs = ["robust"]\n[sweep.params]\nsingular_zone_radius = [0.5]\n')
    _one_line_error(capsys, ["sweep", str(spec), "--dry-run"], 1, "task 0", "singular_zone_radius", "mpo700")
    spec = _spec(tmp_path, '[sweep]\nstress_steps = 2.5\n')
    _one_line_error(capsys, ["sweep", str(spec), "--dry-run"], 1, "stress_steps = 2.5", "integer")


def test_sweep_refuses_an_oversized_task_up_front(tmp_path, capsys):
    spec = _spec(tmp_path, '[sweep]\nscenarios = ["benchmark", "stress"]\nstress_steps = 1e8\n')
    t0 = time.perf_counter()
    for extra in (["--dry-run"], ["-o", str(tmp_path / "rows.csv")]):
        _one_line_error(capsys, ["sweep", str(spec), *extra], 1,
                        "task 1", "stress_steps = 100000000", "38.4 GB of log")
    assert time.perf_counter() - t0 < 5.0  # not after drawing 1e8 steps of commands
    assert not (tmp_path / "rows.csv").exists()


def test_sweep_workers_are_capped_at_the_tasks_and_the_cores(tmp_path, capsys, monkeypatch):
    assert sweep.worker_count(100_000, 36) == min(36, sweep.available_cores())
    assert sweep.worker_count(100_000, 1) == 1 and sweep.worker_count(None, 3) <= 3
    with pytest.raises(swmr.ConfigError, match="workers = 0"):
        sweep.worker_count(0, 3)
    pools = []
    real = sweep.multiprocessing.get_context

    class Spy:
        def __init__(self):
            self.ctx = real()

        def Pool(self, n, **kw):
            pools.append(n)
            return self.ctx.Pool(n, **kw)

    monkeypatch.setattr(sweep.multiprocessing, "get_context", lambda *a: Spy())
    monkeypatch.setattr(sweep, "available_cores", lambda: 8)
    spec = _spec(tmp_path, '[sweep]\nscenarios = ["stress"]\nstress_steps = 20\nseeds = [1, 2, 3]\n')
    assert main(["sweep", str(spec), "-o", str(tmp_path / "r.csv"), "--workers", "100000"]) == 0
    assert pools == [3]
    captured = capsys.readouterr()
    assert "--workers 100000: using 3 (3 tasks, 8 cores)" in captured.err
    assert (tmp_path / "r.csv").read_text().count("\n") == 4


def test_sweep_ctrl_c_keeps_the_rows_done(tmp_path, capsys, monkeypatch):
    real = sweep.run_task

    def second_interrupts(task):
        if task["task"] == 1:
            raise KeyboardInterrupt
        return real(task)

    monkeypatch.setattr(sweep, "run_task", second_interrupts)
    spec = _spec(tmp_path, '[sweep]\nscenarios = ["stress"]\nstress_steps = 20\nseeds = [1, 2, 3]\n')
    _one_line_error(capsys, ["sweep", str(spec), "-o", str(tmp_path / "rows.csv"), "--workers", "1"], 130,
                    "swmr: interrupted", "1 of 3 runs", "rows.partial.csv")
    assert not (tmp_path / "rows.csv").exists()
    lines = (tmp_path / "rows.partial.csv").read_text().splitlines()
    assert len(lines) == 2 and lines[1].startswith("0,")


def test_compare_refuses_a_configuration_given_twice(tmp_path, capsys):
    _one_line_error(capsys, ["compare", "paper", "paper", "--out", str(tmp_path / "o")], 1,
                    "'paper' is given twice")
    (tmp_path / "robust.toml").write_text(swmr.formats.io.params_to_toml(swmr.ControllerParams()))
    _one_line_error(capsys, ["compare", "robust", str(tmp_path / "robust.toml"), "--out", str(tmp_path / "o")], 1,
                    "robust.toml", "given twice", "as 'robust'")
    _one_line_error(capsys, ["compare", "--plants", "lag,lag", "--out", str(tmp_path / "o")], 1,
                    "--plants", "'lag' is given twice")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("argv, expected", [
    (["--fps", "1e6"], ["--fps", "1e6", "[0.1, 50]"]),
    (["--fps", "0"], ["--fps", "[0.1, 50]"]),
    (["--fps", "nan"], ["--fps", "nan"]),
    (["--dpi", "5000"], ["--dpi", "5000", "[20, 300]"]),
    (["--speed", "1e9"], ["--speed", "[0.01, 1000]"]),
    (["--start", "-1"], ["--start", "-1"]),
])
def test_animate_options_are_bounded(argv, expected, capsys):
    _one_line_error(capsys, ["animate", "log.npz", *argv], 2, *expected)


def test_animate_refuses_a_gif_too_large_to_hold(tmp_path, capsys):
    model = swmr.robots.mpo700()
    swmr.simulate(model, swmr.BenchmarkTrajectory(model), params=swmr.ControllerParams(dt=0.001)).save(
        tmp_path / "log.npz")
    _one_line_error(capsys, ["animate", str(tmp_path / "log.npz"), "-o", str(tmp_path / "a.gif"),
                             "--fps", "50", "--dpi", "300"], 1,
                    "1500 frames", "2100 px", "GB", "lower --fps or --dpi")


def test_usage_errors_are_one_line():
    for argv in (["animate"], ["benchmark", "--plant", "gazebo"], [], ["nosuchcommand"]):
        proc = subprocess.run([sys.executable, "-m", "swmr", *argv], capture_output=True, text=True)
        assert proc.returncode == 2
        assert proc.stderr.count("\n") == 1 and "error:" in proc.stderr and "--help" in proc.stderr


def test_replay_reports_each_command_step_as_a_segment(tmp_path, capsys):
    rows = "".join(f"{3 * k},{0.1 * (k % 2 + 1)},0,{0.2 * (k % 3)}\n" for k in range(8))
    (tmp_path / "steps.csv").write_text("t,vx,vy,wz\n" + rows)
    assert main(["replay", str(tmp_path / "steps.csv"), "--no-plots", "--quiet", "--out", str(tmp_path / "o")]) == 0
    m = json.loads((tmp_path / "o" / "metrics.json").read_text())
    starts = [g["t_start"] for g in m["segments"]]
    assert starts == [3.0 * k for k in range(8)]
    settle = [g["settle_time"] for g in m["segments"][1:]]
    assert all(s is not None and s < 3.0 for s in settle), settle  # each step settles within its 3 s


def test_the_paper_configuration_below_10_ms_suggests_robust(tmp_path, capsys):
    assert main(["benchmark", "--dt", "0.005", "--no-plots", "--out", str(tmp_path / "a")]) == 0
    err = capsys.readouterr().err
    assert "note:" in err and "--config robust" in err and "0.005" in err
    for argv in (["--dt", "0.005", "--config", "robust"], ["--dt", "0.01"], []):
        assert main(["benchmark", *argv, "--no-plots", "--quiet", "--out", str(tmp_path / "b")]) == 0
        assert capsys.readouterr().err == ""
    assert main(["benchmark", "--dt", "0.005", "--no-plots", "--quiet", "--out", str(tmp_path / "c")]) == 0
    assert capsys.readouterr().err == ""  # --quiet: nothing
