"""The compiled core (swmr._core) against the Python reference, leaf by leaf, bit for bit.

Every leaf function of the C++ core is called on many seeded random inputs (typical values,
zeros of both signs, huge and tiny magnitudes, exact ties of round()) and compared with the
Python function by ``==`` on every float *and* its sign (so 0.0 vs -0.0 is a difference); nan
must meet nan. Inputs on which the Python raises (math.sin(inf), round(nan), x / 0.0,
1e200 ** 2 ...) are outside the functions' domain: they are counted, not compared, and each
test checks that almost all of its inputs were compared.

The module is skipped, with the reason, only when swmr was deliberately installed without the
core (``pip install . -C cmake.define.SWMR_NATIVE=OFF``); a core that fails to import otherwise
is a failure, and in CI (CI=true) the core must be importable. The leaf and stage functions are
bound in the test-only extension ``swmr._core_testing``, built with
``pip install ".[test]" -C cmake.define.SWMR_TEST_BINDINGS=ON``: their tests skip without it
(naming that command), and fail in CI.
"""

from __future__ import annotations

import inspect
import math
import os
import random
from types import SimpleNamespace

import pytest

from swmr.core import geometry, icr, kinematics, limits, native, projective, qp, wedges

try:
    from swmr import _core
except ImportError as exc:  # pragma: no cover - depends on how swmr was installed
    _core = None
    _IMPORT_ERROR = repr(exc)
else:
    _IMPORT_ERROR = ""
try:
    from swmr import _core_testing
except ImportError as exc:  # pragma: no cover - built only with SWMR_TEST_BINDINGS=ON
    _core_testing = None
    _TESTING_IMPORT_ERROR = repr(exc)
else:
    _TESTING_IMPORT_ERROR = ""
IN_CI = os.environ.get("CI") == "true"
TEST_BINDINGS_INSTALL = 'pip install ".[test]" -C cmake.define.SWMR_TEST_BINDINGS=ON'

PY_ERRORS = (ValueError, OverflowError, ZeroDivisionError)


def test_core_importable_unless_disabled_at_install():
    if os.environ.get("CI") == "true":  # CI must build the compiled core
        assert _core is not None, f"CI must build the compiled core: {_IMPORT_ERROR}"
        assert native.available()
    if _core is None:
        assert native.disabled_at_install(), (
            f"swmr._core does not import ({_IMPORT_ERROR}) although swmr was not installed "
            "with SWMR_NATIVE=OFF"
        )


needs_core = pytest.mark.skipif(
    _core is None, reason="swmr was installed with SWMR_NATIVE=OFF: no compiled core to compare"
)


def test_test_bindings_importable_in_ci():
    if IN_CI:  # CI installs with SWMR_TEST_BINDINGS=ON (.ci/run)
        assert _core_testing is not None, (
            f"CI must build the test bindings ({TEST_BINDINGS_INSTALL}): {_TESTING_IMPORT_ERROR}")


# The leaf and stage tests: skipped without the test bindings (but in CI, where they fail).
needs_test_bindings = pytest.mark.skipif(
    _core_testing is None and not IN_CI,
    reason="swmr._core_testing (the compiled core's leaf and stage bindings) is not installed: "
    f"{TEST_BINDINGS_INSTALL}" if _core is not None else
    "swmr was installed with SWMR_NATIVE=OFF: no compiled core to compare")


# --- comparison -------------------------------------------------------------------------------


def same(a, b) -> bool:
    """Equal as the Python reference's outputs: floats by == and sign, nan meets nan."""
    if isinstance(a, (tuple, list)) or isinstance(b, (tuple, list)):
        return (
            isinstance(a, (tuple, list))
            and isinstance(b, (tuple, list))
            and len(a) == len(b)
            and all(same(x, y) for x, y in zip(a, b))
        )
    if a is None or b is None:
        return a is b
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, int) and isinstance(b, int):
        return a == b
    if not (isinstance(a, float) and isinstance(b, float)):
        return False
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


class Tally:
    """Compares one leaf on many inputs; counts the inputs outside the Python's domain."""

    def __init__(self, name: str):
        self.name, self.compared, self.outside, self.mismatches = name, 0, 0, []

    def check(self, py_fn, c_fn, *args):
        try:
            want = py_fn(*args)
        except PY_ERRORS:
            self.outside += 1
            return
        got = c_fn(*args)
        self.compared += 1
        if not same(want, got) and len(self.mismatches) < 5:
            self.mismatches.append((args, want, got))

    def done(self, min_compared: int):
        assert not self.mismatches, f"{self.name}: C++ != Python on {self.mismatches}"
        assert self.compared >= min_compared, (self.name, self.compared, self.outside)
        return self.compared


# --- inputs -----------------------------------------------------------------------------------

SPECIAL = [0.0, -0.0, 1.0, -1.0, 0.5, -0.5, 1e-300, -1e-300, 5e-324, -5e-324, 1e300, -1e300,
           2.2250738585072014e-308, math.pi, -math.pi, 0.5 * math.pi, -0.5 * math.pi,
           2 * math.pi, 1e-9, -1e-9, 1e-12, 1e15, 2.0**53, -(2.0**53)]


def rnd_float(rng: random.Random, scale: float = 1.0) -> float:
    """Typical, log-uniform (tiny .. huge) or special values."""
    u = rng.random()
    if u < 0.5:
        return rng.uniform(-scale, scale)
    if u < 0.8:
        return rng.choice((-1.0, 1.0)) * 10.0 ** rng.uniform(-320, 300)
    if u < 0.9:
        return rng.choice(SPECIAL)
    return float(rng.randint(-20, 20)) * rng.choice((0.25, 0.5, 1.0))


def pi_tie(rng: random.Random) -> float:
    """An angle a with a / math.pi exactly k + 0.5: round() meets a tie (half to even)."""
    k = rng.randint(-200, 200)
    target = k + 0.5
    a = target * math.pi
    for _ in range(64):
        q = a / math.pi
        if q == target:
            return a
        a = math.nextafter(a, math.inf if q < target else -math.inf)
    return target * math.pi


def angle(rng: random.Random) -> float:
    u = rng.random()
    if u < 0.1:
        return pi_tie(rng)
    if u < 0.7:
        return rng.uniform(-math.pi, math.pi)
    if u < 0.9:
        return rng.uniform(-50.0, 50.0)
    return rnd_float(rng, 10.0)


def point(rng: random.Random, scale: float = 1.0) -> tuple[float, float]:
    return (rnd_float(rng, scale), rnd_float(rng, scale)) if rng.random() < 0.3 else (
        rng.uniform(-scale, scale), rng.uniform(-scale, scale))


