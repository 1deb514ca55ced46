"""Metrics of a simulation log, as plain JSON-ready data (numpy at the boundary only)."""

from __future__ import annotations

import math

import numpy as np

from ..core.types import Status
from ..core.geometry import wrap_to_pi
from ..core.kinematics import contact_slip, contact_twist
from ..core.model import RobotModel
from ..formats.log import JUMP_MIN, LOG_SCHEMA, SimLog

__all__ = [
    "compute_metrics", "LIMIT_TOL", "METRICS_BLOCK_ROWS", "no_skid_residuals", "segment_metrics",
    "SETTLE_FRACTION", "settle_report", "settle_sum", "steer_accelerations", "summary_rows", "wheel_slip",
]

LIMIT_TOL = 1e-9  # tolerance on joint-limit checks [rad/s, rad/s^2]
SETTLE_FRACTION = 0.1  # settling threshold: 10 % of each jump


def steer_accelerations(steer_rates: np.ndarray, dt: float) -> np.ndarray:
    """Finite-difference steer acceleration of the commands, starting from rest (beta_dot(-1)=0)."""
    prev = np.vstack([np.zeros((1, steer_rates.shape[1])), steer_rates[:-1]])
    return (steer_rates - prev) / dt


def no_skid_residuals(model: RobotModel, steer_angles: np.ndarray, twist: np.ndarray) -> np.ndarray:
    """||G(beta_ref(k)) xi_dot_ref(k)|| for every row k [m/s] (eq. 3)."""
    hx = np.array([h[0] for h in model.hip_positions])
    hy = np.array([h[1] for h in model.hip_positions])
    c, s = np.cos(steer_angles), np.sin(steer_angles)
    lateral = -s * twist[:, :1] + c * twist[:, 1:2] + (hx * c + hy * s) * twist[:, 2:3]
    return np.linalg.norm(lateral, axis=1)


# Rows of a log processed at a time by compute_metrics for its per-row derived quantities
# (finite differences, wheel slip): its memory beyond the log does not grow with the run.
METRICS_BLOCK_ROWS = 1 << 15


def _row_blocks(num_rows: int):
    rows = METRICS_BLOCK_ROWS
    return ((a, min(num_rows, a + rows)) for a in range(0, num_rows, rows))


def _derivative_blocks(x: np.ndarray, dt: float, order: int):
    """The ``order``-th finite difference of ``x`` from rest (x = 0 before row 0), as
    :func:`steer_accelerations` applied ``order`` times (the same values), block by block."""
    for a, b in _row_blocks(x.shape[0]):
        lo = a - order
        seg = x[max(lo, 0):b]
        if lo < 0:
            seg = np.vstack([np.zeros((-lo, *x.shape[1:])), seg])
        for _ in range(order):
            seg = (seg[1:] - seg[:-1]) / dt
        yield seg


