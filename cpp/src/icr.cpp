// Mirror of src/swmr/icr.py.
#include "swmr/icr.hpp"

#include <cmath>

#include "swmr/geometry.hpp"
#include "swmr/pymath.hpp"

namespace swmr {
namespace icr {

using geometry::sign;
using pymath::py_hypot;

double _saturate(double x, double limit) noexcept { return limit * std::tanh(x / limit); }

Point _saturate_norm(double x, double y, double limit) noexcept {
  const double r = py_hypot(x, y);
  if (r == 0.0 || !std::isfinite(r)) {
    if (std::isinf(r)) {  // direction of an infinite vector: keep signs of the infinite parts
      const double ux = std::isinf(x) ? std::copysign(1.0, x) : 0.0;
      const double uy = std::isinf(y) ? std::copysign(1.0, y) : 0.0;
      const double n = py_hypot(ux, uy);
      return {limit * ux / n, limit * uy / n};
    }
    return {0.0, 0.0};
  }
  const double k = limit * std::tanh(r / limit) / r;
  return {k * x, k * y};
}

Point desired_icr(const Vec3& twist, double icr_radius_max, double icr_eps,
                  Saturation saturation) noexcept {
  const double vx = twist[0], vy = twist[1], w = twist[2];
  const double den = w + sign(w) * icr_eps;
  const double x = -vy / den, y = vx / den;
  if (saturation == Saturation::component) {
    return {_saturate(x, icr_radius_max), _saturate(y, icr_radius_max)};
  }
  return _saturate_norm(x, y, icr_radius_max);
}

Point desired_icr_rate(const Vec3& twist, const Vec3& twist_acc, double icr_rate_max,
                       double icr_eps, Saturation saturation) noexcept {
  const double vx = twist[0], vy = twist[1], w = twist[2];
  const double ax = twist_acc[0], ay = twist_acc[1], aw = twist_acc[2];
  const double den = w * w + icr_eps;
  const double x = (-ay * w + vy * aw) / den;
  const double y = (ax * w - vx * aw) / den;
  if (saturation == Saturation::component) {
    return {_saturate(x, icr_rate_max), _saturate(y, icr_rate_max)};
  }
  return _saturate_norm(x, y, icr_rate_max);
}

std::optional<Point> axle_intersection(Point hip_i, double beta_i, Point hip_j,
                                       double beta_j) noexcept {
  const double ci = std::cos(beta_i), si = std::sin(beta_i);
  const double cj = std::cos(beta_j), sj = std::sin(beta_j);
  const double det = ci * sj - si * cj;
  if (det == 0.0) return std::nullopt;
  const double bi = ci * hip_i.x + si * hip_i.y;
  const double bj = cj * hip_j.x + sj * hip_j.y;
  return Point{(bi * sj - si * bj) / det, (ci * bj - cj * bi) / det};
}

Point current_icr(Span<const Point> hips, Span<const double> steer_angles,
                  double parallel_threshold, double icr_radius_max) noexcept {
  const std::size_t n = steer_angles.size();
  double best = -1.0;
  std::size_t bi = 0, bj = 1;
  constexpr double pi = geometry::PI;
  constexpr double half_pi = 0.5 * pi;
  for (std::size_t i = 0; i < n; ++i) {
    const double bi_ = steer_angles[i];
    for (std::size_t j = i + 1; j < n; ++j) {
      const double x = bi_ - steer_angles[j];
      // |reduce_mod_pi(x)|, as the Python inlines it: within +-pi/2 round(x / pi) is 0.
      double diff;
      if (-half_pi < x && x < half_pi) {
        diff = x >= 0.0 ? x : -x;
      } else {
        diff = std::fabs(x - pi * pymath::py_round(x / pi));
      }
      if (diff > best) {
        best = diff;
        bi = i;
        bj = j;
      }
    }
  }
  const double r = icr_radius_max;
  std::optional<Point> p;
  if (best >= parallel_threshold) {
    p = axle_intersection(hips[bi], steer_angles[bi], hips[bj], steer_angles[bj]);
  }
  if (!p) {
    const double b = steer_angles[bi];
    return {-r * std::sin(b), r * std::cos(b)};
  }
  using pymath::py_max;
  using pymath::py_min;
  return {py_min(py_max(p->x, -r), r), py_min(py_max(p->y, -r), r)};
}

double side_of_axle(Point hip, double beta, Point icr) noexcept {
  return sign(-std::sin(beta) * (icr.x - hip.x) + std::cos(beta) * (icr.y - hip.y));
}

std::pair<int, double> nearest_hip(Span<const Point> hips, Point icr) noexcept {
  int best_i = 0;
  double best_d = pymath::inf;
  for (std::size_t i = 0; i < hips.size(); ++i) {
    const double dd = py_hypot(icr.x - hips[i].x, icr.y - hips[i].y);
    if (dd < best_d) {
      best_i = static_cast<int>(i);
      best_d = dd;
    }
  }
  return {best_i, best_d};
}

Point singularity_push(Point icr_curr, Point hip, double beta_s, double zone_radius) noexcept {
  const double nx = -std::sin(beta_s), ny = std::cos(beta_s);
  const double sgm = sign(nx * (hip.x - icr_curr.x) + ny * (hip.y - icr_curr.y));
  const double k = 2.0 * zone_radius * sgm;
  return {icr_curr.x + k * nx, icr_curr.y + k * ny};
}

std::optional<double> steer_angle_to_icr(Point hip, Point icr) noexcept {
  const double dx = icr.x - hip.x, dy = icr.y - hip.y;
  if (std::fabs(dx) <= 1e-9 && std::fabs(dy) <= 1e-9) return std::nullopt;
  return pymath::py_atan2(dy, dx) - 0.5 * geometry::PI;
}

}  // namespace icr
}  // namespace swmr
