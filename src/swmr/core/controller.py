"""The motion-discontinuity-robust ICR controller (paper section III, Fig. 2).

:func:`step` is the pipeline of Fig. 2 as a sequence of stage calls, in the paper's order;
each stage is a function of the module that owns its equation:

====================================================  =========================================
stage                                                 function
====================================================  =========================================
command and measurement checks (beyond the paper)     :mod:`swmr.core.guards`
odometry (eq. 6)                                      :func:`swmr.core.kinematics.odometry`
ICR* and its velocity (eqs. 7, 8)                     :func:`swmr.core.icr.desired_icr`, ``desired_icr_rate``
ICR_curr (eq. 9)                                      :func:`swmr.core.icr.current_icr` (or ``least_squares_icr``)
ICR_ref (eq. 10, or eq. 11 in a singular zone)        :func:`swmr.core.icr.icr_reference`
steer-rate intervals (eq. 12, jerk and range limits)  :func:`swmr.core.limits.steer_rate_bounds`
ICR_next: the QP of section III-C and its ladder      :func:`swmr.core.wedges.next_icr` (via ``_icr_next``: translation hand-over, re-synchronisation)
steer rates (eqs. 13, 14), clamped to eq. (12)        :func:`swmr.core.icr.steer_rates_toward`, :func:`swmr.core.limits.clamp_steer_rates` (braking: :mod:`swmr.core.braking`)
twist controller (eq. 15)                             :func:`swmr.core.kinematics.twist_init`
null-space projection (eq. 16)                        :func:`swmr.core.kinematics.project_to_null_space`
drive rates (eq. 5), drive limits                     :func:`swmr.core.kinematics.drive_rates_from_rows`, :func:`swmr.core.limits.limit_drive_rates`
====================================================  =========================================

Eqs. (7)-(14) are one pipeline (``_icr_stages``) over the ICR space of the parameters, a
strategy object (``PlanarIcr``, the paper's plane; ``ProjectiveIcr``, the projective
plane of :mod:`swmr.core.projective`) whose stages the table names for the plane. The limits
beyond eq. (12) are the components of ``ControllerParams.limits``
(:func:`swmr.core.limits.enforced_limits`); the other features beyond the paper are options of
their stages, each a :class:`ControllerParams` field, all off in the paper's configuration. :func:`step` is pure:
``step(model, params, state, twist_des, twist_acc_des, measured) -> (StepOutput,
ControllerState)``; :class:`Controller` only holds the state between calls. All arithmetic
is on plain floats (a numpy version is ~5x slower on 4-element vectors).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, NamedTuple

from .errors import ConfigError
from .guards import (
    TIME_ROUNDOFF,
    ZERO_TWIST,
    CommandCheck,
    MeasurementCheck,
    check_command,
    check_measurement,
    overflowed,
)
from . import projective as pj
from .braking import (
    angles_toward,
    nearest_angles,
    translation_projection_angles,
    wheels_nearly_parallel,
)
from .icr import (
    current_icr,
    desired_icr,
    desired_icr_rate,
    hips_by_distance,
    icr_reference,
    is_exact_translation,
    is_pure_translation,
    least_squares_icr,
    rates_toward_angles,
    side_of_axle,
    steer_rates_toward,
    zone_reference,
    ReferenceRule,
    ZoneRule,
)
from .kinematics import (
    CREEP_SHARE,
    bound_twist_correction,
    constraint_matrix,
    drive_rates_from_rows,
    odometry,
    project_to_null_space,
    pull_to_band,
    stall_judged,
    twist_init,
    twist_speed,
    wheel_rows,
)
from .limits import (
    ClampedRates,
    ClampRule,
    DriveJoints,
    SteerJoint,
    SteerRateBounds,
    clamp_steer_rates,
    braking_twist,
    cap_rolling_rates,
    EnforcedLimits,
    LimitedDrives,
    enforced_limits,
    limit_drive_rates,
    rolling_rates,
    stop_rate_cap,
    steer_rate_bounds,
    unwinding_from_angles,
    unwinding_targets,
)
from .model import RobotModel
from .native import compiled_controller, resolve_backend
from .params import ControllerParams
from .types import (
    ControllerState,
    JointState,
    Point,
    Status,
    StepOutput,
    Vec3,
    initial_state,
)
from .projective import sphere_length
from .wedges import RELAXATION_ACCEPT, NextIcr, Wedges, next_icr, next_icr_projective

__all__ = [
    "Controller",
    "ControllerParams",
    "ControllerState",
    "JointState",
    "Point",
    "Status",
    "StepOutput",
    "Vec3",
    "initial_state",
    "step",
]


def _measured_twist(
    model: RobotModel, params: ControllerParams, state: ControllerState, meas: MeasurementCheck
) -> Vec3 | None:
    """Eq. (6) on a sane measurement; None on a fault or when eq. (6) overflows.

    With ``anchor="reference"`` the angles are the controller's own (concurrent) ones: lagging
    measured angles are not concurrent and the damped pseudo-inverse amplifies their
    inconsistency (the paper's odometry weakness under lag: docs/concepts/pipeline.md). The measured rates are used either way."""
    if meas.steer_angles is None:
        return None
    angles, steer_rates, drive_rates = meas.raw
    if params.anchor == "reference":
        angles = state.steer_angles
        if params.odometry_reference_rates:  # eq. (6)'s d beta_dot term: our lag-free rates
            steer_rates = state.steer_rates
    twist = odometry(model, angles, steer_rates, drive_rates, params.odometry_damping)
    return None if overflowed(twist, ()) else twist


def _anchor_angles(
    params: ControllerParams, reference: tuple[float, ...], measured: tuple[float, ...],
    sync_error: tuple[float, ...],
) -> tuple[tuple[float, ...], bool, tuple[float, ...]]:
    """The angles eqs. (9), (12), (13) start from, whether they were synchronised, and the
    low-passed measurement error the synchronisation pulls by.

    ``anchor="measured"`` (paper): the measurement. ``"reference"``: the controller's own
    beta_ref(k-1), pulled toward the measurement with time constant ``reference_sync_time``
    (tau): joint lag (short) is filtered out, drift of a velocity-controlled joint (which
    accumulates) is removed. The pull is by the error beta_hat - beta_ref(k-1) low-passed at
    tau / 4 (a critically damped second-order synchronisation), not by the raw error: a
    first-order pull moves each anchor by t_s / tau times that period's sensor noise, a white
    steer increment the jerk-limited wedges (2 J t_s^3 wide) cannot absorb at short periods
    (the QP relaxes, the wheels re-synchronise, the ICR stands still)."""
    if params.anchor != "reference":
        return measured, False, sync_error
    alpha = params.sync_gain
    if alpha > 0.0:
        gain = min(1.0, 4.0 * alpha)
        prev = sync_error if len(sync_error) == len(reference) else (0.0,) * len(reference)
        error = tuple([f + gain * ((m - r) - f) for f, m, r in zip(prev, measured, reference)])
        return tuple([r + alpha * e for r, e in zip(reference, error)]), True, error
    return reference, False, sync_error


class GuardedInputs(NamedTuple):
    """What the guards and eq. (6) leave for the rest of the step."""

    command: CommandCheck
    measurement: MeasurementCheck
    twist: Vec3  # xi_dot* to follow (zero after a measurement timeout)
    twist_acc: Vec3  # xi_ddot* to follow
    twist_measured: Vec3  # eq. (6), or the last twist command on a measurement fault
    anchor: tuple[float, ...]  # the angles eqs. (9), (12), (13) start from [rad]
    synced: bool  # the anchor is the reference pulled toward the measurement
    fault_age: float  # how long the current measurement fault has lasted [s]
    status: Status
    sync_error: tuple[float, ...] = ()  # the low-passed measurement error of the sync [rad]


def _guarded_inputs(
    model: RobotModel,
    params: ControllerParams,
    state: ControllerState,
    twist_des: object,
    twist_acc_des: object,
    measured: object,
) -> GuardedInputs:
    """The command and measurement checks, eq. (6) and the anchor angles; never raises.

    A faulty measurement (or eq. 6 overflowing) is replaced by the controller's own
    reference: anchor beta_ref(k-1), measured twist xi_ref(k-1); lasting longer than
    ``measurement_timeout``, it also commands zero twist (``MEASUREMENT_TIMEOUT``)."""
    dt = params.dt
    command = check_command(twist_des, twist_acc_des, state, params)
    meas = check_measurement(measured, state, params)
    twist, twist_acc, status = command.twist, command.twist_acc, command.status | meas.status
    twist_measured = _measured_twist(model, params, state, meas)
    if twist_measured is not None:
        anchor, synced, sync_error = _anchor_angles(params, state.steer_angles,
                                                    meas.steer_angles, state.sync_error)
        return GuardedInputs(command, meas, twist, twist_acc, twist_measured, anchor, synced,
                             0.0, status, sync_error)
    if meas.steer_angles is not None:
        status |= Status.MEASUREMENT_FAULT  # eq. (6) overflowed
    fault_age = state.fault_age + dt
    if fault_age > params.measurement_timeout + TIME_ROUNDOFF:
        status |= Status.MEASUREMENT_TIMEOUT
        twist, twist_acc = ZERO_TWIST, ZERO_TWIST
    return GuardedInputs(command, meas, twist, twist_acc, state.twist, state.steer_angles,
                         False, fault_age, status, state.sync_error)


class StepContext(NamedTuple):
    """What the stages of one step read: the robot, the parameters, the state the step starts
    from, the guarded inputs and the enforced limits."""

    model: RobotModel
    params: ControllerParams
    state: ControllerState
    inp: GuardedInputs
    lim: EnforcedLimits
    length: float  # L = sphere_length(hips) [m], the model's largest hip distance


class WedgeInputs(NamedTuple):
    """Section III-C's inputs: the angles the intervals start from, the intervals, each wheel's
    side of ICR_curr, the wheels that may switch side, the wheel the QP drops first and the
    wheels unwinding at a stop (their targets)."""

    anchor: Sequence[float]  # [rad]
    bounds: SteerRateBounds
    sides: Sequence[float]
    switchable: Sequence[int]
    drop: int
    unwind: dict[int, float]


def _wedges(ctx: StepContext, w: WedgeInputs) -> Wedges:
    """Section III-C's wedges of the model's wheels, the unwinding wheels left out."""
    return Wedges(ctx.model.hip_positions, w.anchor, w.bounds.lo, w.bounds.hi, w.sides,
                  w.switchable, w.drop, w.unwind.keys())


def _steer_rates(
    ctx: StepContext,
    icr_next: NextIcr,
    icr_desired: Point,
    translation: bool,
    w: WedgeInputs,
    fixed_aim: bool,
) -> tuple[list[float], bool, ClampedRates | None]:
    """Eqs. (13), (14) toward ICR_next, clamped (:func:`swmr.core.limits.clamp_steer_rates`);
    (rates, some ICR on a hip, the clamp's report). The reachability shortcut's rates are
    used as they are. An exact translation (beyond the paper) aims every axle along ICR*'s
    direction from the base origin: parallel wheels. Unwinding wheels aim at their targets."""
    if icr_next.rates is not None and not translation:
        return icr_next.rates, False, None
    model, dt = ctx.model, ctx.params.dt
    hips = model.hip_positions
    toward = steer_rates_toward(
        icr_desired if translation else icr_next.icr,
        [(0.0, 0.0)] * len(hips) if translation else hips, w.anchor, 1.0 / dt, w.unwind,
    )
    clamp = clamp_steer_rates(toward, w.bounds.lo, w.bounds.hi, ctx.state.steer_rates,
                              _steer_joint(ctx),
                              ClampRule(ctx.lim.steer_narrowed, ctx.params.steer_braking, fixed_aim))
    return clamp.rates, None in toward, clamp


def _icr_next(
    ctx: StepContext,
    icr_ref: Point,
    icr_current: Point,
    icr_desired: Point,
    twist_cmd: Vec3,
    w: WedgeInputs,
) -> tuple[bool, bool, NextIcr]:
    """ICR_next (section III-C, :func:`swmr.core.wedges.next_icr`), and whether the step steers an
    exact translation or re-synchronises the wheels (beyond the paper).

    With ``translation="exact"`` a pure translation with the wheels nearly parallel is steered
    parallel toward ICR*'s direction; with ``translation="handover"`` that is decided on the
    wheels' spread (:func:`swmr.core.braking.wheels_nearly_parallel`) and no QP is solved
    (ICR_next = ICR*). With ``steer_resync`` a zero command needs no QP, and after a dropped
    or relaxed QP the wheels aim at ICR_curr, re-converging on one ICR."""
    params, hips, sides = ctx.params, ctx.model.hip_positions, w.sides
    r_inf = params.icr_radius_max
    handover = params.translation == "handover"
    translating = handover and is_pure_translation(twist_cmd) and wheels_nearly_parallel(
        hips, w.anchor, icr_desired, r_inf
    )
    holding = params.steer_resync and not w.unwind and twist_cmd == ZERO_TWIST
    if translating or holding:
        fixed = icr_desired if translating else icr_current
        icr_next = NextIcr(fixed, tuple(sides), Status.UNCONSTRAINED, None)
    else:
        icr_next = next_icr(icr_ref, _wedges(ctx, w), params.dt)
    translation = translating or (
        params.translation == "exact" and is_exact_translation(twist_cmd, icr_current, r_inf)
    )
    resync = params.steer_resync and (
        holding or icr_next.level in (Status.DROPPED_WHEEL, Status.RELAXED)
    )
    if resync:
        icr_next = NextIcr(icr_current, tuple(sides), icr_next.level, None)
    return translation, resync, icr_next


def _projection_rows(ctx: StepContext, g_rows: list[Vec3], ic: "IcrStages") -> Sequence[Vec3]:
    """The no-skid rows eq. (16) projects on: G(beta_ref) (eq. 2), or beyond the paper:
    without the wheel the QP dropped (``project_without_dropped``); the lines the wheels
    converge on when re-synchronising (concurrent at ICR_curr) or, with
    ``translation="handover"``, the parallel lines at their mean heading, so the base keeps
    moving instead of being projected on the null space of non-concurrent lines ({0})."""
    if ic.projection_angles is not None:
        return constraint_matrix(ctx.model, ic.projection_angles)
    if ctx.params.project_without_dropped and ic.level is Status.DROPPED_WHEEL:
        return [g for i, g in enumerate(g_rows) if i != ic.dropped]
    return g_rows


class IcrStages(NamedTuple):
    """What the ICR stages (eqs. 7-14 and the QP) leave for eqs. (15), (16) and the report."""

    icr_desired: Point  # ICR* as reported [m]
    icr_current: Point  # ICR_curr as reported [m]
    icr_ref: Point  # ICR_ref as reported [m]
    icr_next: Point  # ICR_next as reported [m]
    anchor: tuple[float, ...] | list[float]  # the angles the rates start from [rad]
    rates: list[float]  # the clamped steer rates [rad/s]
    singular: bool  # a singular zone decided ICR_ref
    dead_end: bool  # eq. (12) narrowed to nothing (braking)
    unwind: dict[int, float]  # wheels unwinding at a stop
    level: Status  # the QP level
    side_switched: bool
    translation: bool  # steered as an exact translation
    at_hip: bool  # some ICR on a hip
    clamp: ClampedRates | None
    dropped: int  # the wheel the QP drops first (nearest ICR_curr)
    projection_angles: list[float] | None  # the lines eq. (16) projects on, if not beta_ref
    beyond_stop: bool = False  # a wheel beyond a steer stop is steered back (braking_rate)
    # Projective: the oriented ICR_curr whose drive direction the step keeps (eq. 10 heads for
    # ICR*, not its antipode); None where the base may reverse (or is at rest).
    orientation: tuple[float, float, float] | None = None


class IcrPoints(NamedTuple):
    """Eqs. (7)-(9) in the ICR space of the step, and as reported (points of the plane)."""

    desired: Any  # ICR* (eq. 7): a point of the plane, or of the sphere (projective)
    desired_rate: Any  # its velocity (eq. 8)
    current: Any  # ICR_curr (eq. 9)
    desired_p: Point  # ICR* as reported [m]
    current_p: Point  # ICR_curr as reported [m]


class IcrReference(NamedTuple):
    """Eq. (10) or (11): ICR_ref, whether a singular zone decided it, and (projective) the
    oriented ICR_curr whose drive direction the step keeps."""

    icr: Any
    singular: bool
    orientation: tuple[float, float, float] | None = None


class IcrNext(NamedTuple):
    """Section III-C's result: ICR_next, what the rates aim at (ICR_curr when the wheels
    re-synchronise), and whether the step steers an exact translation or re-synchronises."""

    next: NextIcr
    aim: Any
    translation: bool
    resync: bool


def _icr_stages(ctx: StepContext, space: "IcrSpace", twist_cmd: Vec3, twist_acc_cmd: Vec3,
                anchor: Sequence[float]) -> IcrStages:
    """Eqs. (7)-(14) in the ICR space of the parameters (:data:`ICR_SPACES`): one pipeline, the
    space's stages (desired, current, reference, chart, angles) at each step."""
    hips, params = ctx.model.hip_positions, ctx.params
    # Eqs. (7)-(9): ICR*, its velocity and ICR_curr; the hips by distance to ICR_curr (eq. 11,
    # side switching, the wheel the QP drops first).
    pts = space.points(ctx, twist_cmd, twist_acc_cmd, anchor)
    near = hips_by_distance(hips, pts.current_p)
    # Eq. (10), or eq. (11) / the settling rule near a hip.
    ref = space.reference(ctx, pts, near, anchor)
    # Eq. (12), narrowed by the enforced limits.
    bounds = _bounds(ctx, anchor)
    anchor = bounds.anchor
    # Section III-C: the wedge sides in the space's chart, the wheels unwinding at a stop (they
    # leave the QP and the base is brought to rest), the wheels that may switch side, the QP.
    sides = space.sides(ctx, pts, anchor)
    unwind = space.unwinding(ctx, pts, anchor) if ctx.lim.stops else {}
    switchable = [i for d, i in near[:2] if d < params.side_switch_radius and i not in unwind]
    w = WedgeInputs(anchor, bounds, sides, switchable, near[0][1], unwind)
    nxt = space.next(ctx, ref, pts, twist_cmd, w)
    # Eqs. (13), (14): steer rates toward ICR_next, clamped to their intervals last.
    rates, at_hip, clamp = space.rates(ctx, nxt, pts, w)
    return IcrStages(pts.desired_p, pts.current_p, space.reported(ctx, ref.icr),
                     space.reported(ctx, nxt.aim), anchor, rates, ref.singular, bounds.dead_end,
                     unwind, nxt.next.level, tuple(nxt.next.sides) != tuple(sides),
                     nxt.translation, at_hip, clamp, near[0][1],
                     space.projection(ctx, nxt, pts, anchor), bounds.beyond_stop, ref.orientation)


class IcrSpace:
    """Where the ICR lives: its stages of :func:`_icr_stages` (eqs. 7-14)."""

    name: ClassVar[str] = ""

    def points(self, ctx: StepContext, twist_cmd: Vec3, twist_acc_cmd: Vec3,
               anchor: Sequence[float]) -> IcrPoints:
        raise NotImplementedError

    def reference(self, ctx: StepContext, pts: IcrPoints, near: Sequence[tuple[float, int]],
                  anchor: Sequence[float]) -> IcrReference:
        raise NotImplementedError

    def sides(self, ctx: StepContext, pts: IcrPoints, anchor: Sequence[float]) -> list[float]:
        raise NotImplementedError

    def unwinding(self, ctx: StepContext, pts: IcrPoints,
                  anchor: Sequence[float]) -> dict[int, float]:
        raise NotImplementedError

    def next(self, ctx: StepContext, ref: IcrReference, pts: IcrPoints, twist_cmd: Vec3,
             w: WedgeInputs) -> IcrNext:
        raise NotImplementedError

    def rates(self, ctx: StepContext, nxt: IcrNext, pts: IcrPoints,
              w: WedgeInputs) -> tuple[list[float], bool, ClampedRates | None]:
        raise NotImplementedError

    def projection(self, ctx: StepContext, nxt: IcrNext, pts: IcrPoints,
                   anchor: Sequence[float]) -> list[float] | None:
        raise NotImplementedError

    def reported(self, ctx: StepContext, icr: Any) -> Point:
        raise NotImplementedError


class PlanarIcr(IcrSpace):
    """The paper's ICR on the plane (section III), saturated at R_inf."""

    name = "planar"

    def points(self, ctx, twist_cmd, twist_acc_cmd, anchor):
        params, hips = ctx.params, ctx.model.hip_positions
        sat, r_inf = params.icr_saturation, params.icr_radius_max
        icr_desired = desired_icr(twist_cmd, r_inf, params.icr_eps, sat)
        icr_rate_desired = desired_icr_rate(
            twist_cmd, twist_acc_cmd, params.icr_rate_max, params.icr_eps, sat
        )
        eq9 = least_squares_icr if params.icr_least_squares else current_icr
        icr_current = eq9(hips, anchor, params.parallel_threshold, r_inf)
        return IcrPoints(icr_desired, icr_rate_desired, icr_current, icr_desired, icr_current)

    def reference(self, ctx, pts, near, anchor):
        params = ctx.params
        bounded = params.icr_saturation == "norm"
        r_inf = params.icr_radius_max
        icr_ref, singular = icr_reference(
            pts.current, pts.desired, pts.desired_rate, ctx.model.hip_positions, anchor, near[0],
            ReferenceRule(params.icr_gain, params.dt, _zone_rule(params),
                          params.icr_rate_max if bounded else None, r_inf if bounded else None),
        )
        return IcrReference(icr_ref, singular)

    def sides(self, ctx, pts, anchor):
        return [side_of_axle(h, b, pts.current) for h, b in zip(ctx.model.hip_positions, anchor)]

    def unwinding(self, ctx, pts, anchor):
        return unwinding_targets(ctx.model.hip_positions, anchor, pts.desired, *ctx.lim.stops)

    def next(self, ctx, ref, pts, twist_cmd, w):
        translation, resync, icr_next = _icr_next(ctx, ref.icr, pts.current, pts.desired,
                                                  twist_cmd, w)
        return IcrNext(icr_next, icr_next.icr, translation, resync)

    def rates(self, ctx, nxt, pts, w):
        return _steer_rates(ctx, nxt.next, pts.desired, nxt.translation, w,
                            nxt.translation or nxt.resync)

    def projection(self, ctx, nxt, pts, anchor):
        if nxt.resync and not nxt.translation:
            return angles_toward(ctx.model.hip_positions, anchor, nxt.next.icr)
        if nxt.translation and ctx.params.translation == "handover":
            return translation_projection_angles(anchor, pts.desired)
        return None

    def reported(self, ctx, icr):
        return icr


class ProjectiveIcr(IcrSpace):
    """The ICR on the projective plane (:mod:`swmr.core.projective`): eqs. (7)-(14) on the
    unit sphere, no R_inf, a translation at infinity."""

    name = "projective"

    def points(self, ctx, twist_cmd, twist_acc_cmd, anchor):
        hips = ctx.model.hip_positions
        length = ctx.length
        # Eq. (9): the point nearest to every axle line; eqs. (7), (8): ICR* (a zero twist
        # holds ICR_curr) and its velocity on the sphere.
        icr_current = pj.oriented(pj.current_icr(hips, anchor, length), ctx.state.twist, length)
        icr_desired = pj.desired_icr(twist_cmd, length, icr_current)
        icr_rate_desired = pj.desired_icr_rate(twist_cmd, twist_acc_cmd, length, icr_desired)
        return IcrPoints(icr_desired, icr_rate_desired, icr_current,
                         pj.reported(icr_desired, length), pj.reported(icr_current, length))

    def reference(self, ctx, pts, near, anchor):
        model, params, state, lim = ctx.model, ctx.params, ctx.state, ctx.lim
        hips = model.hip_positions
        length = ctx.length
        icr_current, icr_desired = pts.current, pts.desired
        # Eq. (11) / the settling rule near a hip (planar: a hip is a finite point), else
        # eq. (10) along the great circle toward ICR*.
        zoned, settled = zone_reference(pts.current_p, pts.desired_p, hips, anchor, near[0],
                                        _zone_rule(params))
        if zoned is not None:
            # Crossing a hip's zone on the way to an ICR* outside every zone (not a rotation
            # held about a hip) keeps the drive direction as outside.
            keep = (settled is None and state.twist != ZERO_TWIST
                    and not pj.flips_toward(icr_current, icr_desired))
            return IcrReference(pj.from_planar(zoned, length), True, icr_current if keep else None)
        target, target_rate = icr_desired, pts.desired_rate
        if settled is not None:
            target, target_rate = pj.from_planar(settled, length), (0.0, 0.0, 0.0)
        tangent, arc = pj.arc_toward(icr_current, target)
        orientation = None
        if state.twist != ZERO_TWIST and not pj.flips_toward(icr_current, target):
            orientation = icr_current
        near_icr = [i for d, i in near[:2] if d < params.side_switch_radius]
        arc_rate = pj.arc_rate(hips, icr_current, tangent, arc, state.steer_rates,
                               _steer_joint(ctx), pj.ArcPlan(params.icr_gain, length, near_icr))
        brake = pj.braking_arc_rate(hips, icr_current, tangent, arc, model.steer_accel_max,
                                     lim.steer_jerk_max, length)
        if lim.contact_accel_max != math.inf and len(state.drive_rates) == len(hips):
            grip = pj.grip_arc_rate(hips, icr_current, tangent, state.drive_rates,
                                    model.wheel_radius, lim.contact_accel_max, length)
            if grip < brake:
                brake = grip
        if lim.drive_accel_max != math.inf and len(state.drive_rates) == len(hips):
            # Beyond the paper: the ICR moves no faster than the drives can follow.
            share = pj.drive_arc_share(state.drive_rates, model.drive_rate_max)
            drive = pj.drive_arc_rate(hips, icr_current, tangent, state.drive_rates,
                                      share * lim.drive_accel_max, length)
            if drive < brake:
                brake = drive
        icr_ref = pj.icr_velocity_step(icr_current, target, target_rate,
                                       pj.ArcSpeed(arc_rate, brake), params.dt,
                                       params.icr_rate_max, length)
        return IcrReference(icr_ref, False, orientation)

    def sides(self, ctx, pts, anchor):
        # Section III-C in the gnomonic chart centred at ICR_curr.
        hips = ctx.model.hip_positions
        length = ctx.length
        return [pj.side_of_axle(h, b, pts.current, length) for h, b in zip(hips, anchor)]

    def unwinding(self, ctx, pts, anchor):
        hips = ctx.model.hip_positions
        return unwinding_from_angles(pj.steer_angles_to_icr(hips, pts.desired, ctx.length),
                                     anchor, *ctx.lim.stops)

    def next(self, ctx, ref, pts, twist_cmd, w):
        params, length = ctx.params, ctx.length
        holding = params.steer_resync and not w.unwind and twist_cmd == ZERO_TWIST
        if holding:
            icr_next = NextIcr(pts.current, tuple(w.sides), Status.UNCONSTRAINED, None)
        else:
            icr_next = next_icr_projective(ref.icr, pj.chart_at(pts.current), _wedges(ctx, w),
                                           params.dt, length)
        resync = params.steer_resync and (
            holding or icr_next.level is Status.DROPPED_WHEEL
            or (icr_next.level is Status.RELAXED and icr_next.relaxation > RELAXATION_ACCEPT)
        )
        aim = pts.current if resync else icr_next.icr
        translation = is_pure_translation(twist_cmd) and abs(aim[2]) <= pj.AT_INFINITY_TOL
        return IcrNext(icr_next, aim, translation, resync)

    def rates(self, ctx, nxt, pts, w):
        # Eqs. (13), (14) from the homogeneous ICR, clamped to their intervals last.
        hips, params = ctx.model.hip_positions, ctx.params
        angles = pj.steer_angles_to_icr(hips, nxt.aim, ctx.length)
        toward = rates_toward_angles(angles, w.anchor, 1.0 / params.dt, w.unwind)
        clamp = clamp_steer_rates(
            toward, w.bounds.lo, w.bounds.hi, ctx.state.steer_rates, _steer_joint(ctx),
            ClampRule(ctx.lim.steer_narrowed, params.steer_braking, nxt.resync))
        return clamp.rates, None in toward, clamp

    def projection(self, ctx, nxt, pts, anchor):
        if not nxt.resync:
            return None
        hips = ctx.model.hip_positions
        return nearest_angles(pj.steer_angles_to_icr(hips, pts.current, ctx.length),
                              anchor)

    def reported(self, ctx, icr):
        return pj.reported(icr, ctx.length)


# The ICR spaces by ControllerParams.icr_space.
ICR_SPACES: dict[str, IcrSpace] = {space.name: space for space in (PlanarIcr(), ProjectiveIcr())}


def _steer_joint(ctx: StepContext) -> SteerJoint:
    """The model's steer joints at the period, with the enforced jerk limit."""
    model = ctx.model
    return SteerJoint(model.steer_rate_max, model.steer_accel_max, ctx.lim.steer_jerk_max,
                      ctx.params.dt)


def _zone_rule(params: ControllerParams) -> ZoneRule:
    """Eq. (11)'s zones with the parameters' radius and settling rule."""
    return ZoneRule(params.singular_zone_radius, params.singular_mode == "settle",
                    params.settle_own_hip)


def _bounds(ctx: StepContext, anchor: Sequence[float]) -> SteerRateBounds:
    """Eq. (12), narrowed by the enforced jerk and range limits."""
    state = ctx.state
    return steer_rate_bounds(
        anchor, state.steer_rates, state.steer_accels, ctx.lim.steer,
        fallback_anchor=state.steer_angles if ctx.inp.synced else None,
        accept_roundoff=ctx.params.steer_braking,
    )



def step(
    model: RobotModel,
    params: ControllerParams,
    state: ControllerState,
    twist_des: Sequence[float] | None,
    twist_acc_des: Sequence[float] | None,
    measured: JointState,
) -> tuple[StepOutput, ControllerState]:
    """One control period of the ICR controller (Fig. 2; eqs. 5-16). Never raises.

    ``twist_des``/``twist_acc_des`` are xi_dot*, xi_ddot* in the base frame. Guarantees:

    * a non-finite or malformed command is replaced by zero twist (``COMMAND_REJECTED``): the
      robot brakes to rest through the same limited pipeline;
    * ``twist_des=None`` holds the last command for ``params.command_timeout`` seconds, then
      commands zero twist (``COMMAND_STALE``) until a fresh command arrives;
    * a command faster than ``linear_speed_max``/``angular_speed_max`` is scaled down
      uniformly, keeping its ICR (``COMMAND_SATURATED``);
    * a malformed, non-finite, inconsistent or frozen measurement is replaced by the
      controller's own reference (``MEASUREMENT_FAULT`` / ``_INCONSISTENT`` /
      ``ENCODER_FROZEN``); a fault lasting longer than ``measurement_timeout`` also commands
      zero twist (``MEASUREMENT_TIMEOUT``) until the measurements are sane again.

    Whatever the inputs, the steer commands stay within the eq. (12) range (rate and
    acceleration limits) because each increment is clamped to it last; the enabled jerk,
    range and drive limits hold too, every fallback braking within them; a wheel measured
    beyond a steer stop is steered back inside within them (``STEER_BEYOND_STOP``).
    """
    hips, dt = model.hip_positions, params.dt
    lim = enforced_limits(model, params.dt, params.limits)

    # Guards (beyond the paper): the command, the measurement and eq. (6), the anchor angles.
    inp = _guarded_inputs(model, params, state, twist_des, twist_acc_des, measured)
    twist_cmd, twist_acc_cmd, anchor, status = inp.twist, inp.twist_acc, inp.anchor, inp.status

    # Eqs. (7)-(14): the ICR stages, on the plane (the paper) or the projective plane.
    ctx = StepContext(model, params, state, inp, lim, sphere_length(hips))
    ic = _icr_stages(ctx, ICR_SPACES[params.icr_space], twist_cmd, twist_acc_cmd, anchor)
    anchor, rates = ic.anchor, ic.rates
    betas = [a + dt * r for a, r in zip(anchor, rates)]

    # Eq. (15), then eq. (16) at beta_ref (without the dropped wheel if asked), eq. (5).
    if ic.unwind:
        twist_cmd, twist_acc_cmd = ZERO_TWIST, ZERO_TWIST  # bring the base to rest
    stopping = twist_cmd == ZERO_TWIST
    stall_age = 0.0
    d, rw = model.steer_offset, model.wheel_radius
    prev_rolling = rolling_rates(state.drive_rates, state.steer_rates, d, rw)
    if stopping and lim.stop_decel > 0.0:
        # Beyond the paper: a stop brakes along the ICR at the drive limit, not by eq. (15).
        xi_init = braking_twist(state.twist, prev_rolling, lim.stop_decel, dt)
    else:
        xi_init = twist_init(
            state.twist, twist_cmd, inp.twist_measured, params.twist_gain, dt,
            twist_acc_cmd if params.twist_feedforward else None,
        )
        if params.twist_correction_max != math.inf:
            xi_init, held = bound_twist_correction(xi_init, state.twist, twist_cmd,
                                                   params.twist_correction_max, ctx.length)
            if held and stall_judged(twist_cmd, ctx.length):
                stall_age = state.stall_age + dt
                if stall_age > params.stall_time + TIME_ROUNDOFF:
                    status |= Status.TWIST_STALLED
    f_rows, g_rows = wheel_rows(model, betas)
    rows = _projection_rows(ctx, g_rows, ic)
    twist = project_to_null_space(rows, xi_init, params.projection_damping)
    if params.twist_correction_max != math.inf and not stopping:
        twist = pull_to_band(twist, state.twist, twist_cmd, params.twist_correction_max,
                             ctx.length, lim.stop_decel * rw * dt)
    if ic.orientation is not None and pj.against(twist, state.twist, twist_cmd):
        # Beyond the paper: on an ICR path that keeps the drives' direction, eq. (16) would
        # translate against both the base's motion and the command (the rotation changing
        # sign before the wheels have turned): the base brakes along its ICR instead, down to
        # a creep that keeps its direction until the wheels have turned.
        twist = project_to_null_space(
            rows, braking_twist(state.twist, prev_rolling, lim.stop_decel, dt,
                                creep=CREEP_SHARE * twist_speed(twist_cmd, ctx.length),
                                length=ctx.length),
            params.projection_damping)
    drives = drive_rates_from_rows(f_rows, rates, twist, d, rw)
    if overflowed(twist, drives):
        status |= Status.NUMERIC_OVERFLOW
        twist = ZERO_TWIST
        drives = drive_rates_from_rows(f_rows, rates, twist, d, rw)
    # A zero command (or a timed-out one) lowers the wheels' rolling peak every period (beyond
    # the paper: a stop is a stop whatever the measurements say); then the drive limits.
    capped = False
    if stopping:
        cap = stop_rate_cap(prev_rolling, decel=lim.stop_decel, decay=0.5 * params.twist_gain,
                            dt=dt, wheel_radius=rw)
        twist, drives, capped = cap_rolling_rates(drives, rates, twist, cap, steer_offset=d,
                                                  wheel_radius=rw)
    drive = None
    if lim.drive_limited:
        drive = limit_drive_rates(
            drives, rates, twist, state.drive_rates,
            DriveJoints(d, rw, model.drive_rate_max, model.drive_accel_max, dt), _concurrent(ic),
        )
        twist, drives = drive.twist, drive.drive_rates
    if capped:
        status |= Status.DRIVE_SCALED

    status |= _stage_status(ic, drive)
    return _results(ctx, betas, twist, drives, ic, status, stall_age)


def _concurrent(ic: IcrStages) -> bool:
    """The wheels' lines at beta_ref meet at ICR_next (the QP met it, no wheel dropped, relaxed,
    clamped, braked, unwinding or settling, eq. 16 on those lines): the projected twist is
    rigid, so the drive limits may brake it at their acceleration limit (scale > 1)."""
    return (ic.level in (Status.UNCONSTRAINED, Status.PROJECTED) and ic.projection_angles is None
            and not ic.singular and not ic.dead_end and not ic.beyond_stop and not ic.unwind
            and (ic.clamp is None or not ic.clamp.clamped))


def _stage_status(ic: IcrStages, drive: LimitedDrives | None) -> Status:
    """The status flags of what the stages did (the guards report their own)."""
    status, clamp = ic.level, ic.clamp
    for on, flag in (
        (ic.singular, Status.SINGULAR_ZONE),
        (ic.dead_end, Status.STEER_LIMITED | Status.STEER_CLAMPED),
        (ic.beyond_stop, Status.STEER_BEYOND_STOP),
        (bool(ic.unwind), Status.STEER_UNWINDING),
        (ic.side_switched, Status.SIDE_SWITCHED),
        (ic.translation, Status.TRANSLATION),
        (ic.at_hip, Status.ICR_AT_HIP),
        (clamp is not None and clamp.clamped, Status.STEER_CLAMPED),
        (clamp is not None and clamp.limited, Status.STEER_LIMITED),
        (drive is not None and drive.scaled, Status.DRIVE_SCALED),
        (drive is not None and drive.clamped, Status.DRIVE_CLAMPED),
    ):
        if on:
            status |= flag
    return status


def _results(ctx: StepContext, betas: Sequence[float], twist: Vec3, drives: Sequence[float],
             ic: IcrStages, status: Status, stall_age: float) -> tuple[StepOutput, ControllerState]:
    """The step's output and the state it leaves for the next step."""
    state, inp, rates, inv_dt = ctx.state, ctx.inp, ic.rates, 1.0 / ctx.params.dt
    rates_t, betas_t, drives_t = tuple(rates), tuple(betas), tuple(drives)
    out = StepOutput(
        steer_rates=rates_t,
        drive_rates=drives_t,
        steer_angles=betas_t,
        twist=twist,
        icr_ref=ic.icr_ref,
        icr_next=ic.icr_next,
        status=status,
        icr_desired=ic.icr_desired,
        icr_current=ic.icr_current,
        twist_measured=inp.twist_measured,
    )
    meas = inp.measurement
    return out, ControllerState(
        steer_angles=betas_t,
        steer_rates=rates_t,
        twist=twist,
        drive_rates=drives_t,
        last_command=inp.command.accepted,
        command_age=inp.command.age,
        steer_accels=tuple([(r - p) * inv_dt for r, p in zip(rates, state.steer_rates)]),
        raw_steer_angles=meas.raw_steer_angles,
        unseen_travel=meas.unseen_travel,
        fault_age=inp.fault_age,
        stall_age=stall_age,
        sync_error=inp.sync_error,
    )


@dataclass
class Controller:
    """Stateful holder around :func:`step` (like ruckig's online object).

    Without ``params`` it runs :meth:`ControllerParams.robust`, the configuration a robot is
    driven with (a zero command stops it within the drive deceleration limit whatever the
    measurements, noise is neither motion nor a fault, the motion never runs against the
    command); ``ControllerParams.paper()`` is the paper's formulation.

    The step runs in the compiled core (``swmr._core``, C++17, the same stages, bit-identical
    outputs) when it is built and has every limit of ``params`` (:func:`swmr.native_available`),
    else in Python (:func:`step`); :attr:`backend` says which. ``state`` is the same
    :class:`ControllerState` either way. (For tests and tools: :meth:`on_backend`, and
    ``SWMR_BACKEND=python`` in the environment forces the Python reference.)

    >>> import swmr
    >>> ctrl = swmr.Controller(swmr.robots.mpo700())
    >>> ctrl.reset(steer_angles=[0.0] * 4)
    >>> out = ctrl.step((0.1, 0.0, 0.0), (0.0, 0.0, 0.0))
    >>> max(abs(r) for r in out.steer_rates) <= 2.0
    True
    """

    model: RobotModel
    params: ControllerParams = field(default_factory=ControllerParams.robust)
    state: ControllerState | None = None

    @classmethod
    def on_backend(cls, backend: str, model: RobotModel, params: ControllerParams | None = None,
                   state: ControllerState | None = None) -> "Controller":
        """A controller on ``backend``: ``"auto"`` (what the constructor does), ``"native"``
        (the compiled core, or :class:`SwmrError` saying why not) or ``"python"`` (the Python
        reference step); for tests and tools comparing the two."""
        from .native import BACKENDS

        if not isinstance(backend, str) or backend not in BACKENDS:
            raise ConfigError(f"Controller.on_backend(backend, model, ...): backend = "
                              f"{backend!r:.60}: expected one of {BACKENDS} (the first argument)")
        self = cls.__new__(cls)
        self._backend_choice = backend
        self.__init__(model, ControllerParams.robust() if params is None else params, state)  # type: ignore[misc]
        return self

    def __post_init__(self) -> None:
        if not isinstance(self.model, RobotModel):
            raise ConfigError(f"Controller.model = {self.model!r}: expected a swmr.RobotModel")
        if not isinstance(self.params, ControllerParams):
            raise ConfigError(
                f"Controller.params = {self.params!r}: expected a swmr.ControllerParams"
            )
        self.params.check_against(self.model)
        state = self._state
        self._native = None
        if resolve_backend(self.__dict__.get("_backend_choice", "auto"), self.model,
                           self.params) == "native":
            self._native = compiled_controller(self.model, self.params)
        self.state = state  # into the compiled core, if any

    @property
    def native(self) -> bool:
        """Whether the step runs in the compiled core."""
        return self._native is not None

    @property
    def backend(self) -> str:
        """Where the step runs: ``"native"`` (the compiled core) or ``"python"``."""
        return "native" if self._native is not None else "python"

    def __getstate__(self) -> dict:
        # Copies and pickles carry the fields; the compiled core is rebuilt from them.
        return {"model": self.model, "params": self.params, "state": self.state,
                "backend": self.__dict__.get("_backend_choice", "auto")}

    def __setstate__(self, fields: dict) -> None:
        fields = dict(fields)
        self._backend_choice = fields.pop("backend", "auto")
        self.__init__(**fields)  # type: ignore[misc]

    def reset(self, steer_angles: Sequence[float] | None = None) -> ControllerState:
        """Start at rest with the given measured steer angles [rad] (zeros by default)."""
        self.state = initial_state(self.model, steer_angles)
        return self.state

    def step(
        self,
        twist_des: Sequence[float] | None,
        twist_acc_des: Sequence[float] = (0.0, 0.0, 0.0),
        measured: JointState | None = None,
    ) -> StepOutput:
        """One control period. ``measured=None`` assumes perfect joint tracking.

        Call :meth:`reset` first; without it the controller starts from the measured angles
        (or zeros).
        """
        if self._state is None and not self._started:
            angles = getattr(measured, "steer_angles", None)
            try:
                self.reset(angles)
            except (ConfigError, TypeError, ValueError):
                self.reset()
        if self._native is not None:
            self._state = None  # read from the core on demand
            return self._native.step(twist_des, twist_acc_des, measured)
        state = self._state
        if measured is None:
            measured = state  # perfect tracking: the state has the JointState fields
        out, self._state = step(self.model, self.params, state, twist_des, twist_acc_des, measured)
        return out


def _get_state(self: Controller) -> ControllerState | None:
    if self.__dict__.get("_native") is not None and self._started and self._state is None:
        self._state = self._native.state  # built once per step, when read
    return self._state


def _set_state(self: Controller, state: ControllerState | None) -> None:
    self._state = state
    self._started = state is not None
    native = self.__dict__.get("_native")
    if native is not None and state is not None:
        native.state = state


# ``state`` is a dataclass field (constructor argument, repr, eq) whose value lives in the
# compiled core with the native backend: a property over ``_state``.
Controller.state = property(_get_state, _set_state)  # type: ignore[assignment]
