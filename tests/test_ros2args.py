"""ROS arguments and parameters as a launch file's Node() passes them: ``--ros-args -r ...
-p NAME:=VALUE --params-file FILE [--]``, the ``/**: ros__parameters:`` file form and node
patterns, every option of ``swmr ros2`` a parameter, the command line winning over them."""

import argparse
import subprocess
import sys

import pytest

import swmr
from swmr.front import cli
from swmr.front.cli import ros2 as ros2_command
from swmr.front.ros2node import load_params_file, parse_ros_args, split_ros_args


def test_ros_arguments_are_split_as_rcl_does():
    argv = ["ros2", "--dt", "0.01", "--ros-args", "-r", "a:=b", "--", "--localhost", "--ros-args", "-p", "x:=1"]
    assert split_ros_args(argv) == (["ros2", "--dt", "0.01", "--localhost"], ["-r", "a:=b", "-p", "x:=1"])


def test_ros_arguments_parse_remaps_parameters_files_and_ignore_logging():
    r = parse_ros_args(["-r", "__node:=front", "--remap", "cmd_vel:=/nav/cmd_vel", "-r", "front:odom:=/o",
                        "-r", "rear:odom:=/x", "-p", "dt:=0.01", "--param", "stamped:=true", "-p", "config:=robust",
                        "--params-file", "a.yaml", "--log-level", "debug", "--disable-stdout-logs", "-e", "/"])
    assert r.remap == ("__node:=front", "cmd_vel:=/nav/cmd_vel", "odom:=/o")  # rear's rule is not ours
    assert r.params == (("dt", 0.01), ("stamped", True), ("config", "robust"))  # values as YAML reads them
    assert r.params_files == ("a.yaml",) and len(r.ignored) == 3


@pytest.mark.parametrize("ros, match", [
    (["-p", "dt"], "expected NAME:=VALUE"), (["-p"], "-p: expects a value"),
    (["--wat"], "unknown ROS argument '--wat'"), (["-p", "x:=[1,"], "not a YAML value"),
])
def test_bad_ros_arguments_are_one_line(ros, match):
    with pytest.raises(swmr.ConfigError, match=match):
        parse_ros_args(ros)


def test_parameter_files_select_this_nodes_entries_in_order(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text("/**:\n  ros__parameters:\n    dt: 0.02\n    config: paper\n"
                 "/robot1/front:\n  ros__parameters:\n    config: robust\n"
                 "robot1:\n  front:\n    ros__parameters:\n      qos_depth: 5\n"
                 "/robot1/*:\n  ros__parameters:\n    stamped: true\n"
                 "/robot2/front:\n  ros__parameters:\n    dt: 0.5\n"
                 "front:\n  ros__parameters:\n    brake_time: 9.0\n"
                 "/**/front:\n  ros__parameters:\n    nested: {a: 1}\n")
    got = load_params_file(f, "/robot1/front")
    assert got == [("dt", 0.02), ("config", "paper"), ("config", "robust"), ("qos_depth", 5), ("stamped", True),
                   ("nested.a", 1)]
    assert load_params_file(f, "/front")[-2:] == [("brake_time", 9.0), ("nested.a", 1)]


@pytest.mark.parametrize("text, match", [
    ("dt: 0.01\n", "expected a mapping with ros__parameters"),
    ("/**:\n  params:\n    dt: 1\n", r"/\*\*/params/dt: expected a mapping with ros__parameters"),
    ("{}\n", "no ros__parameters"),
    ("/**:\n  ros__parameters: [1]\n", "is not a mapping"),
    ("/**: [\n", "not a YAML parameter file"),
    ("- 1\n", "expected a mapping of node names"),
])
def test_bad_parameter_files_are_one_line(tmp_path, text, match):
    f = tmp_path / "p.yaml"
    f.write_text(text)
    with pytest.raises(swmr.ConfigError, match=match):
        load_params_file(f, "/swmr")


def _sub():
    parser = cli.build_parser()
    (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return action.choices["ros2"]


def test_every_option_of_swmr_ros2_is_a_parameter():
    params = ros2_command._ros2_parameters(_sub())
    options = {a.dest for a in _sub()._actions if a.option_strings} - {"help", "remap", "namespace", "quiet"}
    assert set(params) == options and len(options) >= 20
    samples = {"robot": "mpo700", "config": "robust", "dt": 0.01, "domain_id": 3, "qos_depth": 4,
               "odom_frame": "odom", "base_frame": "base", "joint_state_timeout": 0.2, "brake_time": 1.0,
               "duration": 2.0, "log": "x.mcap", "cmd_vel_timeout": 0.3, "max_sample_size": 4096,
               "steer_joints": ["a", "b"], "drive_joints": "c,d", "steer_accel_max": 5.0, "wheel_radius": 0.1,
               "drive_accel_max": 9.0, "steer_jerk_max": 100.0, "tf_frame_prefix": "~", "ros_distro": "humble",
               "watchdog_timeout": 0.3, "publish_rate": 20.0}
    for name in params:
        value = samples.get(name, True)  # the flags
        assert name in ros2_command._ros2_defaults(_sub(), [(name, value)]), name
    assert ros2_command._ros2_defaults(_sub(), [("steer_joints", ["a", "b"])]) == {"steer_joints": "a,b"}


@pytest.mark.parametrize("values, match", [
    ([("stamped", "yes")], "stamped = 'yes': expected true or false"),
    ([("dt", 0.0)], "parameter dt = 0.0"), ([("dt", [1])], "expected a number"),
    ([("use_sim_time", 1)], "use_sim_time = 1: expected true or false"), ([("qos_dept", 3)], "did you mean qos_depth"),
])
def test_bad_parameters_name_the_parameter(values, match):
    with pytest.raises(swmr.ConfigError, match=match):
        ros2_command._ros2_defaults(_sub(), values)


def test_parameters_are_defaults_the_command_line_wins(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text("/**:\n  ros__parameters:\n    dt: 0.02\n    stamped: true\n    config: robust\n    use_sim_time: false\n")
    args = cli._parse(["ros2", "--dt", "0.005", "--ros-args", "-r", "__node:=base", "-r", "__ns:=/r1",
                       "--params-file", str(f), "-p", "config:=paper", "-r", "cmd_vel:=/nav/cmd_vel"])
    assert args.dt == 0.005 and args.stamped is True and args.config == "paper" and args.use_sim_time is False
    assert args.ros_remap == ["__node:=base", "__ns:=/r1", "cmd_vel:=/nav/cmd_vel"]


def test_a_launch_style_command_line_starts_the_node(tmp_path):
    """What launch_ros runs for Node(package=..., executable="swmr", name="base", namespace="/r1",
    parameters=[file, {...}]): the executable's arguments, then --ros-args."""
    f = tmp_path / "p.yaml"
    f.write_text("/**:\n  ros__parameters:\n    dt: 0.02\n    config: robust\n    localhost: true\n"
                 "    duration: 0.3\n    brake_time: 0.1\n")
    domain = __import__("ros2kit").next_domain()
    proc = subprocess.run([sys.executable, "-m", "swmr", "ros2", "--domain-id", str(domain), "--ros-args", "-r",
                           "__node:=base", "-r", "__ns:=/r1", "--params-file", str(f), "-p", "qos_depth:=3"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "config robust, dt 0.02 s" in proc.stderr and "cmd_vel /r1/cmd_vel" in proc.stderr


def test_ros_arguments_belong_to_swmr_ros2_only():
    proc = subprocess.run([sys.executable, "-m", "swmr", "benchmark", "--ros-args", "-p", "dt:=1"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "only `swmr ros2` takes ROS arguments" in proc.stderr
