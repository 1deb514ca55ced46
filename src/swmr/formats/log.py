"""The log of a closed-loop run (:class:`SimLog`), its schema defined once (:data:`LOG_SCHEMA`),
and its size check. Knows nothing of the controller: it records its outputs.
"""

from __future__ import annotations

import csv
import json
import math
import zipfile
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.errors import ConfigError
from .bounds import LOG_BYTES_MAX, LOG_MEMBERS_MAX, check_wheel_count
from ..core.types import JointState, StepOutput

__all__ = [
    "check_log_size", "CSV_BLOCK_ROWS", "JUMP_MIN", "LOG_BYTES_MAX", "log_bytes_per_step", "LOG_SCHEMA",
    "LogField", "SimLog", "WHEELS",
]

# A segment of a run (or of a recorded twist stream) starts at each command jump; a smaller
# command change is not a jump [m/s, rad/s]. Read by the metrics (as swmr.simulation.metrics.JUMP_MIN).
JUMP_MIN = 0.01


# The log schema, defined once: every column group of a :class:`SimLog`, in file order, with
# its CSV column suffixes (``WHEELS``: one column per wheel, ``_1`` .. ``_N``; ``()``: a single
# column) and the value it records at each step, read from a :class:`_StepRecord`. The
# ``truth`` groups are recorded only when the plant has ``ground_truth()`` (e.g. MuJoCo): the
# chassis twist in the base frame and pose in the world at each measurement, and each wheel's
# contact slip [m/s].
WHEELS = "wheels"
_XYT = ("x", "y", "theta")
_XY = ("x", "y")


@dataclass(frozen=True, slots=True)
class LogField:
    """One column group of a log: its key, CSV column suffixes and where its value comes from."""

    key: str
    columns: tuple[str, ...] | str  # suffixes, WHEELS, or () for one column named `key`
    value: Callable[["_StepRecord"], object]
    role: str  # "input" (command, measurement fed to the controller), "output" (the
    #            controller's), "plant" (the simulation's: odometry pose, ground truth)
    truth: bool = False  # recorded only with a ground-truth plant
    integer: bool = False  # int64 (status bits) instead of float64

    def width(self, num_wheels: int) -> int:
        if self.columns == WHEELS:
            return num_wheels
        return len(self.columns) or 1


@dataclass(frozen=True, slots=True)
class _StepRecord:
    """What one row of a log is made of: the command, the controller's output, the measurement
    it was fed, the plant's ground truth at that measurement, the odometry pose after the step."""

    twist_des: Sequence[float]
    twist_acc_des: Sequence[float]
    out: StepOutput
    meas: JointState
    truth: dict | None
    pose_odom: tuple[float, float, float]


LOG_SCHEMA: tuple[LogField, ...] = (
    LogField("twist_des", _XYT, lambda r: r.twist_des, "input"),
    LogField("twist_acc_des", _XYT, lambda r: r.twist_acc_des, "input"),
    LogField("twist_ref", _XYT, lambda r: r.out.twist, "output"),
    LogField("twist_measured", _XYT, lambda r: r.out.twist_measured, "output"),
    LogField("icr_desired", _XY, lambda r: r.out.icr_desired, "output"),
    LogField("icr_current", _XY, lambda r: r.out.icr_current, "output"),
    LogField("icr_ref", _XY, lambda r: r.out.icr_ref, "output"),
    LogField("icr_next", _XY, lambda r: r.out.icr_next, "output"),
    LogField("pose_odom", _XYT, lambda r: r.pose_odom, "plant"),
    LogField("steer_angles_ref", WHEELS, lambda r: r.out.steer_angles, "output"),
    LogField("steer_rates_ref", WHEELS, lambda r: r.out.steer_rates, "output"),
    LogField("drive_rates_ref", WHEELS, lambda r: r.out.drive_rates, "output"),
    LogField("steer_angles_meas", WHEELS, lambda r: r.meas.steer_angles, "input"),
    LogField("steer_rates_meas", WHEELS, lambda r: r.meas.steer_rates, "input"),
    LogField("drive_rates_meas", WHEELS, lambda r: r.meas.drive_rates, "input"),
    LogField("status", (), lambda r: (r.out.status.value,), "output", integer=True),
    LogField("twist_true", _XYT, lambda r: r.truth["twist"], "plant", truth=True),
    LogField("pose_true", _XYT, lambda r: r.truth["pose"], "plant", truth=True),
    LogField("slip_lateral_true", WHEELS, lambda r: r.truth["slip_lateral"], "plant", truth=True),
    LogField("slip_longitudinal_true", WHEELS, lambda r: r.truth["slip_longitudinal"], "plant", truth=True),
)
_SCHEMA_BY_KEY = {f.key: f for f in LOG_SCHEMA}