def vec3(rng: random.Random, scale: float = 1.0) -> tuple[float, float, float]:
    if rng.random() < 0.3:
        return (rnd_float(rng, scale), rnd_float(rng, scale), rnd_float(rng, scale))
    v = [rng.uniform(-scale, scale) for _ in range(3)]
    for k in range(3):
        if rng.random() < 0.15:
            v[k] = rng.choice((0.0, -0.0))
    return tuple(v)


def robot(rng: random.Random):
    """A random N >= 3 wheel layout (the leaves read only these three fields)."""
    n = rng.randint(3, 12)
    hips = tuple((rng.uniform(-1, 1), rng.uniform(-1, 1)) for _ in range(n))
    return SimpleNamespace(hip_positions=hips, steer_offset=rng.choice((0.0, rng.uniform(0, 0.1))),
                           wheel_radius=rng.uniform(0.03, 0.3))


def halfplanes(rng: random.Random, target: tuple[float, float]) -> list[tuple[float, float, float]]:
    """Wedges as the controller builds them (narrow, around one ICR ``target``, some flipped or
    missing it), or random unit-normal lines with duplicates, antiparallel pairs and concurrent
    triples."""
    hps: list[tuple[float, float, float]] = []
    if rng.random() < 0.6:
        spread = rng.choice((0.9, 1.5, 3.0))
        for _ in range(rng.randint(1, 8)):
            hip = (rng.uniform(-1, 1), rng.uniform(-1, 1))
            beta = math.atan2(target[1] - hip[1], target[0] - hip[0]) - 0.5 * math.pi
            width = 10.0 ** rng.uniform(-6, -0.5)
            off = rng.uniform(-spread, spread) * width
            side = 1.0 if rng.random() < 0.9 else -1.0
            hps.extend(wedges.wedge_halfplanes(hip, beta + off - width, beta + off + width, side))
    else:
        for _ in range(rng.randint(1, 12)):
            t = rng.uniform(-math.pi, math.pi)
            hps.append((math.cos(t), math.sin(t), rng.uniform(-1, 1)))
        for _ in range(rng.randint(0, 3)):
            ax, ay, b = rng.choice(hps)
            kind = rng.random()
            if kind < 0.3:
                hps.append((ax, ay, b))
            elif kind < 0.7:
                hps.append((-ax, -ay, rng.uniform(-1, 1)))
            else:  # a third line through a vertex of two others
                bx, by, c = rng.choice(hps)
                det = ax * by - ay * bx
                if abs(det) > 1e-9:
                    vx, vy = (b * by - ay * c) / det, (ax * c - b * bx) / det
                    t = rng.uniform(-math.pi, math.pi)
                    hps.append((math.cos(t), math.sin(t), math.cos(t) * vx + math.sin(t) * vy))
    rng.shuffle(hps)
    return hps


# --- pymath: CPython's own float functions ----------------------------------------------------


@needs_test_bindings
def test_cpython_float_semantics():
    rng = random.Random(1)
    pm = _core_testing.pymath
    t = {name: Tally(name) for name in ("hypot", "remainder", "atan2", "square", "round", "fmod",
                                        "max", "min")}
    for _ in range(40000):
        x, y = rnd_float(rng, 10.0), rnd_float(rng, 10.0)
        if rng.random() < 0.05:
            x = rng.choice((math.inf, -math.inf, math.nan))
        t["hypot"].check(math.hypot, pm.hypot, x, y)
        t["remainder"].check(math.remainder, pm.remainder, x, y)
        t["atan2"].check(math.atan2, pm.atan2, x, y)
        t["square"].check(lambda v: v**2, pm.square, x)
        t["round"].check(lambda v: float(round(v)), pm.round, x)
        t["fmod"].check(math.fmod, pm.fmod, x, y)
        t["max"].check(max, pm.max, x, y)
        t["min"].check(min, pm.min, x, y)
    t["pow"] = Tally("pow")  # x ** y for x >= 0 (no complex results) and any y
    for _ in range(20000):
        x = abs(rnd_float(rng, 10.0)) if rng.random() < 0.9 else rng.choice((0.0, 1.0, math.inf))
        y = rng.choice((1.0 / 3.0, 0.5, 2.0, 3.0, -1.0, rnd_float(rng, 5.0), math.inf, math.nan))
        t["pow"].check(lambda a, b: a**b, pm.pow, x, y)
    t["sum"] = Tally("sum")
    for _ in range(5000):
        values = [rnd_float(rng, 10.0) for _ in range(rng.randint(1, 12))]
        t["sum"].check(sum, pm.sum, values)
    for _ in range(5000):
        tie = float(rng.randint(-10**6, 10**6)) + 0.5
        t["round"].check(lambda v: float(round(v)), pm.round, tie)
        a = float(rng.randint(1, 100)) * 0.5
        t["remainder"].check(math.remainder, pm.remainder, a, 1.0)  # ties of the remainder
    for name, tally in t.items():
        tally.done({"sum": 5000, "pow": 15000}.get(name, 30000))


# --- geometry ---------------------------------------------------------------------------------


@needs_test_bindings
def test_geometry_leaves():
    rng = random.Random(2)
    tw, tr = Tally("wrap_to_pi"), Tally("reduce_mod_pi")
    tp, tt = Tally("pi_turns"), Tally("reduce_mod_pi(turns)")
    for _ in range(20000):
        a = angle(rng) if rng.random() < 0.8 else rng.choice((-1, 1)) * rng.uniform(1e6, 1e15)
        tw.check(geometry.wrap_to_pi, _core_testing.geometry.wrap_to_pi, a)
        tr.check(geometry.reduce_mod_pi, _core_testing.geometry.reduce_mod_pi, a)
        tp.check(geometry.pi_turns, _core_testing.geometry.pi_turns, a)
        k = rng.randint(-5, 5)
        tt.check(geometry.reduce_mod_pi, _core_testing.geometry.reduce_mod_pi, a, k)
    ties = Tally("reduce_mod_pi ties")
    for _ in range(2000):
        a = pi_tie(rng)
        ties.check(geometry.reduce_mod_pi, _core_testing.geometry.reduce_mod_pi, a)
    tw.done(19000), tr.done(19000), tp.done(19000), tt.done(19000), ties.done(2000)


# --- kinematics -------------------------------------------------------------------------------


