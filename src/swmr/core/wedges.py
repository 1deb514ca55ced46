"""The ICR-space QP of section III-C: wedges of reachable ICRs, and the fallback ladder.

Wheel i can reach, within one sample, the steer angles [beta_lo_i, beta_hi_i] of eq. (12);
the ICRs it can then serve form the wedge W_i(eps) (apex at its hip, eps the side of the axle
ray). ICR_next is the point nearest ICR_ref in the intersection of all wedges, found by the
exact projection of :mod:`swmr.core.qp`. The ladder when that intersection is empty: try both
sides for the wheels whose hip is near the ICR (the ICR may cross a steer axis), drop the
wheel nearest ICR_curr, then the minimal uniform relaxation (:func:`next_icr`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Collection, Sequence
from typing import NamedTuple

from . import projective
from .geometry import pi_turns, reduce_mod_pi
from .icr import steer_angle_to_icr
from .projective import Chart, Sphere
from .qp import HalfPlane, least_violation_point, project_onto_polygon
from .types import Point, Status

__all__ = [
    "best_over_sides", "next_icr", "next_icr_projective", "NextIcr", "qp_ladder", "reachable_rates",
    "RELAXATION_ACCEPT", "SHORTCUT_HIP_TOL", "wedge_halfplanes", "Wedges",
]

# ICRs this close to a hip (per coordinate) are left to the QP by the reachability shortcut:
# its half-planes admit points up to qp.FEASIBILITY_TOL outside, which near the apex is a
# wider angle than the shortcut's rate test sees. Wider than icr.ICR_AT_HIP_TOL on purpose.
SHORTCUT_HIP_TOL = 1e-6  # [m]
# On the projective plane an empty QP is first relaxed uniformly; a relaxation up to this
# (chart units, x L in metres: 3 um on the MPO-700) is taken without dropping a wheel or
# re-synchronising. At short periods with a jerk limit every wedge is 2 J t_s^3 wide (2e-6
# rad at 1 ms) and the wheels' rates, braked one by one, stay inconsistent by about that
# much: dropping a wheel and re-synchronising then repeats forever, the ICR standing still.
RELAXATION_ACCEPT = 1e-5


def wedge_halfplanes(
    hip: Point, beta_lo: float, beta_hi: float, side: float
) -> tuple[HalfPlane, HalfPlane]:
    """The wedge W_i(eps) of ICRs reachable by wheel i with beta in [beta_lo, beta_hi].

    W_i(eps) = { P : eps t(beta_hi) . (P - h_i) >= 0  and  eps t(beta_lo) . (P - h_i) <= 0 },
    t(beta) = (cos beta, sin beta); eps = +1 for ICRs on the positive axle ray h + rho n(beta),
    -1 for the negative ray (the same wheel flipped by pi). Requires beta_hi - beta_lo < pi.
    This is the normal form of the paper's constraint with A = [cot beta, 1] and quadrant q.
    """
    hx, hy = hip
    chi, shi = math.cos(beta_hi), math.sin(beta_hi)
    clo, slo = math.cos(beta_lo), math.sin(beta_lo)
    # -eps t_hi . P <= -eps t_hi . h ;  eps t_lo . P <= eps t_lo . h
    return (
        (-side * chi, -side * shi, -side * (chi * hx + shi * hy)),
        (side * clo, side * slo, side * (clo * hx + slo * hy)),
    )


class Wedges(NamedTuple):
    """Section III-C's wedges: each wheel's hip [m], the angle its interval starts from [rad],
    its steer-rate interval [rate_lo, rate_hi] [rad/s] (eq. 12, narrowed by the limits) and its
    side of ICR_curr; the wheels that may switch side, the one the QP drops first (nearest
    ICR_curr) and the ones left out (``skip``: unwinding at a stop)."""

    hips: Sequence[Point]
    anchor: Sequence[float]
    rate_lo: Sequence[float]
    rate_hi: Sequence[float]
    sides: Sequence[float]
    switchable: Sequence[int]
    drop: int
    skip: Collection[int] = ()


def reachable_rates(
    icr: Point, w: Wedges, inv_dt: float
) -> tuple[list[float], tuple[float, ...]] | None:
    """The steer rates of eqs. (13), (14) toward ``icr`` if it lies in every wheel's wedge,
    with the sides used; None otherwise (then the QP decides).

    ``icr`` is in W_i(eps) exactly when the rate toward it, reduced modulo pi (eq. 14), is in
    [rate_lo_i, rate_hi_i] and the reduction keeps it on side eps (an even number of half
    turns); a wheel in ``switchable`` may take either side. Points the QP's tolerance admits
    just outside an edge, and ICRs within :data:`SHORTCUT_HIP_TOL` of a hip, are left to the
    QP, so whenever this answers, the QP's answer is the same (ICR_next = ``icr``).
    """
    if not math.isfinite(icr[0] + icr[1]):
        return None  # never raise in round(); the QP path handles the rest
    hips, anchor, rate_lo, rate_hi, sides, switchable = w[:6]
    rates = []
    used = None
    for i in range(len(hips)):
        beta = steer_angle_to_icr(hips[i], icr, SHORTCUT_HIP_TOL)
        if beta is None:
            return None
        delta = beta - anchor[i]
        turns = pi_turns(delta)
        r = reduce_mod_pi(delta, turns) * inv_dt
        if not rate_lo[i] <= r <= rate_hi[i]:
            return None
        if (turns & 1) == (sides[i] > 0.0):  # odd turns: the negative ray (eps = -1)
            if i not in switchable:
                return None
            if used is None:
                used = list(sides)
            used[i] = -sides[i]
        rates.append(r)
    return rates, tuple(sides) if used is None else tuple(used)


def best_over_sides(
    icr_ref: Point,
    num_wheels: int,
    wedge: Callable[[int, float], Sequence[HalfPlane]],
    sides: Sequence[float],
    switchable: Sequence[int],
    skip: Collection[int] = (),
) -> tuple[Point | None, tuple[float, ...]]:
    """The QP over the wedges ``wedge(i, side)`` (the half-planes of wheel i's wedge on that
    side), each wheel in ``switchable`` trying both sides: the nearest solution over the side
    combinations, or None if every one is empty; and the sides used. The wheels in ``skip``
    are left out."""
    base: list[HalfPlane] = []
    for i in range(num_wheels):
        if i not in skip and i not in switchable:
            base.extend(wedge(i, sides[i]))
    if not switchable:
        return project_onto_polygon(icr_ref, base), tuple(sides)
    # Each switchable wheel's two wedges, built once (not once per combination).
    wedges = {}
    for i in switchable:
        wedges[i, 1.0] = wedge(i, sides[i])
        wedges[i, -1.0] = wedge(i, -sides[i])
    best, best_d, best_sides = None, math.inf, tuple(sides)
    for combo in itertools.product((1.0, -1.0), repeat=len(switchable)):
        hps = list(base)
        trial = list(sides)
        for i, sgn in zip(switchable, combo):
            trial[i] = sides[i] * sgn
            hps.extend(wedges[i, sgn])
        p = project_onto_polygon(icr_ref, hps)
        if p is not None:
            d = (p[0] - icr_ref[0]) ** 2 + (p[1] - icr_ref[1]) ** 2
            if d < best_d:
                best, best_d, best_sides = p, d, tuple(trial)
                if d == 0.0:
                    break  # ICR_ref itself is feasible: no combination can do better
    return best, best_sides


def qp_ladder(
    icr_ref: Point,
    w: Wedges,
    wedge: Callable[[int, float], Sequence[HalfPlane]],
    relax_first: float = 0.0,
) -> tuple[Point, tuple[float, ...], Status, float]:
    """Steps 2-4 of :func:`next_icr` over the wedges ``wedge(i, side)`` of the wheels of ``w``
    (its sides, switchable, dropped and skipped wheels): (ICR_next, the sides used, the QP
    level, the relaxation [plane units] of a ``RELAXED`` level, else 0). The points are in
    whatever plane the wedges are (the base plane, or the gnomonic chart of
    :mod:`swmr.core.projective`). With ``relax_first`` > 0 and no wheel skipped, an empty QP is
    first relaxed uniformly (step 4); a relaxation up to ``relax_first`` is taken instead of
    dropping a wheel (step 3)."""
    num_wheels, sides, switchable, drop, skip = len(w.hips), w.sides, w.switchable, w.drop, w.skip
    p, used = best_over_sides(icr_ref, num_wheels, wedge, sides, switchable, skip)
    if p is not None:
        unconstrained = p[0] == icr_ref[0] and p[1] == icr_ref[1]
        return p, used, Status.UNCONSTRAINED if unconstrained else Status.PROJECTED, 0.0
    if relax_first > 0.0 and not skip:
        relaxed = _relaxed(icr_ref, num_wheels, wedge, sides)
        if relaxed[1] <= relax_first:
            return relaxed[0], tuple(sides), Status.RELAXED, relaxed[1]
    p, used = best_over_sides(
        icr_ref, num_wheels, wedge, sides, [i for i in switchable if i != drop], {drop, *skip},
    )
    if p is not None:
        return p, used, Status.DROPPED_WHEEL, 0.0
    p, s = _relaxed(icr_ref, num_wheels, wedge, sides)
    return p, tuple(sides), Status.RELAXED, s


def _relaxed(icr_ref, num_wheels, wedge, sides) -> tuple[Point, float]:
    """The minimal uniform relaxation of every wheel's wedge (step 4 of :func:`next_icr`)."""
    hps: list[HalfPlane] = []
    for i in range(num_wheels):
        hps.extend(wedge(i, sides[i]))
    return least_violation_point(icr_ref, hps)


