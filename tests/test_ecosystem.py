"""URDF robots, MCAP / ROS 2 bag logs read back by an independent reader, replay, progress."""

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

import swmr
from swmr.front.cli import main
from swmr.formats.rosio import ReplayTrajectory, read_twist_stream, write_mcap
from swmr.formats.urdf import mpo700_urdf_path

STEER = ["fl_steer", "fr_steer", "rr_steer", "rl_steer"]
DRIVE = ["fl_drive", "fr_drive", "rr_drive", "rl_drive"]
URDF_ARGS = ["--steer-joints", ",".join(STEER), "--drive-joints", ",".join(DRIVE), "--steer-accel-max", "25"]


def test_shipped_urdf_is_the_mpo700(mpo700):
    m = swmr.load_robot(mpo700_urdf_path(), steer_joints=STEER, drive_joints=DRIVE, steer_accel_max=25.0,
                        drive_accel_max=30.0, steer_jerk_max=1000.0)
    assert m == mpo700


def test_cli_urdf_with_the_limits_urdf_lacks_gives_exactly_the_mpo700(tmp_path, capsys, mpo700):
    assert main(["robot", "check", str(mpo700_urdf_path()), *URDF_ARGS, "--drive-accel-max", "30",
                 "--steer-jerk-max", "1000", "--toml"]) == 0
    (tmp_path / "m.toml").write_text(capsys.readouterr().out)
    assert swmr.load_robot(tmp_path / "m.toml") == mpo700
    assert main(["robot", "check", str(mpo700_urdf_path()), *URDF_ARGS, "--toml"]) == 0
    assert "drive_accel_max" not in capsys.readouterr().out  # without them: no such limits


def _edit(tmp_path, old, new, count=1):
    text = mpo700_urdf_path().read_text()
    assert old in text
    p = tmp_path / "robot.urdf"
    p.write_text(text.replace(old, new, count))
    return p


@pytest.mark.parametrize("old,new,match", [
    ('<origin xyz="0.24 0.19 0.09" rpy="0 0 0"/><axis xyz="0 0 1"/>',
     '<origin xyz="0.24 0.19 0.09" rpy="0 0 0"/><axis xyz="1 0 0"/>', "vertical"),
    ('<origin xyz="0 -0.045 0" rpy="0 0 0"/>', '<origin xyz="0.03 -0.045 0" rpy="0 0 0"/>', "caster trail"),
    ('<cylinder radius="0.09" length="0.04"/></geometry></collision>',
     '<cylinder radius="0.1" length="0.04"/></geometry></collision>', "different wheel radius"),
    ('rpy="0 0 0"/><axis xyz="0 1 0"/>', 'rpy="0 0 0"/><axis xyz="0 1 0.01"/>', "from horizontal"),
    ('<origin xyz="0.24 0.19 0.09" rpy="0 0 0"/>', '<origin xyz="0.24 0.19 0.09" rpy="0.001 0 0"/>',
     r"0\.001 rad from vertical.*tolerance 0\.0001 rad"),
])
def test_urdf_that_is_not_a_steerable_base_is_rejected(tmp_path, old, new, match):
    with pytest.raises(swmr.ConfigError, match=match):
        swmr.load_robot(_edit(tmp_path, old, new), steer_joints=STEER, drive_joints=DRIVE, steer_accel_max=25.0)


def test_urdf_argument_errors():
    with pytest.raises(swmr.ConfigError, match="steer_accel_max"):
        swmr.load_robot(mpo700_urdf_path(), steer_joints=STEER, drive_joints=DRIVE)
    with pytest.raises(swmr.ConfigError, match="no joint named 'fl_stear'.*fl_steer"):
        swmr.load_robot(mpo700_urdf_path(), steer_joints=["fl_stear"] + STEER[1:], drive_joints=DRIVE,
                        steer_accel_max=25.0)
    with pytest.raises(swmr.ConfigError, match="one drive joint per steer joint"):
        swmr.load_robot(mpo700_urdf_path(), steer_joints=STEER, drive_joints=DRIVE[:2], steer_accel_max=25.0)


