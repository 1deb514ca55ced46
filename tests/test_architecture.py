"""Tests about the package's shape: lazy extras and the one-way module graph of STYLE.md."""

import ast
import pathlib
import subprocess
import sys

import swmr

SRC = pathlib.Path(swmr.__file__).parent
ORDER = ["errors", "_validate", "geometry", "model", "robots", "urdf", "kinematics", "icr", "qp", "limits", "controller", "baselines", "frc",
         "trajectories", "mjsim", "sim", "metrics", "compare", "io", "sweep", "rosio", "plots", "cli"]


def test_import_swmr_loads_no_optional_extra():
    code = "import sys, swmr; print(' '.join(m for m in ('matplotlib', 'scipy', 'daqp', 'mujoco', 'yourdfpy', 'mcap', 'mcap_ros2', 'rosbags', 'dask', 'distributed', 'pyarrow', 'tqdm', 'PIL') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_modules_import_only_earlier_modules():
    for path in SRC.glob("*.py"):
        name = path.stem
        if name in ("__init__", "__main__"):
            continue
        rank = ORDER.index(name)
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
                dep = node.module.split(".")[0]
                assert ORDER.index(dep) < rank, f"{name} imports later module {dep}"


def test_matplotlib_only_in_plots():
    for path in SRC.glob("*.py"):
        if path.stem == "plots":
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                assert not any(a.name.startswith("matplotlib") for a in node.names), path.name
            if isinstance(node, ast.ImportFrom) and node.module:
                assert not node.module.startswith("matplotlib"), path.name


def test_control_step_modules_do_not_use_numpy():
    for name in ("geometry", "kinematics", "icr", "qp", "limits", "controller"):
        text = (SRC / f"{name}.py").read_text()
        assert "import numpy" not in text, name


def test_submodules_load_on_first_access():
    code = ("import sys, swmr; assert 'swmr.rosio' not in sys.modules; swmr.rosio.write_mcap; "
            "swmr.baselines.PerWheelIK; swmr.sweep.run_sweep; print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ok"
