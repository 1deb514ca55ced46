"""The fault model shared by the Hypothesis fuzz suite and tools/fuzz_long.py."""

import math

import swmr

FAULTS = ["ok", "ok", "ok", "nan", "frozen", "jump2pi", "jumppi", "random", "short", "huge"]


def corrupt(kind, js, prev, n, random_angle):
    """The measurement ``js`` corrupted by ``kind``; ``prev`` is the previous measurement and
    ``random_angle()`` draws one angle [rad] for the "random" fault."""
    if kind == "ok":
        return js
    if kind == "nan":
        return swmr.JointState([math.nan] * n, js.steer_rates, js.drive_rates)
    if kind == "frozen":
        return prev
    if kind == "jump2pi":
        return swmr.JointState([b + 2 * math.pi for b in js.steer_angles], js.steer_rates, js.drive_rates)
    if kind == "jumppi":
        return swmr.JointState([b + math.pi for b in js.steer_angles], js.steer_rates, js.drive_rates)
    if kind == "random":
        return swmr.JointState([random_angle() for _ in range(n)], js.steer_rates, js.drive_rates)
    if kind == "short":
        return swmr.JointState(js.steer_angles[:-1])
    return swmr.JointState([1e300] * n, [1e300] * n, [-1e300] * n)
