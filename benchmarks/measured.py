"""Measured figures for the documentation: the files under docs/concepts/_measured/.

Every such file is written by a script (``benchmarks/run.py --write-docs``,
``benchmarks/memory.py --write-docs``, ``benchmarks/ros2_latency.py --write-docs``,
``benchmarks/frc_speed.py [--callgrind] --write-docs``, ``tools/time_quickstart.py``,
``tools/docs_measured.py --write-docs`` for the simulated tables) and starts with one line
naming the date, the exact command and the machine it ran on (CPU model, number of cores, RAM,
load average when the script started, Python and swmr versions); the documentation pages
include these files instead of copying their numbers.
"""

from __future__ import annotations

import datetime
import os
import platform
import shlex
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MEASURED = ROOT / "docs" / "concepts" / "_measured"
# The first line of every measured file starts with this (tests/test_docs.py checks it).
PREFIX = "*Measured "


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return " ".join(line.split(":", 1)[1].split())
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown CPU"


def ram_gib() -> float | None:
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemTotal:"):
                    return int(line.split()[1]) * 1024 / 2**30
    except OSError:
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    except (ValueError, OSError, AttributeError):
        return None


def swmr_version() -> str:
    try:
        import swmr

        return swmr.__version__
    except ImportError:
        return "not installed"


class Machine:
    """The machine and the moment a measurement starts at: create it before measuring."""

    def __init__(self, python: str | None = None, swmr: str | None = None) -> None:
        self.when = datetime.datetime.now(datetime.timezone.utc)
        self.load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
        self.python = python or platform.python_version()
        self.swmr = swmr or swmr_version()

    def line(self, command: str) -> str:
        """One Markdown line: date, command, CPU, cores, RAM, load average, versions."""
        ram = ram_gib()
        parts = [cpu_model(), f"{os.cpu_count()} cores"]
        if ram is not None:
            parts.append(f"{ram:.1f} GiB RAM")
        if self.load is not None:
            parts.append(f"load average {self.load:.2f} at the start")
        return (f"{PREFIX}{self.when:%Y-%m-%d %H:%M} UTC by `{command}` on {', '.join(parts)}; "
                f"Python {self.python}, swmr {self.swmr}.*")


def command_line(script: str) -> str:
    """The command that is running, as a user types it from the repository's root."""
    path = Path(script).resolve()
    try:
        shown = path.relative_to(ROOT)
    except ValueError:
        shown = path
    return " ".join(["python", str(shown), *(shlex.quote(a) for a in sys.argv[1:])])


def write(path: Path, machine: Machine, command: str, body: str) -> Path:
    """Write ``body`` (Markdown) to ``path`` under its machine line."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = (machine.line(command) + "\n\n"
            f"<!-- written by `{command}`: run it again rather than editing this file -->\n\n"
            + body.rstrip("\n") + "\n")
    path.write_text(text)
    return path
