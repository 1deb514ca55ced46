"""The documentation: the site builds with warnings as errors, the README stays short, no
page speaks of issue numbers, and every relative link points to a file that exists."""

from __future__ import annotations

import dataclasses
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

import swmr

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
README = ROOT / "README.md"
# Figures written by scripts (benchmarks/run.py --write-docs, benchmarks/memory.py --write-docs,
# tools/time_quickstart.py), included by the pages rather than built as pages.
MEASURED_DIR = DOCS / "concepts" / "_measured"
MEASURED = sorted(MEASURED_DIR.glob("*.md"))
PAGES = sorted(p for p in DOCS.rglob("*.md") if "_build" not in p.parts and MEASURED_DIR not in p.parents)
MARKDOWN = [README, ROOT / "CHANGELOG.md", *PAGES, *MEASURED]

# The public API: one page per namespace under reference/api/. The modules are internals, on one
# contributors' page, but for the private validation helpers, the command line (it has its own
# page) and the ROS 2 node's DDS types (documented by swmr.front.ros2node).
PUBLIC_PAGES = {"swmr": "swmr", "frc": "swmr.frc", "simulation": "swmr.simulation", "formats": "swmr.formats"}
INTERNALS = DOCS / "reference" / "internals.md"
UNDOCUMENTED = {"__init__", "_validate", "cli", "ros2msgs"}


def _require_sphinx() -> None:
    missing = [m for m in ("sphinx", "myst_parser", "furo") if importlib.util.find_spec(m) is None]
    if missing:
        pytest.fail(f"{', '.join(missing)} not installed: pip install \"swmr[docs]\" "
                    "(the test extra includes it)")


def test_the_site_builds_with_warnings_as_errors(tmp_path):
    _require_sphinx()
    out = tmp_path / "html"
    run = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
         "-d", str(tmp_path / "doctrees"), str(DOCS), str(out)],
        capture_output=True, text=True, timeout=300, cwd=ROOT,
    )
    assert run.returncode == 0, run.stderr[-4000:]
    assert "WARNING" not in run.stderr and "ERROR" not in run.stderr, run.stderr[-4000:]
    # Every page rendered, and the API reference holds the docstrings (autodoc ran).
    for page in PAGES:
        assert (out / page.relative_to(DOCS).with_suffix(".html")).is_file(), page
    api = (out / "reference" / "api" / "swmr.html").read_text()
    assert 'id="swmr.step"' in api and "One control period of the ICR controller" in api
    assert 'id="swmr.simulation.make_plant"' in (out / "reference" / "api" / "simulation.html").read_text()
    assert 'id="swmr.formats.load_params"' in (out / "reference" / "api" / "formats.html").read_text()
    internals = (out / "reference" / "internals.html").read_text()
    assert 'id="swmr.core.limits.steer_rate_bounds"' in internals
    # The parameter table is generated from the schema: every field, none left out.
    table = (out / "reference" / "parameters.html").read_text()
    assert "swmr-parameter-table" not in table
    for f in dataclasses.fields(swmr.ControllerParams):
        assert f'<span class="pre">{f.name}</span>' in table, f.name


def test_the_api_reference_is_the_public_namespaces():
    pages = {p.stem for p in (DOCS / "reference" / "api").glob("*.md")}
    assert pages == {"index", *PUBLIC_PAGES}, pages
    for name, module in PUBLIC_PAGES.items():
        text = (DOCS / "reference" / "api" / f"{name}.md").read_text()
        assert f".. automodule:: {module}\n" in text, name


def test_every_module_is_on_the_internals_page():
    """autodoc documents each module's own members under the path where they are defined."""
    text = INTERNALS.read_text()
    modules = {p.stem: p.parent.name for p in (ROOT / "src" / "swmr").glob("*/*.py")}
    for name, layer in modules.items():
        documented = f".. automodule:: swmr.{layer}.{name}\n" in text
        assert documented == (name not in UNDOCUMENTED), name


