"""URDFs as their authors write them (issue 31): joint frames and axes of either sign, mirrored
axles, rotated module frames, 4-decimal rpy; the joints' signs and zero offsets derived from the
geometry or given in TOML, applied where joint values come into and commands leave the ROS 2
node; loading without the mesh stack."""

import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import pytest

import swmr
from swmr.formats.joints import JointMap
from swmr.formats.urdf import mpo700_urdf_path
from swmr.front.ros2node import NodeConfig, NodeCore

DATA = Path(__file__).parent / "data" / "urdf"
STEER = ["fl_steer", "fr_steer", "rr_steer", "rl_steer"]
DRIVE = ["fl_drive", "fr_drive", "rr_drive", "rl_drive"]
NEO = ["front_left", "front_right", "back_left", "back_right"]
FRC = ["front_left", "front_right", "back_left", "back_right"]


def load(path, steer=STEER, drive=DRIVE, **kw):
    return swmr.load_robot(path, steer_joints=steer, drive_joints=drive, steer_accel_max=25.0,
                           with_joint_map=True, **kw)


def same_geometry(a, b):
    return dataclasses.replace(a, name=b.name) == b


# -- frames and axes as written -----------------------------------------------------------------
def test_mirrored_rotated_urdf_is_the_canonical_robot_with_signs_and_offsets():
    canonical, identity = load(mpo700_urdf_path())
    assert identity == JointMap.identity(4) and identity.is_identity
    model, joints = load(DATA / "mpo700_as_written.urdf")
    assert same_geometry(model, canonical)
    assert joints.steer_signs == (-1, 1, 1, -1)  # fl: axis 0 0 -1; rl: frame flipped about x
    assert joints.drive_signs == (1, -1, 1, 1)  # fr: axle 0 -1 0
    assert joints.steer_offsets[:2] == (0.0, 0.0)
    assert joints.steer_offsets[2] == pytest.approx(-1.5708, abs=1e-9)  # rpy 0 0 1.5708
    assert abs(joints.steer_offsets[3]) < 1e-4  # rpy 3.1416 0 0: 7e-6 off pi


def test_published_neobotix_mpo700_urdf_loads():
    model, joints = load(DATA / "neo_mpo_700.urdf", [f"mpo_700_caster_{n}_joint" for n in NEO],
                         [f"mpo_700_wheel_{n}_joint" for n in NEO])
    assert model.hip_positions == ((0.24, 0.18), (0.24, -0.18), (-0.24, 0.18), (-0.24, -0.18))
    assert model.steer_offset == pytest.approx(0.045, abs=1e-6)
    assert (model.wheel_radius, model.steer_rate_max, model.drive_rate_max) == (0.09, 6.5, 20.5)
    assert math.isinf(model.steer_angle_min) and math.isinf(model.steer_angle_max)  # +-1e16: none
    # Its module frames turned by rpy 0 0 3.14 (not pi) and its -y axles: the wheels head
    # forward at steer position pi - 3.14 and roll forward for a positive rate.
    assert joints.steer_signs == (1, 1, 1, 1) and joints.drive_signs == (1, 1, 1, 1)
    assert joints.steer_offsets == pytest.approx([math.pi - 3.14] * 4, abs=1e-9)


def test_frc_style_swerve_with_rotated_module_mounts_and_4_decimal_rpy():
    model, joints = load(DATA / "frc_swerve.urdf", [f"{n}_steer_joint" for n in FRC],
                         [f"{n}_drive_joint" for n in FRC])
    assert model.hip_positions == ((0.2667, 0.2667), (0.2667, -0.2667), (-0.2667, 0.2667), (-0.2667, -0.2667))
    assert (model.steer_offset, model.wheel_radius, model.drive_rate_max) == (0.0, 0.0508, 94.0)
    # front_right (mount yaw -90 deg, axle along the mount's -y) and back_left (yaw +90 deg,
    # axle +y) both head along base +y at zero: forward at joint position -pi/2.
    assert joints.steer_offsets == pytest.approx([0.0, -1.5708, -1.5708, 0.0], abs=1e-4)
    assert joints.steer_signs == (1, 1, 1, 1) and joints.drive_signs == (1, 1, 1, 1)
    # The revolute back_left joint's [-3.1416, 6.2832] as model angles: shifted by its offset.
    assert model.steer_angle_min == pytest.approx(-3.1416 + 1.5708, abs=1e-4)
    assert model.steer_angle_max == pytest.approx(6.2832 + 1.5708, abs=1e-4)


