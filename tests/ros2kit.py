"""Peers of the live ROS 2 node for the loopback tests: a cmd_vel player, an ideal joint plant
answering joint_states, readers of everything the node publishes. Cyclone DDS on 127.0.0.1
only (swmr.front.ros2node.LOCALHOST_CONFIG), a domain id of its own per test of a run."""

import fcntl
import itertools
import math
import os
import tempfile
import threading
import time

from cyclonedds.core import DDSException, Policy, Qos, ReadCondition, SampleState, ViewState, InstanceState, WaitSet
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from swmr.formats import ros2msgs as msgs
from swmr.front.ros2node import LOCALHOST_CONFIG

# Domain ids of this run, one per test, each held by an exclusive lock file for the whole run:
# two suites running at once on one host (or a test's subprocess) never share a domain.
_CANDIDATES = itertools.count((os.getpid() * 7) % 229)
_HELD = []


def next_domain() -> int:
    for _ in range(230):
        domain = next(_CANDIDATES) % 229 + 1  # 1..229 (0 is ROS 2's default: never in tests)
        fh = open(os.path.join(tempfile.gettempdir(), f"swmr-test-dds-domain-{domain}.lock"), "w")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            continue
        _HELD.append(fh)  # released when this process exits
        return domain
    raise RuntimeError("no free DDS domain id for a test: 229 are held by running suites")


def qos(depth: int) -> Qos:
    return Qos(Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
               Policy.History.KeepLast(depth), Policy.Durability.Volatile,
               Policy.DataRepresentation(use_cdrv0_representation=True))


OUTPUTS = {"steer_commands": msgs.Float64MultiArray, "drive_commands": msgs.Float64MultiArray,
           "joint_commands": msgs.JointState, "odom": msgs.Odometry, "tf": msgs.TFMessage,
           "diagnostics": msgs.DiagnosticArray}


class Peers:
    """Everything around the node on one domain: writers of cmd_vel and joint_states, readers
    of the node's outputs that keep every sample (``received[key]``: (receive time, sample))."""

    def __init__(self, domain_id: int, topics: dict, *, stamped: bool = False) -> None:
        try:
            self.domain = Domain(domain_id, LOCALHOST_CONFIG)
        except DDSException:
            self.domain = None  # made already in this process
        self.participant = p = DomainParticipant(domain_id)
        self.topics = topics
        self.stamped = stamped
        cmd_type = msgs.TwistStamped if stamped else msgs.Twist
        big = qos(100_000)
        self.cmd = DataWriter(p, Topic(p, msgs.dds_topic(topics["cmd_vel"]), cmd_type, qos=qos(10)), qos=qos(10))
        self.js = DataWriter(p, Topic(p, msgs.dds_topic(topics["joint_states"]), msgs.JointState, qos=qos(10)),
                             qos=qos(10))
        self.readers = {k: DataReader(p, Topic(p, msgs.dds_topic(topics[k]), t, qos=big), qos=big)
                        for k, t in OUTPUTS.items()}
        self.received = {k: [] for k in OUTPUTS}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._threads = []
        self.plant_answer = None  # (JointState sample from the node) -> joint_states sample or None

    # -- the node's outputs ------------------------------------------------------------------
    def drain(self) -> None:
        """Move every sample waiting in the readers to ``received``."""
        now = time.monotonic()
        with self._lock:
            for k, r in self.readers.items():
                for s in r.take(100_000):
                    if s.sample_info.valid_data:
                        self.received[k].append((now, s))

    def _loop(self) -> None:
        ws = WaitSet(self.participant)
        cond = ReadCondition(self.readers["joint_commands"], SampleState.Any | ViewState.Any | InstanceState.Any)
        ws.attach(cond)
        while not self._stop.is_set():
            ws.wait(duration(milliseconds=20))
            with self._lock:
                got = [s for s in self.readers["joint_commands"].take(100_000) if s.sample_info.valid_data]
                now = time.monotonic()
                self.received["joint_commands"].extend((now, s) for s in got)
            if got and self.plant_answer is not None:
                answer = self.plant_answer(got[-1])
                if answer is not None:
                    self.js.write(answer)

    def start(self) -> None:
        """Answer every joint command with ``plant_answer`` in a thread of its own."""
        t = threading.Thread(target=self._loop, daemon=True)
        t.start()
        self._threads.append(t)

    def play(self, twist_at, duration_s: float, rate: float = 40.0) -> threading.Thread:
        """Publish ``twist_at(t)`` -> (vx, vy, wz) as cmd_vel at ``rate`` Hz for ``duration_s``."""
        def run():
            t0 = time.monotonic()
            for k in itertools.count():
                t = k / rate
                if t > duration_s or self._stop.is_set():
                    break
                wait = t0 + t - time.monotonic()
                if wait > 0:
                    time.sleep(wait)
                self.send_twist(twist_at(t))

        th = threading.Thread(target=run, daemon=True)
        th.start()
        self._threads.append(th)
        return th

    def send_twist(self, v) -> None:
        tw = msgs.Twist(linear=msgs.Vector3(x=v[0], y=v[1], z=0.0), angular=msgs.Vector3(x=0.0, y=0.0, z=v[2]))
        self.cmd.write(msgs.TwistStamped(header=msgs.header(time.time_ns(), "base_link"), twist=tw)
                       if self.stamped else tw)

    def stop(self) -> None:
        self._stop.set()
        for t in self._threads:
            t.join(timeout=5)
        self.drain()


