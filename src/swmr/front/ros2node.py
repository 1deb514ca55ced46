"""A live ROS 2 node: the controller on ROS 2 topics over plain DDS (the ``ros2`` extra).

``swmr ros2`` runs one robot and one controller configuration at the period ``dt`` on a
monotonic clock, speaking ROS 2 topics through Eclipse Cyclone DDS (``pip install
"swmr[ros2]"``; no ROS installation needed), on the wire as rmw_cyclonedds puts a node there
(enclave, type hashes, ``ros_discovery_info``: ``ros2 node list`` and ``ros2 topic info -v``
see it). Topics (names relative to the namespace, each remappable with ``-r NAME:=NEW``, as
in ROS 2):

=========================  ===============================  ==========================================
topic                      type                             content
=========================  ===============================  ==========================================
``cmd_vel`` (in)           geometry_msgs/msg/Twist          desired twist xi_dot* (base frame);
                                                            TwistStamped with ``stamped=True``
``joint_states`` (in)      sensor_msgs/msg/JointState       steer positions, velocities; drive
                                                            velocities; matched by joint name
``/clock`` (in)            rosgraph_msgs/msg/Clock          with ``use_sim_time=True`` only
``swmr/steer_commands``    std_msgs/msg/Float64MultiArray   steer positions beta_ref [rad] (or
                                                            velocities [rad/s]), model order
``swmr/drive_commands``    std_msgs/msg/Float64MultiArray   wheel velocities phi_dot_ref [rad/s]
``swmr/joint_commands``    sensor_msgs/msg/JointState       commanded positions and velocities
``odom``                   nav_msgs/msg/Odometry            eq. (6) integrated, covariance set, at
                                                            ``publish_rate``
``/tf``                    tf2_msgs/msg/TFMessage           odom -> base_link, with odom
``/diagnostics``           diagnostic_msgs/DiagnosticArray  status flags, at 1 Hz and on change
=========================  ===============================  ==========================================

The node is a deterministic core (:class:`NodeCore`: samples in, one controller step out, no
DDS, no clock of its own) inside a timing loop (:class:`Ros2Node`). At each period it takes
the samples that arrived (as bytes: one larger than ``max_sample_size`` is dropped unread, the
rest decoded by :mod:`swmr.formats.cdr`'s bounded readers), and steps the controller with the newest
``cmd_vel`` received since the last step (``None`` otherwise: the controller holds it for
``command_timeout``, then brakes to rest) and the newest value of every joint (a joint
missing, older than ``joint_state_timeout`` or malformed is NaN: the measurement-fault path).
It publishes no joint command before the first ``joint_states`` giving every steer position
(the controller starts from them). Stopping (Ctrl-C, SIGTERM, ``duration``) brakes with a
zero twist for at most ``brake_time``, publishes a zero command (steer held, every velocity
0) and exits; a watchdog process (``watchdog=True``, on in ``swmr ros2``) publishes zero
velocities if the node dies or stalls instead.
"""

from __future__ import annotations  # no DDS type is declared here (see swmr.formats.ros2msgs)

import logging
import math
import os
import re
import signal
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

from ..core.controller import Controller
from ..core.errors import ConfigError, require
from ..core.geometry import integrate_pose_se2
from ..core.model import RobotModel
from ..core.params import ControllerParams
from ..core.types import JointState, Status, StepOutput
from ..formats.joints import JointMap

__all__ = [
    "AT_REST", "Command", "dds_config", "DEFAULT_TOPICS", "diagnose", "Diagnostic", "DIAGNOSTICS_PERIOD",
    "DISCOVERY_CHECK_PERIOD", "discovery_from_env", "DISCOVERY_RANGES", "domain_id_from_env", "DOMAIN_ID_MAX",
    "ENCLAVE", "ERROR", "GID_SIZES", "load_params_file", "LOCALHOST_CONFIG", "McapRecorder",
    "node_name_from_remap", "NodeConfig", "NodeCore", "NodeStep", "OK", "PARAMS_FILE_BYTES_MAX",
    "parse_ros_args", "PROBLEM_WARN_TIME", "QOS_DEPTH_MAX", "resolve_topics", "Ros2Node", "RosArgs",
    "SAMPLE_SIZE_MAX", "SAMPLE_SIZE_MIN", "serve", "split_ros_args", "STATIC_PEER_LENGTH_MAX", "WARN",
    "WATCHDOG_HOLD", "WATCHDOG_REPEAT",
]

# Topic key -> default name (ROS 2: relative names are resolved in the node's namespace).
DEFAULT_TOPICS = {
    "cmd_vel": "cmd_vel",
    "joint_states": "joint_states",
    "steer_commands": "swmr/steer_commands",
    "drive_commands": "swmr/drive_commands",
    "joint_commands": "swmr/joint_commands",
    "odom": "odom",
    "tf": "/tf",
    "diagnostics": "/diagnostics",
    "clock": "/clock",  # in, with use_sim_time
}
DOMAIN_ID_MAX = 232  # the largest DDS domain id with valid RTPS ports
QOS_DEPTH_MAX = 10_000
# A received sample (cmd_vel, joint_states) larger than max_sample_size is dropped unread:
# decoding costs about 1 us per joint name, so 16 KiB (some 500 joints of 20-character names,
# at worst 2,000 empty ones) fits in a 2 ms period. Bounds of the parameter [bytes]:
SAMPLE_SIZE_MIN, SAMPLE_SIZE_MAX = 256, 16 * 1024 * 1024
DISCOVERY_CHECK_PERIOD = 0.5  # [s] between looks at the discovered endpoints (mismatches)
PROBLEM_WARN_TIME = 2.0  # [s] /diagnostics stays WARN this long after an input problem
# rmw_dds_common/msg/Gid's size by ROS 2 distribution (a copy of swmr.formats.ros2msgs.GID_SIZES, which
# needs the extra; tests/test_ros2graph.py checks they agree).
GID_SIZES = {"foxy": 24, "galactic": 24, "humble": 24, "iron": 16, "jazzy": 16, "kilted": 16, "rolling": 16}
ENCLAVE = "/"  # the participant's security enclave (rmw's default): USER_DATA "enclave=/;"

_log = logging.getLogger("swmr.ros2")
DIAGNOSTICS_PERIOD = 1.0  # [s]
AT_REST = 1e-3  # |steer rate| and |drive rate| below this [rad/s]: braking is done

# Cyclone DDS on the loopback interface only: no multicast, unicast discovery of the
# participants on this machine (``localhost=True``, ``swmr ros2 --localhost``).
LOCALHOST_CONFIG = (
    '<CycloneDDS><Domain Id="any"><General><Interfaces>'
    '<NetworkInterface address="127.0.0.1"/></Interfaces>'
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>"
    '<Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
)

_TOKEN = r"[A-Za-z_][A-Za-z0-9_]*"
_NAME = re.compile(rf"^/?{_TOKEN}(/{_TOKEN})*$")
_NAMESPACE = re.compile(rf"^(/|(/{_TOKEN})+)$")
_NODE_NAME = re.compile(rf"^{_TOKEN}$")
_SPECIAL = ("__ns", "__node", "__name")  # ROS 2's special remapping rules (namespace, node name)


def _check_name(name: str, what: str) -> None:
    if not isinstance(name, str) or not _NAME.match(name):
        raise ConfigError(
            f"{what} {name!r}: not a valid ROS 2 topic name (tokens of letters, digits and "
            "'_', not starting with a digit, separated by '/')")


def resolve_topics(namespace: str = "/", remap: Sequence[str] = ()) -> dict[str, str]:
    """Every topic key -> its fully qualified name, after ROS 2-style remapping rules
    ``"FROM:=TO"`` (``FROM`` a default name of :data:`DEFAULT_TOPICS`, as written or fully
    qualified; ``__ns:=/NS`` sets the namespace). Relative names are put in ``namespace``."""
    rules = []
    for rule in remap:
        src, sep, dst = str(rule).partition(":=")
        if not sep or not src or not dst:
            raise ConfigError(f"remap {rule!r}: expected FROM:=TO, e.g. cmd_vel:=/robot/cmd_vel")
        if src == "__ns":
            namespace = dst
        elif src in _SPECIAL:
            continue  # the node name: node_name_from_remap
        else:
            rules.append((src, dst))
    if not isinstance(namespace, str) or not _NAMESPACE.match(namespace):
        raise ConfigError(f"namespace {namespace!r}: expected '/' or an absolute name like '/robot1'")

    def qualify(name: str) -> str:
        return name if name.startswith("/") else namespace.rstrip("/") + "/" + name

    topics = {key: qualify(name) for key, name in DEFAULT_TOPICS.items()}
    for src, dst in rules:
        _check_name(dst, f"remap {src}:={dst}: target")
        keys = [k for k, name in DEFAULT_TOPICS.items() if src in (name, qualify(name))]
        if not keys:
            valid = ", ".join(DEFAULT_TOPICS.values())
            raise ConfigError(f"remap {src}:={dst}: {src!r} is not a topic of the node (valid: {valid})")
        for k in keys:
            topics[k] = qualify(dst)
    return topics


