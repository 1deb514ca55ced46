"""Safe on a real robot (issue 29): each promise of the control step as a property over many
seeded random cases (random robots with 3, 4 and 6 wheels, with and without drive limits and
steer offset, periods of 1-25 ms, random commands then a stop, random measurement faults).

1. a zero command (or a timed-out one) stops the wheels' rolling within the drive deceleration
   time, whatever the measurements; the paper's configuration gets a guard;
2. the output is pulled back into the correction band at the drive deceleration rate;
3. sensor noise is neither a fault nor motion; ``TWIST_STALLED`` fires on a real stall;
4. the translation never runs against the command during a transition;
5. ``DRIVE_CLAMPED`` is an exception (<= 1 % of periods) at full speed;
6. position-only hardware is a supported input;
7. ``Controller(model)`` runs the configuration carrying these guarantees.

The figures are measured with ``benchmarks/safety.py``'s functions where it has them.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import random
import sys
from pathlib import Path

import pytest

import swmr
from swmr.core import kinematics
from swmr.core.limits import stop_deceleration
from swmr.simulation.sensors import SensedPlant, SensorModel

Status = swmr.Status
ZERO = (0.0, 0.0, 0.0)
ROLL_TOL = 1e-9  # [rad/s] a rolling rate this small is 0 (round-off)
STOP_SPEED = 1e-3  # [m/s] the paper guard's "stopped"


def _load_safety():
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "safety.py"
    spec = importlib.util.spec_from_file_location("_swmr_safety_bench", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)  # type: ignore[union-attr]
    return mod


safety = _load_safety()


# ----- random robots, commands, periods ---------------------------------------------------------
def random_robot(rng: random.Random, n: int, drive: str, offset: bool) -> swmr.RobotModel:
    """A random robot with ``n`` wheels; ``drive``: "both" (rate and acceleration limits),
    "rate" (a rate limit only) or "none"; ``offset``: a steer offset of 1-5 cm or 0."""
    base = rng.uniform(0.2, 0.45)
    start = rng.uniform(-math.pi, math.pi)
    hips = []
    for i in range(n):
        a = start + 2.0 * math.pi * i / n + rng.uniform(-0.25, 0.25) * math.pi / n
        rad = base * rng.uniform(0.8, 1.2)
        hips.append((rad * math.cos(a), rad * math.sin(a)))
    r = rng.uniform(0.04, 0.1)
    kw = {}
    if drive in ("both", "rate"):
        kw["drive_rate_max"] = rng.uniform(1.0, 4.0) / r
    if drive == "both":
        kw["drive_accel_max"] = rng.uniform(2.0, 12.0) / r
    if rng.random() < 0.5:
        kw["steer_jerk_max"] = rng.uniform(500.0, 5000.0)
    return swmr.RobotModel(
        name=f"rand{n}-{drive}-{'d' if offset else 'nod'}", hip_positions=hips,
        steer_offset=rng.uniform(0.01, 0.05) if offset else 0.0, wheel_radius=r,
        steer_rate_max=rng.uniform(2.0, 12.0), steer_accel_max=rng.uniform(20.0, 200.0), **kw)


def hip_length(model) -> float:
    return max(math.hypot(*h) for h in model.hip_positions)


def wheel_peak(model, twist) -> float:
    """The fastest wheel's drive rate [rad/s] of ``twist`` by the exact inverse kinematics."""
    return max(abs(p) for p in safety.wheel_rates_of(model, twist))


def random_command(model, rng: random.Random) -> tuple[float, float, float]:
    """A random twist (uniform direction in (vx, vy, L theta_dot)) whose fastest wheel runs at
    20-100 % of drive_rate_max (of 0.5-2 m/s at the rim on a robot without a rate limit)."""
    length = hip_length(model)
    d = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1) / length)
    top = model.drive_rate_max
    if not math.isfinite(top):
        top = rng.uniform(0.5, 2.0) / model.wheel_radius
    s = rng.uniform(0.2, 1.0) * top / wheel_peak(model, d)
    return (d[0] * s, d[1] * s, d[2] * s)