class NextIcr(NamedTuple):
    """The result of :func:`next_icr`."""

    icr: Point  # ICR_next [m]
    sides: tuple[float, ...]  # the wedge side of each wheel
    level: Status  # UNCONSTRAINED, PROJECTED, DROPPED_WHEEL or RELAXED
    rates: list[float] | None  # eqs. (13), (14) toward ICR_next, when the shortcut found them
    relaxation: float = 0.0  # how far a RELAXED level relaxed the wedges [plane units]


def next_icr(icr_ref: Point, w: Wedges, dt: float) -> NextIcr:
    """ICR_next: the QP of section III-C with its fallback ladder; never fails.

    1. ICR_ref inside every wedge (checked through the rates of eqs. 13-14, no QP built):
       ICR_next = ICR_ref (``UNCONSTRAINED``); not tried while wheels are ``skip``-ped;
    2. the exact projection over the wedges, both sides for the ``switchable`` wheels
       (``UNCONSTRAINED`` or ``PROJECTED``);
    3. empty: the same without wheel ``drop``, the one nearest ICR_curr (``DROPPED_WHEEL``);
    4. still empty: the minimal uniform relaxation of every wheel's wedge (``RELAXED``).

    The wedges are those of the steer-rate intervals [rate_lo, rate_hi] from ``anchor``.
    """
    hips, anchor, rate_lo, rate_hi = w[:4]
    if not w.skip:
        reach = reachable_rates(icr_ref, w, 1.0 / dt)
        if reach is not None:
            return NextIcr(icr_ref, reach[1], Status.UNCONSTRAINED, reach[0])
    beta_lo = [a + dt * r for a, r in zip(anchor, rate_lo)]
    beta_hi = [a + dt * r for a, r in zip(anchor, rate_hi)]

    def wedge(i: int, side: float) -> tuple[HalfPlane, HalfPlane]:
        return wedge_halfplanes(hips[i], beta_lo[i], beta_hi[i], side)

    p, used, level, relaxation = qp_ladder(icr_ref, w, wedge)
    return NextIcr(p, used, level, None, relaxation)