def _edit(tmp_path, old, new, count=1):
    text = mpo700_urdf_path().read_text()
    assert old in text
    p = tmp_path / "robot.urdf"
    p.write_text(text.replace(old, new, count))
    return p


def test_4_decimal_rpy_is_within_tolerance_and_the_error_names_the_tolerance(tmp_path):
    # xacro style: the axle as the drive joint's z, turned by rpy="-1.5708 0 0" (4e-6 off pi/2).
    p = _edit(tmp_path, 'rpy="0 0 0"/><axis xyz="0 1 0"/>', 'rpy="-1.5708 0 0"/><axis xyz="0 0 1"/>', 4)
    model, joints = load(p)
    assert same_geometry(model, load(mpo700_urdf_path())[0]) and joints.is_identity
    tilted = _edit(tmp_path, 'rpy="0 0 0"/><axis xyz="0 1 0"/>', 'rpy="-1.57 0 0"/><axis xyz="0 0 1"/>')
    with pytest.raises(swmr.ConfigError, match=r"fl_drive.*0\.000796 rad from horizontal.*tolerance 0\.0001 rad"):
        load(tilted)


def test_a_wheel_on_the_other_side_of_its_steer_axis_is_a_reversed_heading(tmp_path):
    # Centre at +0.045 along the steer frame's y: the model's wheel heads backward (offset pi)
    # and a positive drive rate rolls it backward in the model (drive sign -1).
    p = _edit(tmp_path, '<origin xyz="0 -0.045 0" rpy="0 0 0"/>', '<origin xyz="0 0.045 0" rpy="0 0 0"/>')
    model, joints = load(p)
    assert model.steer_offset == 0.045
    assert joints.steer_offsets[0] == pytest.approx(math.pi) and joints.drive_signs[0] == -1


# -- the TOML [joints] table ----------------------------------------------------------------------
def test_toml_joints_table_and_robot_check_round_trip(tmp_path, capsys):
    from swmr.front.cli import main

    model, joints = load(DATA / "mpo700_as_written.urdf")
    assert main(["robot", "check", str(DATA / "mpo700_as_written.urdf"), "--steer-joints", ",".join(STEER),
                 "--drive-joints", ",".join(DRIVE), "--steer-accel-max", "25", "--toml"]) == 0
    text = capsys.readouterr().out
    assert "[joints]" in text
    (tmp_path / "r.toml").write_text(text)
    m2, j2 = swmr.load_robot(tmp_path / "r.toml", with_joint_map=True)
    assert (m2, j2) == (model, joints)
    assert swmr.load_robot(tmp_path / "r.toml") == model  # without asking: the model alone


@pytest.mark.parametrize("table,match", [
    ("steer_signs = [1, -1, 1]", r"joints.steer_signs = \[1, -1, 1\]: expected a list of 4 values"),
    ("steer_signs = [1, -1, 2, 1]", r"joints.steer_signs\[2\] = 2: expected 1 or -1"),
    ("drive_signs = [1, true, 1, 1]", r"joints.drive_signs\[1\] = True: expected 1 or -1"),
    ("steer_offsets = [0, 0, 7.0, 0]", r"joints.steer_offsets\[2\] = 7.0: expected a finite angle"),
    ("steer_offsets = [0, 0, nan, 0]", r"joints.steer_offsets\[2\] = nan"),
    ("drive_sign = [1, 1, 1, 1]", r"unknown key.*'drive_sign' \(did you mean 'drive_signs'\?\)"),
])
def test_toml_joints_table_is_validated(tmp_path, table, match):
    p = tmp_path / "r.toml"
    p.write_text(swmr.formats.io.robot_to_toml(swmr.robots.mpo700()) + "\n[joints]\n" + table + "\n")
    with pytest.raises(swmr.ConfigError, match=match):
        swmr.load_robot(p, with_joint_map=True)


def test_toml_joints_partial_table_defaults(tmp_path):
    p = tmp_path / "r.toml"
    p.write_text(swmr.formats.io.robot_to_toml(swmr.robots.mpo700()) + "\n[joints]\ndrive_signs = [1, -1, -1, 1]\n")
    _, joints = swmr.load_robot(p, with_joint_map=True)
    assert joints == JointMap((1, 1, 1, 1), (0.0,) * 4, (1, -1, -1, 1))


