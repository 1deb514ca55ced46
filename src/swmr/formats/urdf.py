"""Robot models from URDF, parsed with :mod:`xml.etree` (no mesh stack, no extra needed).

A steerable base is read from its steer joints (revolute or continuous, one per wheel) and
drive joints (revolute or continuous, under each steer joint), as URDF authors write them:

* the steer axis, in the root link's frame at zero joint positions, is vertical within
  :data:`ANGLE_TOL` (1e-4 rad: ``rpy="-1.5708 0 0"`` is 4e-6 rad off pi/2), either sign: a
  ``0 0 -1`` axis (or a frame flipped about x) turns clockwise, ``steer_signs[i] = -1``;
* the drive axle is horizontal within :data:`ANGLE_TOL`, in any direction: a module frame
  rotated about z, or an axle along -y, puts the steer joint's zero somewhere other than the
  wheel heading along base +x (``steer_offsets[i]``, the joint position at which it does)
  and may make a positive drive rate roll the wheel backward (``drive_signs[i] = -1``);
* hip i = the (x, y) of steer joint i's origin in the root link's frame;
* steer offset d = the wheel centre's distance from the steer axis, across the wheel's
  heading (the heading, of the two along the axle's normal, that puts the contact at -d
  along the wheel's y axis, as eqs. 1-2 do); a centre ahead of or behind the axis by more
  than :data:`LENGTH_TOL` is a caster trail, which the model has not;
* wheel radius r_w = the radius of the collision cylinder (or sphere) of the drive joint's
  child link, unless given;
* steer rate / drive rate limits from ``<limit velocity>``; a revolute steer joint's
  ``lower``/``upper`` (mapped to model angles; beyond 1e9 rad meaning none) become the steer
  range. URDF has no acceleration or jerk limits: pass ``steer_accel_max`` (required) and,
  if wanted, ``drive_accel_max`` / ``steer_jerk_max``.

:func:`load_urdf_joints` returns the :class:`~swmr.formats.joints.JointMap` of signs and
offsets too. Anything the model cannot represent (a tilted steer axis, a caster trail, unequal
wheels) raises :class:`swmr.ConfigError` saying which joint and why.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

from ..core.errors import ConfigError
from ..core.model import RobotModel
from .bounds import check_wheel_count
from .joints import JointMap

__all__ = [
    "ANGLE_TOL", "LENGTH_TOL", "load_urdf", "load_urdf_joints", "mpo700_urdf_path", "RADIUS_TOL",
]

ANGLE_TOL = 1e-4  # [rad] an axis within this of vertical (steer) or horizontal (drive) is so
LENGTH_TOL = 1e-4  # [m] caster trail and unequal steer offsets within this are none
RADIUS_TOL = 1e-6  # [m] wheel radii equal within this
_NO_STOP = 1e9  # [rad] a revolute limit beyond this is no stop (URDFs write +-1e16)
_MOVING = ("revolute", "continuous")


class _Joint:
    __slots__ = ("name", "type", "parent", "child", "origin", "axis", "lower", "upper", "velocity")


def _floats(text: str | None, n: int, what: str, default: tuple) -> tuple:
    if text is None:
        return default
    try:
        values = tuple(float(x) for x in text.split())
    except ValueError:
        values = ()
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise ConfigError(f"{what} = {text!r}: expected {n} finite numbers")
    return values


def _origin(elem, what: str):
    """4x4 transform of an ``<origin xyz rpy>`` (rpy: R = Rz(yaw) Ry(pitch) Rx(roll))."""
    import numpy as np

    t = np.eye(4)
    o = elem.find("origin")
    if o is None:
        return t
    x = _floats(o.get("xyz"), 3, f"{what} origin xyz", (0.0, 0.0, 0.0))
    r, p, y = _floats(o.get("rpy"), 3, f"{what} origin rpy", (0.0, 0.0, 0.0))
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    t[:3, :3] = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                 [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                 [-sp, cp * sr, cp * cr]]
    t[:3, 3] = x
    return t


def _parse(path: Path):
    """The kinematic tree of a URDF: (robot name, joints by name in file order, link radius by
    link name: the first collision cylinder's or sphere's, or None)."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ConfigError(f"{path}: not a URDF (invalid XML: {exc})") from None
    except OSError as exc:
        raise ConfigError(f"cannot read URDF {str(path)!r}: {exc.strerror}") from None
    if root.tag != "robot":
        raise ConfigError(f"{path}: not a URDF (the root element is <{root.tag}>, expected <robot>)")
    radii: dict[str, float | None] = {}
    for link in root.findall("link"):
        name = link.get("name")
        if not name:
            raise ConfigError(f"{path}: a <link> without a name")
        r = None
        for c in link.findall("collision"):
            g = c.find("geometry")
            shape = None if g is None else (g.find("cylinder") if g.find("cylinder") is not None else g.find("sphere"))
            if shape is not None:
                r = _floats(shape.get("radius"), 1, f"{path}: link {name!r} collision radius", (math.nan,))[0]
                break
        radii[name] = r
    joints: dict[str, _Joint] = {}
    for e in root.findall("joint"):
        j = _Joint()
        j.name, j.type = e.get("name"), e.get("type")
        what = f"{path}: joint {j.name!r}"
        parent, child = e.find("parent"), e.find("child")
        if not j.name or not j.type or parent is None or child is None \
                or not parent.get("link") or not child.get("link"):
            raise ConfigError(f"{what}: a <joint> needs a name, a type, <parent link=> and <child link=>")
        if j.name in joints:
            raise ConfigError(f"{what}: two joints of this name")
        j.parent, j.child = parent.get("link"), child.get("link")
        j.origin = _origin(e, what)
        a = e.find("axis")
        axis = _floats(a.get("xyz") if a is not None else None, 3, f"{what} axis xyz", (1.0, 0.0, 0.0))
        norm = math.sqrt(sum(v * v for v in axis))
        if j.type in _MOVING and norm < 1e-9:
            raise ConfigError(f"{what}: axis xyz = {a.get('xyz')!r} is zero")
        j.axis = tuple(v / norm for v in axis) if norm else axis
        lim = e.find("limit")
        j.lower = j.upper = j.velocity = None
        if lim is not None:
            def num(key):
                v = lim.get(key)
                return None if v is None else _floats(v, 1, f"{what} limit {key}", ())[0]
            j.lower, j.upper, j.velocity = num("lower"), num("upper"), num("velocity")
        joints[j.name] = j
    return root.get("name"), joints, radii