def next_icr_projective(
    icr_ref: Sphere, chart: Chart, w: Wedges, dt: float, length: float
) -> NextIcr:
    """ICR_next on the projective plane (``icr_space="projective"``): the ladder of
    :func:`next_icr` (steps 2-4) in the gnomonic ``chart`` centred at ICR_curr, over the
    wedges of :func:`swmr.core.projective.wedge_halfplanes`; ``icr_ref`` and the returned ICR are
    sphere points, ``w.sides`` the sigma_i of :func:`swmr.core.projective.side_of_axle`."""
    hips, anchor, rate_lo, rate_hi = w[:4]
    beta_lo = [a + dt * r for a, r in zip(anchor, rate_lo)]
    beta_hi = [a + dt * r for a, r in zip(anchor, rate_hi)]

    def wedge(i: int, side: float) -> tuple[HalfPlane, ...]:
        return projective.wedge_halfplanes(chart, hips[i], beta_lo[i], beta_hi[i], side, length)

    ref = projective.chart_coords(chart, icr_ref)
    p, used, level, relaxation = qp_ladder(ref, w, wedge, relax_first=RELAXATION_ACCEPT)
    icr = icr_ref if level is Status.UNCONSTRAINED else projective.chart_point(chart, p)
    return NextIcr(icr, used, level, None, relaxation)  # type: ignore[arg-type]