@needs_test_bindings
def test_kinematics_leaves():
    rng = random.Random(3)
    ck = _core_testing.kinematics
    names = ("f_row", "g_row", "damped_least_squares", "_solve_spd3", "project_to_null_space",
             "drive_rates", "odometry")
    t = {n: Tally(n) for n in names}
    for _ in range(3000):
        m = robot(rng)
        n = len(m.hip_positions)
        beta = [angle(rng) for _ in range(n)]
        rates = [rnd_float(rng, 2.0) for _ in range(n)]
        drive = [rnd_float(rng, 30.0) for _ in range(n)]
        twist = vec3(rng)
        damping = rng.choice((1e-3, 1e-6, rng.uniform(1e-4, 1.0)))
        i = rng.randrange(n)
        hip = m.hip_positions[i]
        t["f_row"].check(kinematics.f_row, ck.f_row, hip, m.steer_offset, beta[i])
        t["g_row"].check(kinematics.g_row, ck.g_row, hip, beta[i])
        try:
            rows = [kinematics.g_row(h, b) for h, b in zip(m.hip_positions, beta)]
        except PY_ERRORS:
            continue
        rhs = [rnd_float(rng) for _ in range(n)]
        t["damped_least_squares"].check(kinematics.damped_least_squares, ck.damped_least_squares,
                                        rows, rhs, damping)
        spd = [rng.uniform(0, 2) for _ in range(6)] + [rnd_float(rng) for _ in range(3)]
        t["_solve_spd3"].check(kinematics._solve_spd3, ck._solve_spd3, tuple(spd[:6]),
                               tuple(spd[6:]), damping**2)
        t["project_to_null_space"].check(kinematics.project_to_null_space,
                                         ck.project_to_null_space, rows, twist, damping)
        t["drive_rates"].check(
            lambda *a: kinematics.drive_rates(m, *a), 
            lambda *a: tuple(ck.drive_rates(m.hip_positions, m.steer_offset, m.wheel_radius, *a)),
            beta, rates, twist)
        t["odometry"].check(
            lambda *a: kinematics.odometry(m, *a),
            lambda *a: ck.odometry(m.hip_positions, m.steer_offset, m.wheel_radius, *a),
            beta, rates, drive, damping)
    for tally in t.values():
        tally.done(2500)


# --- icr --------------------------------------------------------------------------------------


@needs_test_bindings
def test_icr_leaves():
    rng = random.Random(4)
    ci = _core_testing.icr
    names = ("desired_icr", "desired_icr_rate", "axle_intersection", "current_icr",
             "side_of_axle", "singularity_push", "steer_angle_to_icr")
    t = {n: Tally(n) for n in names}
    for _ in range(6000):
        twist, acc = vec3(rng), vec3(rng, 5.0)
        sat = rng.choice(("component", "norm"))
        r_inf, eps = rng.choice((10.0, rng.uniform(0.5, 100.0))), rng.choice((1e-9, 1e-3))
        t["desired_icr"].check(icr.desired_icr, ci.desired_icr, twist, r_inf, eps, sat)
        t["desired_icr_rate"].check(icr.desired_icr_rate, ci.desired_icr_rate, twist, acc,
                                    r_inf, eps, sat)
        hi, hj, p = point(rng), point(rng), point(rng, 3.0)
        bi, bj = angle(rng), angle(rng)
        if rng.random() < 0.2:
            bj = bi + rng.choice((0.0, math.pi, 1e-12))  # parallel or nearly
        t["axle_intersection"].check(icr.axle_intersection, ci.axle_intersection, hi, bi, hj, bj)
        m = robot(rng)
        betas = [angle(rng) for _ in m.hip_positions]
        if rng.random() < 0.3:  # nearly parallel wheels: the R_inf fallback of eq. (9)
            b0 = betas[0]
            betas = [b0 + rng.uniform(-1e-3, 1e-3) + rng.choice((0.0, math.pi)) for _ in betas]
        thr = rng.choice((0.005, rng.uniform(1e-4, 1.5)))
        t["current_icr"].check(icr.current_icr, ci.current_icr, m.hip_positions, betas, thr, r_inf)
        t["side_of_axle"].check(icr.side_of_axle, ci.side_of_axle, hi, bi, p)
        t["singularity_push"].check(icr.singularity_push, ci.singularity_push, p, hi, bi,
                                    rng.choice((0.015, rng.uniform(0.0, 0.2))))
        q = p if rng.random() > 0.1 else (hi[0] + rng.choice((0.0, 1e-9, -1e-9, 2e-9)),
                                          hi[1] + rng.choice((0.0, -0.0, 1e-9, 1e-10)))
        t["steer_angle_to_icr"].check(icr.steer_angle_to_icr, ci.steer_angle_to_icr, hi, q)
    for tally in t.values():
        tally.done(5000)


# --- projective -------------------------------------------------------------------------------


def sphere(rng: random.Random) -> tuple[float, float, float]:
    """A unit vector: random, on the great circle at infinity (s_w = 0 or nearly), the origin,
    or the sphere point of a planar point near or far."""
    u = rng.random()
    if u < 0.4:
        v = (rng.gauss(0, 1), rng.gauss(0, 1), rng.gauss(0, 1))
    elif u < 0.6:
        t = rng.uniform(-math.pi, math.pi)
        v = (math.cos(t), math.sin(t), rng.choice((0.0, -0.0, 1e-17, -1e-12, 1e-300)))
    elif u < 0.7:
        v = rng.choice(((0.0, 0.0, 1.0), (0.0, 0.0, -1.0), (1.0, 0.0, 0.0), (0.0, -1.0, 0.0)))
    else:
        p = point(rng, rng.choice((1.0, 1e3, 1e12)))
        v = (p[0], p[1], rng.choice((1.0, 0.7, -0.7)))
    return projective.normalized(*v) or projective.ORIGIN


def axle_angles(rng: random.Random, hips) -> list[float]:
    """Steer angles: random, concurrent at a point (exactly or nearly), parallel (a
    translation), or all on one line."""
    u = rng.random()
    if u < 0.3:
        return [angle(rng) for _ in hips]
    if u < 0.6:
        p = point(rng, rng.choice((0.5, 3.0, 1e4)))
        noise = rng.choice((0.0, 1e-12, 1e-6))
        return [math.atan2(p[1] - h[1], p[0] - h[0]) - 0.5 * math.pi
                + rng.choice((0.0, math.pi)) + rng.uniform(-noise, noise) for h in hips]
    if u < 0.9:
        b = angle(rng)
        noise = rng.choice((0.0, 1e-12, 1e-6))
        return [b + rng.choice((0.0, math.pi, -math.pi)) + rng.uniform(-noise, noise) for _ in hips]
    return [0.0] * len(hips)  # every axle line along y through its hip (parallel)


