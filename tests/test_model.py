import dataclasses

import pytest

import swmr
from swmr.formats.io import robot_to_toml


def test_mpo700_matches_table_1(mpo700):
    assert mpo700.num_wheels == 4
    assert mpo700.hip_positions == ((0.24, 0.19), (0.24, -0.19), (-0.24, -0.19), (-0.24, 0.19))
    assert (mpo700.steer_offset, mpo700.wheel_radius) == (0.045, 0.09)
    assert (mpo700.steer_rate_max, mpo700.steer_accel_max) == (2.0, 25.0)
    assert mpo700.min_hip_distance == pytest.approx(0.38)


def test_lists_become_tuples_and_model_is_frozen():
    m = swmr.RobotModel(hip_positions=[[1, 0], [0, 1], [-1, -1]], steer_offset=0, wheel_radius=0.1,
                        steer_rate_max=1, steer_accel_max=1)
    assert m.hip_positions == ((1.0, 0.0), (0.0, 1.0), (-1.0, -1.0))
    assert m.steer_joint_names == ("steer_1", "steer_2", "steer_3")
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.wheel_radius = 1.0  # type: ignore[misc]


BASE = dict(hip_positions=[(0.2, 0.2), (0.2, -0.2), (-0.2, 0.0)], steer_offset=0.01,
            wheel_radius=0.05, steer_rate_max=2.0, steer_accel_max=10.0)


@pytest.mark.parametrize(
    "change, match",
    [
        ({"hip_positions": [(0, 0), (1, 0)]}, r"hip_positions has 2 wheel.*N >= 3"),
        ({"hip_positions": [(0, 0), (0, 0), (1, 1)]}, r"hips 0 .* and 1 .* coincide"),
        ({"hip_positions": [(0, 0), (1, 1), (2, 2), (3, 3)]}, r"collinear"),
        ({"hip_positions": [(0, 0), (1, 0), (0, float("nan"))]}, r"hip_positions\[2\]\[1\]"),
        ({"hip_positions": [(0, 0), (1, 0), (0, 1, 2)]}, r"hip_positions\[2\].*\(x, y\) pair"),
        ({"wheel_radius": 0.0}, r"wheel_radius = 0.0 m: out of range \(valid range: \[0.0001, 1000\] m\)"),
        ({"wheel_radius": -1}, r"wheel_radius = -1.0 m: out of range"),
        ({"steer_offset": -0.1}, r"steer_offset = -0.1 m: out of range \(valid range: \[0, 1000\] m\)"),
        ({"steer_rate_max": 0}, r"steer_rate_max = 0.0 rad/s: out of range \(valid range: \[0.001, 1000\] rad/s\)"),
        ({"steer_accel_max": float("inf")}, r"steer_accel_max = inf: expected a finite"),
        ({"steer_rate_max": "fast"}, r"steer_rate_max = 'fast': expected a finite real number"),
        ({"steer_joint_names": ("a", "b")}, r"steer_joint_names .* expected 3 non-empty strings"),
        ({"drive_joint_names": ("a", "a", "b")}, r"drive_joint_names .* must be unique"),
    ],
)
def test_invalid_models_name_field_value_and_range(change, match):
    with pytest.raises(swmr.ConfigError, match=match):
        swmr.RobotModel(**{**BASE, **change})


def test_config_error_is_a_value_error():
    with pytest.raises(ValueError):
        swmr.RobotModel(**{**BASE, "wheel_radius": -1})


def test_toml_round_trip(tmp_path, robot):
    path = swmr.save_robot(robot, tmp_path / "r.toml")
    assert swmr.load_robot(path) == robot


def test_toml_robot_table_accepted(tmp_path, mpo700):
    text = "[robot]\n" + robot_to_toml(mpo700).split("\n", 1)[1]
    (tmp_path / "r.toml").write_text(text)
    assert swmr.load_robot(tmp_path / "r.toml") == mpo700


def test_toml_unknown_key_did_you_mean(tmp_path, mpo700):
    text = robot_to_toml(mpo700).replace("wheel_radius", "wheel_raduis")
    (tmp_path / "r.toml").write_text(text)
    with pytest.raises(swmr.ConfigError, match=r"unknown key 'wheel_raduis'; did you mean 'wheel_radius'"):
        swmr.load_robot(tmp_path / "r.toml")


def test_toml_errors(tmp_path):
    (tmp_path / "bad.toml").write_text("name = [")
    with pytest.raises(swmr.ConfigError, match="invalid TOML"):
        swmr.load_robot(tmp_path / "bad.toml")
    (tmp_path / "miss.toml").write_text('name = "x"\n')
    with pytest.raises(swmr.ConfigError, match="missing required key.*hip_positions"):
        swmr.load_robot(tmp_path / "miss.toml")
    with pytest.raises(swmr.ConfigError, match="cannot read robot file"):
        swmr.load_robot(tmp_path / "nope.toml")
