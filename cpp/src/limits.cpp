// Mirror of src/swmr/core/limits.py.
#include "swmr/limits.hpp"

#include <algorithm>
#include <cmath>

#include "swmr/braking.hpp"
#include "swmr/geometry.hpp"
#include "swmr/icr.hpp"
#include "swmr/validate.hpp"

namespace swmr {
namespace limits {

using pymath::py_max;
using pymath::py_min;

std::pair<double, double> eq12_rate_interval(double prev_rate, double rate_max, double accel_max,
                                             double dt) noexcept {
  const double bp = py_min(py_max(prev_rate, -rate_max), rate_max);
  return {py_max(bp - accel_max * dt, -rate_max), py_min(bp + accel_max * dt, rate_max)};
}

double _rise_after(double accel, double jerk_step) noexcept {
  if (accel <= jerk_step) return 0.0;
  // Python: m = math.ceil(a / j) - 1, an exact int; m * accel and jerk_step * m * (m + 1)
  // convert m and m + 1 = ceil(a / j) to float, correctly rounded: that is c - 1.0 and c.
  const double c = pymath::py_ceil(accel / jerk_step);
  const double m = c - 1.0;
  return m * accel - jerk_step * m * c * 0.5;
}

std::pair<double, double> jerk_rate_interval(double prev_rate, double prev_accel, double rate_max,
                                             double accel_max, double jerk_max, double dt,
                                             const double* plan_jerk) noexcept {
  const double js = jerk_max * dt;
  const double jp = plan_jerk == nullptr ? js : py_min(*plan_jerk, jerk_max) * dt;
  const double a_lo = py_max(prev_accel - js, -accel_max);
  const double a_hi = py_min(prev_accel + js, accel_max);
  double lo = py_max(prev_rate + dt * a_lo, -rate_max);
  double hi = py_min(prev_rate + dt * a_hi, rate_max);
  if (hi >= lo && hi + dt * _rise_after((hi - prev_rate) / dt, jp) > rate_max) {
    hi = _bisect_last([&](double r) { return r + dt * _rise_after((r - prev_rate) / dt, jp); },
                      rate_max, lo, hi);
  }
  if (hi >= lo && lo - dt * _rise_after((prev_rate - lo) / dt, jp) < -rate_max) {
    // -bottom(-r) = r + t_s rise((r + prev_rate) / t_s)
    lo = -_bisect_last([&](double r) { return r + dt * _rise_after((r + prev_rate) / dt, jp); },
                       rate_max, -hi, -lo);
  }
  return {lo, hi};
}

double braking_travel(double rate, double accel, double accel_max, double jerk_max,
                      double dt) noexcept {
  if (rate <= 0.0) return 0.0;
  double travel = 0.0;
  double a = accel;
  double r = rate;
  const double js = jerk_max * dt;
  const bool finite_jerk = std::isfinite(jerk_max);
  for (int k = 0; k < MAX_BRAKE_STEPS; ++k) {
    a = finite_jerk ? py_max(a - js, -accel_max) : -accel_max;
    r = r + dt * a;
    if (r <= 0.0) break;
    travel += dt * r;
  }
  return travel;
}

std::pair<double, double> range_rate_interval(double angle, double prev_rate, double lo, double hi,
                                              double angle_min, double angle_max,
                                              double accel_max, double jerk_max,
                                              double dt) noexcept {
  auto upper = [&](double r) {
    return angle + dt * r + braking_travel(r, (r - prev_rate) / dt, accel_max, jerk_max, dt);
  };
  auto lower_neg = [&](double r) {  // -(lowest angle reached) for the command -r
    return -angle + dt * r + braking_travel(r, (r + prev_rate) / dt, accel_max, jerk_max, dt);
  };
  if (std::isfinite(angle_max) && hi >= lo && upper(hi) > angle_max) {
    hi = _bisect_last(upper, angle_max, lo, hi);
  }
  if (std::isfinite(angle_min) && hi >= lo && -lower_neg(-lo) < angle_min) {
    lo = -_bisect_last(lower_neg, -angle_min, -hi, -lo);
  }
  return {lo, hi};
}

std::optional<double> drive_scale(Span<const double> free, Span<const double> coupled,
                                  Span<const double> prev, double rate_max, double accel_max,
                                  double dt, bool brake) noexcept {
  double s_lo = brake ? -pymath::inf : 0.0, s_hi = brake ? pymath::inf : 1.0;
  const double step = accel_max * dt;
  const std::size_t n = std::min({free.size(), coupled.size(), prev.size()});
  for (std::size_t i = 0; i < n; ++i) {
    const double a = free[i], b = coupled[i], p = prev[i];
    // lo <= a s + b <= hi on the intersection of the rate and the acceleration intervals.
    double lo = p - step;
    if (lo < -rate_max) lo = -rate_max;
    double hi = p + step;
    if (hi > rate_max) hi = rate_max;
    if (a > 0.0) {
      double t = (lo - b) / a;
      if (t > s_lo) s_lo = t;
      t = (hi - b) / a;
      if (t < s_hi) s_hi = t;
    } else if (a < 0.0) {
      double t = (hi - b) / a;
      if (t > s_lo) s_lo = t;
      t = (lo - b) / a;
      if (t < s_hi) s_hi = t;
    } else if (!(lo <= b && b <= hi)) {
      return std::nullopt;
    }
  }
  if (s_hi < s_lo) return std::nullopt;
  return py_min(py_max(1.0, s_lo), s_hi);  // the s nearest to 1 (> 1: braking at accel_max)
}

std::pair<double, double> RateAccelLimit::interval(double, double prev_rate, double, double lo,
                                                   double hi) const noexcept {
  const auto e = eq12_rate_interval(prev_rate, rate_max, accel_max, dt);
  return {py_max(e.first, lo), py_min(e.second, hi)};
}

Braking RateAccelLimit::braking(double anchor, double prev_rate, double prev_accel, double lo,
                                double hi) const noexcept {
  const auto r = interval(anchor, prev_rate, prev_accel, lo, hi);
  return {r.first, r.second, false};
}

namespace {
// limits._jerk_base_rate: the previous rate, clamped into the rate limit unless beyond it by
// round-off only (SLACK), where the jerk box must start from it as it is.
double jerk_base_rate(double prev_rate, double rate_max) noexcept {
  if (std::fabs(prev_rate) - rate_max <= SLACK * (1.0 + rate_max)) return prev_rate;
  return py_min(py_max(prev_rate, -rate_max), rate_max);
}

std::pair<double, double> jerk_rates(const JerkLimit& j, double prev_rate,
                                     double prev_accel) noexcept {
  const double prev = jerk_base_rate(prev_rate, j.rate_max);
  return jerk_rate_interval(prev, prev_accel, j.rate_max, j.accel_max, j.jerk_max, j.dt,
                            j.plan_jerk ? &*j.plan_jerk : nullptr);
}
}  // namespace

std::pair<double, double> JerkLimit::interval(double, double prev_rate, double prev_accel,
                                              double lo, double hi) const noexcept {
  const auto j = jerk_rates(*this, prev_rate, prev_accel);
  return {py_max(lo, j.first), py_min(hi, j.second)};
}

Braking JerkLimit::braking(double, double prev_rate, double prev_accel, double lo,
                           double hi) const noexcept {
  const auto j = jerk_rates(*this, prev_rate, prev_accel);
  if (py_max(lo, j.first) <= py_min(hi, j.second)) {
    return {py_max(lo, j.first), py_min(hi, j.second), false};
  }
  const double prev = jerk_base_rate(prev_rate, rate_max);
  const double step = dt * jerk_max * dt;
  const double box_lo = prev + dt * prev_accel - step;
  const double box_hi = prev + dt * prev_accel + step;
  // A jerk box beyond eq. (12) by round-off only: the smaller relative break is taken,
  // the rate limit (to round-off, SLACK) when J t_s^2 < v_max (see limits.py).
  const bool keep_jerk = jerk_max * dt * dt < rate_max;
  if (box_lo > hi) {
    const bool near = keep_jerk && box_lo - hi <= SLACK * (1.0 + std::fabs(hi));
    lo = hi = near ? box_lo : hi;
  } else if (box_hi < lo) {
    const bool near = keep_jerk && lo - box_hi <= SLACK * (1.0 + std::fabs(lo));
    lo = hi = near ? box_hi : lo;
  } else {
    lo = py_max(lo, box_lo);
    hi = py_min(hi, box_hi);
  }
  return {lo, hi, false};
}

std::pair<double, double> RangeLimit::interval(double anchor, double prev_rate, double,
                                               double lo, double hi) const noexcept {
  const double prev = py_min(py_max(prev_rate, -rate_max), rate_max);
  return range_rate_interval(anchor, prev, lo, hi, angle_min, angle_max, accel_max, jerk_max,
                             dt);
}

Braking RangeLimit::braking(double anchor, double prev_rate, double prev_accel, double lo,
                            double hi) const noexcept {
  const auto nr = interval(anchor, prev_rate, prev_accel, lo, hi);
  if (nr.first > nr.second) {
    const double stop = nr.second < lo ? angle_max : angle_min;  // the upper stop left none
    const double prev = py_min(py_max(prev_rate, -rate_max), rate_max);
    const double r = braking::approach_rate(stop - anchor, prev, lo, hi, accel_max, jerk_max, dt);
    return {r, r, true};
  }
  return {nr.first, nr.second, false};
}

Braking SteerLimit::braking(double anchor, double prev_rate, double prev_accel, double lo,
                            double hi) const noexcept {
  const auto nr = interval(anchor, prev_rate, prev_accel, lo, hi);
  if (nr.first <= nr.second) return {nr.first, nr.second, false};
  const double r = nr.first > hi ? hi : lo;
  return {r, r, false};
}

SteerLimits steer_limits_of(double rate_max, double accel_max, double dt, double jerk_max,
                            double angle_min, double angle_max,
                            const double* plan_jerk) {
  SteerLimits out;
  out.push(std::make_unique<RateAccelLimit>(rate_max, accel_max, dt));
  if (std::isfinite(jerk_max)) {
    out.push(std::make_unique<JerkLimit>(
        rate_max, accel_max, jerk_max, dt,
        plan_jerk ? std::optional<double>(*plan_jerk) : std::nullopt));
  }
  if (std::isfinite(angle_min) || std::isfinite(angle_max)) {
    out.push(std::make_unique<RangeLimit>(angle_min, angle_max, rate_max, accel_max, jerk_max, dt));
  }
  return out;
}

std::pair<double, bool> braking_rate(const SteerLimits& limits, double anchor, double prev_rate,
                                     double prev_accel) noexcept {
  double lo = -pymath::inf, hi = pymath::inf;
  for (const auto& l : limits.items) {
    const Braking b = l->braking(anchor, prev_rate, prev_accel, lo, hi);
    if (b.stop) return {b.lo, true};
    lo = b.lo;
    hi = b.hi;
  }
  return {py_min(py_max(0.0, lo), hi), false};
}

SteerRateBoundsReport steer_rate_bounds(Span<const double> anchor, Span<const double> prev_rates,
                                        Span<const double> prev_accels, const SteerLimits& limits,
                                        Span<const double> fallback_anchor, bool accept_roundoff,
                                        Span<double> rate_lo, Span<double> rate_hi,
                                        Span<double> anchor_used) noexcept {
  const std::size_t n = anchor.size();
  const bool accels_given = prev_accels.size() == n;
  const bool fallback = !fallback_anchor.empty();
  SteerRateBoundsReport rep;
  for (std::size_t i = 0; i < n; ++i) anchor_used[i] = anchor[i];
  for (std::size_t i = 0; i < n; ++i) {
    const double prev = prev_rates[i];
    const double acc = accels_given ? prev_accels[i] : 0.0;
    double lo = -pymath::inf, hi = pymath::inf;
    std::size_t asked = 0;
    for (const auto& l : limits.items) {
      if (!(lo <= hi)) break;
      std::pair<double, double> nr = l->interval(anchor_used[i], prev, acc, lo, hi);
      if (nr.first > nr.second && l->uses_anchor() && fallback) {
        const auto f = l->interval(fallback_anchor[i], prev, acc, lo, hi);
        if (f.first <= f.second) {
          nr = f;
          anchor_used[i] = fallback_anchor[i];
        }
      }
      lo = nr.first;
      hi = nr.second;
      ++asked;
    }
    if (lo <= hi) {
      // the interval
    } else if (accept_roundoff && lo <= hi + ROUNDOFF_EMPTY * (1.0 + std::fabs(hi)) &&
               [&] {
                 for (std::size_t k = asked; k < limits.size(); ++k) {  // the limits not asked
                   const auto r = limits.items[k]->interval(anchor[i], prev, acc, lo, lo);
                   if (!(r.first <= r.second)) return false;
                 }
                 return true;
               }()) {
      hi = lo;
    } else {
      rep.dead_end = true;
      auto [r, stop] = braking_rate(limits, anchor[i], prev, acc);
      if (stop && fallback) {  // the synchronisation broke a stop
        const auto f = braking_rate(limits, fallback_anchor[i], prev, acc);
        stop = f.second;
        if (!f.second) {
          r = f.first;
          anchor_used[i] = fallback_anchor[i];
        }
      }
      lo = hi = r;
      rep.beyond_stop = rep.beyond_stop || stop;
    }
    rate_lo[i] = lo;
    rate_hi[i] = hi;
  }
  return rep;
}

ClampReport clamp_steer_rates(Span<double> rates, Span<const bool> valid,
                              Span<const double> rate_lo, Span<const double> rate_hi,
                              Span<const double> prev_rates, double rate_max, double accel_max,
                              double dt, bool narrowed, bool braking, bool fixed_aim,
                              double jerk_max) noexcept {
  ClampReport rep;
  const std::size_t n = std::min({rates.size(), rate_lo.size(), rate_hi.size(), prev_rates.size()});
  for (std::size_t i = 0; i < n; ++i) {
    const double lo = rate_lo[i], hi = rate_hi[i];
    if (!valid[i]) {
      rates[i] = py_min(py_max(0.0, lo), hi);
      continue;
    }
    double r = rates[i];
    const double prev = prev_rates[i];
    if (braking && fixed_aim) {
      r = braking::approach_rate(r * dt, py_min(py_max(prev, -rate_max), rate_max), lo, hi,
                                 accel_max, jerk_max, dt);
    } else if (r < lo || r > hi) {
      const bool beyond = r < lo - CLAMP_REPORT_TOL || r > hi + CLAMP_REPORT_TOL;
      if (beyond) {
        rep.clamped = true;
        const auto e = eq12_rate_interval(prev, rate_max, accel_max, dt);
        if (narrowed && e.first - CLAMP_REPORT_TOL <= r && r <= e.second + CLAMP_REPORT_TOL) {
          rep.limited = true;  // eq. (12) alone would have allowed it
        }
      }
      if (braking && beyond) {
        r = braking::approach_rate(r * dt, py_min(py_max(prev, -rate_max), rate_max), lo, hi,
                                   accel_max, jerk_max, dt);
      } else {
        r = py_min(py_max(r, lo), hi);
      }
    }
    rates[i] = r;
  }
  return rep;
}

namespace {
// One wheel of unwinding_from_angles: the flipped target angle, or nullopt.
// (has_beta false: None, the ICR on the hip.)
std::optional<double> unwinding_target(bool has_beta, double beta, double b, double angle_min,
                                       double angle_max) noexcept {
  if (!has_beta) return std::nullopt;
  const double delta = geometry::reduce_mod_pi(beta - b);
  const double t = b + delta;
  if (angle_min <= t && t <= angle_max) return std::nullopt;
  const double alt = t - std::copysign(geometry::PI, delta);
  if (angle_min <= alt && alt <= angle_max) return alt;
  return std::nullopt;
}
}  // namespace

int unwinding_targets(Span<const Point> hips, Span<const double> anchor, Point icr_desired,
                      double angle_min, double angle_max, Span<bool> has_target,
                      Span<double> target) noexcept {
  // unwinding_from_angles of eq. (13)'s angles toward ICR*, wheel by wheel (no buffer).
  int count = 0;
  const std::size_t n = std::min(hips.size(), anchor.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::optional<double> beta = icr::steer_angle_to_icr(hips[i], icr_desired);
    const std::optional<double> t =
        unwinding_target(beta.has_value(), beta.value_or(0.0), anchor[i], angle_min, angle_max);
    has_target[i] = t.has_value();
    if (t) {
      target[i] = *t;
      ++count;
    }
  }
  return count;
}

int unwinding_from_angles(Span<const double> angles, Span<const bool> angle_valid,
                          Span<const double> anchor, double angle_min, double angle_max,
                          Span<bool> has_target, Span<double> target) noexcept {
  int count = 0;
  const std::size_t n = std::min(angles.size(), anchor.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::optional<double> t =
        unwinding_target(angle_valid[i], angles[i], anchor[i], angle_min, angle_max);
    has_target[i] = t.has_value();
    if (t) {
      target[i] = *t;
      ++count;
    }
  }
  return count;
}

double stop_deceleration(const RobotModel& model) noexcept {
  if (model.drive_accel_max != pymath::inf) return model.drive_accel_max;
  return STOP_DECEL_DEFAULT / model.wheel_radius;
}

namespace {
double _peak(Span<const double> values) noexcept {
  double peak = 0.0;
  for (const double p : values) {
    const double a = std::fabs(p);
    if (a > peak) peak = a;
  }
  return peak;
}
}  // namespace

std::size_t rolling_rates(Span<const double> drive_rates, Span<const double> steer_rates,
                          double steer_offset, double wheel_radius, Span<double> out) noexcept {
  std::size_t m = drive_rates.size() < steer_rates.size() ? drive_rates.size() : steer_rates.size();
  if (out.size() < m) m = out.size();
  for (std::size_t i = 0; i < m; ++i) {
    out[i] = drive_rates[i] - steer_offset * steer_rates[i] / wheel_radius;
  }
  return m;
}

bool cap_rolling_rates(Span<double> drive_rates, Span<const double> steer_rates, Vec3& twist,
                       double cap, double steer_offset, double wheel_radius,
                       Span<double> free) noexcept {
  const std::size_t m = rolling_rates(Span<const double>(drive_rates.data(), drive_rates.size()),
                                      steer_rates, steer_offset, wheel_radius, free);
  const double peak = _peak(Span<const double>(free.data(), m));
  if (peak <= cap) return false;
  const double k = cap / peak;
  for (std::size_t i = 0; i < m; ++i) {
    drive_rates[i] = k * free[i] + steer_offset * steer_rates[i] / wheel_radius;
  }
  twist = Vec3{k * twist[0], k * twist[1], k * twist[2]};
  return true;
}

double stop_rate_cap(Span<const double> prev_rolling_rates, double decel, double decay, double dt,
                     double wheel_radius) noexcept {
  const double peak = _peak(prev_rolling_rates);
  if (!(peak < pymath::inf)) return 0.0;  // a state that is not ours: stop now
  if (decel > 0.0) return py_max(0.0, peak - STOP_MARGIN * decel * dt);
  const double cap = peak * py_max(0.0, 1.0 - decay * dt);
  return cap * wheel_radius >= STOP_SPEED ? cap : 0.0;
}

Vec3 braking_twist(const Vec3& twist_prev, Span<const double> prev_rolling_rates, double decel,
                   double dt, double creep, double length) noexcept {
  const double peak = _peak(prev_rolling_rates);
  double k = (decel > 0.0 && 0.0 < peak && peak < pymath::inf)
                 ? 1.0 - STOP_MARGIN * decel * dt / peak
                 : 0.0;
  if (creep > 0.0) {
    const double speed =
        py_max(pymath::py_hypot(twist_prev[0], twist_prev[1]), length * std::fabs(twist_prev[2]));
    if (speed > 0.0 && k * speed < creep) k = creep / speed;
  }
  if (k <= 0.0) return Vec3{0.0, 0.0, 0.0};
  return Vec3{k * twist_prev[0], k * twist_prev[1], k * twist_prev[2]};
}

DriveReport limit_drive_rates(Span<double> drive_rates, Span<const double> steer_rates,
                              Vec3& twist, Span<const double> prev_drive_rates,
                              double steer_offset, double wheel_radius, double rate_max,
                              double accel_max, double dt, Span<double> coupled,
                              Span<double> free, bool brake) noexcept {
  const std::size_t n = drive_rates.size();
  for (std::size_t i = 0; i < n; ++i) {
    coupled[i] = steer_offset * steer_rates[i] / wheel_radius;
    free[i] = drive_rates[i] - coupled[i];
  }
  const Span<const double> fr(free.data(), n), co(coupled.data(), n);
  auto scale = [&](double amax, bool b) {
    return drive_scale(fr, co, prev_drive_rates, rate_max, amax, dt, b);
  };
  std::optional<double> s = scale(accel_max, brake);
  if (brake && s && !std::isfinite(*s)) s = scale(accel_max, false);  // a near-zero twist
  if (s && *s == 1.0) return {};
  DriveReport rep;
  rep.scaled = s.has_value();
  rep.clamped = false;  // reported where a drive is clamped by more than round-off
  double k;
  if (s) {
    k = *s;
  } else {
    const std::optional<double> s2 = scale(pymath::inf, false);
    k = (s2 && *s2 != 0.0) ? *s2 : 0.0;  // `drive_scale(...) or 0.0`: None and -0.0 give 0.0
  }
  twist = Vec3{twist[0] * k, twist[1] * k, twist[2] * k};
  const double step = accel_max * dt;
  for (std::size_t i = 0; i < n; ++i) {
    const double dv = k * free[i] + coupled[i];
    const double p = prev_drive_rates[i];
    double lo = py_max(-rate_max, p - step), hi = py_min(rate_max, p + step);
    if (lo > hi) lo = hi = py_min(py_max(p, -rate_max), rate_max);
    const double c = py_min(py_max(dv, lo), hi);
    if (c != dv && std::fabs(c - dv) > DRIVE_CLAMP_REPORT_TOL * py_max(1.0, std::fabs(dv))) {
      rep.clamped = true;
    }
    drive_rates[i] = c;
  }
  return rep;
}

// --- Limits as components (limits.Limit and its subclasses) ---------------------------------

namespace {
// The registered kinds, in registration order (a function-local static: no order fiasco).
std::vector<std::pair<std::string, Registration::Factory>>& registry() {
  static std::vector<std::pair<std::string, Registration::Factory>> kinds;
  return kinds;
}

// The value of parameter `name` in values, or fallback; throws for a name not in `known`.
double value_of(const LimitValues& values, const char* kind,
                std::initializer_list<std::pair<const char*, double>> known, const char* name) {
  for (const auto& [k, v] : values) {
    bool ok = false;
    for (const auto& [n, d] : known) ok = ok || k == n;
    if (!ok) throw InvalidArgument(std::string("limit ") + kind + ": unknown parameter '" + k + "'");
  }
  for (const auto& [k, v] : values) {
    if (k == name) return v;
  }
  for (const auto& [n, d] : known) {
    if (std::string(n) == name) return d;
  }
  return 0.0;
}
}  // namespace

Registration::Registration(const char* kind, Factory factory) {
  registry().emplace_back(kind, factory);
}

std::shared_ptr<const Limit> make_limit(const std::string& kind, const LimitValues& values) {
  for (const auto& [k, factory] : registry()) {
    if (k == kind) return factory(values);
  }
  return nullptr;
}

std::vector<std::string> limit_kinds() {
  std::vector<std::string> out;
  for (const auto& entry : registry()) out.push_back(entry.first);
  return out;
}

std::string SteerJerk::validation_error() const {
  return range_error("SteerJerk", "plan_share", plan_share, 0.01, 1.0, "");
}

std::unique_ptr<SteerLimit> SteerJerk::steer(const RobotModel& model, double dt,
                                             const SteerContext& context) const {
  if (!std::isfinite(model.steer_jerk_max)) return nullptr;
  const double jerk = model.steer_jerk_max;
  const bool planned = !(context.stops || plan_share >= 1.0);
  return std::make_unique<JerkLimit>(model.steer_rate_max, model.steer_accel_max, jerk, dt,
                                     planned ? std::optional<double>(plan_share * jerk)
                                             : std::nullopt);
}

double SteerJerk::steer_jerk_max(const RobotModel& model) const noexcept {
  return model.steer_jerk_max;
}

std::unique_ptr<SteerLimit> SteerRange::steer(const RobotModel& model, double dt,
                                              const SteerContext& context) const {
  if (!context.stops) return nullptr;
  return std::make_unique<RangeLimit>(context.stops->first, context.stops->second,
                                      model.steer_rate_max, model.steer_accel_max,
                                      context.jerk_max, dt);
}

std::optional<std::pair<double, double>> SteerRange::steer_stops(
    const RobotModel& model) const noexcept {
  if (std::isfinite(model.steer_angle_min) || std::isfinite(model.steer_angle_max)) {
    return std::make_pair(model.steer_angle_min, model.steer_angle_max);
  }
  return std::nullopt;
}

std::string Grip::validation_error() const {
  return range_error("Grip", "accel_max", accel_max, 0.0, pymath::inf, " m/s^2", true);
}

static const Registration steer_jerk_kind{"steer_jerk", [](const LimitValues& v) -> std::shared_ptr<const Limit> {
  return std::make_shared<SteerJerk>(value_of(v, "steer_jerk", {{"plan_share", 1.0}}, "plan_share"));
}};
static const Registration steer_range_kind{"steer_range", [](const LimitValues& v) -> std::shared_ptr<const Limit> {
  value_of(v, "steer_range", {}, "");
  return std::make_shared<SteerRange>();
}};
static const Registration drive_kind{"drive", [](const LimitValues& v) -> std::shared_ptr<const Limit> {
  value_of(v, "drive", {}, "");
  return std::make_shared<DriveLimits>();
}};
static const Registration grip_kind{"grip", [](const LimitValues& v) -> std::shared_ptr<const Limit> {
  return std::make_shared<Grip>(value_of(v, "grip", {{"accel_max", 9.81}}, "accel_max"));
}};

// SteerRateCap (limits.SteerRateCap): a steer-rate bound below the model's, its own steer piece
// (|beta_dot| <= rate_max, the default braking rule). The example of a limit added as one
// class: made by make_limit("steer_rate_cap", {{"rate_max", r}}), nothing else knows it.
namespace {
class SteerRateCap final : public Limit, public SteerLimit {
 public:
  explicit SteerRateCap(double rate_max) : rate_max(rate_max) {}
  double rate_max;  // [rad/s]
  const char* kind() const noexcept override { return "steer_rate_cap"; }
  const char* name() const noexcept override { return "SteerRateCap"; }
  LimitValues values() const override { return {{"rate_max", rate_max}}; }
  std::string validation_error() const override {
    return range_error("SteerRateCap", "rate_max", rate_max, 0.0, 1e6, " rad/s", true);
  }
  std::unique_ptr<SteerLimit> steer(const RobotModel&, double, const SteerContext&) const override {
    return std::make_unique<SteerRateCap>(rate_max);
  }
  std::pair<double, double> interval(double, double, double, double lo,
                                     double hi) const noexcept override {
    return {py_max(lo, -rate_max), py_min(hi, rate_max)};
  }
};
}  // namespace
// Its kind, registered with make_limit (a namespace-scope object of this file: an inline
// static member would be one per process, and a second module linking the core would skip it).
static const Registration steer_rate_cap_kind{"steer_rate_cap", [](const LimitValues& v) -> std::shared_ptr<const Limit> {
  return std::make_shared<SteerRateCap>(value_of(v, "steer_rate_cap", {{"rate_max", 1.0}}, "rate_max"));
}};

EnforcedLimits enforced_limits(const RobotModel& model, double dt,
                               const std::vector<std::shared_ptr<const Limit>>& limits) {
  double jerk = pymath::inf;
  std::optional<std::pair<double, double>> stops;
  bool drive = false;
  double grip = pymath::inf;
  for (const auto& lim : limits) {  // Python's min(...) keeps the first of equal values
    const double j = lim->steer_jerk_max(model);
    if (j < jerk) jerk = j;
    if (!stops) stops = lim->steer_stops(model);
    drive = drive || lim->drive_limited(model);
    const double g = lim->contact_accel_max();
    if (g < grip) grip = g;
  }
  const SteerContext context{jerk, stops};
  EnforcedLimits out{SteerLimits{}, jerk, stops, false, pymath::inf, 0.0, grip};
  out.steer.push(std::make_unique<RateAccelLimit>(model.steer_rate_max, model.steer_accel_max, dt));
  for (const auto& lim : limits) {
    if (auto piece = lim->steer(model, dt, context)) out.steer.push(std::move(piece));
  }
  out.drive_limited = drive && (model.drive_rate_max != pymath::inf || model.drive_accel_max != pymath::inf);
  out.drive_accel_max = drive ? model.drive_accel_max : pymath::inf;
  out.stop_decel = drive ? stop_deceleration(model) : 0.0;
  return out;
}

}  // namespace limits
}  // namespace swmr
