// The Python <-> C++ converters of the bindings (swmr._core and swmr._core_testing), once:
// points as (x, y) tuples, twists and half-planes as 3-tuples, per-wheel lists, the
// RobotModel / ControllerParams dataclasses read field by field (their list is generated from
// the Python schema: swmr/param_ranges.hpp) and swmr.limits' steer limits.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "swmr/limits.hpp"
#include "swmr/model.hpp"
#include "swmr/param_ranges.hpp"
#include "swmr/projective.hpp"
#include "swmr/types.hpp"

namespace swmr_py {

namespace nb = nanobind;
using swmr::HalfPlane;
using swmr::Point;
using swmr::Span;
using swmr::Vec3;
using Pair = std::tuple<double, double>;
using Triple = std::tuple<double, double, double>;
using Floats = std::vector<double>;
using Sphere = swmr::projective::Sphere;

inline Point pt(const Pair& p) { return {std::get<0>(p), std::get<1>(p)}; }
inline Pair tup(const Point& p) { return {p.x, p.y}; }
inline Vec3 v3(const Triple& t) { return {std::get<0>(t), std::get<1>(t), std::get<2>(t)}; }
inline Triple tup3(const Vec3& v) { return {v[0], v[1], v[2]}; }
inline Sphere sp(const Triple& t) { return {std::get<0>(t), std::get<1>(t), std::get<2>(t)}; }
inline Triple stup(const Sphere& s) { return {s[0], s[1], s[2]}; }
inline std::optional<Pair> opt(const std::optional<Point>& p) {
  if (!p) return std::nullopt;
  return tup(*p);
}
inline std::vector<Point> points(const std::vector<Pair>& ps) {
  std::vector<Point> out;
  out.reserve(ps.size());
  for (const Pair& p : ps) out.push_back(pt(p));
  return out;
}
inline std::vector<Vec3> rows3(const std::vector<Triple>& rs) {
  std::vector<Vec3> out;
  out.reserve(rs.size());
  for (const Triple& r : rs) out.push_back(v3(r));
  return out;
}
template <class T>
Span<const T> cs(const std::vector<T>& v) {
  return {v.data(), v.size()};
}
template <class T>
Span<T> ms(std::vector<T>& v) {
  return {v.data(), v.size()};
}

inline double attr_float(nb::handle obj, const char* name) {
  return nb::cast<double>(nb::getattr(obj, name));
}

/// The C++ model of a swmr.RobotModel (or any object with its attributes).
inline swmr::RobotModel model_from(nb::handle m) {
  swmr::RobotModel out;
  for (nb::handle h : nb::getattr(m, "hip_positions")) {
    nb::tuple t = nb::borrow<nb::tuple>(nb::tuple(h));
    out.hip_positions.push_back(Point{nb::cast<double>(t[0]), nb::cast<double>(t[1])});
  }
  out.steer_offset = attr_float(m, "steer_offset");
  out.wheel_radius = attr_float(m, "wheel_radius");
  out.steer_rate_max = attr_float(m, "steer_rate_max");
  out.steer_accel_max = attr_float(m, "steer_accel_max");
  out.drive_rate_max = attr_float(m, "drive_rate_max");
  out.drive_accel_max = attr_float(m, "drive_accel_max");
  out.steer_jerk_max = attr_float(m, "steer_jerk_max");
  out.steer_angle_min = attr_float(m, "steer_angle_min");
  out.steer_angle_max = attr_float(m, "steer_angle_max");
  nb::object name = nb::getattr(m, "name", nb::none());
  if (nb::isinstance<nb::str>(name)) out.name = nb::cast<std::string>(name);
  return out;
}

/// The enumeration value of choice field k (swmr::schema::CHOICES[k]) named by the string v.
template <class Enum>
Enum choice_from(nb::handle v, int k) {
  const swmr::schema::Choice& c = swmr::schema::CHOICES[k];
  const std::string s = nb::cast<std::string>(v);
  for (int i = 0; i < c.count; ++i) {
    if (s == c.values[i]) return static_cast<Enum>(i);
  }
  throw nb::value_error((std::string("ControllerParams.") + c.name + " = '" + s +
                         "': expected one of " + c.text).c_str());
}

/// The C++ limit of a swmr.core.limits.Limit: the core's class of its kind, with its fields
/// (a kind the core lacks: nb::type_error naming it).
inline std::shared_ptr<const swmr::limits::Limit> limit_from(nb::handle lim) {
  const std::string kind = nb::cast<std::string>(lim.attr("kind"));
  swmr::limits::LimitValues values;
  nb::dict d = nb::cast<nb::dict>(lim.attr("to_dict")());
  for (auto [k, v] : d) {
    const std::string key = nb::cast<std::string>(k);
    if (key != "kind") values.emplace_back(key, nb::cast<double>(v));
  }
  auto out = swmr::limits::make_limit(kind, values);
  if (!out) throw nb::type_error(("limit kind '" + kind + "': not in the compiled core").c_str());
  return out;
}

/// The C++ parameters of a swmr.ControllerParams, every field of the schema.
inline swmr::ControllerParams params_from(nb::handle p) {
  swmr::ControllerParams o;
  o.limits.clear();
  for (nb::handle lim : nb::getattr(p, "limits")) o.limits.push_back(limit_from(lim));
#define SWMR_FLOAT(name) o.name = attr_float(p, #name);
#define SWMR_SWITCH(name) o.name = nb::cast<bool>(nb::getattr(p, #name));
#define SWMR_CHOICE(name, k) o.name = choice_from<decltype(o.name)>(nb::getattr(p, #name), k);
  SWMR_CONTROLLER_PARAMS_FIELDS(SWMR_FLOAT, SWMR_SWITCH, SWMR_CHOICE)
#undef SWMR_FLOAT
#undef SWMR_SWITCH
#undef SWMR_CHOICE
  return o;
}

/// The fields of C++ parameters as the Python's values ({field: value}).
inline nb::dict params_dict(const swmr::ControllerParams& o) {
  nb::dict d;
#define SWMR_FLOAT(name) d[#name] = o.name;
#define SWMR_SWITCH(name) d[#name] = o.name;
#define SWMR_CHOICE(name, k) d[#name] = swmr::schema::CHOICES[k].values[static_cast<int>(o.name)];
  SWMR_CONTROLLER_PARAMS_FIELDS(SWMR_FLOAT, SWMR_SWITCH, SWMR_CHOICE)
#undef SWMR_FLOAT
#undef SWMR_SWITCH
#undef SWMR_CHOICE
  nb::list limits;  // {"kind": ..., parameter: value} per limit, as Limit.to_dict()
  for (const auto& lim : o.limits) {
    nb::dict l;
    l["kind"] = lim->kind();
    for (const auto& [k, v] : lim->values()) l[k.c_str()] = v;
    limits.append(l);
  }
  d["limits"] = limits;
  return d;
}

/// The names of the ControllerParams fields, in declaration order.
inline nb::tuple params_fields() {
  nb::list names;
#define SWMR_NAME(name) names.append(#name);
#define SWMR_CHOICE_NAME(name, k) names.append(#name);
  SWMR_CONTROLLER_PARAMS_FIELDS(SWMR_NAME, SWMR_NAME, SWMR_CHOICE_NAME)
#undef SWMR_NAME
#undef SWMR_CHOICE_NAME
  names.append("limits");
  return nb::tuple(names);
}

/// swmr.core.limits' steer pieces (RateAccelLimit, JerkLimit, RangeLimit, and a limit that is
/// its own piece, e.g. SteerRateCap) as the C++ pieces of the same names and fields.
inline swmr::limits::SteerLimits steer_limits_from(nb::handle limits) {
  namespace li = swmr::limits;
  const auto f = [](nb::handle o, const char* name) { return nb::cast<double>(o.attr(name)); };
  li::SteerLimits out;
  for (nb::handle o : limits) {
    const std::string kind = nb::cast<std::string>(o.type().attr("__name__"));
    if (kind == "RateAccelLimit") {
      out.push(std::make_unique<li::RateAccelLimit>(f(o, "rate_max"), f(o, "accel_max"), f(o, "dt")));
    } else if (kind == "JerkLimit") {
      out.push(std::make_unique<li::JerkLimit>(f(o, "rate_max"), f(o, "accel_max"), f(o, "jerk_max"),
                                               f(o, "dt"), nb::cast<std::optional<double>>(o.attr("plan_jerk"))));
    } else if (kind == "RangeLimit") {
      out.push(std::make_unique<li::RangeLimit>(f(o, "angle_min"), f(o, "angle_max"), f(o, "rate_max"),
                                                f(o, "accel_max"), f(o, "jerk_max"), f(o, "dt")));
    } else if (nb::hasattr(o, "kind")) {  // a limit that is its own steer piece
      auto piece = limit_from(o)->steer(swmr::RobotModel{}, 0.025, li::SteerContext{swmr::pymath::inf, std::nullopt});
      if (!piece) throw nb::type_error(("steer limit " + kind + ": no steer piece").c_str());
      out.push(std::move(piece));
    } else {
      throw nb::type_error(("steer limit " + kind + ": not in the C++ core").c_str());
    }
  }
  return out;
}

}  // namespace swmr_py
