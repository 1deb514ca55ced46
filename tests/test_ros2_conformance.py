"""Conformance against an rmw-like peer: tests/conformance/rmw_peer.c, built here on Debian's
Cyclone DDS 0.10 (``cyclonedds-dev``, ``cyclonedds-tools``: the series ROS 2 Humble and Jazzy
ship), puts on the wire what rmw_cyclonedds does (enclave, type hashes, rmw's QoS, types
without type information, plain CDR) and plays joint_state_broadcaster (NaN drive
positions), two forward_command_controllers, teleop and a Nav2 odom/TF reader; the node, as
`swmr ros2` in the ros2_control setup of the how-to, is matched and driven through it. Skipped
where the C library is missing, except in CI (``.ci/run`` installs it)."""

import json
import os
import shutil
import subprocess
import sys

import pytest

pytest.importorskip("cyclonedds")
import ros2kit as kit  # noqa: E402

from swmr.formats import ros2msgs as msgs  # noqa: E402
from swmr.front.ros2node import LOCALHOST_CONFIG, _ros_type  # noqa: E402

HERE = os.path.join(os.path.dirname(__file__), "conformance")
HASHES = ["geometry_msgs/msg/Twist", "sensor_msgs/msg/JointState", "std_msgs/msg/Float64MultiArray",
          "nav_msgs/msg/Odometry", "tf2_msgs/msg/TFMessage", "rmw_dds_common/msg/ParticipantEntitiesInfo"]


@pytest.fixture(scope="module")
def peer(tmp_path_factory):
    cc, idlc = shutil.which("cc") or shutil.which("gcc"), shutil.which("idlc")
    if not (cc and idlc and os.path.exists("/usr/include/dds/dds.h")):
        if os.environ.get("CI"):
            pytest.fail("the conformance peer needs cyclonedds-dev and cyclonedds-tools (apt-get install)")
        pytest.skip("no Cyclone DDS C library (apt-get install cyclonedds-dev cyclonedds-tools)")
    out = tmp_path_factory.mktemp("rmw_peer")
    subprocess.run([idlc, "-t", "-o", str(out), os.path.join(HERE, "ros2.idl")], check=True, capture_output=True)
    exe = out / "rmw_peer"
    subprocess.run([cc, "-O1", "-Wall", "-Werror", "-o", str(exe), os.path.join(HERE, "rmw_peer.c"),
                    str(out / "ros2.c"), "-I", str(out), "-lddsc", "-lm"], check=True, capture_output=True)
    return exe


def test_the_node_in_a_ros2_control_system_as_rmw_cyclonedds_puts_it_on_the_wire(peer):
    domain = kit.next_domain()
    node = subprocess.Popen(
        [sys.executable, "-m", "swmr", "ros2", "--localhost", "--domain-id", str(domain), "--dt", "0.01",
         "--config", "robust", "--duration", "9", "--brake-time", "0.2",
         "--ros-args", "-r", "swmr/steer_commands:=/steer_position_controller/commands",
         "-r", "swmr/drive_commands:=/drive_velocity_controller/commands"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        run = subprocess.run([str(peer), str(domain), "5", *(msgs.TYPE_HASHES[t] for t in HASHES)],
                             capture_output=True, text=True, timeout=60,
                             env={**os.environ, "CYCLONEDDS_URI": LOCALHOST_CONFIG})
    finally:
        node.kill()
        _, err = node.communicate(timeout=20)
    assert run.returncode == 0, run.stderr
    seen = json.loads(run.stdout)
    # Driven through the controllers: commands of 4 wheels at the node's rate, moving.
    assert seen["steer_commands"] > 150 and seen["drive_commands"] > 150, seen
    assert seen["bad_steer"] == seen["bad_drive"] == 0
    assert min(abs(v) for v in seen["last_drive"]) > 1.0  # teleop's 0.3 m/s: some 3 rad/s
    # Nav2's odometry and the TF it needs, from the NaN-drive-position joint states.
    assert seen["odom"] > 100 and seen["tf"] > 100
    assert (seen["odom_frame"], seen["odom_child"]) == ("odom", "base_link") == (seen["tf_frame"], seen["tf_child"])
    assert seen["odom_x"] > 0.3 and abs(seen["tf_x"] - seen["odom_x"]) < 0.05
    # The node in rmw's graph cache: its enclave, its entry, its endpoints' type hashes.
    assert seen["node_enclave"] == "enclave=/;"
    assert (seen["node_name"], seen["node_namespace"]) == ("swmr", "/") and seen["discovery_samples"] >= 1
    assert (seen["node_readers"], seen["node_writers"]) == (2, 6)
    endpoints = [e.split("|") for e in seen["endpoints"]]
    assert len(endpoints) == 9  # 2 readers, 6 writers, ros_discovery_info
    for where, dds_type, user_data in endpoints:
        assert user_data == f"typehash={msgs.TYPE_HASHES[_ros_type(dds_type)]};", where
    assert {w for w, _, _ in endpoints} >= {"reader rt/cmd_vel", "reader rt/joint_states",
                                            "writer rt/steer_position_controller/commands",
                                            "writer rt/drive_velocity_controller/commands", "writer rt/tf"}
    assert "Traceback" not in err
