"""The node's deterministic core and configuration (no DDS): joint matching, timeouts,
malformed samples, start-up, braking, diagnostics, names and domains as ROS 2 has them."""

import math

import pytest

import swmr
from swmr.front.ros2node import (
    AT_REST, DEFAULT_TOPICS, ERROR, OK, WARN, NodeConfig, NodeCore, diagnose, domain_id_from_env,
    resolve_topics,
)

Status = swmr.Status


@pytest.fixture
def core(mpo700):
    return NodeCore(mpo700, swmr.ControllerParams(), NodeConfig(domain_id=0))


def names(model):
    return list(model.steer_joint_names) + list(model.drive_joint_names)


def feed(core, model, t, angles=None, steer_rates=None, drives=None, order=None):
    n = model.num_wheels
    angles = [0.1 * (i + 1) for i in range(n)] if angles is None else angles
    steer_rates = [0.0] * n if steer_rates is None else steer_rates
    drives = [0.0] * n if drives is None else drives
    nm, pos, vel = names(model), list(angles) + [0.0] * n, list(steer_rates) + list(drives)
    idx = order or list(range(2 * n))
    core.joint_states([nm[j] for j in idx], [pos[j] for j in idx], [vel[j] for j in idx], t)


# -- names, domains, options ------------------------------------------------------------------
def test_default_topics_are_ros2_names():
    topics = resolve_topics()
    assert topics == {"cmd_vel": "/cmd_vel", "joint_states": "/joint_states",
                      "steer_commands": "/swmr/steer_commands", "drive_commands": "/swmr/drive_commands",
                      "joint_commands": "/swmr/joint_commands", "odom": "/odom", "tf": "/tf",
                      "diagnostics": "/diagnostics", "clock": "/clock"}
    assert set(DEFAULT_TOPICS) == set(topics)


def test_namespace_and_remapping_as_ros2():
    topics = resolve_topics("/robot1", ["cmd_vel:=nav/cmd_vel", "/robot1/odom:=/odom", "joint_states:=/js"])
    assert topics["cmd_vel"] == "/robot1/nav/cmd_vel"
    assert topics["odom"] == "/odom"
    assert topics["joint_states"] == "/js"
    assert topics["steer_commands"] == "/robot1/swmr/steer_commands"
    assert topics["diagnostics"] == "/diagnostics"  # absolute: not namespaced
    assert resolve_topics("/", ["__ns:=/r2"])["cmd_vel"] == "/r2/cmd_vel"


@pytest.mark.parametrize("rule, match", [
    ("cmd_vel", "expected FROM:=TO"), ("cmd_vel:=", "expected FROM:=TO"),
    ("scan:=/x", "'scan' is not a topic of the node"), ("cmd_vel:=/a b", "not a valid ROS 2 topic name"),
    ("cmd_vel:=/9x", "not a valid ROS 2 topic name"), ("__ns:=robot", "namespace 'robot'"),
])
def test_bad_remapping_rules_are_refused(rule, match):
    with pytest.raises(swmr.ConfigError, match=match):
        resolve_topics("/", [rule])


def test_config_is_a_value(monkeypatch):
    a = NodeConfig(domain_id=1, remap="cmd_vel:=/x")
    assert a.remap == ("cmd_vel:=/x",) and a.topics["cmd_vel"] == "/x"
    assert a == NodeConfig(domain_id=1, remap=["cmd_vel:=/x"]) and hash(a) == hash(NodeConfig(domain_id=1, remap=("cmd_vel:=/x",)))
    import dataclasses

    assert dataclasses.replace(a, namespace="/r").topics["odom"] == "/r/odom"


def test_ros_domain_id_is_respected(monkeypatch, mpo700):
    assert domain_id_from_env({}) == 0 and domain_id_from_env({"ROS_DOMAIN_ID": ""}) == 0
    assert domain_id_from_env({"ROS_DOMAIN_ID": " 42 "}) == 42
    monkeypatch.setenv("ROS_DOMAIN_ID", "17")
    assert NodeConfig().domain_id == 17
    assert NodeConfig(domain_id=3).domain_id == 3  # the option wins
    for bad in ("abc", "233", "-1", "1.5"):
        monkeypatch.setenv("ROS_DOMAIN_ID", bad)
        with pytest.raises(swmr.ConfigError, match=r"ROS_DOMAIN_ID=.*\[0, 232\]"):
            NodeConfig()


