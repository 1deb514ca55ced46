"""What the live node takes in, without DDS: the bounded CDR decoders against Cyclone DDS's
serializer, malformed and oversized samples, the per-period byte budget, TwistStamped stamps
and frames, problems counted and logged once, node names and diagnostic names, and the
discovery configuration from the ROS_* variables as rmw_cyclonedds builds it."""

import logging
import math
import struct

import pytest

import swmr
from swmr.formats import cdr
from swmr.front.ros2node import (
    LOCALHOST_CONFIG, OK, WARN, NodeConfig, NodeCore, _within_budget, dds_config, diagnose,
    discovery_from_env, node_name_from_remap, resolve_topics,
)

msgs = pytest.importorskip("swmr.formats.ros2msgs")


def _js(names, position, velocity, effort=(), frame="base", stamp=1_700_000_000_123_456_789):
    return msgs.JointState(header=msgs.header(stamp, frame), name=list(names), position=list(position),
                           velocity=list(velocity), effort=list(effort))


# -- the decoders ---------------------------------------------------------------------------------
@pytest.mark.parametrize("n_names, n_pos, n_vel, n_eff", [(0, 0, 0, 0), (8, 8, 8, 0), (3, 0, 3, 3), (5, 5, 0, 1)])
def test_joint_state_decodes_as_cyclone_serializes(n_names, n_pos, n_vel, n_eff):
    names = [f"joint_{'x' * i}" for i in range(n_names)]  # every string length mod 4
    pos, vel = [0.5 * i - 1.0 for i in range(n_pos)], [math.pi * i for i in range(n_vel)]
    data = _js(names, pos, vel, [7.0] * n_eff).serialize()
    assert cdr.decode_joint_state(data) == (names, tuple(pos), tuple(vel))


def test_twist_and_twist_stamped_decode_as_cyclone_serializes():
    tw = msgs.Twist(linear=msgs.Vector3(x=0.25, y=-0.5, z=9.0), angular=msgs.Vector3(x=8.0, y=7.0, z=1.5))
    assert cdr.decode_twist(tw.serialize()) == (0.25, -0.5, 1.5)
    for frame in ("", "b", "base_link", "odom123"):  # the header's padding before the doubles
        ts = msgs.TwistStamped(header=msgs.header(12_000_000_345, frame), twist=tw)
        assert cdr.decode_twist_stamped(ts.serialize()) == (12_000_000_345, frame, (0.25, -0.5, 1.5))