@needs_test_bindings
def test_projective_leaves():
    rng = random.Random(8)
    cp, pj = _core_testing.projective, projective
    names = ("sphere_length", "normalized", "from_planar", "to_planar", "reported", "desired_icr",
             "desired_icr_rate", "axle_normal", "current_icr", "arc_toward", "steer_sensitivity",
             "stopping_rate", "braking_arc_rate", "grip_arc_rate", "arc_rate", "icr_velocity_step",
             "side_of_axle", "steer_angle_to_icr", "steer_angles_to_icr", "chart_at",
             "chart_coords", "chart_point", "_chart_halfplane", "wedge_halfplanes")
    t = {n: Tally(n) for n in names}
    for name in ("ORIGIN", "ARC_STEP_MAX", "REPORT_RADIUS", "AT_INFINITY_TOL", "ICR_AT_HIP_TOL",
                 "ARC_PLAN"):
        assert same(getattr(cp, name), getattr(pj, name)), name
    for _ in range(4000):
        m = robot(rng)
        hips = m.hip_positions
        t["sphere_length"].check(pj.sphere_length, cp.sphere_length, hips)
        length = pj.sphere_length(hips)
        x, y, w = rnd_float(rng, 3.0), rnd_float(rng, 3.0), rnd_float(rng, 3.0)
        t["normalized"].check(pj.normalized, cp.normalized, x, y, w)
        p = point(rng, rng.choice((1.0, 1e9, 1e300)))
        t["from_planar"].check(pj.from_planar, cp.from_planar, p, length)
        s, c = sphere(rng), sphere(rng)
        t["to_planar"].check(pj.to_planar, cp.to_planar, s, length)
        t["reported"].check(pj.reported, cp.reported, s, length)
        twist, acc = vec3(rng), vec3(rng, 5.0)
        if rng.random() < 0.1:
            twist = (rng.choice((0.0, -0.0)), rng.choice((0.0, -0.0)), rng.choice((0.0, -0.0)))
        t["desired_icr"].check(pj.desired_icr, cp.desired_icr, twist, length, c)
        want = pj.desired_icr(twist, length, c)
        t["desired_icr_rate"].check(pj.desired_icr_rate, cp.desired_icr_rate, twist, acc, length,
                                    want)
        i = rng.randrange(len(hips))
        beta = angle(rng)
        t["axle_normal"].check(pj.axle_normal, cp.axle_normal, hips[i], beta, length)
        betas = axle_angles(rng, hips)
        t["current_icr"].check(pj.current_icr, cp.current_icr, hips, betas, length)
        cur = pj.current_icr(hips, betas, length)
        t["arc_toward"].check(pj.arc_toward, cp.arc_toward, cur, s)
        tangent, arc = pj.arc_toward(cur, s)
        t["steer_sensitivity"].check(pj.steer_sensitivity, cp.steer_sensitivity, hips[i], cur,
                                     tangent, length)
        amax = rng.choice((25.0, rng.uniform(0.1, 100.0)))
        jmax = rng.choice((math.inf, 1000.0, rng.uniform(1.0, 1e4)))
        t["stopping_rate"].check(pj.stopping_rate, cp.stopping_rate,
                                 rng.choice((arc, 0.0, rng.uniform(0, 2.0))), amax, jmax)
        t["braking_arc_rate"].check(pj.braking_arc_rate, cp.braking_arc_rate, hips, cur, tangent,
                                    arc, amax, jmax, length)
        drives = [rng.choice((rng.uniform(-60, 60), 0.0, -0.0)) for _ in hips]
        t["grip_arc_rate"].check(pj.grip_arc_rate, cp.grip_arc_rate, hips, cur, tangent, drives,
                                 rng.uniform(0.02, 0.2), rng.uniform(0.5, 20.0), length)
        rates = [rng.choice((rng.uniform(-2, 2), 0.0, -0.0)) for _ in hips]
        kw = dict(joint=swmr.core.types.SteerJoint(rng.uniform(0.5, 5.0), amax, jmax,
                                                   rng.choice((0.025, 0.002, 0.001))),
                  plan=pj.ArcPlan(rng.choice((20.0, 3.7)), length,
                                  rng.sample(range(len(hips)), rng.randint(0, 2))))
        near = s if rng.random() < 0.5 else pj.chart_point(pj.chart_at(cur), (
            rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)))  # within ARC_PLAN: the plan
        tan2, arc2 = pj.arc_toward(cur, near)
        t["arc_rate"].check(lambda *a: pj.arc_rate(*a, **kw), lambda *a: cp.arc_rate(*a, **kw),
                            hips, cur, tan2, arc2, rates)
        rate = tuple(rnd_float(rng, 2.0) if rng.random() < 0.2 else rng.uniform(-2, 2)
                     for _ in range(3))
        t["icr_velocity_step"].check(
            pj.icr_velocity_step, cp.icr_velocity_step, cur, s, rate,
            pj.ArcSpeed(rng.uniform(0, 20), rng.choice((math.inf, 0.0, rng.uniform(0, 50)))),
            rng.choice((0.025, 0.002)), rng.choice((30.0, 1e9)), length)
        t["side_of_axle"].check(pj.side_of_axle, cp.side_of_axle, hips[i], beta, s, length)
        on_hip = s if rng.random() < 0.8 else pj.from_planar(
            (hips[i][0] + rng.choice((0.0, 1e-10, 1e-9, 2e-9)), hips[i][1]), length)
        t["steer_angle_to_icr"].check(pj.steer_angle_to_icr, cp.steer_angle_to_icr, hips[i],
                                      on_hip, length)
        t["steer_angles_to_icr"].check(pj.steer_angles_to_icr, cp.steer_angles_to_icr, hips,
                                       on_hip, length)
        t["chart_at"].check(pj.chart_at, cp.chart_at, cur)
        chart = pj.chart_at(cur)
        front = s if pj._dot(s, cur) > 0.0 else (-s[0], -s[1], -s[2])
        t["chart_coords"].check(pj.chart_coords, cp.chart_coords, chart, front)
        t["chart_point"].check(pj.chart_point, cp.chart_point, chart, point(rng, 3.0))
        sgn = rng.choice((1.0, -1.0))
        mm = pj.axle_normal(hips[i], beta, length) if rng.random() < 0.9 else (0.0, 0.0, 1.0)
        ch = chart if rng.random() < 0.9 else pj.chart_at(pj.ORIGIN)  # m = centre: at infinity
        t["_chart_halfplane"].check(pj._chart_halfplane, cp._chart_halfplane, ch, mm, sgn)
        lo = angle(rng)
        t["wedge_halfplanes"].check(pj.wedge_halfplanes, cp.wedge_halfplanes, chart, hips[i], lo,
                                    lo + rng.choice((0.0, rng.uniform(0, 3))), sgn, length)
    for tally in t.values():
        tally.done(3000)


