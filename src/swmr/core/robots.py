"""Robot presets."""

from __future__ import annotations

from .model import RobotModel

__all__ = [
    "mpo700", "PRESETS",
]


def mpo700() -> RobotModel:
    """The Neobotix MPO-700 with the values of the paper's Table I.

    Hips at (+-b, +-a) with b = 0.24 m, a = 0.19 m, numbered 1 = front-left, 2 = front-right,
    3 = rear-right, 4 = rear-left; d = 0.045 m, r_w = 0.09 m, beta_dot_max = 2 rad/s,
    beta_ddot_max = 25 rad/s^2.

    The paper gives no drive or jerk limits (its controller ignores them). The preset carries
    assumed MPO-700-like values, enforced only when the controller enables them
    (``ControllerParams.robust()``): drive rate 10 rad/s (0.9 m/s at the rim), drive
    acceleration 30 rad/s^2, steer jerk 1000 rad/s^3. Steering is continuous (no stops).
    """
    a, b = 0.19, 0.24
    return RobotModel(
        name="mpo700",
        hip_positions=((b, a), (b, -a), (-b, -a), (-b, a)),
        steer_offset=0.045,
        wheel_radius=0.09,
        steer_rate_max=2.0,
        steer_accel_max=25.0,
        drive_rate_max=10.0,
        drive_accel_max=30.0,
        steer_jerk_max=1000.0,
        steer_joint_names=("fl_steer", "fr_steer", "rr_steer", "rl_steer"),
        drive_joint_names=("fl_drive", "fr_drive", "rr_drive", "rl_drive"),
    )


PRESETS = {"mpo700": mpo700}
