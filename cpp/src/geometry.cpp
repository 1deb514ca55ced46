// Mirror of src/swmr/geometry.py.
#include "swmr/geometry.hpp"

namespace swmr {
namespace geometry {

double wrap_to_pi(double angle) noexcept {
  const double a = pymath::py_remainder(angle, TWO_PI);
  return a == -PI ? PI : a;
}

double pi_turns(double angle) noexcept { return pymath::py_round(angle / PI); }

double reduce_mod_pi(double angle) noexcept { return angle - PI * pi_turns(angle); }

double reduce_mod_pi(double angle, double turns) noexcept { return angle - PI * turns; }

}  // namespace geometry
}  // namespace swmr
