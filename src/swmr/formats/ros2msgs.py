"""The ROS 2 messages of the live node, as plain DDS types (the ``ros2`` extra).

ROS 2 speaks DDS-RTPS. A DDS program is a ROS 2 peer when it follows ROS 2's naming
conventions, which this module implements once:

* a ROS 2 topic ``/name`` is the DDS topic ``rt/name`` (:func:`dds_topic`);
* a ROS 2 type ``pkg/msg/Msg`` is the DDS type ``pkg::msg::dds_::Msg_`` (:func:`dds_type_name`),
  encoded as plain little-endian CDR (XCDR1: the 4-byte header ``00 01 00 00``).

Each message is defined once, by its ROS 2 ``.msg`` text in :data:`swmr.formats.rosio.MESSAGES`; the
Cyclone DDS types here (:data:`TYPES`, e.g. :data:`Twist`) are built from it, as are the MCAP
schemas (:func:`swmr.formats.rosio.msgdef`). The tests check every type's CDR byte for byte against
rosbags' ROS 2 serializer and its field definitions.

No ``from __future__ import annotations`` here: Cyclone DDS reads the field annotations as
objects when it builds a type.
"""

import dataclasses
import types

from ..core.errors import ConfigError, require
from .rosio import msg_fields

__all__ = [
    "Clock", "dds_topic", "dds_type_name", "DiagnosticArray", "DiagnosticStatus", "discovery_types",
    "Float64MultiArray", "gid", "GID_SIZES", "Header", "header", "JointState", "KeyValue",
    "MultiArrayDimension", "MultiArrayLayout", "NODE_MESSAGES", "NODE_NAME_LENGTH_MAX", "Odometry", "Point",
    "Pose", "PoseWithCovariance", "Quaternion", "stamp", "TFMessage", "Time", "Transform", "TransformStamped",
    "Twist", "TwistStamped", "TwistWithCovariance", "TYPE_HASHES", "TYPES", "user_data", "Vector3",
]

_idl = require("cyclonedds.idl", "ros2", "The ROS 2 node")
_T = require("cyclonedds.idl.types", "ros2", "The ROS 2 node")

