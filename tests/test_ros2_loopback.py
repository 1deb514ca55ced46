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
from swmr.front.ros2node import NodeConfig, Ros2Node

Status = swmr.Status
ROOT = pathlib.Path(__file__).parent.parent


def start_node(model, params, *, peers=None, answer=None, **config):
    """A node in a thread of this process and its peers; returns (node, peers, steps, stop, thread)."""
    domain = kit.next_domain()
    cfg = NodeConfig(domain_id=domain, localhost=True, brake_time=0.3, **config)
    steps = []
    node = Ros2Node(model, params, cfg, on_step=steps.append)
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
    params = dataclasses.replace(swmr.compare.preset(config), dt=0.01)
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
    assert len(odom) == len(steps) and odom[-1].header.frame_id == "odom"
    assert odom[-1].child_frame_id == "base_link" and odom[-1].pose.covariance[0] == 1e-3
    assert (odom[-1].pose.pose.position.x, odom[-1].pose.pose.position.y) == steps[-1].pose[:2]
    diag = [s for _, s in peers.received["diagnostics"]]
    assert 3 <= len(diag) and diag[-1].status[0].hardware_id == "mpo700"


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
    code = ("import sys; sys.modules['cyclonedds'] = None; from swmr.cli import main; "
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
