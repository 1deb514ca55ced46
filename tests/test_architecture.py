"""Tests about the package's shape: lazy extras, the layers as folders, the one-way module graph
(STYLE.md), and a bounded public surface (every module's ``__all__``, no flat module names).

Imports are read from the source with ``ast`` in every form: ``import swmr.core.x``, ``import
swmr.frc``, ``from swmr.core import x``, ``from swmr.core.x import y``, ``from . import x``,
``from .x import y``, ``from ..core import x``, ``from ..core.x import y``, at module level or
inside functions.
"""

import ast
import importlib
import pathlib
import subprocess
import sys

import pytest

import swmr

SRC = pathlib.Path(swmr.__file__).parent
# The layers, in import order: a module imports only modules of its own layer or of earlier ones.
LAYERS = ["core", "formats", "simulation", "front"]
ORDER = ["errors", "_validate", "geometry", "model", "types", "robots",
         "kinematics", "icr", "qp", "braking", "projective", "limits", "params", "guards", "wedges",
         "native", "controller",  # core
         "bounds", "cdr", "log", "joints", "urdf", "io", "rosio", "ros2msgs",  # formats
         "baselines", "trajectories", "mjsim", "plants", "sensors", "sim", "metrics",  # simulation
         "compare", "sweep", "ros2node", "plots", "frc",
         "cli.common", "cli.options", "cli.outputs", "cli.runs", "cli.benchmark", "cli.simulate", "cli.replay",
         "cli.compare", "cli.config", "cli.sweep", "cli.export_mjcf", "cli.animate", "cli.robot", "cli.ros2",
         "cli"]  # front
# Public front modules at the top of the package (``swmr.frc``): in the front layer.
TOP_FRONT = {"frc"}
PATHS = {p.stem: p for layer in LAYERS for p in (SRC / layer).glob("*.py") if p.stem != "__init__"}
PATHS.update({name: SRC / f"{name}.py" for name in TOP_FRONT})
# Packages inside a layer (front/cli/): the package is a module of that layer ("cli"), and so
# is each of its modules, by a dotted name ("cli.compare").
SUBPACKAGES = {p.parent.name for layer in LAYERS for p in (SRC / layer).glob("*/__init__.py")}
PATHS.update({p.parent.name if p.stem == "__init__" else f"{p.parent.name}.{p.stem}": p
              for layer in LAYERS for p in (SRC / layer).glob("*/*.py")})
LAYER = {name: "front" if name in TOP_FRONT else path.relative_to(SRC).parts[0] for name, path in PATHS.items()}
MODULES = sorted(PATHS)


def _denoted(parts: list[str], names: list[str]) -> set[str]:
    """The package modules that the dotted path ``parts`` (with ``names`` imported from it)
    denotes: ``swmr.core.x``, ``swmr.x`` and ``swmr.core`` + ``[x]`` all give ``{x}``."""
    if parts[:1] != ["swmr"]:
        return set()
    rest = parts[1:]
    if rest[:1] and rest[0] in LAYERS:
        rest = rest[1:]
    if rest[:1] and rest[0] in SUBPACKAGES:  # a module of the package, else the package
        inner = rest[1:2] or names
        return ({f"{rest[0]}.{n}" for n in inner} & set(MODULES)) or {rest[0]}
    if rest:
        return {rest[0]} & set(MODULES)
    return set(names) & set(MODULES)


def imports_of(path: pathlib.Path) -> set[str]:
    """The package modules that the module at ``path`` (in a layer folder) imports directly."""
    package = ["swmr", *(path.parent.relative_to(SRC).parts if path.is_relative_to(SRC) else [path.parent.name])]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for alias in node.names:
                found |= _denoted(alias.name.split("."), [])
        elif isinstance(node, ast.ImportFrom):
            module = [p for p in (node.module or "").split(".") if p]
            base = package[:len(package) - node.level + 1] if node.level else []
            found |= _denoted(base + module, [a.name for a in node.names])
    return found


def package_imports(name: str) -> set[str]:
    """The package modules that module ``name`` imports directly, in any import form."""
    return imports_of(PATHS[name]) - {name}


def closure(name: str) -> set[str]:
    """Every package module ``name`` imports, directly or through others."""
    seen, todo = set(), [name]
    while todo:
        for dep in package_imports(todo.pop()):
            if dep not in seen:
                seen.add(dep)
                todo.append(dep)
    return seen - {name}


def test_the_import_reader_sees_every_form(tmp_path):
    code = ("import swmr.core.geometry\nimport swmr.core.types\nfrom swmr.core import icr\nfrom swmr.core.qp import x\n"
            "from swmr.simulation.plants import P\nfrom swmr.formats import log\nfrom . import compare\n"
            "from .sweep import y\nfrom ..core import model, errors\nfrom ..simulation.sim import simulate\n"
            "from .. import __version__\nimport numpy\nfrom swmr import _core\nimport swmr.frc\n"
            "def f():\n    from ..core.kinematics import z\n")
    (tmp_path / "front").mkdir()
    (tmp_path / "front" / "probe.py").write_text(code)
    assert imports_of(tmp_path / "front" / "probe.py") == {
        "geometry", "types", "icr", "qp", "plants", "log", "compare", "sweep", "model", "errors",
        "sim", "kinematics", "frc"}


