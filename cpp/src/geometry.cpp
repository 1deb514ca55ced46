// Mirror of src/swmr/geometry.py.
#include "swmr/geometry.hpp"

namespace swmr {
namespace geometry {

double wrap_to_pi(double angle) noexcept {
  const double a = pymath::py_remainder(angle, TWO_PI);
  return a == -PI ? PI : a;
}

double pi_turns(double angle) noexcept {
  if (-HALF_PI < angle && angle < HALF_PI) return 0.0;  // what round() gives there, cheaper
  return pymath::py_round(angle / PI);
}

double reduce_mod_pi(double angle) noexcept { return reduce_mod_pi(angle, pi_turns(angle)); }

double reduce_mod_pi(double angle, double turns) noexcept {
  return turns != 0.0 ? angle - PI * turns : angle;  // angle - 0.0 is angle, bit for bit
}

}  // namespace geometry
}  // namespace swmr
