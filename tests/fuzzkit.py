"""The fault model shared by the Hypothesis fuzz suite and tools/fuzz_long.py, and the wide
profile: random robots and parameters across every range validation accepts, whole-double-range
inputs, both backends in lock step, every enforced limit checked after every step."""

import math
import random
import struct
from collections import Counter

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


# --- the wide profile ---------------------------------------------------------------------

TOL = 1e-9
DOUBLE_EDGES = [0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 1e-300, 1e-10, 1.0, -1.0,
                1e12, -1e12, 1e100, -1e100, 1e155, 1e300, -1e300, 1.7976931348623157e308,
                -1.7976931348623157e308, math.nan, math.inf, -math.inf]


def any_double(rng: random.Random) -> float:
    """A double from the whole range: bit patterns (subnormals to the largest finite, nan,
    inf), the edges, or plausible values."""
    r = rng.random()
    if r < 0.25:
        return struct.unpack("<d", struct.pack("<Q", rng.getrandbits(64)))[0]
    if r < 0.5:
        return rng.choice(DOUBLE_EDGES)
    return rng.uniform(-2.0, 2.0)


def _log_uniform(rng: random.Random, lo: float, hi: float) -> float:
    lo = max(lo, 5e-324)
    hi = min(hi, 1e15)
    if lo >= hi:
        return lo
    x = math.exp(rng.uniform(math.log(lo), math.log(hi)))
    return min(max(x, lo), hi)


def draw_in_range(rng: random.Random, spec, typical: float) -> float:
    """A value of a field with validated range ``spec`` = (low, high, unit, low open, inf
    allowed): either edge (the smallest double above an open low end), inf where allowed,
    log-uniform over the range, or near the field's typical value."""
    lo, hi, _unit, lo_open, inf_ok = spec[:5]
    low = math.nextafter(lo, math.inf) if lo_open else lo
    r = rng.random()
    if r < 0.12:
        return low
    if r < 0.24:
        return math.inf if inf_ok and (hi == math.inf or rng.random() < 0.5) else hi
    if r < 0.5:
        return _log_uniform(rng, low, hi)
    if math.isfinite(typical) and typical > 0.0:
        return min(max(typical * math.exp(rng.uniform(-2.5, 2.5)), low), hi)
    return _log_uniform(rng, low, hi)


def _draw_hips(rng: random.Random, n: int) -> list[tuple[float, float]]:
    scale = math.exp(rng.uniform(math.log(1e-2), math.log(1e3))) if rng.random() < 0.5 else rng.uniform(0.1, 1.0)
    kind = rng.random()
    if kind < 0.3:  # a regular polygon, maybe rotated and shifted
        phase, (cx, cy) = rng.uniform(0, 2 * math.pi), (rng.uniform(-0.3, 0.3) * scale, rng.uniform(-0.3, 0.3) * scale)
        hips = [(cx + scale * math.cos(phase + 2 * math.pi * k / n), cy + scale * math.sin(phase + 2 * math.pi * k / n))
                for k in range(n)]
    elif kind < 0.4:  # almost collinear, or two clusters
        hips = [(rng.uniform(-scale, scale), rng.uniform(-1e-3, 1e-3) * scale + (scale if k == 0 else 0.0))
                for k in range(n)]
    else:
        hips = [(rng.uniform(-scale, scale), rng.uniform(-scale, scale)) for _ in range(n)]
    m = swmr.core.model.HIP_MAX
    return [(min(max(x, -m), m), min(max(y, -m), m)) for x, y in hips]


def _draw_stops(rng: random.Random) -> tuple[float, float]:
    def one() -> float:
        return rng.choice([math.inf, math.inf, 0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi,
                           rng.uniform(0.0, 2 * math.pi), rng.uniform(0.0, 12.0)])

    lo, hi = -one(), one()
    if hi - lo < math.pi:  # the narrowest range validation accepts: pi, 0 inside
        if rng.random() < 0.5:
            hi = lo + math.pi
            if hi - lo < math.pi:
                hi = math.nextafter(hi, math.inf)
        else:
            lo = hi - math.pi
            if hi - lo < math.pi:
                lo = math.nextafter(lo, -math.inf)
    return lo, hi


