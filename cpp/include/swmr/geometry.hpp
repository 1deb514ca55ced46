// Planar geometry helpers (mirror of src/swmr/geometry.py).
#pragma once

#include "swmr/pymath.hpp"

namespace swmr {
namespace geometry {

inline constexpr double PI = 3.141592653589793;  // math.pi
inline constexpr double TWO_PI = 2.0 * PI;
inline constexpr double HALF_PI = 0.5 * PI;

/// Wrap an angle [rad] to the interval (-pi, pi]: angle - 2 pi k for the nearest k (exact IEEE
/// remainder); -pi is returned as pi.
double wrap_to_pi(double angle) noexcept;

/// The number k of half turns reduce_mod_pi removes: round(angle / pi) (an integer-valued
/// double; half to even as Python's round()).
double pi_turns(double angle) noexcept;

/// Reduce an angle [rad] modulo pi to [-pi/2, pi/2] (the pi-flip rule, corrected eq. 14):
/// angle - pi round(angle / pi).
double reduce_mod_pi(double angle) noexcept;

/// The same with turns = pi_turns(angle) already known.
double reduce_mod_pi(double angle, double turns) noexcept;

/// Sign with sign(0) = +1, as in the paper's eq. (7) (and -1 for nan, as the Python).
inline double sign(double x) noexcept { return x >= 0.0 ? 1.0 : -1.0; }

}  // namespace geometry
}  // namespace swmr