def random_period(rng: random.Random) -> float:
    return round(rng.uniform(0.001, 0.025), 4)


def case_name(model, dt, seed, extra="") -> str:
    return f"[robot {model.name}, dt {dt * 1e3:g} ms, seed {seed}{', ' + extra if extra else ''}]"


def fmt(v) -> str:
    return "(" + ", ".join(f"{x:.3g}" for x in v) + ")"


# ----- measurements -----------------------------------------------------------------------------
class Measure:
    """The controller's measurement of an ideal plant: perfect, through a SensorModel for the
    whole run, or with faults from period ``fault_from`` on: ``"nonfinite"`` (entries replaced
    by nan / +-inf with probability ``p``), ``"missing"`` (None with probability ``p``)."""

    def __init__(self, mode: str, seed: int, fault_from: int = 0, p: float = 1.0, plant=None):
        self.mode, self.fault_from, self.p = mode, fault_from, p
        self.rng = random.Random(seed * 7919 + 1)
        sensors = {
            "perfect": SensorModel.ideal(),
            "drive 0": SensorModel(drive_rate_source="zero"),
            "realistic": SensorModel.realistic(seed=seed),
        }.get(mode, SensorModel.ideal())
        self.sp = SensedPlant(plant or swmr.IdealPlant(), sensors)
        self.k = 0

    def reset(self, model, angles):
        self.n = model.num_wheels
        return self.sp.reset(model, angles)

    @property
    def true_angles(self):
        return self.sp.true_state.steer_angles

    def step(self, steer_rates, drive_rates, dt):
        meas = self.sp.step(steer_rates, drive_rates, dt)
        self.k += 1
        if self.k < self.fault_from or self.rng.random() >= self.p:
            return meas
        if self.mode == "missing":
            return None
        if self.mode == "nonfinite":
            fields = [list(meas.steer_angles), list(meas.steer_rates), list(meas.drive_rates)]
            for _ in range(self.rng.randint(1, 3 * self.n)):
                f = self.rng.randrange(3)
                fields[f][self.rng.randrange(self.n)] = self.rng.choice([math.nan, math.inf, -math.inf])
            return swmr.JointState(*fields)
        return meas


def run(model, params, command, steps: int, measure: Measure, reset_angles=None):
    """``steps`` periods of ``command(k)`` (a twist or None) in closed loop: (outputs, the
    plant's true steer angles after each period)."""
    n = model.num_wheels
    angles = list(reset_angles) if reset_angles is not None else [0.0] * n
    meas = measure.reset(model, angles)
    ctrl = swmr.Controller(model, params)
    ctrl.reset(angles)
    outs, true_angles = [], []
    for k in range(steps):
        out = ctrl.step(command(k), ZERO, meas)
        meas = measure.step(out.steer_rates, out.drive_rates, params.dt)
        outs.append(out)
        true_angles.append(measure.true_angles)
    return outs, true_angles


def rolling(model, out) -> list[float]:
    """|phi_dot_i - d beta_dot_i / r_w| of one output [rad/s]."""
    d, r = model.steer_offset, model.wheel_radius
    return [abs(p - d * b / r) for p, b in zip(out.drive_rates, out.steer_rates)]


def command_sequence(model, rng, dt, t_commands=3.0):
    """2-4 random commands over ``t_commands`` s: (per-period commands, text)."""
    k_total = int(round(t_commands / dt))
    m = rng.randint(2, 4)
    cuts = sorted(rng.sample(range(1, k_total), m - 1))
    cmds = [random_command(model, rng) for _ in range(m)]
    seq = []
    for j, (a, b) in enumerate(zip([0] + cuts, cuts + [k_total])):
        seq += [cmds[j]] * (b - a)
    return seq, " -> ".join(fmt(c) for c in cmds)


