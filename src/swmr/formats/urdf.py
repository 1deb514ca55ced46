"""Robot models from URDF (the ``urdf`` extra: ``pip install "swmr[urdf]"``, parsed by yourdfpy).

A steerable base is read from its steer joints (revolute or continuous, axis +z, one per
wheel) and drive joints (axis +y of the steer frame, under each steer joint):

* hip i = the (x, y) of steer joint i's frame in the root link's frame, at zero joint angles;
* steer offset d = -y of the drive joint's frame in the steer frame (the wheel centre sits at
  -d along the steer frame's y axis, where eqs. 1-2 put the contact);
* wheel radius r_w = the radius of the collision cylinder (or sphere) of the drive joint's
  child link, unless given;
* steer rate / drive rate limits from ``<limit velocity>``; a revolute steer joint's
  ``lower``/``upper`` become the steer range. URDF has no acceleration or jerk limits: pass
  ``steer_accel_max`` (required) and, if wanted, ``drive_accel_max`` / ``steer_jerk_max``.

Anything the model cannot represent (a tilted steer axis, a caster trail, unequal wheels)
raises :class:`swmr.ConfigError` saying which joint and why.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from ..core.errors import ConfigError, require
from ..core.model import RobotModel
from .bounds import check_wheel_count

_TOL = 1e-6  # [m] / [-]: geometry tolerance on what the model assumes exactly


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
        t = (j.origin if j.origin is not None else np.eye(4)) @ t
        link = j.parent
    return t


def _cylinder_radius(link) -> float | None:
    for c in getattr(link, "collisions", None) or []:
        g = c.geometry
        if g is not None and g.cylinder is not None:
            return float(g.cylinder.radius)
        if g is not None and g.sphere is not None:
            return float(g.sphere.radius)
    return None


def _check_xml(path: Path) -> None:
    """A URDF must be XML with a <robot> root: say so before yourdfpy tries other parsers."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ConfigError(f"{path}: not a URDF (invalid XML: {exc})") from None
    except OSError as exc:
        raise ConfigError(f"cannot read URDF {str(path)!r}: {exc.strerror}") from None
    if root.tag != "robot":
        raise ConfigError(f"{path}: not a URDF (the root element is <{root.tag}>, expected <robot>)")


def _joint_hint(urdf, by_child: dict, need_accel: bool) -> str:
    """The URDF's joints (name and type) and, where its tree shows them, the steer / drive
    pairs: a moving joint with one moving joint below it, in file order."""
    moving = [j for j in urdf.joint_map.values() if j.type in ("revolute", "continuous")]

    def moving_ancestor(j):
        link = j.parent
        while link in by_child:
            parent = by_child[link]
            if parent.type in ("revolute", "continuous"):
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
    listed = ", ".join(f"{j.name} ({j.type})" for j in urdf.joint_map.values()) or "none"
    text = f". Joints in this URDF: {listed}"
    if len(pairs) >= 3:
        text += (f". Its tree suggests --steer-joints {','.join(s for s, _ in pairs)} "
                 f"--drive-joints {','.join(d for _, d in pairs)}")
    if need_accel:
        text += "; URDF has no acceleration limits: also give --steer-accel-max [rad/s^2]"
    return text


