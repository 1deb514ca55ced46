// Mirror of src/swmr/geometry.py.
#include "swmr/geometry.hpp"

namespace swmr {
namespace geometry {

double wrap_to_pi(double angle) noexcept {
  double a = pymath::py_fmod(angle + PI, TWO_PI);
  if (a <= 0.0) a += TWO_PI;
  return a - PI;
}

double reduce_mod_pi(double angle) noexcept { return angle - PI * pymath::py_round(angle / PI); }

}  // namespace geometry
}  // namespace swmr
