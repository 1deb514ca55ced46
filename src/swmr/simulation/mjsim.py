"""A MuJoCo physics plant for any swmr robot (the ``sim`` extra: ``pip install "swmr[sim]"``).

:func:`robot_to_mjcf` builds an MJCF model from a :class:`~swmr.RobotModel`: a free chassis
box, one steer hinge (z axis) at each hip, the wheel offset by d from the steer axis (its
contact point at h_i - d n(beta), as eqs. 1-2 assume), a drive hinge along the axle with radius
r_w, and velocity servos on every steer and drive joint. :class:`MujocoPlant` implements the
:class:`~swmr.simulation.plants.Plant` protocol on it: each control period it holds the rate commands for
``dt`` seconds of physics, and returns the simulated encoders (steer angles and rates, drive
rates). It also records the ground truth: chassis pose and twist, and each wheel's slip.

MuJoCo is imported only when a plant is built; without it the error says what to install.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from ..core._validate import positive
from ..core.types import JointState
from ..core.errors import ConfigError, require
from ..core.geometry import wrap_to_pi
from ..core.model import RobotModel

__all__ = [
    "MujocoOptions", "MujocoPlant", "robot_to_mjcf",
]

_OWNER = "MujocoOptions"


@dataclass(frozen=True, slots=True, kw_only=True)
class MujocoOptions:
    """Physical parameters of the generated model (MPO-700-like defaults)."""

    chassis_half_size: tuple[float, float, float] = (0.24, 0.19, 0.05)  # [m] box half-extents
    chassis_mass: float = 60.0  # [kg]
    wheel_mass: float = 2.0  # [kg] per wheel (plus 1 kg steer housing)
    wheel_width: float = 0.04  # [m] (visual only: the contact is a sphere of radius r_w)
    friction: float = 1.0  # sliding friction coefficient wheel-ground [-]
    steer_kv: float = 20.0  # velocity servo gain of the steer joints [N m s/rad]
    steer_torque_max: float = 60.0  # steer servo torque limit [N m]
    drive_kv: float = 30.0  # velocity servo gain of the drive joints [N m s/rad]
    drive_torque_max: float = 60.0  # drive servo torque limit [N m]
    joint_rate_limit: float = 200.0  # set-points beyond are clipped, as a motor drive does [rad/s]
    timestep: float = 0.001  # physics step [s]
    settle_time: float = 0.3  # physics time at rest after reset, to land on the ground [s]

    def __post_init__(self) -> None:
        hs = tuple(self.chassis_half_size)
        if len(hs) != 3:
            raise ConfigError(f"{_OWNER}.chassis_half_size = {hs!r}: expected 3 half-extents [m]")
        object.__setattr__(
            self, "chassis_half_size",
            tuple(positive(_OWNER, f"chassis_half_size[{i}]", v, " m") for i, v in enumerate(hs)),
        )
        for name in ("chassis_mass", "wheel_mass", "wheel_width", "friction", "steer_kv",
                     "steer_torque_max", "drive_kv", "drive_torque_max", "joint_rate_limit", "timestep"):
            object.__setattr__(self, name, positive(_OWNER, name, getattr(self, name)))
        if self.settle_time < 0 or not math.isfinite(self.settle_time):
            raise ConfigError(f"{_OWNER}.settle_time = {self.settle_time!r}: must be >= 0 s")


def _f(x: float) -> str:
    return repr(float(x))


def robot_to_mjcf(model: RobotModel, options: MujocoOptions | None = None) -> str:
    """MJCF text of ``model`` on a flat floor, joints and actuators named after the model's
    joint names. Geometry is exact: hip i at ``hip_positions[i]``, the wheel centre at
    (0, -d, 0) in the steer frame, wheel radius r_w."""
    o = options or MujocoOptions()
    hx, hy, hz = o.chassis_half_size
    rw, d = model.wheel_radius, model.steer_offset
    z0 = rw + 0.01  # chassis frame height: wheel centres at the hip height, just above ground
    wheel_inertia = 0.5 * o.wheel_mass * rw * rw
    lines = [
        f'<mujoco model="{model.name}">',
        f'  <option timestep="{_f(o.timestep)}" integrator="implicitfast"/>',
        '  <default><joint armature="0.01" damping="0.0"/></default>',
        "  <worldbody>",
        f'    <geom name="floor" type="plane" size="50 50 0.1" friction="{_f(o.friction)} 0.01 0.001"/>',
        f'    <body name="chassis" pos="0 0 {_f(z0)}">',
        '      <freejoint name="base"/>',
        f'      <geom name="chassis" type="box" pos="0 0 {_f(hz + 0.02)}" size="{_f(hx)} {_f(hy)} {_f(hz)}" '
        f'mass="{_f(o.chassis_mass)}" contype="0" conaffinity="0" rgba="0.3 0.3 0.35 1"/>',
    ]
    for i, (px, py) in enumerate(model.hip_positions):
        sj, dj = model.steer_joint_names[i], model.drive_joint_names[i]
        lines += [
            f'      <body name="{sj}_link" pos="{_f(px)} {_f(py)} 0">',
            f'        <joint name="{sj}" type="hinge" axis="0 0 1"/>',
            '        <geom type="cylinder" size="0.02 0.02" pos="0 0 0.04" mass="1" contype="0" '
            'conaffinity="0" rgba="0.8 0.5 0.1 1"/>',
            f'        <body name="{dj}_link" pos="0 {_f(-d)} 0">',
            f'          <joint name="{dj}" type="hinge" axis="0 1 0"/>',
            f'          <geom name="{dj}_contact" type="sphere" size="{_f(rw)}" mass="{_f(o.wheel_mass)}" '
            f'friction="{_f(o.friction)} 0.01 0.001" rgba="0 0 0 0"/>',
            f'          <geom type="cylinder" size="{_f(rw)} {_f(0.5 * o.wheel_width)}" euler="1.5707963267948966 0 0" '
            'mass="0.001" contype="0" conaffinity="0" rgba="0.1 0.1 0.1 1"/>',
            f'          <inertial pos="0 0 0" mass="{_f(o.wheel_mass)}" diaginertia="{_f(0.5 * wheel_inertia)} '
            f'{_f(wheel_inertia)} {_f(0.5 * wheel_inertia)}"/>',
            "        </body>",
            "      </body>",
        ]
    lines += ["    </body>", "  </worldbody>", "  <actuator>"]
    for sj in model.steer_joint_names:
        lines.append(
            f'    <velocity name="{sj}_servo" joint="{sj}" kv="{_f(o.steer_kv)}" forcelimited="true" '
            f'forcerange="{_f(-o.steer_torque_max)} {_f(o.steer_torque_max)}"/>'
        )
    for dj in model.drive_joint_names:
        lines.append(
            f'    <velocity name="{dj}_servo" joint="{dj}" kv="{_f(o.drive_kv)}" forcelimited="true" '
            f'forcerange="{_f(-o.drive_torque_max)} {_f(o.drive_torque_max)}"/>'
        )
    lines += ["  </actuator>", "</mujoco>"]
    return "\n".join(lines) + "\n"


def _mujoco():
    return require("mujoco", "sim", "The MuJoCo plant")


class MujocoPlant:
    """Closed-loop physics plant (the :class:`~swmr.simulation.plants.Plant` protocol) on MuJoCo.

    ``step`` applies the steer- and drive-rate commands as velocity-servo set-points (clipped
    to ``joint_rate_limit``, as a motor drive saturates) for ``dt`` seconds (``round(dt / timestep)`` physics steps) and returns the encoders. After
    each step :meth:`ground_truth` gives the chassis pose (x, y, yaw) in the world, its twist
    in the base frame, and each wheel's lateral and longitudinal contact slip [m/s].
    """

    name = "mujoco"

    def __init__(self, options: MujocoOptions | None = None) -> None:
        self.options = options or MujocoOptions()
        self._mj = _mujoco()
        self._model: RobotModel | None = None

    def describe(self) -> dict:
        return {"plant": "mujoco", **{k: v for k, v in asdict(self.options).items()}}

    def reset(self, model: RobotModel, steer_angles: Sequence[float]) -> JointState:
        mj = self._mj
        if self._model is not model:
            self.mjcf = robot_to_mjcf(model, self.options)
            self.m = mj.MjModel.from_xml_string(self.mjcf)
            self._model = model
            jid = lambda name: mj.mj_name2id(self.m, mj.mjtObj.mjOBJ_JOINT, name)  # noqa: E731
            self._steer_q = [int(self.m.jnt_qposadr[jid(n)]) for n in model.steer_joint_names]
            self._steer_v = [int(self.m.jnt_dofadr[jid(n)]) for n in model.steer_joint_names]
            self._drive_v = [int(self.m.jnt_dofadr[jid(n)]) for n in model.drive_joint_names]
            bid = lambda name: mj.mj_name2id(self.m, mj.mjtObj.mjOBJ_BODY, name)  # noqa: E731
            self._wheel_body = [bid(f"{n}_link") for n in model.drive_joint_names]
            self._steer_body = [bid(f"{n}_link") for n in model.steer_joint_names]
            self._chassis = bid("chassis")
        self.d = mj.MjData(self.m)
        for adr, b in zip(self._steer_q, steer_angles):
            self.d.qpos[adr] = float(b)
        mj.mj_forward(self.m, self.d)
        settle = int(round(self.options.settle_time / self.options.timestep))
        self.d.ctrl[:] = 0.0
        for _ in range(settle):
            mj.mj_step(self.m, self.d)
        self.d.time = 0.0
        # Start the world frame at the settled chassis pose.
        self._origin = self._pose_raw()
        return self._measure()

    def _pose_raw(self) -> tuple[float, float, float]:
        q = self.d.qpos
        w, x, y, z = q[3], q[4], q[5], q[6]
        yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        return (float(q[0]), float(q[1]), yaw)

    def _measure(self) -> JointState:
        q, v = self.d.qpos, self.d.qvel
        return JointState(
            tuple(float(q[a]) for a in self._steer_q),
            tuple(float(v[a]) for a in self._steer_v),
            tuple(float(v[a]) for a in self._drive_v),
        )

    def step(self, steer_rates, drive_rates, dt):
        mj = self._mj
        n = len(self._steer_q)
        ctrl = self.d.ctrl
        lim = self.options.joint_rate_limit
        # A motor drive saturates its set-point (and MuJoCo would reset on a huge control).
        for i in range(n):
            ctrl[i] = min(max(float(steer_rates[i]), -lim), lim)
            ctrl[n + i] = min(max(float(drive_rates[i]), -lim), lim)
        for _ in range(max(1, int(round(dt / self.options.timestep)))):
            mj.mj_step(self.m, self.d)
        return self._measure()

    def ground_truth(self) -> dict:
        """Chassis pose in the world frame of the reset pose, twist in the base frame, and per
        wheel the contact slip: lateral = n(beta) . v_contact, longitudinal = t(beta) .
        v_contact, where v_contact is the velocity of the wheel material at the contact point."""
        mj = self._mj
        x0, y0, yaw0 = self._origin
        x, y, yaw = self._pose_raw()
        c0, s0 = math.cos(yaw0), math.sin(yaw0)
        dx, dy = x - x0, y - y0
        pose = (c0 * dx + s0 * dy, -s0 * dx + c0 * dy, wrap_to_pi(yaw - yaw0))
        buf = np.zeros(6)
        mj.mj_objectVelocity(self.m, self.d, mj.mjtObj.mjOBJ_BODY, self._chassis, buf, 1)  # local frame
        vel = buf.tolist()  # [angular(3), linear(3)] in the chassis frame
        twist = (vel[3], vel[4], vel[2])
        lat, lon = [], []
        rw = self._model.wheel_radius if self._model else 0.0
        for wb, sb in zip(self._wheel_body, self._steer_body):
            mj.mj_objectVelocity(self.m, self.d, mj.mjtObj.mjOBJ_BODY, wb, buf, 0)  # world frame
            w_ang, v_lin = buf[:3], buf[3:]
            r = np.array([0.0, 0.0, -rw])  # contact point relative to the wheel centre (flat floor)
            v_contact = v_lin + np.cross(w_ang, r)
            rot = self.d.xmat[sb].reshape(3, 3)  # steer frame: x = heading t, y = axle n
            lat.append(float(rot[:, 1] @ v_contact))
            lon.append(float(rot[:, 0] @ v_contact))
        return {"pose": pose, "twist": twist, "slip_lateral": lat, "slip_longitudinal": lon}
