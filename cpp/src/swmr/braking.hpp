// Braking-aware steering and re-synchronisation for short control periods (beyond the paper);
// mirror of src/swmr/core/braking.py.
#pragma once

#include "swmr/types.hpp"

namespace swmr {
namespace braking {

inline constexpr int APPROACH_ITERS = 40;

/// Bisection: the largest x in [lo, hi] found with pred(x) true, for pred true at lo, false
/// above some point (monotone), after `iterations` halvings.
template <class Pred>
double largest_true(Pred&& pred, double lo, double hi, int iterations) noexcept {
  for (int k = 0; k < iterations; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (pred(mid)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

/// Shortest travel [rad] of a joint at rate > 0 with acceleration accel until at rest with
/// zero acceleration, under |accel| <= a_max and |jerk| <= J (0 for rate <= 0).
double stop_distance(double rate, double accel, double accel_max, double jerk_max) noexcept;

/// Steer-rate command in [lo, hi] moving the joint by delta [rad] time-optimally.
double approach_rate(double delta, double prev_rate, double lo, double hi, double accel_max,
                     double jerk_max, double dt) noexcept;

/// For each wheel, the angle nearest anchor[i] whose axle line through aim_points[i] passes
/// through icr (eqs. 13, 14); a wheel whose aim point is on icr keeps its anchor.
void angles_toward(Span<const Point> aim_points, Span<const double> anchor, Point icr,
                   Span<double> out) noexcept;

/// Each of eq. (13)'s angles (angle_valid[i] false: None) reduced modulo pi to the one
/// nearest its anchor (eq. 14) into out; None keeps the anchor angle. out may be angles.
void nearest_angles(Span<const double> angles, Span<const bool> angle_valid,
                    Span<const double> anchor, Span<double> out) noexcept;

/// Each wheel's turn [rad] to the parallel heading of a pure translation toward icr_des.
void translation_offsets(Span<const double> anchor, Point icr_des, Span<double> out) noexcept;

/// Parallel lines at the wheels' mean heading (eq. 16's rows while the wheels turn parallel).
void translation_projection_angles(Span<const double> anchor, Point icr_des,
                                   Span<double> out) noexcept;

/// Whether the wheels' turns to a pure translation's heading all lie within 2 max|h| / R_inf
/// of their mean. scratch holds N values.
bool wheels_nearly_parallel(Span<const Point> hips, Span<const double> anchor, Point icr_desired,
                            double icr_radius_max, Span<double> scratch) noexcept;

}  // namespace braking
}  // namespace swmr