def _chain_transform(joints_by_child: dict, link: str):
    """4x4 transform root -> ``link`` frame at zero joint positions (numpy)."""
    import numpy as np

    t = np.eye(4)
    seen = set()
    while link in joints_by_child:
        if link in seen:
            raise ConfigError(f"URDF: kinematic loop through link {link!r}")
        seen.add(link)
        j = joints_by_child[link]
        t = j.origin @ t
        link = j.parent
    return t


def _joint_hint(joints: dict, by_child: dict, need_accel: bool) -> str:
    """The URDF's joints (name and type) and, where its tree shows them, the steer / drive
    pairs: a moving joint with one moving joint below it, in file order."""
    moving = [j for j in joints.values() if j.type in _MOVING]

    def moving_ancestor(j):
        link, seen = j.parent, set()
        while link in by_child and link not in seen:
            seen.add(link)
            parent = by_child[link]
            if parent.type in _MOVING:
                return parent
            link = parent.parent
        return None

    below: dict[str, list] = {}
    for j in moving:
        a = moving_ancestor(j)
        if a is not None:
            below.setdefault(a.name, []).append(j)
    pairs = [(j.name, below[j.name][0].name) for j in moving
             if len(below.get(j.name, ())) == 1 and moving_ancestor(j) is None and not below.get(below[j.name][0].name)]
    listed = ", ".join(f"{j.name} ({j.type})" for j in joints.values()) or "none"
    text = f". Joints in this URDF: {listed}"
    if len(pairs) >= 3:
        text += (f". Its tree suggests --steer-joints {','.join(s for s, _ in pairs)} "
                 f"--drive-joints {','.join(d for _, d in pairs)}")
    if need_accel:
        text += "; URDF has no acceleration limits: also give --steer-accel-max [rad/s^2]"
    return text


def _wrap(a: float) -> float:
    """An angle in (-pi, pi], exact zero kept."""
    w = math.remainder(a, 2 * math.pi)
    return math.pi if w == -math.pi else (0.0 if abs(w) < 1e-12 else w)