def draw_model(rng: random.Random) -> swmr.RobotModel:
    """A random robot of 3-12 wheels, every field across the range validation accepts."""
    from swmr.core.model import MODEL_RANGES

    typical = dict(steer_offset=0.03, wheel_radius=0.08, steer_rate_max=2.0, steer_accel_max=20.0,
                   drive_rate_max=20.0, drive_accel_max=60.0, steer_jerk_max=1000.0)
    for _ in range(1000):
        n = rng.randint(3, 12)
        fields = {name: draw_in_range(rng, spec, typical[name]) for name, spec in MODEL_RANGES.items()}
        fields["steer_angle_min"], fields["steer_angle_max"] = _draw_stops(rng)
        try:
            return swmr.RobotModel(hip_positions=_draw_hips(rng, n), **fields)
        except swmr.ConfigError:
            continue
    raise RuntimeError("no valid robot drawn in 1000 tries")


# Fields added after the recorded fuzz findings: drawn from their own generator, seeded by the
# other draws, so every earlier seed still draws the same robots, parameters and commands.
LATE_FIELDS = ("contact_accel_max",)
# The draw's own schema, fixed so every seed draws what it always did: the numeric settings in
# draw order, then the switches. Settings that are now a limit component (jerk_plan_share,
# contact_accel_max, the enforce_* switches) or a choice (exact_translation and
# translation_handover: translation) are drawn as before and mapped by params_fields.
_DRAWN_AFTER = {"jerk_plan_share": "reference_sync_time", "contact_accel_max": "stall_time"}
_DRAWN_RANGES = {"jerk_plan_share": (0.01, 1.0, "", False, False),
                 "contact_accel_max": (0.0, math.inf, " m/s^2", True, True)}
_DRAWN_VALUES = {"jerk_plan_share": (1.0, 0.1), "contact_accel_max": (math.inf, math.inf)}  # paper, robust
_SWITCHES = ("twist_feedforward", "exact_translation", "project_without_dropped",
             "enforce_drive_limits", "enforce_steer_jerk", "enforce_steer_range", "steer_braking",
             "icr_least_squares", "steer_resync", "translation_handover",
             "odometry_reference_rates", "settle_own_hip")


def _drawn_ranges() -> dict:
    from swmr.core.params import PARAM_RANGES

    out = {}
    for name, spec in PARAM_RANGES.items():
        out[name] = spec
        for late, after in _DRAWN_AFTER.items():
            if after == name:
                out[late] = _DRAWN_RANGES[late]
    return out


def params_fields(drawn: dict) -> dict:
    """ControllerParams keyword arguments of drawn (or recorded) settings: the enforce_*
    switches, jerk_plan_share and contact_accel_max as limit components, the boolean pair
    exact_translation / translation_handover as ``translation``, and a setting that would have
    no effect with the others (a ConfigError) at its default, which changes nothing."""
    from swmr.core.limits import DriveLimits, Grip, SteerJerk, SteerRange

    f = dict(drawn)
    limits = []
    share = f.pop("jerk_plan_share", 1.0)
    if f.pop("enforce_steer_jerk", False):
        limits.append(SteerJerk(plan_share=share))
    if f.pop("enforce_steer_range", True):
        limits.append(SteerRange())
    if f.pop("enforce_drive_limits", False):
        limits.append(DriveLimits())
    grip = f.pop("contact_accel_max", math.inf)
    projective = f.get("icr_space", "planar") == "projective"
    if grip != math.inf and projective:
        limits.append(Grip(accel_max=grip))
    if "limits" not in f:
        f["limits"] = tuple(limits)
    if "exact_translation" in f or "translation_handover" in f:
        exact, handover = f.pop("exact_translation", False), f.pop("translation_handover", False)
        f["translation"] = "handover" if exact and handover else "exact" if exact else "saturated"
    idle = {  # setting: (its default, whether it has an effect)
        "odometry_reference_rates": (False, f.get("anchor") == "reference"),
        "reference_sync_time": (math.inf, f.get("anchor") == "reference"),
        "settle_own_hip": (False, f.get("singular_mode") == "settle"),
        "stall_time": (math.inf, f.get("twist_correction_max", math.inf) != math.inf),
        "translation": ("saturated", not projective),
        "icr_least_squares": (False, not projective),
        "icr_saturation": ("component", not projective),
    }
    for name, (default, effective) in idle.items():
        if name in f and not effective:
            f[name] = default
    return f