def node_name_from_remap(remap: Sequence[str] = (), default: str = "swmr") -> str:
    """The node name: the last ``__node:=NAME`` (or ``__name:=NAME``) rule, else ``default``."""
    name = default
    for rule in remap:
        src, sep, dst = str(rule).partition(":=")
        if sep and src in ("__node", "__name"):
            name = dst
    if not isinstance(name, str) or not _NODE_NAME.match(name):
        raise ConfigError(f"node name {name!r}: expected letters, digits and '_', not starting with a "
                          "digit, no '/' (e.g. -r __node:=swmr_front)")
    return name


# -- ROS arguments and parameters (what a launch file's Node() appends) ------------------------
class RosArgs(NamedTuple):
    """The ROS arguments of a command line (``--ros-args ... [--]``)."""

    remap: tuple[str, ...]  # "FROM:=TO" rules for this node (node-prefixed rules of others dropped)
    params: tuple[tuple[str, object], ...]  # -p NAME:=VALUE, in order (values as YAML reads them)
    params_files: tuple[str, ...]  # --params-file FILE, in order
    ignored: tuple[str, ...]  # logging and enclave options: accepted, without effect here


# ROS arguments that take a value and that swmr accepts without acting on them (rcl's logging
# and security options: swmr logs through Python's logging, runs in the enclave "/").
_ROS_IGNORED_WITH_VALUE = ("-e", "--enclave", "--log-level", "--log-config-file", "--log-file-name")
_ROS_IGNORED_FLAGS = ("--enable-rosout-logs", "--disable-rosout-logs", "--enable-stdout-logs",
                      "--disable-stdout-logs", "--enable-external-lib-logs", "--disable-external-lib-logs")


def split_ros_args(argv: Sequence[str]) -> tuple[list[str], list[str]]:
    """(the other arguments, the ROS arguments): everything between each ``--ros-args`` and
    the next ``--`` (or the end) is ROS's, as rcl splits a command line."""
    rest, ros, inside = [], [], False
    for a in argv:
        if a == "--ros-args":
            inside = True
        elif inside and a == "--":
            inside = False
        elif inside:
            ros.append(a)
        else:
            rest.append(a)
    return rest, ros


def parse_ros_args(ros: Sequence[str], node_name: str | None = None) -> RosArgs:
    """Parse the ROS arguments (:func:`split_ros_args`): ``-r/--remap [NODE:]FROM:=TO``,
    ``-p/--param NAME:=VALUE`` (VALUE read as YAML, as rcl does), ``--params-file FILE``, and
    rcl's logging and enclave options (accepted, no effect). A remap rule prefixed with another
    node's name is not this node's (``node_name``: None, this node's name from the rules).
    Anything else raises :class:`ConfigError`."""
    remap, params, files, ignored = [], [], [], []
    k = 0
    ros = list(ros)

    def value(opt: str) -> str:
        if k + 1 >= len(ros):
            raise ConfigError(f"--ros-args {opt}: expects a value")
        return ros[k + 1]

    while k < len(ros):
        a = ros[k]
        if a in ("-r", "--remap"):
            remap.append(value(a))
            k += 2
        elif a in ("-p", "--param"):
            rule = value(a)
            name, sep, text = rule.partition(":=")
            if not sep or not name:
                raise ConfigError(f"--ros-args -p {rule!r}: expected NAME:=VALUE, e.g. -p dt:=0.01")
            params.append((name, _yaml_value(text, f"-p {rule}")))
            k += 2
        elif a == "--params-file":
            files.append(value(a))
            k += 2
        elif a in _ROS_IGNORED_WITH_VALUE:
            ignored.append(f"{a} {value(a)}")
            k += 2
        elif a in _ROS_IGNORED_FLAGS:
            ignored.append(a)
            k += 1
        else:
            raise ConfigError(f"--ros-args: unknown ROS argument {a!r} (swmr takes -r, -p, --params-file, "
                              "-e, --log-level and rcl's logging flags)")
    # Node-prefixed rules ("NODE:FROM:=TO") apply to that node only.
    own, plain = [], []
    for rule in remap:
        head, sep, _ = rule.partition(":=")
        (own if ":" in head else plain).append(rule)
    name = node_name or node_name_from_remap([r for r in plain if r.startswith(("__node", "__name"))])
    mine = list(plain)
    for rule in own:
        prefix, _, rest = rule.partition(":")
        if prefix == name:
            mine.append(rest)
    return RosArgs(tuple(mine), tuple(params), tuple(files), tuple(ignored))


def _yaml_value(text: str, where: str):
    try:
        import yaml
    except ImportError:  # pragma: no cover - a dependency of the ros2 extra
        raise ConfigError(f"{where}: reading ROS parameters needs PyYAML: pip install \"swmr[ros2]\"") from None
    try:
        return yaml.safe_load(text) if text.strip() else ""
    except yaml.YAMLError as exc:
        raise ConfigError(f"{where}: not a YAML value: {str(exc).splitlines()[0]}") from None


PARAMS_FILE_BYTES_MAX = 1024 * 1024  # [bytes] a ROS 2 parameter file read by swmr ros2


def _node_pattern_matches(pattern: str, fqn: str) -> bool:
    """rcl's node-name patterns in a parameter file: ``/**`` any node, ``*`` one token,
    ``**`` any tokens; a leading '/' is optional."""
    pat = [t for t in pattern.strip("/").split("/") if t]
    name = [t for t in fqn.strip("/").split("/") if t]

    def match(i: int, j: int) -> bool:
        if i == len(pat):
            return j == len(name)
        if pat[i] == "**":
            return any(match(i + 1, jj) for jj in range(j, len(name) + 1))
        return j < len(name) and (pat[i] == "*" or pat[i] == name[j]) and match(i + 1, j + 1)

    return match(0, 0)


def load_params_file(path: str | Path, node_fqn: str) -> list[tuple[str, object]]:
    """The parameters of node ``node_fqn`` (e.g. ``/robot1/swmr``) in a ROS 2 parameter file,
    in file order: each ``<node pattern>: ros__parameters: {...}`` entry whose pattern matches
    (``/**``, ``/ns/node``, ``node``, nested ``ns: node: ros__parameters``); nested parameter
    names joined with '.'. Errors are one line naming the file."""
    try:
        import yaml
    except ImportError:  # pragma: no cover
        raise ConfigError("--params-file: reading ROS parameter files needs PyYAML: pip install \"swmr[ros2]\"") from None
    path = Path(path)
    try:
        if path.stat().st_size > PARAMS_FILE_BYTES_MAX:
            raise ConfigError(f"--params-file {str(path)!r}: larger than {PARAMS_FILE_BYTES_MAX} bytes")
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(f"--params-file {str(path)!r}: cannot read: {exc.strerror or exc}") from None
    except (yaml.YAMLError, UnicodeDecodeError, RecursionError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigError(f"--params-file {path}: not a YAML parameter file: {first}") from None
    if data is None:
        return []
    if not isinstance(data, dict):
        raise ConfigError(f"--params-file {path}: expected a mapping of node names to ros__parameters")
    out: list[tuple[str, object]] = []
    found = [False]

    def flatten(prefix: str, value) -> None:
        if isinstance(value, dict):
            for k, v in value.items():
                flatten(f"{prefix}.{k}" if prefix else str(k), v)
        else:
            out.append((prefix, value))

    def walk(node_path: list[str], value, depth: int) -> None:
        if not isinstance(value, dict) or depth > 16:
            raise ConfigError(f"--params-file {path}: {'/'.join(node_path) or '(top)'}: expected a mapping "
                              "with ros__parameters")
        for k, v in value.items():
            if k == "ros__parameters":
                found[0] = True
                if _node_pattern_matches("/".join(node_path), node_fqn):
                    if not isinstance(v, dict):
                        raise ConfigError(f"--params-file {path}: ros__parameters of {'/'.join(node_path)} "
                                          "is not a mapping")
                    flatten("", v)
            else:
                walk(node_path + [str(k)], v, depth + 1)

    walk([], data, 0)
    if not found[0]:
        raise ConfigError(f"--params-file {path}: no ros__parameters (expected e.g. '/**:\\n  "
                          "ros__parameters:\\n    dt: 0.01')")
    return out


# -- discovery as rmw_cyclonedds configures it ----------------------------------------------
STATIC_PEER_LENGTH_MAX = 255  # rmw's RMW_DISCOVERY_OPTIONS_STATIC_PEERS_MAX_LENGTH - 1
DISCOVERY_RANGES = ("SUBNET", "LOCALHOST", "OFF", "SYSTEM_DEFAULT")


def discovery_from_env(environ: dict | None = None) -> tuple[str, tuple[str, ...], tuple[str, ...]]:
    """(range, static peers, warnings) from ``ROS_LOCALHOST_ONLY``,
    ``ROS_AUTOMATIC_DISCOVERY_RANGE`` and ``ROS_STATIC_PEERS``, as rcl reads them for
    rmw_cyclonedds (Jazzy and later): ``ROS_LOCALHOST_ONLY=1`` means the range LOCALHOST and
    no static peers; the range is SUBNET when unset, LOCALHOST (with a warning) when not one of
    :data:`DISCOVERY_RANGES`; the peers are the ``;``-separated entries (longer than 255
    characters: skipped with a warning), none with the range OFF."""
    env = os.environ if environ is None else environ
    warnings = []
    if env.get("ROS_LOCALHOST_ONLY", "").startswith("1"):
        return "LOCALHOST", (), ("ROS_LOCALHOST_ONLY=1: discovery on localhost only; "
                                 "ROS_AUTOMATIC_DISCOVERY_RANGE and ROS_STATIC_PEERS are ignored",)
    text = env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "")
    if text == "":
        rng = "SUBNET"
    elif text in DISCOVERY_RANGES:
        rng = text
    else:
        rng = "LOCALHOST"
        warnings.append(f"ROS_AUTOMATIC_DISCOVERY_RANGE={text!r}: not one of "
                        f"{', '.join(DISCOVERY_RANGES)}; assuming LOCALHOST (as rcl does)")
    peers = []
    if rng != "OFF":
        for peer in env.get("ROS_STATIC_PEERS", "").split(";"):
            if not peer:
                continue
            if len(peer) > STATIC_PEER_LENGTH_MAX:
                warnings.append(f"ROS_STATIC_PEERS: a peer of {len(peer)} characters is longer than "
                                f"{STATIC_PEER_LENGTH_MAX}; skipped")
                continue
            peers.append(peer)
    if peers and rng == "SYSTEM_DEFAULT":
        warnings.append(f"ROS_STATIC_PEERS: {len(peers)} peer(s) ignored with "
                        "ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT")
        peers = []
    return rng, tuple(peers), tuple(warnings)


