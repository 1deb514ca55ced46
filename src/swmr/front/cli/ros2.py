"""`swmr ros2`: the controller as a live ROS 2 node, its options also ROS parameters."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ...core.errors import ConfigError
from ...core.robots import PRESETS
from .common import model_from, params_of
from .options import add_urdf_options, period, positive_float
from .outputs import out_file

__all__ = ["add_parser", "apply_ros_args", "cmd_ros2"]


def add_parser(sub) -> None:
    r = sub.add_parser("ros2", help="run the controller as a live ROS 2 node (DDS, no ROS install)",
                       description="Run the controller as a ROS 2 node over plain DDS (Eclipse "
                       "Cyclone DDS, extra swmr[ros2]): subscribes cmd_vel and joint_states, "
                       "publishes swmr/steer_commands, swmr/drive_commands (Float64MultiArray, for "
                       "forward_command_controller), swmr/joint_commands (JointState), odom and "
                       "/diagnostics. Ctrl-C or SIGTERM brakes, publishes a zero command and exits.")
    r.add_argument("--robot", "--preset", dest="robot", default="mpo700", metavar="PRESET|ROBOT.toml|ROBOT.urdf",
                   help=f"robot: a preset ({', '.join(sorted(PRESETS))}) or a model file (default: mpo700)")
    add_urdf_options(r)
    r.add_argument("--config", default="robust", metavar="NAME|FILE.toml",
                   help="controller configuration: 'robust' (default: the stop, limit, noise and "
                   "direction guarantees), 'paper' or a TOML file")
    r.add_argument("--dt", type=period, default=None, metavar="S",
                   help="control period t_s [s], in [0.0001, 1] (default: the configuration's)")
    g = r.add_argument_group("ROS 2")
    g.add_argument("-r", "--remap", action="append", default=[], metavar="FROM:=TO",
                   help="rename a topic, as ROS 2's -r (e.g. cmd_vel:=/robot/cmd_vel; __ns:=/NS)")
    g.add_argument("--namespace", default="/", metavar="NS", help="namespace of the relative topic names (default: /)")
    g.add_argument("--domain-id", type=int, default=None, metavar="ID",
                   help="DDS domain id in [0, 232] (default: $ROS_DOMAIN_ID, else 0)")
    g.add_argument("--qos-depth", type=int, default=10, metavar="N",
                   help="keep-last depth of every topic (default: 10; readers best effort, odom and "
                   "/diagnostics transient local)")
    g.add_argument("--stamped", action="store_true", help="cmd_vel is geometry_msgs/TwistStamped")
    g.add_argument("--cmd-vel-timeout", type=float, default=0.5, metavar="S",
                   help="with --stamped: a cmd_vel stamped further than this from now is ignored; inf: no check (default: 0.5)")
    g.add_argument("--max-sample-size", type=int, default=16 * 1024, metavar="BYTES",
                   help="a larger cmd_vel or joint_states sample is dropped unread (default: 16384)")
    g.add_argument("--steer-velocity", action="store_true",
                   help="swmr/steer_commands carries steer velocities [rad/s] instead of positions [rad]")
    g.add_argument("--odom-frame", default="odom", metavar="FRAME", help="odometry frame id (default: odom)")
    g.add_argument("--base-frame", default="base_link", metavar="FRAME", help="base frame id (default: base_link)")
    g.add_argument("--no-odom-tf", dest="enable_odom_tf", action="store_false",
                   help="publish no odom -> base frame transform on /tf (parameter enable_odom_tf)")
    g.add_argument("--publish-rate", type=float, default=50.0, metavar="HZ",
                   help="odom and /tf at most this often, as diff_drive_controller (default: 50; inf: every step)")
    g.add_argument("--tf-frame-prefix", default="~", metavar="PREFIX",
                   help="prefix of both frame ids, as diff_drive_controller: '~' the namespace (default), '' none")
    g.add_argument("--joint-state-timeout", type=positive_float, default=0.1, metavar="S",
                   help="a joint value older than this is stale: measurement-fault path (default: 0.1)")
    g.add_argument("--brake-time", type=float, default=2.0, metavar="S",
                   help="longest braking when stopping, before the zero command [s] (default: 2)")
    g.add_argument("--ros-distro", default=None, metavar="NAME",
                   help="the ROS 2 distribution met, for ros_discovery_info's GID size (humble: 24 bytes, "
                   "iron and later: 16; default: $ROS_DISTRO, else jazzy)")
    g.add_argument("--no-watchdog", dest="watchdog", action="store_false",
                   help="no watchdog process (it publishes zero velocity commands when the node dies or stalls)")
    g.add_argument("--watchdog-timeout", type=positive_float, default=0.25, metavar="S",
                   help="no period for this long: the watchdog takes the node as stalled (default: 0.25)")
    g.add_argument("--use-sim-time", action="store_true",
                   help="stamp messages with /clock (rosgraph_msgs/Clock), as ROS 2's use_sim_time; the "
                   "loop still runs every dt on the monotonic clock")
    g.add_argument("--localhost", action="store_true",
                   help="Cyclone DDS on 127.0.0.1 only, no multicast (peers on this machine)")
    r.add_argument("--duration", type=positive_float, default=None, metavar="S",
                   help="stop after this long [s] (default: run until Ctrl-C or SIGTERM)")
    r.add_argument("--log", metavar="FILE.mcap",
                   help="record the messages received and sent (extra swmr[log]; `swmr replay` reads it)")
    r.add_argument("--quiet", "-q", action="store_true", help="print nothing")
    r.set_defaults(func=cmd_ros2)


def cmd_ros2(args) -> int:
    from ..ros2node import NodeConfig, serve

    if args.robot not in PRESETS and not Path(args.robot).exists():
        raise ConfigError(f"--robot {args.robot!r}: neither a preset ({', '.join(sorted(PRESETS))}) "
                          "nor an existing robot file (.toml or .urdf)")
    model, joints = ((PRESETS[args.robot](), None) if args.robot in PRESETS
                     else model_from(args.robot, args, with_joint_map=True))
    params = params_of(args)
    config = NodeConfig(
        namespace=args.namespace, remap=tuple(args.remap) + tuple(getattr(args, "ros_remap", ())),
        domain_id=args.domain_id,
        qos_depth=args.qos_depth, stamped=args.stamped,
        steer_command="velocity" if args.steer_velocity else "position",
        odom_frame=args.odom_frame, base_frame=args.base_frame, enable_odom_tf=args.enable_odom_tf,
        tf_frame_prefix=args.tf_frame_prefix, ros_distro=args.ros_distro, use_sim_time=args.use_sim_time,
        watchdog=args.watchdog, watchdog_timeout=args.watchdog_timeout, publish_rate=args.publish_rate,
        joint_state_timeout=args.joint_state_timeout, brake_time=args.brake_time,
        localhost=args.localhost, cmd_vel_timeout=args.cmd_vel_timeout, max_sample_size=args.max_sample_size,
    )
    if not args.quiet:  # the node's warnings (a dropped sample, a mismatched peer) on stderr
        import logging

        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("swmr ros2: %(message)s"))
        logging.getLogger("swmr.ros2").addHandler(handler)
    if args.log:
        from ...core.errors import require

        require("mcap", "log", "Writing MCAP logs")
        out_file(args.log, "--log")

    def ready(node) -> None:
        if not args.quiet:
            topics = ", ".join(f"{k} {v}" for k, v in config.topics.items())
            print(f"swmr ros2: {model.name}, config {args.config}, dt {params.dt} s, domain "
                  f"{config.domain_id}; topics: {topics}; Ctrl-C to stop", file=sys.stderr)

    return serve(model, params, config, duration=args.duration, log=args.log, on_ready=ready, joints=joints)


# `swmr ros2` options that are not ROS parameters (the namespace and remapping are ROS
# arguments: -r __ns:=/NS, -r FROM:=TO).
_NOT_PARAMETERS = ("help", "func", "quiet", "remap", "namespace")


def _ros2_parameters(sub: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    """The ROS parameters of `swmr ros2`: every option, by its long name in snake case."""
    return {a.dest: a for a in sub._actions if a.option_strings and a.dest not in _NOT_PARAMETERS}


def _ros2_defaults(sub: argparse.ArgumentParser, values) -> dict:
    """ROS parameters (name, value as YAML read it) -> defaults of `swmr ros2`'s options (an
    option given on the command line still wins)."""
    import difflib

    actions = _ros2_parameters(sub)
    out = {}
    for name, value in values:
        action = actions.get(name)
        if action is None:
            close = difflib.get_close_matches(name, actions, n=1, cutoff=0.7)
            hint = f" (did you mean {close[0]}?)" if close else f" (parameters: {', '.join(sorted(actions))})"
            raise ConfigError(f"parameter {name!r} is not a parameter of swmr ros2{hint}")
        if isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction)):
            if not isinstance(value, bool):
                raise ConfigError(f"parameter {name} = {value!r}: expected true or false")
            out[name] = value
            continue
        if isinstance(value, list) and name in ("steer_joints", "drive_joints"):
            value = ",".join(str(v) for v in value)
        if isinstance(value, (list, dict)) or value is None or isinstance(value, bool):
            raise ConfigError(f"parameter {name} = {value!r}: expected a {'number' if action.type else 'string'}")
        text = str(value)
        if action.type is not None:
            try:
                out[name] = action.type(text)
            except (argparse.ArgumentTypeError, ValueError, TypeError) as exc:
                raise ConfigError(f"parameter {name} = {value!r}: {exc}") from None
        else:
            out[name] = text
    return out


def apply_ros_args(parser: argparse.ArgumentParser, argv: list[str]) -> list[str]:
    """``swmr ros2 ... --ros-args -r ... -p NAME:=VALUE --params-file FILE``, as a launch file's
    Node() starts an executable: the remapping rules join -r's, the parameters (files in
    order, then -p) become the options' defaults. Returns the command line without them."""
    from ..ros2node import load_params_file, node_name_from_remap, parse_ros_args, split_ros_args

    rest, ros = split_ros_args(argv)
    if not rest or rest[0] != "ros2":
        parser.error("--ros-args: only `swmr ros2` takes ROS arguments")
    (sub_action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    sub = sub_action.choices["ros2"]
    try:
        r = parse_ros_args(ros)
        namespace = "/"
        for rule in r.remap:
            if rule.startswith("__ns:="):
                namespace = rule.partition(":=")[2]
        fqn = namespace.rstrip("/") + "/" + node_name_from_remap(r.remap)
        values = [v for f in r.params_files for v in load_params_file(f, fqn)] + list(r.params)
        defaults = _ros2_defaults(sub, values)
    except ConfigError as exc:
        sub.error(str(exc))
    sub.set_defaults(**defaults, ros_remap=list(r.remap))
    return rest

