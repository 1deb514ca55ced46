// The guards at the control step's boundary (beyond the paper); mirror of src/swmr/core/guards.py.
// The conversion of arbitrary objects to floats (guards.as_vec3 / as_floats) stays in Python:
// these take what it produced (finite floats, or "malformed").
#pragma once

#include "swmr/status.hpp"
#include "swmr/types.hpp"

namespace swmr {
namespace guards {

inline constexpr Vec3 ZERO_TWIST{0.0, 0.0, 0.0};
inline constexpr double TIME_ROUNDOFF = 1e-9;  // [s]
// A command (or derivative) component beyond this is absurd: zero twist (NUMERIC_OVERFLOW).
inline constexpr double COMMAND_MAGNITUDE_MAX = 1e100;

/// Uniform scale <= 1 bringing |v| and |omega| within their maxima (keeps the ICR).
double saturation_scale(const Vec3& twist, double linear_speed_max,
                        double angular_speed_max) noexcept;

/// What check_command made of a command.
struct CommandCheck {
  Vec3 twist;      // xi_dot* to follow
  Vec3 twist_acc;  // xi_ddot* to follow
  Vec3 accepted;   // the command to remember
  double age;      // time since accepted was given [s]
  Status status;
};

/// The command to follow this step (magnitude bound, timeout, saturation). twist_acc_des is
/// zero when the Python gets None.
CommandCheck check_command(Command kind, const Vec3& twist_des, const Vec3& twist_acc_des,
                           const Vec3& last_command, double command_age, double dt,
                           double command_timeout, double linear_speed_max,
                           double angular_speed_max) noexcept;

/// What check_measurement made of a well-formed measurement (the unwrapped angles and the
/// new unseen travel are written out).
struct MeasurementCheck {
  bool good;  // neither inconsistent nor frozen
  Status status;
};

/// Validate a well-formed measurement meas_b (N finite floats) against the controller's own
/// reference. raw_steer_angles and unseen_travel are empty on the first step (not tracked).
MeasurementCheck check_measurement(Span<const double> meas_b, Span<const double> reference_angles,
                                   Span<const double> reference_rates,
                                   Span<const double> raw_steer_angles,
                                   Span<const double> unseen_travel, double tolerance,
                                   double freeze_angle, double dt, Span<double> angles_out,
                                   Span<double> unseen_out) noexcept;

/// Whether absurd finite inputs overflowed the twist or the drive commands: the sum
/// t0 + t1 + t2 + sum(drive_rates), sum() as CPython's (pymath::py_sum).
bool overflowed(const Vec3& twist, Span<const double> drive_rates) noexcept;

}  // namespace guards
}  // namespace swmr
