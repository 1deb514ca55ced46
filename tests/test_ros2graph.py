"""The node in the ROS 2 graph, as rmw_cyclonedds puts a node on the wire: the participant's
USER_DATA ``enclave=/;``, each endpoint's ``typehash=RIHS01_...;`` (checked against rosbags'
RIHS01 computation), and one ParticipantEntitiesInfo on ``ros_discovery_info`` (reliable,
transient local, keep last 1) naming the node and the GIDs of its endpoints, 16 bytes from Iron
on and 24 up to Humble (checked against rosbags' Jazzy and Humble type stores)."""

import time

import pytest

pytest.importorskip("cyclonedds")
import ros2kit as kit  # noqa: E402
from cyclonedds.builtin import (  # noqa: E402
    BuiltinDataReader, BuiltinTopicDcpsParticipant, BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription,
)
from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

import swmr  # noqa: E402
from swmr.formats import ros2msgs as msgs  # noqa: E402
from swmr.front import ros2node  # noqa: E402
from swmr.front.ros2node import NodeConfig, Ros2Node  # noqa: E402


def test_type_hashes_are_rosbags_rihs01():
    typesys = pytest.importorskip("rosbags.typesys")
    store = typesys.get_typestore(typesys.Stores.ROS2_JAZZY)
    for name, value in msgs.TYPE_HASHES.items():
        assert store.hash_rihs01(name) == value, name
    assert msgs.user_data("geometry_msgs/msg/Twist") == (
        b"typehash=RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a;")
    assert set(msgs.TYPE_HASHES) >= {t.ros_type for t in (msgs.Twist, msgs.TwistStamped, msgs.JointState,
                                                            msgs.Float64MultiArray, msgs.Odometry, msgs.DiagnosticArray)}
    assert ros2node.GID_SIZES == msgs.GID_SIZES


@pytest.mark.parametrize("store_name, size", [("ROS2_JAZZY", 16), ("ROS2_HUMBLE", 24)])
def test_participant_entities_info_is_rmw_dds_commons(store_name, size):
    typesys = pytest.importorskip("rosbags.typesys")
    store = typesys.get_typestore(getattr(typesys.Stores, store_name))
    info = msgs.discovery_types(size)
    sample = info(gid=msgs.gid(bytes(range(16)), size), node_entities_info_seq=[info.NodeEntitiesInfo(
        node_namespace="/robot1", node_name="swmr", reader_gid_seq=[msgs.gid(b"r" * 16, size)],
        writer_gid_seq=[msgs.gid(b"w" * 16, size), msgs.gid(b"v" * 16, size)])])
    got = store.deserialize_cdr(sample.serialize(), "rmw_dds_common/msg/ParticipantEntitiesInfo")
    assert bytes(got.gid.data) == bytes(range(16)) + bytes(size - 16)
    node = got.node_entities_info_seq[0]
    assert (node.node_namespace, node.node_name) == ("/robot1", "swmr")
    assert [bytes(g.data)[:16] for g in node.writer_gid_seq] == [b"w" * 16, b"v" * 16]
    assert store.serialize_cdr(got, "rmw_dds_common/msg/ParticipantEntitiesInfo") == sample.serialize()


def _take_until(reader, pred, timeout=5.0):
    got, t_end = [], time.monotonic() + timeout
    while time.monotonic() < t_end:
        got += reader.take(256)
        if pred(got):
            return got
        time.sleep(0.05)
    return got


@pytest.mark.parametrize("distro, size, remap, namespace", [
    ("jazzy", 16, (), "/"), ("humble", 24, ("__node:=base_ctrl",), "/robot1")])
def test_the_node_is_in_the_ros2_graph(mpo700, distro, size, remap, namespace):
    domain = kit.next_domain()
    cfg = NodeConfig(domain_id=domain, localhost=True, ros_distro=distro, remap=remap, namespace=namespace)
    peers = kit.Peers(domain, cfg.topics)  # makes the localhost domain in this process
    node = Ros2Node(mpo700, swmr.ControllerParams(dt=0.01), cfg)
    p = peers.participant
    own = node.participant.guid
    parts = _take_until(BuiltinDataReader(p, BuiltinTopicDcpsParticipant), lambda g: any(s.key == own for s in g))
    (mine,) = [s for s in parts if s.key == own]
    assert mine.qos[Policy.Userdata].data == b"enclave=/;"
    pubs = _take_until(BuiltinDataReader(p, BuiltinTopicDcpsPublication),
                       lambda g: sum(s.participant_key == own for s in g) >= 6)
    subs = _take_until(BuiltinDataReader(p, BuiltinTopicDcpsSubscription),
                       lambda g: sum(s.participant_key == own for s in g) >= 2)
    writers = {s.topic_name: s for s in pubs if s.participant_key == own}
    # (the node's readers of the DCPS built-in topics are local to its process, not on the wire)
    readers = {s.topic_name: s for s in subs if s.participant_key == own and not s.topic_name.startswith("DCPS")}
    assert set(writers) == {msgs.dds_topic(cfg.topics[k]) for k in node.writers} | {"ros_discovery_info"}
    assert set(readers) == {msgs.dds_topic(cfg.topics[k]) for k in node.readers}
    for ep in list(writers.values()) + list(readers.values()):
        name = ros2node._ros_type(ep.type_name)
        assert ep.qos[Policy.Userdata].data == f"typehash={msgs.TYPE_HASHES[name]};".encode(), ep.topic_name
    # A monitor joining late (transient local) gets the node's entry.
    info_type = msgs.discovery_types(size)
    q = Qos(Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)), Policy.History.KeepLast(1),
            Policy.Durability.TransientLocal, Policy.DataRepresentation(use_cdrv0_representation=True))
    reader = DataReader(p, Topic(p, "ros_discovery_info", info_type, qos=q), qos=q)
    (info,) = _take_until(reader, lambda g: len(g) >= 1)[-1:]
    assert bytes(info.gid.data) == own.bytes + bytes(size - 16)
    (entry,) = info.node_entities_info_seq
    assert entry.node_namespace == namespace and entry.node_name == cfg.node_name
    assert cfg.node_name == ("base_ctrl" if remap else "swmr")
    as_gid = lambda key: own.bytes[:0] + key.bytes + bytes(size - 16)  # noqa: E731
    assert sorted(bytes(g.data) for g in entry.writer_gid_seq) == sorted(
        as_gid(s.key) for t, s in writers.items() if t != "ros_discovery_info")
    assert sorted(bytes(g.data) for g in entry.reader_gid_seq) == sorted(as_gid(s.key) for s in readers.values())
    wq = writers["ros_discovery_info"].qos
    assert wq[Policy.Durability] == Policy.Durability.TransientLocal and wq[Policy.History] == Policy.History.KeepLast(1)
    del node
    peers.stop()


def test_bad_ros_distro_names_the_valid_ones():
    with pytest.raises(swmr.ConfigError, match="ros_distro = 'hum': expected one of foxy, galactic, humble"):
        NodeConfig(domain_id=0, ros_distro="hum")


def test_ros_distro_from_the_environment(monkeypatch):
    monkeypatch.setenv("ROS_DISTRO", "humble")
    assert NodeConfig(domain_id=0).gid_size == 24
    monkeypatch.setenv("ROS_DISTRO", "jazzy")
    assert NodeConfig(domain_id=0).gid_size == 16
    monkeypatch.delenv("ROS_DISTRO")
    assert NodeConfig(domain_id=0).ros_distro == "jazzy"
