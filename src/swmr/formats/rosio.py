"""ROS 2 data without ROS (the ``log`` extra: ``pip install "swmr[log]"``).

* :func:`write_mcap` writes a :class:`~swmr.SimLog` as an MCAP file of standard ROS 2
  messages (CDR, ``ros2msg`` schemas) that Foxglove and PlotJuggler open, with ``mcap`` and
  ``mcap-ros2-support``;
* :func:`read_twist_stream` reads a ``geometry_msgs/msg/Twist`` (or ``TwistStamped``) topic
  from a ROS 2 bag (MCAP file or rosbag2 folder, sqlite3 or mcap storage) with ``rosbags``, or
  from a CSV file; :class:`ReplayTrajectory` turns it into a controller-rate command stream.

Topics written (t = log time + ``start_time_ns``; frame ids ``odom`` and ``base_link``):

====================  ==============================  =========================================
topic                 type                            content
====================  ==============================  =========================================
/cmd_vel              geometry_msgs/msg/Twist         desired twist xi_dot* (base frame)
/twist_ref            geometry_msgs/msg/Twist         reference twist xi_dot_ref (eq. 16)
/joint_states         sensor_msgs/msg/JointState      measured steer angles/rates, drive rates
/joint_commands       sensor_msgs/msg/JointState      commanded steer angles/rates, drive rates
/odom                 nav_msgs/msg/Odometry           odometry pose (integrated eq. 6) and twist
/ground_truth/odom    nav_msgs/msg/Odometry           physics plants only: true pose and twist
/icr/desired ...      geometry_msgs/msg/PointStamped  ICR*, ICR_curr, ICR_ref, ICR_next
/controller_status    std_msgs/msg/String             status flags, e.g. "PROJECTED|SIDE_SWITCHED"
====================  ==============================  =========================================

Drive joint positions are the integral of the drive rates from 0.
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.types import Status
from ..core.errors import ConfigError, require
from ..core.model import RobotModel
from .log import JUMP_MIN, SimLog

__all__ = [
    "BASE_TYPES", "ICR_TOPICS", "MESSAGES", "msg_fields", "msgdef", "MSGDEFS", "MsgField",
    "read_twist_stream", "REPLAY_VALUE_MAX", "ReplayTrajectory", "write_mcap",
]

# ROS 2 .msg definitions, each message once (the same from ROS 2 Humble to Rolling): fields
# in ROS order, constants as ``type NAME=value``; a field type without a package is of the
# message's own package. The MCAP schemas (:func:`msgdef`, :data:`MSGDEFS`) and the live
# node's DDS types (:mod:`swmr.formats.ros2msgs`) are built from them.
MESSAGES: dict[str, str] = {
    "builtin_interfaces/msg/Time": "int32 sec\nuint32 nanosec\n",
    "std_msgs/msg/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
    "std_msgs/msg/String": "string data\n",
    "geometry_msgs/msg/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/msg/Twist": "Vector3 linear\nVector3 angular\n",
    "geometry_msgs/msg/TwistStamped": "std_msgs/Header header\nTwist twist\n",
    "geometry_msgs/msg/Point": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/msg/PointStamped": "std_msgs/Header header\nPoint point\n",
    "geometry_msgs/msg/Quaternion": "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
    "geometry_msgs/msg/Pose": "Point position\nQuaternion orientation\n",
    "geometry_msgs/msg/PoseWithCovariance": "Pose pose\nfloat64[36] covariance\n",
    "geometry_msgs/msg/TwistWithCovariance": "Twist twist\nfloat64[36] covariance\n",
    "nav_msgs/msg/Odometry": (
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
        "geometry_msgs/TwistWithCovariance twist\n"
    ),
    "sensor_msgs/msg/JointState": (
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
        "float64[] effort\n"
    ),
    "std_msgs/msg/MultiArrayDimension": "string label\nuint32 size\nuint32 stride\n",
    "std_msgs/msg/MultiArrayLayout": "MultiArrayDimension[] dim\nuint32 data_offset\n",
    "std_msgs/msg/Float64MultiArray": "MultiArrayLayout layout\nfloat64[] data\n",
    "diagnostic_msgs/msg/KeyValue": "string key\nstring value\n",
    "diagnostic_msgs/msg/DiagnosticStatus": (
        "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\n"
        "byte level\nstring name\nstring message\nstring hardware_id\nKeyValue[] values\n"
    ),
    "diagnostic_msgs/msg/DiagnosticArray": "std_msgs/Header header\nDiagnosticStatus[] status\n",
    "geometry_msgs/msg/Transform": "Vector3 translation\nQuaternion rotation\n",
    "geometry_msgs/msg/TransformStamped": "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
    "tf2_msgs/msg/TFMessage": "geometry_msgs/TransformStamped[] transforms\n",
    "rosgraph_msgs/msg/Clock": "builtin_interfaces/Time clock\n",
}
BASE_TYPES = ("byte", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64",
              "float32", "float64", "string")
_MSG_LINE = re.compile(r"^(?P<type>[A-Za-z0-9_/]+)(?P<array>\[(?P<size>\d*)\])?\s+(?P<name>\w+)"
                       r"(?:\s*=\s*(?P<value>\S+))?$")


@dataclass(frozen=True)
class MsgField:
    """One line of a ``.msg`` text: a field, or a constant (``value`` set)."""

    name: str
    type: str  # one of BASE_TYPES, or the full ROS name of a message (``pkg/msg/Msg``)
    array: int | None  # None: one value; 0: a sequence (``T[]``); n > 0: an array ``T[n]``
    value: str | None = None  # a constant's value


def msg_fields(ros_type: str) -> tuple[MsgField, ...]:
    """The fields and constants of message ``ros_type`` of :data:`MESSAGES`, in order."""
    pkg = ros_type.split("/")[0]
    out = []
    for line in MESSAGES[ros_type].splitlines():
        m = _MSG_LINE.match(line.strip())
        if m is None:  # pragma: no cover - MESSAGES is a constant, parsed by the tests
            raise ConfigError(f"{ros_type}: cannot parse {line!r}")
        kind = m["type"]
        if kind not in BASE_TYPES:
            parts = kind.split("/")
            kind = f"{pkg}/msg/{kind}" if len(parts) == 1 else f"{parts[0]}/msg/{parts[-1]}"
        out.append(MsgField(m["name"], kind, None if m["array"] is None else int(m["size"] or 0),
                            m["value"]))
    return tuple(out)


def msgdef(ros_type: str) -> str:
    """The ``ros2msg`` schema of ``ros_type`` as MCAP files embed it: its ``.msg`` text, then
    each message it uses (depth first, once) after a line of ``=`` and ``MSG: pkg/Msg``."""
    out, seen = [MESSAGES[ros_type]], {ros_type}

    def walk(name: str) -> None:
        for f in msg_fields(name):
            if f.type in BASE_TYPES or f.type in seen:
                continue
            seen.add(f.type)
            pkg, _, msg = f.type.split("/")
            out.append("=" * 80 + f"\nMSG: {pkg}/{msg}\n" + MESSAGES[f.type])
            walk(f.type)

    walk(ros_type)
    return "".join(out)


# The messages of :func:`write_mcap`'s topics.
MSGDEFS = {name: msgdef(name) for name in (
    "geometry_msgs/msg/Twist", "sensor_msgs/msg/JointState", "nav_msgs/msg/Odometry",
    "geometry_msgs/msg/PointStamped", "std_msgs/msg/String")}

ICR_TOPICS = {
    "icr_desired": "/icr/desired",
    "icr_current": "/icr/current",
    "icr_ref": "/icr/ref",
    "icr_next": "/icr/next",
}


def _stamp(ns: int) -> dict:
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _twist(v) -> dict:
    return {"linear": {"x": float(v[0]), "y": float(v[1]), "z": 0.0},
            "angular": {"x": 0.0, "y": 0.0, "z": float(v[2])}}


def _odometry(ns: int, pose, twist) -> dict:
    half = 0.5 * float(pose[2])
    return {
        "header": {"stamp": _stamp(ns), "frame_id": "odom"},
        "child_frame_id": "base_link",
        "pose": {
            "pose": {
                "position": {"x": float(pose[0]), "y": float(pose[1]), "z": 0.0},
                "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(half), "w": math.cos(half)},
            },
            "covariance": [0.0] * 36,
        },
        "twist": {"twist": _twist(twist), "covariance": [0.0] * 36},
    }


def write_mcap(
    logs: SimLog | Mapping[str, SimLog], path: str | Path, *, start_time_ns: int = 0
) -> Path:
    """Write a log as an MCAP file of ROS 2 messages (see the module docstring).

    ``logs`` may map names to logs (e.g. one per configuration of ``swmr compare``): each
    log's topics are then prefixed with ``/<name>``, all in one file.
    """
    require("mcap", "log", "Writing MCAP logs")
    writer_mod = require("mcap_ros2.writer", "log", "Writing MCAP logs")
    items = [("", logs)] if isinstance(logs, SimLog) else [(f"/{k}", v) for k, v in logs.items()]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as fh:
        w = writer_mod.Writer(fh)
        schema = {k: w.register_msgdef(k, v) for k, v in MSGDEFS.items()}
        for prefix, log in items:
            _write_log(w, schema, log, prefix, start_time_ns)
        w.finish()
    return path


def _write_log(w, schema, log: SimLog, prefix: str, start_time_ns: int) -> None:
    model = RobotModel.from_dict(log.meta["model"])
    names = list(model.steer_joint_names) + list(model.drive_joint_names)
    dt = float(log.meta["params"]["dt"])
    drive_pos_meas = np.cumsum(log["drive_rates_meas"], axis=0) * dt
    drive_pos_cmd = np.cumsum(log["drive_rates_ref"], axis=0) * dt
    pose_prev = np.vstack([np.zeros((1, 3)), log["pose_odom"][:-1]])  # pose at each row's time
    has_truth = "twist_true" in log.data
    flags = [m for m in Status]
    for k in range(log.num_steps):
        ns = start_time_ns + int(round(float(log.t[k]) * 1e9))

        def put(topic, kind, msg):
            w.write_message(prefix + topic, schema[kind], msg, log_time=ns, publish_time=ns, sequence=k)

        put("/cmd_vel", "geometry_msgs/msg/Twist", _twist(log["twist_des"][k]))
        put("/twist_ref", "geometry_msgs/msg/Twist", _twist(log["twist_ref"][k]))
        header = {"stamp": _stamp(ns), "frame_id": "base_link"}
        put("/joint_states", "sensor_msgs/msg/JointState", {
            "header": header, "name": names,
            "position": [*map(float, log["steer_angles_meas"][k]), *map(float, drive_pos_meas[k])],
            "velocity": [*map(float, log["steer_rates_meas"][k]), *map(float, log["drive_rates_meas"][k])],
            "effort": [],
        })
        put("/joint_commands", "sensor_msgs/msg/JointState", {
            "header": header, "name": names,
            "position": [*map(float, log["steer_angles_ref"][k]), *map(float, drive_pos_cmd[k])],
            "velocity": [*map(float, log["steer_rates_ref"][k]), *map(float, log["drive_rates_ref"][k])],
            "effort": [],
        })
        put("/odom", "nav_msgs/msg/Odometry", _odometry(ns, pose_prev[k], log["twist_measured"][k]))
        if has_truth:
            put("/ground_truth/odom", "nav_msgs/msg/Odometry",
                _odometry(ns, log["pose_true"][k], log["twist_true"][k]))
        for key, topic in ICR_TOPICS.items():
            p = log[key][k]
            put(topic, "geometry_msgs/msg/PointStamped", {
                "header": header, "point": {"x": float(p[0]), "y": float(p[1]), "z": 0.0}})
        bits = int(log["status"][k])
        put("/controller_status", "std_msgs/msg/String",
            {"data": "|".join(m.name for m in flags if bits & m.value)})


def read_twist_stream(path: str | Path, topic: str = "/cmd_vel") -> tuple[np.ndarray, np.ndarray]:
    """(times [s] from the first message, twists (K, 3) = (v_x, v_y, omega_z)) of a Twist or
    TwistStamped topic in a ROS 2 bag (MCAP file or rosbag2 folder), or of a CSV file with
    columns ``t, vx, vy, wz`` (header row required; extra columns ignored; times must increase
    strictly, rows are never reordered). At least two messages at different times are needed,
    and every value must be finite with magnitude <= :data:`REPLAY_VALUE_MAX`."""
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"{str(path)!r} does not exist")
    if path.suffix.lower() == ".csv":
        return _read_csv(path)
    require("rosbags", "log", "Reading ROS 2 bags")
    from rosbags.highlevel import AnyReader

    times, values = [], []
    try:
        with AnyReader([path]) as reader:
            conns = [c for c in reader.connections if c.topic == topic]
            if not conns:
                found = ", ".join(sorted(f"{c.topic} ({c.msgtype})" for c in reader.connections))
                raise ConfigError(f"{path}: no topic {topic!r} (topics: {found})")
            kind = conns[0].msgtype
            if kind not in ("geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped"):
                raise ConfigError(f"{path}: topic {topic!r} is {kind}: expected geometry_msgs/msg/Twist")
            for conn, stamp, raw in reader.messages(connections=conns):
                msg = reader.deserialize(raw, conn.msgtype)
                tw = msg.twist if kind.endswith("TwistStamped") else msg
                times.append(stamp * 1e-9)
                values.append((tw.linear.x, tw.linear.y, tw.angular.z))
    except ConfigError:
        raise
    except Exception as exc:  # rosbags raises its own error types for unreadable bags
        raise ConfigError(f"{path}: cannot read as a ROS 2 bag: {exc}") from None
    if not times:
        raise ConfigError(f"{path}: topic {topic!r} has no messages")
    t = np.asarray(times)
    order = np.argsort(t, kind="stable")  # a bag's log times; equal stamps keep their order
    t, v = t[order] - t[order][0], np.asarray(values, float)[order]
    _check_stream(path, t, v, lambda k: f"message {int(order[k]) + 1} on {topic}")
    return t, v


# Largest |v_x|, |v_y| [m/s] or |omega_z| [rad/s] accepted from a recording: anything larger
# is a corrupt file, not a command for a wheeled robot.
REPLAY_VALUE_MAX = 1e3


def _check_stream(path: Path, t: np.ndarray, v: np.ndarray, where) -> None:
    """A replayable stream: at least two messages spanning a positive time, and every value
    finite within :data:`REPLAY_VALUE_MAX`."""
    bad = np.nonzero(~(np.abs(v) <= REPLAY_VALUE_MAX))
    if bad[0].size:
        k, j = int(bad[0][0]), int(bad[1][0])
        raise ConfigError(
            f"{path}: {where(k)}: {('vx', 'vy', 'wz')[j]} = {float(v[k, j])!r}: must be finite with "
            f"|value| <= {REPLAY_VALUE_MAX:g} (m/s, rad/s)"
        )
    if t.size < 2 or not t[-1] > 0:
        raise ConfigError(
            f"{path}: {t.size} message(s) spanning {float(t[-1]) if t.size else 0.0:g} s: a replay "
            "needs at least two messages at different times (it runs from the first to the last)"
        )


def _read_csv(path: Path) -> tuple[np.ndarray, np.ndarray]:
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise ConfigError(f"{path}: empty CSV")
    head = [h.strip() for h in rows[0]]
    try:
        idx = [head.index(c) for c in ("t", "vx", "vy", "wz")]
    except ValueError:
        raise ConfigError(f"{path}: CSV header {head} must name columns t, vx, vy, wz") from None
    data, lines = [], []
    for n, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue  # blank line
        try:
            data.append([float(row[i]) for i in idx])
        except (ValueError, IndexError):
            raise ConfigError(f"{path}:{n}: expected numbers in columns t, vx, vy, wz: {row}") from None
        lines.append(n)
        if not math.isfinite(data[-1][0]):
            raise ConfigError(f"{path}:{n}: t = {data[-1][0]!r}: must be a finite time [s]")
        if len(data) > 1 and not data[-1][0] > data[-2][0]:
            raise ConfigError(
                f"{path}:{n}: t = {data[-1][0]!r} s is not after the previous row's "
                f"t = {data[-2][0]!r} s: times must increase strictly (rows are not reordered)"
            )
    if not data:
        raise ConfigError(f"{path}: no data rows")
    a = np.asarray(data)
    t, v = a[:, 0] - a[0, 0], a[:, 1:]
    _check_stream(path, t, v, lambda k: f"line {lines[k]}")
    return t, v


@dataclass(frozen=True)
class ReplayTrajectory:
    """A recorded twist stream as a trajectory: zero-order hold between messages; the
    desired acceleration is the finite difference of successive messages spread over the
    interval between them (``acceleration="fd"``) or zero (``"zero"``). Its segments start at
    0 and at every message changing the twist by at least :data:`swmr.simulation.metrics.JUMP_MIN`."""

    times: np.ndarray
    twists: np.ndarray
    acceleration: str = "zero"
    duration: float = field(init=False)
    segment_starts: tuple[float, ...] = field(init=False)

    def __post_init__(self) -> None:
        if self.acceleration not in ("zero", "fd"):
            raise ConfigError(f"acceleration = {self.acceleration!r}: expected 'zero' or 'fd'")
        t = np.asarray(self.times, float)
        if t.ndim != 1 or t.size == 0 or np.asarray(self.twists).shape != (t.size, 3):
            raise ConfigError("ReplayTrajectory: times (K,) and twists (K, 3) must match")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "twists", np.asarray(self.twists, float))
        last = float(t[-1])
        gaps = np.diff(t)
        tail = float(np.median(gaps)) if gaps.size else 0.0
        object.__setattr__(self, "duration", max(last + tail, 1e-3))
        # A segment per commanded jump (a message changing the twist by >= JUMP_MIN), so the
        # metrics give each step of the stream its own settling time.
        v = self.twists
        jumps = np.nonzero(np.linalg.norm(np.diff(v, axis=0), axis=1) >= JUMP_MIN)[0] + 1 if len(t) > 1 else []
        object.__setattr__(self, "segment_starts", (0.0, *(float(t[k]) for k in jumps if t[k] > 0.0)))

    def __call__(self, t: float):
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        k = min(max(k, 0), len(self.times) - 1)
        cmd = tuple(float(x) for x in self.twists[k])
        if self.acceleration == "fd" and k + 1 < len(self.times):
            span = float(self.times[k + 1] - self.times[k])
            if span > 0:
                acc = (self.twists[k + 1] - self.twists[k]) / span
                return cmd, tuple(float(x) for x in acc)
        return cmd, (0.0, 0.0, 0.0)