def _xml_attr(text: str) -> str:
    return (text.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")
            .replace(">", "&gt;"))


def dds_config(localhost: bool = False, environ: dict | None = None) -> tuple[str | None, tuple[str, ...]]:
    """(the Cyclone DDS configuration of the node's domain, warnings): what rmw_cyclonedds
    puts before ``$CYCLONEDDS_URI`` for the ``ROS_*`` discovery variables
    (:func:`discovery_from_env`), then :data:`LOCALHOST_CONFIG` with ``localhost``, then
    ``$CYCLONEDDS_URI`` (later settings win, so the user's file has the last word). None when
    nothing is added to ``$CYCLONEDDS_URI`` (Cyclone DDS reads it itself)."""
    env = os.environ if environ is None else environ
    rng, peers, warnings = discovery_from_env(env)
    parts = []
    add_localhost = rng == "LOCALHOST"
    no_multicast = rng in ("LOCALHOST", "OFF")
    if rng in ("SUBNET", "LOCALHOST") and (peers or add_localhost) or no_multicast:
        xml = "<CycloneDDS><Domain>"
        if no_multicast:
            xml += "<General><AllowMulticast>false</AllowMulticast></General>"
        if rng == "OFF":
            # No automatic discovery: a domain tag no other process has.
            xml += f"<Discovery><ParticipantIndex>none</ParticipantIndex><Tag>ros_discovery_off_{os.getpid()}</Tag>"
        else:
            xml += "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>"
        if rng != "OFF" and (peers or add_localhost):
            xml += "<Peers>" + ('<Peer address="localhost"/>' if add_localhost else "")
            xml += "".join(f'<Peer address="{_xml_attr(p)}"/>' for p in peers) + "</Peers>"
        xml += "</Discovery></Domain></CycloneDDS>"
        parts.append(xml)
    if localhost:
        parts.append(LOCALHOST_CONFIG)
    if not parts:
        return None, warnings
    uri = env.get("CYCLONEDDS_URI", "").strip()
    if uri:
        parts.append(uri)
    return ",".join(parts), warnings


def domain_id_from_env(environ: dict | None = None) -> int:
    """ROS 2's domain id: ``$ROS_DOMAIN_ID``, 0 when unset or empty."""
    text = (os.environ if environ is None else environ).get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return 0
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= DOMAIN_ID_MAX:
        raise ConfigError(f"ROS_DOMAIN_ID={text!r}: expected an integer in [0, {DOMAIN_ID_MAX}]")
    return value


def _diagonal(values: Sequence[float], what: str) -> tuple[float, ...]:
    """A 6 x 6 row-major covariance with ``values`` on its diagonal."""
    vals = tuple(float(v) for v in values)
    if len(vals) != 6 or not all(math.isfinite(v) and v >= 0 for v in vals):
        raise ConfigError(f"{what} = {values!r}: expected 6 finite variances >= 0 (x, y, z, roll, pitch, yaw)")
    return tuple(vals[i] if i == j else 0.0 for i in range(6) for j in range(6))


@dataclass(frozen=True, slots=True, kw_only=True)
class NodeConfig:
    """How the node meets ROS 2: names, frames, QoS, domain, timeouts. Validated on creation."""

    namespace: str = "/"  # relative topic names are put in it
    remap: tuple[str, ...] = ()  # ROS 2 rules "FROM:=TO" (and "__ns:=/NS")
    domain_id: int | None = None  # None: $ROS_DOMAIN_ID, else 0
    qos_depth: int = 10  # keep-last depth of every topic (see the module's QoS table)
    stamped: bool = False  # cmd_vel is geometry_msgs/TwistStamped
    # TwistStamped only: a cmd_vel stamped more than this before (or after) the node's clock is
    # rejected (diff_drive_controller's cmd_vel_timeout); a zero stamp means "now"; inf: no check.
    cmd_vel_timeout: float = 0.5  # [s]
    max_sample_size: int = 16 * 1024  # a larger cmd_vel or joint_states sample is dropped unread [bytes]
    # The ROS 2 distribution met (the GID size of ros_discovery_info: 24 bytes up to Humble,
    # 16 from Iron on); None: $ROS_DISTRO, else "jazzy".
    ros_distro: str | None = None
    steer_command: str = "position"  # swmr/steer_commands carries "position" or "velocity"
    odom_frame: str = "odom"
    base_frame: str = "base_link"
    enable_odom_tf: bool = True  # publish odom -> base_link on /tf (tf2_msgs/TFMessage)
    # odom and /tf at most this often (diff_drive_controller's publish_rate), on the steps;
    # inf: every step. The joint commands go out every step.
    publish_rate: float = 50.0  # [Hz]
    # Put before both frame ids (in odom and /tf), as diff_drive_controller: "~" is the
    # namespace ("robot1/" in /robot1, nothing in /), "" no prefix.
    tf_frame_prefix: str = "~"
    joint_state_timeout: float = 0.1  # a joint value older than this is stale [s]
    brake_time: float = 2.0  # longest braking when stopping, before the zero command [s]
    localhost: bool = False  # Cyclone DDS on 127.0.0.1 only (LOCALHOST_CONFIG)
    # Stamp messages (and age TwistStamped) with the newest /clock (rosgraph_msgs/Clock), 0
    # before the first, as rclcpp's sim time; the loop still runs every dt on the monotonic clock.
    use_sim_time: bool = False
    # A watchdog process (see Ros2Node): when the node dies (SIGKILL, a crash) or stalls for
    # watchdog_timeout, it publishes zero drive velocities (and zero steer velocities with
    # steer_command "velocity"). `swmr ros2` starts it unless --no-watchdog.
    watchdog: bool = False
    watchdog_timeout: float = 0.25  # [s] no period for this long: the node has stalled
    # Odometry covariance diagonals (x, y, z, roll, pitch, yaw): planar motion, z/roll/pitch
    # not estimated (large variances, as ROS 2 drive controllers publish).
    pose_covariance: tuple[float, ...] = (1e-3, 1e-3, 1e6, 1e6, 1e6, 1e-2)
    twist_covariance: tuple[float, ...] = (1e-3, 1e-3, 1e6, 1e6, 1e6, 1e-2)
    topics: dict[str, str] = field(init=False, hash=False)  # key -> fully qualified name
    node_name: str = field(init=False)  # from "__node:=NAME" in remap, else "swmr"

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "remap", (self.remap,) if isinstance(self.remap, str) else tuple(str(r) for r in self.remap))
        set_(self, "topics", resolve_topics(self.namespace, self.remap))
        set_(self, "node_name", node_name_from_remap(self.remap))
        for rule in self.remap:
            if rule.startswith("__ns:="):
                set_(self, "namespace", rule.partition(":=")[2])
        if self.domain_id is None:
            set_(self, "domain_id", domain_id_from_env())
        elif isinstance(self.domain_id, bool) or not isinstance(self.domain_id, int) \
                or not 0 <= self.domain_id <= DOMAIN_ID_MAX:
            raise ConfigError(f"domain_id = {self.domain_id!r}: expected an integer in [0, {DOMAIN_ID_MAX}]")
        if isinstance(self.qos_depth, bool) or not isinstance(self.qos_depth, int) \
                or not 1 <= self.qos_depth <= QOS_DEPTH_MAX:
            raise ConfigError(f"qos_depth = {self.qos_depth!r}: expected an integer in [1, {QOS_DEPTH_MAX}]")
        if self.steer_command not in ("position", "velocity"):
            raise ConfigError(f"steer_command = {self.steer_command!r}: expected 'position' or 'velocity'")
        for name in ("odom_frame", "base_frame"):
            value = getattr(self, name)
            if not isinstance(value, str) or not value or any(c.isspace() for c in value):
                raise ConfigError(f"{name} = {value!r}: expected a frame id without spaces, e.g. 'odom'")
        if not (isinstance(self.joint_state_timeout, (int, float)) and 0 < self.joint_state_timeout < math.inf):
            raise ConfigError(f"joint_state_timeout = {self.joint_state_timeout!r}: expected a finite number > 0 [s]")
        if self.ros_distro is None:
            env = os.environ.get("ROS_DISTRO", "").strip().lower()
            set_(self, "ros_distro", env if env in GID_SIZES else "jazzy")
        elif self.ros_distro not in GID_SIZES:
            raise ConfigError(f"ros_distro = {self.ros_distro!r}: expected one of {', '.join(GID_SIZES)}")
        if not (isinstance(self.publish_rate, (int, float)) and self.publish_rate > 0):
            raise ConfigError(f"publish_rate = {self.publish_rate!r}: expected a number > 0 [Hz] (inf: every step)")
        if not (isinstance(self.watchdog_timeout, (int, float)) and 0.01 <= self.watchdog_timeout <= 10.0):
            raise ConfigError(f"watchdog_timeout = {self.watchdog_timeout!r}: expected a number in [0.01, 10] [s]")
        if not (isinstance(self.cmd_vel_timeout, (int, float)) and self.cmd_vel_timeout > 0):
            raise ConfigError(f"cmd_vel_timeout = {self.cmd_vel_timeout!r}: expected a number > 0 [s] (inf: no check)")
        if isinstance(self.max_sample_size, bool) or not isinstance(self.max_sample_size, int) \
                or not SAMPLE_SIZE_MIN <= self.max_sample_size <= SAMPLE_SIZE_MAX:
            raise ConfigError(f"max_sample_size = {self.max_sample_size!r}: expected an integer in "
                              f"[{SAMPLE_SIZE_MIN}, {SAMPLE_SIZE_MAX}] [bytes]")
        if not (isinstance(self.brake_time, (int, float)) and 0 <= self.brake_time < math.inf):
            raise ConfigError(f"brake_time = {self.brake_time!r}: expected a finite number >= 0 [s]")
        _diagonal(self.pose_covariance, "pose_covariance")
        _diagonal(self.twist_covariance, "twist_covariance")
        if not isinstance(self.tf_frame_prefix, str) or any(c.isspace() for c in self.tf_frame_prefix):
            raise ConfigError(f"tf_frame_prefix = {self.tf_frame_prefix!r}: expected a prefix without spaces "
                              "('~': the namespace, '': none)")

    @property
    def frame_prefix(self) -> str:
        """The resolved prefix of the frame ids (diff_drive_controller's ``tf_frame_prefix``):
        '~' replaced by the namespace, no leading '/', a trailing '/' unless empty."""
        prefix = self.tf_frame_prefix.replace("~", self.namespace).strip("/")
        prefix = re.sub("/+", "/", prefix)
        return prefix + "/" if prefix else ""

    @property
    def odom_frame_id(self) -> str:
        return self.frame_prefix + self.odom_frame

    @property
    def base_frame_id(self) -> str:
        return self.frame_prefix + self.base_frame

    @property
    def gid_size(self) -> int:
        """The bytes of a GID in ros_discovery_info for :attr:`ros_distro`."""
        return GID_SIZES[self.ros_distro]

    @property
    def node_fqn(self) -> str:
        """The fully qualified node name, e.g. ``/robot1/swmr``."""
        return self.namespace.rstrip("/") + "/" + self.node_name

    @property
    def diagnostic_name(self) -> str:
        """``DiagnosticStatus.name``: the node's name without the leading '/' and the task, as
        ROS 2's diagnostic_updater names it (``swmr: controller``, ``robot1/swmr: controller``):
        two nodes' statuses are two statuses."""
        return self.node_fqn.lstrip("/") + ": controller"