def decode(x):
    """A recorded sequence's JSON value as the step's input: "nan", "inf", "-inf" as floats,
    {"__bytes__": hex} as bytes and {"__repr__": ...} as an arbitrary non-numeric object (both
    malformed commands or measurements), lists and tables element by element."""
    if isinstance(x, str) and x in ("nan", "inf", "-inf"):
        return float(x)
    if isinstance(x, list):
        return [decode(v) for v in x]
    if isinstance(x, dict):
        if "__bytes__" in x:
            return bytes.fromhex(x["__bytes__"])
        if "__repr__" in x:
            return object()
        return {k: decode(v) for k, v in x.items()}
    return x


def draw_params(rng: random.Random, model: swmr.RobotModel) -> swmr.ControllerParams:
    """ControllerParams with every field drawn: numeric fields across their validated ranges
    (edges, inf where allowed), every choice, every switch and limit; redrawn until it accepts
    ``model`` (check_against)."""
    defaults = swmr.ControllerParams()
    robust = swmr.ControllerParams.robust()

    def value(src, name):
        if name in _DRAWN_VALUES:
            return _DRAWN_VALUES[name][src is robust]
        return getattr(src, name)

    choices = {"icr_saturation": ("component", "norm"), "anchor": ("measured", "reference"),
               "singular_mode": ("push", "settle"), "icr_space": ("planar", "projective")}
    ranges = _drawn_ranges()
    for _ in range(1000):
        base = rng.random()
        fields = {}
        for name, spec in ranges.items():
            if name in LATE_FIELDS:
                continue
            if base < 0.2:  # the paper's or the robust value, the others drawn
                src = defaults if rng.random() < 0.5 else robust
                if rng.random() < 0.5:
                    fields[name] = value(src, name)
                    continue
            typical = value(robust if rng.random() < 0.5 else defaults, name)
            fields[name] = draw_in_range(rng, spec, typical)
        if fields["parallel_threshold"] >= 0.5 * math.pi:
            fields["parallel_threshold"] = math.nextafter(0.5 * math.pi, 0.0)
        for name, options in choices.items():
            fields[name] = rng.choice(options)
        for name in _SWITCHES:
            fields[name] = rng.random() < 0.5
        if rng.random() < 0.5:  # dt: a period a real loop runs at
            fields["dt"] = rng.choice([1e-4, 1e-3, 2e-3, 0.01, 0.025, 0.1, rng.uniform(1e-4, 0.05)])
        late = random.Random(repr(sorted(fields.items())))  # leaves rng's sequence as it was
        for name in LATE_FIELDS:
            fields[name] = draw_in_range(late, ranges[name], value(defaults, name))
        for _ in range(50):
            try:
                params = swmr.ControllerParams(**params_fields(fields))
                params.check_against(model)
                return params
            except swmr.ConfigError as exc:
                text = str(exc)
                if "singular_zone_radius" in text:
                    fields["singular_zone_radius"] = _log_uniform(rng, 1e-12, 0.49 * model.min_hip_distance)
                elif "dt" in text:
                    fields["dt"] = _log_uniform(rng, 1e-4, 1.0)
                else:
                    break
    raise RuntimeError("no valid parameters drawn in 1000 tries")


