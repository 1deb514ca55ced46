// Mirror of src/swmr/controller.py: Controller::step is controller.step, stage by stage.
#include "swmr/controller.hpp"

#include <cmath>
#include <utility>

#include "swmr/braking.hpp"
#include "swmr/kinematics.hpp"
#include "swmr/pymath.hpp"

namespace swmr {

using pymath::inf;

namespace {
template <class T>
Span<const T> cv(const std::vector<T>& v, std::size_t n) noexcept {
  return {v.data(), n};
}
template <class T>
Span<T> mv(std::vector<T>& v, std::size_t n) noexcept {
  return {v.data(), n};
}
}  // namespace

bool EnforcedLimits::steer_ranged() const noexcept {
  return std::isfinite(steer_angle_min) || std::isfinite(steer_angle_max);
}

bool EnforcedLimits::steer_narrowed() const noexcept {
  return steer_ranged() || std::isfinite(steer_jerk_max);
}

EnforcedLimits enforced_limits(const RobotModel& model, const ControllerParams& params) noexcept {
  const bool ranged = params.enforce_steer_range;
  return {params.enforce_steer_jerk ? model.steer_jerk_max : inf,
          ranged ? model.steer_angle_min : -inf, ranged ? model.steer_angle_max : inf,
          params.enforce_drive_limits &&
              (model.drive_rate_max != inf || model.drive_accel_max != inf)};
}

namespace {

// The status flags of what the stages did (the guards report their own).
Status _stage_status(bool singular, bool dead_end, bool beyond_stop, bool unwinding,
                     Status qp_level, bool side_switched, bool translation, bool at_hip,
                     const limits::ClampReport* clamp, const limits::DriveReport* drive) noexcept {
  Status s = qp_level;
  if (singular) s |= status::SINGULAR_ZONE;
  if (dead_end) s |= status::STEER_LIMITED | status::STEER_CLAMPED;
  if (beyond_stop) s |= status::STEER_BEYOND_STOP;
  if (unwinding) s |= status::STEER_UNWINDING;
  if (side_switched) s |= status::SIDE_SWITCHED;
  if (translation) s |= status::TRANSLATION;
  if (at_hip) s |= status::ICR_AT_HIP;
  if (clamp != nullptr && clamp->clamped) s |= status::STEER_CLAMPED;
  if (clamp != nullptr && clamp->limited) s |= status::STEER_LIMITED;
  if (drive != nullptr && drive->scaled) s |= status::DRIVE_SCALED;
  if (drive != nullptr && drive->clamped) s |= status::DRIVE_CLAMPED;
  return s;
}

}  // namespace

struct Controller::GuardedInputs {
  guards::CommandCheck command;
  bool measurement_good = false;  // MeasurementCheck.steer_angles is not None
  bool raw_given = false;         // MeasurementCheck.raw is not None
  Vec3 twist, twist_acc, twist_measured;
  bool synced = false;
  double fault_age = 0.0;
  Status status = status::NONE;
};

struct Controller::SteerRates {
  bool at_hip = false;
  bool clamp_given = false;
  limits::ClampReport clamp;
};

Controller::Controller(RobotModel model, ControllerParams params)
    : model_(std::move(model)),
      params_(params),
      n_(model_.hip_positions.size()),
      wedge_ws_(model_.hip_positions.size()) {
  const std::size_t n = n_;
  for (auto* v : {&state_.steer_angles, &state_.steer_rates}) v->assign(n, 0.0);
  for (auto* w : {&state_.drive_rates, &state_.steer_accels, &state_.raw_steer_angles,
                  &state_.unseen_travel}) {
    w->values.assign(n, 0.0);
  }
  for (auto* v : {&meas_b_, &meas_bd_, &meas_pd_, &meas_angles_, &unseen_new_, &raw_new_,
                  &anchor_, &anchor_used_, &rate_lo_, &rate_hi_, &sides_, &sides_used_,
                  &unwind_target_, &rates_, &betas_, &drives_, &zeros_, &coupled_, &free_,
                  &aim_angles_}) {
    v->assign(n, 0.0);
  }
  near_.assign(n, icr::HipDistance{});
  origin_hips_.assign(n, Point{0.0, 0.0});
  f_rows_.assign(n, Vec3{});
  g_rows_.assign(n, Vec3{});
  g_proj_.assign(n, Vec3{});
  unwind_has_.reset(new bool[n]());
  toward_valid_.reset(new bool[n]());
  const std::vector<double> zeros(n, 0.0);
  reset(cv(zeros, n));
}

void Controller::reset(Span<const double> steer_angles) noexcept {
  // initial_state(): at rest, drive rates and steer accelerations zero, nothing tracked yet.
  for (std::size_t i = 0; i < n_; ++i) {
    state_.steer_angles[i] = steer_angles[i];
    state_.steer_rates[i] = 0.0;
    state_.drive_rates.values[i] = 0.0;
    state_.steer_accels.values[i] = 0.0;
  }
  state_.twist = Vec3{0.0, 0.0, 0.0};
  state_.drive_rates.size = n_;
  state_.steer_accels.size = n_;
  state_.last_command = Vec3{0.0, 0.0, 0.0};
  state_.command_age = 0.0;
  state_.raw_steer_angles.size = 0;
  state_.unseen_travel.size = 0;
  state_.fault_age = 0.0;
}

bool Controller::_measured_twist(bool good, Vec3& out) noexcept {
  // Eq. (6) on a sane measurement; false on a fault or when eq. (6) overflows.
  if (!good) return false;
  const std::size_t n = n_;
  Span<const double> angles = cv(meas_b_, n), steer_rates = cv(meas_bd_, n);
  if (params_.anchor == Anchor::reference) {
    angles = cv(state_.steer_angles, n);
    if (params_.odometry_reference_rates) steer_rates = cv(state_.steer_rates, n);
  }
  out = kinematics::odometry(cv(model_.hip_positions, n), model_.steer_offset,
                             model_.wheel_radius, angles, steer_rates, cv(meas_pd_, n),
                             params_.odometry_damping);
  return !guards::overflowed(out, {});
}

bool Controller::_anchor_angles() noexcept {
  // The angles eqs. (9), (12), (13) start from (into anchor_), and whether synchronised.
  const std::size_t n = n_;
  if (params_.anchor != Anchor::reference) {
    for (std::size_t i = 0; i < n; ++i) anchor_[i] = meas_angles_[i];
    return false;
  }
  const double alpha = params_.sync_gain();
  if (alpha > 0.0) {
    for (std::size_t i = 0; i < n; ++i) {
      const double r = state_.steer_angles[i], m = meas_angles_[i];
      anchor_[i] = r + alpha * (m - r);
    }
    return true;
  }
  for (std::size_t i = 0; i < n; ++i) anchor_[i] = state_.steer_angles[i];
  return false;
}

void Controller::_guarded_inputs(guards::Command command, const Vec3& twist_des,
                                 const Vec3& twist_acc_des, const Measurement& measured,
                                 GuardedInputs& inp) noexcept {
  const std::size_t n = n_;
  const double dt = params_.dt;
  inp.command = guards::check_command(command, twist_des, twist_acc_des, state_.last_command,
                                      state_.command_age, dt, params_.command_timeout,
                                      params_.linear_speed_max, params_.angular_speed_max);
  // check_measurement, after as_floats (Python): the reading into meas_b_/bd_/pd_.
  bool well_formed = measured.kind == Measurement::Kind::given;
  if (measured.kind == Measurement::Kind::from_state) {
    // Perfect tracking reads the state's steer angles, steer rates and drive rates.
    well_formed = state_.drive_rates.size == n;
    for (std::size_t i = 0; i < n; ++i) {
      meas_b_[i] = state_.steer_angles[i];
      meas_bd_[i] = state_.steer_rates[i];
      meas_pd_[i] = well_formed ? state_.drive_rates.values[i] : 0.0;
    }
  } else if (well_formed) {
    for (std::size_t i = 0; i < n; ++i) {
      meas_b_[i] = measured.steer_angles[i];
      meas_bd_[i] = measured.steer_rates[i];
      meas_pd_[i] = measured.drive_rates[i];
    }
  }
  Status meas_status = status::MEASUREMENT_FAULT;
  inp.measurement_good = false;
  inp.raw_given = well_formed;
  if (well_formed) {
    const guards::MeasurementCheck mc = guards::check_measurement(
        cv(meas_b_, n), cv(state_.steer_angles, n), cv(state_.steer_rates, n),
        state_.raw_steer_angles.view(), state_.unseen_travel.view(),
        params_.measurement_tolerance, params_.encoder_freeze_angle, dt, mv(meas_angles_, n),
        mv(unseen_new_, n));
    meas_status = mc.status;
    inp.measurement_good = mc.good;
  }
  inp.twist = inp.command.twist;
  inp.twist_acc = inp.command.twist_acc;
  inp.status = inp.command.status | meas_status;
  Vec3 twist_measured{};
  if (_measured_twist(inp.measurement_good, twist_measured)) {
    inp.twist_measured = twist_measured;
    inp.synced = _anchor_angles();
    inp.fault_age = 0.0;
    return;
  }
  if (inp.measurement_good) inp.status |= status::MEASUREMENT_FAULT;  // eq. (6) overflowed
  inp.fault_age = state_.fault_age + dt;
  if (inp.fault_age > params_.measurement_timeout + guards::TIME_ROUNDOFF) {
    inp.status |= status::MEASUREMENT_TIMEOUT;
    inp.twist = guards::ZERO_TWIST;
    inp.twist_acc = guards::ZERO_TWIST;
  }
  inp.twist_measured = state_.twist;
  for (std::size_t i = 0; i < n; ++i) anchor_[i] = state_.steer_angles[i];
  inp.synced = false;
}

void Controller::_steer_rates(const wedges::NextIcr& icr_next, Point icr_desired,
                              bool translation, bool narrowed, bool any_unwind, bool fixed_aim,
                              double jerk_max, SteerRates& out) noexcept {
  // Eqs. (13), (14) toward ICR_next into rates_, clamped; the shortcut's rates as they are.
  const std::size_t n = n_;
  out = SteerRates{};
  if (icr_next.has_rates && !translation) return;  // rates_ holds them already
  const double dt = params_.dt;
  const Span<const bool> targets =
      any_unwind ? Span<const bool>(unwind_has_.get(), n) : Span<const bool>();
  icr::steer_rates_toward(translation ? icr_desired : icr_next.icr,
                          translation ? cv(origin_hips_, n) : cv(model_.hip_positions, n),
                          cv(anchor_used_, n), 1.0 / dt, targets, cv(unwind_target_, n),
                          mv(rates_, n), Span<bool>(toward_valid_.get(), n));
  out.clamp = limits::clamp_steer_rates(
      mv(rates_, n), Span<const bool>(toward_valid_.get(), n), cv(rate_lo_, n), cv(rate_hi_, n),
      cv(state_.steer_rates, n), model_.steer_rate_max, model_.steer_accel_max, dt, narrowed,
      params_.steer_braking, fixed_aim, jerk_max);
  out.clamp_given = true;
  for (std::size_t i = 0; i < n; ++i) {
    if (!toward_valid_[i]) out.at_hip = true;
  }
}

wedges::NextIcr Controller::_icr_next(Point icr_ref, Point icr_current, Point icr_desired,
                                      const Vec3& twist_cmd, const wedges::Switchable& switchable,
                                      int drop, bool any_unwind, bool& translation,
                                      bool& resync) noexcept {
  // ICR_next (wedges::next_icr), and whether the step steers an exact translation or
  // re-synchronises the wheels (beyond the paper).
  const std::size_t n = n_;
  const Span<const Point> hips = cv(model_.hip_positions, n);
  const Span<const double> anchor = cv(anchor_used_, n);
  const double r_inf = params_.icr_radius_max;
  const bool handover = params_.exact_translation && params_.translation_handover;
  const bool translating = handover && icr::is_pure_translation(twist_cmd) &&
                           braking::wheels_nearly_parallel(hips, anchor, icr_desired, r_inf,
                                                           mv(aim_angles_, n));
  const bool holding = params_.steer_resync && !any_unwind && twist_cmd[0] == 0.0 &&
                       twist_cmd[1] == 0.0 && twist_cmd[2] == 0.0;
  wedges::NextIcr icr_next;
  if (translating || holding) {
    icr_next = {translating ? icr_desired : icr_current, status::UNCONSTRAINED, false};
    for (std::size_t i = 0; i < n; ++i) sides_used_[i] = sides_[i];
  } else {
    icr_next = wedges::next_icr(icr_ref, hips, anchor, cv(rate_lo_, n), cv(rate_hi_, n),
                                cv(sides_, n), switchable, drop, params_.dt,
                                Span<const bool>(unwind_has_.get(), n), any_unwind, wedge_ws_,
                                mv(sides_used_, n), mv(rates_, n));
  }
  translation = translating || (params_.exact_translation && !params_.translation_handover &&
                                icr::is_exact_translation(twist_cmd, icr_current, r_inf));
  resync = params_.steer_resync && (holding || icr_next.level == status::DROPPED_WHEEL ||
                                    icr_next.level == status::RELAXED);
  if (resync) {
    icr_next = {icr_current, icr_next.level, false};
    for (std::size_t i = 0; i < n; ++i) sides_used_[i] = sides_[i];
  }
  return icr_next;
}

Span<const Vec3> Controller::_projection_rows(const wedges::NextIcr& icr_next, Point icr_desired,
                                              int dropped, bool translation,
                                              bool resync) noexcept {
  // The no-skid rows eq. (16) projects on: G(beta_ref), or (beyond the paper) without the
  // dropped wheel, the lines converged on when re-synchronising, or the parallel lines at the
  // wheels' mean heading during a translation hand-over.
  const std::size_t n = n_;
  const Span<const Point> hips = cv(model_.hip_positions, n);
  const Span<const double> anchor = cv(anchor_used_, n);
  if ((resync && !translation) || (translation && params_.translation_handover)) {
    if (resync && !translation) {
      braking::angles_toward(hips, anchor, icr_next.icr, mv(aim_angles_, n));
    } else {
      braking::translation_projection_angles(anchor, icr_desired, mv(aim_angles_, n));
    }
    for (std::size_t i = 0; i < n; ++i) g_proj_[i] = kinematics::g_row(hips[i], aim_angles_[i]);
    return cv(g_proj_, n);
  }
  if (params_.project_without_dropped && icr_next.level == status::DROPPED_WHEEL) {
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (static_cast<int>(i) != dropped) g_proj_[m++] = g_rows_[i];
    }
    return cv(g_proj_, m);
  }
  return cv(g_rows_, n);
}

