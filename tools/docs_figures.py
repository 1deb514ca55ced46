"""Regenerate the documentation's figures (docs/img/) with the commands that make them.

    python tools/docs_figures.py            # all (~2 min on 2 cores; needs the plot, sim, frc extras)
    python tools/docs_figures.py --only compare_paper_robust.png

Each figure is the output of one `swmr` command, run into a temporary directory and copied to
docs/img/ under the documentation's name, or of a benchmark script (SCRIPTS).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from swmr.front.cli import main as swmr_main

ROOT = Path(__file__).resolve().parent.parent
IMG = ROOT / "docs" / "img"
BASELINES = ["paper", "robust", "wpilib", "cosine", "setpoint", "pathplanner"]

# docs/img name -> (swmr command, file it writes in --out)
FIGURES = {
    "benchmark_fig8_ideal.png": (["benchmark"], "fig8.png"),
    "benchmark_icr_path_ideal.png": (["benchmark"], "icr_path.png"),
    "compare_paper_robust.png": (["compare"], "compare.png"),
    "slip_all_controllers.png": (["compare", *BASELINES, "--plants", "ideal,lag"], "slip.png"),
    "slip_mujoco.png": (["compare", *BASELINES, "--plants", "mujoco", "--stress-steps", "2000"], "slip.png"),
}
# docs/img name -> the benchmark script's arguments that draw it there (only the figure's runs)
SCRIPTS = {
    "icr_flip_projective.png": ["benchmarks/straight.py", "--robots", "mpo700", "--dts", "usual",
                                "--plants", "ideal", "--scenarios", "flip", "--figure"],
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", action="append", choices=sorted([*FIGURES, *SCRIPTS]),
                    help="just this figure (repeatable)")
    a = ap.parse_args(argv)
    done: dict[tuple, Path] = {}
    with tempfile.TemporaryDirectory(prefix="swmr-figures-") as tmp:
        for name in a.only or [*FIGURES, *SCRIPTS]:
            if name in SCRIPTS:
                script = [sys.executable, str(ROOT / SCRIPTS[name][0]), *SCRIPTS[name][1:], str(IMG / name)]
                if subprocess.run(script, stdout=subprocess.DEVNULL).returncode != 0:
                    return 1
                print(f"docs/img/{name}  <-  python {' '.join(SCRIPTS[name])} docs/img/{name}")
                continue
            command, produced = FIGURES[name]
            key = tuple(command)
            if key not in done:
                out = Path(tmp) / str(len(done))
                rc = swmr_main([*command, "--quiet", "--out", str(out)])
                if rc != 0:
                    return rc
                done[key] = out
            shutil.copyfile(done[key] / produced, IMG / name)
            print(f"docs/img/{name}  <-  swmr {' '.join(command)}  ({produced})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