# Largest log simulate() builds in memory by default [bytes]: 8 bytes per logged value. At
# 1 GiB that is 2.8 million steps of an N = 4 robot (19 h at t_s = 25 ms, 1.5 h at 2 ms); the
# CSV a CLI run also writes is about 2.5 x larger. Longer runs: pass max_log_bytes= or split.
LOG_BYTES_MAX = 1 << 30

# Rows of a CSV log formatted at a time by :meth:`SimLog.save` (~6.5 kB of text and Python
# strings per row of an N = 4 log: a block holds ~30 MB, whatever the length of the run).
CSV_BLOCK_ROWS = 5000


def log_bytes_per_step(num_wheels: int, truth: bool = False) -> int:
    """Memory of one logged step [bytes]: 8 per value of every :data:`LOG_SCHEMA` group
    (the truth groups only with a ground-truth plant)."""
    return 8 * sum(f.width(num_wheels) for f in LOG_SCHEMA if truth or not f.truth)


def _format_bytes(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if n < 1000 or unit == "PB":
            return f"{n:.3g} {unit}"
        n /= 1000
    return f"{n:.3g} PB"  # pragma: no cover


def check_log_size(
    num_wheels: int, dt: float, duration: float, *, truth: bool = False, max_log_bytes: float = LOG_BYTES_MAX
) -> int:
    """Number of steps round(duration / dt) of a run, after checking that its log fits in
    ``max_log_bytes``; else :class:`ConfigError` with the figure (steps x bytes per step)."""
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ConfigError(f"simulate: duration = {duration!r} s: must be a finite number > 0")
    per_step = log_bytes_per_step(num_wheels, truth)
    steps = duration / dt  # may be inf for absurd ratios: checked before int()
    if not steps * per_step <= max_log_bytes:
        raise ConfigError(
            f"simulate: duration = {duration!r} s at dt = {dt!r} s is {steps:.3g} steps x "
            f"{per_step} B per step = {_format_bytes(steps * per_step)} of log, above the limit of "
            f"{_format_bytes(max_log_bytes)} (valid: duration / dt <= {int(max_log_bytes // per_step)} "
            "steps; shorten the run or raise dt; in Python, simulate(..., max_log_bytes=) raises "
            "the limit)"
        )
    if round(steps) < 1:
        raise ConfigError(
            f"simulate: duration = {duration!r} s is shorter than one control period "
            f"(dt = {dt!r} s): valid range [{dt / 2:.6g}, {max_log_bytes // per_step * dt:.6g}] s"
        )
    return int(round(steps))


def _meta_to_json(meta: dict) -> dict:
    """Meta as strict JSON: a parameter without limit (inf) is written as null."""
    params = {k: (None if isinstance(v, float) and math.isinf(v) and v > 0 else v)
              for k, v in meta.get("params", {}).items()}
    return {**meta, "params": params} if "params" in meta else meta


def _meta_from_json(meta: dict) -> dict:
    if "params" not in meta:
        return meta
    params = {k: (math.inf if v is None else v) for k, v in meta["params"].items()}
    return {**meta, "params": params}


def _strict_dumps(obj, **kw) -> str:
    return json.dumps(obj, allow_nan=False, **kw)


def _check_npz(path: Path) -> None:
    """Before numpy reads a .npz: at most :data:`LOG_MEMBERS_MAX` members of at most
    :data:`LOG_BYTES_MAX` bytes together (their declared uncompressed sizes), each array's
    header declaring exactly the bytes its member holds (so no array larger than the file
    says is allocated) and no object dtype."""
    with zipfile.ZipFile(path) as zf:
        infos = zf.infolist()
        if len(infos) > LOG_MEMBERS_MAX:
            raise ConfigError(f"{path}: {len(infos)} members: a swmr log has at most {LOG_MEMBERS_MAX}")
        total = sum(i.file_size for i in infos)
        if total > LOG_BYTES_MAX:
            raise ConfigError(f"{path}: {total} bytes uncompressed: a swmr log read here has at most "
                              f"{LOG_BYTES_MAX} bytes")
        for info in infos:
            with zf.open(info) as fh:
                try:
                    version = np.lib.format.read_magic(fh)
                    read = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                            else np.lib.format.read_array_header_2_0)
                    shape, _, dtype = read(fh)
                except ValueError as exc:
                    raise ConfigError(f"{path}: member {info.filename!r} is not a numpy array: {exc}") from None
                header = fh.tell()
            if dtype.hasobject:
                raise ConfigError(f"{path}: member {info.filename!r} holds Python objects: not a swmr log")
            declared = dtype.itemsize * math.prod(shape)
            if declared != info.file_size - header:
                raise ConfigError(f"{path}: member {info.filename!r} declares {declared} bytes of data "
                                  f"{tuple(shape)} but holds {info.file_size - header}: a corrupt log")


