// Mirror of the validation in src/swmr/core/model.py (RobotModel.__post_init__),
// src/swmr/core/params.py (ControllerParams.__post_init__, check_against) and
// src/swmr/core/_validate.py (in_range): the same checks in the same order, each message the
// Python's text for the same value.
#include "swmr/validate.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "swmr/param_ranges.hpp"
#include "swmr/pymath.hpp"

namespace swmr {

namespace {

constexpr double PI = 3.141592653589793;

// Python's f"{x:.<precision>g}" (C's %g, the same rules for finite values).
std::string general(double x, int precision = 6) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, x);
  return buf;
}

// _validate._fmt: "inf" or f"{x:g}".
std::string fmt(double x) { return x == pymath::inf ? "inf" : general(x); }

// f"{n:,}" of a whole number.
std::string thousands(double x) {
  std::string digits = std::to_string(static_cast<long long>(x));
  std::string out;
  const int len = static_cast<int>(digits.size());
  for (int k = 0; k < len; ++k) {
    if (k > 0 && (len - k) % 3 == 0) out += ',';
    out += digits[static_cast<std::size_t>(k)];
  }
  return out;
}

std::string point_repr(Point p) { return "(" + py_repr(p.x) + ", " + py_repr(p.y) + ")"; }

double dist(Point p, Point q) { return pymath::py_hypot(p.x - q.x, p.y - q.y); }  // math.dist

// _validate.in_range: "" when x is in range.
std::string in_range(const char* owner, const std::string& field, double x, double lo, double hi,
                     const char* unit, bool lo_open = false, bool inf_ok = false) {
  const std::string head = std::string(owner) + "." + field + " = ";
  if (inf_ok && x == pymath::inf) return "";
  if (!std::isfinite(x)) return head + py_repr(x) + ": expected a finite real number";
  const bool above = lo_open ? x > lo : x >= lo;
  if (above && x <= hi) return "";
  const std::string left = lo_open ? "(" : "[";
  const std::string right = inf_ok && hi == pymath::inf ? "inf]" : fmt(hi) + "]";
  const std::string extra = inf_ok && hi != pymath::inf ? ", or inf for none" : "";
  return head + py_repr(x) + unit + ": out of range (valid range: " + left + fmt(lo) + ", " +
         right + unit + extra + ")";
}

std::string hips_error(const std::vector<Point>& hips) {
  const char* owner = "RobotModel";
  const std::size_t n = hips.size();
  if (n < 3) {
    return "RobotModel.hip_positions has " + std::to_string(n) +
           " wheel(s): an SWMR needs at least 3 steerable wheels (valid range: N >= 3)";
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::string f = "hip_positions[" + std::to_string(i) + "]";
    std::string e = in_range(owner, f + "[0]", hips[i].x, -schema::HIP_MAX, schema::HIP_MAX, " m");
    if (e.empty()) e = in_range(owner, f + "[1]", hips[i].y, -schema::HIP_MAX, schema::HIP_MAX, " m");
    if (!e.empty()) return e;
  }
  double span = 0.0;
  for (const Point& p : hips) {
    for (const Point& q : hips) span = pymath::py_max(span, dist(p, q));
  }
  std::size_t i0 = 0, j0 = 1;
  double widest = -1.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double dij = dist(hips[i], hips[j]);
      if (dij <= 1e-6 * pymath::py_max(span, 1.0)) {
        return "RobotModel.hip_positions: hips " + std::to_string(i) + " " + point_repr(hips[i]) +
               " and " + std::to_string(j) + " " + point_repr(hips[j]) + " coincide (distance " +
               general(dij, 3) + " m; hips must be distinct, > 1e-6 m apart)";
      }
      if (dij > widest) {  // max(): the first of the widest pairs
        widest = dij;
        i0 = i;
        j0 = j;
      }
    }
  }
  // Collinear hips: the base is not steerable (every ICR on their line singular for all).
  const Point a = hips[i0], b = hips[j0];
  const double ux = (b.x - a.x) / span, uy = (b.y - a.y) / span;
  double off = 0.0;
  bool first = true;
  for (const Point& p : hips) {
    const double o = std::fabs((p.x - a.x) * uy - (p.y - a.y) * ux);
    off = first ? o : pymath::py_max(off, o);
    first = false;
  }
  if (off <= 1e-6 * span) {
    std::string all = "(";
    for (std::size_t i = 0; i < n; ++i) all += (i ? ", " : "") + point_repr(hips[i]);
    return "RobotModel.hip_positions = " + all + "): all hips are collinear (max distance from "
           "their common line " + general(off, 3) + " m); the base is not steerable. Place at "
           "least one hip off the line (> 1e-6 of the footprint span).";
  }
  return "";
}

double min_hip_distance(const std::vector<Point>& h) {
  double m = pymath::inf;
  for (std::size_t i = 0; i < h.size(); ++i) {
    for (std::size_t j = i + 1; j < h.size(); ++j) m = pymath::py_min(m, dist(h[i], h[j]));
  }
  return m;
}

}  // namespace

