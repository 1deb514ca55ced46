"""Latency of the live ROS 2 node: from a cmd_vel sample to the joint command that uses it.

    python benchmarks/ros2_latency.py                      # 10,000 periods at 2 ms and at 25 ms
    python benchmarks/ros2_latency.py --periods 500 --dt 0.002
    python benchmarks/ros2_latency.py --write-docs         # the table of docs/howto/ros2.md

The node (``swmr.front.ros2node.Ros2Node``, the MPO-700, the paper's configuration, the compiled
core when built) runs in a process of its own; this process publishes one cmd_vel per period
at a random phase within it, answers every joint command with joint_states (an ideal joint
plant) and records when each joint command arrives. Cyclone DDS on the loopback interface
only. The node reports, for each step, the DDS source timestamp of the cmd_vel it used and
the stamp of the joint command it published, which links the two:

* latency = arrival of the joint command here - cmd_vel written (both on this machine's clock);
* of which: waiting for the next period (cmd_vel written -> the step; uniform over one period
  for a sample at a random phase, plus the transport in) and the step, publishing and
  transport out (the step -> the joint command's arrival).

Target: p99 <= one period at 2 ms. The figures depend on the machine and its load; they are
printed, never asserted (tests run this with a tiny count to keep it working).
"""

import argparse
import json
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time


def node_role(args) -> None:
    """The node: run until the driver stops sending, then write the step links."""
    import swmr
    from swmr.front.ros2node import NodeConfig, Ros2Node

    model = swmr.robots.mpo700()
    params = swmr.ControllerParams(dt=args.dt)
    links = []

    def on_step(step) -> None:
        if step.command_stamp is not None:
            links.append((step.stamp, step.command_stamp))

    node = Ros2Node(model, params, NodeConfig(domain_id=args.domain_id, localhost=True, brake_time=0.0),
                    on_step=on_step)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    # The node's own share of each period: the time in tick (take the samples, step, publish),
    # beside the wait for the next period; and the process's CPU (Cyclone DDS's threads too).
    tick, own, own_cpu = node.tick, [], []

    def timed_tick(t, **kw):
        t0, c0 = time.perf_counter(), time.thread_time()
        out = tick(t, **kw)
        own.append(time.perf_counter() - t0)
        own_cpu.append(time.thread_time() - c0)
        return out

    node.tick = timed_tick
    cpu0, wall0 = time.process_time(), time.monotonic()
    node.run(stop, duration=args.node_duration)
    cpu = (time.process_time() - cpu0) / max(time.monotonic() - wall0, 1e-9)
    with open(args.out, "w") as fh:
        json.dump({"links": links, "late_periods": node.late_periods, "steps": node.core.counts["steps"],
                   "native": node.core.controller.native, "own": own, "own_cpu": own_cpu, "cpu": cpu}, fh)


def percentile(values, q):
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def drive(dt: float, periods: int, domain_id: int) -> dict:
    """One run at period ``dt``: the node in a child process, cmd_vel and the plant here."""
    from cyclonedds.core import DDSException, InstanceState, Policy, Qos, ReadCondition, SampleState, ViewState, WaitSet
    from cyclonedds.domain import Domain, DomainParticipant
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    from cyclonedds.util import duration

    import swmr
    from swmr.formats import ros2msgs as msgs
    from swmr.front.ros2node import LOCALHOST_CONFIG, NodeConfig

    model = swmr.robots.mpo700()
    topics = NodeConfig(domain_id=domain_id).topics
    run_time = periods * dt
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "links.json")
        child = subprocess.Popen([sys.executable, __file__, "--node", "--dt", str(dt), "--domain-id", str(domain_id),
                                  "--node-duration", str(run_time + 15.0), "--out", out])
        try:
            domain = Domain(domain_id, LOCALHOST_CONFIG)
        except DDSException:
            domain = None
        p = DomainParticipant(domain_id)

        def qos(depth):
            return Qos(Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
                       Policy.History.KeepLast(depth), Policy.Durability.Volatile,
                       Policy.DataRepresentation(use_cdrv0_representation=True))

        cmd = DataWriter(p, Topic(p, msgs.dds_topic(topics["cmd_vel"]), msgs.Twist, qos=qos(10)), qos=qos(10))
        js = DataWriter(p, Topic(p, msgs.dds_topic(topics["joint_states"]), msgs.JointState, qos=qos(10)), qos=qos(10))
        reader = DataReader(p, Topic(p, msgs.dds_topic(topics["joint_commands"]), msgs.JointState, qos=qos(100)),
                            qos=qos(100))
        ws = WaitSet(p)
        ws.attach(ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any))
        names = list(model.steer_joint_names) + list(model.drive_joint_names)
        arrivals = {}
        # Start: joint_states until the node answers.
        t_end = time.monotonic() + 30.0
        while not arrivals:
            if time.monotonic() > t_end or child.poll() is not None:
                raise SystemExit("the node did not start")
            js.write(msgs.JointState(name=names, position=[0.0] * 8, velocity=[0.0] * 8))
            ws.wait(duration(milliseconds=20))
            for s in reader.take(100):
                arrivals[s.header.stamp.sec * 1_000_000_000 + s.header.stamp.nanosec] = time.time_ns()
        sent = [0]
        done = threading.Event()

        def publish():
            rng = random.Random(0)
            t0 = time.monotonic() + 0.2
            twist = msgs.Twist(linear=msgs.Vector3(x=0.1, y=0.0, z=0.0), angular=msgs.Vector3(x=0.0, y=0.0, z=0.1))
            for k in range(periods):
                wait = t0 + (k + rng.random()) * dt - time.monotonic()
                if wait > 0:
                    time.sleep(wait)
                cmd.write(twist)
                sent[0] += 1
            time.sleep(0.2)
            done.set()

        pub = threading.Thread(target=publish, daemon=True)
        pub.start()
        while not done.is_set():
            ws.wait(duration(milliseconds=50))
            now = time.time_ns()
            got = [s for s in reader.take(100) if s.sample_info.valid_data]
            for s in got:
                arrivals[s.header.stamp.sec * 1_000_000_000 + s.header.stamp.nanosec] = now
            if got:  # the ideal plant: the commanded joints are the measured ones
                last = got[-1]
                js.write(msgs.JointState(name=names, position=list(last.position), velocity=list(last.velocity)))
        child.terminate()  # SIGTERM: the node stops and writes its links
        child.wait(timeout=60)
        with open(out) as fh:
            node = json.load(fh)
    total, wait_in, step_out = [], [], []
    for stamp, source in node["links"]:
        if stamp in arrivals:
            total.append((arrivals[stamp] - source) * 1e-9)
            wait_in.append((stamp - source) * 1e-9)
            step_out.append((arrivals[stamp] - stamp) * 1e-9)
    return {"dt": dt, "sent": sent[0], "used": len(total), "late_periods": node["late_periods"],
            "native": node["native"], "total": total, "wait_in": wait_in, "step_out": step_out,
            "own": node["own"][100:], "own_cpu": node["own_cpu"][100:],  # (the first 100: start-up)
            "cpu": node["cpu"]}


