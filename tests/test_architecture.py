"""Tests about the package's shape: lazy extras, the one-way module graph and its layers (STYLE.md).

Imports are read from the source with ``ast`` in every form: ``import swmr.x``, ``from swmr
import x``, ``from swmr.x import y``, ``from . import x``, ``from .x import y``, at module level
or inside functions.
"""

import ast
import pathlib
import subprocess
import sys

import pytest

import swmr

SRC = pathlib.Path(swmr.__file__).parent
ORDER = ["errors", "_validate", "geometry", "model", "types", "params", "robots", "urdf",
         "kinematics", "icr", "qp", "braking", "projective", "limits", "guards", "wedges", "native",
         "controller", "baselines", "trajectories", "mjsim", "plants", "log", "sim", "metrics",
         "compare", "io", "sweep", "rosio", "ros2msgs", "ros2node", "plots", "frc", "cli"]
MODULES = sorted(p.stem for p in SRC.glob("*.py") if p.stem not in ("__init__", "__main__"))


def package_imports(name: str) -> set[str]:
    """The package modules that module ``name`` imports directly, in any import form."""
    found = set()
    for node in ast.walk(ast.parse((SRC / f"{name}.py").read_text())):
        if isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "swmr" and len(parts) > 1:
                    found.add(parts[1])
        elif isinstance(node, ast.ImportFrom):
            relative = node.level >= 1
            module = node.module or ""
            if not relative and module.split(".")[0] != "swmr":
                continue
            inner = module.split(".")[1:] if not relative else module.split(".")
            inner = [p for p in inner if p]
            if inner:
                found.add(inner[0])
            else:  # from . import x, y  /  from swmr import x
                found.update(a.name for a in node.names if a.name in MODULES)
    return found - {name}


def closure(name: str) -> set[str]:
    """Every package module ``name`` imports, directly or through others."""
    seen, todo = set(), [name]
    while todo:
        for dep in package_imports(todo.pop()):
            if dep not in seen:
                seen.add(dep)
                todo.append(dep)
    return seen - {name}


def test_the_import_reader_sees_every_form(tmp_path, monkeypatch):
    code = ("import swmr.geometry\nfrom swmr import icr\nfrom swmr.qp import x\nfrom . import model\n"
            "from .limits import y\ndef f():\n    from .kinematics import z\n")
    (tmp_path / "probe.py").write_text(code)
    monkeypatch.setattr(sys.modules[__name__], "SRC", tmp_path)
    assert package_imports("probe") == {"geometry", "icr", "qp", "model", "limits", "kinematics"}


def test_import_swmr_loads_no_optional_extra():
    code = "import sys, swmr; print(' '.join(m for m in ('matplotlib', 'scipy', 'daqp', 'mujoco', 'yourdfpy', 'mcap', 'mcap_ros2', 'rosbags', 'cyclonedds', 'dask', 'distributed', 'pyarrow', 'tqdm', 'PIL', 'wpimath', 'pathplannerlib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_every_module_is_placed_in_the_order():
    assert set(MODULES) <= set(ORDER), set(MODULES) - set(ORDER)


@pytest.mark.parametrize("name", MODULES)
def test_modules_import_only_earlier_modules(name):
    rank = ORDER.index(name)
    for dep in package_imports(name):
        assert ORDER.index(dep) < rank, f"{name} imports later module {dep}"


# Layers, as sets: what each group may reach, directly or through other modules.
LEAVES = {"errors": set(), "geometry": set(), "qp": set()}  # qp: half-planes in, point out
CORE = {"errors", "_validate", "geometry", "model", "types", "params", "kinematics", "icr", "qp",
        "braking", "projective", "limits", "guards", "wedges"}  # what the control step is made of


@pytest.mark.parametrize("name", sorted(LEAVES))
def test_leaves_import_nothing_of_the_package(name):
    assert closure(name) == LEAVES[name]


def test_the_qp_knows_nothing_of_robots():
    assert not {"model", "kinematics", "icr", "wedges", "types"} & closure("qp")


@pytest.mark.parametrize("name", sorted(CORE))
def test_the_step_stages_stay_inside_the_core(name):
    assert closure(name) <= CORE, closure(name) - CORE


@pytest.mark.parametrize("name", ["types", "params", "model", "guards"])
def test_data_types_and_guards_do_not_depend_on_the_controller(name):
    assert "controller" not in closure(name)


@pytest.mark.parametrize("name", ["plants", "mjsim", "log", "io", "rosio", "ros2msgs", "urdf", "metrics",
                                  "plots", "baselines"])
def test_plants_io_metrics_and_baselines_do_not_reach_the_controller(name):
    assert "controller" not in closure(name), closure(name)


FRONT_ENDS = {"cli", "ros2node"}  # programs around the controller: nothing but cli imports them


@pytest.mark.parametrize("name", sorted(FRONT_ENDS))
def test_front_ends_are_imported_by_the_command_line_only(name):
    users = {m for m in MODULES if name in package_imports(m)}
    assert users <= {"cli"}, users


def test_cyclonedds_only_in_the_ros2_modules():
    for path in SRC.glob("*.py"):
        if path.stem in ("ros2msgs", "ros2node"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            assert not any(n.split(".")[0] == "cyclonedds" for n in names), path.name
        assert '"cyclonedds' not in path.read_text(), path.name  # nor through require()


def test_ros2_node_loads_dds_only_when_a_node_is_made():
    code = ("import sys; from swmr import ros2node; c = ros2node.NodeConfig(domain_id=0); "
            "print('cyclonedds' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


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


@pytest.mark.parametrize("name", sorted(CORE | {"controller"}))
def test_control_step_modules_do_not_use_numpy(name):
    for node in ast.walk(ast.parse((SRC / f"{name}.py").read_text())):
        if isinstance(node, ast.Import):
            assert not any(a.name.split(".")[0] == "numpy" for a in node.names), name
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            assert node.module.split(".")[0] != "numpy", name


def test_no_function_in_the_package_is_longer_than_100_lines():
    """Docstrings excluded: a function's statements span at most 100 lines."""
    long = []
    for path in SRC.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                body = node.body
                if isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                    body = body[1:] or body
                length = body[-1].end_lineno - body[0].lineno + 1
                if length > 100:
                    long.append(f"{path.stem}.{node.name}: {length} lines")
    assert not long, long


def test_step_reads_as_a_short_sequence_of_stages():
    from swmr import controller

    tree = ast.parse((SRC / "controller.py").read_text())
    (fn,) = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "step"]
    body = fn.body[1:]  # without the docstring
    assert body[-1].end_lineno - body[0].lineno + 1 <= 90  # comments and wrapped arguments included
    assert controller.step.__doc__.startswith("One control period")


def test_submodules_load_on_first_access():
    code = ("import sys, swmr; assert 'swmr.rosio' not in sys.modules; swmr.rosio.write_mcap; "
            "swmr.baselines.PerWheelIK; swmr.sweep.run_sweep; print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ok"
