"""The live node on real DDS, loopback only (Cyclone DDS on 127.0.0.1, no multicast), a domain id
per test: the paper's benchmark as cmd_vel at 40 Hz against an ideal joint plant answering
joint_states, bit for bit against the controller offline; timeouts, malformed messages,
missing and reordered joints, restart; the CLI under SIGINT/SIGTERM, its log replayed.
Every loop is bounded in time."""

import dataclasses
import math
import os
import pathlib
import signal
import struct
import subprocess
import sys
import threading
import time

import pytest
import ros2kit as kit
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as T
from cyclonedds.pub import DataWriter
from cyclonedds.topic import Topic

import swmr
import swmr.front.compare
from swmr.front.ros2node import LOCALHOST_CONFIG, NodeConfig, Ros2Node

Status = swmr.Status
ROOT = pathlib.Path(__file__).parent.parent


def start_node(model, params, *, peers=None, answer=None, joints=None, **config):
    """A node in a thread of this process and its peers; returns (node, peers, steps, stop, thread)."""
    domain = kit.next_domain()
    cfg = NodeConfig(domain_id=domain, localhost=True, brake_time=0.3, **config)
    steps = []
    node = Ros2Node(model, params, cfg, on_step=steps.append, joints=joints)
    peers = peers or kit.Peers(domain, cfg.topics, stamped=cfg.stamped)
    peers.plant_answer = answer or kit.ideal_answer(model)
    peers.start()
    stop = threading.Event()
    thread = threading.Thread(target=node.run, args=(stop, 20.0), daemon=True)
    thread.start()
    kit.kick(peers, model, [0.0] * model.num_wheels, lambda: node.core.started)
    return node, peers, steps, stop, thread


def finish(node, peers, stop, thread):
    stop.set()
    thread.join(timeout=5)
    assert not thread.is_alive()
    node.shutdown()
    time.sleep(0.1)
    peers.stop()


def offline(model, params, node, steps):
    """swmr.Controller fed the inputs the node recorded, step by step."""
    ctrl = swmr.Controller(model, params)
    ctrl.reset(node.core.initial_steer_angles)
    return [ctrl.step(s.twist_des, (0.0, 0.0, 0.0), s.measured) for s in steps]


@pytest.mark.parametrize("config, stamped", [("paper", False), ("robust", True)])
def test_live_benchmark_equals_the_controller_offline_bit_for_bit(mpo700, config, stamped):
    params = dataclasses.replace(swmr.front.compare.preset(config), dt=0.01)
    node, peers, steps, stop, thread = start_node(mpo700, params, stamped=stamped)
    traj = swmr.BenchmarkTrajectory(mpo700)
    sent = []

    def twist_at(t):
        sent.append(tuple(traj(t)[0]))
        return sent[-1]

    player = peers.play(twist_at, 3.0, rate=40.0)
    player.join(timeout=10)
    time.sleep(0.1)
    finish(node, peers, stop, thread)

    outs = offline(mpo700, params, node, steps)
    assert [s.out for s in steps] == outs  # the controller is deterministic: the node fed it these
    used = [s.twist_des for s in steps if s.twist_des is not None and s.twist_des != (0.0, 0.0, 0.0)]
    assert len(used) >= 60 and set(used) <= set(sent)  # what the player sent, in order
    assert [sent.index(u) for u in used] == sorted(sent.index(u) for u in used)
    # Published = offline, bit for bit, every step in order, then the zero command.
    jc = [s for _, s in peers.received["joint_commands"]]
    steer = [s for _, s in peers.received["steer_commands"]]
    drive = [s for _, s in peers.received["drive_commands"]]
    assert len(jc) == len(steps) + 1 == len(steer) == len(drive)
    drive_angles = [0.0] * 4
    for k, out in enumerate(outs):
        drive_angles = [a + params.dt * r for a, r in zip(drive_angles, out.drive_rates)]
        assert tuple(jc[k].position) == out.steer_angles + tuple(drive_angles)
        assert tuple(jc[k].velocity) == out.steer_rates + out.drive_rates
        assert tuple(steer[k].data) == out.steer_angles
        assert tuple(drive[k].data) == out.drive_rates
    assert jc[0].name == list(mpo700.steer_joint_names) + list(mpo700.drive_joint_names)
    assert steer[0].layout.dim[0].size == 4 and steer[0].layout.dim[0].stride == 4
    assert tuple(jc[-1].velocity) == (0.0,) * 8 and tuple(drive[-1].data) == (0.0,) * 4
    assert tuple(steer[-1].data) == outs[-1].steer_angles  # steering held
    assert max(abs(r) for o in outs for r in o.drive_rates) > 1.0  # the robot moved
    # The ideal plant closed the loop: the measurement is the previous command, mostly.
    echoes = sum(steps[k].measured.steer_angles == outs[k - 1].steer_angles for k in range(1, len(steps)))
    assert echoes > 0.3 * len(steps)
    odom = [s for _, s in peers.received["odom"]]
    # odom at publish_rate = 50 Hz: every other 10 ms step, each the pose of its step
    assert abs(len(odom) - len(steps) / 2) <= 2 and odom[-1].header.frame_id == "odom"
    assert odom[-1].child_frame_id == "base_link" and odom[-1].pose.covariance[0] == 1e-3
    by_stamp = {s.stamp: s for s in steps}
    for o in odom[-10:]:
        step = by_stamp[o.header.stamp.sec * 1_000_000_000 + o.header.stamp.nanosec]
        assert (o.pose.pose.position.x, o.pose.pose.position.y) == step.pose[:2]
    diag = [s for _, s in peers.received["diagnostics"]]
    assert 3 <= len(diag) and diag[-1].status[0].hardware_id == "mpo700"


