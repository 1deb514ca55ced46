// Mirror of src/swmr/core/controller.py: Controller::step is controller.step, stage by stage.
#include "swmr/controller.hpp"

#include <cmath>
#include <memory>
#include <utility>

#include <vector>

#include "swmr/braking.hpp"
#include "swmr/guards.hpp"
#include "swmr/icr.hpp"
#include "swmr/kinematics.hpp"
#include "swmr/limits.hpp"
#include "swmr/projective.hpp"
#include "swmr/pymath.hpp"
#include "swmr/validate.hpp"
#include "swmr/wedges.hpp"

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

using limits::EnforcedLimits;

double ControllerParams::sync_gain() const noexcept {
  const double g = dt / reference_sync_time;
  return g < 1.0 ? g : 1.0;
}

namespace {

// Measurement's spans: N steer angles, and N or no (not measured) steer and drive rates.
bool well_sized(const Measurement& m, std::size_t n) noexcept {
  return m.steer_angles.size() == n && (m.steer_rates.empty() || m.steer_rates.size() == n) &&
         (m.drive_rates.empty() || m.drive_rates.size() == n);
}

// The status flags of what the stages did (the guards report their own).
// controller._concurrent: the wheels' lines at beta_ref meet at ICR_next, so the projected
// twist is rigid and the drive limits may brake it at their acceleration limit.
template <class Ic>
bool _concurrent(const Ic& ic) noexcept {
  return (ic.level == status::UNCONSTRAINED || ic.level == status::PROJECTED) && !ic.projection &&
         !ic.singular && !ic.dead_end && !ic.beyond_stop && ic.n_unwind == 0 &&
         !(ic.clamp_given && ic.clamp.clamped);
}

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

struct GuardedInputs {
  guards::CommandCheck command;
  bool measurement_good = false;  // MeasurementCheck.steer_angles is not None
  bool raw_given = false;         // MeasurementCheck.raw is not None
  Vec3 twist, twist_acc, twist_measured;
  bool synced = false;
  double fault_age = 0.0;
  Status status = status::NONE;
};

struct SteerRates {
  bool at_hip = false;
  bool clamp_given = false;
  limits::ClampReport clamp;
};

// What the ICR stages (eqs. 7-14 and the QP) leave for eqs. (15), (16) and the report (the
// Python's IcrStages). The anchor the rates start from is anchor_used_, the clamped rates
// rates_, the wheels unwinding unwind_has_ / unwind_target_, and the lines eq. (16) projects
// on, when not beta_ref, aim_angles_.
struct IcrStages {
  Point icr_desired, icr_current, icr_ref, icr_next;  // as reported [m]
  bool singular = false;       // a singular zone decided ICR_ref
  bool dead_end = false;       // eq. (12) narrowed to nothing (braking)
  int n_unwind = 0;            // wheels unwinding at a stop
  Status level = status::NONE;  // the QP level
  bool side_switched = false;
  bool translation = false;  // steered as an exact translation
  bool at_hip = false;       // some ICR on a hip
  bool clamp_given = false;
  limits::ClampReport clamp;
  int dropped = 0;          // the wheel the QP drops first (nearest ICR_curr)
  bool projection = false;  // eq. (16) projects on the lines at aim_angles_
  bool beyond_stop = false;  // a wheel beyond a steer stop is steered back (braking_rate)
  // Projective: the oriented ICR_curr whose drive direction the step keeps (when `oriented`).
  bool oriented = false;
  projective::Sphere orientation{0.0, 0.0, 0.0};
};

}  // namespace

// Everything a Controller owns: the model, the parameters, the state, the last output and the
// step's workspace, allocated once for the model's N wheels (swmr::Controller holds it behind a
// pointer, so that the public header names no stage type).
struct Controller::Workspace {
  Workspace(RobotModel model, ControllerParams params);
  void reset(Span<const double> steer_angles) noexcept;
  const StepOutput& step(Command command, const Vec3& twist_des, const Vec3& twist_acc_des,
                         const Measurement& measured) noexcept;
  void _guarded_inputs(Command command, const Vec3& twist_des, const Vec3& twist_acc_des,
                       const Measurement& measured, GuardedInputs& inp) noexcept;
  bool _measured_twist(bool good, Vec3& out) noexcept;
  bool _anchor_angles() noexcept;
  void _steer_rates(const wedges::NextIcr& icr_next, Point icr_desired, bool translation,
                    bool narrowed, bool any_unwind, bool fixed_aim, double jerk_max,
                    SteerRates& out) noexcept;
  wedges::NextIcr _icr_next(Point icr_ref, Point icr_current, Point icr_desired,
                            const Vec3& twist_cmd, const wedges::Switchable& switchable,
                            int drop, bool any_unwind, bool& translation, bool& resync) noexcept;
  limits::SteerRateBoundsReport _bounds(const GuardedInputs& inp,
                                        const EnforcedLimits& lim) noexcept;
  wedges::Switchable _switchable() const noexcept;
  // The ICR spaces (controller.IcrSpace): each one's stages of _icr_stages.
  struct PlanarIcr;
  struct ProjectiveIcr;
  template <class Space>
  void _icr_stages(const GuardedInputs& inp, const Vec3& twist_cmd, const Vec3& twist_acc_cmd,
                   const EnforcedLimits& lim, IcrStages& ic) noexcept;
  Span<const Vec3> _projection_rows(const IcrStages& ic) noexcept;
  void _results(const GuardedInputs& inp, double inv_dt, double stall_age) noexcept;

