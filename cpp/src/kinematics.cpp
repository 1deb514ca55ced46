// Mirror of src/swmr/core/kinematics.py (the functions the control step uses).
#include "swmr/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "swmr/pymath.hpp"

namespace swmr {
namespace kinematics {
namespace {

double dot3(const Vec3& a, const Vec3& b) noexcept { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// damped_least_squares over n rows row(k) and right-hand sides rhs(k), accumulated in the
// Python's order (so callers need no buffer for rows or right-hand sides built on the fly).
template <class Row, class Rhs>
Vec3 dls(std::size_t n, Row row, Rhs rhs, double damping) noexcept {
  double a00 = 0.0, a01 = 0.0, a02 = 0.0, a11 = 0.0, a12 = 0.0, a22 = 0.0;
  double b0 = 0.0, b1 = 0.0, b2 = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 r = row(k);
    const double y = rhs(k);
    a00 += r[0] * r[0];
    a01 += r[0] * r[1];
    a02 += r[0] * r[2];
    a11 += r[1] * r[1];
    a12 += r[1] * r[2];
    a22 += r[2] * r[2];
    b0 += r[0] * y;
    b1 += r[1] * y;
    b2 += r[2] * y;
  }
  return _solve_spd3(a00, a01, a02, a11, a12, a22, b0, b1, b2, damping * damping);
}

}  // namespace

Vec3 f_row(Point hip, double steer_offset, double beta) noexcept {
  const double c = std::cos(beta), s = std::sin(beta);
  return {c, s, steer_offset - hip.y * c + hip.x * s};
}

Vec3 g_row(Point hip, double beta) noexcept {
  const double c = std::cos(beta), s = std::sin(beta);
  return {-s, c, hip.x * c + hip.y * s};
}

Vec3 damped_least_squares(Span<const Vec3> rows, Span<const double> rhs, double damping) noexcept {
  return dls(
      std::min(rows.size(), rhs.size()), [&](std::size_t k) { return rows[k]; },
      [&](std::size_t k) { return rhs[k]; }, damping);
}

Vec3 _solve_spd3(double a00, double a01, double a02, double a11, double a12, double a22,
                 double b0, double b1, double b2, double reg) noexcept {
  using pymath::py_max;
  const double l00 = std::sqrt(a00 + reg);
  const double l10 = a01 / l00;
  const double l20 = a02 / l00;
  const double l11 = std::sqrt(py_max(a11 + reg - l10 * l10, reg));
  const double l21 = (a12 - l20 * l10) / l11;
  const double l22 = std::sqrt(py_max(a22 + reg - l20 * l20 - l21 * l21, reg));
  const double y0 = b0 / l00;
  const double y1 = (b1 - l10 * y0) / l11;
  const double y2 = (b2 - l20 * y0 - l21 * y1) / l22;
  const double x2 = y2 / l22;
  const double x1 = (y1 - l21 * x2) / l11;
  const double x0 = (y0 - l10 * x1 - l20 * x2) / l00;
  return {x0, x1, x2};
}

Vec3 project_to_null_space(Span<const Vec3> constraint_rows, const Vec3& twist,
                           double damping) noexcept {
  const Vec3 c = dls(
      constraint_rows.size(), [&](std::size_t k) { return constraint_rows[k]; },
      [&](std::size_t k) { return dot3(constraint_rows[k], twist); }, damping);
  return {twist[0] - c[0], twist[1] - c[1], twist[2] - c[2]};
}

void drive_rates(Span<const Point> hips, double steer_offset, double wheel_radius,
                 Span<const double> steer_angles, Span<const double> steer_rates,
                 const Vec3& twist, Span<double> out) noexcept {
  const std::size_t n = std::min({hips.size(), steer_angles.size(), steer_rates.size()});
  const double d = steer_offset, rw = wheel_radius;
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = (dot3(f_row(hips[i], d, steer_angles[i]), twist) + d * steer_rates[i]) / rw;
  }
}

Vec3 odometry(Span<const Point> hips, double steer_offset, double wheel_radius,
              Span<const double> steer_angles, Span<const double> steer_rates,
              Span<const double> drive_rates, double damping) noexcept {
  const std::size_t n =
      std::min({hips.size(), steer_angles.size(), drive_rates.size(), steer_rates.size()});
  const double d = steer_offset, rw = wheel_radius;
  return dls(
      n, [&](std::size_t k) { return f_row(hips[k], d, steer_angles[k]); },
      [&](std::size_t k) { return rw * drive_rates[k] - d * steer_rates[k]; }, damping);
}

Vec3 odometry_from_rows(Span<const Vec3> rolling_rows, Span<const double> steer_rates,
                        Span<const double> drive_rates, double steer_offset, double wheel_radius,
                        double damping) noexcept {
  const std::size_t n = std::min({rolling_rows.size(), drive_rates.size(), steer_rates.size()});
  const double d = steer_offset, rw = wheel_radius;
  return dls(
      n, [&](std::size_t k) { return rolling_rows[k]; },
      [&](std::size_t k) { return rw * drive_rates[k] - d * steer_rates[k]; }, damping);
}

void wheel_rows(const RobotModel& model, Span<const double> steer_angles, Span<Vec3> f_rows,
                Span<Vec3> g_rows) noexcept {
  const Point* hips = model.hip_positions.data();
  const std::size_t n = std::min(model.hip_positions.size(), steer_angles.size());
  const double d = model.steer_offset;
  for (std::size_t i = 0; i < n; ++i) {
    const double hx = hips[i].x, hy = hips[i].y;
    const double c = std::cos(steer_angles[i]), s = std::sin(steer_angles[i]);
    f_rows[i] = Vec3{c, s, d - hy * c + hx * s};
    g_rows[i] = Vec3{-s, c, hx * c + hy * s};
  }
}

void drive_rates_from_rows(Span<const Vec3> rolling_rows, Span<const double> steer_rates,
                           const Vec3& twist, double steer_offset, double wheel_radius,
                           Span<double> out) noexcept {
  const std::size_t n = std::min(rolling_rows.size(), steer_rates.size());
  const double d = steer_offset, rw = wheel_radius;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& f = rolling_rows[i];
    out[i] = (f[0] * twist[0] + f[1] * twist[1] + f[2] * twist[2] + d * steer_rates[i]) / rw;
  }
}