@pytest.mark.parametrize("kwargs, match", [
    ({"domain_id": 233}, r"domain_id = 233: expected an integer in \[0, 232\]"),
    ({"domain_id": True}, "domain_id = True"),
    ({"qos_depth": 0}, r"qos_depth = 0: expected an integer in \[1, 10000\]"),
    ({"steer_command": "effort"}, "steer_command = 'effort'"),
    ({"odom_frame": ""}, "odom_frame = ''"), ({"base_frame": "base link"}, "base_frame = 'base link'"),
    ({"joint_state_timeout": 0.0}, "joint_state_timeout = 0.0"),
    ({"joint_state_timeout": math.inf}, "joint_state_timeout = inf"),
    ({"brake_time": -1.0}, "brake_time = -1.0"),
    ({"pose_covariance": (1.0,) * 5}, "pose_covariance"),
    ({"twist_covariance": (1.0, 1.0, 1.0, 1.0, 1.0, math.nan)}, "twist_covariance"),
    ({"namespace": "robot"}, "namespace 'robot'"),
])
def test_bad_node_options_name_the_value_and_range(kwargs, match):
    with pytest.raises(swmr.ConfigError, match=match):
        NodeConfig(**{"domain_id": 0, **kwargs})


# -- start-up, joint matching, staleness --------------------------------------------------------
def test_no_command_before_every_steer_position_is_known(core, mpo700):
    assert core.step(0.0) is None
    core.joint_states(["fl_steer", "fr_steer"], [0.1, 0.2], [0.0, 0.0], 0.0)  # two of four
    assert core.step(0.0) is None and not core.started
    assert diagnose(core).level == WARN and "waiting for joint_states" in diagnose(core).message
    feed(core, mpo700, 0.01)
    step = core.step(0.01)
    assert step is not None and core.started
    assert core.initial_steer_angles == (0.1, 0.2, 0.30000000000000004, 0.4)
    # the controller starts from them: one period's steering at most away
    limit = swmr.ControllerParams().dt * mpo700.steer_rate_max
    assert all(abs(c - m) <= limit for c, m in zip(step.command.steer_angles, (0.1, 0.2, 0.3, 0.4)))


def test_joints_are_matched_by_name_in_any_order_extra_ignored(mpo700):
    a = NodeCore(mpo700, swmr.ControllerParams(), NodeConfig(domain_id=0))
    b = NodeCore(mpo700, swmr.ControllerParams(), NodeConfig(domain_id=0))
    angles, rates, drives = [0.3, -0.2, 0.1, 0.5], [0.1, 0.2, -0.3, 0.4], [1.0, 2.0, 3.0, 4.0]
    feed(a, mpo700, 0.0, angles, rates, drives)
    nm = names(mpo700)
    pos = angles + [0.0] * 4
    vel = rates + drives
    order = [7, 2, 5, 0, 3, 6, 1, 4]
    b.joint_states(["arm_joint"] + [nm[j] for j in order] + ["fl_steer"],
                   [9.0] + [pos[j] for j in order] + [99.0], [9.0] + [vel[j] for j in order] + [99.0], 0.0)
    assert a.measurement(0.0) == b.measurement(0.0)
    assert b.measurement(0.0).steer_angles == tuple(angles)  # the first of a repeated name
    sa, sb = a.step(0.0, twist=(0.1, 0.0, 0.0)), b.step(0.0, twist=(0.1, 0.0, 0.0))
    assert sa.out == sb.out