def test_urdf_revolute_limits_become_the_steer_range(tmp_path):
    p = _edit(tmp_path, 'type="continuous">\n    <parent link="base_link"/>',
              'type="revolute">\n    <parent link="base_link"/>', count=4)
    p.write_text(p.read_text().replace('<limit effort="20" velocity="2.0"/>',
                                       '<limit effort="20" velocity="2.0" lower="-4.7" upper="4.7"/>'))
    m = swmr.load_robot(p, steer_joints=STEER, drive_joints=DRIVE, steer_accel_max=25.0)
    assert (m.steer_angle_min, m.steer_angle_max) == (-4.7, 4.7)


def test_cli_simulates_a_urdf_robot(tmp_path, capsys):
    assert main(["simulate", "--robot", str(mpo700_urdf_path()), *URDF_ARGS, "--no-plots", "--json",
                 "--out", str(tmp_path)]) == 0
    met = json.loads(capsys.readouterr().out)
    assert met["robot"] == "mpo700" and met["steer_rate_violations"] == 0
    assert capsys.readouterr().err == ""  # no progress bar when stderr is not a terminal
    assert main(["robot", "check", str(mpo700_urdf_path()), *URDF_ARGS, "--toml"]) == 0
    assert "hip_positions = [[0.24, 0.19]" in capsys.readouterr().out
    assert main(["robot", "check", str(mpo700_urdf_path()), "--steer-accel-max", "25"]) == 1
    assert "one drive joint per steer joint" in capsys.readouterr().err
    assert main(["robot", "check", str(mpo700_urdf_path()), *URDF_ARGS[:4]]) == 1
    assert "no acceleration limits; pass steer_accel_max" in capsys.readouterr().err


def _read(path):
    out = {}
    with AnyReader([Path(path)]) as r:
        for conn, stamp, raw in r.messages():
            out.setdefault(conn.topic, []).append((stamp, r.deserialize(raw, conn.msgtype)))
    return out


def test_mcap_log_reads_back_with_rosbags(tmp_path, mpo700):
    log = swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), duration=2.0)
    path = write_mcap(log, tmp_path / "run.mcap")
    msgs = _read(path)
    assert {"/cmd_vel", "/twist_ref", "/joint_states", "/joint_commands", "/odom", "/icr/desired",
            "/icr/current", "/icr/ref", "/icr/next", "/controller_status"} <= set(msgs)
    k = 37
    stamp, tw = msgs["/twist_ref"][k]
    assert stamp == round(log.t[k] * 1e9)
    assert (tw.linear.x, tw.linear.y, tw.angular.z) == tuple(log["twist_ref"][k])
    _, js = msgs["/joint_states"][k]
    assert list(js.name) == list(mpo700.steer_joint_names + mpo700.drive_joint_names)
    assert np.array_equal(js.position[:4], log["steer_angles_meas"][k])
    assert np.array_equal(js.velocity[4:], log["drive_rates_meas"][k])
    assert js.header.stamp.sec * 10**9 + js.header.stamp.nanosec == stamp
    _, cmd = msgs["/joint_commands"][k]
    assert np.array_equal(cmd.velocity[:4], log["steer_rates_ref"][k])
    _, odo = msgs["/odom"][k + 1]
    assert (odo.pose.pose.position.x, odo.pose.pose.position.y) == tuple(log["pose_odom"][k][:2])
    assert math.isclose(2 * math.atan2(odo.pose.pose.orientation.z, odo.pose.pose.orientation.w),
                        log["pose_odom"][k][2], abs_tol=1e-12)
    _, p = msgs["/icr/next"][k]
    assert (p.point.x, p.point.y) == tuple(log["icr_next"][k]) and p.header.frame_id == "base_link"
    _, st = msgs["/controller_status"][k]
    assert st.data == "|".join(f.name for f in swmr.Status(int(log["status"][k])))


