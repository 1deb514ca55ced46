// Planar geometry helpers (mirror of src/swmr/core/geometry.py); inline: they run in O(N^2) loops.
#pragma once

#include "swmr/pymath.hpp"

namespace swmr {
namespace geometry {

inline constexpr double PI = 3.141592653589793;  // math.pi
inline constexpr double TWO_PI = 2.0 * PI;
inline constexpr double HALF_PI = 0.5 * PI;

/// Wrap an angle [rad] to the interval (-pi, pi]: angle - 2 pi k for the nearest k (exact IEEE
/// remainder); -pi is returned as pi.
inline double wrap_to_pi(double angle) noexcept {
  const double a = pymath::py_remainder(angle, TWO_PI);
  return a == -PI ? PI : a;
}

/// The number k of half turns reduce_mod_pi removes: round(angle / pi) (an integer-valued
/// double; half to even as Python's round()).
inline double pi_turns(double angle) noexcept {
  if (-HALF_PI < angle && angle < HALF_PI) return 0.0;  // what round() gives there, cheaper
  return pymath::py_round(angle / PI);
}

/// Reduce an angle [rad] modulo pi to [-pi/2, pi/2] (the pi-flip rule, corrected eq. 14):
/// angle - pi round(angle / pi), with turns = pi_turns(angle) when the caller has it.
inline double reduce_mod_pi(double angle, double turns) noexcept {
  return turns != 0.0 ? angle - PI * turns : angle;  // angle - 0.0 is angle, bit for bit
}
inline double reduce_mod_pi(double angle) noexcept { return reduce_mod_pi(angle, pi_turns(angle)); }

/// Sign with sign(0) = +1, as in the paper's eq. (7) (and -1 for nan, as the Python).
inline double sign(double x) noexcept { return x >= 0.0 ? 1.0 : -1.0; }

}  // namespace geometry
}  // namespace swmr