class Command(NamedTuple):
    """The joint command of one period, in model order."""

    steer_angles: tuple[float, ...]  # beta_ref [rad]
    steer_rates: tuple[float, ...]  # beta_dot_ref [rad/s]
    drive_rates: tuple[float, ...]  # phi_dot_ref [rad/s]
    drive_angles: tuple[float, ...]  # integral of phi_dot_ref from the measured start [rad]


class NodeStep(NamedTuple):
    """One control period of the node: the inputs the step used, its output and command."""

    time: float  # the node's monotonic clock at the step [s]
    twist_des: tuple[float, float, float] | None  # the cmd_vel given to the step (None: hold)
    command_stamp: int | None  # that cmd_vel's source timestamp [ns since the epoch], if known
    measured: JointState  # the measurement given to the step (NaN where missing or stale)
    out: StepOutput
    command: Command
    pose: tuple[float, float, float]  # odometry pose_base_in_odom after the step (x, y, theta)
    stamp: int | None = None  # the header stamp of the step's messages [ns since the epoch]


class _Joint:
    """The newest value of one joint quantity and when it arrived."""

    __slots__ = ("value", "time")

    def __init__(self) -> None:
        self.value, self.time = math.nan, -math.inf


class NodeCore:
    """The deterministic node: received samples in, controller steps out; no DDS, no clock.

    Call :meth:`command` and :meth:`joint_states` with each sample and the time it arrived
    (a monotonic clock [s]), then :meth:`step` once per period. Given the same calls, the
    same steps come out; each :class:`NodeStep` holds the exact inputs given to
    :meth:`swmr.Controller.step`, so an offline controller fed them reproduces its output.
    """

    def __init__(self, model: RobotModel, params: ControllerParams, config: NodeConfig | None = None,
                 *, backend: str = "auto", joints: JointMap | None = None) -> None:
        self.model, self.params = model, params
        self.config = config or NodeConfig()
        self.controller = Controller.on_backend(backend, model, params)
        n = model.num_wheels
        if joints is not None and joints.num_wheels != n:
            raise ConfigError(f"joints: a JointMap of {joints.num_wheels} wheels for a model of {n}")
        # The joints' signs and zero offsets (joint_states in, commands out); the steps, the
        # controller and NodeStep are in the model's convention.
        self.joints = joints if joints is not None and not joints.is_identity else None
        index = {}
        for i, name in enumerate(model.steer_joint_names):
            index.setdefault(name, []).append(("steer", i))
        for i, name in enumerate(model.drive_joint_names):
            index.setdefault(name, []).append(("drive", i))
        self._index = index
        self._steer_pos = [_Joint() for _ in range(n)]
        self._steer_vel = [_Joint() for _ in range(n)]
        self._drive_pos = [_Joint() for _ in range(n)]
        self._drive_vel = [_Joint() for _ in range(n)]
        self._twist: tuple[float, float, float] | None = None
        self._twist_stamp: int | None = None
        self.started = False
        self.initial_steer_angles: tuple[float, ...] | None = None
        self.pose = (0.0, 0.0, 0.0)
        self.last: NodeStep | None = None
        self._drive_angles = [0.0] * n
        self.counts = {"steps": 0, "cmd_vel": 0, "joint_states": 0, "joint_states_malformed": 0,
                       "joint_states_foreign": 0, "commands_rejected": 0, "late_periods": 0}
        self.problem_time = -math.inf  # when the last input problem was counted [s]
        self.mismatches: tuple[str, ...] = ()  # endpoints that cannot match (set by the DDS node)
        self._logged: set[str] = set()

    def problem(self, kind: str, detail: str, t: float | None = None) -> None:
        """Count an input problem of ``kind`` (a key of :attr:`counts`, in /diagnostics); the
        first of each kind is logged (``logging`` name ``swmr.ros2``), later ones only counted."""
        self.counts[kind] = self.counts.get(kind, 0) + 1
        if t is not None:
            self.problem_time = t
        if kind not in self._logged:
            self._logged.add(kind)
            _log.warning("%s: %s (further ones are counted in /diagnostics as %s)", kind, detail, kind)

    def command_stamped(self, twist: Sequence[float], stamp: int, frame_id: str, now: int,
                        t: float | None = None) -> bool:
        """A ``TwistStamped`` sample: taken as :meth:`command` unless its stamp [ns] is more
        than ``cmd_vel_timeout`` away from ``now`` [ns] (a zero stamp is "now", as
        diff_drive_controller reads it) or its frame is neither empty nor ``base_frame``.
        Returns whether it was taken."""
        cfg = self.config
        age = 0.0 if stamp == 0 else (now - stamp) * 1e-9
        if not abs(age) <= cfg.cmd_vel_timeout:
            self.problem("cmd_vel_stale", f"a TwistStamped stamped {age:+.3f} s from the node's clock "
                         f"(|age| > cmd_vel_timeout = {cfg.cmd_vel_timeout} s) was ignored", t)
            return False
        if frame_id not in ("", cfg.base_frame, cfg.base_frame_id):
            self.problem("cmd_vel_wrong_frame", f"a TwistStamped in frame {frame_id!r} was ignored "
                         f"(expected {cfg.base_frame!r} or empty)", t)
            return False
        self.command(twist, stamp or now)
        return True

    # -- samples in ----------------------------------------------------------------------
    def command(self, twist: Sequence[float], stamp: int | None = None) -> None:
        """A ``cmd_vel`` sample (v_x [m/s], v_y [m/s], omega_z [rad/s]); the newest wins.
        Its values are given to the controller as they are (it rejects non-finite ones)."""
        self._twist = (float(twist[0]), float(twist[1]), float(twist[2]))
        self._twist_stamp = stamp
        self.counts["cmd_vel"] += 1

    def joint_states(self, names: Sequence[str], position: Sequence[float],
                     velocity: Sequence[float], t: float) -> None:
        """A ``sensor_msgs/JointState`` sample that arrived at ``t`` [s]. Joints are matched by
        name (any order, other joints ignored, the first of repeated names used). A position
        or velocity array that is neither empty nor as long as ``names`` is malformed and
        ignored; a message naming none of the model's joints is ignored (another publisher's)."""
        self.counts["joint_states"] += 1
        names = list(names)
        arrays = []
        for what, values in (("position", position), ("velocity", velocity)):
            values = list(values)
            if values and len(values) != len(names):
                self.problem("joint_states_malformed", f"a joint_states with {len(names)} names and "
                             f"{len(values)} {what} values: its {what} was ignored", t)
                values = []
            arrays.append(values)
        pos, vel = arrays
        seen, matched = set(), False
        for j, name in enumerate(names):
            if name in seen or name not in self._index:
                continue
            seen.add(name)
            matched = True
            jm = self.joints
            for kind, i in self._index[name]:
                if kind == "steer":
                    targets = ((self._steer_pos[i], pos, jm and jm.steer_angle_to_model),
                               (self._steer_vel[i], vel, jm and jm.steer_rate_to_model))
                else:
                    targets = ((self._drive_pos[i], pos, jm and jm.drive_to_model),
                               (self._drive_vel[i], vel, jm and jm.drive_to_model))
                for joint, values, to_model in targets:
                    if values:
                        v = float(values[j])
                        joint.value, joint.time = (to_model(i, v) if to_model else v), t
        if not matched:
            self.counts["joint_states_foreign"] += 1  # another robot's or an arm's: not a problem

    def _fresh(self, joints: list[_Joint], t: float) -> tuple[float, ...]:
        limit = self.config.joint_state_timeout
        return tuple(j.value if t - j.time <= limit else math.nan for j in joints)

    def measurement(self, t: float) -> JointState:
        """The joint state at ``t`` from the newest values (NaN where missing or stale)."""
        return JointState(self._fresh(self._steer_pos, t), self._fresh(self._steer_vel, t),
                          self._fresh(self._drive_vel, t))

    # -- steps out -----------------------------------------------------------------------
    def _start(self, measured: JointState, t: float) -> bool:
        if not all(math.isfinite(b) for b in measured.steer_angles):
            return False
        self.controller.reset(measured.steer_angles)
        self.initial_steer_angles = measured.steer_angles
        self._drive_angles = [a if math.isfinite(a) else 0.0 for a in self._fresh(self._drive_pos, t)]
        self.started = True
        return True

    def step(self, t: float, *, twist: Sequence[float] | None = None, braking: bool = False,
             stamp: int | None = None) -> NodeStep | None:
        """One control period at ``t`` [s]: the newest cmd_vel since the last step (or
        ``twist`` if given; a zero twist when ``braking``) and the joint state. None until the
        first joint_states with every steer position has arrived. ``stamp`` is kept in the
        :class:`NodeStep` (the time stamp of its messages)."""
        measured = self.measurement(t)
        if not self.started and not self._start(measured, t):
            return None
        cmd_stamp = None
        if braking:
            twist_des = (0.0, 0.0, 0.0)
        elif twist is not None:
            twist_des = (float(twist[0]), float(twist[1]), float(twist[2]))
        else:
            twist_des, cmd_stamp = self._twist, self._twist_stamp
        self._twist = self._twist_stamp = None
        out = self.controller.step(twist_des, (0.0, 0.0, 0.0), measured)
        dt = self.params.dt
        for i, rate in enumerate(out.drive_rates):
            self._drive_angles[i] += dt * rate
        self.pose = integrate_pose_se2(self.pose, out.twist_measured, dt)  # eq. (6) integrated
        command = Command(out.steer_angles, out.steer_rates, out.drive_rates, tuple(self._drive_angles))
        self.counts["steps"] += 1
        if out.status & Status.COMMAND_REJECTED:
            self.counts["commands_rejected"] += 1
        self.last = NodeStep(t, twist_des, cmd_stamp, measured, out, command, self.pose, stamp)
        return self.last

    def at_rest(self) -> bool:
        """The last command has every steer and drive rate below :data:`AT_REST`."""
        if self.last is None:
            return True
        c = self.last.command
        return all(abs(r) < AT_REST for r in c.steer_rates + c.drive_rates)

    def joint_command(self, command: Command) -> Command:
        """A model-convention command in the joints' convention (their signs and zero offsets;
        the same command when the joints are as the model's)."""
        if self.joints is None:
            return command
        return Command(*self.joints.command_to_joint(*command))

    def zero_command(self) -> Command:
        """Every velocity zero, the steer positions held where last commanded (or measured)."""
        n = self.model.num_wheels
        if self.last is not None:
            angles, drives = self.last.command.steer_angles, self.last.command.drive_angles
        else:
            angles, drives = (self.initial_steer_angles or (math.nan,) * n), tuple(self._drive_angles)
        return Command(tuple(angles), (0.0,) * n, (0.0,) * n, tuple(drives))


