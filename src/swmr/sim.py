"""Closed-loop simulation of a controller against a joint-level plant.

A plant implements :class:`Plant`: ``reset(model, steer_angles) -> JointState`` and
``step(steer_rates, drive_rates, dt) -> JointState`` (the measured state after applying the
commands for ``dt`` seconds). :func:`simulate` returns a time-major :class:`SimLog`.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from .controller import Controller
from .params import ControllerParams
from .types import JointState, Status
from .errors import ConfigError
from .geometry import integrate_pose_se2
from .kinematics import odometry
from .model import RobotModel


class Plant(Protocol):
    """Joint-level robot: takes steer/drive rate commands, returns measured joints."""

    def reset(self, model: RobotModel, steer_angles: Sequence[float]) -> JointState: ...

    def step(
        self, steer_rates: Sequence[float], drive_rates: Sequence[float], dt: float
    ) -> JointState: ...


class IdealPlant:
    """Joints follow the commands exactly: beta += dt beta_dot_cmd, rates = commands."""

    name = "ideal"

    def reset(self, model: RobotModel, steer_angles: Sequence[float]) -> JointState:
        self._angles = [float(b) for b in steer_angles]
        n = len(self._angles)
        return JointState(tuple(self._angles), (0.0,) * n, (0.0,) * n)

    def step(self, steer_rates, drive_rates, dt):
        self._angles = [b + dt * r for b, r in zip(self._angles, steer_rates)]
        return JointState(tuple(self._angles), tuple(steer_rates), tuple(drive_rates))

    def describe(self) -> dict:
        return {"plant": "ideal"}


class SteerLagPlant:
    """Steer joints follow their rate commands through a first-order lag of time constant tau.

    beta_ddot = (beta_dot_cmd - beta_dot) / tau, integrated exactly over each period with the
    command held; drive joints follow their commands exactly.
    """

    name = "lag"

    def __init__(self, time_constant: float = 0.05) -> None:
        if not (isinstance(time_constant, (int, float)) and math.isfinite(time_constant)) or time_constant <= 0:
            raise ConfigError(
                f"SteerLagPlant.time_constant = {time_constant!r}: must be > 0 s (valid range: (0, inf))"
            )
        self.time_constant = float(time_constant)

    def reset(self, model: RobotModel, steer_angles: Sequence[float]) -> JointState:
        self._angles = [float(b) for b in steer_angles]
        self._rates = [0.0] * len(self._angles)
        n = len(self._angles)
        return JointState(tuple(self._angles), (0.0,) * n, (0.0,) * n)

    def step(self, steer_rates, drive_rates, dt):
        tau = self.time_constant
        e = math.exp(-dt / tau)
        new_a, new_r = [], []
        for b, r0, u in zip(self._angles, self._rates, steer_rates):
            new_a.append(b + u * dt + (r0 - u) * tau * (1.0 - e))
            new_r.append(u + (r0 - u) * e)
        self._angles, self._rates = new_a, new_r
        return JointState(tuple(new_a), tuple(new_r), tuple(drive_rates))

    def describe(self) -> dict:
        return {"plant": "lag", "time_constant": self.time_constant}


PLANTS = ("ideal", "lag", "mujoco")


def make_plant(name: str, lag_time_constant: float = 0.05) -> Plant:
    """Plant by name: ``"ideal"``, ``"lag"`` or ``"mujoco"`` (the ``sim`` extra)."""
    if name == "ideal":
        return IdealPlant()
    if name == "lag":
        return SteerLagPlant(lag_time_constant)
    if name == "mujoco":
        from .mjsim import MujocoPlant

        return MujocoPlant()
    raise ConfigError(f"plant = {name!r}: expected one of {', '.join(repr(p) for p in PLANTS)}")


# Columns of a log: name -> width (N means one column per wheel).
_VEC_FIELDS = {
    "twist_des": 3,
    "twist_acc_des": 3,
    "twist_ref": 3,
    "twist_measured": 3,
    "icr_desired": 2,
    "icr_current": 2,
    "icr_ref": 2,
    "icr_next": 2,
    "pose_odom": 3,
    "twist_true": 3,
    "pose_true": 3,
}
_WHEEL_FIELDS = (
    "steer_angles_ref",
    "steer_rates_ref",
    "drive_rates_ref",
    "steer_angles_meas",
    "steer_rates_meas",
    "drive_rates_meas",
    "slip_lateral_true",
    "slip_longitudinal_true",
)


# Recorded when the plant has ground_truth() (e.g. MuJoCo): the chassis twist in the base
# frame and pose in the world at each measurement, and each wheel's contact slip [m/s].
_TRUTH_FIELDS = ("twist_true", "pose_true", "slip_lateral_true", "slip_longitudinal_true")


@dataclass
class SimLog:
    """Time-major simulation log: every array has one row per control step.

    Row k holds the measurement fed to the controller at time ``t[k]`` (``*_meas``), the
    desired command at ``t[k]``, and the controller outputs of that step (``*_ref``,
    ``icr_*``, ``status``). ``pose_odom`` is the base pose in the world after the step,
    integrated (exact SE(2)) from the odometry of the plant's joints.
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
        n = self.meta["model"]["hip_positions"].__len__()
        names = {3: ("x", "y", "theta"), 2: ("x", "y")}
        cols = [("t", self.t)]
        for key, arr in self.data.items():
            if arr.ndim == 1:
                cols.append((key, arr))
            elif key in _VEC_FIELDS:
                w = _VEC_FIELDS[key]
                for j in range(w):
                    cols.append((f"{key}_{names[w][j]}", arr[:, j]))
            else:
                for j in range(n):
                    cols.append((f"{key}_{j + 1}", arr[:, j]))
        return cols

    def save(self, path: str | Path) -> Path:
        """Write ``.npz`` or ``.csv`` (chosen by the suffix); the metadata goes in the file
        (npz key ``meta``) or beside it (``<name>.meta.json``)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.suffix == ".npz":
            np.savez_compressed(path, t=self.t, meta=np.array(json.dumps(self.meta)), **self.data)
        elif path.suffix == ".csv":
            cols = self.columns()
            with path.open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow([c for c, _ in cols])
                for row in zip(*(a.tolist() for _, a in cols)):
                    w.writerow([repr(v) for v in row])
            path.with_suffix(".meta.json").write_text(json.dumps(self.meta, indent=2))
        else:
            raise ConfigError(f"log path {str(path)!r}: suffix must be .npz or .csv")
        return path

    @classmethod
    def load(cls, path: str | Path) -> "SimLog":
        """Read a log written by :meth:`save` as ``.npz``."""
        with np.load(Path(path), allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            data = {k: z[k] for k in z.files if k not in ("t", "meta")}
            return cls(t=z["t"], data=data, meta=meta)


def simulate(
    model: RobotModel,
    trajectory: Callable[[float], tuple[Sequence[float], Sequence[float]]],
    *,
    params: ControllerParams | None = None,
    plant: Plant | str = "ideal",
    duration: float | None = None,
    initial_steer_angles: Sequence[float] | None = None,
    controller: Controller | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> SimLog:
    """Run ``controller`` (default: the paper's ICR controller) against ``plant`` in closed loop.

    Steps k = 0 .. K-1 at t_k = k dt, K = round(duration / dt); ``duration`` defaults to the
    trajectory's. Returns the time-major :class:`SimLog`. ``progress(k, K)`` is called
    every 100 steps and at the end (e.g. to drive a progress bar).
    """
    params = params or (controller.params if controller is not None else ControllerParams())
    if isinstance(plant, str):
        plant = make_plant(plant)
    if duration is None:
        duration = getattr(trajectory, "duration", None)
        if duration is None:
            raise ConfigError("simulate: give duration= (the trajectory has no .duration)")
    dt = params.dt
    if not (math.isfinite(duration) and duration > 0):
        raise ConfigError(f"simulate: duration = {duration!r} s must be > 0")
    steps = int(round(duration / dt))
    ctrl = controller or Controller(model, params)
    n = model.num_wheels
    betas0 = tuple(initial_steer_angles) if initial_steer_angles is not None else (0.0,) * n
    ctrl.reset(betas0)
    meas = plant.reset(model, betas0)
    truth = getattr(plant, "ground_truth", None)
    extra = _TRUTH_FIELDS if truth else ()
    base = [k for k in (*_VEC_FIELDS, *_WHEEL_FIELDS) if k not in _TRUTH_FIELDS]
    rows: dict[str, list] = {k: [] for k in (*base, "status", *extra)}
    pose = (0.0, 0.0, 0.0)
    for k in range(steps):
        t = k * dt
        twist_des, acc_des = trajectory(t)
        out = ctrl.step(twist_des, acc_des, meas)
        rows["twist_des"].append(tuple(twist_des))
        rows["twist_acc_des"].append(tuple(acc_des))
        rows["twist_ref"].append(out.twist)
        rows["twist_measured"].append(out.twist_measured)
        rows["icr_desired"].append(out.icr_desired)
        rows["icr_current"].append(out.icr_current)
        rows["icr_ref"].append(out.icr_ref)
        rows["icr_next"].append(out.icr_next)
        rows["steer_angles_ref"].append(out.steer_angles)
        rows["steer_rates_ref"].append(out.steer_rates)
        rows["drive_rates_ref"].append(out.drive_rates)
        rows["steer_angles_meas"].append(meas.steer_angles)
        rows["steer_rates_meas"].append(meas.steer_rates)
        rows["drive_rates_meas"].append(meas.drive_rates)
        rows["status"].append(out.status.value)
        if truth:
            # Ground truth at the measurement of this row (before this step's commands).
            gt = truth()
            rows["twist_true"].append(gt["twist"])
            rows["pose_true"].append(gt["pose"])
            rows["slip_lateral_true"].append(gt["slip_lateral"])
            rows["slip_longitudinal_true"].append(gt["slip_longitudinal"])
        meas = plant.step(out.steer_rates, out.drive_rates, dt)
        tw = odometry(model, meas.steer_angles, meas.steer_rates, meas.drive_rates, params.odometry_damping)
        pose = integrate_pose_se2(pose, tw, dt)
        rows["pose_odom"].append(pose)
        if progress is not None and (k % 100 == 99 or k == steps - 1):
            progress(k + 1, steps)
    data = {k: np.asarray(v, dtype=np.int64 if k == "status" else float) for k, v in rows.items()}
    meta = {
        "model": model.to_dict(),
        "params": dataclasses.asdict(params),
        "plant": plant.describe() if hasattr(plant, "describe") else {"plant": type(plant).__name__},
        "trajectory": type(trajectory).__name__,
        "segment_starts": list(getattr(trajectory, "segment_starts", (0.0,))),
        "chatter_windows": [list(w) for w in getattr(trajectory, "chatter_windows", ())],
        "duration": steps * dt,
        "status_flags": {m.name: m.value for m in Status},
    }
    return SimLog(t=np.arange(steps) * dt, data=data, meta=meta)
