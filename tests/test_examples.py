import pathlib
import subprocess
import sys

EXAMPLES = sorted((pathlib.Path(__file__).parent.parent / "examples").glob("*.py"))


def test_there_are_examples():
    assert EXAMPLES


def test_every_example_runs():
    for path in EXAMPLES:
        out = subprocess.run([sys.executable, str(path)], capture_output=True, text=True, timeout=120)
        assert out.returncode == 0, (path.name, out.stderr)
        assert out.stdout.strip()