def check_stop(model, dt, outs, k0, what) -> list[str]:
    """The stop promise from period ``k0`` (the first period of a zero command): every rolling
    rate (phi_dot - d beta_dot / r_w, the wheel's motion over the ground) 0 within its peak at
    k0 - 1 / decel + dt and until the end, the drives within drive_accel_max; the failures as
    text. (With a steer offset the drive also turns to steer the wheel: that part stops with
    the steering.)"""
    bad = []
    decel = stop_deceleration(model)
    phi0 = max(rolling(model, outs[k0 - 1]))
    bound = phi0 / decel + dt
    m = int(math.floor(bound / dt + 1e-6))  # periods allowed (a round-off allowance)
    late = [(k, max(rolling(model, outs[k]))) for k in range(k0 + m, len(outs))
            if max(rolling(model, outs[k])) > ROLL_TOL]
    if late:
        k, v = late[0]
        last = max(k for k in range(k0, len(outs)) if max(rolling(model, outs[k])) > ROLL_TOL)
        first_zero = last + 1 if last < len(outs) - 1 else None
        bad.append(f"{what}: rolling rate {v:.3g} rad/s ({v * model.wheel_radius:.3g} m/s) at "
                   f"{(k - k0 + 1) * dt:.3f} s after the stop, bound {bound:.3f} s "
                   f"(rolling peak {phi0:.3g} rad/s, decel {decel:.3g} rad/s^2); "
                   f"{len(late)} late periods; "
                   + (f"zero from {(first_zero - k0) * dt:.3f} s" if first_zero is not None else
                      f"never stopped (end {max(rolling(model, outs[-1])):.3g} rad/s, twist "
                      f"{fmt(outs[-1].twist)}, status {outs[-1].status!r})"))
    acc = model.drive_accel_max
    if math.isfinite(acc):
        worst, at = 0.0, None
        for k in range(k0, len(outs)):
            for p, q in zip(outs[k].drive_rates, outs[k - 1].drive_rates):
                a = abs(p - q) / dt
                if a > worst:
                    worst, at = a, k
        if worst > acc * (1.0 + 1e-9) + 1e-9:
            bad.append(f"{what}: drive acceleration {worst:.4g} rad/s^2 > drive_accel_max {acc:.4g} "
                       f"at {(at - k0) * dt:.3f} s after the stop")
    return bad


# ----- 1. a zero command stops ------------------------------------------------------------------
MODES = ("perfect", "drive 0", "realistic", "nonfinite", "missing")
ROBOT_KINDS = [(n, drive, off) for n in (3, 4, 6) for drive in ("both", "rate", "none") for off in (True, False)]


def stop_case(seed: int, mode: str):
    rng = random.Random(1000 * MODES.index(mode) + seed)
    n, drive, off = ROBOT_KINDS[(seed * 7 + MODES.index(mode) * 5) % len(ROBOT_KINDS)]
    model = random_robot(rng, n, drive, off)
    dt = random_period(rng)
    return rng, model, dt


@pytest.mark.parametrize("mode", MODES)
def test_zero_command_stops_robust(mode):
    """robust(): after 3 s of random commands a zero command brings every rolling rate to 0
    within max|phi_dot| / drive deceleration + one period, and it stays 0 (1 s more), braking
    within drive_accel_max, whatever the measurements."""
    failures = []
    for seed in range(6):
        rng, model, dt = stop_case(seed, mode)
        seq, text = command_sequence(model, rng, dt)
        k0 = len(seq)
        decel = stop_deceleration(model)
        # Enough periods for the slowest stop the commands allow, and 1 s more.
        top = max(wheel_peak(model, c) for c in set(seq)) * 1.5 + 1.0
        steps = k0 + int(math.ceil((top / decel + 1.0) / dt)) + 2
        meas = Measure(mode, seed, fault_from=k0, p=rng.choice([0.5, 1.0]))
        outs, _ = run(model, swmr.ControllerParams.robust(dt=dt), lambda k: seq[k] if k < k0 else ZERO,
                      steps, meas)
        failures += check_stop(model, dt, outs, k0, f"{case_name(model, dt, seed, mode)} {text} then 0")
    assert not failures, "\n".join(failures)