def test_a_mirrored_rotated_urdf_robot_is_driven_in_its_joint_convention():
    """The MPO-700 as a URDF with a clockwise steer axis, a mirrored axle, rotated and flipped
    module frames (tests/data/urdf/mpo700_as_written.urdf) against an ideal plant answering in
    its joint convention: what the node publishes, mapped into the model's convention, is what
    the controller fed the node's inputs commands offline; the clockwise and mirrored joints
    are commanded with the opposite sign."""
    steer = ["fl_steer", "fr_steer", "rr_steer", "rl_steer"]
    model, jm = swmr.load_robot(ROOT / "tests" / "data" / "urdf" / "mpo700_as_written.urdf", steer_joints=steer,
                                drive_joints=[s.replace("steer", "drive") for s in steer], steer_accel_max=25.0,
                                with_joint_map=True)
    assert jm.steer_signs == (-1, 1, 1, -1) and jm.drive_signs == (1, -1, 1, 1)
    params = dataclasses.replace(swmr.front.compare.preset("robust"), dt=0.01)
    node, peers, steps, stop, thread = start_node(model, params, joints=jm)
    player = peers.play(lambda t: (0.4, 0.2, 0.3), 1.5, rate=40.0)
    player.join(timeout=10)
    time.sleep(0.1)
    finish(node, peers, stop, thread)
    outs = offline(model, params, node, steps)
    assert [s.out for s in steps] == outs
    # The plant's joint_states (joint positions 0 at the start) in the model's convention.
    assert node.core.initial_steer_angles == pytest.approx([jm.steer_angle_to_model(i, 0.0) for i in range(4)])
    jc = [s for _, s in peers.received["joint_commands"]]
    drive = [s for _, s in peers.received["drive_commands"]]
    assert len(jc) == len(steps) + 1 == len(drive)
    for k, out in enumerate(outs):
        q, v = jc[k].position, jc[k].velocity
        for i in range(4):
            assert jm.steer_angle_to_model(i, q[i]) == pytest.approx(out.steer_angles[i], abs=1e-12)
            assert jm.steer_signs[i] * v[i] == out.steer_rates[i]
            assert jm.drive_signs[i] * v[4 + i] == out.drive_rates[i]
            assert jm.drive_signs[i] * drive[k].data[i] == out.drive_rates[i]
    assert max(abs(r) for o in outs for r in o.drive_rates) > 1.0  # it drove
    k = max(range(len(outs)), key=lambda k: abs(outs[k].drive_rates[1]))
    assert jc[k].velocity[5] == -outs[k].drive_rates[1] != 0.0  # the mirrored fr axle
    assert jc[k].position[2] == pytest.approx(outs[k].steer_angles[2] - 1.5708)  # the rotated rr module


def test_no_cmd_vel_for_command_timeout_brakes_to_rest(mpo700):
    params = swmr.ControllerParams.robust(dt=0.01)
    node, peers, steps, stop, thread = start_node(mpo700, params)
    peers.play(lambda t: (0.3, 0.0, 0.0), 0.6).join(timeout=5)
    time.sleep(0.6 + params.command_timeout)
    finish(node, peers, stop, thread)
    moving = [k for k, s in enumerate(steps) if max(abs(r) for r in s.command.drive_rates) > 1.0]
    last_cmd = max(k for k, s in enumerate(steps) if s.twist_des == (0.3, 0.0, 0.0))
    stale = [k for k, s in enumerate(steps) if s.out.status & Status.COMMAND_STALE and k > last_cmd]
    assert moving and stale and stale[0] > moving[0]
    # the controller's clock is its steps (dt apart), not the wall clock
    assert abs((stale[0] - last_cmd) * params.dt - params.command_timeout) <= 1.5 * params.dt
    assert max(abs(r) for r in steps[-1].command.drive_rates) < 1e-3
    messages = [s.status[0].message for _, s in peers.received["diagnostics"]]
    assert any("COMMAND_STALE" in m for m in messages)


@dataclasses.dataclass
class BogusTwist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    """A wrong type under ROS 2's Twist name (a peer with a broken message definition)."""

    x: T.float64 = 0.0
    note: str = ""


def test_malformed_messages_never_stop_the_node(mpo700):
    params = swmr.ControllerParams(dt=0.01)
    node, peers, steps, stop, thread = start_node(mpo700, params)
    p = peers.participant
    bogus = None
    try:
        bogus = DataWriter(p, Topic(p, "rt/cmd_vel", BogusTwist, qos=kit.qos(10)), qos=kit.qos(10))
    except Exception:  # noqa: BLE001 - refusing the type in this process is a fine outcome too
        pass
    names = list(mpo700.steer_joint_names) + list(mpo700.drive_joint_names)
    for k in range(10):
        peers.send_twist((math.nan, 0.0, 0.0) if k % 2 else (1e308, -1e308, math.inf))
        if bogus is not None:
            bogus.write(BogusTwist(x=1.0, note="not a twist"))
        peers.js.write(kit.msgs.JointState(name=names, position=[1.0], velocity=[]))  # bad lengths
        peers.js.write(kit.msgs.JointState(name=["gripper"], position=[0.0], velocity=[0.0]))
        time.sleep(0.02)
    n_before = len(steps)
    peers.play(lambda t: (0.2, 0.0, 0.0), 0.5).join(timeout=5)
    time.sleep(0.1)
    finish(node, peers, stop, thread)
    assert thread is not None and len(steps) > n_before + 40  # still stepping at dt
    assert any(s.out.status & Status.COMMAND_REJECTED for s in steps)
    assert node.core.counts["joint_states_malformed"] >= 5 and node.core.counts["joint_states_foreign"] >= 5
    assert all(kit.finite(s.command.steer_angles + s.command.steer_rates + s.command.drive_rates) for s in steps)
    assert steps[-1].twist_des in (None, (0.0, 0.0, 0.0), (0.2, 0.0, 0.0))
    assert all(s.twist_des is None or s.twist_des[0] != 1.0 for s in steps)  # the bogus type never got in