const StepResult& Controller::step(guards::Command command, const Vec3& twist_des,
                                   const Vec3& twist_acc_des,
                                   const Measurement& measured) noexcept {
  const std::size_t n = n_;
  const Span<const Point> hips = cv(model_.hip_positions, n);
  const double dt = params_.dt, inv_dt = 1.0 / params_.dt;
  const double vmax = model_.steer_rate_max, amax = model_.steer_accel_max;
  const EnforcedLimits lim = enforced_limits(model_, params_);

  // Guards (beyond the paper): the command, the measurement and eq. (6), the anchor angles.
  GuardedInputs inp;
  _guarded_inputs(command, twist_des, twist_acc_des, measured, inp);
  Vec3 twist_cmd = inp.twist, twist_acc_cmd = inp.twist_acc;
  Status st = inp.status;

  // Eqs. (7), (8): the desired ICR and its velocity.
  const icr::Saturation sat = params_.icr_saturation;
  const double r_inf = params_.icr_radius_max;
  const Point icr_desired = icr::desired_icr(twist_cmd, r_inf, params_.icr_eps, sat);
  const Point icr_rate_desired = icr::desired_icr_rate(twist_cmd, twist_acc_cmd,
                                                       params_.icr_rate_max, params_.icr_eps, sat);
  // Eq. (9): the current ICR; the hips by distance to it.
  const Point icr_current =
      params_.icr_least_squares
          ? icr::least_squares_icr(hips, cv(anchor_, n), params_.parallel_threshold, r_inf)
          : icr::current_icr(hips, cv(anchor_, n), params_.parallel_threshold, r_inf);
  icr::hips_by_distance(hips, icr_current, mv(near_, n));
  // Eq. (10), or eq. (11) / the settling rule near a hip.
  const bool bounded = sat == icr::Saturation::norm;
  const auto [icr_ref, singular] = icr::icr_reference(
      icr_current, icr_desired, icr_rate_desired, hips, cv(anchor_, n), near_[0],
      params_.icr_gain, dt, params_.singular_zone_radius,
      params_.singular_mode == SingularMode::settle, bounded ? &params_.icr_rate_max : nullptr,
      bounded ? &params_.icr_radius_max : nullptr, params_.settle_own_hip);
  // Eq. (12), narrowed by the enforced jerk and range limits.
  const double jerk_plan = params_.jerk_plan_share * lim.steer_jerk_max;
  const limits::SteerRateBoundsReport bounds = limits::steer_rate_bounds(
      cv(anchor_, n), cv(state_.steer_rates, n), state_.steer_accels.view(), vmax, amax, dt,
      lim.steer_jerk_max, lim.steer_angle_min, lim.steer_angle_max,
      inp.synced ? cv(state_.steer_angles, n) : Span<const double>(), mv(rate_lo_, n),
      mv(rate_hi_, n), mv(anchor_used_, n), params_.jerk_plan_share < 1.0 ? &jerk_plan : nullptr,
      params_.steer_braking);
  const Span<const double> anchor = cv(anchor_used_, n);
  // Section III-C: the wedge sides, the wheels unwinding at a stop, the wheels that may switch
  // side, and the QP ladder.
  for (std::size_t i = 0; i < n; ++i) sides_[i] = icr::side_of_axle(hips[i], anchor[i], icr_current);
  int n_unwind = 0;
  if (lim.steer_ranged()) {
    n_unwind = limits::unwinding_targets(hips, anchor, icr_desired, lim.steer_angle_min,
                                         lim.steer_angle_max, Span<bool>(unwind_has_.get(), n),
                                         mv(unwind_target_, n));
  } else {
    for (std::size_t i = 0; i < n; ++i) unwind_has_[i] = false;
  }
  wedges::Switchable switchable;
  for (std::size_t k = 0; k < 2 && k < n; ++k) {
    const int i = near_[k].index;
    if (near_[k].distance < params_.side_switch_radius && !unwind_has_[i]) {
      switchable.index[switchable.count++] = i;
    }
  }
  bool translation = false, resync = false;
  const wedges::NextIcr icr_next = _icr_next(icr_ref, icr_current, icr_desired, twist_cmd,
                                             switchable, near_[0].index, n_unwind > 0,
                                             translation, resync);
  // Eqs. (13), (14): steer rates toward ICR_next, clamped to their intervals last.
  SteerRates sr;
  _steer_rates(icr_next, icr_desired, translation, lim.steer_narrowed(), n_unwind > 0,
               translation || resync, lim.steer_jerk_max, sr);
  for (std::size_t i = 0; i < n; ++i) betas_[i] = anchor[i] + dt * rates_[i];

  // Eq. (15), then eq. (16) at beta_ref (without the dropped wheel if asked), eq. (5).
  if (n_unwind > 0) {
    twist_cmd = guards::ZERO_TWIST;  // bring the base to rest
    twist_acc_cmd = guards::ZERO_TWIST;
  }
  const Vec3 xi_init = kinematics::twist_init(state_.twist, twist_cmd, inp.twist_measured,
                                              params_.twist_gain, dt,
                                              params_.twist_feedforward ? &twist_acc_cmd : nullptr);
  kinematics::wheel_rows(hips, model_.steer_offset, cv(betas_, n), mv(f_rows_, n),
                         mv(g_rows_, n));
  Vec3 twist = kinematics::project_to_null_space(
      _projection_rows(icr_next, icr_desired, near_[0].index, translation, resync), xi_init,
      params_.projection_damping);
  const double d = model_.steer_offset, rw = model_.wheel_radius;
  kinematics::drive_rates_from_rows(cv(f_rows_, n), cv(rates_, n), twist, d, rw, mv(drives_, n));
  if (guards::overflowed(twist, cv(drives_, n))) {
    st |= status::NUMERIC_OVERFLOW;
    twist = guards::ZERO_TWIST;
    kinematics::drive_rates_from_rows(cv(f_rows_, n), cv(rates_, n), twist, d, rw,
                                      mv(drives_, n));
  }
  bool drive_given = false;
  limits::DriveReport drive;
  if (lim.drive_limited) {
    const Span<const double> prev =
        state_.drive_rates.size == n ? state_.drive_rates.view() : cv(zeros_, n);
    drive = limits::limit_drive_rates(mv(drives_, n), cv(rates_, n), twist, prev, d, rw,
                                      model_.drive_rate_max, model_.drive_accel_max, dt,
                                      mv(coupled_, n), mv(free_, n));
    drive_given = true;
  }

  bool side_switched = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (sides_used_[i] != sides_[i]) side_switched = true;
  }
  st |= _stage_status(singular, bounds.dead_end, bounds.beyond_stop, n_unwind > 0,
                      icr_next.level, side_switched, translation, sr.at_hip,
                      sr.clamp_given ? &sr.clamp : nullptr, drive_given ? &drive : nullptr);

  result_.twist = twist;
  result_.icr_ref = icr_ref;
  result_.icr_next = icr_next.icr;
  result_.status = st;
  result_.icr_desired = icr_desired;
  result_.icr_current = icr_current;
  result_.twist_measured = inp.twist_measured;
  _results(inp, inv_dt);
  return result_;
}

void Controller::_results(const GuardedInputs& inp, double inv_dt) noexcept {
  // The state the step leaves for the next step.
  const std::size_t n = n_;
  for (std::size_t i = 0; i < n; ++i) {
    state_.steer_accels.values[i] = (rates_[i] - state_.steer_rates[i]) * inv_dt;
    state_.steer_angles[i] = betas_[i];
    state_.steer_rates[i] = rates_[i];
    state_.drive_rates.values[i] = drives_[i];
  }
  state_.steer_accels.size = n;
  state_.drive_rates.size = n;
  state_.twist = result_.twist;
  state_.last_command = inp.command.accepted;
  state_.command_age = inp.command.age;
  if (inp.raw_given) {  // a well-formed reading: remembered, with its unseen travel
    for (std::size_t i = 0; i < n; ++i) {
      state_.raw_steer_angles.values[i] = meas_b_[i];
      state_.unseen_travel.values[i] = unseen_new_[i];
    }
    state_.raw_steer_angles.size = n;
    state_.unseen_travel.size = n;
  }
  state_.fault_age = inp.fault_age;
}

}  // namespace swmr