  RobotModel model_;
  ControllerParams params_;
  EnforcedLimits lim_;  // what params_.limits enforce on model_ (built once: no allocation in step)
  std::size_t n_;
  double length_;  // L = projective::sphere_length(hips) [m]
  ControllerState state_;
  StepOutput result_;
  // The workspace, sized once for N.
  std::vector<double> meas_b_, meas_bd_, meas_pd_;  // the measurement (copied from the state)
  std::vector<double> meas_angles_, unseen_new_, raw_new_, sync_new_;
  bool sync_updated_ = false;  // this step's anchor sync wrote sync_new_
  std::vector<double> anchor_, anchor_used_, rate_lo_, rate_hi_, sides_, sides_used_;
  std::vector<icr::HipDistance> near_;
  std::unique_ptr<bool[]> unwind_has_, toward_valid_, proj_valid_;  // N each (no vector<bool>)
  std::vector<double> unwind_target_;
  std::vector<double> rates_, betas_, drives_, zeros_, coupled_, free_, rolling_, aim_angles_;
  std::vector<double> proj_angles_;  // eq. (13)'s angles toward a sphere point (proj_valid_)
  std::vector<Point> origin_hips_;
  std::vector<Vec3> f_rows_, g_rows_, g_proj_;
  wedges::WedgeWorkspace wedge_ws_;
};

Controller::Workspace::Workspace(RobotModel model, ControllerParams params)
    : model_(std::move(model)),
      params_(params),
      lim_(limits::enforced_limits(model_, params_.dt, params_.limits)),
      n_(model_.hip_positions.size()),
      length_(projective::sphere_length(cv(model_.hip_positions, model_.hip_positions.size()))),
      wedge_ws_(model_.hip_positions.size()) {
  const std::size_t n = n_;
  for (auto* v : {&state_.steer_angles, &state_.steer_rates}) v->assign(n, 0.0);
  for (auto* w : {&state_.drive_rates, &state_.steer_accels, &state_.raw_steer_angles,
                  &state_.unseen_travel, &state_.sync_error}) {
    w->values.assign(n, 0.0);
  }
  for (auto* v : {&meas_b_, &meas_bd_, &meas_pd_, &meas_angles_, &unseen_new_, &raw_new_, &sync_new_,
                  &anchor_, &anchor_used_, &rate_lo_, &rate_hi_, &sides_, &sides_used_,
                  &unwind_target_, &rates_, &betas_, &drives_, &zeros_, &coupled_, &free_,
                  &rolling_, &aim_angles_, &proj_angles_}) {
    v->assign(n, 0.0);
  }
  for (auto* v : {&result_.steer_rates, &result_.drive_rates, &result_.steer_angles}) {
    v->assign(n, 0.0);
  }
  near_.assign(n, icr::HipDistance{});
  origin_hips_.assign(n, Point{0.0, 0.0});
  f_rows_.assign(n, Vec3{});
  g_rows_.assign(n, Vec3{});
  g_proj_.assign(n, Vec3{});
  unwind_has_.reset(new bool[n]());
  toward_valid_.reset(new bool[n]());
  proj_valid_.reset(new bool[n]());
  const std::vector<double> zeros(n, 0.0);
  reset(cv(zeros, n));
}

void Controller::Workspace::reset(Span<const double> steer_angles) noexcept {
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
  state_.stall_age = 0.0;
  state_.sync_error.size = 0;
}

