"""Regenerate the README's figures (docs/img/) with the CLI commands that make them.

    python tools/docs_figures.py            # all (~2 min on 2 cores; needs the plot, sim, frc extras)
    python tools/docs_figures.py --only compare_paper_robust.png

Each figure is the output of one `swmr` command, run into a temporary directory and copied to
docs/img/ under the README's name.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

from swmr.cli import main as swmr_main

IMG = Path(__file__).resolve().parent.parent / "docs" / "img"
BASELINES = ["paper", "robust", "wpilib", "cosine", "setpoint", "pathplanner"]

# README name -> (swmr command, file it writes in --out)
FIGURES = {
    "benchmark_fig8_ideal.png": (["benchmark"], "fig8.png"),
    "benchmark_icr_path_ideal.png": (["benchmark"], "icr_path.png"),
    "compare_paper_robust.png": (["compare"], "compare.png"),
    "slip_all_controllers.png": (["compare", *BASELINES, "--plants", "ideal,lag"], "slip.png"),
    "slip_mujoco.png": (["compare", *BASELINES, "--plants", "mujoco", "--stress-steps", "2000"], "slip.png"),
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", action="append", choices=sorted(FIGURES), help="just this figure (repeatable)")
    a = ap.parse_args(argv)
    done: dict[tuple, Path] = {}
    with tempfile.TemporaryDirectory(prefix="swmr-figures-") as tmp:
        for name in a.only or FIGURES:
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
