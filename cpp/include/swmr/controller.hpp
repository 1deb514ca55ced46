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

#include "swmr/model.hpp"
#include "swmr/status.hpp"
#include "swmr/types.hpp"
#include "swmr/validate.hpp"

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
/// The spans are read during step() only. A given measurement whose steer_angles do not hold N
/// values, or whose rates hold neither 0 nor N, is malformed (MEASUREMENT_FAULT, as the Python
/// treats a field of the wrong length).
struct Measurement {
  enum class Kind { given, malformed, from_state } kind = Kind::from_state;
  Span<const double> steer_angles;  // N when given
  Span<const double> steer_rates;   // N, or empty: not measured (the commanded rates are used)
  Span<const double> drive_rates;   // N, or empty: not measured (the commanded rates are used)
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

class Controller {
 public:
  /// Validates model and params (swmr::validate: throws swmr::InvalidArgument, whose what()
  /// is the Python's message, before allocating anything), then allocates every buffer for
  /// the model's N wheels; the state starts at rest at zero angles. Not to throw, check
  /// swmr::validation_error(model, params) first: with "" the constructor does not throw
  /// (but for std::bad_alloc).
  Controller(RobotModel model, ControllerParams params);
  ~Controller();
  /// Movable (a moved-from Controller may only be destroyed or assigned to), not copyable.
  Controller(Controller&&) noexcept;
  Controller& operator=(Controller&&) noexcept;

  /// Start at rest at the given steer angles (N values).
  void reset(Span<const double> steer_angles) noexcept;

  /// One control period (controller.step): the commands and every output of the period.
  /// Allocates nothing, never throws; the reference stays valid until the next step.
  const StepOutput& step(Command command, const Vec3& twist_des,
                         const Vec3& twist_acc_des, const Measurement& measured) noexcept;

  std::size_t num_wheels() const noexcept;
  const RobotModel& model() const noexcept;
  const ControllerParams& params() const noexcept;
  /// What the controller remembers between steps (swmr.ControllerState). The outputs of a
  /// step are its StepOutput; reading them here (state().steer_rates, ...) still works.
  const ControllerState& state() const noexcept;
  ControllerState& mutable_state() noexcept;
  /// The last step's output (what step() returned).
  const StepOutput& result() const noexcept;

 private:
  struct Workspace;  // the model, parameters, state, output and step buffers (controller.cpp)
  std::unique_ptr<Workspace> ws_;
};

}  // namespace swmr