def test_a_missing_joint_takes_the_measurement_fault_path(mpo700):
    params = swmr.ControllerParams(dt=0.01)
    node, peers, steps, stop, thread = start_node(mpo700, params, answer=kit.ideal_answer(mpo700, drop=("rr_drive",)))
    peers.play(lambda t: (0.2, 0.0, 0.1), 1.0).join(timeout=5)
    finish(node, peers, stop, thread)
    late = steps[len(steps) // 2:]
    assert all(s.out.status & Status.MEASUREMENT_FAULT for s in late)
    assert any(s.out.status & Status.MEASUREMENT_TIMEOUT for s in late)
    assert all(kit.finite(s.command.steer_angles + s.command.drive_rates) for s in steps)
    levels = [s.status[0].level for _, s in peers.received["diagnostics"]]
    assert 2 in levels  # ERROR: stopping on a lasting measurement fault


def test_reordered_and_extra_joints_are_matched_by_name(mpo700):
    params = swmr.ControllerParams(dt=0.01)
    answer = kit.ideal_answer(mpo700, order=[7, 3, 6, 2, 5, 1, 4, 0], extra=[("arm", 5.0, 5.0), ("fl_steer", 9.0, 9.0)])
    node, peers, steps, stop, thread = start_node(mpo700, params, answer=answer)
    peers.play(lambda t: (0.2, 0.1, 0.3), 1.0).join(timeout=5)
    finish(node, peers, stop, thread)
    assert not any(s.out.status & (Status.MEASUREMENT_FAULT | Status.MEASUREMENT_INCONSISTENT) for s in steps)
    assert [s.out for s in steps] == offline(mpo700, params, node, steps)
    echoes = [k for k in range(1, len(steps)) if steps[k].measured.steer_angles == steps[k - 1].out.steer_angles]
    assert len(echoes) > 0.3 * len(steps)


def test_a_restarted_node_starts_from_the_measured_joints(mpo700):
    params = swmr.ControllerParams(dt=0.01)
    node, peers, steps, stop, thread = start_node(mpo700, params)
    peers.play(lambda t: (0.1, 0.2, 0.5), 0.8).join(timeout=5)
    finish(node, peers, stop, thread)
    held = [s for _, s in peers.received["joint_commands"]][-1]
    assert tuple(held.velocity) == (0.0,) * 8
    angles = tuple(held.position[:4])
    assert max(abs(a) for a in angles) > 0.05  # the wheels were steered away from 0
    # A new node (same domain, new peers): it starts from the joints where the plant left them.
    domain = node.config.domain_id
    del node
    cfg = NodeConfig(domain_id=domain, localhost=True, brake_time=0.3)
    steps2 = []
    node2 = Ros2Node(mpo700, params, cfg, on_step=steps2.append)
    peers2 = kit.Peers(domain, cfg.topics)
    peers2.plant_answer = kit.ideal_answer(mpo700)
    peers2.start()
    stop2 = threading.Event()
    thread2 = threading.Thread(target=node2.run, args=(stop2, 20.0), daemon=True)
    thread2.start()
    kit.kick(peers2, mpo700, list(angles), lambda: node2.core.started)
    peers2.play(lambda t: (0.1, 0.2, 0.5), 0.5).join(timeout=5)
    finish(node2, peers2, stop2, thread2)
    assert node2.core.initial_steer_angles == angles
    limit = params.dt * mpo700.steer_rate_max
    assert all(abs(c - a) <= limit + 1e-12 for c, a in zip(steps2[0].command.steer_angles, angles))
    assert len(steps2) > 40 and [s.out for s in steps2] == offline(mpo700, params, node2, steps2)


# -- the command line -------------------------------------------------------------------------------
def _cli(args, **kw):
    return subprocess.Popen([sys.executable, "-m", "swmr", "ros2", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


@pytest.mark.parametrize("how, code", [("SIGINT", 130), ("SIGTERM", 0), ("duration", 0)])
def test_cli_node_stops_with_a_zero_command_and_its_log_replays(mpo700, tmp_path, how, code):
    domain = kit.next_domain()
    log = tmp_path / "live.mcap"
    args = ["--robot", "mpo700", "--config", "robust", "--dt", "0.01", "--localhost", "--domain-id",
            str(domain), "--brake-time", "0.3", "--log", str(log)]
    if how == "duration":
        args += ["--duration", "3"]
    proc = _cli(args)
    try:
        peers = kit.Peers(domain, NodeConfig(domain_id=domain).topics)
        peers.plant_answer = kit.ideal_answer(mpo700)
        peers.start()
        kit.kick(peers, mpo700, [0.0] * 4, lambda: peers.received["joint_commands"], timeout=20)
        peers.play(lambda t: (0.3, 0.0, 0.2), 1.0).join(timeout=5)
        if how != "duration":
            proc.send_signal(getattr(signal, how))
        out, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    time.sleep(0.2)
    peers.stop()
    assert proc.returncode == code, err
    assert "swmr ros2: mpo700, config robust, dt 0.01 s, domain" in err and "Traceback" not in err
    jc = [s for _, s in peers.received["joint_commands"]]
    assert len(jc) > 50 and max(abs(v) for s in jc for v in s.velocity) > 1.0
    assert tuple(jc[-1].velocity) == (0.0,) * 8 and kit.finite(jc[-1].position)
    assert tuple(peers.received["drive_commands"][-1][1].data) == (0.0,) * 4
    # The log: what was received and sent, which `swmr replay` reads.
    from rosbags.highlevel import AnyReader

    with AnyReader([log]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        first = next(reader.messages(connections=[c for c in reader.connections if c.topic == "/cmd_vel"]))
        twist = reader.deserialize(first[2], "geometry_msgs/msg/Twist")
    assert counts["/cmd_vel"] >= 35 and counts["/joint_states"] > 50
    # every command sent is logged (the first may go out before this peer's reader is matched)
    assert 0 <= counts["/swmr/joint_commands"] - len(jc) <= 3
    assert counts["/odom"] > 50 and counts["/diagnostics"] >= 2
    assert (twist.linear.x, twist.angular.z) == (0.3, 0.2)
    from swmr.front import cli

    rc = cli.main(["replay", str(log), "--no-plots", "-q", "--out", str(tmp_path / "replay")])
    assert rc == 0 and (tmp_path / "replay" / "metrics.json").exists()


def test_cli_without_the_extra_names_the_pip_line():
    code = ("import sys; sys.modules['cyclonedds'] = None; from swmr.front.cli import main; "
            "sys.exit(main(['ros2', '--duration', '0.1']))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 3
    assert 'pip install "swmr[ros2]"' in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.parametrize("args, code, match", [
    (["--robot", "nope"], 1, "--robot 'nope': neither a preset (mpo700) nor an existing robot file"),
    (["--dt", "0"], 2, "a control period must be in [0.0001, 1] s"),
    (["--domain-id", "300"], 1, "domain_id = 300: expected an integer in [0, 232]"),
    (["-r", "scan:=/x"], 1, "'scan' is not a topic of the node"),
    (["--config", "nope"], 1, "--config 'nope'"),
    (["--max-sample-size", "3"], 1, r"max_sample_size = 3: expected an integer in [256, 16777216]"),
    (["--stamped", "--cmd-vel-timeout", "0"], 1, "cmd_vel_timeout = 0.0: expected a number > 0"),
    (["-r", "__node:=9x"], 1, "node name '9x'"),
])
def test_cli_bad_input_is_one_line(args, code, match):
    proc = subprocess.run([sys.executable, "-m", "swmr", "ros2", *args], capture_output=True, text=True, timeout=60)
    assert proc.returncode == code
    assert match in proc.stderr and "Traceback" not in proc.stderr


def test_latency_benchmark_runs_with_a_tiny_count():
    proc = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "ros2_latency.py"), "--periods", "100",
                           "--dt", "0.002", "--domain-id", str(kit.next_domain())],
                          capture_output=True, text=True, timeout=120, env={**os.environ})
    assert proc.returncode == 0, proc.stderr
    assert "median" in proc.stdout and "p99" in proc.stdout and "dt = 2 ms" in proc.stdout


# -- inputs that cannot stall the loop; QoS; discovery ----------------------------------------------
_BIG_WRITER = r"""
import struct, sys, time
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.topic import Topic
from cyclonedds.util import duration
from cyclonedds._clayer import ddspy_write
from swmr.formats import ros2msgs as msgs
from swmr.front.ros2node import LOCALHOST_CONFIG

domain, n, count = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
dom = Domain(domain, LOCALHOST_CONFIG)
p = DomainParticipant(domain)
q = Qos(Policy.Reliability.Reliable(max_blocking_time=duration(seconds=5)), Policy.History.KeepLast(1),
        Policy.DataRepresentation(use_cdrv0_representation=True))
w = DataWriter(p, Topic(p, "rt/joint_states", msgs.JointState, qos=q), qos=q)
# A JointState of n names "joint_000000" (CDR built directly: the Python serializer takes seconds).
name = b"".join(struct.pack("<I", 13) + b"joint_%06d\x00" % i + b"\x00" * 3 for i in range(n))
body = struct.pack("<iI", 0, 0) + struct.pack("<I", 1) + b"\x00\x00\x00\x00" + struct.pack("<I", n) + name
body += struct.pack("<I", n) + struct.pack(f"<{n}d", *([0.0] * n))
body += struct.pack("<I", 0) + struct.pack("<I", 0)
data = b"\x00\x01\x00\x00" + body
time.sleep(1.5)  # discovery
print(len(data), flush=True)
for _ in range(count):
    ddspy_write(w._ref, data)
    time.sleep(0.3)
time.sleep(1.0)
"""


def test_huge_joint_states_delay_no_period_by_more_than_one(mpo700):
    """Three 1.7 MB joint_states (60,000 names: some 70 ms each in Cyclone DDS's Python
    decoder) from another process while the node runs at 10 ms: dropped unread, the periods
    that took them on time. (A 5.6 MB one from a reliable writer mostly loses fragments on the
    way to the best-effort reader on a loaded host: the next test hands one to the node.)"""
    params = swmr.ControllerParams(dt=0.01)
    node, peers, steps, stop, thread = start_node(mpo700, params)
    domain = node.config.domain_id
    big = subprocess.Popen([sys.executable, "-c", _BIG_WRITER, str(domain), "60000", "3"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    arrivals = []
    problem = node.core.problem
    node.core.problem = lambda kind, detail, t=None: (arrivals.append(t), problem(kind, detail, t))
    player = peers.play(lambda t: (0.2, 0.0, 0.1), 4.5)
    out, err = big.communicate(timeout=60)
    player.join(timeout=10)
    finish(node, peers, stop, thread)
    assert big.returncode == 0, err
    assert int(out.split()[0]) > 1_600_000
    assert node.core.counts.get("joint_states_oversized", 0) >= 1  # arrived, dropped unread
    # The period that took each one, and the next, started on time (at most one period late:
    # the machine is shared; decoding one took 18 periods before).
    times = [s.time for s in steps]
    assert len(steps) > 300 and arrivals
    for t in arrivals:
        k = times.index(t)
        assert times[k + 1] - times[k - 1] <= 3 * params.dt, (times[k - 1:k + 2], params.dt)
    diag = [s.status[0] for _, s in peers.received["diagnostics"]]
    assert any(d.level == 1 and "input samples dropped" in d.message for d in diag)


def test_a_5_6_mb_joint_states_taken_costs_less_than_a_period(mpo700, monkeypatch):
    """The 5.6 MB sample of 200,000 names handed to a running node at 2 ms as its reader's
    take returns it: that period is not late."""
    import types

    from swmr.front import ros2node

    n = 200_000
    names = b"".join(struct.pack("<I", 13) + b"joint_%06d\x00" % i + b"\x00" * 3 for i in range(n))
    big = (b"\x00\x01\x00\x00" + struct.pack("<iII", 0, 0, 1) + b"\x00" * 4 + struct.pack("<I", n) + names
           + struct.pack("<I", n) + bytes(8 * n) + struct.pack("<II", 0, 0))
    assert len(big) > 5_600_000
    params = swmr.ControllerParams(dt=0.002)
    node, peers, steps, stop, thread = start_node(mpo700, params)
    taken = []
    original = ros2node._take_raw

    def take(reader, limit):
        got = original(reader, limit)
        if reader is node.readers["joint_states"] and len(taken) < 2 and len(steps) > 100:
            taken.append(len(steps))
            got.append((big, types.SimpleNamespace(source_timestamp=0, valid_data=True)))
        return got

    monkeypatch.setattr(ros2node, "_take_raw", take)
    receive, spent = node._receive, []

    def timed(t, wall):
        t0 = time.perf_counter()
        receive(t, wall)
        spent.append((len(steps), time.perf_counter() - t0))

    node._receive = timed
    peers.play(lambda t: (0.2, 0.0, 0.1), 1.0).join(timeout=5)
    finish(node, peers, stop, thread)
    assert len(taken) == 2 and node.core.counts["joint_states_oversized"] == 2
    # The periods that took it spent well under a period receiving (decoding it took 1.76 s).
    assert max(dt for k, dt in spent if k in taken) < 0.5 * params.dt, [dt for k, dt in spent if k in taken]
    times = [s.time for s in steps]
    for k in taken:  # and the loop went on: the next steps came within a few periods
        assert times[k + 1] - times[k - 1] <= 5 * params.dt, times[k - 1:k + 2]


def _qos(reliable: bool, transient: bool, depth: int = 10):
    from cyclonedds.core import Policy, Qos
    from cyclonedds.util import duration

    return Qos(Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)) if reliable
               else Policy.Reliability.BestEffort,
               Policy.History.KeepLast(depth),
               Policy.Durability.TransientLocal if transient else Policy.Durability.Volatile,
               Policy.DataRepresentation(use_cdrv0_representation=True))


def test_best_effort_publishers_and_transient_local_subscribers_match(mpo700):
    """A driver's best-effort joint_states and a best-effort cmd_vel drive the node; monitors
    reading odom and /diagnostics transient local receive them."""
    from cyclonedds.sub import DataReader

    domain = kit.next_domain()
    cfg = NodeConfig(domain_id=domain, localhost=True, brake_time=0.3)
    peers = kit.Peers(domain, cfg.topics)
    p = peers.participant
    be = _qos(False, False)
    peers.js = DataWriter(p, Topic(p, "rt/joint_states", kit.msgs.JointState, qos=kit.qos(10)), qos=be)
    peers.cmd = DataWriter(p, Topic(p, "rt/cmd_vel", kit.msgs.Twist, qos=kit.qos(10)), qos=be)
    latched = _qos(True, True, 1000)
    monitors = {k: DataReader(p, Topic(p, f"rt{cfg.topics[k]}", t, qos=kit.qos(100_000)), qos=latched)
                for k, t in (("odom", kit.msgs.Odometry), ("diagnostics", kit.msgs.DiagnosticArray))}
    params = swmr.ControllerParams(dt=0.01)
    steps = []
    node = Ros2Node(mpo700, params, cfg, on_step=steps.append)
    peers.plant_answer = kit.ideal_answer(mpo700)
    peers.start()
    stop = threading.Event()
    thread = threading.Thread(target=node.run, args=(stop, 20.0), daemon=True)
    thread.start()
    kit.kick(peers, mpo700, [0.0] * 4, lambda: node.core.started)
    peers.play(lambda t: (0.3, 0.0, 0.0), 1.0).join(timeout=5)
    odom = monitors["odom"].take(1000)
    diag = monitors["diagnostics"].take(1000)
    finish(node, peers, stop, thread)
    assert sum(s.twist_des == (0.3, 0.0, 0.0) for s in steps) >= 30  # best-effort cmd_vel got in
    assert node.core.counts["joint_states"] > 50  # best-effort joint_states got in
    assert len(odom) > 30 and odom[-1].pose.pose.position.x > 0.05
    assert diag and diag[-1].status[0].name == "swmr: controller"


def test_a_twist_stamped_publisher_on_a_twist_node_is_reported_within_2_s(mpo700, caplog):
    params = swmr.ControllerParams(dt=0.01)
    with caplog.at_level("WARNING", logger="swmr.ros2"):
        node, peers, steps, stop, thread = start_node(mpo700, params)
        p = peers.participant
        t0 = time.monotonic()
        stamped = DataWriter(p, Topic(p, "rt/cmd_vel", kit.msgs.TwistStamped, qos=kit.qos(10)), qos=kit.qos(10))
        seen = None
        while time.monotonic() - t0 < 5.0 and seen is None:
            stamped.write(kit.msgs.TwistStamped(header=kit.msgs.header(time.time_ns(), "base_link")))
            time.sleep(0.05)
            peers.drain()
            for when, s in peers.received["diagnostics"]:
                if when >= t0 and "TwistStamped" in s.status[0].message:
                    seen = (when - t0, s.status[0])
                    break
        finish(node, peers, stop, thread)
    assert seen is not None and seen[0] <= 2.0, seen
    assert seen[1].level == 1 and "/cmd_vel: a publisher of geometry_msgs/msg/TwistStamped" in seen[1].message
    lines = [r.getMessage() for r in caplog.records if "TwistStamped" in r.getMessage()]
    assert len(lines) == 1 and "--stamped" in lines[0]
    assert node.core.counts["cmd_vel"] == 0  # the two never matched: nothing taken


def test_stale_twist_stamped_is_rejected_live(mpo700):
    params = swmr.ControllerParams(dt=0.01)
    node, peers, steps, stop, thread = start_node(mpo700, params, stamped=True, cmd_vel_timeout=0.2)
    tw = kit.msgs.Twist(linear=kit.msgs.Vector3(x=0.4, y=0.0, z=0.0), angular=kit.msgs.Vector3(x=0.0, y=0.0, z=0.0))
    for _ in range(20):
        peers.cmd.write(kit.msgs.TwistStamped(header=kit.msgs.header(time.time_ns() - 1_000_000_000, "base_link"), twist=tw))
        peers.cmd.write(kit.msgs.TwistStamped(header=kit.msgs.header(time.time_ns(), "map"), twist=tw))
        time.sleep(0.02)
    peers.play(lambda t: (0.1, 0.0, 0.0), 0.5).join(timeout=5)
    finish(node, peers, stop, thread)
    assert node.core.counts["cmd_vel_stale"] >= 15 and node.core.counts["cmd_vel_wrong_frame"] >= 15
    assert all(s.twist_des != (0.4, 0.0, 0.0) for s in steps)
    assert sum(s.twist_des == (0.1, 0.0, 0.0) for s in steps) >= 10


_TAG = "<CycloneDDS><Domain><Discovery><Tag>swmr_compose_test</Tag></Discovery></Domain></CycloneDDS>"


def test_localhost_composes_with_cyclonedds_uri(mpo700):
    """The node started with --localhost and a CYCLONEDDS_URI setting a domain tag: only peers
    with that tag discover it, so it took both configurations."""
    domain = kit.next_domain()
    proc = _cli(["--localhost", "--domain-id", str(domain), "--dt", "0.01", "--duration", "8",
                 "--brake-time", "0.1"], env={**os.environ, "CYCLONEDDS_URI": _TAG})
    try:
        peers = kit.Peers.__new__(kit.Peers)
        from cyclonedds.domain import Domain

        dom = Domain(domain, LOCALHOST_CONFIG + "," + _TAG)
        kit.Peers.__init__(peers, domain, NodeConfig(domain_id=domain).topics)
        peers.plant_answer = kit.ideal_answer(mpo700)
        peers.start()
        kit.kick(peers, mpo700, [0.0] * 4, lambda: peers.received["joint_commands"], timeout=20)
    finally:
        proc.kill()
        proc.communicate(timeout=20)
    peers.stop()
    del dom
    assert peers.received["joint_commands"]


# -- TF --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("namespace, option, prefix, enabled", [
    ("/", "~", "", True), ("/robot1", "~", "robot1/", True), ("/robot1", "", "", False), ("/", "/a//b", "a/b/", True)])