std::string py_repr(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::scientific);
  std::string s(buf, r.ptr);  // [-]d[.ddd]e(+|-)XX, the shortest round trip
  std::string sign;
  if (s[0] == '-') {
    sign = "-";
    s.erase(0, 1);
  }
  const std::size_t e = s.find('e');
  const int exp = std::atoi(s.c_str() + e + 1);
  std::string digits;
  for (std::size_t k = 0; k < e; ++k) {
    if (s[k] != '.') digits += s[k];
  }
  const int decpt = exp + 1;  // x = 0.digits * 10^decpt
  const int nd = static_cast<int>(digits.size());
  std::string out;
  if (decpt <= -4 || decpt > 16) {  // CPython's float_repr_style "short", mode 'r'
    out = digits.substr(0, 1);
    if (nd > 1) out += "." + digits.substr(1);
    char ebuf[16];
    std::snprintf(ebuf, sizeof ebuf, "e%c%02d", exp < 0 ? '-' : '+', std::abs(exp));
    out += ebuf;
  } else if (decpt <= 0) {
    out = "0." + std::string(static_cast<std::size_t>(-decpt), '0') + digits;
  } else if (decpt >= nd) {
    out = digits + std::string(static_cast<std::size_t>(decpt - nd), '0') + ".0";
  } else {
    out = digits.substr(0, static_cast<std::size_t>(decpt)) + "." +
          digits.substr(static_cast<std::size_t>(decpt));
  }
  return sign + out;
}

std::string validation_error(const RobotModel& model) {
  std::string e = hips_error(model.hip_positions);
  if (!e.empty()) return e;
  for (const auto& r : schema::MODEL_RANGES) {
    e = in_range("RobotModel", r.name, model.*r.member, r.low, r.high, r.unit, r.low_open, r.inf_ok);
    if (!e.empty()) return e;
  }
  const double lo = model.steer_angle_min, hi = model.steer_angle_max;
  for (const auto& [name, v] : {std::pair<const char*, double>{"steer_angle_min", lo},
                                std::pair<const char*, double>{"steer_angle_max", hi}}) {
    if (std::isnan(v)) {
      return std::string("RobotModel.") + name +
             " = nan: expected a number or +-inf (no stop) [rad]";
    }
  }
  const std::string bounds = "RobotModel.steer_angle_min/max = (" + py_repr(lo) + ", " +
                             py_repr(hi) + ") rad: ";
  if (!(hi - lo >= PI)) {
    return bounds + "the steer range must span at least pi rad so every axle direction is "
                    "reachable (valid: steer_angle_max - steer_angle_min >= 3.14159)";
  }
  if (!(lo <= 0.0 && 0.0 <= hi)) {
    return bounds + "the range must contain the zero angle (valid: steer_angle_min <= 0 <= "
                    "steer_angle_max)";
  }
  return "";
}

std::string range_error(const char* owner, const std::string& field, double x, double lo,
                        double hi, const char* unit, bool lo_open, bool inf_ok) {
  return in_range(owner, field, x, lo, hi, unit, lo_open, inf_ok);
}

namespace {
// ControllerParams' limits (params._checked_limits) and the settings without effect
// (ControllerParams._check_combinations), in the Python's order and words.
std::string limits_error(const ControllerParams& params) {
  std::vector<std::string> kinds;
  for (std::size_t k = 0; k < params.limits.size(); ++k) {
    const auto& lim = params.limits[k];
    if (!lim) return "ControllerParams.limits: limits[" + std::to_string(k) + "] is null";
    std::string e = lim->validation_error();
    if (!e.empty()) return e;
    for (const auto& kind : kinds) {
      if (kind == lim->kind()) {
        return std::string("ControllerParams.limits: ") + lim->name() + " ('" + lim->kind() +
               "') is given twice: give each limit once";
      }
    }
    kinds.emplace_back(lim->kind());
  }
  const bool projective = params.icr_space == IcrSpace::projective;
  bool grip = false;
  std::string grips;
  for (const auto& lim : params.limits) {
    grip = grip || lim->contact_accel_max() != pymath::inf;
    grips += (grips.empty() ? "" : ", ") + std::string(lim->name());
  }
  const auto flag = [](bool b) { return std::string(b ? "True" : "False"); };
  struct Need {
    const char* name;
    bool on;
    std::string shown;
    const char* need;
    bool met;
    const char* fallback;
  };
  const bool reference = params.anchor == Anchor::reference;
  const Need needs[] = {
      {"odometry_reference_rates", params.odometry_reference_rates,
       flag(params.odometry_reference_rates), "anchor = \"reference\"", reference, "False"},
      {"reference_sync_time", params.reference_sync_time != pymath::inf,
       py_repr(params.reference_sync_time), "anchor = \"reference\"", reference, "inf"},
      {"settle_own_hip", params.settle_own_hip, flag(params.settle_own_hip),
       "singular_mode = \"settle\"", params.singular_mode == SingularMode::settle, "False"},
      {"stall_time", params.stall_time != pymath::inf, py_repr(params.stall_time),
       "a finite twist_correction_max", params.twist_correction_max != pymath::inf, "inf"},
      {"limits", grip, grips, "icr_space = \"projective\"", projective, ""},
      {"translation", params.translation != Translation::saturated,
       std::string("'") + schema::CHOICES[2].values[static_cast<int>(params.translation)] + "'",
       "icr_space = \"planar\"", !projective, "'saturated'"},
      {"icr_least_squares", params.icr_least_squares, flag(params.icr_least_squares),
       "icr_space = \"planar\"", !projective, "False"},
      {"icr_saturation", params.icr_saturation != Saturation::component,
       std::string("'") + schema::CHOICES[0].values[static_cast<int>(params.icr_saturation)] + "'",
       "icr_space = \"planar\"", !projective, "'component'"},
  };
  for (const Need& n : needs) {
    if (n.on && !n.met && std::string(n.name) == "limits") {
      return std::string("ControllerParams.limits: a Grip limit has no effect without ") + n.need +
             ": set that too, or remove the Grip limit";
    }
    if (n.on && !n.met) {
      return std::string("ControllerParams.") + n.name + " = " + n.shown +
             " has no effect without " + n.need + ": set that too, or leave " + n.name +
             " at its default (" + n.fallback + ")";
    }
  }
  return "";
}
}  // namespace