def test_timed_out_command_stops_robust():
    """robust(): None commands after random ones: once command_timeout has passed (COMMAND_STALE)
    the same stop as a zero command, whatever the measurements."""
    failures = []
    for seed in range(8):
        mode = MODES[seed % len(MODES)]
        rng = random.Random(5000 + seed)
        n, drive, off = ROBOT_KINDS[(seed * 5 + 3) % len(ROBOT_KINDS)]
        model = random_robot(rng, n, drive, off)
        dt = random_period(rng)
        params = swmr.ControllerParams.robust(dt=dt, command_timeout=rng.choice([0.1, 0.25, 0.5]))
        seq, text = command_sequence(model, rng, dt)
        k0 = len(seq)
        top = max(wheel_peak(model, c) for c in set(seq)) * 1.5 + 1.0
        steps = k0 + int(math.ceil((params.command_timeout + top / stop_deceleration(model) + 1.0) / dt)) + 3
        meas = Measure(mode, seed, fault_from=k0, p=rng.choice([0.5, 1.0]))
        outs, _ = run(model, params, lambda k: seq[k] if k < k0 else None, steps, meas)
        what = f"{case_name(model, dt, seed, mode)} {text} then None (timeout {params.command_timeout} s)"
        ks = next((k for k in range(k0, steps) if outs[k].status & Status.COMMAND_STALE), None)
        if ks is None or (ks - k0) * dt > params.command_timeout + dt + 1e-9:
            failures.append(f"{what}: COMMAND_STALE "
                            + ("never" if ks is None else f"only after {(ks - k0) * dt:.3f} s"))
            continue
        failures += check_stop(model, dt, outs, ks, what)
    assert not failures, "\n".join(failures)


def test_zero_command_guard_paper():
    """paper(): at a zero command the rolling peak never grows from one period to the next,
    whatever the measurements, and falls below 1 mm/s within ln(v0 / 1 mm/s) / (K_p / 2) + 1 s."""
    failures = []
    for seed in range(10):
        mode = MODES[seed % len(MODES)]
        rng = random.Random(9000 + seed)
        n, drive, off = ROBOT_KINDS[(seed * 11 + 1) % len(ROBOT_KINDS)]
        model = random_robot(rng, n, drive, off)
        dt = random_period(rng)
        params = swmr.ControllerParams.paper(dt=dt)
        seq, text = command_sequence(model, rng, dt)
        k0 = len(seq)
        what = f"{case_name(model, dt, seed, mode)} paper, {text} then 0"
        meas = Measure(mode, seed, fault_from=k0, p=rng.choice([0.5, 1.0]))
        # Step by hand: stop a little after the wheels are below 1 mm/s.
        angles = [0.0] * n
        m = meas.reset(model, angles)
        ctrl = swmr.Controller(model, params)
        ctrl.reset(angles)
        prev_peak, limit_k, reached, k = None, None, None, 0
        while True:
            out = ctrl.step(seq[k] if k < k0 else ZERO, ZERO, m)
            m = meas.step(out.steer_rates, out.drive_rates, dt)
            peak = max(rolling(model, out))
            if k == k0 - 1:
                v0 = peak * model.wheel_radius
                limit = (math.log(v0 / STOP_SPEED) / (0.5 * params.twist_gain) if v0 > STOP_SPEED else 0.0) + 1.0
                limit_k = k0 + int(math.ceil(limit / dt))
            if k >= k0:
                if peak > prev_peak * (1.0 + 1e-12) + 1e-12:
                    failures.append(f"{what}: rolling peak grew {prev_peak:.6g} -> {peak:.6g} rad/s at "
                                    f"{(k - k0) * dt:.3f} s after the stop (status {out.status!r})")
                    break
                if reached is None and peak * model.wheel_radius < STOP_SPEED:
                    reached = k
                if reached is not None and k >= reached + int(0.2 / dt):
                    break
                if k >= limit_k:
                    failures.append(f"{what}: wheels still at {peak * model.wheel_radius:.3g} m/s "
                                    f"{(k - k0 + 1) * dt:.2f} s after the stop (v0 {v0:.3g} m/s, bound "
                                    f"{limit:.2f} s; twist {fmt(out.twist)}, status {out.status!r})")
                    break
            prev_peak = peak
            k += 1
    assert not failures, "\n".join(failures)