# -- diagnostics ---------------------------------------------------------------------------
_ERROR_FLAGS = Status.MEASUREMENT_TIMEOUT | Status.NUMERIC_OVERFLOW
_WARN_FLAGS = (Status.MEASUREMENT_FAULT | Status.MEASUREMENT_INCONSISTENT | Status.ENCODER_FROZEN
               | Status.COMMAND_REJECTED)
_NOTABLE_FLAGS = _ERROR_FLAGS | _WARN_FLAGS | Status.COMMAND_STALE | Status.COMMAND_SATURATED
OK, WARN, ERROR = 0, 1, 2  # diagnostic_msgs/DiagnosticStatus levels


class Diagnostic(NamedTuple):
    level: int  # OK, WARN or ERROR
    message: str
    values: tuple[tuple[str, str], ...]


def diagnose(core: NodeCore, late: bool = False, now: float | None = None) -> Diagnostic:
    """The node's condition: ERROR on a measurement timeout or overflow, WARN on a
    measurement fault, a rejected command, late periods, while waiting for joint_states, while
    an endpoint on a topic of the node cannot match it (:attr:`NodeCore.mismatches`) and for
    :data:`PROBLEM_WARN_TIME` after a dropped input sample (at time ``now`` [s]); the message
    lists the status flags of the last step and those conditions."""
    counts = tuple((k, str(v)) for k, v in core.counts.items())
    notes = "".join(f"; {m}" for m in core.mismatches)
    if now is not None and now - core.problem_time <= PROBLEM_WARN_TIME:
        notes += "; input samples dropped (see the counts)"
    if not core.started:
        names = ", ".join(core.model.steer_joint_names)
        return Diagnostic(WARN, f"waiting for joint_states with the steer joints {names}" + notes, counts)
    status = core.last.out.status if core.last is not None else Status(0)
    level = ERROR if status & _ERROR_FLAGS else WARN if (status & _WARN_FLAGS or late or notes) else OK
    flags = "|".join(m.name for m in Status if status & m)
    message = flags + (" (late periods)" if late else "") + notes
    return Diagnostic(level, message, (("status", flags),) + counts)


def _condition(core: NodeCore, late: bool, now: float) -> tuple:
    """What a change of publishes /diagnostics at once: the notable flags, the level."""
    status = core.last.out.status if core.last is not None else None
    return (core.started, late, (status & _NOTABLE_FLAGS) if status is not None else None,
            core.mismatches, now - core.problem_time <= PROBLEM_WARN_TIME)


# -- the DDS node --------------------------------------------------------------------------
class McapRecorder:
    """Records the node's received and sent messages in an MCAP file (CDR as on the wire,
    ``ros2msg`` schemas): ``swmr replay FILE.mcap`` replays its ``/cmd_vel``; Foxglove and
    PlotJuggler open it. Each message's log time is the period it was taken or sent in
    [ns since the epoch]; a received message's publish time is its DDS source timestamp."""

    def __init__(self, path: str | Path, topics: dict[str, str]) -> None:
        require("mcap", "log", "Writing MCAP logs")
        from mcap.writer import CompressionType, Writer

        from ..formats.rosio import msgdef

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fh = self.path.open("wb")
        # Small uncompressed chunks: no period pays for compressing a large chunk.
        self._writer = Writer(self._fh, chunk_size=64 * 1024, compression=CompressionType.NONE)
        self._writer.start(profile="ros2", library="swmr")
        schemas, self._channels, self._seq = {}, {}, 0
        for topic, ros_type in topics.items():
            if ros_type not in schemas:
                schemas[ros_type] = self._writer.register_schema(
                    name=ros_type, encoding="ros2msg", data=msgdef(ros_type).encode())
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding="cdr", schema_id=schemas[ros_type])

    def write(self, topic: str, data: bytes, log_time: int, publish_time: int | None = None) -> None:
        self._seq += 1
        self._writer.add_message(channel_id=self._channels[topic], log_time=log_time, data=data,
                                 publish_time=log_time if publish_time is None else publish_time,
                                 sequence=self._seq)

    def close(self) -> None:
        if self._fh is not None:
            self._writer.finish()
            self._fh.close()
            self._fh = None


_TAKE: list = []  # (ddspy_take, the mask of every sample), once the extra is imported


def _take_raw(reader, limit: int) -> list:
    """Up to ``limit`` samples waiting in ``reader``, as (serialized bytes, sample info), none
    decoded (Cyclone DDS's Python take without its deserialization)."""
    if not _TAKE:
        from cyclonedds._clayer import ddspy_take
        from cyclonedds.core import InstanceState, SampleState, ViewState

        _TAKE.extend((ddspy_take, int(SampleState.Any | ViewState.Any | InstanceState.Any)))
    take, mask = _TAKE
    ret = take(reader._ref, mask, limit)
    if isinstance(ret, int):
        return []
    return [(data, info) for data, info in ret if info.valid_data]