Vec3 twist_init(const Vec3& twist_prev, const Vec3& twist_des, const Vec3& twist_measured,
                double gain, double dt, const Vec3* twist_acc_des) noexcept {
  const Vec3 &p = twist_prev, &c = twist_des, &m = twist_measured;
  if (twist_acc_des == nullptr) {
    return {p[0] + dt * gain * (c[0] - m[0]), p[1] + dt * gain * (c[1] - m[1]),
            p[2] + dt * gain * (c[2] - m[2])};
  }
  const Vec3& a = *twist_acc_des;
  return {p[0] + dt * (a[0] + gain * (c[0] - m[0])), p[1] + dt * (a[1] + gain * (c[1] - m[1])),
          p[2] + dt * (a[2] + gain * (c[2] - m[2]))};
}

double twist_speed(const Vec3& twist, double length) noexcept {
  return pymath::py_max(pymath::py_hypot(twist[0], twist[1]), length * std::fabs(twist[2]));
}

std::pair<Vec3, bool> bound_twist_correction(const Vec3& twist_init, const Vec3& twist_prev,
                                             const Vec3& twist_des, double share,
                                             double length) noexcept {
  const double vx = twist_des[0], vy = twist_des[1], w = twist_des[2];
  const double band = share * pymath::py_max(pymath::py_hypot(vx, vy), length * std::fabs(w));
  const double bands[3] = {band, band, band / length};
  Vec3 out{};
  bool held = false;
  for (int k = 0; k < 3; ++k) {
    const double x = twist_init[k], p = twist_prev[k], c = twist_des[k], d = bands[k];
    const double hi = c + d, lo = c - d;
    const double y = x > hi   ? pymath::py_max(hi, pymath::py_min(p, x))
                     : x < lo ? pymath::py_min(lo, pymath::py_max(p, x))
                              : x;
    held = held || y != x;
    out[k] = y;
  }
  return {out, held};
}

Vec3 pull_to_band(const Vec3& twist, const Vec3& twist_prev, const Vec3& twist_des, double share,
                  double length, double pull) noexcept {
  const double allowed = (1.0 + share) * twist_speed(twist_des, length);
  const double speed = twist_speed(twist, length);
  if (!(speed > allowed)) return twist;
  const double target = pymath::py_max(allowed, twist_speed(twist_prev, length) - pull);
  if (!(target < speed)) return twist;
  const double k = target / speed;
  return Vec3{k * twist[0], k * twist[1], k * twist[2]};
}

bool stall_judged(const Vec3& twist_des, double length) noexcept {
  return twist_speed(twist_des, length) >= STALL_SPEED_MIN;
}

}  // namespace kinematics
}  // namespace swmr