# ----- 2. the band ------------------------------------------------------------------------------
def test_band_pulls_back_at_drive_deceleration():
    """robust(), drive encoders reading 0: command A for 3 s, then a slower command B: the output
    speed max(|v|, L|w|) is within B's speed x (1 + twist_correction_max) after
    2 excess / (decel r_w) + 5 periods, and stays there: pulled back with the wheels braking at
    the drive deceleration (the fastest wheel moves at up to twice the speed measure, so the
    measure falls at least at half the rim deceleration), not held."""
    failures = []
    for seed in range(8):
        rng = random.Random(300 + seed)
        n, drive, off = ROBOT_KINDS[(seed * 5 + 2) % len(ROBOT_KINDS)]
        if drive == "none":
            drive = "both"
        model = random_robot(rng, n, drive, off)
        dt = random_period(rng)
        params = swmr.ControllerParams.robust(dt=dt)
        band = params.twist_correction_max
        length = hip_length(model)
        a = random_command(model, rng)
        d = random_command(model, rng) if seed % 2 else a  # odd seeds: another direction
        sb = rng.uniform(0.15, 0.7) * safety.twist_speed(a, length)
        sd = safety.twist_speed(d, length)
        b = (d[0] * sb / sd, d[1] * sb / sd, d[2] * sb / sd)
        k0 = int(round(3.0 / dt))
        decel = stop_deceleration(model) * model.wheel_radius  # [m/s^2] at the rim
        top = safety.twist_speed(a, length) * (1.0 + band) * 1.5
        steps = k0 + int(math.ceil((top / decel + 1.0) / dt)) + 4
        outs, _ = run(model, params, lambda k: a if k < k0 else b, steps, Measure("drive 0", seed))
        limit = sb * (1.0 + band)
        excess = max(0.0, safety.twist_speed(outs[k0 - 1].twist, length) - limit)
        # + 5 periods: where B turns the ICR, the turn changes the speed measure too.
        allowed = int(math.ceil(2.0 * excess / decel / dt - 1e-9)) + 5
        what = (f"{case_name(model, dt, seed, 'drive 0')} {fmt(a)} for 3 s then {fmt(b)}: excess at the "
                f"switch {excess:.3g} m/s, allowed {allowed * dt:.3f} s")
        late = [(k, safety.twist_speed(outs[k].twist, length)) for k in range(k0 + allowed, steps)
                if safety.twist_speed(outs[k].twist, length) > limit * (1.0 + 1e-9) + 1e-9]
        if late:
            k, s = late[0]
            failures.append(f"{what}: output speed {s:.4g} m/s > {limit:.4g} m/s at {(k - k0) * dt:.3f} s "
                            f"after the switch ({len(late)} late periods; at the end {fmt(outs[-1].twist)}, "
                            f"speed {safety.twist_speed(outs[-1].twist, length):.4g} m/s, "
                            f"{(steps - k0) * dt:.2f} s after the switch)")
    assert not failures, "\n".join(failures)


# ----- 3. noise is not a fault ------------------------------------------------------------------
def max_window_travel(true_angles, window: int) -> float:
    """The largest steer travel of a wheel in any ``window`` consecutive periods [rad]."""
    worst = 0.0
    for i in range(len(true_angles[0])):
        cum = [0.0]
        for k in range(1, len(true_angles)):
            cum.append(cum[-1] + abs(true_angles[k][i] - true_angles[k - 1][i]))
        for k in range(len(cum)):
            worst = max(worst, cum[min(len(cum) - 1, k + window)] - cum[k])
    return worst