def _command(rng: random.Random):
    r = rng.random()
    if r < 0.35:
        return tuple(any_double(rng) for _ in range(3))
    if r < 0.7:
        s = rng.choice([1e-6, 0.1, 1.0, 10.0])
        return (rng.uniform(-s, s), rng.uniform(-s, s), rng.uniform(-s, s))
    if r < 0.78:
        return (0.0, 0.0, 0.0)
    if r < 0.85:
        return (rng.uniform(-1, 1), 0.0, 0.0) if rng.random() < 0.5 else (0.0, 0.0, rng.uniform(-1, 1))
    if r < 0.92:
        return None
    if r < 0.96:
        return [rng.uniform(-1, 1) for _ in range(rng.choice([0, 1, 2, 4, 5]))]
    return rng.choice(["abc", 3.0, b"xyz", (1, 2, "x"), object()])


def _derivative(rng: random.Random):
    r = rng.random()
    if r < 0.4:
        return None
    if r < 0.6:
        return (0.0, 0.0, 0.0)
    if r < 0.85:
        return tuple(rng.uniform(-1, 1) for _ in range(3))
    return tuple(any_double(rng) for _ in range(3))


WIDE_FAULTS = ["ok"] * 8 + FAULTS[3:] + ["wild", "beyond", "drift"]


def _measure(rng, kind, js, prev, model):
    n = model.num_wheels
    if kind == "wild":  # entries replaced, each with some probability, by any double
        def field(values):
            return [any_double(rng) if rng.random() < 0.25 else v for v in values]
        return swmr.JointState(field(js.steer_angles), field(js.steer_rates), field(js.drive_rates))
    if kind == "beyond":  # some wheel read beyond a stop
        angles = list(js.steer_angles)
        i = rng.randrange(n)
        side = 1.0 if rng.random() < 0.5 else -1.0
        stop = model.steer_angle_max if side > 0.0 else model.steer_angle_min
        if math.isfinite(stop):
            angles[i] = stop + side * rng.choice([1e-9, 1e-3, 0.05, 0.3, 1.0])
        return swmr.JointState(angles, js.steer_rates, js.drive_rates)
    if kind == "drift":
        return swmr.JointState([b + rng.uniform(-0.05, 0.05) for b in js.steer_angles], js.steer_rates,
                               js.drive_rates)
    return corrupt(kind, js, prev, n, lambda: rng.uniform(-10, 10))


def _initial_angles(rng, model):
    n = model.num_wheels
    r = rng.random()
    if r < 0.4:
        return [0.0] * n
    lo, hi = model.steer_angle_min, model.steer_angle_max
    if r < 0.6 and model.has_steer_range:  # some wheels beyond a stop
        out = []
        for _ in range(n):
            side = 1.0 if math.isfinite(hi) and (rng.random() < 0.5 or not math.isfinite(lo)) else -1.0
            stop = hi if side > 0.0 else lo
            out.append(stop + side * rng.uniform(0.0, 0.3) if rng.random() < 0.5 else 0.0)
        return out
    a, b = max(lo, -4.0), min(hi, 4.0)
    return [rng.uniform(a, b) for _ in range(n)]


def limit_violations(model, params, out, prev_rates, prev_accels, prev_drives):
    """The limits an output exceeds (a list of text), and this step's accelerations.

    Always the steer rate and acceleration (eq. 12); the jerk, range and drive limits when
    ``params`` enforces them. An angle beyond a stop is a violation unless the step reports
    ``STEER_BEYOND_STOP`` (a wheel measured beyond a stop, or unable to stop before it, being
    steered back)."""
    dt = params.dt
    why, accels = [], []
    from swmr.core.limits import enforced_limits

    lim = enforced_limits(model, dt, params.limits)
    jerk = math.isfinite(lim.steer_jerk_max)
    for i, (r, p, a0) in enumerate(zip(out.steer_rates, prev_rates, prev_accels)):
        a = (r - p) / dt
        if abs(r) > model.steer_rate_max * (1 + 1e-12) + TOL:
            why.append(f"wheel {i} rate {r!r}")
        if abs(r - p) > model.steer_accel_max * dt * (1 + 1e-9) + TOL * dt:
            why.append(f"wheel {i} accel {a!r}")
        if jerk and a0 is not None and abs(a - a0) > model.steer_jerk_max * dt * (1 + 1e-9) + 1e-6 * dt:
            why.append(f"wheel {i} jerk {(a - a0) / dt!r}")
        accels.append(a)
    flagged = swmr.Status.STEER_BEYOND_STOP in out.status
    if lim.stops is not None and not flagged:
        for i, b in enumerate(out.steer_angles):
            if not model.steer_angle_min - TOL <= b <= model.steer_angle_max + TOL:
                why.append(f"wheel {i} angle {b!r} beyond a stop, unflagged")
    if any(limit.drive_limited(model) for limit in params.limits):
        for i, (d, p) in enumerate(zip(out.drive_rates, prev_drives)):
            if abs(d) > model.drive_rate_max * (1 + 1e-12) + TOL:
                why.append(f"wheel {i} drive rate {d!r}")
            if abs(d - p) > model.drive_accel_max * dt * (1 + 1e-12) + TOL:
                why.append(f"wheel {i} drive accel {(d - p) / dt!r}")
    return why, accels