# --- qp ---------------------------------------------------------------------------------------


@needs_test_bindings
def test_qp_leaves():
    rng = random.Random(5)
    cq = _core_testing.qp
    names = ("wedge_halfplanes", "project_onto_polygon", "_empties", "_nearest_feasible_vertex",
             "least_violation_point", "_midline_candidate")
    t = {n: Tally(n) for n in names}
    outcomes = {"inside": 0, "projected": 0, "empty": 0}
    for _ in range(4000):
        hip, side = point(rng), rng.choice((1.0, -1.0))
        lo = angle(rng)
        t["wedge_halfplanes"].check(wedges.wedge_halfplanes, _core_testing.wedges.wedge_halfplanes, hip, lo,
                                    lo + rng.uniform(0, 3), side)
        target = point(rng, 3.0) if rng.random() < 0.2 else (rng.uniform(-3, 3), rng.uniform(-3, 3))
        hps = halfplanes(rng, target)
        p = point(rng, 3.0)
        if rng.random() < 0.5:  # ICR_ref near the wedges' common ICR
            k = 10.0 ** rng.uniform(-5, 0)
            p = (target[0] + k * rng.uniform(-1, 1), target[1] + k * rng.uniform(-1, 1))
        tol = rng.choice((qp.FEASIBILITY_TOL, 0.0, 1e-6))
        t["project_onto_polygon"].check(qp.project_onto_polygon, cq.project_onto_polygon, p, hps,
                                        tol)
        try:
            res = qp.project_onto_polygon(p, hps, tol)
        except PY_ERRORS:  # (v - p) ** 2 overflows for |p| ~ 1e155 and more
            res = math.nan
        if res is not math.nan:
            outcomes["empty" if res is None else "inside" if res == p else "projected"] += 1
        t["_nearest_feasible_vertex"].check(qp._nearest_feasible_vertex,
                                            cq._nearest_feasible_vertex, p, hps, tol)
        t["least_violation_point"].check(qp.least_violation_point, cq.least_violation_point, p,
                                         hps)
        m = len(hps)
        i = rng.randrange(m)
        lines = [rng.randrange(-1, m) for _ in range(rng.randint(1, 2))]
        ax, ay, b = hps[i]
        r = ax * p[0] + ay * p[1] - b
        t["_empties"].check(qp._empties, cq._empties, hps, lines, i, (ax, ay),
                            (p[0] - r * ax, p[1] - r * ay), tol)
        if m >= 2:
            j = rng.randrange(m)
            if j != i:
                hps2 = list(hps)
                hps2[j] = (-ax, -ay, rng.uniform(-1, 1))  # an antiparallel pair (i, j)
                t["_midline_candidate"].check(qp._midline_candidate, cq._midline_candidate, p,
                                              hps2, i, j)
    for tally in t.values():
        tally.done(1500)
    assert min(outcomes.values()) > 100, outcomes  # inside, projected and empty all exercised


# --- limits -----------------------------------------------------------------------------------


def _limit_args(rng: random.Random):
    vmax = rng.choice((2.0, rng.uniform(0.1, 10.0)))
    amax = rng.choice((25.0, rng.uniform(1.0, 100.0)))
    jmax = rng.choice((math.inf, 500.0, rng.uniform(10.0, 5000.0)))
    dt = rng.choice((0.025, 0.002, rng.uniform(1e-4, 0.1)))
    prev = rng.choice((rng.uniform(-1.2 * vmax, 1.2 * vmax), vmax, -vmax, 0.0, -0.0))
    acc = rng.choice((rng.uniform(-amax, amax), amax, -amax, 0.0))
    return vmax, amax, jmax, dt, prev, acc


@needs_test_bindings
def test_limits_leaves():
    rng = random.Random(6)
    cl = _core_testing.limits
    names = ("eq12_rate_interval", "_rise_after", "jerk_rate_interval", "braking_travel",
             "range_rate_interval", "braking_rate_of", "drive_scale", "_bisect_last")

    def braking_rate_of(angle, prev, acc, vmax, amax, dt, jmax, amin_, amax_, plan):
        return limits.braking_rate(limits.steer_limits_of(vmax, amax, dt, jerk_max=jmax, angle_min=amin_,
                                                          angle_max=amax_, plan_jerk=plan), angle, prev, acc)

    t = {n: Tally(n) for n in names}
    for _ in range(3000):
        vmax, amax, jmax, dt, prev, acc = _limit_args(rng)
        t["eq12_rate_interval"].check(limits.eq12_rate_interval, cl.eq12_rate_interval,
                                      rnd_float(rng, 3.0) if rng.random() < 0.3 else prev,
                                      vmax, amax, dt)
        a = rng.choice((rng.uniform(0, 1e3), rnd_float(rng, 100.0), 2.0**53 * rng.uniform(0.5, 4)))
        t["_rise_after"].check(limits._rise_after, cl._rise_after, a,
                               rng.choice((rng.uniform(1e-3, 50.0), 1.0, a / 3.0)))
        t["jerk_rate_interval"].check(limits.jerk_rate_interval, cl.jerk_rate_interval, prev, acc,
                                      vmax, amax, jmax if math.isfinite(jmax) else 1e4, dt)
        t["braking_travel"].check(limits.braking_travel, cl.braking_travel,
                                  rng.uniform(-0.5, vmax), acc, amax, jmax, dt)
        lo, hi = limits.eq12_rate_interval(prev, vmax, amax, dt)
        beta = rng.uniform(-3.0, 3.0)
        amin_, amax_ = rng.choice(((-math.inf, math.inf), (-math.pi, math.pi),
                                   (beta - rng.uniform(0, 0.05), beta + rng.uniform(0, 0.05))))
        t["range_rate_interval"].check(limits.range_rate_interval, cl.range_rate_interval, beta,
                                       prev, lo, hi, (amin_, amax_),
                                       limits.SteerJoint(vmax, amax, jmax, dt))
        # A dead end: beyond a stop, near one, or a state off the jerk limit's viable set.
        beyond = rng.choice((beta, 1.6 + rng.uniform(-0.1, 1.0), -1.6 - rng.uniform(-0.1, 1.0)))
        stops = rng.choice(((-math.inf, math.inf), (-1.6, 1.6), (-math.inf, 1.6), (amin_, amax_)))
        t["braking_rate_of"].check(braking_rate_of, cl.braking_rate_of, beyond,
                                 min(max(prev, -vmax), vmax),
                                 rng.choice((acc, 3.0 * acc, rnd_float(rng, 1e3))), vmax, amax, dt,
                                 jmax, *stops, rng.choice((None, 0.1 * jmax)))
        n = rng.randint(3, 12)
        free = [rng.choice((rng.uniform(-40, 40), 0.0, -0.0)) for _ in range(n)]
        coupled = [rng.uniform(-2, 2) for _ in range(n)]
        prev_d = [rng.uniform(-30, 30) for _ in range(n)]
        t["drive_scale"].check(limits.drive_scale, cl.drive_scale, free, coupled, prev_d,
                               rng.uniform(5, 40), rng.choice((math.inf, rng.uniform(10, 500))), dt,
                               rng.random() < 0.5)
        k = rng.uniform(0.1, 10.0)
        fn = rng.choice((lambda x: k * x, lambda x: x**3, lambda x: math.floor(k * x) / k))
        b = rng.uniform(-2, 2)
        t["_bisect_last"].check(limits._bisect_last, cl._bisect_last, fn, b, b - rng.uniform(0, 3),
                                b + rng.uniform(0, 3))
    for tally in t.values():
        tally.done(2500)


