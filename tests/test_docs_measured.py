"""The documentation's figures stay those the code gives: the simulated tables are regenerated
and compared with the committed ones, the examples of a page run as written, and the pages whose
figures come from generated files quote none of their own."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from swmr.front.cli import main

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SCRIPT = ROOT / "tools" / "docs_measured.py"


def test_the_simulated_tables_are_those_the_code_gives():
    """tools/docs_measured.py --check: its tables (deterministic runs, ~20 s) match the files."""
    proc = subprocess.run([sys.executable, str(SCRIPT), "--check"], capture_output=True, text=True,
                          timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr


def test_the_check_finds_a_stale_table(tmp_path, monkeypatch):
    import importlib.util

    spec = importlib.util.spec_from_file_location("docs_measured", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    monkeypatch.setattr(sys, "path", list(sys.path))  # the script adds benchmarks/ to it
    spec.loader.exec_module(mod)
    stale = tmp_path / "t.md"
    stale.write_text("*Measured ...*\n\n<!-- written by `x` -->\n\n| a | 1 |\n")
    monkeypatch.setattr(mod, "ROOT", tmp_path)
    monkeypatch.setattr(mod, "FILES", {stale: (lambda: "| a | 2 |\n", None)})
    assert mod.main(["--check"]) == 1
    monkeypatch.setattr(mod, "FILES", {stale: (lambda: "| a | 1 |\n", None)})
    assert mod.main(["--check"]) == 0
    # A file checked by a part of it (a column): each regenerated cell must be the committed one.
    stale.write_text("*Measured ...*\n\n<!-- written by `x` -->\n\n| config | 1 ms | 25 ms |\n|---|---|---|\n"
                     "| paper | 9 | 3 |\n")
    part = "| config | 25 ms |\n|---|---|\n| paper | {} |\n"
    monkeypatch.setattr(mod, "FILES", {stale: (None, lambda: part.format(3))})
    assert mod.main(["--check"]) == 0
    monkeypatch.setattr(mod, "FILES", {stale: (None, lambda: part.format(4))})
    assert mod.main(["--check"]) == 1


def _sweep_specs():
    """The TOML sweep specs of the sweeps page and of swmr.sweep's docstring."""
    page = (DOCS / "howto" / "sweeps.md").read_text()
    specs = [("sweeps.md", s) for s in re.findall(r"```toml\n(.*?)```", page, re.S) if "[sweep]" in s]
    from swmr.front import sweep

    doc = sweep.__doc__.split("::\n\n", 1)[1].split("\n\n:func:")[0]
    specs.append(("swmr.sweep", "\n".join(line[4:] for line in doc.splitlines())))
    return specs


@pytest.mark.parametrize("where, spec", _sweep_specs(), ids=lambda x: x if len(x) < 30 else "")
def test_the_documented_sweep_specs_run_as_written(where, spec, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["robot", "export", "mpo700", "-o", "my_robot.toml"]) == 0  # the spec's robot file
    (tmp_path / "spec.toml").write_text(spec)
    assert main(["sweep", "spec.toml", "--dry-run"]) == 0, capsys.readouterr().err
    assert re.fullmatch(r"\d+ tasks\n", capsys.readouterr().out)


def test_the_tutorial_shows_what_swmr_benchmark_prints(tmp_path, capsys):
    page = (DOCS / "tutorial" / "first-run.md").read_text()
    shown = re.search(r"The command prints a summary:\n\n```text\n(.*?)```", page, re.S).group(1)
    assert main(["benchmark", "--no-plots", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    # The last line names the files and the directory: the tutorial's run makes the figures too.
    assert shown.splitlines()[:-1] == printed.splitlines()[:-1]
    assert shown.splitlines()[-1].startswith("wrote metrics.json, ")


# Sections whose figures are written by a script (tools/docs_measured.py, a benchmark's
# --write-docs) into an included file, and how each reaches that file (includes it, or links to
# the section that does): they quote no decimal number or percentage of their own (inputs such as
# 1e12 commands are allowed; code spans and fenced blocks are not read).
GENERATED_SECTIONS = [
    ("howto/compare.md", "## Paper and robust", "```{include} ../concepts/_measured/compare.md"),
    ("howto/compare.md", "## Baselines: what people run today, in the same harness",
     "```{include} ../concepts/_measured/baselines.md"),
    ("concepts/promises.md", "## Not promised", "(../howto/compare.md#paper-and-robust)"),
    ("concepts/robust.md", "## What it changes, measured", "(../howto/compare.md#paper-and-robust)"),
    ("tutorial/first-run.md", "## What the metrics say", "```{include} ../concepts/_measured/first_run.md"),
    ("howto/short-periods.md", "## The period table: `benchmarks/periods.py`",
     "```{include} ../concepts/_measured/periods_stress.md"),
    ("howto/short-periods.md", "## Why the paper's configuration is period-sensitive", "(the table above)"),
    ("howto/mujoco.md", "## Measured", "```{include} ../concepts/_measured/mujoco.md"),
    ("howto/sensors.md", "## What it changes", "```{include} ../concepts/_measured/sensors.md"),
    ("howto/near-straight.md", "## Check it on your robot: `benchmarks/straight.py`",
     "```{include} ../concepts/_measured/straight.md"),
    ("howto/ros2.md", "## Latency", "```{include} ../concepts/_measured/ros2_latency.md"),
    # Sections whose measurements are the bounds a test asserts: they name the test.
    ("howto/ros2.md", "## What holds live", "`tests/test_ros2_loopback.py`"),
    ("howto/ros2.md", "## Beside a ROS 2 system with ros2_control", "`tests/test_ros2_loopback.py`"),
]
_FIGURE = re.compile(r"\d\.\d|\d\s?%")
_FENCE = re.compile(r"^```.*?^```", re.S | re.M)
_CODE = re.compile(r"`[^`\n]*`")  # options and commands: inputs


@pytest.mark.parametrize("page, heading, source", GENERATED_SECTIONS, ids=lambda x: x if x.endswith(".md") else "")
def test_pages_with_generated_tables_quote_no_figure_of_their_own(page, heading, source):
    text = (DOCS / page).read_text()
    section = text.split(heading + "\n", 1)[1].split("\n## ", 1)[0]
    assert source in " ".join(section.split()), f"{page} {heading}: the section does not reach its generated table"
    hits = [line for line in _CODE.sub("", _FENCE.sub("", section)).splitlines() if _FIGURE.search(line)]
    assert not hits, f"{page} {heading}: figures not written by tools/docs_measured.py: {hits}"