def test_odom_to_base_link_on_tf_as_diff_drive_controller(mpo700, namespace, option, prefix, enabled):
    params = swmr.ControllerParams(dt=0.01)
    node, peers, steps, stop, thread = start_node(mpo700, params, namespace=namespace, enable_odom_tf=enabled,
                                                  tf_frame_prefix=option)
    assert node.config.topics["tf"] == "/tf"  # absolute, as tf2 listeners read it
    peers.play(lambda t: (0.3, 0.1, 0.2), 1.0).join(timeout=5)
    finish(node, peers, stop, thread)
    tf = [s for _, s in peers.received["tf"]]
    odom = [s for _, s in peers.received["odom"]]
    assert odom[-1].header.frame_id == prefix + "odom" and odom[-1].child_frame_id == prefix + "base_link"
    if not enabled:
        assert tf == [] and "tf" not in node.writers
        return
    assert len(tf) == len(odom) > 30
    for t, o in zip(tf[-20:], odom[-20:]):
        (tr,) = t.transforms
        assert tr.header.frame_id == prefix + "odom" and tr.child_frame_id == prefix + "base_link"
        assert tr.header.stamp == o.header.stamp
        assert (tr.transform.translation.x, tr.transform.translation.y) == (o.pose.pose.position.x,
                                                                            o.pose.pose.position.y)
        assert tr.transform.rotation == o.pose.pose.orientation
    stamp = tf[-1].transforms[0].header.stamp
    (step,) = [s for s in steps if s.stamp == stamp.sec * 1_000_000_000 + stamp.nanosec]
    x, y, theta = step.pose
    assert tf[-1].transforms[0].transform.translation.x == x and abs(x) > 0.05
    assert tf[-1].transforms[0].transform.rotation.z == pytest.approx(math.sin(theta / 2))