def _within_budget(samples: list, budget: int) -> tuple[list, int]:
    """The newest samples whose sizes add up to at most ``budget`` bytes (in arrival order),
    and how many older ones were left out: a period decodes a bounded amount."""
    total, first = 0, len(samples)
    for k in range(len(samples) - 1, -1, -1):
        total += len(samples[k][0])
        if total > budget:
            break
        first = k
    return samples[first:], first


# The QoS of each endpoint. Readers: best effort, volatile (they match reliable and best-effort,
# volatile and transient-local writers: drivers and micro-ROS publish joint_states best effort).
# Command writers: reliable, volatile (ROS 2's default; a late-joining controller gets no old
# command). Odometry and diagnostics: reliable, transient local (volatile and transient-local
# readers both match them; a late joiner gets the last qos_depth samples).
_READERS = ("cmd_vel", "joint_states", "clock")
_LATCHED = ("odom", "diagnostics")


class Ros2Node:
    """:class:`NodeCore` on Cyclone DDS, stepped at ``params.dt`` on a monotonic clock.

    ``on_step(node_step)`` is called after each period's messages are published (e.g. to
    record the inputs the controller used). Use :meth:`run` (until ``stop`` is set or
    ``duration`` has passed), then :meth:`shutdown`, or :func:`serve` for both."""

    def __init__(self, model: RobotModel, params: ControllerParams, config: NodeConfig | None = None,
                 *, log: str | Path | None = None, on_step: Callable[[NodeStep], None] | None = None,
                 backend: str = "auto", joints: JointMap | None = None) -> None:
        require("cyclonedds", "ros2", "The ROS 2 node")
        from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription
        from cyclonedds.core import DDSException, Policy, Qos
        from cyclonedds.domain import Domain, DomainParticipant
        from cyclonedds.pub import DataWriter
        from cyclonedds.sub import DataReader
        from cyclonedds.topic import Topic
        from cyclonedds.util import duration

        from ..formats import ros2msgs as msgs

        self.msgs = msgs
        self.config = cfg = config or NodeConfig()
        self.core = NodeCore(model, params, cfg, backend=backend, joints=joints)
        self._watchdog_fd: int | None = None
        self._watchdog_ready: int | None = None
        self.watchdog: "subprocess.Popen | None" = None
        if cfg.watchdog:  # first: it imports and starts while this node does
            self._start_watchdog()
        self.on_step = on_step
        self.late_periods = 0
        self._late_until = -math.inf
        types = {"cmd_vel": msgs.TwistStamped if cfg.stamped else msgs.Twist,
                 "joint_states": msgs.JointState, "steer_commands": msgs.Float64MultiArray,
                 "drive_commands": msgs.Float64MultiArray, "joint_commands": msgs.JointState,
                 "odom": msgs.Odometry, "tf": msgs.TFMessage, "diagnostics": msgs.DiagnosticArray}
        if not cfg.enable_odom_tf:
            del types["tf"]
        if cfg.use_sim_time:
            types["clock"] = msgs.Clock
        self.sim_time: int | None = None  # the newest /clock [ns], with use_sim_time
        self.types = types
        # Keep the domain (its configuration) alive as long as the participant; one already
        # made in this process (by another node, a test's peers) is used as it is.
        self._domain = None
        xml, warnings = dds_config(cfg.localhost)
        for w in warnings:
            _log.warning("%s", w)
        if xml is not None:
            try:
                self._domain = Domain(cfg.domain_id, xml)
            except DDSException:
                pass
        try:
            self.participant = DomainParticipant(
                cfg.domain_id, qos=Qos(Policy.Userdata(data=f"enclave={ENCLAVE};".encode())))
        except DDSException as exc:
            raise ConfigError(f"Cyclone DDS cannot start in domain {cfg.domain_id}: {exc} (is "
                              "CYCLONEDDS_URI a valid configuration?)") from None
        xcdr1 = Policy.DataRepresentation(use_cdrv0_representation=True)
        history = Policy.History.KeepLast(cfg.qos_depth)
        reliable = Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100))
        self.qos = {
            "reader": Qos(Policy.Reliability.BestEffort, history, Policy.Durability.Volatile, xcdr1),
            "command": Qos(reliable, history, Policy.Durability.Volatile, xcdr1),
            "latched": Qos(reliable, history, Policy.Durability.TransientLocal, xcdr1),
        }
        kind = {k: "reader" if k in _READERS else "latched" if k in _LATCHED else "command" for k in types}
        self._kind = kind
        topics = {k: Topic(self.participant, msgs.dds_topic(cfg.topics[k]), t, qos=self.qos[kind[k]])
                  for k, t in types.items()}

        def endpoint_qos(key: str) -> Qos:  # as rmw_cyclonedds: the type hash in USER_DATA
            return Qos(*self.qos[kind[key]], Policy.Userdata(data=msgs.user_data(types[key].ros_type)))

        self.readers = {k: DataReader(self.participant, topics[k], qos=endpoint_qos(k)) for k in _READERS
                        if k in types}
        self.writers = {k: DataWriter(self.participant, topics[k], qos=endpoint_qos(k))
                        for k in types if k not in self.readers}
        self._join_graph()
        if cfg.watchdog:
            self._await_watchdog()
        # Discovery: the endpoints of other participants on the node's topics (mismatches).
        self._builtin = {"writer": BuiltinDataReader(self.participant, BuiltinTopicDcpsPublication),
                         "reader": BuiltinDataReader(self.participant, BuiltinTopicDcpsSubscription)}
        self._dds_topics = {msgs.dds_topic(cfg.topics[k]): k for k in types}
        self._remote: dict = {}  # endpoint key -> (role, topic key, type name, qos)
        self._discovery_time = -math.inf
        self._odom_time = -math.inf
        self._mismatches: tuple[str, ...] = ()
        self.recorder = McapRecorder(log, {cfg.topics[k]: t.ros_type for k, t in types.items()}) if log else None
        self._diag_time, self._diag_condition = -math.inf, None
        self._layout = msgs.MultiArrayLayout(
            dim=[msgs.MultiArrayDimension(label="wheels", size=model.num_wheels, stride=model.num_wheels)],
            data_offset=0)
        self._joint_names = list(model.steer_joint_names) + list(model.drive_joint_names)
        self._odom_frame, self._base_frame = cfg.odom_frame_id, cfg.base_frame_id
        from ..formats import cdr

        self._encoders = {
            "array": cdr.float64_multi_array_encoder("wheels", model.num_wheels),
            "joint_state": cdr.joint_state_encoder(self._base_frame, self._joint_names),
            "odom": cdr.odometry_encoder(self._odom_frame, self._base_frame),
            "tf": cdr.tf_encoder(self._odom_frame, self._base_frame)}
        self._pose_covariance = list(_diagonal(cfg.pose_covariance, "pose_covariance"))
        self._twist_covariance = list(_diagonal(cfg.twist_covariance, "twist_covariance"))

    def _join_graph(self) -> None:
        """The node in the ROS 2 graph (`ros2 node list`, `ros2 topic info -v`), as
        rmw_cyclonedds puts it there: one ParticipantEntitiesInfo on ros_discovery_info
        (reliable, transient local, keep last 1), naming the node and the GIDs of its readers
        and writers."""
        from cyclonedds.core import Policy, Qos
        from cyclonedds.pub import DataWriter
        from cyclonedds.topic import Topic
        from cyclonedds.util import duration

        msgs, cfg = self.msgs, self.config
        reliable = Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100))
        xcdr1 = Policy.DataRepresentation(use_cdrv0_representation=True)
        info_type = msgs.discovery_types(cfg.gid_size)
        one = Policy.History.KeepLast(1)
        info_qos = Qos(reliable, one, Policy.Durability.TransientLocal, xcdr1,
                       Policy.DurabilityService(0, one, -1, -1, -1), Policy.WriterDataLifecycle(autodispose=False))
        self._graph_writer = DataWriter(
            self.participant, Topic(self.participant, "ros_discovery_info", info_type, qos=info_qos),
            qos=Qos(*info_qos, Policy.Userdata(data=msgs.user_data(info_type.ros_type))))
        size = cfg.gid_size
        self.graph_info = info_type(
            gid=msgs.gid(self.participant.guid.bytes, size),
            node_entities_info_seq=[info_type.NodeEntitiesInfo(
                node_namespace=cfg.namespace, node_name=cfg.node_name,
                reader_gid_seq=[msgs.gid(r.guid.bytes, size) for r in self.readers.values()],
                writer_gid_seq=[msgs.gid(w.guid.bytes, size) for w in self.writers.values()])])
        self._graph_writer.write(self.graph_info)

    # -- discovery -----------------------------------------------------------------------
    def check_discovery(self) -> tuple[str, ...]:
        """Look at the endpoints discovered on the node's topics and set
        :attr:`NodeCore.mismatches`: a type other than the node's (Twist against TwistStamped
        on cmd_vel), a reader asking more durability than a writer of the node offers, an
        endpoint without XCDR1. Each new mismatch is logged once."""
        from cyclonedds.core import InstanceState, Policy

        own = self.participant.guid
        for role, reader in self._builtin.items():
            try:
                samples = reader.take(256)
            except Exception:  # noqa: BLE001 - discovery data we cannot read is no reason to stop
                continue
            for ep in samples:
                key = self._dds_topics.get(getattr(ep, "topic_name", None))
                if key is None or ep.participant_key == own:
                    continue
                if ep.sample_info.instance_state == InstanceState.Alive:
                    self._remote[ep.key] = (role, key, ep.type_name, ep.qos)
                else:
                    self._remote.pop(ep.key, None)
        found = []
        for role, key, type_name, qos in self._remote.values():
            ours = self.types[key]
            topic = self.config.topics[key]
            theirs = "publisher" if role == "writer" else "subscriber"
            if type_name != ours.__idl_typename__:
                found.append(f"{topic}: a {theirs} of {_ros_type(type_name)}, the node's is {ours.ros_type}"
                             + (" (start the node with --stamped / stamped:=true or without it)"
                                if key == "cmd_vel" else ""))
                continue
            rep = qos[Policy.DataRepresentation] if qos is not None else None
            if rep is not None and not rep.use_cdrv0_representation:
                found.append(f"{topic}: a {theirs} without XCDR1 (plain CDR, as ROS 2 uses)")
            durability = qos[Policy.Durability] if qos is not None else None
            if role == "reader" and key in self.writers and self._kind[key] == "command" \
                    and durability is not None and durability != Policy.Durability.Volatile:
                found.append(f"{topic}: a subscriber asks for {str(durability).rsplit('.', 1)[-1]} "
                             "durability, the node offers Volatile (a late joiner gets no old command)")
        mismatches = tuple(sorted(set(found)))
        for m in mismatches:
            if m not in self.core.mismatches and m not in self.core._logged:
                self.core._logged.add(m)
                _log.warning("%s", m)
        self._mismatches = mismatches
        self._set_notes()
        return mismatches

    # -- one period ----------------------------------------------------------------------
    def _samples(self, key: str, t: float) -> list:
        """This period's samples of input ``key``, oversized ones dropped unread, at most
        ``max_sample_size`` bytes of the newest."""
        core, limit = self.core, self.config.max_sample_size
        try:
            raw = _take_raw(self.readers[key], self.config.qos_depth)
        except Exception:  # noqa: BLE001 - nothing a peer sends may stop the node
            core.problem(f"{key}_undecodable", "a take failed", t)
            return []
        kept = []
        for data, info in raw:
            if len(data) > limit:
                core.problem(f"{key}_oversized", f"a sample of {len(data)} bytes was dropped unread "
                             f"(max_sample_size = {limit} bytes)", t)
            else:
                kept.append((data, info))
        kept, skipped = _within_budget(kept, limit)
        if skipped:
            core.counts[f"{key}_skipped"] = core.counts.get(f"{key}_skipped", 0) + skipped
        return kept

    def now_ns(self) -> int:
        """The stamp of this period's messages [ns]: the wall clock, or with use_sim_time the
        newest /clock (0 before the first, as rclcpp)."""
        if self.config.use_sim_time:
            return self.sim_time or 0
        return time.time_ns()

    def _receive_clock(self, t: float) -> None:
        from ..formats import cdr

        for data, info in self._samples("clock", t):
            try:
                self.sim_time = cdr.decode_clock(data)
            except cdr.CdrError as exc:
                self.core.problem("clock_malformed", f"a /clock that is not a rosgraph_msgs/Clock: {exc}", t)
        self._set_notes()

    def _set_notes(self) -> None:
        """:attr:`NodeCore.mismatches`: the discovered mismatches, and the wait for /clock."""
        waiting = ("use_sim_time: waiting for /clock",) if self.config.use_sim_time and self.sim_time is None else ()
        self.core.mismatches = self._mismatches + waiting

    def _receive(self, t: float, wall: int) -> None:
        from ..formats import cdr

        core, rec, cfg = self.core, self.recorder, self.config
        for data, info in self._samples("cmd_vel", t):
            try:
                if cfg.stamped:
                    stamp, frame, twist = cdr.decode_twist_stamped(data)
                    core.command_stamped(twist, stamp, frame, wall, t)
                else:
                    core.command(cdr.decode_twist(data), info.source_timestamp)
            except cdr.CdrError as exc:
                core.problem("cmd_vel_malformed", f"a cmd_vel that is not a {self.types['cmd_vel'].ros_type}: {exc}", t)
                continue
            if rec is not None:
                rec.write(cfg.topics["cmd_vel"], data, wall, info.source_timestamp)
        for data, info in self._samples("joint_states", t):
            try:
                names, position, velocity = cdr.decode_joint_state(data)
            except cdr.CdrError as exc:
                core.problem("joint_states_malformed", f"a joint_states that is not a sensor_msgs/JointState: {exc}", t)
                continue
            core.joint_states(names, position, velocity, t)
            if rec is not None:
                rec.write(cfg.topics["joint_states"], data, wall, info.source_timestamp)

    def _send(self, key: str, msg, wall: int) -> None:
        try:
            self.writers[key].write(msg)
        except Exception:  # noqa: BLE001 - a failed write (e.g. a full history) is not fatal
            return
        if self.recorder is not None:
            self.recorder.write(self.config.topics[key], msg.serialize(), wall)

    def _send_raw(self, key: str, data: bytes, wall: int) -> None:
        """Write a serialized sample (swmr.formats.cdr's encoders: a tenth of the Python
        serializer's time, checked byte for byte against it by the tests)."""
        from cyclonedds._clayer import ddspy_write

        data = data.ljust((len(data) + 3) & ~3, b"\0")  # to a multiple of 4, as Cyclone DDS's writer pads
        try:
            ret = ddspy_write(self.writers[key]._ref, data)
        except Exception:  # noqa: BLE001 - a failed write (e.g. a full history) is not fatal
            return
        if isinstance(ret, int) and ret < 0:
            return
        if self.recorder is not None:
            self.recorder.write(self.config.topics[key], data, wall)

    def publish_command(self, command: Command, wall: int) -> None:
        """The joint command (in the model's convention) on steer_commands, drive_commands and
        joint_commands, in the joints' convention (:meth:`NodeCore.joint_command`)."""
        command = self.core.joint_command(command)
        enc = self._encoders
        steer = command.steer_angles if self.config.steer_command == "position" else command.steer_rates
        self._send_raw("steer_commands", enc["array"](steer), wall)
        self._send_raw("drive_commands", enc["array"](command.drive_rates), wall)
        self._send_raw("joint_commands", enc["joint_state"](
            wall, command.steer_angles + command.drive_angles, command.steer_rates + command.drive_rates), wall)

    def _publish_odometry(self, step: NodeStep, wall: int) -> None:
        x, y, theta = step.pose
        vx, vy, wz = step.out.twist_measured
        rotation = (0.0, 0.0, math.sin(0.5 * theta), math.cos(0.5 * theta))
        self._send_raw("odom", self._encoders["odom"](
            wall, (x, y, 0.0, *rotation, *self._pose_covariance, vx, vy, 0.0, 0.0, 0.0, wz,
                   *self._twist_covariance)), wall)
        if "tf" in self.writers:  # odom -> base_link, as diff_drive_controller's enable_odom_tf
            self._send_raw("tf", self._encoders["tf"](wall, (x, y, 0.0), rotation), wall)

    def _publish_diagnostics(self, t: float, wall: int, force: bool = False) -> None:
        late = t < self._late_until
        condition = _condition(self.core, late, t)
        if not force and condition == self._diag_condition and t - self._diag_time < DIAGNOSTICS_PERIOD:
            return
        self._diag_time, self._diag_condition = t, condition
        d = diagnose(self.core, late, t)
        msgs = self.msgs
        status = msgs.DiagnosticStatus(
            level=d.level, name=self.config.diagnostic_name, message=d.message, hardware_id=self.core.model.name,
            values=[msgs.KeyValue(key=k, value=v) for k, v in d.values])
        self._send("diagnostics", msgs.DiagnosticArray(header=msgs.header(wall, ""), status=[status]), wall)

    def tick(self, t: float, *, braking: bool = False) -> NodeStep | None:
        """One period at monotonic time ``t`` [s]: take the samples, step, publish."""
        if self.config.use_sim_time:
            self._receive_clock(t)
        wall = self.now_ns()
        self._receive(t, wall)
        if t - self._discovery_time >= DISCOVERY_CHECK_PERIOD:
            self._discovery_time = t
            self.check_discovery()
        step = self.core.step(t, braking=braking, stamp=wall)
        if step is not None:
            self.publish_command(step.command, wall)
            if t - self._odom_time >= 1.0 / self.config.publish_rate - 0.5 * self.core.params.dt:
                self._odom_time = t
                self._publish_odometry(step, wall)
        self._publish_diagnostics(t, wall)
        self._heartbeat()
        if step is not None and self.on_step is not None:
            self.on_step(step)
        return step

    # -- the loop ------------------------------------------------------------------------
    def run(self, stop: threading.Event | None = None, duration: float | None = None) -> None:
        """Step at ``dt`` on the monotonic clock until ``stop`` is set or ``duration`` [s] has
        passed. A period started late by more than one period skips the missed ones (the
        controller's steps are ``dt`` apart; it is never run twice to catch up)."""
        dt = self.core.params.dt
        t0 = time.monotonic()
        k = 0
        while not (stop is not None and stop.is_set()):
            deadline = t0 + k * dt
            if duration is not None and deadline - t0 > duration + 1e-9:
                break
            wait = deadline - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            now = time.monotonic()
            if now - deadline > dt:
                skipped = int((now - deadline) / dt)
                self.late_periods += skipped
                self.core.counts["late_periods"] = self.late_periods
                self._late_until = now + DIAGNOSTICS_PERIOD
                k += skipped
            self.tick(now)
            k += 1

    def shutdown(self, stop_now: threading.Event | None = None) -> None:
        """Brake with a zero twist until at rest or for ``brake_time`` (not once ``stop_now``
        is set), publish the zero command, wait briefly for the readers' acknowledgements,
        close the log."""
        dt = self.core.params.dt
        t0 = time.monotonic()
        k = 1
        while (self.core.started and not self.core.at_rest()
               and k * dt <= self.config.brake_time + 1e-9
               and not (stop_now is not None and stop_now.is_set())):
            deadline = t0 + k * dt
            wait = deadline - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            self.tick(time.monotonic(), braking=True)
            k += 1
        wall = self.now_ns()
        command = self.core.zero_command()
        if self.core.started or self.config.steer_command == "velocity":
            self.publish_command(command, wall)
        else:  # no steer position known: the drives only
            n = self.core.model.num_wheels
            self._send("drive_commands", self.msgs.Float64MultiArray(layout=self._layout, data=[0.0] * n), wall)
        self._release_watchdog()  # the zero command is out: nothing left to watch
        self._publish_diagnostics(time.monotonic(), wall, force=True)
        from cyclonedds.util import duration

        for writer in self.writers.values():
            try:
                writer.wait_for_acks(duration(milliseconds=500))
            except Exception:  # noqa: BLE001 - best effort: we are leaving anyway
                pass
        self.close()

    def close(self) -> None:
        """Close the log and release the watchdog (the DDS entities go with the object)."""
        if self.recorder is not None:
            self.recorder.close()
        self._release_watchdog()

    def _release_watchdog(self) -> None:
        """Tell the watchdog the node is leaving cleanly (it then exits without a command)."""
        if self._watchdog_fd is not None:
            try:
                os.write(self._watchdog_fd, b"Q")  # a clean exit: nothing for the watchdog to do
                os.close(self._watchdog_fd)
            except OSError:
                pass
            self._watchdog_fd = None

    # -- the watchdog ----------------------------------------------------------------------
    def _start_watchdog(self) -> None:
        """A process of its own, holding the read end of a pipe the node writes a byte to every
        period: EOF (the node died: the kernel closes the pipe, at once) or no byte for
        ``watchdog_timeout`` (the node stalled) -> zero velocity commands on the node's command
        topics. It runs in a session of its own (Ctrl-C in the terminal does not reach it)."""
        import json
        import subprocess
        import sys

        cfg = self.config
        read, write = os.pipe()
        os.set_blocking(write, False)
        ready_read, ready_write = os.pipe()
        spec = {"fd": read, "ready_fd": ready_write, "domain_id": cfg.domain_id, "localhost": cfg.localhost, "timeout": cfg.watchdog_timeout,
                "qos_depth": cfg.qos_depth, "wheels": self.core.model.num_wheels,
                "topics": {k: cfg.topics[k] for k in self._watchdog_keys()}}
        code = "import sys; from swmr.front.ros2node import _watchdog_main; sys.exit(_watchdog_main(sys.argv[1]))"
        self.watchdog = subprocess.Popen([sys.executable, "-c", code, json.dumps(spec)],
                                         pass_fds=(read, ready_write), stdin=subprocess.DEVNULL,
                                         start_new_session=True)
        os.close(read)
        os.close(ready_write)
        self._watchdog_fd = write
        self._watchdog_ready = ready_read

    def _await_watchdog(self, timeout: float = 20.0) -> bool:
        """Wait until the watchdog has its DDS writers (it imports and starts beside the node):
        from the node's first period on, its death is covered."""
        import select

        fd, self._watchdog_ready = self._watchdog_ready, None
        if fd is None:
            return True
        try:
            ready, _, _ = select.select([fd], [], [], timeout)
            ok = bool(ready) and os.read(fd, 1) == b"R"
        finally:
            os.close(fd)
        if not ok:
            _log.warning("the watchdog did not start within %g s: the node runs without it", timeout)
        return ok

    def _watchdog_keys(self) -> tuple[str, ...]:
        return ("drive_commands", "steer_commands") if self.config.steer_command == "velocity" else ("drive_commands",)

    def _heartbeat(self) -> None:
        if self._watchdog_fd is not None:
            try:
                os.write(self._watchdog_fd, b".")
            except (BlockingIOError, InterruptedError):
                pass  # the pipe is full: the watchdog is behind, and knows we are alive
            except OSError:
                self._watchdog_fd = None  # the watchdog is gone


