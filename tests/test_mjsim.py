"""The MuJoCo plant: generated geometry, canonical motions, the closed-loop benchmark."""

import math

import mujoco
import numpy as np
import pytest

import swmr
from swmr.front.cli import main
from swmr.simulation.metrics import compute_metrics
from swmr.simulation.mjsim import MujocoOptions, MujocoPlant, robot_to_mjcf
from conftest import ROBOTS

DT = 0.025


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_generated_geometry_matches_the_model_exactly(name):
    model = ROBOTS[name]()
    m = mujoco.MjModel.from_xml_string(robot_to_mjcf(model))
    body = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n)  # noqa: E731
    for i, (hx, hy) in enumerate(model.hip_positions):
        steer = body(f"{model.steer_joint_names[i]}_link")
        wheel = body(f"{model.drive_joint_names[i]}_link")
        assert tuple(m.body_pos[steer][:2]) == (hx, hy)
        # Contact point at h - d n(beta): at beta = 0, n = +y, so the wheel sits at (0, -d).
        assert tuple(m.body_pos[wheel]) == (0.0, -model.steer_offset, 0.0)
        contact = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{model.drive_joint_names[i]}_contact")
        assert m.geom_size[contact][0] == model.wheel_radius
        sj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, model.steer_joint_names[i])
        dj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, model.drive_joint_names[i])
        assert tuple(m.jnt_axis[sj]) == (0.0, 0.0, 1.0) and tuple(m.jnt_axis[dj]) == (0.0, 1.0, 0.0)
    assert m.nu == 2 * model.num_wheels


@pytest.mark.parametrize("cmd", [(0.3, 0.0, 0.0), (0.0, 0.3, 0.0), (0.0, 0.0, 0.6), (0.2, -0.1, 0.3)],
                         ids=["straight", "strafe", "spin", "general"])
def test_canonical_motions_reach_the_commanded_twist(mpo700, cmd):
    """Ground-truth twist within 0.01 m/s and 0.01 rad/s of the controller's reference after
    4 s (the reference itself differs from a straight command by the paper's R_inf arc)."""
    plant = MujocoPlant()
    js = plant.reset(mpo700, [0.0] * 4)
    ctrl = swmr.Controller(mpo700)
    ctrl.reset(js.steer_angles)
    for _ in range(160):
        out = ctrl.step(cmd, (0.0, 0.0, 0.0), js)
        js = plant.step(out.steer_rates, out.drive_rates, DT)
    true = plant.ground_truth()["twist"]
    assert math.hypot(true[0] - out.twist[0], true[1] - out.twist[1]) < 0.01
    assert abs(true[2] - out.twist[2]) < 0.01
    assert math.hypot(out.twist[0] - cmd[0], out.twist[1] - cmd[1]) < 0.02
    assert max(abs(s) for s in plant.ground_truth()["slip_lateral"]) < 0.01


def test_benchmark_closed_loop_on_mujoco(mpo700):
    log = swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), plant=MujocoPlant())
    m = compute_metrics(log, mpo700)
    assert m["nan_count"] == 0
    assert m["steer_rate_violations"] == 0 and m["steer_accel_violations"] == 0
    assert m["true_linear_error_rms"] < 0.15 and m["odometry_drift_max"] < 0.05
    assert m["lateral_slip_rms"] < 0.005
    for key in ("twist_true", "pose_true", "slip_lateral_true"):
        assert np.isfinite(log[key]).all()


def test_options_validate():
    with pytest.raises(swmr.ConfigError, match="steer_kv"):
        MujocoOptions(steer_kv=0.0)
    with pytest.raises(swmr.ConfigError, match="chassis_half_size"):
        MujocoOptions(chassis_half_size=(0.1, 0.1))


def test_export_mjcf_and_animate_cli(tmp_path, capsys):
    out = tmp_path / "mpo700.xml"
    assert main(["export-mjcf", "mpo700", "-o", str(out)]) == 0
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nu == 8
    assert main(["benchmark", "--plant", "mujoco", "--no-plots", "--quiet", "--out", str(tmp_path)]) == 0
    gif = tmp_path / "a.gif"
    assert main(["animate", str(tmp_path / "log.npz"), "-o", str(gif), "--end", "1.0", "--fps", "5"]) == 0
    assert gif.read_bytes()[:6] == b"GIF89a"
    assert main(["animate", str(tmp_path / "missing.npz")]) == 1
    assert "does not exist" in capsys.readouterr().err


def test_compare_reports_ground_truth_tracking_on_the_benchmark_only():
    """The stress run commands up to 1e12 m/s: a twist error measured against that is ~1e11
    for every controller and says nothing, so the stress rows leave it out."""
    from swmr.front.compare import compare

    model = swmr.robots.mpo700()
    rows = compare(model, {"robust": swmr.ControllerParams.robust()}, plants=("mujoco",), stress_steps=80)
    by = {r["scenario"]: r for r in rows}
    assert by["benchmark"]["true_linear_error_rms"] < 0.2 and by["benchmark"]["true_angular_error_rms"] < 0.2
    assert by["stress"]["true_linear_error_rms"] is None and by["stress"]["true_angular_error_rms"] is None
    assert by["stress"]["odometry_drift_max"] is not None  # the ground truth is still used