# --- the whole step: the compiled core (Controller.on_backend("native")) against the Python step -

from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

import swmr  # noqa: E402
from fuzzkit import FAULTS, corrupt  # noqa: E402
from test_fuzz import commands, robots, with_every_limit  # noqa: E402

NATIVE_EXAMPLES = int(os.environ.get("SWMR_FUZZ_EXAMPLES", "150"))


def _pair(model, params):
    ref = swmr.Controller.on_backend("python", model, params)
    core = swmr.Controller.on_backend("native", model, params)
    assert core.native and not ref.native
    return ref, core


@needs_core
@settings(max_examples=NATIVE_EXAMPLES,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(data=st.data())
def test_native_step_is_the_python_step_on_fuzz_sequences(data):
    """Every fault class, paper and robust (projective and planar ICR, every model limit
    enforced, eq. 15 bounded or not), ideal and lag plants, random robots: every StepOutput and
    ControllerState identical (repr: exact floats)."""
    model = data.draw(robots())
    if data.draw(st.booleans()):
        params = swmr.ControllerParams(command_timeout=data.draw(st.sampled_from([0.05, 0.5])))
    else:
        space = data.draw(st.sampled_from(["projective", "planar"]))
        planar = dict(  # the planar options beyond the paper (no effect on the projective plane)
            icr_saturation=data.draw(st.sampled_from(["norm", "component"])),
            icr_least_squares=True, translation=data.draw(st.sampled_from(["exact", "handover"])),
        ) if space == "planar" else {}
        bound = data.draw(st.sampled_from([0.2, 0.01, math.inf]))
        anchor = data.draw(st.sampled_from(["reference", "measured"]))
        singular = data.draw(st.sampled_from(["settle", "push"]))
        params = swmr.ControllerParams.robust(
            icr_space=space, singular_mode=singular, anchor=anchor,
            twist_correction_max=bound,
            stall_time=data.draw(st.sampled_from([0.5, 0.025])) if bound < math.inf else math.inf,
            # (settings that would have no effect are refused: off with what they need)
            reference_sync_time=5.0 if anchor == "reference" else math.inf,
            odometry_reference_rates=anchor == "reference", settle_own_hip=singular == "settle",
            **planar,
        )
        model = with_every_limit(data, model)
    ref, core = _pair(model, params)
    n = model.num_wheels
    start = [data.draw(st.floats(-1, 1)) for _ in range(n)]
    ref.reset(start)
    core.reset(start)
    plant = swmr.IdealPlant() if data.draw(st.booleans()) else swmr.SteerLagPlant(0.05)
    js = prev_js = plant.reset(model, start)
    cmd = (0.1, 0.0, 0.0)
    for k in range(data.draw(st.integers(1, 60))):
        if data.draw(st.integers(0, 4)) == 0:
            cmd = data.draw(commands)
        acc = data.draw(st.sampled_from([None, (0.0, 0.0, 0.0), (0.3, -0.2, 1.0)]))
        meas = corrupt(data.draw(st.sampled_from(FAULTS)), js, prev_js, n,
                       lambda: data.draw(st.floats(-10, 10)))
        if data.draw(st.integers(0, 9)) == 0:
            meas = None  # perfect tracking: the state is the measurement
        want = repr((ref.step(cmd, acc, meas), ref.state))
        got = repr((core.step(cmd, acc, meas), core.state))
        assert got == want, f"step {k}"
        prev_js = js
        js = plant.step(ref.state.steer_rates, ref.state.drive_rates, params.dt)


@needs_core
@pytest.mark.parametrize("space", ["projective", "planar"])
def test_a_pinned_robot_stalls_alike_on_both_backends(space):
    """ControllerParams.robust(): drives measured at rest while a translation is commanded.
    Eq. (15)'s command stays within its band (twist_correction_max), TWIST_STALLED is raised
    once that lasted stall_time, and both backends agree step for step, stall_age included."""
    model = swmr.robots.mpo700()
    params = swmr.ControllerParams.robust(icr_space=space)
    ref, core = _pair(model, params)
    stalled = []
    for ctrl in (ref, core):
        ctrl.reset([0.0] * 4)
    for k in range(60):
        steps = []
        for ctrl in (ref, core):
            st = ctrl.state
            meas = swmr.JointState(st.steer_angles, st.steer_rates, (0.0,) * 4)
            steps.append((ctrl.step((0.3, 0.0, 0.0), (0.0, 0.0, 0.0), meas), ctrl.state))
        assert repr(steps[0]) == repr(steps[1]), k
        if swmr.Status.TWIST_STALLED in steps[0][0].status:
            stalled.append(k)
    assert stalled and stalled[0] * params.dt > params.stall_time
    assert ref.state.twist[0] <= 0.3 * (1.0 + params.twist_correction_max) + 1e-12
    assert ref.state.stall_age > params.stall_time


@needs_core
def test_native_backend_selection(monkeypatch):
    model = swmr.robots.mpo700()
    assert swmr.Controller(model).native  # auto takes the core when it is built
    assert not swmr.Controller.on_backend("python", model).native
    monkeypatch.setenv("SWMR_BACKEND", "python")
    assert not swmr.Controller(model).native
    assert not swmr.Controller.on_backend("native", model).native  # the variable forces Python
    monkeypatch.setenv("SWMR_BACKEND", "fast")
    with pytest.raises(swmr.ConfigError, match="SWMR_BACKEND"):
        swmr.Controller(model)
    monkeypatch.delenv("SWMR_BACKEND")
    with pytest.raises(swmr.ConfigError, match="backend"):
        swmr.Controller.on_backend("c++", model)


@needs_core
def test_native_state_round_trips_and_can_be_set():
    model = swmr.robots.mpo700()
    ref, core = _pair(model, swmr.ControllerParams.robust())
    for ctrl in (ref, core):
        ctrl.reset([0.1, -0.2, 0.3, 0.0])
        for _ in range(5):
            ctrl.step((0.3, 0.1, 0.5), (0.0, 0.0, 0.0))
    assert repr(core.state) == repr(ref.state)
    # A state set from outside (e.g. restored) continues identically on both.
    restored = ref.state
    ref2, core2 = _pair(model, swmr.ControllerParams.robust())
    ref2.state, core2.state = restored, restored
    for ctrl in (ref, ref2, core2):
        ctrl.step((-0.2, 0.0, 1.0), None)
    assert repr(core2.state) == repr(ref2.state) == repr(ref.state)
    with pytest.raises(ValueError, match="steer_angles"):
        core2.state = swmr.ControllerState(steer_angles=(0.0,) * 3, steer_rates=(0.0,) * 3)


@needs_core
def test_native_controller_copies_and_pickles_with_its_state():
    import copy
    import pickle

    ctrl = swmr.Controller(swmr.robots.mpo700(), swmr.ControllerParams.robust())
    ctrl.reset([0.1, 0.0, -0.1, 0.2])
    ctrl.step((0.2, 0.1, 0.4), None)
    for twin in (copy.deepcopy(ctrl), pickle.loads(pickle.dumps(ctrl))):
        assert twin.native and repr(twin.state) == repr(ctrl.state)
        assert repr(twin.step((0.0, 0.3, -0.5), None)) == repr(copy.deepcopy(ctrl).step((0.0, 0.3, -0.5), None))


# --- every stage of the step, on the inputs real steps give it --------------------------------


def _normal(v):
    """A stage's result in comparable form: NamedTuples as tuples, Status as its bits."""
    if isinstance(v, swmr.Status):
        return v.value
    if isinstance(v, dict):
        return sorted(v.items())
    if isinstance(v, tuple | list):
        return [_normal(x) for x in v]
    return v


def _stage_calls(per_stage: int = 400):
    """{stage: (its Python function, [(args, kwargs)])} recorded from Python steps: the
    benchmark and stress runs on three robots, paper, robust (the projective ICR) and planar
    robust (with and without the translation hand-over), every model limit enforced in the
    robust ones, ideal and lag plants, and fuzz sequences with faulty measurements; a uniform
    sample of ``per_stage`` calls each. A stage is named as the controller calls it, those of
    :mod:`swmr.core.projective` as ``projective.<name>``. The arguments are tuples and floats the
    stages do not mutate, so they can be replayed."""
    import dataclasses

    from swmr.core import braking, guards
    from swmr.core import controller as ctl
    from conftest import ROBOTS
    from fuzzkit import corrupt

    modules = {"hips_by_distance": ctl, "icr_reference": ctl, "steer_rate_bounds": ctl,
               "unwinding_targets": ctl, "next_icr": ctl, "steer_rates_toward": ctl,
               "clamp_steer_rates": ctl, "twist_init": ctl, "wheel_rows": ctl,
               "drive_rates_from_rows": ctl, "limit_drive_rates": ctl, "check_command": ctl,
               "is_exact_translation": ctl, "overflowed": ctl, "settle_target": icr,
               "icr_velocity_step": icr, "reachable_rates": wedges,
               "saturation_scale": guards, "least_squares_icr": ctl, "is_pure_translation": ctl,
               "wheels_nearly_parallel": ctl, "angles_toward": ctl,
               "translation_projection_angles": ctl, "approach_rate": limits,
               "stop_distance": braking, "jerk_rate_interval": limits,
               "zone_reference": ctl, "rates_toward_angles": ctl, "unwinding_from_angles": ctl,
               "nearest_angles": ctl, "bound_twist_correction": ctl, "sphere_length": ctl,
               "next_icr_projective": ctl, "qp_ladder": wedges}
    for name in ("normalized", "from_planar", "to_planar", "reported",
                 "desired_icr", "desired_icr_rate", "axle_normal", "current_icr", "arc_toward",
                 "steer_sensitivity", "stopping_rate", "braking_arc_rate", "arc_rate",
                 "icr_velocity_step", "side_of_axle", "steer_angle_to_icr",
                 "steer_angles_to_icr", "chart_at", "chart_coords", "chart_point",
                 "_chart_halfplane", "wedge_halfplanes"):
        modules[f"projective.{name}"] = projective
    calls: dict[str, list] = {name: [] for name in modules}
    seen: dict[str, int] = {name: 0 for name in modules}
    attr = {name: name.rpartition(".")[2] for name in modules}
    originals = {name: getattr(mod, attr[name]) for name, mod in modules.items()}

    pick = random.Random(0)

    def recorder(name, fn):
        def wrapped(*args, **kwargs):  # a uniform sample of every call (reservoir sampling)
            seen[name] += 1
            if len(calls[name]) < per_stage:
                calls[name].append((args, dict(kwargs)))
            else:
                j = pick.randrange(seen[name])
                if j < per_stage:
                    calls[name][j] = (args, dict(kwargs))
            return fn(*args, **kwargs)
        return wrapped

    planar = dict(icr_space="planar", icr_saturation="norm", translation="handover",
                  icr_least_squares=True)
    configs = (None, {}, planar, dict(planar, translation="exact"))
    for name, mod in modules.items():
        setattr(mod, attr[name], recorder(name, originals[name]))
    try:
        for robot in sorted(ROBOTS):
            for config in configs:
                model = ROBOTS[robot]()
                params = (swmr.ControllerParams() if config is None else
                          swmr.ControllerParams.robust(**config))
                if config is not None:
                    model = dataclasses.replace(model, drive_rate_max=12.0, drive_accel_max=40.0,
                                                steer_jerk_max=40.0 * model.steer_accel_max,
                                                steer_angle_min=-math.pi, steer_angle_max=math.pi)
                for traj in (swmr.BenchmarkTrajectory(model),
                             swmr.RandomCommands(model, duration=400 * params.dt, seed=1)):
                    for plant in ("ideal", "lag"):
                        swmr.simulate(model, traj, params=params, plant=plant,
                                      controller=swmr.Controller.on_backend("python", model, params))
                ctrl = swmr.Controller.on_backend("python", model, params)
                ctrl.reset()
                rng = random.Random(7)
                n = model.num_wheels
                js = prev = swmr.JointState([0.0] * n)
                for k in range(300):
                    cmd = rng.choice([(0.3, 0.1, 0.8), (1e12, 0.0, 1.0), None, (0.0, 0.0, 0.0),
                                      (math.nan, 0.0, 0.0), (0.2, 0.0, 0.0)])
                    meas = corrupt(rng.choice(FAULTS), js, prev, n, lambda: rng.uniform(-5, 5))
                    out = ctrl.step(cmd, None, meas)
                    prev, js = js, swmr.JointState(out.steer_angles, out.steer_rates,
                                                   out.drive_rates)
    finally:
        for name, mod in modules.items():
            setattr(mod, attr[name], originals[name])
    return {name: (originals[name], calls[name]) for name in modules}


def _cpp_stage(name, py_fn):
    """The C++ function of the stage recorded as ``name``: the step's stages are in
    ``_core_testing.stages``, the others (``projective.<name>``, the leaves) in the
    ``_core_testing`` module named as the Python function's module. It takes the Python
    function's arguments, in its order and by its names."""
    core = _core_testing
    stage = None if name.startswith("projective.") else getattr(core.stages, name, None)
    return stage or getattr(getattr(core, py_fn.__module__.rpartition(".")[2]), py_fn.__name__)


@needs_test_bindings
def test_every_stage_matches_its_python_function():
    compared = {}
    for name, (py_fn, recorded) in _stage_calls().items():
        cpp_fn = _cpp_stage(name, py_fn)
        signature = inspect.signature(py_fn)
        for args, kw in recorded:
            want = _normal(py_fn(*args, **kw))
            got = _normal(cpp_fn(*args, **kw))
            assert same(want, got), (name, args, kw, want, got)
            if cpp_fn is getattr(_core_testing.stages, name, None):  # every argument by its name
                by_name = signature.bind(*args, **kw).arguments
                assert same(want, _normal(cpp_fn(**by_name))), (name, by_name)
        compared[name] = len(recorded)
    # Every stage was reached, the rare ones too (robust limits, faults, the settling rule).
    assert min(compared.values()) >= 20, {k: v for k, v in compared.items() if v < 20}


@needs_core
def test_native_is_the_python_step_on_the_regression_runs(monkeypatch):
    """tools/regression.py's 24 runs (benchmark and 2,000-step stress; MPO-700, 3- and 6-wheel
    robots; paper and robust; ideal and lag plants), both backends live: every step's
    (StepOutput, ControllerState) identical."""
    import pathlib
    import sys

    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tools"))
    import regression

    inner = swmr.Controller.step
    compared = 0
    for name, run in regression.runs(quick=True):
        if name.endswith("-2ms") or name.startswith("fuzz"):
            continue  # the 2 ms runs and the fuzz sequences: tools/regression.py, Hypothesis above
        lines = {}
        for backend in ("python", "native"):
            rec: list[str] = []

            def step(self, *args, _rec=rec, **kwargs):
                out = inner(self, *args, **kwargs)
                _rec.append(repr((out, self.state)))
                return out

            monkeypatch.setenv("SWMR_BACKEND", backend)
            monkeypatch.setattr(swmr.Controller, "step", step)
            run()
            lines[backend] = rec
        first = next((k for k, (a, b) in enumerate(zip(*lines.values())) if a != b), None)
        assert first is None and len(lines["python"]) == len(lines["native"]), (name, first)
        compared += len(lines["python"])
    assert compared == 12 * (1200 + 2000)


@needs_core
def test_the_core_implements_every_field_of_the_model_and_the_parameters():
    """A field added to RobotModel or ControllerParams must be ported to the C++ step (and
    listed in the generated cpp/include/swmr/param_ranges.hpp, a RobotModel field in
    cpp/python/controller_bindings.cpp): until then the core refuses it."""
    from swmr.core import native

    model, params = swmr.robots.mpo700(), swmr.ControllerParams.robust()
    assert native.unimplemented_fields(model, params) == []
    assert set(native.load().CONTROLLER_PARAMS_FIELDS) == set(swmr.ControllerParams.__dataclass_fields__)


@needs_core
def test_the_cpp_presets_are_the_python_presets():
    """swmr::ControllerParams{} and ControllerParams::robust() of the C++ API hold the values of
    ControllerParams() and ControllerParams.robust(), field by field (every field)."""
    import dataclasses

    for cpp, py in ((_core.PAPER_PARAMS, swmr.ControllerParams()),
                    (_core.ROBUST_PARAMS, swmr.ControllerParams.robust())):
        want = {f.name: getattr(py, f.name) for f in dataclasses.fields(py)}
        want["limits"] = [lim.to_dict() for lim in py.limits]  # the C++ limits as plain data
        assert set(cpp) == set(want)
        for name, value in want.items():
            assert same(cpp[name], value) or cpp[name] == value, (name, cpp[name], value)


@needs_core
def test_a_field_the_core_lacks_is_refused_not_ignored():
    import dataclasses

    @dataclasses.dataclass(frozen=True, slots=True, kw_only=True)
    class Newer(swmr.ControllerParams):
        future_option: bool = False  # a field added to the Python after the core was built

    model = swmr.robots.mpo700()
    assert not swmr.Controller(model, Newer()).native  # auto: the Python reference
    with pytest.raises(swmr.SwmrError, match="Newer.future_option"):
        swmr.Controller.on_backend("native", model, Newer())


def test_the_core_status_bits_are_the_python_status_flags():
    """cpp/include/swmr/status.hpp lists every swmr.Status flag with its bit, in order."""
    import pathlib
    import re

    header = pathlib.Path(__file__).resolve().parents[1] / "cpp" / "include" / "swmr" / "status.hpp"
    bits = dict(re.findall(r"inline constexpr Status (\w+) = 1u << (\d+);", header.read_text()))
    assert {name: 1 << int(b) for name, b in bits.items()} == {f.name: f.value for f in swmr.Status}