def test_a_missing_joint_takes_the_measurement_fault_path(core, mpo700):
    feed(core, mpo700, 0.0)
    core.step(0.0, twist=(0.1, 0.0, 0.0))
    nm = names(mpo700)
    keep = [j for j in range(8) if nm[j] != "rr_drive"]
    for k in range(1, 40):
        t = 0.025 * k
        pos = [0.1, 0.2, 0.3, 0.4, 0, 0, 0, 0]
        core.joint_states([nm[j] for j in keep], [pos[j] for j in keep], [0.0] * len(keep), t)
        step = core.step(t)
    assert math.isnan(step.measured.drive_rates[2])
    assert step.out.status & Status.MEASUREMENT_FAULT
    assert step.out.status & Status.MEASUREMENT_TIMEOUT  # lasting > measurement_timeout = 0.5 s
    assert diagnose(core).level == ERROR
    assert all(math.isfinite(v) for v in step.command.steer_angles + step.command.drive_rates)


def test_stale_joint_states_take_the_fault_path_and_recover(core, mpo700):
    feed(core, mpo700, 0.0)
    assert not core.step(0.0, twist=(0.1, 0.0, 0.0)).out.status & Status.MEASUREMENT_FAULT
    step = core.step(0.09)  # within joint_state_timeout = 0.1 s
    assert not step.out.status & Status.MEASUREMENT_FAULT
    step = core.step(0.11)
    assert step.out.status & Status.MEASUREMENT_FAULT and math.isnan(step.measured.steer_angles[0])
    feed(core, mpo700, 0.12, angles=list(step.command.steer_angles), steer_rates=list(step.command.steer_rates))
    assert not core.step(0.12).out.status & Status.MEASUREMENT_FAULT


def test_malformed_and_foreign_joint_states_are_counted_and_ignored(core, mpo700):
    feed(core, mpo700, 0.0)
    before = core.measurement(0.0)
    nm = names(mpo700)
    core.joint_states(nm, [1.0] * 3, [], 0.01)  # positions shorter than names
    core.joint_states(nm, [], [1.0] * 9, 0.01)  # velocities longer
    core.joint_states(["gripper"], [1.0], [1.0], 0.01)
    core.joint_states([], [], [], 0.01)
    assert core.counts["joint_states_malformed"] == 2
    assert core.counts["joint_states_foreign"] == 2
    assert core.measurement(0.01) == before


def test_non_finite_joint_values_are_given_to_the_controller_as_faults(core, mpo700):
    feed(core, mpo700, 0.0)
    core.step(0.0, twist=(0.1, 0.0, 0.0))
    feed(core, mpo700, 0.025, angles=[math.nan, 0.2, 0.3, 0.4])
    step = core.step(0.025)
    assert step.out.status & Status.MEASUREMENT_FAULT
    assert all(math.isfinite(v) for v in step.command.steer_angles)


# -- commands -----------------------------------------------------------------------------------
def test_the_newest_command_is_given_once_then_held(core, mpo700):
    feed(core, mpo700, 0.0)
    core.command((0.1, 0.0, 0.0), stamp=5)
    core.command((0.2, 0.0, 0.0), stamp=6)
    s = core.step(0.0)
    assert s.twist_des == (0.2, 0.0, 0.0) and s.command_stamp == 6
    s = core.step(0.025)
    assert s.twist_des is None and s.command_stamp is None
    assert core.counts["cmd_vel"] == 2


def test_no_command_for_command_timeout_brakes_to_rest(mpo700):
    params = swmr.ControllerParams.robust()
    core = NodeCore(mpo700, params, NodeConfig(domain_id=0, joint_state_timeout=10.0))
    feed(core, mpo700, 0.0)
    core.command((0.3, 0.0, 0.0))
    steps = []
    for k in range(200):  # 5 s, ideal joints
        t = k * params.dt
        s = core.step(t)
        steps.append(s)
        feed(core, mpo700, t, list(s.command.steer_angles), list(s.command.steer_rates), list(s.command.drive_rates))
    moving = steps[int(0.4 / params.dt)]
    assert max(abs(r) for r in moving.command.drive_rates) > 1.0
    assert not moving.out.status & Status.COMMAND_STALE
    stale = [s for s in steps if s.out.status & Status.COMMAND_STALE]
    assert stale and stale[0].time == pytest.approx(params.command_timeout + params.dt, abs=1.5 * params.dt)
    assert core.at_rest() and max(abs(r) for r in steps[-1].command.drive_rates) < AT_REST


