// The robot and the controller parameters (mirrors of swmr.RobotModel and
// swmr.ControllerParams). swmr::validate (swmr/validate.hpp) checks them as the Python does;
// swmr::Controller's constructor refuses what it refuses.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "swmr/types.hpp"

namespace swmr {

struct RobotModel;

namespace limits {

/// What a steer piece's braking rule leaves (SteerLimit::braking): the interval, and whether
/// the piece left none (then lo = hi is the rate steering the wheel back within it).
struct Braking {
  double lo, hi;
  bool stop;
};

/// One steer-rate interval piece (swmr.core.limits.SteerLimit): what it allows a wheel's
/// steer-rate command this step. interval narrows [lo, hi] (the pieces before it) to the
/// commands it admits and keeps viable (lo > hi: none); braking is its rule for a wheel left
/// without a viable command (default: within its interval, or the rate of [lo, hi] nearest
/// to it). anchor [rad], prev_rate [rad/s], prev_accel [rad/s^2].
class SteerLimit {
 public:
  virtual ~SteerLimit() = default;
  virtual std::pair<double, double> interval(double anchor, double prev_rate, double prev_accel,
                                             double lo, double hi) const noexcept = 0;
  virtual Braking braking(double anchor, double prev_rate, double prev_accel, double lo,
                          double hi) const noexcept;
  /// The interval depends on the anchor (a synchronised anchor that leaves none may fall back).
  virtual bool uses_anchor() const noexcept { return false; }
};

/// What every steer piece may depend on: the other enforced limits' jerk and stops.
struct SteerContext {
  double jerk_max;  // the enforced steer-jerk limit [rad/s^3] (inf: none)
  std::optional<std::pair<double, double>> stops;  // the enforced finite steer stops [rad]
};

/// A limit's parameters by name, as the Python component's fields.
using LimitValues = std::vector<std::pair<std::string, double>>;

/// A limit beyond the paper's eq. (12), in ControllerParams::limits (swmr.core.limits.Limit):
/// it owns its parameters (validation_error names a bad one and its range, as the Python) and
/// yields the pieces it limits; every hook defaults to "nothing".
class Limit {
 public:
  virtual ~Limit() = default;
  /// Its name in files and in the Python component (`[[limits]] kind = "steer_jerk"`).
  virtual const char* kind() const noexcept = 0;
  /// Its class name, as validation messages name it ("SteerJerk").
  virtual const char* name() const noexcept = 0;
  /// Its parameters by name (what the Python component's fields hold).
  virtual LimitValues values() const { return {}; }
  /// The first reason its parameters are invalid, or "".
  virtual std::string validation_error() const { return ""; }
  /// Its steer-rate interval piece for the model at period dt; nullptr: none.
  virtual std::unique_ptr<SteerLimit> steer(const RobotModel&, double, const SteerContext&) const {
    return nullptr;
  }
  /// The steer jerk it bounds [rad/s^3] (inf: none).
  virtual double steer_jerk_max(const RobotModel&) const noexcept {
    return std::numeric_limits<double>::infinity();
  }
  /// The finite steer stops it keeps [rad], if any.
  virtual std::optional<std::pair<double, double>> steer_stops(const RobotModel&) const noexcept {
    return std::nullopt;
  }
  /// Whether it scales the twist to the model's drive limits.
  virtual bool drive_limited(const RobotModel&) const noexcept { return false; }
  /// The sideways contact acceleration it bounds [m/s^2] (inf: none).
  virtual double contact_accel_max() const noexcept {
    return std::numeric_limits<double>::infinity();
  }
};

/// The model's steer-jerk limit (SteerJerk); plan_share: the share of it the ramp-down before
/// steer_rate_max is planned at, in [0.01, 1].
class SteerJerk final : public Limit {
 public:
  explicit SteerJerk(double plan_share = 1.0) : plan_share(plan_share) {}
  double plan_share;
  const char* kind() const noexcept override { return "steer_jerk"; }
  const char* name() const noexcept override { return "SteerJerk"; }
  LimitValues values() const override { return {{"plan_share", plan_share}}; }
  std::string validation_error() const override;
  std::unique_ptr<SteerLimit> steer(const RobotModel& model, double dt,
                                    const SteerContext& context) const override;
  double steer_jerk_max(const RobotModel& model) const noexcept override;
};

/// The model's steer stops, kept now and while braking afterwards (SteerRange).
class SteerRange final : public Limit {
 public:
  const char* kind() const noexcept override { return "steer_range"; }
  const char* name() const noexcept override { return "SteerRange"; }
  std::unique_ptr<SteerLimit> steer(const RobotModel& model, double dt,
                                    const SteerContext& context) const override;
  std::optional<std::pair<double, double>> steer_stops(const RobotModel& model) const noexcept override;
};

/// The model's drive rate and acceleration limits (DriveLimits).
class DriveLimits final : public Limit {
 public:
  const char* kind() const noexcept override { return "drive"; }
  const char* name() const noexcept override { return "DriveLimits"; }
  bool drive_limited(const RobotModel&) const noexcept override { return true; }
};

/// The contact's grip, projective ICR (Grip): accel_max [m/s^2] = mu g, > 0.
class Grip final : public Limit {
 public:
  explicit Grip(double accel_max = 9.81) : accel_max(accel_max) {}
  double accel_max;
  const char* kind() const noexcept override { return "grip"; }
  const char* name() const noexcept override { return "Grip"; }
  LimitValues values() const override { return {{"accel_max", accel_max}}; }
  std::string validation_error() const override;
  double contact_accel_max() const noexcept override { return accel_max; }
};

/// ControllerParams::limits: the limits beyond eq. (12), in the order their steer pieces apply.
using Limits = std::vector<std::shared_ptr<const Limit>>;

/// The limit of `kind` with these parameters (the Python component's fields; absent ones at
/// their defaults), or nullptr for a kind the core does not have. Throws swmr::InvalidArgument
/// for a parameter name the kind lacks.
std::shared_ptr<const Limit> make_limit(const std::string& kind, const LimitValues& values);
/// The kinds make_limit knows, in registration order.
std::vector<std::string> limit_kinds();

/// Registers a limit class with make_limit: `static const Registration reg{"kind", factory}`
/// beside the class (see SteerRateCap in src/limits.cpp).
struct Registration {
  using Factory = std::shared_ptr<const Limit> (*)(const LimitValues&);
  Registration(const char* kind, Factory factory);
};

}  // namespace limits

/// The fields of swmr.RobotModel the step reads. SI units.
struct RobotModel {
  std::vector<Point> hip_positions;  // h_i in the base frame [m], N >= 3
  double steer_offset = 0.0;         // d [m]
  double wheel_radius = 0.1;         // r_w [m]
  double steer_rate_max = 2.0;       // [rad/s]
  double steer_accel_max = 25.0;     // [rad/s^2]
  double drive_rate_max = std::numeric_limits<double>::infinity();   // [rad/s]
  double drive_accel_max = std::numeric_limits<double>::infinity();  // [rad/s^2]
  double steer_jerk_max = std::numeric_limits<double>::infinity();   // [rad/s^3]
  double steer_angle_min = -std::numeric_limits<double>::infinity();  // [rad]
  double steer_angle_max = std::numeric_limits<double>::infinity();   // [rad]
  std::string name = "robot";        // named in validation messages
};

/// Eq. (7)/(8) saturation: the paper's per-component tanh, or the tanh of the norm.
enum class Saturation { component, norm };
enum class Anchor { measured, reference };
enum class SingularMode { push, settle };
/// The ICR's space: the paper's plane (X, Y) [m], or the projective plane (swmr.projective).
enum class IcrSpace { planar, projective };
/// Planar ICR, a pure translation: the paper's ICR saturated at R_inf (an arc), the wheels
/// steered parallel at R_inf (a straight line), or that engaged on the wheels' spread.
enum class Translation { saturated, exact, handover };

/// swmr.ControllerParams; the defaults are the paper's Table I.
struct ControllerParams {
  double dt = 0.025;
  double icr_gain = 3.7;
  double twist_gain = 2.0;
  double icr_radius_max = 10.0;
  double icr_rate_max = 10.0;
  double icr_eps = 1e-9;
  double parallel_threshold = 0.005;
  double singular_zone_radius = 0.015;
  double odometry_damping = 1e-3;
  double projection_damping = 1e-3;
  double side_switch_radius = 0.1;
  Saturation icr_saturation = Saturation::component;
  double command_timeout = 0.5;
  double linear_speed_max = std::numeric_limits<double>::infinity();
  double angular_speed_max = std::numeric_limits<double>::infinity();
  double measurement_tolerance = 0.3;
  double encoder_freeze_angle = 0.05;
  double measurement_timeout = 0.5;
  Anchor anchor = Anchor::measured;
  double reference_sync_time = std::numeric_limits<double>::infinity();
  bool twist_feedforward = false;
  Translation translation = Translation::saturated;  // planar ICR: a pure translation
  bool project_without_dropped = false;
  SingularMode singular_mode = SingularMode::push;
  // Control at every period 1-25 ms, off in the paper's configuration:
  bool steer_braking = false;            // clamped eq. (14) rates follow the time-optimal stop
  bool icr_least_squares = false;        // eq. (9) as the point nearest all axle lines
  bool steer_resync = false;             // re-converge on ICR_curr after a dropped/relaxed QP
  bool odometry_reference_rates = false; // eq. (6)'s d beta_dot term from the commands
  bool settle_own_hip = false;           // the settling rule only for ICR*'s own hip
  // The ICR on the unit sphere, antipodes identified (eqs. 7-14 with no R_inf, no tanh):
  IcrSpace icr_space = IcrSpace::planar;
  // eq. (15)'s correction beyond xi_dot* bounded by this share of the command's speed (inf:
  // unbounded, the paper); held at the bound longer than stall_time [s]: TWIST_STALLED.
  double twist_correction_max = std::numeric_limits<double>::infinity();
  double stall_time = std::numeric_limits<double>::infinity();
  // The limits beyond eq. (12), their steer intervals intersected in this order (the
  // paper's configuration keeps the steer stops).
  limits::Limits limits = {std::make_shared<limits::SteerRange>()};

  /// ControllerParams.robust(): every improvement beyond the paper (the same values as the
  /// Python preset; tests/test_native.py compares them field by field).
  static ControllerParams robust() noexcept {
    ControllerParams p;
    p.icr_space = IcrSpace::projective;
    p.anchor = Anchor::reference;
    p.reference_sync_time = 2.0;
    p.twist_feedforward = true;
    p.project_without_dropped = true;
    p.twist_gain = 10.0;
    p.icr_gain = 20.0;
    p.icr_rate_max = 30.0;
    p.singular_mode = SingularMode::settle;
    p.limits = {std::make_shared<limits::SteerJerk>(0.1), std::make_shared<limits::SteerRange>(),
                std::make_shared<limits::DriveLimits>()};
    p.steer_braking = true;
    p.steer_resync = true;
    p.odometry_reference_rates = true;
    p.settle_own_hip = true;
    p.twist_correction_max = 0.2;
    p.stall_time = 0.5;
    return p;
  }

  /// Per-step weight of the measurement in the reference anchor: min(1, t_s / tau).
  double sync_gain() const noexcept;
};

}  // namespace swmr
