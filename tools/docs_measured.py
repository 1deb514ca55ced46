"""Write the documentation's simulated figures: the tables the pages include rather than copy.

    python tools/docs_measured.py --write-docs     # ~15 s: rewrite the files below
    python tools/docs_measured.py --check          # exit 1 if a committed file is stale

Simulated figures are deterministic (the same on every machine), so tests/test_docs_measured.py
runs ``--check`` in CI: a change of the controller that moves a figure fails it until this script
is run again. Each file starts with the machine line of benchmarks/measured.py, as the timing
files do; ``--check`` compares what follows the ``<!-- written by ... -->`` line.

* docs/concepts/_measured/compare.md (docs/howto/compare.md, docs/concepts/promises.md): paper
  and robust side by side, ``swmr compare`` with its defaults (MPO-700, t_s = 25 ms, the ideal
  and lag plants, the benchmark and a 10,000-step stress run, seed 0).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

import measured  # noqa: E402  (benchmarks/measured.py: the machine line)

from swmr.core.robots import mpo700  # noqa: E402
from swmr.front.compare import compare, preset  # noqa: E402

COMPARE_MD = measured.MEASURED / "compare.md"
PLANTS = ("ideal", "lag")
CONFIGS = ("paper", "robust")
STRESS_STEPS = 10_000  # `swmr compare --stress-steps` default


def _g(x: float) -> str:
    """Two significant digits, exponent without '+' and leading zeros (1.1e13, 2.6e-7)."""
    if x == 0:
        return "0"
    text = f"{x:.2g}"
    if "e" in text:
        mantissa, exp = text.split("e")
        return f"{mantissa}e{int(exp)}"
    return text


def compare_table() -> str:
    """`swmr compare`'s defaults as the Markdown table of docs/howto/compare.md."""
    model = mpo700()
    rows = compare(model, {c: preset(c) for c in CONFIGS}, plants=list(PLANTS), stress_steps=STRESS_STEPS, seed=0)
    cell = {(r["config"], r["scenario"], r["plant"]): r for r in rows}
    columns = [(c, p) for c in CONFIGS for p in PLANTS]

    def both(c, p, key):
        return cell[c, "benchmark", p][key] + cell[c, "stress", p][key]

    def settle(c, p):
        r = cell[c, "benchmark", p]
        text = f"{r['settle_time_sum']:.2f}" + (f" ({r['unsettled_segments']} never)" if r["unsettled_segments"] else "")
        if c != "paper":
            change = r["settle_time_sum"] / cell["paper", "benchmark", p]["settle_time_sum"] - 1
            text = f"**{text}** ({change * 100:+.0f} %)".replace("-", "−")
        return text

    def chatter(c, p):
        x = cell[c, "benchmark", p]["steer_chatter_windows"]
        ratio = x / cell["paper", "benchmark", p]["steer_chatter_windows"]
        return f"{x:.1f}" + ("" if c == "paper" else f" ({ratio:.2f}×)")

    metrics = [
        ("steer rate / accel violations, benchmark + stress",
         lambda c, p: f"{both(c, p, 'steer_rate_violations')} / {both(c, p, 'steer_accel_violations')}"),
        (f"steer jerk violations (limit {model.steer_jerk_max:g} rad/s³, not enforced by paper), bench / stress",
         lambda c, p: f"{cell[c, 'benchmark', p]['steer_jerk_violations']} / "
                      f"{cell[c, 'stress', p]['steer_jerk_violations']}"),
        ("drive rate / accel violations, stress (not enforced by paper)",
         lambda c, p: f"{cell[c, 'stress', p]['drive_rate_violations']} / {cell[c, 'stress', p]['drive_accel_violations']}"),
        ("NaN/inf outputs, benchmark + stress", lambda c, p: f"{both(c, p, 'nan_count')}"),
        (f"max drive command, stress [rad/s] (limit {model.drive_rate_max:g})",
         lambda c, p: _g(cell[c, "stress", p]["drive_rate_abs_max"])),
        ("settling-time sum over the 13 jump segments [s] (never = segment length)", settle),
        ("pure translation end error [m/s]",
         lambda c, p: f"{cell[c, 'benchmark', p]['translation_end_error']:.4f}"),
        ("steer chatter Σ\\|Δβ̇\\| in 6–8 s and 10–28 s [rad/s]", chatter),
        ("stress: share of steps frozen / QP relaxed",
         lambda c, p: f"{_g(cell[c, 'stress', p]['frozen_fraction'])} / {_g(cell[c, 'stress', p]['relaxed_fraction'])}"),
        ("max no-skid residual, benchmark [m/s]", lambda c, p: _g(cell[c, "benchmark", p]["no_skid_residual_max"])),
        ("max no-skid residual, stress [m/s]", lambda c, p: _g(cell[c, "stress", p]["no_skid_residual_max"])),
    ]
    lines = [f"MPO-700, t_s = 25 ms, `swmr compare` (the benchmark and a {STRESS_STEPS:,}-step stress run, "
             "seed 0):", "",
             "| metric | " + " | ".join(f"{c} {p}" for c, p in columns) + " |",
             "|---|" + "---|" * len(columns)]
    lines += [f"| {name} | " + " | ".join(f(c, p) for c, p in columns) + " |" for name, f in metrics]
    return "\n".join(lines) + "\n"


# file -> function writing its body
FILES = {COMPARE_MD: compare_table}


def body_of(text: str) -> str:
    """What follows the ``<!-- written by ... -->`` line of a measured file."""
    return text.split("-->\n", 1)[1].strip("\n") if "-->\n" in text else text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write-docs", action="store_true", help="rewrite the files")
    mode.add_argument("--check", action="store_true", help="exit 1 if a committed file differs from this run")
    args = ap.parse_args(argv)
    stale = []
    for path, make in FILES.items():
        machine = measured.Machine()
        body = make()
        if args.write_docs:
            measured.write(path, machine, "python tools/docs_measured.py --write-docs", body)
            print(f"wrote {path.relative_to(ROOT)}")
        elif not path.exists() or body_of(path.read_text()) != body.strip("\n"):
            stale.append(str(path.relative_to(ROOT)))
    if stale:
        print(f"stale: {', '.join(stale)}: run `python tools/docs_measured.py --write-docs`", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
