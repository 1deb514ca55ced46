"""WPILib's SwerveDriveKinematicsTest inverse-kinematics cases as steady states of swmr.frc.

wpimath's test (wpimath/src/test/java/.../kinematics/SwerveDriveKinematicsTest.java): modules at
(+-12, +-12) in, speeds in in/s. Here the same robot in metres; each command is held for 3 s
(steer 20 rad/s, 400 rad/s^2, modules that follow exactly), then the module states must match
WPILib's expected ones within 0.1 deg and 0.1 in/s, an angle mod 180 deg with the speed's sign
flipped (the same module state), and a module with zero expected speed keeping its angle.
A rotation about a point other than the centre is given as the centre's ChassisSpeeds (v - omega
x c, as wpimath's forward-kinematics cases of the same test state it)."""

import math

import pytest

import swmr

pytest.importorskip("wpimath")

from wpimath.geometry import Rotation2d, Translation2d  # noqa: E402
from wpimath.kinematics import ChassisSpeeds, SwerveModuleState  # noqa: E402

IN = 0.0254  # [m]
LOCATIONS = [Translation2d(12 * IN, 12 * IN), Translation2d(12 * IN, -12 * IN), Translation2d(-12 * IN, 12 * IN),
             Translation2d(-12 * IN, -12 * IN)]
W = 2 * math.pi
BACKENDS = ["python"] if swmr.core.native.disabled_at_install() else ["native", "python"]


def _about(vx, vy, omega, cx, cy):
    """Speeds (vx, vy, omega) about the centre of rotation (cx, cy) [in] as the centre's [m/s]."""
    return (vx * IN + omega * cy * IN, vy * IN - omega * cx * IN, omega)


# name: (commands held 3 s each, expected (speed [in/s], angle [deg]) per module FL, FR, BL, BR)
CASES = {
    "StraightLine": ([(5 * IN, 0.0, 0.0)], [(5.0, 0.0)] * 4),
    "StraightStrafe": ([(0.0, 5 * IN, 0.0)], [(5.0, 90.0)] * 4),
    "TurnInPlace": ([(0.0, 0.0, W)], [(106.63, 135.0), (106.63, 45.0), (106.63, -135.0), (106.63, -45.0)]),
    "ConserveWheelAngle": ([(0.0, 0.0, W), (0.0, 0.0, 0.0)], [(0.0, 135.0), (0.0, 45.0), (0.0, -135.0), (0.0, -45.0)]),
    "OffCenterCORRotation": ([_about(0.0, 0.0, W, 12, 12)],
                             [(0.0, 0.0), (150.796, 0.0), (150.796, -90.0), (213.258, -45.0)]),
    "OffCenterCORRotationAndTranslation": ([_about(0.0, 3.0, 1.5, 24, 0)],
                                           [(23.43, -140.19), (23.43, -39.81), (54.08, -109.44), (54.08, -70.56)]),
}


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def _steady(commands, **kw):
    ctrl = swmr.frc.SwerveController(LOCATIONS, steer_rate_max=20.0, steer_accel_max=400.0, wheel_radius=0.0508,
                                     clock=Clock(), **kw)
    measured = [SwerveModuleState()] * 4
    for cmd in commands:
        for _ in range(150):
            measured, _ = ctrl.calculate(ChassisSpeeds(*cmd), measured)
            ctrl.clock.t += 0.02
    return measured, ctrl


def _errors(states, expected):
    """(speed error [in/s], angle error [deg]) per module, mod 180 deg with the speed sign."""
    out = []
    for s, (v, a) in zip(states, expected):
        speed, d = s.speed / IN, math.remainder(math.degrees(s.angle.radians()) - a, 360.0)
        if abs(d) > 90.0:
            d, speed = math.remainder(d - 180.0, 360.0), -speed
        out.append((speed - v, d))
    return out


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", list(CASES))
def test_wpilib_inverse_kinematics_case_as_a_steady_state(name, backend, monkeypatch):
    if backend == "python":
        monkeypatch.setenv("SWMR_BACKEND", "python")
    commands, expected = CASES[name]
    states, ctrl = _steady(commands)
    assert ctrl.backend == backend
    for i, ((dv, da), (v, _)) in enumerate(zip(_errors(states, expected), expected)):
        assert abs(dv) <= 0.1, (name, i, dv)
        if v != 0.0 or name == "ConserveWheelAngle":  # a module at the centre of rotation: no direction to check
            assert abs(da) <= 0.1, (name, i, da)
    if name == "OffCenterCORRotation":
        # The centre of rotation is FL's hip: the ICR settles on the singular zone's boundary,
        # R_zone from it, and says so.
        assert ctrl.status & swmr.Status.SINGULAR_ZONE
        out = ctrl.last_output
        hx, hy = LOCATIONS[0].x, LOCATIONS[0].y
        gap = math.hypot(out.icr_next[0] - hx, out.icr_next[1] - hy)
        assert gap == pytest.approx(ctrl.params.singular_zone_radius, rel=1e-3)
    else:
        assert not ctrl.status & swmr.Status.SINGULAR_ZONE


def test_the_singular_zone_settle_error_is_flagged_with_a_larger_zone():
    """With the robust preset's zone (15 mm) the rotation about FL settles 15 mm off: 4.5 % off
    on the other modules' speeds, beyond WPILib's tolerance, and SINGULAR_ZONE says so."""
    params = swmr.frc.default_params(0.02)
    import dataclasses

    states, ctrl = _steady(CASES["OffCenterCORRotation"][0], params=dataclasses.replace(params, singular_zone_radius=0.015))
    errors = _errors(states, CASES["OffCenterCORRotation"][1])
    assert max(abs(dv) for dv, _ in errors) > 1.0  # in/s
    assert ctrl.status & swmr.Status.SINGULAR_ZONE