def test_a_malformed_command_is_rejected_and_the_node_goes_on(core, mpo700):
    feed(core, mpo700, 0.0)
    for bad in ((math.nan, 0.0, 0.0), (0.0, math.inf, 0.0), (1e308, -1e308, 1e308)):
        core.command(bad)
        s = core.step(0.0)
        assert all(math.isfinite(v) for v in s.command.steer_angles + s.command.drive_rates + s.command.steer_rates)
    assert core.counts["commands_rejected"] >= 2
    with pytest.raises((TypeError, ValueError, IndexError)):
        core.command(("a",))  # not a sample: the DDS layer never passes one (typed fields)


# -- determinism ----------------------------------------------------------------------------------
def _closed_loop(core, model, traj, steps, every=4, dt=0.025):
    """The core with an ideal joint plant; cmd_vel every ``every`` periods."""
    feed(core, model, 0.0, angles=[0.0] * model.num_wheels)
    out = []
    for k in range(steps):
        t = k * dt
        if k % every == 0:
            core.command(traj(t)[0])
        s = core.step(t)
        out.append(s)
        c = s.command
        feed(core, model, t, list(c.steer_angles), list(c.steer_rates), list(c.drive_rates))
    return out


@pytest.mark.parametrize("config", ["paper", "robust"])
def test_the_core_equals_the_controller_offline_bit_for_bit(mpo700, config):
    params = swmr.ControllerParams.paper() if config == "paper" else swmr.ControllerParams.robust()
    core = NodeCore(mpo700, params, NodeConfig(domain_id=0))
    steps = _closed_loop(core, mpo700, swmr.BenchmarkTrajectory(mpo700), 1200)
    ctrl = swmr.Controller(mpo700, params)
    ctrl.reset(core.initial_steer_angles)
    for s in steps:
        assert ctrl.step(s.twist_des, (0.0, 0.0, 0.0), s.measured) == s.out
    # the ideal plant closed the loop: the benchmark ran (not only zeros)
    assert max(abs(r) for s in steps for r in s.command.drive_rates) > 1.0
    assert sum(s.twist_des is not None for s in steps) == 300


def test_odometry_integrates_eq6(mpo700):
    core = NodeCore(mpo700, swmr.ControllerParams(), NodeConfig(domain_id=0))
    steps = _closed_loop(core, mpo700, lambda t: ((0.2, 0.0, 0.0), (0.0, 0.0, 0.0)), 120)
    pose = (0.0, 0.0, 0.0)
    for s in steps:
        pose = swmr.core.geometry.integrate_pose_se2(pose, s.out.twist_measured, 0.025)
    assert steps[-1].pose == pose and pose[0] > 0.3 and abs(pose[1]) < 0.05


# -- stopping -----------------------------------------------------------------------------------
def test_zero_command_holds_the_steering_and_zeroes_every_velocity(core, mpo700):
    assert core.zero_command().drive_rates == (0.0,) * 4  # before start: nothing known
    assert all(math.isnan(a) for a in core.zero_command().steer_angles)
    steps = _closed_loop(core, mpo700, lambda t: ((0.1, 0.1, 0.3), (0.0, 0.0, 0.0)), 40)
    z = core.zero_command()
    assert z.steer_angles == steps[-1].command.steer_angles
    assert z.steer_rates == (0.0,) * 4 and z.drive_rates == (0.0,) * 4
    assert z.drive_angles == steps[-1].command.drive_angles
    s = core.step(1.0, braking=True)
    assert s.twist_des == (0.0, 0.0, 0.0)


def test_diagnostics_levels(core, mpo700):
    feed(core, mpo700, 0.0)
    core.step(0.0, twist=(0.1, 0.0, 0.0))
    d = diagnose(core)
    assert d.level == OK and dict(d.values)["steps"] == "1"
    assert diagnose(core, late=True).level == WARN
    core.command((math.nan, 0.0, 0.0))
    core.step(0.01)
    d = diagnose(core)
    assert d.level == WARN and "COMMAND_REJECTED" in d.message
