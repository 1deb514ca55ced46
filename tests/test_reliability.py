"""Measurement faults, their reporting and recovery; the robust preset; configuration files."""

import math

import numpy as np

import pytest

import swmr
from swmr.core.types import Status
from swmr.simulation.metrics import compute_metrics
from swmr.simulation.trajectories import RandomCommands
from conftest import six_wheel

TOL = 1e-9
CMD = (0.1, 0.05, 0.3)


def _limits_ok(model, dt, rates, prev):
    for r, p in zip(rates, prev):
        assert abs(r) <= model.steer_rate_max + TOL
        assert abs(r - p) / dt <= model.steer_accel_max + TOL


def run(model, faults, params=None, cmd=CMD, steps=120):
    """Closed loop on the ideal plant; ``faults(k, js) -> measurement fed to the controller``."""
    params = params or swmr.ControllerParams()
    ctrl = swmr.Controller(model, params)
    ctrl.reset()
    plant = swmr.IdealPlant()
    js = plant.reset(model, [0.0] * model.num_wheels)
    prev = [0.0] * model.num_wheels
    outs = []
    for k in range(steps):
        out = ctrl.step(cmd, None, faults(k, js))
        assert all(math.isfinite(v) for v in out.steer_rates + out.drive_rates + out.twist)
        _limits_ok(model, params.dt, out.steer_rates, prev)
        prev = out.steer_rates
        outs.append(out)
        js = plant.step(out.steer_rates, out.drive_rates, params.dt)
    return outs


def test_two_pi_jump_is_unwrapped_and_changes_nothing(mpo700):
    clean = run(mpo700, lambda k, js: js)
    wrapped = run(mpo700, lambda k, js: swmr.JointState(
        [b + (2 * math.pi if k >= 40 else 0.0) for b in js.steer_angles], js.steer_rates, js.drive_rates))
    assert Status.MEASUREMENT_WRAPPED in wrapped[50].status
    assert not wrapped[50].status & (Status.MEASUREMENT_INCONSISTENT | Status.MEASUREMENT_FAULT)
    for a, b in zip(clean, wrapped):
        assert a.steer_rates == pytest.approx(b.steer_rates, abs=1e-9)
        assert a.drive_rates == pytest.approx(b.drive_rates, abs=1e-9)


def test_encoder_reporting_modulo_two_pi_is_fine(mpo700):
    """Encoders that report angles in (-pi, pi] drive the same as continuous ones."""
    clean = run(mpo700, lambda k, js: js, cmd=(0.0, 0.0, 0.8), steps=200)
    modded = run(mpo700, lambda k, js: swmr.JointState(
        [math.remainder(b, 2 * math.pi) for b in js.steer_angles], js.steer_rates, js.drive_rates),
        cmd=(0.0, 0.0, 0.8), steps=200)
    assert clean[-1].twist == pytest.approx(modded[-1].twist, abs=1e-9)


def test_pi_jump_is_reported_and_recovered(mpo700):
    def faults(k, js):
        if 40 <= k < 45:
            return swmr.JointState([b + math.pi for b in js.steer_angles], js.steer_rates, js.drive_rates)
        return js

    outs = run(mpo700, faults)
    assert all(Status.MEASUREMENT_INCONSISTENT in o.status for o in outs[40:45])
    assert not any(Status.MEASUREMENT_INCONSISTENT in o.status for o in outs[45:])
    assert Status.MEASUREMENT_TIMEOUT not in outs[44].status  # 0.125 s < measurement_timeout
    # The drive commands do not reverse during the glitch (a pi jump read as real would).
    for o_prev, o in zip(outs[39:45], outs[40:46]):
        for a, b in zip(o_prev.drive_rates, o.drive_rates):
            assert abs(a - b) < 0.5


def test_frozen_encoder_is_detected_then_stops_then_recovers(mpo700):
    frozen = {}

    def faults(k, js):
        if 30 <= k < 90:
            frozen.setdefault("v", js.steer_angles[0])
            return swmr.JointState((frozen["v"],) + js.steer_angles[1:], js.steer_rates, js.drive_rates)
        return js

    outs = run(mpo700, faults, cmd=(0.0, 0.0, 0.8), steps=200)
    flagged = [k for k, o in enumerate(outs) if Status.ENCODER_FROZEN in o.status or Status.MEASUREMENT_INCONSISTENT in o.status]
    assert flagged and 30 <= flagged[0] <= 40
    stopped = [k for k, o in enumerate(outs) if Status.MEASUREMENT_TIMEOUT in o.status]
    assert stopped and stopped[0] <= flagged[0] + 21  # 0.5 s at 25 ms
    # While stopped the twist decays toward zero (the stop goes through the limited pipeline).
    assert abs(outs[89].twist[2]) < abs(outs[stopped[0]].twist[2])
    # After the encoder comes back the fault clears and the rotation resumes.
    assert not outs[-1].status & (Status.ENCODER_FROZEN | Status.MEASUREMENT_TIMEOUT | Status.MEASUREMENT_INCONSISTENT)
    assert outs[-1].twist[2] == pytest.approx(0.8, abs=0.05)


def test_nan_measurement_uses_reference_and_times_out(mpo700):
    outs = run(mpo700, lambda k, js: swmr.JointState([math.nan] * 4) if k >= 20 else js, steps=60)
    assert Status.MEASUREMENT_FAULT in outs[25].status
    assert Status.MEASUREMENT_TIMEOUT not in outs[25].status
    assert Status.MEASUREMENT_TIMEOUT in outs[59].status


