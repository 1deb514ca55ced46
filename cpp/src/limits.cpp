// Mirror of src/swmr/limits.py.
#include "swmr/limits.hpp"

#include <algorithm>
#include <cmath>

namespace swmr {
namespace limits {

using pymath::py_max;
using pymath::py_min;

std::pair<double, double> eq12_rate_interval(double prev_rate, double rate_max, double accel_max,
                                             double dt) noexcept {
  const double bp = py_min(py_max(prev_rate, -rate_max), rate_max);
  return {py_max(bp - accel_max * dt, -rate_max), py_min(bp + accel_max * dt, rate_max)};
}

double _rise_after(double accel, double jerk_step) noexcept {
  if (accel <= jerk_step) return 0.0;
  // Python: m = math.ceil(a / j) - 1, an exact int; m * accel and jerk_step * m * (m + 1)
  // convert m and m + 1 = ceil(a / j) to float, correctly rounded: that is c - 1.0 and c.
  const double c = pymath::py_ceil(accel / jerk_step);
  const double m = c - 1.0;
  return m * accel - jerk_step * m * c * 0.5;
}

std::pair<double, double> jerk_rate_interval(double prev_rate, double prev_accel, double rate_max,
                                             double accel_max, double jerk_max,
                                             double dt) noexcept {
  const double js = jerk_max * dt;
  const double a_lo = py_max(prev_accel - js, -accel_max);
  const double a_hi = py_min(prev_accel + js, accel_max);
  double lo = py_max(prev_rate + dt * a_lo, -rate_max);
  double hi = py_min(prev_rate + dt * a_hi, rate_max);
  if (hi >= lo && hi + dt * _rise_after((hi - prev_rate) / dt, js) > rate_max) {
    hi = _bisect_last([&](double r) { return r + dt * _rise_after((r - prev_rate) / dt, js); },
                      rate_max, lo, hi);
  }
  if (hi >= lo && lo - dt * _rise_after((prev_rate - lo) / dt, js) < -rate_max) {
    // -bottom(-r) = r + t_s rise((r + prev_rate) / t_s)
    lo = -_bisect_last([&](double r) { return r + dt * _rise_after((r + prev_rate) / dt, js); },
                       rate_max, -hi, -lo);
  }
  return {lo, hi};
}

double braking_travel(double rate, double accel, double accel_max, double jerk_max,
                      double dt) noexcept {
  if (rate <= 0.0) return 0.0;
  double travel = 0.0;
  double a = accel;
  double r = rate;
  const double js = jerk_max * dt;
  const bool finite_jerk = std::isfinite(jerk_max);
  for (int k = 0; k < _MAX_BRAKE_STEPS; ++k) {
    a = finite_jerk ? py_max(a - js, -accel_max) : -accel_max;
    r = r + dt * a;
    if (r <= 0.0) break;
    travel += dt * r;
  }
  return travel;
}

std::pair<double, double> range_rate_interval(double angle, double prev_rate, double lo, double hi,
                                              double angle_min, double angle_max,
                                              double accel_max, double jerk_max,
                                              double dt) noexcept {
  auto upper = [&](double r) {
    return angle + dt * r + braking_travel(r, (r - prev_rate) / dt, accel_max, jerk_max, dt);
  };
  auto lower_neg = [&](double r) {  // -(lowest angle reached) for the command -r
    return -angle + dt * r + braking_travel(r, (r + prev_rate) / dt, accel_max, jerk_max, dt);
  };
  if (std::isfinite(angle_max) && hi >= lo && upper(hi) > angle_max) {
    hi = _bisect_last(upper, angle_max, lo, hi);
  }
  if (std::isfinite(angle_min) && hi >= lo && -lower_neg(-lo) < angle_min) {
    lo = -_bisect_last(lower_neg, -angle_min, -hi, -lo);
  }
  return {lo, hi};
}

std::optional<double> drive_scale(Span<const double> free, Span<const double> coupled,
                                  Span<const double> prev, double rate_max, double accel_max,
                                  double dt) noexcept {
  double s_lo = 0.0, s_hi = 1.0;
  const double step = accel_max * dt;
  const std::size_t n = std::min({free.size(), coupled.size(), prev.size()});
  for (std::size_t i = 0; i < n; ++i) {
    const double a = free[i], b = coupled[i], p = prev[i];
    // lo <= a s + b <= hi on the intersection of the rate and the acceleration intervals.
    double lo = p - step;
    if (lo < -rate_max) lo = -rate_max;
    double hi = p + step;
    if (hi > rate_max) hi = rate_max;
    if (a > 0.0) {
      double t = (lo - b) / a;
      if (t > s_lo) s_lo = t;
      t = (hi - b) / a;
      if (t < s_hi) s_hi = t;
    } else if (a < 0.0) {
      double t = (hi - b) / a;
      if (t > s_lo) s_lo = t;
      t = (lo - b) / a;
      if (t < s_hi) s_hi = t;
    } else if (!(lo <= b && b <= hi)) {
      return std::nullopt;
    }
  }
  if (s_hi < s_lo) return std::nullopt;
  return s_hi;
}

}  // namespace limits
}  // namespace swmr
