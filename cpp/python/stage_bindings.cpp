// swmr._core_testing.stages: the step's stage functions (beyond the leaves), with the Python
// signatures' argument order, names and defaults, so tests/test_native.py calls each stage
// by name with its Python function's arguments, positional or named (the whole step is
// compared through swmr.Controller(backend="native")).
// Python None for an optional argument or result; per-wheel lists; NamedTuples as tuples.
#include <nanobind/nanobind.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/map.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <tuple>
#include <vector>

#include "convert.hpp"
#include "swmr/braking.hpp"
#include "swmr/guards.hpp"
#include "swmr/icr.hpp"
#include "swmr/kinematics.hpp"
#include "swmr/limits.hpp"
#include "swmr/projective.hpp"
#include "swmr/pymath.hpp"
#include "swmr/wedges.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using namespace swmr_py;

swmr::wedges::Switchable switchable(const std::vector<int>& s) {
  swmr::wedges::Switchable out;
  for (int i : s) {
    if (out.count < 2) out.index[out.count++] = i;
  }
  return out;
}
std::unique_ptr<bool[]> bools(std::size_t n, const std::map<int, double>& m) {
  std::unique_ptr<bool[]> b(new bool[n]());
  for (const auto& kv : m) b[static_cast<std::size_t>(kv.first)] = true;
  return b;
}

using OptFloats = std::vector<std::optional<double>>;
using ChartT = std::tuple<Triple, Triple, Triple>;

// Python's list of float | None as values and validity (None: false, value 0.0).
struct Optionals {
  explicit Optionals(const OptFloats& v) : values(v.size()), valid(new bool[v.size()]()), n(v.size()) {
    for (std::size_t i = 0; i < n; ++i) {
      valid[i] = v[i].has_value();
      values[i] = v[i].value_or(0.0);
    }
  }
  Floats values;
  std::unique_ptr<bool[]> valid;
  std::size_t n;
  Span<const bool> flags() const { return {valid.get(), n}; }
};

OptFloats optionals(const Floats& values, const bool* valid) {
  OptFloats r;
  for (std::size_t i = 0; i < values.size(); ++i) {
    r.push_back(valid[i] ? std::optional<double>(values[i]) : std::nullopt);
  }
  return r;
}

std::map<int, double> targets_map(std::size_t n, const bool* has, const Floats& target) {
  std::map<int, double> out;
  for (std::size_t i = 0; i < n; ++i) {
    if (has[i]) out[static_cast<int>(i)] = target[i];
  }
  return out;
}

std::unique_ptr<bool[]> index_set(std::size_t n, const std::vector<int>& indices) {
  std::unique_ptr<bool[]> b(new bool[n]());
  for (int i : indices) b[static_cast<std::size_t>(i)] = true;
  return b;
}

// icr.ZoneRule (radius, settle, own_hip) as values.
std::tuple<double, bool, bool> zone_rule(nb::handle zone) {
  return {nb::cast<double>(zone.attr("radius")), nb::cast<bool>(zone.attr("settle")),
          nb::cast<bool>(zone.attr("own_hip"))};
}

// wedges.Wedges as the C++ arguments.
struct WedgesArgs {
  std::vector<Point> hips;
  Floats anchor, lo, hi, sides;
  std::vector<int> sw;
  int drop;
  std::vector<int> skip;
};
std::vector<int> ints(nb::handle collection);
WedgesArgs wedges_args(nb::handle w) {
  return {points(nb::cast<std::vector<Pair>>(w.attr("hips"))), nb::cast<Floats>(w.attr("anchor")),
          nb::cast<Floats>(w.attr("rate_lo")), nb::cast<Floats>(w.attr("rate_hi")),
          nb::cast<Floats>(w.attr("sides")), ints(w.attr("switchable")),
          nb::cast<int>(w.attr("drop")), ints(w.attr("skip"))};
}

// A record's float field.
double num(nb::handle record, const char* name) { return nb::cast<double>(record.attr(name)); }

// Any Python collection of ints (a list, a set, a dict's keys).
std::vector<int> ints(nb::handle collection) {
  std::vector<int> out;
  for (nb::handle i : collection) out.push_back(nb::cast<int>(i));
  return out;
}

}  // namespace

