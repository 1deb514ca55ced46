// Mirror of src/swmr/core/projective.py.
#include "swmr/projective.hpp"

#include <cmath>

#include "swmr/braking.hpp"
#include "swmr/geometry.hpp"

namespace swmr {
namespace projective {

using geometry::sign;
using pymath::inf;
using pymath::py_hypot;
using pymath::py_max;
using pymath::py_min;

double sphere_length(Span<const Point> hips) noexcept {
  // max([...]): the first of equals, compared with >.
  double m = py_hypot(hips[0].x, hips[0].y);
  for (std::size_t i = 1; i < hips.size(); ++i) m = py_max(m, py_hypot(hips[i].x, hips[i].y));
  return m;
}

double _dot(const Sphere& a, const Sphere& b) noexcept {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

Sphere _cross(const Sphere& a, const Sphere& b) noexcept {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

std::optional<Sphere> normalized(double x, double y, double w) noexcept {
  const double m = py_max(py_max(std::fabs(x), std::fabs(y)), std::fabs(w));
  if (m == 0.0 || !std::isfinite(m)) return std::nullopt;
  x = x / m;
  y = y / m;
  w = w / m;
  const double n = std::sqrt(x * x + y * y + w * w);
  return Sphere{x / n, y / n, w / n};
}

Sphere from_planar(Point icr, double length) noexcept {
  const std::optional<Sphere> s = normalized(icr.x, icr.y, length);
  return s ? *s : ORIGIN;
}

std::optional<Point> to_planar(const Sphere& s, double length) noexcept {
  if (s[2] == 0.0) return std::nullopt;
  const double x = length * s[0] / s[2], y = length * s[1] / s[2];
  if (std::isfinite(x) && std::isfinite(y)) return Point{x, y};
  return std::nullopt;
}

Point reported(const Sphere& s, double length) noexcept {
  const std::optional<Point> p = to_planar(s, length);
  if (p && py_hypot(p->x, p->y) <= REPORT_RADIUS) return *p;
  const double k = sign(s[2]) * REPORT_RADIUS / py_hypot(s[0], s[1]);
  return {k * s[0], k * s[1]};
}

Sphere desired_icr(const Vec3& twist, double length, const Sphere& hold) noexcept {
  const double vx = twist[0], vy = twist[1], w = twist[2];
  const std::optional<Sphere> s = normalized(-vy, vx, length * w);
  return s ? *s : hold;
}

Sphere desired_icr_rate(const Vec3& twist, const Vec3& twist_acc, double length,
                        const Sphere& icr_desired) noexcept {
  const double vx = twist[0], vy = twist[1], w = twist[2];
  const double ax = twist_acc[0], ay = twist_acc[1], aw = twist_acc[2];
  const double m = py_max(py_max(std::fabs(vx), std::fabs(vy)), std::fabs(length * w));
  if (m == 0.0 || !std::isfinite(m)) return {0.0, 0.0, 0.0};
  const double px = -vy / m, py = vx / m, pw = length * w / m;
  const double norm = m * std::sqrt(px * px + py * py + pw * pw);
  const Sphere d{-ay / norm, ax / norm, length * aw / norm};
  const Sphere& s = icr_desired;
  const double k = _dot(s, d);
  return {d[0] - k * s[0], d[1] - k * s[1], d[2] - k * s[2]};
}

Sphere axle_normal(Point hip, double beta, double length) noexcept {
  const double c = std::cos(beta), s = std::sin(beta);
  return {c, s, -(c * hip.x + s * hip.y) / length};
}

Sphere current_icr(Span<const Point> hips, Span<const double> steer_angles,
                   double length) noexcept {
  double a00 = 0.0, a01 = 0.0, a02 = 0.0, a11 = 0.0, a12 = 0.0, a22 = 0.0;
  const std::size_t n = hips.size() < steer_angles.size() ? hips.size() : steer_angles.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Sphere m = axle_normal(hips[i], steer_angles[i], length);
    const double m0 = m[0], m1 = m[1], m2 = m[2];
    a00 += m0 * m0;
    a01 += m0 * m1;
    a02 += m0 * m2;
    a11 += m1 * m1;
    a12 += m1 * m2;
    a22 += m2 * m2;
  }
  const double q = (a00 + a11 + a22) / 3.0;
  const double p1 = a01 * a01 + a02 * a02 + a12 * a12;
  const double d0 = a00 - q, d1 = a11 - q, d2 = a22 - q;
  const double p = std::sqrt((d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * p1) / 6.0);
  if (p == 0.0) return ORIGIN;
  const double b00 = d0 / p, b11 = d1 / p, b22 = d2 / p, b01 = a01 / p, b02 = a02 / p,
               b12 = a12 / p;
  const double det = (b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) +
                      b02 * (b01 * b12 - b11 * b02));
  const double r = py_min(py_max(0.5 * det, -1.0), 1.0);
  const double lam = q + 2.0 * p * std::cos(std::acos(r) / 3.0 + 2.0 * geometry::PI / 3.0);
  const Sphere r0{a00 - lam, a01, a02};
  const Sphere r1{a01, a11 - lam, a12};
  const Sphere r2{a02, a12, a22 - lam};
  const Sphere crosses[3] = {_cross(r0, r1), _cross(r0, r2), _cross(r1, r2)};
  const Sphere* best = nullptr;
  double best_n = 0.0;
  for (const Sphere& v : crosses) {
    const double nv = _dot(v, v);
    if (nv > best_n) {
      best = &v;
      best_n = nv;
    }
  }
  std::optional<Sphere> s;
  const double scale = RANK_TOL * (3.0 * q) * (3.0 * q);  // a 2x2 minor this small is round-off
  if (best != nullptr && !(std::sqrt(best_n) <= scale))
    s = normalized((*best)[0], (*best)[1], (*best)[2]);
  if (!s) {  // rank one: every axle line is the same line; its foot from the origin
    const Sphere m = axle_normal(hips[0], steer_angles[0], length);
    s = normalized(-m[2] * m[0] * length, -m[2] * m[1] * length, length);
  }
  return s ? *s : ORIGIN;
}

Sphere oriented(const Sphere& s, const Vec3& twist, double length) noexcept {
  const double vx = twist[0], vy = twist[1], w = twist[2];
  if (-vy * s[0] + vx * s[1] + length * w * s[2] < 0.0) return {-s[0], -s[1], -s[2]};
  return s;
}

bool flips_toward(const Sphere& c, const Sphere& target) noexcept {
  const double k = _dot(c, target);
  if (!(k < -ARC_FLIP_TOL)) return false;
  const double tol = ARC_FLIP_TOL * ARC_FLIP_TOL;
  const bool moving_c = c[0] * c[0] + c[1] * c[1] > tol;  // |t_c|^2: translating
  const bool moving_t = target[0] * target[0] + target[1] * target[1] > tol;
  if (moving_c && moving_t) return c[1] * target[1] + c[0] * target[0] < 0.0;
  return !moving_c && !moving_t;
}

std::pair<Sphere, double> arc_toward(const Sphere& c, const Sphere& target_in) noexcept {
  Sphere target = target_in;
  double k = _dot(c, target);
  if (flips_toward(c, target)) {
    target = {-target[0], -target[1], -target[2]};
    k = -k;
  }
  const Sphere t{target[0] - k * c[0], target[1] - k * c[1], target[2] - k * c[2]};
  const double n = std::sqrt(_dot(t, t));
  if (n == 0.0) return {Sphere{0.0, 0.0, 0.0}, 0.0};
  return {Sphere{t[0] / n, t[1] / n, t[2] / n}, pymath::py_atan2(n, k)};
}

namespace {
// projective._hip_from_icr: the hip's offset from the ICR s (x L) and its derivative along t.
struct HipFromIcr {
  double d0x, d0y, d1x, d1y;
};
HipFromIcr _hip_from_icr(Point hip, const Sphere& s, const Sphere& tangent,
                         double length) noexcept {
  return {length * s[0] - hip.x * s[2], length * s[1] - hip.y * s[2],
          length * tangent[0] - hip.x * tangent[2], length * tangent[1] - hip.y * tangent[2]};
}
}  // namespace

double steer_sensitivity(Point hip, const Sphere& s, const Sphere& tangent,
                         double length) noexcept {
  const auto [d0x, d0y, d1x, d1y] = _hip_from_icr(hip, s, tangent, length);
  const double n = d0x * d0x + d0y * d0y;
  if (n == 0.0) return inf;
  return (d0x * d1y - d0y * d1x) / n;
}

double stopping_rate(double distance, double accel_max, double jerk_max) noexcept {
  const double a = accel_max, j = jerk_max, d = distance;
  if (std::isfinite(j)) {
    if (d * j * j <= a * a * a) return pymath::py_pow(j * d * d, 1.0 / 3.0);
    const double c = a * a / j;
    return 0.5 * (-c + std::sqrt(c * c + 8.0 * a * d));
  }
  return std::sqrt(2.0 * a * d);
}

double braking_arc_rate(Span<const Point> hips, const Sphere& s, const Sphere& tangent,
                        double arc, double accel_max, double jerk_max, double length) noexcept {
  double k = std::fabs(steer_sensitivity(hips[0], s, tangent, length));
  for (std::size_t i = 1; i < hips.size(); ++i) {
    k = py_max(k, std::fabs(steer_sensitivity(hips[i], s, tangent, length)));
  }
  if (k == 0.0) return inf;
  return stopping_rate(arc, accel_max / k, jerk_max / k);
}

namespace {
// projective._moving_wheels_bound: accel_max / max_i |v_i k_i|, v_i = scale phi_dot_i.
template <class Sensitivity>
double _moving_wheels_bound(Span<const Point> hips, const Sphere& s, const Sphere& tangent,
                            Span<const double> drive_rates, double scale, double accel_max,
                            double length, Sensitivity sensitivity) noexcept {
  double m = 0.0;
  const std::size_t n = hips.size() < drive_rates.size() ? hips.size() : drive_rates.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double v = scale * drive_rates[i];
    if (v != 0.0) {
      const double q = std::fabs(v * sensitivity(hips[i], s, tangent, length));
      if (q > m) m = q;
    }
  }
  if (m == 0.0) return inf;
  return accel_max / m;
}
}  // namespace

double grip_arc_rate(Span<const Point> hips, const Sphere& s, const Sphere& tangent,
                     Span<const double> drive_rates, double wheel_radius, double accel_max,
                     double length) noexcept {
  return _moving_wheels_bound(hips, s, tangent, drive_rates, wheel_radius, accel_max, length,
                              steer_sensitivity);
}

double speed_sensitivity(Point hip, const Sphere& s, const Sphere& tangent,
                         double length) noexcept {
  const auto [d0x, d0y, d1x, d1y] = _hip_from_icr(hip, s, tangent, length);
  const double n = d0x * d0x + d0y * d0y;
  if (n == 0.0) return inf;
  return (d0x * d1x + d0y * d1y) / n;
}

double drive_arc_share(Span<const double> drive_rates, double rate_max) noexcept {
  double peak = 0.0;
  for (const double p : drive_rates) {
    const double a = std::fabs(p);
    if (a > peak) peak = a;
  }
  const double use = rate_max != inf ? py_min(1.0, peak / rate_max) : 0.0;
  return 1.0 - 0.5 * use;
}

double drive_arc_rate(Span<const Point> hips, const Sphere& s, const Sphere& tangent,
                      Span<const double> drive_rates, double accel_max, double length) noexcept {
  return _moving_wheels_bound(hips, s, tangent, drive_rates, 1.0, accel_max, length,
                              speed_sensitivity);
}

bool against(const Vec3& twist, const Vec3& twist_prev, const Vec3& twist_des) noexcept {
  bool moving = false;
  for (const Vec3* t : {&twist_prev, &twist_des}) {
    if ((*t)[0] != 0.0 || (*t)[1] != 0.0) {
      moving = true;
      if (twist[0] * (*t)[0] + twist[1] * (*t)[1] >= 0.0) return false;
    }
  }
  return moving;
}

namespace {
bool listed(Span<const int> indices, int i) noexcept {
  for (const int j : indices) {
    if (j == i) return true;
  }
  return false;
}
}  // namespace

double arc_rate(Span<const Point> hips, const Sphere& s, const Sphere& tangent, double arc,
                Span<const double> steer_rates, double rate_max, double accel_max,
                double jerk_max, double gain, double dt, double length,
                Span<const int> exclude) noexcept {
  // ks[i] is recomputed where needed (no buffer): the same value each time.
  auto ks = [&](std::size_t i) {
    return listed(exclude, static_cast<int>(i)) ? 0.0
                                                : steer_sensitivity(hips[i], s, tangent, length);
  };
  const std::size_t n = hips.size();
  double kmax = std::fabs(ks(0));
  for (std::size_t i = 1; i < n; ++i) kmax = py_max(kmax, std::fabs(ks(i)));
  const double speed = gain * arc;
  if (kmax == 0.0 || !std::isfinite(kmax)) return speed;
  if (arc > ARC_PLAN) return speed;
  const double vmax = rate_max / kmax, amax = accel_max / kmax, jmax = jerk_max / kmax;
  pymath::PySum num, den;  // sum([k * r ...]) / sum([k * k ...]), zip: the shorter decides
  const std::size_t m = n < steer_rates.size() ? n : steer_rates.size();
  for (std::size_t i = 0; i < m; ++i) num.add(ks(i) * steer_rates[i]);
  for (std::size_t i = 0; i < n; ++i) {
    const double k = ks(i);
    den.add(k * k);
  }
  const double kk = den.value();
  if (kk == 0.0) return speed;  // every |k_i| below ~1e-162: no wheel to plan with
  const double rate = num.value() / kk;
  return braking::approach_rate(arc, rate, -vmax, py_max(-vmax, py_min(vmax, speed)), amax, jmax,
                                dt);
}

Sphere icr_velocity_step(const Sphere& icr_current, const Sphere& icr_desired,
                         const Sphere& icr_rate_desired, double arc_rate, double dt,
                         double rate_max, double length, double braking_rate) noexcept {
  const Sphere& c = icr_current;
  const Sphere tangent = arc_toward(c, icr_desired).first;
  const double fs = flips_toward(c, icr_desired) ? -1.0 : 1.0;
  const Sphere& r = icr_rate_desired;
  const double k = _dot(c, r);
  const double vx = fs * (r[0] - k * c[0]) + arc_rate * tangent[0];
  const double vy = fs * (r[1] - k * c[1]) + arc_rate * tangent[1];
  const double vw = fs * (r[2] - k * c[2]) + arc_rate * tangent[2];
  const double speed = std::sqrt(vx * vx + vy * vy + vw * vw);
  if (speed == 0.0 || !std::isfinite(speed)) return c;
  const double step = py_min(py_min(py_min(dt * speed, dt * rate_max / length), dt * braking_rate),
                             ARC_STEP_MAX);
  const double co = std::cos(step), si = std::sin(step) / speed;
  const std::optional<Sphere> s =
      normalized(co * c[0] + si * vx, co * c[1] + si * vy, co * c[2] + si * vw);
  return s ? *s : c;
}

double side_of_axle(Point hip, double beta, const Sphere& s, double length) noexcept {
  const double sn = std::sin(beta), cs = std::cos(beta);
  return sign(-sn * s[0] + cs * s[1] - (-sn * hip.x + cs * hip.y) / length * s[2]);
}

std::optional<double> steer_angle_to_icr(Point hip, const Sphere& s, double length,
                                         double tol) noexcept {
  const double dx = length * s[0] - hip.x * s[2], dy = length * s[1] - hip.y * s[2];
  const double lim = tol * std::fabs(s[2]);
  if (std::fabs(dx) <= lim && std::fabs(dy) <= lim) return std::nullopt;
  return pymath::py_atan2(dy, dx) - 0.5 * geometry::PI;
}

void steer_angles_to_icr(Span<const Point> hips, const Sphere& s, double length,
                         Span<double> out, Span<bool> valid) noexcept {
  for (std::size_t i = 0; i < hips.size(); ++i) {
    const std::optional<double> beta = steer_angle_to_icr(hips[i], s, length);
    valid[i] = beta.has_value();
    out[i] = beta ? *beta : 0.0;
  }
}

Chart chart_at(const Sphere& centre) noexcept {
  const double cx = centre[0], cy = centre[1], cw = centre[2];
  Sphere e1;
  if (std::fabs(cw) < 0.9) {  // e1 = z x c / |z x c|
    const double n = std::sqrt(cx * cx + cy * cy);
    e1 = {-cy / n, cx / n, 0.0};
  } else {  // e1 = x x c / |x x c|
    const double n = std::sqrt(cy * cy + cw * cw);
    e1 = {0.0, -cw / n, cy / n};
  }
  return {centre, e1, _cross(centre, e1)};
}

Point chart_coords(const Chart& chart, const Sphere& s) noexcept {
  const double k = _dot(s, chart.centre);
  return {_dot(s, chart.e1) / k, _dot(s, chart.e2) / k};
}

Sphere chart_point(const Chart& chart, Point p) noexcept {
  const Sphere &c = chart.centre, &e1 = chart.e1, &e2 = chart.e2;
  const double x = p.x, y = p.y;
  const std::optional<Sphere> s = normalized(c[0] + x * e1[0] + y * e2[0],
                                             c[1] + x * e1[1] + y * e2[1],
                                             c[2] + x * e1[2] + y * e2[2]);
  return s ? *s : c;
}

Wedge _chart_halfplane(const Chart& chart, const Sphere& m, double sgn) noexcept {
  const double a = -sgn * _dot(m, chart.e1);
  const double b = -sgn * _dot(m, chart.e2);
  const double k = sgn * _dot(m, chart.centre);
  const double n = py_hypot(a, b);
  Wedge out;
  if (n == 0.0) {  // the great circle is the chart's line at infinity
    if (!(k >= 0.0)) {  // _EMPTY: x <= -1 and x >= 1
      out.push(HalfPlane{1.0, 0.0, -1.0});
      out.push(HalfPlane{-1.0, 0.0, -1.0});
    }
    return out;
  }
  out.push(HalfPlane{a / n, b / n, k / n});
  return out;
}

Wedge wedge_halfplanes(const Chart& chart, Point hip, double beta_lo, double beta_hi,
                       double side, double length) noexcept {
  Wedge out = _chart_halfplane(chart, axle_normal(hip, beta_hi, length), side);
  const Wedge lo = _chart_halfplane(chart, axle_normal(hip, beta_lo, length), -side);
  for (int k = 0; k < lo.count; ++k) out.push(lo.halfplanes[static_cast<std::size_t>(k)]);
  return out;
}

}  // namespace projective
}  // namespace swmr