def report(r: dict) -> str:
    ms = 1e3
    lines = [f"dt = {r['dt'] * ms:g} ms: {r['sent']} cmd_vel sent, {r['used']} used by a step "
             f"({'compiled core' if r['native'] else 'Python step'}; {r['late_periods']} late periods)"]
    for key, what in (("total", "cmd_vel -> joint command"), ("wait_in", "  cmd_vel -> step (waiting for the period)"),
                      ("step_out", "  step -> joint command received"),
                      ("own", "the node's own share of a period (its tick)"),
                      ("own_cpu", "  of which on the CPU (the tick's thread time)")):
        v = r[key]
        if v:
            lines.append(f"  {what:<44} median {statistics.median(v) * ms:7.3f} ms   "
                         f"p99 {percentile(v, 0.99) * ms:7.3f} ms   max {max(v) * ms:7.3f} ms")
    if r["total"]:
        p99 = percentile(r["total"], 0.99)
        lines.append(f"  p99 {'<=' if p99 <= r['dt'] else '>'} one period ({r['dt'] * ms:g} ms)")
    lines.append(f"  CPU of the node's process: {100 * r['cpu']:.0f} % of one core")
    return "\n".join(lines)


def table(results: list[dict]) -> str:
    """The figures as the Markdown table of docs/howto/ros2.md, one row per period."""
    ms = 1e3

    def both(v):
        return f"{statistics.median(v) * ms:.2f} ms, {percentile(v, 0.99) * ms:.2f} ms" if v else "—"

    backend = {"compiled core" if r["native"] else "Python step" for r in results}
    lines = [f"The node's step on the {' and '.join(sorted(backend))}; {results[0]['sent']:,} `cmd_vel` "
             "at each period; late periods: " + ", ".join(f"{r['late_periods']} at {r['dt'] * ms:g} ms"
                                                            for r in results) + ".", "",
             "| period | `cmd_vel` → joint command: median, p99 | waiting for the period (p99) | "
             "the step → received (median, p99) | the node's tick: wall (median, p99) | its CPU (median, p99) | "
             "process CPU (of one core) |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in results:
        wait = f"{percentile(r['wait_in'], 0.99) * ms:.2f} ms" if r["wait_in"] else "—"
        lines.append(f"| {r['dt'] * ms:g} ms | {both(r['total'])} | {wait} | {both(r['step_out'])} | "
                     f"{both(r['own'])} | {both(r['own_cpu'])} | {100 * r['cpu']:.0f} % |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--periods", type=int, default=10_000, help="cmd_vel samples per period (default: 10000)")
    ap.add_argument("--dt", default="0.002,0.025", help="control periods [s], comma-separated (default: 0.002,0.025)")
    ap.add_argument("--domain-id", type=int, default=200 + os.getpid() % 30, help="DDS domain id (loopback only)")
    ap.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    ap.add_argument("--write-docs", action="store_true",
                    help="also write the table to docs/concepts/_measured/ros2_latency.md (machine line first)")
    ap.add_argument("--node", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--node-duration", type=float, help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.node:
        args.dt = float(args.dt)
        node_role(args)
        return
    if args.write_docs:
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import measured

        machine = measured.Machine()  # before measuring: the load average at the start
    results = []
    for i, dt in enumerate(float(x) for x in args.dt.split(",")):
        r = drive(dt, args.periods, (args.domain_id + i) % 230 + 1)
        print(report(r), flush=True)
        results.append(r)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump([{k: v for k, v in r.items() if not isinstance(v, list)} | {
                f"{k}_{q}": (statistics.median(r[k]) if q == "median" else percentile(r[k], 0.99))
                for k in ("total", "wait_in", "step_out", "own", "own_cpu") for q in ("median", "p99") if r[k]}
                for r in results], fh, indent=2)
    if args.write_docs:
        path = measured.write(measured.MEASURED / "ros2_latency.md", machine,
                              measured.command_line(__file__), table(results))
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
