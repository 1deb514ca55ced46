"""Closed-loop simulation of a controller against a joint-level plant.

A plant implements :class:`Plant`: ``reset(model, steer_angles) -> JointState`` and
``step(steer_rates, drive_rates, dt) -> JointState`` (the measured state after applying the
commands for ``dt`` seconds). :func:`simulate` returns a time-major :class:`SimLog` whose
keys, CSV columns and per-step values are defined once, in :data:`LOG_SCHEMA`; its size is
checked before the run (:func:`check_log_size`). ``sensors=`` (a :class:`SensorModel`) feeds the
controller what real sensors make of the plant's joints (:mod:`swmr.simulation.sensors`).
"""

from __future__ import annotations

import dataclasses
import math
from array import array
from collections.abc import Callable, Sequence

import numpy as np

from ..core.controller import Controller
from ..core.errors import ConfigError
from ..core.geometry import integrate_pose_se2
from ..core.kinematics import odometry
from ..formats.log import LOG_BYTES_MAX, LOG_SCHEMA, WHEELS, LogField, SimLog, _StepRecord, check_log_size, log_bytes_per_step
from ..core.model import RobotModel
from ..core.params import ControllerParams
from .plants import PLANTS, IdealPlant, Plant, SteerLagPlant, make_plant
from .sensors import SensedPlant, SensorModel
from ..core.types import JointState
from ..core.types import Status

__all__ = [
    "LOG_BYTES_MAX", "LOG_SCHEMA", "PLANTS", "WHEELS", "IdealPlant", "LogField", "Plant", "SensedPlant",
    "SensorModel", "SimLog", "SteerLagPlant", "check_log_size", "log_bytes_per_step", "make_plant",
    "simulate",
]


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
    max_log_bytes: float = LOG_BYTES_MAX,
    sensors: SensorModel | None = None,
) -> SimLog:
    """Run ``controller`` (default: the paper's ICR controller) against ``plant`` in closed loop.

    Steps k = 0 .. K-1 at t_k = k dt, K = round(duration / dt); ``duration`` defaults to the
    trajectory's. Returns the time-major :class:`SimLog`. ``progress(k, K)`` is called
    every 100 steps and at the end (e.g. to drive a progress bar). A run whose log would
    exceed ``max_log_bytes`` (:func:`log_bytes_per_step` x K; default :data:`LOG_BYTES_MAX`,
    1 GiB) is refused up front with :class:`ConfigError` giving the figure.

    ``sensors`` (default: none, the plant's joints are the measurement) measures the plant
    through a :class:`SensorModel`: the controller gets the sensed joints, and the log's
    ``*_meas`` columns record them (NaN for a field or a sample the sensors did not deliver:
    ``"absent"`` rates, a ``"missing"`` dropout); the odometry pose integrates the plant's true
    joints. ``SensorModel.ideal()`` gives the run without sensors, bit for bit.
    """
    params = params or (controller.params if controller is not None else ControllerParams())
    if controller is not None and getattr(controller, "params", params).dt != params.dt:
        raise ConfigError(
            f"simulate: params.dt = {params.dt!r} s but the controller runs at "
            f"{controller.params.dt!r} s: give the controller's params (or none)")
    if isinstance(plant, str):
        plant = make_plant(plant)
    if sensors is not None and not isinstance(sensors, SensorModel):
        raise ConfigError(f"simulate: sensors = {sensors!r}: expected a SensorModel or None")
    sensed = None
    if sensors is not None and not sensors.is_ideal:
        plant = sensed = SensedPlant(plant, sensors)
    if duration is None:
        duration = getattr(trajectory, "duration", None)
        if duration is None:
            raise ConfigError("simulate: give duration= (the trajectory has no .duration)")
    dt = params.dt
    n = model.num_wheels
    truth = getattr(plant, "ground_truth", None)
    steps = check_log_size(n, dt, duration, truth=truth is not None, max_log_bytes=max_log_bytes)
    ctrl = controller or Controller(model, params)
    betas0 = tuple(initial_steer_angles) if initial_steer_angles is not None else (0.0,) * n
    ctrl.reset(betas0)
    meas = plant.reset(model, betas0)
    fields = [f for f in LOG_SCHEMA if truth or not f.truth]
    # Flat typed buffers: 8 bytes per value, as check_log_size assumed.
    buffers = {f.key: array("q" if f.integer else "d") for f in fields}
    appends = [(buffers[f.key].extend, f.value) for f in fields]
    pose = (0.0, 0.0, 0.0)
    missing = JointState((math.nan,) * n, (math.nan,) * n, (math.nan,) * n)
    for k in range(steps):
        twist_des, acc_des = trajectory(k * dt)
        out = ctrl.step(twist_des, acc_des, meas)
        gt = truth() if truth else None  # ground truth at this row's measurement
        measured = meas
        if sensed is not None:
            measured = _loggable(meas, missing)
        meas = plant.step(out.steer_rates, out.drive_rates, dt)
        joints = meas if sensed is None else sensed.true_state
        tw = odometry(model, joints.steer_angles, joints.steer_rates, joints.drive_rates, params.odometry_damping)
        pose = integrate_pose_se2(pose, tw, dt)
        record = _StepRecord(twist_des, acc_des, out, measured, gt, pose)
        for extend, value in appends:
            extend(value(record))
        if progress is not None and (k % 100 == 99 or k == steps - 1):
            progress(k + 1, steps)
    data = {}
    for f in fields:
        a = np.frombuffer(buffers[f.key], dtype=np.int64 if f.integer else np.float64)
        data[f.key] = a if f.columns == () else a.reshape(steps, f.width(n))  # no copy: a view
    meta = {
        "model": model.to_dict(),
        "params": params.to_dict(),
        "plant": plant.describe() if hasattr(plant, "describe") else {"plant": type(plant).__name__},
        "trajectory": type(trajectory).__name__,
        "segment_starts": list(getattr(trajectory, "segment_starts", (0.0,))),
        "chatter_windows": [list(w) for w in getattr(trajectory, "chatter_windows", ())],
        "duration": steps * dt,
        "status_flags": {m.name: m.value for m in Status},
    }
    return SimLog(t=np.arange(steps) * dt, data=data, meta=meta)


def _loggable(meas: JointState | None, missing: JointState) -> JointState:
    """A sensed measurement as a log row: NaN for what the sensors did not deliver."""
    if meas is None:
        return missing
    n = len(missing.steer_angles)
    if len(meas.steer_rates) == n and len(meas.drive_rates) == n:
        return meas
    return JointState(meas.steer_angles, meas.steer_rates or missing.steer_rates,
                      meas.drive_rates or missing.drive_rates)
