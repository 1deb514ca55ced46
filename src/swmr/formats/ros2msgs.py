"""The ROS 2 messages of the live node, as plain DDS types (the ``ros2`` extra).

ROS 2 speaks DDS-RTPS. A DDS program is a ROS 2 peer when it follows ROS 2's naming
conventions, which this module implements once:

* a ROS 2 topic ``/name`` is the DDS topic ``rt/name`` (:func:`dds_topic`);
* a ROS 2 type ``pkg/msg/Msg`` is the DDS type ``pkg::msg::dds_::Msg_`` (:func:`dds_type_name`),
  encoded as plain little-endian CDR (XCDR1: the 4-byte header ``00 01 00 00``).

Each message is defined once, by its ROS 2 ``.msg`` text in :data:`swmr.rosio.MESSAGES`; the
Cyclone DDS types here (:data:`TYPES`, e.g. :data:`Twist`) are built from it, as are the MCAP
schemas (:func:`swmr.rosio.msgdef`). The tests check every type's CDR byte for byte against
rosbags' ROS 2 serializer and its field definitions.

No ``from __future__ import annotations`` here: Cyclone DDS reads the field annotations as
objects when it builds a type.
"""

import dataclasses
import types

from ..core.errors import ConfigError, require
from .rosio import msg_fields

_idl = require("cyclonedds.idl", "ros2", "The ROS 2 node")
_T = require("cyclonedds.idl.types", "ros2", "The ROS 2 node")

# The messages the node exchanges (and those they contain).
NODE_MESSAGES = (
    "geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped", "sensor_msgs/msg/JointState",
    "std_msgs/msg/Float64MultiArray", "nav_msgs/msg/Odometry",
    "diagnostic_msgs/msg/DiagnosticArray",
)

# ROS 2 base type -> (IDL type, zero value).
_BASE = {
    "byte": (_T.byte, 0), "int8": (_T.int8, 0), "uint8": (_T.uint8, 0),
    "int16": (_T.int16, 0), "uint16": (_T.uint16, 0), "int32": (_T.int32, 0),
    "uint32": (_T.uint32, 0), "int64": (_T.int64, 0), "uint64": (_T.uint64, 0),
    "float32": (_T.float32, 0.0), "float64": (_T.float64, 0.0), "string": (str, ""),
}


def dds_type_name(ros_type: str) -> str:
    """ROS 2's DDS type name: ``pkg/msg/Msg`` -> ``pkg::msg::dds_::Msg_``."""
    pkg, sub, name = ros_type.split("/")
    return f"{pkg}::{sub}::dds_::{name}_"


def dds_topic(name: str) -> str:
    """ROS 2's DDS topic of a fully qualified topic name: ``/ns/cmd_vel`` -> ``rt/ns/cmd_vel``."""
    if not name.startswith("/") or name.endswith("/") or "//" in name:
        raise ConfigError(f"topic {name!r}: expected a fully qualified ROS 2 name like '/cmd_vel'")
    return "rt" + name


def _build(ros_type: str, built: dict[str, type]) -> type:
    """The Cyclone DDS dataclass of ``ros_type``, its field types built first."""
    annotations, defaults, constants = {}, {}, {}
    for f in msg_fields(ros_type):
        if f.value is not None:
            constants[f.name] = f.value if f.type == "string" else int(f.value)
            continue
        if f.type in _BASE:
            elem, zero = _BASE[f.type]
            make = (lambda z=zero: z)
        else:
            elem = built[f.type] if f.type in built else _build(f.type, built)
            make = elem
        if f.array is None:
            annotations[f.name] = elem
            defaults[f.name] = (dataclasses.field(default=make()) if f.type in _BASE
                                else dataclasses.field(default_factory=make))
        elif f.array == 0:
            annotations[f.name] = _T.sequence[elem]
            defaults[f.name] = dataclasses.field(default_factory=list)
        else:
            annotations[f.name] = _T.array[elem, f.array]
            defaults[f.name] = dataclasses.field(
                default_factory=lambda n=f.array, m=make: [m() for _ in range(n)])

    def body(ns: dict) -> None:
        ns["__annotations__"] = annotations
        ns.update(defaults)
        ns.update(constants)
        ns["__doc__"] = f"ROS 2 ``{ros_type}`` (DDS type ``{dds_type_name(ros_type)}``)."

    cls = types.new_class(ros_type.split("/")[-1], (_idl.IdlStruct,),
                          {"typename": dds_type_name(ros_type)}, body)
    cls.__module__ = __name__
    cls.ros_type = ros_type
    built[ros_type] = dataclasses.dataclass(cls)
    return built[ros_type]


def _build_all() -> dict[str, type]:
    built: dict[str, type] = {}
    for name in NODE_MESSAGES:
        if name not in built:
            _build(name, built)
    return built


TYPES: dict[str, type] = _build_all()
"""ROS 2 type name -> Cyclone DDS type, for :data:`NODE_MESSAGES` and the messages they contain."""

Time = TYPES["builtin_interfaces/msg/Time"]
Header = TYPES["std_msgs/msg/Header"]
Vector3 = TYPES["geometry_msgs/msg/Vector3"]
Twist = TYPES["geometry_msgs/msg/Twist"]
TwistStamped = TYPES["geometry_msgs/msg/TwistStamped"]
Point = TYPES["geometry_msgs/msg/Point"]
Quaternion = TYPES["geometry_msgs/msg/Quaternion"]
Pose = TYPES["geometry_msgs/msg/Pose"]
PoseWithCovariance = TYPES["geometry_msgs/msg/PoseWithCovariance"]
TwistWithCovariance = TYPES["geometry_msgs/msg/TwistWithCovariance"]
Odometry = TYPES["nav_msgs/msg/Odometry"]
JointState = TYPES["sensor_msgs/msg/JointState"]
MultiArrayDimension = TYPES["std_msgs/msg/MultiArrayDimension"]
MultiArrayLayout = TYPES["std_msgs/msg/MultiArrayLayout"]
Float64MultiArray = TYPES["std_msgs/msg/Float64MultiArray"]
KeyValue = TYPES["diagnostic_msgs/msg/KeyValue"]
DiagnosticStatus = TYPES["diagnostic_msgs/msg/DiagnosticStatus"]
DiagnosticArray = TYPES["diagnostic_msgs/msg/DiagnosticArray"]


def stamp(ns: int):
    """A ``builtin_interfaces/Time`` of ``ns`` nanoseconds since the epoch."""
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def header(ns: int, frame_id: str):
    """A ``std_msgs/Header``."""
    return Header(stamp=stamp(ns), frame_id=frame_id)