def _slip_rows(model: RobotModel, log: SimLog, a: int, b: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`wheel_slip` of rows ``a`` to ``b`` - 1."""
    if "slip_lateral_true" in log.data:  # a physics plant measured it
        return log["slip_lateral_true"][a:b], log["slip_longitudinal_true"][a:b]
    b_, bd, pd = log["steer_angles_meas"][a:b], log["steer_rates_meas"][a:b], log["drive_rates_meas"][a:b]
    truth = log.data.get("twist_true")
    lat = np.zeros_like(b_)
    lon = np.zeros_like(b_)
    for k in range(b_.shape[0]):
        row_b, row_bd, row_pd = b_[k].tolist(), bd[k].tolist(), pd[k].tolist()
        tw = truth[a + k].tolist() if truth is not None else contact_twist(model, row_b, row_bd, row_pd)
        la, lo = contact_slip(model, row_b, row_bd, row_pd, tw)
        lat[k], lon[k] = la, lo
    return lat, lon


def wheel_slip(model: RobotModel, log: SimLog) -> tuple[np.ndarray, np.ndarray]:
    """(lateral, longitudinal) slip velocity of every wheel contact at every logged
    measurement [m/s], shape (K, N): the residuals of eqs. (1), (2) at the measured joint state
    for the base twist that best explains it (:func:`swmr.core.kinematics.contact_twist`), or the
    plant's ground-truth twist when the log has one (``twist_true``)."""
    return _slip_rows(model, log, 0, log.num_steps)


def _f(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def segment_metrics(log: SimLog) -> list[dict]:
    """Per-segment twist tracking: error after each commanded jump and time to settle."""
    dt = float(log.meta["params"]["dt"])
    t = log.t
    des, ref = log["twist_des"], log["twist_ref"]
    err = np.linalg.norm(des - ref, axis=1)
    lin = np.linalg.norm(des[:, :2] - ref[:, :2], axis=1)
    ang = np.abs(des[:, 2] - ref[:, 2])
    rates = log["steer_rates_ref"]
    starts = list(log.meta.get("segment_starts", [0.0])) + [t[-1] + dt]
    out = []
    for a, b in zip(starts[:-1], starts[1:]):
        idx = np.nonzero((t >= a - 1e-9) & (t < b - 1e-9))[0]
        if idx.size == 0:
            continue
        k0 = idx[0]
        prev = ref[k0 - 1] if k0 > 0 else np.zeros(3)
        jump = float(np.linalg.norm(des[k0] - prev))
        cmd_jump = float(np.linalg.norm(des[k0] - des[k0 - 1])) if k0 > 0 else float(np.linalg.norm(des[k0]))
        e = err[idx]
        thr = SETTLE_FRACTION * jump
        below = e < thr
        fall = float(t[idx[np.argmax(below)]] - a) if below.any() and jump > 0 else None
        # The largest error once it first fell below the threshold, as a fraction of the jump
        # (an error "coming back" after settling shows here, not in settle_time).
        rebound = float(e[np.argmax(below):].max() / jump) if fall is not None else None
        if jump > 0 and below[-1]:
            above = np.nonzero(~below)[0]
            settle = float(t[idx[above[-1] + 1]] - a) if above.size else 0.0
        else:
            settle = None
        out.append(
            {
                "t_start": float(a),
                "t_end": float(b),
                "jump": _f(jump),
                "command_jump": _f(cmd_jump),
                "fall_time": fall,
                "rebound": _f(rebound) if rebound is not None else None,
                "settle_time": settle,
                "twist_error_end": _f(e[-1]),
                "linear_error_end": _f(lin[idx[-1]]),
                "angular_error_end": _f(ang[idx[-1]]),
                "linear_error_max": _f(lin[idx].max()),
                "steer_rate_max": [_f(x) for x in np.abs(rates[idx]).max(axis=0)],
            }
        )
    return out


def settle_sum(segments: list[dict]) -> float:
    """Sum over segments starting with a jump (>= JUMP_MIN; the benchmark's continuous
    lead-in to the parabola is not one) of the settling time [s]; a segment that never settles
    below 10 % counts as its whole length (so "never" is never better than "late")."""
    total = 0.0
    for g in segments:
        if (g["command_jump"] or 0.0) < JUMP_MIN:
            continue
        total += g["settle_time"] if g["settle_time"] is not None else g["t_end"] - g["t_start"]
    return total


class _BlockMax:
    """Running NaN-ignoring maximum over blocks (``np.nanmax`` of their concatenation, as
    ``axis=None`` or per column with ``axis=0``); NaN where every value was NaN."""

    def __init__(self, columns: int | None, axis: int | None = None) -> None:
        self.axis = axis
        self.value = np.full(columns, np.nan) if axis is not None else np.nan

    def add(self, block: np.ndarray) -> None:
        if block.size:
            self.value = np.fmax(self.value, np.fmax.reduce(np.abs(block), axis=self.axis))


def _limit_report(model, jerk_blocks, angles, drives, drive_acc_blocks, tol) -> dict:
    """Maxima and violations of the limits beyond the paper (counted where the model has
    the limit: inf means none). The jerk and drive accelerations come in row blocks."""

    def count(values, limit):
        return int(np.count_nonzero(~(np.abs(values) <= limit + tol))) if math.isfinite(limit) else 0

    jerk_max, jerk_viol = _BlockMax(None), 0
    for jerk in jerk_blocks:
        jerk_max.add(jerk)
        jerk_viol += count(jerk, model.steer_jerk_max)
    drive_acc_max, drive_acc_viol = _BlockMax(None), 0
    for drive_acc in drive_acc_blocks:
        drive_acc_max.add(drive_acc)
        drive_acc_viol += count(drive_acc, model.drive_accel_max)
    return {
        "steer_jerk_limit": _f(model.steer_jerk_max),
        "steer_jerk_max": _f(jerk_max.value),
        "steer_jerk_violations": jerk_viol,
        "steer_angle_range": [_f(model.steer_angle_min), _f(model.steer_angle_max)],
        "steer_angle_extent": [_f(np.nanmin(angles)), _f(np.nanmax(angles))],
        "steer_range_violations": int(
            np.count_nonzero(~(angles >= model.steer_angle_min - tol))
            + np.count_nonzero(~(angles <= model.steer_angle_max + tol))
        ),
        "drive_rate_limit": _f(model.drive_rate_max),
        "drive_accel_limit": _f(model.drive_accel_max),
        "drive_rate_abs_max": _f(np.nanmax(np.abs(drives))),
        "drive_accel_abs_max": _f(drive_acc_max.value),
        "drive_rate_violations": count(drives, model.drive_rate_max),
        "drive_accel_violations": drive_acc_viol,
    }


def _truth_report(log: SimLog) -> dict:
    """Ground-truth tracking and odometry drift, for plants that record the truth."""
    if "twist_true" not in log.data:
        return {}
    des, true = log["twist_des"], log["twist_true"]
    lin = np.linalg.norm(des[:, :2] - true[:, :2], axis=1)
    ang = np.abs(des[:, 2] - true[:, 2])
    # pose_odom[k] is after step k; pose_true[k + 1] is the truth at that time.
    odo, pose = log["pose_odom"][:-1], log["pose_true"][1:]
    drift = np.linalg.norm(odo[:, :2] - pose[:, :2], axis=1)
    yaw = np.abs([wrap_to_pi(float(e)) for e in odo[:, 2] - pose[:, 2]])
    return {
        "true_linear_error_rms": _f(np.sqrt(np.mean(lin**2))),
        "true_angular_error_rms": _f(np.sqrt(np.mean(ang**2))),
        "odometry_drift_end": _f(drift[-1]) if drift.size else None,
        "odometry_drift_max": _f(drift.max()) if drift.size else None,
        "odometry_yaw_drift_end": _f(yaw[-1]) if yaw.size else None,
        "true_distance": _f(np.sum(np.linalg.norm(np.diff(log["pose_true"][:, :2], axis=0), axis=1))),
    }


def compute_metrics(log: SimLog, model: RobotModel | None = None, tol: float = LIMIT_TOL) -> dict:
    """The metrics of a log as a JSON-ready dict.

    * ``steer_rate_max`` / ``steer_accel_max``: per wheel max |beta_dot_ref|, |beta_ddot_ref|
      (finite difference of the commands, including the first step from rest);
    * ``*_violations``: samples exceeding the model's limits by more than ``tol``;
    * ``no_skid_residual_max``: max_k ||G(beta_ref) xi_dot_ref|| [m/s];
    * ``segments``: per-segment error and time to fall / settle below 10 % of each jump, and
      ``rebound``: the largest error after the fall, as a fraction of the jump;
    * ``nan_count``: non-finite values anywhere in the log; ``nan_count_outputs`` those in the
      controller's outputs (commands, ICRs, its odometry twist: the step's promise is 0),
      ``nan_count_inputs`` those in its inputs (desired twists, measurements: what it rejected);
    * ``status_counts``: steps per status flag; ``frozen_fraction``: share of steps whose
      twist command is ~0 (< 1e-6) while a motion (> 1e-3) is desired;
    * ``steer_jerk_*``, ``steer_range_*``, ``drive_rate_*``, ``drive_accel_*``: the limits
      beyond the paper (violations counted only where the model has the limit);
    * ``steer_chatter``: sum over wheels and steps of |beta_dot_ref(k) - beta_dot_ref(k-1)|
      [rad/s]; ``steer_chatter_windows`` the same within the trajectory's
      ``chatter_windows`` (the benchmark's rotations about a hip: 6-8 s and 10-28 s);
    * ``settle_time_sum``: :func:`settle_sum` of the segments;
    * ``lateral_slip_rms`` / ``_max``, ``longitudinal_slip_max``: :func:`wheel_slip` [m/s];
    * with a physics plant (``twist_true`` in the log): ``true_linear_error_rms`` /
      ``true_angular_error_rms`` (desired vs ground-truth twist), ``odometry_drift_end`` /
      ``_max`` (odometry vs ground-truth position [m]), ``odometry_yaw_drift_end`` [rad].
    """
    if model is None:
        model = RobotModel.from_dict(log.meta["model"])
    dt = float(log.meta["params"]["dt"])
    rates = log["steer_rates_ref"]
    drives = log["drive_rates_ref"]
    angles = log["steer_angles_ref"]
    vmax, amax = model.steer_rate_max, model.steer_accel_max
    # The finite differences and the wheel slip block by block: maxima and counts exact, the
    # memory beyond the log bounded whatever the length of the run.
    accel_max = _BlockMax(model.num_wheels, axis=0)
    accel_viol = 0
    for acc in _derivative_blocks(rates, dt, 1):
        accel_max.add(acc)
        accel_viol += int(np.count_nonzero(~(np.abs(acc) <= amax + tol)))
    limits = _limit_report(model, _derivative_blocks(rates, dt, 2), angles, drives,
                           _derivative_blocks(drives, dt, 1), tol)
    windows = log.meta.get("chatter_windows") or []
    t1 = log.t[1:]
    step_chatter, chatter = np.zeros(max(log.num_steps - 1, 0)), 0.0
    for a, b in _row_blocks(log.num_steps):
        d = np.abs(np.diff(rates[max(a - 1, 0):b], axis=0))
        step_chatter[max(a - 1, 0):b - 1] = d.sum(axis=1)
        chatter += float(d.sum())
    in_win = np.zeros(t1.shape, bool)
    for a, b in windows:
        in_win |= (t1 >= a - 1e-9) & (t1 < b - 1e-9)
    segs = segment_metrics(log)
    slip_sq, slip_n, slip_max, lon_max = 0.0, 0, 0.0, _BlockMax(None)
    for a, b in _row_blocks(log.num_steps):
        with np.errstate(invalid="ignore", over="ignore"):
            lat, lon = _slip_rows(model, log, a, b)
            finite = np.isfinite(lat).all(axis=1)
            if finite.any():
                slip_sq += float(np.sum(lat[finite] ** 2))
                slip_n += int(np.count_nonzero(finite)) * model.num_wheels
                slip_max = max(slip_max, float(np.abs(lat[finite]).max()))
                lon_max.add(lon[finite])
    with np.errstate(invalid="ignore"):
        resid = _BlockMax(None)
        for a, b in _row_blocks(log.num_steps):
            resid.add(no_skid_residuals(model, angles[a:b], log["twist_ref"][a:b]))
    nonfinite = {k: int(np.count_nonzero(~np.isfinite(a))) for k, a in log.data.items()}
    roles = {f.key: f.role for f in LOG_SCHEMA}
    status = log["status"]
    counts = {m.name: int(np.count_nonzero(status & m.value)) for m in Status}
    moving_des = np.linalg.norm(log["twist_des"], axis=1) > 1e-3
    stopped = np.linalg.norm(log["twist_ref"], axis=1) < 1e-6
    return {
        "robot": model.name,
        "num_wheels": model.num_wheels,
        "plant": log.meta.get("plant", {}),
        "trajectory": log.meta.get("trajectory"),
        "dt": dt,
        "steps": log.num_steps,
        "steer_rate_limit": vmax,
        "steer_accel_limit": amax,
        "steer_rate_max": [_f(x) for x in np.nanmax(np.abs(rates), axis=0)],
        "steer_accel_max": [_f(x) for x in accel_max.value],
        "steer_rate_violations": int(np.count_nonzero(~(np.abs(rates) <= vmax + tol))),
        "steer_accel_violations": accel_viol,
        "drive_rate_max": [_f(x) for x in np.nanmax(np.abs(drives), axis=0)],
        "no_skid_residual_max": _f(resid.value),
        "steer_chatter": _f(chatter),
        "steer_chatter_windows": _f(step_chatter[in_win].sum()) if windows else None,
        "chatter_windows": [list(w) for w in windows],
        "settle_time_sum": _f(settle_sum(segs)),
        "unsettled_segments": sum(
            1 for g in segs if g["settle_time"] is None and (g["command_jump"] or 0) >= JUMP_MIN
        ),
        **limits,
        "lateral_slip_rms": _f(np.sqrt(slip_sq / slip_n) if slip_n else 0.0),
        "lateral_slip_max": _f(slip_max),
        "longitudinal_slip_max": _f(lon_max.value) if slip_n else None,
        **_truth_report(log),
        "nan_count": sum(nonfinite.values()),
        "nan_count_outputs": sum(v for k, v in nonfinite.items() if roles.get(k) == "output"),
        "nan_count_inputs": sum(v for k, v in nonfinite.items() if roles.get(k) == "input"),
        "frozen_fraction": float(np.count_nonzero(moving_des & stopped)) / max(1, log.num_steps),
        "status_counts": counts,
        "segments": segs,
    }


def settle_report(segments: list[dict]) -> tuple[list[float | None], int]:
    """Settling times of the segments starting with a jump (as :func:`settle_sum`), in
    order, ``None`` for a jump that never settles below 10 %; and how many never do."""
    times = [g["settle_time"] for g in segments if (g["command_jump"] or 0.0) >= JUMP_MIN]
    return times, sum(1 for x in times if x is None)


def _num(x, fmt: str) -> str:
    if x is None:
        return "non-finite"
    return format(x, ".4g") if abs(x) >= 1e6 else format(x, fmt)  # 1.023e+13, not 13 digits


def summary_rows(metrics: dict) -> list[tuple[str, str]]:
    """Human-readable (name, value) rows of the headline metrics (a non-finite value, stored
    as ``None``, prints as "non-finite"; a jump that never settles prints as "never")."""
    settle, never = settle_report(metrics["segments"])
    fmt = lambda xs: " ".join(_num(x, ".3f") for x in xs)  # noqa: E731
    settled = [x for x in settle if x is not None]
    if len(settle) > 16:  # a long random run: the range, not hundreds of numbers
        settle_text = (f"{min(settled):.3f}-{max(settled):.3f} over {len(settled)} jumps" if settled else "-")
    else:
        settle_text = " ".join("never" if x is None else f"{x:.3f}" for x in settle) if settle else "-"
    if never:
        settle_text += f"  ({never} of {len(settle)} jumps never settle)"
    return [
        ("robot / plant", f"{metrics['robot']} / {metrics['plant'].get('plant', '?')}"),
        ("steps (dt)", f"{metrics['steps']} ({metrics['dt']} s)"),
        ("max |steer rate| per wheel [rad/s]", fmt(metrics["steer_rate_max"])),
        ("max |steer accel| per wheel [rad/s^2]", fmt(metrics["steer_accel_max"])),
        ("steer rate / accel violations", f"{metrics['steer_rate_violations']} / {metrics['steer_accel_violations']}"),
        ("max |drive rate| per wheel [rad/s]", fmt(metrics["drive_rate_max"])),
        ("max no-skid residual [m/s]", _num(metrics["no_skid_residual_max"], ".3g")),
        ("NaN/inf: controller outputs / rejected inputs",
         f"{metrics['nan_count_outputs']} / {metrics['nan_count_inputs']}"),
        ("settling time to 10% per jump [s]", settle_text),
        ("QP levels (unconstr./proj./drop/relax)", "/".join(
            str(metrics["status_counts"][k]) for k in ("UNCONSTRAINED", "PROJECTED", "DROPPED_WHEEL", "RELAXED")
        )),
        ("frozen fraction", f"{metrics['frozen_fraction']:.3f}"),
    ]
