// Joint limits beyond the paper: steer jerk, steer range, drive rate and acceleration; mirror
// of src/swmr/limits.py. Each narrows a wheel's steer-rate interval (eq. 12) or scales the
// base twist uniformly.
#pragma once

#include <cmath>
#include <optional>
#include <utility>

#include "swmr/pymath.hpp"
#include "swmr/types.hpp"

namespace swmr {
namespace limits {

inline constexpr int _BISECT_ITERS = 48;          // interval / 2^48
inline constexpr double _SLACK = 1e-12;           // relative round-off accepted on a bound
inline constexpr int _MAX_BRAKE_STEPS = 100000;   // a guard only

/// Reachable steer-rate interval of one wheel (eq. 12) [rad/s].
std::pair<double, double> eq12_rate_interval(double prev_rate, double rate_max, double accel_max,
                                             double dt) noexcept;

/// Sum over k >= 1 of max(a - k j, 0) for a positive acceleration ramped down by j per sample.
double _rise_after(double accel, double jerk_step) noexcept;

/// Largest x in [lo, hi] with fn(x) <= bound, for fn non-decreasing (48 bisections); a value
/// below lo if even lo is infeasible (beyond the relative slack _SLACK).
template <class Fn>
double _bisect_last(Fn&& fn, double bound, double lo, double hi) noexcept {
  const double f_lo = fn(lo);
  if (f_lo > bound) {
    return f_lo <= bound + _SLACK * (1.0 + std::fabs(bound)) ? lo : lo - 1.0;
  }
  for (int k = 0; k < _BISECT_ITERS; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (fn(mid) <= bound) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

/// Steer-rate interval respecting a jerk limit, viable for the rate limit; lo > hi: none.
std::pair<double, double> jerk_rate_interval(double prev_rate, double prev_accel, double rate_max,
                                             double accel_max, double jerk_max,
                                             double dt) noexcept;

/// Angle still travelled [rad] after a command rate > 0 when braking as hard as the limits
/// allow, until the rate is <= 0. Zero for rate <= 0.
double braking_travel(double rate, double accel, double accel_max, double jerk_max,
                      double dt) noexcept;

/// Narrow the steer-rate interval [lo, hi] so the steer angle stays within
/// [angle_min, angle_max] now and while braking afterwards; lo > hi: none is viable.
std::pair<double, double> range_rate_interval(double angle, double prev_rate, double lo, double hi,
                                              double angle_min, double angle_max,
                                              double accel_max, double jerk_max,
                                              double dt) noexcept;

/// Largest s in [0, 1] with every s free_i + coupled_i within the drive-rate limit and within
/// accel_max t_s of prev_i; nullopt if none (sizes: the shortest decides).
std::optional<double> drive_scale(Span<const double> free, Span<const double> coupled,
                                  Span<const double> prev, double rate_max, double accel_max,
                                  double dt) noexcept;

}  // namespace limits
}  // namespace swmr