WATCHDOG_HOLD = 0.3  # [s] after the node died, the watchdog repeats the zero command this long
WATCHDOG_REPEAT = 0.02  # [s] ... every this often (a lost sample is replaced)


def _watchdog_main(spec_json: str) -> int:
    """The watchdog process (:meth:`Ros2Node._start_watchdog`): a DDS participant of its own
    with writers on the node's velocity command topics; zero velocities when the pipe from the
    node closes without the node's clean-exit byte, or stays silent for the timeout."""
    import json
    import select
    import sys

    spec = json.loads(spec_json)
    for s in (signal.SIGINT, signal.SIGTERM):  # it ends by itself, after the node
        signal.signal(s, signal.SIG_IGN)
    from cyclonedds.core import DDSException, Policy, Qos
    from cyclonedds.domain import Domain, DomainParticipant
    from cyclonedds.pub import DataWriter
    from cyclonedds.topic import Topic
    from cyclonedds.util import duration

    from ..formats import ros2msgs as msgs

    xml, _ = dds_config(spec["localhost"])
    domain = None
    if xml is not None:
        try:
            domain = Domain(spec["domain_id"], xml)
        except DDSException:
            pass
    participant = DomainParticipant(spec["domain_id"], qos=Qos(Policy.Userdata(data=f"enclave={ENCLAVE};".encode())))
    qos = Qos(Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
              Policy.History.KeepLast(spec["qos_depth"]), Policy.Durability.Volatile,
              Policy.DataRepresentation(use_cdrv0_representation=True))
    kind = msgs.Float64MultiArray
    writers = [DataWriter(participant, Topic(participant, msgs.dds_topic(name), kind, qos=qos),
                          qos=Qos(*qos, Policy.Userdata(data=msgs.user_data(kind.ros_type))))
               for name in spec["topics"].values()]
    n = spec["wheels"]
    os.write(spec["ready_fd"], b"R")
    os.close(spec["ready_fd"])
    zero = kind(layout=msgs.MultiArrayLayout(dim=[msgs.MultiArrayDimension(label="wheels", size=n, stride=n)],
                                             data_offset=0), data=[0.0] * n)

    def send(why: str) -> None:
        for w in writers:
            try:
                w.write(zero)
            except Exception:  # noqa: BLE001 - keep trying the others
                pass

    fd, stalled, armed = spec["fd"], False, False
    while True:
        ready, _, _ = select.select([fd], [], [], spec["timeout"] if armed else None)
        if not ready:
            if not stalled:
                stalled = True
                print(f"swmr ros2 watchdog: no period for {spec['timeout']} s: zero velocity commands",
                      file=sys.stderr, flush=True)
            send("stalled")
            continue
        data = os.read(fd, 4096)
        if b"Q" in data:
            return 0  # the node exited cleanly, with its own zero command
        if not data:
            break  # EOF: the node died
        stalled, armed = False, True  # a period: alive (stalls count from the first period)
    print("swmr ros2 watchdog: the node died: zero velocity commands", file=sys.stderr, flush=True)
    t_end = time.monotonic() + WATCHDOG_HOLD
    while time.monotonic() < t_end:
        send("died")
        time.sleep(WATCHDOG_REPEAT)
    for w in writers:
        try:
            w.wait_for_acks(duration(milliseconds=200))
        except Exception:  # noqa: BLE001
            pass
    del domain
    return 0