@pytest.mark.parametrize("dt", [0.025, 0.005, 0.002])
@pytest.mark.parametrize("plant", ["ideal", "lag"])
def test_noise_is_not_a_fault_nor_motion(dt, plant):
    """MPO-700, robust(), realistic sensors, a zero command held 6 s: no TWIST_STALLED,
    MEASUREMENT_INCONSISTENT, ENCODER_FROZEN or MEASUREMENT_FAULT on any period, and at most
    0.02 rad of steer travel per wheel in any 3 s."""
    model = swmr.robots.mpo700()
    params = swmr.ControllerParams.robust(dt=dt)
    p = swmr.IdealPlant() if plant == "ideal" else swmr.SteerLagPlant(0.05)
    outs, true_angles = run(model, params, lambda k: ZERO, int(round(6.0 / dt)), Measure("realistic", 1, plant=p))
    what = f"[robot mpo700, dt {dt * 1e3:g} ms, {plant} plant, realistic sensors, seed 1] zero command 6 s"
    flags = {name: sum(1 for o in outs if o.status & getattr(Status, name))
             for name in ("TWIST_STALLED", "MEASUREMENT_INCONSISTENT", "ENCODER_FROZEN", "MEASUREMENT_FAULT")}
    assert all(v == 0 for v in flags.values()), f"{what}: flagged periods {flags} of {len(outs)}"
    travel = max_window_travel(true_angles, int(round(3.0 / dt)))
    assert travel <= 0.02, f"{what}: steer travel {travel:.4f} rad in 3 s > 0.02 rad"


@pytest.mark.parametrize("dt", [0.025, 0.005])
def test_stall_fires_when_the_command_is_not_followed(dt):
    """The drive encoders reading 0 at a 0.5 m/s command: TWIST_STALLED not before stall_time,
    and on every period from stall_time + 1 s on."""
    model = swmr.robots.mpo700()
    params = swmr.ControllerParams.robust(dt=dt)
    cmd = (0.5, 0.0, 0.0)
    outs, _ = run(model, params, lambda k: cmd, int(round(2.5 / dt)), Measure("drive 0", 0))
    what = f"[robot mpo700, dt {dt * 1e3:g} ms, drive encoders 0] command {cmd}"
    flagged = [k for k, o in enumerate(outs) if o.status & Status.TWIST_STALLED]
    assert flagged, f"{what}: TWIST_STALLED never raised in 2.5 s (stall_time {params.stall_time} s)"
    assert flagged[0] * dt >= params.stall_time - dt - 1e-9, (
        f"{what}: TWIST_STALLED at {flagged[0] * dt:.3f} s, before stall_time {params.stall_time} s")
    after = int(math.ceil((params.stall_time + 1.0) / dt))
    missing = [k for k in range(after, len(outs)) if not outs[k].status & Status.TWIST_STALLED]
    assert not missing, f"{what}: TWIST_STALLED not raised at {missing[0] * dt:.3f} s ({len(missing)} periods)"


# ----- 4./5. transitions at full speed ----------------------------------------------------------
PAIR_ROBOTS = {"mpo700": swmr.robots.mpo700, "tri": safety.tri, "frc": safety.frc}
PAIRS = [(a, b) for a in safety.PAIR_DIRECTIONS for b in safety.PAIR_DIRECTIONS if a != b]
SHORT_DT = 0.002
# At 2 ms: the spin -> forward, a spin reversal under translation both ways, and two
# seeded random pairs (all pairs run at the robot's period).
_SHORT_FIXED = [("spin+", "forward"), ("spin-", "forward+spin"), ("forward+spin", "spin-")]
SHORT_PAIRS = _SHORT_FIXED + random.Random(29).sample([p for p in PAIRS if p not in _SHORT_FIXED], 2)
T_A, T_B = 3.0, 2.5  # [s] of A (from rest) and of B


@pytest.fixture(scope="module")
def pair_runs():
    """{(robot, dt): [(a, b, trace, k_switch)]}: all pairs at the robot's period, SHORT_PAIRS
    at 2 ms (there A starts on its own no-skid angles, 1 s from rest to A's speed)."""
    runs = {}
    for name, make in PAIR_ROBOTS.items():
        model = make()
        cmds = {k: safety.full_speed(model, d) for k, d in safety.PAIR_DIRECTIONS.items()}
        for dt, pairs in ((safety.USUAL_DT[name], PAIRS), (SHORT_DT, SHORT_PAIRS)):
            params = swmr.ControllerParams.robust(dt=dt)
            rows = []
            for a, b in pairs:
                ta, angles = T_A, None
                if dt == SHORT_DT:
                    ta = 1.0
                    angles = kinematics.no_skid_steer_angles(model, cmds[a], reference=(0.0,) * model.num_wheels) \
                        if cmds[a] != ZERO else None
                k0 = int(round(ta / dt))
                steps = k0 + int(round(T_B / dt))
                ca, cb = cmds[a], cmds[b]
                outs, _ = run(model, params, lambda k: ca if k < k0 else cb, steps, Measure("perfect", 0),
                              reset_angles=angles)
                tr = safety.Trace(dt)
                for o in outs:
                    tr.cmd.append(ca if len(tr.cmd) < k0 else cb)
                    tr.twist.append(o.twist)
                    tr.steer_angles.append(o.steer_angles)
                    tr.steer_rates.append(o.steer_rates)
                    tr.drive_rates.append(o.drive_rates)
                    tr.status.append(o.status)
                rows.append((a, b, tr, k0))
            runs[(name, dt)] = (model, cmds, rows)
    return runs


