"""Exact 2-D quadratic program of section III-C: project a point onto a convex polygon.

Knows nothing of robots: half-planes in, point out. A half-plane is ``(a_x, a_y, b)`` meaning
a . P <= b with a unit normal a. Plain floats only (the solver runs every control step).

The problem  min ||P - P_ref||^2  s.t.  a_k . P <= b_k  has its optimum (KKT) at P_ref itself,
at the projection of P_ref on one violated line, or at a vertex of two lines whose multipliers
are non-negative, one of them violated by P_ref. Clipping each violated line by the others
finds it exactly in O(V M) for V violated of M lines, with no QP library.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = [
    "FEASIBILITY_TOL", "HalfPlane", "least_violation_point", "Point", "project_onto_polygon",
]

HalfPlane = tuple[float, float, float]
Point = tuple[float, float]

FEASIBILITY_TOL = 1e-9  # [m] slack allowed on a . P <= b when accepting a candidate


def _feasible(x: float, y: float, hps: Sequence[HalfPlane], tol: float) -> bool:
    for ax, ay, b in hps:
        if ax * x + ay * y - b > tol:
            return False
    return True


def project_onto_polygon(
    point: Point, halfplanes: Sequence[HalfPlane], tol: float = FEASIBILITY_TOL
) -> Point | None:
    """Exact Euclidean projection of ``point`` onto the intersection of ``halfplanes``.

    Returns None when the intersection is empty (up to ``tol``). Unit normals are assumed.
    The optimum is ``point`` itself, or lies on a line that ``point`` violates — were all
    active lines satisfied, p - v = sum l_k a_k with l_k >= 0 and a_k . (p - v) <= 0 would
    give |p - v|^2 <= 0 — at the nearest point of that line's feasible segment. Each violated
    line is clipped by the others (O(M)), in order: if the segment holds the line's foot
    point, that is the optimum (it minimises over a superset); if its nearest end, the vertex
    with the clipping line, meets the KKT conditions, it is the optimum too (convexity);
    otherwise the nearest such vertex over all violated lines is. O(V M) for V violated lines.
    """
    px, py = point
    violated = []
    for k, (ax, ay, b) in enumerate(halfplanes):
        r = ax * px + ay * py - b
        if r > tol:
            violated.append((r, k))
    if not violated:
        return (px, py)
    if len(violated) > 2:
        # The most violated line most likely holds the optimum: try it first.
        top = max(violated)
        if top is not violated[0]:
            violated.remove(top)
            violated.insert(0, top)
    best: Point | None = None
    best_d = math.inf
    killers: tuple[int, ...] = ()  # the lines that emptied the last segment
    for r, i in violated:
        ax, ay, bi = halfplanes[i]
        qx, qy = px - r * ax, py - r * ay  # the foot point; the line is q + t (-ay, ax)
        if killers and _empties(halfplanes, killers, i, (ax, ay), (qx, qy), tol):
            continue  # the full clip below would find the segment empty too, at these lines
        # Clip the line by every other half-plane: t in [t_lo, t_hi] (with tol, as _feasible;
        # an interval empty by less than 1e-12 m is kept and decided by _feasible below).
        t_lo, t_hi = -math.inf, math.inf
        j_lo = j_hi = -1
        # Line i itself has slope exactly 0 (a_x a_y - a_y a_x): it lands in the parallel case.
        for j, (cx, cy, bj) in enumerate(halfplanes):
            slope = cy * ax - cx * ay
            room = tol - (cx * qx + cy * qy - bj)  # < 0 exactly when q violates j by > tol
            if slope >= 1e-12:
                t = room / slope
                if t < t_hi:
                    t_hi, j_hi = t, j
                    if t_hi < t_lo - 1e-12:
                        killers = (j_lo, j_hi)
                        break
            elif slope <= -1e-12:
                t = room / slope
                if t > t_lo:
                    t_lo, j_lo = t, j
                    if t_hi < t_lo - 1e-12:
                        killers = (j_lo, j_hi)
                        break
            elif room < 0.0 and j != i:
                killers = (j,)
                break  # a parallel line cuts all of line i away
        else:
            if t_lo <= 0.0 <= t_hi:
                return (qx, qy)  # the foot point is feasible
            j = j_lo if t_lo > 0.0 else j_hi
            cx, cy, bj = halfplanes[j]
            det = ax * cy - ay * cx
            vx = (bi * cy - ay * bj) / det
            vy = (ax * bj - bi * cx) / det
            # KKT: P_ref - v = li a_i + lj a_j with li, lj >= 0.
            dx, dy = px - vx, py - vy
            if (
                (dx * cy - dy * cx) / det >= -1e-12
                and (ax * dy - ay * dx) / det >= -1e-12
                and _feasible(vx, vy, halfplanes, tol)
            ):
                return (vx, vy)
            d = dx * dx + dy * dy
            if d < best_d:
                best, best_d = (vx, vy), d
    if best is None:
        return None  # every violated line's segment is empty, even with tol: so is the polygon
    if _feasible(best[0], best[1], halfplanes, tol):
        return best
    # Round-off at a degenerate vertex (three lines through one point, a sliver polygon):
    # decide by exhaustive enumeration.
    return _nearest_feasible_vertex(point, halfplanes, tol)


def _empties(
    halfplanes: Sequence[HalfPlane],
    lines: Sequence[int],
    i: int,
    a: Point,
    q: Point,
    tol: float,
) -> bool:
    """Whether ``lines`` alone clip line i (through q, normal a) to nothing, with the same
    arithmetic as the clipping loop of :func:`project_onto_polygon` (so exactly when that loop
    would stop there). Empty polygons come in runs of violated lines cut by the same pair."""
    (ax, ay), (qx, qy) = a, q
    t_lo, t_hi = -math.inf, math.inf
    for j in lines:
        if j == i:
            continue
        cx, cy, bj = halfplanes[j]
        slope = cy * ax - cx * ay
        room = tol - (cx * qx + cy * qy - bj)
        if slope >= 1e-12:
            t = room / slope
            if t < t_hi:
                t_hi = t
        elif slope <= -1e-12:
            t = room / slope
            if t > t_lo:
                t_lo = t
        elif room < 0.0:
            return True
    return t_hi < t_lo - 1e-12


def _nearest_feasible_vertex(
    point: Point, halfplanes: Sequence[HalfPlane], tol: float
) -> Point | None:
    """The nearest tol-feasible vertex of any two lines, or None. Exhaustive, O(M^3): the
    fallback for slivers, where round-off decides which candidates are feasible."""
    px, py = point
    best: Point | None = None
    best_d = math.inf
    for i, (ax, ay, bi) in enumerate(halfplanes):
        for j in range(i + 1, len(halfplanes)):
            cx, cy, bj = halfplanes[j]
            det = ax * cy - ay * cx
            if abs(det) < 1e-12:
                continue
            vx = (bi * cy - ay * bj) / det
            vy = (ax * bj - bi * cx) / det
            d = (vx - px) ** 2 + (vy - py) ** 2
            if d < best_d and _feasible(vx, vy, halfplanes, tol):
                best, best_d = (vx, vy), d
    return best


def least_violation_point(
    point: Point, halfplanes: Sequence[HalfPlane]
) -> tuple[Point, float]:
    """Minimal uniform relaxation: the P minimising s = max_k (a_k . P - b_k), and that s [m].

    Used when the polygon is empty. The optimum of this 3-variable LP is a vertex where three
    constraints are equally violated or, when two constraints are antiparallel, a segment or
    ray of the line midway between them, of which the point nearest ``point`` is returned.
    """
    m = len(halfplanes)
    best: Point = point
    best_s = max(ax * point[0] + ay * point[1] - b for ax, ay, b in halfplanes)

    def worst(x: float, y: float) -> float:
        return max(ax * x + ay * y - b for ax, ay, b in halfplanes)

    for i in range(m):
        a1x, a1y, b1 = halfplanes[i]
        for j in range(i + 1, m):
            a2x, a2y, b2 = halfplanes[j]
            if abs(a1x * a2y - a1y * a2x) < 1e-12 and a1x * a2x + a1y * a2y < 0.0:
                cand = _midline_candidate(point, halfplanes, i, j)
                if cand is not None:
                    s = worst(*cand)
                    if s < best_s - 1e-15:
                        best, best_s = cand, s
                continue
            c12 = a1x * a2y - a1y * a2x
            for k in range(j + 1, m):
                a3x, a3y, b3 = halfplanes[k]
                # KKT: at the optimum the active normals hold 0 in their convex hull (the
                # multipliers mu >= 0, sum mu = 1, sum mu a = 0). For three unit vectors that
                # is: the cross products a1 x a2, a2 x a3, a3 x a1 share one sign. Other
                # triples cannot be optimal; skipping them makes this O(M^3) loop cheap.
                c23 = a2x * a3y - a2y * a3x
                c31 = a3x * a1y - a3y * a1x
                if not (
                    (c12 >= -1e-12 and c23 >= -1e-12 and c31 >= -1e-12)
                    or (c12 <= 1e-12 and c23 <= 1e-12 and c31 <= 1e-12)
                ):
                    continue
                # Solve a_l . P - s = b_l for l = 1, 2, 3 (subtract rows to eliminate s).
                ux, uy, ub = a1x - a2x, a1y - a2y, b1 - b2
                wx, wy, wb = a1x - a3x, a1y - a3y, b1 - b3
                det = ux * wy - uy * wx
                if abs(det) < 1e-12:
                    continue
                x = (ub * wy - uy * wb) / det
                y = (ux * wb - ub * wx) / det
                s = worst(x, y)
                if s < best_s - 1e-15:
                    best, best_s = (x, y), s
    return best, best_s


def _midline_candidate(
    point: Point, halfplanes: Sequence[HalfPlane], i: int, j: int
) -> Point | None:
    """Best point on the midline of the antiparallel pair (i, j) at their common violation.

    On the midline a_i . P = (b_i - b_j)/2 both constraints are violated by
    s* = -(b_i + b_j)/2; the other constraints, held to the same violation s*, cut the line to
    an interval, and the point of it nearest the projection of ``point`` is returned (None if
    the interval is empty, i.e. the optimum is elsewhere).
    """
    ax, ay, bi = halfplanes[i]
    bj = halfplanes[j][2]
    s_star = -0.5 * (bi + bj)
    r = ax * point[0] + ay * point[1] - 0.5 * (bi - bj)
    p0x, p0y = point[0] - r * ax, point[1] - r * ay
    ux, uy = -ay, ax
    t_lo, t_hi = -math.inf, math.inf
    for k, (cx, cy, bk) in enumerate(halfplanes):
        if k == i or k == j:
            continue
        slope = cx * ux + cy * uy
        room = s_star + bk - (cx * p0x + cy * p0y)
        if abs(slope) < 1e-12:
            if room < -1e-12:
                return None
        elif slope > 0:
            t_hi = min(t_hi, room / slope)
        else:
            t_lo = max(t_lo, room / slope)
    if t_lo > t_hi + 1e-12:
        return None
    t = min(max(0.0, t_lo), t_hi)
    return (p0x + t * ux, p0y + t * uy)