# -- use_sim_time ------------------------------------------------------------------------------------
def test_use_sim_time_stamps_with_clock(mpo700):
    """Stamps 0 and a WARN until the first /clock, then the newest /clock (Gazebo's time, here
    from 1000 s); TwistStamped aged against it."""
    params = swmr.ControllerParams(dt=0.01)
    domain = kit.next_domain()
    cfg = NodeConfig(domain_id=domain, localhost=True, brake_time=0.3, use_sim_time=True, stamped=True)
    peers = kit.Peers(domain, cfg.topics, stamped=True)
    p = peers.participant
    be = _qos(False, False, 1)  # rclcpp's ClockQoS: best effort, keep last 1
    clock = DataWriter(p, Topic(p, "rt/clock", kit.msgs.Clock, qos=be), qos=be)
    steps = []
    node = Ros2Node(mpo700, params, cfg, on_step=steps.append)
    peers.plant_answer = kit.ideal_answer(mpo700)
    peers.start()
    stop = threading.Event()
    thread = threading.Thread(target=node.run, args=(stop, 20.0), daemon=True)
    thread.start()
    kit.kick(peers, mpo700, [0.0] * 4, lambda: node.core.started)
    time.sleep(0.3)
    peers.drain()
    before = [s for _, s in peers.received["joint_commands"]]
    waiting = [s.status[0].message for _, s in peers.received["diagnostics"]]
    sim = [1000 * 10**9]
    tw = kit.msgs.Twist(linear=kit.msgs.Vector3(x=0.3, y=0.0, z=0.0), angular=kit.msgs.Vector3())
    for k in range(60):  # 0.6 s: /clock at 100 Hz, cmd_vel stamped in sim time (and one in wall time)
        sim[0] += 10_000_000
        clock.write(kit.msgs.Clock(clock=kit.msgs.stamp(sim[0])))
        peers.cmd.write(kit.msgs.TwistStamped(header=kit.msgs.header(sim[0], "base_link"), twist=tw))
        if k == 30:
            peers.cmd.write(kit.msgs.TwistStamped(header=kit.msgs.header(time.time_ns(), "base_link"),
                                                  twist=kit.msgs.Twist(linear=kit.msgs.Vector3(x=0.9))))
        time.sleep(0.01)
    stop.set()
    thread.join(timeout=5)
    node.shutdown()
    time.sleep(0.1)
    peers.stop()
    assert before and all(s.header.stamp.sec == 0 for s in before)  # no /clock yet: time 0
    assert any("waiting for /clock" in m for m in waiting)
    after = ([s.header for _, s in peers.received["odom"]][-10:]
             + [s.transforms[0].header for _, s in peers.received["tf"]][-10:])
    stamps = [h.stamp.sec + 1e-9 * h.stamp.nanosec for h in after]
    assert all(1000.0 < x <= sim[0] * 1e-9 for x in stamps), stamps
    assert sum(s.twist_des == (0.3, 0.0, 0.0) for s in steps) >= 20
    assert all(s.twist_des != (0.9, 0.0, 0.0) for s in steps) and node.core.counts["cmd_vel_stale"] >= 1
    last = [s for _, s in peers.received["diagnostics"]][-1].status[0]
    assert "waiting for /clock" not in last.message