def ideal_answer(model, *, order=None, extra=(), drop=()):
    """An ideal joint plant: joint_states = the commanded steer positions and velocities and
    drive velocities, the joints in ``order`` (indices into steer + drive names; default model
    order), ``extra`` (name, position, velocity) joints added, ``drop`` names left out."""
    names = list(model.steer_joint_names) + list(model.drive_joint_names)
    n = model.num_wheels
    idx = list(order) if order is not None else list(range(2 * n))
    drive_pos = [0.0] * n
    last = [None]

    def answer(cmd):
        pos = list(cmd.position)
        vel = list(cmd.velocity)
        # Drive positions integrate the commanded velocity between answers (shown, not used).
        t = cmd.header.stamp.sec + 1e-9 * cmd.header.stamp.nanosec
        if last[0] is not None:
            for i in range(n):
                drive_pos[i] += (t - last[0]) * vel[n + i]
        last[0] = t
        pos[n:] = drive_pos
        out_names, out_pos, out_vel = [], [], []
        for j in idx:
            if names[j] in drop:
                continue
            out_names.append(names[j])
            out_pos.append(pos[j])
            out_vel.append(vel[j])
        for name, p, v in extra:
            out_names.append(name)
            out_pos.append(p)
            out_vel.append(v)
        return msgs.JointState(header=msgs.header(time.time_ns(), ""), name=out_names,
                               position=out_pos, velocity=out_vel, effort=[])

    return answer


def joint_states(model, steer_angles, steer_rates=None, drive_rates=None):
    """A joint_states sample in model order."""
    n = model.num_wheels
    return msgs.JointState(
        header=msgs.header(time.time_ns(), ""),
        name=list(model.steer_joint_names) + list(model.drive_joint_names),
        position=list(steer_angles) + [0.0] * n,
        velocity=list(steer_rates or [0.0] * n) + list(drive_rates or [0.0] * n), effort=[])


def finite(values) -> bool:
    return all(math.isfinite(v) for v in values)


def kick(peers, model, angles, until, timeout=10.0):
    """Publish joint_states at ``angles`` every 20 ms until ``until()`` (the node started)."""
    t_end = time.monotonic() + timeout
    while not until():
        if time.monotonic() > t_end:
            raise TimeoutError("the node did not start (no joint command received)")
        peers.js.write(joint_states(model, angles))
        time.sleep(0.02)