def _wheel(path, urdf, by_child, sn: str, dn: str, wheel_radius: float | None):
    """One wheel from its steer joint ``sn`` and drive joint ``dn``: (hip [m], lateral offset d
    [m], wheel radius [m], steer and drive velocity limits or None, steer stops or None)."""
    import numpy as np

    joints = urdf.joint_map
    sj, dj = joints[sn], joints[dn]
    if sj.type not in ("revolute", "continuous"):
        raise ConfigError(f"{path}: steer joint {sn!r} is {sj.type}: expected revolute or continuous")
    if dj.type not in ("revolute", "continuous"):
        raise ConfigError(f"{path}: drive joint {dn!r} is {dj.type}: expected continuous")
    t_steer = _chain_transform(by_child, sj.parent) @ (sj.origin if sj.origin is not None else np.eye(4))
    rot = t_steer[:3, :3]
    axis = rot @ np.asarray(sj.axis if sj.axis is not None else (1.0, 0.0, 0.0), float)
    if not np.allclose(axis, (0.0, 0.0, 1.0), atol=_TOL):
        raise ConfigError(
            f"{path}: steer joint {sn!r} turns about {np.round(axis, 6).tolist()} in the base "
            "frame: the model needs a vertical (+z) steer axis"
        )
    if not np.allclose(rot, np.eye(3), atol=_TOL):
        raise ConfigError(
            f"{path}: steer joint {sn!r}'s frame is rotated relative to the base: at zero "
            "angle the wheel must head along base +x (set the joint origin rpy to 0 0 0)"
        )
    # The drive joint must hang under the steer joint's child link (possibly via fixed joints).
    t_drive = _chain_transform(by_child, dj.parent) @ (dj.origin if dj.origin is not None else np.eye(4))
    link, under = dj.parent, False
    while link in by_child:
        if link == sj.child:
            under = True
            break
        link = by_child[link].parent
    if not under:
        raise ConfigError(f"{path}: drive joint {dn!r} is not under steer joint {sn!r}")
    rel = np.linalg.inv(t_steer) @ t_drive
    daxis = rel[:3, :3] @ np.asarray(dj.axis if dj.axis is not None else (1.0, 0.0, 0.0), float)
    if not np.allclose(daxis, (0.0, 1.0, 0.0), atol=_TOL):
        raise ConfigError(
            f"{path}: drive joint {dn!r} turns about {np.round(daxis, 6).tolist()} in the steer "
            "frame: expected the axle +y (a positive drive rate rolls the wheel forward)"
        )
    if abs(rel[0, 3]) > _TOL:
        raise ConfigError(
            f"{path}: wheel of {dn!r} is {rel[0, 3]:.4g} m ahead of its steer axis (caster "
            "trail): the model supports a lateral offset only"
        )
    # Round off the 4x4 products' ~1e-17 residue so a file's "0.045" reads as 0.045.
    hip = (round(float(t_steer[0, 3]), 12), round(float(t_steer[1, 3]), 12))
    offset = round(float(-rel[1, 3]), 12)
    r = wheel_radius if wheel_radius is not None else _cylinder_radius(urdf.link_map[dj.child])
    if r is None:
        raise ConfigError(
            f"{path}: link {dj.child!r} has no collision cylinder or sphere to read the wheel "
            "radius from; pass wheel_radius= [m] (CLI: --wheel-radius)"
        )
    steer_v = sj.limit.velocity if sj.limit is not None and sj.limit.velocity else None
    drive_v = dj.limit.velocity if dj.limit is not None and dj.limit.velocity else None
    stops = None
    if sj.type == "revolute" and sj.limit is not None:
        stops = (float(sj.limit.lower), float(sj.limit.upper))
    return hip, offset, float(r), steer_v, drive_v, stops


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
    yourdfpy = require("yourdfpy", "urdf", "Reading URDF robots")
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"URDF file {str(path)!r} does not exist")
    _check_xml(path)
    steer_joints, drive_joints = list(steer_joints or []), list(drive_joints or [])
    check_wheel_count(max(len(steer_joints), len(drive_joints)), str(path))
    try:
        urdf = yourdfpy.URDF.load(
            str(path), build_scene_graph=False, build_collision_scene_graph=False,
            load_meshes=False, load_collision_meshes=False,
        )
    except Exception as exc:  # yourdfpy raises assorted errors on malformed files
        raise ConfigError(f"{path}: cannot parse URDF: {exc}") from None
    joints = urdf.joint_map
    by_child = {j.child: j for j in joints.values()}
    if not steer_joints or len(steer_joints) != len(drive_joints):
        given = (f" (got {len(steer_joints)} steer and {len(drive_joints)} drive joints)"
                 if steer_joints or drive_joints else "")
        raise ConfigError(
            f"{path}: name the wheels' joints, one drive joint per steer joint, one pair per wheel in "
            f"the same order{given}: steer_joints=, drive_joints= (CLI: --steer-joints J1,J2,... "
            f"--drive-joints J1,J2,...){_joint_hint(urdf, by_child, steer_accel_max is None)}"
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
    hips, offsets, radii, steer_v, drive_v, lowers, uppers = [], [], [], [], [], [], []
    for sn, dn in zip(steer_joints, drive_joints):
        hip, offset, r, sv, dv, stops = _wheel(path, urdf, by_child, sn, dn, wheel_radius)
        hips.append(hip)
        offsets.append(offset)
        radii.append(r)
        steer_v.append(sv)
        drive_v.append(dv)
        if stops is not None:
            lowers.append(stops[0])
            uppers.append(stops[1])
    for label, values in (("steer offset", offsets), ("wheel radius", radii)):
        if max(values) - min(values) > _TOL:
            raise ConfigError(
                f"{path}: the wheels have different {label}s {values}: swmr's model has one value"
            )
    if any(v is None for v in steer_v):
        missing = [n for n, v in zip(steer_joints, steer_v) if v is None]
        raise ConfigError(f"{path}: steer joint(s) {missing} have no <limit velocity>: the controller needs it")
    d = offsets[0]
    if abs(d) < 1e-12:
        d = 0.0
    if d < 0:
        raise ConfigError(
            f"{path}: the wheels sit {-d:.4g} m on the +y side of their steer axes; swmr's model "
            "puts the contact at -d (flip the drive joints' y offset and axis)"
        )
    kwargs = {}
    if lowers:
        kwargs = {"steer_angle_min": max(lowers), "steer_angle_max": min(uppers)}
    return RobotModel(
        name=name or urdf.robot.name or path.stem,
        hip_positions=tuple(hips),
        steer_offset=d,
        wheel_radius=radii[0],
        steer_rate_max=float(min(steer_v)),
        steer_accel_max=steer_accel_max,
        drive_rate_max=float(min(drive_v)) if all(v is not None for v in drive_v) else math.inf,
        drive_accel_max=drive_accel_max,
        steer_jerk_max=steer_jerk_max,
        steer_joint_names=tuple(steer_joints),
        drive_joint_names=tuple(drive_joints),
        **kwargs,
    )


def mpo700_urdf_path() -> Path:
    """The MPO-700-like URDF shipped with swmr (``swmr/data/mpo700.urdf``)."""
    return Path(__file__).parents[1] / "data" / "mpo700.urdf"