def test_import_swmr_loads_no_optional_extra():
    code = "import sys, swmr; print(' '.join(m for m in ('matplotlib', 'scipy', 'daqp', 'mujoco', 'yourdfpy', 'mcap', 'mcap_ros2', 'rosbags', 'cyclonedds', 'dask', 'distributed', 'pyarrow', 'tqdm', 'PIL', 'wpimath', 'pathplannerlib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_the_package_is_its_layer_folders():
    top = {p.stem for p in SRC.glob("*.py")}
    assert top == {"__init__", "__main__", *TOP_FRONT}, top  # every other module sits in a layer
    folders = {p.name for p in SRC.iterdir() if (p / "__init__.py").is_file()}
    assert folders == set(LAYERS), folders


def test_every_module_is_placed_in_the_order():
    assert sorted(ORDER) == MODULES, set(MODULES) ^ set(ORDER)
    ranks = [LAYERS.index(LAYER[name]) for name in ORDER]
    assert ranks == sorted(ranks), "ORDER lists the modules layer by layer"


@pytest.mark.parametrize("name", MODULES)
def test_modules_import_only_earlier_modules(name):
    rank = ORDER.index(name)
    for dep in package_imports(name):
        assert ORDER.index(dep) < rank, f"{name} imports later module {dep}"


@pytest.mark.parametrize("name", MODULES)
def test_modules_import_only_their_own_or_earlier_layers(name):
    """The core imports nothing outside the core; formats import neither the simulation nor the
    front ends; the simulation imports no front end."""
    rank = LAYERS.index(LAYER[name])
    later = {dep: LAYER[dep] for dep in closure(name) if LAYERS.index(LAYER[dep]) > rank}
    assert not later, f"{LAYER[name]}.{name} reaches {later}"


# Finer rules inside the layers: what a module may reach, directly or through other modules.
LEAVES = {"errors": set(), "geometry": set(), "qp": set()}  # qp: half-planes in, point out
STAGES = set(PATHS) & {n for n in MODULES if LAYER[n] == "core"} - {"robots", "native", "controller"}


@pytest.mark.parametrize("name", sorted(LEAVES))
def test_leaves_import_nothing_of_the_package(name):
    assert closure(name) == LEAVES[name]


def test_the_qp_knows_nothing_of_robots():
    assert not {"model", "kinematics", "icr", "wedges", "types"} & closure("qp")


@pytest.mark.parametrize("name", sorted(STAGES))
def test_the_step_stages_stay_among_the_stages(name):
    """What the step is made of reaches neither the controller, its compiled core nor the presets."""
    assert closure(name) <= STAGES, closure(name) - STAGES


@pytest.mark.parametrize("name", ["types", "params", "model", "guards"])
def test_data_types_and_guards_do_not_depend_on_the_controller(name):
    assert "controller" not in closure(name)


@pytest.mark.parametrize("name", sorted(n for n in MODULES if LAYER[n] in ("formats", "simulation") and n != "sim")
                         + ["plots"])
def test_formats_simulation_and_plots_do_not_reach_the_controller(name):
    """Only the closed loop (simulation.sim) runs the controller below the front ends; plants,
    logs, metrics, baselines and the formats know its outputs only."""
    assert "controller" not in closure(name), closure(name)


FRONT_ENDS = sorted(n for n in MODULES if LAYER[n] == "front")  # programs around the controller


@pytest.mark.parametrize("name", FRONT_ENDS)
def test_front_ends_are_imported_by_the_command_line_only(name):
    users = {m for m in MODULES if name in package_imports(m)}
    assert all(u.split(".")[0] == "cli" for u in users), users


