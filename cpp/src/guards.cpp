// Mirror of src/swmr/core/guards.py (after the conversion to floats).
#include "swmr/guards.hpp"

#include <cmath>

#include "swmr/geometry.hpp"
#include "swmr/pymath.hpp"

namespace swmr {
namespace guards {

double saturation_scale(const Vec3& twist, double linear_speed_max,
                        double angular_speed_max) noexcept {
  const double v = pymath::py_hypot(twist[0], twist[1]);
  const double w = std::fabs(twist[2]);
  double scale = 1.0;
  if (v > linear_speed_max) scale = linear_speed_max / v;
  if (w * scale > angular_speed_max) scale = angular_speed_max / w;
  return scale;
}

CommandCheck check_command(Command kind, const Vec3& twist_des, const Vec3& twist_acc_des,
                           const Vec3& last_command, double command_age, double dt,
                           double command_timeout, double linear_speed_max,
                           double angular_speed_max) noexcept {
  Vec3 cmd, acc;
  double age;
  if (kind == Command::none) {
    cmd = last_command;
    acc = ZERO_TWIST;
    age = command_age + dt;
  } else if (kind == Command::rejected) {
    return {ZERO_TWIST, ZERO_TWIST, ZERO_TWIST, 0.0, status::COMMAND_REJECTED};
  } else {
    cmd = twist_des;
    acc = twist_acc_des;
    age = 0.0;
    const double big = COMMAND_MAGNITUDE_MAX;
    for (const Vec3* v : {&cmd, &acc}) {
      for (const double x : *v) {
        if (!(-big <= x && x <= big)) {
          return {ZERO_TWIST, ZERO_TWIST, ZERO_TWIST, 0.0, status::NUMERIC_OVERFLOW};
        }
      }
    }
  }
  if (age > command_timeout + TIME_ROUNDOFF) {
    return {ZERO_TWIST, ZERO_TWIST, ZERO_TWIST, age, status::COMMAND_STALE};
  }
  const Status held = kind == Command::none ? status::COMMAND_HELD : status::NONE;
  const double scale = saturation_scale(cmd, linear_speed_max, angular_speed_max);
  if (scale < 1.0) {
    cmd = Vec3{cmd[0] * scale, cmd[1] * scale, cmd[2] * scale};
    acc = Vec3{acc[0] * scale, acc[1] * scale, acc[2] * scale};
    return {cmd, acc, cmd, age, status::COMMAND_SATURATED | held};
  }
  return {cmd, acc, cmd, age, held};
}

MeasurementCheck check_measurement(Span<const double> meas_b, Span<const double> reference_angles,
                                   Span<const double> reference_rates,
                                   Span<const double> raw_steer_angles,
                                   Span<const double> unseen_travel, double tolerance,
                                   double freeze_angle, double dt, Span<double> angles_out,
                                   Span<double> unseen_out) noexcept {
  const std::size_t n = reference_angles.size();
  bool wrapped = false, inconsistent = false, frozen = false;
  const bool tracked = raw_steer_angles.size() == n && unseen_travel.size() == n;
  for (std::size_t i = 0; i < n; ++i) {
    const double b = meas_b[i];
    double d = b - reference_angles[i];
    if (std::fabs(d) > geometry::PI) {
      d = geometry::wrap_to_pi(d);
      wrapped = true;
    }
    if (!(std::fabs(d) <= tolerance)) inconsistent = true;
    angles_out[i] = reference_angles[i] + d;
    double u = 0.0;
    if (tracked && b == raw_steer_angles[i]) {
      u = unseen_travel[i] + std::fabs(reference_rates[i]) * dt;
      if (u > freeze_angle) frozen = true;
    }
    unseen_out[i] = u;
  }
  Status s = status::NONE;
  if (wrapped) s |= status::MEASUREMENT_WRAPPED;
  if (inconsistent) s |= status::MEASUREMENT_INCONSISTENT;
  if (frozen) s |= status::ENCODER_FROZEN;
  return {!(inconsistent || frozen), s};
}

bool overflowed(const Vec3& twist, Span<const double> drive_rates) noexcept {
  const double sum = pymath::py_sum(drive_rates.data(), drive_rates.size());
  return !std::isfinite(twist[0] + twist[1] + twist[2] + sum);
}

}  // namespace guards
}  // namespace swmr