def _ros_type(dds_type: str) -> str:
    """``pkg::msg::dds_::Msg_`` -> ``pkg/msg/Msg`` (other names as they are)."""
    parts = dds_type.split("::")
    if len(parts) == 4 and parts[2] == "dds_" and parts[3].endswith("_"):
        return f"{parts[0]}/{parts[1]}/{parts[3][:-1]}"
    return dds_type


def serve(model: RobotModel, params: ControllerParams, config: NodeConfig | None = None, *,
          duration: float | None = None, log: str | Path | None = None,
          on_ready: Callable[[Ros2Node], None] | None = None, joints: JointMap | None = None) -> int:
    """Run the node until Ctrl-C, SIGTERM or ``duration`` [s]: then brake, publish the zero
    command and return the exit code (130 after Ctrl-C, 0 otherwise). A second signal skips
    the braking. Call from the main thread (it installs the signal handlers)."""
    node = Ros2Node(model, params, config, log=log, joints=joints)
    stop, stop_now = threading.Event(), threading.Event()
    got = []

    def handler(signum, frame) -> None:
        if stop.is_set():
            stop_now.set()
        got.append(signum)
        stop.set()

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        if on_ready is not None:
            on_ready(node)
        node.run(stop, duration)
        node.shutdown(stop_now)
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
    return 130 if got and got[0] == signal.SIGINT else 0
