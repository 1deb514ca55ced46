// The motion-discontinuity-robust ICR controller (paper section III, Fig. 2); mirror of
// src/swmr/core/controller.py. Controller::step runs the same stages, in the same order, with the
// same names; every buffer is allocated once, at construction, for the model's N wheels, so
// step() allocates nothing and (noexcept) throws nothing. The constructor validates the model
// and the parameters (swmr::validate) and throws swmr::InvalidArgument for what the Python
// refuses.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "swmr/guards.hpp"
#include "swmr/icr.hpp"
#include "swmr/limits.hpp"
#include "swmr/model.hpp"
#include "swmr/status.hpp"
#include "swmr/types.hpp"
#include "swmr/validate.hpp"
#include "swmr/wedges.hpp"

namespace swmr {

/// A per-wheel array of the state whose Python tuple may be empty (size 0) or hold N values.
struct WheelValues {
  std::vector<double> values;  // capacity N, allocated once
  std::size_t size = 0;        // 0 or N
  Span<const double> view() const noexcept { return {values.data(), size}; }
};

/// Everything the controller remembers between steps (swmr.ControllerState).
struct ControllerState {
  std::vector<double> steer_angles;  // beta_ref(k-1) [rad], N
  std::vector<double> steer_rates;   // beta_dot_ref(k-1) [rad/s], N
  Vec3 twist{0.0, 0.0, 0.0};         // xi_dot_ref(k-1)
  WheelValues drive_rates;           // phi_dot_ref(k-1) [rad/s]
  Vec3 last_command{0.0, 0.0, 0.0};  // the last accepted xi_dot*
  double command_age = 0.0;          // [s]
  WheelValues steer_accels;          // [rad/s^2]
  WheelValues raw_steer_angles;      // the last well-formed steer reading [rad]
  WheelValues unseen_travel;         // [rad]
  double fault_age = 0.0;            // [s]
  double stall_age = 0.0;            // how long eq. (15)'s correction has been at its bound [s]
  WheelValues sync_error;            // anchor sync: beta_hat - beta_ref low-passed [rad]; empty: 0
};

/// The measurement given to a step: N finite floats per field, or malformed (as_floats gave
/// None for some field), or "the state itself" (perfect tracking: Controller.step(measured=None)).
struct Measurement {
  enum class Kind { given, malformed, from_state } kind = Kind::from_state;
  const double* steer_angles = nullptr;  // N each when given
  const double* steer_rates = nullptr;   // nullptr: not measured (the commanded rates are used)
  const double* drive_rates = nullptr;   // nullptr: not measured (the commanded rates are used)
};

/// The commands of one step and the intermediate quantities of Fig. 2 (swmr.StepOutput, field
/// for field). The per-wheel vectors hold N values, sized once at construction (a copy of a
/// StepOutput is a snapshot: it allocates, Controller::step does not).
struct StepOutput {
  std::vector<double> steer_rates;   // beta_dot_ref, steer-rate commands [rad/s]
  std::vector<double> drive_rates;   // phi_dot_ref, drive-rate commands [rad/s]
  std::vector<double> steer_angles;  // beta_ref = beta_hat + t_s beta_dot_ref [rad]
  Vec3 twist{0.0, 0.0, 0.0};         // xi_dot_ref, the projected base twist in the base frame
  Point icr_ref, icr_next;           // ICR_ref (eq. 10 or 11), ICR_next (the QP) [m]
  Status status = status::NONE;
  Point icr_desired, icr_current;    // ICR* (eq. 7), ICR_curr (eq. 9) [m]
  Vec3 twist_measured{0.0, 0.0, 0.0};  // odometry twist (eq. 6)
};
/// Deprecated: the former name of StepOutput (its wheel fields were read from state(); they
/// are in the output now, and state() stays the controller's memory).
using StepResult = StepOutput;

/// The model's limits that params enforces: the steer limits (limits::steer_limits, eq. 12
/// first) and whether the drive limits are.
struct EnforcedLimits {
  limits::SteerLimits steer;
  bool drive_limited;
  double drive_accel_max;  // the enforced drive acceleration limit [rad/s^2] (inf: none)
  double stop_decel;       // a zero command's drive deceleration [rad/s^2]; 0: eq. (15)'s decay
  const limits::RangeLimit* stops() const noexcept;  // the enforced steer stops, or nullptr
  double steer_jerk_max() const noexcept;  // the enforced steer-jerk limit (inf: none)
  bool steer_narrowed() const noexcept;    // eq. (12) is narrowed by another limit
};
EnforcedLimits enforced_limits(const RobotModel& model, const ControllerParams& params) noexcept;

class Controller {
 public:
  /// Validates model and params (swmr::validate: throws swmr::InvalidArgument, whose what()
  /// is the Python's message, before allocating anything), then allocates every buffer for
  /// the model's N wheels; the state starts at rest at zero angles. Not to throw, check
  /// swmr::validation_error(model, params) first: with "" the constructor does not throw
  /// (but for std::bad_alloc).
  Controller(RobotModel model, ControllerParams params);

  /// Start at rest at the given steer angles (N values).
  void reset(Span<const double> steer_angles) noexcept;

  /// One control period (controller.step): the commands and every output of the period.
  /// Allocates nothing, never throws; the reference stays valid until the next step.
  const StepOutput& step(guards::Command command, const Vec3& twist_des,
                         const Vec3& twist_acc_des, const Measurement& measured) noexcept;

  std::size_t num_wheels() const noexcept { return n_; }
  const RobotModel& model() const noexcept { return model_; }
  const ControllerParams& params() const noexcept { return params_; }
  /// What the controller remembers between steps (swmr.ControllerState). The outputs of a
  /// step are its StepOutput; reading them here (state().steer_rates, ...) still works.
  const ControllerState& state() const noexcept { return state_; }
  ControllerState& mutable_state() noexcept { return state_; }
  /// The last step's output (what step() returned).
  const StepOutput& result() const noexcept { return result_; }

 private:
  struct GuardedInputs;
  void _guarded_inputs(guards::Command command, const Vec3& twist_des, const Vec3& twist_acc_des,
                       const Measurement& measured, GuardedInputs& inp) noexcept;
  bool _measured_twist(bool good, Vec3& out) noexcept;
  bool _anchor_angles() noexcept;
  struct SteerRates;
  void _steer_rates(const wedges::NextIcr& icr_next, Point icr_desired, bool translation,
                    bool narrowed, bool any_unwind, bool fixed_aim, double jerk_max,
                    SteerRates& out) noexcept;
  wedges::NextIcr _icr_next(Point icr_ref, Point icr_current, Point icr_desired,
                            const Vec3& twist_cmd, const wedges::Switchable& switchable,
                            int drop, bool any_unwind, bool& translation, bool& resync) noexcept;
  struct IcrStages;
  limits::SteerRateBoundsReport _bounds(const GuardedInputs& inp,
                                        const EnforcedLimits& lim) noexcept;
  wedges::Switchable _switchable() const noexcept;
  void _planar_icr(const GuardedInputs& inp, const Vec3& twist_cmd, const Vec3& twist_acc_cmd,
                   const EnforcedLimits& lim, IcrStages& ic) noexcept;
  void _projective_icr(const GuardedInputs& inp, const Vec3& twist_cmd,
                       const Vec3& twist_acc_cmd, const EnforcedLimits& lim,
                       IcrStages& ic) noexcept;
  Span<const Vec3> _projection_rows(const IcrStages& ic) noexcept;
  void _results(const GuardedInputs& inp, double inv_dt, double stall_age) noexcept;

  RobotModel model_;
  ControllerParams params_;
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

}  // namespace swmr
