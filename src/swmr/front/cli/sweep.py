"""`swmr sweep`: the tasks of a sweep spec, one row of metrics per run."""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

from ...core.errors import ConfigError
from .common import EXIT_OK, sensors_of
from .options import SENSORS_HELP
from .outputs import Interrupted, Progress, out_file, replacing

__all__ = ["add_parser", "cmd_sweep"]


def add_parser(sub) -> None:
    w = sub.add_parser("sweep", help="evaluate a grid / random sample of parameters x robots x scenarios",
                       description="Run the tasks of a sweep spec (TOML, see swmr.front.sweep) and write "
                       "one row of metrics per run to CSV or Parquet. Uses all local cores by "
                       "default, or an existing Dask cluster with --scheduler (extra swmr[sweep]).")
    w.add_argument("spec", metavar="SPEC.toml")
    w.add_argument("-o", "--output", default="sweep.csv", metavar="ROWS.csv|ROWS.parquet",
                   help="rows file (default: sweep.csv)")
    w.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes (default: all cores; 1 = sequential)")
    w.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask distributed scheduler")
    w.add_argument("--sensors", default=None, metavar="ideal|realistic|FILE.toml",
                   help="run every task with this sensor model instead of the spec's `sensors` "
                   "(default: the spec's, else ideal): " + SENSORS_HELP.split(": ", 1)[1])
    w.add_argument("--dry-run", action="store_true", help="print the number of tasks and exit")
    w.add_argument("--quiet", "-q", action="store_true", help="print nothing on success (no progress bar)")
    w.set_defaults(func=cmd_sweep)


def _check_scheduler(address: str) -> None:
    """Fail in seconds, not after Dask's 30 s connect timeout, when nothing listens there."""
    import socket
    from urllib.parse import urlsplit

    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    if parts.scheme != "tcp":
        return  # tls://, inproc://, ...: Dask's own checks
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host = port = None
    if not host or port is None:
        raise ConfigError(f"--scheduler {address!r}: expected tcp://HOST:PORT")
    try:
        socket.create_connection((host, port), timeout=5.0).close()
    except OSError as exc:
        raise ConfigError(
            f"--scheduler {address!r}: no Dask scheduler reachable there ({exc.strerror or exc}); "
            "start one with `dask scheduler` or drop --scheduler to use the local cores"
        ) from None


def cmd_sweep(args) -> int:
    from ..sweep import SweepInterrupted, expand, load_spec, run_sweep, worker_count, write_rows

    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers = {args.workers}: must be >= 1")
    from ..sweep import sensor_models

    if args.sensors is not None:
        sensors_of(args.sensors)  # a bad value fails first, with the --sensors message
    spec = load_spec(args.spec)
    if args.sensors is not None:
        spec["sensor_models"] = sensor_models([args.sensors], source="--sensors")
    tasks = expand(spec)  # every task checked: parameters and run size
    if args.dry_run:
        print(f"{len(tasks)} tasks")  # each checked by expand(): parameters and log size
        return EXIT_OK
    output = Path(args.output)
    if output.suffix not in (".csv", ".parquet"):
        raise ConfigError(f"--output {args.output!r}: suffix must be .csv or .parquet")
    from ...core.errors import require

    # Fail before hours of runs, not after them.
    if output.suffix == ".parquet":
        require("pyarrow.parquet", "sweep", "Writing Parquet")
    if args.scheduler:
        require("dask.distributed", "sweep", "Sweeps on a Dask cluster")
        _check_scheduler(args.scheduler)
    out_file(args.output, "--output")
    workers = None if args.scheduler else worker_count(args.workers, len(tasks))
    if args.workers is not None and workers is not None and workers < args.workers and not args.quiet:
        print(f"swmr: note: --workers {args.workers}: using {workers} ({len(tasks)} tasks, "
              f"{worker_count(None, 1 << 30)} cores)", file=sys.stderr)
    bar = Progress(args, "sweep")
    try:
        rows = run_sweep(tasks, workers=workers, scheduler=args.scheduler, progress=bar)
    except SweepInterrupted as exc:
        bar.close()
        done = [r for r in exc.rows if r is not None]
        if not done:
            raise Interrupted("no run had finished: nothing written") from None
        partial = output.with_name(f"{output.stem}.partial{output.suffix}")
        write_rows(done, partial)
        raise Interrupted(f"wrote the {len(done)} of {len(tasks)} runs done to {partial} "
                           "(column task: which ones)") from None
    finally:
        bar.close()
    try:
        with replacing(output) as tmp:
            write_rows(rows, tmp)
    except OSError as exc:  # the rows are not lost: saved where they can be
        fd, rescue = tempfile.mkstemp(prefix="swmr-sweep-", suffix=output.suffix)
        os.close(fd)
        write_rows(rows, rescue)
        raise ConfigError(f"--output {args.output!r}: cannot write it ({exc.strerror or exc}); "
                          f"the {len(rows)} rows are saved in {rescue}") from None
    if not args.quiet:
        print(f"{len(rows)} runs -> {args.output}")
    return EXIT_OK