@dataclass
class SimLog:
    """Time-major simulation log: every array has one row per control step.

    Row k holds the measurement fed to the controller at time ``t[k]`` (``*_meas``), the
    desired command at ``t[k]``, and the controller outputs of that step (``*_ref``,
    ``icr_*``, ``status``). ``pose_odom`` is the base pose in the world after the step,
    integrated (exact SE(2)) from the odometry of the plant's joints. The keys and CSV
    columns are :data:`LOG_SCHEMA`'s. The metadata is strict JSON (no ``Infinity``): a
    parameter without limit (``inf``) is written as ``null`` and read back as ``inf``.
    """

    t: np.ndarray
    data: dict[str, np.ndarray]
    meta: dict

    def __getitem__(self, key: str) -> np.ndarray:
        if key == "t":
            return self.t
        return self.data[key]

    @property
    def num_steps(self) -> int:
        return int(self.t.shape[0])

    def columns(self) -> list[tuple[str, np.ndarray]]:
        """Flat (column name, 1-D array) pairs, as in the CSV."""
        n = len(self.meta["model"]["hip_positions"])
        cols = [("t", self.t)]
        for key, arr in self.data.items():
            f = _SCHEMA_BY_KEY.get(key)
            if arr.ndim == 1:
                cols.append((key, arr))
            elif f is not None and f.columns == ():
                cols.append((key, arr[:, 0]))
            else:
                suffixes = [str(j + 1) for j in range(n)] if f is None or f.columns == WHEELS else f.columns
                cols.extend((f"{key}_{s}", arr[:, j]) for j, s in enumerate(suffixes))
        return cols

    def save(self, path: str | Path) -> Path:
        """Write ``.npz`` or ``.csv`` (chosen by the suffix); the metadata goes in the file
        (npz key ``meta``) or beside it (``<name>.meta.json``)."""
        path = Path(path)
        if path.suffix not in (".npz", ".csv"):
            raise ConfigError(f"log path {str(path)!r}: suffix must be .npz or .csv")
        path.parent.mkdir(parents=True, exist_ok=True)
        meta = _meta_to_json(self.meta)
        if path.suffix == ".npz":
            np.savez_compressed(path, t=self.t, meta=np.array(_strict_dumps(meta)), **self.data)
        else:
            cols = self.columns()
            with path.open("w", newline="") as fh:
                csv.writer(fh).writerow([c for c, _ in cols])
                # The values are numbers (no separator or quote to escape): joined directly, as
                # csv.writer would write them, ~3x faster on long logs. Written in blocks of
                # rows, so the text in memory does not grow with the length of the run.
                for a in range(0, self.num_steps, CSV_BLOCK_ROWS):
                    b = a + CSV_BLOCK_ROWS
                    columns = [list(map(repr, x[a:b].tolist())) for _, x in cols]
                    fh.write("".join(",".join(row) + "\r\n" for row in zip(*columns)))
            path.with_suffix(".meta.json").write_text(_strict_dumps(meta, indent=2))
        return path

    @classmethod
    def load(cls, path: str | Path) -> "SimLog":
        """Read a log written by :meth:`save` as ``.npz``."""
        path = Path(path)
        if path.is_dir():
            raise ConfigError(f"{str(path)!r} is a directory: give the log.npz written by benchmark/simulate in it")
        if path.suffix != ".npz":
            raise ConfigError(
                f"{str(path)!r}: a swmr log to read must be the .npz written by benchmark/simulate "
                f"(got a {path.suffix or 'suffix-less'} file; the .csv is for other tools)"
            )
        try:
            _check_npz(path)
            with np.load(path, allow_pickle=False) as z:
                meta = _meta_from_json(json.loads(str(z["meta"])))
                model = meta.get("model") if isinstance(meta, dict) else None
                if isinstance(model, dict) and isinstance(model.get("hip_positions"), list):
                    check_wheel_count(len(model["hip_positions"]), f"{path}: its robot model")
                data = {k: z[k] for k in z.files if k not in ("t", "meta")}
                return cls(t=z["t"], data=data, meta=meta)
        except FileNotFoundError:
            raise ConfigError(f"log file {str(path)!r} does not exist (write one with `swmr benchmark`)") from None
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, zlib.error) as exc:
            raise ConfigError(
                f"{path}: not a swmr log (the .npz written by benchmark/simulate), or a truncated "
                f"one: {type(exc).__name__}: {exc}"
            ) from None
