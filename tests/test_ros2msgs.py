"""The node's ROS 2 messages as DDS types: ROS 2's names, and CDR byte for byte as rosbags'
ROS 2 serializer writes it, for every type (seeded random values, Hypothesis)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rosbags.typesys import Stores, get_typestore

from swmr.formats import ros2msgs as msgs
from swmr.formats import rosio

STORE = get_typestore(Stores.ROS2_HUMBLE)
ALL = sorted(msgs.TYPES)
_INTS = {"byte": (0, 255), "int8": (-128, 127), "uint8": (0, 255), "int16": (-2**15, 2**15 - 1),
         "uint16": (0, 2**16 - 1), "int32": (-2**31, 2**31 - 1), "uint32": (0, 2**32 - 1),
         "int64": (-2**63, 2**63 - 1), "uint64": (0, 2**64 - 1)}
_NUMPY = {"byte": np.uint8, "int8": np.int8, "uint8": np.uint8, "int16": np.int16,
          "uint16": np.uint16, "int32": np.int32, "uint32": np.uint32, "int64": np.int64,
          "uint64": np.uint64, "float32": np.float32, "float64": np.float64}


def test_the_node_messages_and_everything_they_contain_are_built():
    assert set(msgs.NODE_MESSAGES) <= set(msgs.TYPES)
    assert {"std_msgs/msg/Header", "builtin_interfaces/msg/Time", "geometry_msgs/msg/Vector3",
            "std_msgs/msg/MultiArrayLayout", "diagnostic_msgs/msg/KeyValue"} <= set(msgs.TYPES)
    assert set(msgs._BASE) == set(rosio.BASE_TYPES)


@pytest.mark.parametrize("name", ALL)
def test_dds_type_names_follow_ros2(name):
    pkg, _, msg = name.split("/")
    assert msgs.TYPES[name].__idl_typename__ == f"{pkg}::msg::dds_::{msg}_"
    assert msgs.TYPES[name].ros_type == name


def test_topic_names_follow_ros2():
    assert msgs.dds_topic("/cmd_vel") == "rt/cmd_vel"
    assert msgs.dds_topic("/robot1/swmr/steer_commands") == "rt/robot1/swmr/steer_commands"
    for bad in ("cmd_vel", "/a//b", "/a/"):
        with pytest.raises(msgs.ConfigError, match="fully qualified"):
            msgs.dds_topic(bad)


@pytest.mark.parametrize("name", ALL)
def test_fields_equal_rosbags_definitions(name):
    """Field names, types, array kinds and constants in ROS order, against rosbags' own
    ROS 2 Humble definitions (an independent source)."""
    consts, fields = STORE.fielddefs[name]
    ours = [f for f in rosio.msg_fields(name) if f.value is None]
    assert [f.name for f in ours] == [f[0] for f in fields]
    for f, (fname, (kind, spec)) in zip(ours, fields):
        if kind.name == "BASE":
            assert (f.type, f.array) == (spec[0], None), fname
        elif kind.name == "NAME":
            assert (f.type, f.array) == (spec, None), fname
        else:  # SEQUENCE (0) or ARRAY (n)
            (inner_kind, inner), size = spec
            inner_name = inner[0] if inner_kind.name == "BASE" else inner
            assert (f.type, f.array) == (inner_name, size if kind.name == "ARRAY" else 0), fname
    ours_c = [(f.name, f.type, int(f.value)) for f in rosio.msg_fields(name) if f.value is not None]
    assert ours_c == [(c[0], c[1], c[2]) for c in consts]


def _values(name, draw):
    """A random value tree for message ``name``."""
    out = {}
    for f in rosio.msg_fields(name):
        if f.value is not None:
            continue

        def one():
            if f.type == "string":
                return draw(st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"),
                                    max_size=6))
            if f.type in _INTS:
                lo, hi = _INTS[f.type]
                return draw(st.integers(lo, hi))
            if f.type in ("float32", "float64"):
                return draw(st.floats(width=32 if f.type == "float32" else 64))
            return _values(f.type, draw)

        if f.array is None:
            out[f.name] = one()
        else:
            size = f.array or draw(st.integers(0, 4))
            out[f.name] = [one() for _ in range(size)]
    return out


def _ours(name, tree):
    cls = msgs.TYPES[name]
    kw = {}
    for f in rosio.msg_fields(name):
        if f.value is not None:
            continue
        v = tree[f.name]
        if f.type in msgs.TYPES:
            v = [_ours(f.type, x) for x in v] if f.array is not None else _ours(f.type, v)
        kw[f.name] = v
    return cls(**kw)


def _rosbags(name, tree):
    cls = STORE.types[name]
    kw = {}
    for f in rosio.msg_fields(name):
        if f.value is not None:
            continue
        v = tree[f.name]
        if f.type in msgs.TYPES:
            v = [_rosbags(f.type, x) for x in v] if f.array is not None else _rosbags(f.type, v)
        elif f.type == "byte":  # rosbags packs a ROS 2 byte (IDL octet) as signed: same bits
            v = np.array(v, dtype=np.uint8).view(np.int8) if f.array is not None else (v - 256 if v > 127 else v)
        elif f.array is not None and f.type != "string":
            v = np.array(v, dtype=_NUMPY[f.type])
        kw[f.name] = v
    return cls(**kw)


@pytest.mark.parametrize("name", ALL)
@settings(max_examples=60)
@given(data=st.data())
def test_cdr_equals_rosbags_byte_for_byte(name, data):
    tree = _values(name, data.draw)
    ours = _ours(name, tree).serialize()
    theirs = bytes(STORE.serialize_cdr(_rosbags(name, tree), name))
    assert ours[:4] == b"\x00\x01\x00\x00"  # CDR little endian (XCDR1), as ROS 2
    assert ours == theirs
    # and back: rosbags' bytes decode to the same message
    assert msgs.TYPES[name].deserialize(theirs).serialize() == ours


def test_a_known_twist_is_laid_out_as_ros2_cdr():
    tw = msgs.Twist(linear=msgs.Vector3(x=1.0, y=2.0, z=3.0), angular=msgs.Vector3(x=0.0, y=0.0, z=0.5))
    raw = tw.serialize()
    assert raw[:4] == b"\x00\x01\x00\x00" and len(raw) == 4 + 6 * 8
    assert np.frombuffer(raw[4:], "<f8").tolist() == [1.0, 2.0, 3.0, 0.0, 0.0, 0.5]


def test_defaults_and_constants():
    assert msgs.DiagnosticStatus.ERROR == 2 and msgs.DiagnosticStatus().level == 0
    odom = msgs.Odometry()
    assert len(odom.pose.covariance) == 36 and all(c == 0.0 for c in odom.twist.covariance)
    assert msgs.JointState().name == [] and msgs.JointState().name is not msgs.JointState().name
    t = msgs.stamp(1_700_000_000_123_456_789)
    assert (t.sec, t.nanosec) == (1_700_000_000, 123_456_789)


@pytest.mark.parametrize("name", sorted(rosio.MSGDEFS))
def test_mcap_schemas_are_built_from_the_same_definitions(name):
    assert rosio.MSGDEFS[name] == rosio.msgdef(name)
    text = rosio.msgdef(name)
    assert text.startswith(rosio.MESSAGES[name])
    # every message used is defined once after the main one
    used = {f.type for f in rosio.msg_fields(name) if f.type not in rosio.BASE_TYPES}
    for u in used:
        pkg, _, msg = u.split("/")
        assert text.count(f"MSG: {pkg}/{msg}\n") == 1


def test_rosbags_reads_the_mcap_schemas():
    from rosbags.typesys import get_types_from_msg

    for name in msgs.NODE_MESSAGES:
        types = get_types_from_msg(rosio.msgdef(name).split("=" * 80)[0], name)
        assert list(types) == [name]
        assert [f[0] for f in types[name][1]] == [f[0] for f in STORE.fielddefs[name][1]]


def test_float_values_survive_exactly():
    values = [math.pi, -0.0, 5e-324, 1.7976931348623157e308, math.inf]
    arr = msgs.Float64MultiArray(data=values)
    back = msgs.Float64MultiArray.deserialize(arr.serialize())
    assert [v.hex() for v in back.data] == [v.hex() for v in values]