void bind_stages(nb::module_& m) {
  nb::module_ s = m.def_submodule("stages", "The step's stage functions, for the tests.");

  s.def("hips_by_distance", [](const std::vector<Pair>& hips, const Pair& p) {
    const std::vector<Point> h = points(hips);
    std::vector<swmr::icr::HipDistance> out(h.size());
    swmr::icr::hips_by_distance(cs(h), pt(p), ms(out));
    std::vector<std::pair<double, int>> r;
    for (const auto& e : out) r.emplace_back(e.distance, e.index);
    return r;
  }, "hips"_a, "icr"_a);
  s.def("settle_target", [](const Pair& want, const Pair& cur, const std::vector<Pair>& hips,
                            const Floats& anchor, double zone)
            -> std::optional<std::tuple<Pair, int>> {
    const std::vector<Point> h = points(hips);
    const auto t = swmr::icr::settle_target(pt(want), pt(cur), cs(h), cs(anchor), zone);
    if (!t) return std::nullopt;
    return std::make_tuple(tup(t->first), t->second);
  }, "icr_desired"_a, "icr_current"_a, "hips"_a, "anchor"_a, "zone_radius"_a);
  s.def("icr_velocity_step", [](const Pair& cur, const Pair& want, const Pair& rate, double gain,
                                double dt, std::optional<double> vmax, std::optional<double> rmax) {
    return tup(swmr::icr::icr_velocity_step(pt(cur), pt(want), pt(rate), gain, dt,
                                            vmax ? &*vmax : nullptr, rmax ? &*rmax : nullptr));
  }, "icr_current"_a, "icr_desired"_a, "icr_rate_desired"_a, "gain"_a, "dt"_a,
     "rate_max"_a = nb::none(), "radius_max"_a = nb::none());
  s.def("icr_reference", [](const Pair& cur, const Pair& want, const Pair& rate,
                            const std::vector<Pair>& hips, const Floats& anchor,
                            const std::pair<double, int>& nearest, nb::handle rule) {
    const double gain = nb::cast<double>(rule.attr("gain")), dt = nb::cast<double>(rule.attr("dt"));
    const auto [zone, settle, settle_own_hip] = zone_rule(rule.attr("zone"));
    const auto vmax = nb::cast<std::optional<double>>(rule.attr("rate_max"));
    const auto rmax = nb::cast<std::optional<double>>(rule.attr("radius_max"));
    const std::vector<Point> h = points(hips);
    const auto r = swmr::icr::icr_reference(
        pt(cur), pt(want), pt(rate), cs(h), cs(anchor), {nearest.first, nearest.second}, gain,
        dt, zone, settle, settle_own_hip, vmax ? &*vmax : nullptr, rmax ? &*rmax : nullptr);
    return std::make_tuple(tup(r.first), r.second);
  }, "icr_current"_a, "icr_desired"_a, "icr_rate_desired"_a, "hips"_a, "anchor"_a, "nearest"_a,
     "rule"_a);
  s.def("steer_rates_toward", [](const Pair& p, const std::vector<Pair>& hips, const Floats& anchor,
                                 double inv_dt, std::optional<std::map<int, double>> targets_) {
    const std::vector<Point> h = points(hips);
    const std::size_t n = h.size();
    const std::map<int, double> targets = targets_.value_or(std::map<int, double>());
    const auto has = bools(n, targets);
    Floats target(n, 0.0), out(n, 0.0);
    for (const auto& kv : targets) target[static_cast<std::size_t>(kv.first)] = kv.second;
    std::unique_ptr<bool[]> valid(new bool[n]());
    swmr::icr::steer_rates_toward(pt(p), cs(h), cs(anchor), inv_dt,
                                  targets.empty() ? Span<const bool>() : Span<const bool>(has.get(), n),
                                  cs(target), ms(out), Span<bool>(valid.get(), n));
    std::vector<std::optional<double>> r;
    for (std::size_t i = 0; i < n; ++i) r.push_back(valid[i] ? std::optional<double>(out[i]) : std::nullopt);
    return r;
  }, "icr"_a, "hips"_a, "anchor"_a, "inv_dt"_a, "targets"_a = nb::none());
  s.def("is_pure_translation", [](const Triple& t) { return swmr::icr::is_pure_translation(v3(t)); },
        "twist_des"_a);
  s.def("least_squares_icr", [](const std::vector<Pair>& hips, const Floats& betas, double thr,
                                double r) {
    const std::vector<Point> h = points(hips);
    return tup(swmr::icr::least_squares_icr(cs(h), cs(betas), thr, r));
  }, "hips"_a, "steer_angles"_a, "parallel_threshold"_a, "icr_radius_max"_a);
  s.def("stop_distance", &swmr::braking::stop_distance, "rate"_a, "accel"_a, "accel_max"_a,
        "jerk_max"_a);
  s.def("approach_rate", &swmr::braking::approach_rate, "delta"_a, "prev_rate"_a, "lo"_a, "hi"_a,
        "accel_max"_a, "jerk_max"_a, "dt"_a);
  s.def("angles_toward", [](const std::vector<Pair>& aims, const Floats& anchor, const Pair& p) {
    const std::vector<Point> a = points(aims);
    Floats out(std::min(a.size(), anchor.size()));
    swmr::braking::angles_toward(cs(a), cs(anchor), pt(p), ms(out));
    return out;
  }, "aim_points"_a, "anchor"_a, "icr"_a);
  s.def("translation_projection_angles", [](const Floats& anchor, const Pair& p) {
    Floats out(anchor.size());
    swmr::braking::translation_projection_angles(cs(anchor), pt(p), ms(out));
    return out;
  }, "anchor"_a, "icr_des"_a);
  s.def("wheels_nearly_parallel", [](const std::vector<Pair>& hips, const Floats& anchor,
                                     const Pair& p, double r) {
    const std::vector<Point> h = points(hips);
    Floats scratch(anchor.size());
    return swmr::braking::wheels_nearly_parallel(cs(h), cs(anchor), pt(p), r, ms(scratch));
  }, "hips"_a, "anchor"_a, "icr_desired"_a, "icr_radius_max"_a);
  s.def("is_exact_translation", [](const Triple& t, const Pair& c, double r) {
    return swmr::icr::is_exact_translation(v3(t), pt(c), r);
  }, "twist_des"_a, "icr_current"_a, "icr_radius_max"_a);
  s.def("steer_rate_bounds", [](const Floats& anchor, const Floats& prev_rates,
                                const Floats& prev_accels, nb::handle limits,
                                std::optional<Floats> fallback_anchor, bool accept_roundoff) {
    const std::size_t n = anchor.size();
    Floats lo(n), hi(n), used(n);
    const auto rep = swmr::limits::steer_rate_bounds(
        cs(anchor), cs(prev_rates), cs(prev_accels), steer_limits_from(limits),
        fallback_anchor ? cs(*fallback_anchor) : Span<const double>(), accept_roundoff, ms(lo),
        ms(hi), ms(used));
    return std::make_tuple(lo, hi, used, rep.dead_end, rep.beyond_stop);
  }, "anchor"_a, "prev_rates"_a, "prev_accels"_a, "limits"_a, nb::kw_only(),
     "fallback_anchor"_a = nb::none(), "accept_roundoff"_a = false);
  s.def("clamp_steer_rates", [](const std::vector<std::optional<double>>& rates, const Floats& lo,
                                const Floats& hi, const Floats& prev, nb::handle joint,
                                nb::handle rule) {
    const double vmax = num(joint, "rate_max"), amax = num(joint, "accel_max");
    const double dt = num(joint, "dt"), jerk_max = num(joint, "jerk_max");
    const bool narrowed = nb::cast<bool>(rule.attr("narrowed"));
    const bool braking = nb::cast<bool>(rule.attr("braking"));
    const bool fixed_aim = nb::cast<bool>(rule.attr("fixed_aim"));
    const std::size_t n = rates.size();
    Floats r(n);
    std::unique_ptr<bool[]> valid(new bool[n]());
    for (std::size_t i = 0; i < n; ++i) {
      valid[i] = rates[i].has_value();
      r[i] = rates[i].value_or(0.0);
    }
    const auto rep = swmr::limits::clamp_steer_rates(ms(r), Span<const bool>(valid.get(), n), cs(lo),
                                                     cs(hi), cs(prev), vmax, amax, dt, narrowed,
                                                     braking, fixed_aim, jerk_max);
    return std::make_tuple(r, rep.clamped, rep.limited);
  }, "rates"_a, "rate_lo"_a, "rate_hi"_a, "prev_rates"_a, "joint"_a, "rule"_a);
  s.def("unwinding_targets", [](const std::vector<Pair>& hips, const Floats& anchor, const Pair& want,
                                double amin_, double amax_) {
    const std::vector<Point> h = points(hips);
    const std::size_t n = h.size();
    std::unique_ptr<bool[]> has(new bool[n]());
    Floats target(n);
    swmr::limits::unwinding_targets(cs(h), cs(anchor), pt(want), amin_, amax_,
                                    Span<bool>(has.get(), n), ms(target));
    std::map<int, double> out;
    for (std::size_t i = 0; i < n; ++i) {
      if (has[i]) out[static_cast<int>(i)] = target[i];
    }
    return out;
  }, "hips"_a, "anchor"_a, "icr_desired"_a, "angle_min"_a, "angle_max"_a);
  s.def("limit_drive_rates", [](Floats drives, const Floats& steer_rates, const Triple& twist,
                                const Floats& prev, nb::handle joints, bool brake) {
    const double d = num(joints, "steer_offset"), rw = num(joints, "wheel_radius");
    const double vmax = num(joints, "rate_max"), amax = num(joints, "accel_max");
    const double dt = num(joints, "dt");
    const std::size_t n = drives.size();
    Floats coupled(n), free(n), p = prev.size() == n ? prev : Floats(n, 0.0);
    Vec3 t = v3(twist);
    const auto rep = swmr::limits::limit_drive_rates(ms(drives), cs(steer_rates), t, cs(p), d, rw,
                                                     vmax, amax, dt, ms(coupled), ms(free), brake);
    return std::make_tuple(tup3(t), drives, rep.scaled, rep.clamped);
  }, "drive_rates"_a, "steer_rates"_a, "twist"_a, "prev_drive_rates"_a, "drives"_a,
     "brake"_a = false);
  s.def("twist_init", [](const Triple& prev, const Triple& des, const Triple& meas, double gain,
                         double dt, std::optional<Triple> acc) {
    const Vec3 a = acc ? v3(*acc) : Vec3{};
    return tup3(swmr::kinematics::twist_init(v3(prev), v3(des), v3(meas), gain, dt,
                                             acc ? &a : nullptr));
  }, "twist_prev"_a, "twist_des"_a, "twist_measured"_a, "gain"_a, "dt"_a,
     "twist_acc_des"_a = nb::none());
  s.def("wheel_rows", [](nb::handle model, const Floats& steer_angles) {
    const swmr::RobotModel m = model_from(model);
    const std::size_t n = std::min(m.hip_positions.size(), steer_angles.size());
    std::vector<Vec3> f(n), g(n);
    swmr::kinematics::wheel_rows(m, cs(steer_angles), ms(f), ms(g));
    std::vector<Triple> ft, gt;
    for (std::size_t i = 0; i < n; ++i) {
      ft.push_back(tup3(f[i]));
      gt.push_back(tup3(g[i]));
    }
    return std::make_tuple(ft, gt);
  }, "model"_a, "steer_angles"_a);
  s.def("drive_rates_from_rows", [](const std::vector<Triple>& rows, const Floats& rates,
                                    const Triple& twist, double d, double rw) {
    std::vector<Vec3> r;
    for (const Triple& t : rows) r.push_back(v3(t));
    Floats out(std::min(r.size(), rates.size()));
    swmr::kinematics::drive_rates_from_rows(cs(r), cs(rates), v3(twist), d, rw, ms(out));
    return out;
  }, "rolling_rows"_a, "steer_rates"_a, "twist"_a, "steer_offset"_a, "wheel_radius"_a);
  s.def("reachable_rates", [](const Pair& p, nb::handle w, double inv_dt)
            -> std::optional<std::tuple<Floats, Floats>> {
    const WedgesArgs a = wedges_args(w);
    const std::vector<Point>& h = a.hips;
    Floats rates(h.size()), used(h.size());
    if (!swmr::wedges::reachable_rates(pt(p), cs(h), cs(a.anchor), cs(a.lo), cs(a.hi), cs(a.sides),
                                       switchable(a.sw), inv_dt, ms(rates), ms(used))) {
      return std::nullopt;
    }
    return std::make_tuple(rates, used);
  }, "icr"_a, "w"_a, "inv_dt"_a);
  s.def("next_icr", [](const Pair& p, nb::handle w, double dt) {
    const WedgesArgs a = wedges_args(w);
    const std::size_t n = a.hips.size();
    swmr::wedges::WedgeWorkspace ws(n);
    const auto has = index_set(n, a.skip);
    Floats used(n), rates(n);
    const auto r = swmr::wedges::next_icr(
        pt(p), cs(a.hips), cs(a.anchor), cs(a.lo), cs(a.hi), cs(a.sides), switchable(a.sw), a.drop,
        dt, Span<const bool>(has.get(), n), !a.skip.empty(), ws, ms(used), ms(rates));
    return std::make_tuple(tup(r.icr), used, static_cast<unsigned>(r.level),
                           r.has_rates ? std::optional<Floats>(rates) : std::nullopt,
                           r.relaxation);
  }, "icr_ref"_a, "w"_a, "dt"_a);
  s.def("next_icr_projective", [](const Triple& ref, const ChartT& c, nb::handle w, double dt,
                                  double length) {
    const WedgesArgs a = wedges_args(w);
    const std::size_t n = a.hips.size();
    swmr::wedges::WedgeWorkspace ws(n);
    const auto skipped = index_set(n, a.skip);
    Floats used(n);
    const swmr::projective::Chart ch{sp(std::get<0>(c)), sp(std::get<1>(c)), sp(std::get<2>(c))};
    const auto r = swmr::wedges::next_icr_projective(
        sp(ref), ch, cs(a.hips), cs(a.anchor), cs(a.lo), cs(a.hi), cs(a.sides), switchable(a.sw),
        a.drop, dt, length, Span<const bool>(skipped.get(), n), ws, ms(used));
    return std::make_tuple(stup(r.icr), used, static_cast<unsigned>(r.level), nb::none(),
                           r.relaxation);
  }, "icr_ref"_a, "chart"_a, "w"_a, "dt"_a, "length"_a);
  s.def("qp_ladder", [](const Pair& ref, nb::handle w,
                        const std::function<std::vector<Triple>(int, double)>& wedge,
                        double relax_first) {
    const WedgesArgs a = wedges_args(w);
    const std::size_t num_wheels = a.hips.size();
    const Floats& sides = a.sides;
    const std::vector<int>& sw = a.sw;
    const int drop = a.drop;
    // The Python wedge(i, side) called from the C++ ladder; an exception it raises (or more
    // half-planes than a Wedge holds) is raised once the ladder returns.
    std::exception_ptr error;
    const auto fn = [&](int i, double side) noexcept {
      swmr::Wedge w;
      if (error) return w;
      try {
        const std::vector<Triple> hps = wedge(i, side);
        if (hps.size() > w.halfplanes.size()) throw nb::value_error("wedge: more than 4 half-planes");
        for (const Triple& t : hps) w.push({std::get<0>(t), std::get<1>(t), std::get<2>(t)});
      } catch (...) {
        error = std::current_exception();
      }
      return w;
    };
    swmr::wedges::WedgeWorkspace ws(num_wheels);
    const auto skipped = index_set(num_wheels, a.skip);
    Floats used(num_wheels);
    const auto r = swmr::wedges::qp_ladder(pt(ref), num_wheels, fn, cs(sides), switchable(sw),
                                           drop, Span<const bool>(skipped.get(), num_wheels),
                                           relax_first, ws, ms(used));
    if (error) std::rethrow_exception(error);
    return std::make_tuple(tup(r.point), used, static_cast<unsigned>(r.level), r.relaxation);
  }, "icr_ref"_a, "w"_a, "wedge"_a, "relax_first"_a = 0.0);
  s.def("zone_reference", [](const Pair& cur, const Pair& want, const std::vector<Pair>& hips,
                             const Floats& anchor, const std::pair<double, int>& nearest,
                             nb::handle zone) {
    const auto [zone_radius, settle, settle_own_hip] = zone_rule(zone);
    const std::vector<Point> h = points(hips);
    const auto r = swmr::icr::zone_reference(pt(cur), pt(want), cs(h), cs(anchor),
                                             {nearest.first, nearest.second}, zone_radius, settle,
                                             settle_own_hip);
    auto o = [](const std::optional<Point>& p) -> std::optional<Pair> {
      if (!p) return std::nullopt;
      return tup(*p);
    };
    return std::make_tuple(o(r.first), o(r.second));
  }, "icr_current"_a, "icr_desired"_a, "hips"_a, "anchor"_a, "nearest"_a, "zone"_a);
  s.def("rates_toward_angles", [](const OptFloats& angles, const Floats& anchor, double inv_dt,
                                  std::optional<std::map<int, double>> targets) {
    const Optionals a(angles);
    const std::size_t n = a.n;
    const std::map<int, double> t = targets.value_or(std::map<int, double>());
    const auto has = bools(n, t);
    Floats target(n, 0.0), out(n, 0.0);
    for (const auto& kv : t) target[static_cast<std::size_t>(kv.first)] = kv.second;
    std::unique_ptr<bool[]> valid(new bool[n]());
    swmr::icr::rates_toward_angles(cs(a.values), a.flags(), cs(anchor), inv_dt,
                                   t.empty() ? Span<const bool>() : Span<const bool>(has.get(), n),
                                   cs(target), ms(out), Span<bool>(valid.get(), n));
    return optionals(out, valid.get());
  }, "angles"_a, "anchor"_a, "inv_dt"_a, "targets"_a = nb::none());
  s.def("unwinding_from_angles", [](const OptFloats& angles, const Floats& anchor, double amin_,
                                    double amax_) {
    const Optionals a(angles);
    const std::size_t n = std::min(a.n, anchor.size());
    std::unique_ptr<bool[]> has(new bool[n]());
    Floats target(n);
    swmr::limits::unwinding_from_angles(cs(a.values), a.flags(), cs(anchor), amin_, amax_,
                                        Span<bool>(has.get(), n), ms(target));
    return targets_map(n, has.get(), target);
  }, "angles"_a, "anchor"_a, "angle_min"_a, "angle_max"_a);
  s.def("nearest_angles", [](const OptFloats& angles, const Floats& anchor) {
    const Optionals a(angles);
    Floats out(std::min(a.n, anchor.size()));
    swmr::braking::nearest_angles(cs(a.values), a.flags(), cs(anchor), ms(out));
    return out;
  }, "angles"_a, "anchor"_a);
  s.def("bound_twist_correction", [](const Triple& init, const Triple& prev, const Triple& des,
                                     double share, double length) {
    const auto r = swmr::kinematics::bound_twist_correction(v3(init), v3(prev), v3(des), share,
                                                            length);
    return std::make_tuple(tup3(r.first), r.second);
  }, "twist_init"_a, "twist_prev"_a, "twist_des"_a, "share"_a, "length"_a);
  s.def("check_command", [](nb::handle twist_des, nb::handle twist_acc_des, nb::handle state,
                            nb::handle params) {
    const Triple last = nb::cast<Triple>(state.attr("last_command"));
    const double age = nb::cast<double>(state.attr("command_age"));
    const auto p = [&](const char* name) { return nb::cast<double>(params.attr(name)); };
    const double dt = p("dt"), timeout = p("command_timeout");
    const double vmax = p("linear_speed_max"), wmax = p("angular_speed_max");
    // guards.as_vec3 reads the commands (None where it rejects one); an absent
    // twist_acc_des is zero.
    const nb::object as_vec3 = nb::module_::import_("swmr.core.guards").attr("as_vec3");
    const bool given = !twist_des.is_none();
    std::optional<Triple> cmd, acc = Triple{0.0, 0.0, 0.0};
    if (given) cmd = nb::cast<std::optional<Triple>>(as_vec3(twist_des));
    if (given && !twist_acc_des.is_none()) acc = nb::cast<std::optional<Triple>>(as_vec3(twist_acc_des));
    swmr::Command kind = !given ? swmr::Command::none
                                 : (cmd && acc) ? swmr::Command::given
                                                : swmr::Command::rejected;
    const auto c = swmr::guards::check_command(kind, cmd ? v3(*cmd) : Vec3{}, acc ? v3(*acc) : Vec3{},
                                               v3(last), age, dt, timeout, vmax, wmax);
    return std::make_tuple(tup3(c.twist), tup3(c.twist_acc), tup3(c.accepted), c.age,
                           static_cast<unsigned>(c.status));
  }, "twist_des"_a.none(), "twist_acc_des"_a.none(), "state"_a, "params"_a);
  s.def("saturation_scale", [](const Triple& t, double v, double w) {
    return swmr::guards::saturation_scale(v3(t), v, w);
  }, "twist"_a, "linear_speed_max"_a, "angular_speed_max"_a);
  s.def("overflowed", [](const Triple& t, const Floats& d) {
    return swmr::guards::overflowed(v3(t), cs(d));
  }, "twist"_a, "drive_rates"_a);
}