std::string validation_error(const ControllerParams& params) {
  for (const auto& r : schema::PARAM_RANGES) {
    const std::string e = in_range("ControllerParams", r.name, params.*r.member, r.low, r.high,
                                   r.unit, r.low_open, r.inf_ok);
    if (!e.empty()) return e;
  }
  if (params.parallel_threshold >= 0.5 * PI) {
    return "ControllerParams.parallel_threshold = " + py_repr(params.parallel_threshold) +
           ": must be < pi/2 rad (valid range: (0, 1.5708))";
  }
  std::string e;
#define SWMR_IGNORE(name)
#define SWMR_CHECK_CHOICE(name, k)                                                   \
  if (e.empty()) {                                                                   \
    const int v = static_cast<int>(params.name);                                     \
    if (v < 0 || v >= schema::CHOICES[k].count) {                                    \
      e = std::string("ControllerParams." #name " = ") + std::to_string(v) +        \
          ": expected one of " + schema::CHOICES[k].text;                            \
    }                                                                                \
  }
  SWMR_CONTROLLER_PARAMS_FIELDS(SWMR_IGNORE, SWMR_IGNORE, SWMR_CHECK_CHOICE)
#undef SWMR_CHECK_CHOICE
#undef SWMR_IGNORE
  if (e.empty()) e = limits_error(params);
  return e;
}

std::string validation_error(const RobotModel& model, const ControllerParams& params) {
  std::string e = validation_error(model);
  if (e.empty()) e = validation_error(params);
  if (!e.empty()) return e;
  // ControllerParams.check_against(model).
  const std::string robot = "robot '" + model.name + "'";
  const double half = 0.5 * min_hip_distance(model.hip_positions);
  if (params.singular_zone_radius >= half) {
    return "ControllerParams.singular_zone_radius = " + py_repr(params.singular_zone_radius) +
           " m: must be smaller than half the minimum hip distance of " + robot +
           " (valid range: (0, " + general(half) + ") m)";
  }
  double jerk = pymath::inf;
  bool stops = false;
  for (const auto& lim : params.limits) {
    const double j = lim->steer_jerk_max(model);
    if (j < jerk) jerk = j;
    stops = stops || lim->steer_stops(model).has_value();
  }
  if (stops) {
    double steps = model.steer_rate_max / (model.steer_accel_max * params.dt);
    if (std::isfinite(jerk)) {
      steps += model.steer_accel_max / (jerk * params.dt);
    }
    if (steps > schema::MAX_BRAKING_PERIODS) {
      return "ControllerParams.dt = " + py_repr(params.dt) + " s: braking a steer joint of " +
             robot + " from steer_rate_max would take " + general(steps, 3) +
             " control periods; with steer stops it must take at most " +
             thousands(schema::MAX_BRAKING_PERIODS) +
             " (raise steer_accel_max or steer_jerk_max, or lengthen dt)";
    }
  }
  const double width = 2.0 * model.steer_rate_max * params.dt;
  if (width >= PI) {
    return "ControllerParams.dt = " + py_repr(params.dt) + " s: with steer_rate_max = " +
           py_repr(model.steer_rate_max) + " rad/s a wheel could turn " + general(width, 3) +
           " rad >= pi in one step, which the wedge constraints cannot represent (valid range: "
           "(0, " + general(PI / (2.0 * model.steer_rate_max)) + ") s)";
  }
  return "";
}

void validate(const RobotModel& model, const ControllerParams& params) {
  std::string e = validation_error(model, params);
  if (!e.empty()) throw InvalidArgument(e);
}

}  // namespace swmr