# The messages the node exchanges (and those they contain).
NODE_MESSAGES = (
    "geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped", "sensor_msgs/msg/JointState",
    "std_msgs/msg/Float64MultiArray", "nav_msgs/msg/Odometry",
    "diagnostic_msgs/msg/DiagnosticArray", "tf2_msgs/msg/TFMessage", "rosgraph_msgs/msg/Clock",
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
Transform = TYPES["geometry_msgs/msg/Transform"]
TransformStamped = TYPES["geometry_msgs/msg/TransformStamped"]
TFMessage = TYPES["tf2_msgs/msg/TFMessage"]
Clock = TYPES["rosgraph_msgs/msg/Clock"]


def stamp(ns: int):
    """A ``builtin_interfaces/Time`` of ``ns`` nanoseconds since the epoch."""
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def header(ns: int, frame_id: str):
    """A ``std_msgs/Header``."""
    return Header(stamp=stamp(ns), frame_id=frame_id)


# -- the ROS 2 graph ----------------------------------------------------------------------------
# RIHS01 type hashes (ROS 2 Iron and later put "typehash=<hash>;" in every endpoint's USER_DATA;
# Humble ignores it). From the Jazzy type descriptions; tests/test_ros2graph.py checks each
# against rosbags' computation.
TYPE_HASHES: dict[str, str] = {
    "geometry_msgs/msg/Twist": "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a",
    "geometry_msgs/msg/TwistStamped": "RIHS01_5f0fcd4f81d5d06ad9b4c4c63e3ea51b82d6ae4d0558f1d475229b1121db6f64",
    "sensor_msgs/msg/JointState": "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e",
    "std_msgs/msg/Float64MultiArray": "RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f",
    "nav_msgs/msg/Odometry": "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0",
    "diagnostic_msgs/msg/DiagnosticArray": "RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e",
    "tf2_msgs/msg/TFMessage": "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087",
    "rosgraph_msgs/msg/Clock": "RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564",
    "rmw_dds_common/msg/ParticipantEntitiesInfo":
        "RIHS01_e725f4a506958c79f95dd693b965722c57b19cd18e7eff984f49561b93dc985d",
}


def user_data(ros_type: str) -> bytes:
    """An endpoint's USER_DATA as rmw_dds_common encodes it: ``typehash=RIHS01_<64 hex>;``."""
    return f"typehash={TYPE_HASHES[ros_type]};".encode()


# The size of a GID in rmw_dds_common/msg/Gid: 24 bytes up to Humble, 16 from Iron on (the DDS
# GUID, then zeros). The two are different wire types under one name: a node must publish the
# size of the distribution it meets.
GID_SIZES = {"foxy": 24, "galactic": 24, "humble": 24, "iron": 16, "jazzy": 16, "kilted": 16, "rolling": 16}
NODE_NAME_LENGTH_MAX = 256  # rmw_dds_common/msg/NodeEntitiesInfo: string<=256


def discovery_types(gid_size: int) -> type:
    """``rmw_dds_common/msg/ParticipantEntitiesInfo`` with GIDs of ``gid_size`` bytes (16 or
    24): ``gid``, then ``node_entities_info_seq`` of (``node_namespace``, ``node_name``,
    ``reader_gid_seq``, ``writer_gid_seq``)."""
    if gid_size in _DISCOVERY:
        return _DISCOVERY[gid_size]
    if gid_size not in (16, 24):
        raise ConfigError(f"gid_size = {gid_size!r}: expected 16 (Iron and later) or 24 (Humble)")

    gid = types.new_class("Gid", (_idl.IdlStruct,), {"typename": "rmw_dds_common::msg::dds_::Gid_"},
                          lambda ns: ns.update({"__annotations__": {"data": _T.array[_T.uint8, gid_size]},
                                                "data": dataclasses.field(default_factory=lambda: [0] * gid_size)}))
    gid = dataclasses.dataclass(gid)
    text = _T.bounded_str[NODE_NAME_LENGTH_MAX]
    node = dataclasses.dataclass(types.new_class(
        "NodeEntitiesInfo", (_idl.IdlStruct,), {"typename": "rmw_dds_common::msg::dds_::NodeEntitiesInfo_"},
        lambda ns: ns.update({"__annotations__": {"node_namespace": text, "node_name": text,
                                                  "reader_gid_seq": _T.sequence[gid],
                                                  "writer_gid_seq": _T.sequence[gid]},
                              "node_namespace": "/", "node_name": "",
                              "reader_gid_seq": dataclasses.field(default_factory=list),
                              "writer_gid_seq": dataclasses.field(default_factory=list)})))
    info = dataclasses.dataclass(types.new_class(
        "ParticipantEntitiesInfo", (_idl.IdlStruct,),
        {"typename": "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"},
        lambda ns: ns.update({"__annotations__": {"gid": gid, "node_entities_info_seq": _T.sequence[node]},
                              "gid": dataclasses.field(default_factory=gid),
                              "node_entities_info_seq": dataclasses.field(default_factory=list)})))
    for cls in (gid, node, info):
        cls.__module__ = __name__
    info.ros_type = "rmw_dds_common/msg/ParticipantEntitiesInfo"
    info.Gid, info.NodeEntitiesInfo = gid, node
    _DISCOVERY[gid_size] = info
    return info


_DISCOVERY: dict[int, type] = {}


def gid(guid: bytes, gid_size: int):
    """The ``Gid`` of a DDS GUID (16 bytes), zero-padded to ``gid_size`` as rmw_cyclonedds does."""
    cls = discovery_types(gid_size).Gid
    return cls(data=list(guid) + [0] * (gid_size - len(guid)))
