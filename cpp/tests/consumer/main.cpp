// Uses the installed headers and library: the ICR of a spinning square robot is its centre.
#include <swmr/icr.hpp>

#include <array>
#include <cmath>
#include <cstdio>

int main() {
  const std::array<swmr::Point, 4> hips{{{0.2, 0.2}, {-0.2, 0.2}, {-0.2, -0.2}, {0.2, -0.2}}};
  std::array<double, 4> beta{};
  for (int i = 0; i < 4; ++i) beta[i] = std::atan2(hips[i].x, -hips[i].y);
  const swmr::Point c = swmr::icr::current_icr(hips, beta, 0.005, 10.0);
  std::printf("current ICR (%.3g, %.3g)\n", c.x, c.y);
  return std::fabs(c.x) < 1e-12 && std::fabs(c.y) < 1e-12 ? 0 : 1;
}