def test_cyclonedds_only_in_the_ros2_modules():
    for path in SRC.rglob("*.py"):
        if path.stem in ("ros2msgs", "ros2node"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            assert not any(n.split(".")[0] == "cyclonedds" for n in names), path.name
        assert '"cyclonedds' not in path.read_text(), path.name  # nor through require()


def test_ros2_node_loads_dds_only_when_a_node_is_made():
    code = ("import sys; from swmr.front import ros2node; c = ros2node.NodeConfig(domain_id=0); "
            "print('cyclonedds' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_matplotlib_only_in_plots():
    for path in SRC.rglob("*.py"):
        if path.stem == "plots":
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                assert not any(a.name.startswith("matplotlib") for a in node.names), path.name
            if isinstance(node, ast.ImportFrom) and node.module:
                assert not node.module.startswith("matplotlib"), path.name


@pytest.mark.parametrize("name", sorted(n for n in MODULES if LAYER[n] == "core"))
def test_control_core_modules_do_not_use_numpy(name):
    for node in ast.walk(ast.parse(PATHS[name].read_text())):
        if isinstance(node, ast.Import):
            assert not any(a.name.split(".")[0] == "numpy" for a in node.names), name
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            assert node.module.split(".")[0] != "numpy", name


def test_no_function_in_the_package_is_longer_than_100_lines():
    """Docstrings excluded: a function's statements span at most 100 lines."""
    long = []
    for path in SRC.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                body = node.body
                if isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                    body = body[1:] or body
                length = body[-1].end_lineno - body[0].lineno + 1
                if length > 100:
                    long.append(f"{path.parent.name}.{path.stem}.{node.name}: {length} lines")
    assert not long, long


def test_step_reads_as_a_short_sequence_of_stages():
    from swmr.core import controller

    tree = ast.parse(PATHS["controller"].read_text())
    (fn,) = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "step"]
    body = fn.body[1:]  # without the docstring
    assert body[-1].end_lineno - body[0].lineno + 1 <= 90  # comments and wrapped arguments included
    assert controller.step.__doc__.startswith("One control period")


# The public surface: what ``swmr`` exports, ``swmr.frc``, and the packages ``swmr.simulation``
# and ``swmr.formats``; every module names its public names in ``__all__``.
PUBLIC = ["swmr", "swmr.frc", "swmr.simulation", "swmr.formats"]
PACKAGES = ["swmr", *(f"swmr.{layer}" for layer in LAYERS)]
QUALIFIED = sorted([*PACKAGES, *(f"swmr.{name}" if name in TOP_FRONT else f"swmr.{LAYER[name]}.{name}"
                                 for name in MODULES)])


def _path_of(qualified: str) -> pathlib.Path:
    parts = qualified.split(".")[1:]
    if qualified in PACKAGES or SRC.joinpath(*parts).is_dir():  # a package (front/cli/)
        return SRC.joinpath(*parts, "__init__.py")
    return SRC.joinpath(*parts).with_suffix(".py")


def _declared_all(path: pathlib.Path) -> list[str] | None:
    for node in ast.parse(path.read_text()).body:
        targets = node.targets if isinstance(node, ast.Assign) else \
            [node.target] if isinstance(node, ast.AnnAssign) and node.value is not None else []
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            return ast.literal_eval(node.value)
    return None


@pytest.mark.parametrize("qualified", QUALIFIED)
def test_every_module_declares_its_public_names(qualified):
    names = _declared_all(_path_of(qualified))
    assert names is not None, f"{qualified} has no literal __all__"
    assert len(names) == len(set(names)), f"{qualified}.__all__ repeats a name"
    assert all(isinstance(n, str) for n in names)


@pytest.mark.parametrize("qualified", QUALIFIED)
def test_every_name_in_all_exists(qualified):
    module = importlib.import_module(qualified)
    missing = [n for n in module.__all__ if not hasattr(module, n)]
    assert not missing, f"{qualified}.__all__ names what it does not define: {missing}"


@pytest.mark.parametrize("qualified", ["swmr", "swmr.simulation", "swmr.formats"])
def test_the_public_packages_list_their_names(qualified):
    """``dir()`` shows every exported name, the lazy ones included (autodoc reads it)."""
    module = importlib.import_module(qualified)
    assert set(module.__all__) - {"__version__"} <= set(dir(module))


def test_the_public_packages_load_extras_on_first_access():
    code = ("import sys, swmr\n"
            "lazy = ('swmr.frc', 'swmr.simulation.baselines', 'swmr.simulation.mjsim', "
            "'swmr.formats.rosio', 'swmr.formats.urdf')\n"
            "assert not [m for m in lazy if m in sys.modules], [m for m in lazy if m in sys.modules]\n"
            "swmr.formats.write_mcap; swmr.formats.load_urdf; swmr.simulation.PerWheelIK; swmr.simulation.MujocoPlant\n"
            "swmr.frc.SwerveController\n"
            "assert all(m in sys.modules for m in lazy), [m for m in lazy if m not in sys.modules]\n"
            "print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.strip() == "ok"


@pytest.mark.parametrize("name", ["limits", "sim", "io", "compare", "robots"])
def test_modules_have_no_flat_names(name):
    """A module is imported by its full path only (``swmr.core.limits``, ``swmr.simulation.sim``):
    ``swmr.limits`` is not a module. ``swmr.robots`` stays an attribute (the presets), not an
    importable name."""
    with pytest.raises(ModuleNotFoundError, match=f"swmr.{name}"):
        importlib.import_module(f"swmr.{name}")
    assert not any(type(f).__module__.startswith("swmr") for f in sys.meta_path)


def test_a_flat_name_is_not_an_attribute():
    with pytest.raises(AttributeError, match="limits"):
        swmr.limits  # noqa: B018
    with pytest.raises(ImportError):
        exec("from swmr import sim")
    with pytest.raises(AttributeError, match="nonexistent"):
        swmr.nonexistent  # noqa: B018