def test_big_endian_is_read_too():
    body = struct.pack(">6d", 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
    assert cdr.decode_twist(b"\x00\x00\x00\x00" + body) == (1.0, 2.0, 6.0)


@pytest.mark.parametrize("mutate, kind", [
    (lambda b: b[:3], "truncated"),
    (lambda b: b"\x00\x07" + b[2:], "encoding"),  # XCDR2
    (lambda b: b[:-9], "truncated"),  # the last velocity cut
    (lambda b: b[:20] + struct.pack("<I", 10**9) + b[24:], "truncated"),  # 1e9 names declared
    (lambda b: b[:8] + struct.pack("<I", 2_000_000_000) + b[12:], "stamp"),  # nanosec >= 1e9
    (lambda b: b[:12] + struct.pack("<I", 0) + b[16:], "string"),  # a string without its NUL
])
def test_malformed_samples_raise_one_error_naming_the_kind(mutate, kind):
    data = _js(["a", "b"], [1.0, 2.0], [3.0, 4.0], frame="fr").serialize()
    with pytest.raises(cdr.CdrError) as info:
        cdr.decode_joint_state(mutate(data))
    assert info.value.kind == kind


def test_a_sample_declaring_huge_counts_fails_fast_without_allocating():
    head = b"\x00\x01\x00\x00" + struct.pack("<iI", 0, 0) + struct.pack("<I", 1) + b"\x00\x00\x00\x00"
    import time

    t0 = time.perf_counter()
    for count in (2**32 - 1, 10**9, 10**6):
        with pytest.raises(cdr.CdrError, match="truncated"):
            cdr.decode_joint_state(head + struct.pack("<I", 0) + struct.pack("<I", count) + b"\x00" * 64)
    assert time.perf_counter() - t0 < 0.05


def test_the_byte_budget_keeps_the_newest_samples():
    samples = [(b"x" * n, k) for k, n in enumerate([100, 300, 200, 50])]
    kept, skipped = _within_budget(samples, 260)
    assert [k for _, k in kept] == [2, 3] and skipped == 2
    assert _within_budget(samples, 10_000) == (samples, 0)
    assert _within_budget(samples, 10) == ([], 4)


# -- TwistStamped, problems -----------------------------------------------------------------------
@pytest.fixture
def core(mpo700):
    return NodeCore(mpo700, swmr.ControllerParams(), NodeConfig(domain_id=0, stamped=True, cmd_vel_timeout=0.5))


def test_stale_future_and_foreign_frame_twist_stamped_are_rejected(core, caplog):
    now = 1_700_000_000_000_000_000
    with caplog.at_level(logging.WARNING, logger="swmr.ros2"):
        assert core.command_stamped((0.1, 0.0, 0.0), now - 400_000_000, "base_link", now, 1.0)
        assert core.command_stamped((0.2, 0.0, 0.0), 0, "", now, 1.0)  # zero stamp: "now"
        for k in range(5):
            assert not core.command_stamped((9.0, 0.0, 0.0), now - 600_000_000, "base_link", now, 1.0)
        assert not core.command_stamped((9.0, 0.0, 0.0), now + 2_000_000_000, "base_link", now, 1.0)
        assert not core.command_stamped((9.0, 0.0, 0.0), now, "odom", now, 1.0)
    assert core.counts["cmd_vel"] == 2 and core.counts["cmd_vel_stale"] == 6
    assert core.counts["cmd_vel_wrong_frame"] == 1
    assert core._twist == (0.2, 0.0, 0.0) and core._twist_stamp == now
    lines = [r.getMessage() for r in caplog.records]
    assert len(lines) == 2  # once per kind
    assert "cmd_vel_stale" in lines[0] and "cmd_vel_timeout = 0.5 s" in lines[0]
    assert "'odom'" in lines[1]


def test_no_stamp_check_with_an_infinite_timeout(mpo700):
    core = NodeCore(mpo700, swmr.ControllerParams(), NodeConfig(domain_id=0, stamped=True, cmd_vel_timeout=math.inf))
    assert core.command_stamped((0.1, 0.0, 0.0), 5, "base_link", 10**19, 0.0)


def test_a_dropped_sample_warns_for_a_while_then_clears(core, mpo700):
    nm = list(mpo700.steer_joint_names) + list(mpo700.drive_joint_names)
    core.joint_states(nm, [0.0] * 8, [0.0] * 8, 0.0)
    core.step(0.0, twist=(0.0, 0.0, 0.0))
    assert diagnose(core, now=0.0).level == OK
    core.problem("joint_states_oversized", "test", t=1.0)
    d = diagnose(core, now=2.5)
    assert d.level == WARN and "input samples dropped" in d.message
    assert dict(d.values)["joint_states_oversized"] == "1"
    assert diagnose(core, now=3.5).level == OK
    core.mismatches = ("/cmd_vel: a publisher of geometry_msgs/msg/TwistStamped",)
    assert diagnose(core, now=10.0).level == WARN and "TwistStamped" in diagnose(core, now=10.0).message


# -- names ------------------------------------------------------------------------------------------
def test_node_name_and_diagnostic_name_as_ros2():
    assert node_name_from_remap([]) == "swmr"
    assert node_name_from_remap(["__node:=front", "cmd_vel:=/x", "__node:=rear"]) == "rear"
    a = NodeConfig(domain_id=0)
    b = NodeConfig(domain_id=0, namespace="/robot1")
    c = NodeConfig(domain_id=0, remap=["__ns:=/r2", "__node:=base_ctrl"])
    assert (a.node_fqn, b.node_fqn, c.node_fqn) == ("/swmr", "/robot1/swmr", "/r2/base_ctrl")
    assert a.diagnostic_name == "swmr: controller" and b.diagnostic_name == "robot1/swmr: controller"
    assert len({a.diagnostic_name, b.diagnostic_name, c.diagnostic_name}) == 3
    assert resolve_topics("/", ["__node:=x"])["cmd_vel"] == "/cmd_vel"
    for bad in ("9x", "a/b", "a b"):
        with pytest.raises(swmr.ConfigError, match="node name"):
            NodeConfig(domain_id=0, remap=[f"__node:={bad}"])


@pytest.mark.parametrize("kwargs, match", [
    ({"cmd_vel_timeout": 0.0}, "cmd_vel_timeout = 0.0: expected a number > 0"),
    ({"cmd_vel_timeout": math.nan}, "cmd_vel_timeout = nan"),
    ({"max_sample_size": 10}, r"max_sample_size = 10: expected an integer in \[256, 16777216\]"),
    ({"max_sample_size": 2**30}, "max_sample_size"),
])
def test_bad_input_options_name_the_value_and_range(kwargs, match):
    with pytest.raises(swmr.ConfigError, match=match):
        NodeConfig(domain_id=0, **kwargs)


# -- discovery configuration ------------------------------------------------------------------
def test_discovery_variables_as_rcl_reads_them():
    assert discovery_from_env({}) == ("SUBNET", (), ())
    assert discovery_from_env({"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF", "ROS_STATIC_PEERS": "a"})[:2] == ("OFF", ())
    rng, peers, warn = discovery_from_env({"ROS_STATIC_PEERS": "10.0.0.2;;robot.local;" + "x" * 300})
    assert rng == "SUBNET" and peers == ("10.0.0.2", "robot.local") and "300 characters" in warn[0]
    rng, peers, warn = discovery_from_env({"ROS_LOCALHOST_ONLY": "1", "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET",
                                           "ROS_STATIC_PEERS": "10.0.0.2"})
    assert (rng, peers) == ("LOCALHOST", ()) and "ROS_LOCALHOST_ONLY" in warn[0]
    assert discovery_from_env({"ROS_LOCALHOST_ONLY": "0"})[0] == "SUBNET"
    rng, _, warn = discovery_from_env({"ROS_AUTOMATIC_DISCOVERY_RANGE": "local"})
    assert rng == "LOCALHOST" and "assuming LOCALHOST" in warn[0]
    assert discovery_from_env({"ROS_AUTOMATIC_DISCOVERY_RANGE": "SYSTEM_DEFAULT", "ROS_STATIC_PEERS": "h"})[1] == ()


def test_dds_configuration_as_rmw_cyclonedds_builds_it_then_cyclonedds_uri():
    assert dds_config(False, {}) == (None, ())
    assert dds_config(False, {"CYCLONEDDS_URI": "file:///x.xml"}) == (None, ())  # Cyclone reads it
    xml, _ = dds_config(False, {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_STATIC_PEERS": "10.1.2.3"})
    assert "<AllowMulticast>false</AllowMulticast>" in xml and "<MaxAutoParticipantIndex>32<" in xml
    assert '<Peer address="localhost"/><Peer address="10.1.2.3"/>' in xml
    xml, _ = dds_config(False, {"ROS_STATIC_PEERS": 'a"b'})
    assert "AllowMulticast" not in xml and '<Peer address="a&quot;b"/>' in xml
    xml, _ = dds_config(False, {"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"})
    assert "<ParticipantIndex>none</ParticipantIndex><Tag>ros_discovery_off_" in xml and "Peer" not in xml
    xml, _ = dds_config(True, {"CYCLONEDDS_URI": "file:///etc/dds.xml"})
    assert xml == LOCALHOST_CONFIG + ",file:///etc/dds.xml"  # --localhost composes; the user's file last
    assert dds_config(False, {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SYSTEM_DEFAULT", "ROS_STATIC_PEERS": "h"})[0] is None


# -- the encoders of what the node publishes ---------------------------------------------------------
@pytest.mark.parametrize("frame, names", [("", []), ("b", ["a"]), ("base_link", ["fl_steer", "fr_steer", "x", "yy"]),
                                          ("robot1/base_link", [f"j{'x' * i}" for i in range(7)])])
def test_encoders_equal_cyclone_dds_serializer_byte_for_byte(frame, names):
    import random

    rng = random.Random(len(names))
    n = len(names)
    stamp = 1_700_000_000_000_000_000 + rng.randrange(10**9)
    pos, vel = [rng.uniform(-9, 9) for _ in range(n)], [rng.uniform(-9, 9) for _ in range(n)]
    assert cdr.joint_state_encoder(frame, names)(stamp, pos, vel) == _js(names, pos, vel, frame=frame,
                                                                         stamp=stamp).serialize()
    arr = msgs.Float64MultiArray(layout=msgs.MultiArrayLayout(
        dim=[msgs.MultiArrayDimension(label="wheels", size=n, stride=n)], data_offset=0), data=pos)
    assert cdr.float64_multi_array_encoder("wheels", n)(pos) == arr.serialize()
    values = [rng.uniform(-1, 1) for _ in range(85)]
    odom = msgs.Odometry(
        header=msgs.header(stamp, frame), child_frame_id=frame + "_child",
        pose=msgs.PoseWithCovariance(pose=msgs.Pose(position=msgs.Point(x=values[0], y=values[1], z=values[2]),
                                                    orientation=msgs.Quaternion(x=values[3], y=values[4], z=values[5],
                                                                                w=values[6])),
                                     covariance=values[7:43]),
        twist=msgs.TwistWithCovariance(twist=msgs.Twist(linear=msgs.Vector3(x=values[43], y=values[44], z=values[45]),
                                                        angular=msgs.Vector3(x=values[46], y=values[47], z=values[48])),
                                       covariance=values[49:85]))
    assert cdr.odometry_encoder(frame, frame + "_child")(stamp, values) == odom.serialize()
    tf = msgs.TFMessage(transforms=[msgs.TransformStamped(
        header=msgs.header(stamp, frame), child_frame_id="c" * n,
        transform=msgs.Transform(translation=msgs.Vector3(x=values[0], y=values[1], z=values[2]),
                                 rotation=msgs.Quaternion(x=values[3], y=values[4], z=values[5], w=values[6])))])
    assert cdr.tf_encoder(frame, "c" * n)(stamp, values[:3], values[3:7]) == tf.serialize()
    # and the node reads back what it writes
    assert cdr.decode_joint_state(cdr.joint_state_encoder(frame, names)(stamp, pos, vel)) == (names, tuple(pos),
                                                                                              tuple(vel))