# -- the watchdog --------------------------------------------------------------------------------------
def _watchdog_pids(domain):
    """Watchdog processes of this domain still running."""
    pids = []
    for d in pathlib.Path("/proc").iterdir():
        try:
            cmd = (d / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if any(b"_watchdog_main" in c for c in cmd) and any(f'"domain_id": {domain},'.encode() in c for c in cmd):
            pids.append(int(d.name))
    return pids


@pytest.mark.parametrize("watchdog, stall", [(True, False), (False, False), (True, True)])
def test_sigkill_stops_the_wheels_within_half_a_second(mpo700, watchdog, stall):
    """The documented setup (forward_command_controllers, which hold the last command): the
    node driving at some 4 rad/s is SIGKILLed; its watchdog's zero drive command arrives within
    0.5 s. Without the watchdog, the last velocity stays. Stopped (SIGSTOP) instead: zeros
    after watchdog_timeout, then the node's commands again once it goes on (SIGCONT)."""
    domain = kit.next_domain()
    args = ["--robot", "mpo700", "--config", "robust", "--dt", "0.01", "--localhost", "--domain-id", str(domain)]
    proc = _cli(args + ([] if watchdog else ["--no-watchdog"]))
    try:
        peers = kit.Peers(domain, NodeConfig(domain_id=domain).topics)
        peers.plant_answer = kit.ideal_answer(mpo700)
        peers.start()
        kit.kick(peers, mpo700, [0.0] * 4, lambda: peers.received["joint_commands"], timeout=20)
        time.sleep(1.5 if watchdog else 0.0)  # the watchdog process has started and matched
        player = peers.play(lambda t: (0.4, 0.0, 0.0), 10.0)
        t_end = time.monotonic() + 5.0
        while time.monotonic() < t_end:  # driving
            peers.drain()
            drive = peers.received["drive_commands"]
            if drive and min(abs(v) for v in drive[-1][1].data) > 1.0:
                break
            time.sleep(0.02)
        else:
            raise AssertionError("the node did not drive")
        killed, killed_wall = time.monotonic(), time.time_ns()
        proc.send_signal(signal.SIGSTOP if stall else signal.SIGKILL)
        if not stall:
            proc.wait(timeout=10)
        exited_wall = time.time_ns()  # the kernel has torn the node down (its pipe closed on the way)
        stopped = received = None
        while time.monotonic() < killed + 3.0 and stopped is None:
            peers.drain()
            for when, s in peers.received["drive_commands"]:
                if when >= killed and tuple(s.data) == (0.0,) * 4:
                    # when the watchdog wrote it (its DDS source timestamp), and when it was read here
                    stopped = (s.sample_info.source_timestamp - killed_wall) * 1e-9
                    after_exit = (s.sample_info.source_timestamp - exited_wall) * 1e-9
                    received = when - killed
                    break
            time.sleep(0.01)
        if stall:  # the node goes on: its commands replace the watchdog's zeros
            proc.send_signal(signal.SIGCONT)
            time.sleep(1.0)
            peers.drain()
            resumed = [s for when, s in peers.received["drive_commands"] if when > killed + 0.5]
            assert resumed and min(abs(v) for v in resumed[-1].data) > 1.0
        peers._stop.set()
        player.join(timeout=5)
    finally:
        proc.kill()
        proc.communicate(timeout=20)
    peers.stop()
    print(f"watchdog={watchdog} stall={stall}: zero drive command written {stopped} s after the signal "
          f"({after_exit if stopped is not None else None} s after the node's exit), read here after {received} s")
    # The bound is on the watchdog's write (what a controller then receives as fast as any
    # command); reading it here on a loaded machine may take longer. Measured: 12 ms after the
    # SIGKILL on an idle machine, 21 ms niced with a load average of 4 on 2 cores.
    if stall:
        assert stopped is not None and stopped <= 0.25 + 0.25, stopped  # watchdog_timeout + 0.25 s
        assert received <= 1.5
    elif watchdog:
        assert stopped is not None and stopped <= 0.5, stopped
        assert received <= 1.5
        time.sleep(1.0)
        assert _watchdog_pids(domain) == []  # it ended by itself
    else:
        assert stopped is None  # the hazard it removes: the last velocity held
        assert max(abs(v) for v in peers.received["drive_commands"][-1][1].data) > 1.0


def test_a_clean_exit_leaves_no_watchdog_and_no_extra_command(mpo700):
    domain = kit.next_domain()
    proc = _cli(["--dt", "0.01", "--localhost", "--domain-id", str(domain), "--duration", "3", "--brake-time", "0.2"])
    peers = kit.Peers(domain, NodeConfig(domain_id=domain).topics)
    peers.plant_answer = kit.ideal_answer(mpo700)
    peers.start()
    kit.kick(peers, mpo700, [0.0] * 4, lambda: peers.received["joint_commands"], timeout=20)
    out, err = proc.communicate(timeout=30)
    time.sleep(0.8)
    peers.stop()
    assert proc.returncode == 0, err
    assert "watchdog" not in err  # released before the exit: it said and sent nothing
    assert _watchdog_pids(domain) == []
    n_jc = len(peers.received["joint_commands"])
    assert len(peers.received["drive_commands"]) == n_jc  # no watchdog zeros besides the node's own


def test_600_malformed_samples_are_counted_not_600_lines(mpo700):
    """The CLI node fed 300 joint_states with bad array lengths and 300 byte strings that are
    no JointState: each kind logged once on stderr, all counted in /diagnostics."""
    from cyclonedds._clayer import ddspy_write

    domain = kit.next_domain()
    proc = _cli(["--localhost", "--domain-id", str(domain), "--dt", "0.01", "--brake-time", "0.1"])
    try:
        peers = kit.Peers(domain, NodeConfig(domain_id=domain).topics)
        peers.plant_answer = kit.ideal_answer(mpo700)
        peers.start()
        kit.kick(peers, mpo700, [0.0] * 4, lambda: peers.received["joint_commands"], timeout=20)
        names = list(mpo700.steer_joint_names) + list(mpo700.drive_joint_names)
        for k in range(300):
            peers.js.write(kit.msgs.JointState(name=names, position=[1.0], velocity=[]))
            ddspy_write(peers.js._ref, b"\x00\x01\x00\x00" + bytes([k % 256]) * 9)
            if k % 20 == 0:
                time.sleep(0.02)
        time.sleep(1.5)  # a diagnostics period
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    peers.stop()
    assert proc.returncode == 130, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) <= 4, err  # the start line, one per kind of problem
    assert sum("joint_states_malformed" in line for line in lines) == 1
    values = dict((v.key, v.value) for v in peers.received["diagnostics"][-1][1].status[0].values)
    # the 600 came in 0.3 s: keep-last 10 a period keeps some 150 of them, each counted
    assert int(values["joint_states_malformed"]) >= 100


