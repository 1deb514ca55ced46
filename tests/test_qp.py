import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

daqp = pytest.importorskip("daqp", reason="the QP oracle is a test dependency: pip install daqp")
from scipy.optimize import linprog  # noqa: E402

from swmr.core.qp import least_violation_point, project_onto_polygon  # noqa: E402
from swmr.core.wedges import wedge_halfplanes  # noqa: E402


def daqp_project(point, hps):
    A = np.array([[a, b] for a, b, _ in hps])
    bu = np.array([c for _, _, c in hps])
    bl = np.full(len(hps), -1e30)
    x, _, flag, _ = daqp.solve(np.eye(2), -np.asarray(point, float), A, bu, bl, np.zeros(len(hps), dtype=np.int32), primal_tol=1e-12)
    return (tuple(x), flag)


def max_margin(hps):
    """Largest s with a.P + s <= b for all (LP); > 0 means a non-empty interior."""
    A = np.array([[a, b, 1.0] for a, b, _ in hps])
    b = np.array([c for _, _, c in hps])
    res = linprog([0, 0, -1], A_ub=A, b_ub=b, bounds=[(-1e6, 1e6), (-1e6, 1e6), (None, 10.0)])
    return -res.fun


def test_inside_point_is_returned():
    square = [(1, 0, 1), (-1, 0, 1), (0, 1, 1), (0, -1, 1)]
    assert project_onto_polygon((0.3, -0.2), square) == (0.3, -0.2)


def test_projection_on_edge_and_vertex():
    square = [(1, 0, 1), (-1, 0, 1), (0, 1, 1), (0, -1, 1)]
    assert project_onto_polygon((3.0, 0.5), square) == pytest.approx((1.0, 0.5))
    assert project_onto_polygon((3.0, 2.0), square) == pytest.approx((1.0, 1.0))


def test_empty_polygon_returns_none():
    assert project_onto_polygon((0, 0), [(1, 0, -1), (-1, 0, -1)]) is None


def test_least_violation_of_antiparallel_pair():
    p, s = least_violation_point((0.0, 5.0), [(1, 0, -1), (-1, 0, -1)])
    assert s == pytest.approx(1.0)
    assert p == pytest.approx((0.0, 5.0))


def test_wedge_contains_exactly_the_reachable_axle_rays():
    hip = (0.24, 0.19)
    lo, hi = 0.3, 0.4
    for side in (1.0, -1.0):
        hps = wedge_halfplanes(hip, lo, hi, side)
        for beta in np.linspace(0.2, 0.5, 31):
            rho = 0.7 * side
            p = (hip[0] - rho * math.sin(beta), hip[1] + rho * math.cos(beta))
            inside = all(a * p[0] + b * p[1] <= c + 1e-12 for a, b, c in hps)
            assert inside == (lo - 1e-12 <= beta <= hi + 1e-12)


unit = st.floats(-math.pi, math.pi)


@st.composite
def polygons(draw):
    m = draw(st.integers(1, 12))
    center = (draw(st.floats(-5, 5)), draw(st.floats(-5, 5)))
    hps = []
    for _ in range(m):
        a = draw(unit)
        off = draw(st.floats(-2.0, 3.0))  # negative offsets may empty the polygon
        n = (math.cos(a), math.sin(a))
        hps.append((n[0], n[1], n[0] * center[0] + n[1] * center[1] + off))
    point = (draw(st.floats(-20, 20)), draw(st.floats(-20, 20)))
    return point, hps


@settings(max_examples=3000)
@given(polygons())
def test_exact_projection_agrees_with_daqp(case):
    point, hps = case
    margin = max_margin(hps)
    ours = project_onto_polygon(point, hps)
    if margin < -1e-6:
        # Empty inside the LP's +-1e6 box; nearly parallel lines may still meet far outside it.
        assert ours is None or max(map(abs, ours)) > 1e6
        return
    if margin < 1e-6:
        return  # degenerate (a point or a segment): feasibility is decided by round-off
    assert ours is not None
    ref, flag = daqp_project(point, hps)
    assert flag == 1
    assert ours == pytest.approx(ref, abs=1e-7)


@st.composite
def wheel_wedges(draw):
    """The wedges of 4 wheels with steer ranges around a common ICR (the QP of the controller)."""
    icr = (draw(st.floats(-3, 3)), draw(st.floats(-3, 3)))
    hips = [(0.24, 0.19), (0.24, -0.19), (-0.24, -0.19), (-0.24, 0.19)]
    hps = []
    for h in hips:
        if math.dist(h, icr) < 1e-3:
            continue
        beta = math.atan2(icr[1] - h[1], icr[0] - h[0]) - math.pi / 2
        beta += draw(st.floats(-0.02, 0.02))  # not exactly concurrent
        lo = beta + draw(st.floats(-0.05, 0.0))
        hi = beta + draw(st.floats(0.0, 0.05))
        hps.extend(wedge_halfplanes(h, lo, hi, 1.0))
    target = (draw(st.floats(-10, 10)), draw(st.floats(-10, 10)))
    return target, hps


