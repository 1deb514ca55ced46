"""Time the README's two quick-start commands as a new user runs them.

    python tools/time_quickstart.py [--out docs/concepts/_measured/quickstart.md] [--keep]

Copies the repository's tracked files (``git ls-files``, as a clone would have them, with
their working-tree contents) to a temporary directory, runs the two commands of the README's
Quick start block there with bash, exactly as written (a fresh ``.venv``; pip uses whatever
index and cache the machine is configured with), and times every ``&&``-separated part.
Writes a Markdown table, headed by the machine line, to the output file (included by
docs/concepts/performance.md). A failing command stops the script (exit 1) and writes nothing.
Runs the whole test suite once: several minutes. On the very first run, when the repository has
no such file yet, the copy gets a one-line stand-in so that the documentation the test suite
builds has the page it includes.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import measured  # noqa: E402

# Each part runs in the same shell (so `. .venv/bin/activate` carries over) between two clock
# readings appended to the file $QUICKSTART_CLOCK.
_STEP = ('step() { local t0=$EPOCHREALTIME; eval "$1" || return $?; '
         'echo "$t0 $EPOCHREALTIME" >> "$QUICKSTART_CLOCK"; }\n')


def quickstart_commands(readme: Path = ROOT / "README.md") -> list[str]:
    """The commands of the README's Quick start bash block (tests/test_docs.py checks that
    there are two)."""
    block = re.search(r"## Quick start[^\n]*\n+```bash\n(.*?)\n```", readme.read_text(), re.S)
    if not block:
        raise SystemExit(f"{readme}: no Quick start section with a bash block")
    return [c for c in block.group(1).splitlines() if c.strip()]


def copy_tracked(dest: Path) -> None:
    files = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z"], capture_output=True, check=True,
                           text=True).stdout.split("\0")
    for name in filter(None, files):
        src = ROOT / name
        if src.is_file():  # a tracked file deleted in the working tree is not copied
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)


def run_command(command: str, cwd: Path, env: dict) -> tuple[list[tuple[str, float]], str]:
    """Run one README command in bash, part by part; returns each part's wall time [s] and
    the output's last lines."""
    parts = [p.strip() for p in command.split(" && ")]
    script = "set -o pipefail\n" + _STEP + "".join(f"step {_quote(p)} || exit $?\n" for p in parts)
    with tempfile.TemporaryDirectory() as tmp, tempfile.TemporaryFile("w+") as log:
        clock = Path(tmp) / "clock"
        clock.touch()
        proc = subprocess.run(["bash", "-c", script], cwd=cwd, env={**env, "QUICKSTART_CLOCK": str(clock)},
                              stdout=log, stderr=subprocess.STDOUT)
        log.seek(0)
        tail = log.read()[-4000:]
        stamps = [tuple(map(float, line.split())) for line in clock.read_text().splitlines()]
    if proc.returncode != 0:
        raise SystemExit(f"`{command}` failed (exit {proc.returncode}) at part {len(stamps) + 1}:\n{tail}")
    return [(p, t1 - t0) for p, (t0, t1) in zip(parts, stamps)], tail


def _quote(s: str) -> str:
    return "'" + s.replace("'", "'\\''") + "'"


def _duration(seconds: float) -> str:
    if seconds < 60:
        return f"{seconds:.1f} s"
    return f"{int(seconds // 60)} min {seconds % 60:02.0f} s"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(measured.MEASURED / "quickstart.md"),
                    help="Markdown file to write (default: docs/concepts/_measured/quickstart.md)")
    ap.add_argument("--keep", action="store_true", help="keep the temporary copy and print its path")
    a = ap.parse_args(argv)
    machine = measured.Machine()
    commands = quickstart_commands()
    tmp = Path(tempfile.mkdtemp(prefix="swmr-quickstart-"))
    try:
        repo = tmp / "swmr"
        copy_tracked(repo)
        out = Path(a.out).resolve()
        if out.is_relative_to(ROOT) and not (repo / out.relative_to(ROOT)).exists():
            measured.write(repo / out.relative_to(ROOT), machine, measured.command_line(__file__),
                           "Not measured yet.")
        # A new user's shell: no virtual environment active, no swmr variables.
        env = {k: v for k, v in os.environ.items() if k != "VIRTUAL_ENV" and not k.startswith(("SWMR_", "PYTHON"))}
        venv_bin = os.environ.get("VIRTUAL_ENV")
        if venv_bin:
            env["PATH"] = os.pathsep.join(p for p in env.get("PATH", "").split(os.pathsep)
                                          if not p.startswith(venv_bin))
        rows, summary = [], ""
        for k, command in enumerate(commands, 1):
            print(f"[{k}/{len(commands)}] {command}", file=sys.stderr, flush=True)
            t0 = time.perf_counter()
            parts, tail = run_command(command, repo, env)
            rows.append((k, command, time.perf_counter() - t0, parts))
            found = re.findall(r"^=+ (.* in [\d.]+s.*) =+$", tail, re.M)
            if found:
                summary = found[-1]
            print(f"      {_duration(rows[-1][2])}", file=sys.stderr, flush=True)
        python = subprocess.run([str(repo / ".venv" / "bin" / "python"), "-c",
                                 "import platform, swmr; print(platform.python_version(), swmr.__version__)"],
                                capture_output=True, text=True, check=True).stdout.split()
    finally:
        if a.keep:
            print(f"kept {tmp}", file=sys.stderr)
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    machine.python, machine.swmr = python
    lines = ["The README's quick start, run in a copy of the repository's files with a fresh `.venv` "
             "(pip's cache as this machine had it), each `&&`-separated part timed:", "",
             "| command | part | time |", "|---|---|---|"]
    for k, _, total, parts in rows:
        for j, (part, seconds) in enumerate(parts):
            lines.append(f"| {k if j == 0 else ''} | `{part}` | {_duration(seconds)} |")
        lines.append(f"| | **command {k} in all** | **{_duration(total)}** |")
    if summary:
        lines += ["", f"pytest: {summary}."]
    path = measured.write(Path(a.out), machine, measured.command_line(__file__), "\n".join(lines))
    print(f"wrote {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