@pytest.mark.parametrize("env, seen", [({"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}, True),
                                       ({"ROS_LOCALHOST_ONLY": "1"}, True),
                                       ({"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}, False)])
def test_ros_discovery_range_as_rmw_cyclonedds(mpo700, env, seen):
    """Started without --localhost: LOCALHOST (or ROS_LOCALHOST_ONLY=1) finds peers on this
    machine by unicast; OFF finds none."""
    domain = kit.next_domain()
    proc = _cli(["--domain-id", str(domain), "--dt", "0.01", "--duration", "6", "--brake-time", "0.1"],
                env={k: v for k, v in os.environ.items() if not k.startswith(("ROS_", "CYCLONEDDS"))} | env)
    try:
        peers = kit.Peers(domain, NodeConfig(domain_id=domain).topics)
        peers.plant_answer = kit.ideal_answer(mpo700)
        peers.start()
        try:
            kit.kick(peers, mpo700, [0.0] * 4, lambda: peers.received["joint_commands"], timeout=4)
            found = True
        except TimeoutError:
            found = False
    finally:
        proc.kill()
        proc.communicate(timeout=20)
    peers.stop()
    assert found == seen


def test_a_transient_local_subscriber_of_a_command_topic_is_reported(mpo700, caplog):
    """A subscriber asking transient local of swmr/drive_commands (volatile: a late joiner
    gets no old command) cannot match: logged once, named in /diagnostics (WARN)."""
    from cyclonedds.sub import DataReader

    params = swmr.ControllerParams(dt=0.01)
    with caplog.at_level("WARNING", logger="swmr.ros2"):
        node, peers, steps, stop, thread = start_node(mpo700, params)
        p = peers.participant
        latched = _qos(True, True)
        monitor = DataReader(p, Topic(p, "rt/swmr/drive_commands", kit.msgs.Float64MultiArray,
                                      qos=kit.qos(100_000)), qos=latched)
        time.sleep(1.5)
        assert monitor.take(10) == []  # it never matched
        finish(node, peers, stop, thread)
    messages = [s.status[0].message for _, s in peers.received["diagnostics"]]
    assert any("/swmr/drive_commands: a subscriber asks for TransientLocal durability" in m for m in messages)
    assert sum("TransientLocal" in r.getMessage() for r in caplog.records) == 1


def test_test_domains_are_not_shared_between_processes():
    """Another process starting from the very domain this one took next gets other ones."""
    mine = [kit.next_domain() for _ in range(5)]
    code = ("import itertools, sys; sys.path.insert(0, 'tests'); import ros2kit; "
            f"ros2kit._CANDIDATES = itertools.count({mine[0] - 1}); "
            "print(' '.join(str(ros2kit.next_domain()) for _ in range(5)))")
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    theirs = set(map(int, other.stdout.split()))
    assert len(theirs) == 5 and not set(mine) & theirs, (mine, theirs)
