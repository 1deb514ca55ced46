"""The ``swmr`` command line: the parser, ``main`` and the exit codes; one module per command.
The only package that parses arguments."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys

from ... import __version__
from ...core.errors import MissingDependencyError, SwmrError
from . import animate, benchmark, compare, config, export_mjcf, replay, robot, ros2, simulate, sweep
from .common import EXIT_ERROR, EXIT_INTERRUPTED, EXIT_MISSING_EXTRA, EXIT_OK, EXIT_USAGE
from .outputs import Interrupted

__all__ = ["build_parser", "main", "run_command"]

# In the order of `swmr --help`.
COMMANDS = (benchmark, simulate, compare, config, replay, sweep, export_mjcf, animate, robot, ros2)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors: the message, then where the usage is."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see `{self.prog} --help`)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="swmr",
        description="Motion-discontinuity-robust ICR control of steerable wheeled mobile robots "
        "(Sorour et al., RA-L 2017).",
    )
    parser.add_argument("--version", action="version", version=f"swmr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def _describe_os_error(exc: OSError) -> str:
    where = " -> ".join(repr(str(f)) for f in (exc.filename, exc.filename2) if f is not None)
    return f"{where}: {exc.strerror or exc}" if where else str(exc.strerror or exc)


def run_command(args) -> int:
    """Run a parsed command; every failure becomes one line on stderr and an exit code:
    1 invalid input (or an operating-system error on a file), 3 a missing extra, 130 Ctrl-C."""
    try:
        return int(args.func(args))
    except MissingDependencyError as exc:
        hint = " (or pass --no-plots)" if exc.extra == "plot" and hasattr(args, "no_plots") else ""
        print(f"swmr: error: {exc}{hint}", file=sys.stderr)
        return EXIT_MISSING_EXTRA
    except SwmrError as exc:
        print(f"swmr: error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except BrokenPipeError:  # e.g. `swmr robot export mpo700 | head`
        with contextlib.suppress(OSError):  # no second error when Python flushes stdout at exit
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except (KeyboardInterrupt, Interrupted) as exc:
        note = f": {exc}" if isinstance(exc, Interrupted) else ""
        print(f"swmr: interrupted{note}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:  # a file that became unwritable mid-run, a full disk, ...
        print(f"swmr: error: {_describe_os_error(exc)}", file=sys.stderr)
        return EXIT_ERROR


def _parse(argv: list[str] | None) -> argparse.Namespace:
    """parse_args, with an unrecognised option reported by the command it was given to (its
    usage pointer, and the nearest option it has)."""
    import difflib

    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--ros-args" in argv:
        argv = ros2.apply_ros_args(parser, argv)
    args, extra = parser.parse_known_args(argv)
    if not extra:
        return args
    sub = parser
    for name in ("command", "robot_command"):
        chosen = getattr(args, name, None)
        actions = [a for a in sub._actions if isinstance(a, argparse._SubParsersAction)]
        if chosen is None or not actions or chosen not in actions[0].choices:
            break
        sub = actions[0].choices[chosen]
    message = f"unrecognized arguments: {' '.join(extra)}"
    options = [o for a in sub._actions for o in a.option_strings if o.startswith("--")]
    close = (difflib.get_close_matches(extra[0].split("=", 1)[0], options, n=1, cutoff=0.75)
             if extra[0].startswith("-") else [])
    if close:
        message += f" (did you mean {close[0]}?)"
    sub.error(message)
    raise AssertionError("unreachable")  # pragma: no cover - error() exits


def main(argv: list[str] | None = None) -> int:
    try:
        args = _parse(argv)
    except KeyboardInterrupt:
        print("swmr: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return run_command(args)

