// Mirror of src/swmr/core/icr.py.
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
  for (std::size_t i = 0; i < n; ++i) {
    const double bi_ = steer_angles[i];
    for (std::size_t j = i + 1; j < n; ++j) {
      // the angle between the axle lines
      const double diff = std::fabs(geometry::reduce_mod_pi(bi_ - steer_angles[j]));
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

Point singularity_push(Point icr_curr, Point hip, double beta_s, double zone_radius) noexcept {
  const double nx = -std::sin(beta_s), ny = std::cos(beta_s);
  const double sgm = sign(nx * (hip.x - icr_curr.x) + ny * (hip.y - icr_curr.y));
  const double k = 2.0 * zone_radius * sgm;
  return {icr_curr.x + k * nx, icr_curr.y + k * ny};
}

std::optional<double> steer_angle_to_icr(Point hip, Point icr, double tol) noexcept {
  const double dx = icr.x - hip.x, dy = icr.y - hip.y;
  if (std::fabs(dx) <= tol && std::fabs(dy) <= tol) return std::nullopt;
  return pymath::py_atan2(dy, dx) - 0.5 * geometry::PI;
}

void hips_by_distance(Span<const Point> hips, Point icr, Span<HipDistance> out) noexcept {
  const std::size_t n = hips.size();
  // sorted() of (distance, index) tuples: by distance, then index; insertion sort (N small).
  for (std::size_t i = 0; i < n; ++i) {
    const HipDistance e{py_hypot(icr.x - hips[i].x, icr.y - hips[i].y), static_cast<int>(i)};
    std::size_t k = i;
    while (k > 0 && (e.distance < out[k - 1].distance ||
                     (e.distance == out[k - 1].distance && e.index < out[k - 1].index))) {
      out[k] = out[k - 1];
      --k;
    }
    out[k] = e;
  }
}

std::optional<std::pair<Point, int>> settle_target(Point icr_desired, Point icr_current,
                                                   Span<const Point> hips,
                                                   Span<const double> anchor,
                                                   double zone_radius) noexcept {
  for (std::size_t j = 0; j < hips.size(); ++j) {
    const Point h = hips[j];
    const double dx = icr_desired.x - h.x, dy = icr_desired.y - h.y;
    if (dx * dx + dy * dy < zone_radius * zone_radius) {
      double ux = icr_current.x - h.x, uy = icr_current.y - h.y;
      double norm = py_hypot(ux, uy);
      if (norm < SETTLE_ON_HIP_TOL) {  // on the hip: leave along its axle
        ux = -std::sin(anchor[j]);
        uy = std::cos(anchor[j]);
        norm = 1.0;
      }
      return std::make_pair(Point{h.x + zone_radius * ux / norm, h.y + zone_radius * uy / norm},
                            static_cast<int>(j));
    }
  }
  return std::nullopt;
}

Point icr_velocity_step(Point icr_current, Point icr_desired, Point icr_rate_desired,
                        double gain, double dt, const double* rate_max,
                        const double* radius_max) noexcept {
  double vx = icr_rate_desired.x + gain * (icr_desired.x - icr_current.x);
  double vy = icr_rate_desired.y + gain * (icr_desired.y - icr_current.y);
  if (rate_max == nullptr || radius_max == nullptr) {
    return {icr_current.x + dt * vx, icr_current.y + dt * vy};
  }
  const double speed = py_hypot(vx, vy);
  if (speed > *rate_max) {
    const double k = *rate_max / speed;
    vx = vx * k;
    vy = vy * k;
  }
  double x = icr_current.x + dt * vx, y = icr_current.y + dt * vy;
  const double r = py_hypot(x, y);
  if (r > *radius_max) {
    const double k = *radius_max / r;
    x = x * k;
    y = y * k;
  }
  return {x, y};
}

std::pair<std::optional<Point>, std::optional<Point>> zone_reference(
    Point icr_current, Point icr_desired, Span<const Point> hips, Span<const double> anchor,
    HipDistance nearest, double zone_radius, bool settle, bool settle_own_hip) noexcept {
  const double s_dist = nearest.distance;
  const int s_idx = nearest.index;
  bool leave = false;
  std::optional<Point> target;
  if (settle) {
    const auto settled = settle_target(icr_desired, icr_current, hips, anchor, zone_radius);
    if (settled) {
      target = settled->first;
      const int j = settled->second;
      if (s_dist < zone_radius) {
        if (s_idx == j || !settle_own_hip) return {target, std::nullopt};
        leave = true;  // leave hip s_idx's zone by eq. (10)
      }
    }
  }
  if (s_dist < zone_radius && !leave) {
    return {singularity_push(icr_current, hips[static_cast<std::size_t>(s_idx)],
                             anchor[static_cast<std::size_t>(s_idx)], zone_radius),
            std::nullopt};
  }
  return {std::nullopt, target};
}

std::pair<Point, bool> icr_reference(Point icr_current, Point icr_desired, Point icr_rate_desired,
                                     Span<const Point> hips, Span<const double> anchor,
                                     HipDistance nearest, double gain, double dt,
                                     double zone_radius, bool settle, bool settle_own_hip,
                                     const double* rate_max, const double* radius_max) noexcept {
  const auto [zoned, settled] = zone_reference(icr_current, icr_desired, hips, anchor, nearest,
                                               zone_radius, settle, settle_own_hip);
  if (zoned) return {*zoned, true};
  if (settled) {
    icr_desired = *settled;
    icr_rate_desired = Point{0.0, 0.0};
  }
  return {icr_velocity_step(icr_current, icr_desired, icr_rate_desired, gain, dt, rate_max,
                            radius_max),
          false};
}

void rates_toward_angles(Span<const double> angles, Span<const bool> angle_valid,
                         Span<const double> anchor, double inv_dt, Span<const bool> has_target,
                         Span<const double> target, Span<double> out,
                         Span<bool> valid) noexcept {
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const double beta = angles[i];  // read before out[i] is written (out may alias angles)
    if (!angle_valid[i]) {
      valid[i] = false;
      out[i] = 0.0;
    } else if (!has_target.empty() && has_target[i]) {
      valid[i] = true;
      out[i] = (target[i] - anchor[i]) * inv_dt;
    } else {
      valid[i] = true;
      out[i] = geometry::reduce_mod_pi(beta - anchor[i]) * inv_dt;
    }
  }
}

void steer_rates_toward(Point icr, Span<const Point> hips, Span<const double> anchor,
                        double inv_dt, Span<const bool> has_target, Span<const double> target,
                        Span<double> out, Span<bool> valid) noexcept {
  // Eq. (13)'s angles into out / valid, then rates_toward_angles in place.
  const std::size_t n = hips.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::optional<double> beta = steer_angle_to_icr(hips[i], icr);
    valid[i] = beta.has_value();
    out[i] = beta ? *beta : 0.0;
  }
  rates_toward_angles(Span<const double>(out.data(), n), Span<const bool>(valid.data(), n),
                      anchor, inv_dt, has_target, target, Span<double>(out.data(), n),
                      Span<bool>(valid.data(), n));
}

