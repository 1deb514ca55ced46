"""A lower bound for the controller step in CPython: the paper's arithmetic alone, unrolled.

``make_floor_step(model, params)`` returns ``floor_step(state, twist_des, twist_acc_des)`` for
a 4-wheel robot in the paper's configuration. It is straight-line code (no loops, no calls
but math functions, every per-wheel quantity a local variable) doing only what one step
must compute on its cheapest path:

* eq. (6) odometry by the damped normal equations (measured = the state: ideal tracking);
* eqs. (7), (8) the desired ICR and its rate; eq. (9) the current ICR (pair search and the
  axle-line intersection); eq. (10) ICR_ref; eq. (12) the steer-rate ranges; the wedge sides;
* the reachability of ICR_ref by every wheel (eqs. 13, 14), which makes ICR_next = ICR_ref;
* eq. (15) and the projection of eq. (16); eq. (5) the drive rates; the two result objects.

It leaves out the command and measurement checks, the hip ordering, the singular zone
(eq. 11), side switching and the QP: it *declines* (returns None) every step that would need
them, i.e. ICR_curr within ``side_switch_radius`` of a hip, parallel wheels, ICR_ref outside
a wedge, or a non-finite result. Where it answers, the answer is the controller's, bit for
bit (``check_against_controller``). Its time is therefore below what any pure-Python
implementation of the full step can take on the same steps; ``run.py`` reports it next to
the step.

Benchmark code, not part of the package: readable for what it measures, not a second
implementation to maintain (nothing in ``swmr`` calls it). It repeats inline, on purpose, the
3x3 Cholesky solve of ``kinematics.damped_least_squares`` (twice: eqs. 6 and 16) and the pair
search of ``icr.current_icr``: the absence of those calls and loops is what it measures. The
bit-for-bit check against the step (and its test) catches any drift from them.
"""

from __future__ import annotations

import math

import swmr
from swmr import controller as ctl