bool Controller::Workspace::_measured_twist(bool good, Vec3& out) noexcept {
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

bool Controller::Workspace::_anchor_angles() noexcept {
  // The angles eqs. (9), (12), (13) start from (into anchor_), and whether synchronised.
  const std::size_t n = n_;
  if (params_.anchor != Anchor::reference) {
    for (std::size_t i = 0; i < n; ++i) anchor_[i] = meas_angles_[i];
    return false;
  }
  const double alpha = params_.sync_gain();
  if (alpha > 0.0) {
    // Pulled by the error low-passed at tau / 4 (controller._anchor_angles).
    const double gain = pymath::py_min(1.0, 4.0 * alpha);
    const bool prev = state_.sync_error.size == n;
    for (std::size_t i = 0; i < n; ++i) {
      const double r = state_.steer_angles[i], m = meas_angles_[i];
      const double f = prev ? state_.sync_error.values[i] : 0.0;
      sync_new_[i] = f + gain * ((m - r) - f);
      anchor_[i] = r + alpha * sync_new_[i];
    }
    sync_updated_ = true;
    return true;
  }
  for (std::size_t i = 0; i < n; ++i) anchor_[i] = state_.steer_angles[i];
  return false;
}

void Controller::Workspace::_guarded_inputs(Command command, const Vec3& twist_des,
                                 const Vec3& twist_acc_des, const Measurement& measured,
                                 GuardedInputs& inp) noexcept {
  const std::size_t n = n_;
  const double dt = params_.dt;
  sync_updated_ = false;
  inp.command = guards::check_command(command, twist_des, twist_acc_des, state_.last_command,
                                      state_.command_age, dt, params_.command_timeout,
                                      params_.linear_speed_max, params_.angular_speed_max);
  // check_measurement, after as_floats (Python): the reading into meas_b_/bd_/pd_.
  // A given measurement of the wrong length is malformed (as_floats gives None), never read.
  bool well_formed = measured.kind == Measurement::Kind::given && well_sized(measured, n);
  if (measured.kind == Measurement::Kind::from_state) {
    // Perfect tracking reads the state's steer angles, steer rates and drive rates.
    well_formed = state_.drive_rates.size == n;
    for (std::size_t i = 0; i < n; ++i) {
      meas_b_[i] = state_.steer_angles[i];
      meas_bd_[i] = state_.steer_rates[i];
      meas_pd_[i] = well_formed ? state_.drive_rates.values[i] : 0.0;
    }
  } else if (well_formed) {
    // Position-only hardware: rates not measured (empty) are the commanded ones.
    const bool own_drives = state_.drive_rates.size == n;
    for (std::size_t i = 0; i < n; ++i) {
      meas_b_[i] = measured.steer_angles[i];
      meas_bd_[i] = !measured.steer_rates.empty() ? measured.steer_rates[i] : state_.steer_rates[i];
      meas_pd_[i] = !measured.drive_rates.empty() ? measured.drive_rates[i]
                    : own_drives                  ? state_.drive_rates.values[i]
                                                  : 0.0;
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

void Controller::Workspace::_steer_rates(const wedges::NextIcr& icr_next, Point icr_desired,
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

wedges::NextIcr Controller::Workspace::_icr_next(Point icr_ref, Point icr_current, Point icr_desired,
                                      const Vec3& twist_cmd, const wedges::Switchable& switchable,
                                      int drop, bool any_unwind, bool& translation,
                                      bool& resync) noexcept {
  // ICR_next (wedges::next_icr), and whether the step steers an exact translation or
  // re-synchronises the wheels (beyond the paper).
  const std::size_t n = n_;
  const Span<const Point> hips = cv(model_.hip_positions, n);
  const Span<const double> anchor = cv(anchor_used_, n);
  const double r_inf = params_.icr_radius_max;
  const bool handover = params_.translation == Translation::handover;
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
  translation = translating || (params_.translation == Translation::exact &&
                                icr::is_exact_translation(twist_cmd, icr_current, r_inf));
  resync = params_.steer_resync && (holding || icr_next.level == status::DROPPED_WHEEL ||
                                    icr_next.level == status::RELAXED);
  if (resync) {
    icr_next = {icr_current, icr_next.level, false};
    for (std::size_t i = 0; i < n; ++i) sides_used_[i] = sides_[i];
  }
  return icr_next;
}

Span<const Vec3> Controller::Workspace::_projection_rows(const IcrStages& ic) noexcept {
  // The no-skid rows eq. (16) projects on: G(beta_ref), or (beyond the paper) the lines the
  // ICR stages chose (aim_angles_: converged on when re-synchronising, or the parallel lines
  // of a translation hand-over), or G without the dropped wheel.
  const std::size_t n = n_;
  const Span<const Point> hips = cv(model_.hip_positions, n);
  if (ic.projection) {
    for (std::size_t i = 0; i < n; ++i) g_proj_[i] = kinematics::g_row(hips[i], aim_angles_[i]);
    return cv(g_proj_, n);
  }
  if (params_.project_without_dropped && ic.level == status::DROPPED_WHEEL) {
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (static_cast<int>(i) != ic.dropped) g_proj_[m++] = g_rows_[i];
    }
    return cv(g_proj_, m);
  }
  return cv(g_rows_, n);
}

limits::SteerRateBoundsReport Controller::Workspace::_bounds(const GuardedInputs& inp,
                                                  const EnforcedLimits& lim) noexcept {
  // Eq. (12), narrowed by the enforced jerk and range limits: rate_lo_, rate_hi_ and the
  // anchor used (anchor_used_) from anchor_; reports dead_end and beyond_stop.
  const std::size_t n = n_;
  return limits::steer_rate_bounds(
      cv(anchor_, n), cv(state_.steer_rates, n), state_.steer_accels.view(), lim.steer,
      inp.synced ? cv(state_.steer_angles, n) : Span<const double>(), params_.steer_braking,
      mv(rate_lo_, n), mv(rate_hi_, n), mv(anchor_used_, n));
}

wedges::Switchable Controller::Workspace::_switchable() const noexcept {
  // The wheels that may switch side: of the two hips nearest ICR_curr (near_), those within
  // side_switch_radius and not unwinding (unwind_has_).
  wedges::Switchable out;
  for (std::size_t k = 0; k < 2 && k < n_; ++k) {
    const int i = near_[k].index;
    if (near_[k].distance < params_.side_switch_radius &&
        !unwind_has_[static_cast<std::size_t>(i)]) {
      out.index[out.count++] = i;
    }
  }
  return out;
}

// controller.PlanarIcr: the paper's ICR on the plane (section III), saturated at R_inf.
struct Controller::Workspace::PlanarIcr {
  using Icr = Point;
  struct Points {
    Point desired, desired_rate, current, desired_p, current_p;
  };
  struct Reference {
    Point icr;
  };
  struct Next {
    wedges::NextIcr next;
    Point aim;
    Status level;
    bool translation, resync;
  };

  static Points points(Workspace& ws, const Vec3& twist_cmd, const Vec3& twist_acc_cmd) noexcept {
    const ControllerParams& params = ws.params_;
    const std::size_t n = ws.n_;
    const Span<const Point> hips = cv(ws.model_.hip_positions, n);
    const Saturation sat = params.icr_saturation;
    const double r_inf = params.icr_radius_max;
    const Point icr_desired = icr::desired_icr(twist_cmd, r_inf, params.icr_eps, sat);
    const Point icr_rate_desired = icr::desired_icr_rate(twist_cmd, twist_acc_cmd,
                                                         params.icr_rate_max, params.icr_eps, sat);
    const Point icr_current =
        params.icr_least_squares
            ? icr::least_squares_icr(hips, cv(ws.anchor_, n), params.parallel_threshold, r_inf)
            : icr::current_icr(hips, cv(ws.anchor_, n), params.parallel_threshold, r_inf);
    return {icr_desired, icr_rate_desired, icr_current, icr_desired, icr_current};
  }

  static Reference reference(Workspace& ws, const Points& pts, IcrStages& ic) noexcept {
    const ControllerParams& params = ws.params_;
    const std::size_t n = ws.n_;
    const bool bounded = params.icr_saturation == Saturation::norm;
    const auto [icr_ref, singular] = icr::icr_reference(
        pts.current, pts.desired, pts.desired_rate, cv(ws.model_.hip_positions, n),
        cv(ws.anchor_, n), ws.near_[0], params.icr_gain, params.dt, params.singular_zone_radius,
        params.singular_mode == SingularMode::settle, params.settle_own_hip,
        bounded ? &params.icr_rate_max : nullptr, bounded ? &params.icr_radius_max : nullptr);
    ic.singular = singular;
    return {icr_ref};
  }

  static void sides(Workspace& ws, const Points& pts, Span<const double> anchor) noexcept {
    for (std::size_t i = 0; i < ws.n_; ++i) {
      ws.sides_[i] = icr::side_of_axle(ws.model_.hip_positions[i], anchor[i], pts.current);
    }
  }

  static int unwinding(Workspace& ws, const Points& pts, Span<const double> anchor,
                       const std::pair<double, double>& stops) noexcept {
    const std::size_t n = ws.n_;
    return limits::unwinding_targets(cv(ws.model_.hip_positions, n), anchor, pts.desired,
                                     stops.first, stops.second, Span<bool>(ws.unwind_has_.get(), n),
                                     mv(ws.unwind_target_, n));
  }

  static Next next(Workspace& ws, const Reference& ref, const Points& pts, const Vec3& twist_cmd,
                   const wedges::Switchable& switchable, int n_unwind) noexcept {
    bool translation = false, resync = false;
    const wedges::NextIcr icr_next =
        ws._icr_next(ref.icr, pts.current, pts.desired, twist_cmd, switchable, ws.near_[0].index,
                     n_unwind > 0, translation, resync);
    return {icr_next, icr_next.icr, icr_next.level, translation, resync};
  }

  static void rates(Workspace& ws, const Next& nxt, const Points& pts, const EnforcedLimits& lim,
                    int n_unwind, IcrStages& ic) noexcept {
    SteerRates sr;
    ws._steer_rates(nxt.next, pts.desired, nxt.translation, lim.steer_narrowed(), n_unwind > 0,
                    nxt.translation || nxt.resync, lim.steer_jerk_max, sr);
    ic.at_hip = sr.at_hip;
    ic.clamp_given = sr.clamp_given;
    ic.clamp = sr.clamp;
  }

  static void projection(Workspace& ws, const Next& nxt, const Points& pts,
                         Span<const double> anchor, IcrStages& ic) noexcept {
    const std::size_t n = ws.n_;
    ic.projection = false;
    if (nxt.resync && !nxt.translation) {
      braking::angles_toward(cv(ws.model_.hip_positions, n), anchor, nxt.next.icr,
                             mv(ws.aim_angles_, n));
      ic.projection = true;
    } else if (nxt.translation && ws.params_.translation == Translation::handover) {
      braking::translation_projection_angles(anchor, pts.desired, mv(ws.aim_angles_, n));
      ic.projection = true;
    }
  }

  static Point reported(const Workspace&, Point icr) noexcept { return icr; }
};

// controller.ProjectiveIcr: the ICR on the projective plane (swmr.core.projective): eqs.
// (7)-(14) on the unit sphere, no R_inf, a translation at infinity.
struct Controller::Workspace::ProjectiveIcr {
  using Icr = projective::Sphere;
  struct Points {
    Icr desired, desired_rate, current;
    Point desired_p, current_p;
  };
  struct Reference {
    Icr icr;
  };
  struct Next {
    Icr aim;
    Status level;
    bool translation, resync;
  };

  static Points points(Workspace& ws, const Vec3& twist_cmd, const Vec3& twist_acc_cmd) noexcept {
    namespace pj = projective;
    const std::size_t n = ws.n_;
    const double length = ws.length_;  // sphere_length(hips), a constant of the model
    // Eq. (9): the point nearest to every axle line; eqs. (7), (8): ICR* (a zero twist holds
    // ICR_curr) and its velocity on the sphere.
    const Icr icr_current = pj::oriented(
        pj::current_icr(cv(ws.model_.hip_positions, n), cv(ws.anchor_, n), length),
        ws.state_.twist, length);
    const Icr icr_desired = pj::desired_icr(twist_cmd, length, icr_current);
    const Icr icr_rate_desired = pj::desired_icr_rate(twist_cmd, twist_acc_cmd, length, icr_desired);
    return {icr_desired, icr_rate_desired, icr_current, pj::reported(icr_desired, length),
            pj::reported(icr_current, length)};
  }

  static Reference reference(Workspace& ws, const Points& pts, IcrStages& ic) noexcept {
    namespace pj = projective;
    const ControllerParams& params = ws.params_;
    const RobotModel& model = ws.model_;
    const EnforcedLimits& lim = ws.lim_;
    const std::size_t n = ws.n_;
    const Span<const Point> hips = cv(model.hip_positions, n);
    const double length = ws.length_;
    const Icr icr_current = pts.current;
    // Eq. (11) / the settling rule near a hip, else eq. (10) along the great circle toward ICR*.
    const auto [zoned, settled] = icr::zone_reference(
        pts.current_p, pts.desired_p, hips, cv(ws.anchor_, n), ws.near_[0],
        params.singular_zone_radius, params.singular_mode == SingularMode::settle,
        params.settle_own_hip);
    ic.singular = zoned.has_value();
    if (ic.singular) {
      // Crossing a hip's zone on the way to an ICR* outside every zone keeps the drive direction.
      if (!settled && !(ws.state_.twist == guards::ZERO_TWIST) &&
          !pj::flips_toward(icr_current, pts.desired)) {
        ic.oriented = true;
        ic.orientation = icr_current;
      }
      return {pj::from_planar(*zoned, length)};
    }
    Icr target = pts.desired, target_rate = pts.desired_rate;
    if (settled) {
      target = pj::from_planar(*settled, length);
      target_rate = {0.0, 0.0, 0.0};
    }
    const auto [tangent, arc] = pj::arc_toward(icr_current, target);
    if (!(ws.state_.twist == guards::ZERO_TWIST) && !pj::flips_toward(icr_current, target)) {
      ic.oriented = true;
      ic.orientation = icr_current;
    }
    int near_icr[2] = {0, 0};
    std::size_t n_near = 0;
    for (std::size_t k = 0; k < 2 && k < n; ++k) {
      if (ws.near_[k].distance < params.side_switch_radius) near_icr[n_near++] = ws.near_[k].index;
    }
    const double amax = model.steer_accel_max;
    const double arc_rate = pj::arc_rate(
        hips, icr_current, tangent, arc, cv(ws.state_.steer_rates, n), model.steer_rate_max, amax,
        lim.steer_jerk_max, params.icr_gain, params.dt, length, Span<const int>(near_icr, n_near));
    double brake =
        pj::braking_arc_rate(hips, icr_current, tangent, arc, amax, lim.steer_jerk_max, length);
    if (lim.contact_accel_max != pymath::inf && ws.state_.drive_rates.size == n) {
      const double grip = pj::grip_arc_rate(hips, icr_current, tangent, ws.state_.drive_rates.view(),
                                            model.wheel_radius, lim.contact_accel_max, length);
      if (grip < brake) brake = grip;
    }
    if (lim.drive_accel_max != pymath::inf && ws.state_.drive_rates.size == n) {
      // Beyond the paper: the ICR moves no faster than the drives can follow.
      const double share = pj::drive_arc_share(ws.state_.drive_rates.view(), model.drive_rate_max);
      const double drive = pj::drive_arc_rate(hips, icr_current, tangent, ws.state_.drive_rates.view(),
                                              share * lim.drive_accel_max, length);
      if (drive < brake) brake = drive;
    }
    return {pj::icr_velocity_step(icr_current, target, target_rate, arc_rate, params.dt,
                                  params.icr_rate_max, length, brake)};
  }

  static void sides(Workspace& ws, const Points& pts, Span<const double> anchor) noexcept {
    // Section III-C in the gnomonic chart centred at ICR_curr.
    for (std::size_t i = 0; i < ws.n_; ++i) {
      ws.sides_[i] = projective::side_of_axle(ws.model_.hip_positions[i], anchor[i], pts.current,
                                              ws.length_);
    }
  }

  static int unwinding(Workspace& ws, const Points& pts, Span<const double> anchor,
                       const std::pair<double, double>& stops) noexcept {
    const std::size_t n = ws.n_;
    const Span<bool> proj_valid(ws.proj_valid_.get(), n);
    projective::steer_angles_to_icr(cv(ws.model_.hip_positions, n), pts.desired, ws.length_,
                                    mv(ws.proj_angles_, n), proj_valid);
    return limits::unwinding_from_angles(cv(ws.proj_angles_, n), proj_valid, anchor, stops.first,
                                         stops.second, Span<bool>(ws.unwind_has_.get(), n),
                                         mv(ws.unwind_target_, n));
  }

  static Next next(Workspace& ws, const Reference& ref, const Points& pts, const Vec3& twist_cmd,
                   const wedges::Switchable& switchable, int n_unwind) noexcept {
    const ControllerParams& params = ws.params_;
    const std::size_t n = ws.n_;
    const bool holding = params.steer_resync && n_unwind == 0 && twist_cmd[0] == 0.0 &&
                         twist_cmd[1] == 0.0 && twist_cmd[2] == 0.0;
    wedges::NextIcrProjective icr_next;
    if (holding) {
      icr_next = {pts.current, status::UNCONSTRAINED, 0.0};
      for (std::size_t i = 0; i < n; ++i) ws.sides_used_[i] = ws.sides_[i];
    } else {
      icr_next = wedges::next_icr_projective(
          ref.icr, projective::chart_at(pts.current), cv(ws.model_.hip_positions, n),
          cv(ws.anchor_used_, n), cv(ws.rate_lo_, n), cv(ws.rate_hi_, n), cv(ws.sides_, n),
          switchable, ws.near_[0].index, params.dt, ws.length_,
          Span<const bool>(ws.unwind_has_.get(), n), ws.wedge_ws_, mv(ws.sides_used_, n));
    }
    const bool resync =
        params.steer_resync &&
        (holding || icr_next.level == status::DROPPED_WHEEL ||
         (icr_next.level == status::RELAXED && icr_next.relaxation > wedges::RELAXATION_ACCEPT));
    const Icr aim = resync ? pts.current : icr_next.icr;
    const bool translation =
        icr::is_pure_translation(twist_cmd) && std::fabs(aim[2]) <= projective::AT_INFINITY_TOL;
    return {aim, icr_next.level, translation, resync};
  }

  static void rates(Workspace& ws, const Next& nxt, const Points&, const EnforcedLimits& lim,
                    int, IcrStages& ic) noexcept {
    // Eqs. (13), (14) from the homogeneous ICR, clamped to their intervals last.
    const std::size_t n = ws.n_;
    const Span<const double> anchor = cv(ws.anchor_used_, n);
    const Span<bool> toward_valid(ws.toward_valid_.get(), n);
    projective::steer_angles_to_icr(cv(ws.model_.hip_positions, n), nxt.aim, ws.length_,
                                    mv(ws.rates_, n), toward_valid);
    icr::rates_toward_angles(cv(ws.rates_, n), toward_valid, anchor, 1.0 / ws.params_.dt,
                             Span<const bool>(ws.unwind_has_.get(), n), cv(ws.unwind_target_, n),
                             mv(ws.rates_, n), toward_valid);
    ic.at_hip = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!toward_valid[i]) ic.at_hip = true;
    }
    ic.clamp = limits::clamp_steer_rates(
        mv(ws.rates_, n), toward_valid, cv(ws.rate_lo_, n), cv(ws.rate_hi_, n),
        cv(ws.state_.steer_rates, n), ws.model_.steer_rate_max, ws.model_.steer_accel_max,
        ws.params_.dt, lim.steer_narrowed(), ws.params_.steer_braking, nxt.resync,
        lim.steer_jerk_max);
    ic.clamp_given = true;
  }

  static void projection(Workspace& ws, const Next& nxt, const Points& pts,
                         Span<const double> anchor, IcrStages& ic) noexcept {
    const std::size_t n = ws.n_;
    ic.projection = nxt.resync;
    if (nxt.resync) {
      const Span<bool> proj_valid(ws.proj_valid_.get(), n);
      projective::steer_angles_to_icr(cv(ws.model_.hip_positions, n), pts.current, ws.length_,
                                      mv(ws.proj_angles_, n), proj_valid);
      braking::nearest_angles(cv(ws.proj_angles_, n), proj_valid, anchor, mv(ws.aim_angles_, n));
    }
  }

  static Point reported(const Workspace& ws, const Icr& icr) noexcept {
    return projective::reported(icr, ws.length_);
  }
};

template <class Space>
void Controller::Workspace::_icr_stages(const GuardedInputs& inp, const Vec3& twist_cmd,
                                        const Vec3& twist_acc_cmd, const EnforcedLimits& lim,
                                        IcrStages& ic) noexcept {
  // Eqs. (7)-(14) in the ICR space of the parameters: one pipeline, the space's stages.
  const std::size_t n = n_;
  const Span<const Point> hips = cv(model_.hip_positions, n);
  // Eqs. (7)-(9): ICR*, its velocity and ICR_curr; the hips by distance to ICR_curr.
  const typename Space::Points pts = Space::points(*this, twist_cmd, twist_acc_cmd);
  icr::hips_by_distance(hips, pts.current_p, mv(near_, n));
  // Eq. (10), or eq. (11) / the settling rule near a hip.
  const typename Space::Reference ref = Space::reference(*this, pts, ic);
  // Eq. (12), narrowed by the enforced limits.
  const limits::SteerRateBoundsReport bounds = _bounds(inp, lim);
  ic.dead_end = bounds.dead_end;
  ic.beyond_stop = bounds.beyond_stop;
  const Span<const double> anchor = cv(anchor_used_, n);
  // Section III-C: the wedge sides in the space's chart, the wheels unwinding at a stop, the
  // wheels that may switch side, and the QP ladder.
  Space::sides(*this, pts, anchor);
  int n_unwind = 0;
  if (const auto& stops = lim.stops) {
    n_unwind = Space::unwinding(*this, pts, anchor, *stops);
  } else {
    for (std::size_t i = 0; i < n; ++i) unwind_has_[i] = false;
  }
  const wedges::Switchable switchable = _switchable();
  const typename Space::Next nxt = Space::next(*this, ref, pts, twist_cmd, switchable, n_unwind);
  // Eqs. (13), (14): steer rates toward ICR_next, clamped to their intervals last.
  Space::rates(*this, nxt, pts, lim, n_unwind, ic);
  Space::projection(*this, nxt, pts, anchor, ic);
  ic.icr_desired = pts.desired_p;
  ic.icr_current = pts.current_p;
  ic.icr_ref = Space::reported(*this, ref.icr);
  ic.icr_next = Space::reported(*this, nxt.aim);
  ic.n_unwind = n_unwind;
  ic.level = nxt.level;
  ic.side_switched = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (sides_used_[i] != sides_[i]) ic.side_switched = true;
  }
  ic.translation = nxt.translation;
  ic.dropped = near_[0].index;
}

const StepOutput& Controller::Workspace::step(Command command, const Vec3& twist_des,
                                   const Vec3& twist_acc_des,
                                   const Measurement& measured) noexcept {
  const std::size_t n = n_;
  const double dt = params_.dt, inv_dt = 1.0 / params_.dt;
  const EnforcedLimits& lim = lim_;

  // Guards (beyond the paper): the command, the measurement and eq. (6), the anchor angles.
  GuardedInputs inp;
  _guarded_inputs(command, twist_des, twist_acc_des, measured, inp);
  Vec3 twist_cmd = inp.twist, twist_acc_cmd = inp.twist_acc;
  Status st = inp.status;

  // Eqs. (7)-(14): the ICR stages in the ICR space of the parameters (controller.ICR_SPACES),
  // on the plane (the paper) or the projective plane.
  IcrStages ic;
  if (params_.icr_space == IcrSpace::projective) {
    _icr_stages<ProjectiveIcr>(inp, twist_cmd, twist_acc_cmd, lim, ic);
  } else {
    _icr_stages<PlanarIcr>(inp, twist_cmd, twist_acc_cmd, lim, ic);
  }
  const Span<const double> anchor = cv(anchor_used_, n);
  for (std::size_t i = 0; i < n; ++i) betas_[i] = anchor[i] + dt * rates_[i];

  // Eq. (15), then eq. (16) at beta_ref (without the dropped wheel if asked), eq. (5).
  if (ic.n_unwind > 0) {
    twist_cmd = guards::ZERO_TWIST;  // bring the base to rest
    twist_acc_cmd = guards::ZERO_TWIST;
  }
  const bool stopping = twist_cmd == guards::ZERO_TWIST;
  double stall_age = 0.0;
  const double d = model_.steer_offset, rw = model_.wheel_radius;
  Vec3 xi_init;
  const Span<const double> prev_rolling(
      rolling_.data(), limits::rolling_rates(state_.drive_rates.view(), cv(state_.steer_rates, n),
                                             d, rw, mv(rolling_, n)));
  if (stopping && lim.stop_decel > 0.0) {
    // Beyond the paper: a stop brakes along the ICR at the drive limit, not by eq. (15).
    xi_init = limits::braking_twist(state_.twist, prev_rolling, lim.stop_decel, dt);
  } else {
    xi_init = kinematics::twist_init(state_.twist, twist_cmd, inp.twist_measured,
                                     params_.twist_gain, dt,
                                     params_.twist_feedforward ? &twist_acc_cmd : nullptr);
    if (params_.twist_correction_max != pymath::inf) {
      const auto [bounded, held] = kinematics::bound_twist_correction(
          xi_init, state_.twist, twist_cmd, params_.twist_correction_max, length_);
      xi_init = bounded;
      if (held && kinematics::stall_judged(twist_cmd, length_)) {
        stall_age = state_.stall_age + dt;
        if (stall_age > params_.stall_time + guards::TIME_ROUNDOFF) st |= status::TWIST_STALLED;
      }
    }
  }
  kinematics::wheel_rows(model_, cv(betas_, n), mv(f_rows_, n), mv(g_rows_, n));
  const Span<const Vec3> rows = _projection_rows(ic);
  Vec3 twist = kinematics::project_to_null_space(rows, xi_init, params_.projection_damping);
  if (params_.twist_correction_max != pymath::inf && !stopping) {
    twist = kinematics::pull_to_band(twist, state_.twist, twist_cmd, params_.twist_correction_max,
                                     length_, lim.stop_decel * rw * dt);
  }
  if (ic.oriented && projective::against(twist, state_.twist, twist_cmd)) {
    // Beyond the paper: eq. (16) would reverse the drives where the ICR path keeps their
    // direction: the base brakes along its ICR instead, down to a creep that keeps the drive
    // direction until the wheels have turned.
    const double creep = kinematics::CREEP_SHARE * kinematics::twist_speed(twist_cmd, length_);
    twist = kinematics::project_to_null_space(
        rows, limits::braking_twist(state_.twist, prev_rolling, lim.stop_decel, dt, creep, length_),
        params_.projection_damping);
  }
  kinematics::drive_rates_from_rows(cv(f_rows_, n), cv(rates_, n), twist, d, rw, mv(drives_, n));
  if (guards::overflowed(twist, cv(drives_, n))) {
    st |= status::NUMERIC_OVERFLOW;
    twist = guards::ZERO_TWIST;
    kinematics::drive_rates_from_rows(cv(f_rows_, n), cv(rates_, n), twist, d, rw,
                                      mv(drives_, n));
  }
  // A zero command (or a timed-out one) lowers the wheels' rolling peak every period (beyond
  // the paper: a stop is a stop whatever the measurements say); then the drive limits.
  bool capped = false;
  if (stopping) {
    const double cap =
        limits::stop_rate_cap(prev_rolling, lim.stop_decel, 0.5 * params_.twist_gain, dt, rw);
    capped = limits::cap_rolling_rates(mv(drives_, n), cv(rates_, n), twist, cap, d, rw,
                                       mv(free_, n));
  }
  bool drive_given = false;
  limits::DriveReport drive;
  if (lim.drive_limited) {
    const Span<const double> prev =
        state_.drive_rates.size == n ? state_.drive_rates.view() : cv(zeros_, n);
    drive = limits::limit_drive_rates(mv(drives_, n), cv(rates_, n), twist, prev, d, rw,
                                      model_.drive_rate_max, model_.drive_accel_max, dt,
                                      mv(coupled_, n), mv(free_, n), _concurrent(ic));
    drive_given = true;
  }
  if (capped) st |= status::DRIVE_SCALED;

  st |= _stage_status(ic.singular, ic.dead_end, ic.beyond_stop, ic.n_unwind > 0, ic.level,
                      ic.side_switched, ic.translation, ic.at_hip,
                      ic.clamp_given ? &ic.clamp : nullptr, drive_given ? &drive : nullptr);

  result_.twist = twist;
  result_.icr_ref = ic.icr_ref;
  result_.icr_next = ic.icr_next;
  result_.status = st;
  result_.icr_desired = ic.icr_desired;
  result_.icr_current = ic.icr_current;
  result_.twist_measured = inp.twist_measured;
  _results(inp, inv_dt, stall_age);
  return result_;
}

void Controller::Workspace::_results(const GuardedInputs& inp, double inv_dt, double stall_age) noexcept {
  // The state the step leaves for the next step.
  const std::size_t n = n_;
  for (std::size_t i = 0; i < n; ++i) {
    state_.steer_accels.values[i] = (rates_[i] - state_.steer_rates[i]) * inv_dt;
    state_.steer_angles[i] = betas_[i];
    state_.steer_rates[i] = rates_[i];
    state_.drive_rates.values[i] = drives_[i];
    result_.steer_rates[i] = rates_[i];  // the outputs of the period
    result_.drive_rates[i] = drives_[i];
    result_.steer_angles[i] = betas_[i];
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
  state_.stall_age = stall_age;
  if (sync_updated_) {
    for (std::size_t i = 0; i < n; ++i) state_.sync_error.values[i] = sync_new_[i];
    state_.sync_error.size = n;
  }
}

Controller::Controller(RobotModel model, ControllerParams params)
    : ws_((validate(model, params),  // InvalidArgument: nothing allocated
           std::make_unique<Workspace>(std::move(model), params))) {}

Controller::~Controller() = default;
Controller::Controller(Controller&&) noexcept = default;
Controller& Controller::operator=(Controller&&) noexcept = default;

void Controller::reset(Span<const double> steer_angles) noexcept { ws_->reset(steer_angles); }

const StepOutput& Controller::step(Command command, const Vec3& twist_des,
                                   const Vec3& twist_acc_des,
                                   const Measurement& measured) noexcept {
  return ws_->step(command, twist_des, twist_acc_des, measured);
}

std::size_t Controller::num_wheels() const noexcept { return ws_->n_; }
const RobotModel& Controller::model() const noexcept { return ws_->model_; }
const ControllerParams& Controller::params() const noexcept { return ws_->params_; }
const ControllerState& Controller::state() const noexcept { return ws_->state_; }
ControllerState& Controller::mutable_state() noexcept { return ws_->state_; }
const StepOutput& Controller::result() const noexcept { return ws_->result_; }

}  // namespace swmr