def wide_sequence(rng: random.Random, counts: Counter, *, backends=("python", "native"),
                  steps: tuple[int, int] = (20, 400), violations: list | None = None) -> int:
    """One sequence of the wide profile: a drawn robot and parameters, a closed loop through
    an ideal or a lagging plant with faults, commands and measurements from the whole double
    range; with two ``backends`` (``swmr.Controller``'s) both in lock step. Counts into ``counts``: raises,
    non_finite, mismatches, violations (each a step; details appended to ``violations``),
    beyond_stop (steps flagged), and each status flag. Returns the number of steps."""
    model = draw_model(rng)
    params = draw_params(rng, model)
    ctrls = [swmr.Controller.on_backend(b, model, params) for b in backends]
    n = model.num_wheels
    angles = _initial_angles(rng, model)
    for c in ctrls:
        c.reset(angles)
    plant = swmr.IdealPlant() if rng.random() < 0.5 else swmr.SteerLagPlant(rng.choice([1e-3, 0.02, 0.05, 0.3]))
    js = prev_js = plant.reset(model, angles)
    prev_r, prev_a, prev_d = [0.0] * n, [0.0] * n, [0.0] * n
    cmd, acc = _command(rng), None
    length = rng.randint(*steps)
    fault_rate = rng.choice([0.0, 0.02, 0.1, 0.4])
    for k in range(length):
        if rng.random() < 0.15:
            cmd, acc = _command(rng), _derivative(rng)
        kind = rng.choice(WIDE_FAULTS) if rng.random() < fault_rate else "ok"
        meas = _measure(rng, kind, js, prev_js, model)
        results = []
        for c in ctrls:
            try:
                out = c.step(cmd, acc, meas)
            except Exception as exc:  # noqa: BLE001 - counted, reported
                counts["raises"] += 1
                if violations is not None:
                    violations.append(("raise", k, repr(exc), model, params))
                return k + 1
            results.append((out, c.state))
        out = results[0][0]
        if len(results) > 1 and repr(results[0]) != repr(results[1]):
            counts["mismatches"] += 1
            if violations is not None:
                violations.append(("mismatch", k, results, model, params))
            return k + 1
        for flag in swmr.Status:
            if flag in out.status:
                counts[flag.name] += 1
        values = out.steer_rates + out.drive_rates + out.steer_angles + out.twist + out.icr_ref + out.icr_next
        if not all(math.isfinite(v) for v in values):
            counts["non_finite"] += 1
            if violations is not None:
                violations.append(("non-finite", k, out, model, params))
        why, accels = limit_violations(model, params, out, prev_r, prev_a, prev_d)
        if why:
            counts["violations"] += 1
            for kind in {w.split(" ")[2] + (" (drive)" if "drive" in w else "") for w in why}:
                counts["over: " + kind] += 1
            if violations is not None and len(violations) < 1000:
                violations.append(("limit", k, why, model, params))
        prev_r, prev_a, prev_d = out.steer_rates, accels, out.drive_rates
        prev_js = js
        js = plant.step(out.steer_rates, out.drive_rates, params.dt)
    counts["steps"] += length
    return length