def make_floor_step(model: swmr.RobotModel, params: swmr.ControllerParams):
    """The unrolled N = 4 step for ``model`` and ``params`` (paper configuration only)."""
    if model.num_wheels != 4:
        raise ValueError(f"the floor kernel is unrolled for 4 wheels, not {model.num_wheels}")
    if params != swmr.ControllerParams(dt=params.dt):
        raise ValueError("the floor kernel implements the paper's configuration only")
    if model.has_steer_range:
        raise ValueError("the floor kernel has no steer stops")
    (h0x, h0y), (h1x, h1y), (h2x, h2y), (h3x, h3y) = model.hip_positions
    hips = model.hip_positions
    cos, sin, atan2, tanh, sqrt = math.cos, math.sin, math.atan2, math.tanh, math.sqrt
    isfinite, hypot = math.isfinite, math.hypot
    d, rw = model.steer_offset, model.wheel_radius
    dt = params.dt
    inv_dt = 1.0 / dt
    pi = math.pi
    half_pi = 0.5 * pi
    r_inf, eps, v_max = params.icr_radius_max, params.icr_eps, params.icr_rate_max
    lam, kp = params.icr_gain, params.twist_gain
    beta_th, r_switch = params.parallel_threshold, params.side_switch_radius
    vmax, amax = model.steer_rate_max, model.steer_accel_max
    adt = amax * dt
    reg_odo, reg_proj = params.odometry_damping ** 2, params.projection_damping ** 2
    unconstrained = swmr.Status.UNCONSTRAINED
    StepOutput, ControllerState = ctl.StepOutput, ctl.ControllerState

    def floor_step(state, twist_des, twist_acc_des):
        vx, vy, w = twist_des
        ax, ay, aw = twist_acc_des
        b0, b1, b2, b3 = state.steer_angles
        q0, q1, q2, q3 = state.steer_rates
        p0, p1, p2, p3 = state.drive_rates

        # Eq. (6): F rows (eq. 1), right-hand side, damped normal equations, Cholesky.
        c0, s0, c1, s1 = cos(b0), sin(b0), cos(b1), sin(b1)
        c2, s2, c3, s3 = cos(b2), sin(b2), cos(b3), sin(b3)
        f0, f1 = d - h0y * c0 + h0x * s0, d - h1y * c1 + h1x * s1
        f2, f3 = d - h2y * c2 + h2x * s2, d - h3y * c3 + h3x * s3
        y0, y1, y2, y3 = rw * p0 - d * q0, rw * p1 - d * q1, rw * p2 - d * q2, rw * p3 - d * q3
        a00 = c0 * c0 + c1 * c1 + c2 * c2 + c3 * c3
        a01 = c0 * s0 + c1 * s1 + c2 * s2 + c3 * s3
        a02 = c0 * f0 + c1 * f1 + c2 * f2 + c3 * f3
        a11 = s0 * s0 + s1 * s1 + s2 * s2 + s3 * s3
        a12 = s0 * f0 + s1 * f1 + s2 * f2 + s3 * f3
        a22 = f0 * f0 + f1 * f1 + f2 * f2 + f3 * f3
        g0 = c0 * y0 + c1 * y1 + c2 * y2 + c3 * y3
        g1 = s0 * y0 + s1 * y1 + s2 * y2 + s3 * y3
        g2 = f0 * y0 + f1 * y1 + f2 * y2 + f3 * y3
        l00 = sqrt(a00 + reg_odo)
        l10, l20 = a01 / l00, a02 / l00
        l11 = sqrt(max(a11 + reg_odo - l10 * l10, reg_odo))
        l21 = (a12 - l20 * l10) / l11
        l22 = sqrt(max(a22 + reg_odo - l20 * l20 - l21 * l21, reg_odo))
        z0 = g0 / l00
        z1 = (g1 - l10 * z0) / l11
        z2 = (g2 - l20 * z0 - l21 * z1) / l22
        m2 = z2 / l22
        m1 = (z1 - l21 * m2) / l11
        m0 = (z0 - l10 * m1 - l20 * m2) / l00

        # Eqs. (7), (8), component saturation.
        den = w + (eps if w >= 0.0 else -eps)
        dx_, dy_ = -vy / den, vx / den
        ix, iy = r_inf * tanh(dx_ / r_inf), r_inf * tanh(dy_ / r_inf)
        den = w * w + eps
        rx = v_max * tanh(((-ay * w + vy * aw) / den) / v_max)
        ry = v_max * tanh(((ax * w - vx * aw) / den) / v_max)

        # Eq. (9): the pair of axle lines differing most, intersected.
        best, bi, bj = -1.0, 0, 1
        for i, j, x in ((0, 1, b0 - b1), (0, 2, b0 - b2), (0, 3, b0 - b3),
                        (1, 2, b1 - b2), (1, 3, b1 - b3), (2, 3, b2 - b3)):
            if -half_pi < x < half_pi:
                diff = x if x >= 0.0 else -x
            else:
                diff = abs(x - pi * round(x / pi))
            if diff > best:
                best, bi, bj = diff, i, j
        if best < beta_th:
            return None  # parallel wheels
        angles = state.steer_angles
        ci, si = cos(angles[bi]), sin(angles[bi])
        cj, sj = cos(angles[bj]), sin(angles[bj])
        det = ci * sj - si * cj
        if det == 0.0:
            return None
        (hix, hiy), (hjx, hjy) = hips[bi], hips[bj]
        ui, uj = ci * hix + si * hiy, cj * hjx + sj * hjy
        cx = min(max((ui * sj - si * uj) / det, -r_inf), r_inf)
        cy = min(max((ci * uj - cj * ui) / det, -r_inf), r_inf)
        if (hypot(cx - h0x, cy - h0y) < r_switch or hypot(cx - h1x, cy - h1y) < r_switch
                or hypot(cx - h2x, cy - h2y) < r_switch or hypot(cx - h3x, cy - h3y) < r_switch):
            return None  # near a hip: singular zone (eq. 11) or side switching

        # Eq. (10).
        ex = cx + dt * (rx + lam * (ix - cx))
        ey = cy + dt * (ry + lam * (iy - cy))

        # Eq. (12) and the sides of ICR_curr (True: the positive axle ray).
        e0 = -s0 * (cx - h0x) + c0 * (cy - h0y) >= 0.0
        e1 = -s1 * (cx - h1x) + c1 * (cy - h1y) >= 0.0
        e2 = -s2 * (cx - h2x) + c2 * (cy - h2y) >= 0.0
        e3 = -s3 * (cx - h3x) + c3 * (cy - h3y) >= 0.0
        qc0 = -vmax if q0 < -vmax else (vmax if q0 > vmax else q0)
        qc1 = -vmax if q1 < -vmax else (vmax if q1 > vmax else q1)
        qc2 = -vmax if q2 < -vmax else (vmax if q2 > vmax else q2)
        qc3 = -vmax if q3 < -vmax else (vmax if q3 > vmax else q3)

        # ICR_ref in every wedge: eqs. (13), (14) toward it within the eq. (12) range, same side.
        if not isfinite(ex + ey):
            return None
        t = atan2(ey - h0y, ex - h0x) - half_pi - b0
        k = round(t / pi)
        r0 = (t - pi * k) * inv_dt
        if not max(qc0 - adt, -vmax) <= r0 <= min(qc0 + adt, vmax) or (k & 1) == e0:
            return None
        t = atan2(ey - h1y, ex - h1x) - half_pi - b1
        k = round(t / pi)
        r1 = (t - pi * k) * inv_dt
        if not max(qc1 - adt, -vmax) <= r1 <= min(qc1 + adt, vmax) or (k & 1) == e1:
            return None
        t = atan2(ey - h2y, ex - h2x) - half_pi - b2
        k = round(t / pi)
        r2 = (t - pi * k) * inv_dt
        if not max(qc2 - adt, -vmax) <= r2 <= min(qc2 + adt, vmax) or (k & 1) == e2:
            return None
        t = atan2(ey - h3y, ex - h3x) - half_pi - b3
        k = round(t / pi)
        r3 = (t - pi * k) * inv_dt
        if not max(qc3 - adt, -vmax) <= r3 <= min(qc3 + adt, vmax) or (k & 1) == e3:
            return None
        n0, n1, n2, n3 = b0 + dt * r0, b1 + dt * r1, b2 + dt * r2, b3 + dt * r3

        # Eq. (15).
        pv0, pv1, pv2 = state.twist
        x0 = pv0 + dt * kp * (vx - m0)
        x1 = pv1 + dt * kp * (vy - m1)
        x2 = pv2 + dt * kp * (w - m2)

        # Eq. (16): G rows (eq. 2) at beta_ref, G xi_init, damped normal equations, Cholesky.
        c0, s0, c1, s1 = cos(n0), sin(n0), cos(n1), sin(n1)
        c2, s2, c3, s3 = cos(n2), sin(n2), cos(n3), sin(n3)
        o0, o1 = -s0, -s1
        o2, o3 = -s2, -s3
        k0, k1 = h0x * c0 + h0y * s0, h1x * c1 + h1y * s1
        k2, k3 = h2x * c2 + h2y * s2, h3x * c3 + h3y * s3
        y0 = o0 * x0 + c0 * x1 + k0 * x2
        y1 = o1 * x0 + c1 * x1 + k1 * x2
        y2 = o2 * x0 + c2 * x1 + k2 * x2
        y3 = o3 * x0 + c3 * x1 + k3 * x2
        a00 = o0 * o0 + o1 * o1 + o2 * o2 + o3 * o3
        a01 = o0 * c0 + o1 * c1 + o2 * c2 + o3 * c3
        a02 = o0 * k0 + o1 * k1 + o2 * k2 + o3 * k3
        a11 = c0 * c0 + c1 * c1 + c2 * c2 + c3 * c3
        a12 = c0 * k0 + c1 * k1 + c2 * k2 + c3 * k3
        a22 = k0 * k0 + k1 * k1 + k2 * k2 + k3 * k3
        g0 = o0 * y0 + o1 * y1 + o2 * y2 + o3 * y3
        g1 = c0 * y0 + c1 * y1 + c2 * y2 + c3 * y3
        g2 = k0 * y0 + k1 * y1 + k2 * y2 + k3 * y3
        l00 = sqrt(a00 + reg_proj)
        l10, l20 = a01 / l00, a02 / l00
        l11 = sqrt(max(a11 + reg_proj - l10 * l10, reg_proj))
        l21 = (a12 - l20 * l10) / l11
        l22 = sqrt(max(a22 + reg_proj - l20 * l20 - l21 * l21, reg_proj))
        z0 = g0 / l00
        z1 = (g1 - l10 * z0) / l11
        z2 = (g2 - l20 * z0 - l21 * z1) / l22
        u2 = z2 / l22
        u1 = (z1 - l21 * u2) / l11
        u0 = (z0 - l10 * u1 - l20 * u2) / l00
        t0, t1, t2 = x0 - u0, x1 - u1, x2 - u2

        # Eq. (5) at beta_ref.
        drives = (
            (c0 * t0 + s0 * t1 + (d - h0y * c0 + h0x * s0) * t2 + d * r0) / rw,
            (c1 * t0 + s1 * t1 + (d - h1y * c1 + h1x * s1) * t2 + d * r1) / rw,
            (c2 * t0 + s2 * t1 + (d - h2y * c2 + h2x * s2) * t2 + d * r2) / rw,
            (c3 * t0 + s3 * t1 + (d - h3y * c3 + h3x * s3) * t2 + d * r3) / rw,
        )
        if not isfinite(t0 + t1 + t2 + drives[0] + drives[1] + drives[2] + drives[3]):
            return None
        rates, betas, twist = (r0, r1, r2, r3), (n0, n1, n2, n3), (t0, t1, t2)
        icr_ref = (ex, ey)
        out = StepOutput(rates, drives, betas, twist, icr_ref, icr_ref, unconstrained,
                         (ix, iy), (cx, cy), (m0, m1, m2))
        return out, ControllerState(
            steer_angles=betas, steer_rates=rates, twist=twist, drive_rates=drives,
            last_command=(vx, vy, w), command_age=0.0,
            steer_accels=((r0 - q0) * inv_dt, (r1 - q1) * inv_dt, (r2 - q2) * inv_dt,
                          (r3 - q3) * inv_dt),
            raw_steer_angles=state.steer_angles, unseen_travel=(0.0, 0.0, 0.0, 0.0),
            fault_age=0.0,
        )

    return floor_step