def _wheel(path, joints, radii, by_child, sn: str, dn: str, wheel_radius: float | None):
    """One wheel from its steer joint ``sn`` and drive joint ``dn``: (hip [m], lateral offset d
    [m], wheel radius [m], steer and drive velocity limits or None, steer stops or None as
    joint positions, (steer sign, steer offset [rad], drive sign))."""
    import numpy as np

    sj, dj = joints[sn], joints[dn]
    if sj.type not in _MOVING:
        raise ConfigError(f"{path}: steer joint {sn!r} is {sj.type}: expected revolute or continuous")
    if dj.type not in _MOVING:
        raise ConfigError(f"{path}: drive joint {dn!r} is {dj.type}: expected continuous")
    t_steer = _chain_transform(by_child, sj.parent) @ sj.origin
    axis = t_steer[:3, :3] @ np.asarray(sj.axis, float)
    tilt = math.acos(min(1.0, abs(float(axis[2]))))
    if tilt > ANGLE_TOL:
        raise ConfigError(
            f"{path}: steer joint {sn!r} turns about {np.round(axis, 6).tolist()} in the base "
            f"frame, {tilt:.3g} rad from vertical: the model needs a vertical (+z or -z) steer axis "
            f"(tolerance {ANGLE_TOL:g} rad)"
        )
    steer_sign = 1 if axis[2] > 0 else -1
    # The drive joint must hang under the steer joint's child link (possibly via fixed joints).
    link, under, seen = dj.parent, False, set()
    while link in by_child and link not in seen:
        seen.add(link)
        if link == sj.child:
            under = True
            break
        link = by_child[link].parent
    if not under:
        raise ConfigError(f"{path}: drive joint {dn!r} is not under steer joint {sn!r}")
    t_drive = _chain_transform(by_child, dj.parent) @ dj.origin
    daxis = t_drive[:3, :3] @ np.asarray(dj.axis, float)
    slope = math.asin(min(1.0, abs(float(daxis[2]))))
    if slope > ANGLE_TOL:
        raise ConfigError(
            f"{path}: drive joint {dn!r} turns about {np.round(daxis, 6).tolist()} in the base "
            f"frame, {slope:.3g} rad from horizontal: expected a horizontal axle "
            f"(tolerance {ANGLE_TOL:g} rad)"
        )
    # A positive drive rate rolls the wheel along f = axle x z (its heading at zero steer).
    f = np.array([daxis[1], -daxis[0]]) / math.hypot(daxis[0], daxis[1])
    psi = math.atan2(f[1], f[0])
    p = t_drive[:2, 3] - t_steer[:2, 3]
    trail = float(p @ f)
    lateral = float(p @ np.array([-f[1], f[0]]))
    if abs(trail) > LENGTH_TOL:
        raise ConfigError(
            f"{path}: wheel of {dn!r} is {abs(trail):.4g} m {'ahead of' if trail > 0 else 'behind'} "
            f"its steer axis (caster trail; tolerance {LENGTH_TOL:g} m): the model supports a "
            "lateral offset only"
        )
    if abs(lateral) <= LENGTH_TOL:  # no offset: the heading nearer the joint's zero
        d, drive_sign = 0.0, 1 if abs(_wrap(psi)) <= math.pi / 2 + ANGLE_TOL else -1
    elif lateral < 0:  # the centre on the heading's right (-y): as the model
        d, drive_sign = -lateral, 1
    else:  # on its left: the model's wheel heads the other way, rolling backward
        d, drive_sign = lateral, -1
    heading = psi if drive_sign == 1 else psi + math.pi
    # The steer joint at q turns the module by steer_sign * q about +z: forward at -sign*heading.
    steer_offset = round(_wrap(-steer_sign * heading), 12)
    hip = (round(float(t_steer[0, 3]), 9) + 0.0, round(float(t_steer[1, 3]), 9) + 0.0)
    r = wheel_radius if wheel_radius is not None else radii.get(dj.child)
    if r is None:
        raise ConfigError(
            f"{path}: link {dj.child!r} has no collision cylinder or sphere to read the wheel "
            "radius from; pass wheel_radius= [m] (CLI: --wheel-radius)"
        )
    stops = None
    if sj.type == "revolute" and sj.lower is not None and sj.upper is not None:
        lo = -math.inf if sj.lower <= -_NO_STOP else sj.lower
        hi = math.inf if sj.upper >= _NO_STOP else sj.upper
        if math.isfinite(lo) or math.isfinite(hi):
            stops = (lo, hi)
    return (hip, d, float(r), sj.velocity or None, dj.velocity or None, stops,
            (steer_sign, steer_offset, drive_sign))


def load_urdf(
    path: str | Path,
    *,
    steer_joints: Sequence[str],
    drive_joints: Sequence[str],
    steer_accel_max: float | None = None,
    wheel_radius: float | None = None,
    drive_accel_max: float = math.inf,
    steer_jerk_max: float = math.inf,
    name: str | None = None,
) -> RobotModel:
    """Read a :class:`RobotModel` from a URDF file (see the module docstring)."""
    return load_urdf_joints(path, steer_joints=steer_joints, drive_joints=drive_joints,
                            steer_accel_max=steer_accel_max, wheel_radius=wheel_radius,
                            drive_accel_max=drive_accel_max, steer_jerk_max=steer_jerk_max, name=name)[0]


