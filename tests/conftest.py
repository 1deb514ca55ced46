import pytest

import swmr


def three_wheel() -> swmr.RobotModel:
    """An asymmetric 3-wheel robot (no symmetry axis, unequal limits to the MPO-700)."""
    return swmr.RobotModel(
        name="tri",
        hip_positions=[(0.3, 0.0), (-0.2, 0.25), (-0.15, -0.3)],
        steer_offset=0.02,
        wheel_radius=0.08,
        steer_rate_max=3.0,
        steer_accel_max=20.0,
    )


def six_wheel() -> swmr.RobotModel:
    """An asymmetric 6-wheel robot, zero steer offset."""
    return swmr.RobotModel(
        name="hex",
        hip_positions=[(0.5, 0.2), (0.45, -0.25), (0.0, -0.35), (-0.4, -0.3), (-0.55, 0.1), (0.05, 0.4)],
        steer_offset=0.0,
        wheel_radius=0.1,
        steer_rate_max=1.5,
        steer_accel_max=10.0,
    )


ROBOTS = {"mpo700": swmr.robots.mpo700, "tri": three_wheel, "hex": six_wheel}


@pytest.fixture
def mpo700():
    return swmr.robots.mpo700()


@pytest.fixture(params=sorted(ROBOTS))
def robot(request):
    return ROBOTS[request.param]()


from hypothesis import settings as _settings  # noqa: E402

# Seeded property tests: the same examples on every machine, no flaky deadlines on a shared box.
_settings.register_profile("swmr", derandomize=True, deadline=None, print_blob=True)
_settings.load_profile("swmr")