# -- applied at the node's boundary: the round trip -------------------------------------------------
def _joint_states(core, jm, t, angles, steer_rates, drives):
    """Feed ``core`` the joint_states of the canonical joint values ``angles`` etc., written in
    the joint convention ``jm``."""
    n = len(angles)
    pos = [jm.steer_angle_to_joint(i, a) for i, a in enumerate(angles)] + [0.0] * n
    vel = [jm.steer_signs[i] * r for i, r in enumerate(steer_rates)] + [jm.drive_signs[i] * w for i, w in enumerate(drives)]
    core.joint_states(STEER + DRIVE, pos, vel, t)


def test_mirrored_robot_gives_the_canonical_commands_in_its_joint_convention():
    canonical = load(mpo700_urdf_path())[0]
    model, jm = load(DATA / "mpo700_as_written.urdf")
    params = swmr.ControllerParams()
    a = NodeCore(canonical, params, NodeConfig(domain_id=0))
    b = NodeCore(model, params, NodeConfig(domain_id=0), joints=jm)
    assert a.joints is None and b.joints == jm
    angles, rates, drives = [0.3, -0.2, 0.1, 0.0], [0.0] * 4, [0.0] * 4
    t = 0.0
    for k in range(60):
        t = k * params.dt
        for core, m in ((a, JointMap.identity(4)), (b, jm)):
            _joint_states(core, m, t, angles, rates, drives)
            core.command((0.4, 0.2, 0.3))
        sa, sb = a.step(t), b.step(t)
        for f in ("steer_angles", "steer_rates", "drive_rates"):  # b's joint values, in the model's convention
            assert getattr(sa.measured, f) == pytest.approx(getattr(sb.measured, f), abs=1e-12)
        for x, y in zip(sa.command, sb.command):  # the same model-convention command
            assert x == pytest.approx(y, abs=1e-9)
        ja, jb = a.joint_command(sa.command), b.joint_command(sb.command)
        assert ja == sa.command  # identity: unchanged
        assert jb == tuple(jm.command_to_joint(*sb.command))
        # In b's joint convention: mapped back, it is a's.
        for i in range(4):
            assert jm.steer_angle_to_model(i, jb.steer_angles[i]) == pytest.approx(ja.steer_angles[i], abs=1e-9)
            assert jm.steer_signs[i] * jb.steer_rates[i] == pytest.approx(ja.steer_rates[i], abs=1e-9)
            assert jm.drive_signs[i] * jb.drive_rates[i] == pytest.approx(ja.drive_rates[i], abs=1e-9)
            assert jm.drive_signs[i] * jb.drive_angles[i] == pytest.approx(ja.drive_angles[i], abs=1e-9)
        angles, rates, drives = list(sa.command.steer_angles), list(sa.command.steer_rates), list(sa.command.drive_rates)
    assert any(abs(w) > 0.5 for w in drives)  # it did drive
    # The clockwise fl steer and the mirrored fr drive are commanded with the opposite sign.
    assert jb.steer_rates[0] == pytest.approx(-ja.steer_rates[0]) and jb.drive_rates[1] == pytest.approx(-ja.drive_rates[1])
    assert abs(ja.steer_rates[0]) + abs(ja.drive_rates[1]) > 0
    assert jb.steer_angles[2] == pytest.approx(ja.steer_angles[2] - 1.5708, abs=1e-9)


def test_node_rejects_a_joint_map_of_another_size(mpo700):
    with pytest.raises(swmr.ConfigError, match="JointMap of 3 wheels for a model of 4"):
        NodeCore(mpo700, swmr.ControllerParams(), NodeConfig(domain_id=0), joints=JointMap.identity(3))


# -- without the mesh stack ----------------------------------------------------------------------
def test_loading_a_urdf_imports_no_mesh_stack():
    code = ("import sys, time; t = time.perf_counter(); import swmr; "
            f"m = swmr.load_robot({str(DATA / 'neo_mpo_700.urdf')!r}, steer_joints=["
            + ", ".join(repr(f"mpo_700_caster_{n}_joint") for n in NEO) + "], drive_joints=["
            + ", ".join(repr(f"mpo_700_wheel_{n}_joint") for n in NEO) + "], steer_accel_max=25.0); "
            "print(time.perf_counter() - t); "
            "print(' '.join(k for k in ('trimesh', 'yourdfpy', 'lxml') if k in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split("\n")
    assert out[1] == ""  # no trimesh, yourdfpy or lxml
    assert float(out[0]) < 10.0  # generous: measured ~0.2 s (docs/howto/robot.md)