def load_urdf_joints(
    path: str | Path,
    *,
    steer_joints: Sequence[str],
    drive_joints: Sequence[str],
    steer_accel_max: float | None = None,
    wheel_radius: float | None = None,
    drive_accel_max: float = math.inf,
    steer_jerk_max: float = math.inf,
    name: str | None = None,
) -> tuple[RobotModel, JointMap]:
    """:func:`load_urdf` and the :class:`JointMap` of the joints' signs and zero offsets."""
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"URDF file {str(path)!r} does not exist")
    steer_joints, drive_joints = list(steer_joints or []), list(drive_joints or [])
    check_wheel_count(max(len(steer_joints), len(drive_joints)), str(path))
    robot_name, joints, radii = _parse(path)
    by_child = {j.child: j for j in joints.values()}
    if not steer_joints or len(steer_joints) != len(drive_joints):
        given = (f" (got {len(steer_joints)} steer and {len(drive_joints)} drive joints)"
                 if steer_joints or drive_joints else "")
        raise ConfigError(
            f"{path}: name the wheels' joints, one drive joint per steer joint, one pair per wheel in "
            f"the same order{given}: steer_joints=, drive_joints= (CLI: --steer-joints J1,J2,... "
            f"--drive-joints J1,J2,...){_joint_hint(joints, by_child, steer_accel_max is None)}"
        )
    if steer_accel_max is None:
        raise ConfigError(
            f"{path}: URDF has no acceleration limits; pass steer_accel_max= [rad/s^2] "
            "(CLI: --steer-accel-max)"
        )
    for jn in steer_joints + drive_joints:
        if jn not in joints:
            known = ", ".join(sorted(joints))
            raise ConfigError(f"{path}: no joint named {jn!r} (joints: {known})")
    hips, offsets, radii_, steer_v, drive_v, signs = [], [], [], [], [], []
    lo, hi = -math.inf, math.inf
    for sn, dn in zip(steer_joints, drive_joints):
        hip, offset, r, sv, dv, stops, sign = _wheel(path, joints, radii, by_child, sn, dn, wheel_radius)
        hips.append(hip)
        offsets.append(offset)
        radii_.append(r)
        steer_v.append(sv)
        drive_v.append(dv)
        signs.append(sign)
        if stops is not None:
            one = JointMap((sign[0],), (sign[1],), (sign[2],))
            a, b = one.steer_range_to_model(0, *stops)
            lo, hi = max(lo, a), min(hi, b)
    for label, values, tol in (("steer offset", offsets, LENGTH_TOL), ("wheel radius", radii_, RADIUS_TOL)):
        if max(values) - min(values) > tol:
            raise ConfigError(
                f"{path}: the wheels have different {label}s {[round(v, 9) for v in values]} "
                f"(tolerance {tol:g} m): swmr's model has one value"
            )
    if any(v is None for v in steer_v):
        missing = [n for n, v in zip(steer_joints, steer_v) if v is None]
        raise ConfigError(f"{path}: steer joint(s) {missing} have no <limit velocity>: the controller needs it")
    d = round(sum(offsets) / len(offsets), 9) + 0.0
    kwargs = {}
    if math.isfinite(lo) or math.isfinite(hi):
        kwargs = {"steer_angle_min": round(lo, 12), "steer_angle_max": round(hi, 12)}
    model = RobotModel(
        name=name or robot_name or path.stem,
        hip_positions=tuple(hips),
        steer_offset=d,
        wheel_radius=radii_[0],
        steer_rate_max=float(min(steer_v)),
        steer_accel_max=steer_accel_max,
        drive_rate_max=float(min(drive_v)) if all(v is not None for v in drive_v) else math.inf,
        drive_accel_max=drive_accel_max,
        steer_jerk_max=steer_jerk_max,
        steer_joint_names=tuple(steer_joints),
        drive_joint_names=tuple(drive_joints),
        **kwargs,
    )
    jmap = JointMap(tuple(s[0] for s in signs), tuple(s[1] for s in signs), tuple(s[2] for s in signs))
    return model, jmap


def mpo700_urdf_path() -> Path:
    """The MPO-700-like URDF shipped with swmr (``swmr/data/mpo700.urdf``)."""
    return Path(__file__).parents[1] / "data" / "mpo700.urdf"