def opposing(twists, a, b):
    """benchmarks/safety.py's opposing_figure of these output twists (share of the larger
    commanded speed opposing every non-zero translation among ``a`` and ``b``)."""
    tr = safety.Trace(0.0)
    tr.twist = list(twists)
    return safety.opposing_figure(tr, a, b)


def test_translation_never_against_the_command(pair_runs):
    """After the switch from A to B (full speed, every ordered pair at the robot's period,
    SHORT_PAIRS at 2 ms) no output translation component of more than 5 % of the larger
    commanded speed opposes every non-zero translation among A and B."""
    failures = []
    for (name, dt), (model, cmds, rows) in pair_runs.items():
        for a, b, tr, k0 in rows:
            o = opposing(tr.twist[k0:], cmds[a], cmds[b])  # only after the switch
            if o is not None and o > safety.OPPOSING_MAX:
                k = max(range(k0, len(tr.twist)), key=lambda j: opposing([tr.twist[j]], cmds[a], cmds[b]))
                failures.append(f"[robot {name}, dt {dt * 1e3:g} ms] {a} {fmt(cmds[a])} -> {b} {fmt(cmds[b])}: "
                                f"translation against the command {100 * o:.1f} % > 5 % (output "
                                f"{fmt(tr.twist[k])} at {(k - k0) * dt:.3f} s after the switch)")
    assert not failures, f"{len(failures)} transitions:\n" + "\n".join(failures)


def test_drive_clamped_is_an_exception(pair_runs):
    """Over those transitions (all periods of the runs, pooled per robot and period),
    DRIVE_CLAMPED on <= 1 % of periods."""
    failures = []
    for (name, dt), (model, cmds, rows) in pair_runs.items():
        clamped = periods = 0
        worst = []
        for a, b, tr, k0 in rows:
            g = safety.rigid_figure(tr, model)
            clamped += g["clamped"]
            periods += g["periods"]
            if g["clamped"]:
                worst.append((g["clamped"], f"{a} -> {b}"))
        share = clamped / periods
        if share > safety.CLAMPED_MAX:
            worst.sort(reverse=True)
            failures.append(f"[robot {name}, dt {dt * 1e3:g} ms, {len(rows)} pairs at full speed] DRIVE_CLAMPED "
                            f"on {clamped} of {periods} periods ({100 * share:.2f} % > 1 %); most: "
                            + ", ".join(f"{p} ({c})" for c, p in worst[:6]))
    assert not failures, "\n".join(failures)


# ----- 6. position-only hardware ----------------------------------------------------------------
class PositionOnly(Measure):
    """Perfect positions, with the steer rates and/or the drive speeds left out."""

    def __init__(self, steer_rates, drive_rates):
        super().__init__("perfect", 0)
        self.leave = (steer_rates, drive_rates)

    def _strip(self, m):
        s, d = self.leave
        return swmr.JointState(m.steer_angles, m.steer_rates if s == "keep" else s,
                               m.drive_rates if d == "keep" else d)

    def reset(self, model, angles):
        return self._strip(super().reset(model, angles))

    def step(self, steer_rates, drive_rates, dt):
        return self._strip(self.sp.step(steer_rates, drive_rates, dt))