bool is_pure_translation(const Vec3& twist_des) noexcept {
  const double vx = twist_des[0], vy = twist_des[1], w = twist_des[2];
  return w == 0.0 && (vx != 0.0 || vy != 0.0);
}

bool is_exact_translation(const Vec3& twist_des, Point icr_current,
                          double icr_radius_max) noexcept {
  const double r = TRANSLATION_RADIUS_FRACTION * icr_radius_max;
  using pymath::py_square;
  return is_pure_translation(twist_des) &&
         py_square(icr_current.x) + py_square(icr_current.y) >= py_square(r);
}

Point least_squares_icr(Span<const Point> hips, Span<const double> steer_angles,
                        double parallel_threshold, double icr_radius_max) noexcept {
  double sxx = 0.0, sxy = 0.0, syy = 0.0, bx = 0.0, by = 0.0;
  const std::size_t n = hips.size() < steer_angles.size() ? hips.size() : steer_angles.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double hx = hips[i].x, hy = hips[i].y;
    const double c = std::cos(steer_angles[i]), s = std::sin(steer_angles[i]);
    const double d = c * hx + s * hy;
    sxx += c * c;
    sxy += c * s;
    syy += s * s;
    bx += c * d;
    by += s * d;
  }
  using pymath::py_max;
  using pymath::py_min;
  const double tr = sxx + syy;
  const double det = sxx * syy - sxy * sxy;
  const double lam_min = 0.5 * tr - std::sqrt(py_max(0.25 * tr * tr - det, 0.0));
  if (lam_min < 0.5 * static_cast<double>(hips.size()) *
                    pymath::py_square(std::sin(parallel_threshold)) ||
      det == 0.0) {
    return current_icr(hips, steer_angles, parallel_threshold, icr_radius_max);
  }
  const double x = (syy * bx - sxy * by) / det;
  const double y = (sxx * by - sxy * bx) / det;
  const double r = icr_radius_max;
  return {py_min(py_max(x, -r), r), py_min(py_max(y, -r), r)};
}

}  // namespace icr
}  // namespace swmr
