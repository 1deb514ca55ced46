"""`swmr animate`: a top-view GIF of a log."""

from __future__ import annotations

import math
from pathlib import Path

from ...core.errors import ConfigError
from ...simulation.sim import SimLog
from .common import EXIT_OK
from .options import bounded
from .outputs import Progress, out_file, replacing

__all__ = ["ANIMATE_BYTES_MAX", "ANIMATE_DPI", "ANIMATE_FPS", "ANIMATE_FRAMES_MAX", "ANIMATE_SPEED", "add_parser",
           "cmd_animate"]


# Bounds of `swmr animate`'s options: a GIF's frame delay is counted in 1/100 s (browsers show
# delays below 2/100 s as 10/100 s), and the figure is 7 in x dpi square.
ANIMATE_FPS = (0.1, 50.0)  # [frames/s]
ANIMATE_DPI = (20.0, 300.0)  # [dots per inch] -> 140-2100 px
ANIMATE_SPEED = (0.01, 1000.0)  # [x real time]
ANIMATE_FRAMES_MAX = 20_000
ANIMATE_BYTES_MAX = 2 << 30  # frames x pixels [B] held by Pillow until the GIF is written


def add_parser(sub) -> None:
    a = sub.add_parser("animate", help="top-view GIF of a log (robot, wheels, ICRs, singular zones)",
                       description="Render a log written by benchmark/simulate (log.npz) as a "
                       "top-view GIF: the robot and its wheels, ICR* and ICR_curr, the hips' "
                       "singular zones. Needs matplotlib and Pillow (extra swmr[sim] or [plot] + pillow).")
    a.add_argument("log", metavar="LOG.npz")
    a.add_argument("-o", "--output", default="animation.gif", metavar="FILE.gif",
                   help="GIF to write (default: animation.gif)")
    a.add_argument("--fps", type=bounded(*ANIMATE_FPS, "frames per second"), default=20.0,
                   help=f"frames per second, in [{ANIMATE_FPS[0]:g}, {ANIMATE_FPS[1]:g}] (default: 20)")
    a.add_argument("--speed", type=bounded(*ANIMATE_SPEED, "x real time"), default=1.0,
                   help=f"playback speed, x real time, in [{ANIMATE_SPEED[0]:g}, {ANIMATE_SPEED[1]:g}] "
                   "(default: 1)")
    a.add_argument("--start", type=bounded(0.0, 1e9, "s"), default=0.0, metavar="S",
                   help="first time [s] (default: 0)")
    a.add_argument("--end", type=bounded(0.0, 1e9, "s"), default=None, metavar="S",
                   help="last time [s] (default: end)")
    a.add_argument("--dpi", type=bounded(*ANIMATE_DPI, "dots per inch"), default=100.0,
                   help=f"resolution: the GIF is 7 in x DPI pixels square, DPI in [{ANIMATE_DPI[0]:g}, "
                   f"{ANIMATE_DPI[1]:g}] (default: 100, 700 px)")
    a.add_argument("--quiet", "-q", action="store_true", help="print nothing on success (no progress bar)")
    a.set_defaults(func=cmd_animate)


def cmd_animate(args) -> int:
    from ..plots import animate, ensure_available, frame_indices

    path = Path(args.log)
    if not path.exists():
        raise ConfigError(f"log file {str(path)!r} does not exist (write one with `swmr benchmark`)")
    if Path(args.output).suffix.lower() != ".gif":
        raise ConfigError(f"-o {args.output!r}: the animation is a GIF: give a .gif file name")
    target = out_file(args.output, "-o")
    ensure_available()
    log = SimLog.load(path)  # ConfigError naming the file if it is not a swmr .npz log
    dt = float(log.meta["params"]["dt"])
    t_end = float(log.t[-1]) if log.num_steps else 0.0
    end = t_end if args.end is None else min(args.end, t_end)
    if not (math.isfinite(args.start) and 0.0 <= args.start < end):
        raise ConfigError(f"--start {args.start:g} / --end {end:g}: need 0 <= start < end "
                          f"(the log runs from 0 to {t_end:.3f} s)")
    frames = len(frame_indices(log.num_steps, dt, fps=args.fps, speed=args.speed, start=args.start, end=end))
    pixels = round(7 * args.dpi) ** 2
    if frames > ANIMATE_FRAMES_MAX or frames * pixels > ANIMATE_BYTES_MAX:
        raise ConfigError(
            f"animate: {end - args.start:g} s at --fps {args.fps:g} x --speed {args.speed:g} is {frames} "
            f"frames of {round(7 * args.dpi)} px square ({frames * pixels / 1e9:.3g} GB held until the GIF is "
            f"written); the limit is {ANIMATE_FRAMES_MAX} frames and {ANIMATE_BYTES_MAX / 1e9:.3g} GB: lower "
            "--fps or --dpi, raise --speed, or animate a part with --start/--end")
    bar = Progress(args, "animate", unit="frame")
    try:
        with replacing(target) as tmp:
            animate(log, tmp, fps=args.fps, speed=args.speed, start=args.start, end=args.end,
                    dpi=args.dpi, progress=bar)
    finally:
        bar.close()
    if not args.quiet:
        print(f"wrote {target} ({frames} frames)")
    return EXIT_OK

