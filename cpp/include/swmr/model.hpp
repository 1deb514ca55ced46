// The robot and the controller parameters (mirrors of swmr.RobotModel and
// swmr.ControllerParams). swmr::validate (swmr/validate.hpp) checks them as the Python does;
// swmr::Controller's constructor refuses what it refuses.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "swmr/types.hpp"

namespace swmr {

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
  bool enforce_drive_limits = false;
  bool enforce_steer_jerk = false;
  bool enforce_steer_range = true;
  // Control at every period 1-25 ms, off in the paper's configuration:
  bool steer_braking = false;            // clamped eq. (14) rates follow the time-optimal stop
  bool icr_least_squares = false;        // eq. (9) as the point nearest all axle lines
  bool steer_resync = false;             // re-converge on ICR_curr after a dropped/relaxed QP
  bool odometry_reference_rates = false; // eq. (6)'s d beta_dot term from the commands
  bool settle_own_hip = false;           // the settling rule only for ICR*'s own hip
  double jerk_plan_share = 1.0;          // share of J at which the v_max ramp-down is planned
  // The ICR on the unit sphere, antipodes identified (eqs. 7-14 with no R_inf, no tanh):
  IcrSpace icr_space = IcrSpace::planar;
  // eq. (15)'s correction beyond xi_dot* bounded by this share of the command's speed (inf:
  // unbounded, the paper); held at the bound longer than stall_time [s]: TWIST_STALLED.
  double twist_correction_max = std::numeric_limits<double>::infinity();
  double stall_time = std::numeric_limits<double>::infinity();
  // Projective ICR: the sideways acceleration [m/s^2] a moving wheel's contact takes (mu g):
  // the ICR turns a wheel at speed v by at most this / v rad/s (inf: no bound).
  double contact_accel_max = std::numeric_limits<double>::infinity();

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
    p.enforce_drive_limits = true;
    p.enforce_steer_jerk = true;
    p.enforce_steer_range = true;
    p.steer_braking = true;
    p.steer_resync = true;
    p.odometry_reference_rates = true;
    p.settle_own_hip = true;
    p.jerk_plan_share = 0.1;
    p.twist_correction_max = 0.2;
    p.stall_time = 0.5;
    return p;
  }

  /// Per-step weight of the measurement in the reference anchor: min(1, t_s / tau).
  double sync_gain() const noexcept;
};

}  // namespace swmr
