"""The codebase's shape, enforced: the control core's functions are narrow (their inputs are
small typed records, not long positional lists) and the limits are components."""

import ast
import pathlib

import pytest

import swmr

CORE = pathlib.Path(swmr.__file__).parent / "core"
MAX_PARAMETERS = 7


def _functions():
    for path in sorted(CORE.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield path.name, node


def _parameter_count(node) -> int:
    a = node.args
    names = [*a.posonlyargs, *a.args, *a.kwonlyargs]
    count = len(names) + (a.vararg is not None) + (a.kwarg is not None)
    if names and names[0].arg in ("self", "cls"):
        count -= 1
    return count


def test_no_core_function_takes_more_than_seven_parameters():
    wide = [f"{name}:{node.lineno} {node.name} ({_parameter_count(node)})"
            for name, node in _functions() if _parameter_count(node) > MAX_PARAMETERS]
    assert not wide, "functions with more than 7 parameters (group them in a record): " + ", ".join(wide)


def test_the_parameter_count_check_sees_a_wide_function(tmp_path):
    code = "def f(a, b, c, d, e, f, g, h):\n    pass\nclass C:\n    def m(self, a, *, b, **kw):\n        pass\n"
    funcs = {n.name: n for n in ast.walk(ast.parse(code)) if isinstance(n, ast.FunctionDef)}
    assert _parameter_count(funcs["f"]) == 8 and _parameter_count(funcs["m"]) == 3


def test_a_new_limit_is_one_class():
    """The step knows no concrete limit: the controller and the kinematic stages name none of
    the limit classes; every kind the Python has, the compiled core has (when it is built)."""
    from swmr.core import limits

    kinds = set(limits.Limit.KINDS)
    assert {"steer_jerk", "steer_range", "drive", "grip", "steer_rate_cap"} <= kinds
    names = {cls.__name__ for cls in limits.Limit.KINDS.values()}
    for module in ("controller.py", "wedges.py", "projective.py", "icr.py", "kinematics.py"):
        text = (CORE / module).read_text()
        assert not [n for n in names if n in text], (module, [n for n in names if n in text])


@pytest.mark.skipif(swmr.core.native.disabled_at_install(),
                    reason="swmr was installed with SWMR_NATIVE=OFF: no compiled core")
def test_the_compiled_core_has_every_limit_kind():
    """Every kind the Python has, the compiled core registers (a core that fails to import
    fails here, not skips)."""
    from swmr.core import limits

    assert set(limits.Limit.KINDS) == set(swmr.core.native.load().LIMIT_KINDS)
