// Mirror of src/swmr/core/braking.py.
#include "swmr/braking.hpp"

#include <cmath>

#include "swmr/geometry.hpp"
#include "swmr/icr.hpp"
#include "swmr/pymath.hpp"

namespace swmr {
namespace braking {

using pymath::py_max;
using pymath::py_min;
using pymath::py_pow_int;

double stop_distance(double rate, double accel, double accel_max, double jerk_max) noexcept {
  const double v = rate;
  if (v <= 0.0) return 0.0;
  if (!std::isfinite(jerk_max)) return v * v / (2.0 * accel_max);
  const double j = jerk_max;
  const double a = py_min(py_max(accel, -accel_max), accel_max);
  const double e = v + a * a / (2.0 * j);  // v + a^2 / (2J)
  double p = std::sqrt(j * e);
  double hold = 0.0;
  if (p > accel_max) {
    p = accel_max;
    hold = (e - p * p / j) / p;
  }
  if (p < -a) return v * (-a) / j;  // already braking harder than needed
  const double t1 = (a + p) / j;
  double d = v * t1 + a * t1 * t1 / 2.0 - j * py_pow_int(t1, 3) / 6.0;
  const double v1 = v + a * t1 - j * t1 * t1 / 2.0;
  d += v1 * hold - p * hold * hold / 2.0;
  const double v2 = v1 - p * hold;
  const double t3 = p / j;
  d += v2 * t3 - p * t3 * t3 / 2.0 + j * py_pow_int(t3, 3) / 6.0;
  return py_max(d, 0.0);
}

double approach_rate(double delta, double prev_rate, double lo, double hi, double accel_max,
                     double jerk_max, double dt) noexcept {
  if (lo > hi) return 0.5 * (lo + hi);  // not an interval: leave the caller's clamp to decide
  const double sgn = delta >= 0.0 ? 1.0 : -1.0;
  const double d = sgn * delta;
  double rlo, rhi, rp;
  if (sgn > 0.0) {
    rlo = lo;
    rhi = hi;
    rp = prev_rate;
  } else {
    rlo = -hi;
    rhi = -lo;
    rp = -prev_rate;
  }
  auto travel = [&](double r) {
    return 2.0 * dt * r + stop_distance(r, (r - rp) / dt, accel_max, jerk_max);
  };
  double top = py_min(rhi, d / dt);
  if (top < rlo) top = rlo;
  double r;
  if (travel(top) <= d) {
    r = top;
  } else if (travel(rlo) > d) {
    r = rlo;  // overshoot whatever it does: brake as hard as allowed
  } else {
    r = largest_true([&](double x) { return travel(x) <= d; }, rlo, top, APPROACH_ITERS);
  }
  return sgn * r;
}

namespace {
// One wheel of nearest_angles.
double nearest_angle(std::optional<double> beta, double a) noexcept {
  return beta ? a + geometry::reduce_mod_pi(*beta - a) : a;
}
}  // namespace

void angles_toward(Span<const Point> aim_points, Span<const double> anchor, Point icr,
                   Span<double> out) noexcept {
  // nearest_angles of eq. (13)'s angles, wheel by wheel (no buffer).
  const std::size_t n = aim_points.size() < anchor.size() ? aim_points.size() : anchor.size();
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = nearest_angle(icr::steer_angle_to_icr(aim_points[i], icr), anchor[i]);
  }
}

void nearest_angles(Span<const double> angles, Span<const bool> angle_valid,
                    Span<const double> anchor, Span<double> out) noexcept {
  const std::size_t n = angles.size() < anchor.size() ? angles.size() : anchor.size();
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = nearest_angle(angle_valid[i] ? std::optional<double>(angles[i]) : std::nullopt,
                           anchor[i]);
  }
}

void translation_offsets(Span<const double> anchor, Point icr_des, Span<double> out) noexcept {
  // angles_toward with every aim point at the origin, minus the anchor.
  for (std::size_t i = 0; i < anchor.size(); ++i) {
    const double a = anchor[i];
    const std::optional<double> beta = icr::steer_angle_to_icr(Point{0.0, 0.0}, icr_des);
    const double t = beta ? a + geometry::reduce_mod_pi(*beta - a) : a;
    out[i] = t - a;
  }
}

namespace {
// sum(values) / len(values), sum() as CPython's (pymath::py_sum).
double mean(Span<const double> values) noexcept {
  return pymath::py_sum(values.data(), values.size()) / static_cast<double>(values.size());
}
}  // namespace

void translation_projection_angles(Span<const double> anchor, Point icr_des,
                                   Span<double> out) noexcept {
  translation_offsets(anchor, icr_des, out);
  const double m = mean(Span<const double>(out.data(), anchor.size()));
  for (std::size_t i = 0; i < anchor.size(); ++i) out[i] = anchor[i] + out[i] - m;
}

bool wheels_nearly_parallel(Span<const Point> hips, Span<const double> anchor, Point icr_desired,
                            double icr_radius_max, Span<double> scratch) noexcept {
  double far = 0.0;
  for (std::size_t i = 0; i < hips.size(); ++i) {
    const double h = pymath::py_hypot(hips[i].x, hips[i].y);
    far = i == 0 ? h : py_max(far, h);
  }
  const double spread = 2.0 * far / icr_radius_max;
  translation_offsets(anchor, icr_desired, scratch);
  const Span<const double> off(scratch.data(), anchor.size());
  const double m = mean(off);
  for (const double o : off) {
    if (!(std::fabs(o - m) <= spread)) return false;
  }
  return true;
}

}  // namespace braking
}  // namespace swmr