def test_readme_is_short_and_keeps_the_two_command_quick_start():
    lines = README.read_text().splitlines()
    assert len(lines) <= 220, f"README.md has {len(lines)} lines (at most 220: details go to docs/)"
    text = "\n".join(lines)
    block = re.search(r"## Quick start[^\n]*\n+```bash\n(.*?)\n```", text, re.S)
    assert block, "README.md: no Quick start section with a bash block"
    commands = block.group(1).splitlines()
    assert len(commands) == 2, commands
    assert "swmr benchmark" in commands[0] and 'pip install ".[plot]"' in commands[0]
    assert 'pip install ".[test]" -C cmake.define.SWMR_TEST_BINDINGS=ON && python -m pytest' in commands[1]
    ci = (ROOT / ".ci" / "run").read_text()
    assert commands[1].split("&& ", 1)[1] in ci, ".ci/run runs the README's test command"



# benchmarks/measured.py writes this line first: date, command, CPU, cores, RAM, load, versions.
_MACHINE_LINE = re.compile(
    r"\*Measured \d{4}-\d{2}-\d{2} \d{2}:\d{2} UTC by `python (benchmarks|tools)/\w+\.py[^`]*` on .+, "
    r"\d+ cores, \d+\.\d GiB RAM, load average \d+\.\d\d at the start; Python 3\.\d+\.\d+, swmr \S+\.\*")
_INCLUDE = re.compile(r"^```\{include\}\s+(\S+)\s*$", re.M)


def test_measured_files_name_their_machine_and_are_included():
    names = {p.name for p in MEASURED}
    assert {"speed.md", "memory.md", "quickstart.md"} <= names, sorted(names)
    included = {(page.parent / target).resolve() for page in PAGES
                for target in _INCLUDE.findall(page.read_text())}
    for path in MEASURED:
        first = path.read_text().splitlines()[0]
        assert _MACHINE_LINE.fullmatch(first), f"{path.name}: first line is not the machine line: {first}"
        assert path.resolve() in included, f"{path.name} is included by no page of docs/"
    assert not _MACHINE_LINE.fullmatch("*Measured 2026-12-16 18:00 UTC by `python run.py` on a machine.*")


_HAND_COPIED = re.compile(r"\d[\d.,]*\s*(µs|us|min|MB|GB)\b|\d-core")


@pytest.mark.parametrize("path", [README, DOCS / "install.md", DOCS / "concepts" / "performance.md"],
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_timings_come_from_the_measured_files(path):
    """The README and the pages on installing and performance quote no timing or memory figure
    of their own: those are in the measured files the scripts write."""
    text = _FENCE.sub("", path.read_text())
    hits = [line.strip() for line in text.splitlines() if _HAND_COPIED.search(line)]
    assert not hits, f"{path.relative_to(ROOT)}: figures not written by a script: {hits}"


_ISSUE = re.compile(r"\bissues?\s*#?\s*\d+|(?<![\w&/])#\d+\b", re.I)


@pytest.mark.parametrize("path", MARKDOWN, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_issue_numbers(path):
    hits = [f"{path.name}:{k}: {line.strip()}" for k, line in enumerate(path.read_text().splitlines(), 1)
            if _ISSUE.search(line)]
    assert not hits, "user documentation speaks of the library, not of its issues:\n" + "\n".join(hits)


_FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
_CODE = re.compile(r"`[^`\n]*`")
_LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def relative_links(path: Path) -> list[str]:
    """The link and image targets of a Markdown file that are paths (no scheme, not only an
    anchor), outside code."""
    text = _CODE.sub("", _FENCE.sub("", path.read_text()))
    targets = [m.group(1) for m in _LINK.finditer(text)]
    return [t for t in targets if not re.match(r"^[a-z][a-z0-9+.-]*:", t, re.I) and not t.startswith("#")]


def test_relative_links_are_found():
    page = DOCS / "howto" / "robot.md"
    links = relative_links(page)
    assert "../concepts/promises.md#validated-ranges" in links
    assert all("://" not in t for t in links)


@pytest.mark.parametrize("path", MARKDOWN, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_point_to_existing_files(path):
    broken = [t for t in relative_links(path) if not (path.parent / t.split("#")[0]).exists()]
    assert not broken, f"{path.relative_to(ROOT)}: links to missing files: {broken}"