POSITION_ONLY = [(None, "keep"), ((), "keep"), ("keep", None), ("keep", ()), (None, None), ((), ())]


@pytest.mark.parametrize("steer_rates, drive_rates", POSITION_ONLY)
def test_position_only_hardware(steer_rates, drive_rates):
    """Steer positions without rates and/or without drive speeds (None or ()): no
    MEASUREMENT_FAULT, a 0.3 m/s command followed within 5 % (the output twist over the last
    0.5 s of 3 s), and the stop of test 1."""
    failures = []
    variant = POSITION_ONLY.index((steer_rates, drive_rates))
    for seed in range(3):
        rng = random.Random(700 + seed + 10 * variant)
        n, drive, off = ROBOT_KINDS[(seed * 7 + 4 * variant) % len(ROBOT_KINDS)]
        model = random_robot(rng, n, drive, off)
        dt = random_period(rng)
        ang = rng.uniform(-math.pi, math.pi)
        cmd = (0.3 * math.cos(ang), 0.3 * math.sin(ang), 0.0)
        k0 = int(round(3.0 / dt))
        steps = k0 + int(math.ceil((wheel_peak(model, cmd) * 1.5 / stop_deceleration(model) + 1.0) / dt)) + 2
        outs, _ = run(model, swmr.ControllerParams.robust(dt=dt), lambda k: cmd if k < k0 else ZERO, steps,
                      PositionOnly(steer_rates, drive_rates))
        what = (f"{case_name(model, dt, seed)} JointState(angles, steer_rates={steer_rates!r}, "
                f"drive_rates={drive_rates!r}), {fmt(cmd)} for 3 s then 0")
        faults = [k for k, o in enumerate(outs) if o.status & Status.MEASUREMENT_FAULT]
        if faults:
            failures.append(f"{what}: MEASUREMENT_FAULT on {len(faults)} periods (first at {faults[0] * dt:.3f} s)")
        follow = max(max(abs(x - c) for x, c in zip(o.twist, cmd)) for o in outs[k0 - int(round(0.5 / dt)):k0])
        if follow > 0.05 * 0.3:
            failures.append(f"{what}: the output twist {fmt(outs[k0 - 1].twist)} misses the command by "
                            f"{follow:.3g} > 5 % of 0.3 m/s in the last 0.5 s")
        failures += check_stop(model, dt, outs, k0, what)
    assert not failures, "\n".join(failures)


# ----- 7. the default -----------------------------------------------------------------------------
def test_default_controller_is_the_safe_configuration():
    """Controller(model) without params runs robust(), the configuration with these guarantees;
    the paper's stays one word away."""
    rng = random.Random(77)
    models = [swmr.robots.mpo700(), safety.frc(), random_robot(rng, 3, "both", True)]
    robust = swmr.ControllerParams.robust()
    for model in models:
        got = swmr.Controller(model).params
        differ = [f.name for f in dataclasses.fields(got) if getattr(got, f.name) != getattr(robust, f.name)]
        assert got == robust, (f"[robot {model.name}] Controller(model).params is not "
                               f"ControllerParams.robust(): differs in {', '.join(differ)}")
    assert swmr.ControllerParams.paper() != swmr.ControllerParams.robust()
    # And it stops with the drive encoders reading 0 (the MPO-700 at 0.5 m/s).
    model = swmr.robots.mpo700()
    ctrl = swmr.Controller(model)
    dt = ctrl.params.dt
    meas = Measure("drive 0", 0)
    m = meas.reset(model, [0.0] * 4)
    ctrl.reset([0.0] * 4)
    k0 = int(round(3.0 / dt))
    outs = []
    for k in range(k0 + int(round(2.0 / dt))):
        out = ctrl.step((0.5, 0.0, 0.0) if k < k0 else ZERO, ZERO, m)
        m = meas.step(out.steer_rates, out.drive_rates, dt)
        outs.append(out)
    bad = check_stop(model, dt, outs, k0, f"[robot mpo700, Controller(model), dt {dt * 1e3:g} ms, drive 0] "
                     "(0.5, 0, 0) for 3 s then 0")
    assert not bad, "\n".join(bad)