def _bag(tmp_path, storage, twists, dt=0.1, topic="/cmd_vel"):
    ts = get_typestore(Stores.ROS2_HUMBLE)
    Twist, Vector3 = ts.types["geometry_msgs/msg/Twist"], ts.types["geometry_msgs/msg/Vector3"]
    path = tmp_path / f"bag_{storage.name.lower()}"
    with Writer(path, version=9, storage_plugin=storage) as w:
        conn = w.add_connection(topic, Twist.__msgtype__, typestore=ts)
        for k, (vx, vy, wz) in enumerate(twists):
            msg = Twist(linear=Vector3(x=vx, y=vy, z=0.0), angular=Vector3(x=0.0, y=0.0, z=wz))
            w.write(conn, 5_000_000_000 + int(k * dt * 1e9), ts.serialize_cdr(msg, Twist.__msgtype__))
    return path


@pytest.mark.parametrize("storage", [StoragePlugin.SQLITE3, StoragePlugin.MCAP])
def test_replay_a_recorded_bag(tmp_path, storage, capsys):
    twists = [(0.2, 0.0, 0.0)] * 10 + [(0.0, 0.2, 0.3)] * 10
    bag = _bag(tmp_path, storage, twists)
    t, tw = read_twist_stream(bag)
    assert t[0] == 0.0 and t[-1] == pytest.approx(1.9) and tw.shape == (20, 3)
    out = tmp_path / "out"
    assert main(["replay", str(bag), "--out", str(out), "--no-plots", "--quiet", "--log", str(out / "r.mcap")]) == 0
    log = swmr.SimLog.load(out / "log.npz")
    assert log.num_steps == 80  # 2.0 s at 25 ms
    # Zero-order hold at the controller rate: the command at t is the last message before t.
    assert tuple(log["twist_des"][39]) == (0.2, 0.0, 0.0) and tuple(log["twist_des"][40]) == (0.0, 0.2, 0.3)
    assert "/cmd_vel" in _read(out / "r.mcap")
    assert (out / "robot.toml").exists() and (out / "config.toml").exists()


def test_replay_csv_and_errors(tmp_path, capsys):
    p = tmp_path / "cmd.csv"
    with p.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t", "vx", "vy", "wz"])
        for k in range(20):
            w.writerow([0.05 * k, 0.1 * k, 0.0, 0.0])
    traj = ReplayTrajectory(*read_twist_stream(p), acceleration="fd")
    cmd, acc = traj(0.26)
    assert cmd == (0.5, 0.0, 0.0) and acc[0] == pytest.approx(2.0)
    assert main(["replay", str(p), "--out", str(tmp_path / "o"), "--no-plots", "--quiet"]) == 0
    bag = _bag(tmp_path, StoragePlugin.SQLITE3, [(0.1, 0, 0)] * 3, topic="/base/cmd_vel")
    assert main(["replay", str(bag), "--out", str(tmp_path / "o2")]) == 1
    assert "no topic '/cmd_vel' (topics: /base/cmd_vel" in capsys.readouterr().err
    bad = tmp_path / "bad.csv"
    bad.write_text("time,x\n1,2\n")
    assert main(["replay", str(bad), "--out", str(tmp_path / "o3")]) == 1
    assert "t, vx, vy, wz" in capsys.readouterr().err


def test_compare_writes_one_mcap_with_prefixed_topics(tmp_path):
    assert main(["compare", "paper", "wpilib", "--plants", "ideal", "--stress-steps", "20", "--no-plots",
                 "--quiet", "--out", str(tmp_path), "--log", str(tmp_path / "c.mcap")]) == 0
    topics = set(_read(tmp_path / "c.mcap"))
    assert "/paper/ideal/cmd_vel" in topics and "/wpilib/ideal/joint_states" in topics