def test_checks_can_be_disabled(mpo700):
    params = swmr.ControllerParams(measurement_tolerance=math.inf, encoder_freeze_angle=math.inf)
    outs = run(mpo700, lambda k, js: swmr.JointState([b + math.pi for b in js.steer_angles], js.steer_rates,
                                                      js.drive_rates) if k == 40 else js, params=params)
    assert not any(o.status & Status.MEASUREMENT_INCONSISTENT for o in outs)


def test_reference_anchoring_never_freezes_under_lag():
    """PAPER_NOTES: on the 6-wheel robot with a 50 ms lag, measured anchoring makes the QP
    infeasible most of the time and freezes the robot; the internal reference removes it."""
    model = six_wheel()
    traj = RandomCommands(model, duration=100.0, seed=2)
    paper = compute_metrics(swmr.simulate(model, traj, plant="lag"), model)
    robust = compute_metrics(swmr.simulate(model, traj, params=swmr.ControllerParams(anchor="reference"),
                                           plant="lag"), model)
    assert paper["frozen_fraction"] > 0.05
    assert robust["frozen_fraction"] == 0.0
    assert robust["status_counts"]["RELAXED"] < 0.01 * robust["steps"]


def test_robust_preset_fields_and_overrides():
    p = swmr.ControllerParams.robust()
    assert (p.anchor, p.singular_mode, p.icr_space) == ("reference", "settle", "projective")
    assert p.twist_feedforward and swmr.core.limits.DriveLimits() in p.limits
    assert any(isinstance(lim, swmr.core.limits.SteerJerk) for lim in p.limits)
    assert swmr.ControllerParams.robust(dt=0.01).dt == 0.01
    assert swmr.ControllerParams.paper() == swmr.ControllerParams()
    with pytest.raises(swmr.ConfigError, match="anchor"):
        swmr.ControllerParams(anchor="measurd")
    with pytest.raises(swmr.ConfigError, match="twist_feedforward"):
        swmr.ControllerParams(twist_feedforward="yes")
    with pytest.raises(swmr.ConfigError, match="measurement_tolerance"):
        swmr.ControllerParams(measurement_tolerance=0.0)


def test_params_toml_round_trip_and_did_you_mean(tmp_path):
    p = swmr.ControllerParams.robust(dt=0.01)
    path = tmp_path / "ctrl.toml"
    path.write_text(swmr.formats.io.params_to_toml(p))
    assert swmr.formats.io.load_params(path) == p
    path.write_text('preset = "robust"\ntwist_gian = 3.0\n')
    with pytest.raises(swmr.ConfigError, match="did you mean 'twist_gain'"):
        swmr.formats.io.load_params(path)
    path.write_text('preset = "fast"\n')
    with pytest.raises(swmr.ConfigError, match="preset"):
        swmr.formats.io.load_params(path)
    path.write_text('twist_gain = -1.0\n')
    with pytest.raises(swmr.ConfigError, match="twist_gain = -1.0"):
        swmr.formats.io.load_params(path)


@pytest.mark.parametrize("cmd", [(0.2, 0.1, 0.0), (0.0, -0.3, 0.0), (-0.25, 0.05, 0.0)])
def test_robust_pure_translation_is_straight(mpo700, cmd):
    """Paper mode drives a translation as an arc of radius R_inf (theta_dot = v / 10 m);
    robust steers the wheels parallel once they are far, so theta_dot is exactly 0."""
    outs = {}
    for name, params in (("paper", swmr.ControllerParams()), ("robust", swmr.ControllerParams.robust())):
        ctrl = swmr.Controller(mpo700, params)
        ctrl.reset()
        for _ in range(200):
            outs[name] = ctrl.step(cmd)
    v = math.hypot(cmd[0], cmd[1])
    assert abs(outs["paper"].twist[2]) > 0.5 * v / 10.0
    assert outs["robust"].twist == pytest.approx(cmd, abs=1e-6)
    assert Status.TRANSLATION in outs["robust"].status


def test_robust_never_stays_frozen_on_the_lag_stress_run(mpo700):
    """The paper's QP freezes the base for good on this run; robust() stops the base only while
    its wheels turn to a command whose rotation reverses (the direction rule: braking to a
    creep instead of driving against the command), each time for at most the time a wheel
    needs to turn half a turn at steer_rate_max, then follows."""
    traj = RandomCommands(mpo700, duration=250.0, seed=0)
    paper = compute_metrics(swmr.simulate(mpo700, traj, plant="lag"), mpo700)
    log = swmr.simulate(mpo700, traj, params=swmr.ControllerParams.robust(), plant="lag")
    robust = compute_metrics(log, mpo700)
    assert paper["frozen_fraction"] > 0.01
    # measured: 3.3 % of this run's periods, in stretches of at most 1 s (paper: 3.2 %)
    assert robust["frozen_fraction"] < 0.05
    moving = np.linalg.norm(log["twist_des"], axis=1) > 1e-3
    stopped = np.linalg.norm(log["twist_ref"], axis=1) < 1e-6
    longest = run = 0
    for frozen in moving & stopped:
        run = run + 1 if frozen else 0
        longest = max(longest, run)
    assert longest * float(log.t[1] - log.t[0]) <= math.pi / mpo700.steer_rate_max + 0.5