def covered_steps(model: swmr.RobotModel, params: swmr.ControllerParams, commands):
    """Run the controller over ``commands`` (ideal tracking) and return the (state, twist,
    acc) of the steps the floor kernel answers, after checking each answer equals the
    controller's own (output and next state, every field). Raises AssertionError otherwise."""
    floor_step = make_floor_step(model, params)
    state = ctl.initial_state(model)
    covered = []
    for k, (cmd, acc) in enumerate(commands):
        out, nxt = ctl.step(model, params, state, cmd, acc, state)
        got = floor_step(state, cmd, acc)
        if got is not None:
            if got != (out, nxt):
                raise AssertionError(f"floor kernel differs from swmr.controller.step at step {k}")
            covered.append((state, cmd, acc))
        state = nxt
    return covered


def make_numpy_floor_step(model: swmr.RobotModel, params: swmr.ControllerParams):
    """The same arithmetic as :func:`make_floor_step` vectorised with numpy, for any N: the
    numpy implementation of the step's cheapest path, as a baseline for plain floats. It
    declines the same steps; its sums run in numpy's order, so it agrees with the controller
    to round-off (checked in ``covered_steps_numpy``), not bit for bit. Returns
    ``(steer_rates, drive_rates, twist)`` as tuples of floats, or None."""
    import numpy as np

    if params != swmr.ControllerParams(dt=params.dt):
        raise ValueError("the floor kernel implements the paper's configuration only")
    if model.has_steer_range:
        raise ValueError("the floor kernel has no steer stops")
    hips = np.array(model.hip_positions, dtype=float)
    hx, hy = hips[:, 0].copy(), hips[:, 1].copy()
    n = model.num_wheels
    pi_ = np.triu_indices(n, 1)  # the pairs (i, j), i < j, in the loop order of eq. (9)
    d, rw, dt = model.steer_offset, model.wheel_radius, params.dt
    pi, half_pi = math.pi, 0.5 * math.pi
    r_inf, eps, v_max = params.icr_radius_max, params.icr_eps, params.icr_rate_max
    lam, kp = params.icr_gain, params.twist_gain
    vmax, adt = model.steer_rate_max, model.steer_accel_max * dt
    eye = np.eye(3)
    reg_odo, reg_proj = params.odometry_damping ** 2 * eye, params.projection_damping ** 2 * eye

    def numpy_floor_step(state, twist_des, twist_acc_des):
        vx, vy, w = twist_des
        ax, ay, aw = twist_acc_des
        b = np.array(state.steer_angles)
        q = np.array(state.steer_rates)
        c, s = np.cos(b), np.sin(b)
        f_mat = np.stack((c, s, d - hy * c + hx * s), axis=1)  # F(beta), eq. (1)
        y = rw * np.array(state.drive_rates) - d * q
        m = np.linalg.solve(f_mat.T @ f_mat + reg_odo, f_mat.T @ y)  # eq. (6)
        den = w + (eps if w >= 0.0 else -eps)  # eqs. (7), (8)
        ix, iy = r_inf * math.tanh(-vy / den / r_inf), r_inf * math.tanh(vx / den / r_inf)
        den = w * w + eps
        rx = v_max * math.tanh(((-ay * w + vy * aw) / den) / v_max)
        ry = v_max * math.tanh(((ax * w - vx * aw) / den) / v_max)
        x = b[pi_[0]] - b[pi_[1]]  # eq. (9)
        diff = np.abs(x - pi * np.round(x / pi))
        k = int(np.argmax(diff))
        if diff[k] < params.parallel_threshold:
            return None
        i, j = pi_[0][k], pi_[1][k]
        det = c[i] * s[j] - s[i] * c[j]
        if det == 0.0:
            return None
        ui, uj = c[i] * hx[i] + s[i] * hy[i], c[j] * hx[j] + s[j] * hy[j]
        cx = min(max((ui * s[j] - s[i] * uj) / det, -r_inf), r_inf)
        cy = min(max((c[i] * uj - c[j] * ui) / det, -r_inf), r_inf)
        if np.any(np.hypot(cx - hx, cy - hy) < params.side_switch_radius):
            return None
        ex = cx + dt * (rx + lam * (ix - cx))  # eq. (10)
        ey = cy + dt * (ry + lam * (iy - cy))
        if not math.isfinite(ex + ey):
            return None
        side = -s * (cx - hx) + c * (cy - hy) >= 0.0
        qc = np.clip(q, -vmax, vmax)  # eq. (12)
        t = np.arctan2(ey - hy, ex - hx) - half_pi - b  # eqs. (13), (14)
        kk = np.round(t / pi)
        r = (t - pi * kk) / dt
        odd = (kk.astype(np.int64) & 1) == 1
        if np.any(r < np.maximum(qc - adt, -vmax)) or np.any(r > np.minimum(qc + adt, vmax)) \
                or np.any(odd == side):
            return None
        beta = b + dt * r
        xi = np.array(state.twist) + dt * kp * (np.array((vx, vy, w)) - m)  # eq. (15)
        c, s = np.cos(beta), np.sin(beta)
        g_mat = np.stack((-s, c, hx * c + hy * s), axis=1)  # G(beta_ref), eq. (2)
        gx = g_mat @ xi
        twist = xi - np.linalg.solve(g_mat.T @ g_mat + reg_proj, g_mat.T @ gx)  # eq. (16)
        f_mat = np.stack((c, s, d - hy * c + hx * s), axis=1)
        drives = (f_mat @ twist + d * r) / rw  # eq. (5)
        if not np.all(np.isfinite(drives)) or not np.all(np.isfinite(twist)):
            return None
        return tuple(r.tolist()), tuple(drives.tolist()), tuple(twist.tolist())

    return numpy_floor_step


def covered_steps_numpy(model: swmr.RobotModel, params: swmr.ControllerParams, commands,
                        tol: float = 1e-9):
    """As :func:`covered_steps` for the numpy kernel (any N): the steps it answers, each
    checked against the controller to ``tol`` [rad/s, m/s]. Raises AssertionError otherwise."""
    kernel = make_numpy_floor_step(model, params)
    state = ctl.initial_state(model)
    covered = []
    for k, (cmd, acc) in enumerate(commands):
        out, nxt = ctl.step(model, params, state, cmd, acc, state)
        got = kernel(state, cmd, acc)
        if got is not None:
            ref = (out.steer_rates, out.drive_rates, out.twist)
            err = max(abs(a - b) for g, e in zip(got, ref) for a, b in zip(g, e))
            if err > tol or out.status.qp_level != swmr.Status.UNCONSTRAINED:
                raise AssertionError(f"numpy floor kernel differs from the step at step {k} ({err:.3g})")
            covered.append((state, cmd, acc))
        state = nxt
    return covered