@settings(max_examples=2000)
@given(wheel_wedges())
def test_wedge_qp_agrees_with_daqp(case):
    point, hps = case
    margin = max_margin(hps)
    ours = project_onto_polygon(point, hps)
    if margin < -1e-7:
        assert ours is None
    elif margin > 1e-7:
        ref, flag = daqp_project(point, hps)
        assert flag == 1 and ours is not None
        assert ours == pytest.approx(ref, abs=1e-6)


@settings(max_examples=500)
@given(polygons())
def test_least_violation_matches_lp(case):
    point, hps = case
    margin = max_margin(hps)
    if margin > -1e-6:
        return  # only empty polygons are relaxed
    p, s = least_violation_point(point, hps)
    # s is the true worst violation at p, and it is the LP optimum min_P max_k (a_k.P - b_k).
    assert s == pytest.approx(max(a * p[0] + b * p[1] - c for a, b, c in hps), abs=1e-12)
    assert s == pytest.approx(-margin, abs=1e-6)  # the LP oracle (HiGHS) is accurate to ~1e-7 relative


def _enumeration_oracle(point, hps, tol=1e-9):
    """Brute force: the nearest tol-feasible point among the point, the foot points and every
    vertex (O(M^3)); None if none is feasible."""
    cands = [point]
    for ax, ay, b in hps:
        r = ax * point[0] + ay * point[1] - b
        cands.append((point[0] - r * ax, point[1] - r * ay))
    for i, (ax, ay, bi) in enumerate(hps):
        for cx, cy, bj in hps[i + 1:]:
            det = ax * cy - ay * cx
            if abs(det) >= 1e-12:
                cands.append(((bi * cy - ay * bj) / det, (ax * bj - bi * cx) / det))
    ok = [c for c in cands if all(a * c[0] + b * c[1] - d <= tol for a, b, d in hps)]
    return min(ok, key=lambda c: math.dist(c, point)) if ok else None


def test_degenerate_fans_match_the_enumeration(monkeypatch):
    """Lines through (nearly) one point, offsets at the 1e-9 m tolerance: slivers decided by
    round-off. The O(V M) clipping must still return a tol-feasible optimum, and fall back
    to the exhaustive KKT enumeration where round-off leaves its own candidate in doubt."""
    import random

    from swmr.core import qp

    fallbacks = []
    real = qp._nearest_feasible_vertex
    monkeypatch.setattr(qp, "_nearest_feasible_vertex", lambda *a: fallbacks.append(1) or real(*a))
    rng = random.Random(7)
    for _ in range(4000):
        cx, cy = rng.uniform(-2, 2), rng.uniform(-2, 2)
        hps = []
        for _ in range(rng.randint(2, 7)):
            a = rng.uniform(-math.pi, math.pi)
            n = (math.cos(a), math.sin(a))
            off = rng.choice([0.0, 0.0, 1e-10, -1e-10, -1e-9, 2e-9, rng.uniform(0.0, 1.0)])
            hps.append((n[0], n[1], n[0] * cx + n[1] * cy + off))
        point = (rng.uniform(-5, 5), rng.uniform(-5, 5))
        ours = project_onto_polygon(point, hps)
        ref = _enumeration_oracle(point, hps)
        if ours is not None:
            assert max(a * ours[0] + b * ours[1] - c for a, b, c in hps) <= 1e-9
            # Within the tolerance band a sliver stretches along its lines by tol / sin(angle):
            # candidates may differ by more than tol, not by a gross amount.
            assert ref is not None and math.dist(ours, point) <= math.dist(ref, point) + 1e-6
        elif ref is not None:
            # Only a sliver (every candidate at the tolerance's edge) may be called empty.
            assert max(a * ref[0] + b * ref[1] - c for a, b, c in hps) > 0.5e-9
    assert fallbacks, "the degenerate cases should exercise the exhaustive fallback"


def test_skipping_segments_emptied_by_the_last_killers_changes_nothing(monkeypatch):
    """A violated line cut away by the two lines that emptied the previous one is skipped
    (``_empties``); the full clip would have stopped there too, so the answer is identical,
    bit for bit, to clipping every line in full."""
    import random

    from swmr.core import qp

    rng = random.Random(11)
    cases = []
    for _ in range(3000):
        icr = (rng.uniform(-3, 3), rng.uniform(-3, 3))
        hps = []
        for k in range(rng.randint(3, 12)):
            hip = (0.45 * math.cos(2 * math.pi * k / 12), 0.32 * math.sin(2 * math.pi * k / 12))
            beta = math.atan2(icr[1] - hip[1], icr[0] - hip[0]) - math.pi / 2 + rng.uniform(-0.05, 0.05)
            width = rng.uniform(0.0, 0.03)
            hps.extend(wedge_halfplanes(hip, beta - width, beta + width, rng.choice((1.0, -1.0))))
        cases.append(((icr[0] + rng.uniform(-0.5, 0.5), icr[1] + rng.uniform(-0.5, 0.5)), hps))
    real = qp._empties
    skips = []
    monkeypatch.setattr(qp, "_empties", lambda *a: skips.append(real(*a)) or skips[-1])
    fast = [project_onto_polygon(p, h) for p, h in cases]
    monkeypatch.setattr(qp, "_empties", lambda *a: False)
    full = [project_onto_polygon(p, h) for p, h in cases]
    assert fast == full
    assert sum(r is None for r in fast) > 100 and sum(skips) > 100  # the skip is exercised
